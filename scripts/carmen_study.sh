#!/usr/bin/env bash
# Issue 15's design study: when does a neural tomographic reconstructor earn its place?
# Runs every stage into OUT and regenerates docs/results/carmen_study.md from it
# (scripts/carmen_study.py). So far the stages before any network (the two gaps, stale L+A),
# about 12 minutes on this machine (2 cores).
# Usage: scripts/carmen_study.sh [--carmen BIN] [--out DIR] [--docs DIR]
#   --carmen BIN  run this carmen, without setup and build (what a ctest does)
#   --out DIR     the run's data, commands.txt and timings (default build/study)
#   --docs DIR    where carmen_study.md goes (default docs/results)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
carmen="" out="$here/build/study" docs="$here/docs/results"
while [ $# -gt 0 ]; do
  case "$1" in
    --carmen) carmen="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --docs) docs="$2"; shift 2 ;;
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
  printf '%s\t%s\t%s\n' "$name" "$(( $(date +%s) - t0 ))" "${*/#$here\//}" >> "$log"
}

# Before any network: gap 1 (the linear MMSE on each prior against L+A on the true profile),
# gap 2 (what the diffractive WFS and noise cost L+A) and stale L+A (a layer moved).
step gaps "$carmen" evaluate --quiet --config configs/eval/study_gaps.yaml --out "$out/gaps"
step noise_gap "$carmen" evaluate --quiet --config configs/eval/study_noise_gap.yaml \
  --out "$out/noise_gap"
step stale "$carmen" evaluate --quiet --config configs/eval/study_stale.yaml --out "$out/stale"

/usr/bin/python3 scripts/carmen_study.py "$out" "$docs"
echo "wrote $docs/carmen_study.md" >&2
