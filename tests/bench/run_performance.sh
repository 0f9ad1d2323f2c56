#!/usr/bin/env bash
# Measures knotmark's whole-process cost against an OCCT read-only baseline and writes
# docs/PERFORMANCE.md (tables, method, machine, date).
#
#   tests/bench/run_performance.sh [BUILD_DIR]        (default build-bench, Release)
#
# Needs the targets knotmark_cli, knotmark_sample_model and knotmark_baseline_read built in
# BUILD_DIR, /usr/bin/time (Debian package `time`) and python3. Environment knobs:
#   REPEATS=3            runs per measurement; the median is reported (the machine is shared)
#   CORPUS=/work/shared/corpus/files   real STEP files (skipped when absent)
#   CORPUS_MAX_BYTES=0   skip corpus files larger than this (0: no limit)
#   GENERATED="12x3 24x6 48x12 48x12x4 48x12x20"  sample models, SIDESxSECTIONS[xCOPIES] (bigger
#                        lofts; COPIES ducts side by side in one file: 48x12x20 is 52 MB)
#   BATCH_FILES=8        generated files in the batch throughput folder
#   OUT=docs/PERFORMANCE.md
set -euo pipefail

repo=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$repo/build-bench}" && pwd)
repeats=${REPEATS:-3}
corpus=${CORPUS:-$repo/../shared/corpus/files}
corpus_max=${CORPUS_MAX_BYTES:-0}
generated=${GENERATED:-"12x3 24x6 48x12 48x12x4 48x12x20"}
batch_files=${BATCH_FILES:-8}
out=${OUT:-$repo/docs/PERFORMANCE.md}

knotmark=$build/app/knotmark
baseline=$build/tests/bench/knotmark-baseline-read
sample=$build/samples/model/knotmark-sample-model
for exe in "$knotmark" "$baseline" "$sample" /usr/bin/time; do
  [[ -x $exe ]] || { echo "missing $exe (build it, or apt-get install time)" >&2; exit 1; }
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
raw=${RAW_DIR:-}  # when set, the raw TSV tables are copied there at the end
message="bench message 16"  # 16 bytes, the issue's message size
"$knotmark" keygen -o "$work/owner.key" > /dev/null
loads=$work/loads.txt
: > "$loads"

# run_timed OUT_PREFIX CMD...: runs CMD $repeats times under /usr/bin/time; writes the medians of
# wall time (s) and peak RSS (KiB) to stdout as "TIME RSS", or "fail RC" when a run failed.
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
run_timed() {
  local times=() rss=() i rc
  for ((i = 0; i < repeats; ++i)); do
    cut -d' ' -f1 /proc/loadavg >> "$loads"
    [[ -n ${BEFORE_EACH:-} ]] && eval "$BEFORE_EACH"
    rc=0
    /usr/bin/time -f "%e %M" -o "$work/time.txt" "$@" > /dev/null 2> "$work/stderr.txt" || rc=$?
    read -r t m < <(tail -n 1 "$work/time.txt")
    echo "$rc" > "$work/last_rc"
    if ((rc != 0)) && [[ -z ${ALLOW_FAIL:-} ]]; then echo "fail$rc $m $t"; return 0; fi
    times+=("$t"); rss+=("$m")
  done
  echo "$(printf '%s\n' "${times[@]}" | median) $(printf '%s\n' "${rss[@]}" | median)"
}

# measure_file KIND NAME FILE: one table row (tab separated) into $work/rows.tsv.
measure_file() {
  local kind=$1 name=$2 file=$3 info slots any bytes
  info=$("$knotmark" inspect "$file" --json 2> /dev/null) || { echo "skip $name: inspect failed" >&2; return 0; }
  read -r slots any < <(python3 -c 'import json,sys; d=json.load(sys.stdin); s=d["slots"];
print(s["surface_directions"] + s["curves"], d["capacity"]["max_payload_any_redundancy"])' <<< "$info")
  bytes=$(stat -L -c %s "$file")
  if ((any < ${#message})); then
    echo "skip $name: capacity $any bytes" >&2
    printf '%s\t%s\t%s\t%s\tno capacity\n' "$kind" "$name" "$bytes" "$slots" >> "$work/skipped.tsv"
    return 0
  fi
  echo "measure $name ($bytes bytes, $slots slots)" >&2
  local marked=$work/marked.step db=$work/marks.db
  local base embed extract_orig extract_reg
  base=$(run_timed "$baseline" "$file")
  # Each embed starts from an empty registry, so every run does the same work.
  embed=$(BEFORE_EACH="rm -f '$db' '$marked'" run_timed "$knotmark" embed "$file" -o "$marked" \
          --key "$work/owner.key" --message "$message" --recipient bench --registry "$db" --accept-low-redundancy)
  if [[ $embed == fail* ]]; then
    echo "  embed failed: $(tail -n 2 "$work/stderr.txt" | tr '\n' ' ')" >&2
    read -r rc _ t <<< "$embed"
    printf '%s\t%s\t%s\t%s\tembed exit %s after %s s, baseline %s s\n' "$kind" "$name" "$bytes" "$slots" \
      "${rc#fail}" "$t" "${base%% *}" >> "$work/skipped.tsv"
    return 0
  fi
  extract_orig=$(run_timed "$knotmark" extract "$marked" --original "$file" --key "$work/owner.key")
  extract_reg=$(run_timed "$knotmark" extract "$marked" --registry "$db" --key "$work/owner.key")
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$kind" "$name" "$bytes" "$slots" \
    "$base" "$embed" "$extract_orig" "$extract_reg" | tr ' ' '\t' >> "$work/rows.tsv"
  echo "$kind $name: base $base, embed $embed, extract --original $extract_orig, --registry $extract_reg" >&2
}

: > "$work/rows.tsv"; : > "$work/skipped.tsv"; : > "$work/batch.tsv"
started=$(date -u '+%Y-%m-%d %H:%M UTC')

if [[ -d $corpus ]]; then
  for f in "$corpus"/*; do
    [[ -f $f ]] || continue
    if ((corpus_max > 0)) && (($(stat -L -c %s "$f") > corpus_max)); then continue; fi
    measure_file corpus "$(basename "$f")" "$f"
  done
else
  echo "no corpus at $corpus: generated models only" >&2
fi

mkdir -p "$work/gen"
for g in $generated; do
  IFS=x read -r sides sections copies <<< "$g"
  model=$work/gen/loft_$g.step
  "$sample" "$model" --sides "$sides" --sections "$sections" --copies "${copies:-1}" > /dev/null 2>&1 ||
    { echo "cannot generate $g" >&2; continue; }
  measure_file generated "loft_$g" "$model"
done

# Batch throughput: the same folder of generated models with -j 1 and -j 2 (fresh output each run).
if ((batch_files > 0)); then
  mkdir -p "$work/batch_in"
  for ((i = 0; i < batch_files; ++i)); do
    "$sample" "$work/batch_in/part_$i.step" --sides $((12 + 2 * i)) --sections 4 > /dev/null 2>&1
  done
  batch_bytes=$(du -cb "$work"/batch_in/*.step | tail -n 1 | cut -f1)
  for jobs in 1 2; do
    # batch exits with its worst file's code; the time counts either way (the exit code is shown).
    r=$(ALLOW_FAIL=1 BEFORE_EACH="rm -rf '$work/batch_out'" run_timed "$knotmark" batch "$work/batch_in" \
        --output-dir "$work/batch_out" --message "$message" -j "$jobs" --key "$work/owner.key" --accept-low-redundancy)
    printf '%s\t%s\t%s\t%s\t%s\n' "$jobs" "$batch_files" "$batch_bytes" "$r" "$(cat "$work/last_rc")" | tr ' ' '\t' >> "$work/batch.tsv"
  done
fi
finished=$(date -u '+%Y-%m-%d %H:%M UTC')

machine="$(lscpu | sed -n 's/^Model name: *//p' | head -n 1), $(nproc) cores, $(free -g | awk '/^Mem:/ { print $2 }') GiB RAM"
commit=$(git -C "$repo" rev-parse --short HEAD 2> /dev/null || echo unknown)
load_summary=$(sort -g "$loads" | awk '{ v[NR] = $1 } END { printf "min %s, median %s, max %s (%d samples)", v[1], v[int((NR + 1) / 2)], v[NR], NR }')

python3 "$repo/tests/bench/performance_tables.py" "$work" "$out" "$started" "$finished" "$machine" "$commit" "$repeats" "$load_summary" "$repo/tests/bench/PERFORMANCE.tail.md"
if [[ -n $raw ]]; then mkdir -p "$raw" && cp "$work"/*.tsv "$loads" "$raw"/; fi
echo "wrote $out" >&2
