#!/usr/bin/env bash
# Builds tsubu's libFuzzer targets (tests/fuzz/, with clang) and runs each importer's
# target for a bounded time on its seed corpus (tests/data/io and the saved
# crashers in tests/fuzz/regressions/<format>/).
#
#   bash tools/fuzz.sh [SECONDS_PER_TARGET] [FORMAT...]   default 5 s, all formats
#
# Skipped, with a message and exit code 0, when clang++ or its libFuzzer runtime
# (Debian package libclang-rt-14-dev) is missing. A finding is written to
# build-fuzz/findings/<format>/ and the script exits non-zero: copy the file into
# tests/fuzz/regressions/<format>/ once fixed. See docs/io.md for longer runs.
set -euo pipefail
case "${1:-}" in -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-5}
shift || true
FORMATS=("$@")
[ ${#FORMATS[@]} -gt 0 ] || FORMATS=(vtk ply stl obj nrrd raw ucd vtk-xml avs-field kvsml)
BUILD=${TSUBU_FUZZ_BUILD_DIR:-build-fuzz}

CXX=$(command -v clang++ || command -v clang++-14 || true)
if [ -z "$CXX" ]; then
  echo "tsubu fuzz: skipped (no clang++; install clang and libclang-rt-14-dev)" >&2
  exit 0
fi
if ! echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' |
    "$CXX" -x c++ -fsanitize=fuzzer - -o /tmp/tsubu_fuzz_probe.$$ 2>/dev/null; then
  echo "tsubu fuzz: skipped (clang's libFuzzer runtime is missing: install libclang-rt-14-dev)" >&2
  exit 0
fi
rm -f /tmp/tsubu_fuzz_probe.$$

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S tests/fuzz -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$CXX" \
  "${launcher[@]}" >/dev/null
cmake --build "$BUILD" -j "${TSUBU_JOBS:-2}" >/dev/null

seeds() {  # the seed files of a format
  case $1 in
    vtk) ls tests/data/io/*.vtk tests/data/io/bad/*.vtk tests/data/io/seeds/*.vtk ;;
    ply) ls tests/data/io/bad/*.ply tests/data/io/seeds/*.ply 2>/dev/null ;;
    stl) ls tests/data/io/bad/*.stl tests/data/io/seeds/*.stl 2>/dev/null ;;
    obj) ls tests/data/io/bad/*.obj tests/data/io/seeds/*.obj 2>/dev/null ;;
    nrrd) ls tests/data/io/bad/*.nrrd tests/data/io/seeds/*.nrrd 2>/dev/null ;;
    raw) ls tests/data/io/seeds/*.raw 2>/dev/null ;;
    ucd) ls tests/data/io/*.inp 2>/dev/null ;;
    avs-field) ls tests/data/io/bad/*.fld tests/data/io/seeds/*.fld 2>/dev/null ;;
    kvsml) ls tests/data/io/bad/*.kvsml tests/data/io/seeds/*.kvsml 2>/dev/null ;;
    vtk-xml) ls tests/data/io/*.vt[iuprs] tests/data/io/bad/*.vt[iuprs] 2>/dev/null ;;
  esac
}

status=0
for f in "${FORMATS[@]}"; do
  work="$BUILD/corpus/$f"
  findings="$BUILD/findings/$f"
  mkdir -p "$work" "$findings" "tests/fuzz/regressions/$f"
  seeds "$f" | while read -r s; do cp -n "$s" "$work/" 2>/dev/null || true; done
  # Saved crashers first: each must now pass.
  if ls tests/fuzz/regressions/"$f"/* >/dev/null 2>&1; then
    "$BUILD/fuzz_$f" -rss_limit_mb=2048 -malloc_limit_mb=1024 tests/fuzz/regressions/"$f"/* \
      >"$BUILD/regressions_$f.log" 2>&1 || { echo "tsubu fuzz: $f regression failed (see $BUILD/regressions_$f.log)" >&2; status=1; }
  fi
  echo "tsubu fuzz: $f for ${SECONDS_EACH}s" >&2
  if ! "$BUILD/fuzz_$f" -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=2048 \
      -malloc_limit_mb=1024 -max_len=65536 -artifact_prefix="$findings/" "$work" \
      >"$BUILD/fuzz_$f.log" 2>&1; then
    echo "tsubu fuzz: $f FOUND A PROBLEM: see $BUILD/fuzz_$f.log and $findings/" >&2
    status=1
  fi
  tail -n 1 "$BUILD/fuzz_$f.log" >&2
done
exit $status
