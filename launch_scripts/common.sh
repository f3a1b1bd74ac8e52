# Sourced by the launch scripts: paths, the loopback DDS config, and the build step.
# Two homes: a source checkout (programs in build/bin, built here when missing), or an install
# (<prefix>/share/aben/launch_scripts: programs in <prefix>/bin, nothing built, and data sets and
# runs under ${XDG_DATA_HOME:-$HOME/.local/share}/aben, never under the prefix).
ABEN_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -f "$ABEN_ROOT/CMakeLists.txt" ]; then
  ABEN_INSTALLED=0
  ABEN_BUILD="${ABEN_BUILD:-$ABEN_ROOT/build}"
  ABEN_BIN="$ABEN_BUILD/bin"
  ABEN_WORK="$ABEN_ROOT"
else
  ABEN_INSTALLED=1
  ABEN_BIN="$(cd "$ABEN_ROOT/../../bin" && pwd)"
  ABEN_WORK="${XDG_DATA_HOME:-$HOME/.local/share}/aben"
fi
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$ABEN_ROOT/launch_scripts/cyclonedds-loopback.xml}"

# The Debian packages aben needs. To build and run (the main job): compilers, libraries (with
# Boost.Math for the paper table's t-tests, common/stats), the WordNet data METEOR reads, procps
# for the scripts' process handling, and openssl to make the
# DDS Security credentials of SECURE=1 (launch_scripts/make_security.sh).
ABEN_DEBIAN_PACKAGES=(
  cmake g++ make pkg-config
  cyclonedds-dev cyclonedds-tools
  libeigen3-dev libopenblas-dev libopencv-dev
  libcli11-dev libgtest-dev nlohmann-json3-dev
  libstemmer-dev wordnet-base libicu-dev libboost-math-dev
  procps openssl
)
# Only for the tests: network namespaces (iproute2), what `cpack -G DEB` runs to compute the
# .deb's Depends (dpkg-shlibdeps from dpkg-dev, file), and torchvision's ResNet-50 with OpenCV's
# Python binding for the check of the ONNX backbone (tests/vision/resnet50_test.py; torch is also
# benchmarks/compare_pytorch.sh's reference), clang-format 14 for launch_scripts/check_format.sh,
# and for launch_scripts/run_sanitizers.sh clang 14 with its sanitizer and libFuzzer runtimes
# (libclang-rt-14-dev) and llvm-symbolizer (llvm-14) for readable reports; Fast DDS and its type
# generator fastddsgen (it brings its Java runtime) for the ROS 2 peer of tests/ros2.
ABEN_TEST_DEBIAN_PACKAGES=(iproute2 dpkg-dev file python3-torch python3-torchvision python3-opencv python3-numpy
  clang-format-14 clang-14 libclang-rt-14-dev llvm-14 libfastrtps-dev fastddsgen)

# aben_install_packages [--tests]: installs what is missing (apt-get, as root or with sudo).
aben_install_packages() {
  [ "$ABEN_INSTALLED" = 1 ] && return 0  # the .deb's Depends brought them
  local wanted=("${ABEN_DEBIAN_PACKAGES[@]}")
  [ "${1:-}" = "--tests" ] && wanted+=("${ABEN_TEST_DEBIAN_PACKAGES[@]}")
  local missing=()
  for p in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "aben: installing Debian packages: ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

# aben_install_node: Node.js and npm for the MCAP test's Foxglove readers (tests/mcap/js, installed
# from the npm registry by `npm ci` at test time). Debian's nodejs and npm are installed only when
# no node is on PATH: a machine that has its own (NodeSource's node 20, which bundles npm) keeps it.
aben_install_node() {
  [ "$ABEN_INSTALLED" = 1 ] && return 0
  if command -v node >/dev/null 2>&1; then
    command -v npm >/dev/null 2>&1 ||
      echo "aben: node is on PATH but npm is not; the MCAP test (tests/mcap) needs npm" >&2
    return 0
  fi
  echo "aben: installing Debian packages: nodejs npm"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends nodejs npm
}

# Prints "aben: build N%" at each quarter the build's "[ NN%]" lines pass (nothing when the
# build starts complete).
aben_build_progress() {
  local line pct mark=-1
  while IFS= read -r line; do
    [[ $line =~ ^\[\ *([0-9]+)%\] ]] || continue
    pct=${BASH_REMATCH[1]}
    [ "$mark" -lt 0 ] && mark=$(((pct / 25 + 1) * 25))
    while [ "$pct" -ge "$mark" ] && [ "$mark" -le 100 ]; do
      echo "aben: build ${mark}%"
      mark=$((mark + 25))
    done
  done
}

# Configures and builds quietly: a few progress lines here, the compiler's output in
# $ABEN_BUILD/build.log; on a failure, the first error and the log's path. Extra CMake options
# come from ABEN_CMAKE_ARGS (a string, split on spaces).
aben_build() {
  [ "$ABEN_INSTALLED" = 1 ] && return 0
  local -
  set -o pipefail  # the build's status, not tee's
  mkdir -p "$ABEN_BUILD"
  local log="$ABEN_BUILD/build.log"
  echo "aben: building in $ABEN_BUILD (Release, -j2); compiler output in $log"
  # shellcheck disable=SC2086
  if ! { cmake -S "$ABEN_ROOT" -B "$ABEN_BUILD" -DCMAKE_BUILD_TYPE=Release ${ABEN_CMAKE_ARGS:-} &&
         cmake --build "$ABEN_BUILD" -j2; } 2>&1 < /dev/null | tee "$log" | aben_build_progress; then
    echo "aben: the build failed; first error:" >&2
    grep -m1 -B2 -A6 -E "error:|CMake Error|Error [0-9]" "$log" >&2 || tail -20 "$log" >&2
    echo "aben: full log: $log" >&2
    return 1
  fi
  echo "aben: build done ($(grep -c 'warning:' "$log" || true) compiler warnings)"
}

# Processes a launch script starts go into PIDS; cleanup stops them all, by pid (SIGTERM, then
# SIGKILL after 10 s). aben_trap_cleanup runs it on exit, Ctrl-C and SIGTERM.
PIDS=()
cleanup() {
  local pid
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for _ in $(seq 100); do
    local alive=0
    for pid in "${PIDS[@]}"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [ "$alive" -eq 0 ] && break
    sleep 0.1
  done
  for pid in "${PIDS[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  PIDS=()
}
aben_trap_cleanup() {
  trap cleanup EXIT
  trap 'exit 130' INT
  trap 'exit 143' TERM
}

# aben_partition: PARTITION from the environment, else a random one (64 bits from /dev/urandom:
# a pid repeats across hosts and reboots, and two runs sharing a partition mix their data), and
# prints "partition <name>" as the script's first line of output, before any build message.
aben_partition() {
  PARTITION="${PARTITION:-aben-$(od -An -N8 -tx8 /dev/urandom | tr -d ' ')}"
  echo "partition $PARTITION"
}

# The start of the pipeline scripts: the build (unless ABEN_SKIP_BUILD=1) and the defaults of the
# inputs they share, each of which the environment may set.
aben_pipeline_setup() {
  if [ "${ABEN_SKIP_BUILD:-0}" != "1" ]; then
    aben_install_packages
    aben_build
  fi
  DATA="${DATA:-$ABEN_WORK/data/sim}"
  MODEL="${MODEL:-$ABEN_ROOT/models/aben-cpu.ckpt}"
  BACKBONE="${BACKBONE:-$ABEN_ROOT/models/backbone.ckpt}"
  SPLIT="${SPLIT:-test}"
  LIMIT="${LIMIT:-0}"
  LISTENER="${LISTENER:-}"  # a listener file: the decoders rerank the beam with it (then BEAM 8)
  if [ -n "$LISTENER" ]; then BEAM="${BEAM:-8}"; else BEAM="${BEAM:-3}"; fi
  RATE="${RATE:-0}"
}

# aben_require_inputs SCRIPT TOOL...: exits 1, naming SCRIPT, when a TOOL is not built or MODEL or
# BACKBONE is not a file.
aben_require_inputs() {
  local script="$1" tool
  shift
  for tool in "$@"; do
    [ -x "$ABEN_BIN/$tool" ] || { echo "$script: $ABEN_BIN/$tool is missing (build first)" >&2; exit 1; }
  done
  [ -f "$MODEL" ] || { echo "$script: model file $MODEL not found (set MODEL=...)" >&2; exit 1; }
  [ -f "$BACKBONE" ] || { echo "$script: backbone $BACKBONE not found (set BACKBONE=...)" >&2; exit 1; }
  [ -z "${LISTENER:-}" ] || [ -f "$LISTENER" ] || { echo "$script: listener file $LISTENER not found (set LISTENER=...)" >&2; exit 1; }
}

# DDS Security (SECURE=1): aben_security_setup, aben_security_uri.
source "$ABEN_ROOT/launch_scripts/security.sh"
