"""Shared settings for running VTK 9.1 beside tsubu's benchmarks.

tsubu's benchmarks compare against VTK's CPU paths at the same data, image
size, sample distance and camera path. This module holds those settings once:
the Marschner-Lobb field, the 512x512 off-screen window (multisampling off),
the oblique start view with +z up, and the timing (one untimed frame, then
frames with the camera turned by a fixed azimuth each). Run the scripts that
use it with Debian's python3-vtk9 under a virtual display:

    xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 bench/peers/vtk_volume.py

Each script prints one machine-readable line per measurement:
    PEER <name> ms_per_frame=<mean> min=<ms> max=<ms> frames=<n>
"""
import math
import os
import time

import numpy as np
import vtk
from vtk.util import numpy_support as vtk_np

OUT_DIR = os.environ.get("TSUBU_PEER_OUT", os.path.join(os.getcwd(), "peer_out"))
BACKGROUND = (0.1, 0.1, 0.15)


def marschner_lobb(n=256, f_m=6.0, alpha=0.25):
    """The Marschner-Lobb signal sampled at n^3 nodes on [-1, 1]^3, values in [0, 1].

    Indexed [z, y, x] (x fastest in memory), float32, as tsubu's marschner_lobb().
    """
    c = np.linspace(-1.0, 1.0, n, dtype=np.float32)
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    r = np.sqrt(x * x + y * y)
    rho = np.cos(2.0 * np.pi * f_m * np.cos(np.pi * r / 2.0))
    v = (1.0 - np.sin(np.pi * z / 2.0) + alpha * (1.0 + rho)) / (2.0 * (1.0 + alpha))
    return v.astype(np.float32)


def image_data(values, spacing=1.0, origin=0.0):
    """A [z, y, x] numpy array as vtkImageData point scalars."""
    nz, ny, nx = values.shape
    img = vtk.vtkImageData()
    img.SetDimensions(nx, ny, nz)
    img.SetSpacing(spacing, spacing, spacing)
    img.SetOrigin(origin, origin, origin)
    arr = vtk_np.numpy_to_vtk(np.ascontiguousarray(values).ravel(), deep=1)
    arr.SetName("scalars")
    img.GetPointData().SetScalars(arr)
    return img


def window(width=512, height=512):
    ren = vtk.vtkRenderer()
    ren.SetBackground(*BACKGROUND)
    win = vtk.vtkRenderWindow()
    win.SetSize(width, height)
    win.AddRenderer(ren)
    win.SetOffScreenRendering(1)
    # VTK 9.1 defaults to 8x multisampling; with it depth peeling draws nothing on llvmpipe.
    win.SetMultiSamples(0)
    return ren, win


def oblique_view(ren):
    """Looks along -(1, -1.6, 0.9) with +z up, the whole scene in view."""
    ren.ResetCamera()
    cam = ren.GetActiveCamera()
    focal = np.array(cam.GetFocalPoint())
    dist = cam.GetDistance()
    d = np.array([1.0, -1.6, 0.9])
    d /= np.linalg.norm(d)
    cam.SetPosition(*(focal + dist * d))
    cam.SetViewUp(0, 0, 1)
    ren.ResetCamera()
    ren.ResetCameraClippingRange()
    return cam


def volume_property(lo=0.0, hi=1.0, shade=False):
    """The transfer function both sides use: a faint shell at mid value, a dense top."""
    ctf = vtk.vtkColorTransferFunction()
    ctf.AddRGBPoint(lo, 0.0, 0.0, 0.6)
    ctf.AddRGBPoint(lo + 0.5 * (hi - lo), 0.1, 0.9, 0.2)
    ctf.AddRGBPoint(hi, 1.0, 0.1, 0.0)
    otf = vtk.vtkPiecewiseFunction()
    for u, a in ((0.0, 0.0), (0.4, 0.0), (0.5, 0.08), (0.6, 0.0), (0.8, 0.0), (1.0, 0.5)):
        otf.AddPoint(lo + u * (hi - lo), a)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetInterpolationTypeToLinear()
    if shade:
        prop.ShadeOn()
        prop.SetAmbient(0.3)
        prop.SetDiffuse(0.7)
        prop.SetSpecular(0.2)
        # tsubu's Shading::shininess (bench/support/volume_scene.hpp); VTK's default is 10.
        prop.SetSpecularPower(20.0)
    return prop


def headlight():
    """A light at the camera (VTK's default one) whose ambient colour is white."""
    light = vtk.vtkLight()
    light.SetLightTypeToHeadlight()
    light.SetAmbientColor(1.0, 1.0, 1.0)
    return light


def time_frames(ren, win, name, frames=10, azimuth_deg=36.0):
    """One untimed frame, then `frames` frames each after turning the camera."""
    win.Render()
    times = []
    for _ in range(frames):
        ren.GetActiveCamera().Azimuth(azimuth_deg)
        t0 = time.perf_counter()
        win.Render()
        if hasattr(win, "WaitForCompletion"):
            win.WaitForCompletion()
        times.append((time.perf_counter() - t0) * 1000.0)
    t = np.array(times)
    print(f"PEER {name} ms_per_frame={t.mean():.1f} median={np.median(t):.1f} "
          f"min={t.min():.1f} max={t.max():.1f} frames={frames}", flush=True)
    return t


def save_png(win, name):
    os.makedirs(OUT_DIR, exist_ok=True)
    path = os.path.join(OUT_DIR, name + ".png")
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.Update()
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()
    return path
