"""Sweep plots from a results table: a metric against one gain, a heat map over two gains
(matplotlib's object API, so no display and no global backend are needed).

    from spidar import sweep_plots
    sweep_plots.metric_vs_gain("sweeps/kf", "gains.kf_p.2", "rms_position_error_m.2", "kf.png")
    sweep_plots.heatmap("sweeps/kf", "gains.kf_p.2", "gains.kf_d.2", "rms_position_error_m.max", "kf_map.png")

`table` is a DataFrame from `sweep.read_table`, a SweepResult, or the sweep's directory or
CSV file; only the runs with status "ok" are drawn. A metric may be any column of the table
or a reduction over a list metric's columns ("rms_position_error_m.max": max, min, mean,
sum, norm, absmax); when other parameters vary too, the runs with the same gain(s) are
averaged over them (or drawn as one line each with `by=`).
"""
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from . import sweep as sw
from .tune import REDUCTIONS


def _frame(table):
    from .tune import TuneResult

    if isinstance(table, sw.SweepResult):
        table = table.table
    elif isinstance(table, TuneResult):
        table = table.history
    if isinstance(table, (str, Path)):
        table = sw.read_table(table)
    return table[table["status"] == "ok"].copy()


def metric_column(frame, metric):
    """The values of `metric` for each row (a column, or a reduction of name.0, name.1, ...)."""
    if metric in frame.columns:
        return frame[metric].astype(float)
    head, _, tail = metric.rpartition(".")
    parts = sorted((c for c in frame.columns if c.startswith(head + ".") and c[len(head) + 1:].isdigit()),
                   key=lambda c: int(c.rpartition(".")[2]))
    if parts and tail in REDUCTIONS:
        values = frame[parts].to_numpy(dtype=float)
        return frame.assign(_m=[REDUCTIONS[tail](row) for row in values])["_m"]
    metrics = sorted(c for c in frame.columns if c not in sw.FIRST_COLUMNS)
    raise ValueError(f"metric '{metric}' is not in the table; columns: {', '.join(metrics)}")


def _gain_column(frame, gain):
    if gain not in frame.columns:
        raise ValueError(f"'{gain}' is not a parameter of this sweep; columns: {', '.join(frame.columns)}")
    values = frame[gain]
    if values.map(lambda v: isinstance(v, list)).any():
        raise ValueError(f"'{gain}' is a vector; sweep a component (e.g. {gain}.2) to plot against it")
    return values.astype(float)


def _save(fig, path):
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def metric_vs_gain(table, gain, metric, path=None, by=None, logx=False, title=None):
    """`metric` against `gain`, a line with markers (one line per value of the parameter `by`);
    saved to `path` if given. Returns the matplotlib Figure."""
    frame = _frame(table)
    frame = frame.assign(_x=_gain_column(frame, gain), _y=metric_column(frame, metric))
    fig = Figure(figsize=(6, 4))
    ax = fig.add_subplot()
    groups = [(None, frame)] if by is None else list(frame.groupby(by))
    for label, part in groups:
        line = part.groupby("_x")["_y"].mean().sort_index()
        ax.plot(line.index, line.to_numpy(), marker="o", lw=1.2,
                label=None if label is None else f"{by} = {label}")
    if by is not None:
        ax.legend(fontsize=8)
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(gain)
    ax.set_ylabel(metric)
    ax.grid(alpha=0.3)
    ax.set_title(title or f"{metric} against {gain}", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def heatmap(table, gain_x, gain_y, metric, path=None, annotate=True, title=None, cmap="viridis"):
    """`metric` over a grid of two gains, one cell per (gain_x, gain_y) pair (mean over the
    other parameters); cells no ok run reached are blank. Returns the matplotlib Figure."""
    frame = _frame(table)
    frame = frame.assign(_x=_gain_column(frame, gain_x), _y=_gain_column(frame, gain_y),
                         _m=metric_column(frame, metric))
    grid = frame.pivot_table(index="_y", columns="_x", values="_m", aggfunc="mean").sort_index().sort_index(axis=1)
    values = grid.to_numpy(dtype=float)
    fig = Figure(figsize=(6, 4.5))
    ax = fig.add_subplot()
    image = ax.imshow(np.ma.masked_invalid(values), origin="lower", aspect="auto", cmap=cmap)
    ax.set_xticks(range(grid.shape[1]), [f"{v:g}" for v in grid.columns])
    ax.set_yticks(range(grid.shape[0]), [f"{v:g}" for v in grid.index])
    ax.set_xlabel(gain_x)
    ax.set_ylabel(gain_y)
    if annotate and values.size <= 100:
        finite = values[np.isfinite(values)]
        middle = (finite.min() + finite.max()) / 2 if finite.size else 0.0
        for (i, j), v in np.ndenumerate(values):
            if np.isfinite(v):
                ax.text(j, i, f"{v:.3g}", ha="center", va="center", fontsize=8,
                        color="black" if v > middle else "white")
    fig.colorbar(image, ax=ax, label=metric)
    ax.set_title(title or metric, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)
