#!/usr/bin/env bash
# The main job on a fresh machine: install what is missing, install spidar, and run the
# paper's seamless experiment (5 creeping-gait cycles, then takeoff and hover). Writes
# metrics.json, log.npz and the figures to results/seamless (override with OUT=DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
PY=${PYTHON:-python3}
$PY -m pip install -q --root-user-action=ignore --no-build-isolation .
OUT=${OUT:-results/seamless}
$PY -m spidar.cli run seamless --out "$OUT"
