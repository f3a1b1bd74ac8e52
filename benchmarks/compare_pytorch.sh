#!/usr/bin/env bash
# aben against the PyTorch reference (../shared/reference/torch_aben), like with like, in one run
# on this machine: the training step (batch 32, T 16, V 1000, Adam) and the greedy decoding of
# one sample (16 steps) for
#   paper_pooled    aben `paper` preset (2x2 pooling, 3x3 VAB map)  vs  torch `paper_pool3`
#   paper_unpooled  aben `paper --no-pool` (7x7)                     vs  torch `paper`
#   small           aben `--custom 256 128 --no-pool` (7x7)          vs  torch `small`
# The two sides run in alternating rounds (aben first in odd rounds, PyTorch first in even ones,
# ROUNDS=2 by default); each figure is the best of its side over the rounds, with the spread
# (worst best / best best). Prints one JSON document (benchmarks/compare_pytorch.py). aben's
# greedy decoding is also timed with bf16 weights (model_bench --decode-only --precision bf16,
# opt-in, docs/performance.md) against the same fp32 PyTorch figure.
#   ROUNDS=2 TORCH_DIR=../shared/reference/torch_aben ABEN_BUILD=build bash benchmarks/compare_pytorch.sh
# QUICK=1 makes a short check of the script itself (model_bench --quick, 1 timed torch step):
# its figures are too short to report.
# Needs Debian's python3-torch (/usr/bin/python3) and a built model_bench.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
ROUNDS="${ROUNDS:-2}"
TORCH_DIR="${TORCH_DIR:-$ROOT/../shared/reference/torch_aben}"
ABEN_BUILD="${ABEN_BUILD:-$ROOT/build}"
TORCH_ARGS="${TORCH_ARGS:---warmup 2 --steps 4 --reps 20}"
BENCH_ARGS=()
if [ "${QUICK:-0}" = 1 ]; then
  BENCH_ARGS=(--quick)
  TORCH_ARGS="--warmup 1 --steps 1 --reps 3"
fi
BENCH="$ABEN_BUILD/bin/model_bench"
[ -x "$BENCH" ] || { echo "compare_pytorch.sh: $BENCH is missing (build aben first)" >&2; exit 1; }
[ -f "$TORCH_DIR/bench.py" ] || { echo "compare_pytorch.sh: no bench.py in $TORCH_DIR (set TORCH_DIR)" >&2; exit 1; }
/usr/bin/python3 -c "import torch" 2>/dev/null ||
  { echo "compare_pytorch.sh: /usr/bin/python3 has no torch (apt-get install python3-torch)" >&2; exit 1; }

WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT

run_aben() {
  local r=$1
  "$BENCH" "${BENCH_ARGS[@]}" --only paper >"$WORK/aben_paper_pooled_$r.json"
  "$BENCH" "${BENCH_ARGS[@]}" --only paper --no-pool >"$WORK/aben_paper_unpooled_$r.json"
  "$BENCH" "${BENCH_ARGS[@]}" --custom 256 128 --no-pool >"$WORK/aben_small_$r.json"
  local bf16=(--decode-only --precision bf16)
  "$BENCH" "${BENCH_ARGS[@]}" "${bf16[@]}" --only paper >"$WORK/aben_paper_pooled_bf16_$r.json"
  "$BENCH" "${BENCH_ARGS[@]}" "${bf16[@]}" --only paper --no-pool >"$WORK/aben_paper_unpooled_bf16_$r.json"
  "$BENCH" "${BENCH_ARGS[@]}" "${bf16[@]}" --custom 256 128 --no-pool >"$WORK/aben_small_bf16_$r.json"
}
run_torch() {
  local r=$1
  # shellcheck disable=SC2086
  (cd "$TORCH_DIR" && /usr/bin/python3 bench.py --configs paper_pool3,paper,small $TORCH_ARGS) >"$WORK/torch_$r.jsonl"
}

for r in $(seq "$ROUNDS"); do
  echo "compare_pytorch.sh: round $r of $ROUNDS" >&2
  if [ $((r % 2)) -eq 1 ]; then run_aben "$r"; run_torch "$r"; else run_torch "$r"; run_aben "$r"; fi
done
/usr/bin/python3 "$HERE/compare_pytorch.py" "$WORK" "$ROUNDS"
