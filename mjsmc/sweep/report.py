"""What a sweep says: success fractions with Wilson 95 % intervals, the worst runs, and
robustness maps (PNG, matplotlib).

A run *succeeds* when it did not diverge and every channel's value of the chosen metric
(default ``max_error_after_transient``, the largest |e| after the scenario's transient) is
finite and <= the bound. The bound is the caller's, else the scenario's stated
``metrics.success_bound``, else :data:`FALLBACK_BOUND`.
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

Z95 = 1.959963984540054   # the 0.975 quantile of the standard normal
FALLBACK_BOUND = 0.05     # rad (or state units): used when a scenario states no success_bound
PLOTS_HINT = "robustness maps need matplotlib: pip install 'mjsmc[plots]'"
GRID_UNIQUE_MAX = 30      # a key with at most this many distinct values (and not a random axis) is a grid axis
BINS = 10                 # bins per random axis in maps


# --------------------------------------------------------------------------- success statistics


def wilson_interval(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion with ``k`` successes in ``n`` trials.

    With p = k/n::

        centre = (p + z²/(2n)) / (1 + z²/n)
        half   = z / (1 + z²/n) · sqrt(p(1-p)/n + z²/(4n²))
        (lo, hi) = (centre - half, centre + half)

    z = 1.96 (default) gives the 95 % interval; k = 0 gives lo = 0 and k = n gives hi = 1
    exactly; ``n = 0`` gives (0, 1).
    """
    if isinstance(k, bool) or isinstance(n, bool) or int(k) != k or int(n) != n or not 0 <= k <= n:
        raise ConfigError(f"wilson_interval needs integers 0 <= k <= n, got k={k!r}, n={n!r}")
    if n == 0:
        return 0.0, 1.0
    p = k / n
    z2 = z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    # k = 0 and k = n make the interval end exactly at 0 and 1; rounding would miss them
    lo = 0.0 if k == 0 else max(0.0, centre - half)
    hi = 1.0 if k == n else min(1.0, centre + half)
    return lo, hi


def _values(row: dict[str, Any], metric: str) -> list[float | None] | None:
    """The per-channel values of ``metric`` in a run (None if diverged or absent)."""
    if row["diverged"] or not row["metrics"]:
        return None
    v = row["metrics"].get(metric)
    if v is None:
        return None
    return v if isinstance(v, list) else [v]


def _finite(v: Any) -> bool:
    return v is not None and math.isfinite(float(v))


def success(row: dict[str, Any], bound: float, metric: str = "max_error_after_transient") -> bool:
    """A run succeeds when it did not diverge and every channel's ``metric`` is finite and
    <= ``bound`` (a run without that metric fails)."""
    vals = _values(row, metric)
    return bool(vals) and all(_finite(v) and float(v) <= bound for v in vals)


def _bound_source(scenario: str) -> tuple[float, str]:
    from mjsmc.scenarios import get_scenario

    b = get_scenario(scenario).data.get("metrics", {}).get("success_bound")
    if b is None:
        return FALLBACK_BOUND, "fallback: the scenario states no success_bound"
    return float(b), "the scenario's metrics.success_bound"


def default_bound(scenario: str) -> float:
    """The scenario's ``metrics.success_bound`` if it states one, else :data:`FALLBACK_BOUND`
    (0.05, in the scenario's output units: rad or state units)."""
    return _bound_source(scenario)[0]


def _largest(row: dict[str, Any], metric: str) -> float | None:
    """The largest channel value of ``metric``; None if diverged or any channel undefined."""
    vals = _values(row, metric)
    if not vals or not all(_finite(v) for v in vals):
        return None
    return max(float(v) for v in vals)


def _worst_key(row: dict[str, Any], metric: str) -> tuple:
    """Diverged runs first (earliest divergence first), then runs with an undefined value,
    then by the largest channel value, descending."""
    if row["diverged"]:
        t = row["diverged_at"]
        return 0, t if t is not None else -math.inf, row["id"]
    v = _largest(row, metric)
    if v is None:
        return 1, 0.0, row["id"]
    return 2, -v, row["id"]


def _known_metrics(rows: Sequence[dict[str, Any]]) -> set[str]:
    return {m for r in rows if r["metrics"] for m in r["metrics"]}


def _check_metric(rows: Sequence[dict[str, Any]], metric: str) -> None:
    known = _known_metrics(rows)
    if known and metric not in known:
        raise ConfigError(f"unknown metric {metric!r}; in this file: {', '.join(sorted(known))}")


def summarize(db_path: str | Path, bound: float | None = None, metric: str = "max_error_after_transient",
              worst: int = 5) -> dict[str, Any]:
    """Success statistics of every controller in a results file.

    Returns ``{"db", "metric", "bound" (as given), "n", "scenarios": {scenario: {"bound",
    "bound_source", "controllers": {controller: {"n", "successes", "fraction", "ci" (Wilson
    95 %), "diverged", "worst": [{"id", "run_key", "params", "diverged", "diverged_at",
    "diverged_reason", "value" (largest channel value or None), "success"}]}}}}}``.
    """
    if bound is not None and (isinstance(bound, bool) or not math.isfinite(float(bound)) or bound < 0):
        raise ConfigError(f"success bound must be a finite number >= 0, got {bound!r}")
    if isinstance(worst, bool) or not isinstance(worst, int) or worst < 0:
        raise ConfigError(f"worst must be an integer >= 0, got {worst!r}")
    with ResultsDB(db_path, create=False) as db:
        rows = db.rows()
    _check_metric(rows, metric)
    out: dict[str, Any] = {"db": str(db_path), "metric": metric, "bound": bound, "n": len(rows), "scenarios": {}}
    for scn in dict.fromkeys(r["scenario"] for r in rows):
        srows = [r for r in rows if r["scenario"] == scn]
        b, source = (float(bound), "given") if bound is not None else _bound_source(scn)
        ctrls: dict[str, Any] = {}
        for c in dict.fromkeys(r["controller"] for r in srows):
            crows = [r for r in srows if r["controller"] == c]
            k = sum(success(r, b, metric) for r in crows)
            n = len(crows)
            ranked = sorted(crows, key=lambda r: _worst_key(r, metric))[:worst]
            ctrls[c] = {
                "n": n, "successes": k, "fraction": k / n, "ci": wilson_interval(k, n),
                "diverged": sum(r["diverged"] for r in crows),
                "worst": [{"id": r["id"], "run_key": r["run_key"], "params": r["params"], "diverged": r["diverged"],
                           "diverged_at": r["diverged_at"], "diverged_reason": r["diverged_reason"],
                           "value": _largest(r, metric), "success": success(r, b, metric)} for r in ranked],
            }
        out["scenarios"][scn] = {"bound": b, "bound_source": source, "controllers": ctrls}
    return out


def _fmt_params(params: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in sorted(params.items()))


def format_report(summary: dict[str, Any]) -> str:
    """A plain-text report of :func:`summarize`'s result."""
    m = summary["metric"]
    lines = [f"sweep report: {summary['db']} ({summary['n']} runs)",
             f"success: the run did not diverge and every channel's {m} is finite and <= the bound B",
             "intervals: Wilson score, 95 %"]
    if not summary["scenarios"]:
        lines.append("no runs in the file")
    for scn, s in summary["scenarios"].items():
        lines += ["", f"{scn}: B = {s['bound']:g} ({s['bound_source']})",
                  f"  {'controller':<14}{'runs':>6}{'success':>9}{'fraction':>10}   {'95 % CI':<16}{'diverged':>9}"]
        for c, st in s["controllers"].items():
            lo, hi = st["ci"]
            lines.append(f"  {c:<14}{st['n']:>6}{st['successes']:>9}{st['fraction']:>10.3f}   "
                         f"{f'[{lo:.3f}, {hi:.3f}]':<16}{st['diverged']:>9}")
        for c, st in s["controllers"].items():
            if not st["worst"]:
                continue
            lines.append(f"  worst runs of {c} (diverged first, then by the largest channel {m}):")
            for w in st["worst"]:
                if w["diverged"]:
                    at = "?" if w["diverged_at"] is None else f"{w['diverged_at']:.4g} s"
                    what = f"diverged at t = {at}" + (f" ({w['diverged_reason']})" if w["diverged_reason"] else "")
                elif w["value"] is None:
                    what = f"{m} undefined"
                else:
                    what = f"{m} = {w['value']:.4g}" + ("" if w["success"] else " > B")
                lines.append(f"    #{w['id']:<6} {what:<46} {_fmt_params(w['params'])}")
    return "\n".join(lines)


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
