"""The paper's experiments as scenarios: build, run (inside C++), measure, write outputs.

    result = spidar.experiments.run("aerial_transformation", control_rate=40.0)
    result.metrics["rms_position_error_m"]      # [x, y, z]
    result.log["position_error"]                # (n, 3) numpy array
"""
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _core, load_model

# Sec. V of the paper, for side-by-side reporting.
PAPER = {
    "aerial_transformation": {
        "rms_position_error_m": [0.014, 0.023, 0.038],
        "rms_rotation_error_deg": [0.81, 0.69, 0.92],
    },
}
PAPER["hover"] = PAPER["aerial_transformation"]

KINDS = {
    "hover": _core.ScenarioKind.Hover,
    "aerial_transformation": _core.ScenarioKind.AerialTransformation,
}
DEFAULT_DURATION = {"hover": 10.0, "aerial_transformation": 26.0}


@dataclass
class RunResult:
    scenario: str
    log: dict
    metrics: dict
    settings: dict = field(default_factory=dict)


def make_scenario(name, **overrides):
    """A scenario with the paper's defaults; keyword overrides use dotted names for nested
    settings, e.g. ``control_rate=40``, ``sim__rotor_noise=True`` or ``{"sim.rotor_noise": True}``."""
    if name not in KINDS:
        raise ValueError(f"unknown scenario '{name}'; known: {', '.join(sorted(KINDS))}")
    sc = _core.Scenario()
    sc.kind = KINDS[name]
    sc.duration = DEFAULT_DURATION[name]
    for key, value in overrides.items():
        set_setting(sc, key.replace("__", "."), value)
    return sc


def set_setting(obj, dotted, value):
    """Set ``a.b.c`` on nested bound structs (bound by reference, so set in place);
    unknown names and wrong types are refused."""
    *path, leaf = dotted.split(".")
    target = obj
    for part in path:
        if not hasattr(target, part):
            raise ValueError(f"unknown setting '{dotted}': '{part}' is not a group of {type(target).__name__}")
        target = getattr(target, part)
    if not hasattr(target, leaf) or leaf.startswith("_"):
        raise ValueError(f"unknown setting '{dotted}' for {type(target).__name__}")
    try:
        setattr(target, leaf, value)
    except TypeError as err:
        raise ValueError(f"setting '{dotted}' cannot take {value!r}: {err}") from None


def rms(values):
    return np.sqrt(np.mean(np.square(values), axis=0))


def compute_metrics(name, log, scenario, wall_time_s, model):
    sim_time = float(scenario.duration)
    metrics = {
        "scenario": name,
        "rms_position_error_m": rms(log["position_error"]).tolist(),
        "rms_rotation_error_deg": np.degrees(rms(log["rotation_error"])).tolist(),
        "max_abs_position_error_m": np.abs(log["position_error"]).max(axis=0).tolist(),
        "max_thrust_n": float(log["thrust"].max()),
        "thrust_limit_n": float(model.max_thrust.min()),
        "max_abs_joint_torque_nm": float(np.abs(log["joint_torque"]).max()),
        "joint_torque_limit_nm": float(model.joint_max_torque.min()),
        "allocation_max_residual": float(log["allocation_residual"].max()),
        "allocation_status_counts": {str(k): int(v) for k, v in zip(*np.unique(log["allocation_status"], return_counts=True))},
        "controller_rate_hz": float(scenario.control_rate),
        "physics_dt_s": float(scenario.sim.dt),
        "wall_time_s": float(wall_time_s),
        "sim_time_s": sim_time,
        "real_time_factor": sim_time / wall_time_s if wall_time_s > 0 else float("inf"),
        "allocation_time_fraction": float(log["allocation_time_s"] / max(log["wall_time_s"], 1e-12)),
    }
    if name in PAPER:
        metrics["paper"] = PAPER[name]
    return metrics


def run(name, model=None, **overrides):
    """Run scenario `name` for its whole duration in C++ and measure it."""
    model = model or load_model()
    sc = make_scenario(name, **overrides)
    t0 = time.perf_counter()
    log = _core.run_scenario(model, sc)
    wall = time.perf_counter() - t0
    log["joint_names"] = np.array(model.joint_names)
    metrics = compute_metrics(name, log, sc, wall, model)
    return RunResult(name, log, metrics, {k: repr(v) for k, v in overrides.items()})


def write_outputs(result, out_dir):
    """metrics.json, log.npz and the paper's figures (PNG) in out_dir."""
    from . import plots

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(result.metrics, indent=2))
    np.savez_compressed(out / "log.npz", **result.log)
    title = result.scenario.replace("_", " ")
    figures = [plots.aerial_figure(result.log, out / f"{result.scenario}.png", title),
               plots.thrust_figure(result.log, out / f"{result.scenario}_thrust.png", title)]
    return [out / "metrics.json", out / "log.npz", *figures]
