#!/usr/bin/env bash
# Issue 15's design study: when does a neural tomographic reconstructor earn its place?
# Runs every stage into OUT and regenerates docs/results/carmen_study.md from it
# (scripts/carmen_study.py): the two gaps and stale L+A before any network, the networks on the
# noiseless and the low-light priors, what they cost in hardware, and the best network through
# the data path (quantised, the precision study, co-simulated, evaluated through the RTL).
# About 20 minutes on this machine (2 cores), the build excluded.
# Usage: scripts/carmen_study.sh [--smoke] [--carmen BIN] [--out DIR] [--docs DIR]
#   --smoke       the same stages on a few frames each (configs scaled down by
#                 scripts/study_smoke.py into OUT/configs, training for 3 epochs, no plots, the
#                 hls backend for the RTL, models cached in OUT/models): under a minute, what ctest
#                 carmen_study_smoke runs; its figures mean nothing and its report says so
#   --carmen BIN  run this carmen, without setup and build (what a ctest does)
#   --out DIR     the run's data, commands.txt and timings (default build/study, with --smoke
#                 build/study_smoke)
#   --docs DIR    where carmen_study.md goes (default docs/results, with --smoke OUT/docs)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
carmen="" out="" docs="" smoke=0
absolute() { case "$1" in /*) printf '%s' "$1" ;; *) printf '%s/%s' "$PWD" "$1" ;; esac; }
while [ $# -gt 0 ]; do
  case "$1" in
    --smoke) smoke=1; shift ;;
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
if [ "$smoke" = 1 ]; then
  out="${out:-$here/build/study_smoke}" docs="${docs:-$out/docs}"
else
  out="${out:-$here/build/study}" docs="${docs:-$here/docs/results}"
fi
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

# The configs every stage reads, the study's own or (--smoke) their scaled-down copies; the
# sizes of simulate and train, which take them on the command line.
cfg=configs train_size=() plots=() backends=fixed,hls,rtl hardware=fixed,rtl cache=() mode=()
cosim_frames=2000 hw_frames=(--frames 1000) threads=$(( $(nproc) < 2 ? $(nproc) : 2 ))
if [ "$smoke" = 1 ]; then
  cfg="$out/configs"
  /usr/bin/python3 scripts/study_smoke.py configs "$cfg" eval/study_gaps.yaml \
    eval/study_noise_gap.yaml eval/study_stale.yaml eval/study_nets.yaml \
    eval/study_nets_noise.yaml qstudy/default.yaml
  train_size=(--epochs 3) plots=(--no-plots) backends=fixed,hls hardware=fixed,hls
  cosim_frames=100 hw_frames=() cache=(--model-cache "$out/models") mode=(--smoke)
fi

# Before any network: gap 1 (the linear MMSE on each prior against L+A on the true profile),
# gap 2 (what the diffractive WFS and noise cost L+A) and stale L+A (a layer moved).
step gaps "$carmen" evaluate --quiet "${plots[@]}" --config "$cfg/eval/study_gaps.yaml" --out "$out/gaps"
step noise_gap "$carmen" evaluate --quiet "${plots[@]}" --config "$cfg/eval/study_noise_gap.yaml" \
  --out "$out/noise_gap"
step stale "$carmen" evaluate --quiet "${plots[@]}" --config "$cfg/eval/study_stale.yaml" --out "$out/stale"

# The networks: each prior simulated once, so that its network and its linear MMSE learn on the
# same frames; the paper's width (216 hidden, sigmoid), Adam, validation on whole profiles; on
# the multi-layer prior also three seeds, their ensemble and twice the width.
mkdir -p "$out/data" "$out/nets"
simulate() {  # simulate NAME CONFIG [FRAMES a case; default the config's]
  local name="$1" config="$2" size=()
  if [ "$smoke" = 1 ]; then size=(--frames 2); elif [ $# -gt 2 ]; then size=(--frames "$3"); fi
  step "sim_$name" "$carmen" simulate --quiet --config "$config" --out "$out/data/$name.ds" \
    "${size[@]}"
}
simulate single configs/training/carmen_paper.yaml 300
# The low-light sets: every configs/training/prior_multi_<n>ph.yaml (their photon levels are
# those of configs/eval/study_nets_noise.yaml's cases).
levels=()
for f in configs/training/prior_multi_*ph.yaml; do
  n="${f#configs/training/prior_multi_}"; levels+=("${n%ph.yaml}")
done
for p in ground_moving multi; do simulate "$p" "configs/training/prior_$p.yaml"; done
for n in "${levels[@]}"; do simulate "multi_${n}ph" "configs/training/prior_multi_${n}ph.yaml"; done
nets=() priors=()
train() {  # train NAME DATA [carmen train options]
  local name="$1" data="$2"; shift 2
  step "train_$name" "$carmen" train --quiet --data "$out/data/$data.ds" --validation-by case \
    --out "$out/nets/$name.json" "${train_size[@]}" "$@"
}
entries() {  # entries PRIOR NETWORK...: the evaluate options of a prior's estimators
  priors+=(--linear-prior "$1=$out/data/$1.ds" --paired "linear_prior_$1")
  shift
  for n in "$@"; do nets+=(--network "$n=$out/nets/$n.json"); done
}
ensemble() {  # ensemble NAME MEMBER...: the members merged into one net (carmen ensemble)
  local name="$1" members=(); shift
  for m in "$@"; do members+=(--weights "$out/nets/$m.json"); done
  step "ensemble_$name" "$carmen" ensemble --quiet "${members[@]}" --out "$out/nets/$name.json"
}
seeds() {  # seeds PRIOR: its w216 network at seeds 1-3 and their ensemble PRIOR_ens3
  train "${1}_w216" "$1"
  for seed in 2 3; do train "${1}_w216_seed$seed" "$1" --seed "$seed"; done
  ensemble "${1}_ens3" "${1}_w216" "${1}_w216_seed2" "${1}_w216_seed3"
}
for p in single ground_moving; do train "${p}_w216" "$p"; done
seeds multi
train multi_w432 multi --hidden 432
entries single single_w216
entries ground_moving ground_moving_w216
entries multi multi_w216 multi_w216_seed2 multi_w216_seed3 multi_w432 multi_ens3
step nets "$carmen" evaluate --quiet "${plots[@]}" --config "$cfg/eval/study_nets.yaml" --out "$out/nets_eval" \
  "${priors[@]}" "${nets[@]}"

# Low light: the multi-layer prior through the diffractive WFS at 10 and 30 photons, where the
# measurement is far from linear (three seeds and their ensemble at each); the noiseless
# prior's estimators beside them.
priors=(--linear-prior "multi=$out/data/multi.ds") nets=(--network "multi_w216=$out/nets/multi_w216.json")
for n in "${levels[@]}"; do
  seeds "multi_${n}ph"
  entries "multi_${n}ph" "multi_${n}ph_w216" "multi_${n}ph_w216_seed2" "multi_${n}ph_w216_seed3" \
    "multi_${n}ph_ens3"
done
step nets_noise "$carmen" evaluate --quiet "${plots[@]}" --config "$cfg/eval/study_nets_noise.yaml" \
  --out "$out/nets_noise_eval" "${priors[@]}" "${nets[@]}"

# What each width of the networks costs the data path (carmen hwmodel: the cycle model, 4
# lanes, the UP5K build's routed clock, the devices it fits).
mkdir -p "$out/hw"
widths=$(/usr/bin/python3 -c 'import json, sys
print(*sorted({json.load(open(f))["architecture"]["hidden"] for f in sys.argv[1:]}))' \
  "$out"/nets/*.json)
for h in $widths; do
  step "hwmodel_w$h" "$carmen" hwmodel --hidden "$h" --json > "$out/hw/w$h.json"
done
# ... and what the structures it cannot run yet would cost (a proposed schedule).
step hwmodel_two_layer "$carmen" hwmodel --hidden2 216 --json > "$out/hw/proposed_two_layer.json"
step hwmodel_skip "$carmen" hwmodel --skip --json > "$out/hw/proposed_skip.json"

# The best network the data path runs (scripts/carmen_study.py best: the rule is in the report)
# through it: quantised at the default precision on 4 lanes (its ROM images), the default
# precision study, co-simulated word for word, and evaluated through the RTL beside the float
# network on every case of the evaluation it was chosen in.
chosen=$(/usr/bin/python3 scripts/carmen_study.py best "$out")
read -r best stage <<< "$chosen"
weights="$out/nets/$best.json"
rm -rf "$out/hw/net_l4" "$out/hw/qstudy" "$out/hw/eval"
step quantize "$carmen" quantize --weights "$weights" --precision configs/precision/default.yaml \
  --lanes 4 --out "$out/hw/net_l4"
step qstudy "$carmen" qstudy --quiet "${plots[@]}" --config "$cfg/qstudy/default.yaml" --weights "$weights" \
  --out "$out/hw/qstudy"
step cosim "$carmen" cosim --quiet "${cache[@]}" --net "$out/hw/net_l4" --backends "$backends" \
  --frames "$cosim_frames" --threads "$threads" --out "$out/hw/cosim.json"
step hardware "$carmen" evaluate --quiet "${plots[@]}" --config "$cfg/eval/study_$stage.yaml" \
  "${hw_frames[@]}" "${cache[@]}" --weights "$weights" --net "$out/hw/net_l4" \
  --hardware "$hardware" --out "$out/hw/eval"

/usr/bin/python3 scripts/carmen_study.py report "${mode[@]}" "$out" "$docs"
echo "wrote $docs/carmen_study.md" >&2
