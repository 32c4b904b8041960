"""Long runs: a closed loop's log streamed to a Parquet file in chunks, in bounded memory.

    result = spidar.experiments.run("hover", duration=86400, log_rate=10, stream="hover.parquet")
    table = spidar.logstream.read("hover.parquet")          # one pyarrow Table (or pandas:
    frame = spidar.logstream.read("hover.parquet").to_pandas()   # pandas.read_parquet works too)
    spidar.logstream.units("hover.parquet")["thrust.3"]     # 'N'

The loop drains its finished rows between chunks (`ClosedLoop.take_log`); each chunk becomes
one row group of the file, so neither the loop nor the writer holds more than one chunk. The
file has one column per scalar signal: a vector signal of the log is split as name.0, name.1,
... (as `config.log_frame` does), e.g. q.0 .. q.15, thrust.0 .. thrust.7. Units are in the
schema: each field's metadata has b"unit" and the file's metadata b"spidar.units" maps every
column to its unit (SI; "1" for counts, indices and flags). The file's metadata also holds
the run's scenario, settings, log rate and, once closed, its phases (b"spidar.phases", the
records of the log's "phases") and per-run scalars (b"spidar.run").
"""
import json
from pathlib import Path

import numpy as np

from . import _core

# Units of the log's per-row signals (SI; "1": a count, an index, a flag or an enum), from the
# log's table in C++ (spidar._core.log_signals), and the one derived beside it.
UNITS = {**{s["name"]: s["unit"] for s in _core.log_signals()}, "rotation_error_deg": "deg"}
# Per-run values of a chunk, not rows (saved in the file's metadata when it is closed).
RUN_KEYS = ("takeoff_time", "touchdown_time", "wall_time_s", "allocation_time_s")


def _pyarrow():
    try:
        import pyarrow
        import pyarrow.parquet
    except ModuleNotFoundError as err:  # pragma: no cover - a dependency of the package
        raise ModuleNotFoundError("streaming the log needs pyarrow (pip install pyarrow)") from err
    return pyarrow


def columns(chunk):
    """{column: 1-D array} of a log chunk's rows (vector signals split as name.0, name.1, ...),
    in the order of UNITS. Keys that are not per-row signals are left out."""
    n = len(chunk["time"])
    out = {}
    for name in UNITS:
        if name not in chunk:
            continue
        values = np.asarray(chunk[name])
        if values.ndim == 1:
            out[name] = values
        else:
            flat = values.reshape(n, -1)
            for k in range(flat.shape[1]):
                out[f"{name}.{k}"] = np.ascontiguousarray(flat[:, k])
    return out


def _base(column):
    return column.rpartition(".")[0] if column.rpartition(".")[2].isdigit() else column


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serializable")


class LogWriter:
    """Writes log chunks (dicts of `ClosedLoop.take_log`) to `path` as row groups of one
    Parquet file. The schema is fixed by the first chunk; `metadata` (str -> JSON-ready value)
    goes into the file's metadata beside the units. Use as a context manager or call close()."""

    def __init__(self, path, metadata=None):
        self.path = Path(path)
        self.metadata = {f"spidar.{k}": json.dumps(v, default=_json_default) for k, v in (metadata or {}).items()}
        self.rows = 0
        self.row_groups = 0
        self._writer = None
        self._schema = None
        self._last = {}

    def _open(self, cols):
        pa = _pyarrow()
        fields = []
        for name, values in cols.items():
            kind = pa.int32() if values.dtype.kind in "iu" else pa.float64()
            fields.append(pa.field(name, kind, nullable=False, metadata={"unit": UNITS[_base(name)]}))
        units = {f.name: UNITS[_base(f.name)] for f in fields}
        meta = {"spidar.units": json.dumps(units), **self.metadata}
        self._schema = pa.schema(fields, metadata=meta)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = pa.parquet.ParquetWriter(str(self.path), self._schema)

    def write(self, chunk):
        """Append a chunk's rows (one row group; an empty chunk writes nothing). Its first_row,
        if given, must follow the rows written so far."""
        first = chunk.get("first_row", self.rows)
        if first != self.rows:
            raise ValueError(f"LogWriter.write: the chunk starts at row {first}, the file has {self.rows} rows "
                             f"(chunks must be written in order, none left out)")
        self._last = {k: chunk[k] for k in (*RUN_KEYS, "phases") if k in chunk}
        n = len(chunk["time"])
        if n == 0:
            return 0
        cols = columns(chunk)
        if self._writer is None:
            self._open(cols)
        pa = _pyarrow()
        arrays = [pa.array(cols[f.name], type=f.type) for f in self._schema]
        self._writer.write_table(pa.Table.from_arrays(arrays, schema=self._schema), row_group_size=n)
        self.rows += n
        self.row_groups += 1
        return n

    def close(self):
        """Finish the file: the phases and per-run values of the last chunk into its metadata."""
        if self._writer is None:
            raise ValueError(f"LogWriter: no rows were written to {self.path}")
        meta = {"spidar.phases": json.dumps(self._last.get("phases", []), default=_json_default),
                "spidar.run": json.dumps({k: self._last[k] for k in RUN_KEYS if k in self._last},
                                         default=_json_default)}
        self._writer.add_key_value_metadata(meta)
        self._writer.close()
        self._writer = None
        return self.path

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._writer is not None:
            self._writer.close()  # after an error too: the rows so far stay readable
            self._writer = None


def read(path, columns=None):
    """The streamed log as one pyarrow Table (all row groups; `columns`: a subset). Its
    `.to_pandas()` is a DataFrame; pandas.read_parquet and polars.read_parquet read it too."""
    pa = _pyarrow()
    return pa.parquet.read_table(str(path), columns=columns)


def file_metadata(path):
    """The file's spidar metadata, decoded: units, scenario, settings, log_rate, phases, run."""
    pa = _pyarrow()
    raw = pa.parquet.read_metadata(str(path)).metadata or {}
    out = {}
    for key, value in raw.items():
        key = key.decode()
        if key.startswith("spidar."):
            out[key[len("spidar."):]] = json.loads(value)
    return out


def units(path):
    """{column: unit} of a streamed log."""
    return file_metadata(path)["units"]


def to_log(table):
    """A log dict (numpy arrays, vector signals joined again) of a table read from a streamed
    file, comparable with an in-memory log of the same settings."""
    groups = {}
    for name in table.column_names:
        groups.setdefault(_base(name), []).append(name)
    out = {}
    for base, names in groups.items():
        if len(names) == 1 and names[0] == base:
            out[base] = table.column(base).to_numpy()
        else:
            names = sorted(names, key=lambda c: int(c.rpartition(".")[2]))
            out[base] = np.column_stack([table.column(c).to_numpy() for c in names])
    return out
