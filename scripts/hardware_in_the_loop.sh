#!/usr/bin/env bash
# The hardware in the loop: regenerates docs/results/hardware_in_the_loop.md (+ JSON, PNG). The
# paper-trained CARMEN (trained first if missing: scripts/paper_weights.sh) quantised at
# configs/precision/default.yaml on 4 lanes, then
#   carmen cosim     2,000 saturating frames through fixed, hls and rtl: mismatches, cycles;
#   carmen evaluate  configs/eval/hardware_in_the_loop.yaml: float CARMEN, carmen_fixed and
#                    carmen_rtl on the same frames of atm1-3 (WFE, paired difference, PSFs);
# and scripts/hil_report.py writes the page. About a minute on 2 cores once CARMEN is trained
# and carmen built (the RTL model is built once, about half a minute).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
"$here/scripts/build.sh" >/dev/null
cd "$here"
carmen="$here/build/host/carmen"
out="$here/build/hil"
source "$here/scripts/paper_weights.sh"
rm -rf "$out/net_l4" "$out/eval"
mkdir -p "$out"
"$carmen" quantize --weights "$weights" --precision configs/precision/default.yaml --lanes 4 \
  --out "$out/net_l4" >&2
"$carmen" cosim --net "$out/net_l4" --backends fixed,hls,rtl --frames 2000 --threads 2 \
  --out "$out/cosim.json" >&2
"$carmen" evaluate --quiet --config configs/eval/hardware_in_the_loop.yaml --weights "$weights" \
  --net "$out/net_l4" --out "$out/eval"
/usr/bin/python3 scripts/hil_report.py "$out" docs/results
echo "wrote docs/results/hardware_in_the_loop.md" >&2
