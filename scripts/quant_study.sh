#!/usr/bin/env bash
# The quantisation-error study: regenerates docs/results/quantisation.md (+ JSON, PNG plots and
# the chosen precision files) from configs/qstudy/default.yaml. Uses the CARMEN weights of
# scripts/reproduce_paper.sh (build/carmen/carmen_paper.json) and trains them first (about 2
# minutes) if they are missing. About 3 minutes on this machine (2 cores) once trained.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
"$here/scripts/build.sh" >/dev/null
cd "$here"
carmen="$here/build/host/carmen"
weights="$here/build/carmen/carmen_paper.json"
out="$here/build/qstudy"
if [ ! -f "$weights" ]; then
  mkdir -p "$here/build/carmen" "$here/build/paper"
  echo "== training CARMEN on the paper's training set (weights missing)" >&2
  "$carmen" simulate --quiet --config configs/training/carmen_paper.yaml \
    --out "$here/build/paper/train_1000.ds"
  "$carmen" train --quiet --data "$here/build/paper/train_1000.ds" --epochs 200 --out "$weights"
fi
t0=$(date +%s)
build/host/carmen qstudy --config configs/qstudy/default.yaml --weights build/carmen/carmen_paper.json \
  --out build/qstudy
echo "qstudy: $(( $(date +%s) - t0 )) s" >&2
mkdir -p docs/results
cp "$out/quantisation.md" "$out/quantisation.json" "$out/quantisation_bits.png" \
  "$out/quantisation_sigmoid.png" "$out/precision_absolute.yaml" "$out/precision_relative.yaml" \
  docs/results/
echo "wrote docs/results/quantisation.md; configs/precision/default.yaml is" \
  "docs/results/precision_absolute.yaml (compare them after a rerun)" >&2
