"""Types: the checked-in stubs agree with the compiled core (mypy.stubtest, with the short
allowlist in tests/typing), and a user's script passes `mypy --strict` against the package."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

import spidar

pytest.importorskip("mypy", reason="mypy is a test dependency (scripts/install_deps.sh --test)")
TYPING = Path(__file__).resolve().parents[1] / "typing"
PACKAGE_ROOT = Path(spidar.__file__).resolve().parents[1]  # the directory that holds spidar/
# mypy finds an installed package through its py.typed and refuses site-packages on MYPYPATH;
# a checkout (PYTHONPATH=python) must be named to it.
INSTALLED = PACKAGE_ROOT.name in ("site-packages", "dist-packages")


def _mypy(args, tmp_path, module="mypy"):
    env = dict(os.environ)
    if not INSTALLED:
        env.update(MYPYPATH=str(PACKAGE_ROOT), PYTHONPATH=str(PACKAGE_ROOT))
    return subprocess.run([sys.executable, "-m", module, *args], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)


def test_stubs_agree_with_the_compiled_core(tmp_path):
    r = _mypy(["spidar._core", "--allowlist", str(TYPING / "stubtest_allowlist.txt")], tmp_path, "mypy.stubtest")
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]


def _strict(script, tmp_path):
    return _mypy(["--config-file", str(TYPING / "mypy.ini"), "--cache-dir", str(tmp_path / "cache"), str(script)],
                 tmp_path)


def test_a_users_script_passes_mypy_strict(tmp_path):
    r = _strict(TYPING / "user_script.py", tmp_path)
    assert r.returncode == 0, r.stdout[-3000:]


def test_mypy_strict_finds_a_wrong_call(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("from spidar import experiments\nfrom spidar.missions import Walk\n\n"
                   "experiments.run(5, mission=[Walk(cycles=1)])\nexperiments.loop('hover').step('ten')\n")
    r = _strict(bad, tmp_path)
    assert r.returncode != 0
    assert 'Argument 1 to "run" has incompatible type "int"' in r.stdout, r.stdout
    assert '"step" of "ClosedLoop" has incompatible type "str"' in r.stdout, r.stdout
