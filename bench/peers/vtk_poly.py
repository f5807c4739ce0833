"""VTK 9.1 peer for bench/polygon_bench.cpp: the Stanford dragon, opaque and
translucent with depth peeling (8 peels) at opacity 0.4, 512x512, on Mesa's
software OpenGL (llvmpipe), the same rotating camera as tsubu's benchmark.

    xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 bench/peers/vtk_poly.py \
        [bench/data/dragon_vrip.ply] [--frames 10] [--opacity 0.4] [--peels 8]

LP_NUM_THREADS sets llvmpipe's rasteriser threads (2 on this machine).
Prints `PEER <name> ms_per_frame=...` lines (vtk_common.time_frames).
"""
import argparse
import os
import sys

import vtk

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vtk_common import oblique_view, save_png, time_frames, window  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("input", nargs="?", default=os.path.join(here, "..", "data", "dragon_vrip.ply"))
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--opacity", type=float, default=0.4)
    ap.add_argument("--peels", type=int, default=8)
    ap.add_argument("--size", type=int, default=512)
    a = ap.parse_args()
    reader = vtk.vtkPolyDataReader() if a.input.endswith(".vtk") else vtk.vtkPLYReader()
    reader.SetFileName(a.input)
    reader.Update()
    # Vertex normals without splitting, as tsubu's benchmark computes them.
    normals = vtk.vtkPolyDataNormals()
    normals.SetInputData(reader.GetOutput())
    normals.SplittingOff()
    normals.Update()
    poly = normals.GetOutput()
    tris = poly.GetNumberOfCells()
    print(f"# {a.input}: {tris} triangles, LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'default')}",
          flush=True)
    for mode in ("opaque", "peel"):
        ren, win = window(a.size, a.size)
        mapper = vtk.vtkPolyDataMapper()
        mapper.SetInputData(poly)
        mapper.ScalarVisibilityOff()
        actor = vtk.vtkActor()
        actor.SetMapper(mapper)
        actor.GetProperty().SetColor(0.9, 0.75, 0.3)
        if mode == "peel":
            actor.GetProperty().SetOpacity(a.opacity)
            ren.SetUseDepthPeeling(1)
            ren.SetMaximumNumberOfPeels(a.peels)
            ren.SetOcclusionRatio(0.0)
        ren.AddActor(actor)
        oblique_view(ren)
        time_frames(ren, win, f"vtk_dragon_{mode}_{a.size}", frames=a.frames)
        save_png(win, f"vtk_dragon_{mode}")
        win.Finalize()


if __name__ == "__main__":
    main()
