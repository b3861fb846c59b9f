#!/usr/bin/env bash
# Configures and builds carmen (Release) into ./build.
# Usage: scripts/build.sh [build dir [CMake options...]]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release "${@:2}" >/dev/null
# The RTL models first: their generated file lists depend on the quantised networks' parameters,
# which CMake picks up by reconfiguring at the start of the full build (testbench/CMakeLists.txt).
targets="$(cmake --build "$build" --target help)"
if [[ "$targets" == *carmen_rtl_verilate* ]]; then
  cmake --build "$build" -j "$(nproc)" --target carmen_rtl_verilate
fi
cmake --build "$build" -j "$(nproc)"
