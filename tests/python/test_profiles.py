"""The shipped hardware profile: it loads as checked settings, every value has a source
comment, it runs with a scenario and is reproducible bit for bit from its seed."""
import re

import numpy as np
import pytest

from spidar import config, experiments, profiles


def test_hardware_profile_loads_as_known_settings():
    assert "hardware" in profiles.available()
    overrides = profiles.load_profile("hardware")
    keys = set(config.known_keys())
    assert overrides, "the profile is empty"
    for key in overrides:
        assert key in keys, key
    assert overrides["sim.servo_model"] is True
    assert overrides["control_rate"] == 40.0
    assert overrides["sim.joint_command_rate"] == 10.0


@pytest.mark.parametrize("name", ["hardware", "authors"])
def test_every_profile_value_has_a_source_comment(name):
    text = profiles.profile_path(name).read_text().splitlines()
    last_source = None
    for number, line in enumerate(text):
        if line.startswith("# source:"):
            last_source = number
        if re.match(r'^\s*("[^"]+"|[A-Za-z_.]+)\s*=', line):
            assert last_source is not None, f"line {number + 1} has no source comment before it: {line}"


def test_authors_profile_is_the_authors_controller_over_any_world():
    assert "authors" in profiles.available()
    authors = profiles.load_profile("authors")
    assert authors["joint_stretch_bias"] == pytest.approx(0.02 / 4.0)  # servo_angle_bias / its torque
    assert authors["joint_feedforward"] is False
    assert authors["gait.rolling_feet"] is False
    assert authors["takeoff_gimbal_hold"] == 8.0
    # it sets the controller, not the world: nothing of the simulation but the joint command rate
    assert {k for k in authors if k.startswith("sim.")} == {"sim.joint_command_rate"}


def test_profiles_compose_in_order_later_ones_winning(tmp_path):
    assert profiles.names(None) == []
    assert profiles.names("hardware") == ["hardware"]
    assert profiles.names("hardware, authors") == ["hardware", "authors"]
    assert profiles.names(["hardware", "authors"]) == ["hardware", "authors"]
    both = profiles.load_profiles(["hardware", "authors"])
    assert both == {**profiles.load_profile("hardware"), **profiles.load_profile("authors")}
    mine = tmp_path / "mine.toml"
    mine.write_text('joint_stretch_bias = 0.001\n')
    assert profiles.load_profiles(["hardware", "authors", mine])["joint_stretch_bias"] == 0.001
    assert profiles.load_profiles([mine, "authors"])["joint_stretch_bias"] == 0.005
    cfg = config.resolve("leg_lift", profile="hardware,authors")
    assert cfg.overrides["joint_stretch_bias"] == 0.005 and cfg.overrides["sim.servo_model"] is True
    with pytest.raises(ValueError, match="unknown profile"):
        config.resolve("leg_lift", profile=["hardware", "no_such_profile"])


def test_unknown_profile_and_bad_file_are_refused(tmp_path):
    with pytest.raises(ValueError, match="unknown profile"):
        profiles.load_profile("no_such_profile")
    bad = tmp_path / "bad.toml"
    bad.write_text('"sim.no_such_setting" = 1.0\n')
    with pytest.raises(ValueError, match="no_such_setting"):
        profiles.load_profile(bad)


def _short_hover(**extra):
    overrides = profiles.load_profile("hardware")
    overrides.update(extra)
    return experiments.run("hover", duration=2.0, **overrides)


def test_hardware_hover_is_reproducible_bit_for_bit():
    a = _short_hover()
    b = _short_hover()
    for key in ("position_error", "rotation_error", "thrust", "q", "phi", "theta", "joint_torque"):
        assert np.array_equal(a.log[key], b.log[key]), key
    c = _short_hover(**{"sim.seed": 7})
    assert not np.array_equal(a.log["thrust"], c.log["thrust"]), "another seed gave the same noise"


def test_cli_profile_sits_under_config_and_set(tmp_path, monkeypatch):
    from spidar import cli

    seen = {}

    class Stop(Exception):
        pass

    def fake_run(cfg, model=None, **options):
        seen.update(cfg.overrides)
        raise Stop

    monkeypatch.setattr(config, "run", fake_run)
    cfg = tmp_path / "c.toml"
    cfg.write_text('"sim.mocap_rate" = 50.0\n')
    with pytest.raises(Stop):
        cli.main(["run", "hover", "--out", str(tmp_path / "run"), "--profile", "hardware",
                  "--config", str(cfg), "--set", "sim.joint_command_rate=20.0", "--seed", "3", "-v"])  # -v: the error itself
    assert seen["sim.servo_model"] is True           # from the profile
    assert seen["sim.mocap_rate"] == 50.0            # --config over the profile
    assert seen["sim.joint_command_rate"] == 20.0    # --set over both
    assert seen["sim.seed"] == 3                     # an option over the profile's seed, not "given twice"
    seen.clear()
    with pytest.raises(Stop):
        cli.main(["run", "leg_lift", "--out", str(tmp_path / "run2"), "--profile", "hardware",
                  "--profile", "authors", "-v"])
    assert seen["sim.servo_model"] is True and seen["joint_stretch_bias"] == 0.005


def test_sweeps_can_randomise_every_numeric_profile_value():
    from spidar import sweep

    overrides = profiles.load_profile("hardware")
    numeric = {k: v for k, v in overrides.items() if isinstance(v, float) and not isinstance(v, bool)}
    assert "sim.joint_servo.backlash" in numeric and "sim.joint_servo.pulley_stiffness" in numeric
    ranges = {k: (0.5 * v, 1.5 * v) if v > 0 else (0.0, 1.0) for k, v in numeric.items()}
    ranges.pop("control_rate")  # keep the controller's rate; everything else is a simulation value
    points = sweep.points(random=2, ranges=ranges, seed=1)
    assert len(points) == 2
    for point in points:
        assert set(point) == set(ranges)
        for key, (lo, hi) in ranges.items():
            assert lo <= point[key] <= hi, key
