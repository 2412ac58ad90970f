"""The same case run with each controller, side by side: ``mjsmc compare``.

Every controller runs on the same scenario with the same overrides (built by ``Scenario.setup``
and run by :func:`mjsmc.api.execute`, as ``mjsmc run`` does, so each value is bit for bit the one
``mjsmc run`` gives). Per controller and channel: IAE,
TV, energy, error and control index, max |e| after the transient and, for a set-point case
(a constant reference with a step on the channel), overshoot, rise and settling time. Each
(metric, channel) row orders the controllers best first (smaller is better; overshoot by its
absolute value; ties keep the given order; undefined last). Optional overlaid figures of the
tracked outputs and of the inputs, and one Rerun recording per controller.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mjsmc import metrics as mx
from mjsmc.api import RunResult, execute
from mjsmc.errors import ConfigError

RUN_METRICS = ("iae", "tv", "energy", "error_index", "control_index", "max_error_after_transient")
STEP_METRICS = ("overshoot_pct", "rise_time", "settling_time")
INPUT_METRICS = ("tv", "energy", "control_index")


@dataclass
class ComparisonResult:
    """The runs of one comparison, its rows (metric, channel, values per controller, order) and
    the figures written (empty without ``plots_dir``)."""

    scenario: str
    controllers: tuple[str, ...]
    overrides: dict[str, Any]
    results: dict[str, RunResult]
    rows: list[dict]
    figures: list[Path]

    def to_json(self) -> dict[str, Any]:
        """The JSON object ``mjsmc compare --json`` prints."""
        return {"scenario": self.scenario, "controllers": list(self.controllers), "overrides": dict(self.overrides),
                "rows": [{"metric": r["metric"], "channel": r["channel"], "values": dict(r["values"]),
                          "order": list(r["order"])} for r in self.rows]}


def _number(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _score(metric: str, v: float | None) -> tuple[int, float]:
    """The sort key of a value: smaller is better (overshoot by |value|), undefined last."""
    if v is None:
        return (1, 0.0)
    return (0, abs(v) if metric == "overshoot_pct" else v)


def order_of(values: dict[str, float | None], metric: str) -> list[str]:
    """The controllers best first: smaller is better (overshoot by |value|), ties in the given
    order, undefined (None) last."""
    return sorted(values, key=lambda c: _score(metric, values[c]))   # stable: ties keep the given order


def _validate(scenario: str, controllers, overrides: dict, plots: bool):
    from mjsmc.scenarios import get_scenario

    scn = get_scenario(scenario)
    if controllers is None:
        ctrls = scn.controllers
    else:
        ctrls = tuple(controllers)
        if not ctrls:
            raise ConfigError("compare needs at least one controller")
        ctrls = tuple(scn.resolve_controller(c) for c in ctrls)
    if len(set(ctrls)) != len(ctrls):
        raise ConfigError(f"--controller repeats a name: {', '.join(ctrls)}")
    gains = sorted(k for k in overrides if k.startswith("controller."))
    if gains and len(ctrls) > 1:
        raise ConfigError(f"{gains[0]!r} sets a gain of one controller, and each controller has its own gains; "
                          "compare without controller.* overrides or with one controller")
    setups = {c: scn.setup(None, c, overrides) for c in ctrls}   # every value checked, before any run
    if plots:
        from mjsmc.figures import _import_matplotlib

        _import_matplotlib()                 # ConfigError(PLOTS_HINT) if matplotlib is missing
    return scn, setups


def _set_point_channels(res: RunResult) -> list[bool]:
    """Per channel: the reference is constant over the run and the output starts off it (a step)."""
    q, q_d = res.trace["q"][:, 0], res.trace["q_d"][:, 0]
    return [bool(np.all(q_d[:, j] == q_d[0, j]) and q[0, j] != q_d[-1, j]) for j in range(q.shape[1])]


def _rows(channels: tuple[str, ...], ctrls: tuple[str, ...], results: dict[str, RunResult]) -> list[dict]:
    values: dict[str, dict] = {}
    step = _set_point_channels(results[ctrls[0]])        # the same reference and initial state for every run
    metrics = RUN_METRICS + (STEP_METRICS if any(step) else ())
    for c in ctrls:
        res = results[c]
        vals = {k: np.atleast_1d(res.metrics[k][0]) for k in RUN_METRICS}
        if any(step):
            ti = mx.transient_indices(res.trace, res.data["metrics"].get("band", 0.02))
            for k in STEP_METRICS:
                vals[k] = np.array([ti[k][0, j] if step[j] else np.nan for j in range(len(channels))])
        values[c] = vals
    rows = []
    for m in metrics:
        size = values[ctrls[0]][m].size
        if m in INPUT_METRICS and size != len(channels):  # fewer inputs than outputs: per input u1..um
            labels = [f"u{i + 1}" for i in range(size)]
        else:
            labels = list(channels)
        for i, ch in enumerate(labels):
            vals = {c: _number(values[c][m][i]) for c in ctrls}
            rows.append({"metric": m, "channel": ch, "values": vals, "order": order_of(vals, m)})
    return rows


def figure_paths(scenario: str, plots_dir: str | Path) -> list[Path]:
    """Where :func:`compare` writes its two figures."""
    return [Path(plots_dir) / f"compare-{scenario}-{what}.png" for what in ("output", "input")]


def _draw(scenario: str, ctrls: tuple[str, ...], results: dict[str, RunResult], signal: str, names: list[str],
          title: str, path: Path) -> None:
    from mjsmc.figures import DPI, _import_matplotlib

    style, Figure, FigureCanvasAgg = _import_matplotlib()
    first = results[ctrls[0]].trace
    n = first[signal].shape[2]
    with style.context("default"):         # the same look whatever the user's matplotlibrc
        fig = Figure(figsize=(8.0, 1.0 + 2.1 * n), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
        for j, ax in enumerate(axes):
            for i, c in enumerate(ctrls):
                tr = results[c].trace
                ax.plot(tr.t, tr[signal][:, 0, j], linestyle="-" if i == 0 else "--", color=f"C{i}",
                        linewidth=1.3 if i == 0 else 1.0, label=c, zorder=2.5 if i == 0 else 2.0,
                        drawstyle="steps-post" if signal == "u" else "default")   # u is held over a tick
            if signal == "q":
                ax.plot(first.t, first["q_d"][:, 0, j], linestyle=":", color="k", linewidth=1.3,
                        label="reference", zorder=3.0)
            ax.set_ylabel(names[j])
            ax.grid(True, alpha=0.3)
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)
        axes[0].set_xlim(0.0, max(float(results[c].trace.t[-1]) for c in ctrls) or 1.0)
        axes[-1].set_xlabel("time t [s]")
        fig.suptitle(f"{scenario}: {title}, {', '.join(ctrls)}", fontsize="medium")
        fig.savefig(path, dpi=DPI, metadata={"Software": None})     # no version: deterministic bytes


def compare(scenario: str, controllers: list[str] | tuple[str, ...] | None = None,
            overrides: dict[str, Any] | None = None, rrd_dir: str | Path | None = None,
            plots_dir: str | Path | None = None) -> ComparisonResult:
    """Run ``scenario`` with each of ``controllers`` (default: all of the scenario's) on the same
    case (the same ``overrides``); the side-by-side rows, ordered per metric.

    Everything is checked before any run starts or any file is written: unknown names, a
    repeated controller, ``controller.*`` overrides with more than one controller, every
    override with every controller, and matplotlib when ``plots_dir`` is given. With
    ``rrd_dir``, one recording per controller, ``<scenario>-<controller>.rrd``; with
    ``plots_dir``, ``compare-<scenario>-output.png`` and ``compare-<scenario>-input.png``."""
    from mjsmc.outputs import output_folders

    overrides = dict(overrides or {})
    output_folders(rrd_dir, plots_dir)
    scn, setups = _validate(scenario, controllers, overrides, plots_dir is not None)
    ctrls = tuple(setups)
    if rrd_dir is not None:
        Path(rrd_dir).mkdir(parents=True, exist_ok=True)
    results = {}
    for c, setup in setups.items():              # the validated cases themselves are run
        results[c] = execute(setup, None if rrd_dir is None else Path(rrd_dir) / f"{scn.name}-{c}.rrd")
    rows = _rows(scn.channels, ctrls, results)
    paths: list[Path] = []
    if plots_dir is not None:
        Path(plots_dir).mkdir(parents=True, exist_ok=True)
        out_path, in_path = figure_paths(scn.name, plots_dir)
        nu = results[ctrls[0]].trace["u"].shape[2]
        _draw(scn.name, ctrls, results, "q", list(scn.channels), "tracked outputs", out_path)
        _draw(scn.name, ctrls, results, "u", [f"u{i + 1}" for i in range(nu)], "inputs", in_path)
        paths = [out_path, in_path]
    return ComparisonResult(scn.name, ctrls, overrides, results, rows, paths)


def _fmt(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.6g}"


def format_comparison(result: ComparisonResult) -> str:
    """A plain-text table: one row per (metric, channel), one column per controller, and the
    best controller (tied best joined by '=')."""
    ctrls = result.controllers
    mw = max([27] + [len(r["metric"]) + 2 for r in result.rows])
    chw = max([10] + [len(r["channel"]) + 2 for r in result.rows])
    cw = [max(13, len(c) + 2) for c in ctrls]
    sets = ", ".join(f"{k}={v!r}" for k, v in result.overrides.items())
    head = f"{'metric':<{mw}}{'channel':<{chw}}" + "".join(f"{c:>{w}}" for c, w in zip(ctrls, cw)) + "  best"
    lines = [f"{result.scenario}: {', '.join(ctrls)} on the same case" + (f" ({sets})" if sets else ""),
             "(smaller is better; overshoot by its absolute value; n/a: undefined)", head, "-" * len(head)]
    for r in result.rows:
        vals, order = r["values"], r["order"]
        top = _score(r["metric"], vals[order[0]])
        best = "-" if vals[order[0]] is None else "=".join(c for c in order if _score(r["metric"], vals[c]) == top)
        lines.append(f"{r['metric']:<{mw}}{r['channel']:<{chw}}"
                     + "".join(f"{_fmt(vals[c]):>{w}}" for c, w in zip(ctrls, cw)) + f"  {best}")
    return "\n".join(lines)
