#!/bin/sh
# Builds the manifest fuzzer with clang (-fsanitize=fuzzer,address,undefined) in its own build
# folder and runs it for N seconds on one core from a few generated seed manifests.
#   tests/app/fuzz/run_fuzz.sh [seconds=300] [build-dir=build-fuzz]
# Findings go to <build-dir>/manifest-fuzz-artifacts/.
set -eu
seconds=${1:-300}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build=${2:-$root/build-fuzz}

CXX=${CXX:-clang++} cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DKNOTMARK_BUILD_FUZZERS=ON -DKNOTMARK_BUILD_TESTS=OFF -DKNOTMARK_INSTALL=OFF -DKNOTMARK_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" --target manifest_fuzz -j1
seeds=$build/manifest-fuzz-seeds
mkdir -p "$seeds" "$build/manifest-fuzz-work" "$build/manifest-fuzz-artifacts"
printf '\357\273\277input,output,message,recipient\r\na.step,out/a.step,lot 7,ACME\r\n' >"$seeds/bom-header.csv"
printf '# comment "\n\n"a,1.step","b.step","say ""hi""\nbye","Jo\r\nSmith"\nc.step,d.step,m\n' >"$seeds/quoted.csv"
printf 'a.step,b.step,\033[2J\302\233\342\200\256,x\nC:\\p\\a.step,b"c,m\n' >"$seeds/hostile.csv"
"$build/tests/app/fuzz/manifest_fuzz" -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="$build/manifest-fuzz-artifacts/" "$build/manifest-fuzz-work" "$seeds"
