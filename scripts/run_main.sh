#!/usr/bin/env bash
# The main job on a fresh machine: install what is missing, install spidar, run it.
# Writes its outputs under results/ (override with OUT=DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
PY=${PYTHON:-python3}
$PY -m pip install -q --root-user-action=ignore --no-build-isolation .
OUT=${OUT:-results}
mkdir -p "$OUT"
cd "$OUT" && $PY -m spidar.cli info
