"""The keys of a run's log: documented in docs/log.md, stored with their units in log.npz, and
every key's shape as the table states it."""
from pathlib import Path

import numpy as np
import pytest

from spidar import config, experiments, load_model, logkeys

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    experiments.write_outputs(experiments.run("seamless", duration=0.3), out, figures=False)
    return out


def test_docs_log_md_is_the_table_the_code_gives():
    assert (ROOT / "docs" / "log.md").read_text() == logkeys.markdown(), \
        "docs/log.md is stale: python -m spidar.logkeys > docs/log.md"


def test_log_npz_names_the_unit_of_every_key_it_holds(run_dir):
    with np.load(run_dir / "log.npz", allow_pickle=False) as data:
        units = dict(data["units"])
        files = set(data.files)
    assert set(units) == files
    assert units["thrust"] == "N" and units["q"] == "rad" and units["rotation_error_deg"] == "deg"
    assert units == {k: logkeys.UNITS[k] for k in files}


def test_every_key_has_the_shape_the_table_states(run_dir):
    model = load_model()
    sizes = {"N_J": model.num_joints, "N_r": model.num_rotors, "N_c": model.num_feet,
             "3 N_c": 3 * model.num_feet, "3": 3}
    with np.load(run_dir / "log.npz", allow_pickle=False) as data:
        log = {k: data[k] for k in data.files}
    rows, phases = len(log["time"]), len(log["phase_names"])
    assert phases >= 1 and rows > 0
    for key in logkeys.keys():
        dims = key["shape"].strip("()").split(",")
        want = tuple({"rows": rows, "phases": phases, "keys": len(log)}.get(d.strip(), None)
                     or sizes.get(d.strip(), None) or int(d) for d in dims if d.strip())
        if key["name"] == "units":
            want = (len(log), 2)
        assert log[key["name"]].shape == want, key


def test_unknown_keys_are_refused_by_name():
    with pytest.raises(ValueError, match="made_up"):
        logkeys.units_entry(["time", "made_up"])


def test_the_data_frame_skips_keys_that_are_not_rows_even_of_the_same_length():
    n = len(logkeys.keys())
    log = {"time": np.arange(n, dtype=float), "thrust": np.ones((n, 2)), "units": np.zeros((n, 2), dtype=str),
           "phase_start_row": np.zeros(n, dtype=int)}
    frame = config.log_frame(log)
    assert frame.index.name == "time" and list(frame.columns) == ["thrust_0", "thrust_1"]
