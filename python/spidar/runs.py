"""Running a plan (config.RunPlan) inside C++ and measuring it: the log in memory, or streamed
to a Parquet file in chunks for long runs (bounded memory). spidar.experiments.run and
spidar.config.run call `execute`."""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np

from . import _core, interrupts, metrics, missions

# Wall time between two progress calls of a run with its log in memory (s).
PIECE_S = 0.2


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
    rows)` is called after each chunk is written, or, with the log in memory, about every
    PIECE_S of wall time (progress). `settings`: what the result reports as given."""
    phases = plan.phases()
    meta = {k: plan.meta.get(k) for k in ("kind", "title", "figures", "snapshots", "paper", "terrain")}
    meta["preset_mission"] = plan.preset_mission
    with interrupts.sigterm_as_interrupt():  # SIGTERM stops the run like Ctrl-C (see spidar.interrupts)
        if stream is not None:
            return _streamed(plan, model, phases, on_tick, stream, chunk_time, settings or {}, meta, on_chunk)
        t0 = time.perf_counter()
        lp = plan.checked(_core.ClosedLoop, model, plan.scenario, phases, on_tick)
        try:
            _run(lp, on_chunk)
        except KeyboardInterrupt as err:  # the loop stopped between two ticks: keep what ran
            log = lp.log()
            label_log(log, model)
            result_metrics = _partial_metrics(plan, log, model, time.perf_counter() - t0, lp, err)
            result = RunResult(plan.name, log, result_metrics, settings or {}, missions.to_tables(phases),
                               model.source, meta=meta)
            raise interrupts.RunInterrupted(result, interrupts.signal_name(err)) from None
        # One call or many: the same log (a logged run's simulated time is not its last row's).
        log, sim_time = lp.log(), (lp.time if plan.scenario.log_rate > 0 else None)
    wall = time.perf_counter() - t0
    label_log(log, model)
    result_metrics = measure(plan, log, model, wall, sim_time)
    return RunResult(plan.name, log, result_metrics, settings or {}, missions.to_tables(phases), model.source, meta=meta)


def _run(lp, on_chunk):
    """lp.run(), or with `on_chunk` in pieces of ticks sized to last about PIECE_S of wall time
    each, on_chunk(sim_time_s, rows) after each: the same ticks in the same order (run() is
    steps too), so the same log."""
    if on_chunk is None:
        lp.run()
        return
    ticks = max(1, int(0.02 / lp.tick_period))  # a first guess, corrected by the speed measured
    while not lp.done:
        t0 = time.perf_counter()
        lp.step(ticks)
        spent = time.perf_counter() - t0
        on_chunk(lp.time, lp.ticks)
        # At most 8 times more per piece: a first piece of cold caches does not misjudge the speed.
        ticks = int(min(max(ticks * PIECE_S / max(spent, 1e-6), 1), 8 * ticks, 1 << 20))


def _partial_mark(plan, lp, err):
    return {"signal": interrupts.signal_name(err), "sim_time_s": float(lp.time), "ticks": int(lp.ticks),
            "planned_duration_s": float(plan.scenario.duration), "phase_index": int(lp.phase_index),
            "phases": len(lp.mission)}


def _partial_metrics(plan, log, model, wall, lp, err):
    """The metrics of a run stopped between two ticks, marked partial (where and why it stopped);
    a number that needs the whole run (a phase's end, a landing) may be missing: then the
    metrics say which failed instead."""
    mark = _partial_mark(plan, lp, err)
    try:
        out = measure(plan, log, model, wall, lp.time) if len(log["time"]) else None
    except (ValueError, KeyError, IndexError, ZeroDivisionError) as failure:
        out = {"metrics_error": f"{type(failure).__name__}: {failure}"}
    out = dict(out or {})
    out.setdefault("sim_time_s", float(lp.time))
    out.setdefault("wall_time_s", float(wall))
    out["partial"] = mark
    return out


def _streamed(plan, model, phases, on_tick, path, chunk_time, settings, meta, on_chunk=None):
    from . import logstream
    from . import settings as keys

    chunk_time = _check_chunk_time(chunk_time)
    path = Path(path)
    sc = plan.scenario
    writer = logstream.LogWriter(path)  # refuses a directory that is not a stream, before the run
    lp = plan.checked(_core.ClosedLoop, model, sc, phases, on_tick)
    writer.metadata = {"scenario": plan.name, "settings": keys.flatten(sc), "control_rate": sc.control_rate,
                       "log_rate": sc.log_rate if sc.log_rate > 0 else sc.control_rate,
                       "mission": plan.tables, "urdf": model.source, "joint_names": list(model.joint_names)}
    acc = metrics.StreamMetrics(plan.name, sc, model, kind=plan.kind, paper=plan.meta.get("paper"),
                                preset_mission=plan.preset_mission)
    pending = None  # the chunk taken from the loop and not yet on disk

    def write(chunk):
        nonlocal pending
        pending = chunk
        writer.write(chunk)
        acc.add(chunk)
        pending = None

    t0 = time.perf_counter()
    try:
        while True:
            lp.step_for(chunk_time)
            write(lp.take_log())
            if on_chunk is not None:
                on_chunk(lp.time, writer.rows)
            if lp.done:
                break
    except KeyboardInterrupt as err:  # Ctrl-C or SIGTERM: the rows so far on disk, the stream closed
        if pending is not None and pending.get("first_row", writer.rows) == writer.rows:
            write(pending)
        write(lp.take_log())
        mark = _partial_mark(plan, lp, err)
        result = _streamed_result(plan, model, phases, lp, writer, acc, path, t0, settings, meta, mark)
        raise interrupts.RunInterrupted(result, mark["signal"]) from None
    return _streamed_result(plan, model, phases, lp, writer, acc, path, t0, settings, meta, None)


def _streamed_result(plan, model, phases, lp, writer, acc, path, t0, settings, meta, partial):
    from . import logstream

    if writer.rows:
        writer.close(partial)
    wall = time.perf_counter() - t0
    last = lp.take_log()  # nothing left: the phases and per-run values
    log = {k: v for k, v in last.items() if k in ("phases", *logstream.RUN_KEYS)}
    log["phase_names"] = np.array([r["label"] for r in log["phases"]])
    log["joint_names"] = np.array(model.joint_names)
    if partial is None:
        result_metrics = acc.result(log, wall, lp.time)
    else:
        try:
            result_metrics = acc.result(log, wall, lp.time)
        except (ValueError, KeyError, IndexError, ZeroDivisionError) as failure:
            result_metrics = {"metrics_error": f"{type(failure).__name__}: {failure}", "sim_time_s": float(lp.time),
                              "wall_time_s": wall}
        result_metrics["partial"] = partial
    result_metrics["stream"] = {"path": str(path), "rows": writer.rows, "row_groups": writer.row_groups}
    return RunResult(plan.name, log, result_metrics, settings, missions.to_tables(phases), model.source, str(path),
                     meta=meta)
