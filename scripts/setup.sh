#!/usr/bin/env bash
# Installs, by name, the Debian 12 packages the build, the tests and the figures need.
# Run as root. Idempotent: does nothing when everything is already installed.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config clang-format clang-14 libclang-rt-14-dev
  libapriltag-dev libeigen3-dev libopencv-dev libyaml-cpp-dev libcli11-dev
  libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libopencv-contrib-dev parallel dpkg-dev
  python3 python3-numpy python3-matplotlib python3-scipy python3-statsmodels
)
# The independent MCAP readers of the CTest check (tools/mcap-check, docs/mcap.md): Node.js
# with npm (Debian's nodejs and npm when no npm is installed), then the locked npm packages
# once (offline afterwards).
if ! command -v npm >/dev/null 2>&1; then
  echo "setup: installing nodejs npm" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends nodejs npm
fi
mcap_check="$(cd "$(dirname "$0")/.." && pwd)/tools/mcap-check"
if [ ! -d "$mcap_check/node_modules" ]; then
  echo "setup: npm ci --prefix tools/mcap-check" >&2
  npm ci --prefix "$mcap_check" --no-audit --no-fund --loglevel=error
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "setup: installing ${missing[*]}" >&2
if [ "$(id -u)" -ne 0 ]; then
  echo "setup: need root to install packages (run: sudo $0)" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
