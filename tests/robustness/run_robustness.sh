#!/usr/bin/env bash
# The whole robustness table (issue 7): every corpus file with room for a 16-byte message at the
# default robustness (knotmark inspect --json: capacity.max_payload_bytes >= 16), all attacks,
# two files at a time (one process per file), then docs/ROBUSTNESS.md.
#   tests/robustness/run_robustness.sh [BUILD_DIR] [MAX_BYTES]
# BUILD_DIR defaults to build/; MAX_BYTES (default 1500000) leaves out larger files, and the
# driver drops any file whose embed takes longer than MAX_EMBED seconds (environment, default 30),
# to keep the run short on 2 cores; MIN_BYTES (environment, default 0) leaves out the files up to
# that size. WORK (environment) keeps the per-file result files in that
# folder instead of a temporary one, so that an interrupted run can still be reported:
#   build/tests/robustness/knotmark-robustness report --out docs/ROBUSTNESS.md \
#     --analysis tests/robustness/analysis.md "$WORK"/result-*.tsv
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build}"
max_bytes="${2:-1500000}"
corpus="$root/../shared/corpus/files"
cli="$build/app/knotmark"
driver="$build/tests/robustness/knotmark-robustness"
max_embed="${MAX_EMBED:-30}"
min_bytes="${MIN_BYTES:-0}"   # environment: leave out the smaller files too (a run in two parts)
if [ -n "${WORK:-}" ]; then
  work="$WORK"
  mkdir -p "$work"
  rm -f "$work"/result-*.tsv
else
  work="$(mktemp -d "${TMPDIR:-/tmp}/knotmark-robustness.XXXXXX")"
  trap 'rm -rf "$work"' EXIT
fi
[ -x "$cli" ] && [ -x "$driver" ] || { echo "build knotmark_cli and knotmark_robustness in $build first" >&2; exit 1; }
[ -d "$corpus" ] || { echo "no corpus at $corpus" >&2; exit 1; }

eligible=()
while IFS= read -r file; do
  size="$(stat -c %s "$file")"
  [ "$size" -le "$max_bytes" ] && [ "$size" -gt "$min_bytes" ] || continue
  payload="$("$cli" inspect "$file" --json 2>/dev/null | python3 -c 'import json,sys; print(json.load(sys.stdin)["capacity"]["max_payload_bytes"])' 2>/dev/null || echo 0)"
  [ "$payload" -ge 16 ] && eligible+=("$file")
done < <(find "$corpus" -maxdepth 1 -type f | sort)
echo "eligible: ${#eligible[@]} files" >&2
[ "${#eligible[@]}" -ge 2 ] || { echo "need at least two eligible files" >&2; exit 1; }

# Each file is also read against the next file's cover (the "another cover" control).
jobs="$work/jobs"
: > "$jobs"
for i in "${!eligible[@]}"; do
  other="${eligible[$(( (i + 1) % ${#eligible[@]} ))]}"
  printf '%s\t%s\t%s\n' "${eligible[$i]}" "$other" "$work/result-$i.tsv" >> "$jobs"
done
start=$(date +%s)
while IFS=$'\t' read -r file other out; do
  printf '%s\0%s\0%s\0' "$file" "$other" "$out"
done < "$jobs" | xargs -0 -n 3 -P 2 sh -c '"$0" run "$2" --other "$3" --out "$4" --work "$(dirname "$4")/w-$$" --max-embed "$1"' "$driver" "$max_embed"
elapsed=$(( $(date +%s) - start ))
results="$build/robustness-results.tsv"   # raw outcomes, one line per cover and attack
cat "$work"/result-*.tsv > "$results"
"$driver" report --out "$root/docs/ROBUSTNESS.md" --analysis "$root/tests/robustness/analysis.md" \
  --command "MAX_EMBED=$max_embed tests/robustness/run_robustness.sh $(basename "$build") $max_bytes  (${elapsed} s wall, 2 processes)" \
  "$results"
echo "wrote $root/docs/ROBUSTNESS.md (${elapsed} s)" >&2
