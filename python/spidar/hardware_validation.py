"""The hardware profile checked against the paper: each experiment with the profile over
seeds, beside the ideal world and the paper's numbers (validation), and each effect alone on
top of the ideal world or alone removed from the profile (sensitivity).

    from spidar import hardware_validation as hv
    results = hv.collect(["aerial_transformation"], seeds=[0, 1], out="hw.json")
    print(hv.validation_table(results)); print(hv.sensitivity_tables(results))

Every run is a full-length preset. "ideal" is the preset at the profile's 40 Hz control rate
(everything else ideal; joint stops are on in every run); "+ effect" switches one effect of the
hardware profile on over it, "- effect" switches it off in the full profile. Finished runs are
kept in the results file (a rerun skips them), so an interrupted collection goes on where it
stopped. `scripts/hardware_tables.py` is the command line; the package ships the results of
its full collection as `profiles/hardware_validation.json` (`shipped_results()`).

Worlds (`collect_worlds`, `band_table`): world k is the hardware profile with every unpublished
parameter drawn from its distribution (`profiles/priors/hardware.toml`, `draw_world(k)`) and
`sim.seed` = k; each world runs the three experiments with our controller and with the
authors' (`profiles/authors.toml`), and the table gives the 10/50/90 % band over the worlds of
each axis beside the paper's number.
"""
import json
import math
import re
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from spidar import config, experiments, load_model, profiles
from spidar.presets import tomllib

SCENARIOS = ("aerial_transformation", "leg_lift", "seamless")

# Each effect: the keys that switch it off (the ideal world's values).
EFFECTS = {
    "servo model": {"sim.servo_model": False},
    "backlash": {"sim.joint_servo.backlash": 0.0},
    "pulley compliance": {"sim.joint_servo.pulley_stiffness": 0.0},
    "joint commands 10 Hz": {"sim.joint_command_rate": 0.0},
    "rotor lag": {"sim.rotor_lag": False},
    "rotor noise": {"sim.rotor_noise": False},
    "ground effect": {"sim.ground_effect": False},
    "battery sag": {"sim.battery_sag": False},
    "motion capture": {"sim.mocap_rate": 0.0, "sim.mocap_noise": False},
    "gyro": {"sim.imu_gyro": False},
    "downwash": {"sim.downwash": False},
    "body drag": {"sim.body_drag_area": 0.0},
    "foot compliance": {"sim.contact_stiffness": 0.0, "sim.contact_damping": 0.0},
}
# Sub-effects of the servo model cannot be switched on without it.
ONLY_REMOVED = ("backlash", "pulley compliance")


def _numbers(name, m):
    if name == "aerial_transformation":
        return {"rms_position_mm": [1e3 * v for v in m["rms_position_error_m"]],
                "rms_rotation_deg": m["rms_rotation_error_deg"]}
    if name == "leg_lift":
        return {"final_position_mm": 1e3 * m["final_position_error_m"],
                "final_rotation_deg": m["final_rotation_error_deg"],
                "max_joint_torque_leg_up_nm": m["max_abs_joint_torque_leg_up_nm"],
                "touchdown_ok": m["touchdown_ok"]}
    out = {"drift_mm": [1e3 * v for v in m["drift_m"]], "drift_yaw_deg": m["drift_yaw_deg"],
           "cycles": m["gait_cycles_completed"], "fell": m["fell"]}
    if "flight_rms_position_error_m" in m:
        out["flight_rms_position_mm"] = [1e3 * v for v in m["flight_rms_position_error_m"]]
    return out


def metrics(name, m):
    """The validation's numbers of one run; with the estimator on, also "seen": the same
    numbers from the base the robot read (what the paper plots)."""
    out = _numbers(name, m)
    if "seen" in m:  # the kind's numbers again; the run's own (fell, cycles) are the truth's
        out["seen"] = _numbers(name, {**m, **m["seen"]})
    return out


def run(name, overrides):
    r = experiments.run(name, **overrides)
    return metrics(name, r.metrics)


def _collect(scenarios, runs, out, jobs):
    """Runs each scenario with each (label, overrides) of `runs` that `out` (a JSON file, or
    None: nothing kept) does not hold yet into results[scenario][label], saving the file after
    each run, and returns {scenario: {label: metrics}}."""
    out = Path(out) if out is not None else None
    results = json.loads(out.read_text()) if out is not None and out.exists() else {}
    todo = [(name, label, overrides) for name in scenarios
            for label, overrides in runs if _missing(results.setdefault(name, {}), label)]

    def save():
        if out is not None:
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_text(json.dumps(results, indent=1))

    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(run, name, overrides): (name, label) for name, label, overrides in todo}
        for future in as_completed(futures):
            name, label = futures[future]
            try:
                results[name][label] = future.result()
            except Exception as err:  # kept, named; the other runs go on (a rerun tries it again)
                results[name][label] = {"error": f"{type(err).__name__}: {err}"}
            save()
    return results


def collect(scenarios=SCENARIOS, seeds=(0, 1, 2, 3, 4), out=None, jobs=1, effects=True):
    """Runs what `out` (a JSON file, or None: nothing kept) does not hold yet and returns
    {scenario: {run label: metrics}}. effects=False runs only "ideal" and the seeds."""
    hardware = profiles.load_profile("hardware")
    ideal = {"control_rate": hardware["control_rate"]}
    runs = [("ideal", ideal), *((f"hardware seed {s}", {**hardware, "sim.seed": s}) for s in seeds)]
    for effect, off in EFFECTS.items() if effects else ():
        if effect not in ONLY_REMOVED:
            on = {k: hardware[k] for k in off}
            runs.append((f"+ {effect}", {**ideal, **on}))
        runs.append((f"- {effect}", {**hardware, **off}))
    return _collect(scenarios, runs, out, jobs)


def _missing(res, label):
    """A run to do: not in the results yet, or kept as an error."""
    return label not in res or "error" in res[label]


# ---- Worlds: the unpublished parameters drawn from their priors ----
PRIOR_SHAPES = ("uniform", "loguniform")


def priors_path(name="hardware"):
    """The distributions file of a shipped profile (profiles/priors/NAME.toml)."""
    path = profiles.PROFILE_DIR / "priors" / f"{name}.toml"
    if not path.is_file():
        raise ValueError(f"profile '{name}' has no priors ({path.name} not in {path.parent})")
    return path


def load_priors(name_or_path="hardware"):
    """{setting: {"range": (low, high), "shape": str, "reason": str}} of a priors file (a shipped
    profile's name or a TOML path); every key a known setting, every range inside its declared
    range, every entry with a reason."""
    import math

    from . import config
    path = Path(name_or_path) if str(name_or_path).endswith(".toml") else priors_path(name_or_path)
    try:
        table = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as err:
        raise ValueError(f"{path}: {err}") from None
    known = set(config.known_keys())
    model = load_model()
    out = {}
    for key, entry in table.items():
        where = f"{path}: [\"{key}\"]"
        if key not in known:
            raise ValueError(f"{where}: not a setting")
        if not isinstance(entry, dict) or set(entry) != {"range", "shape", "reason"}:
            raise ValueError(f"{where}: needs exactly range, shape and reason, has {sorted(entry) if isinstance(entry, dict) else entry!r}")
        lo_hi = entry["range"]
        if (not isinstance(lo_hi, list) or len(lo_hi) != 2 or
                not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in lo_hi)
                or lo_hi[0] > lo_hi[1]):
            raise ValueError(f"{where}: range must be [low, high], finite, low <= high, not {lo_hi!r}")
        if entry["shape"] not in PRIOR_SHAPES:
            raise ValueError(f"{where}: shape {entry['shape']!r} is not one of {', '.join(PRIOR_SHAPES)}")
        if entry["shape"] == "loguniform" and lo_hi[0] <= 0:
            raise ValueError(f"{where}: a log-uniform range must be positive, not {lo_hi!r}")
        if not isinstance(entry["reason"], str) or not entry["reason"].strip():
            raise ValueError(f"{where}: the reason is empty")
        for bound in lo_hi:  # both ends must be values the run accepts (the C++ declared range)
            try:
                config.resolve("hover", overrides={key: float(bound)}).build().validate(model)
            except Exception as err:  # ValueError (type) or ModelError (range), both named
                raise ValueError(f"{where}: range end {bound}: {err}") from None
        out[key] = {"range": (float(lo_hi[0]), float(lo_hi[1])), "shape": entry["shape"],
                    "reason": " ".join(entry["reason"].split())}
    return out



CONTROLLERS = ("ours", "authors")
WORLD_STREAM = 0x5D1DA2  # the draws' own random stream, apart from the simulation's


def draw_world(world, priors=None):
    """The overrides of world `world` (an int >= 0): each unpublished parameter of the hardware
    profile drawn from its prior, the same for the same world, and sim.seed = world."""
    priors = load_priors("hardware") if priors is None else priors
    rng = np.random.default_rng([WORLD_STREAM, int(world)])
    out = {}
    for key in sorted(priors):  # a fixed order: the draws do not depend on the file's
        lo, hi = priors[key]["range"]
        u = rng.random()
        if priors[key]["shape"] == "loguniform":
            out[key] = float(np.exp(np.log(lo) + u * (np.log(hi) - np.log(lo))))
        else:
            out[key] = float(lo + u * (hi - lo))
    out["sim.seed"] = int(world)
    return out


# The robot's controller reads its base from an estimator fusing the motion capture with the
# IMU, as the real one does (the paper's figures plot that estimate): on in every world.
ROBOT_ESTIMATOR = {"estimator.enabled": True}


def world_overrides(world, controller="ours", priors=None, estimator=True):
    """The settings of one world run by one controller ("ours" or "authors"), the controller
    reading the base estimate (estimator=True) or the raw motion capture and gyro."""
    if controller not in CONTROLLERS:
        raise ValueError(f"controller {controller!r} is not one of {', '.join(CONTROLLERS)}")
    over = {**profiles.load_profile("hardware"), **draw_world(world, priors)}
    if controller == "authors":
        over.update(profiles.load_profile("authors"))
    if estimator:
        over.update(ROBOT_ESTIMATOR)
    return over


def collect_worlds(scenarios=SCENARIOS, worlds=range(20), controllers=CONTROLLERS, out=None, jobs=1):
    """Every scenario in every world with every controller (labels "ours world 3"), plus "ideal";
    runs only what `out` does not hold yet. Returns {scenario: {label: metrics}}."""
    priors = load_priors("hardware")
    ideal = {"control_rate": profiles.load_profile("hardware")["control_rate"]}
    runs = [("ideal", ideal)] + [(f"{c} world {w}", world_overrides(w, c, priors)) for c in controllers for w in worlds]
    return _collect(scenarios, runs, out, jobs)


# Each effect of a world and the keys that take it out (the ideal world's values): the
# profile's effects and those whose magnitude only the priors give.
WORLD_EFFECTS = {
    **EFFECTS,
    "gimbal offsets": {"sim.gimbal_offset_std": 0.0},
    "inlet blockage": {"sim.inlet_blockage": 0.0},
    "thrust spread": {"sim.thrust_spread_std": 0.0},
    "model error": {"sim.mass_error_std": 0.0, "sim.com_error_std": 0.0},
    "motion-capture latency": {"sim.mocap_latency": 0.0},
    "joint-command latency": {"sim.joint_command_latency": 0.0},
    "estimator": {"estimator.enabled": False},
}


def collect_sensitivity(scenarios=SCENARIOS, worlds=(0, 1, 2), controller="authors", out=None, jobs=1):
    """Each world of `worlds` whole ("authors world 3", as collect_worlds labels it: a worlds
    results file can be passed as `out` and its runs are reused) and with each effect of
    WORLD_EFFECTS taken out ("authors world 3 - inlet blockage"). Returns {scenario: {label:
    metrics}}; sensitivity_rows reads it."""
    priors = load_priors("hardware")
    runs = []
    for w in worlds:
        full = world_overrides(w, controller, priors)
        runs.append((f"{controller} world {w}", full))
        runs += [(f"{controller} world {w} - {effect}", {**full, **off}) for effect, off in WORLD_EFFECTS.items()]
    return _collect(scenarios, runs, out, jobs)


def sensitivity_rows(results, controller="authors", seen=False):
    """Per effect of WORLD_EFFECTS and axis: what the effect adds to the world's error on that
    axis, in units of the paper's number, (|axis of the whole world| - |axis without the
    effect|) / paper, the median over the worlds that ran both (negative: taking it out makes
    the error larger; seen: from the robot's estimate, or from the truth where one of the two
    ran without the estimator). Against the paper rather than the world's own error, so that an
    axis the world gets almost right does not blow a small change up. {effect: {axis title:
    value or None}}."""
    rows = {}
    for effect in WORLD_EFFECTS:
        row = {}
        for scenario, metric, index, title in AXES:
            res = results.get(scenario, {})
            shares = []
            for label, m in res.items():
                w = world_of(label, controller)
                without = res.get(f"{label} - {effect}") if w is not None else None
                if without is None:
                    continue
                # a world without the estimator saw nothing of its own: both from the truth then
                both = seen and "seen" in m and "seen" in without
                full, cut = axis_value(m, metric, index, both), axis_value(without, metric, index, both)
                if full is not None and cut is not None:
                    shares.append((full - cut) / paper_value(scenario, metric, index))
            row[title] = float(np.median(shares)) if shares else None
        rows[effect] = row
    return rows


def sensitivity_table(results, controller="authors", seen=False):
    """Markdown of sensitivity_rows: an effect per row, an axis per column, each cell the
    effect's part of the error as a percentage of the paper's number."""
    rows = sensitivity_rows(results, controller, seen)
    titles = [title for _, _, _, title in AXES]
    head = "| effect taken out | " + " | ".join(f"{SHORT[s]}: {t}" for s, _, _, t in AXES) + " |"
    lines = [head, "|---|" + "---|" * len(titles)]
    for effect, row in rows.items():
        cells = ["" if row[t] is None else f"{row[t]:+.0%}" for t in titles]
        lines.append(f"| {effect} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


# The twelve axes of the paper's three experiments: (scenario, metric, index or None, name).
AXES = [("aerial_transformation", "rms_position_mm", i, f"RMS position {a} [mm]") for i, a in enumerate("xyz")] + \
       [("aerial_transformation", "rms_rotation_deg", i, f"RMS rotation {a} [deg]")
        for i, a in enumerate(("roll", "pitch", "yaw"))] + \
       [("leg_lift", "final_position_mm", None, "final position [mm]"),
        ("leg_lift", "final_rotation_deg", None, "final rotation [deg]"),
        ("seamless", "drift_mm", 0, "drift x [mm]"), ("seamless", "drift_mm", 1, "drift y [mm]"),
        ("seamless", "drift_yaw_deg", None, "yaw drift [deg]"), ("seamless", "cycles", None, "cycles")]
SHORT = {"aerial_transformation": "AT", "leg_lift": "leg lift", "seamless": "walk"}
PAPER_CYCLES = 5  # paper Sec. V-C: five gait cycles, then the takeoff
CALIBRATION = ("aerial_transformation",)  # the only experiment a calibration may look at
MAX_WIDTH = 4.0  # a band wider than this (90th / 10th percentile) does not count as covering


def paper_value(scenario, metric, index):
    if metric == "cycles":
        return float(PAPER_CYCLES)
    ref = PAPER[scenario][metric]
    return float(ref[index] if index is not None else ref)


def world_of(label, controller):
    """The world number of a run label "CONTROLLER world N" (None for any other label)."""
    m = re.fullmatch(rf"{re.escape(controller)} world (\d+)", label)
    return int(m.group(1)) if m else None


def axis_value(m, metric, index, seen=False):
    """The magnitude of one axis in a run's numbers (seen: as the robot measured it), or None
    where the run has none (it failed, or ran without the estimator)."""
    if seen:
        m = m.get("seen")
    if m is None or "error" in m:
        return None
    return abs(float(m[metric] if index is None else m[metric][index]))


def bands(results, controller, worlds=None, seen=False):
    """Per axis: the paper's number and the 10/50/90 % percentiles over the worlds of a
    controller (magnitudes; seen: as the robot measured them), the band's width p90 / p10,
    whether the paper lies inside the band, and the median over the paper. Axes no world ran
    are left out."""
    rows = []
    for scenario, metric, index, title in AXES:
        res = results.get(scenario, {})
        vals = [axis_value(m, metric, index, seen) for label, m in res.items()
                if (w := world_of(label, controller)) is not None and (worlds is None or w in worlds)]
        vals = np.array([v for v in vals if v is not None])
        if not len(vals):
            continue
        p10, p50, p90 = np.percentile(vals, [10, 50, 90])
        paper = paper_value(scenario, metric, index)
        width = p90 / p10 if p10 > 0 else float("inf")
        rows.append({"scenario": scenario, "axis": title, "paper": paper, "worlds": len(vals),
                     "p10": float(p10), "p50": float(p50), "p90": float(p90), "width": float(width),
                     "inside": bool(p10 <= paper <= p90), "median_ratio": float(p50 / paper),
                     "held_out": scenario not in CALIBRATION})
    return rows


def band_table(results, controllers=CONTROLLERS, worlds=None, seen=False):
    """Markdown: per axis the paper's number and, for each controller, the 10-50-90 % band over
    the worlds, its width (90th / 10th) and the median over the paper; then per controller how
    many axes have the paper inside a band no wider than MAX_WIDTH, and a median within 0.5-2x,
    the held-out experiments (leg lift, seamless) apart from the aerial transformation."""
    worlds = worlds or {}
    per = {c: bands(results, c, worlds.get(c), seen) for c in controllers}
    per = {c: rows for c, rows in per.items() if rows}
    if not per:
        return "(no world runs)"
    head = "| experiment | axis | paper | " + " | ".join(
        f"{c}: 10-50-90 % | {c}: width | {c}: median / paper" for c in per) + " |"
    lines = [head, "|---|---|---|" + "---|---|---|" * len(per)]
    first = next(iter(per.values()))
    for i, row in enumerate(first):
        cells = []
        for c, rows in per.items():
            r = rows[i]
            mark = " (paper inside)" if r["inside"] else ""
            cells.append(f"{r['p10']:.3g} - {r['p50']:.3g} - {r['p90']:.3g}{mark} | {r['width']:.2f} | "
                         f"{r['median_ratio']:.2f}")
        held = " (held out)" if row["held_out"] else ""
        lines.append(f"| {row['scenario']}{held} | {row['axis']} | {row['paper']:g} | " + " | ".join(cells) + " |")
    lines.append("")
    for c, rows in per.items():
        for label, subset in (("all", rows), ("held out", [r for r in rows if r["held_out"]]),
                              ("aerial transformation", [r for r in rows if not r["held_out"]])):
            covered = sum(r["inside"] and r["width"] <= MAX_WIDTH for r in subset)
            near = sum(0.5 <= r["median_ratio"] <= 2.0 for r in subset)
            lines.append(f"- {c}, {label} ({len(subset)} axes, {subset[0]['worlds'] if subset else 0} worlds): "
                         f"paper inside a band no wider than {MAX_WIDTH:g}x on {covered}, median within 0.5-2x on {near}")
    return "\n".join(lines)


def fmt(v, digits):
    if isinstance(v, list):
        return "[" + ", ".join(f"{x:.{digits}f}" for x in v) + "]"
    if isinstance(v, bool):
        return str(v)
    return f"{v:.{digits}f}"


# The paper's numbers (Sec. V: aerial transformation Fig. 7, leg lift Fig. 9, seamless Fig. 11).
PAPER = {
    "aerial_transformation": {"rms_position_mm": [14.0, 23.0, 38.0], "rms_rotation_deg": [0.81, 0.69, 0.92]},
    "leg_lift": {"final_position_mm": 10.0, "final_rotation_deg": 0.5},
    "seamless": {"drift_mm": [180.0, 100.0], "drift_yaw_deg": 9.0},
}
COLUMNS = {
    "aerial_transformation": [("rms_position_mm", "RMS position [mm]", 1), ("rms_rotation_deg", "RMS rotation [deg]", 2)],
    "leg_lift": [("final_position_mm", "final position [mm]", 1), ("final_rotation_deg", "final rotation [deg]", 2),
                 ("max_joint_torque_leg_up_nm", "max torque, leg up [N m]", 2)],
    "seamless": [("drift_mm", "drift x, y [mm]", 0), ("drift_yaw_deg", "yaw drift [deg]", 2), ("cycles", "cycles", 0)],
}


def size(v):
    """One number per metric: the norm of a vector, the magnitude of a scalar."""
    return float(np.linalg.norm(np.atleast_1d(np.asarray(v, dtype=float))))


def sensitivity_tables(results):
    """Markdown, per scenario: every run, and for each removed effect its share of the
    hardware error, 1 - |error without it| / |error of the full profile| (seed 0; negative:
    removing it makes the error larger), for the first two columns."""
    lines = []
    for name, res in results.items():
        cols = COLUMNS[name]
        hw = res.get("hardware seed 0")
        lines += [f"\n{name}\n", "| run | " + " | ".join(c[1] for c in cols) + " | share of the error |",
                  "|---|" + "---|" * (len(cols) + 1)]
        for label, m in res.items():
            share = ""
            if label.startswith("- ") and hw:
                share = ", ".join(f"{1.0 - size(m[k]) / size(hw[k]):+.0%}" for k, _, _ in cols[:2] if size(hw[k]) > 0)
            lines.append(f"| {label} | " + " | ".join(fmt(m[k], d) for k, _, d in cols) + f" | {share} |")
    return "\n".join(lines)


def validation_table(results):
    """Markdown: the hardware profile over its seeds beside the paper, min-max per axis and
    the ratio of the seeds' mean magnitude to the paper's number."""
    lines = ["| experiment | metric | paper | ideal, 40 Hz | hardware profile (min-max over seeds) | hardware / paper |",
             "|---|---|---|---|---|---|"]
    for name, paper in PAPER.items():
        res = results.get(name, {})
        seeds = [m for label, m in res.items() if label.startswith("hardware seed")]
        if not seeds:
            continue
        titles = {k: (t, d) for k, t, d in COLUMNS[name]}
        for key, ref in paper.items():
            title, digits = titles[key]
            values = np.array([np.atleast_1d(m[key]) for m in seeds], dtype=float)
            lo, hi, mean = values.min(axis=0), values.max(axis=0), np.abs(values).mean(axis=0)
            span = "[" + ", ".join(f"{a:.{digits}f} to {b:.{digits}f}" for a, b in zip(lo, hi)) + "]"
            ratio = "[" + ", ".join(f"{m / r:.2f}" for m, r in zip(mean, np.atleast_1d(ref))) + "]"
            lines.append(f"| {name} ({len(seeds)} seeds) | {title} | {ref} | {fmt(res['ideal'][key], digits)} | "
                         f"{span} | {ratio} |")
    return "\n".join(lines)


def shipped_results():
    """The full collection shipped with the package (what the README's tables show)."""
    return json.loads((profiles.PROFILE_DIR / "hardware_validation.json").read_text())


def calibration_distance(results, controller, world, seen=False):
    """How far world `world`'s aerial transformation is from the paper's: the mean over its six
    axes of log(simulated / paper)^2 (inf for a run that failed). Nothing of the leg lift or the
    walk enters."""
    m = results["aerial_transformation"][f"{controller} world {world}"]
    vals = [(axis_value(m, metric, i, seen), paper_value(scenario, metric, i))
            for scenario, metric, i, _ in AXES if scenario == "aerial_transformation"]
    if any(v is None for v, _ in vals):
        return float("inf")
    return float(np.mean([np.log(max(v, 1e-12) / paper) ** 2 for v, paper in vals]))


def calibrate(results, controller, keep=0.25, seen=False):
    """Rejection calibration on the aerial transformation alone: the worlds (numbers) whose
    calibration_distance is among the `keep` share closest to the paper. Their leg lift and
    walk are then held-out predictions."""
    worlds = sorted(w for k in results["aerial_transformation"] if (w := world_of(k, controller)) is not None)
    ranked = sorted(worlds, key=lambda w: calibration_distance(results, controller, w, seen))
    return set(ranked[:max(1, int(round(keep * len(worlds))))])


def shipped_worlds():
    """The 20 worlds of both controllers shipped with the package (the README's band table)."""
    return json.loads((profiles.PROFILE_DIR / "hardware_worlds.json").read_text())
