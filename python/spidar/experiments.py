"""The paper's experiments as presets (spidar.presets: settings + a mission of phases + the
paper's numbers, shipped as TOML files), missions of your own, and their outputs: run (inside
C++), measure per phase, write metrics, logs and figures.

    result = spidar.experiments.run("aerial_transformation", control_rate=40.0)
    result.metrics["rms_position_error_m"]      # [x, y, z]
    result.log["position_error"]                # (n, 3) numpy array
    result = spidar.experiments.run("leg_lift", lift_hold=10)   # a preset's parameter
    result = spidar.experiments.run(mission=[Walk(cycles=2), Takeoff(), Land()])   # spidar.missions
    result.metrics["phases"][2]                 # the landing's numbers
    result = spidar.experiments.run("hover", duration=86400, log_rate=10, stream="hover.parquet")
                                                # a day in bounded memory: the log goes to disk
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _core, config, load_model, logkeys, metrics, missions, presets, runs
from .metrics import rms  # noqa: F401  (experiments.rms, as before)
from .metrics import StreamMetrics  # noqa: F401  (experiments.StreamMetrics)
from .runs import RunResult  # noqa: F401  (experiments.RunResult)

MISSION = presets.MISSION
# The presets by name (spidar.presets; "mission" is the settings a mission of your own runs with).
PRESETS = {name: presets.load(name) for name in presets.available()}
# Sec. V of the paper, for side-by-side reporting: each preset's [paper] table.
PAPER = {name: p.paper for name, p in PRESETS.items() if p.paper}

# What `mission=` takes: phases (or their tables), or a TOML file with [[phases]].
MissionLike = Union[Sequence[Union[_core.Phase, Mapping[str, Any]]], str, os.PathLike]
TickHook = Callable[[_core.ControlTick], None]
PathLike = Union[str, os.PathLike]


def make_scenario(name: str = MISSION, **overrides: Any) -> _core.Scenario:
    """The Scenario of preset `name` with keyword overrides (dotted names for nested settings,
    e.g. ``control_rate=40``, ``sim__rotor_noise=True`` or ``{"sim.rotor_noise": True}``; the
    preset's parameters may be given too, they set its phases)."""
    plan = config.resolve(name, overrides=overrides, mission=[] if name == MISSION else None)
    return plan.build()


def make_mission(name: str, scenario: Optional[_core.Scenario] = None,
                 mission: Optional[MissionLike] = None) -> list[_core.Phase]:
    """The phases to run: `mission` (phases, tables, or a TOML file with [[phases]]), else the
    preset `name`'s own (with its parameters' defaults)."""
    if mission is None and name == MISSION:
        raise ValueError("experiments.run: give a mission (a list of phases) or a preset's name")
    return config.resolve(name if mission is None else None, mission=mission).plan().phases()


def compute_metrics(name: str, log: dict[str, Any], scenario: _core.Scenario, wall_time_s: float,
                    model: _core.RobotModel, preset: bool = True, sim_time_s: Optional[float] = None,
                    mission: Optional[list[dict[str, Any]]] = None) -> dict[str, Any]:
    """The numbers of a run of preset `name` (spidar.metrics): its kind's own when `preset` (the
    preset's phases ran, or `mission`: the tables that ran), the overall and per-phase ones."""
    p = presets.load(name)
    kind = p.kind if preset else MISSION
    tables = mission if mission is not None else presets.resolve(p.phases or [], p.parameters)
    return metrics.compute(name, log, scenario, wall_time_s, model, kind=kind, tables=tables,
                           paper=p.paper if preset else None, preset_mission=preset and name != MISSION,
                           sim_time_s=sim_time_s)


def run(name: str = MISSION, model: Optional[_core.RobotModel] = None, on_tick: Optional[TickHook] = None,
        mission: Optional[MissionLike] = None, stream: Optional[PathLike] = None, chunk_time: float = 60.0,
        on_chunk: Optional[Callable[[float, int], None]] = None, **overrides: Any) -> RunResult:
    """Run preset `name` (its settings and, without `mission`, its own mission) in C++ and
    measure it. `mission`: phases of your own (a list of spidar.missions phases or tables, or
    a TOML file with [[phases]], whose settings, parameters and paper numbers come with it).
    `on_tick`, optional, is called every control tick with a ControlTick whose commands it may
    replace (a custom controller in Python; it costs the GIL every tick). Keyword overrides:
    settings and the preset's parameters (spidar.config for the order).

    Long runs: `log_rate=HZ` (a setting) decimates the log; `stream="log.parquet"` writes it
    to that Parquet file every `chunk_time` simulated seconds (spidar.logstream) instead of
    keeping it: memory stays bounded whatever the duration, the result's log holds only the
    phases and per-run values, and the metrics are gathered chunk by chunk (metrics.StreamMetrics
    says which are left out). `on_chunk(sim_time_s, rows)`, optional, is called as the run goes
    (progress): after each chunk is written, or, with the log in memory, about every 0.2 s of
    wall time (runs.PIECE_S)."""
    if mission is None and name == MISSION:
        raise ValueError("experiments.run: give a mission (a list of phases) or a preset's name")
    cfg = config.resolve(None if name == MISSION else name, overrides=overrides, mission=mission)
    return config.run(cfg, model, stream=stream, chunk_time=chunk_time, on_tick=on_tick, on_chunk=on_chunk)


def loop(name: str = MISSION, model: Optional[_core.RobotModel] = None, mission: Optional[MissionLike] = None,
         on_tick: Optional[TickHook] = None, **overrides: Any) -> _core.ClosedLoop:
    """A steppable `_core.ClosedLoop` of preset `name` (or of `mission`), reset and ready:
    ``lp = experiments.loop("hover"); lp.step(100); lp.cog_target = ...; lp.run()``.
    `measure(lp)` turns it into a RunResult."""
    if mission is None and name == MISSION:
        raise ValueError("experiments.loop: give a mission (a list of phases) or a preset's name")
    plan = config.resolve(None if name == MISSION else name, overrides=overrides, mission=mission).plan()
    model = model or load_model()
    lp = plan.checked(_core.ClosedLoop, model, plan.scenario, plan.phases(), on_tick)
    lp.preset_name = plan.name
    lp.plan = plan
    return lp


def measure(lp: _core.ClosedLoop) -> RunResult:
    """A RunResult of a ClosedLoop's log so far (metrics per phase; the kind's own numbers when
    the loop came from experiments.loop)."""
    log = lp.log()
    model = lp.model
    runs.label_log(log, model)
    plan = getattr(lp, "plan", None)
    tables = missions.to_tables(lp.mission)
    if plan is None:
        result_metrics = metrics.compute(MISSION, log, lp.scenario, log["wall_time_s"], model)
        return RunResult(MISSION, log, result_metrics, {}, tables, model.source)
    result_metrics = runs.measure(plan, log, model, log["wall_time_s"])
    meta = {k: plan.meta.get(k) for k in ("kind", "title", "figures", "snapshots", "paper")}
    return RunResult(plan.name, log, result_metrics, {}, tables, model.source, meta={**meta,
                     "preset_mission": plan.preset_mission})


def view(result: Union[RunResult, dict[str, Any], PathLike], path: Optional[PathLike] = None,
         model: Optional[_core.RobotModel] = None, **options: Any) -> Path:
    """The 3D replay of a run (spidar.viewer.view: a RunResult, a log dict or a run directory)."""
    from . import viewer

    return viewer.view(result, path, model, **options)


def log_arrays(log: dict[str, Any]) -> dict[str, np.ndarray]:
    """The log as arrays only (what log.npz holds): the phase records become the columns
    phase_types (phase_names beside them), phase_start_time, phase_end_time, phase_start_row,
    phase_end_row, phase_aerial (one entry per phase), and `units` names every key's unit
    (spidar.logkeys)."""
    out = {k: v for k, v in log.items() if k != "phases"}
    records = log.get("phases", [])
    out["phase_types"] = np.array([r["type"] for r in records])
    for key, _, _ in logkeys.PHASE_COLUMNS:
        out[f"phase_{key}"] = np.array([r[key] for r in records])
    out["units"] = logkeys.units_entry(list(out))
    return out


def write_streamed_outputs(result: RunResult, out_dir: PathLike) -> list[Path]:
    """metrics.json and mission.json of a streamed run (its log is result.stream, a Parquet
    file; no figures, which need the whole log)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(result.metrics, indent=2))
    (out / "mission.json").write_text(json.dumps(result.mission, indent=2))
    return [out / "metrics.json", out / "mission.json", Path(result.stream)]


def _figure(figure, result, path, title):
    """One of the figures a preset file names ("aerial", "leg_lift", "walk", "thrust")."""
    from . import plots

    if figure == "thrust":
        return plots.thrust_figure(result.log, path, title)
    if figure == "walk":
        return plots.walk_figure(result.log, path, title)
    if figure == "leg_lift":
        m = result.metrics
        leg = m["lifted_leg"]
        per_leg = result.log["thrust"].shape[1] // result.log["stance"].shape[1]
        bounds = [("bound", m["joint_torque_bound_nm"])]
        if m["allocation_joint_torque_bound_nm"] != m["joint_torque_bound_nm"]:
            bounds.append(("allocation bound", m["allocation_joint_torque_bound_nm"]))
        return plots.leg_lift_figure(result.log, path, list(range(leg * per_leg, (leg + 1) * per_leg)), title,
                                     torque_bounds=bounds)
    return plots.aerial_figure(result.log, path, title)


def write_outputs(result: RunResult, out_dir: PathLike, figures: bool = True) -> list[Path]:
    """metrics.json, mission.json (the phases run), log.npz and, unless figures=False, the
    figures the run's file names (PNG, PDF beside) in out_dir, with its phases and the snapshots
    of the robot at the run's moments (*_snapshots.png). Returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(result.metrics, indent=2))
    (out / "mission.json").write_text(json.dumps(result.mission, indent=2))
    np.savez_compressed(out / "log.npz", **log_arrays(result.log))
    written = [out / "metrics.json", out / "mission.json", out / "log.npz"]
    if not figures:
        return written
    from . import mission_plots, snapshots, viewer

    meta = result.meta or {}
    name = result.scenario
    title = meta.get("title") or name.replace("_", " ")
    model = load_model(result.urdf)
    drawn = [mission_plots.mission_figure(result.log, out / f"{name}_phases.png", title + ": phases")]
    shots = snapshots.default_moments(meta.get("snapshots", "phases"), result.log)
    drawn.append(snapshots.write_snapshots(result.log, out / f"{name}_snapshots.png", model, shots, title=title,
                                           terrain=viewer.result_terrain(result)))
    main = [_figure(f, result, out / (f"{name}_thrust.png" if f == "thrust" else f"{name}.png"), title)
            for f in meta.get("figures", ["thrust"])]
    return [*written, *main, *drawn]
