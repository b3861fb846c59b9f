#!/usr/bin/env bash
# Configures, builds and tests carmen as a machine without Verilator would (CMake told not to
# find it): everything but the RTL benches must build and pass, the HLS C-simulation benches
# included. Build tree: build-no-verilator/ (or $1). About 10 minutes on 2 cores.
# Also the ctest test `no_verilator` (label slow).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build-no-verilator}"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_DISABLE_FIND_PACKAGE_verilator=ON >/dev/null
cmake --build "$build" -j "$(nproc)"
"$here/scripts/ctest_default.sh" "$build"
