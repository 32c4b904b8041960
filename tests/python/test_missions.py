"""Missions from Python and TOML, the steppable loop, per-phase metrics and landing."""
import json
from pathlib import Path

import numpy as np
import pytest

import spidar
from spidar import _core, cli, config, experiments, metrics, missions, sweep
from spidar.missions import Control, FlyTo, Hover, Land, Stand, Takeoff, Transform, Walk

ROOT = Path(__file__).resolve().parents[2]
CYCLE = ROOT / "examples" / "walk_fly_land_walk.toml"


@pytest.fixture(scope="module")
def model():
    return spidar.load_model()


# ---------------------------------------------------------------------------------------
# The acceptance mission: walk 2 cycles, take off, fly 1 m sideways, land, walk 1 cycle
# ---------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def cycle_run(tmp_path_factory):
    """The mission of examples/walk_fly_land_walk.toml, run by the CLI as a user would."""
    out = tmp_path_factory.mktemp("cycle")
    assert cli.main(["run", "--mission", str(CYCLE), "--out", str(out)]) == 0
    return out, json.loads((out / "metrics.json").read_text())


def test_the_python_mission_is_the_toml_mission():
    python = [Stand(duration=2.0), Walk(cycles=2), Takeoff(climb=0.5, time=3.0),
              FlyTo(waypoints=[[0.0, 1.0, 0.0]], relative=True, speed=0.3), Land(descent_speed=0.15), Walk(cycles=1)]
    assert missions.to_tables(python) == missions.to_tables(missions.from_tables(config.read_toml(CYCLE)[2]))


def test_walk_fly_land_walk_completes_and_lands_without_a_fall(cycle_run):
    out, m = cycle_run
    phases = m["phases"]
    assert [p["type"] for p in phases] == ["Stand", "Walk", "Takeoff", "FlyTo", "Land", "Walk"]
    assert [p["mode"] for p in phases] == ["terrestrial", "terrestrial", "aerial", "aerial", "terrestrial",
                                           "terrestrial"]
    assert phases[1]["cycles"] == 2 and phases[5]["cycles"] == 1
    # Flew 1 m sideways: the CoG target's offset, reached within 2 cm.
    assert abs(phases[3]["final_position_error_m"][1]) < 0.02
    # Landed: gently, every foot stays down, level and still within seconds.
    land = phases[4]
    assert land["touchdown_time_s"] > land["start_time_s"]
    assert 0.0 < land["touchdown_speed_mps"] < 0.2
    assert not land["foot_left_floor"]
    assert land["settled_tilt_deg"] < 1.0 and land["settled_position_error_m"] < 0.01
    assert 0.0 <= land["time_to_stable_s"] < 5.0
    assert land["touchdown_max_joint_torque_nm"] <= 6.5
    # No fall anywhere: torso never tipped.
    assert max(p["max_tilt_deg"] for p in phases) < 5.0
    # The walk after the landing starts where the robot landed, 1 m to the left.
    log = np.load(out / "log.npz")
    start = log["phase_start_row"][5]
    assert log["base_position"][start, 1] - log["base_position"][0, 1] == pytest.approx(1.0, abs=0.05)
    assert log["base_position"][-1, 0] - log["base_position"][start, 0] == pytest.approx(0.2, abs=0.03)
    assert list(log["phase_types"]) == [p["type"] for p in phases]
    for name in ("metrics.json", "mission.json", "log.npz", "mission_phases.png", "mission_thrust.png"):
        assert (out / name).is_file(), name


def test_phase_durations_and_rows_tile_the_run(cycle_run):
    out, m = cycle_run
    log = np.load(out / "log.npz")
    assert log["phase_start_row"][0] == 0
    np.testing.assert_array_equal(log["phase_start_row"][1:], log["phase_end_row"][:-1])
    assert log["phase_end_row"][-1] == len(log["time"])
    assert sum(m["phase_durations_s"].values()) == pytest.approx(m["sim_time_s"], abs=0.011)
    np.testing.assert_array_equal(np.unique(log["phase"]), np.arange(6))


# ---------------------------------------------------------------------------------------
# Validation before anything runs
# ---------------------------------------------------------------------------------------

def test_bad_missions_are_refused_before_running(model, tmp_path):
    with pytest.raises(ValueError, match=r"mission\[1\]: unknown phase type 'Wlak'; did you mean Walk"):
        missions.from_tables([{"type": "Stand"}, {"type": "Wlak"}])
    with pytest.raises(ValueError, match=r"mission\[0\] Walk: unknown field 'cycle'; did you mean cycles"):
        missions.from_tables([{"type": "Walk", "cycle": 2}])
    with pytest.raises(ValueError, match=r"Walk.cycles = 'two' must be an int in \[-2147483648, 2147483647\]"):
        Walk(cycles="two")
    with pytest.raises(ValueError, match=r"Walk.stride = True must be a float \(a number, not a bool\)"):
        Walk(stride=True)
    with pytest.raises(spidar.ModelError, match=r"mission\[2\] Walk: needs the robot on the ground"):
        experiments.run(mission=[Stand(duration=0.1), Takeoff(), Walk()], model=model)
    with pytest.raises(spidar.ModelError, match=r"mission\[0\] LegLift: leg = 9 must be a foot index"):
        experiments.run(mission=[{"type": "LegLift", "leg": 9}], model=model)
    with pytest.raises(spidar.ModelError, match=r"mission\[1\] Transform: pose = 'sitting'"):
        experiments.run(mission=[Hover(duration=0.1), Transform(pose="sitting")], model=model)
    with pytest.raises(spidar.ModelError, match="lasts forever"):
        experiments.run(mission=[Hover(duration=float("inf"))], model=model)
    with pytest.raises(ValueError, match="give a mission"):
        experiments.run(model=model)
    bad = tmp_path / "bad.toml"
    bad.write_text('[[phases]]\ntype = "Hover"\nduraton = 2.0\n')
    with pytest.raises(SystemExit, match=r"bad.toml: mission\[0\] Hover: unknown field 'duraton'; did you mean duration"):
        cli.main(["run", "--mission", str(bad), "--out", str(tmp_path / "o")])
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------------------------------
# The steppable loop
# ---------------------------------------------------------------------------------------

SHORT = [Stand(duration=0.3), Takeoff(time=1.0), Hover(duration=0.4)]


def _loop(model, **kw):
    return experiments.loop(mission=SHORT, model=model, **{"sim.rotor_noise": True, "sim.mocap_noise": True,
                                                           "sim.seed": 3, **kw})


def test_stepping_one_tick_or_a_hundred_or_all_gives_the_same_log(model):
    whole = _loop(model)
    whole.run()
    reference = whole.log()
    for chunk in (1, 100):
        lp = _loop(model)
        while not lp.done:
            lp.step(chunk)
        log = lp.log()
        for key in ("time", "base_position", "q", "thrust", "joint_torque", "phase", "mode"):
            np.testing.assert_array_equal(log[key], reference[key], err_msg=f"{key}, chunks of {chunk}")
    lp = _loop(model)
    assert lp.step_for(0.5) == 50 and lp.time == pytest.approx(0.5)
    lp.run()
    np.testing.assert_array_equal(lp.log()["base_position"], reference["base_position"])
    assert [p["type"] for p in reference["phases"]] == ["Stand", "Takeoff", "Hover"]


def test_the_loop_shows_its_state_and_takes_new_targets_and_gains(model):
    lp = experiments.loop("hover", model=model, duration=4.0)
    assert lp.aerial and lp.phase.type == "Hover" and lp.ticks == 0
    lp.step(100)
    assert lp.ticks == 100 and lp.time == pytest.approx(1.0)
    assert lp.command.thrust.shape == (model.num_rotors,)
    assert lp.sensors.q.shape == (model.num_joints,)
    target = lp.cog_target
    target.position = target.position + np.array([0.0, 0.0, 0.05])
    lp.cog_target = target
    gains = lp.gains
    gains.kf_p = np.array([3.6, 3.6, 6.0])
    lp.gains = gains
    lp.run()
    assert lp.done and lp.ticks == 400
    log = lp.log()
    assert log["cog_position"][-1, 2] == pytest.approx(target.position[2], abs=0.005)
    assert "ticks=400" in repr(lp)
    result = experiments.measure(lp)
    assert result.metrics["rms_position_error_m"][2] > 0.001  # the step in the target shows
    lp.reset(seed=1)
    assert lp.ticks == 0 and not lp.done
    with pytest.raises(spidar.ModelError, match="finite"):
        bad = lp.cog_target
        bad.position = np.array([0.0, np.nan, 1.0])
        lp.cog_target = bad


def test_a_control_phase_hands_each_tick_to_python(model):
    seen = []

    def weak(tick):
        seen.append(tick.phase)
        tick.thrust = 0.98 * tick.thrust
        return len(seen) >= 50  # ends the phase

    r = experiments.run("hover", model=model, duration=3.0,
                        mission=[Hover(duration=0.5), Control(callback=weak, duration=2.0), Hover(duration=1.0)])
    phases = r.metrics["phases"]
    assert [p["type"] for p in phases] == ["Hover", "Control", "Hover"]
    assert phases[1]["ticks"] == 50 and set(seen) == {1}
    # 2 % less thrust than the controller asks for: the CoG sinks below its target.
    assert phases[1]["mean_total_thrust_n"] < 0.995 * phases[0]["mean_total_thrust_n"]
    assert phases[1]["final_position_error_m"][2] > 1e-3 > abs(phases[0]["final_position_error_m"][2])

    def broken(tick):
        raise RuntimeError("my phase broke")

    with pytest.raises(RuntimeError, match="my phase broke"):
        experiments.run("hover", model=model, duration=1.0, mission=[Control(callback=broken, duration=1.0)])
    with pytest.raises(spidar.ModelError, match="callback is not set"):
        experiments.run("hover", model=model, duration=1.0, mission=[Control(duration=1.0)])


def test_every_run_says_whether_the_robot_fell(model):
    def one_side_off(tick):  # the rotors of the first two links stop: the robot rolls over
        thrust = tick.thrust.copy()
        thrust[:4] = 0.0
        tick.thrust = thrust

    r = experiments.run("hover", model=model, duration=1.5,
                        mission=[Hover(duration=0.3), Control(callback=one_side_off, duration=1.2)])
    m = r.metrics
    assert m["fell"] and m["run_max_tilt_deg"] > metrics.FALL_TILT_DEG
    assert m["run_max_tilt_deg"] == pytest.approx(np.degrees(np.abs(r.log["base_rpy"][:, :2])).max())
    steady = experiments.run("hover", model=model, duration=0.5).metrics
    assert not steady["fell"] and steady["run_max_tilt_deg"] < 1.0 and steady["run_min_base_height_m"] > 0.5


# ---------------------------------------------------------------------------------------
# Presets as missions, per-phase metrics, configs and sweeps
# ---------------------------------------------------------------------------------------

def test_presets_are_missions_with_the_papers_metric_names(model):
    names = {n: [p.type for p in experiments.make_mission(n)] for n in experiments.PRESETS if n != "mission"}
    assert names == {"hover": ["Hover"], "aerial_transformation": ["Hover", "Transform", "Hover", "Transform", "Hover"],
                     "leg_lift": ["Stand", "LegLift", "Stand"], "walk": ["Stand", "Walk", "Stand"],
                     "seamless": ["Stand", "Walk", "Takeoff", "Hover"]}
    r = experiments.run("leg_lift", model, lift_start=1.0, lift_hold=2.0, duration=20.0)
    m = r.metrics
    assert m["preset_mission"] and m["touchdown_ok"]
    lift = m["phases"][1]
    assert lift["type"] == "LegLift" and lift["touchdown_time_s"] == pytest.approx(m["touchdown_time_s"])
    # The run ends with the mission (no longer at the preset's 40 s).
    assert m["sim_time_s"] == pytest.approx(m["phases"][-1]["end_time_s"]) and m["sim_time_s"] < 10.0


def test_a_mission_config_saves_reruns_and_sweeps_by_phase_field(model, tmp_path):
    mission = [Hover(duration=0.5), FlyTo(waypoints=[[0.2, 0.0, 0.0]], relative=True, hold=0.2)]
    cfg = config.resolve(mission=mission, pairs=["phases.1.speed=0.4"])
    assert cfg.scenario == experiments.MISSION and cfg.mission_tables()[1]["speed"] == 0.4
    result = config.run(cfg, model)
    config.save(cfg, tmp_path)
    again = config.rerun(tmp_path / "config.json", model)
    assert again.metrics["phases"] == result.metrics["phases"]
    assert "[[phases]]" in config.to_toml(cfg)
    with pytest.raises(ValueError, match="FlyTo has no field 'sped'"):
        config.resolve(mission=mission, pairs=["phases.1.sped=0.4"])
    s = sweep.sweep(experiments.MISSION, grid={"phases.1.speed": [0.2, 0.4]}, mission=mission, jobs=1,
                    out_dir=tmp_path / "sw", progress=False)
    assert s.ok and len(s.table) == 2
    durations = sorted(s.table["phases.1.duration_s"])
    assert durations[0] < durations[1]  # the faster flight is shorter
