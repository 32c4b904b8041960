#!/usr/bin/env bash
# The whole test suite on a fresh machine: install what is missing, build and run the
# C++ tests (CTest); then, side by side, the C++ tests again under ASan + UBSan (a second
# build, its output in build/asan.log) and the portable wheels (sdist, a wheel from it for the
# oldest and the newest supported CPython and for $PYTHON's, each auditwheel-repaired), each
# checked alone in a fresh venv of its own interpreter, a second build of the same tree (the
# reinstall case) and pytest on the installed wheel (incl. the notebooks); last, the
# sanitizer build's verdict.
# Every compile goes through ccache (build/ccache): the wheel's build, from the unpacked sdist
# in pip's isolated environment, compiles the very core the C++ tests' build just compiled
# (same flags, paths the same relative to each build tree): those are cache hits, and so is
# anything a reinstall recompiles. The sanitizer build spends long stretches on one core (the
# ProxQP translation unit, links): the wheel's steps and pytest fill the other.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh --test
# Stable-Baselines3 and a CPU torch (optional, a download) while the C++ builds compile.
mkdir -p build
scripts/install_deps.sh --rl > build/rl_deps.log 2>&1 &
rl_pid=$!
PY=${PYTHON:-python3}
jobs=$(nproc 2>/dev/null || echo 2)
# Each step's wall time and the CPU time of the processes that ended during it (on a shared
# machine the CPU seconds say what a step costs; the sanitizer build's land in the step during
# which it ends).
mkdir -p build
cpu_file=build/.times
cpu_s() {  # `times` in this shell (in a $(...) subshell it would count that subshell's children)
  times > "$cpu_file"
  cpu=$(awk 'NR == 2 { s = 0; for (i = 1; i <= 2; i++) { split($i, t, /[ms]/); s += 60 * t[1] + t[2] } printf "%d", s }' "$cpu_file")
}
t0=$SECONDS; cpu_s; c0=$cpu
lap() { cpu_s; echo "   ($(( SECONDS - t0 )) s, $(( cpu - c0 )) CPU-s)"; t0=$SECONDS c0=$cpu; }
# The pip builds see these too (CMake reads the launcher from the environment at configure).
export CCACHE_DIR=${CCACHE_DIR:-$PWD/build/ccache} CCACHE_BASEDIR=$PWD
ccache=0
if command -v ccache >/dev/null; then
  ccache=1
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache
  ccache --zero-stats >/dev/null
fi

echo "== C++ core and tests (Python off)"
cmake -S . -B build/cpp -DCMAKE_BUILD_TYPE=Release -DSPIDAR_BUILD_PYTHON=OFF -DSPIDAR_BUILD_TESTS=ON
cmake --build build/cpp -j "$jobs"
(cd build/cpp && ctest --output-on-failure -j "$jobs")
lap

# -O1 with line tables (-g1: stack traces name file and line) and Eigen's assertions on;
# only the test binary. A finding aborts its test.
asan_log=build/asan.log
asan() {
  cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DSPIDAR_SANITIZE=ON -DSPIDAR_BUILD_PYTHON=OFF -DSPIDAR_BUILD_TESTS=ON -DSPIDAR_BUILD_BENCH=OFF
  cmake --build build/asan --target spidar_tests -j "$jobs"
  (cd build/asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
     UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j "$jobs")
}
echo "== started: C++ tests under AddressSanitizer and UndefinedBehaviorSanitizer (a second build, $asan_log)"
mkdir -p build
asan_start=$SECONDS
asan > "$asan_log" 2>&1 &
asan_pid=$!
trap 'kill $asan_pid 2>/dev/null || true' EXIT

# The wheels checked: the oldest and the newest CPython the package supports, and $PY's (the one
# pytest runs). Each further interpreter compiles the bindings once more (the core comes from
# ccache); scripts/build_wheel.sh alone builds for every CPython it finds.
own=$($PY -c 'import sys; print("%d.%d" % sys.version_info[:2])')
wheel_pythons=$(printf '%s\n' 3.9 "$own" 3.13 | awk '!seen[$0]++' | paste -sd ' ')
echo "== wheels for CPython $wheel_pythons: sdist, a wheel built from it for each, repaired (scripts/build_wheel.sh)"
SPIDAR_SKIP_DEPS=1 SPIDAR_WHEEL_PYTHONS="$wheel_pythons" scripts/build_wheel.sh
lap
echo "== each repaired wheel alone in a fresh venv of its CPython: auditwheel, ldd, spidar info, a hover (scripts/check_wheel.sh)"
scripts/check_wheel.sh
lap
# The tree of the wheel's build holds the CMake cache of pip's deleted build environment: a
# second isolated build there is the reinstall that must work (incremental).
echo "== reinstall: pip install of the same tree again, build isolation"
reinstall=$(mktemp -d)
$PY -m venv --system-site-packages "$reinstall/venv"
"$reinstall/venv/bin/python" -m pip install -q --disable-pip-version-check ./build/sdist
(cd "$reinstall" && venv/bin/python -c "import spidar, sys; assert spidar.__file__.startswith(sys.prefix), spidar.__file__" \
   && venv/bin/spidar info >/dev/null)
rm -rf "$reinstall"
lap

wait "$rl_pid" || true
cat build/rl_deps.log
echo "== Python package: the repaired wheel"
tag=$($PY -c 'import sys; print(f"cp{sys.version_info[0]}{sys.version_info[1]}")')
$PY -m pip install -q --root-user-action=ignore --force-reinstall --no-deps dist/spidar_testbed-*-"$tag"-"$tag"-manylinux*.whl
echo "== pytest"
$PY -m pytest -q -n "$jobs" tests/python
lap

echo "== C++ tests under AddressSanitizer and UndefinedBehaviorSanitizer: waiting for them"
asan_ok=0; wait "$asan_pid" && asan_ok=1
trap - EXIT
if [ "$asan_ok" = 1 ]; then
  grep -E "tests passed|Total Test time" "$asan_log"
  echo "   (ASan/UBSan build and tests: $(( SECONDS - asan_start )) s from their start)"
  if [ "$ccache" = 1 ]; then echo "== ccache (every build of this run)"; ccache --show-stats; fi
else
  tail -n 200 "$asan_log"
  echo "== the ASan/UBSan build or its tests failed (whole output: $asan_log)"
  exit 1
fi
lap
