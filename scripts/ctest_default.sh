#!/usr/bin/env bash
# Runs the default test selection of a build tree: every test not labelled slow, synth, long,
# sanitize or formal (each of those runs by `ctest --test-dir build -L <label>`; see README).
# The one place that selection is written; scripts/test.sh, test_without_verilator.sh and
# test_sanitize.sh run it. Usage: scripts/ctest_default.sh <build dir> [ctest options...]
set -euo pipefail
build="$1"
shift
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" -LE "slow|synth|long|sanitize|formal" "$@"
