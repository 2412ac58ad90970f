"""Each reproducible thesis table: its printed values, and how ours are computed.

The thesis's numbers are references printed *beside* ours, never used as ours. Values the
thesis itself quotes from other papers (Tables 4.3-4.4's PID/GA columns, from Juang et al. [84])
are printed as "quoted", with no number of ours beside them.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mjsmc import metrics as mx
from mjsmc.api import RunResult, run
from mjsmc.errors import ConfigError, ControllerError, DivergenceError
from mjsmc.outputs import output_folders

Run = tuple[str, str]


@dataclass(frozen=True)
class TableSpec:
    """A thesis table: the (scenario, controller) runs behind it and the printed values.

    ``thesis`` maps (scenario, controller, channel, metric) to the printed value of the same
    quantity; ``quoted`` maps (scenario, label, channel, metric) to values the thesis quotes.
    """

    key: str
    title: str
    runs: tuple[tuple[str, str], ...]
    labels: dict[str, str]
    channels: tuple[str, ...]
    metrics: tuple[str, ...]
    thesis: dict[tuple[str, str, str, str], float]
    note: str
    quoted: dict[tuple[str, str, str, str], float] = field(default_factory=dict)

    def channels_of(self, scenario: str) -> tuple[str, ...]:
        """The channels reported for ``scenario``: the table's, or (if it names none) the scenario's."""
        if self.channels:
            return self.channels
        from mjsmc.scenarios import get_scenario

        return get_scenario(scenario).channels


# Table 5.2 (section 5.4.2): IAE, TV (5.48) and 2-norm of the input on 0..10 s every 0.05 s.
# The extracted table lost its IAE column label and garbled the names ("Forg", "Defeort").
_T52 = {
    ("feng", "joint-1"): (14.85, 205.01, 72.22), ("feng", "joint-2"): (7.22, 127.92, 207.79),
    ("defoort", "joint-1"): (7.03, 523.10, 581.98), ("defoort", "joint-2"): (5.01, 563.44, 446.85),
    ("atsm", "joint-1"): (7.01, 114.29, 114.61), ("atsm", "joint-2"): (4.05, 74.02, 140.03),
}
# Table 4.2 (section 4.3.11): rise, settling, peak time [s] and overshoot [%] for the steps.
_T42 = {"yaw": (3.45, 4.60, 5.50, 0.0), "pitch": (2.45, 2.50, 2.95, 2.0)}
# Tables 4.3 / 4.4: error and control index (0..50 s every 0.05 s); columns PID, C-RGA, M-RGA
# (quoted from [84]) and the proposed adaptive SMC.
_T43 = {("trms-step", "yaw"): (81.2, 69.09, 54.52, 45.23), ("trms-step", "pitch"): (40.11, 34.92, 27.46, 23.08),
        ("trms-sine", "yaw"): (23.21, 19.33, 20.92, 32.33), ("trms-sine", "pitch"): (65.74, 51.78, 52.61, 42.20),
        ("trms-square", "yaw"): (150.22, 141.52, 134.03, 83.70), ("trms-square", "pitch"): (112.85, 96.36, 90.21, 45.80)}
_T44 = {("trms-step", "yaw"): (76.71, 51.34, 40.47, 12.45), ("trms-step", "pitch"): (812.36, 701.23, 617.10, 645.98),
        ("trms-sine", "yaw"): (27.41, 20.12, 18.93, 10.68), ("trms-sine", "pitch"): (611.70, 500.2, 501.78, 515.42),
        ("trms-square", "yaw"): (202.0, 171.28, 165.32, 42.34), ("trms-square", "pitch"): (656.37, 591.65, 551.59, 487.29)}
_TRMS_CASES = ("trms-step", "trms-sine", "trms-square")
_QUOTED = ("PID [84]", "C-RGA [84]", "M-RGA [84]")


def _index_table(key: str, title: str, metric: str, values: dict) -> TableSpec:
    return TableSpec(
        key, title, tuple((s, c) for s in _TRMS_CASES for c in ("asmc", "pid")),
        {"asmc": "Adaptive SMC (proposed)", "pid": "PID (ours)"}, ("yaw", "pitch"), (metric,),
        {(s, "asmc", ch, metric): v[3] for (s, ch), v in values.items()},
        "sums over 0..50 s every 0.05 s; the thesis's PID / C-RGA / M-RGA columns are quoted from [84] "
        "without gains and are printed as quoted; our PID has its own stated gains and no thesis value",
        {(s, q, ch, metric): v[i] for (s, ch), v in values.items() for i, q in enumerate(_QUOTED)},
    )


def _printed(scenario: str, metrics: tuple[str, ...], values: dict[str, tuple[float, ...]],
             channel: str = "x1") -> dict[tuple[str, str, str, str], float]:
    """Thesis values of a one-output table: controller -> one printed value per metric."""
    return {(scenario, c, channel, m): v for c, vals in values.items() for m, v in zip(metrics, vals, strict=True)}


_FIG = ("settling_time", "peak_u", "tv")
_FIG_NOTE = ("the thesis shows figures, not numbers, for this case: no thesis value beside ours; settling = time "
             "after which |e| stays within 2 % of |e(0)|, peak |u| and TV (5.48) on the 0.05 s grid, per input")

TABLES: dict[str, TableSpec] = {
    "5.2": TableSpec(
        "5.2", "Table 5.2: comparison of controller performance (two-link manipulator)",
        (("two-link", "feng"), ("two-link", "defoort"), ("two-link", "atsm")),
        {"feng": "Feng et al. [5] NTSM", "defoort": "Defoort et al. [4]", "atsm": "Proposed adaptive TSM"},
        ("joint-1", "joint-2"), ("iae", "tv", "energy"),
        {("two-link", c, ch, m): v for (c, ch), vals in _T52.items() for m, v in zip(("iae", "tv", "energy"), vals)},
        "metrics on 0..10 s every 0.05 s (201 samples); energy = 2-norm of the input sequence",
    ),
    "4.2": TableSpec(
        "4.2", "Table 4.2: transient performance of the TRMS for step input", (("trms-step", "asmc"),),
        {"asmc": "Adaptive SMC (proposed)"}, ("yaw", "pitch"), ("rise_time", "settling_time", "peak_time", "overshoot_pct"),
        {("trms-step", "asmc", ch, m): v for ch, vals in _T42.items()
         for m, v in zip(("rise_time", "settling_time", "peak_time", "overshoot_pct"), vals)},
        "steps 0 -> 1 rad (yaw) and -0.5 -> 0.2 rad (pitch); rise 10-90 %, settling into a 2 % band of the step",
    ),
    "4.5": TableSpec("4.5", "Section 4.5 (Figs. 4.15-4.20): 1-DOF VTOL, nominal and with A, B 25 % larger",
                     (("vtol", "asmc"), ("vtol-mismatch", "asmc"), ("vtol-physical", "asmc"),
                      ("vtol", "smc1"), ("vtol-mismatch", "smc1")),
                     {"asmc": "Adaptive SMC (LESO)", "smc1": "1st-order SMC (ours)"},
                     ("pitch",), ("settling_time", "settling_band", "peak_u", "tv"), {},
                     _FIG_NOTE + "; settling_band = into |e| <= ε/(κ c1) = 0.04 rad, the dead-zone residual of "
                     "(4.22); TV over every 1 ms tick (a coarser grid would hide chattering)"),
    "4.4-aircraft": TableSpec("4.4-aircraft", "Section 4.4 (Figs. 4.8-4.13): VTOL aircraft, x(0) = [2, -2, 1, 1]",
                              (("vtol-aircraft", "proposed"), ("vtol-aircraft", "wen-cheng")),
                              {"proposed": "Adaptive PI surface", "wen-cheng": "Wen & Cheng [3]"},
                              ("x1", "x2", "x3", "x4"), _FIG, {}, _FIG_NOTE),
    "6.1": TableSpec(
        "6.1", "Table 6.1: transient response indices for different values of ξ and t_s (process with delay)",
        (("process-delay", "linear-1"), ("process-delay", "linear-2"), ("process-delay", "linear-3"),
         ("process-delay", "nonlinear")),
        {"linear-1": "linear ξ=0.4 ts=3.5", "linear-2": "linear ξ=0.5 ts=3.0",
         "linear-3": "linear ξ=0.7 ts=2.5", "nonlinear": "nonlinear (proposed)"},
        ("x1",), ("overshoot_pct", "settling_time"),
        _printed("process-delay", ("overshoot_pct", "settling_time"),
                 {"linear-1": (24.0, 3.5), "linear-2": (8.0, 3.0), "linear-3": (5.0, 2.5), "nonlinear": (0.0, 1.1)}),
        "unit step of y = x1 from x(0) = 0; overshoot in % of the step, settling into a 2 % band",
    ),
    "6.2": TableSpec(
        "6.2", "Table 6.2: input performance comparison (ship roll stabilisation, section 6.2.4)",
        (("ship-roll", "nonlinear"), ("ship-roll", "nonlinear-6.9")),
        {"nonlinear": "proposed, P printed (6.40)", "nonlinear-6.9": "proposed, P from (6.9)"},
        ("x1",), ("tv", "energy", "overshoot_pct", "settling_time"),
        _printed("ship-roll", ("tv", "energy"), {"nonlinear": (8.35, 52.18), "nonlinear-6.9": (8.35, 52.18)}),
        "TV (6.42) and 2-norm energy of u over 0..5 s every 0.01 s; overshoot and 2 % settling of x1 from 0.1 to 0 "
        "(no thesis value); Fulwani et al.'s controller [6] is not given in the thesis: its row is quoted",
        {("ship-roll", "Fulwani et al. [6]", "x1", "tv"): 137.31, ("ship-roll", "Fulwani et al. [6]", "x1", "energy"): 86.72},
    ),
    "6.4": TableSpec(
        "6.4", "Table 6.4: transient response indices for different ξ and t_s (SISO (6.77), discrete, τ = 0.01 s)",
        (("discrete-siso", "ism-1"), ("discrete-siso", "ism-2"), ("discrete-siso", "ism-3"), ("discrete-siso", "cnf-ism")),
        {"ism-1": "discrete ISM ξ=0.57 ts=0.42", "ism-2": "discrete ISM ξ=0.60 ts=0.40",
         "ism-3": "discrete ISM ξ=0.65 ts=0.37", "cnf-ism": "discrete CNF-ISM (proposed)"},
        ("x1",), ("overshoot_pct", "settling_time", "energy"),
        {**_printed("discrete-siso", ("overshoot_pct", "settling_time"),
                    {"ism-1": (20.0, 0.42), "ism-2": (17.0, 0.37), "ism-3": (13.0, 0.34), "cnf-ism": (1.0, 0.12)}),
         ("discrete-siso", "cnf-ism", "x1", "energy"): 43.65, ("discrete-siso", "ism-1", "x1", "energy"): 43.44},
        "x1 from -1 to 0; overshoot in % of the step, settling into 2 %; energy = 2-norm of u(k) over 0..2 s "
        "(thesis: 'energy norm of the input', section 6.3.4.1, for CNF-ISM and the ξ = 0.57 ISM)",
    ),
    "6.5": TableSpec(
        "6.5", "Table 6.5: transient performance comparison (MIMO (6.90), discrete, τ = 0.001 s)",
        (("discrete-mimo", "abidi-ism"), ("discrete-mimo", "cnf-ism")),
        {"abidi-ism": "discrete ISM (Abidi [7])", "cnf-ism": "discrete CNF-ISM (proposed)"},
        ("x1",), ("rise_time", "overshoot_pct", "settling_time", "energy", "energy_all"),
        {**_printed("discrete-mimo", ("rise_time", "overshoot_pct", "settling_time"),
                    {"abidi-ism": (0.48, 0.0, 0.80), "cnf-ism": (0.23, 0.0, 0.35)}),
         ("discrete-mimo", "cnf-ism", "u", "energy_all"): 205.17, ("discrete-mimo", "abidi-ism", "u", "energy_all"): 203.76},
        "x1 from 1 to 0 (y = x1 assumed, notes 6-5); rise 10-90 %, settling into 2 %; energy per input and "
        "energy_all = 2-norm of (u1, u2) over 0..1.5 s (the thesis quotes one 'energy norm' per controller); "
        "Abidi et al.'s own nominal gain is not given: ours is (6.57) with the thesis's K and G (notes 6-16)",
    ),
    "6.3": TableSpec(
        "6.3", "Table 6.3: transient response indices and input performance, triple integrator (6.43)",
        (("triple-nonlinear", "defoort"), ("triple-nonlinear", "nonlinear")),
        {"defoort": "Defoort et al. [4]", "nonlinear": "nonlinear (proposed)"},
        ("x1",), ("overshoot_pct", "settling_time", "tv", "energy"),
        _printed("triple-nonlinear", ("overshoot_pct", "settling_time", "tv", "energy"),
                 {"defoort": (12.0, 7.5, 642.05, 41.79), "nonlinear": (0.0, 2.0, 35.61, 41.07)}),
        "x1 from 1 to 0; overshoot in % of the step, settling into 2 %; TV (5.48) and energy (2-norm of u) "
        "over 0..20 s every 0.01 s",
    ),
    "3.4": TableSpec("3.4", "Section 3.4 (Figs. 3.1-3.8): triple integrator (3.26) and inverted pendulum (3.27)",
                     (("integral-triple", "adaptive-ism"), ("integral-triple", "defoort-ism"),
                      ("pendulum", "adaptive-ism"), ("pendulum", "defoort-ism")),
                     {"adaptive-ism": "Adaptive integral SMC", "defoort-ism": "Defoort ISM (3.13)"},
                     (), ("max_error_after_transient", "peak_u", "tv"), {},
                     "the thesis shows figures, not numbers, for section 3.4: no thesis value beside ours; max |e| "
                     "after the transient (5 s triple integrator, 2 s pendulum), peak |u| and TV (5.48) on the 0.05 s "
                     "grid"),
    "5.3": TableSpec("5.3", "Section 5.3 (Figs. 5.1-5.3): triple integrator (5.21), adaptive TSM vs Defoort et al.",
                     (("triple-integrator", "atsm"), ("triple-integrator", "defoort")),
                     {"atsm": "Adaptive TSM (proposed)", "defoort": "Defoort et al. [4]"},
                     ("x1", "x2", "x3"), _FIG, {}, _FIG_NOTE),
    "4.3": _index_table("4.3", "Table 4.3: comparison of error index (TRMS)", "error_index", _T43),
    "4.4": _index_table("4.4", "Table 4.4: comparison of control index (TRMS)", "control_index", _T44),
}


def table_keys() -> list[str]:
    """The reproducible tables' keys in chapter order (3.4, 4.2, …, 4.4-aircraft, …, 6.5)."""
    def order(key: str) -> tuple:
        number, _, suffix = key.partition("-")
        return (*(int(x) for x in number.split(".")), suffix)

    return sorted(TABLES, key=order)


def _table(key: str) -> TableSpec:
    spec = TABLES.get(key)
    if spec is None:
        raise ConfigError(f"unknown table {key!r}; reproducible: {', '.join(table_keys())}")
    return spec


def table_runs(key: str, plots: bool = False) -> tuple[Run, ...]:
    """The (scenario, controller) runs ``reproduce(key)`` makes, in its order: the table's, then
    (``plots``) those only its figures need."""
    spec = _table(key)
    if not plots:
        return spec.runs
    from mjsmc import figures

    return (*spec.runs, *figures.extra_runs(key, spec.runs))


def table_rows(key: str, results: Mapping[Run, RunResult]) -> list[dict]:
    """The rows of table ``key`` from its runs' results ((scenario, controller) -> RunResult; runs
    the table does not make are ignored): what :func:`reproduce` returns."""
    spec = _table(key)
    rows = []
    for scenario, ctrl in spec.runs:
        res = results[(scenario, ctrl)]
        values = dict(res.metrics)
        if "rise_time" in spec.metrics or "overshoot_pct" in spec.metrics:
            values.update(mx.transient_indices(res.trace, res.data["metrics"].get("band", 0.02)))
        elif "peak_u" in spec.metrics:
            values.update(mx.regulation_indices(res.trace, res.data["metrics"].get("band_abs")))
        if "energy_all" in spec.metrics:     # the 2-norm of every input's sequence together
            values["energy_all"] = np.sqrt(np.sum(np.atleast_2d(values["energy"]) ** 2, axis=-1, keepdims=True))
        channels = spec.channels_of(scenario)
        for j, ch in enumerate(channels):
            for m in spec.metrics:
                v = np.atleast_1d(values[m][0])
                input_metric = m in ("tv", "energy", "control_index", "peak_u")
                if m == "energy_all":
                    cols = [(0, "u")] if j == 0 else []
                elif input_metric and v.size != len(channels):     # per input u1, u2, ..., listed once
                    cols = [(i, f"u{i + 1}") for i in range(v.size)] if j == 0 else []
                else:
                    cols = [(j, ch)] if j < v.size else []
                for i, label_ch in cols:
                    ours = float(v[i]) if np.isfinite(v[i]) else None     # None: undefined (e.g. never settles)
                    thesis = spec.thesis.get((scenario, ctrl, label_ch, m))
                    rel = None if thesis in (None, 0.0) or ours is None else (ours - thesis) / thesis
                    rows.append({"scenario": scenario, "controller": ctrl, "label": spec.labels[ctrl],
                                 "channel": label_ch, "metric": m, "ours": ours, "thesis": thesis, "rel_diff": rel,
                                 "quoted": False})
    for (scenario, label, ch, m), v in spec.quoted.items():
        rows.append({"scenario": scenario, "controller": None, "label": label, "channel": ch, "metric": m,
                     "ours": None, "thesis": v, "rel_diff": None, "quoted": True})
    return rows


def rrd_path(rrd_dir: str | Path, run_: Run) -> Path:
    """Where the recording of ``run_`` goes: ``rrd_dir/<scenario>-<controller>.rrd``."""
    return Path(rrd_dir) / f"{run_[0]}-{run_[1]}.rrd"


def _run_case(run_: Run, overrides: dict | None, rrd_dir: str | Path | None) -> RunResult:
    rrd = None
    if rrd_dir is not None:
        Path(rrd_dir).mkdir(parents=True, exist_ok=True)
        rrd = rrd_path(rrd_dir, run_)
    return run(run_[0], run_[1], overrides=overrides, rrd=rrd)


def reproduce(key: str, rrd_dir: str | Path | None = None, overrides: dict | None = None,
              plots_dir: str | Path | None = None) -> list[dict]:
    """Run every case of table ``key``; rows of {scenario, controller, channel, metric, ours, thesis}.

    Quoted reference values come as rows with ``ours = None`` and ``quoted = True``. With
    ``plots_dir``, the table's thesis figures are written there as ``fig-<number>.png``
    (:mod:`mjsmc.figures`); runs only the figures need are run too, and give no rows.
    :func:`reproduce_all` makes several tables' runs once each, on a process pool."""
    _table(key)
    output_folders(rrd_dir, plots_dir)           # before any run
    if plots_dir is not None:
        from mjsmc import figures

        figures.check_plotting(key)          # before any run: matplotlib installed, figures registered
    results = {r: _run_case(r, overrides, rrd_dir) for r in table_runs(key, plots_dir is not None)}
    rows = table_rows(key, results)
    if plots_dir is not None:
        figures.make_figures(key, results, plots_dir)
    return rows


def format_table(key: str, rows: list[dict]) -> str:
    """A plain-text table of ours beside the thesis's with the relative difference."""
    spec = TABLES[key]
    mw = max([15] + [len(r["metric"]) + 2 for r in rows])
    cw = max([17] + [len(r["scenario"]) + 2 for r in rows])
    lw = max([25] + [len(r["label"]) + 2 for r in rows])
    head = f"{'case':<{cw}}{'controller':<{lw}}{'channel':<9}{'metric':<{mw}}{'ours':>10}{'thesis':>10}{'diff':>8}"
    lines = [spec.title, f"({spec.note})", head, "-" * len(head)]
    for r in rows:
        ours = "quoted" if r["quoted"] else ("n/a" if r["ours"] is None else f"{r['ours']:.2f}")
        thesis = "-" if r["thesis"] is None else f"{r['thesis']:.2f}"
        diff = "" if r["rel_diff"] is None else f"{100 * r['rel_diff']:.0f}%"
        lines.append(f"{r['scenario']:<{cw}}{r['label']:<{lw}}{r['channel']:<9}{r['metric']:<{mw}}{ours:>10}{thesis:>10}{diff:>8}")
    return "\n".join(lines)


# --------------------------------------------------------------------------- every table at once

@dataclass(frozen=True)
class Plan:
    """The runs of several tables (``reproduce all``), each distinct run made once.

    ``keys``: the tables, in chapter order; ``needs``: each table's runs, as :func:`reproduce`
    makes them (with ``plots``, the figure-only runs too); ``runs``: the distinct runs, in order
    of first need; ``cost``: each run's estimated CPU cost (:func:`run_cost`); ``figures``: each
    table's figures (with ``plots``; a figure several tables share is drawn once).
    """

    keys: tuple[str, ...]
    needs: dict[str, tuple[Run, ...]]
    runs: tuple[Run, ...]
    cost: dict[Run, float]
    figures: dict[str, tuple] = field(default_factory=dict)

    @property
    def total(self) -> int:
        """Runs the tables would make one by one (a run two tables share counted twice)."""
        return sum(len(v) for v in self.needs.values())

    def shared(self, key: str) -> int:
        """How many runs of table ``key`` another table of the plan needs too."""
        return sum(any(r in self.needs[k] for k in self.keys if k != key) for r in self.needs[key])


def run_cost(run_: Run, overrides: dict | None = None) -> float:
    """A cheap estimate of a run's CPU time, in arbitrary units: control ticks × (10 + physics
    substeps). Measured on the reproduce runs, one control tick (controller, loop, metrics)
    costs about as much as ten MuJoCo physics steps; a state-space plant counts one substep."""
    from mjsmc.scenarios import get_scenario

    loop = get_scenario(run_[0]).data_for(run_[1], overrides)["loop"]
    try:
        return float(loop["duration"]) * float(loop["control_rate"]) * (10 + int(loop.get("substeps") or 1))
    except (TypeError, ValueError):      # a bad loop value: the run itself reports it
        return 0.0


def plan_all(keys: Sequence[str] | None = None, plots: bool = False, overrides: dict | None = None) -> Plan:
    """The plan of ``reproduce all`` (``keys``: a subset of the tables; default every table): each
    table's runs and the distinct ones. Unknown keys and overrides raise ConfigError here."""
    wanted = table_keys() if keys is None else [_table(k).key for k in keys]
    ordered = tuple(k for k in table_keys() if k in wanted)           # chapter order, each once
    needs = {k: table_runs(k, plots) for k in ordered}
    runs = tuple(dict.fromkeys(r for k in ordered for r in needs[k]))
    cost = {r: run_cost(r, overrides) for r in runs}
    figs = {}
    if plots:
        from mjsmc import figures

        figs = {k: figures.figures_for(k) for k in ordered}
    return Plan(ordered, needs, runs, cost, figs)


def check_jobs(jobs: int | None) -> int:
    """The process count of ``reproduce all`` (None: every core); ConfigError unless a positive integer."""
    if jobs is None:
        from mjsmc.sweep.execute import default_workers

        return default_workers()
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ConfigError(f"--jobs must be a positive integer, got {jobs!r}")
    return jobs


def reproduce_all(keys: Sequence[str] | None = None, *, jobs: int | None = None, rrd_dir: str | Path | None = None,
                  overrides: dict | None = None, plots_dir: str | Path | None = None,
                  progress: Callable[[str], None] | None = None) -> dict[str, list[dict]]:
    """Every table (or ``keys``), each distinct run made once: {table: rows} in chapter order, each
    rows list equal to :func:`reproduce`'s for that table.

    ``jobs`` processes (default: every core) run the distinct runs, longest first (``jobs=1``: in
    this process, in chapter order); a run is deterministic, so the rows do not depend on ``jobs``.
    ``progress(line)`` is called as each table is done: its runs made and (``plots_dir``) its
    figures written. ``rrd_dir`` gets one recording per distinct run, named as :func:`reproduce`
    names them. Bad input raises ConfigError before any run."""
    jobs = check_jobs(jobs)
    output_folders(rrd_dir, plots_dir)           # before any run
    plan = plan_all(keys, plots_dir is not None, overrides)
    if plots_dir is not None:
        from mjsmc import figures

        for k in plan.keys:
            figures.check_plotting(k)
    book = _Book(plan, plots_dir, progress)
    if jobs == 1 or len(plan.runs) <= 1:
        for r in plan.runs:
            book.run_done(r, _run_case(r, overrides, rrd_dir))
    else:
        _pool(plan, min(jobs, len(plan.runs)), overrides, rrd_dir, book)
    return {k: book.rows[k] for k in plan.keys}


class _Book:
    """reproduce_all's bookkeeping in the calling process: results as they arrive; a table's rows
    (and figures) as soon as its runs are in; a result dropped once every table using it is done."""

    def __init__(self, plan: Plan, plots_dir: str | Path | None, progress: Callable[[str], None] | None) -> None:
        self.plan, self.plots_dir, self.progress = plan, plots_dir, progress
        self.results: dict[Run, RunResult] = {}
        self.rows: dict[str, list[dict]] = {}
        self.waiting = {k: set(plan.needs[k]) for k in plan.keys}
        self.drawn: set = set()
        self.t0 = time.perf_counter()

    def run_done(self, run_: Run, res: RunResult) -> None:
        self.results[run_] = res
        for k in self.plan.keys:
            if run_ in self.waiting[k]:
                self.waiting[k].discard(run_)
                if not self.waiting[k]:
                    self._finish(k)

    def _finish(self, key: str) -> None:
        self.rows[key] = table_rows(key, self.results)
        if self.plots_dir is not None:
            from mjsmc import figures

            for spec in self.plan.figures[key]:
                if spec not in self.drawn:          # Tables 4.2-4.4 share the TRMS figures
                    figures.draw_figure(spec, self.results, self.plots_dir)
                    self.drawn.add(spec)
        for r in self.plan.needs[key]:
            if all(k in self.rows for k in self.plan.keys if r in self.plan.needs[k]):
                self.results.pop(r, None)
        if self.progress is not None:
            n = len(self.plan.needs[key])
            self.progress(f"[{len(self.rows)}/{len(self.plan.keys)}] {key} done ({n} run{'s' * (n != 1)}, "
                          f"{self.plan.shared(key)} shared) {time.perf_counter() - self.t0:.1f} s")


def _pool(plan: Plan, workers: int, overrides: dict | None, rrd_dir: str | Path | None, book: _Book) -> None:
    """The distinct runs on a spawn process pool, longest first; results handed to ``book`` here."""
    from mjsmc.sweep.execute import spawn_pool

    order = sorted(plan.runs, key=lambda r: -plan.cost[r])             # stable: ties in chapter order
    spawn_pool([(r, _worker_run, (r, overrides, rrd_dir)) for r in order], workers, _worker_init,
               lambda r, res: book.run_done(r, _unwrap(res)))


def _worker_init() -> None:
    """Pool worker: Ctrl-C goes to the parent only; one MuJoCo thread; installed plug-ins loaded."""
    import signal

    from mjsmc import plant
    from mjsmc.plugins import discover

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    plant.BATCH_THREADS = 1
    discover()


def _worker_run(run_: Run, overrides: dict | None, rrd_dir: str | Path | None):
    """One run in a worker: (result, None), or (None, the failure) for the parent to raise (a
    DivergenceError does not survive pickling as itself)."""
    try:
        return _run_case(run_, overrides, rrd_dir), None
    except DivergenceError as exc:
        return None, ("diverged", exc.t, exc.member, exc.state, exc.reason)
    except ControllerError as exc:
        return None, ("controller", str(exc))


def _unwrap(out) -> RunResult:
    res, err = out
    if err is None:
        return res
    if err[0] == "diverged":
        raise DivergenceError(*err[1:])
    raise ControllerError(err[1])
