"""A corpus of bad input, faults and abuse over the surfaces a user meets (settings, mission
phases, the steppable loop and its hooks, the CLI, files read back, the Gymnasium envs), each
case with its expected outcome:

- refused: a clear exception (its type given) whose message matches the pattern, which names
  the input that is wrong (the key, the phase and field, the option, the file);
- runs: the input is valid and runs to a result that is checked.

No case may crash the interpreter, hang, or be accepted silently. The test ids begin with the
case's category; the summary of categories and outcomes is printed at the end of the run
(conftest.py, "fault corpus")."""
import json
import threading
from dataclasses import dataclass
from typing import Any, Callable, Optional

import numpy as np
import pytest

import spidar
from spidar import _core, cli, config, experiments, logstream, settings
from spidar import missions as M

MODEL = spidar.load_model()
FLAT = settings.flatten(_core.Scenario())


@dataclass
class Case:
    category: str          # the surface: settings, phases, loop, cli, files, envs
    name: str
    call: Callable[[Any], Any]   # call(tmp_path)
    error: Optional[type] = None  # None: it must run
    match: str = ""        # a regex the message must match (names the input)
    check: Optional[Callable[[Any], bool]] = None  # on the result of a case that runs

    @property
    def id(self):
        return f"{self.category}-{'refused' if self.error else 'runs'}-{self.name}"


CASES = []


def case(*args, **kwargs):
    CASES.append(Case(*args, **kwargs))


def _escape(text):
    import re
    return re.escape(str(text))


# ---- Settings: every number refuses a bool, every flag refuses a number and a word ----------

def _resolve(key, value):
    return lambda tmp: config.resolve("hover", overrides={key: value}).plan()


for key, value in FLAT.items():
    if isinstance(value, bool):
        case("settings", f"{key}=2", _resolve(key, 2), ValueError, f"'{_escape(key)}'.*2")
        case("settings", f"{key}='yes'", _resolve(key, "yes"), ValueError, f"'{_escape(key)}'.*'yes'")
    elif isinstance(value, (int, float)):
        case("settings", f"{key}=True", _resolve(key, True), ValueError, f"'{_escape(key)}'.*True")

for key in ("duration", "control_rate", "sim.dt", "hover_height", "gait.torso_speed", "allocation.w1"):
    case("settings", f"{key}='1.0'", _resolve(key, "1.0"), ValueError, f"'{_escape(key)}'.*'1.0'")


def _validated(key, value):
    def call(tmp):
        plan = config.resolve("hover", overrides={"duration": 0.05, key: value}).plan()
        return plan.checked(_core.ClosedLoop, MODEL, plan.scenario, plan.phases(), None)
    return call


for key, value, pattern in [
    ("duration", float("nan"), r"duration = nan"), ("duration", -1.0, r"duration = -1"),
    ("control_rate", 0.0, r"control_rate"), ("control_rate", float("inf"), r"control_rate"),
    ("sim.dt", 0.0, r"sim.dt = 0"), ("sim.dt", -1e-3, r"sim.dt"), ("sim.dt", float("nan"), r"sim.dt"),
    ("log_rate", 7.0, r"log_rate = 7 Hz does not divide"), ("log_rate", -1.0, r"log_rate"),
    ("hover_height", float("nan"), r"hover_height"), ("allocation.w1", -1.0, r"allocation.w1"),
    ("gait.torso_speed", 0.0, r"gait.torso_speed"), ("sim.air_density", -1.0, r"sim.air_density"),
]:
    case("settings", f"{key}={value}", _validated(key, value), ValueError, pattern)

for key, value, pattern in [
    ("sim.seed", 2 ** 70, r"sim.seed.*must be an int in \[0, "), ("sim.seed", -1, r"sim.seed.*-1"),
    ("sim.seed", 1.5, r"sim.seed.*1.5"), ("gains.kf_p", [1, 2], r"gains.kf_p.*list of 3"),
    ("gains.kf_p", "high", r"gains.kf_p.*'high'"), ("sim.dtt", 1e-3, r"unknown setting 'sim.dtt'"),
    ("gains.kf_p.3", 1.0, r"gains.kf_p.3"), ("allocation.solver_max_iterations", 2 ** 40,
                                              r"allocation.solver_max_iterations.*1099511627776"),
]:
    case("settings", f"{key}={value!r}", _resolve(key, value), ValueError, pattern)


def _toml(text, name="bad.toml"):
    def call(tmp):
        path = tmp / name
        path.write_text(text)
        return config.resolve("hover", toml=str(path)).plan()
    return call


for text, pattern in [
    ("duration = true\n", r"bad.toml.*'duration'.*True"),
    ("duration = 'x'\n", r"bad.toml.*'duration'.*'x'"),
    ("[sim]\nseed = true\n", r"bad.toml.*'sim.seed'.*True"),
    ("[sim]\nrotor_noise = 1\n", r"bad.toml.*'sim.rotor_noise'.*1"),
    ("duration = = 3\n", r"bad.toml.*line 1"),
    ("[sim\ndt = 0.001\n", r"bad.toml.*line 1"),
    ("durration = 3.0\n", r"bad.toml.*unknown setting 'durration'"),
    ("[gains]\nkf_p = [1, 2]\n", r"bad.toml.*'gains.kf_p'"),
]:
    case("settings", f"toml:{text.strip()[:24]}", _toml(text), ValueError, pattern)

case("settings", "toml:missing file", lambda tmp: config.resolve("hover", toml=str(tmp / "none.toml")),
     FileNotFoundError, r"none.toml")


# ---- Mission phases: bools and strings refused by name, impossible values at check time -----

PHASES = {"Walk": M.Walk, "FlyTo": M.FlyTo, "Hover": M.Hover, "Takeoff": M.Takeoff, "Land": M.Land,
          "Stand": M.Stand, "Transform": M.Transform, "LegLift": M.LegLift, "Control": M.Control}
NUMBER_FIELDS = {
    "Walk": ("cycles", "stride", "direction"), "Hover": ("duration",), "Takeoff": ("climb", "time", "gain_ramp"),
    "Land": ("descent_speed", "overshoot", "contact_height", "load_time", "timeout"), "Stand": ("duration",),
    "Transform": ("time",), "LegLift": ("leg", "pitch", "hold", "timeout"), "FlyTo": ("speed", "hold"),
    "Control": ("duration",),
}
for phase, fields in NUMBER_FIELDS.items():
    for field in fields:
        cls = PHASES[phase]
        case("phases", f"{phase}.{field}=True", lambda tmp, c=cls, f=field: c(**{f: True}), ValueError,
             rf"{phase}.{field} = True")
        case("phases", f"{phase}.{field}='1'", lambda tmp, c=cls, f=field: c(**{f: "1"}), (ValueError, TypeError),
             rf"{field}")


def _mission(phases, duration=0.2):
    return lambda tmp: experiments.run(mission=phases, model=MODEL, duration=duration)


def _checked(phases):
    return lambda tmp: _core.validate_mission(MODEL, _core.Scenario(), phases)


for name, phases, pattern in [
    ("Walk.stride=5", [M.Stand(duration=0.1), M.Walk(stride=5.0)], r"mission\[1\] Walk: stride = 5"),
    ("Walk.stride=nan", [M.Stand(duration=0.1), M.Walk(stride=float("nan"))], r"Walk.*stride"),
    ("Walk.cycles=0", [M.Stand(duration=0.1), M.Walk(cycles=0)], r"Walk.*cycles"),
    ("Walk.cycles=-2", [M.Stand(duration=0.1), M.Walk(cycles=-2)], r"Walk.*cycles"),
    ("FlyTo below the floor", [M.Stand(duration=0.1), M.Takeoff(), M.FlyTo(waypoints=[[0, 0, -1]])],
     r"mission\[2\] FlyTo: waypoints\[0\]"),
    ("FlyTo.speed=0", [M.Stand(duration=0.1), M.Takeoff(), M.FlyTo(waypoints=[[0, 0, 1]], speed=0.0)],
     r"FlyTo.*speed"),
    ("FlyTo.speed=50", [M.Stand(duration=0.1), M.Takeoff(), M.FlyTo(waypoints=[[2, 0, 0]], relative=True, speed=50.0)],
     r"FlyTo.*speed"),
    ("FlyTo nan waypoint", [M.Stand(duration=0.1), M.Takeoff(), M.FlyTo(waypoints=[[0, np.nan, 1]])],
     r"FlyTo.*waypoints"),
    ("LegLift.leg=9", [M.Stand(duration=0.1), M.LegLift(leg=9)], r"LegLift.*leg"),
    ("LegLift.leg=-1", [M.Stand(duration=0.1), M.LegLift(leg=-1)], r"LegLift.*leg"),
    ("Transform.pose='flying'", [M.Hover(duration=0.1), M.Transform(pose="flying")], r"Transform.*pose.*flying"),
    ("Control.duration=-1", [M.Control(duration=-1.0, callback=lambda tick: None)], r"Control.*duration"),
    ("Hover.duration=nan", [M.Hover(duration=float("nan"))], r"Hover.*duration"),
    ("Stand.duration=-1", [M.Stand(duration=-1.0)], r"Stand.*duration"),
    ("Takeoff.climb=-1", [M.Stand(duration=0.1), M.Takeoff(climb=-1.0)], r"Takeoff.*climb"),
    ("Takeoff.time=0", [M.Stand(duration=0.1), M.Takeoff(time=0.0)], r"Takeoff.*time"),
    ("Land on the ground", [M.Stand(duration=0.1), M.Land()], r"Land"),
    ("Walk in the air", [M.Hover(duration=0.1), M.Walk()], r"Walk"),
]:
    case("phases", name, _checked(phases), ValueError, pattern)

for name, value, error, pattern in [
    ("no phases", [], ValueError, r"no phases"), ("a string phase", ["Hover"], ValueError, r"mission\[0\].*'Hover'"),
    ("a dict without type", [{"duration": 1.0}], ValueError, r"mission\[0\].*type"),
    ("an unknown type", [{"type": "Swim"}], ValueError, r"Swim"),
    ("a number", [3], ValueError, r"mission\[0\]"),
]:
    case("phases", name, _mission(value), error, pattern)

case("phases", "Hover.label=3", lambda tmp: M.Hover(label=3), ValueError, r"Phase.label = 3 must be a string")
case("phases", "Hover.target=[1,2]", lambda tmp: M.Hover(target=[1, 2]), ValueError, r"Hover.target")
case("phases", "Control.callback=3", lambda tmp: M.Control(callback=3), ValueError, r"Control.callback must be callable")
case("phases", "Control callback returns 'False'",
     _mission([M.Control(duration=0.1, callback=lambda tick: "False")]), TypeError,
     r"Control.callback returned 'False' \(a str\)")
case("phases", "Control callback returns 1", _mission([M.Control(duration=0.1, callback=lambda tick: 1)]),
     TypeError, r"Control.callback returned 1 \(a int\)")
case("phases", "Control callback raises", _mission([M.Control(duration=0.1, callback=lambda tick: 1 / 0)]),
     ZeroDivisionError, r"division by zero")
case("phases", "Control callback True ends its phase",
     _mission([M.Control(duration=5.0, callback=lambda tick: tick.time >= 0.05), M.Hover(duration=0.05)]),
     check=lambda r: r.log["phases"][0]["end_time"] == pytest.approx(0.06, abs=1e-9))
case("phases", "a short valid mission", _mission([M.Hover(duration=0.1)]),
     check=lambda r: len(r.log["time"]) == 10 and not r.metrics["fell"])
case("phases", "a zero-length run", _mission([M.Hover(duration=0.1)], duration=1e-6), ValueError,
     r"duration = 1e-06 s is shorter than one control tick")


# ---- The loop: threads, re-entrant calls, kept ticks, strict arguments ------------------------

def _loop():
    return experiments.loop("hover", MODEL, duration=1.0)


def _reentrant(call):
    def run(tmp):
        lp = _loop()
        lp.set_hook(lambda tick: getattr(lp, call)())
        lp.step(2)
    return run


for call in ("step", "run", "reset", "take_log", "step_for"):
    if call == "step_for":
        def run_for(tmp):
            lp = _loop()
            lp.set_hook(lambda tick: lp.step_for(0.1))
            lp.step(2)
        case("loop", "hook calls step_for", run_for, spidar.LoopBusyError, r"own tick hook")
    else:
        case("loop", f"hook calls {call}", _reentrant(call), spidar.LoopBusyError, rf"ClosedLoop.{call}.*own tick hook")


def _extend_in_hook(tmp):
    lp = _loop()
    lp.set_hook(lambda tick: lp.extend([M.Hover(duration=0.1)]))
    lp.step(1)


case("loop", "hook calls extend", _extend_in_hook, spidar.LoopBusyError, r"ClosedLoop.extend")


def _set_hook_in_hook(tmp):
    lp = _loop()
    lp.set_hook(lambda tick: lp.set_hook(None))
    lp.step(1)


case("loop", "hook calls set_hook", _set_hook_in_hook, spidar.LoopBusyError, r"ClosedLoop.set_hook")


def _control_steps(tmp):
    holder = {}
    lp = experiments.loop(mission=[M.Control(duration=0.2, callback=lambda tick: holder["lp"].step(1))], model=MODEL)
    holder["lp"] = lp
    lp.run()


case("loop", "Control callback steps its loop", _control_steps, spidar.LoopBusyError, r"ClosedLoop.step")


def _two_threads(tmp):
    lp = experiments.loop("hover", MODEL, duration=20.0)
    inside = threading.Event()
    lp.set_hook(lambda tick: inside.set())
    worker = threading.Thread(target=lambda: lp.step(800))
    worker.start()
    inside.wait(10)
    try:
        for _ in range(50):
            lp.step(1)
    finally:
        worker.join()


case("loop", "two threads step one loop", _two_threads, spidar.LoopBusyError, r"in use by another thread")


def _reads_in_hook(tmp):
    lp = _loop()
    seen = []
    lp.set_hook(lambda tick: seen.append((lp.ticks, lp.time, lp.phase_index, lp.rows)))
    lp.step(3)
    return seen


case("loop", "hook reads the loop", _reads_in_hook, check=lambda s: [x[0] for x in s] == [0, 1, 2])


def _kept_tick(tmp):
    kept = []
    lp = _loop()
    lp.set_hook(kept.append)
    lp.step(2)
    lp.set_hook(None)
    return kept


case("loop", "a tick kept past its call", _kept_tick,
     check=lambda kept: kept[0].time == 0.0 and kept[1].time == pytest.approx(0.01) and np.all(np.isfinite(kept[0].thrust)))

for call, value, pattern in [
    ("step", True, r"ClosedLoop.step: ticks = True"), ("step", 1.5, r"ticks = 1.5"), ("step", -3, r"ticks = -3"),
    ("step", "10", r"ticks = '10'"), ("step", 2 ** 31, r"ticks = 2147483648"), ("step", None, r"ticks = None"),
    ("reset", -1, r"ClosedLoop.reset: seed = -1"), ("reset", 2 ** 64, r"seed = 18446744073709551616"),
    ("reset", "1", r"seed = '1'"), ("reset", True, r"seed = True"), ("step_for", float("nan"), r"duration = nan"),
    ("step_for", -1.0, r"duration = -1"),
]:
    case("loop", f"{call}({value!r})", lambda tmp, c=call, v=value: getattr(_loop(), c)(v), ValueError, pattern)

case("loop", "reset(state='hover')", lambda tmp: _loop().reset(state="hover"), ValueError,
     r"state = 'hover' \(a str\) must be a RobotState")


def _setattr(obj_fn, attr, value):
    def call(tmp):
        setattr(obj_fn(), attr, value)
    return call


case("loop", "lp.scenario.duration = 5", _setattr(lambda: _loop().scenario, "duration", 5.0), ValueError,
     r"ClosedLoop.scenario.duration = 5.0 is not set")
case("loop", "lp.scenario.sim.dt = 1e-3", _setattr(lambda: _loop().scenario.sim, "dt", 1e-3), ValueError,
     r"ClosedLoop.scenario.sim.dt")
case("loop", "lp.mission[0].duration = 1", _setattr(lambda: _loop().mission[0], "duration", 1.0), ValueError,
     r"ClosedLoop.mission\[0\].duration")
case("loop", "lp.phase.label = 'x'", _setattr(lambda: _loop().phase, "label", "x"), ValueError,
     r"ClosedLoop.mission\[0\].label")
case("loop", "lp.gains.kf_p = nan", _setattr(lambda: _loop().gains, "kf_p", [np.nan, 0, 0]), ValueError,
     r"kf_p")
case("loop", "lp.cog_target.position = inf", _setattr(lambda: _loop().cog_target, "position", [np.inf, 0, 0]),
     ValueError, r"finite")


def _gains_item(tmp):
    _loop().gains.kf_p[0] = 1.0


case("loop", "lp.gains.kf_p[0] = 1", _gains_item, ValueError, r"read-only")


def _live_gains(tmp):
    lp = _loop()
    lp.gains.kf_p = [1.0, 2.0, 3.0]
    lp.cog_target.position = [0.0, 0.0, 0.9]
    return list(lp.gains.kf_p) + list(lp.cog_target.position)


case("loop", "lp.gains.kf_p = ... reaches the loop", _live_gains, check=lambda v: v == [1, 2, 3, 0, 0, 0.9])
case("loop", "hook returns True", lambda tmp: experiments.loop("hover", MODEL, duration=1.0,
                                                               on_tick=lambda t: True).step(1),
     TypeError, r"on_tick returned True \(a bool\)")
case("loop", "hook not callable", lambda tmp: experiments.loop("hover", MODEL, duration=1.0, on_tick=3),
     TypeError, r"on_tick must be callable.*got 3")
case("loop", "hook sets thrust of a wrong size",
     lambda tmp: experiments.run("hover", MODEL, duration=0.05, on_tick=lambda t: setattr(t, "thrust", np.ones(3))),
     ValueError, r"thrust has size 3, expected 8")
case("loop", "measure before any step", lambda tmp: experiments.measure(_loop()), ValueError,
     r"the log has no rows")
case("loop", "set_wrench_residual nan", lambda tmp: _loop().set_wrench_residual(np.full(6, np.nan)), ValueError,
     r"set_wrench_residual")
case("loop", "set_rotor_commands wrong size", lambda tmp: _loop().set_rotor_commands(np.ones(2), np.zeros(8),
                                                                                     np.zeros(8)),
     ValueError, r"thrust")
case("loop", "a loop steps on after a refused step", lambda tmp: (lambda lp: (lp.step(2), lp.ticks))(_loop()),
     check=lambda r: r == (2, 2))


# ---- The CLI: every refusal names its option ------------------------------------------------

def _cli(argv, out=True):
    def call(tmp):
        return cli.main([*argv, *(["--out", str(tmp / "o")] if out else [])])
    return call


for argv, pattern in [
    (["run", "hover", "--duration", "true"], r"--duration"),
    (["run", "hover", "--duration", "-1"], r"duration = -1"),
    (["run", "hover", "--duration", "nan"], r"duration = nan"),
    (["run", "hover", "--seed", "-1"], r"seed"),
    (["run", "hover", "--seed", "1e30"], r"--seed"),
    (["run", "hover", "--control-rate", "0"], r"control_rate"),
    (["run", "hover", "--log-rate", "7", "--duration", "1"], r"log_rate = 7 Hz"),
    (["run", "hover", "--set", "duration=true"], r"'duration'.*True"),
    (["run", "hover", "--set", "sim.rotor_noise=2"], r"'sim.rotor_noise'"),
    (["run", "hover", "--set", "nokey=1"], r"unknown setting 'nokey'"),
    (["run", "hover", "--set", "duration"], r"duration"),
    (["run", "hovr"], r"hovr.*hover"),
    (["run", "hover", "--profile", ""], r"profile '' is empty"),
    (["run", "hover", "--profile", "nosuchprofile"], r"nosuchprofile"),
    (["run", "hover", "--chunk-time", "0", "--stream"], r"chunk_time = 0"),
    (["run"], r"name a scenario"),
    (["run", "mission"], r"needs --mission"),
    (["run", "hover", "--duration", "0.1", "--set", "duration=0.2"], r"'duration' given twice"),
]:
    case("cli", " ".join(argv[1:]) or "run", _cli(argv), SystemExit, pattern)


def _mission_file(tmp):
    path = tmp / "m.toml"
    path.write_text('[[phases]]\ntype = "Hover"\nduration = 0.1\n')
    return path


case("cli", "--config given a mission file",
     lambda tmp: cli.main(["run", "hover", "--config", str(_mission_file(tmp)), "--out", str(tmp / "o")]),
     SystemExit, r"--config .*m.toml.*\[\[phases\]\].*--mission")
case("cli", "--profile given a mission file",
     lambda tmp: cli.main(["run", "hover", "--profile", str(_mission_file(tmp)), "--out", str(tmp / "o")]),
     SystemExit, r"m.toml: a profile holds settings only, but this one has \[\[phases\]\]: run it with --mission")
case("cli", "--mission runs its phases",
     lambda tmp: (cli.main(["run", "mission", "--mission", str(_mission_file(tmp)), "--out", str(tmp / "o"),
                            "--no-figures", "-q"]), json.loads((tmp / "o" / "metrics.json").read_text())),
     check=lambda r: r[0] == 0 and r[1]["sim_time_s"] == pytest.approx(0.1))


def _out_is_a_file(tmp):
    (tmp / "f").write_text("x")
    return cli.main(["run", "hover", "--duration", "0.05", "--out", str(tmp / "f")])


case("cli", "--out is a file", _out_is_a_file, SystemExit, r"--out .*f")

for argv, pattern in [
    (["sweep", "hover", "--grid", "sim.seed=1,2", "--jobs", "-1"], r"--jobs"),
    (["sweep", "hover", "--grid", "sim.seed=1,2", "--jobs", "0"], r"--jobs"),
    (["sweep", "hover", "--grid", "nokey=1,2"], r"nokey"),
    (["sweep", "hover", "--grid", "duration=true,false"], r"duration"),
    (["sweep", "hover", "--random", "-1"], r"--random"),
    (["sweep", "hover", "--random", "2", "--range", "duration=5:1"], r"duration"),
    (["tune", "hover", "--param", "gains.kf_p.2=1:10", "--metric", "rms_position_error_m.2", "--max-evals", "0"],
     r"--max-evals"),
    (["tune", "hover", "--param", "gains.kf_p.2=1:10", "--metric", "nometric"], r"unknown metric 'nometric'"),
    (["tune", "hover", "--param", "gains.kf_p.2=10:1", "--metric", "rms_position_error_m.2"], r"gains.kf_p.2"),
    (["tune", "hover", "--param", "nokey=1:2", "--metric", "rms_position_error_m.2"], r"nokey"),
]:
    case("cli", " ".join(argv), _cli(argv), SystemExit, pattern)


def _run_dir(tmp):
    out = tmp / "run"
    experiments.write_outputs(experiments.run("hover", MODEL, duration=0.1), out, figures=False)
    return out


for fps, pattern in [("0", r"--fps"), ("-5", r"--fps"), ("nan", r"--fps"), ("inf", r"--fps")]:
    case("cli", f"view --fps {fps}", lambda tmp, f=fps: cli.main(["view", str(_run_dir(tmp)), "--fps", f]),
         SystemExit, pattern)


# ---- Files read back: a broken or foreign file is named -----------------------------------------

def _view_with(content):
    def call(tmp):
        run = _run_dir(tmp)
        content(run / "log.npz")
        return cli.main(["view", str(run)])
    return call


case("files", "view: a truncated log.npz", _view_with(lambda p: p.write_bytes(p.read_bytes()[:200])), SystemExit,
     r"log.npz")
case("files", "view: a foreign log.npz", _view_with(lambda p: np.savez(p, a=np.ones(3))), SystemExit, r"log.npz")
case("files", "view: an empty log.npz", _view_with(lambda p: p.write_bytes(b"")), SystemExit, r"log.npz")
case("files", "view: no log.npz", _view_with(lambda p: p.unlink()), SystemExit, r"log.npz")
case("files", "view: not a directory", lambda tmp: cli.main(["view", str(tmp / "nothing")]), SystemExit, r"nothing")


def _stream(tmp, duration=0.3, chunk=0.1):
    path = tmp / "s.parquet"
    experiments.run("hover", MODEL, duration=duration, stream=path, chunk_time=chunk)
    return path


def _break_part(how):
    def call(tmp):
        path = _stream(tmp)
        how(path)
        return logstream.read(path)
    return call


case("files", "stream: a part file of garbage",
     _break_part(lambda p: (p / "part-000001.parquet").write_bytes(b"garbage")), ValueError, r"part-000001.parquet")
case("files", "stream: a truncated part file",
     _break_part(lambda p: (p / "part-000000.parquet").write_bytes((p / "part-000000.parquet").read_bytes()[:100])),
     ValueError, r"part-000000.parquet")
case("files", "stream: its header lost", _break_part(lambda p: (p / "_spidar.json").unlink()), ValueError,
     r"not a spidar log stream")
case("files", "stream: a broken header", lambda tmp: (lambda p: ((p / "_spidar.json").write_text("{"),
                                                                 logstream.file_metadata(p)))(_stream(tmp)),
     ValueError, r"_spidar.json")
case("files", "stream: a missing path", lambda tmp: logstream.read(tmp / "none.parquet"), FileNotFoundError,
     r"none.parquet")
case("files", "stream: a leftover temporary file is not data",
     lambda tmp: (lambda p: ((p / ".part-000003.parquet.tmp").write_bytes(b"half"), logstream.read(p)))(
         _stream(tmp))[1],
     check=lambda table: table.num_rows == 30)
case("files", "stream: every chunk reads back", lambda tmp: logstream.read(_stream(tmp)),
     check=lambda table: table.num_rows == 30 and np.allclose(np.diff(table.column("time").to_numpy()), 0.01))
case("files", "stream: to a directory that is not a stream",
     lambda tmp: experiments.run("hover", MODEL, duration=0.1, stream=tmp), ValueError, r"is a directory")
case("files", "urdf: a missing file", lambda tmp: spidar.load_model(str(tmp / "none.urdf")), FileNotFoundError,
     r"none.urdf")


def _bad_urdf(tmp):
    path = tmp / "bad.urdf"
    path.write_text("<robot name='x'><link name='a'></robot>")
    return spidar.load_model(str(path))


case("files", "urdf: broken XML", _bad_urdf, ValueError, r"bad.urdf")


# ---- The Gymnasium environments: parameters checked at make ------------------------------------

def _env(**kwargs):
    def call(tmp):
        from spidar import envs
        return envs.SpidarEnv(**kwargs)
    return call


for kwargs, pattern in [
    ({"action_scale": float("nan")}, r"action_scale = nan"), ({"action_scale": -1.0}, r"action_scale"),
    ({"action_scale": True}, r"action_scale"), ({"action_scale": "big"}, r"action_scale"),
    ({"action_scale": 0}, r"action_scale = 0"), ({"episode_time": -1.0}, r"episode_time"),
    ({"episode_time": float("nan")}, r"episode_time"), ({"episode_time": True}, r"episode_time"),
    ({"ticks_per_step": 0}, r"ticks_per_step"), ({"ticks_per_step": 1.5}, r"ticks_per_step"),
    ({"ticks_per_step": True}, r"ticks_per_step"), ({"ticks_per_step": 2 ** 40}, r"ticks_per_step"),
    ({"task": "swim"}, r"swim"), ({"action": "dance"}, r"dance"),
    ({"target_range": -1.0}, r"target_range"), ({"target_range": float("inf")}, r"target_range"),
]:
    name = ",".join(f"{k}={v!r}" for k, v in kwargs.items())
    case("envs", name, _env(**kwargs), (ValueError, TypeError), pattern)


def _env_steps(tmp):
    from spidar import envs
    env = envs.SpidarEnv(episode_time=0.1)
    obs, _ = env.reset(seed=1)
    obs2, reward, *_ = env.step(np.zeros(env.action_space.shape))
    return obs, obs2, reward


case("envs", "a valid env steps", _env_steps,
     check=lambda r: np.all(np.isfinite(r[0])) and np.all(np.isfinite(r[1])) and np.isfinite(r[2]))


def _env_bad_action(value):
    def call(tmp):
        from spidar import envs
        env = envs.SpidarEnv(episode_time=0.1)
        env.reset(seed=1)
        return env.step(value)
    return call


case("envs", "step with a nan action", _env_bad_action(np.full(6, np.nan)), ValueError, r"action")
case("envs", "step with a wrong-size action", _env_bad_action(np.zeros(2)), ValueError, r"action")
case("envs", "reset with seed -1", lambda tmp: __import__("spidar.envs").envs.SpidarEnv().reset(seed=-1),
     Exception, r"Seed must be greater or equal to zero, actual value: -1")  # gymnasium's own check


# ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("c", CASES, ids=[c.id for c in CASES])
def test_fault_case(c, tmp_path, capsys):
    if c.error is None:
        result = c.call(tmp_path)
        assert c.check is None or c.check(result), f"{c.name}: ran but its result is wrong: {result!r}"
        return
    with pytest.raises(c.error) as info:
        c.call(tmp_path)
    message = str(info.value)
    if isinstance(info.value, SystemExit) and isinstance(info.value.code, int):  # argparse: the message on stderr
        assert info.value.code == 2
        message = capsys.readouterr().err.strip().splitlines()[-1]
    import re
    assert re.search(c.match, message), f"{c.name}: the message does not name the input: {message!r}"
    assert "Traceback" not in message and "Unable to cast" not in message and "zero-size array" not in message


def test_the_corpus_is_large_and_every_case_has_an_outcome():
    assert len(CASES) >= 200
    assert len({c.id for c in CASES}) == len(CASES)
    assert all(c.error is not None or c.check is not None for c in CASES)
