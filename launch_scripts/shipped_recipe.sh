#!/usr/bin/env bash
# The shipped model's recipe (issue #15), one command per training seed, and its honest evaluation
# on simulator seeds no step of the recipe saw:
#   1. the training set: aben-sim --seed 4242 --images 3080 (10x the paper's 308 scenes);
#   2. the decoder: aben-train with the cpu preset, --seed K, and TRAIN_OPTIONS: 20 epochs, the
#      last 5 self-critical, the reward scaled by the references' style (--self-critical-cider),
#      best.ckpt by validation referential share among the epochs with METEOR >= 0.35 and
#      BLEU-4 >= 0.45;
#   3. the evaluation: aben-train --evaluate at beam 3 on the training set's validation split
#      (what picks the shipped seed), --split all on fresh seeds 1001, 1002, 1003, and the
#      default data set's test split; scores into RESULTS/seedK/ (committed), predictions beside
#      the run in WORK/runK/;
#   4. with WITH_LISTENER=1, also a listener (aben-listener-train on the decoder's beam-8
#      candidates over 9 other simulator seeds, 5001-5003 and 5005-5010, validated on 5004) and
#      the same evaluation at beam 8 --rerank listener.
#   SEEDS="1 2 3" bash launch_scripts/shipped_recipe.sh
# Then launch_scripts/shipped_recipe_table.py RESULTS prints the table of docs/results.md.
# Resumable: a step whose output exists is skipped (delete it to redo it); an interrupted training
# continues from its last.ckpt.
# Environment (all optional):
#   SEEDS="1 2 3"  WORK=runs/shipped_recipe (data sets, runs)  RESULTS=results/shipped_recipe
#   BACKBONE=models/backbone.ckpt  DATA=data/sim (the default data set, made when missing)
#   TRAIN_IMAGES=3080  TRAIN_SEED=4242  TRAIN_OPTIONS (see below)  FRESH_SEEDS="1001 1002 1003"
#   WITH_LISTENER=0  LISTENER_TRAIN_SEEDS="5001 5002 5003 5005 5006 5007 5008 5009 5010"
#   LISTENER_VAL_SEED=5004  LISTENER_BEAM=8  ABEN_SKIP_BUILD=1: use the programs as built
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
if [ "${ABEN_SKIP_BUILD:-0}" != "1" ]; then
  aben_install_packages
  aben_build
fi
SEEDS="${SEEDS:-1 2 3}"
WORK="${WORK:-$ABEN_WORK/runs/shipped_recipe}"
RESULTS="${RESULTS:-$ABEN_WORK/results/shipped_recipe}"
BACKBONE="${BACKBONE:-$ABEN_ROOT/models/backbone.ckpt}"
DATA="${DATA:-$ABEN_WORK/data/sim}"
TRAIN_IMAGES="${TRAIN_IMAGES:-3080}"
TRAIN_SEED="${TRAIN_SEED:-4242}"
TRAIN_OPTIONS="${TRAIN_OPTIONS:---epochs 20 --self-critical-epochs 5 --self-critical-cider 0.05 --select-min-meteor 0.35 --select-min-bleu4 0.45}"
WITH_LISTENER="${WITH_LISTENER:-0}"
FRESH_SEEDS="${FRESH_SEEDS:-1001 1002 1003}"
LISTENER_TRAIN_SEEDS="${LISTENER_TRAIN_SEEDS:-5001 5002 5003 5005 5006 5007 5008 5009 5010}"
LISTENER_VAL_SEED="${LISTENER_VAL_SEED:-5004}"
LISTENER_BEAM="${LISTENER_BEAM:-8}"
mkdir -p "$WORK/data" "$RESULTS"

simulate() {  # simulate SEED DIR [aben-sim options]
  local seed="$1" dir="$2"
  shift 2
  [ -f "$dir/annotations.json" ] && return 0
  echo "shipped_recipe.sh: aben-sim --seed $seed $* -> $dir"
  "$ABEN_BIN/aben-sim" --seed "$seed" --out "$dir" "$@" >"$dir.log" 2>&1
}
[ -f "$DATA/annotations.json" ] || "$ABEN_BIN/aben-sim" --out "$DATA"
simulate "$TRAIN_SEED" "$WORK/data/s$TRAIN_SEED" --images "$TRAIN_IMAGES"
for s in $FRESH_SEEDS; do simulate "$s" "$WORK/data/s$s"; done
if [ "$WITH_LISTENER" = "1" ]; then
  for s in $LISTENER_TRAIN_SEEDS $LISTENER_VAL_SEED; do simulate "$s" "$WORK/data/s$s"; done
fi

evaluate() {  # evaluate MODEL DATA SPLIT NAME [options]: scores to $res, predictions to $run
  local model="$1" data="$2" split="$3" name="$4"
  shift 4
  [ -f "$res/$name.scores.json" ] && return 0
  "$ABEN_BIN/aben-train" --evaluate "$model" --data "$data" --backbone "$BACKBONE" --split "$split" \
    --scores "$res/$name.scores.json.tmp" --predictions "$run/$name.predictions.jsonl" --no-progress "$@" >/dev/null
  mv "$res/$name.scores.json.tmp" "$res/$name.scores.json"
}

for k in $SEEDS; do
  run="$WORK/run$k"
  res="$RESULTS/seed$k"
  mkdir -p "$res"
  if [ ! -f "$run/done.json" ]; then  # written once the whole training has finished
    resume=()
    [ -f "$run/last.ckpt" ] && resume=(--resume "$run/last.ckpt")
    echo "shipped_recipe.sh: training the decoder, seed $k -> $run (about 45 minutes on 2 cores)"
    # shellcheck disable=SC2086  # TRAIN_OPTIONS is a list of options
    "$ABEN_BIN/aben-train" --data "$WORK/data/s$TRAIN_SEED" --out "$run" --backbone "$BACKBONE" --seed "$k" \
      $TRAIN_OPTIONS --no-progress ${resume[@]+"${resume[@]}"} >>"$run.log" 2>&1
    echo '{"done": true}' >"$run/done.json"
  fi
  evaluate "$run/best.ckpt" "$WORK/data/s$TRAIN_SEED" val "val-beam3"
  for s in $FRESH_SEEDS; do
    echo "shipped_recipe.sh: seed $k on fresh seed $s"
    evaluate "$run/best.ckpt" "$WORK/data/s$s" all "fresh$s-beam3"
  done
  evaluate "$run/best.ckpt" "$DATA" test "default-test-beam3"
  [ "$WITH_LISTENER" = "1" ] || continue
  if [ ! -f "$run/listener.ckpt" ]; then
    train_dirs=()
    for s in $LISTENER_TRAIN_SEEDS; do train_dirs+=("$WORK/data/s$s"); done
    echo "shipped_recipe.sh: training the listener of seed $k -> $run/listener.ckpt"
    "$ABEN_BIN/aben-listener-train" --decoder "$run/best.ckpt" --train-data "${train_dirs[@]}" \
      --val-data "$WORK/data/s$LISTENER_VAL_SEED" --beam "$LISTENER_BEAM" --backbone "$BACKBONE" \
      --out "$run/listener.ckpt" --no-progress >"$run/listener.log" 2>&1
  fi
  cp "$run/listener.ckpt.json" "$res/listener_report.json"
  listener=(--beam "$LISTENER_BEAM" --rerank listener --listener "$run/listener.ckpt")
  evaluate "$run/best.ckpt" "$WORK/data/s$TRAIN_SEED" val "val-listener" "${listener[@]}"
  for s in $FRESH_SEEDS; do evaluate "$run/best.ckpt" "$WORK/data/s$s" all "fresh$s-listener" "${listener[@]}"; done
  evaluate "$run/best.ckpt" "$DATA" test "default-test-listener" "${listener[@]}"
done
echo "shipped_recipe.sh: results in $RESULTS"
