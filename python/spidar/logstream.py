"""Long runs: a closed loop's log streamed to disk in chunks, in bounded memory, crash-safe.

    result = spidar.experiments.run("hover", duration=86400, log_rate=10, stream="hover.parquet")
    table = spidar.logstream.read("hover.parquet")          # one pyarrow Table (or pandas:
    frame = spidar.logstream.read("hover.parquet").to_pandas()   # pandas.read_parquet works too)
    spidar.logstream.units("hover.parquet")["thrust_3"]     # 'N'
    spidar.logstream.labels("hover.parquet")["q_0"]         # 'q[<the first joint's name>]'

The stream is a Parquet dataset: a directory holding one closed Parquet file per chunk
(part-000000.parquet, part-000001.parquet, ...) and _spidar.json, the run's header. The loop
drains its finished rows between chunks (`ClosedLoop.take_log`); each chunk is written to a
hidden temporary file, flushed to disk and only then renamed to its part name, so a part file
is always whole: a run killed by SIGKILL or a power loss leaves every chunk it reported
written (`on_chunk`) readable, and loses at most the chunk in flight. SIGTERM and Ctrl-C stop
the run between two ticks and close the stream with the rows so far (the header then says
``partial``). pandas.read_parquet, polars.scan_parquet("dir/*.parquet") and duckdb's
read_parquet('dir/*.parquet') read the directory too (names beginning with _ or . are not data).

Columns: one per scalar signal, named so that SQL and dataframe libraries take them unquoted: a
vector signal of the log is split as name_0, name_1, ..., e.g. q_0 .. q_15, thrust_0 ..
thrust_7 (`labels` maps each column to what it is: the joint of q_k, the rotor of thrust_k,
the foot and axis of contact_force_k; docs/log.md lists the signals). Units are in the
schema: each field's metadata has b"unit", and units() maps every column to its unit (SI; "1"
for counts, indices and flags). _spidar.json holds the run's scenario, settings, log rate,
joint names, the units and, once closed, its phases, per-run scalars and ``closed: true``.
A single-file stream of an earlier version (columns name.0, row groups as chunks) reads too.
"""
import json
import os
from pathlib import Path

import numpy as np

from . import _core

# Units of the log's per-row signals (SI; "1": a count, an index, a flag or an enum), from the
# log's table in C++ (spidar._core.log_signals), and the one derived beside it.
UNITS = {**{s["name"]: s["unit"] for s in _core.log_signals()}, "rotation_error_deg": "deg"}
WIDTHS = {**{s["name"]: s["width"] for s in _core.log_signals()}, "rotation_error_deg": "3"}
# Per-run values of a chunk, not rows (saved in the header when the stream is closed).
RUN_KEYS = ("takeoff_time", "touchdown_time", "wall_time_s", "allocation_time_s")
HEADER = "_spidar.json"
FORMAT = "spidar.logstream/2"


def _pyarrow():
    try:
        import pyarrow
        import pyarrow.parquet
    except ModuleNotFoundError as err:  # pragma: no cover - a dependency of the package
        raise ModuleNotFoundError("streaming the log needs pyarrow (pip install pyarrow)") from err
    return pyarrow


def columns(chunk):
    """{column: 1-D array} of a log chunk's rows (vector signals split as name_0, name_1, ...),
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
                out[f"{name}_{k}"] = np.ascontiguousarray(flat[:, k])
    return out


def _split(column):
    """(signal, index) of a column: ('q', 3) for q_3 (or the older q.3), (name, None) for a scalar."""
    if column in UNITS:
        return column, None
    for sep in ("_", "."):
        base, _, k = column.rpartition(sep)
        if k.isdigit() and base in UNITS:
            return base, int(k)
    return column, None


def _base(column):
    return _split(column)[0]


def labels(path_or_header):
    """{column: what it is} of a stream (its path, or the header of file_metadata): q_3 ->
    'q[<joint 3's name>]' for the signals per joint, thrust_3 -> 'thrust[rotor 3]' per rotor,
    contact_force_4 -> 'contact_force[foot 1 y]' per foot and axis, cog_position_2 ->
    'cog_position[z]', stance_1 -> 'stance[foot 1]'; a scalar column is its own label."""
    meta = path_or_header if isinstance(path_or_header, dict) else file_metadata(path_or_header)
    joints = meta.get("joint_names") or []
    out = {}
    for column in meta.get("units", {}):
        base, k = _split(column)
        if k is None:
            out[column] = column
            continue
        width = WIDTHS.get(base, "")
        if width == "N_J" and k < len(joints):
            what = joints[k]
        elif width == "N_r":
            what = f"rotor {k}"
        elif width == "N_c":
            what = f"foot {k}"
        elif width == "3 N_c":
            what = f"foot {k // 3} {'xyz'[k % 3]}"
        elif width == "3":
            what = "xyz"[k] if base not in ("base_rpy", "rotation_error", "rotation_error_deg") \
                else ("roll", "pitch", "yaw")[k]
        else:
            what = str(k)
        out[column] = f"{base}[{what}]"
    return out


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serializable")


def _fsync_dir(path):
    try:
        fd = os.open(str(path), os.O_RDONLY)
    except OSError:  # pragma: no cover - a platform without directory handles
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def _write_atomic(path, write):
    """write(tmp_path) then flush to disk and rename to `path`: a reader sees the whole file or
    none of it, whenever the process dies."""
    tmp = path.with_name(f".{path.name}.tmp")
    write(tmp)
    with open(tmp, "rb+") as f:
        os.fsync(f.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


def is_stream(path):
    """True for a stream's directory (its header present) or a single-file stream."""
    path = Path(path)
    return (path / HEADER).is_file() if path.is_dir() else path.is_file()


class LogWriter:
    """Writes log chunks (dicts of `ClosedLoop.take_log`) to the directory `path`, one closed
    Parquet part file per chunk. The columns are fixed by the first chunk; `metadata` (str ->
    JSON-ready value) goes into the header beside the units. An earlier stream at `path` (a
    directory of this kind or a single file) is replaced; any other directory is refused. Use as
    a context manager or call close()."""

    def __init__(self, path, metadata=None):
        self.path = Path(path)
        if self.path.is_dir() and not (self.path / HEADER).is_file():
            raise ValueError(f"stream = {str(self.path)!r} is a directory that is not a spidar log stream; "
                             f"give a new name (e.g. log.parquet)")
        self.metadata = dict(metadata or {})
        self.rows = 0
        self.row_groups = 0  # part files written (one per chunk)
        self._schema = None
        self._last = {}
        self._closed = False

    def _header(self, **extra):
        return {"format": FORMAT, **self.metadata,
                "units": {f.name: UNITS[_base(f.name)] for f in self._schema} if self._schema else {},
                "rows": self.rows, "parts": self.row_groups, **extra}

    def _write_header(self, **extra):
        text = json.dumps(self._header(**extra), default=_json_default)
        _write_atomic(self.path / HEADER, lambda tmp: tmp.write_text(text))

    def _open(self, cols):
        pa = _pyarrow()
        fields = []
        for name, values in cols.items():
            kind = pa.int32() if values.dtype.kind in "iu" else pa.float64()
            fields.append(pa.field(name, kind, nullable=False, metadata={"unit": UNITS[_base(name)]}))
        units = {f.name: UNITS[_base(f.name)] for f in fields}
        self._schema = pa.schema(fields, metadata={"spidar.units": json.dumps(units)})
        if self.path.is_file() or self.path.is_symlink():
            self.path.unlink()  # a single-file stream of an earlier run
        self.path.mkdir(parents=True, exist_ok=True)
        for old in [*self.path.glob("part-*.parquet"), *self.path.glob(".part-*.tmp"), self.path / HEADER]:
            if old.exists():
                old.unlink()
        self._write_header(closed=False)

    def write(self, chunk):
        """Append a chunk's rows as the next part file (an empty chunk writes nothing); when it
        returns, the part is on disk and whole. Its first_row, if given, must follow the rows
        written so far."""
        if self._closed:
            raise ValueError(f"LogWriter.write: the stream {self.path} is closed")
        first = chunk.get("first_row", self.rows)
        if first != self.rows:
            raise ValueError(f"LogWriter.write: the chunk starts at row {first}, the stream has {self.rows} rows "
                             f"(chunks must be written in order, none left out)")
        self._last = {k: chunk[k] for k in (*RUN_KEYS, "phases") if k in chunk}
        n = len(chunk["time"])
        if n == 0:
            return 0
        cols = columns(chunk)
        if self._schema is None:
            self._open(cols)
        pa = _pyarrow()
        table = pa.Table.from_arrays([pa.array(cols[f.name], type=f.type) for f in self._schema], schema=self._schema)
        part = self.path / f"part-{self.row_groups:06d}.parquet"
        _write_atomic(part, lambda tmp: pa.parquet.write_table(table, str(tmp)))
        self.rows += n
        self.row_groups += 1
        return n

    def close(self, partial=None):
        """Finish the stream: the phases and per-run values of the last chunk, and `partial`
        (where a stopped run stopped; None: it ran to its end) into the header."""
        if self._schema is None:
            raise ValueError(f"LogWriter: no rows were written to {self.path}")
        self._write_header(closed=True, partial=partial, phases=self._last.get("phases", []),
                           run={k: self._last[k] for k in RUN_KEYS if k in self._last})
        self._closed = True
        return self.path

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False  # the parts written so far are whole; the header says the stream was not closed


def _parts(path):
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such log stream")
    if path.is_file():
        return None  # a single-file stream of an earlier version
    if not (path / HEADER).is_file():
        raise ValueError(f"{path}: not a spidar log stream (no {HEADER} in the directory)")
    return sorted(path.glob("part-*.parquet"))


def _read_part(part, columns):
    pa = _pyarrow()
    try:
        return pa.parquet.read_table(str(part), columns=columns)
    except (OSError, pa.ArrowException) as err:
        raise ValueError(f"{part}: not a readable Parquet file ({err})") from None


def read(path, columns=None):
    """The streamed log as one pyarrow Table: every part file that was written, in order
    (`columns`: a subset). Its `.to_pandas()` is a DataFrame. A stream of a killed run reads up
    to its last whole chunk."""
    pa = _pyarrow()
    parts = _parts(path)
    if parts is None:
        return _read_part(path, columns)
    tables = [_read_part(p, columns) for p in parts]
    if not tables:
        header = file_metadata(path)
        schema = pa.schema([pa.field(c, pa.float64()) for c in header.get("units", {})
                            if columns is None or c in columns])
        return schema.empty_table()
    return pa.concat_tables(tables)


def file_metadata(path):
    """The stream's header, decoded: units, scenario, settings, log_rate, joint_names and, once
    closed, phases, run, closed and partial."""
    parts = _parts(path)
    if parts is not None:
        try:
            return json.loads((Path(path) / HEADER).read_text())
        except (OSError, ValueError) as err:
            raise ValueError(f"{Path(path) / HEADER}: not a readable stream header ({err})") from None
    pa = _pyarrow()
    try:
        raw = pa.parquet.read_metadata(str(path)).metadata or {}
    except (OSError, pa.ArrowException) as err:
        raise ValueError(f"{path}: not a readable Parquet file ({err})") from None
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
            names = sorted(names, key=lambda c: _split(c)[1])
            out[base] = np.column_stack([table.column(c).to_numpy() for c in names])
    return out
