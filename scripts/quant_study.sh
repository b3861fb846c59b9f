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
out="$here/build/qstudy"
source "$here/scripts/paper_weights.sh"
t0=$(date +%s)
"$carmen" qstudy --config configs/qstudy/default.yaml --weights "$weights" --out "$out"
echo "qstudy: $(( $(date +%s) - t0 )) s" >&2
mkdir -p docs/results
cp "$out/quantisation.md" "$out/quantisation.json" "$out/quantisation_bits.png" \
  "$out/quantisation_sigmoid.png" "$out/precision_absolute.yaml" "$out/precision_relative.yaml" \
  docs/results/
echo "wrote docs/results/quantisation.md; configs/precision/default.yaml is" \
  "docs/results/precision_absolute.yaml (compare them after a rerun)" >&2
