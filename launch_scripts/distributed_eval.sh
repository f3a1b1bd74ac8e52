#!/usr/bin/env bash
# Distributed evaluation: K encoders and M decoders share the load of one capture and one
# metrics process. Each query is handled once in normal operation (the owner of a request is
# a hash of its id over the live workers seen through their heartbeats, docs/components.md);
# a worker that dies has its unfinished queries redone by the others, and aben-metrics keeps
# the first result per request id, so every query is scored exactly once.
#
#   ENCODERS=2 DECODERS=2 bash launch_scripts/distributed_eval.sh
#   KILL_DECODER_AFTER=3 ...   SIGKILL decoder#1 after 3 s of the run (failover demo)
#
# Several hosts: give every host the same PARTITION and a Cyclone config listing the peers
# (launch_scripts/cyclonedds-multihost.xml is a template), then
#   host A: ROLE=coordinator ENCODERS=1 DECODERS=2 ... (metrics + capture; waits for all workers)
#   host B: ROLE=workers ENCODERS=1 DECODERS=1 ...     (only encoders/decoders, until Ctrl-C)
# where the coordinator's ENCODERS/DECODERS are the totals over all hosts and WORKERS_HERE
# (default: all of them when ROLE=all) says how many run on the coordinator itself.
#
# Environment (all optional): DATA MODEL BACKBONE SPLIT LIMIT BEAM RATE OUT RUN_ID
#   PARTITION=aben-<random> (printed on the first line; every host of a run must set the same)
#   ROLE=all|coordinator|workers  ENCODERS=2  DECODERS=2  ENCODERS_HERE  DECODERS_HERE
#   LEASE=3s (DDS participant lease: how fast a killed process is forgotten)
#   DEAD_AFTER=2 (seconds without heartbeat before a peer worker counts as dead)
#   SECURE=1 [SECURITY_DIR=...]: DDS Security, each process with its role's identity (docs/security.md)
# Extra arguments go to aben-capture.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
aben_partition  # common.sh: PARTITION (default random), printed first
aben_pipeline_setup
ROLE="${ROLE:-all}"
ENCODERS="${ENCODERS:-2}"
DECODERS="${DECODERS:-2}"
if [ "$ROLE" = "coordinator" ]; then
  ENCODERS_HERE="${ENCODERS_HERE:-0}"; DECODERS_HERE="${DECODERS_HERE:-0}"
else
  ENCODERS_HERE="${ENCODERS_HERE:-$ENCODERS}"; DECODERS_HERE="${DECODERS_HERE:-$DECODERS}"
fi
LEASE="${LEASE:-3s}"
DEAD_AFTER="${DEAD_AFTER:-2}"
KILL_DECODER_AFTER="${KILL_DECODER_AFTER:-0}"
OUT="${OUT:-$ABEN_WORK/runs/distributed-$(date +%Y%m%d-%H%M%S)}"
RUN_ID="${RUN_ID:-distributed-$(date +%s)-$$}"
HOST="$(hostname)"
case "$ROLE" in all|coordinator|workers) ;; *) echo "distributed_eval.sh: ROLE must be all, coordinator or workers" >&2; exit 2;; esac
# A killed process is forgotten by DDS after its lease; keep it short so writers that were
# sending to it do not stall for the default 10 s.
export CYCLONEDDS_URI="$CYCLONEDDS_URI,<Discovery><LeaseDuration>$LEASE</LeaseDuration></Discovery>"

aben_require_inputs distributed_eval.sh
if [ "$ROLE" != "workers" ] && [ ! -f "$DATA/annotations.json" ]; then
  echo "distributed_eval.sh: making the default data set in $DATA"
  "$ABEN_BIN/aben-sim" --out "$DATA"
fi
mkdir -p "$OUT"
# SECURE=1 (security.sh): credentials are made here only on a single host (ROLE=all); the hosts of
# a multi-host deployment share one CA, copied to each (docs/security.md).
sec=(); [ "$ROLE" = all ] || sec=(--no-generate); [ "$ROLE" = workers ] || sec+=(capture metrics)
[ "$ENCODERS_HERE" -gt 0 ] && sec+=(encoder); [ "$DECODERS_HERE" -gt 0 ] && sec+=(decoder)
aben_security_setup "${sec[@]}"  # the roles that run here

aben_trap_cleanup  # common.sh: stops every process in PIDS on exit, Ctrl-C or failure

common=(--partition "$PARTITION")
share=(--dead-after "$DEAD_AFTER")
echo "distributed_eval.sh: role $ROLE on $HOST, partition $PARTITION, $ENCODERS encoder(s) and $DECODERS decoder(s) in all; logs in $OUT"
for i in $(seq "$ENCODERS_HERE"); do
  CYCLONEDDS_URI="$(aben_security_uri encoder)" "$ABEN_BIN/aben-encoder" "${common[@]}" "${share[@]}" --instance "encoder#$HOST-$i" --backbone "$BACKBONE" \
    2>"$OUT/encoder$i.log" &
  PIDS+=($!)
done
DECODER_PIDS=()
for i in $(seq "$DECODERS_HERE"); do
  CYCLONEDDS_URI="$(aben_security_uri decoder)" "$ABEN_BIN/aben-decoder" "${common[@]}" "${share[@]}" --instance "decoder#$HOST-$i" --model "$MODEL" --beam "$BEAM" \
    2>"$OUT/decoder$i.log" &
  PIDS+=($!)
  DECODER_PIDS+=($!)
done
if [ "$ROLE" = "workers" ]; then
  echo "distributed_eval.sh: workers running; Ctrl-C to stop"
  wait
  exit 0
fi

CYCLONEDDS_URI="$(aben_security_uri metrics)" "$ABEN_BIN/aben-metrics" "${common[@]}" --instance metrics#1 --out "$OUT" --runs 1 --examples 5 \
  >"$OUT/metrics.out" 2>"$OUT/metrics.log" &
METRICS_PID=$!
PIDS+=("$METRICS_PID")
CYCLONEDDS_URI="$(aben_security_uri capture)" "$ABEN_BIN/aben-capture" "${common[@]}" --instance capture#1 --dataset "$DATA" --split "$SPLIT" \
  --limit "$LIMIT" --rate "$RATE" --run-id "$RUN_ID" \
  --wait-for "encoder=$ENCODERS,decoder=$DECODERS,metrics" "$@" 2> >(tee "$OUT/capture.log" >&2) >"$OUT/capture.out" &
CAPTURE_PID=$!
PIDS+=("$CAPTURE_PID")
if [ "$KILL_DECODER_AFTER" != "0" ] && [ "${#DECODER_PIDS[@]}" -gt 0 ]; then
  # Failover demo: once the run started, SIGKILL the first local decoder.
  until grep -q "run '$RUN_ID'" "$OUT/capture.log" 2>/dev/null; do sleep 0.1; done
  sleep "$KILL_DECODER_AFTER"
  echo "distributed_eval.sh: SIGKILL decoder#$HOST-1 (pid ${DECODER_PIDS[0]})"
  kill -KILL "${DECODER_PIDS[0]}" 2>/dev/null || true
fi
wait "$CAPTURE_PID" || { echo "distributed_eval.sh: aben-capture failed (see $OUT/capture.log)" >&2; exit 1; }
cat "$OUT/capture.out"
# aben-metrics exits 3 when the report does not cover the whole run: shown, then exit 3.
metrics_status=0
wait "$METRICS_PID" || metrics_status=$?
if [ "$metrics_status" -ne 0 ] && [ "$metrics_status" -ne 3 ]; then
  echo "distributed_eval.sh: aben-metrics failed (see $OUT/metrics.log)" >&2; exit 1
fi
echo
cat "$OUT/metrics.out"
cleanup
if [ "$metrics_status" -eq 3 ]; then
  echo "distributed_eval.sh: the report is INCOMPLETE (see $OUT/$RUN_ID/report.json, $OUT/metrics.log)" >&2; exit 3
fi
echo
echo "distributed_eval.sh: per-worker summaries"
for f in "$OUT"/encoder*.log "$OUT"/decoder*.log; do
  [ -f "$f" ] && printf '  %s: %s\n' "$(basename "$f" .log)" "$(grep -E 'processed=' "$f" | tail -1 || echo '(killed)')"
done
echo "distributed_eval.sh: results $OUT/$RUN_ID/results.jsonl"
