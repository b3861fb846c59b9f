#!/usr/bin/env bash
# Builds carmen portable (-DCARMEN_NATIVE=OFF: no -march=native, so that valgrind's CPU runs it)
# in a tree of its own, build-portable/ (or $1), and runs a tiny flow under valgrind's memcheck:
# simulate, train, quantize, vectors, evaluate (L+A, the float CARMEN and the integer reference), cosim
# (the integer reference, the HLS and the RTL models carmen builds, themselves under memcheck;
# the compilers it runs are not). Fails if a command fails, memcheck reports an error or a
# definite or indirect leak. Also the ctest test `valgrind` (label sanitize).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(realpath -m "${1:-$here/build-portable}")"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCARMEN_NATIVE=OFF \
  -DCMAKE_DISABLE_FIND_PACKAGE_verilator=ON >/dev/null
cmake --build "$build" -j "$(nproc)" --target carmen
carmen="$build/host/carmen"
work="$build/valgrind"
rm -rf "$work"
mkdir -p "$work"
cd "$work"

# memcheck exits 99 on an error or leak; every command must exit 0.
memcheck() {
  echo "valgrind: carmen $*"
  local rc=0
  valgrind --quiet --error-exitcode=99 --leak-check=full --show-leak-kinds=definite,indirect \
    --errors-for-leak-kinds=definite,indirect --track-origins=yes "$carmen" "$@" || rc=$?
  if [[ $rc -ne 0 ]]; then
    echo "test_valgrind: carmen $* exited $rc (99: memcheck found errors)" >&2
    exit 1
  fi
}

configs="$here/configs"
memcheck simulate --config "$configs/training/reduced.yaml" --frames 5 --threads 2 \
  --out train.ds --quiet
memcheck train --data train.ds --out carmen.json --epochs 3 --threads 2 --quiet
memcheck quantize --weights carmen.json --precision "$configs/precision/default.yaml" --lanes 4 \
  --out net
memcheck vectors --net net --frames 20 --seed 4 --out net.vectors
cat >eval.yaml <<EOF
name: valgrind
frames: 20
seed: 3
cases: [$configs/sim/atm2.yaml]
reconstructors:
  la: {learn_frames: 300}
  carmen: {weights: carmen.json}
EOF
memcheck evaluate --config eval.yaml --hardware fixed --net net --threads 2 --out eval --quiet
memcheck cosim --net net --backends fixed,hls,rtl --frames 20 --model-cache "$build/models" \
  --out "$work/cosim.json" --quiet
echo "test_valgrind: memcheck clean on 6 commands"
