#!/usr/bin/env bash
# Sets up, builds and runs the default test suite (scripts/ctest_default.sh: everything not
# labelled slow, synth, long, sanitize or formal).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
"$here/scripts/build.sh"
"$here/scripts/ctest_default.sh" "$here/build"
