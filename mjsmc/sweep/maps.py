"""Robustness maps of a sweep (PNG, matplotlib): a metric against one swept parameter, one
line per controller, and over two parameters, one heatmap per controller. Diverged runs are
marked, never dropped.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mjsmc.errors import ConfigError
from mjsmc.sweep.db import ResultsDB
from mjsmc.sweep.export import channel_label, sweep_channels
from mjsmc.sweep.report import _check_metric, _finite, _values

PLOTS_HINT = "robustness maps need matplotlib: pip install 'mjsmc[plots]'"
GRID_UNIQUE_MAX = 30      # a key with at most this many distinct values (and not a random axis) is a grid axis
BINS = 10                 # bins per random axis in maps


# --------------------------------------------------------------------------- robustness maps


def _import_matplotlib():
    try:
        from matplotlib import colors
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.patches import Patch, Rectangle
    except ImportError:
        raise ConfigError(PLOTS_HINT) from None
    return Figure, FigureCanvasAgg, colors, Patch, Rectangle


@dataclass(frozen=True)
class _Axis:
    """How one swept key is cut into cells: its distinct values (grid) or ``BINS`` bins."""

    key: str
    discrete: bool
    values: np.ndarray   # discrete: the sorted distinct values; binned: the bin edges
    log: bool = False

    @classmethod
    def of(cls, key: str, x: np.ndarray, kind: str | None) -> _Axis:
        """``kind``: "grid", a random axis's distribution, or None (unknown: a grid when it
        has at most ``GRID_UNIQUE_MAX`` distinct values)."""
        u = np.unique(x)
        discrete = kind == "grid" or (kind is None and u.size <= GRID_UNIQUE_MAX)
        if discrete or u.size == 1:
            return cls(key, True, u)
        lo, hi = float(u[0]), float(u[-1])
        log = kind == "loguniform" and lo > 0
        edges = np.geomspace(lo, hi, BINS + 1) if log else np.linspace(lo, hi, BINS + 1)
        return cls(key, False, edges, log)

    @property
    def size(self) -> int:
        return self.values.size if self.discrete else self.values.size - 1

    def cell(self, x: np.ndarray) -> np.ndarray:
        if self.discrete:
            return np.searchsorted(self.values, x)
        return np.clip(np.searchsorted(self.values, x, side="right") - 1, 0, self.size - 1)

    @property
    def centres(self) -> np.ndarray:
        """x positions of the cells in a line plot."""
        if self.discrete:
            return self.values
        e = self.values
        return np.sqrt(e[:-1] * e[1:]) if self.log else (e[:-1] + e[1:]) / 2

    @property
    def edges(self) -> np.ndarray:
        """Cell edges in a heatmap (cell indices for a grid axis, values for a binned one)."""
        return np.arange(self.size + 1) - 0.5 if self.discrete else self.values

    def label_axis(self, set_ticks, set_labels, set_scale, set_label) -> None:
        set_label(self.key + ("" if self.discrete else f" ({BINS} bins)"))
        if self.discrete:
            step = max(1, math.ceil(self.size / 12))
            idx = np.arange(0, self.size, step)
            set_ticks(idx)
            set_labels([f"{v:.4g}" for v in self.values[idx]])
        elif self.log:
            set_scale("log")


@dataclass
class _Cells:
    """Per cell: the median, min and max of the finite values, and run and divergence counts."""

    median: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    runs: np.ndarray
    diverged: np.ndarray


def _cells(index: np.ndarray, shape: tuple[int, ...], v: np.ndarray, div: np.ndarray) -> _Cells:
    n = int(np.prod(shape))
    med, lo, hi = (np.full(n, np.nan) for _ in range(3))
    runs = np.bincount(index, minlength=n)
    ndiv = np.bincount(index, weights=div.astype(float), minlength=n).astype(int)
    for i in np.unique(index):
        vals = v[(index == i) & np.isfinite(v)]
        if vals.size:
            med[i], lo[i], hi[i] = np.median(vals), vals.min(), vals.max()
    return _Cells(*(a.reshape(shape) for a in (med, lo, hi, runs, ndiv)))


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name)


def _resolve_channel(rows: Sequence[dict[str, Any]], chans: dict[str, list[str]], metric: str,
                     channel: int | str) -> tuple[int, str]:
    width = max((len(r["metrics"][metric]) for r in rows if r["metrics"] and r["metrics"].get(metric)), default=0)
    first = chans.get(rows[0]["sweep_key"], []) if rows else []
    labels = [channel_label(metric, i, first) for i in range(width)]
    if isinstance(channel, str) and not channel.isdigit():
        if channel not in labels:
            raise ConfigError(f"unknown channel {channel!r} of {metric}; known: {', '.join(labels)}")
        return labels.index(channel), channel
    i = int(channel)
    if width and not 0 <= i < width:
        raise ConfigError(f"channel {channel!r} out of range: {metric} has {width} channels ({', '.join(labels)})")
    return i, labels[i] if i < len(labels) else str(i)


def _norm(colors, values: np.ndarray):
    v = values[np.isfinite(values)]
    if v.size == 0:
        return None
    lo, hi = float(v.min()), float(v.max())
    if lo > 0 and hi / lo > 1e3:
        return colors.LogNorm(lo, hi)
    return colors.Normalize(lo, hi if hi > lo else lo + (abs(lo) or 1.0) * 1e-9)


def _line_plot(mpl, path: Path, what: str, ax_: _Axis, others: list[str], ctrls: list[str],
               data: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]) -> Path:
    Figure, FigureCanvasAgg, _, _, _ = mpl
    fig = Figure(figsize=(7.0, 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    finite = []
    any_div = False
    for j, c in enumerate(ctrls):
        x, v, div = data[c]
        cells = _cells(ax_.cell(x), (ax_.size,), v, div)
        xs = ax_.centres
        colour = f"C{j}"
        ax.plot(xs, cells.median, marker="o", color=colour, label=c)
        if others or not ax_.discrete:
            ax.fill_between(xs, cells.lo, cells.hi, color=colour, alpha=0.2, linewidth=0)
        finite.append(cells.lo[np.isfinite(cells.lo)])
        finite.append(cells.hi[np.isfinite(cells.hi)])
        hit = cells.diverged > 0
        if hit.any():
            any_div = True
            y = 0.96 - 0.06 * j
            ax.scatter(xs[hit], np.full(hit.sum(), y), marker="X", s=60, color=colour, edgecolor="black",
                       transform=ax.get_xaxis_transform(), zorder=5, label=f"{c}: runs diverged")
            for xi, nd, nr in zip(xs[hit], cells.diverged[hit], cells.runs[hit]):
                ax.annotate(f"{nd}/{nr}", (xi, y), xycoords=ax.get_xaxis_transform(), xytext=(0, -13),
                            textcoords="offset points", ha="center", fontsize=7, color=colour)
    vals = np.concatenate(finite) if finite else np.array([])
    if vals.size and vals.min() > 0 and vals.max() / vals.min() > 1e3:
        ax.set_yscale("log")
    if ax_.log:
        ax.set_xscale("log")
    ax.set_xlabel(ax_.key + ("" if ax_.discrete else f" ({BINS} bins)"))
    ax.set_ylabel(what)
    title = f"{what} vs {ax_.key}"
    if others:
        title += f"\nmedian over {', '.join(others)}; band: min-max"
    elif not ax_.discrete:
        title += "\nmedian per bin; band: min-max"
    ax.set_title(title, fontsize=10)
    if any_div:
        fig.text(0.01, 0.005, "X: cells with diverged runs (diverged/all), not in the median", fontsize=7)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=100)
    return path


def _heatmap(mpl, path: Path, what: str, px: _Axis, py: _Axis, others: list[str], ctrl: str, cells: _Cells,
             norm) -> Path:
    Figure, FigureCanvasAgg, _, Patch, Rectangle = mpl
    fig = Figure(figsize=(6.4, 5.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    xe, ye = px.edges, py.edges
    mesh = ax.pcolormesh(xe, ye, np.ma.masked_invalid(cells.median.T), cmap="viridis", norm=norm, shading="flat")
    if norm is not None:
        fig.colorbar(mesh, ax=ax, label=what + " (median)")
    legend = []
    for i, j in zip(*np.nonzero(cells.runs)):
        nd, nr = int(cells.diverged[i, j]), int(cells.runs[i, j])
        x0, y0, w, h = xe[i], ye[j], xe[i + 1] - xe[i], ye[j + 1] - ye[j]
        if nd == nr:        # every run diverged: no value to colour
            ax.add_patch(Rectangle((x0, y0), w, h, facecolor="0.85", edgecolor="red", hatch="xx", linewidth=0))
        elif nd:            # some diverged: their count over the median's colour
            ax.add_patch(Rectangle((x0, y0), w, h, fill=False, edgecolor="red", hatch="//", linewidth=0))
            ax.text(x0 + w / 2, y0 + h / 2, f"{nd}/{nr}", ha="center", va="center", fontsize=7, color="red")
        elif not np.isfinite(cells.median[i, j]):   # ran, but the metric is undefined
            ax.add_patch(Rectangle((x0, y0), w, h, facecolor="0.6", edgecolor="0.3", hatch="..", linewidth=0))
    if (cells.diverged == cells.runs)[cells.runs > 0].any():
        legend.append(Patch(facecolor="0.85", edgecolor="red", hatch="xx", label="all runs diverged"))
    if ((cells.diverged > 0) & (cells.diverged < cells.runs)).any():
        legend.append(Patch(fill=False, edgecolor="red", hatch="//", label="some diverged (diverged/all)"))
    if ((cells.diverged == 0) & (cells.runs > 0) & ~np.isfinite(cells.median)).any():
        legend.append(Patch(facecolor="0.6", edgecolor="0.3", hatch="..", label=f"{what} undefined"))
    if (cells.runs == 0).any():
        legend.append(Patch(facecolor="white", edgecolor="0.5", label="no runs"))
    if legend:
        ax.legend(handles=legend, fontsize=7, loc="upper left", bbox_to_anchor=(0, -0.12), ncol=len(legend),
                  frameon=False)
    px.label_axis(ax.set_xticks, ax.set_xticklabels, ax.set_xscale, ax.set_xlabel)
    py.label_axis(ax.set_yticks, ax.set_yticklabels, ax.set_yscale, ax.set_ylabel)
    title = f"{ctrl}: {what} over {px.key} x {py.key}"
    if others:
        title += f"\nmedian over {', '.join(others)}"
    ax.set_title(title, fontsize=10)
    fig.savefig(path, dpi=100)
    return path


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _channel_value(row: dict[str, Any], metric: str, index: int) -> float:
    """One channel's value of ``metric``; NaN when diverged, absent or undefined."""
    vals = _values(row, metric)
    v = vals[index] if vals is not None and index < len(vals) else None
    return float(v) if _finite(v) else math.nan


def _kind(kinds: set[str]) -> str | None:
    """How a key was swept: one kind across the file's sweeps, else unknown (None)."""
    return next(iter(kinds)) if len(kinds) == 1 else None


def robustness_maps(db_path: str | Path, out_dir: str | Path, metric: str = "iae", channel: int | str = 0) -> list[Path]:
    """PNG robustness maps of ``metric`` (channel ``channel``: an index or a name such as
    ``joint-2``) into ``out_dir``; returns the files written.

    Per swept key, ``<metric>-<channel>-vs-<key>.png``: the metric against the key, one line
    per controller (the median over the other swept keys, min-max band). Per pair of swept
    keys and controller, ``<metric>-<channel>-<key1>-<key2>-<controller>.png``: a heatmap of
    the median over the other keys. Grid keys get one cell per value, random keys 10 bins.
    Diverged runs are marked (X in line plots, hatched cells in heatmaps), never dropped
    silently. With several scenarios in the file every name starts with ``<scenario>-``.
    """
    from mjsmc.outputs import output_folder

    output_folder(out_dir, "the maps folder")
    mpl = _import_matplotlib()
    with ResultsDB(db_path, create=False) as db:
        rows = db.rows()
        chans = sweep_channels(db)
        sweeps = db.sweeps()
    _check_metric(rows, metric)
    kinds: dict[str, set[str]] = {}
    for s in sweeps:
        for a in s["spec"].get("grid", []):
            kinds.setdefault(a["key"], set()).add("grid")
        for a in s["spec"].get("random", []):
            kinds.setdefault(a["key"], set()).add(a["dist"])
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"cannot create {str(out)!r}: {exc.strerror or exc}") from None
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    paths: list[Path] = []
    for scn in scenarios:
        srows = [r for r in rows if r["scenario"] == scn]
        idx, label = _resolve_channel(srows, chans, metric, channel)
        what = f"{metric}[{label}]"
        stem = _safe(f"{scn}-" if len(scenarios) > 1 else "") + _safe(f"{metric}-{label}")
        keys = sorted({k for r in srows for k, v in r["params"].items() if _is_number(v)})
        ctrls = list(dict.fromkeys(r["controller"] for r in srows))

        v_all = np.array([_channel_value(r, metric, idx) for r in srows])
        div_all = np.array([bool(r["diverged"]) for r in srows])
        has = {k: np.array([_is_number(r["params"].get(k)) for r in srows]) for k in keys}
        px_all = {k: np.array([float(r["params"][k]) if h else math.nan for r, h in zip(srows, has[k])]) for k in keys}
        ctrl_of = np.array([r["controller"] for r in srows])
        axes = {k: _Axis.of(k, px_all[k][has[k]], _kind(kinds.get(k, set()))) for k in keys}

        for k in keys:
            data = {}
            for c in ctrls:
                m = has[k] & (ctrl_of == c)
                data[c] = (px_all[k][m], v_all[m], div_all[m])
            others = [o for o in keys if o != k]
            paths.append(_line_plot(mpl, out / f"{stem}-vs-{_safe(k)}.png", what, axes[k], others, ctrls, data))

        for p, q in itertools.combinations(keys, 2):
            ax_p, ax_q = axes[p], axes[q]
            others = [o for o in keys if o not in (p, q)]
            per_ctrl = {}
            for c in ctrls:
                m = has[p] & has[q] & (ctrl_of == c)
                index = ax_p.cell(px_all[p][m]) * ax_q.size + ax_q.cell(px_all[q][m])
                per_ctrl[c] = _cells(index, (ax_p.size, ax_q.size), v_all[m], div_all[m])
            norm = _norm(mpl[2], np.concatenate([cl.median.ravel() for cl in per_ctrl.values()]))
            for c in ctrls:
                name = f"{stem}-{_safe(p)}-{_safe(q)}-{_safe(c)}.png"
                paths.append(_heatmap(mpl, out / name, what, ax_p, ax_q, others, c, per_ctrl[c], norm))
    return paths
