#!/bin/sh
# Builds the libFuzzer targets with clang (-fsanitize=fuzzer,address,undefined) in their own build
# folder and runs each for N seconds on one core from a generated seed corpus.
#   tests/step/fuzz/run_fuzz.sh [seconds-per-target=600] [build-dir=build-fuzz] [target...]
# Targets default to all of them (the list below; a new target is one more name here and one
# knotmark_fuzzer call in CMakeLists.txt). The seed corpus is generated into the build folder (and
# cut at run time from ../shared/corpus/files if present); each target grows its own copy in
# <build-dir>/fuzz-work/<target>; findings go to <build-dir>/fuzz-artifacts/<target>-*.
set -eu
seconds=${1:-600}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build=${2:-$root/build-fuzz}
[ $# -gt 2 ] && shift 2 || set --
targets=${*:-"step_fuzz input_check_fuzz"}
corpus_dir=$root/../shared/corpus/files

CXX=${CXX:-clang++} cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DKNOTMARK_BUILD_FUZZERS=ON -DKNOTMARK_BUILD_TESTS=OFF -DKNOTMARK_INSTALL=OFF -DKNOTMARK_BUILD_BENCHMARKS=OFF >/dev/null
# shellcheck disable=SC2086
cmake --build "$build" --target $targets -j "${FUZZ_BUILD_JOBS:-1}"
mkdir -p "$build/fuzz-seeds" "$build/fuzz-artifacts"
python3 "$here/make_seeds.py" "$build/fuzz-seeds" "$corpus_dir"
for target in $targets; do
  mkdir -p "$build/fuzz-work/$target"
  echo "== $target: $seconds s"
  "$build/tests/step/fuzz/$target" -max_total_time="$seconds" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$build/fuzz-artifacts/$target-" "$build/fuzz-work/$target" "$build/fuzz-seeds"
done
