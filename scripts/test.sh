#!/usr/bin/env bash
# Sets up, builds and runs the default test suite: everything not labelled slow, synth, long,
# sanitize or formal (each runs by `ctest --test-dir build -L <label>`; see README).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
"$here/scripts/build.sh"
ctest --test-dir "$here/build" --output-on-failure -j "$(nproc)" -LE "slow|synth|long|sanitize|formal"
