#!/usr/bin/env bash
# One command on a fresh Debian 12 machine (as root): install what is missing, build, run the
# seed's case. Re-running it is cheap: apt-get skips what is there, cmake rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")"
PACKAGES=(build-essential cmake libeigen3-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
          libgtest-dev libgmock-dev libbenchmark-dev python3-numpy python3-matplotlib
          libopenmpi-dev openmpi-bin)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
if [ "${1:-}" != "--build-only" ]; then
  ./build/sinsalign align scenarios/seed.toml --json build/seed.json
fi
