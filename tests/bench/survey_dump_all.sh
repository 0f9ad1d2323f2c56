#!/usr/bin/env bash
# The discovery decisions of every corpus file, for a before/after diff of a change that must not
# change them (slot order, skip reasons in order, record digests, `inspect --json`):
#
#   tests/bench/survey_dump_all.sh BUILD_DIR OUT_DIR      (then: diff -r -x '*.time' OUT_A OUT_B)
#
# Needs the targets knotmark_cli and knotmark_survey_dump built in BUILD_DIR. CORPUS overrides
# the folder of STEP files (default: the shared corpus beside the repository).
set -uo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:?usage: $0 BUILD_DIR OUT_DIR}" && pwd)
out=${2:?usage: $0 BUILD_DIR OUT_DIR}
corpus=${CORPUS:-$repo/../shared/corpus/files}
mkdir -p "$out"
for f in "$corpus"/*; do
  [[ -f $f ]] || continue
  n=$(basename "$f")
  "$build/app/knotmark" inspect "$f" --json > "$out/$n.inspect.json" 2>&1
  echo "exit $?" >> "$out/$n.inspect.json"
  "$build/tests/bench/knotmark-survey-dump" "$f" > "$out/$n.survey.txt" 2> "$out/$n.time"
  echo "exit $?" >> "$out/$n.survey.txt"
done
echo "$(ls "$out"/*.survey.txt | wc -l) files dumped to $out"
