#!/usr/bin/env bash
# README's first command: sets up, builds the carmen binary only (not the test benches and their
# Verilator models: a few minutes on 2 cores) and runs `carmen run` on its embedded default
# (configs/run/default.yaml): CARMEN trained on a reduced single-layer set, quantised at the
# default precision (ROM images), evaluated on atm2 beside LS, L+A and carmen_linear with its
# hardware (the integer reference and the Verilated RTL) in the same Monte-Carlo, and 500 frames
# co-simulated through hls/ and rtl/. Writes carmen-out/ (report.md first); arguments go to
# `carmen run` (--out DIR, --config FILE, --seed S, --force, --quiet).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$here/build" -j "$(nproc)" --target carmen >/dev/null
cd "$here"
"$here/build/host/carmen" run "$@"
