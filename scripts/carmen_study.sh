#!/usr/bin/env bash
# Issue 15's design study: when does a neural tomographic reconstructor earn its place?
# Runs every stage into OUT and regenerates docs/results/carmen_study.md from it
# (scripts/carmen_study.py). So far the stages before any network (the two gaps, stale L+A) and
# the first networks, 12 to 13 minutes on this machine (2 cores).
# Usage: scripts/carmen_study.sh [--carmen BIN] [--out DIR] [--docs DIR]
#   --carmen BIN  run this carmen, without setup and build (what a ctest does)
#   --out DIR     the run's data, commands.txt and timings (default build/study)
#   --docs DIR    where carmen_study.md goes (default docs/results)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
carmen="" out="$here/build/study" docs="$here/docs/results"
absolute() { case "$1" in /*) printf '%s' "$1" ;; *) printf '%s/%s' "$PWD" "$1" ;; esac; }
while [ $# -gt 0 ]; do
  case "$1" in
    --carmen|--out|--docs)
      if [ $# -lt 2 ]; then echo "carmen_study.sh: $1 needs a value" >&2; exit 2; fi
      case "$1" in
        --carmen) carmen="$(absolute "$2")" ;;
        --out) out="$(absolute "$2")" ;;
        --docs) docs="$(absolute "$2")" ;;
      esac
      shift 2 ;;
    *) echo "carmen_study.sh: unknown argument '$1' (see the header for the usage)" >&2; exit 2 ;;
  esac
done
if [ -z "$carmen" ]; then
  "$here/scripts/setup.sh"
  "$here/scripts/build.sh" >/dev/null
  carmen="$here/build/host/carmen"
fi
cd "$here"
mkdir -p "$out" "$docs"
log="$out/commands.txt"
: > "$log"
step() {  # step NAME COMMAND...: runs it and logs NAME, its wall time and the command
  local name="$1"; shift
  local t0; t0=$(date +%s)
  echo "== $name" >&2
  "$@"
  local cmd; cmd="$(printf '%q ' "$@")"
  printf '%s\t%s\t%s\n' "$name" "$(( $(date +%s) - t0 ))" "${cmd//"$here/"/}" >> "$log"
}

# Before any network: gap 1 (the linear MMSE on each prior against L+A on the true profile),
# gap 2 (what the diffractive WFS and noise cost L+A) and stale L+A (a layer moved).
step gaps "$carmen" evaluate --quiet --config configs/eval/study_gaps.yaml --out "$out/gaps"
step noise_gap "$carmen" evaluate --quiet --config configs/eval/study_noise_gap.yaml \
  --out "$out/noise_gap"
step stale "$carmen" evaluate --quiet --config configs/eval/study_stale.yaml --out "$out/stale"

# The first networks: each prior simulated once, so that its network and its linear MMSE learn
# on the same frames; the paper's width (216 hidden, sigmoid), Adam, validation on whole
# profiles; on the multi-layer prior also three seeds and twice the width.
mkdir -p "$out/data" "$out/nets"
step sim_single "$carmen" simulate --quiet --config configs/training/carmen_paper.yaml \
  --frames 300 --out "$out/data/single.ds"
for p in ground_moving multi; do
  step "sim_$p" "$carmen" simulate --quiet --config "configs/training/prior_$p.yaml" \
    --out "$out/data/$p.ds"
done
nets=() priors=()
train() {  # train NAME DATA [carmen train options]
  local name="$1" data="$2"; shift 2
  step "train_$name" "$carmen" train --quiet --data "$out/data/$data.ds" --validation-by case \
    --out "$out/nets/$name.json" "$@"
  nets+=(--network "$name=$out/nets/$name.json")
}
for p in single ground_moving multi; do
  train "${p}_w216" "$p"
  priors+=(--linear-prior "$p=$out/data/$p.ds" --paired "linear_prior_$p")
done
for seed in 2 3; do train "multi_w216_seed$seed" multi --seed "$seed"; done
train multi_w432 multi --hidden 432
step nets "$carmen" evaluate --quiet --config configs/eval/study_nets.yaml --out "$out/nets_eval" \
  "${priors[@]}" "${nets[@]}"

# What each width costs the data path (carmen hwmodel: the cycle model, 4 lanes, the UP5K
# build's routed clock, the devices it fits).
mkdir -p "$out/hw"
for h in 216 432; do
  step "hwmodel_w$h" "$carmen" hwmodel --hidden "$h" --json > "$out/hw/w$h.json"
done

/usr/bin/python3 scripts/carmen_study.py "$out" "$docs"
echo "wrote $docs/carmen_study.md" >&2
