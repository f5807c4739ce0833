#!/usr/bin/env bash
# Runs tsubu's structured-volume benchmark and the VTK peer in one session, so
# their figures share the machine's load; prints `uptime` before and after.
#   bash bench/run_volume_bench.sh [build-dir]
set -u
. "$(dirname "$0")/help.sh" "$@"
BUILD=${1:-build}
HERE=$(cd "$(dirname "$0")" && pwd)
XVFB=(xvfb-run -a -s "-screen 0 1024x768x24")
echo "== $(date -u) $(uptime)"
grep -m1 'model name' /proc/cpuinfo
"$BUILD/bench/tsubu_volume_bench" --benchmark_filter='VolumeExact|VolumeShadedGradient|VolumeStochastic|Trilinear' "${@:2}"
if command -v xvfb-run >/dev/null && /usr/bin/python3 -c 'import vtk' 2>/dev/null; then
  "${XVFB[@]}" /usr/bin/python3 "$HERE/peers/vtk_volume.py" --threads 2
  "${XVFB[@]}" /usr/bin/python3 "$HERE/peers/vtk_volume.py" --threads 2 --shade
else
  echo "SKIP VTK peer: xvfb-run or python3-vtk9 missing"
fi
"$BUILD/bench/tsubu_volume_bench" --benchmark_filter='VolumeExact/.*/threads:2|Mri'
echo "== $(date -u) $(uptime)"
