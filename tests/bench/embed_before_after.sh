#!/usr/bin/env bash
# Embed wall time, CPU time and peak memory of two knotmark binaries, with the OCCT baseline read
# in the same loop (docs/PERFORMANCE.md, "The re-read from memory and beside the check").
#
#   tests/bench/embed_before_after.sh BEFORE_KNOTMARK AFTER_KNOTMARK [BUILD_DIR] > rows.tsv
#
# Each round runs, per file: the baseline, BEFORE, AFTER (default thread policy), AFTER with
# KNOTMARK_THREADS=1 and =2, and BEFORE and AFTER with --verify-reread. Rows: file, label,
# wall s, peak KiB, user s, sys s, 1-minute load before the run, exit code. Knobs: REPEATS=3,
# CORPUS=/work/shared/corpus/files, FILES (corpus names), LOFT="24 6" (sides, sections).
set -euo pipefail
before=$1 after=$2
repo=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${3:-$repo/build}" && pwd)
corpus=${CORPUS:-/work/shared/corpus/files}
files=${FILES:-"occt__bug27693_cornetta-step.stp occt__trj6_k1-td-214.stp pyocccore__as1-oc-214.stp"}
read -r sides sections <<< "${LOFT:-24 6}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/samples/model/knotmark-sample-model" "$work/loft_${sides}x${sections}.step" --sides "$sides" --sections "$sections" > /dev/null
"$after" keygen -o "$work/k.key" > /dev/null
paths=()
for f in $files; do [[ -f $corpus/$f ]] && paths+=("$corpus/$f"); done
paths+=("$work/loft_${sides}x${sections}.step")
embed=(embed -o "$work/out.step" --key "$work/k.key" --message "bench message 16" --accept-low-redundancy)
run() {  # label command...
  local label=$1 load rc=0
  shift
  load=$(cut -d' ' -f1 /proc/loadavg)
  /usr/bin/time -f "%e %M %U %S" -o "$work/t.txt" "$@" > /dev/null 2>&1 || rc=$?
  printf '%s\t%s\t%s\t%s\t%s\n' "$name" "$label" "$(tr ' ' '\t' < "$work/t.txt")" "$load" "$rc"
}
for ((r = 0; r < ${REPEATS:-3}; ++r)); do
  for f in "${paths[@]}"; do
    name=$(basename "$f")
    run baseline "$build/tests/bench/knotmark-baseline-read" "$f"
    run before "$before" "${embed[@]}" "$f"
    run after "$after" "${embed[@]}" "$f"
    run after_threads1 env KNOTMARK_THREADS=1 "$after" "${embed[@]}" "$f"
    run after_threads2 env KNOTMARK_THREADS=2 "$after" "${embed[@]}" "$f"
    run before_verify "$before" "${embed[@]}" --verify-reread "$f"
    run after_verify "$after" "${embed[@]}" --verify-reread "$f"
  done
done
