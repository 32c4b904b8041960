#!/usr/bin/env bash
# Installs what spidar needs on a fresh Debian 12/13 machine: Debian packages for the
# C++ core, PyPI packages for the build, the Python package and the tests.
# Idempotent: installs only what is missing or too old.
# Usage: scripts/install_deps.sh [--wheel | --test | --rl]
#   --wheel  also what scripts/build_wheel.sh needs (auditwheel, patchelf, build)
#   --test   also what the tests need (includes --wheel: the suite runs the repaired wheel)
#   --rl     only Stable-Baselines3 on a CPU torch (optional; scripts/test.sh runs it beside
#            the C++ build: a download, not a compile)
set -euo pipefail

want_tests=0 want_wheel=0
case "${1:-}" in
  --test) want_tests=1; want_wheel=1 ;;
  --wheel) want_wheel=1 ;;
  --rl) want_rl=1 ;;
  "") ;;
  *) echo "usage: $0 [--wheel | --test | --rl]" >&2; exit 2 ;;
esac
PY=${PYTHON:-python3}

# Test-only, optional: Stable-Baselines3 on a CPU build of torch (SB3's checker, make_vec_env and
# the PPO example in tests/python/test_envs_vector.py). PyPI's default torch for Linux carries
# the CUDA libraries (gigabytes): torch comes from PyTorch's CPU index. Without either the SB3
# test is skipped, saying so; the rest of the suite does not need them.
if [ "${want_rl:-0}" = 1 ]; then
  if ! $PY -c "import stable_baselines3, torch" 2>/dev/null; then
    echo "[install_deps] pip install torch (CPU build) stable-baselines3"
    { $PY -m pip install -q --root-user-action=ignore torch --index-url https://download.pytorch.org/whl/cpu &&
      $PY -m pip install -q --root-user-action=ignore stable-baselines3; } ||
      echo "[install_deps] torch (CPU) or stable-baselines3 not installable here: the SB3 test will be skipped" >&2
  fi
  exit 0
fi

debs=(build-essential pkg-config libeigen3-dev libbullet-dev liburdfdom-dev
      libtinyxml2-dev libnlopt-cxx-dev libgtest-dev)
# The wheel's check makes a fresh venv (Debian's own python3 needs python3-venv for that).
if [ "$want_wheel" = 1 ]; then
  $PY -c "import ensurepip" 2>/dev/null || debs+=(python3-venv)
fi
# Test-only: a headless browser for the replay page's screenshots; ccache (scripts/test.sh
# builds the core three times).
[ "$want_tests" = 1 ] && debs+=(chromium ccache)
missing=()
for p in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "[install_deps] apt-get install ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi

# Build requirements (as in pyproject.toml: the tests build without isolation, so the
# installed ones must satisfy its bounds) and the runtime packages.
pips=(pip "setuptools>=77" wheel "cmake>=3.18" "pybind11>=2.11" numpy proxsuite
      matplotlib pandas "pyarrow>=15")
# auditwheel rewrites rpaths with patchelf >= 0.14.5 (Debian 12 has 0.14.3: PyPI's, then).
[ "$want_wheel" = 1 ] && pips+=(auditwheel build "patchelf>=0.14.5")
# Test-only: independent implementations to cross-check against, notebooks; the replay
# viewer and the video writer (the viz extra); the stub generator the stubs are checked with
# and mypy (stubtest, a user's script under --strict);
# the MCAP and rosbag2 writers and readers (the ros extra, spidar export); MuJoCo, to load the
# URDF and spidar.mjcf's model in.
[ "$want_tests" = 1 ] && pips+=(pytest pytest-xdist pin pybullet osqp nlopt nbclient nbformat ipykernel distributed "gymnasium>=1.0"
                                meshcat imageio-ffmpeg pybind11-stubgen "mypy>=1.10" "mcap>=1.1" "mcap-ros2-support>=0.6" "rosbags>=0.11" "mujoco>=3.3")
# Those not installed, or installed at a version outside the bound.
mapfile -t need < <($PY - "${pips[@]}" <<'PYEOF'
import sys
from importlib import metadata
try:
    from packaging.requirements import Requirement
except ImportError:
    from pip._vendor.packaging.requirements import Requirement
for spec in sys.argv[1:]:
    req = Requirement(spec)
    try:
        version = metadata.version(req.name)
    except metadata.PackageNotFoundError:
        print(spec)
        continue
    if not req.specifier.contains(version, prereleases=True):
        print(spec)
PYEOF
)
if [ "${#need[@]}" -gt 0 ]; then
  echo "[install_deps] pip install --upgrade ${need[*]}"
  $PY -m pip install -q --root-user-action=ignore --upgrade "${need[@]}"
fi
