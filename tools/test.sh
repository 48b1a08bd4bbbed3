#!/usr/bin/env bash
# Sets up and runs every test: gtests (ctest), the gtests again under ASan + UBSan, and pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh --test
PY=${PYTHON:-python3}
PYBIND=$("$PY" -m pybind11 --cmakedir)

echo "== Lint: ruff, mypy, clang-format =="
make lint

echo "== C++ tests (Release) =="
cmake --preset dev -Dpybind11_DIR="$PYBIND" -DHYBRIDMAP_BUILD_PYTHON=OFF >/dev/null
cmake --build --preset dev
ctest --preset dev

echo "== C++ tests under AddressSanitizer + UndefinedBehaviorSanitizer =="
cmake --preset asan >/dev/null
cmake --build --preset asan
ctest --preset asan

echo "== Python tests =="
# Run against the installed package, not the source folder.
"$PY" -m pytest tests/python
