#!/usr/bin/env bash
# The main job of aben: the four DDS processes on this host evaluate a split of the simulated
# data set with the shipped model.
#   1. installs the Debian packages and builds (launch_scripts/common.sh), unless
#      ABEN_SKIP_BUILD=1;
#   2. makes the default data set if it is missing (aben-sim --out data/sim);
#   3. starts aben-metrics, aben-encoder and aben-decoder, then aben-capture on the split;
#   4. prints the metric table (BLEU-1..4, METEOR, ROUGE-L, CIDEr, referential success), then
#      five example instructions beside their references;
#   5. writes attention pictures of a few samples with aben-viz;
#   6. stops every process it started, by pid, also on Ctrl-C or failure.
# Environment (all optional):
#   DATA=data/sim  MODEL=models/aben-cpu.ckpt  BACKBONE=models/backbone.ckpt  SPLIT=test
#   LIMIT=0 (all queries)  BEAM=3  OUT=runs/pipeline-<time>  VIZ_COUNT=3  RATE=0 (as fast as possible)
#   LISTENER= (a listener file: the decoders and aben-viz rerank the beam with it, BEAM then 8)
#   DECODERS=1  ENCODERS=1  PARTITION=aben-<random> (printed on the first line)
#   BATCH=1  BATCH_WAIT=0: the decoders' --batch and --batch-wait (dynamic batching, ms)
#   SECURE=1 [SECURITY_DIR=...]: DDS Security, each process with its role's identity (docs/security.md)
#   BACKBONE_LAYER, BACKBONE_CONFIG: for an OpenCV DNN backbone (BACKBONE=resnet50.onnx), the
#   layer and configuration file the model was trained with (aben-train --backbone-layer ...)
# Extra arguments go to aben-capture.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
aben_partition  # common.sh: PARTITION (default random), printed first
aben_pipeline_setup
VIZ_COUNT="${VIZ_COUNT:-3}"
ENCODERS="${ENCODERS:-1}"
DECODERS="${DECODERS:-1}"
BATCH="${BATCH:-1}"
BATCH_WAIT="${BATCH_WAIT:-0}"
OUT="${OUT:-$ABEN_WORK/runs/pipeline-$(date +%Y%m%d-%H%M%S)}"
RUN_ID="${RUN_ID:-pipeline-$(date +%s)-$$}"

aben_require_inputs pipeline.sh aben-capture aben-encoder aben-decoder aben-metrics
if [ ! -f "$DATA/annotations.json" ]; then
  echo "pipeline.sh: making the default data set in $DATA"
  "$ABEN_BIN/aben-sim" --out "$DATA"
fi
mkdir -p "$OUT"
aben_security_setup capture encoder decoder metrics  # SECURE=1 (security.sh): the roles' credentials
backbone=(--backbone "$BACKBONE")
viz_rerank=() decoder_rerank=()
if [ -n "$LISTENER" ]; then
  viz_rerank=(--listener "$LISTENER")
  decoder_rerank=(--rerank listener --listener "$LISTENER")
fi
[ -z "${BACKBONE_LAYER:-}" ] || backbone+=(--backbone-layer "$BACKBONE_LAYER")
[ -z "${BACKBONE_CONFIG:-}" ] || backbone+=(--backbone-config "$BACKBONE_CONFIG")

aben_trap_cleanup  # common.sh: stops every process in PIDS on exit, Ctrl-C or failure

common=(--partition "$PARTITION")
echo "pipeline.sh: run $RUN_ID, split $SPLIT of $DATA, model $MODEL${LISTENER:+, reranked by $LISTENER}; logs in $OUT"
CYCLONEDDS_URI="$(aben_security_uri metrics)" "$ABEN_BIN/aben-metrics" "${common[@]}" --instance metrics#1 --out "$OUT" --runs 1 --examples 5 \
  >"$OUT/metrics.out" 2>"$OUT/metrics.log" &
METRICS_PID=$!
PIDS+=("$METRICS_PID")
for i in $(seq "$ENCODERS"); do
  CYCLONEDDS_URI="$(aben_security_uri encoder)" "$ABEN_BIN/aben-encoder" "${common[@]}" --instance "encoder#$i" "${backbone[@]}" 2>"$OUT/encoder$i.log" &
  PIDS+=($!)
done
for i in $(seq "$DECODERS"); do
  CYCLONEDDS_URI="$(aben_security_uri decoder)" "$ABEN_BIN/aben-decoder" "${common[@]}" --instance "decoder#$i" --model "$MODEL" --beam "$BEAM" \
    ${decoder_rerank[@]+"${decoder_rerank[@]}"} --batch "$BATCH" --batch-wait "$BATCH_WAIT" 2>"$OUT/decoder$i.log" &
  PIDS+=($!)
done

# The capture waits for the others' heartbeats, publishes the split, then RUN_END.
CYCLONEDDS_URI="$(aben_security_uri capture)" "$ABEN_BIN/aben-capture" "${common[@]}" --instance capture#1 --dataset "$DATA" --split "$SPLIT" \
  --limit "$LIMIT" --rate "$RATE" --run-id "$RUN_ID" \
  --wait-for "encoder=$ENCODERS,decoder=$DECODERS,metrics" "$@" \
  2> >(tee "$OUT/capture.log" | grep --line-buffered -v '^[0-9:.]* info ' >&2) >"$OUT/capture.out" &
CAPTURE_PID=$!
PIDS+=("$CAPTURE_PID")
wait "$CAPTURE_PID" || { echo "pipeline.sh: aben-capture failed (see $OUT/capture.log)" >&2; exit 1; }
cat "$OUT/capture.out"
# aben-metrics exits 3 when the report does not cover the whole run: shown, then exit 3.
metrics_status=0
wait "$METRICS_PID" || metrics_status=$?
if [ "$metrics_status" -ne 0 ] && [ "$metrics_status" -ne 3 ]; then
  echo "pipeline.sh: aben-metrics failed (see $OUT/metrics.log)" >&2; tail -5 "$OUT/metrics.log" >&2; exit 1
fi
echo
# The metric table first, then the example instructions aben-metrics printed before it.
sed -n '/^== aben-metrics/,$p' "$OUT/metrics.out"
model_bytes="$(stat -c %s "$MODEL")"
awk -v b="$model_bytes" -v m="$MODEL" 'BEGIN { printf "model file: %s, %.1f MB (%d bytes)\n", m, b / 1e6, b }'
echo
sed -n '/^== aben-metrics/q;p' "$OUT/metrics.out"
cleanup
if [ "$metrics_status" -eq 3 ]; then
  echo "pipeline.sh: the report is INCOMPLETE (see $OUT/$RUN_ID/report.json, $OUT/metrics.log)" >&2; exit 3
fi

RESULTS="$OUT/$RUN_ID/results.jsonl"
echo
echo "pipeline.sh: per-query results: $RESULTS"
echo "pipeline.sh: report: $OUT/$RUN_ID/report.json, $OUT/$RUN_ID/report.csv"
if [ "$VIZ_COUNT" -gt 0 ] && [ -x "$ABEN_BIN/aben-viz" ]; then
  if "$ABEN_BIN/aben-viz" --model "$MODEL" "${backbone[@]}" ${viz_rerank[@]+"${viz_rerank[@]}"} --beam "$BEAM" --data "$DATA" --split "$SPLIT" \
       --count "$VIZ_COUNT" --out "$OUT/attention" >"$OUT/viz.out" 2>"$OUT/viz.log"; then
    echo "pipeline.sh: attention pictures:"
    sed 's/^/  /' "$OUT/viz.out"
  else
    echo "pipeline.sh: aben-viz failed (see $OUT/viz.log); no attention pictures" >&2
  fi
fi
