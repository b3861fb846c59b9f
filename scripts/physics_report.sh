#!/usr/bin/env bash
# Regenerates docs/physics.md: runs the physics tests of the simulator and tabulates every
# validation they record (theory value, simulated value, Monte-Carlo error, tolerance).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
"$here/scripts/build.sh" >/dev/null
mkdir -p "$here/build/physics"
json="$here/build/physics/test_sim.json"
"$here/build/golden_model/sim/test_sim" --gtest_output=json:"$json" >/dev/null
/usr/bin/python3 "$here/scripts/physics_report.py" "$json" "$here/docs/physics.md"
echo "wrote docs/physics.md"
