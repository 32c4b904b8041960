"""A long hover with the log streamed to Parquet: peak memory, wall time, rows, and the file
read back as one table. Memory must stay flat whatever the duration (the loop keeps one
chunk of rows; the writer one row group).

    python bench/bench_long_run.py                         # 24 h simulated, 10 Hz log rows
    python bench/bench_long_run.py --duration 600 --log-rate 0 --out /tmp/hover.parquet

Prints the resident memory after every simulated hour (or every tenth of the run), the peak
(ru_maxrss) of the run, then reads the file back with pyarrow.parquet.read_table. A run
stopped early (--wall-limit, or Ctrl-C) still closes its file, which is read back the same.
"""
import argparse
import json
import resource
import sys
import time
from pathlib import Path

import spidar
from spidar import experiments, logstream


def rss_mib():
    """Resident memory now (VmRSS), MiB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def peak_rss_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=86400.0, help="simulated seconds (default 24 h)")
    ap.add_argument("--log-rate", type=float, default=10.0, help="log rows per second (0: every control tick)")
    ap.add_argument("--chunk-time", type=float, default=600.0, help="simulated seconds per chunk written")
    ap.add_argument("--out", default="/tmp/spidar_long_hover.parquet", help="the stream (a directory of Parquet part files)")
    ap.add_argument("--limit-mib", type=float, default=300.0, help="peak RSS the run must stay under")
    ap.add_argument("--wall-limit", type=float, default=0.0, help="stop after this many wall seconds (0: none)")
    args = ap.parse_args(argv)

    print(f"spidar {spidar.__version__} from {spidar.__file__}", flush=True)
    print(f"hover {args.duration:g} s simulated, log_rate {args.log_rate:g} Hz, chunks of {args.chunk_time:g} s "
          f"-> {args.out}", flush=True)
    every = min(3600.0, args.duration / 10.0)
    curve = []
    next_report = [every]
    t0 = time.perf_counter()
    start_rss = rss_mib()

    def on_chunk(sim_time, rows):
        if sim_time + 1e-9 >= next_report[0] or sim_time >= args.duration - 1e-9:
            point = {"sim_time_h": sim_time / 3600.0, "wall_s": time.perf_counter() - t0, "rows": rows,
                     "rss_mib": rss_mib(), "peak_rss_mib": peak_rss_mib()}
            curve.append(point)
            print("  t = {sim_time_h:7.3f} h  wall {wall_s:8.1f} s  rows {rows:>9}  RSS {rss_mib:6.1f} MiB  "
                  "peak {peak_rss_mib:6.1f} MiB".format(**point), flush=True)
            while next_report[0] <= sim_time + 1e-9:
                next_report[0] += every
        last[:] = [sim_time, rows]
        if args.wall_limit > 0 and time.perf_counter() - t0 > args.wall_limit:
            raise KeyboardInterrupt  # the streaming run closes its file on the way out

    last = [0.0, 0]
    try:
        result = experiments.run("hover", duration=args.duration, log_rate=args.log_rate, stream=args.out,
                                 chunk_time=args.chunk_time, on_chunk=on_chunk)
    except KeyboardInterrupt:
        result = None
    wall = time.perf_counter() - t0
    run_peak = peak_rss_mib()
    if result is None:
        print(f"STOPPED EARLY at t = {last[0] / 3600:.3f} h simulated of {args.duration / 3600:.3f} h, "
              f"after {wall:.1f} s wall, {last[1]} rows written", flush=True)
        rows = last[1]
    else:
        m = result.metrics
        rows = m["stream"]["rows"]
        print(f"run: wall {wall:.1f} s, sim {m['sim_time_s']:.1f} s (x{m['real_time_factor']:.1f} real time), "
              f"rows {rows}, row groups {m['stream']['row_groups']}", flush=True)
        print(f"hover RMS position error {m['rms_position_error_m']} m, rotation {m['rms_rotation_error_deg']} deg",
              flush=True)
    size = sum(f.stat().st_size for f in Path(args.out).rglob("*") if f.is_file())
    print(f"stream {size / 2**20:.1f} MiB; RSS: {start_rss:.1f} MiB before the run, "
          f"peak {run_peak:.1f} MiB (limit {args.limit_mib:g} MiB)", flush=True)

    t1 = time.perf_counter()
    table = logstream.read(args.out)
    read_s = time.perf_counter() - t1
    units = logstream.units(args.out)
    print(f"read back: one table of {table.num_rows} rows x {table.num_columns} columns in {read_s:.1f} s "
          f"({table.nbytes / 2**20:.1f} MiB in memory); time {table.column('time')[0].as_py():.2f} .. "
          f"{table.column('time')[-1].as_py():.2f} s; units e.g. thrust_0 [{units['thrust_0']}]", flush=True)
    ok = run_peak < args.limit_mib and table.num_rows == rows
    print(json.dumps({"duration_s": args.duration, "simulated_s": last[0], "finished": result is not None,
                      "log_rate_hz": args.log_rate, "wall_s": wall, "rows": rows, "peak_rss_mib": run_peak,
                      "curve": curve, "read_rows": table.num_rows, "ok": ok}))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
