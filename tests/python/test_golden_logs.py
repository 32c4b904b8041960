"""Bit for bit against the golden logs (tests/fixtures/golden_logs.json, recorded by
scripts/golden_logs.py at the commit its header names): the five presets, the example mission
and three presets with the hardware profile, each at full length, every signal, the phase
records, the per-run values and the metrics. A change of the code's structure must leave all
of them as they are; a change that means to move them records the digests again and says why."""
import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("golden_logs", ROOT / "scripts" / "golden_logs.py")
golden_logs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(golden_logs)
GOLDEN = json.loads(golden_logs.FIXTURE.read_text())


@pytest.mark.parametrize("case", sorted(golden_logs.CASES))
def test_the_full_run_is_bit_identical_to_its_golden_log(case):
    assert case in GOLDEN, f"{case}: no golden digests recorded (scripts/golden_logs.py record --cases {case})"
    assert golden_logs.check_case(case, GOLDEN) == []
