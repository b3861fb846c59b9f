#!/usr/bin/env bash
# Regenerates docs/results/hardware.md and hardware.json: sets up, builds, then synthesises the
# CARMEN data path for the iCE40 UP5K (Yosys + nextpnr, placed and routed) and the Xilinx
# 7-series (Yosys, synthesis only) with scripts/hardware_report.py. About 25 minutes on two cores,
# most of it the 216-lane Xilinx synthesis. Usage: scripts/hardware_report.sh [report options]
# (e.g. --only up5k_l4,xc7_l8; see scripts/hardware_report.py --help).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
"$here/scripts/build.sh"
/usr/bin/python3 "$here/scripts/hardware_report.py" --build "$here/build" "$@"
