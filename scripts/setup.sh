#!/usr/bin/env bash
# Installs every Debian package carmen needs. Idempotent; silent when everything is present.
#   scripts/setup.sh          build, tests, scripts
#   scripts/setup.sh --bench  also PyTorch, for the side-by-side training benchmark
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libfftw3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libcfitsio-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  verilator yosys nextpnr-ice40 fpga-icestorm
  python3 python3-numpy python3-matplotlib python3-yaml parallel
  clang libclang-rt-14-dev z3 boolector valgrind
)

if [ "${1:-}" = "--bench" ]; then
  PACKAGES+=(python3-torch)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "setup: installing ${missing[*]}" >&2
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
