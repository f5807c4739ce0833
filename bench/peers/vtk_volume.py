"""VTK 9.1's CPU ray caster beside tsubu's bench/volume_bench.cpp (BM_VolumeExact).

vtkFixedPointVolumeRayCastMapper on the Marschner-Lobb 256^3 float volume at
unit spacing, 512x512, sample distance 1 (one voxel), image sample distance 1,
automatic adjustment off, scalar opacity unit distance = spacing, the shared
transfer function and oblique view, 10 frames turning 36 degrees about +z:

    xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 bench/peers/vtk_volume.py [--shade] [--threads N]

Prints `PEER vtk_fixed_point[_shaded] ms_per_frame=...`; exits quietly (status
0, a SKIP line) when VTK is not installed.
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
a = ap.parse_args()

img = vc.image_data(vc.marschner_lobb(a.n), spacing=1.0)
ren, win = vc.window(512, 512)
mapper = vtk.vtkFixedPointVolumeRayCastMapper()
if a.threads:
    mapper.SetNumberOfThreads(a.threads)
mapper.AutoAdjustSampleDistancesOff()
mapper.SetSampleDistance(1.0)
mapper.SetInteractiveSampleDistance(1.0)
mapper.SetImageSampleDistance(1.0)
mapper.SetInputData(img)
prop = vc.volume_property(0.0, 1.0, shade=a.shade)
prop.SetScalarOpacityUnitDistance(1.0)
vol = vtk.vtkVolume()
vol.SetMapper(mapper)
vol.SetProperty(prop)
ren.AddVolume(vol)
vc.oblique_view(ren)
name = "vtk_fixed_point" + ("_shaded" if a.shade else "")
print(f"[mapper] threads={mapper.GetNumberOfThreads()} VTK={vtk.vtkVersion.GetVTKVersion()}", flush=True)
vc.time_frames(ren, win, name, frames=a.frames, azimuth_deg=36.0)
if a.save:
    print("[png]", vc.save_png(win, name))
