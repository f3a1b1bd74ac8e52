#!/usr/bin/env bash
# launch_scripts/paper_table.sh end to end on a tiny data set (aben-sim --images 12), the tiny
# preset for 2 epochs and 2 seeds, with real training and evaluation (no fakes):
#   1. without BERT_EMBEDDINGS it makes them with aben-subword-vectors: over a WordNet folder that
#      does not exist it fails at once, naming the folder; over a tiny one it makes them once;
#   2. a first run is SIGKILLed (its whole process group) once one run has finished and the next
#      one has a last.ckpt;
#   3. the second run skips the finished runs, resumes the rest and writes the table: 5 rows x 2
#      seeds, p-values for every row but ABEN (TF);
#   4. re-scoring a run's predictions with aben-eval against test_references.jsonl gives its
#      recorded scores; a third run has nothing left to do; ONLY selects rows.
# Environment: ABEN_SOURCE_DIR, ABEN_BIN_DIR (set by ctest), ABEN_SHARED_DIR (the BERT vocab),
# KEEP=1 keeps the work folder.
set -euo pipefail
SRC="${ABEN_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
BIN="${ABEN_BIN_DIR:-$SRC/build/bin}"
SHARED="${ABEN_SHARED_DIR:-$SRC/../shared}"
VOCAB="$SHARED/bert/vocab-bert-base-uncased.txt"
for tool in aben-train aben-sim aben-eval aben-paper-table; do
  [ -x "$BIN/$tool" ] || { echo "paper_table_script_test: $BIN/$tool is missing (build first)" >&2; exit 1; }
done
[ -f "$VOCAB" ] || { echo "paper_table_script_test: $VOCAB is missing" >&2; exit 1; }
WORK="$(mktemp -d "${TMPDIR:-/tmp}/aben-paper-table-test.XXXXXX")"
FAILED=0
PGID=""
# shellcheck disable=SC2317  # run by the EXIT trap
finish() {
  [ -z "$PGID" ] || kill -KILL -- "-$PGID" 2>/dev/null || true
  if [ "$FAILED" = 0 ] && [ "${KEEP:-0}" != 1 ]; then rm -rf "$WORK"; else echo "paper_table_script_test: work folder kept: $WORK"; fi
}
trap finish EXIT
fail() { echo "paper_table_script_test: FAIL: $*" >&2; FAILED=1; exit 1; }
pass() { echo "paper_table_script_test: ok: $*"; }

"$BIN/aben-sim" --out "$WORK/data" --images 12 >"$WORK/sim.log" 2>&1
# A tiny WordNet (its data file format) for the subword vectors of the BBSE rows.
mkdir -p "$WORK/wordnet"
printf '%s\n' '03147509 06 n 01 cup 0 000 | a small open container; "a red cup on the table"' \
  '04379964 06 n 01 table 0 000 | furniture with a flat top' >"$WORK/wordnet/data.noun"
printf '%s\n' '01835496 38 v 01 bring 0 000 01 + 01 00 | take something to a place' >"$WORK/wordnet/data.verb"
printf '%s\n' '00373046 31 a 01 red 0 000 | of the colour of blood' >"$WORK/wordnet/data.adj"
printf '%s\n' '00001740 02 r 01 left 0 000 | to the left side' >"$WORK/wordnet/data.adv"

ABEN_BUILD="$(dirname "$BIN")"
export ABEN_SKIP_BUILD=1 ABEN_BUILD DATA="$WORK/data" DATA_NAME="tiny" SEEDS="1 2" \
  PRESET=tiny EPOCHS=2 BEAM=1 TRAIN_ARGS="--max-val-samples 2 --val-beam 1 --batch-size 64" BERT_VOCAB="$VOCAB" \
  RESULTS="$WORK/results" RUNS="$WORK/runs" TABLE_JSON="$WORK/table.json" TABLE_MD="$WORK/table.md"
script="$SRC/launch_scripts/paper_table.sh"

# 1. The vectors are made by aben-subword-vectors; a bad WordNet folder is named at once.
unset BERT_EMBEDDINGS
if SUBWORD_ARGS="--wordnet $WORK/no-wordnet" bash "$script" >"$WORK/missing.out" 2>&1; then
  fail "ran without subword vectors"
fi
grep -q "no-wordnet" "$WORK/missing.out" || fail "the missing WordNet folder is not named: $(cat "$WORK/missing.out")"
[ ! -e "$WORK/results/aben-wo-bbse/seed1/scores.json" ] || fail "trained before the vectors were there"
pass "a bad WordNet folder for the subword vectors is named before any training"
export SUBWORD_ARGS="--wordnet $WORK/wordnet --dim 8 --epochs 1"

# 2. Killed mid-way: after the first run (VSE seed 1), while Multi-ABN seed 1 trains.
setsid bash "$script" >"$WORK/first.out" 2>&1 &
PGID=$!
for _ in $(seq 1200); do
  [ -f "$WORK/results/vse/seed1/scores.json" ] && [ -f "$WORK/runs/multi-abn/seed1/last.ckpt" ] && break
  kill -0 "$PGID" 2>/dev/null || break
  sleep 0.05
done
kill -KILL -- "-$PGID" 2>/dev/null || fail "the first run ended before it could be killed: $(tail -5 "$WORK/first.out")"
wait "$PGID" 2>/dev/null || true
# Every process of the group gone (one in an fsync dies when it returns), so the lock is free.
for _ in $(seq 200); do kill -0 -- "-$PGID" 2>/dev/null || break; sleep 0.05; done
PGID=""
[ -f "$WORK/results/vse/seed1/scores.json" ] || fail "no finished run before the kill: $(cat "$WORK/first.out")"
[ ! -f "$WORK/table.json" ] || fail "the table was written by the killed run"
grep -q "\[1/10\] VSE seed 1: training (elapsed" "$WORK/first.out" || fail "no progress line: $(cat "$WORK/first.out")"
grep -q "model vse" "$WORK/runs/vse/seed1/train.log" || fail "the VSE row did not train the vse model"
pass "killed mid-way after a finished run"

# 3. Resumed: finished runs skipped, the rest done, the table written.
bash "$script" >"$WORK/second.out" 2>&1 || fail "the resumed run failed: $(tail -20 "$WORK/second.out")"
finished=$(sed -n 's/^paper_table.sh: \([0-9]*\) of 10 runs finished.*/\1/p' "$WORK/second.out")
{ [ -n "$finished" ] && [ "$finished" -ge 1 ]; } || fail "the resumed run did not skip the finished runs: $(head -5 "$WORK/second.out")"
grep -q "\[1/10\]" "$WORK/second.out" && fail "the resumed run redid run 1"
grep -q "ETA" "$WORK/second.out" || fail "no ETA"
{ [ -f "$WORK/table.json" ] && [ -f "$WORK/table.md" ]; } || fail "no table written"
grep -q "| ABEN (TF) | 2 |" "$WORK/second.out" || fail "the table is not printed: $(tail -20 "$WORK/second.out")"
pass "resumed ($finished of 10 runs skipped) and wrote the table"
grep -q "making the WordNet subword vectors" "$WORK/first.out" || fail "the first run made no subword vectors"
grep -q "making the WordNet subword vectors" "$WORK/second.out" && fail "the resumed run made the vectors again"
compgen -G "$WORK/runs/wordnet_subwords-*.npy" >/dev/null || fail "no subword vectors in RUNS: $(ls "$WORK/runs")"
pass "the subword vectors were made once, by aben-subword-vectors"

# The table's shape, by grep on the pretty-printed JSON (jq may be missing; the library's
# tests check the values).
json="$(cat "$WORK/table.json")"
for name in '"ABEN (TF)"' '"ABEN (SS)"' '"ABEN w/o BBSE"' '"VSE"' '"Multi-ABN"'; do
  grep -q "\"name\": $name" <<<"$json" || fail "row $name missing"
done
[ "$(grep -c '"predictions": "[^"]*/seed[0-9]*/predictions.jsonl"' <<<"$json")" = 10 ] || fail "not 10 runs in the JSON"
[ "$(grep -c '"p_vs_aben_tf": ' <<<"$json")" = 4 ] || fail "p_vs_aben_tf is not in exactly 4 rows"
grep -q '"note": "no finished runs"' <<<"$json" && fail "a row has no runs"
grep -q '"meteor": "1.5"' <<<"$json" || fail "the METEOR setting is not named"
grep -q '"predictions": "[^"]*aben-tf/seed2/predictions.jsonl"' <<<"$json" || fail "no predictions path of aben-tf seed 2"
grep -q '"name": "Most frequent training sentence"' <<<"$json" || fail "no trivial baseline in the JSON"
grep -q '"candidate": "[a-z]' <<<"$json" || fail "the trivial baseline has no sentence"
grep -q "| Most frequent training sentence" "$WORK/table.md" || fail "no trivial baseline in the markdown"
pass "the JSON has 5 rows x 2 seeds, p-values for every row but ABEN (TF), the trivial baseline"

# 4. Re-scoring gives the recorded scores; nothing is left to do.
head -1 "$WORK/results/aben-tf/seed2/predictions.jsonl" | grep -q '^{"id":"[^"]*","candidate":"[^"]*"}$' ||
  fail "predictions.jsonl is not {id, candidate}: $(head -1 "$WORK/results/aben-tf/seed2/predictions.jsonl")"
"$BIN/aben-eval" -p "$WORK/results/aben-tf/seed2/predictions.jsonl" -r "$WORK/results/test_references.jsonl" \
  --data "$WORK/data" --format json --quiet >"$WORK/rescored.json"
for metric in Bleu_1 Bleu_4 ROUGE_L METEOR CIDEr; do
  a=$(sed -n "s/.*\"$metric\": *\([-0-9.e+]*\).*/\1/p" "$WORK/rescored.json" | head -1)
  b=$(sed -n "s/^ *\"$metric\": *\([-0-9.e+]*\),*$/\1/p" "$WORK/results/aben-tf/seed2/scores.json" | head -1)
  { [ -n "$a" ] && [ -n "$b" ]; } || fail "$metric missing (rescored: $(cat "$WORK/rescored.json"))"
  awk -v a="$a" -v b="$b" 'BEGIN{d=a-b; if (d<0) d=-d; exit !(d<=1e-6)}' || fail "$metric: rescored $a, recorded $b"
done
pass "aben-eval re-scores a run to its recorded scores"
bash "$script" >"$WORK/third.out" 2>&1 || fail "the third run failed"
grep -q "10 of 10 runs finished, 0 to do" "$WORK/third.out" || fail "the third run had work: $(head -5 "$WORK/third.out")"
pass "a finished table is not redone"
ONLY=aben-wo-bbse BERT_EMBEDDINGS="" bash "$script" >"$WORK/only.out" 2>&1 || fail "ONLY=aben-wo-bbse needed the BERT files"
grep -q "2 of 2 runs finished, 0 to do" "$WORK/only.out" || fail "ONLY did not select one row: $(head -5 "$WORK/only.out")"
if ONLY=nope bash "$script" >"$WORK/nope.out" 2>&1; then fail "ONLY=nope ran"; fi
grep -q 'ONLY: no row folder "nope"' "$WORK/nope.out" || fail "ONLY=nope: $(cat "$WORK/nope.out")"
pass "ONLY selects rows; the BERT files are needed only by the BBSE rows"
