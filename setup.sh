#!/usr/bin/env bash
# One command on a fresh Debian 12 machine (as root): install what is missing, build, run the
# seed's case. Re-running it is cheap: apt-get skips what is there, cmake rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")"
PACKAGES=(build-essential cmake libeigen3-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
          libgtest-dev libgmock-dev libbenchmark-dev python3-numpy python3-matplotlib
          pybind11-dev python3-pybind11 python3-pytest python3-pandas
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
# The Python module (docs/python.md): a symlink from Debian's dist-packages to the built file, so
# `/usr/bin/python3 -c "import sinsalign"` works from any directory and every rebuild is picked
# up without installing again. SINSALIGN_PYTHON_SITE overrides the directory.
PYTHON_SITE="${SINSALIGN_PYTHON_SITE:-/usr/lib/python3/dist-packages}"
module="sinsalign$(/usr/bin/python3 -c 'import sysconfig; print(sysconfig.get_config_var("EXT_SUFFIX"))')"
if [ -f "build/$module" ]; then
  mkdir -p "$PYTHON_SITE"
  ln -sfn "$PWD/build/$module" "$PYTHON_SITE/$module"
  (cd / && PYTHONPATH="$PYTHON_SITE" /usr/bin/python3 -c "import sinsalign") ||
    { echo "setup.sh: the Python module does not import from $PYTHON_SITE" >&2; exit 1; }
fi
if [ "${1:-}" != "--build-only" ]; then
  ./build/sinsalign align scenarios/seed.toml --json build/seed.json
fi
