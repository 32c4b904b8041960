#!/usr/bin/env bash
# The whole test suite on a fresh machine: install what is missing, build and run the
# C++ tests (CTest), install the Python package, run pytest (incl. the notebooks).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh --test
PY=${PYTHON:-python3}
jobs=$(nproc 2>/dev/null || echo 2)

echo "== C++ core and tests (Python off)"
cmake -S . -B build/cpp -DCMAKE_BUILD_TYPE=Release -DSPIDAR_BUILD_PYTHON=OFF -DSPIDAR_BUILD_TESTS=ON
cmake --build build/cpp -j "$jobs"
(cd build/cpp && ctest --output-on-failure -j "$jobs")

echo "== Python package"
$PY -m pip install -q --root-user-action=ignore --no-build-isolation .
echo "== pytest"
$PY -m pytest -q tests/python
