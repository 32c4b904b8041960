"""The paper's experiments as presets (settings + a mission of phases), and missions of your
own: build, run (inside C++), measure per phase, write outputs.

    result = spidar.experiments.run("aerial_transformation", control_rate=40.0)
    result.metrics["rms_position_error_m"]      # [x, y, z]
    result.log["position_error"]                # (n, 3) numpy array
    result = spidar.experiments.run(mission=[Walk(cycles=2), Takeoff(), Land()])   # spidar.missions
    result.metrics["phases"][2]                 # the landing's numbers
    result = spidar.experiments.run("hover", duration=86400, log_rate=10, stream="hover.parquet")
                                                # a day in bounded memory: the log goes to disk
"""
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _core, config, load_model, missions
from .viewer import view  # noqa: F401  (experiments.view(result): the 3D replay)

# Sec. V of the paper, for side-by-side reporting.
PAPER = {
    "aerial_transformation": {
        "rms_position_error_m": [0.014, 0.023, 0.038],
        "rms_rotation_error_deg": [0.81, 0.69, 0.92],
    },
    "leg_lift": {
        "final_position_error_m": 0.01,
        "final_rotation_error_deg": 0.5,
        "max_abs_joint_torque_nm": 1.5,
    },
    "seamless": {
        "gait_cycles_completed": 5,
        "drift_m": [0.18, 0.10],
        "drift_yaw_deg": 9.0,
    },
}
PAPER["hover"] = PAPER["aerial_transformation"]
PAPER["walk"] = PAPER["seamless"]

DEG = np.pi / 180.0


def _aerial(sc):
    sc.allocation.w2 = 0.0          # paper: w2 = 0 in flight


def _terrestrial(sc):
    sc.inner_pitch = -16.0 * DEG    # paper's standing pose
    sc.terrestrial_allocation.w1 = 1.0
    sc.terrestrial_allocation.w2 = 1.0
    sc.terrestrial_allocation.max_joint_torque = 1.5
    sc.joint_feedforward = True     # the servos carry tau_q of eq 18 (see README)
    sc.joint_motion_feedforward = True  # ... and M(q) qdd of the planned leg motion
    sc.terrestrial_allocation.friction_cone = True  # ask the feet for no more than the floor's mu = 1
    sc.gait.load_transfer_time = 0.5  # unload a foot before its step, load it after (README)
    sc.gait.rolling_feet = True       # the stance IK follows the sphere feet as they roll (README)
    _aerial(sc)                     # the flight phase of the seamless experiment


def _leg_lift(sc):
    _terrestrial(sc)
    sc.altitude_gain = 25.0
    sc.lift_pitch = -28.0 * DEG
    sc.lift_start = 3.0
    sc.lift_hold = 30.0
    sc.joint_torque_reserve = 0.5   # tau_q <= 1.0 in the QP, so that tau_q + PD stays within 1.5 (README)


# A mission of your own runs with the settings of the walk-then-fly experiment (both modes).
MISSION = "mission"
PRESETS = {
    # name: (duration limit [s], settings); each preset's mission is _core.preset_mission(name)
    "hover": (10.0, _aerial),
    "aerial_transformation": (26.0, _aerial),
    "leg_lift": (40.0, _leg_lift),   # upper bounds: these missions end by themselves
    "walk": (200.0, _terrestrial),
    "seamless": (260.0, _terrestrial),
    MISSION: (0.0, _terrestrial),    # no limit: the mission ends when its last phase does
}


@dataclass
class RunResult:
    scenario: str
    log: dict
    metrics: dict
    settings: dict = field(default_factory=dict)
    mission: list = field(default_factory=list)   # the phases' tables (missions.to_tables)
    urdf: str = None                               # the robot's URDF (None: the shipped SPIDAR)
    stream: str = None                             # the Parquet file of a streamed run's log

    def __repr__(self):
        n = len(self.log.get("time", ()))
        return (f"RunResult(scenario={self.scenario!r}, {n} ticks, {len(self.mission)} phases, "
                f"metrics: {len(self.metrics)} keys)")


def make_scenario(name=MISSION, **overrides):
    """A scenario with the paper's defaults; keyword overrides use dotted names for nested
    settings, e.g. ``control_rate=40``, ``sim__rotor_noise=True`` or ``{"sim.rotor_noise": True}``."""
    if name not in PRESETS:
        raise ValueError(f"unknown scenario '{name}'; known: {', '.join(sorted(PRESETS))}")
    duration, preset = PRESETS[name]
    sc = _core.Scenario()
    sc.duration = duration
    preset(sc)
    phase_keys = [k for k in overrides if k.replace("__", ".").startswith(config.PHASE_PREFIX)]
    if phase_keys:
        raise ValueError(f"setting '{phase_keys[0]}' is a mission's field: set it on the phase, or give the "
                         f"mission's tables to config.resolve(mission=...)")
    # Checked key by key: unknown keys with the nearest known ones, values of the key's type,
    # vector components ("gains.kf_p.2"), tables of external wrenches field by field.
    return config.apply(sc, overrides)


def rms(values):
    return np.sqrt(np.mean(np.square(values), axis=0))


def _window(log, t0, t1):
    t = log["time"]
    return (t >= t0) & (t < t1)


def _mean(values):
    """Mean, or None for a window the run did not reach (a shortened run)."""
    return float(np.mean(values)) if np.size(values) else None


def _max(values):
    return float(np.max(values)) if np.size(values) else None


def make_mission(name, scenario, mission=None):
    """The phases to run: `mission` (phases, tables, or a TOML file with [[phases]]), else the
    preset `name`'s own, built from the scenario's parameters."""
    if mission is None:
        if name == MISSION:
            raise ValueError("experiments.run: give a mission (a list of phases) or a preset's name")
        return list(_core.preset_mission(name, scenario))
    if isinstance(mission, (str, Path)):
        tables = config.read_toml(mission)[2]
        if not tables:
            raise ValueError(f"{mission}: no [[phases]] tables")
        return missions.from_tables(tables)
    return missions.from_tables(mission)


def _timing(scenario, log, wall_time_s, sim_time):
    """The run's rates and times, the same for a log in memory and a streamed one."""
    return {
        "controller_rate_hz": float(scenario.control_rate),
        "physics_dt_s": float(scenario.sim.dt),
        "wall_time_s": float(wall_time_s),
        "sim_time_s": sim_time,
        "real_time_factor": sim_time / wall_time_s if wall_time_s > 0 else float("inf"),
        "allocation_time_fraction": float(log["allocation_time_s"] / max(log["wall_time_s"], 1e-12)),
    }


def compute_metrics(name, log, scenario, wall_time_s, model, preset=True, sim_time_s=None):
    """The experiment's numbers (SI units; angles in degrees where the key says so): overall,
    per phase (`phases`), and the paper's numbers of a preset run with its own mission.
    With a decimated log (scenario.log_rate) they are over its rows: the peaks
    (max_abs_joint_torque_peak_nm, the landing's touchdown peaks) stay the peaks of every
    physics step, the other maxima, RMS and means are over the logged samples.
    `sim_time_s`: the simulated time (default: after the last row's tick)."""
    t = log["time"]
    if sim_time_s is not None:
        sim_time = float(sim_time_s)
    else:
        sim_time = float(t[-1] + 1.0 / scenario.control_rate) if len(t) else 0.0
    metrics = {
        "scenario": name,
        "max_thrust_n": float(log["thrust"].max()),
        "thrust_limit_n": float(model.max_thrust.min()),
        # The servos' applied torque as logged at the control rate (what the paper plots), and
        # its largest value over every physics step.
        "max_abs_joint_torque_nm": float(np.abs(log["joint_torque"]).max()),
        "max_abs_joint_torque_peak_nm": float(log["joint_torque_peak"].max()),
        "allocation_max_residual": float(log["allocation_residual"].max()),
        "allocation_status_counts": {str(k): int(v) for k, v in zip(*np.unique(log["allocation_status"], return_counts=True))},
        **_timing(scenario, log, wall_time_s, sim_time),
    }
    metrics["phases"] = missions.phase_metrics(log, model)
    metrics["phase_durations_s"] = {f"{p['index']}:{p['label']}": p["duration_s"] for p in metrics["phases"]}
    metrics["preset_mission"] = bool(preset and name != MISSION)
    if not metrics["preset_mission"]:
        return metrics
    if name in ("hover", "aerial_transformation"):
        metrics["rms_position_error_m"] = rms(log["position_error"]).tolist()
        metrics["rms_rotation_error_deg"] = np.degrees(rms(log["rotation_error"])).tolist()
        metrics["joint_torque_limit_nm"] = float(model.joint_max_torque.min())
    elif name == "leg_lift":
        end = scenario.lift_start + scenario.lift_hold
        up = _window(log, end - 5.0, end)
        leg = scenario.lift_leg
        rotors = np.arange(model.num_rotors)
        # Rotors of the lifted leg: the links of its leg (2 per leg for SPIDAR).
        per_leg = model.num_rotors // model.num_feet
        mine = rotors[leg * per_leg:(leg + 1) * per_leg]
        others = np.setdiff1d(rotors, mine)
        metrics.update({
            "lifted_leg": int(leg),
            "final_position_error_m": _mean(np.linalg.norm(log["position_error"][up], axis=1)),
            "final_rotation_error_deg": _mean(np.degrees(np.linalg.norm(log["rotation_error"][up], axis=1))),
            "max_abs_joint_torque_leg_up_nm": _max(np.abs(log["joint_torque"][up])),
            "max_abs_joint_torque_command_nm": float(np.abs(log["joint_torque_command"]).max()),
            "joint_torque_bound_nm": float(_core.terrestrial_torque_bound(model, scenario)),
            "allocation_joint_torque_bound_nm": float(_core.terrestrial_allocation_config(model, scenario).max_joint_torque),
            "lifted_leg_thrust_n": _mean(log["thrust"][up][:, mine].sum(axis=1)),
            "other_legs_thrust_n": _mean(log["thrust"][up][:, others].sum(axis=1) / (model.num_feet - 1)),
            "touchdown_time_s": float(log["touchdown_time"]),
            "touchdown_ok": bool(log["touchdown_time"] > 0 and log["contact_normal"][-1, leg] > 1.0),
        })
    else:  # walk, seamless
        walking = log["mode"] == 0
        base_z = log["base_position"][walking, 2]
        tilt = np.degrees(np.abs(log["base_rpy"][walking, :2])).max() if walking.any() else 0.0
        end = np.flatnonzero(walking)[-1]
        drift = log["base_position"][end, :2] - log["base_target"][end, :2]
        metrics.update({
            "gait_cycles_completed": int(log["gait_cycle"].max()),
            "gait_cycles_planned": int(scenario.gait.cycles),
            "drift_m": drift.tolist(),
            "drift_yaw_deg": float(np.degrees(log["base_rpy"][end, 2])),
            "final_roll_pitch_deg": np.degrees(log["base_rpy"][end, :2]).tolist(),
            "walk_distance_m": float(log["base_position"][end, 0] - log["base_position"][0, 0]),
            "max_tilt_deg": float(tilt),
            "min_torso_height_m": float(base_z.min()),
            "fell": bool(base_z.min() < 0.15 or tilt > 30.0),
            "takeoff_time_s": float(log["takeoff_time"]),
        })
        if log["takeoff_time"] >= 0:
            flight = t >= log["takeoff_time"] + 5.0
            metrics["flight_rms_position_error_m"] = rms(log["position_error"][flight]).tolist()
            metrics["flight_rms_rotation_error_deg"] = np.degrees(rms(log["rotation_error"][flight])).tolist()
    if name in PAPER:
        metrics["paper"] = PAPER[name]
    return metrics


def run(name=MISSION, model=None, on_tick=None, mission=None, stream=None, chunk_time=60.0, on_chunk=None,
        **overrides):
    """Run preset `name` (its settings and, without `mission`, its own mission) in C++ and
    measure it. `mission`: phases of your own (a list of spidar.missions phases or tables, or
    a TOML file with [[phases]]). `on_tick`, optional, is called every control tick with a
    ControlTick whose commands it may replace (a custom controller in Python; it costs the GIL
    every tick).

    Long runs: `log_rate=HZ` (a setting) decimates the log; `stream="log.parquet"` writes it
    to that Parquet file every `chunk_time` simulated seconds (spidar.logstream) instead of
    keeping it: memory stays bounded whatever the duration, the result's log holds only the
    phases and per-run values, and the metrics are gathered chunk by chunk (StreamMetrics says
    which are left out). `on_chunk(sim_time_s, rows)`, optional, is called after each chunk
    is written (progress)."""
    model = model or load_model()
    sc = make_scenario(name, **overrides)
    phases = make_mission(name, sc, mission)
    settings = {k: repr(v) for k, v in overrides.items()}
    if stream is not None:
        return _run_streamed(name, model, sc, phases, on_tick, stream, chunk_time, settings, preset=mission is None,
                             on_chunk=on_chunk)
    t0 = time.perf_counter()
    if sc.log_rate > 0:  # the run's simulated time is not the last row's
        lp = _core.ClosedLoop(model, sc, phases, on_tick)
        lp.run()
        log, sim_time = lp.log(), lp.time
    else:
        log, sim_time = _core.run_scenario(model, sc, phases, on_tick), None
    wall = time.perf_counter() - t0
    _label_log(log, model)
    metrics = compute_metrics(name, log, sc, wall, model, preset=mission is None, sim_time_s=sim_time)
    return RunResult(name, log, metrics, settings, missions.to_tables(phases), model.source)


def _check_chunk_time(chunk_time):
    if isinstance(chunk_time, bool) or not isinstance(chunk_time, (int, float, np.integer, np.floating)) \
            or not (np.isfinite(chunk_time) and chunk_time > 0):
        raise ValueError(f"chunk_time = {chunk_time!r} must be a positive, finite number of simulated seconds")
    return float(chunk_time)


def _run_streamed(name, model, sc, phases, on_tick, path, chunk_time, settings, preset, on_chunk=None):
    from . import logstream

    chunk_time = _check_chunk_time(chunk_time)
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"stream = {str(path)!r} is a directory; give a file name (e.g. log.parquet)")
    lp = _core.ClosedLoop(model, sc, phases, on_tick)
    meta = {"scenario": name, "settings": config.flatten(sc), "control_rate": sc.control_rate,
            "log_rate": sc.log_rate if sc.log_rate > 0 else sc.control_rate,
            "mission": missions.to_tables(phases), "urdf": model.source, "joint_names": list(model.joint_names)}
    acc = StreamMetrics(name, sc, model, preset=preset)
    t0 = time.perf_counter()
    with logstream.LogWriter(path, meta) as writer:
        while True:
            lp.step_for(chunk_time)
            chunk = lp.take_log()
            writer.write(chunk)
            acc.add(chunk)
            del chunk
            if on_chunk is not None:
                on_chunk(lp.time, writer.rows)
            if lp.done:
                break
        writer.close()
    wall = time.perf_counter() - t0
    last = lp.take_log()  # nothing left: the phases and per-run values
    log = {k: v for k, v in last.items() if k in ("phases", *logstream.RUN_KEYS)}
    log["phase_names"] = np.array([r["label"] for r in log["phases"]])
    log["joint_names"] = np.array(model.joint_names)
    metrics = acc.result(log, wall, lp.time)
    metrics["stream"] = {"path": str(path), "rows": writer.rows, "row_groups": writer.row_groups}
    return RunResult(name, log, metrics, settings, missions.to_tables(phases), model.source, str(path))


class StreamMetrics:
    """The metrics of `compute_metrics`, gathered chunk by chunk from the rows of
    `ClosedLoop.take_log` (so a streamed run needs no whole log): the overall ones, the
    phases' (without a Land's landing numbers, which need the rows around the touchdown) and
    the hover / aerial_transformation RMS errors. The leg_lift, walk and seamless presets'
    own numbers are not computed (metrics["not_computed"] lists them): read the streamed
    file's columns for those (short runs; they fit in memory)."""

    NOT_COMPUTED = {"leg_lift": "the leg_lift preset's numbers (lift window, touchdown)",
                    "walk": "the walk preset's numbers (drift, tilt, gait cycles)",
                    "seamless": "the seamless preset's numbers (drift, tilt, gait cycles, flight RMS)"}

    def __init__(self, name, scenario, model, preset=True):
        self.name, self.scenario, self.model = name, scenario, model
        self.preset = bool(preset and name != MISSION)
        self.rows = 0
        self.max = {"thrust": -np.inf, "joint_torque": -np.inf, "joint_torque_peak": -np.inf,
                    "allocation_residual": -np.inf}
        self.status = {}
        self.sq = {"position_error": np.zeros(3), "rotation_error": np.zeros(3)}
        self.phases = {}     # index -> accumulated numbers of its rows
        self.times = []      # the first two rows' times (the row period)
        self.last_time = None

    def add(self, chunk):
        t = np.asarray(chunk["time"])
        n = len(t)
        if n == 0:
            return
        self.times = (self.times + list(t[:2]))[:2]
        self.last_time = float(t[-1])
        self.rows += n
        self.max["thrust"] = max(self.max["thrust"], float(chunk["thrust"].max()))
        self.max["joint_torque"] = max(self.max["joint_torque"], float(np.abs(chunk["joint_torque"]).max()))
        self.max["joint_torque_peak"] = max(self.max["joint_torque_peak"], float(chunk["joint_torque_peak"].max()))
        self.max["allocation_residual"] = max(self.max["allocation_residual"],
                                              float(chunk["allocation_residual"].max()))
        for k, v in zip(*np.unique(chunk["allocation_status"], return_counts=True)):
            self.status[str(k)] = self.status.get(str(k), 0) + int(v)
        for key in self.sq:
            self.sq[key] = self.sq[key] + np.square(chunk[key]).sum(axis=0)
        phase = np.asarray(chunk["phase"])
        for p in np.unique(phase):
            sel = phase == p
            err, rot = chunk["position_error"][sel], chunk["rotation_error"][sel]
            rpy, thrust = chunk["base_rpy"][sel], chunk["thrust"][sel]
            a = self.phases.setdefault(int(p), {"n": 0, "sq_err": np.zeros(3), "sq_rot": np.zeros(3),
                                                "max_err": -np.inf, "max_tilt": -np.inf, "max_jt": -np.inf,
                                                "max_peak": -np.inf, "max_thrust": -np.inf, "sum_thrust": 0.0})
            a["n"] += int(sel.sum())
            a["sq_err"] = a["sq_err"] + np.square(err).sum(axis=0)
            a["sq_rot"] = a["sq_rot"] + np.square(rot).sum(axis=0)
            a["max_err"] = max(a["max_err"], float(np.linalg.norm(err, axis=1).max()))
            a["max_tilt"] = max(a["max_tilt"], float(np.abs(rpy[:, :2]).max()))
            a["max_jt"] = max(a["max_jt"], float(np.abs(chunk["joint_torque"][sel]).max()))
            a["max_peak"] = max(a["max_peak"], float(chunk["joint_torque_peak"][sel].max()))
            a["max_thrust"] = max(a["max_thrust"], float(thrust.max()))
            a["sum_thrust"] += float(thrust.sum(axis=1).sum())
            a["last_err"] = err[-1].copy()
            a["last_yaw"] = float(rpy[-1, 2])
            a["last_mode"] = int(chunk["mode"][sel][-1])

    def _phase(self, rec):
        tick = float(self.times[1] - self.times[0]) if len(self.times) > 1 else 0.0
        a = self.phases.get(rec["index"], {"n": 0})
        end_time = (float(rec["end_time"]) if rec["end_time"] >= 0
                    else float(self.last_time + tick) if self.rows else 0.0)
        b = rec["end_row"] if rec["end_row"] >= 0 else self.rows
        m = {"index": rec["index"], "type": rec["type"], "label": rec["label"],
             "start_time_s": float(rec["start_time"]), "end_time_s": end_time,
             "mode": "aerial" if a.get("last_mode") == 1 else "terrestrial", "ticks": int(b - rec["start_row"])}
        m["duration_s"] = m["end_time_s"] - m["start_time_s"]
        if a["n"]:
            err = a["last_err"]
            m.update({
                "rms_position_error_m": np.sqrt(a["sq_err"] / a["n"]).tolist(),
                "rms_rotation_error_deg": np.degrees(np.sqrt(a["sq_rot"] / a["n"])).tolist(),
                "max_position_error_m": a["max_err"],
                "final_position_error_m": err.tolist(),
                "drift_m": (-err[:2]).tolist(),
                "drift_yaw_deg": float(np.degrees(a["last_yaw"])),
                "max_tilt_deg": float(np.degrees(a["max_tilt"])),
                "max_abs_joint_torque_nm": a["max_jt"],
                "max_abs_joint_torque_peak_nm": a["max_peak"],
                "max_thrust_n": a["max_thrust"],
                "mean_total_thrust_n": a["sum_thrust"] / a["n"],
            })
        for name, value in rec["events"].items():
            m[name + ("_s" if name.endswith("_time") else "")] = float(value)
        return m

    def result(self, log, wall_time_s, sim_time_s):
        """The metrics, keyed as compute_metrics' (`log`: the phases and per-run values)."""
        sc, model = self.scenario, self.model
        sim_time = float(sim_time_s)
        metrics = {
            "scenario": self.name,
            "max_thrust_n": self.max["thrust"],
            "thrust_limit_n": float(model.max_thrust.min()),
            "max_abs_joint_torque_nm": self.max["joint_torque"],
            "max_abs_joint_torque_peak_nm": self.max["joint_torque_peak"],
            "allocation_max_residual": self.max["allocation_residual"],
            "allocation_status_counts": dict(sorted(self.status.items())),
            **_timing(sc, log, wall_time_s, sim_time),
        }
        metrics["phases"] = [self._phase(rec) for rec in log["phases"]]
        metrics["phase_durations_s"] = {f"{p['index']}:{p['label']}": p["duration_s"] for p in metrics["phases"]}
        metrics["preset_mission"] = self.preset
        left_out = [f"phase {p['index']} ({p['label']}): the landing's numbers" for p in metrics["phases"]
                    if p["type"] == "Land" and p.get("touchdown_time_s", -1.0) >= 0]
        if self.preset and self.name in ("hover", "aerial_transformation") and self.rows:
            metrics["rms_position_error_m"] = np.sqrt(self.sq["position_error"] / self.rows).tolist()
            metrics["rms_rotation_error_deg"] = np.degrees(np.sqrt(self.sq["rotation_error"] / self.rows)).tolist()
            metrics["joint_torque_limit_nm"] = float(model.joint_max_torque.min())
        elif self.preset and self.name in self.NOT_COMPUTED:
            left_out.append(self.NOT_COMPUTED[self.name])
        if left_out:
            metrics["not_computed"] = left_out
        if self.preset and self.name in PAPER:
            metrics["paper"] = PAPER[self.name]
        return metrics


def _label_log(log, model):
    """Names beside the numbers: the joints', and the phases' (log["phase"] indexes them)."""
    log["joint_names"] = np.array(model.joint_names)
    log["phase_names"] = np.array([r["label"] for r in log["phases"]])


def loop(name=MISSION, model=None, mission=None, on_tick=None, **overrides):
    """A steppable `_core.ClosedLoop` of preset `name` (or of `mission`), reset and ready:
    ``lp = experiments.loop("hover"); lp.step(100); lp.cog_target = ...; lp.run()``.
    `measure(lp)` turns it into a RunResult."""
    model = model or load_model()
    sc = make_scenario(name, **overrides)
    lp = _core.ClosedLoop(model, sc, make_mission(name, sc, mission), on_tick)
    lp.preset_name = name if mission is None else MISSION
    return lp


def measure(lp):
    """A RunResult of a ClosedLoop's log so far (metrics per phase; a preset's own numbers
    when the loop runs a preset's mission)."""
    log = lp.log()
    model = lp.model
    _label_log(log, model)
    name = getattr(lp, "preset_name", MISSION)
    metrics = compute_metrics(name, log, lp.scenario, log["wall_time_s"], model, preset=name != MISSION)
    return RunResult(name, log, metrics, {}, missions.to_tables(lp.mission), model.source)


def log_arrays(log):
    """The log as arrays only (what log.npz holds): the phase records become the columns
    phase_types (phase_names beside them), phase_start_time, phase_end_time, phase_start_row, phase_end_row,
    phase_aerial (one entry per phase)."""
    out = {k: v for k, v in log.items() if k != "phases"}
    records = log.get("phases", [])
    out["phase_types"] = np.array([r["type"] for r in records])
    for key in ("start_time", "end_time", "start_row", "end_row", "aerial"):
        out[f"phase_{key}"] = np.array([r[key] for r in records])
    return out


def write_streamed_outputs(result, out_dir):
    """metrics.json and mission.json of a streamed run (its log is result.stream, a Parquet
    file; no figures, which need the whole log)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(result.metrics, indent=2))
    (out / "mission.json").write_text(json.dumps(result.mission, indent=2))
    return [out / "metrics.json", out / "mission.json", Path(result.stream)]


def write_outputs(result, out_dir, figures=True):
    """metrics.json, mission.json (the phases run), log.npz and, unless figures=False, the
    figures (PNG, PDF beside) in out_dir, with the snapshots of the robot at the run's moments
    (*_snapshots.png). Returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(result.metrics, indent=2))
    (out / "mission.json").write_text(json.dumps(result.mission, indent=2))
    np.savez_compressed(out / "log.npz", **log_arrays(result.log))
    written = [out / "metrics.json", out / "mission.json", out / "log.npz"]
    if not figures:
        return written
    from . import mission_plots, plots, snapshots

    name = result.scenario
    title = name.replace("_", " ")
    model = load_model(result.urdf)
    drawn = [mission_plots.mission_figure(result.log, out / f"{name}_phases.png", title + ": phases")]
    shots = snapshots.default_moments(name if result.metrics.get("preset_mission") else MISSION, result.log)
    drawn.append(snapshots.write_snapshots(result.log, out / f"{name}_snapshots.png", model, shots, title=title))
    if not result.metrics.get("preset_mission"):
        drawn.append(plots.thrust_figure(result.log, out / f"{name}_thrust.png", title))
        return [*written, *drawn]
    if name in ("walk", "seamless"):
        main = plots.walk_figure(result.log, out / f"{name}.png", title)
    elif name == "leg_lift":
        leg = result.metrics["lifted_leg"]
        per_leg = result.log["thrust"].shape[1] // result.log["stance"].shape[1]
        m = result.metrics
        bounds = [("bound", m["joint_torque_bound_nm"])]
        if m["allocation_joint_torque_bound_nm"] != m["joint_torque_bound_nm"]:
            bounds.append(("allocation bound", m["allocation_joint_torque_bound_nm"]))
        main = plots.leg_lift_figure(result.log, out / f"{name}.png", list(range(leg * per_leg, (leg + 1) * per_leg)),
                                     title, torque_bounds=bounds)
    else:
        main = plots.aerial_figure(result.log, out / f"{name}.png", title)
    return [*written, main, plots.thrust_figure(result.log, out / f"{name}_thrust.png", title), *drawn]
