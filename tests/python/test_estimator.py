"""The base estimator in the loop (estimator.* settings): off, the controller reads the motion
capture and the log's seen base is it; on, the estimate bridges a motion-capture latency; the
metrics report the kind's numbers as the robot measured them beside the truth."""
import numpy as np
import pytest

from spidar import experiments, metrics, missions, profiles, rotations

HARDWARE = profiles.load_profile("hardware")


def _hover(**settings):
    return experiments.run("hover", **{**HARDWARE, "duration": 3.0, **settings})


def test_ideal_world_seen_base_is_the_true_base():
    r = experiments.run("hover", duration=1.0)
    assert np.array_equal(r.log["base_position_seen"], r.log["base_position"])
    assert np.array_equal(r.log["base_rpy_seen"], r.log["base_rpy"])
    assert "seen" not in r.metrics


def test_estimate_bridges_the_motion_capture_latency():
    # A 0.6 m flight at 0.5 m/s, the motion capture 30 ms late (between two 40 Hz ticks).
    fly = [missions.FlyTo(waypoints=[[0.6, 0.0, 0.0]], relative=True, speed=0.5, hold=0.5)]
    latency = {"sim.mocap_latency": 0.03, "sim.mocap_noise": False}
    raw = experiments.run("hover", mission=fly, **{**HARDWARE, "duration": 4.0, **latency})
    est = experiments.run("hover", mission=fly, **{**HARDWARE, "duration": 4.0, **latency, "estimator.enabled": True})
    for r in (raw, est):
        assert not r.metrics["fell"]
        assert r.log["base_velocity"][:, 0].max() > 0.4
    rms = {name: np.sqrt(np.mean((r.log["base_position_seen"] - r.log["base_position"]) ** 2))
           for name, r in (("raw", raw), ("estimate", est))}
    # The raw reading lags by 30 ms of motion (millimetres); the estimate predicts across it.
    assert rms["raw"] > 3e-3, rms
    assert rms["estimate"] < 0.1 * rms["raw"], rms


def test_seen_metrics_are_the_kinds_numbers_from_the_base_read():
    r = _hover(**{"estimator.enabled": True})
    seen = r.metrics["seen"]
    assert set(seen) == {"rms_position_error_m", "rms_rotation_error_deg", "joint_torque_limit_nm"}
    log = metrics.seen_log(r.log)
    # By hand: the CoG error moved by the base's position error; the attitude error with the base read.
    want = r.log["position_error"] - (r.log["base_position_seen"] - r.log["base_position"])
    assert np.allclose(log["position_error"], want)
    assert np.allclose(seen["rms_position_error_m"], np.sqrt(np.mean(want ** 2, axis=0)))
    assert seen["rms_position_error_m"] != r.metrics["rms_position_error_m"]


def test_rotations_round_trip_and_the_error_composition():
    rng = np.random.default_rng(3)
    rpy = rng.uniform([-1, -1.4, -3], [1, 1.4, 3], size=(50, 3))
    R = rotations.rpy_matrix(rpy)
    assert np.allclose(rotations.matrix_rpy(R), rpy)
    assert np.allclose(R @ np.swapaxes(R, -1, -2), np.eye(3))
    # With the base read equal to the truth, the seen attitude error is the logged one.
    log = {"base_position": rpy, "base_position_seen": rpy, "base_rpy": rpy, "base_rpy_seen": rpy,
           "position_error": rpy, "rotation_error": rpy[::-1] * 0.1}
    assert np.allclose(metrics.seen_log(log)["rotation_error"], log["rotation_error"])


def test_estimator_needs_the_accelerometer():
    with pytest.raises(ValueError, match=r"estimator\.enabled.*sim\.imu_accel"):
        experiments.run("hover", duration=0.5, **{"estimator.enabled": True})
