#!/usr/bin/env bash
# Installs every Debian package aben needs (idempotent, non-interactive), then
# configures and builds in Release with -j2.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
aben_install_packages
aben_install_node  # node and npm, only when node is missing (tests/mcap)
aben_build
