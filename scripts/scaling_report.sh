#!/usr/bin/env bash
# Regenerates docs/results/scaling.md: `carmen hwmodel --json` for CANARY, a 10 m MOAO and an
# ELT MOAO (scripts/scaling_report.py), a second or two once carmen is built. Builds the carmen
# target first if BUILD has none. Usage: scripts/scaling_report.sh [BUILD (default ./build)]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
if [[ ! -x "$build/host/carmen" ]]; then
  cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" -j "$(nproc)" --target carmen
fi
/usr/bin/python3 "$here/scripts/scaling_report.py" --carmen "$build/host/carmen"
