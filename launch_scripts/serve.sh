#!/usr/bin/env bash
# The long-running aben service beside a robot (docs/ros2.md): the encoder(s), the decoder(s)
# and aben-gateway, which serves ROS 2 fetch queries (/aben/fetch_query ->
# /aben/fetch_instruction) and publishes /diagnostics.
#   1. installs the Debian packages and builds (launch_scripts/common.sh), unless ABEN_SKIP_BUILD=1;
#   2. starts the workers in a partition of their own, then the gateway;
#   3. prints "partition <name>", "run <run_id>" and, once it serves, "ready";
#   4. runs until SIGINT or SIGTERM, then stops every process it started.
# Environment (all optional):
#   ENCODERS=1  DECODERS=1  MODEL=models/aben-cpu.ckpt  BACKBONE=models/backbone.ckpt  BEAM=3
#   ROS_DOMAIN_ID=0 (the ROS face)  PARTITION=aben-<random>  RUN_ID=serve-<time>-<pid>  OUT=runs/serve-<time>
#   CYCLONEDDS_URI: the loopback config unless set, so a robot can point it at its own network.
#   SECURE=1 [SECURITY_DIR=...]: DDS Security on the native side, each process with its role's
#   identity (the gateway has its own); the native side then runs on NATIVE_DOMAIN (default
#   ROS_DOMAIN_ID + 1), since the ROS face stays open to ROS 2 nodes without credentials.
# Extra arguments go to aben-gateway.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
aben_partition  # common.sh: PARTITION (default random), printed first
aben_pipeline_setup
ENCODERS="${ENCODERS:-1}"
DECODERS="${DECODERS:-1}"
ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-0}"
RUN_ID="${RUN_ID:-serve-$(date +%s)-$$}"
OUT="${OUT:-$ABEN_WORK/runs/serve-$(date +%Y%m%d-%H%M%S)-$$}"

aben_require_inputs serve.sh aben-encoder aben-decoder aben-gateway
mkdir -p "$OUT"
echo "run $RUN_ID"
native_domain=()
if aben_secure; then
  NATIVE_DOMAIN="${NATIVE_DOMAIN:-$(( (ROS_DOMAIN_ID + 1) % 231 ))}"
  [ "$NATIVE_DOMAIN" != "$ROS_DOMAIN_ID" ] || { echo "serve.sh: SECURE=1 needs NATIVE_DOMAIN other than ROS_DOMAIN_ID" >&2; exit 1; }
  native_domain=(--domain "$NATIVE_DOMAIN")
fi
aben_security_setup encoder decoder gateway >&2  # SECURE=1 (security.sh): the roles' credentials

aben_trap_cleanup  # common.sh: stops every process in PIDS on exit, Ctrl-C or SIGTERM

common=(--partition "$PARTITION" "${native_domain[@]}")
for i in $(seq "$ENCODERS"); do
  CYCLONEDDS_URI="$(aben_security_uri encoder)" "$ABEN_BIN/aben-encoder" "${common[@]}" --instance "encoder#$i" --backbone "$BACKBONE" 2>"$OUT/encoder$i.log" &
  PIDS+=($!)
done
for i in $(seq "$DECODERS"); do
  CYCLONEDDS_URI="$(aben_security_uri decoder)" "$ABEN_BIN/aben-decoder" "${common[@]}" --instance "decoder#$i" --model "$MODEL" --beam "$BEAM" \
    2>"$OUT/decoder$i.log" &
  PIDS+=($!)
done
# The gateway prints "run <id>" (already said above) and "ready"; its log goes to the file.
CYCLONEDDS_URI="$(aben_security_uri gateway "${NATIVE_DOMAIN:-}")" "$ABEN_BIN/aben-gateway" "${common[@]}" --instance gateway#1 --ros-domain "$ROS_DOMAIN_ID" --run-id "$RUN_ID" \
  --wait-for "encoder=$ENCODERS,decoder=$DECODERS" "$@" 2>"$OUT/gateway.log" > >(grep --line-buffered '^ready$') &
GATEWAY_PID=$!
PIDS+=("$GATEWAY_PID")
echo "serve.sh: ROS 2 domain $ROS_DOMAIN_ID, model $MODEL, beam $BEAM, $ENCODERS encoder(s), $DECODERS decoder(s); logs in $OUT" >&2
# Runs until a signal (the trap stops everything) or until a process of the service exits.
wait -n "${PIDS[@]}" || true
echo "serve.sh: a process of the service exited; stopping (see $OUT/*.log)" >&2
exit 1
