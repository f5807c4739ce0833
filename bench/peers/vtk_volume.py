"""VTK 9.1's CPU ray caster beside tsubu's bench/volume_bench.cpp (BM_VolumeExact).

vtkFixedPointVolumeRayCastMapper on the Marschner-Lobb 256^3 float volume at
unit spacing, 512x512, sample distance 1 (one voxel), image sample distance 1,
automatic adjustment off, scalar opacity unit distance = spacing, the shared
transfer function and oblique view, 10 frames turning 36 degrees about +z:

    xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 bench/peers/vtk_volume.py [--shade] [--threads N]

Prints `PEER vtk_fixed_point[_shaded] ms_per_frame=...`; exits quietly (status
0, a SKIP line) when VTK is not installed.

Images for the error study (bench/volume_error_bench.cpp): --save-frames 0,3
writes frame f (the start view turned f * 36 degrees, as the timed frames and
tsubu's frame_camera(f)) to $TSUBU_PEER_OUT (default ./peer_out) as
vtk_fixed_point[_shaded]_step<step>_f<f>.png; --step sets the sample distance
(voxels) and --frames 0 skips the timing:

    ... vtk_volume.py --threads 2 [--shade] --frames 0 --step 0.125 --save-frames 0,3
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
try:
    import vtk  # noqa: F401
    import vtk_common as vc
except ImportError as e:  # VTK (python3-vtk9) or numpy missing
    print(f"SKIP vtk_volume: {e}")
    sys.exit(0)

ap = argparse.ArgumentParser()
ap.add_argument("--shade", action="store_true")
ap.add_argument("--threads", type=int, default=0, help="mapper threads (0: VTK's default)")
ap.add_argument("--n", type=int, default=256)
ap.add_argument("--frames", type=int, default=10)
ap.add_argument("--save", action="store_true", help="save a PNG of the last frame")
ap.add_argument("--step", type=float, default=1.0, help="sample distance in voxels")
ap.add_argument("--save-frames", default="", help="comma-separated frame numbers to save as PNG")
a = ap.parse_args()

img = vc.image_data(vc.marschner_lobb(a.n), spacing=1.0)
ren, win = vc.window(512, 512)
mapper = vtk.vtkFixedPointVolumeRayCastMapper()
if a.threads:
    mapper.SetNumberOfThreads(a.threads)
mapper.AutoAdjustSampleDistancesOff()
mapper.SetSampleDistance(a.step)
mapper.SetInteractiveSampleDistance(a.step)
mapper.SetImageSampleDistance(1.0)
mapper.SetInputData(img)
prop = vc.volume_property(0.0, 1.0, shade=a.shade)
prop.SetScalarOpacityUnitDistance(1.0)
vol = vtk.vtkVolume()
vol.SetMapper(mapper)
vol.SetProperty(prop)
ren.AddVolume(vol)
if a.shade:
    # tsubu's light (bench/support/volume_scene.hpp) lights the ambient term
    # too; VTK's default headlight has ambient colour 0, which drops
    # Ambient(0.3) and leaves the shaded frame darker than tsubu's.
    ren.AddLight(vc.headlight())
vc.oblique_view(ren)
name = "vtk_fixed_point" + ("_shaded" if a.shade else "")
print(f"[mapper] threads={mapper.GetNumberOfThreads()} VTK={vtk.vtkVersion.GetVTKVersion()} "
      f"step={a.step:g}", flush=True)
if a.frames > 0:
    vc.time_frames(ren, win, name, frames=a.frames, azimuth_deg=36.0)
    if a.save:
        print("[png]", vc.save_png(win, name))
for f in [int(x) for x in a.save_frames.split(",") if x.strip()]:
    vc.oblique_view(ren)
    ren.GetActiveCamera().Azimuth(36.0 * f)
    win.Render()
    print("[png]", vc.save_png(win, f"{name}_step{a.step:g}_f{f}"), flush=True)
