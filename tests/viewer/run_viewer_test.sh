#!/usr/bin/env bash
# The window opens under a virtual X display (Mesa's software OpenGL), shows the
# demo scene until it converges, and its screenshot matches the offscreen render.
# Exit 77 (skipped) where there is no xvfb-run.
set -euo pipefail
tsubu=$1
out=$2
command -v xvfb-run >/dev/null || { echo "xvfb-run not installed: skipped"; exit 77; }
command -v idiff >/dev/null || { echo "idiff (openimageio-tools) not installed: skipped"; exit 77; }
mkdir -p "$out"
rm -f "$out/window.png" "$out/offscreen.png"
args=(--demo --size 96x80 --passes 6 --seed 3 --threads 2)
timeout 120 xvfb-run -a -s "-screen 0 320x240x24" \
  "$tsubu" view "${args[@]}" --screenshot "$out/window.png" --exit-when-converged
"$tsubu" render "${args[@]}" -q -o "$out/offscreen.png"
# The blit copies 8-bit pixels: allow rounding only (1/255) on at most 0.05% of pixels.
idiff -fail 0.004 -failpercent 0.05 "$out/window.png" "$out/offscreen.png"
