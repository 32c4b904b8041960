"""Sweep throughput (runs per second) on one core against all cores, for the same runs, and
their ratio. A benchmark, not a test.

The runs: aerial_transformation for --duration simulated seconds (rotor noise on, seeded),
over a grid of z attitude gains, --runs runs in all. "1 core" is sweep(jobs=1), the runs one
after the other in this process; "all cores" is sweep(jobs=os.cpu_count()), worker
processes started by spawn, their start-up included in the time. Each case writes its own
table in a temporary directory, so nothing is resumed; the two tables' metrics are compared.

Usage: python bench/bench_sweep.py [--runs N] [--duration S] [--jobs N]
"""
import argparse
import os
import tempfile
import time

import numpy as np

from spidar.config import TIMING_METRICS
from spidar.sweep import sweep


def timed_sweep(out_dir, jobs, grid, base):
    t0 = time.perf_counter()
    result = sweep("aerial_transformation", grid=grid, jobs=jobs, out_dir=out_dir, base_overrides=base,
                   progress=False)
    return time.perf_counter() - t0, result


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=None, help="runs per case (default: 8 per job)")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="processes of the parallel case")
    args = parser.parse_args()
    runs = args.runs or 8 * args.jobs
    grid = {"gains.kt_p.2": [float(v) for v in np.linspace(6.0, 20.0, runs)]}
    base = {"duration": args.duration, "transform_start": 0.3, "sim.rotor_noise": True, "sim.seed": 1}

    with tempfile.TemporaryDirectory() as tmp:
        serial_s, serial = timed_sweep(os.path.join(tmp, "serial"), 1, grid, base)
        parallel_s, parallel = timed_sweep(os.path.join(tmp, "parallel"), args.jobs, grid, base)

    # Same runs, same metrics (timing metrics aside).
    a = serial.table.set_index("run_id").sort_index()
    b = parallel.table.set_index("run_id").sort_index()
    physics = [c for c in a.columns if c.split(".")[0] not in TIMING_METRICS and c != "run_wall_time_s"]
    same = a[physics].equals(b[physics])
    sim_s = runs * args.duration
    print(f"{runs} runs of aerial_transformation, {args.duration:g} s simulated each, "
          f"{os.cpu_count()} cores on this machine")
    print(f"{'case':10s} {'wall [s]':>9s} {'runs/s':>8s} {'sim s / wall s':>15s} {'failed':>7s}")
    for name, seconds, result in (("1 core", serial_s, serial), (f"{args.jobs} jobs", parallel_s, parallel)):
        print(f"{name:10s} {seconds:9.2f} {runs / seconds:8.2f} {sim_s / seconds:15.1f} {result.failed:7d}")
    print(f"ratio (all cores / 1 core throughput): {serial_s / parallel_s:.2f}  "
          f"(ideal {args.jobs}; includes spawning {args.jobs} workers)")
    print(f"same metrics in both cases: {same}")


if __name__ == "__main__":
    main()
