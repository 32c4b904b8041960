"""Scenarios from Python: settings, metrics, outputs, the CLI, and the GIL released."""
import json
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import spidar
from spidar import config, experiments


def test_unknown_and_mistyped_settings_are_refused():
    with pytest.raises(ValueError, match="unknown scenario 'flip'"):
        experiments.make_scenario("flip")
    with pytest.raises(ValueError, match="unknown setting 'gains.kf_q'"):
        experiments.make_scenario("hover", **{"gains.kf_q": [1, 2, 3]})
    with pytest.raises(ValueError, match="unknown setting 'simulation.dt'"):
        experiments.make_scenario("hover", **{"simulation.dt": 0.002})
    with pytest.raises(ValueError, match=r"setting 'duration' expects a float, got 'long' \(str\)"):
        experiments.make_scenario("hover", duration="long")


def test_bad_scenario_values_raise_before_running(model):
    sc = experiments.make_scenario("hover", control_rate=5000.0)
    with pytest.raises(spidar.ModelError, match=r"control_rate = 5000 Hz is faster than the physics: it must be at most 1 / sim.dt = 1000 Hz"):
        spidar._core.run_scenario(model, sc, experiments.make_mission("hover"))


def test_presets_carry_the_papers_settings():
    at = experiments.make_scenario("aerial_transformation")
    assert at.allocation.w2 == 0.0 and np.allclose(at.gains.kf_p, [3.6, 3.6, 2.8])
    assert np.allclose(at.gains.kt_i, [0.3, 0.3, 0.1])
    lift = experiments.make_scenario("leg_lift")
    assert lift.terrestrial_allocation.w1 == lift.terrestrial_allocation.w2 == 1.0
    assert lift.terrestrial_allocation.max_joint_torque == 1.5 and lift.altitude_gain == 25.0
    assert lift.joint_torque_reserve == 0.5
    assert np.degrees(lift.inner_pitch) == pytest.approx(-16.0)
    lift_lift = config.resolve("leg_lift").mission_tables()[1]
    assert lift_lift["type"] == "LegLift" and np.degrees(lift_lift["pitch"]) == pytest.approx(-28.0)
    assert config.resolve("seamless").mission_tables()[1]["cycles"] == 5


def test_hover_metrics_and_log(model):
    result = experiments.run("hover", model, duration=2.0)
    m, log = result.metrics, result.log
    assert log["time"].shape == (200,) and log["q"].shape == (200, model.num_joints)
    assert log["thrust"].shape == (200, model.num_rotors)
    for key in ("rms_position_error_m", "rms_rotation_error_deg", "controller_rate_hz", "wall_time_s",
                "sim_time_s", "real_time_factor", "paper"):
        assert key in m
    assert max(m["rms_position_error_m"]) < 0.01
    assert m["max_thrust_n"] <= m["thrust_limit_n"]
    assert m["paper"]["rms_position_error_m"] == [0.014, 0.023, 0.038]


def test_run_releases_the_gil(model):
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    thread = threading.Thread(target=count)
    thread.start()
    t0 = time.perf_counter()
    experiments.run("hover", model, duration=20.0)
    elapsed = time.perf_counter() - t0
    stop.set()
    thread.join()
    # While C++ ran, the other thread kept being scheduled (it would be starved with the GIL held).
    assert len(ticks) > 0.2 * elapsed / 0.001


def test_leg_lift_short(model):
    m = experiments.run("leg_lift", model, duration=13.0, lift_start=1.0, lift_hold=9.0).metrics
    assert m["touchdown_ok"]
    assert m["lifted_leg_thrust_n"] > 1.5 * m["other_legs_thrust_n"]
    assert m["final_position_error_m"] < 0.01 and m["final_rotation_error_deg"] < 0.5
    # Every servo torque, at every physics step, within the paper's 1.5 N m; the allocation's
    # own tau_q within its bound (the altitude term of eqs 27-28 bypasses the QP: 0.01 N m).
    assert m["joint_torque_bound_nm"] == 1.5
    assert m["max_abs_joint_torque_peak_nm"] <= 1.5
    assert m["max_abs_joint_torque_command_nm"] <= m["allocation_joint_torque_bound_nm"] + 0.01


def test_leg_lift_without_the_torque_reserve_exceeds_the_bound_at_contact_changes(model):
    """The PD share of the servo torque comes on top of the allocation's tau_q: with the paper's
    bound in the QP itself, the foot's unloading and touchdown push servos past 1.5 N m."""
    m = experiments.run("leg_lift", model, duration=13.0, lift_start=1.0, lift_hold=9.0,
                        joint_torque_reserve=0.0).metrics
    assert m["allocation_joint_torque_bound_nm"] == 1.5
    assert m["max_abs_joint_torque_command_nm"] <= 1.5 + 0.01
    assert m["max_abs_joint_torque_peak_nm"] > 1.6


def test_cli_run_writes_metrics_log_and_figures(tmp_path):
    out = tmp_path / "at"
    subprocess.run([sys.executable, "-m", "spidar.cli", "run", "aerial_transformation", "--duration", "3",
                    "--out", str(out), "--control-rate", "40", "--realistic", "--seed", "2"],
                   check=True, capture_output=True, text=True)
    m = json.loads((out / "metrics.json").read_text())
    assert m["controller_rate_hz"] == 40.0 and m["sim_time_s"] == pytest.approx(3.0)
    assert (out / "aerial_transformation.png").stat().st_size > 10_000
    assert (out / "log.npz").is_file()
    bad = subprocess.run([sys.executable, "-m", "spidar.cli", "run", "hover", "--out", str(out),
                          "--set", "gains.kp=1"], capture_output=True, text=True)
    assert bad.returncode != 0 and "unknown setting 'gains.kp'" in bad.stderr


def test_external_wrench_at_a_limb_end_known_and_unknown(model):
    """10 N down and 5 N sideways on foot1 from t = 2 s while hovering: as a disturbance it
    tilts and moves the robot; known to the controller (feed-forward in eqs 15 and 18) it
    barely shows."""
    def run(known):
        w = spidar._core.ExternalWrench("foot1", force=[5.0, 0.0, -10.0], start=2.0, known=known)
        log = experiments.run("hover", model, duration=6.0, external_wrenches=[w]).log
        return np.linalg.norm(log["position_error"], axis=1).max()

    assert run(False) > 0.05
    assert run(True) < 0.005
    bad = spidar._core.ExternalWrench("no_such_link", force=[1.0, 0.0, 0.0])
    with pytest.raises(spidar.ModelError, match=r"external_wrenches\[0\].link = 'no_such_link' must be a link of"):
        experiments.run("hover", model, duration=0.1, external_wrenches=[bad])
    twice = [spidar._core.ExternalWrench("foot1"), spidar._core.ExternalWrench("foot1")]
    with pytest.raises(spidar.ModelError, match="one per link"):
        experiments.run("hover", model, duration=0.1, external_wrenches=twice)


def test_rolling_feet_make_the_torso_shift_one_stride(model):
    """The sphere feet roll as the legs turn: a planner that keeps the contact points fixed
    moves the torso 13 mm further than planned in the torso shift; with rolling_feet the
    shift is the stride."""
    def shift(rolling):
        log = experiments.run("walk", model, duration=30.0, **{"gait.cycles": 1, "gait.rolling_feet": rolling}).log
        during = np.flatnonzero(log["gait_phase"] == 4)  # GaitPhase.TorsoShift
        return log["base_position"][during[-1], 0] - log["base_position"][during[0], 0]

    stride = config.resolve("walk").value("gait.stride")
    assert abs(shift(True) - stride) < 0.002
    assert shift(False) - stride > 0.008


def test_takeoff_climbs_to_its_target_without_overshoot(model):
    """After one gait cycle the robot takes off and climbs 0.5 m: the climb's velocity and
    acceleration are fed forward, so the CoG neither lags far behind the profile nor
    overshoots its final height (without the acceleration: 7.2 cm behind, 8.5 cm over)."""
    r = experiments.run("seamless", model, duration=80.0, **{"gait.cycles": 1})
    log = r.log
    assert log["takeoff_time"] > 0
    flying = log["time"] >= log["takeoff_time"]
    cog, target = log["cog_position"][flying, 2], log["cog_target"][flying, 2]
    assert target[-1] - target[0] == pytest.approx(0.5, abs=1e-9)
    assert (target - cog).max() < 0.04
    assert cog.max() - target[-1] < 0.02
    assert max(r.metrics["flight_rms_position_error_m"]) < 0.005
