"""Shared fixtures for the Python tests."""
from pathlib import Path

import numpy as np
import pytest

import spidar

REPO = Path(__file__).resolve().parents[2]
URDF = REPO / "urdf" / "spidar.urdf"
VARIANTS = sorted((REPO / "urdf" / "variants").glob("*.urdf"))


@pytest.fixture(scope="session")
def urdf_path():
    return URDF


@pytest.fixture(scope="session")
def model():
    return spidar.RobotModel(str(URDF))


def random_state(model, rng, base=True):
    """A random configuration within the joint limits (gimbals within +-1.2 rad)."""
    state = model.neutral_state()
    state.q = rng.uniform(model.joint_lower, model.joint_upper)
    state.phi = rng.uniform(-1.2, 1.2, model.num_rotors)
    state.theta = rng.uniform(-1.2, 1.2, model.num_rotors)
    if base:
        state.base_position = rng.normal(size=3)
        quat = rng.normal(size=4)
        state.base_orientation = quat / np.linalg.norm(quat)
    return state


def pytest_terminal_summary(terminalreporter):
    """The fault corpus's summary (test_fault_corpus.py): its cases by category and expected
    outcome (refused / runs), and how many of each passed. The ids carry both
    (test_fault_case[<category>-<outcome>-<name>]), so this works under xdist too."""
    counts = {}
    for status in ("passed", "failed", "error", "skipped"):
        for report in terminalreporter.stats.get(status, []):
            nodeid = getattr(report, "nodeid", "")
            if "test_fault_case[" not in nodeid or getattr(report, "when", "call") not in ("call", "setup"):
                continue
            if status == "passed" and report.when != "call":
                continue
            category, outcome = nodeid.split("test_fault_case[", 1)[1].split("-")[:2]
            entry = counts.setdefault((category, outcome), {})
            entry[status] = entry.get(status, 0) + 1
    if not counts:
        return
    total = sum(sum(e.values()) for e in counts.values())
    terminalreporter.section(f"fault corpus: {total} cases")
    for (category, outcome), entry in sorted(counts.items()):
        said = ", ".join(f"{n} {s}" for s, n in sorted(entry.items()))
        terminalreporter.write_line(f"{category:>9} {outcome:<8} {said}")


# The modules whose tests run longest (full-length runs, notebooks, the README's sections):
# collected first, so that parallel workers (pytest -n) start them first instead of one
# worker finishing them alone after the others are done. Each module's own order is kept.
FIRST = ("test_readme.py", "test_terrain_walk.py", "test_golden_logs.py", "test_notebooks.py", "test_missions.py",
         "test_viewer.py")


def pytest_collection_modifyitems(items):
    rank = {name: i for i, name in enumerate(FIRST)}
    items.sort(key=lambda item: rank.get(Path(str(item.fspath)).name, len(FIRST)))
