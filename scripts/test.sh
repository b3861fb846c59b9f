#!/usr/bin/env bash
# Sets up, builds and runs the default test suite (everything not labelled slow or synth).
# Slow tests: ctest --test-dir build -L slow
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
"$here/scripts/build.sh"
ctest --test-dir "$here/build" --output-on-failure -j "$(nproc)" -LE "slow|synth"
