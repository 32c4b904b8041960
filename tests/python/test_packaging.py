"""The installed distribution: its license metadata, its type stubs (checked in, shipped with
py.typed, the same as a fresh generation from the built _core) and signatures that tools can
read. The wheel itself (portable, repaired) and reinstalling are checked by scripts/test.sh."""
import ast
import importlib.util
import inspect
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

import spidar

REPO = Path(__file__).resolve().parents[2]
STUB = REPO / "python" / "spidar" / "_core.pyi"
PACKAGE = Path(spidar.__file__).resolve().parent


def test_license_is_an_spdx_expression_with_its_file():
    meta = metadata.metadata("spidar-testbed")
    assert meta["License-Expression"] == "BSD-3-Clause"
    assert "LICENSE" in (meta.get_all("License-File") or [])
    assert meta.get("License") is None  # the deprecated free-text field is gone


def test_stubs_and_py_typed_are_shipped_and_parse():
    assert (PACKAGE / "py.typed").is_file()
    shipped = PACKAGE / "_core.pyi"
    assert shipped.is_file(), f"{shipped}: not installed"
    assert shipped.read_text() == STUB.read_text(), "the installed stubs differ from the checked-in ones"
    tree = ast.parse(shipped.read_text(), filename=str(shipped))
    classes = {node.name for node in tree.body if isinstance(node, ast.ClassDef)}
    assert {"RobotModel", "RobotState", "Simulation", "ClosedLoop", "Allocator", "SensorReadings"} <= classes


def _generate(out_dir):
    # The same command that wrote the checked-in stubs (see scripts/gen_stubs.sh).
    subprocess.run([sys.executable, "-m", "pybind11_stubgen", "spidar._core", "--numpy-array-wrap-with-annotated",
                    "-o", str(out_dir)], check=True, capture_output=True, text=True, cwd=out_dir)
    return out_dir / "spidar" / "_core.pyi"


def test_checked_in_stubs_match_a_fresh_generation(tmp_path):
    if importlib.util.find_spec("pybind11_stubgen") is None:
        pytest.skip("pybind11-stubgen is not installed (scripts/install_deps.sh --test installs it)")
    fresh = _generate(tmp_path)
    if fresh.read_text() != STUB.read_text():
        import difflib

        diff = "".join(difflib.unified_diff(STUB.read_text().splitlines(True), fresh.read_text().splitlines(True),
                                            "checked in", "generated", n=1))
        pytest.fail(f"python/spidar/_core.pyi is stale: run scripts/gen_stubs.sh\n{diff[:4000]}")


def test_bound_arguments_have_names():
    # pybind11 calls an argument without py::arg "arg0", "arg1", ...: the stubs would say nothing.
    # Property setters and pickle's __setstate__ take their one value unnamed by design.
    unnamed = []
    for node in ast.walk(ast.parse(STUB.read_text())):
        if not isinstance(node, ast.FunctionDef) or node.name == "__setstate__":
            continue
        if any(ast.unparse(d).endswith(".setter") for d in node.decorator_list):
            continue
        names = [a.arg for a in node.args.args + node.args.kwonlyargs]
        if any(n.startswith("arg") and n[3:].isdigit() for n in names):
            unnamed.append(f"{node.name}({', '.join(names)})")
    assert not unnamed, "bound without py::arg: " + "; ".join(unnamed)
    # Types named as Python sees them (a class bound after its first use shows its C++ name).
    assert "spidar::" not in STUB.read_text() and ": ...," not in STUB.read_text()


def test_python_level_signatures_are_readable():
    from spidar import config, experiments, missions, sweep, tune

    for fn in (spidar.load_model, spidar.default_urdf, experiments.run, experiments.make_scenario,
               config.resolve, config.run, sweep.sweep, tune.tune, missions.from_tables, missions.phase_metrics):
        sig = inspect.signature(fn)
        assert all(p.kind is not p.VAR_POSITIONAL for p in sig.parameters.values()), fn
    assert list(inspect.signature(experiments.run).parameters)[:2] == ["name", "model"]


def test_phase_constructors_name_their_parameters_with_types_and_defaults():
    # The phases take keywords only (**kwargs in C++); their stubs must still name each parameter,
    # in fields() order, with its type and the default a phase built without it has.
    from spidar import _core

    phases = {name: cls for name, cls in vars(_core).items()
              if isinstance(cls, type) and issubclass(cls, _core.Phase) and cls is not _core.Phase}
    assert len(phases) >= 9
    inits = {}
    for node in ast.parse(STUB.read_text()).body:
        if isinstance(node, ast.ClassDef) and node.name in phases:
            inits[node.name] = next(f for f in node.body if isinstance(f, ast.FunctionDef) and f.name == "__init__")
    assert sorted(inits) == sorted(phases)
    for name, init in inits.items():
        cls = phases[name]
        assert [a.arg for a in init.args.args] == ["self"] and init.args.vararg is None and init.args.kwarg is None
        assert [a.arg for a in init.args.kwonlyargs] == cls.fields(), name
        assert all(a.annotation is not None and "Any" not in ast.unparse(a.annotation) for a in init.args.kwonlyargs)
        built = cls()
        for arg, default in zip(init.args.kwonlyargs, init.args.kw_defaults):
            shown = ast.unparse(default)
            if shown != "...":  # inf, arrays: no literal
                assert ast.literal_eval(shown) == getattr(built, arg.arg), (name, arg.arg, shown)
    # What help() shows is the same signature.
    assert _core.Stand.__init__.__doc__.startswith("__init__(self: spidar._core.Stand, *, duration: ")
