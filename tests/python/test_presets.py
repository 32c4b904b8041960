"""Presets are data: TOML files shipped in the package (settings, parameters, the paper's
numbers, which metrics and figures, and the phases), and a copy of one, run as a mission file,
is the same run; its parameters are knobs of that run only."""
import json
import shutil

import numpy as np
import pytest

from spidar import cli, config, experiments, missions, presets


@pytest.mark.parametrize("name", presets.available())
def test_every_shipped_preset_is_a_valid_file(name):
    p = presets.load(name)
    assert p.kind in presets.KINDS and set(p.figures) <= set(presets.FIGURES) and p.snapshots in presets.SNAPSHOTS
    config.normalize(p.settings)  # every key a setting
    if p.phases is not None:
        phases = missions.from_tables(presets.resolve(p.phases, p.parameters))
        assert phases and all(isinstance(ph, missions.Phase) for ph in phases)
    for key in p.parameters:
        assert key not in config.known_keys()


def test_preset_path_prints_the_shipped_file(capsys, tmp_path):
    assert cli.main(["preset-path", "seamless"]) == 0
    path = capsys.readouterr().out.strip()
    assert path == str(presets.preset_path("seamless")) and path.endswith("seamless.toml")
    with pytest.raises(SystemExit, match="unknown scenario 'seamles'; did you mean seamless"):
        cli.main(["preset-path", "seamles"])


def test_a_copy_of_a_preset_runs_as_the_preset_and_its_edits_take_effect(tmp_path, model):
    copy = tmp_path / "at.toml"
    shutil.copy(presets.preset_path("aerial_transformation"), copy)
    a = experiments.run("aerial_transformation", model, duration=3.0)
    b = experiments.run(mission=str(copy), model=model, duration=3.0)
    for key in ("q", "q_target", "thrust", "position_error", "base_position"):
        np.testing.assert_array_equal(a.log[key], b.log[key], err_msg=key)
    assert b.metrics["rms_position_error_m"] == a.metrics["rms_position_error_m"]   # its kind came with it
    assert b.metrics["paper"] == a.metrics["paper"] and not b.metrics["preset_mission"]
    # An edited parameter and an edited setting in the copy.
    copy.write_text(copy.read_text().replace("transform_start = 2.0", "transform_start = 1.0")
                    .replace('"allocation.w2" = 0.0', '"allocation.w2" = 0.5'))
    cfg = config.resolve(mission=str(copy), overrides={"duration": 3.0})
    assert cfg.mission_tables()[0] == {"type": "Hover", "duration": 1.0}
    assert cfg.build().allocation.w2 == 0.5
    # ... and the parameter given on the command line wins over the file's.
    cfg = config.resolve(mission=str(copy), pairs=["transform_time=9.0"])
    assert cfg.mission_tables()[1]["time"] == 9.0 and cfg.mission_tables()[3]["time"] == 9.0


def test_a_plain_mission_runs_with_the_mission_presets_settings(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text('[[phases]]\ntype = "Stand"\nduration = 1.0\n')
    cfg = config.resolve(mission=str(path))
    assert cfg.scenario == "mission" and cfg.plan().kind == "mission"
    assert config.flatten(cfg.build()) == config.flatten(config.resolve("mission", mission=[]).build())


def test_parameters_belong_to_their_preset():
    assert config.resolve("leg_lift", overrides={"lift_hold": 10}).mission_tables()[1]["hold"] == 10.0
    with pytest.raises(ValueError, match=r"unknown setting 'lift_hold'.*nor a parameter of this preset: "
                                         r"transform_start, transform_time, transform_hold"):
        config.resolve("aerial_transformation", overrides={"lift_hold": 10})
    with pytest.raises(ValueError, match="setting 'lift_leg' expects an int, got 1.5"):
        config.resolve("leg_lift", overrides={"lift_leg": 1.5})
    # A phase field of the preset's own phases is a key too.
    assert config.resolve("leg_lift", pairs=["phases.1.timeout=5.0"]).mission_tables()[1]["timeout"] == 5.0


@pytest.mark.parametrize("text, value", [("$a", 2), ("$a + $b", 2.5), ("max($a - 3, 0)", 0), ("-($b * 4) / 2", -1.0),
                                         ("min($a, $b)", 0.5), ("$c.d * 2", 6.0)])
def test_references_and_their_arithmetic(text, value):
    assert presets.evaluate(text, {"a": 2, "b": 0.5, "c.d": 3.0}) == value


@pytest.mark.parametrize("text, message", [
    ("$lift_hodl", "no parameter 'lift_hodl'; did you mean lift_hold"),
    ("__import__('os')", "only numbers"),
    ("$a ** 2", "only numbers"),
    ("$a +", "is not an expression"),
    ("$a / 0", "division by zero"),
])
def test_a_bad_reference_is_refused_by_name(text, message):
    with pytest.raises(ValueError, match=message):
        presets.evaluate(text, {"a": 1.0, "lift_hold": 30.0})


def test_a_mission_file_with_a_bad_reference_names_the_phase_and_field(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text('[parameters]\nt = 1.0\n[[phases]]\ntype = "Stand"\nduration = "$tt"\n')
    with pytest.raises(ValueError, match=r"m.toml: mission\[0\] Stand.duration = '\$tt': no parameter 'tt'"):
        config.resolve(mission=str(path))
    path.write_text('[preset]\nkind = "jump"\n[[phases]]\ntype = "Stand"\n')
    with pytest.raises(ValueError, match=r"kind = 'jump' must be one of flight, leg_lift, walk, mission"):
        config.resolve(mission=str(path))


def test_settings_files_hold_settings_only(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text('duration = 2.0\n[[phases]]\ntype = "Stand"\n')
    with pytest.raises(SystemExit, match=r"--config .*m.toml: the file has \[\[phases\]\]: give a mission file with --mission"):
        cli.main(["run", "hover", "--config", str(path), "--out", str(tmp_path / "o")])
    with pytest.raises(SystemExit, match=r"m.toml: a profile holds settings only, but this one has \[\[phases\]\]"):
        cli.main(["run", "hover", "--profile", str(path), "--out", str(tmp_path / "o")])
    with pytest.raises(SystemExit, match=r"profile '' is empty"):
        cli.main(["run", "hover", "--profile", "", "--out", str(tmp_path / "o")])


def test_a_saved_config_pins_the_phases_that_ran(tmp_path, model):
    cfg = config.resolve("leg_lift", overrides={"lift_hold": 1.0, "lift_start": 1.5, "duration": 5.0})
    saved = json.loads(config.save(cfg, tmp_path).read_text())
    assert saved["mission"][1]["hold"] == 1.0 and saved["meta"]["kind"] == "leg_lift"
    again, _ = config.load(tmp_path)
    assert missions.to_tables(again.plan().phases()) == missions.to_tables(cfg.plan().phases())
    assert config.flatten(again.build()) == config.flatten(cfg.build())
    assert again.plan().kind == "leg_lift" and again.plan().preset_mission
