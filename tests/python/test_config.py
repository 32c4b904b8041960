"""spidar.config: keys and types checked, TOML round trip, saved configs reproduce runs."""
import json

import numpy as np
import pytest

import spidar
from spidar import _core, config, experiments

# A short, noisy run: its metrics depend on the seed, so a re-run proves the seed was kept.
SHORT = {"duration": 2.0, "sim.rotor_noise": True, "sim.mocap_noise": True, "sim.seed": 7}


def physics_metrics(metrics):
    return {k: v for k, v in metrics.items() if k not in config.TIMING_METRICS}


@pytest.mark.parametrize("key", ["gains.kfp", "sim.rotor_nosie", "duraton", "allocation.vectoring.min_trust"])
def test_unknown_key_is_refused_with_its_name_and_the_nearest_ones(key):
    with pytest.raises(ValueError, match=f"unknown setting '{key}'; did you mean") as err:
        config.resolve("hover", overrides={key: 1.0})
    assert any(k in str(err.value) for k in config.known_keys())


@pytest.mark.parametrize("key, value, expected", [
    ("sim.solver_iterations", 2.5, "an int"),
    ("gains.kf_p", [1.0, 2.0], "a list of 3 floats"),
    ("gains.kf_p", 3.0, "a list of 3 floats"),
    ("sim.rotor_noise", 1, "a bool"),
    ("duration", "long", "a float"),
    ("duration", True, "a float"),
    ("allocation.solver", "CVXOPT", "one of PROXQP, NLOPT_SLSQP"),
])
def test_wrong_type_is_refused_with_the_key_named(key, value, expected):
    with pytest.raises(ValueError, match=f"setting '{key}' expects {expected}"):
        config.resolve("hover", overrides={key: value})


def test_values_are_converted_to_the_settings_types():
    cfg = config.resolve("walk", overrides={"duration": 3, "gains.kf_p": (4, 4, 3), "allocation.solver": "nlopt_slsqp"},
                         pairs=["sim.rotor_noise=true", "gait.cycles=2", "gains.kt_p.2=12"])
    assert cfg.overrides == {"duration": 3.0, "gains.kf_p": [4.0, 4.0, 3.0], "allocation.solver": "NLOPT_SLSQP",
                             "sim.rotor_noise": True, "gait.cycles": 2, "gains.kt_p.2": 12.0}
    sc = cfg.build()
    assert sc.duration == 3.0 and sc.sim.rotor_noise
    assert cfg.mission_tables()[1] == {"type": "Walk", "cycles": 2, "stride": 0.2, "direction": 0.0}  # a parameter
    assert sc.allocation.solver == _core.AllocationSolver.NLOPT_SLSQP
    np.testing.assert_array_equal(sc.gains.kf_p, [4.0, 4.0, 3.0])
    np.testing.assert_array_equal(sc.gains.kt_p, [15.0, 15.0, 12.0])   # one component set
    with pytest.raises(ValueError, match="'gains.kf_p.3': 'gains.kf_p' has 3 components"):
        config.normalize({"gains.kf_p.3": 1.0})
    with pytest.raises(ValueError, match="unknown setting 'kind'"):
        config.normalize({"kind": 1})


def test_flatten_lists_every_setting_and_each_one_sets_back():
    sc = experiments.make_scenario("leg_lift")
    flat = config.flatten(sc)
    for key in ("duration", "control_rate", "sim.seed", "sim.joint_gains.kp", "gains.kf_p", "gait.lift_angle",
                "allocation.vectoring.min_thrust", "terrestrial_allocation.max_joint_torque", "allocation.solver"):
        assert key in flat
    assert flat["terrestrial_allocation.max_joint_torque"] == 1.5   # the preset, not the struct default
    assert "kind" not in flat
    # Every key takes its own value back, and a changed value lands on the right field.
    again = config.apply(_core.Scenario(), flat)
    assert config.flatten(again) == flat
    config.apply(again, {"sim.joint_gains.kd": 7.5, "allocation.vectoring.min_cos_theta": 0.25})
    assert again.sim.joint_gains.kd == 7.5 and again.allocation.vectoring.min_cos_theta == 0.25
    assert again.sim.gimbal_pitch_gains.kd == flat["sim.gimbal_pitch_gains.kd"]


def test_toml_round_trip(tmp_path):
    cfg = config.resolve("aerial_transformation", overrides={**SHORT, "gains.kf_p": [4.0, 4.0, 3.0],
                                                             "gains.kt_d.2": 6.0, "allocation.solver": "NLOPT_SLSQP",
                                                             "allocation.vectoring.min_thrust": 1e-7})
    for full in (False, True):
        path = tmp_path / f"run_{full}.toml"
        path.write_text(config.to_toml(cfg, full=full))
        back = config.resolve(toml=path)
        assert back.scenario == "aerial_transformation"
        assert config.flatten(back.build()) == config.flatten(cfg.build())
        assert back.mission_tables() == cfg.mission_tables()   # the parameters' values are in the phases


def test_toml_tables_pairs_win_and_errors_name_the_file(tmp_path):
    path = tmp_path / "gains.toml"
    path.write_text('scenario = "hover"\nduration = 4.0\n[gains]\nkf_p = [5.0, 5.0, 3.5]\n'
                    '[sim]\nrotor_noise = true\nseed = 11\n')
    cfg = config.resolve(toml=path, pairs=["duration=2.5"])
    assert cfg.scenario == "hover"
    assert cfg.overrides == {"duration": 2.5, "gains.kf_p": [5.0, 5.0, 3.5], "sim.rotor_noise": True, "sim.seed": 11}
    assert config.load_overrides(path) == {"duration": 4.0, "gains.kf_p": [5.0, 5.0, 3.5],
                                           "sim.rotor_noise": True, "sim.seed": 11}
    bad = tmp_path / "bad.toml"
    bad.write_text("[gains]\nkf_q = [1.0, 1.0, 1.0]\n")
    with pytest.raises(ValueError, match=r"bad.toml: unknown setting 'gains.kf_q'; did you mean gains.kf_"):
        config.load_overrides(bad)
    bad.write_text("[sim]\nseed = 1.5\n")
    with pytest.raises(ValueError, match=r"bad.toml: setting 'sim.seed' expects an int"):
        config.load_overrides(bad)


def test_saved_config_reproduces_the_run_bit_for_bit(tmp_path, model):
    cfg = config.resolve("aerial_transformation", overrides=SHORT, pairs=["gains.kt_p.2=12"])
    first = config.run(cfg, model)
    path = config.save(cfg, tmp_path)
    saved = json.loads(path.read_text())
    assert saved["seed"] == 7 and saved["spidar_version"] == spidar.__version__
    assert saved["urdf_sha256"] == config.sha256(saved["urdf"]) and len(saved["urdf_sha256"]) == 64
    assert saved["settings"]["gains.kt_p"] == [15.0, 15.0, 12.0]
    again = config.rerun(path, model)
    assert physics_metrics(again.metrics) == physics_metrics(first.metrics)
    for name in ("position_error", "rotation_error", "thrust", "q"):
        np.testing.assert_array_equal(again.log[name], first.log[name])
    # The seed matters: another one gives other numbers.
    other = config.run(config.resolve("aerial_transformation", overrides={**SHORT, "sim.seed": 8}), model)
    assert other.metrics["rms_position_error_m"] != first.metrics["rms_position_error_m"]


def test_log_frame_has_one_row_per_tick(model):
    result = config.run(config.resolve("hover", overrides={"duration": 0.5}), model)
    frame = config.log_frame(result.log)
    assert len(frame) == len(result.log["time"])
    assert {"position_error_0", "position_error_2", "thrust_7", "mode"} <= set(frame.columns)


def test_a_run_in_memory_reports_its_progress_and_gives_the_same_log(model):
    cfg = config.resolve("hover", overrides={"duration": 0.5})
    calls = []
    result = config.run(cfg, model, on_chunk=lambda t, rows: calls.append((t, rows)))
    alone = config.run(cfg, model)
    times = [t for t, _ in calls]
    assert len(calls) >= 2 and times == sorted(times) and times[-1] == pytest.approx(0.5)
    assert calls[-1][1] == len(result.log["time"])
    for name in ("time", "position_error", "thrust", "q"):
        np.testing.assert_array_equal(result.log[name], alone.log[name])


def test_external_wrenches_as_tables_in_toml_configs_and_saved_runs(tmp_path, model):
    (tmp_path / "push.toml").write_text(
        'scenario = "hover"\nduration = 2.0\n\n'
        '[[external_wrenches]]\nlink = "foot1"\nforce = [5.0, 0.0, -10.0]\nstart = 0.5\nknown = true\n')
    cfg = config.resolve(toml=tmp_path / "push.toml")
    (push,) = cfg.overrides["external_wrenches"]
    assert push["link"] == "foot1" and push["force"] == [5.0, 0.0, -10.0] and push["known"] is True
    assert push["torque"] == [0.0, 0.0, 0.0] and push["stop"] > 1e299          # defaults filled in
    built = cfg.build().external_wrenches
    assert len(built) == 1 and isinstance(built[0], spidar.ExternalWrench) and built[0].start == 0.5
    # Saved with the run and read back to the same run; the TOML writer reads back too.
    first = config.run(cfg, model)
    config.save(cfg, tmp_path / "run")
    again = config.rerun(tmp_path / "run" / config.CONFIG_FILE, model)
    assert np.array_equal(first.log["position_error"], again.log["position_error"])
    (tmp_path / "back.toml").write_text(config.to_toml(cfg))
    assert config.resolve(toml=tmp_path / "back.toml").overrides == cfg.overrides
    # The wrench is felt: the same run without it differs.
    plain = config.run(config.resolve("hover", overrides={"duration": 2.0}), model)
    assert not np.array_equal(first.log["thrust"], plain.log["thrust"])


@pytest.mark.parametrize("wrenches, message", [
    ([{"link": "foot1", "forse": [1.0, 0.0, 0.0]}], r"external_wrenches\[0\]' has unknown field\(s\) forse"),
    ([{"force": [1.0, 0.0, 0.0]}], r"external_wrenches\[0\]' needs a 'link'"),
    ([{"link": "foot1", "force": [1.0, 0.0]}], r"external_wrenches\[0\].force' expects a list of 3 floats"),
    ([{"link": "foot1", "known": "yes"}], r"external_wrenches\[0\].known' expects a bool"),
    (3, "expects a list of tables"),
])
def test_bad_external_wrench_tables_are_refused_by_name(wrenches, message):
    with pytest.raises(ValueError, match=message):
        config.resolve("hover", overrides={"external_wrenches": wrenches})
