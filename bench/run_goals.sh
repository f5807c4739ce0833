#!/usr/bin/env bash
# Runs every measured goal of the open work in one session, tsubu beside the
# VTK peers where the issues name one, so all figures share the machine's load.
# Prints `uptime` between sections; run it on an idle machine.
#   bash bench/run_goals.sh [build-dir] [sections...]
# Sections: volume volume-ratio tetrahedra particles import (default: all but
# volume-ratio, which alternates tsubu and VTK 5 times: bench/run_volume_ratio.sh).
set -u
. "$(dirname "$0")/help.sh" "$@"
BUILD=${1:-build}
shift || true
SECTIONS=${*:-volume tetrahedra particles import}
HERE=$(cd "$(dirname "$0")" && pwd)
XVFB=(xvfb-run -a -s "-screen 0 1024x768x24")
have_vtk() { command -v xvfb-run >/dev/null && /usr/bin/python3 -c 'import vtk' 2>/dev/null; }
stamp() { echo "== $1 $(date -u +%H:%M:%S) $(uptime)"; }

grep -m1 'model name' /proc/cpuinfo
for s in $SECTIONS; do
  stamp "$s"
  case $s in
    volume)
      bash "$HERE/run_volume_bench.sh" "$BUILD" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
      ;;
    volume-ratio)
      bash "$HERE/run_volume_ratio.sh" "$BUILD" 5
      ;;
    tetrahedra)
      "$BUILD/bench/tsubu_tetrahedra_bench" --benchmark_filter='morton:0|StochasticPasses|WalkLanes'
      if have_vtk; then
        "${XVFB[@]}" /usr/bin/python3 "$HERE/peers/vtk_tet.py" --threads 2 --frames 10
      else
        echo "SKIP VTK peer: xvfb-run or python3-vtk9 missing"
      fi
      ;;
    particles)
      "$BUILD/bench/tsubu_particle_bench" \
        --benchmark_filter='BM_GenerateMRI/sampler:[012]/shading:0/|BM_GenerateTets|BM_SplatMRI/shading:[01]/threads:[12]/tile:16|BM_SplatLoopMRI' \
        --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
      ;;
    import)
      "$BUILD/bench/tsubu_import_bench" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
      ;;
    *) echo "unknown section: $s (volume volume-ratio tetrahedra particles import)" >&2; exit 2 ;;
  esac
done
stamp end
