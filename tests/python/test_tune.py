"""spidar.tune: metric names, NLopt tuning on a tiny problem, its history, errors."""
import json
import sys

import pytest

from spidar import cli_sweep, tune as tn
from spidar.sweep import read_table

pytest.importorskip("nlopt")

# A short aerial transformation with seeded rotor noise; the yaw attitude error depends on
# the yaw gain, and the preset's value (10) is not the best one in [3, 40].
BASE = {"duration": 4.0, "transform_start": 0.3, "sim.rotor_noise": True, "sim.rotor_lag": True, "sim.seed": 1}
PARAMS = {"gains.kt_p.2": (3.0, 40.0)}
METRIC = "rms_rotation_error_deg.2"

METRICS = {"rms_position_error_m": [0.1, -0.4, 0.2], "drift_yaw_deg": 3.0, "fell": False}


def test_metric_names():
    assert tn.metric_value(METRICS, "rms_position_error_m.1") == -0.4
    assert tn.metric_value(METRICS, "rms_position_error_m.max") == 0.2
    assert tn.metric_value(METRICS, "rms_position_error_m.absmax") == 0.4
    assert tn.metric_value(METRICS, "rms_position_error_m.norm") == pytest.approx(0.4582575694955840)
    assert tn.metric_value(METRICS, "drift_yaw_deg") == 3.0 and tn.metric_value(METRICS, "fell") == 0.0
    with pytest.raises(ValueError, match="metric 'rms_position_error_m' is a list"):
        tn.metric_value(METRICS, "rms_position_error_m")
    with pytest.raises(ValueError, match=r"'rms_position_error_m' has 3 elements"):
        tn.metric_value(METRICS, "rms_position_error_m.3")
    with pytest.raises(ValueError, match="unknown metric 'drift'; this run has: drift_yaw_deg, fell"):
        tn.metric_value(METRICS, "drift")


@pytest.mark.parametrize("algorithm", ["bobyqa", "cobyla"])
def test_tune_improves_the_metric(tmp_path, algorithm):
    res = tn.tune("aerial_transformation", PARAMS, METRIC, algorithm=algorithm, max_evals=6,
                  out_dir=tmp_path, base_overrides=BASE, progress=False)
    history = res.history.sort_values("eval")
    assert res.evaluations == 6 and len(history) == res.simulated
    assert res.best_value == history["objective"].min()
    assert res.best_value < history["objective"].iloc[0]      # better than where it started
    assert 3.0 <= res.best_params["gains.kt_p.2"] <= 40.0
    best = json.loads((tmp_path / "best.json").read_text())
    assert best["best_value"] == res.best_value and (tmp_path / best["config"]).is_file()
    # Tuning again re-uses the simulated runs.
    again = tn.tune("aerial_transformation", PARAMS, METRIC, algorithm=algorithm, max_evals=6,
                    out_dir=tmp_path, base_overrides=BASE, progress=False)
    assert again.simulated == 0 and again.best_value == res.best_value


def test_failed_evaluations_are_recorded_and_tuning_goes_on(tmp_path):
    # Negative gains are refused by the scenario's validation.
    res = tn.tune("hover", {"gains.kf_p.2": (-6.0, 6.0)}, "rms_position_error_m.max", algorithm="neldermead",
                  max_evals=6, out_dir=tmp_path, base_overrides={"duration": 0.5}, x0={"gains.kf_p.2": -1.0},
                  progress=False)
    table = read_table(tmp_path)
    assert (table["status"] == "failed").any() and (table["status"] == "ok").any()
    assert "gains.kf_p = [3.6 3.6 -1] 1/s^2 must be >= 0 and finite" in " ".join(table["error"].dropna())
    assert res.best_params["gains.kf_p.2"] >= 0.0


def test_tune_errors(tmp_path, monkeypatch):
    with pytest.raises(ValueError, match="unknown algorithm 'lbfgs'"):
        tn.tune("hover", PARAMS, METRIC, algorithm="lbfgs", out_dir=tmp_path)
    with pytest.raises(ValueError, match="parameter 'gains.kt_p': tuning needs a float or int setting"):
        tn.tune("hover", {"gains.kt_p": (1.0, 2.0)}, METRIC, out_dir=tmp_path)
    with pytest.raises(ValueError, match="unknown setting 'gains.ktp.2'"):
        tn.tune("hover", {"gains.ktp.2": (1.0, 2.0)}, METRIC, out_dir=tmp_path)
    with pytest.raises(ValueError, match="unknown metric 'rms_error'"):
        tn.tune("hover", PARAMS, "rms_error", max_evals=2, out_dir=tmp_path, base_overrides={"duration": 0.2},
                progress=False)
    monkeypatch.setitem(sys.modules, "nlopt", None)
    with pytest.raises(ImportError, match="pip install nlopt"):
        tn.tune("hover", PARAMS, METRIC, out_dir=tmp_path)


def test_cli_tune(tmp_path, capsys):
    argv = ["tune", "aerial_transformation", "--param", "gains.kt_p.2=3:40", "--metric", METRIC,
            "--max-evals", "3", "--out", str(tmp_path), "--no-progress"]
    for key, value in BASE.items():
        argv += ["--set", f"{key}={value}"]
    assert cli_sweep.main(argv) == 0
    printed = json.loads(capsys.readouterr().out.splitlines()[0])
    assert printed["evaluations"] == 3 and "gains.kt_p.2" in printed["best_params"]


def test_tune_runs_a_mission_and_reads_a_phase_metric(tmp_path):
    from spidar.missions import FlyTo, Hover

    mission = [Hover(duration=0.3), FlyTo(waypoints=[[0.2, 0.0, 0.0]], relative=True, speed=0.4, hold=0.3)]
    result = tn.tune("mission", {"gains.kf_p.0": (1.0, 8.0)}, "phases.1.rms_position_error_m.0", max_evals=3,
                     out_dir=tmp_path, mission=mission, progress=False)
    assert result.evaluations == 3 and result.best_value > 0.0
    table = read_table(tmp_path)
    assert (table["status"] == "ok").all() and "phases.1.rms_position_error_m.0" in table
