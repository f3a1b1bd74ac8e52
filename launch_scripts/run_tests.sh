#!/usr/bin/env bash
# The whole test suite: installs and builds what is missing, then runs every test with CTest.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
aben_install_packages --tests
aben_install_node  # node and npm, only when node is missing (tests/mcap)
aben_build
cd "$ABEN_BUILD"
ctest --output-on-failure -j2 --timeout 900 "$@"
