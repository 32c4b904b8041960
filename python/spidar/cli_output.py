"""What the CLI shows people: a run's numbers as a short table (beside the paper's), a progress
line for long runs, "did you mean" for a mistyped name, and every error as one line that names
what is wrong (with -v, the traceback too)."""
import argparse
import difflib
import json
import math
import sys
import time

from . import metrics as run_metrics

# A module the package imports only for one feature -> the extra that installs it.
EXTRAS = {"meshcat": "viz", "imageio_ffmpeg": "viz", "gymnasium": "gym", "nlopt": "tune", "distributed": "dask",
          "dask": "dask", "mcap": "ros", "mcap_ros2": "ros", "rosbags": "ros", "mujoco": "mujoco"}
# A metric's unit from the end of its name.
UNIT_SUFFIXES = (("_mps", "m/s"), ("_deg", "deg"), ("_nm", "N m"), ("_hz", "Hz"), ("_m", "m"), ("_n", "N"),
                 ("_s", "s"), ("_factor", "x"))


def did_you_mean(word, words):
    near = difflib.get_close_matches(str(word), [str(w) for w in words], n=3, cutoff=0.5)
    return f"; did you mean {' or '.join(repr(n) for n in near)}?" if near else ""


class Parser(argparse.ArgumentParser):
    """argparse with "did you mean" on an invalid choice (a subcommand, a preset, an option's
    value) and errors in one line."""

    def error(self, message):
        if "invalid choice: " in message:
            word = message.split("invalid choice: ", 1)[1].split("'")[1] if "'" in message else ""
            choices = message.split("choose from ", 1)[1] if "choose from " in message else ""
            words = [w.strip(" '()") for w in choices.split(",")]
            message += did_you_mean(word, words)
        self.exit(2, f"{self.prog}: error: {message}\n")


def one_line(err, command):
    """An exception as the one line the user reads: what failed and what to do."""
    prefix = f"spidar {command}" if command else "spidar"
    if isinstance(err, ModuleNotFoundError) and err.name:
        top = err.name.split(".")[0]
        if top in EXTRAS:
            return f"{prefix}: needs the Python package {top}: pip install 'spidar-testbed[{EXTRAS[top]}]'"
    if isinstance(err, OSError) and err.errno == 28:  # ENOSPC
        return f"{prefix}: the disk is full ({err.filename or 'writing the output'}): free space or give another --out"
    text = " ".join(str(err).split()) or type(err).__name__
    kind = "" if isinstance(err, (ValueError, RuntimeError, OSError, ImportError)) else f"{type(err).__name__}: "
    return f"{prefix}: {kind}{text}"


def unit(name):
    for suffix, u in UNIT_SUFFIXES:
        if name.endswith(suffix):
            return u
    return ""


def number(value):
    """A value with three significant digits (a vector element by element; tiny ones as 0)."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(number(v) for v in value) + "]"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value) or math.isinf(value):
            return str(value)
        return "0" if abs(value) < 1e-12 else f"{value:.3g}"
    return "-" if value is None else str(value)


def metrics_table(m, kind):
    """The run's headline numbers: (metric, ours, paper, unit) rows as text."""
    paper = m.get("paper", {})
    names = [*run_metrics.HEADLINES.get(kind, ()), *(k for k in paper if k not in run_metrics.HEADLINES.get(kind, ())),
             *run_metrics.OVERALL_HEADLINES]
    rows = [(n, number(m[n]), number(paper[n]) if n in paper else "", unit(n)) for n in names if n in m]
    head = ("metric", "ours", "paper" if paper else "", "unit")
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(4)]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in [head, *rows])


def phase_table(m):
    """One line per phase: index, label, mode, times, the landing's numbers."""
    lines = []
    for p in m.get("phases", []):
        extra = "".join(f"  {k} {number(p[k])}" for k in ("touchdown_speed_mps", "time_to_stable_s")
                        if p.get(k) is not None)
        lines.append(f"  phase {p['index']} {p['label']:<10} {p['start_time_s']:8.2f} .. {p['end_time_s']:8.2f} s  "
                     f"{p['mode']:<11}{extra}".rstrip())
    return "\n".join(lines)


def result_json(m):
    """The machine-readable line of --json: the metrics without the bulky parts."""
    return json.dumps({k: v for k, v in m.items() if k not in ("paper", "allocation_status_counts", "phases")})


class Progress:
    """A progress line on stderr (simulated time, real-time factor, ETA), drawn only for a run
    that has lasted `after` s of wall time, at most every `every` s, erased at the end."""

    def __init__(self, total_s, stream=None, after=2.0, every=0.25):
        self.total, self.stream = float(total_s), stream or sys.stderr
        self.after, self.every = after, every
        self.t0 = time.perf_counter()
        self.last = -math.inf
        self.drawn = False

    def __call__(self, sim_time_s, *_):
        now = time.perf_counter()
        wall = now - self.t0
        if wall < self.after or now - self.last < self.every:
            return
        self.last = now
        rtf = sim_time_s / wall if wall > 0 else 0.0
        if math.isfinite(self.total) and self.total > 0:
            share = min(sim_time_s / self.total, 1.0)
            bar = "#" * int(share * 20)
            eta = (self.total - sim_time_s) / rtf if rtf > 0 else math.inf
            text = f"[{bar:<20}] {sim_time_s:.1f}/{self.total:.1f} s simulated, x{rtf:.1f} real time, ETA {eta:.0f} s"
        else:
            text = f"{sim_time_s:.1f} s simulated, x{rtf:.1f} real time"
        self.stream.write("\r" + text.ljust(78))
        self.stream.flush()
        self.drawn = True

    def close(self):
        if self.drawn:
            self.stream.write("\r" + " " * 78 + "\r")
            self.stream.flush()
