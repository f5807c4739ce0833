"""VTK 9.1 peer for bench/tetrahedra_bench.cpp: vtkUnstructuredGridVolumeRayCastMapper
on the Marschner-Lobb field sampled on a 60^3 grid and cut into tetrahedra by
vtkDataSetTriangleFilter (5 per cell, 1,026,895 tetrahedra), 512x512, the shared
transfer function and oblique view (vtk_common.py), camera turned 36 degrees per
frame. ScalarOpacityUnitDistance = longest side / 255, as tsubu's default.

    xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 bench/peers/vtk_tet.py [--grid 60] [--threads 2]
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vtk  # noqa: E402
import vtk_common as vc  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--grid", type=int, default=60)
ap.add_argument("--threads", type=int, default=2)
ap.add_argument("--frames", type=int, default=10)
ap.add_argument("--save", action="store_true", help="write the last frame to $TSUBU_PEER_OUT")
a = ap.parse_args()

t0 = time.perf_counter()
n = a.grid
img = vc.image_data(vc.marschner_lobb(n), spacing=2.0 / (n - 1), origin=-1.0)
tri = vtk.vtkDataSetTriangleFilter()
tri.SetInputData(img)
tri.Update()
ug = tri.GetOutput()
print(f"[mesh] ML {n}^3 -> vtkDataSetTriangleFilter: {ug.GetNumberOfPoints()} points, "
      f"{ug.GetNumberOfCells()} tets in {time.perf_counter() - t0:.2f} s", flush=True)

ren, win = vc.window(512, 512)
mapper = vtk.vtkUnstructuredGridVolumeRayCastMapper()
mapper.AutoAdjustSampleDistancesOff()
mapper.SetImageSampleDistance(1.0)
mapper.SetNumberOfThreads(a.threads)
mapper.SetInputData(ug)
prop = vc.volume_property(0.0, 1.0)
b = ug.GetBounds()
prop.SetScalarOpacityUnitDistance(max(b[1] - b[0], b[3] - b[2], b[5] - b[4]) / 255.0)
vol = vtk.vtkVolume()
vol.SetMapper(mapper)
vol.SetProperty(prop)
ren.AddVolume(vol)
vc.oblique_view(ren)
vc.time_frames(ren, win, f"vtkUnstructuredGridVolumeRayCastMapper_threads{a.threads}", frames=a.frames)
if a.save:
    print(vc.save_png(win, f"vtk_tet_grid{n}"))
