#!/usr/bin/env bash
# The main job of aben (the README's first command): installs and builds what is missing,
# makes the default simulated data set, and evaluates its test split with the shipped model
# (models/aben-cpu.ckpt, models/backbone.ckpt) through the four DDS processes on this host.
# Options are environment variables, see launch_scripts/pipeline.sh.
exec bash "$(dirname "${BASH_SOURCE[0]}")/pipeline.sh" "$@"
