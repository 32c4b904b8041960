"""Running a plan (config.RunPlan) inside C++ and measuring it: the log in memory, or streamed
to a Parquet file in chunks for long runs (bounded memory). spidar.experiments.run and
spidar.config.run call `execute`."""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np

from . import _core, metrics, missions


@dataclass
class RunResult:
    scenario: str
    log: dict[str, Any]
    metrics: dict[str, Any]
    settings: dict[str, Any] = field(default_factory=dict)
    mission: list[dict[str, Any]] = field(default_factory=list)  # the phases' tables (missions.to_tables)
    urdf: Optional[str] = None                     # the robot's URDF (None: the shipped SPIDAR)
    stream: Optional[str] = None                   # the Parquet file of a streamed run's log
    meta: dict[str, Any] = field(default_factory=dict)  # kind, title, figures, snapshots, paper of the run

    def __repr__(self) -> str:
        n = len(self.log.get("time", ()))
        return (f"RunResult(scenario={self.scenario!r}, {n} ticks, {len(self.mission)} phases, "
                f"metrics: {len(self.metrics)} keys)")


def label_log(log, model):
    """Names beside the numbers: the joints', and the phases' (log["phase"] indexes them)."""
    log["joint_names"] = np.array(model.joint_names)
    log["phase_names"] = np.array([r["label"] for r in log["phases"]])


def measure(plan, log, model, wall_time_s, sim_time_s=None):
    """The metrics of a plan's log (metrics.compute with the plan's kind, phases and paper)."""
    return metrics.compute(plan.name, log, plan.scenario, wall_time_s, model, kind=plan.kind, tables=plan.tables,
                           paper=plan.meta.get("paper"), preset_mission=plan.preset_mission, sim_time_s=sim_time_s)


def _check_chunk_time(chunk_time):
    if isinstance(chunk_time, bool) or not isinstance(chunk_time, (int, float, np.integer, np.floating)) \
            or not (np.isfinite(chunk_time) and chunk_time > 0):
        raise ValueError(f"chunk_time = {chunk_time!r} must be a positive, finite number of simulated seconds")
    return float(chunk_time)


def execute(plan, model, on_tick=None, stream=None, chunk_time=60.0, on_chunk=None, settings=None):
    """Run `plan` to its end in C++ and measure it. `on_tick(tick)`, optional, sees every control
    tick's commands and may replace them (it costs the GIL every tick). `stream`: a Parquet file
    the log goes to every `chunk_time` simulated seconds instead of memory; `on_chunk(sim_time_s,
    rows)` is called after each chunk is written. `settings`: what the result reports as given."""
    phases = plan.phases()
    meta = {k: plan.meta.get(k) for k in ("kind", "title", "figures", "snapshots", "paper")}
    meta["preset_mission"] = plan.preset_mission
    if stream is not None:
        return _streamed(plan, model, phases, on_tick, stream, chunk_time, settings or {}, meta, on_chunk)
    t0 = time.perf_counter()
    if plan.scenario.log_rate > 0:  # the run's simulated time is not the last row's
        lp = plan.checked(_core.ClosedLoop, model, plan.scenario, phases, on_tick)
        lp.run()
        log, sim_time = lp.log(), lp.time
    else:
        log, sim_time = plan.checked(_core.run_scenario, model, plan.scenario, phases, on_tick), None
    wall = time.perf_counter() - t0
    label_log(log, model)
    result_metrics = measure(plan, log, model, wall, sim_time)
    return RunResult(plan.name, log, result_metrics, settings or {}, missions.to_tables(phases), model.source, meta=meta)


def _streamed(plan, model, phases, on_tick, path, chunk_time, settings, meta, on_chunk=None):
    from . import logstream
    from . import settings as keys

    chunk_time = _check_chunk_time(chunk_time)
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"stream = {str(path)!r} is a directory; give a file name (e.g. log.parquet)")
    sc = plan.scenario
    lp = plan.checked(_core.ClosedLoop, model, sc, phases, on_tick)
    header = {"scenario": plan.name, "settings": keys.flatten(sc), "control_rate": sc.control_rate,
              "log_rate": sc.log_rate if sc.log_rate > 0 else sc.control_rate,
              "mission": plan.tables, "urdf": model.source, "joint_names": list(model.joint_names)}
    acc = metrics.StreamMetrics(plan.name, sc, model, kind=plan.kind, paper=plan.meta.get("paper"),
                                preset_mission=plan.preset_mission)
    t0 = time.perf_counter()
    with logstream.LogWriter(path, header) as writer:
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
    result_metrics = acc.result(log, wall, lp.time)
    result_metrics["stream"] = {"path": str(path), "rows": writer.rows, "row_groups": writer.row_groups}
    return RunResult(plan.name, log, result_metrics, settings, missions.to_tables(phases), model.source, str(path),
                     meta=meta)
