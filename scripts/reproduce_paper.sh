#!/usr/bin/env bash
# Reproduces the paper's experiments and regenerates docs/results/paper.md (tables 2-4 beside
# the paper's values, the sweeps as PNG plots, CARMEN against its training, a discussion).
# About 20-25 minutes on this machine (2 cores); intermediate data in build/paper/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
"$here/scripts/build.sh" >/dev/null
cd "$here"
carmen="$here/build/host/carmen"
out="$here/build/paper"
mkdir -p "$out" "$here/build/carmen"
timings="$out/timings.txt"
: > "$timings"
step() {  # step NAME COMMAND...: runs and logs the wall time
  local name="$1"; shift
  local t0; t0=$(date +%s)
  echo "== $name" >&2
  "$@"
  echo "$name $(( $(date +%s) - t0 ))" >> "$timings"
}

# Training sets: the paper's (1000 screens per altitude), smaller ones for the training study,
# and the noisy one for the noise study.
step sim_train_1000 "$carmen" simulate --quiet --config configs/training/carmen_paper.yaml \
  --out "$out/train_1000.ds"
for n in 100 300; do
  step "sim_train_$n" "$carmen" simulate --quiet --config configs/training/carmen_paper.yaml \
    --frames "$n" --seed 21 --out "$out/train_$n.ds"
done
step sim_train_noise "$carmen" simulate --quiet --config configs/training/carmen_paper_noise.yaml \
  --out "$out/train_noise.ds"

# CARMEN (Adam) and the noise-trained CARMEN.
step train_adam_1000 "$carmen" train --quiet --data "$out/train_1000.ds" --epochs 200 \
  --out build/carmen/carmen_paper.json
step train_noise "$carmen" train --quiet --data "$out/train_noise.ds" --epochs 200 \
  --out build/carmen/carmen_paper_noise.json
# The training study: screens per altitude x optimiser (the paper's per-sample SGD).
for n in 100 300; do
  step "train_adam_$n" "$carmen" train --quiet --data "$out/train_$n.ds" --epochs 200 \
    --out "$out/carmen_adam_$n.json"
done
cp build/carmen/carmen_paper.json "$out/carmen_adam_1000.json"
cp build/carmen/carmen_paper.curve.csv "$out/carmen_adam_1000.curve.csv"
for n in 100 300 1000; do
  step "train_sgd_$n" "$carmen" train --quiet --data "$out/train_$n.ds" --optimizer sgd \
    --epochs 40 --patience 6 --out "$out/carmen_sgd_$n.json"
done

# The experiments.
for cfg in table2 changed_profile table3 table4 seven_layer single_layers r0_sweep L0_sweep \
    photon_sweep; do
  step "eval_$cfg" "$carmen" evaluate --quiet --config "configs/eval/$cfg.yaml" --out "$out/$cfg"
done
for opt in adam sgd; do
  for n in 100 300 1000; do
    step "eval_study_${opt}_$n" "$carmen" evaluate --quiet --config configs/eval/training_study.yaml \
      --weights "$out/carmen_${opt}_$n.json" --out "$out/study_${opt}_$n"
  done
done

/usr/bin/python3 scripts/paper_report.py "$out" docs/results
echo "wrote docs/results/paper.md" >&2
