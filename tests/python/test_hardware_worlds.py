"""The hardware profile's priors and its worlds: the priors file is checked (known settings,
ranges inside the declared ones, a shape and a reason each), a world is reproducible from its
number and inside every range, and the band table computes its percentiles, widths and counts
as stated."""
import json

import numpy as np
import pytest

from spidar import config, hardware_validation as hv, profiles

# Hardware-profile values whose sources say none is published or stated.
UNPUBLISHED = ["sim.joint_command_latency", "sim.mocap_rate", "sim.mocap_latency", "sim.mocap_position_noise_std",
               "sim.mocap_rotation_noise_std", "sim.imu_gyro_bias_std", "sim.joint_servo.sample_time",
               "sim.inlet_blockage", "sim.thrust_spread_std", "sim.mass_error_std", "sim.com_error_std",
               "sim.foot_friction", "sim.gimbal_offset_std"]


def test_every_unpublished_value_has_a_prior_with_a_reason():
    priors = hv.load_priors("hardware")
    for key in UNPUBLISHED:
        assert key in priors, key
    for key, p in priors.items():
        lo, hi = p["range"]
        assert lo < hi, key
        assert p["shape"] in hv.PRIOR_SHAPES
        assert len(p["reason"]) > 40, key


@pytest.mark.parametrize("text, message", [
    ('["sim.no_such"]\nrange = [0.0, 1.0]\nshape = "uniform"\nreason = "r"\n', "not a setting"),
    ('["sim.mocap_latency"]\nrange = [0.1, 0.0]\nshape = "uniform"\nreason = "r"\n', "low <= high"),
    ('["sim.mocap_latency"]\nrange = [0.0, 0.1]\nshape = "normal"\nreason = "r"\n', "not one of"),
    ('["sim.mocap_latency"]\nrange = [0.0, 0.1]\nshape = "loguniform"\nreason = "r"\n', "positive"),
    ('["sim.mocap_latency"]\nrange = [0.0, 0.1]\nshape = "uniform"\nreason = " "\n', "reason is empty"),
    ('["sim.mocap_latency"]\nrange = [0.0, 0.1]\nshape = "uniform"\n', "exactly range, shape and reason"),
    ('["sim.mocap_latency"]\nrange = [0.0, 2.0]\nshape = "uniform"\nreason = "r"\n', "range end 2.0"),
])
def test_bad_priors_are_refused_naming_file_and_key(tmp_path, text, message):
    path = tmp_path / "p.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as err:
        hv.load_priors(path)
    assert str(path) in str(err.value)


def test_a_world_is_its_number_and_inside_every_range():
    priors = hv.load_priors("hardware")
    a, b = hv.draw_world(3, priors), hv.draw_world(3, priors)
    assert a == b and a["sim.seed"] == 3
    other = hv.draw_world(4, priors)
    assert all(a[k] != other[k] for k in priors)
    for world in range(20):
        w = hv.draw_world(world, priors)
        for key, p in priors.items():
            assert p["range"][0] <= w[key] <= p["range"][1], (world, key)
    # log-uniform: the log of the draws spreads evenly over the log range (median near the
    # geometric mean over 400 worlds)
    key = "sim.mocap_position_noise_std"
    draws = np.array([hv.draw_world(w, priors)[key] for w in range(400)])
    lo, hi = priors[key]["range"]
    assert abs(np.median(np.log(draws)) - 0.5 * (np.log(lo) + np.log(hi))) < 0.2


def test_world_settings_are_accepted_by_the_run_and_the_authors_add_their_controller():
    ours = hv.world_overrides(0, "ours")
    authors = hv.world_overrides(0, "authors")
    config.resolve("hover", overrides=ours)
    config.resolve("leg_lift", overrides=authors)
    assert authors["joint_stretch_bias"] == 0.005 and "joint_stretch_bias" not in ours
    assert {k: v for k, v in authors.items() if k in ours and k.startswith("sim.") and k != "sim.joint_command_rate"} == \
        {k: v for k, v in ours.items() if k.startswith("sim.") and k != "sim.joint_command_rate"}  # the same world
    with pytest.raises(ValueError, match="controller"):
        hv.world_overrides(0, "theirs")


def test_bands_are_percentiles_over_worlds_beside_the_paper():
    # ten worlds of the leg lift with final errors 1..10 mm (paper: 10 mm) and 0.5 deg each
    res = {"leg_lift": {f"ours world {w}": {"final_position_mm": float(w + 1), "final_rotation_deg": 0.5}
                        for w in range(10)}}
    rows = {r["axis"]: r for r in hv.bands(res, "ours")}
    pos = rows["final position [mm]"]
    assert pos["p10"] == pytest.approx(np.percentile(np.arange(1, 11), 10))
    assert pos["p50"] == pytest.approx(5.5) and pos["median_ratio"] == pytest.approx(0.55)
    assert pos["width"] == pytest.approx(pos["p90"] / pos["p10"])
    assert not pos["inside"]  # 10 mm is above the 90th percentile (9.1)
    rot = rows["final rotation [deg]"]
    assert rot["inside"] and rot["width"] == pytest.approx(1.0) and rot["held_out"]
    assert hv.bands(res, "authors") == []
    table = hv.band_table(res)
    assert "ours, all (2 axes, 10 worlds): paper inside a band no wider than 4x on 1, median within 0.5-2x on 2" in table


def test_shipped_worlds_hold_twenty_worlds_of_both_controllers_and_the_sensitivity():
    res = hv.shipped_worlds()
    for scenario in hv.SCENARIOS:
        for controller in hv.CONTROLLERS:
            worlds = {hv.world_of(k, controller) for k in res[scenario]} - {None}
            assert worlds == set(range(20)), (scenario, controller)
            assert not [k for k, m in res[scenario].items() if "error" in m], scenario
        # and worlds 0-2 of the authors' with each effect taken out
        for effect in hv.WORLD_EFFECTS:
            assert {f"authors world {w} - {effect}" for w in range(3)} <= set(res[scenario]), (scenario, effect)
    for controller in hv.CONTROLLERS:
        for seen in (False, True):
            rows = hv.bands(res, controller, seen=seen)
            assert len(rows) == 12 and all(r["worlds"] == 20 for r in rows), (controller, seen)


def test_calibration_looks_at_the_aerial_transformation_only():
    paper = hv.PAPER["aerial_transformation"]
    res = {"aerial_transformation": {}, "leg_lift": {}}
    for w, scale in enumerate([0.1, 0.9, 3.0, 1.05]):  # world 3 is nearest the paper, then 1
        res["aerial_transformation"][f"ours world {w}"] = {k: [scale * v for v in paper[k]] for k in paper}
        # the leg lift would favour world 0: it must not matter
        res["leg_lift"][f"ours world {w}"] = {"final_position_mm": 10.0 if w == 0 else 99.0, "final_rotation_deg": 0.5}
    assert hv.calibration_distance(res, "ours", 3) == pytest.approx(np.log(1.05) ** 2)
    assert hv.calibrate(res, "ours", keep=0.5) == {3, 1}
    rows = {r["axis"]: r for r in hv.bands(res, "ours", worlds={3, 1})}
    assert rows["final position [mm]"]["p50"] == 99.0 and rows["final position [mm]"]["worlds"] == 2


def test_worlds_run_the_robots_estimator_and_keep_what_it_saw():
    assert hv.world_overrides(2, "authors")["estimator.enabled"] is True
    assert "estimator.enabled" not in hv.world_overrides(2, "ours", estimator=False)
    m = {"rms_position_error_m": [0.01, 0.02, 0.03], "rms_rotation_error_deg": [0.1, 0.2, 0.3],
         "seen": {"rms_position_error_m": [0.011, 0.02, 0.03], "rms_rotation_error_deg": [0.1, 0.2, 0.3]}}
    walk = {"drift_m": [0.1, 0.05], "drift_yaw_deg": 2.0, "gait_cycles_completed": 5, "fell": False,
            "seen": {"drift_m": [0.11, 0.05], "drift_yaw_deg": 2.5}}  # the run's own numbers: the truth's
    assert hv.metrics("seamless", walk)["seen"] == {"drift_mm": [110.0, 50.0], "drift_yaw_deg": 2.5, "cycles": 5,
                                                    "fell": False}
    out = hv.metrics("aerial_transformation", m)
    assert out["rms_position_mm"] == pytest.approx([10, 20, 30]) and out["seen"]["rms_position_mm"][0] == pytest.approx(11)
    res = {"aerial_transformation": {"ours world 0": out, "ours world 1": {"error": "ValueError: x"}}}
    true_rows, seen_rows = hv.bands(res, "ours"), hv.bands(res, "ours", seen=True)
    assert true_rows[0]["p50"] == pytest.approx(10) and seen_rows[0]["p50"] == pytest.approx(11)
    assert true_rows[0]["worlds"] == 1  # the failed world is left out, not a crash


def test_sensitivity_is_each_effects_part_of_the_error_over_the_paper():
    paper = hv.PAPER["leg_lift"]["final_position_mm"]  # 10 mm
    res = {"leg_lift": {}}
    for w, (full, without) in enumerate([(8.0, 6.0), (9.0, 8.0), (7.0, 9.0)]):
        res["leg_lift"][f"authors world {w}"] = {"final_position_mm": full, "final_rotation_deg": 0.4}
        res["leg_lift"][f"authors world {w} - backlash"] = {"final_position_mm": without, "final_rotation_deg": 0.4}
    rows = hv.sensitivity_rows(res, "authors")
    # per world (full - without) / paper: 0.2, 0.1, -0.2; the median 0.1
    assert rows["backlash"]["final position [mm]"] == pytest.approx(0.1 * 10.0 / paper)
    assert rows["backlash"]["final rotation [deg]"] == pytest.approx(0.0)
    assert rows["gyro"]["final position [mm]"] is None  # never taken out
    # without the estimator a world saw nothing of its own: that effect is read from the truth
    for w in range(3):
        res["leg_lift"][f"authors world {w}"]["seen"] = {"final_position_mm": 99.0, "final_rotation_deg": 9.0}
        res["leg_lift"][f"authors world {w} - estimator"] = {"final_position_mm": 7.0, "final_rotation_deg": 0.4}
    seen = hv.sensitivity_rows(res, "authors", seen=True)
    assert seen["estimator"]["final position [mm]"] == pytest.approx((8.0 - 7.0) / paper)  # worlds' 8, 9, 7 - 7
    assert seen["backlash"]["final position [mm]"] == pytest.approx(0.1)  # its twins saw nothing either: the truth
    assert set(rows) == set(hv.WORLD_EFFECTS)
    assert "| backlash | " in hv.sensitivity_table(res)
    assert hv.world_of("authors world 12", "authors") == 12
    assert hv.world_of("authors world 12 - backlash", "authors") is None


def test_a_run_that_fails_is_kept_as_its_error_and_the_others_go_on(tmp_path):
    out = tmp_path / "r.json"
    at = "aerial_transformation"
    runs = [("bad", {"sim.no_such_setting": 1.0}), ("good", {"duration": 0.5})]
    res = hv._collect([at], runs, out, jobs=1)
    assert "no_such_setting" in res[at]["bad"]["error"]
    assert "error" not in res[at]["good"] and len(res[at]["good"]["rms_position_mm"]) == 3
    assert hv._missing(res[at], "bad") and not hv._missing(res[at], "good")
    assert json.loads(out.read_text()) == res  # saved as it went
