#!/usr/bin/env bash
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer, then every libFuzzer target
# of tests/fuzz/ for FUZZ_SECONDS each, two at a time (docs/reliability-fuzzing.md). One clang
# build in $ABEN_BUILD (default build-sanitize/) with -DABEN_SANITIZE=address,undefined
# -DABEN_FUZZ=ON at -O1: only what `ctest -L unit` needs, and the fuzz targets.
#   bash launch_scripts/run_sanitizers.sh                   # CI: 60 s per fuzz target
#   FUZZ_SECONDS=600 bash launch_scripts/run_sanitizers.sh  # longer fuzzing
#   ABEN_SKIP_UNIT=1 / ABEN_SKIP_FUZZ=1                      # only one of the two parts
# Fails on a failing unit test, a sanitizer report, or any fuzzer finding (crash, leak, undefined
# behaviour, an exception type the parser does not document, a timeout or running out of memory);
# the input that caused it is kept in $ABEN_BUILD/fuzz-findings/ with the fuzzer's log.
set -euo pipefail
export ABEN_BUILD="${ABEN_BUILD:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/build-sanitize}"
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
FUZZ_SECONDS="${FUZZ_SECONDS:-60}"
start=$(date +%s)
elapsed() { echo "$(($(date +%s) - start)) s"; }

aben_install_packages --tests  # clang-14 and libclang-rt-14-dev are among the test packages

# Sanitizer runtime options, for the build too: gtest_discover_tests runs every test binary.
# halt_on_error/abort_on_error: the first report fails the test (and leaves a core-less abort);
# detect_leaks: LeakSanitizer at exit; strict_init_order: static initialisers that read other
# translation units' statics. No suppression file: add one here, with the reason, only for a
# report inside a third-party library (OpenBLAS, ICU and Cyclone DDS have not tripped them).
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:abort_on_error=1"
# The one third-party report so far: OpenCV's gPhoto2 backend, probed by every
# cv::VideoCapture::open (the capture tests open image sequences and video files), leaks in
# libgphoto2's USB port plugin (libusb_get_device_list, from gp_camera_autodetect). The plugin is
# unloaded before LeakSanitizer reports, so a suppression cannot name it; the backend is disabled
# instead, which only skips looking for USB cameras.
export OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0
symbolizer=/usr/lib/llvm-14/bin/llvm-symbolizer
[ -x "$symbolizer" ] && export ASAN_SYMBOLIZER_PATH="$symbolizer" UBSAN_SYMBOLIZER_PATH="$symbolizer"

log="$ABEN_BUILD/build.log"
mkdir -p "$ABEN_BUILD"
echo "sanitizers: building in $ABEN_BUILD (clang 14, ASan+UBSan, -O1, -j2); compiler output in $log"
# -O1: the sanitizers' usual level (readable reports, a third of -O3's build time); NDEBUG as in
# the Release build, so the tests check the code that ships. No benchmarks: no test needs them.
flags="-O1 -gline-tables-only -DNDEBUG"
targets=(aben_unit_tests)
[ "${ABEN_SKIP_FUZZ:-0}" = 1 ] || targets+=(aben_fuzz_targets)
if ! { cmake -S "$ABEN_ROOT" -B "$ABEN_BUILD" -DCMAKE_BUILD_TYPE=Release \
         -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
         "-DCMAKE_C_FLAGS_RELEASE=$flags" "-DCMAKE_CXX_FLAGS_RELEASE=$flags" \
         -DABEN_SANITIZE=address,undefined -DABEN_FUZZ=ON -DABEN_NATIVE=OFF -DABEN_BUILD_BENCHMARKS=OFF &&
       cmake --build "$ABEN_BUILD" -j2 --target "${targets[@]}"; } > "$log" 2>&1 < /dev/null; then
  echo "sanitizers: the build failed; first error:" >&2
  grep -m1 -B2 -A6 -E "error:|CMake Error|Error [0-9]|ERROR: " "$log" >&2 || tail -20 "$log" >&2
  echo "sanitizers: full log: $log" >&2
  exit 1
fi
echo "sanitizers: build done after $(elapsed) ($(grep -c 'warning:' "$log" || true) compiler warnings)"

if [ "${ABEN_SKIP_UNIT:-0}" != 1 ]; then
  (cd "$ABEN_BUILD" && ctest -L unit --output-on-failure -j2 --timeout 900)
  echo "sanitizers: unit tests under ASan+UBSan passed after $(elapsed)"
fi
[ "${ABEN_SKIP_FUZZ:-0}" = 1 ] && exit 0

# Each target starts from its seeds (tests/fuzz/corpus/<target>, read-only) and a scratch corpus
# it adds to; a finding stops it with the input saved under fuzz-findings/<target>-crash-*.
aben_trap_cleanup
findings="$ABEN_BUILD/fuzz-findings"
rm -rf "$findings" "$ABEN_BUILD/fuzz-corpus"
mkdir -p "$findings"
# -timeout: one input taking 20 s is a hang; -rss_limit_mb: 2 GB is far above any legitimate input
# of 4 kB (libFuzzer's default -max_len), so more is a runaway allocation.
# Run in the background: exec, so the pid in PIDS (stopped by cleanup) is the fuzzer's own.
fuzz_one() {
  local name=$1 corpus="$ABEN_BUILD/fuzz-corpus/$1" seeds="$ABEN_ROOT/tests/fuzz/corpus/$1"
  mkdir -p "$corpus"
  local dirs=("$corpus")
  [ -d "$seeds" ] && dirs+=("$seeds")
  exec "$ABEN_BUILD/fuzz/$name" -max_total_time="$FUZZ_SECONDS" -timeout=20 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$findings/$name-" "${dirs[@]}" > "$findings/$name.log" 2>&1
}
mapfile -t fuzzers < <(find "$ABEN_BUILD/fuzz" -maxdepth 1 -type f -name 'fuzz_*' -executable -printf '%f\n' | sort)
[ ${#fuzzers[@]} -gt 0 ] || { echo "sanitizers: no fuzz targets in $ABEN_BUILD/fuzz" >&2; exit 1; }
echo "sanitizers: fuzzing ${#fuzzers[@]} targets for ${FUZZ_SECONDS} s each, two at a time"
failed=()
declare -A pid_of=()
report() {  # report NAME STATUS
  local runs
  runs=$(grep -m1 -oE 'stat::number_of_executed_units: *[0-9]+' "$findings/$1.log" | grep -oE '[0-9]+$' || echo "?")
  if [ "$2" -eq 0 ]; then
    echo "sanitizers: $1: no finding in $runs inputs"
  else
    failed+=("$1")
    echo "sanitizers: $1: FINDING (exit $2); log $findings/$1.log; its end:" >&2
    tail -40 "$findings/$1.log" >&2
  fi
}
wait_one() {  # waits for the first of the running fuzzers to end and reports it
  local done_pid status=0 name
  wait -n -p done_pid "${!pid_of[@]}" || status=$?
  name=${pid_of[$done_pid]}
  unset "pid_of[$done_pid]"
  rm -rf "/dev/shm/aben-fuzz-$done_pid"  # the target's scratch files (tests/fuzz/fuzz_support.hpp), left by a crash
  report "$name" "$status"
}
for name in "${fuzzers[@]}"; do
  [ ${#pid_of[@]} -ge 2 ] && wait_one
  fuzz_one "$name" &
  pid_of[$!]=$name
  PIDS+=("$!")
done
while [ ${#pid_of[@]} -gt 0 ]; do wait_one; done
PIDS=()

if [ ${#failed[@]} -gt 0 ]; then
  echo "sanitizers: ${#failed[@]} fuzz target(s) found something: ${failed[*]} (inputs in $findings)" >&2
  exit 1
fi
echo "sanitizers: done after $(elapsed)"
