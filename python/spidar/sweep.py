"""Parameter sweeps: one full simulation per point of a grid (and/or random samples), on all
cores in processes or on a Dask distributed cluster, the results table written as runs finish.

    from spidar.sweep import sweep
    res = sweep("hover", grid={"gains.kf_p.2": [2.0, 2.8, 4.0]}, out_dir="sweeps/kf_z",
                base_overrides={"duration": 5.0, "sim.rotor_noise": True})
    res.table                       # pandas DataFrame, one row per run
    # out_dir/results.csv           one row per run: run_id, status, error, parameters, metrics
    # out_dir/runs/<run_id>/        metrics.json and config.json (reproduce with config.rerun)

A run's id is a hash of the scenario, its parameters, the base overrides and the URDF text. Running the same
sweep again skips the ids already "ok" in the table and runs the others (failed ones too). A
failed run (an exception in the simulation or a setting refused) is a row with status
"failed" and its error; the sweep goes on. Each row is appended and flushed as its run
finishes, so killing the sweep loses no finished run.
"""
import ast
import contextlib
import csv
import hashlib
import itertools
import json
import logging
import multiprocessing
import os
import signal
import socket
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import config as cfg

log = logging.getLogger(__name__)

TABLE = "results.csv"
MANIFEST = "sweep.json"
FIRST_COLUMNS = ("run_id", "status", "error", "run_wall_time_s")
# Metric entries that are not numbers of the run (reference values, counts by status).
SKIP_METRICS = ("scenario", "paper", "allocation_status_counts")


# ---------------------------------------------------------------------------------------
# The results table: a CSV appended row by row
# ---------------------------------------------------------------------------------------

def _cell(value):
    if value is None:
        return ""
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    if isinstance(value, float):
        return repr(value)
    return str(value)


class ResultsTable:
    """A CSV file of one row per run, safe against being killed: every row is appended,
    flushed and synced on its own; a row with a column the header lacks rewrites the file
    with the wider header (to a temporary file, then an atomic rename). A partial last line
    left by a kill is dropped on opening."""

    def __init__(self, path):
        self.path = Path(path)
        self.columns = []
        if self.path.is_file():
            self._repair()
            with open(self.path, newline="") as f:
                self.columns = next(csv.reader(f), [])

    def _repair(self):
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            self.path.write_bytes(data[:data.rfind(b"\n") + 1])

    def rows(self):
        """The rows as dicts of strings (empty cells for columns a row did not have)."""
        if not self.path.is_file():
            return []
        with open(self.path, newline="") as f:
            reader = csv.DictReader(f)
            return [row for row in reader if row.get("run_id") and None not in row]

    def _write_all(self, rows, columns):
        tmp = self.path.with_suffix(".tmp")
        with open(tmp, "w", newline="") as f:
            writer = csv.DictWriter(f, columns, restval="")
            writer.writeheader()
            for row in rows:
                writer.writerow({k: row.get(k, "") for k in columns})
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)
        self.columns = list(columns)

    def append(self, row):
        """Append one row (values: numbers, bools, strings, lists; None for empty)."""
        cells = {k: _cell(v) for k, v in row.items()}
        new = [k for k in cells if k not in self.columns]
        if new:
            columns = list(self.columns) or [c for c in FIRST_COLUMNS]
            columns += [k for k in new if k not in columns]
            self._write_all(self.rows() + [cells], columns)
            return
        with open(self.path, "a", newline="") as f:
            csv.DictWriter(f, self.columns, restval="").writerow(cells)
            f.flush()
            os.fsync(f.fileno())

    def drop(self, run_ids):
        """Remove the rows of `run_ids` (before running them again)."""
        run_ids = set(run_ids)
        rows = self.rows()
        if any(r["run_id"] in run_ids for r in rows):
            self._write_all([r for r in rows if r["run_id"] not in run_ids], self.columns)


def _decode(text):
    if text.startswith("["):
        try:
            return json.loads(text)
        except ValueError:
            return text
    return text


def read_table(path):
    """A results table (a CSV file or the directory holding results.csv) as a pandas DataFrame,
    the last row of each run id; list-valued cells decoded from JSON."""
    import pandas as pd

    path = Path(path)
    if path.is_dir():
        path = path / TABLE
    if not path.is_file() or path.stat().st_size == 0:
        return pd.DataFrame(columns=list(FIRST_COLUMNS))
    ResultsTable(path)  # drops a partial last line
    frame = pd.read_csv(path, keep_default_na=True)
    for column in frame.columns:
        if frame[column].dtype == object or pd.api.types.is_string_dtype(frame[column]):
            frame[column] = frame[column].map(lambda v: _decode(v) if isinstance(v, str) else v)
    return frame.drop_duplicates("run_id", keep="last").reset_index(drop=True)


def scalar_metrics(metrics):
    """Numbers of a run's metrics, lists flattened as name.0, name.1, ... (reference values and
    dicts left out); the per-phase metrics as phases.<i>.<name>."""
    out = {}
    for name, value in metrics.items():
        if name in SKIP_METRICS or isinstance(value, dict):
            continue
        if name == "phases":
            for phase in value:
                numbers = {k: v for k, v in phase.items() if k not in ("index", "type", "label", "mode")}
                for key, v in scalar_metrics(numbers).items():
                    out[f"phases.{phase['index']}.{key}"] = v
            continue
        if isinstance(value, (list, tuple)):
            for k, v in enumerate(value):
                out[f"{name}.{k}"] = v
        elif isinstance(value, (bool, int, float)):
            out[name] = value
    return out


# ---------------------------------------------------------------------------------------
# Runs: ids, points, the worker
# ---------------------------------------------------------------------------------------

def robot_digest(urdf=None):
    """sha256 (12 hex digits) of the URDF text a run uses (None: the shipped SPIDAR), so that
    the same settings on another robot, or on an edited URDF, are another run."""
    from . import default_urdf

    path = Path(urdf) if urdf else default_urdf()
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()[:12]
    except OSError as err:
        raise FileNotFoundError(f"URDF {path}: {err.strerror or err}") from None


def run_id(scenario, params, base_overrides=None, robot=None, mission=None, meta=None):
    """A stable id (12 hex digits) of a scenario, its parameters, the base overrides (both checked
    already: config.resolve), the robot (robot_digest of its URDF; None keeps ids of the robot
    out) and the mission's tables and file (None: the preset's own)."""
    key = {"scenario": scenario, "params": params, "base": base_overrides or {}}
    if robot is not None:
        key["robot"] = robot
    if mission is not None:
        key["mission"] = mission
        key["meta"] = meta
    return hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()[:12]


def _draw(rng, probe, key, lo, hi):
    current = probe.value(key)
    if isinstance(current, bool) or isinstance(current, str):
        raise ValueError(f"range for '{key}': random samples need a numeric setting")
    if isinstance(current, int):
        return int(rng.integers(int(lo), int(hi) + 1))
    if isinstance(current, list):
        lo = np.broadcast_to(np.asarray(lo, float), len(current))
        hi = np.broadcast_to(np.asarray(hi, float), len(current))
        return [float(v) for v in rng.uniform(lo, hi)]
    return float(rng.uniform(float(lo), float(hi)))


def points(grid=None, random=0, ranges=None, seed=0, probe=None):
    """The sweep's parameter sets: the grid's cartesian product (in the grid's key order),
    each combined with `random` samples drawn uniformly from `ranges` ({key: (lo, hi)}, ints
    drawn as ints) by a generator seeded with `seed`, so the same call gives the same points.
    `probe`: the config of the sweep's base (its keys and their types; default: a preset's)."""
    probe = probe or cfg.resolve("hover")
    grid = dict(grid or {})
    for key, values in grid.items():
        if not isinstance(values, (list, tuple)) or not values:
            raise ValueError(f"grid '{key}': expected a non-empty list of values, got {values!r}")
    combos = [dict(zip(grid, combo)) for combo in itertools.product(*grid.values())]
    if random:
        if not ranges:
            raise ValueError("random samples need ranges: {key: (lo, hi)}")
        rng = np.random.default_rng(seed)
        samples = [{key: _draw(rng, probe, key, lo, hi) for key, (lo, hi) in ranges.items()}
                   for _ in range(int(random))]
        combos = [{**c, **s} for c in combos for s in samples]
    return [cfg.normalize(p, probe.parameters()) for p in combos]


_MODELS = {}


def _model(urdf):
    from . import load_model

    if urdf not in _MODELS:
        _MODELS[urdf] = load_model(urdf)
    return _MODELS[urdf]


def run_task(task):
    """One run, in a worker process (spawn-safe: a module-level function of plain data).
    Returns a dict: run_id, status ("ok" or "failed"), error, run_wall_time_s, worker,
    metrics, config (the record that `config.save` writes). Never raises for a failed run."""
    t0 = time.perf_counter()
    out = {"run_id": task["run_id"], "status": "ok", "error": None, "metrics": None, "config": None,
           "worker": f"{socket.gethostname()}:{os.getpid()}"}
    try:
        with _interruptible():
            config = cfg.Config(task["scenario"], {**task["base"], **task["params"]}, task.get("urdf"),
                                task.get("mission"), task.get("meta"))
            out["config"] = cfg.record(config)
            out["metrics"] = cfg.run(config, _model(task.get("urdf"))).metrics
    except Exception as err:  # a failed run is a result, not the end of the sweep
        out.update(status="failed", error=f"{type(err).__name__}: {err}")
    out["run_wall_time_s"] = time.perf_counter() - t0
    return out


def _worker_init():
    """A pool worker ignores Ctrl-C while it waits for a task (a KeyboardInterrupt there would
    end it with a traceback); run_task takes it while it runs one."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def _interruptible():
    """Ctrl-C raises KeyboardInterrupt in the block, in a worker that ignores it otherwise."""
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        yield
        return
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def record_result(out_dir, table, result, params, extra=None):
    """Write runs/<id>/metrics.json and config.json (error.txt for a failed run), then append the
    row to the table (files first: a row in the table means its files are complete)."""
    run_dir = Path(out_dir) / "runs" / result["run_id"]
    run_dir.mkdir(parents=True, exist_ok=True)
    if result.get("config"):
        (run_dir / cfg.CONFIG_FILE).write_text(json.dumps(result["config"], indent=2) + "\n")
    if result["status"] == "ok":
        (run_dir / "metrics.json").write_text(json.dumps(result["metrics"], indent=2) + "\n")
    else:
        (run_dir / "error.txt").write_text(str(result["error"]) + "\n")
    row = {k: result.get(k) for k in FIRST_COLUMNS}
    row.update(extra or {})
    row.update(params)
    if result["status"] == "ok":
        row.update(scalar_metrics(result["metrics"]))
    table.append(row)
    return row


# ---------------------------------------------------------------------------------------
# Progress
# ---------------------------------------------------------------------------------------

class _Progress:
    """tqdm if it is installed, else one line on stderr rewritten in place."""

    def __init__(self, total, skipped, enabled=True, desc="sweep"):
        self.total, self.done, self.failed, self.enabled, self.desc = total, skipped, 0, enabled, desc
        self.t0 = time.perf_counter()
        self.bar = None
        if not enabled:
            return
        try:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=skipped, desc=desc, unit="run", file=sys.stderr)
        except ImportError:
            self._line()

    def _line(self):
        elapsed = time.perf_counter() - self.t0
        sys.stderr.write(f"\r[{self.desc}] {self.done}/{self.total} runs, {self.failed} failed, {elapsed:.1f} s")
        sys.stderr.flush()

    def update(self, status):
        self.done += 1
        self.failed += status != "ok"
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(failed=self.failed, refresh=False)
        else:
            self._line()

    def close(self):
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.close()
        else:
            sys.stderr.write("\n")


# ---------------------------------------------------------------------------------------
# Executors: serial, processes, Dask
# ---------------------------------------------------------------------------------------

def _failure(task, err):
    return {"run_id": task["run_id"], "status": "failed", "error": f"{type(err).__name__}: {err}",
            "run_wall_time_s": None, "metrics": None, "config": None}


def _serial(tasks):
    for task in tasks:
        yield task, run_task(task)


# Why worker processes die before they run anything, most often.
BROKEN_POOL = ("the sweep's worker processes died before running (BrokenProcessPool). Workers start by "
               "importing the script that started the sweep: guard the sweep with "
               "`if __name__ == \"__main__\":`, or run it with jobs=1")


def _processes(tasks, jobs):
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=_worker_init)
    finished = False
    try:
        futures = {pool.submit(run_task, task): task for task in tasks}
        for future in as_completed(futures):
            task = futures[future]
            try:
                yield task, future.result()
            except BrokenProcessPool:
                yield task, _failure(task, RuntimeError(BROKEN_POOL))
            except Exception as err:  # the worker died or the task could not be sent
                yield task, _failure(task, err)
        finished = True
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:  # Ctrl-C, SIGTERM or an error here
            _stop_workers(pool)


# How long interrupted workers get to end their runs before they are terminated, s.
STOP_GRACE_S = 1.0


def _stop_workers(pool, grace=STOP_GRACE_S):
    """Stops the pool's workers: SIGINT to each (a terminal's Ctrl-C reaches them already; a
    SIGTERM or a signal sent to this process alone does not), so that a run stops within one
    check of its loop; the pool told to end; a worker still alive after `grace` seconds (a task
    already queued to it starts after its interrupted run, or it was still starting) is killed.
    The runs that finished were written by this process as they came; an interrupted run has
    no row."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for proc in procs:
        with contextlib.suppress(OSError, ValueError):
            os.kill(proc.pid, signal.SIGINT)
    pool.shutdown(wait=False, cancel_futures=True)
    deadline = time.monotonic() + grace
    while time.monotonic() < deadline and any(p.is_alive() for p in procs):
        time.sleep(0.02)
    for proc in procs:
        if proc.is_alive():
            proc.kill()
            proc.join(1.0)


def _dask(tasks, scheduler):
    try:
        from dask.distributed import Client, as_completed as dask_completed
    except ModuleNotFoundError:
        raise ImportError("sweeps on a Dask cluster (--scheduler) need dask.distributed: "
                          "pip install 'spidar-testbed[dask]'") from None

    own = not isinstance(scheduler, Client)
    if own:
        address = getattr(scheduler, "scheduler_address", scheduler)  # an address or a cluster
        client = Client(address)
    else:
        client = scheduler
    try:
        futures = {client.submit(run_task, task, pure=False): task for task in tasks}
        for future in dask_completed(list(futures)):
            task = futures[future]
            try:
                yield task, future.result()
            except Exception as err:
                yield task, _failure(task, err)
    finally:
        if own:
            client.close()


# ---------------------------------------------------------------------------------------
# The sweep
# ---------------------------------------------------------------------------------------

@dataclass
class SweepResult:
    out_dir: Path
    table: object          # pandas DataFrame of this sweep's runs, one row each
    executed: int          # runs simulated by this call
    skipped: int           # runs found "ok" in the table and not run again
    failed: int            # runs of this call that failed

    @property
    def ok(self):
        return self.failed == 0


def sweep(scenario, grid=None, random=0, ranges=None, jobs=None, scheduler=None, out_dir="sweep",
          base_overrides=None, seed=0, urdf=None, progress=True, on_result=None, mission=None):
    """Run `scenario` at every point of `grid` ({key: [values]}) and/or at `random` samples
    of `ranges` ({key: (lo, hi)}, seeded by `seed`), each run with `base_overrides` under the
    point's parameters. `jobs` processes (None: all cores; 1: in this process), or the Dask
    cluster at `scheduler` (an address such as "tcp://host:8786", a Client or a cluster).
    Writes out_dir/results.csv as runs finish and out_dir/runs/<id>/; resumes a previous
    sweep in out_dir. `on_result(row)` is called after each row is written. `mission` (phases,
    tables or a TOML file with [[phases]]) runs instead of the preset's own; its fields sweep as
    keys phases.<i>.<field>."""
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, (int, np.integer)) or jobs < 1):
        raise ValueError(f"jobs = {jobs!r} must be an int >= 1 (worker processes; None: all cores)")
    probe = cfg.resolve(scenario, overrides=base_overrides, urdf=urdf, mission=mission)  # every key checked
    scenario, base, mission, meta = probe.scenario, probe.overrides, probe.mission, probe.meta
    params = points(grid, random, ranges, seed, probe)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tasks, seen = [], set()
    robot = robot_digest(urdf)
    for p in params:
        rid = run_id(scenario, p, base, robot, mission, meta)
        if rid not in seen:
            seen.add(rid)
            tasks.append({"run_id": rid, "scenario": scenario, "params": p, "base": base,
                          "urdf": str(urdf) if urdf else None, "mission": mission, "meta": meta})
    (out / MANIFEST).write_text(json.dumps({
        "scenario": scenario, "grid": grid or {}, "random": random,
        "ranges": {k: list(v) for k, v in (ranges or {}).items()}, "seed": seed,
        "base_overrides": base, "urdf": str(urdf) if urdf else None, "robot": robot, "mission": mission,
        "run_ids": [t["run_id"] for t in tasks]}, indent=2, default=str) + "\n")

    # Resume: skip the runs already ok, forget the rows of those run again.
    table = ResultsTable(out / TABLE)
    done = {r["run_id"] for r in table.rows() if r["status"] == "ok"}
    todo = [t for t in tasks if t["run_id"] not in done]
    table.drop(t["run_id"] for t in todo)

    # Run, writing each result as it comes.
    bar = _Progress(len(tasks), len(tasks) - len(todo), progress and bool(todo))
    failed = 0
    if scheduler is not None:
        results = _dask(todo, scheduler)
    else:
        jobs = min(jobs or os.cpu_count() or 1, max(len(todo), 1))
        results = _serial(todo) if jobs == 1 else _processes(todo, jobs)
    try:
        for task, result in results:
            row = record_result(out, table, result, task["params"])
            failed += result["status"] != "ok"
            log.debug("run %s %s: %s", task["run_id"], task["params"], result["status"])
            bar.update(result["status"])
            if on_result is not None:
                on_result(row)
    finally:
        close = getattr(results, "close", None)
        if close:
            close()
        bar.close()

    frame = read_table(out / TABLE)
    frame = frame[frame["run_id"].isin(seen)].reset_index(drop=True)
    if todo and failed == len(todo) and (frame["error"].astype(str).str.contains("BrokenProcessPool")).all():
        raise RuntimeError(f"sweep {out}: every run failed: {BROKEN_POOL}")
    return SweepResult(out, frame, len(todo), len(tasks) - len(todo), failed)


def parse_grid(items):
    """{key: [values]} from ["key=v1,v2,...", ...]; values are Python literals, so vectors work:
    "gains.kf_p=[3,3,2],[4,4,3]"."""
    grid = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        if not sep or not text:
            raise ValueError(f"--grid expects key=v1,v2,..., got '{item}'")
        grid[key.strip()] = _split_values(text)
    return grid


def _split_values(text):
    try:
        values = ast.literal_eval(f"[{text}]")
        if isinstance(values, list):
            return values
    except (ValueError, SyntaxError):
        pass
    # Not all literals (enum names): split on the commas outside brackets.
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        depth += (ch in "[(") - (ch in "])")
        if ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [cfg.parse_value(p) for p in parts if p.strip()]


def parse_ranges(items):
    """{key: (lo, hi)} from ["key=lo:hi", ...]."""
    ranges = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        lo, colon, hi = text.partition(":")
        if not sep or not colon:
            raise ValueError(f"expected key=lo:hi, got '{item}'")
        lo, hi = cfg.parse_value(lo), cfg.parse_value(hi)
        try:
            lo_a, hi_a = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
            valid = np.isfinite(lo_a).all() and np.isfinite(hi_a).all() and (lo_a <= hi_a).all()
        except (TypeError, ValueError):
            valid = False
        if not valid or isinstance(lo, (bool, str)) or isinstance(hi, (bool, str)):
            raise ValueError(f"'{item}': lo and hi must be finite numbers (or vectors) with lo <= hi")
        ranges[key.strip()] = (lo, hi)
    return ranges
