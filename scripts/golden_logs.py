"""Golden logs: the five presets, the example mission and the hardware profile, run at full
length, kept as per-signal SHA-256 digests (tests/fixtures/golden_logs.json), so that a change
that must not move a single bit (a refactoring, an effect that is off) can be checked against
the commit the digests were recorded at, signal by signal.

    python scripts/golden_logs.py record              # write the digests (full length)
    python scripts/golden_logs.py check               # every case at full length
    python scripts/golden_logs.py check --prefix 20   # the first 20 s of each case (the tests')
    python scripts/golden_logs.py check --cases hover walk --save-npz DIR
    python scripts/golden_logs.py amend --why "..."   # new records, metrics or signals; same old signals

`amend` is for a change that means to move what a run reports about itself (its phase records,
its metrics) or to log a new signal, but not one bit of the signals recorded: it runs every
case, refuses if any recorded signal differs, and otherwise keeps the new records, metrics and
the digests of the new signals, noting why in the fixture's "_history".

`record` also keeps, per case, the digests of the rows of its first PREFIX_TIMES seconds, which
`check --prefix` compares (a run cut short by `duration` is the prefix of the full run: the
limit only stops the loop). The metrics (timing left out) are kept in full and compared too.
"""
import argparse
import hashlib
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FIXTURE = ROOT / "tests" / "fixtures" / "golden_logs.json"
PREFIX_TIMES = (20.0,)
TIMING = ("wall_time_s", "real_time_factor", "allocation_time_fraction", "allocation_time_s")

# name: (preset, extra settings, mission file or None, hardware profile)
CASES = {
    "hover": ("hover", {}, None, False),
    "aerial_transformation": ("aerial_transformation", {}, None, False),
    "leg_lift": ("leg_lift", {}, None, False),
    "walk": ("walk", {}, None, False),
    "seamless": ("seamless", {}, None, False),
    "mission_walk_fly_land_walk": (None, {}, "examples/walk_fly_land_walk.toml", False),
    "hardware_aerial_transformation": ("aerial_transformation", {}, None, True),
    "hardware_leg_lift": ("leg_lift", {}, None, True),
    "hardware_seamless": ("seamless", {}, None, True),
}


def run_case(name, duration=None):
    """The RunResult of case `name` (cut at `duration` seconds if given)."""
    from spidar import experiments, profiles

    preset, extra, mission, hardware = CASES[name]
    overrides = dict(profiles.load_profile("hardware")) if hardware else {}
    overrides.update(extra)
    if duration is not None:
        overrides["duration"] = float(duration)
    if mission is not None:
        return experiments.run(mission=str(ROOT / mission), **overrides)
    return experiments.run(preset, **overrides)


def signals(log):
    """The per-row signals of a log: every array whose first axis is the rows."""
    n = len(log["time"])
    out = {}
    for key, value in log.items():
        if key in TIMING or key in ("phases", "phase_names", "joint_names"):
            continue
        a = np.asarray(value)
        if a.ndim >= 1 and a.shape[0] == n:
            out[key] = a
    return out


def digest(a):
    a = np.ascontiguousarray(a)
    h = hashlib.sha256()
    h.update(f"{a.dtype.str}{a.shape}".encode())
    h.update(a.tobytes())
    return h.hexdigest()


def per_run(log):
    """What a log holds besides its rows: the per-run values and the phase records."""
    return {"takeoff_time": float(log["takeoff_time"]), "touchdown_time": float(log["touchdown_time"]),
            "phases": json.loads(json.dumps(log["phases"]))}


def plain_metrics(m):
    def clean(v):
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items() if k not in TIMING}
        if isinstance(v, list):
            return [clean(x) for x in v]
        return v
    return json.loads(json.dumps(clean(m)))


def same_metrics(a, b, rel=1e-12):
    """The metrics equal: structure, strings, integers and booleans exactly, floats to `rel`.
    The signals are the core's output, compared bit for bit; the metrics are reduced from them
    in Python, where NumPy's own routines (a norm, a mean) may round the last bit differently
    from one NumPy release to the next."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same_metrics(a[k], b[k], rel) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(same_metrics(x, y, rel) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return a == b or math.isclose(a, b, rel_tol=rel, abs_tol=0.0)
    return type(a) is type(b) and a == b


def record_case(name, npz_dir=None):
    t0 = time.perf_counter()
    r = run_case(name)
    sig = signals(r.log)
    entry = {"rows": len(r.log["time"]), "signals": {k: digest(v) for k, v in sig.items()},
             "per_run": per_run(r.log), "metrics": plain_metrics(r.metrics), "prefix": {}}
    t = np.asarray(r.log["time"])
    for seconds in PREFIX_TIMES:
        k = int(np.searchsorted(t, seconds - 1e-9))
        entry["prefix"][str(seconds)] = {"rows": k, "signals": {s: digest(v[:k]) for s, v in sig.items()}}
    if npz_dir:
        Path(npz_dir).mkdir(parents=True, exist_ok=True)
        np.savez_compressed(Path(npz_dir) / f"{name}.npz", **sig)
    print(f"{name}: {entry['rows']} rows, {len(sig)} signals ({time.perf_counter() - t0:.1f} s)", flush=True)
    return entry


def check_case(name, golden, prefix=None, npz_dir=None):
    """The list of differences of case `name` against its golden entry (empty: bit-identical)."""
    t0 = time.perf_counter()
    ref = golden[name] if prefix is None else golden[name]["prefix"][str(float(prefix))]
    r = run_case(name, None if prefix is None else prefix)
    sig = signals(r.log)
    if npz_dir:
        Path(npz_dir).mkdir(parents=True, exist_ok=True)
        np.savez_compressed(Path(npz_dir) / f"{name}.npz", **sig)
    rows = len(r.log["time"])
    k = ref["rows"]
    problems = []
    if prefix is None and rows != k:
        problems.append(f"rows {rows} != {k}")
    if rows < k:
        problems.append(f"only {rows} rows, {k} expected")
    for s, want in ref["signals"].items():
        if s not in sig:
            problems.append(f"signal {s} missing")
        elif digest(sig[s][:k]) != want:
            problems.append(f"signal {s} differs")
    extra = sorted(set(sig) - set(ref["signals"]))
    if extra:
        problems.append(f"new signals {extra} (not in the golden log)")
    if prefix is None:
        if per_run(r.log) != golden[name]["per_run"]:
            problems.append("per-run values or phase records differ")
        if not same_metrics(plain_metrics(r.metrics), golden[name]["metrics"]):
            problems.append("metrics differ")
    state = "identical" if not problems else "DIFFERENT: " + "; ".join(problems)
    span = "full length" if prefix is None else f"first {prefix:g} s"
    print(f"{name} ({span}, {k} rows, {time.perf_counter() - t0:.1f} s): {state}", flush=True)
    return problems


def amend_case(name, golden):
    """Case `name`'s new per-run values, metrics and the digests of signals added since it was
    recorded, if every recorded signal is as recorded; else None."""
    r = run_case(name)
    sig = signals(r.log)
    ref = golden[name]
    same = len(r.log["time"]) == ref["rows"] and set(ref["signals"]) <= set(sig) and all(
        digest(sig[s]) == want for s, want in ref["signals"].items())
    if not same:
        print(f"{name}: signals differ: not amended", flush=True)
        return None
    added = {s: v for s, v in sig.items() if s not in ref["signals"]}
    for entry in [ref] + list(ref.get("prefix", {}).values()):  # the full length and each prefix
        entry["signals"].update({s: digest(v[:entry["rows"]]) for s, v in added.items()})
    return per_run(r.log), plain_metrics(r.metrics), sorted(added)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("action", choices=("record", "check", "amend"))
    parser.add_argument("--cases", nargs="*", default=list(CASES), choices=list(CASES))
    parser.add_argument("--prefix", type=float, default=None, help="check only the first PREFIX seconds")
    parser.add_argument("--fixture", default=str(FIXTURE))
    parser.add_argument("--save-npz", metavar="DIR", default=None, help="also write each log's signals there")
    parser.add_argument("--why", default=None, help="amend: the change that moves the records or metrics")
    args = parser.parse_args(argv)
    fixture = Path(args.fixture)
    if args.action == "record":
        golden = json.loads(fixture.read_text()) if fixture.exists() else {}
        for name in args.cases:
            golden[name] = record_case(name, args.save_npz)
        fixture.parent.mkdir(parents=True, exist_ok=True)
        fixture.write_text(json.dumps(golden, indent=1, sort_keys=True) + "\n")
        return 0
    golden = json.loads(fixture.read_text())
    if args.action == "amend":
        if not args.why:
            parser.error("amend needs --why")
        new = {name: amend_case(name, golden) for name in args.cases}
        if any(v is None for v in new.values()):
            return 1
        changed = [n for n, (run, m, added) in new.items()
                   if added or (run, m) != (golden[n]["per_run"], golden[n]["metrics"])]
        for name in changed:
            golden[name]["per_run"], golden[name]["metrics"], _ = new[name]
        added = sorted({s for _, _, new_signals in new.values() for s in new_signals})
        golden.setdefault("_history", []).append({"why": args.why, "cases": changed, "new_signals": added})
        fixture.write_text(json.dumps(golden, indent=1, sort_keys=True) + "\n")
        print(f"amended {len(changed)} case(s): {', '.join(changed) or 'none'}")
        return 0
    failed = [name for name in args.cases if check_case(name, golden, args.prefix, args.save_npz)]
    print("all identical" if not failed else f"{len(failed)} case(s) differ: {', '.join(failed)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
