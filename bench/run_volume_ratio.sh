#!/usr/bin/env bash
# The structured-volume speed goal as same-run ratios: N alternations of
# tsubu's exact 2-thread frame (bench/volume_bench.cpp, BM_VolumeExact) and the
# VTK peer (bench/peers/vtk_volume.py), unshaded and shaded, each pair run back
# to back. Prints every alternation's VTK / tsubu ratio and their medians, so
# that a host whose speed drifts between runs (docs/benchmarks.md,
# 2026-12-17 07:18) still compares frames measured within a minute.
#   bash bench/run_volume_ratio.sh [build-dir] [alternations]   (default: build 3)
set -u
. "$(dirname "$0")/help.sh" "$@"
BUILD=${1:-build}
N=${2:-3}
HERE=$(cd "$(dirname "$0")" && pwd)
BENCH="$BUILD/bench/tsubu_volume_bench"
XVFB=(xvfb-run -a -s "-screen 0 1024x768x24")
if ! [[ "$N" =~ ^[1-9][0-9]*$ ]]; then
  echo "run_volume_ratio.sh: alternations must be a positive integer, got '$N'" >&2
  exit 2
fi
if [ ! -x "$BENCH" ]; then
  echo "run_volume_ratio.sh: $BENCH not found (build the benchmarks first)" >&2
  exit 2
fi
if ! command -v xvfb-run >/dev/null || ! /usr/bin/python3 -c 'import vtk' 2>/dev/null; then
  echo "SKIP VTK peer: xvfb-run or python3-vtk9 missing"
  exit 0
fi

# Wall ms per frame of one tsubu case (shaded 0 or 1).
tsubu_ms() {
  "$BENCH" --benchmark_filter="VolumeExact/shaded:$1/threads:2/simd:1/" 2>/dev/null |
    awk '/^BM_VolumeExact/ { v = $2; if ($3 == "s") v *= 1000; print v; exit }'
}
# VTK's mean ms per frame (shaded 0 or 1).
vtk_ms() {
  local shade=()
  [ "$1" = 1 ] && shade=(--shade)
  "${XVFB[@]}" /usr/bin/python3 "$HERE/peers/vtk_volume.py" --threads 2 "${shade[@]}" |
    sed -n 's/^PEER .* ms_per_frame=\([0-9.]*\).*/\1/p'
}

echo "== $(date -u) $(uptime)"
grep -m1 'model name' /proc/cpuinfo
ratios=([0]="" [1]="")
for ((i = 1; i <= N; ++i)); do
  for sh in 0 1; do
    t=$(tsubu_ms "$sh")
    v=$(vtk_ms "$sh")
    if [ -z "$t" ] || [ -z "$v" ]; then
      echo "run_volume_ratio.sh: alternation $i, shaded $sh: no figure (tsubu '$t', VTK '$v')" >&2
      exit 1
    fi
    r=$(awk -v v="$v" -v t="$t" 'BEGIN { printf "%.2f", v / t }')
    ratios[$sh]="${ratios[$sh]} $r"
    echo "alternation $i shaded:$sh tsubu_ms=$t vtk_ms=$v vtk_over_tsubu=$r"
  done
done
for sh in 0 1; do
  echo "${ratios[$sh]}" | tr ' ' '\n' | sed '/^$/d' | sort -g |
    awk -v sh="$sh" '{ a[NR] = $1 } END {
      m = NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2
      printf "RATIO shaded:%d median=%.2f min=%.2f max=%.2f alternations=%d\n", sh, m, a[1], a[NR], NR }'
done
echo "== $(date -u) $(uptime)"
