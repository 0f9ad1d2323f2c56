#!/bin/bash
# Marks every corpus file (embed --registry) and verifies the marked copy with --original and with
# --registry; one line per file with both exit codes and the face counts (identical,
# reparameterized, modified, missing, added). The measurement of docs/brep.md, "Face prints".
# With ATTACKS="round10 round8 similarity" (ids of knotmark-robustness attacks), each attacked
# copy of the marked file is verified with --original too: one more line per attack.
#   [ATTACKS=...] tests/app/verify_corpus_faces.sh [BUILD_DIR] [CORPUS_DIR] > results.txt
set -u
build=${1:-build}
corpus=${2:-../shared/corpus/files}
knotmark=$(realpath "$build/app/knotmark")
robustness=$(realpath "$build/tests/robustness/knotmark-robustness")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$knotmark" keygen -o "$work/k.key" > /dev/null
counts() {
  python3 -c "import json,sys; f=json.load(open(sys.argv[1]))['faces']; print(f['identical'],f['reparameterized'],f['modified'],f['missing'],f['added'])" "$1" 2>/dev/null
}
primitives() {
  python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['primitives']; print(p['modified'],p['missing'],p['added'])" "$1" 2>/dev/null
}
for f in "$corpus"/*; do
  b=$(basename "$f")
  if ! "$knotmark" embed "$f" -o "$work/m.step" --key "$work/k.key" --message corpus --registry "$work/r.db" \
       > /dev/null 2> "$work/err"; then
    echo "$b not marked: $(head -c 120 "$work/err" | tr '\n' ' ')"
    continue
  fi
  "$knotmark" verify "$work/m.step" --original "$f" --key "$work/k.key" --json > "$work/o.json"; o=$?
  "$knotmark" verify "$work/m.step" --registry "$work/r.db" --key "$work/k.key" --json > "$work/r.json"; r=$?
  echo "$b original=$o registry=$r faces(i r m mi a): $(counts "$work/o.json") | $(counts "$work/r.json")"
  for a in ${ATTACKS:-}; do
    if ! "$robustness" attack "$a" "$work/m.step" "$f" "$work/a.step" > /dev/null 2>&1; then
      echo "  $a: attack failed"
      continue
    fi
    "$knotmark" verify "$work/a.step" --original "$f" --key "$work/k.key" --json > "$work/a.json"; v=$?
    echo "  $a original=$v faces(i r m mi a): $(counts "$work/a.json") primitives(m mi a): $(primitives "$work/a.json")"
    rm -f "$work/a.step"
  done
  rm -f "$work/m.step"
done
