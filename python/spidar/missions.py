"""Missions: experiments as lists of phases, run by the closed loop in C++.

    from spidar import experiments
    from spidar.missions import Walk, Takeoff, FlyTo, Land
    result = experiments.run(mission=[Walk(cycles=2), Takeoff(), FlyTo(waypoints=[[0, 1, 0]], relative=True),
                                      Land(), Walk(cycles=1)])
    result.metrics["phases"][3]["touchdown_speed_mps"]

The phases are C++ classes (`spidar._core`): Stand, LegLift, Walk, Takeoff, Hover, Transform,
FlyTo, Land, Yaw, and Control (a Python callable each tick). In a TOML file a mission is a list of
`[[phases]]` tables with a `type` and the phase's parameters::

    [[phases]]
    type = "Walk"
    cycles = 2

`from_tables` and `to_tables` convert between the two; `phase_metrics` measures every phase of
a log from its phase boundaries.
"""
import difflib
from typing import TYPE_CHECKING

import numpy as np

from . import _core
from ._core import Phase

# Every phase type the core binds (a new one is found here without being named).
PHASES = {cls.__name__: cls for cls in _core.Phase.__subclasses__()}
globals().update(PHASES)
__all__ = ["PHASES", "Phase", *sorted(PHASES), "from_tables", "to_tables", "set_field", "phase_metrics"]
if TYPE_CHECKING:  # what type checkers see of the line above: the stubs' classes
    from ._core import *  # noqa: F401,F403


def _near(word, words):
    near = difflib.get_close_matches(word, list(words), n=3, cutoff=0.5)
    return f"; did you mean {', '.join(near)}?" if near else f"; known: {', '.join(words)}"


def _plain(value):
    if isinstance(value, np.ndarray):
        return [float(v) for v in value.ravel()]
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    return value


def from_tables(tables):
    """Phases from a list of tables ({"type": "Walk", "cycles": 2, ...}), phases themselves
    passing through. Unknown types and fields and wrong values raise ValueError naming the
    phase's index, type and field."""
    if isinstance(tables, (str, bytes)) or not isinstance(tables, (list, tuple)):
        raise ValueError(f"a mission is a list of phases or tables, got {type(tables).__name__}")
    phases = []
    for i, item in enumerate(tables):
        if isinstance(item, Phase):
            phases.append(item)
            continue
        if not isinstance(item, dict):
            raise ValueError(f"mission[{i}] must be a phase or a table with a 'type', got {item!r}")
        kind = item.get("type")
        if kind not in PHASES:
            raise ValueError(f"mission[{i}]: unknown phase type {kind!r}" + _near(str(kind), PHASES))
        cls = PHASES[kind]
        fields = cls.fields()
        values = {k: v for k, v in item.items() if k != "type"}
        unknown = [k for k in values if k not in fields]
        if unknown:
            raise ValueError(f"mission[{i}] {kind}: unknown field '{unknown[0]}'" + _near(unknown[0], fields))
        if kind == "Control" and "callback" in values and not callable(values["callback"]):
            raise ValueError(f"mission[{i}] Control: callback must be a callable (a Control phase cannot be "
                             f"written in a file)")
        try:
            phases.append(cls(**values))
        except (ValueError, TypeError) as err:
            raise ValueError(f"mission[{i}] {kind}: {err}") from None
    return phases


def to_tables(phases):
    """Tables (plain values) of phases, as TOML and config.json hold them; a Control phase's
    callable is written as its repr (such a mission cannot be run again from the table)."""
    out = []
    for p in from_tables(phases):
        table = {"type": p.type}
        for name in p.fields():
            value = getattr(p, name)
            if name == "callback":
                value = repr(value)
            elif name == "label" and not value:
                continue
            elif name == "target" and value is None:
                continue
            elif name == "q" and np.size(value) == 0:
                continue
            table[name] = _plain(value)
        out.append(table)
    return out


def set_field(tables, key, value):
    """Set `phases.<i>.<field>` (a sweep or config key) in a copy of the tables."""
    _, index, name = key.split(".", 2)
    tables = [dict(t) if isinstance(t, dict) else t for t in tables]
    if not index.isdigit() or int(index) >= len(tables):
        raise ValueError(f"setting '{key}': the mission has phases 0..{len(tables) - 1}")
    table = tables[int(index)]
    if not isinstance(table, dict):
        raise ValueError(f"setting '{key}': phase {index} is a {table.type} with a callable; set its field on it")
    fields = PHASES[table["type"]].fields()
    if name not in fields:
        raise ValueError(f"setting '{key}': {table['type']} has no field '{name}'" + _near(name, fields))
    table[name] = value
    return tables


# ---------------------------------------------------------------------------------------
# Metrics per phase, from the log and the phase boundaries
# ---------------------------------------------------------------------------------------

def _rms(values):
    return np.sqrt(np.mean(np.square(values), axis=0)).tolist() if len(values) else None


def _max(values):
    return float(np.max(values)) if np.size(values) else None


def phase_metrics(log, model):
    """One dict per phase that ran: its type, label, times and mode; the position and rotation
    RMS errors (of the CoG in the air, the base on the ground), the error at its end and the
    drift (actual minus target, horizontal), joint torques, thrusts; its events (touchdown, takeoff, cycles); and for a Land the
    landing's numbers: touchdown speed, largest joint torque and foot force from touchdown to
    the end of the load ramp plus 0.5 s, base error and tilt once settled, time to a stable
    stance and whether a foot left the floor again."""
    t = np.asarray(log["time"])
    n = len(t)
    tick = float(t[1] - t[0]) if n > 1 else 0.0
    out = []
    for rec in log["phases"]:
        a, b = rec["start_row"], rec["end_row"] if rec["end_row"] >= 0 else n
        rows = slice(a, b)
        end = max(min(b, n) - 1, a)
        mode = np.asarray(log["mode"][rows])
        m = {
            "index": rec["index"],
            "type": rec["type"],
            "label": rec["label"],
            "start_time_s": float(rec["start_time"]),
            "end_time_s": float(rec["end_time"]) if rec["end_time"] >= 0 else float(t[-1] + tick) if n else 0.0,
            "mode": "aerial" if (mode.size and mode[-1] == 1) else "terrestrial",
            "ticks": int(b - a),
        }
        m["duration_s"] = m["end_time_s"] - m["start_time_s"]
        if b > a:
            err = np.asarray(log["position_error"][rows])
            rot = np.asarray(log["rotation_error"][rows])
            m.update({
                "rms_position_error_m": _rms(err),
                "rms_rotation_error_deg": np.degrees(_rms(rot)).tolist(),
                "max_position_error_m": float(np.linalg.norm(err, axis=1).max()),
                "final_position_error_m": err[-1].tolist(),
                # Where the controlled point ended against its target (horizontal): the base on
                # the ground, the CoG in the air.
                "drift_m": (-err[-1, :2]).tolist(),
                "drift_yaw_deg": float(np.degrees(log["base_rpy"][end, 2])),
                "max_tilt_deg": float(np.degrees(np.abs(np.asarray(log["base_rpy"][rows, :2]))).max()),
                "max_abs_joint_torque_nm": float(np.abs(log["joint_torque"][rows]).max()),
                "max_abs_joint_torque_peak_nm": float(np.asarray(log["joint_torque_peak"][rows]).max()),
                "max_thrust_n": float(np.asarray(log["thrust"][rows]).max()),
                "mean_total_thrust_n": float(np.asarray(log["thrust"][rows]).sum(axis=1).mean()),
            })
        for name, value in rec["events"].items():
            m[name + ("_s" if name.endswith("_time") else "")] = float(value)
        if rec["type"] == "Land" and rec["events"].get("touchdown_time", -1.0) >= 0:
            m.update(_landing(log, rec, end, model))
        out.append(m)
    return out


def _landing(log, rec, end, model):
    t = np.asarray(log["time"])
    ev = rec["events"]
    touch = int(np.searchsorted(t, ev["touchdown_time"]))
    loaded = ev.get("loaded_time", ev["touchdown_time"])
    window = (t >= ev["touchdown_time"]) & (t < loaded + 0.5)
    after = (t >= loaded) & (np.arange(len(t)) <= end)
    feet = np.asarray(log["contact_normal"])
    stable = ev.get("stable_time", -1.0)
    return {
        "touchdown_speed_mps": float(-log["base_velocity"][touch, 2]),
        "touchdown_max_joint_torque_nm": _max(np.asarray(log["joint_torque_peak"])[window]),
        # Per physics step (the impact's peak) and as sampled at the control rate.
        "touchdown_max_foot_force_n": _max(np.asarray(log["contact_normal_peak"])[window]),
        "touchdown_max_foot_force_sampled_n": _max(feet[window]),
        "settled_position_error_m": float(np.linalg.norm(log["position_error"][end])),
        "settled_tilt_deg": float(np.degrees(np.abs(log["base_rpy"][end, :2])).max()),
        "time_to_stable_s": float(stable - ev["touchdown_time"]) if stable >= 0 else None,
        # A foot off the floor (no normal force) after the load came in: a bounce or a fall.
        "foot_left_floor": bool(after.any() and (feet[after] < 0.1).any()),
        "min_torso_height_m": float(np.asarray(log["base_position"])[after, 2].min()) if after.any() else None,
    }


