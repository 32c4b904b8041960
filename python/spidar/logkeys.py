"""The keys of a run's log: what `experiments.run(...).log` and `log.npz` hold, each with its
unit, its shape and what it means. The per-row signals come from the core's table
(`_core.log_signals()`); the per-run values and the phase records are listed here. A log.npz
carries the table it was written with as its `units` entry: `dict(np.load(path)["units"])`.

    python -m spidar.logkeys    # the table as Markdown (docs/log.md is this output)
"""
import numpy as np

from . import _core

# name, unit, shape, meaning: the log's keys that are not rows of the core's table.
RUN_VALUES = (
    ("rotation_error_deg", "deg", "(rows, 3)", "rotation_error in degrees (for plots)"),
    ("takeoff_time", "s", "()", "the first Takeoff's start (-1: none)"),
    ("touchdown_time", "s", "()", "the first LegLift's touchdown (-1: none)"),
    ("wall_time_s", "s", "()", "wall time spent stepping the logged ticks"),
    ("allocation_time_s", "s", "()", "of it, in the wrench allocation"),
    ("joint_names", "", "(N_J,)", "the joints of q, q_target and the torques (URDF order)"),
)
# The phase records as columns, one entry per phase: key in a record, unit, meaning.
PHASE_COLUMNS = (
    ("start_time", "s", "the phase's first tick"),
    ("end_time", "s", "the next phase's first tick, or the run's end (-1: still running)"),
    ("start_row", "", "first log row of the phase"),
    ("end_row", "", "one past its last row (-1: still running)"),
    ("aerial", "", "the mode at the phase's end (1: aerial)"),
)
PHASE_KEYS = (
    ("phase_names", "", "(phases,)", "label of each phase (its type unless labelled)"),
    ("phase_types", "", "(phases,)", "type of each phase (Stand, Walk, Takeoff, ...)"),
    *((f"phase_{key}", unit, "(phases,)", doc) for key, unit, doc in PHASE_COLUMNS),
)
UNITS_KEY = ("units", "", "(keys, 2)", "this table's name and unit of every key of the file")


def _shape(width):
    return "(rows,)" if width == "1" else f"(rows, {width})"


def keys():
    """Every key of a log.npz, in file order: dicts with name, unit, shape, doc."""
    rows = [(s["name"], s["unit"], _shape(s["width"]), s["doc"]) for s in _core.log_signals()]
    rows += [*RUN_VALUES, *PHASE_KEYS, UNITS_KEY]
    return [dict(zip(("name", "unit", "shape", "doc"), r)) for r in rows]


UNITS = {k["name"]: k["unit"] for k in keys()}
# Keys that are not per-row, whatever their length (a log of 46 rows has as many as `units`).
NOT_ROWS = frozenset(k["name"] for k in keys() if not k["shape"].startswith("(rows"))


def units_entry(names):
    """The `units` array of a log.npz holding `names`: rows of (key, unit); "" for no unit."""
    unknown = [n for n in names if n not in UNITS]
    if unknown:
        raise ValueError(f"log keys without a unit in spidar.logkeys: {unknown}")
    return np.array([[n, UNITS[n]] for n in [*names, "units"]], dtype=str)


def markdown():
    """The table of keys as Markdown (docs/log.md)."""
    lines = ["# The keys of a run's log", "",
             "`experiments.run(...).log` and a run's `log.npz` hold these keys. N_J joints, N_r",
             "rotors, N_c feet; `rows` is one per control tick (or per `log_rate` interval: the",
             "values at the interval's first tick, peaks over its ticks). The file's `units` entry",
             "holds the unit column: `dict(numpy.load(path)[\"units\"])`. Written by",
             "`python -m spidar.logkeys`.", "",
             "A streamed run (`stream=`, `spidar run --stream`) writes the per-row keys as Parquet",
             "columns with plain names: a vector key splits as `name_0`, `name_1`, ... (`q_0` ..",
             "`q_15`, `thrust_0` .. `thrust_7`, `contact_force_0` .. = foot 0 x, y, z, ...), and",
             "`spidar.logstream.labels(path)` maps each column to its joint, rotor, foot or axis",
             "(`q_3` -> `q[<joint 3>]`).", "",
             "| key | unit | shape | meaning |", "| --- | --- | --- | --- |"]
    lines += [f"| `{k['name']}` | {k['unit'] or '-'} | {k['shape']} | {k['doc']} |" for k in keys()]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(markdown(), end="")
