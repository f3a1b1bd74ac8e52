#!/usr/bin/env bash
# A check of the DDS transport alone: a subscriber, then a publisher sending COUNT (default
# 1000) fetch queries with 640x480 rgb8 images over the loopback config (on PARTITION, default
# random, printed on the first line); prints the subscriber's verified summary (order,
# checksums, rate). Extra arguments go to aben-demo-pub.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
aben_partition  # common.sh: PARTITION (default random), printed first
aben_install_packages
aben_build

COUNT="${COUNT:-1000}"
SUB_OUT="$(mktemp)"
PIDS=()
cleanup() {  # stop every process this script started, by pid
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -f "$SUB_OUT"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

"$ABEN_BIN/aben-demo-sub" --partition "$PARTITION" --count "$COUNT" --idle-timeout 60 >"$SUB_OUT" &
PIDS+=($!)
"$ABEN_BIN/aben-demo-pub" --partition "$PARTITION" --count "$COUNT" "$@" &
PIDS+=($!)
pub_status=0 sub_status=0
wait "${PIDS[1]}" || pub_status=$?
wait "${PIDS[0]}" || sub_status=$?
PIDS=()
cat "$SUB_OUT"
[ "$pub_status" -eq 0 ] && [ "$sub_status" -eq 0 ]
