#!/usr/bin/env bash
# launch_scripts/serve.sh end to end with a ROS 2 client nobody here wrote the server side of:
# aben-ros2-peer (Fast DDS, set up as rmw_fastrtps on a loopback-only host) on a private
# ROS_DOMAIN_ID, against serve.sh's aben-gateway (Cyclone DDS) and its workers:
#   1. the offline pipeline (launch_scripts/pipeline.sh) writes the sentences of the first LIMIT
#      samples of the split, with the model, backbone and beam serve.sh is given;
#   2. serve.sh prints "partition <name>", "run <id>", "ready";
#   3. the peer sends the same LIMIT samples (ROS 2's default QoS) and gets LIMIT answers, each
#      with the query's header, sentence and model id equal to the offline pipeline's;
#   4. one query published with the sensor-data QoS (best effort) gets its answer too;
#   5. aben-inspect record --mcap records the exchange; Foxglove's readers from npm
#      (tests/mcap/js, @mcap/core's indexed reader, @foxglove/rosmsg2-serialization) open the
#      file and decode its LIMIT + 1 instructions, equal to the peer's answers;
#   6. on SIGTERM serve.sh stops and leaves none of the processes it started.
# The peer publishes without Fast DDS's HEARTBEAT piggyback: with it, Cyclone 0.10 drops a fresh
# peer's first query about one time in three (tests/ros2/fastdds_peer.hpp, HeartbeatPiggyback).
# Environment: ABEN_SOURCE_DIR, ABEN_BIN_DIR, ABEN_MCAP_JS_DIR (set by ctest), DATA/MODEL/BACKBONE/SPLIT (default:
# the source tree's data/sim, made by pipeline.sh when missing, with the shipped model), LIMIT=20,
# BEAM=3, KEEP=1 keeps the work folder.
set -euo pipefail
SRC="${ABEN_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
BIN="${ABEN_BIN_DIR:-$SRC/build/bin}"
export CYCLONEDDS_URI="file://$SRC/launch_scripts/cyclonedds-loopback.xml"
for tool in aben-sim aben-capture aben-encoder aben-decoder aben-metrics aben-gateway aben-ros2-peer aben-inspect; do
  [ -x "$BIN/$tool" ] || { echo "serve_fastdds_test: $BIN/$tool is missing (build first, or set ABEN_BIN_DIR)" >&2; exit 1; }
done
WORK="$(mktemp -d "${TMPDIR:-/tmp}/aben-serve-fastdds-test.XXXXXX")"
FAILED=0
SERVE_PID=""
SERVICE_PIDS=""  # serve.sh's children once it is ready
RECORD_PID=""
# shellcheck disable=SC2317  # run by the EXIT trap
finish() {
  local pid
  for pid in $SERVE_PID $SERVICE_PIDS $RECORD_PID; do kill -TERM "$pid" 2>/dev/null || true; done
  [ -z "$SERVE_PID" ] || wait "$SERVE_PID" 2>/dev/null || true
  if [ "$FAILED" = 0 ] && [ "${KEEP:-0}" != 1 ]; then rm -rf "$WORK"; else echo "serve_fastdds_test: work folder kept: $WORK"; fi
}
trap finish EXIT
fail() { echo "serve_fastdds_test: FAIL: $*" >&2; FAILED=1; }
pass() { echo "serve_fastdds_test: ok: $*"; }
log() { echo "serve_fastdds_test: $*"; }
START=$(date +%s)

DATA="${DATA:-$SRC/data/sim}"
MODEL="${MODEL:-$SRC/models/aben-cpu.ckpt}"
BACKBONE="${BACKBONE:-$SRC/models/backbone.ckpt}"
SPLIT="${SPLIT:-test}"
LIMIT="${LIMIT:-20}"
BEAM="${BEAM:-3}"
# A ROS domain of this run's own (1..100), so parallel runs do not answer each other's peers.
DOMAIN=$((1 + $$ % 100))
ABEN_BUILD="$(dirname "$BIN")"
export DATA MODEL BACKBONE SPLIT BEAM ABEN_BUILD ABEN_SKIP_BUILD=1
log "data $DATA (split $SPLIT, $LIMIT queries), beam $BEAM, ROS domain $DOMAIN, work folder $WORK"

# 1. The offline pipeline's sentences (it makes the default data set when it is missing).
if ! LIMIT="$LIMIT" OUT="$WORK/offline" RUN_ID=offline VIZ_COUNT=0 \
  bash "$SRC/launch_scripts/pipeline.sh" --no-progress >"$WORK/offline.out" 2>"$WORK/offline.err"; then
  fail "the offline pipeline failed"
  tail -n 20 "$WORK/offline.out" "$WORK/offline.err" >&2
  exit 1
fi
OFFLINE="$WORK/offline/offline/results.jsonl"
log "offline pipeline: $(wc -l <"$OFFLINE") sentences after $(($(date +%s) - START)) s"

# 2. serve.sh, until it says ready.
mkfifo "$WORK/serve.fifo"
ROS_DOMAIN_ID="$DOMAIN" OUT="$WORK/serve" bash "$SRC/launch_scripts/serve.sh" >"$WORK/serve.fifo" 2>"$WORK/serve.err" &
SERVE_PID=$!
exec 3<"$WORK/serve.fifo"
PARTITION="" RUN="" READY=0
deadline=$((SECONDS + 120))
while left=$((deadline - SECONDS)) && [ "$left" -gt 0 ] && IFS= read -r -t "$left" line <&3; do
  echo "$line" >>"$WORK/serve.out"
  case "$line" in
    "partition "*) PARTITION="${line#partition }" ;;
    "run "*) RUN="${line#run }" ;;
    ready) READY=1 && break ;;
  esac
done
# The rest of its output, read in the background so serve.sh never blocks on the pipe.
cat <&3 >>"$WORK/serve.out" &
exec 3<&-
if [ "$READY" != 1 ]; then
  fail "serve.sh did not say ready within 120 s; its output:"
  cat "$WORK/serve.out" "$WORK/serve.err" "$WORK"/serve/*.log >&2 2>/dev/null || true
  exit 1
fi
if [ -z "$PARTITION" ] || [ "$(head -1 "$WORK/serve.out")" != "partition $PARTITION" ]; then
  fail "serve.sh's first line is not 'partition <name>': $(head -1 "$WORK/serve.out")"
fi
[ -n "$RUN" ] || fail "serve.sh said no 'run <id>' before ready"
SERVICE_PIDS="$(pgrep -P "$SERVE_PID" -d ' ' || true)"
for program in aben-encoder aben-decoder aben-gateway; do
  pgrep -P "$SERVE_PID" -x "$program" >/dev/null || fail "serve.sh is ready but runs no $program"
done
log "serve.sh ready after $(($(date +%s) - START)) s: partition $PARTITION, run $RUN, its processes $SERVICE_PIDS"

# 5 (begun). The recording of the ROS face's exchange, until SIGINT.
"$BIN/aben-inspect" record --mcap "$WORK/exchange.mcap" --ros-domain "$DOMAIN" \
  --topics /aben/fetch_query,/aben/fetch_instruction >"$WORK/record.out" 2>"$WORK/record.err" &
RECORD_PID=$!
sleep 1  # the peer waits for its reader (--query-readers)

# 3 and 4. The peer, with each QoS profile.
peer() {  # peer NAME ARGS...: the peer's answers in $WORK/NAME.jsonl, its log in $WORK/NAME.err
  local name="$1"
  shift
  "$BIN/aben-ros2-peer" --dataset "$DATA" --split "$SPLIT" --domain "$DOMAIN" --timeout 60 \
    --out "$WORK/$name.jsonl" "$@" 2>"$WORK/$name.err"
}
# compare NAME COUNT: the answers of NAME against the offline sentences; prints what differs.
compare() {
  /usr/bin/python3 - "$WORK/$1.jsonl" "$OFFLINE" "$2" <<'EOF'
import json, sys
answers = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
offline = {r["sample_id"]: r for r in (json.loads(l) for l in open(sys.argv[2]) if l.strip())}
want = int(sys.argv[3])
problems = []
if len(answers) != want:
    problems.append(f"{len(answers)} answers, not {want}")
for a in answers:
    o = offline.get(a["sample_id"])
    if not a["header_equal"]:
        problems.append(f"{a['sample_id']}: header {a['header']} is not the query's")
    if o is None:
        problems.append(f"{a['sample_id']}: not among the offline pipeline's samples")
    elif a["instruction"] != o["candidate"]:
        problems.append(f"{a['sample_id']}: served {a['instruction']!r}, offline {o['candidate']!r}")
    elif a["model_id"] != o["model_id"]:
        problems.append(f"{a['sample_id']}: model_id {a['model_id']!r}, offline {o['model_id']!r}")
print("\n".join(problems))
EOF
}
peer_status=0
# Three readers: the gateway's reliable and best-effort ones, and the recorder's.
peer default --limit "$LIMIT" --qos default --query-readers 3 || peer_status=$?
diffs="$(compare default "$LIMIT")"
if [ "$peer_status" != 0 ] || [ -n "$diffs" ]; then
  fail "default QoS: peer exit $peer_status; $diffs"
  cat "$WORK/default.err" >&2
else
  pass "default QoS: $LIMIT answers, each with its query's header and the offline pipeline's sentence"
fi
peer_status=0
peer sensor --limit 1 --qos sensor || peer_status=$?
diffs="$(compare sensor 1)"
if [ "$peer_status" != 0 ] || [ -n "$diffs" ]; then
  fail "sensor-data QoS: peer exit $peer_status; $diffs"
  cat "$WORK/sensor.err" >&2
else
  pass "sensor-data QoS: the answer, with its query's header and the offline pipeline's sentence"
fi

# 5. The recording, read by Foxglove's readers.
sleep 0.5
kill -INT "$RECORD_PID"
record_status=0
wait "$RECORD_PID" || record_status=$?
RECORD_PID=""
JS="${ABEN_MCAP_JS_DIR:-$(dirname "$BIN")/tests/mcap/js}"
if [ "$record_status" != 0 ]; then
  fail "aben-inspect record --mcap exited $record_status: $(tail -n 3 "$WORK/record.err")"
elif [ ! -d "$JS/node_modules/@mcap/core" ]; then
  fail "Foxglove's readers are not installed in $JS (ctest's mcap_foxglove_readers_install fixture)"
elif ! node "$JS/read_mcap.js" "$WORK/exchange.mcap" >"$WORK/exchange.json" 2>"$WORK/read_mcap.err"; then
  fail "read_mcap.js failed: $(head -c 600 "$WORK/exchange.json") $(tail -n 3 "$WORK/read_mcap.err")"
else
  diffs="$(/usr/bin/python3 "$SRC/tests/ros2/check_recording.py" "$WORK/exchange.json" \
    "$WORK/default.jsonl" "$WORK/sensor.jsonl" "$((LIMIT + 1))")"
  if [ -n "$diffs" ]; then
    fail "the MCAP recording: $diffs"
  else
    pass "MCAP: @mcap/core's indexed reader opens the recording; its $((LIMIT + 1)) instructions decode with @foxglove/rosmsg2-serialization and equal the answers"
  fi
fi

# 6. SIGTERM: serve.sh stops, and nothing it started is left.
kill -TERM "$SERVE_PID"
stopped=0
for _ in $(seq 300); do
  kill -0 "$SERVE_PID" 2>/dev/null || { stopped=1 && break; }
  sleep 0.1
done
if [ "$stopped" != 1 ]; then
  fail "serve.sh still runs 30 s after SIGTERM"
else
  wait "$SERVE_PID" 2>/dev/null || true
  SERVE_PID=""
  left=""
  for pid in $SERVICE_PIDS; do kill -0 "$pid" 2>/dev/null && left+=" $pid"; done
  in_partition="$(pgrep -f -d ' ' -- "--partition $PARTITION( |$)" || true)"
  if [ -n "$left$in_partition" ]; then
    fail "after SIGTERM, serve.sh left processes running:$left $in_partition"
  else
    pass "SIGTERM: serve.sh stopped and left none of its processes ($SERVICE_PIDS)"
    SERVICE_PIDS=""
  fi
fi

log "done after $(($(date +%s) - START)) s"
[ "$FAILED" = 0 ] && log "all checks passed"
exit "$FAILED"
