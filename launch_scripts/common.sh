# Sourced by the launch scripts: paths, the loopback DDS config, and the build step.
ABEN_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ABEN_BUILD="${ABEN_BUILD:-$ABEN_ROOT/build}"
ABEN_BIN="$ABEN_BUILD/bin"
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$ABEN_ROOT/launch_scripts/cyclonedds-loopback.xml}"

# Every Debian package the project needs, to build, test and run.
ABEN_DEBIAN_PACKAGES=(
  cmake g++ make pkg-config git
  cyclonedds-dev cyclonedds-tools
  libeigen3-dev libopenblas-dev libopencv-dev
  libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev
  libstemmer-dev wordnet-base libicu-dev
  iproute2 procps
)

aben_install_packages() {
  local missing=()
  for p in "${ABEN_DEBIAN_PACKAGES[@]}"; do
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

aben_build() {
  cmake -S "$ABEN_ROOT" -B "$ABEN_BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$ABEN_BUILD" -j2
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
