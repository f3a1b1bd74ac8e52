#!/usr/bin/env bash
# DDS Security end to end (docs/security.md), with real processes over the loopback config:
#   1. SECURE=1 launch_scripts/pipeline.sh (credentials made on first use) gives the same report
#      as a plain run of the same queries;
#   2. an attacker without credentials, in the run's partition, playing forged instructions and
#      a forged RUN_END (aben-inspect play), changes nothing and matches no reader, and
#      aben-inspect list without credentials sees nothing of the run (with the inspect
#      identity it does). The same attack on a plain run does change the report: the control
#      that shows the comparison can fail;
#   3. a process holding the decoder identity cannot publish on aben/fetch_query or
#      aben/run_control (Cyclone 0.10 refuses the topic: the decoder may neither read nor write
#      it), nor the metrics identity on aben/fetch_query (it may read it: the writer is refused).
# Environment: ABEN_SOURCE_DIR, ABEN_BIN_DIR (set by ctest), DATA/MODEL/BACKBONE/SPLIT (default:
# the source tree's data/sim with the shipped model, else the tiny test fixtures), LIMIT=20,
# KEEP=1 keeps the work folder.
set -euo pipefail
SRC="${ABEN_SOURCE_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)}"
BIN="${ABEN_BIN_DIR:-$SRC/build/bin}"
# Never anything but loopback: the launch scripts append the <Security> section to this.
export CYCLONEDDS_URI="file://$SRC/launch_scripts/cyclonedds-loopback.xml"
for tool in aben-capture aben-encoder aben-decoder aben-metrics aben-inspect; do
  [ -x "$BIN/$tool" ] || { echo "security_test: $BIN/$tool is missing (build first, or set ABEN_BIN_DIR)" >&2; exit 1; }
done
command -v openssl >/dev/null || { echo "security_test: openssl is not installed" >&2; exit 1; }
WORK="$(mktemp -d "${TMPDIR:-/tmp}/aben-security-test.XXXXXX")"
FAILED=0
BG=()  # attackers and scripts started here, stopped by pid on exit
# shellcheck disable=SC2317  # run by the EXIT trap
finish() {
  local pid
  for pid in "${BG[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${BG[@]}"; do wait "$pid" 2>/dev/null || true; done
  if [ "$FAILED" = 0 ] && [ "${KEEP:-0}" != 1 ]; then rm -rf "$WORK"; else echo "security_test: work folder kept: $WORK"; fi
}
trap finish EXIT
fail() { echo "security_test: FAIL: $*" >&2; FAILED=1; }
pass() { echo "security_test: ok: $*"; }
log() { echo "security_test: $*"; }

# The inputs: the default data set when there is one (the main job's setting), else fixtures.
LIMIT="${LIMIT:-20}"
if [ -z "${DATA:-}" ] && [ -f "$SRC/data/sim/annotations.json" ] && [ -f "$SRC/models/aben-cpu.ckpt" ]; then
  DATA="$SRC/data/sim" MODEL="$SRC/models/aben-cpu.ckpt" BACKBONE="$SRC/models/backbone.ckpt" SPLIT="${SPLIT:-test}"
elif [ -z "${DATA:-}" ]; then
  [ -x "$BIN/aben-test-fixtures" ] || { echo "security_test: no data/sim and no $BIN/aben-test-fixtures to make fixtures" >&2; exit 1; }
  "$BIN/aben-test-fixtures" --out "$WORK/fixtures" >/dev/null
  DATA="$WORK/fixtures/data" MODEL="$WORK/fixtures/model.ckpt" BACKBONE="$WORK/fixtures/backbone.ckpt" SPLIT="${SPLIT:-train}"
fi
export DATA MODEL BACKBONE SPLIT LIMIT
ABEN_BUILD="$(dirname "$BIN")"
export ABEN_SKIP_BUILD=1 ABEN_BUILD VIZ_COUNT=0
log "data $DATA (split $SPLIT, $LIMIT queries), work folder $WORK"

# run NAME [VAR=value...]: pipeline.sh in the background as $WORK/NAME (run id NAME, the same
# queries every time); sets RUN_PID and, once its metrics process runs, PARTITION (read from
# that process's command line: the script picks a new partition per run).
run() {
  local name="$1"
  shift
  env "$@" OUT="$WORK/$name" RUN_ID="$name" bash "$SRC/launch_scripts/pipeline.sh" --no-progress \
    >"$WORK/$name.out" 2>"$WORK/$name.err" &
  RUN_PID=$!
  BG+=("$RUN_PID")
  PARTITION=""
  local m="" _
  for _ in $(seq 300); do
    m="$(pgrep -P "$RUN_PID" -x aben-metrics || true)"
    [ -n "$m" ] && PARTITION="$(tr '\0' '\n' <"/proc/$m/cmdline" 2>/dev/null | sed -n '/^--partition$/{n;p;q}')"
    [ -n "$PARTITION" ] && return 0
    kill -0 "$RUN_PID" 2>/dev/null || break
    sleep 0.1
  done
  echo "security_test: run $name: no aben-metrics with a --partition appeared; its output:" >&2
  cat "$WORK/$name.out" "$WORK/$name.err" >&2
  exit 1
}
finished() {  # finished NAME: waits for the run; false (with its output) when it failed
  if ! wait "$RUN_PID"; then
    fail "run $1: pipeline.sh failed"
    tail -20 "$WORK/$1.out" "$WORK/$1.err" >&2
    return 1
  fi
}
# What a run's report says, independent of timing: the scores, and each request's instruction.
summary() {
  /usr/bin/python3 - "$WORK/$1/$1" <<'EOF'
import json, sys, pathlib
d = pathlib.Path(sys.argv[1])
print(json.dumps(json.loads((d / "report.json").read_text()), sort_keys=True))
rows = [json.loads(l) for l in (d / "results.jsonl").read_text().splitlines() if l.strip()]
for r in sorted(rows, key=lambda r: r["seq"]):
    print(r["seq"], r["sample_id"], r["candidate"])
EOF
}
same_report() {  # same_report NAME: the report of run NAME equals the clean run's
  local s
  s="$(summary "$1" 2>&1)" || { fail "run $1: no report ($s)"; return 1; }
  [ "$s" = "$CLEAN" ] || { fail "run $1: its report differs from the clean run's"; diff <(echo "$CLEAN") <(echo "$s") >&2 || true; return 1; }
}

# The attacker's forged samples: an instruction for every request of the run (aben-metrics
# keeps the first result per request, and holds results that come before their query) and a
# RUN_END announcing 3 queries (the run would be scored as complete after 3).
forge() {
  local run_id="$1" f="$WORK/forged-$1.jsonl" i
  : >"$f"
  for i in $(seq 0 $((LIMIT - 1))); do
    printf '{"topic":"aben/instruction","t_ns":0,"sample":{"request_id":"%s/%d","run_id":"%s","seq":%d,"text":"the forged instruction","tokens":["forged"],"linguistic_attention":{"rows":0,"cols":0,"data":[]},"visual_attention":{"maps":0,"height":0,"width":0,"data":[]},"log_prob":0,"model_id":"attacker","worker_id":"attacker","encode_ms":0,"decode_ms":0,"capture_time_ns":1}}\n' \
      "$run_id" "$i" "$run_id" "$i" >>"$f"
  done
  printf '{"topic":"aben/run_control","t_ns":0,"sample":{"run_id":"%s","kind":"end","query_count":3,"description":"forged","time_ns":1}}\n' "$run_id" >>"$f"
  # The heartbeat of a decoder that does nothing: where it gets through, the real decoder counts
  # it as a live peer ("live decoders: ... decoder#ghost" in its log) and leaves it a share.
  printf '{"topic":"aben/component_status","t_ns":0,"sample":{"kind":"decoder","instance_id":"decoder#ghost","host":"nowhere","pid":1,"state":"running","processed_count":0,"rejected_count":0,"queue_length":0,"mean_latency_ms":0,"last_error":"","status_time_ns":1}}\n' >>"$f"
  echo "$f"
}
# attack NAME CREDENTIALS...: plays the forged samples into run NAME's partition once the honest
# readers matched: metrics and decoder on aben/instruction, metrics on aben/run_control, and
# encoder, decoder and metrics on aben/component_status (else the ghost's heartbeat can go out
# before the decoder's reader matched, and is gone with the player). Its exit status and output
# in $WORK/attack-NAME.{rc,log}.
attack() {
  local name="$1" f
  f="$(forge "$name")"
  (
    set +e
    "$BIN/aben-inspect" --partition "$PARTITION" play "$f" --speed 0 \
      --wait-readers aben/instruction=2,aben/run_control=1,aben/component_status=3 --wait-timeout 10 >"$WORK/attack-$name.log" 2>&1
    echo $? >"$WORK/attack-$name.rc"
  ) &
  ATTACK_PID=$!
  BG+=("$ATTACK_PID")
}

# Slow runs for the attacks (about 5 s of queries): the attacker has time to join.
SLOW=$(awk "BEGIN { r = $LIMIT / 5; print (r < 1 ? 1 : r) }")

# 0. Clean run: the reference report.
run clean SECURE=0
finished clean || exit 1
CLEAN="$(summary clean)"
grep -q "^== aben-metrics: run clean (" "$WORK/clean.out" || { fail "clean run: no metric table"; exit 1; }
log "clean run: $(head -1 <<<"$CLEAN")"

# 1. Secure run, credentials made by the script on first use.
run secure SECURE=1 SECURITY_DIR="$WORK/creds"
finished secure && same_report secure && pass "SECURE=1 run: same report as the clean run"
grep -q "made new DDS Security credentials .* in $WORK/creds" "$WORK/secure.out" ||
  fail "SECURE=1 run: no log line saying where the credentials were made"
# The permissions name the identity by its subject, exactly.
subject="$(openssl x509 -in "$WORK/creds/decoder/cert.pem" -noout -subject -nameopt RFC2253 2>&1)"
grep -qF "<subject_name>${subject#subject=}</subject_name>" "$WORK/creds/decoder/permissions.xml" ||
  fail "the decoder's permissions do not name its certificate's subject ($subject)"

# Control: the attack on a plain run changes its report (else the check below proves nothing).
run control SECURE=0 RATE="$SLOW"
attack control
wait "$RUN_PID" || true  # the forged RUN_END makes a plain run incomplete: pipeline.sh exits 3
wait "$ATTACK_PID" || true
if [ "$(cat "$WORK/attack-control.rc")" != 0 ]; then
  fail "control: the attacker did not get through on a plain run: $(cat "$WORK/attack-control.log")"
elif [ "$(summary control 2>&1)" = "$CLEAN" ]; then
  fail "control: the forged samples left a plain run's report unchanged; the attack proves nothing"
else
  pass "control: on a plain run the same attack changes the report"
fi
if grep -q "decoder#ghost" "$WORK/control/decoder1.log"; then
  pass "control: on a plain run the forged heartbeat reaches the decoder"
else
  fail "control: the forged heartbeat did not reach the decoder of a plain run; the attack proves nothing"
fi

# 2 and 3. Secure run under attack.
run attacked SECURE=1 SECURITY_DIR="$WORK/creds" RATE="$SLOW"
attack attacked
# The run's topics, seen without credentials and with the inspect identity. The run's processes
# are told apart by pid ("host (program pid)" in the list): other runs may share the topics.
sleep 1
RUN_KIDS="$(pgrep -P "$RUN_PID" -d ' ' 'aben-(metrics|encoder|decoder|capture)' || true)"
"$BIN/aben-inspect" list --json --wait 2 >"$WORK/list-plain.json" 2>"$WORK/list-plain.err" || true
source "$SRC/launch_scripts/security.sh"  # aben_security_uri (SECURE and SECURITY_DIR given here)
as() { SECURE=1 SECURITY_DIR="$WORK/creds" aben_security_uri "$1"; }
CYCLONEDDS_URI="$(as inspect)" "$BIN/aben-inspect" list --json --wait 2 >"$WORK/list-inspect.json" 2>"$WORK/list-inspect.err" || true
# The decoder and metrics identities publishing what is not theirs, in the run's partition.
printf '{"topic":"aben/fetch_query","t_ns":0,"sample":{"request_id":"attacked/99","run_id":"attacked","seq":99,"sample_id":"forged","image":{"encoding":"rgb8","width":2,"height":2,"data":"AAAAAAAAAAAAAAAA"},"target":[0,0,1,1],"source":[0,0,2,2],"references":["forged"],"scene_graph_json":"","capture_time_ns":1}}\n' >"$WORK/forged-query.jsonl"
printf '{"topic":"aben/run_control","t_ns":0,"sample":{"run_id":"attacked","kind":"end","query_count":3,"description":"forged","time_ns":1}}\n' >"$WORK/forged-end.jsonl"
insider() {  # insider ROLE FILE: plays FILE as ROLE; prints its exit status and error
  local rc=0
  CYCLONEDDS_URI="$(as "$1")" "$BIN/aben-inspect" --partition "$PARTITION" play "$2" --speed 0 \
    --wait-readers 1 --wait-timeout 5 >"$WORK/insider.out" 2>"$WORK/insider.err" || rc=$?
  echo "rc=$rc $(tr '\n' ' ' <"$WORK/insider.err")"
}
DEC_QUERY="$(insider decoder "$WORK/forged-query.jsonl")"
DEC_END="$(insider decoder "$WORK/forged-end.jsonl")"
MET_QUERY="$(insider metrics "$WORK/forged-query.jsonl")"
finished attacked && same_report attacked && pass "SECURE=1 run under attack: same report as the clean run"
if grep -q "decoder#ghost" "$WORK/attacked/decoder1.log"; then
  fail "SECURE=1 run under attack: the forged heartbeat reached the decoder"
else
  pass "SECURE=1 run under attack: the forged heartbeat did not reach the decoder"
fi
wait "$ATTACK_PID" || true
if [ "$(cat "$WORK/attack-attacked.rc")" = 0 ]; then
  fail "attacker without credentials published into the secure run: $(cat "$WORK/attack-attacked.log")"
elif ! grep -q "reader(s) on 'aben/" "$WORK/attack-attacked.log"; then
  fail "attacker without credentials failed, but not for want of readers: $(cat "$WORK/attack-attacked.log")"
else
  pass "attacker without credentials matched no reader: $(grep -o "play: no .*" "$WORK/attack-attacked.log")"
fi
# The run's processes in a `list --json` (their pids among the endpoints' "host (program pid)").
run_pids_in() {
  /usr/bin/python3 - "$1" "$RUN_KIDS" <<'EOF'
import json, re, sys
kids = set(sys.argv[2].split())
try:
    topics = json.load(open(sys.argv[1]))
except Exception:
    topics = []
seen = {m.group(1) for t in topics for h in t["hosts"] for m in [re.search(r" (\d+)\)$", h)] if m}
print(" ".join(sorted(kids & seen)))
EOF
}
[ -n "$RUN_KIDS" ] || fail "the secure run's processes were gone before the lists"
seen_plain="$(run_pids_in "$WORK/list-plain.json")"
seen_inspect="$(run_pids_in "$WORK/list-inspect.json")"
if [ -n "$seen_plain" ]; then
  fail "aben-inspect list without credentials sees endpoints of the secure run's processes $seen_plain"
else
  pass "aben-inspect list without credentials sees nothing of the secure run (only its own writers)"
fi
if [ -n "$seen_inspect" ]; then
  pass "aben-inspect list with the inspect identity sees the run's processes $seen_inspect"
else
  fail "aben-inspect list with the inspect identity did not see the run ($RUN_KIDS): $(cat "$WORK/list-inspect.err")"
fi
for check in "decoder aben/fetch_query:$DEC_QUERY" "decoder aben/run_control:$DEC_END" "metrics aben/fetch_query:$MET_QUERY"; do
  what="${check%%:*}" got="${check#*:}"
  if [[ $got == rc=0* ]] || [[ $got != *"Not Allowed By Security"* ]]; then
    fail "$what: publishing was not refused by security ($got)"
  else
    pass "$what: refused (${got#*error: })"
  fi
done

# A credentials folder missing a role's files: the script stops before starting anything.
mkdir -p "$WORK/partial"
cp "$WORK/creds/ca.pem" "$WORK/creds/governance.p7s" "$WORK/creds/roles.txt" "$WORK/partial/"
if SECURE=1 SECURITY_DIR="$WORK/partial" OUT="$WORK/partial-run" bash "$SRC/launch_scripts/pipeline.sh" >"$WORK/partial.out" 2>&1; then
  fail "SECURE=1 with incomplete credentials: pipeline.sh succeeded"
elif ! grep -q "partial/capture/cert.pem is missing" "$WORK/partial.out"; then
  fail "SECURE=1 with incomplete credentials: no message naming the missing file: $(tail -3 "$WORK/partial.out")"
else
  pass "SECURE=1 with incomplete credentials: refused, naming $WORK/partial/capture/cert.pem"
fi

[ "$FAILED" = 0 ] && log "all checks passed"
exit "$FAILED"
