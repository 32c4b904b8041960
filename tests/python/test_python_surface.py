"""The Python surface: copies and pickles of states, sizes kept, readable reprs, the CLI's
version and help, the extras named where they are needed."""
import copy
import json
import pickle

import numpy as np
import pytest

import spidar
from spidar import cli, experiments


def test_states_pickle_and_copy_and_keep_their_sizes():
    model = spidar.load_model()
    state = model.neutral_state()
    state.q[1::4] = -0.3
    state.base_position = [0.1, 0.2, 0.3]
    for other in (pickle.loads(pickle.dumps(state)), copy.copy(state), copy.deepcopy(state), state.copy()):
        np.testing.assert_array_equal(other.q, state.q)
        np.testing.assert_array_equal(other.base_position, state.base_position)
        np.testing.assert_array_equal(other.base_orientation, state.base_orientation)
    twin = copy.deepcopy(state)
    twin.q[0] = 1.0
    assert state.q[0] == 0.0  # a copy, not a view
    with pytest.raises(spidar.ModelError, match=r"RobotState.q has 16 entries \(N_J\), got 15"):
        state.q = np.zeros(15)
    with pytest.raises(spidar.ModelError, match=r"RobotState.phi has 8 entries \(N_r\), got 3"):
        state.phi = np.zeros(3)


def test_reprs_say_what_things_are():
    model = spidar.load_model()
    assert repr(model).startswith("RobotModel('") and "15.21" in repr(model) and "16 joints" in repr(model)
    assert repr(model.compute(model.neutral_state())).startswith("ModelData(cog_world=[")
    # A settings struct shows what differs from its defaults (the hover preset: w2 = 0).
    assert repr(experiments.make_scenario("hover")).startswith("Scenario(")
    assert "allocation=AllocationConfig(w2=0.0)" in repr(experiments.make_scenario("hover"))
    assert repr(spidar.CentroidalGains(integral_limit=2.0)) == "CentroidalGains(integral_limit=2.0)"
    r = experiments.run("hover", model, duration=0.1)
    assert repr(r) == "RunResult(scenario='hover', 10 ticks, 1 phases, metrics: %d keys)" % len(r.metrics)
    assert repr(spidar.missions.Walk(cycles=2)) == "Walk(cycles=2, stride=0.2, direction=0.0, label='')"
    assert not hasattr(spidar, "Path")


def test_cli_version_and_help(capsys):
    with pytest.raises(SystemExit) as done:
        cli.main(["--version"])
    assert done.value.code == 0 and capsys.readouterr().out.strip() == f"spidar {spidar.__version__}"
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    text = capsys.readouterr().out
    for command in ("info", "run", "view", "sweep", "tune"):
        assert command in text


def test_simulation_and_sensor_reprs_are_short_and_current():
    model = spidar.load_model()
    sim = spidar.Simulation(model)
    sim.step(10)
    text = repr(sim)
    assert text.startswith(f"Simulation('{model.name}', time=") and "10 steps" in text
    assert f"dt={sim.dt:.4g} s" in text and len(text) < 200
    sensors = sim.sensors()
    text = repr(sensors)
    assert text.startswith("SensorReadings(mocap_time=") and f"N_J={model.num_joints}" in text
    assert f"N_r={model.num_rotors}" in text and len(text) < 200


def _run_hover(tmp_path, *flags):
    out = tmp_path / "_".join(f.strip("-") for f in flags or ("default",))
    return cli.main([*flags, "run", "hover", "--out", str(out), "--duration", "0.2", "--control-rate", "250",
                     "--no-figures", "--json"]), out


def test_cli_quiet_and_verbose(tmp_path, capsys):
    # The result (metrics JSON with --json) on stdout in every case; the messages on stderr by level.
    assert _run_hover(tmp_path)[0] == 0
    plain = capsys.readouterr()
    assert "wrote" in plain.err and "phase 0" in plain.err and "DEBUG" not in plain.err
    assert json.loads(plain.out)["scenario"] == "hover"

    assert _run_hover(tmp_path, "--quiet")[0] == 0
    quiet = capsys.readouterr()
    assert quiet.err == "" and json.loads(quiet.out)["scenario"] == "hover"

    assert _run_hover(tmp_path, "-v")[0] == 0
    verbose = capsys.readouterr()
    assert "DEBUG spidar: settings given:" in verbose.err and "INFO spidar: wrote" in verbose.err

    # After the subcommand too; errors still reach the user under --quiet.
    with pytest.raises(SystemExit, match="unknown setting|no setting|not a setting"):
        cli.main(["run", "hover", "--out", str(tmp_path / "bad"), "--set", "no_such_key=1", "--quiet"])
    with pytest.raises(SystemExit):
        cli.main(["run", "hover", "--out", str(tmp_path / "x"), "--quiet", "--verbose"])
