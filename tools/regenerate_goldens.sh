#!/usr/bin/env bash
# Rewrites golden images from tsubu's own reference path, on purpose only.
#
#   bash tools/regenerate_goldens.sh [GTEST_FILTER]   (default: Golden.*)
#
# It runs the golden tests with TSUBU_WRITE_GOLDEN=1, so each test writes the
# image it would have compared, and prints the command that made them. Open
# every image it wrote before committing it, and record the command in
# tests/golden/README.md. Never run it to make a failing comparison go away.
set -euo pipefail
case "${1:-}" in -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
cd "$(dirname "$0")/.."
filter=${1:-Golden.*}
bash tools/dev.sh build -DTSUBU_BUILD_TESTS=ON >/dev/null
cmd="TSUBU_WRITE_GOLDEN=1 build/tests/tsubu_tests --gtest_filter='$filter'"
echo "$cmd"
TSUBU_WRITE_GOLDEN=1 build/tests/tsubu_tests --gtest_filter="$filter"
git status --short tests/golden
