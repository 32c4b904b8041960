"""Gain tuning: minimise a run's metric over settings with one of NLopt's derivative-free
optimisers (BOBYQA, COBYLA, Nelder-Mead), each evaluation a full simulation.

    from spidar.tune import tune
    res = tune("aerial_transformation", {"gains.kt_p.2": (3.0, 40.0)},
               metric="rms_rotation_error_deg.2", max_evals=20, out_dir="tune/kt_z",
               base_overrides={"duration": 6.0})
    res.best_params, res.best_value

The history is written like a sweep's (out_dir/results.csv, out_dir/runs/<id>/) with the
columns eval, metric and objective added; out_dir/best.json names the best run. Running the
same tuning again re-uses the runs already in out_dir instead of simulating them again.
"""
import json
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import config as cfg
from . import sweep as sw

log = logging.getLogger(__name__)

ALGORITHMS = {"bobyqa": "LN_BOBYQA", "cobyla": "LN_COBYLA", "neldermead": "LN_NELDERMEAD"}
REDUCTIONS = {"max": np.max, "min": np.min, "mean": np.mean, "sum": np.sum,
              "norm": np.linalg.norm, "absmax": lambda v: np.max(np.abs(v))}


def _nlopt():
    try:
        import nlopt
    except ImportError:
        raise ImportError("spidar tune needs NLopt's Python package: pip install 'spidar-testbed[tune]' "
                          "(or pip install nlopt)") from None
    return nlopt


def metric_value(metrics, name):
    """The number `name` names in a run's metrics: a scalar metric ("drift_yaw_deg"), one
    element of a list metric ("rms_position_error_m.2") or a reduction of it
    ("rms_position_error_m.max"; also min, mean, sum, norm, absmax). Bools count as 0/1."""
    def known():
        names = [k for k, v in metrics.items() if isinstance(v, (bool, int, float, list)) and k not in sw.SKIP_METRICS]
        return ", ".join(sorted(names))

    if name in metrics and not isinstance(metrics[name], (list, dict)):
        return float(metrics[name])
    if name.startswith("phases."):  # a phase's metric: phases.<i>.<name>[.<k>]
        flat = sw.scalar_metrics(metrics)
        if name in flat and flat[name] is not None:
            return float(flat[name])
    head, _, tail = name.rpartition(".")
    values = metrics.get(head)
    if isinstance(values, list):
        if tail.isdigit() and int(tail) < len(values):
            return float(values[int(tail)])
        if tail in REDUCTIONS:
            return float(REDUCTIONS[tail](np.asarray(values, dtype=float)))
        raise ValueError(f"metric '{name}': '{head}' has {len(values)} elements; use {head}.0 .. "
                         f"{head}.{len(values) - 1} or {head}.{{{','.join(REDUCTIONS)}}}")
    if isinstance(metrics.get(name), list):
        raise ValueError(f"metric '{name}' is a list; name an element ({name}.0) or a reduction ({name}.max)")
    raise ValueError(f"unknown metric '{name}'; this run has: {known()}")


@dataclass
class TuneResult:
    best_params: dict
    best_value: float
    evaluations: int       # objective evaluations (simulated or re-used from out_dir)
    simulated: int         # of which simulated by this call
    history: object        # pandas DataFrame, one row per evaluated run
    out_dir: Path
    message: str           # why the optimiser stopped


def tune(scenario, params, metric, algorithm="bobyqa", max_evals=30, out_dir="tune",
         base_overrides=None, x0=None, maximize=False, initial_step=0.25, xtol=1e-3, urdf=None,
         failure_value=None, progress=True, mission=None):
    """Minimise (or maximise) `metric` of `scenario` over `params` ({key: (lo, hi)}, float or
    int settings, component keys such as "gains.kf_p.2" allowed), starting from `x0` ({key:
    value}; default: the scenario's current values, clipped into the bounds). The optimiser
    works on the bounds scaled to [0, 1]; `initial_step` and `xtol` are in that scale. A
    failed run (the simulation diverged, a setting refused) scores `failure_value` (default:
    ten times the worst value seen, or 1e6). `mission` runs instead of the preset's own (as in
    sweep). Returns a TuneResult."""
    nlopt = _nlopt()
    if algorithm.lower() not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algorithm!r}; one of {', '.join(ALGORITHMS)}")
    if not params:
        raise ValueError("tune needs at least one parameter: {key: (lo, hi)}")
    probe = cfg.resolve(scenario, overrides=base_overrides, urdf=urdf, mission=mission)  # every key checked
    scenario, base, mission, meta = probe.scenario, probe.overrides, probe.mission, probe.meta
    robot = sw.robot_digest(urdf)
    keys = list(params)
    lo = np.array([float(params[k][0]) for k in keys])
    hi = np.array([float(params[k][1]) for k in keys])
    kinds = [probe.value(k) for k in keys]
    for key, kind, a, b in zip(keys, kinds, lo, hi):
        if isinstance(kind, (bool, str, list)):
            raise ValueError(f"parameter '{key}': tuning needs a float or int setting "
                             f"(for a vector, name a component such as {key}.2)")
        if not (np.isfinite(a) and np.isfinite(b) and a < b):
            raise ValueError(f"parameter '{key}': bounds ({a}, {b}) need lo < hi")

    # Start: the given x0, else the run's own values.
    start = [float(x0[key]) if x0 and key in x0 else float(probe.value(key)) for key in keys]
    u0 = np.clip((np.array(start) - lo) / (hi - lo), 0.0, 1.0)

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    table = sw.ResultsTable(out / sw.TABLE)
    previous = {r["run_id"] for r in table.rows() if r["status"] == "ok"}
    state = {"evals": 0, "simulated": 0, "best": None, "best_params": None, "best_id": None}
    scores, seen = [], {}   # scores of the ok runs (as minimised); run id -> score this call
    sign = -1.0 if maximize else 1.0
    bar = sw._Progress(int(max_evals), 0, progress, desc="tune")

    def to_params(u):
        values = lo + np.clip(u, 0.0, 1.0) * (hi - lo)
        # 12 significant digits: the start point comes back as given (900, not 899.9999999999999)
        return {k: (int(round(v)) if isinstance(kind, int) else float(f"{v:.12g}"))
                for k, kind, v in zip(keys, kinds, values)}

    def penalty():
        if failure_value is not None:
            return float(failure_value)
        return max(scores) + 10.0 * abs(max(scores)) + 1.0 if scores else 1e6

    def evaluate(p, rid):
        """(status, value) of one point: from out_dir when an earlier call ran it, else simulated
        and recorded."""
        metrics_file = out / "runs" / rid / "metrics.json"
        if rid in previous and metrics_file.is_file():
            return "ok", metric_value(json.loads(metrics_file.read_text()), metric)
        task = {"run_id": rid, "scenario": scenario, "params": p, "base": base, "urdf": str(urdf) if urdf else None,
                "mission": mission, "meta": meta}
        result = sw.run_task(task)
        state["simulated"] += 1
        value = metric_value(result["metrics"], metric) if result["status"] == "ok" else None
        if value is not None and not np.isfinite(value):
            result.update(status="failed", error=f"metric {metric} is {value}")
        sw.record_result(out, table, result, p, {"eval": state["evals"], "metric": metric, "objective": value})
        return result["status"], value

    def objective(u, grad):
        p = cfg.normalize(to_params(np.asarray(u)), probe.parameters())
        rid = sw.run_id(scenario, p, base, robot, mission, meta)
        state["evals"] += 1
        if rid not in seen:
            status, value = evaluate(p, rid)
            log.debug("evaluation %d %s: %s %s", state["evals"], p, status, value)
            if status == "ok":
                scores.append(sign * value)
                if state["best"] is None or sign * value < sign * state["best"]:
                    state.update(best=value, best_params=p, best_id=rid)
                seen[rid] = sign * value
            else:
                seen[rid] = None
            bar.update(status)
        score = seen[rid]
        return float(penalty() if score is None else score)

    # Optimise in the unit box.
    opt = nlopt.opt(getattr(nlopt, ALGORITHMS[algorithm.lower()]), len(keys))
    opt.set_lower_bounds(np.zeros(len(keys)))
    opt.set_upper_bounds(np.ones(len(keys)))
    opt.set_min_objective(objective)
    opt.set_maxeval(int(max_evals))
    opt.set_xtol_abs(float(xtol))
    opt.set_initial_step(float(initial_step))
    try:
        opt.optimize(u0)
        message = {nlopt.SUCCESS: "success", nlopt.STOPVAL_REACHED: "stopval reached",
                   nlopt.FTOL_REACHED: "ftol reached", nlopt.XTOL_REACHED: "xtol reached",
                   nlopt.MAXEVAL_REACHED: "max_evals reached"}.get(opt.last_optimize_result(), "stopped")
    except (nlopt.RoundoffLimited, RuntimeError) as err:  # keep the best point found so far
        message = f"stopped early: {type(err).__name__}: {err}"
    finally:
        bar.close()
    if state["best"] is None:
        raise RuntimeError(f"tune: no evaluation succeeded; see {out / sw.TABLE}")

    (out / "best.json").write_text(json.dumps({
        "scenario": scenario, "metric": metric, "maximize": maximize, "algorithm": algorithm,
        "best_value": state["best"], "best_params": state["best_params"], "run_id": state["best_id"],
        "config": str(Path("runs") / state["best_id"] / cfg.CONFIG_FILE),
        "evaluations": state["evals"], "message": message, "base_overrides": base,
        "bounds": {k: [float(a), float(b)] for k, a, b in zip(keys, lo, hi)}}, indent=2) + "\n")
    return TuneResult(state["best_params"], state["best"], state["evals"], state["simulated"],
                      sw.read_table(out), out, message)
