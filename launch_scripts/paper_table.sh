#!/usr/bin/env bash
# The paper's table (issue #16), one command: trains and evaluates every row with seeds 1..5 on the
# default data set, scores the test split, and writes docs/paper_table.json and docs/paper_table.md
# (aben-paper-table, common/stats/paper_table.hpp: mean, sample std, Welch's two-sided t-test
# against ABEN (TF)).
#   BERT_VOCAB=/path/to/bert-base-uncased/vocab.txt bash launch_scripts/paper_table.sh
#
# Every row uses the `table` preset (the cpu preset's sizes, the paper's recipe: cross-entropy
# only, the epoch of the best validation METEOR, no self-critical phase; docs/architecture.md).
#   ABEN (TF)       --schedule tf --embedding bert (BERT_VOCAB, and BERT_EMBEDDINGS: the
#                   WordNet-pretrained subword vectors of BERT_VOCAB's tokens, made once by
#                   aben-subword-vectors when not given)
#   ABEN (SS)       --schedule ss --embedding bert
#   ABEN w/o BBSE   --schedule tf --embedding word-skipgram
#   Multi-ABN       --model multi-abn --schedule tf --embedding word-skipgram (word tokens)
#   VSE             --model vse --schedule tf --embedding word-skipgram
#
# The table also scores the trivial baseline every row must beat, results/paper_table/most-frequent
# (the training split's most frequent reference for every test sample, scored by aben-eval).
# One run is results/paper_table/<row>/seed<k>/{predictions.jsonl,scores.json} (committed) and
# runs/paper_table/<row>/seed<k>/ (checkpoints, logs; not committed). It is resumable: a run whose
# scores.json exists is skipped; a killed training continues from its last.ckpt (aben-train
# --resume); every file is written to a temporary name and renamed, so a SIGKILL at any moment
# leaves either the old state or the new. The test split's references go to
# results/paper_table/test_references.jsonl, so that any run can be re-scored with
#   aben-eval -p results/paper_table/<row>/seed<k>/predictions.jsonl \
#             -r results/paper_table/test_references.jsonl [--data data/sim]   # --data: Referential
#
# Environment (all optional except BERT_VOCAB, which the BBSE rows need):
#   BERT_VOCAB       the WordPiece vocab.txt of the BBSE rows
#   BERT_EMBEDDINGS  its (V, E') vectors (.npy or word2vec text); default: made by
#                    aben-subword-vectors into RUNS/wordnet_subwords-<vocab's sha256>.npy (2-4 min)
#   SUBWORD_ARGS=    more aben-subword-vectors options (e.g. "--wordnet DIR --epochs 5")
#   DATA=data/sim (made with aben-sim's defaults when missing)  BACKBONE=models/backbone.ckpt
#   ONLY= (row folders to run, e.g. "aben-wo-bbse"; default all; the table covers every run found)
#   SEEDS="1 2 3 4 5"  PRESET=table  EPOCHS= (the preset's)  BEAM=3 (test decode)
#   TRAIN_ARGS= (more aben-train options for every run, e.g. "--max-val-samples 50")
#   RESULTS=results/paper_table  RUNS=runs/paper_table
#   TABLE_JSON=docs/paper_table.json  TABLE_MD=docs/paper_table.md  DATA_NAME=(DATA as given)
#   ABEN_SKIP_BUILD=1: use the programs as built
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
if [ "${ABEN_SKIP_BUILD:-0}" != "1" ]; then
  aben_install_packages
  aben_build
fi
DATA="${DATA:-$ABEN_WORK/data/sim}"
DATA_NAME="${DATA_NAME:-${DATA#"$ABEN_WORK"/}}"
BACKBONE="${BACKBONE:-$ABEN_ROOT/models/backbone.ckpt}"
SEEDS="${SEEDS:-1 2 3 4 5}"
PRESET="${PRESET:-table}"
EPOCHS="${EPOCHS:-}"
BEAM="${BEAM:-3}"
TRAIN_ARGS="${TRAIN_ARGS:-}"
RESULTS="${RESULTS:-$ABEN_WORK/results/paper_table}"
RUNS="${RUNS:-$ABEN_WORK/runs/paper_table}"
TABLE_JSON="${TABLE_JSON:-$ABEN_WORK/docs/paper_table.json}"
TABLE_MD="${TABLE_MD:-$ABEN_WORK/docs/paper_table.md}"
say() { echo "paper_table.sh: $*"; }
fail() { echo "paper_table.sh: $*" >&2; exit 1; }

for tool in aben-train aben-sim aben-eval aben-paper-table; do
  [ -x "$ABEN_BIN/$tool" ] || fail "$ABEN_BIN/$tool is missing (build first)"
done
[ -f "$BACKBONE" ] || fail "backbone $BACKBONE not found (set BACKBONE=...)"

# The rows: folder, name, aben-train options.
ROWS=(vse multi-abn aben-wo-bbse aben-ss aben-tf)
declare -A NAME=([vse]="VSE" [multi-abn]="Multi-ABN" [aben-wo-bbse]="ABEN w/o BBSE" [aben-ss]="ABEN (SS)"
                 [aben-tf]="ABEN (TF)")
declare -A ARGS=(
  [vse]="--model vse --schedule tf --embedding word-skipgram"
  [multi-abn]="--model multi-abn --schedule tf --embedding word-skipgram"
  [aben-wo-bbse]="--schedule tf --embedding word-skipgram"
  [aben-ss]="--schedule ss --embedding bert"
  [aben-tf]="--schedule tf --embedding bert"
)

# ONLY: the row folders to run (default: every row that exists).
selected=()
for row in ${ONLY:-${ROWS[*]}}; do
  [ -n "${NAME[$row]:-}" ] || fail "ONLY: no row folder \"$row\" (expected: ${ROWS[*]})"
  selected+=("$row")
done
if [[ " ${selected[*]} " == *" aben-ss "* || " ${selected[*]} " == *" aben-tf "* ]]; then
  [ -n "${BERT_VOCAB:-}" ] ||
    fail "BERT_VOCAB is not set: the ABEN (TF) and ABEN (SS) rows need a BERT WordPiece vocab.txt (bert-base-uncased), e.g. BERT_VOCAB=../shared/bert/vocab-bert-base-uncased.txt"
  [ -f "$BERT_VOCAB" ] || fail "BERT_VOCAB=$BERT_VOCAB is not a file"
  [ -z "${BERT_EMBEDDINGS:-}" ] || [ -f "$BERT_EMBEDDINGS" ] || fail "BERT_EMBEDDINGS=$BERT_EMBEDDINGS is not a file"
  [ -n "${BERT_EMBEDDINGS:-}" ] || [ -x "$ABEN_BIN/aben-subword-vectors" ] ||
    fail "BERT_EMBEDDINGS is not set and $ABEN_BIN/aben-subword-vectors, which would make them, is missing"
fi

if [ ! -f "$DATA/annotations.json" ]; then
  say "making the default data set in $DATA"
  "$ABEN_BIN/aben-sim" --out "$DATA"
fi
mkdir -p "$RESULTS" "$RUNS"
# One table at a time: the lock is held by this script and every program it starts, so a second
# call while a killed script's aben-train still runs refuses instead of training beside it.
exec 9>"$RUNS/.lock"
flock -n 9 || fail "another paper_table.sh (or an aben-train it started) is still running on $RUNS"

# The BBSE rows' subword vectors, made once per vocabulary (renamed into place when complete).
if [[ " ${selected[*]} " == *" aben-ss "* || " ${selected[*]} " == *" aben-tf "* ]] && [ -z "${BERT_EMBEDDINGS:-}" ]; then
  BERT_EMBEDDINGS="$RUNS/wordnet_subwords-$(sha256sum "$BERT_VOCAB" | cut -c1-12).npy"
  if [ ! -f "$BERT_EMBEDDINGS" ]; then
    say "making the WordNet subword vectors of $BERT_VOCAB (aben-subword-vectors, a few minutes)"
    # shellcheck disable=SC2086  # SUBWORD_ARGS is a list of options
    "$ABEN_BIN/aben-subword-vectors" --vocab "$BERT_VOCAB" --out "$BERT_EMBEDDINGS.part.npy" ${SUBWORD_ARGS:-} ||
      fail "aben-subword-vectors failed (above); set BERT_EMBEDDINGS or SUBWORD_ARGS"
    mv "$BERT_EMBEDDINGS.part.npy" "$BERT_EMBEDDINGS"
  fi
  say "subword vectors: $BERT_EMBEDDINGS"
fi

# The runs to make, seed by seed (a partial table has every row's first seeds).
todo=()
total=0
for seed in $SEEDS; do
  for row in "${selected[@]}"; do
    total=$((total + 1))
    [ -f "$RESULTS/$row/seed$seed/scores.json" ] || todo+=("$row:$seed")
  done
done
say "$((total - ${#todo[@]})) of $total runs finished, ${#todo[@]} to do (data $DATA, preset $PRESET, seeds $SEEDS)"

hms() { printf '%dh%02dm%02ds' $(($1 / 3600)) $(($1 % 3600 / 60)) $(($1 % 60)); }
# The ETA: the mean wall time of the runs made whole so far (runs/.../seconds, also those of
# earlier sessions) times the runs left.
eta() {
  local f n=0 sum=0
  for f in "$RUNS"/*/seed*/seconds; do
    [ -f "$f" ] || continue
    n=$((n + 1))
    sum=$((sum + $(cat "$f")))
  done
  if [ "$n" -eq 0 ]; then echo "unknown"; else hms $((sum * $1 / n)); fi
}
start=$SECONDS
done_here=0
index=$((total - ${#todo[@]}))
for item in "${todo[@]}"; do
  row="${item%%:*}"
  seed="${item##*:}"
  index=$((index + 1))
  run="$RUNS/$row/seed$seed"
  out="$RESULTS/$row/seed$seed"
  mkdir -p "$run" "$out"
  # shellcheck disable=SC2206
  train=(--data "$DATA" --backbone "$BACKBONE" --out "$run" --preset "$PRESET" --seed "$seed" --no-progress
         ${ARGS[$row]} $TRAIN_ARGS)
  [ -z "$EPOCHS" ] || train+=(--epochs "$EPOCHS")
  [[ " ${ARGS[$row]} " == *" bert "* ]] && train+=(--bert-vocab "$BERT_VOCAB" --bert-embeddings "$BERT_EMBEDDINGS")
  run_start=$SECONDS
  if [ -f "$run/train.done" ]; then
    what="evaluating"
  elif [ -f "$run/last.ckpt" ]; then
    what="resuming the training"
    train+=(--resume "$run/last.ckpt")
  else
    what="training"
  fi
  say "[$index/$total] ${NAME[$row]} seed $seed: $what (elapsed $(hms $((SECONDS - start))), ETA $(eta $((${#todo[@]} - done_here))); log $run/train.log)"
  if [ ! -f "$run/train.done" ]; then
    # The whole log to train.log; one line per epoch here.
    status=0
    "$ABEN_BIN/aben-train" "${train[@]}" 2>&1 | tee -a "$run/train.log" |
      sed -nu 's/.* \(epoch [0-9]*\/[0-9]*\): train \([0-9.]*\).* val METEOR \([0-9.e-]*\).*, \([0-9.]*\) s$/  \1: train loss \2, val METEOR \3 (\4 s)/p' ||
      status=$?
    [ "$status" -eq 0 ] ||
      { tail -5 "$run/train.log" >&2; fail "${NAME[$row]} seed $seed: aben-train failed (see $run/train.log)"; }
    : >"$run/train.done"
  fi
  "$ABEN_BIN/aben-train" --evaluate "$run/best.ckpt" --data "$DATA" --backbone "$BACKBONE" --split test \
    --beam "$BEAM" --no-progress --predictions "$run/test_predictions.jsonl" --scores "$run/scores.json" \
    >"$run/evaluate.out" 2>"$run/evaluate.log" ||
    { tail -5 "$run/evaluate.log" >&2; fail "${NAME[$row]} seed $seed: the evaluation failed (see $run/evaluate.log)"; }
  # The references of every run's test samples are the data set's: rewritten (the same bytes)
  # from each run, so they always match DATA.
  "$ABEN_BIN/aben-paper-table" compact --in "$run/test_predictions.jsonl" --predictions "$out/predictions.jsonl" \
    --references "$RESULTS/test_references.jsonl" 2>>"$run/evaluate.log"
  # scores.json last, by rename: its presence is what marks the run finished.
  cp "$run/scores.json" "$out/scores.json.tmp"
  mv "$out/scores.json.tmp" "$out/scores.json"
  # A run made whole in this session counts towards the ETA (a resumed one would undercount).
  [ "$what" != "training" ] || echo $((SECONDS - run_start)) >"$run/seconds"
  done_here=$((done_here + 1))
  say "[$index/$total] ${NAME[$row]} seed $seed: done ($(sed -n 's/^ *"CIDEr": \(.*\),$/CIDEr \1/p' "$out/scores.json"))"
done

say "all $total runs finished in $RESULTS (this session $(hms $((SECONDS - start))))"
# The trivial baseline every row must beat: the most frequent training sentence for every sample.
trivial="$RESULTS/most-frequent"
mkdir -p "$trivial"
"$ABEN_BIN/aben-paper-table" most-frequent --data "$DATA" --references "$RESULTS/test_references.jsonl" \
  --predictions "$trivial/predictions.jsonl"
"$ABEN_BIN/aben-eval" -p "$trivial/predictions.jsonl" -r "$RESULTS/test_references.jsonl" --data "$DATA" \
  --format json --quiet >"$trivial/scores.json.tmp"
mv "$trivial/scores.json.tmp" "$trivial/scores.json"
mkdir -p "$(dirname "$TABLE_JSON")" "$(dirname "$TABLE_MD")"
"$ABEN_BIN/aben-paper-table" table --results "$RESULTS" --data "$DATA_NAME" --trivial "$trivial" \
  --predictions-prefix "${RESULTS#"$ABEN_WORK"/}" --json "$TABLE_JSON" --markdown "$TABLE_MD"
say "wrote $TABLE_JSON and $TABLE_MD"
exit 0
