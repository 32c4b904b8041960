#!/usr/bin/env bash
# Proves each repaired wheel stands alone: auditwheel finds nothing outside the wheel's
# manylinux policy; in a fresh venv of the wheel's own CPython (no system site-packages) that
# holds only the wheel and its PyPI dependencies, every library the installed _core loads is
# either in the wheel (spidar_testbed.libs/) or one of the manylinux base libraries (PEP 600),
# `spidar info` runs and so does a short hover.
# Usage: scripts/check_wheel.sh [WHEEL...]   (default: every repaired wheel in dist/; each is
#        checked with the CPython of its tag, found as scripts/pythons.sh says; PYTHON=... is
#        the interpreter that runs auditwheel, as elsewhere)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
source scripts/pythons.sh
if [ "$#" -gt 0 ]; then wheels=("$@"); else wheels=(dist/spidar_testbed-*manylinux*.whl); fi
[ -f "${wheels[0]}" ] || { echo "[check_wheel] FAIL: no repaired wheel in dist/ (scripts/build_wheel.sh)"; exit 1; }

# The libraries a manylinux wheel may take from the system (PEP 600).
base="libgcc_s.so.1 libstdc++.so.6 libm.so.6 libdl.so.2 librt.so.1 libc.so.6 libnsl.so.1 libutil.so.1
      libpthread.so.0 libresolv.so.2 libX11.so.6 libXext.so.6 libXrender.so.1 libICE.so.6 libSM.so.6
      libGL.so.1 libgobject-2.0.so.0 libgthread-2.0.so.0 libglib-2.0.so.0 ld-linux-x86-64.so.2"

for wheel in "${wheels[@]}"; do
  wheel=$(realpath "$wheel")
  start=$SECONDS
  echo "[check_wheel] $(basename "$wheel")"
  # The wheel's platform tag is the one auditwheel finds it consistent with.
  tag=$(basename "$wheel" .whl); tag=${tag##*-}
  [[ "$tag" == manylinux_* ]] || { echo "[check_wheel] FAIL: $wheel has no manylinux tag (not repaired?)"; exit 1; }
  shown=$($PY -m auditwheel show "$wheel")
  echo "$shown" | tr -s ' \n' ' ' | grep -q "consistent with the following platform tag: \"$tag\"" \
    || { echo "$shown"; echo "[check_wheel] FAIL: auditwheel does not confirm $tag"; exit 1; }
  # Its interpreter: the CPython of its Python tag (spidar_testbed-VERSION-cp39-cp39-PLATFORM.whl).
  py_tag=$(basename "$wheel" | cut -d- -f3)
  version=${py_tag#cp}; version=${version:0:1}.${version:1}
  vpython=$(find_python "$version") || { echo "[check_wheel] FAIL: no CPython $version for $wheel"; exit 1; }

  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  "$vpython" -m venv "$work/venv"
  vpy="$work/venv/bin/python"
  "$vpy" -m pip install -q --disable-pip-version-check --no-compile "$wheel"  # no .pyc of the dependencies: seconds
  (
    cd "$work"  # away from the source tree: only the installed package can be imported
    so=$("$vpy" -c "import spidar._core as c; print(c.__file__)")
    libs=$(dirname "$so")/../spidar_testbed.libs
    libs=$(realpath "$libs")
    echo "[check_wheel] $("$vpy" -c 'import sys; print(sys.version.split()[0])'): $so"
    bad=0 inside=0
    while read -r name arrow path _; do
      [ "$arrow" = "=>" ] || continue               # the vdso and the loader itself
      if [ "$path" = "not" ]; then echo "  $name: not found"; bad=1; continue; fi
      case "$(realpath "$path")" in
        "$libs"/*) inside=$((inside + 1)); echo "  $name => spidar_testbed.libs/$(basename "$path")" ;;
        *) if [[ " $(echo $base) " == *" $name "* ]]; then :; else echo "  $name => $path: outside the wheel"; bad=1; fi ;;
      esac
    done < <(ldd "$so")
    [ "$bad" = 0 ] || { ldd "$so"; echo "[check_wheel] FAIL: libraries from outside the wheel"; exit 1; }
    [ "$inside" -gt 0 ] || { echo "[check_wheel] FAIL: nothing loaded from $libs"; exit 1; }
    echo "[check_wheel] ldd: $inside libraries from spidar_testbed.libs/, the rest manylinux base libraries"

    "$work/venv/bin/spidar" info | sed -n 1,2p
    # A short hover with lag and noise (seeded), so that the controller has something to correct.
    "$work/venv/bin/spidar" --quiet run hover --duration 2 --realistic --seed 1 --out "$work/hover" >/dev/null
    "$vpy" - "$work/hover/metrics.json" <<'PYEOF'
import json, sys
m = json.load(open(sys.argv[1]))
err = max(m["rms_position_error_m"])
assert err < 0.05, f"hover from the wheel: rms position error {err} m"
print(f"[check_wheel] hover from the wheel alone: rms position error {err * 1e3:.2f} mm")
PYEOF
  )
  rm -rf "$work"
  trap - EXIT
  echo "[check_wheel] $(basename "$wheel"): passed ($(( SECONDS - start )) s)"
done
