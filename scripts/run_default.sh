#!/usr/bin/env bash
# Sets up, builds and runs the main job on the embedded default configuration:
# `carmen simulate` of the paper's median profile (atm2), printing a summary.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
"$here/scripts/build.sh" >/dev/null
mkdir -p "$here/build/out"
"$here/build/host/carmen" simulate --out "$here/build/out/default_atm2.ds" "$@"
