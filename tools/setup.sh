#!/usr/bin/env bash
# Installs what hybridmap needs on a Debian machine (as root) and pip-installs the package.
#   bash tools/setup.sh          # build deps + the package
#   bash tools/setup.sh --test   # also the test extra (pytest, hypothesis, ruff, mypy, dask[distributed])
set -euo pipefail
cd "$(dirname "$0")/.."

debs=(build-essential cmake ninja-build libeigen3-dev liboctomap-dev libgtest-dev libbenchmark-dev)
[ "${1:-}" = "--test" ] && debs+=(clang-format)
missing=()
for d in "${debs[@]}"; do
  dpkg -s "$d" >/dev/null 2>&1 || missing+=("$d")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

PY=${PYTHON:-python3}
export PIP_BREAK_SYSTEM_PACKAGES=1 PIP_DISABLE_PIP_VERSION_CHECK=1
export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-2}
extras=""
[ "${1:-}" = "--test" ] && extras="[test]"
echo "setup: pip install .${extras}"
"$PY" -m pip install -q ".${extras}"
