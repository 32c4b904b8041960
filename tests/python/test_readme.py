"""The README (and docs/*.md) as a tested manual.

1. Every shell and Python block runs, as a reader would run it: Python blocks saved as a script
   and run by this interpreter with the package under test on PYTHONPATH; shell blocks by bash
   with `spidar`, `python` and `python3` meaning this interpreter and package. The blocks of a
   section run in order in one fresh directory that holds links to the checkout's `examples/`
   and `bench/`. A block is shortened or skipped only by a directive in the README's source,
   with its reason (tests/python/readme_blocks.py); skipped blocks are reported as skipped.
2. Every number the text states about a result is tied, in STATED below, to the value the code
   gives now, within the rounding it is written with (a half unit of its last digit): a
   stated number that drifts fails its group, and a wording change that loses one fails too.

    python tests/python/test_readme.py          # the inventory: blocks run, shortened, skipped
"""
import json
import math
import os
import re
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import readme_blocks as rb  # noqa: E402

import spidar  # noqa: E402

ROOT = rb.ROOT
PACKAGE = Path(spidar.__file__).resolve().parents[1]  # the package under test: a checkout's or the wheel's
README = ROOT / "README.md"
BLOCKS = rb.all_blocks()
SECTIONS = rb.sections(BLOCKS)
SKIPPED = [b for b in BLOCKS if b.kind in ("shell", "python") and b.skip_reason is not None]
TIMEOUT = 600


# ---------------------------------------------------------------------------------------------
# 1. The blocks run

def _environment(tmp):
    """PATH with `spidar`, `python`, `python3` for the package under test, and its PYTHONPATH."""
    bindir = tmp / ".bin"
    bindir.mkdir()
    wrappers = {"spidar": f'exec "{sys.executable}" -m spidar.cli "$@"',
                "python": f'exec "{sys.executable}" "$@"', "python3": f'exec "{sys.executable}" "$@"'}
    for name, body in wrappers.items():
        path = bindir / name
        path.write_text(f"#!/bin/sh\n{body}\n")
        path.chmod(0o755)
    env = dict(os.environ)
    env["PATH"] = f"{bindir}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = str(PACKAGE) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env["MPLBACKEND"] = "Agg"
    return env


def _run_block(block, cwd, env, index):
    code = block.runnable()
    if block.kind == "shell":
        script = cwd / f"block{index}.sh"
        script.write_text("set -euo pipefail\n" + code)
        cmd = ["bash", str(script)]
    else:
        script = cwd / f"block{index}.py"
        script.write_text(code)
        cmd = [sys.executable, str(script)]
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=TIMEOUT)
    assert proc.returncode == 0, (f"{block.where} ({block.kind} block, as run:)\n{code}\n"
                                  f"exit {proc.returncode}\nstdout:\n{proc.stdout[-3000:]}\n"
                                  f"stderr:\n{proc.stderr[-5000:]}")
    return proc


@pytest.mark.parametrize("key", sorted(SECTIONS), ids=[f"{d}#{s}" for d, s in sorted(SECTIONS)])
def test_section_runs(key, tmp_path):
    env = _environment(tmp_path)
    for name in ("examples", "bench"):            # the README's commands run from a checkout
        (tmp_path / name).symlink_to(ROOT / name)
    for i, block in enumerate(SECTIONS[key]):
        _run_block(block, tmp_path, env, i)


@pytest.mark.parametrize("block", SKIPPED, ids=[b.where for b in SKIPPED])
def test_skipped_block(block):
    assert block.skip_reason.strip()
    pytest.skip(f"{block.where} not run: {block.skip_reason}")


def test_the_inventory_accounts_for_every_block():
    """Every block is code that runs, code skipped with a reason, data that parses, or text;
    every directive applies (none is stale)."""
    counts = inventory()
    code = [b for b in BLOCKS if b.kind in ("shell", "python")]
    assert counts["run"] + counts["skipped"] == len(code) and counts["run"] >= 15, counts
    for b in BLOCKS:
        if b.kind in ("shell", "python") and b.skip_reason is None:
            b.runnable()                          # raises if a directive matches nothing
        for d in b.directives:
            assert d.reason, d
        if b.kind == "text":
            assert not b.directives, f"{b.where}: a directive on a text block"


def test_toml_blocks_parse_and_the_wrench_table_is_a_setting(tmp_path):
    from spidar import config

    data = [b for b in BLOCKS if b.kind == "data"]
    assert data
    for b in data:
        tomllib.loads(b.code)
    wrench = next(b for b in data if "[[external_wrenches]]" in b.code)
    path = tmp_path / "wrench.toml"
    path.write_text(wrench.code)
    (w,) = config.resolve("hover", toml=str(path)).plan().scenario.external_wrenches
    assert w.link == "foot1" and w.known and list(w.force) == [5.0, 0.0, -10.0] and w.start == 2.0


def inventory():
    counts = {"run": 0, "shortened": 0, "skipped": 0, "data": 0, "text": 0}
    for b in BLOCKS:
        if b.kind in ("shell", "python"):
            if b.skip_reason is not None:
                counts["skipped"] += 1
            else:
                counts["run"] += 1
                counts["shortened"] += bool(b.directives)
        else:
            counts[b.kind] += 1
    return counts


# directive mechanism itself

def test_a_directive_needs_a_reason_and_must_match():
    text = "## s\n<!-- test: skip: -->\n```sh\necho\n```\n"
    with pytest.raises(rb.DirectiveError, match="needs a reason"):
        rb.blocks(README, text)
    text = "## s\n<!-- test: replace `nothere` by `x`: shorter -->\n```sh\necho hi\n```\n"
    (b,) = rb.blocks(README, text)
    with pytest.raises(rb.DirectiveError, match="not in the block"):
        b.runnable()
    text = "## s\n<!-- test: append `--duration 2` to `spidar run`: shorter -->\n```sh\nspidar run hover --out o   # note\n```\n"
    (b,) = rb.blocks(README, text)
    assert b.runnable() == "spidar run hover --out o --duration 2  # note\n"
    with pytest.raises(rb.DirectiveError, match="unknown test directive"):
        rb.blocks(README, "<!-- test: shorten everything -->\n```sh\necho\n```\n")
    with pytest.raises(rb.DirectiveError, match="not right above"):
        rb.blocks(README, "<!-- test: skip: why -->\nprose\n```sh\necho\n```\n")


# ---------------------------------------------------------------------------------------------
# 2. The numbers the text states

_NUMBER = r"([−-]?\d+(?:[ \u2009\u202f]\d{3})*(?:\.\d+)?)"


def normalized(text):
    return " ".join(text.split())


def _to_float(s):
    return float(s.replace("−", "-").replace(" ", "").replace("\u2009", "").replace("\u202f", ""))


def _half_unit(s):
    s = s.replace("−", "-")
    return 0.5 * 10.0 ** -(len(s.split(".")[1]) if "." in s else 0)


@dataclass
class Stated:
    """Numbers of the text: `pattern` is the text with each number as {} (whitespace as in the
    rendered page); `value(ctx)` gives the code's values in the units written; `slack` widens
    the tolerance for a number the text calls "about" (and `note` says so)."""
    pattern: str
    value: object
    group: str
    slack: float = 1.0       # tolerance in half units of the last digit written
    note: str = ""

    def regex(self):
        parts = normalized(self.pattern).split("{}")
        return re.compile(_NUMBER.join(re.escape(p) for p in parts))


def check(stated, text, ctx):
    """The list of problems of `stated` in `text` (empty: every number agrees)."""
    matches = list(stated.regex().finditer(normalized(text)))
    if not matches:
        return [f"not found in the text (reworded? update STATED): {stated.pattern!r}"]
    values = [float(v) for v in np.atleast_1d(np.asarray(stated.value(ctx), dtype=float))]
    problems = []
    for m in matches:
        written = m.groups()
        if len(written) != len(values):
            return [f"{stated.pattern!r}: {len(written)} numbers written, {len(values)} values"]
        for w, v in zip(written, values):
            if not math.isfinite(v) or abs(_to_float(w) - v) > stated.slack * _half_unit(w) + 1e-12:
                problems.append(f"{stated.pattern!r}: written {w}, the code gives {v:.6g}")
    return problems


class Context:
    """The values the numbers are checked against, computed once per group and process."""

    @property
    @lru_cache(maxsize=None)
    def golden(self):
        # Recorded full-length runs; test_golden_logs checks that the code still gives them.
        return json.loads((ROOT / "tests" / "fixtures" / "golden_logs.json").read_text())

    def metrics(self, case):
        return self.golden[case]["metrics"]

    @lru_cache(maxsize=None)
    def run(self, name, **overrides):
        from spidar import experiments
        return experiments.run(name, **overrides)

    @lru_cache(maxsize=None)
    def run_wrench(self, known):
        import spidar
        from spidar import experiments
        push = spidar.ExternalWrench("foot1", force=[5.0, 0.0, -10.0], start=2.0, known=known)
        return experiments.run("hover", duration=6.0, external_wrenches=[push])

    @property
    @lru_cache(maxsize=None)
    def hardware(self):
        from spidar import hardware_validation
        return hardware_validation.shipped_results()

    @property
    @lru_cache(maxsize=None)
    def model(self):
        import spidar
        return spidar.load_model()

    @property
    def weight(self):
        from spidar import _core
        return self.model.total_mass * _core.GRAVITY

    @property
    @lru_cache(maxsize=None)
    def profile(self):
        from spidar import profiles
        return profiles.load_profile("hardware")

    def paper(self, name):
        from spidar import presets
        return presets.load(name).paper

    @property
    @lru_cache(maxsize=None)
    def parquet_columns(self):
        """The columns of a streamed log (the same for every run: one per scalar signal)."""
        import tempfile
        from spidar import experiments, logstream
        with tempfile.TemporaryDirectory() as tmp:
            experiments.run("hover", duration=1.0, log_rate=10.0, stream=f"{tmp}/log.parquet", chunk_time=0.5)
            return logstream.read(f"{tmp}/log.parquet").num_columns

    @property
    @lru_cache(maxsize=None)
    def mcap_messages_per_row(self):
        """(messages per log row, messages once) of `spidar export --mcap` on a 1 s hover."""
        import tempfile
        from mcap.reader import make_reader
        with tempfile.TemporaryDirectory() as tmp:
            env = {**os.environ, "PYTHONPATH": str(PACKAGE)}
            cli = [sys.executable, "-m", "spidar.cli", "-q"]
            subprocess.run(cli + ["run", "hover", "--duration", "1", "--no-figures", "--out", f"{tmp}/h"],
                           env=env, check=True, timeout=TIMEOUT)
            subprocess.run(cli + ["export", f"{tmp}/h", "--mcap", f"{tmp}/h.mcap"], env=env, check=True, timeout=TIMEOUT)
            rows = len(np.load(f"{tmp}/h/log.npz")["time"])
            with open(f"{tmp}/h.mcap", "rb") as f:
                summary = make_reader(f).get_summary()
        topics = {c.id: c.topic for c in summary.channels.values()}
        counts = {topics[k]: v for k, v in summary.statistics.channel_message_counts.items()}
        once = counts.pop("/tf_static")
        assert set(counts.values()) == {rows}, counts
        return len(counts), once

    @property
    @lru_cache(maxsize=None)
    def cem(self):
        out = subprocess.run([sys.executable, str(ROOT / "examples" / "cem_gains.py")], capture_output=True,
                             text=True, env={**os.environ, "PYTHONPATH": str(PACKAGE)}, timeout=TIMEOUT, check=True)
        m = re.search(r"paper's gains ([\d.]+) m -> best ([\d.]+) m", out.stdout)
        assert m, out.stdout
        return float(m.group(1)), float(m.group(2))


def _walk_torque(result):
    """The largest servo torque of a run's Walk phase (control rate)."""
    return next(p for p in result.metrics["phases"] if p["type"] == "Walk")["max_abs_joint_torque_nm"]


def _phase(result, label):
    return next(p for p in result.metrics["phases"] if p["label"] == label)


def _hw(ctx, scenario, label, key):
    return np.asarray(ctx.hardware[scenario][label][key], dtype=float)


def _seeds(ctx, scenario, key):
    return np.array([m[key] for label, m in ctx.hardware[scenario].items() if label.startswith("hardware seed")])


def _ground_effect(c):
    """Standing pose on the floor: the outer and inner rotors' thrust gain [%] and the outer height."""
    from spidar import _core, experiments
    state = c.model.neutral_state()
    state.q = _core.standing_pose(c.model, experiments.make_scenario("leg_lift"))
    state.base_position = [0.0, 0.0, _core.base_height_on_ground(c.model, state)]
    data = c.model.compute(state)
    z = data.cog_world[2] + data.rotor_position[:, 2]      # base level: CoG axes are world axes
    radius = c.profile["sim.rotor_radius"]
    outer, inner = z.min(), z.max()
    return [100 * (_core.ground_effect_ratio(outer, radius) - 1), outer, 100 * (_core.ground_effect_ratio(inner, radius) - 1)]


def _episode_steps():
    import gymnasium as gym
    from spidar import envs  # registers the ids
    return [gym.spec(f"spidar/{task}-v0").max_episode_steps for task in envs.EPISODE_STEPS]


def _log_kib_per_second():
    from spidar import experiments
    r = experiments.run("hover", duration=1.0)
    n = len(r.log["time"])
    row = sum(np.asarray(v).nbytes for v in r.log.values()
              if isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == n) / n
    return row * r.metrics["controller_rate_hz"] / 1024


SEAMLESS_NO_ROLL = {"gait.rolling_feet": False}
STATED = [
    # -- recorded full-length runs (the golden logs' metrics)
    Stated("Leg lift, 100 Hz, ideal sensing: {}, {} and {} Nm", group="golden", value=lambda c: [
        c.metrics("leg_lift")[k] for k in ("max_abs_joint_torque_nm", "max_abs_joint_torque_peak_nm",
                                           "max_abs_joint_torque_command_nm")]),
    Stated("5 cycles goes from [0.052, −0.017] m and 0.25° to [{}, {}] m and {}°", group="golden",
           value=lambda c: c.metrics("seamless")["drift_m"] + [c.metrics("seamless")["drift_yaw_deg"]]),
    Stated("the largest walking servo torque from 2.75 to {} Nm", group="golden",
           value=lambda c: c.metrics("walk")["max_abs_joint_torque_nm"]),
    Stated("(walk drift {} m instead of −0.00389 m, measured {} s earlier)", group="golden",
           value=lambda c: [c.metrics("walk")["drift_m"][0], 200.0 - c.metrics("walk")["sim_time_s"]]),
    Stated("end 2 s after their gait or touchdown instead of at the preset's {} s and {} s", group="golden",
           value=lambda c: [c.run_scenario_duration("walk"), c.run_scenario_duration("leg_lift")]),
    Stated("The full seamless run ({} rows, {} s simulated)", group="golden",
           value=lambda c: [c.golden["seamless"]["rows"], c.metrics("seamless")["sim_time_s"]]),
    # -- short runs
    Stated("largest CoG error {} m and tilt {}° (rotation error up to {}°) as a disturbance, {} mm and {}° "
           "({}°) when known", group="wrench", value=lambda c: [
               np.linalg.norm(c.run_wrench(False).log["position_error"], axis=1).max(),
               c.run_wrench(False).metrics["run_max_tilt_deg"],
               np.degrees(np.linalg.norm(c.run_wrench(False).log["rotation_error"], axis=1).max()),
               1e3 * np.linalg.norm(c.run_wrench(True).log["position_error"], axis=1).max(),
               c.run_wrench(True).metrics["run_max_tilt_deg"],
               np.degrees(np.linalg.norm(c.run_wrench(True).log["rotation_error"], axis=1).max())]),
    Stated("drawn from `sim.seed` (aerial transformation, seed 3: RMS [{}, {}, {}] m and [{}, {}, {}]°)",
           group="aerial", value=lambda c: (lambda m: m["rms_position_error_m"] + m["rms_rotation_error_deg"])(
               c.run("aerial_transformation", **{"sim.mass_error_std": 0.05, "sim.com_error_std": 0.005,
                                                 "sim.seed": 3}).metrics)),
    Stated("in the standing pose, hover yaw oscillates by about {}° RMS", group="aerial", value=lambda c: _phase(
        c.run("aerial_transformation", rate_filter_time=0.0), "hold")["rms_rotation_error_deg"][2]),
    Stated("the servo torque reaches {} Nm at the control rate and {} Nm within a physics step",
           group="leg_lift", value=lambda c: (lambda m: [m["max_abs_joint_torque_nm"], m["max_abs_joint_torque_peak_nm"]])(
               c.run("leg_lift", joint_torque_reserve=0.0).metrics)),
    Stated("the largest servo torque of the leg lift is {} Nm without it (the lifted leg's hip, as the leg "
           "rises) and {} Nm with it", group="leg_lift", value=lambda c: [
               c.run("leg_lift", joint_torque_reserve=0.0, joint_motion_feedforward=False).metrics["max_abs_joint_torque_nm"],
               c.run("leg_lift", joint_torque_reserve=0.0).metrics["max_abs_joint_torque_nm"]]),
    Stated("the legs sag by the torque over kp ({} mm of torso height in the leg lift)", group="leg_lift",
           value=lambda c: 1e3 * (c.run("leg_lift").log["base_position"][0, 2]
                                  - c.run("leg_lift", joint_feedforward=False).log["base_position"][0, 2])),
    Stated("so the joints carry up to {} Nm instead of {} ({} and {} Nm within a physics step)", group="leg_lift",
           value=lambda c: [c.run("leg_lift", joint_feedforward=False).metrics["max_abs_joint_torque_nm"],
                            c.run("leg_lift").metrics["max_abs_joint_torque_nm"],
                            c.run("leg_lift", joint_feedforward=False).metrics["max_abs_joint_torque_peak_nm"],
                            c.run("leg_lift").metrics["max_abs_joint_torque_peak_nm"]]),
    Stated("about {} KiB per simulated second at 100 Hz", group="aerial", slack=2.0,
           note="'about': within a unit of the last digit", value=lambda c: _log_kib_per_second()),
    # -- seamless variants (full length: the drift is after 5 cycles)
    Stated("the largest servo torque of a walk drops from {} to {} Nm", group="seamless_a",
           value=lambda c: [_walk_torque(c.run("seamless", **{"gait.load_transfer_time": 0.0}, **SEAMLESS_NO_ROLL)),
                            _walk_torque(c.run("seamless", **SEAMLESS_NO_ROLL))]),
    Stated("5 cycles goes from [{}, {}] m and {}° to", group="seamless_a",
           value=lambda c: (lambda m: m["drift_m"] + [m["drift_yaw_deg"]])(c.run("seamless", **SEAMLESS_NO_ROLL).metrics)),
    Stated("the largest walking servo torque from {} to", group="seamless_a",
           value=lambda c: _walk_torque(c.run("seamless", **SEAMLESS_NO_ROLL))),
    Stated("Without rolling feet it cuts the `seamless` drift from [{}, {}] m", group="seamless_a",
           value=lambda c: c.run("seamless", **SEAMLESS_NO_ROLL).metrics["drift_m"]),
    Stated("Without rolling feet it cuts the `seamless` drift from [0.052, −0.017] m to [{}, {}] m", group="seamless_b",
           value=lambda c: c.run("seamless", **{"gait.feedback_footholds": True}, **SEAMLESS_NO_ROLL).metrics["drift_m"]),
    Stated("worse than they do alone ([{}, {}] m, {}°, {} Nm)", group="seamless_b",
           value=lambda c: (lambda r: r.metrics["drift_m"] + [r.metrics["drift_yaw_deg"], _walk_torque(r)])(
               c.run("seamless", **{"gait.feedback_footholds": True}))),
    Stated("with it {} cm and {} cm", group="golden", value=lambda c: [  # the CoG's largest error in the climb, after it
        100 * next(p for p in c.metrics("seamless")["phases"] if p["type"] == t)["max_position_error_m"]
        for t in ("Takeoff", "Hover")]),
    Stated("the drift the profile adds ({} mm sideways) comes from the pulleys' compliance", group="hardware",
           value=lambda c: _hw(c, "seamless", "hardware seed 0", "drift_mm")[1]),
    # -- the presets' paper numbers, the model and the profile's parameters
    Stated("the same, paper: [{}, {}, {}] m, [{}, {}, {}]°", group="model", value=lambda c: (
        lambda p: p["rms_position_error_m"] + p["rms_rotation_error_deg"])(c.paper("aerial_transformation"))),
    Stated("(paper: {} m, {} m, {}°)", group="model",
           value=lambda c: c.paper("seamless")["drift_m"] + [c.paper("seamless")["drift_yaw_deg"]]),
    Stated("keeps every body ({} kg;", group="model", value=lambda c: c.model.total_mass),
    Stated("critically damped for a quarter of the robot's {} kg ({} N s/m)", group="model", value=lambda c: [
        c.model.total_mass, 2.0 * math.sqrt(c.profile["sim.contact_stiffness"] * c.model.total_mass / 4.0)]),
    Stated("each foot sinks by its load over {} N/m, {} mm on average", group="model", value=lambda c: [
        c.profile["sim.contact_stiffness"],
        1e3 * c.weight / 4.0 / c.profile["sim.contact_stiffness"]]),
    Stated("({} N per module at the start of a flight, against {} N to hover)", group="model",
           value=lambda c: [c.profile["sim.battery_max_thrust"], c.weight / c.model.num_rotors]),
    Stated("the ground effect adds {} % to the standing pose's outer rotors ({} m above the floor) and {} % to its "
           "inner ones", group="model", value=lambda c: _ground_effect(c)),
    Stated("gives a drag of 10 mN against {} N of weight", group="model", value=lambda c: c.weight),
    Stated("43 MB MCAP file ({} k messages, zstd chunks)", group="export", value=lambda c: (
        c.golden["seamless"]["rows"] * c.mcap_messages_per_row[0] + c.mcap_messages_per_row[1]) / 1000.0),
    Stated("Each id registers its `max_episode_steps` ({}, {}, {}, {}, {}: its episode in 10 ms steps)", group="model",
           value=lambda c: _episode_steps()),
    Stated("today's log has {} columns", group="export", value=lambda c: c.parquet_columns),
    # -- the gain-scheduling example
    Stated("lowers Hover's mean CoG error from {} m (the paper's gains, against targets up to 0.3 m away) to "
           "{} m in 4 iterations of 8 candidates", group="cem", value=lambda c: list(c.cem)),
    # -- the shipped hardware-profile collection
    Stated("Only the leg lift's final position error ({} mm against the paper's", group="hardware",
           value=lambda c: _seeds(c, "leg_lift", "final_position_mm").mean()),
    Stated("{} mm of z error in the aerial transformation ({} mm with rigid pulleys), {} mm in the leg lift ({} mm), "
           "{} mm of sideways drift in the walk ({} mm)", group="hardware", value=lambda c: [
               _hw(c, "aerial_transformation", "hardware seed 0", "rms_position_mm")[2],
               _hw(c, "aerial_transformation", "- pulley compliance", "rms_position_mm")[2],
               _hw(c, "leg_lift", "hardware seed 0", "final_position_mm"),
               _hw(c, "leg_lift", "- pulley compliance", "final_position_mm"),
               _hw(c, "seamless", "hardware seed 0", "drift_mm")[1],
               _hw(c, "seamless", "- pulley compliance", "drift_mm")[1]]),
    Stated("x, y: {}–{} mm with it, {} mm without", group="hardware", value=lambda c: [
        _seeds(c, "aerial_transformation", "rms_position_mm")[:, :2].min(),
        _seeds(c, "aerial_transformation", "rms_position_mm")[:, :2].max(),
        _hw(c, "aerial_transformation", "- motion capture", "rms_position_mm")[:2].max()]),
    Stated("makes the aerial transformation's yaw error {} times larger", group="hardware", value=lambda c:
           _hw(c, "aerial_transformation", "- gyro", "rms_rotation_deg")[2]
           / _hw(c, "aerial_transformation", "hardware seed 0", "rms_rotation_deg")[2]),
    Stated("The compliant feet add {} mm to the leg lift's final error", group="hardware", value=lambda c:
           _hw(c, "leg_lift", "hardware seed 0", "final_position_mm")
           - _hw(c, "leg_lift", "- foot compliance", "final_position_mm")),
    Stated("(removing them: [{}, {}] mm, {}°)", group="hardware", value=lambda c: list(
        _hw(c, "seamless", "- joint commands 10 Hz", "drift_mm")) + [
        float(_hw(c, "seamless", "- joint commands 10 Hz", "drift_yaw_deg"))]),
    Stated("the aerial transformation's yaw RMS fell from {}° to {}°", group="hardware", value=lambda c: [
        _hw(c, "aerial_transformation", "- gyro", "rms_rotation_deg")[2],
        _hw(c, "aerial_transformation", "hardware seed 0", "rms_rotation_deg")[2]]),
]


def _scenario_duration(self, name):
    from spidar import experiments
    return experiments.make_scenario(name).duration


Context.run_scenario_duration = _scenario_duration
GROUPS = sorted({s.group for s in STATED})


@pytest.fixture(scope="module")
def ctx():
    return Context()


@pytest.mark.parametrize("group", GROUPS)
def test_stated_numbers(group, ctx):
    text = README.read_text()
    problems = [p for s in STATED if s.group == group for p in check(s, text, ctx)]
    assert not problems, "\n".join(problems)


def _hardware_tables(ctx):
    """The README's two hardware tables as the shipped collection gives them."""
    from spidar import hardware_validation as hv
    validation = hv.validation_table(ctx.hardware).splitlines()[2:]
    effects = {}
    for scenario in ("aerial_transformation", "leg_lift", "seamless"):
        hw = ctx.hardware[scenario]["hardware seed 0"]
        cols = hv.COLUMNS[scenario][:2]
        for label, m in ctx.hardware[scenario].items():
            if label.startswith("- "):
                effects.setdefault(label[2:], []).extend(
                    f"{1.0 - hv.size(m[k]) / hv.size(hw[k]):+.0%}" for k, _, _ in cols)
    return validation, effects


def test_hardware_tables_are_the_shipped_collection(ctx):
    text = README.read_text()
    validation, effects = _hardware_tables(ctx)
    for row in validation:
        assert row in text, f"README's validation table lacks the row the shipped collection gives:\n{row}"
    for effect, cells in effects.items():
        row = f"| {effect} | " + " | ".join(cells) + " |"
        assert row in text, f"README's sensitivity table lacks:\n{row}"


def test_world_tables_are_the_shipped_worlds():
    """The README's world tables (bands from the robot's estimate, the calibrated bands, the
    sensitivity) row for row as `scripts/hardware_tables.py --worlds 20 --sensitivity 3` prints
    them from the shipped worlds."""
    from spidar import hardware_validation as hv
    text = README.read_text()
    shipped = hv.shipped_worlds()
    kept = {c: hv.calibrate(shipped, c, seen=True) for c in hv.CONTROLLERS}
    tables = [hv.band_table(shipped, seen=True), hv.band_table(shipped, worlds=kept, seen=True),
              hv.sensitivity_table(shipped, "authors", seen=True)]
    for table in tables:
        for row in table.splitlines():
            assert row in text, f"README lacks this row of the shipped worlds' tables:\n{row}"


def test_the_shipped_collection_is_what_the_code_gives():
    """One run of the shipped collection again (the aerial transformation, hardware profile,
    seed 0, as hardware_validation.collect runs it): the tables above come from today's code."""
    from spidar import hardware_validation as hv, profiles
    shipped = hv.shipped_results()["aerial_transformation"]["hardware seed 0"]
    fresh = hv.run("aerial_transformation", {**profiles.load_profile("hardware"), "sim.seed": 0})
    for key, want in shipped.items():
        np.testing.assert_allclose(fresh[key], want, rtol=1e-9, atol=1e-12, err_msg=key)


def test_a_drifted_number_fails(ctx, tmp_path):
    """A copy of the README with one stated number moved by two units of its last digit fails
    its check, and so does every other number of the cheap groups moved the same way."""
    text = README.read_text()
    cheap = [s for s in STATED if s.group in ("golden", "hardware", "model")]
    for s in cheap:
        assert check(s, text, ctx) == []
        m = s.regex().search(normalized(text))
        for i in range(1, len(m.groups()) + 1):
            w = m.group(i)
            digits = len(w.split(".")[1]) if "." in w else 0
            moved = f"{_to_float(w) + 4 * _half_unit(w):.{digits}f}"
            copy = tmp_path / "README.md"
            flat = normalized(text)
            copy.write_text(flat[:m.start(i)] + moved + flat[m.end(i):])
            problems = check(s, copy.read_text(), ctx)
            assert problems and moved in problems[0], (s.pattern, w, moved)
    # and a reworded sentence is not silently passed
    assert check(cheap[0], text.replace("Leg lift, 100 Hz", "Leg lift at 100 Hz"), ctx)[0].startswith("not found")


if __name__ == "__main__":
    counts = inventory()
    print(json.dumps(counts))
    for b in BLOCKS:
        state = ("skipped: " + b.skip_reason if b.skip_reason is not None else
                 "run" + (" (" + "; ".join(f"{d.verb}: {d.reason}" for d in b.directives) + ")" if b.directives else "")
                 if b.kind in ("shell", "python") else b.kind)
        print(f"{b.where:24s} {b.lang or '-':7s} {b.section[:40]:40s} {state}")
