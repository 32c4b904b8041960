#!/usr/bin/env bash
# Wheels that install anywhere with glibc >= this machine's: writes to dist/ the sdist and one
# repaired wheel per CPython (cp39 ... cp313, whichever this machine has). Each wheel is built
# from the unpacked sdist (so the sdist is known to be complete), then auditwheel copies the
# libraries _core links (Bullet, urdfdom, tinyxml2, NLopt, console_bridge, ...) into
# spidar_testbed.libs/, points _core's rpath at them and gives the wheel the manylinux tag of
# the oldest glibc policy it meets.
# Usage: scripts/build_wheel.sh [--pythons "3.9 3.13"]
#   --pythons LIST  the CPython versions to build for (the same: SPIDAR_WHEEL_PYTHONS=LIST); a
#                   version named there must be found. Default: every one of 3.9 .. 3.13 found
#                   (scripts/pythons.sh says where it looks).
#   PYTHON=...      the interpreter that makes the sdist and runs auditwheel (default python3)
#   SPIDAR_SKIP_DEPS=1 skips scripts/install_deps.sh when the caller has run it
set -euo pipefail
cd "$(dirname "$0")/.."
wanted=${SPIDAR_WHEEL_PYTHONS:-}
case "${1:-}" in
  --pythons) wanted=${2:?"--pythons needs a list, e.g. \"3.9 3.13\""} ;;
  "") ;;
  *) echo "usage: $0 [--pythons \"3.9 3.13\"]" >&2; exit 2 ;;
esac
[ "${SPIDAR_SKIP_DEPS:-0}" = 1 ] || scripts/install_deps.sh --wheel
PY=${PYTHON:-python3}
source scripts/pythons.sh

# The interpreters: those asked for (each must be there), or all that are there.
pythons=()
if [ -n "$wanted" ]; then
  for v in $wanted; do
    p=$(find_python "$v") || { echo "[build_wheel] no CPython $v found (scripts/pythons.sh says where it looks);" \
                                    "install it or leave it out of --pythons / SPIDAR_WHEEL_PYTHONS" >&2; exit 1; }
    pythons+=("$p")
  done
else
  for v in $SPIDAR_PYTHON_VERSIONS; do
    if p=$(find_python "$v"); then pythons+=("$p")
    else echo "[build_wheel] no CPython $v on this machine: no cp${v/./} wheel"; fi
  done
fi

rm -rf dist build/wheel-raw
mkdir -p dist
$PY -m build --sdist --no-isolation --outdir dist . >/dev/null
sdist=$(ls dist/spidar_testbed-*.tar.gz)
echo "[build_wheel] $sdist"

# Built as a packager builds it: in pip's isolated build environment (the build requirements
# of pyproject.toml, fresh from PyPI), in the tree unpacked from the sdist. Every interpreter
# has its own CMake build there (build/sdist/build/python-cp311, ...; the core's objects are
# the same and come from ccache when it is on); the tree stays (scripts/test.sh installs from
# it once more).
tree=build/sdist
rm -rf "$tree" && mkdir -p "$tree"
tar -xzf "$sdist" -C "$tree" --strip-components=1
# auditwheel runs the patchelf that pip installed beside $PY's scripts.
scripts_dir=$($PY -c 'import sysconfig; print(sysconfig.get_path("scripts"))')
for p in "${pythons[@]}"; do
  tag=$(python_tag "$p")
  start=$SECONDS
  echo "[build_wheel] $tag: $p"
  "$p" -m pip wheel -q --disable-pip-version-check --no-deps -w "build/wheel-raw/$tag" "./$tree"
  PATH="$scripts_dir:$PATH" $PY -m auditwheel repair -w dist build/wheel-raw/"$tag"/spidar_testbed-*.whl
  wheel=$(ls dist/spidar_testbed-*-"$tag"-"$tag"-manylinux*.whl)
  $PY -m auditwheel show "$wheel"
  echo "[build_wheel] $wheel ($(( SECONDS - start )) s)"
done
