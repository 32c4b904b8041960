"""spidar run refuses bad input before simulating, with messages that name the setting."""
import json

import pytest

from spidar import cli, experiments


def _refused(args, pattern, capsys=None):
    with pytest.raises(SystemExit, match=pattern):
        cli.main(args)


def test_the_output_place_is_checked_before_the_run(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    _refused(["run", "hover", "--out", str(blocker / "x"), "--duration", "0.1"],
             r"--out .*file/x: cannot create the directory")


def test_settings_are_refused_by_name_with_their_range(tmp_path):
    out = str(tmp_path / "o")
    _refused(["run", "hover", "--out", out, "--set", "duration=abc"], r"setting 'duration' expects a float, got 'abc'")
    _refused(["run", "hover", "--out", out, "--set", "gains.kf_q=1"], r"unknown setting 'gains.kf_q'; did you mean gains.kf_p")
    _refused(["run", "hover", "--out", out, "--duration", "0.5", "--set", "duration=2"], r"'duration' given twice")
    _refused(["run", "hover", "--out", out, "--config", str(tmp_path / "none.toml")], r"none.toml does not exist")
    _refused(["run", "hover", "--out", out, "--set", "gains.kt_d=[-50,-50,-50]"],
             r"gains.kt_d = \[-50 -50 -50\] 1/s must be >= 0 and finite \(each component\)")
    _refused(["run", "hover", "--out", out, "--set", "gains.integral_limit=-1"],
             r"gains.integral_limit = -1 m s, rad s must be >= 0 and finite")
    # A preset's parameter is refused for another preset, naming the ones it has.
    _refused(["run", "hover", "--out", out, "--set", "lift_hold=10"], r"unknown setting 'lift_hold'")
    _refused(["run", "leg_lift", "--out", out, "--set", "lift_hold=-1"], r"LegLift: hold = -1 s must be >= 0")
    _refused(["run", "hover", "--out", out, "--control-rate", "300"],
             r"control_rate = 300 Hz does not divide the physics rate 1000 Hz .* nearest are 250 and 333.333 Hz")
    with pytest.raises(ValueError, match="external_wrenches\\[0\\]' has unknown field\\(s\\) forse"):
        experiments.make_scenario("hover", external_wrenches=[{"link": "foot1", "forse": [0, 0, 1]}])


def test_a_run_writes_its_config_and_the_rate_that_ran(tmp_path):
    out = tmp_path / "o"
    assert cli.main(["run", "hover", "--out", str(out), "--duration", "0.2", "--control-rate", "250",
                     "--no-figures"]) == 0
    saved = json.loads((out / "config.json").read_text())
    assert saved["settings"]["control_rate"] == 250.0 and saved["settings"]["duration"] == 0.2
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["controller_rate_hz"] == 250.0 and metrics["sim_time_s"] == pytest.approx(0.2)
    # --no-figures: the run's data, no figure.
    assert sorted(p.name for p in out.iterdir()) == ["config.json", "log.npz", "metrics.json", "mission.json"]


def test_sensor_rates_and_delays_beyond_the_physics_are_refused(tmp_path):
    out = str(tmp_path / "o")
    _refused(["run", "hover", "--out", out, "--set", "sim.mocap_rate=1e9"],
             r"mocap_rate = 1e\+09 Hz must be at most the physics rate 1 / dt = 1000 Hz")
    _refused(["run", "hover", "--out", out, "--set", "sim.mocap_latency=1e9"],
             r"mocap_latency = 1e\+09 s must be in \[0, 1\]")
