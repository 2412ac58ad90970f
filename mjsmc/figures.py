"""The thesis's figures, redrawn from our runs: one PNG per thesis figure (``fig-<number>.png``).

``FIGURES`` maps a reproduce table key (:data:`mjsmc.reproduce.TABLES`) to the figures of the
scenarios that table runs. A figure is data: its thesis number, a short caption and panels
(stacked axes over time); a panel holds curves, each some columns of one signal of one
(scenario, controller) run. Like the thesis, the proposed controller is solid and a baseline
dashed; references are black dotted. ``EXTRA_RUNS`` names runs a table does not run for its
numbers but its figures need (run only when figures are requested).

Adding a table's figures is a registry entry: a tuple of ``FigureSpec`` under the table's key
(the helpers ``_overlay``, ``_tracking``, ``_states_and_input`` ... build the usual panels), plus
any ``EXTRA_RUNS``; ``tests/test_figures.py`` fails for a table without figures.

matplotlib (the ``plots`` extra) is imported only when figures are drawn, with the Agg canvas;
the output is deterministic (no timestamp or software version in the PNG metadata).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path

from mjsmc.errors import ConfigError

PLOTS_HINT = "figures need matplotlib: pip install 'mjsmc[plots]'"
DPI = 100
PROPOSED, BASELINE, REFERENCE = "-", "--", ":"
_ZORDER = {BASELINE: 2.0, PROPOSED: 2.5, REFERENCE: 3.0}

Run = tuple[str, str]


@dataclass(frozen=True)
class Curve:
    """Columns of one signal of one run, each drawn as a line.

    ``columns`` None draws every column; ``names`` are the legend names of the drawn columns
    (default: the trace's channel names); ``label`` is appended to each name (e.g. the
    controller); ``color`` None gives column j the colour ``C<j>`` so that a channel keeps its
    colour across the runs of an overlay; ``steps`` draws a sampled signal held between ticks.
    """

    run: Run
    signal: str
    columns: tuple[int, ...] | None = None
    names: tuple[str, ...] | None = None
    label: str = ""
    style: str = PROPOSED
    color: str | None = None
    steps: bool = False

    def __post_init__(self) -> None:
        if self.style not in _ZORDER:
            raise ValueError(f"unknown line style {self.style!r}")
        if self.names is not None and self.columns is not None and len(self.names) != len(self.columns):
            raise ValueError(f"{self.signal}: {len(self.names)} names for {len(self.columns)} columns")


@dataclass(frozen=True)
class Panel:
    """One axes: a y label (with units where known), its curves and an optional shaded time span."""

    ylabel: str
    curves: tuple[Curve, ...]
    shade: tuple[float, float] | None = None


@dataclass(frozen=True)
class FigureSpec:
    """A thesis figure: its number (``"5.7"``), short caption and panels, top to bottom."""

    number: str
    caption: str
    panels: tuple[Panel, ...]

    @property
    def filename(self) -> str:
        return f"fig-{self.number}.png"

    @property
    def runs(self) -> tuple[Run, ...]:
        """The (scenario, controller) runs the figure draws, in first-use order."""
        return tuple(dict.fromkeys(c.run for p in self.panels for c in p.curves))

    @property
    def title(self) -> str:
        return f"Fig. {self.number} (ours): {self.caption}"


# --------------------------------------------------------------------------- building blocks


def _sub(name: str, n: int) -> tuple[str, ...]:
    """("$x_1$", ..., "$x_n$")."""
    return tuple(f"${name}_{{{j + 1}}}$" for j in range(n))


def _ref(run: Run, col: int = 0, name: str = "reference") -> Curve:
    return Curve(run, "q_d", (col,), (name,), style=REFERENCE, color="k")


def _one(run: Run, signal: str, name: str, col: int = 0, label: str = "", color: str | None = "C0") -> Curve:
    return Curve(run, signal, (col,), (name,), label, PROPOSED, color)


def _overlay(signal: str, col: int, proposed: tuple[Run, str], *baselines: tuple[Run, str]) -> tuple[Curve, ...]:
    """Column ``col`` of ``signal``: the proposed run solid (C0), each baseline dashed (C1, C2, ...)."""
    (run, label), curves = proposed, []
    curves.append(Curve(run, signal, (col,), (label,), color="C0"))
    for i, (b, blabel) in enumerate(baselines):
        curves.append(Curve(b, signal, (col,), (blabel,), style=BASELINE, color=f"C{i + 1}"))
    return tuple(curves)


def _tracking(run: Run, ylabel: str, col: int, name: str, ref_name: str = "reference") -> Panel:
    """Output ``col`` of ``run`` against its reference."""
    return Panel(ylabel, (_one(run, "q", name, col), _ref(run, col, ref_name)))


# --------------------------------------------------------------------------- chapter 3

_IT, _ITD = ("integral-triple", "adaptive-ism"), ("integral-triple", "defoort-ism")
_PE, _PED = ("pendulum", "adaptive-ism"), ("pendulum", "defoort-ism")
_ISM, _DISM = "proposed (3.22)", "Defoort ISM (3.13)"

_FIGS_3 = (
    FigureSpec("3.1", "State response with the proposed control law (3.22)", (
        Panel("state x", (Curve(_IT, "q", None, _sub("x", 3), _ISM),
                          Curve(_ITD, "q", None, _sub("x", 3), _DISM, BASELINE))),)),
    FigureSpec("3.2", "Control input with the proposed control law (3.22)", (
        Panel("input u", _overlay("u", 0, (_IT, _ISM), (_ITD, _DISM))),)),
    FigureSpec("3.3", "Sliding surface with the proposed control law (3.22)", (
        Panel("sliding surface s", _overlay("ctrl/s", 0, (_IT, _ISM), (_ITD, _DISM))),)),
    FigureSpec("3.4", "Estimated adaptive gain with the proposed control law (3.22)", (
        Panel(r"$\hat{T}$", (_one(_IT, "ctrl/T_hat", r"$\hat{T}$", label=_ISM),)),)),
    FigureSpec("3.5", "System output with the proposed control law (3.22)", (
        Panel("pole angle $x_1$ [rad]", (*_overlay("q", 0, (_PE, _ISM), (_PED, _DISM)),
                                         _ref(_PE, 0, r"$x_d = \sin(0.5\pi t)$"))),)),
    FigureSpec("3.6", "Control input with the proposed control law (3.22)", (
        Panel("cart force u [N]", _overlay("u", 0, (_PE, _ISM), (_PED, _DISM))),)),
    FigureSpec("3.7", "Sliding manifold with the proposed control law (3.22)", (
        Panel(r"sliding manifold $\sigma$", (_one(_PE, "ctrl/sigma", r"$\sigma = \dot{s} + \kappa s$", label=_ISM),)),)),
    FigureSpec("3.8", "Estimated adaptive gain with the proposed control law (3.22)", (
        Panel(r"$\hat{T}$", (_one(_PE, "ctrl/T_hat", r"$\hat{T}$", label=_ISM),)),)),
)

# --------------------------------------------------------------------------- chapter 4

_TRMS_STEP, _TRMS_SQUARE = ("trms-step", "asmc"), ("trms-square", "asmc")
_TRMS_SINE, _TRMS_DIST = ("trms-sine", "asmc"), ("trms-disturbance", "asmc")


def _trms_response(run: Run, shade: tuple[float, float] | None = None) -> tuple[Panel, ...]:
    """Yaw and pitch against their references and both input voltages (Figs. 4.2, 4.4-4.6)."""
    return (Panel("yaw $x_1$ [rad]", (_one(run, "q", "yaw", 0), _ref(run, 0)), shade),
            Panel("pitch $x_2$ [rad]", (_one(run, "q", "pitch", 1), _ref(run, 1)), shade),
            Panel("input [V]", (Curve(run, "u", (0, 1), ("$u_h$", "$u_v$")),), shade))


_FIG_4_2 = FigureSpec("4.2", "Step response of the TRMS, proposed adaptive SMC", _trms_response(_TRMS_STEP))
_FIG_4_3 = FigureSpec("4.3", "Adaptive gains of the proposed adaptive SMC (step)", (
    Panel(r"$\hat{T}$", (Curve(_TRMS_STEP, "ctrl/T_hat", (0, 1), (r"$\hat{T}_h$", r"$\hat{T}_v$")),)),))
_FIG_4_4 = FigureSpec("4.4", "Square wave response of the TRMS, proposed adaptive SMC", _trms_response(_TRMS_SQUARE))
_FIG_4_5 = FigureSpec("4.5", "Sine wave response of the TRMS, proposed adaptive SMC", _trms_response(_TRMS_SINE))
_FIG_4_6 = FigureSpec("4.6", "Position tracking under the input disturbance (4.89), 20-25 s (shaded)",
                      _trms_response(_TRMS_DIST, (20.0, 25.0)))
_TRMS_FIGS = (_FIG_4_2, _FIG_4_3, _FIG_4_4, _FIG_4_5)

_AC, _WC = ("vtol-aircraft", "proposed"), ("vtol-aircraft", "wen-cheng")
_FIGS_4_4 = (
    FigureSpec("4.8", "State responses with the method of Wen and Cheng [3]", (
        Panel("state x", (Curve(_WC, "q", None, _sub("x", 4)),)),)),
    FigureSpec("4.9", "Control inputs with the method of Wen and Cheng [3]", (
        Panel("input u", (Curve(_WC, "u", (0, 1), _sub("u", 2)),)),)),
    FigureSpec("4.10", "State responses, proposed adaptive SMC", (
        Panel("state x", (Curve(_AC, "q", None, _sub("x", 4)),)),)),
    FigureSpec("4.11", "Control inputs, proposed adaptive SMC", (
        Panel("input u", (Curve(_AC, "u", (0, 1), _sub("u", 2)),)),)),
    FigureSpec("4.12", "Estimated parameters, proposed adaptive SMC", (
        Panel("estimates", (Curve(_AC, "ctrl/B_hat", (0, 1), (r"$\hat{B}_0$", r"$\hat{B}_1$")),
                            Curve(_AC, "ctrl/phi2_hat", (0,), (r"$\hat{\phi}_2$",), color="C2"))),)),
    FigureSpec("4.13", "Sliding surface and sliding manifold, proposed adaptive SMC", (
        Panel(r"PI surface $\sigma'$", (Curve(_AC, "ctrl/sigma_pi", (0, 1), (r"$\sigma'_1$", r"$\sigma'_2$")),)),
        Panel("manifold $l$", (Curve(_AC, "ctrl/l", (0, 1), _sub("l", 2)),)))),
)

_VT, _VTM = ("vtol", "asmc"), ("vtol-mismatch", "asmc")
_FIGS_4_5 = (
    FigureSpec("4.15", "Angular position $x_1$, proposed adaptive SMC", (
        _tracking(_VT, "pitch $x_1$ [rad]", 0, "$x_1$", "$x_d = 0$"),)),
    FigureSpec("4.16", "Angular velocity $x_2$, proposed adaptive SMC", (
        Panel("$x_2$ [rad/s]", (_one(_VT, "qdot", "$x_2$ (true)"),
                                Curve(_VT, "ctrl/x_hat", (1,), (r"$\hat{x}_2$ (LESO)",), style=BASELINE, color="C1"))),)),
    FigureSpec("4.17", "Sliding surface s, proposed adaptive SMC", (
        Panel("sliding surface s", (_one(_VT, "ctrl/s", "$s$"),)),)),
    FigureSpec("4.18", "Control input u, proposed adaptive SMC", (
        Panel("input u [V]", (_one(_VT, "u", "$u$"),)),)),
    FigureSpec("4.19", r"Adaptive gain $\hat{T}$, proposed adaptive SMC", (
        Panel(r"$\hat{T}$", (_one(_VT, "ctrl/T_hat", r"$\hat{T}$"),)),)),
    FigureSpec("4.20", "Proposed adaptive SMC with the plant's A, B 25 % larger", (
        _tracking(_VTM, "pitch $x_1$ [rad]", 0, "$x_1$", "$x_d = 0$"),
        Panel("input u [V]", (_one(_VTM, "u", "$u$"),)))),
)

# --------------------------------------------------------------------------- chapter 5

_TI, _TID = ("triple-integrator", "atsm"), ("triple-integrator", "defoort")


def _states_and_input(run: Run, n: int, label: str = "") -> tuple[Panel, ...]:
    return (Panel("state x", (Curve(run, "q", None, _sub("x", n), label),)),
            Panel("input u", (_one(run, "u", "$u$", label=label),)))


_FIGS_5_3 = (
    FigureSpec("5.1", "State response and control input with the controller of [4]", _states_and_input(_TID, 3)),
    FigureSpec("5.2", "State response and control input, proposed adaptive TSM", _states_and_input(_TI, 3)),
    FigureSpec("5.3", r"Estimated parameters $\hat{B}_0$, $\hat{B}_1$, proposed adaptive TSM", (
        Panel("estimates", (Curve(_TI, "ctrl/B_hat", (0, 1), (r"$\hat{B}_0$", r"$\hat{B}_1$")),)),)),
)

_FENG, _ATSM, _DEF = ("two-link", "feng"), ("two-link", "atsm"), ("two-link", "defoort")


def _joints(run: Run) -> tuple[Panel, ...]:
    return (_tracking(run, "joint 1 [rad]", 0, "$q_1$", "$q_{d1}$"), _tracking(run, "joint 2 [rad]", 1, "$q_2$", "$q_{d2}$"))


def _torques(run: Run) -> tuple[Panel, ...]:
    return (Panel(r"$\tau_1$ [N·m]", (_one(run, "u", r"$\tau_1$", 0),)),
            Panel(r"$\tau_2$ [N·m]", (_one(run, "u", r"$\tau_2$", 1, color="C1"),)))


_FIGS_5_2 = (
    FigureSpec("5.5", "Output tracking of joints 1 and 2 with the controller of [5]", _joints(_FENG)),
    FigureSpec("5.6", "Control input of joints 1 and 2 with the controller of [5]", _torques(_FENG)),
    FigureSpec("5.7", "Output tracking of joints 1 and 2, proposed adaptive TSM", _joints(_ATSM)),
    FigureSpec("5.8", "Control input of joints 1 and 2, proposed adaptive TSM", _torques(_ATSM)),
    FigureSpec("5.9", r"Estimated parameters $\hat{B}_0$, $\hat{B}_1$, $\hat{B}_2$, proposed adaptive TSM", (
        Panel("estimates", (Curve(_ATSM, "ctrl/B_hat", (0, 1, 2), (r"$\hat{B}_0$", r"$\hat{B}_1$", r"$\hat{B}_2$")),)),)),
    FigureSpec("5.10", "Sliding surfaces and sliding manifolds, proposed adaptive TSM", (
        Panel("sliding surface s", (Curve(_ATSM, "ctrl/s", (0, 1), _sub("s", 2)),)),
        Panel(r"manifold $\sigma$", (Curve(_ATSM, "ctrl/sigma", (0, 1), _sub(r"\sigma", 2)),)))),
    FigureSpec("5.11", "Output tracking of joints 1 and 2 with Defoort et al. [4]", _joints(_DEF)),
    FigureSpec("5.12", "Control input of joints 1 and 2 with Defoort et al. [4]", _torques(_DEF)),
)

# --------------------------------------------------------------------------- chapter 6

_PDN = ("process-delay", "nonlinear")
_PD_LINEAR = ((("process-delay", "linear-1"), r"linear $\xi$=0.4, $t_s$=3.5 s"),
              (("process-delay", "linear-2"), r"linear $\xi$=0.5, $t_s$=3.0 s"),
              (("process-delay", "linear-3"), r"linear $\xi$=0.7, $t_s$=2.5 s"))
_FIGS_6_1 = (
    FigureSpec("6.1", "Output of the adaptive SMC with different sliding surfaces", (
        Panel("output $y = x_1$", (*_overlay("q", 0, (_PDN, "nonlinear surface (proposed)"), *_PD_LINEAR),
                                   _ref(_PDN, 0, "$r = 1$"))),)),
    FigureSpec("6.2", "Adaptive gains of the SMC with different sliding surfaces", (
        Panel(r"$\hat{T}$", _overlay("ctrl/T_hat", 0, (_PDN, "nonlinear surface (proposed)"), *_PD_LINEAR)),)),
)


def _gain_manifold_surface(run: Run) -> tuple[Panel, ...]:
    """T̂, σ and s of the nonlinear-surface adaptive SMC (Figs. 6.5, 6.8)."""
    return (Panel(r"$\hat{T}$", (_one(run, "ctrl/T_hat", r"$\hat{T}$"),)),
            Panel(r"manifold $\sigma$", (_one(run, "ctrl/sigma", r"$\sigma$"),)),
            Panel("surface s", (_one(run, "ctrl/s", "$s$"),)))


def _output_and_input(run: Run) -> tuple[Panel, ...]:
    return (Panel("output $y = x_1$", (_one(run, "q", "$y$"),)), Panel("input u", (_one(run, "u", "$u$"),)))


_TN, _TND = ("triple-nonlinear", "nonlinear"), ("triple-nonlinear", "defoort")
_FIGS_6_3 = (
    FigureSpec("6.6", "System output and control input with the control law of [4]", _output_and_input(_TND)),
    FigureSpec("6.7", "System states and control input, proposed controller", _states_and_input(_TN, 3)),
    FigureSpec("6.8", "Adaptive gain, sliding manifold and sliding surface, proposed controller",
               _gain_manifold_surface(_TN)),
    FigureSpec("6.9", "System outputs of the proposed adaptive SMC and of [4]", (
        Panel("output $y = x_1$", _overlay("q", 0, (_TN, "nonlinear surface (proposed)"), (_TND, "Defoort et al. [4]"))),)),
)

_SR = ("ship-roll", "nonlinear")
_FIGS_6_2 = (      # Fig. 6.3 is Fulwani et al.'s controller [6], which is not implemented: left out
    FigureSpec("6.4", "System output and control input, proposed controller", _output_and_input(_SR)),
    FigureSpec("6.5", "Adaptive gain, sliding manifold and sliding surface, proposed controller",
               _gain_manifold_surface(_SR)),
)

# Section 6.3.4: u(k) is held over [t_k, t_k+1), so inputs are drawn as steps. Figs. 6.11-6.14 compare
# with "the discrete ISM controller (6.57)": ism-1, the one of the CNF-ISM's own ξ = 0.57, t_s = 0.42.
_DS, _DS_ISM = ("discrete-siso", "cnf-ism"), ("discrete-siso", "ism-1")
_DM, _DM_ABIDI = ("discrete-mimo", "cnf-ism"), ("discrete-mimo", "abidi-ism")
_CNF, _ABIDI = "discrete CNF-ISM (proposed)", "Abidi et al. [7]"
_ISM_LABELS = {1: r"ISM $\xi$=0.57, $t_s$=0.42 s", 2: r"ISM $\xi$=0.60, $t_s$=0.40 s", 3: r"ISM $\xi$=0.65, $t_s$=0.37 s"}


def _stepped(curves: tuple[Curve, ...]) -> tuple[Curve, ...]:
    return tuple(replace(c, steps=True) for c in curves)


_FIGS_6_4 = (
    *(FigureSpec(f"6.{11 + j}", f"System state $x_{j + 1}$: discrete CNF-ISM (solid), discrete ISM (dashed)", (
        Panel(f"$x_{j + 1}$", _overlay("q", j, (_DS, _CNF), (_DS_ISM, _ISM_LABELS[1]))),)) for j in range(3)),
    FigureSpec("6.14", "Control input: discrete CNF-ISM (solid), discrete ISM (dashed)", (
        Panel("input u", _stepped(_overlay("u", 0, (_DS, _CNF), (_DS_ISM, _ISM_LABELS[1])))),)),
    FigureSpec("6.15", r"System output for different $\xi$, $t_s$: CNF-ISM (solid), discrete ISM (dashed)", (
        Panel("output $y = x_1$", _overlay("q", 0, (_DS, _CNF),
                                           *((("discrete-siso", f"ism-{i}"), _ISM_LABELS[i]) for i in (1, 2, 3)))),)),
)
_FIGS_6_5 = (
    FigureSpec("6.16", "System state $x_1$: discrete CNF-ISM (solid), Abidi et al. [7] (dashed)", (
        Panel("$x_1$", _overlay("q", 0, (_DM, _CNF), (_DM_ABIDI, _ABIDI))),)),
    *(FigureSpec(f"6.{17 + j}", f"Control law $u_{j + 1}$: discrete CNF-ISM (solid), Abidi et al. [7] (dashed)", (
        Panel(f"$u_{j + 1}$", _stepped(_overlay("u", j, (_DM, _CNF), (_DM_ABIDI, _ABIDI)))),)) for j in range(2)),
)

# --------------------------------------------------------------------------- the registry

FIGURES: dict[str, tuple[FigureSpec, ...]] = {
    "3.4": _FIGS_3,
    "5.3": _FIGS_5_3,
    "5.2": _FIGS_5_2,
    "4.2": (_FIG_4_2, _FIG_4_3, _FIG_4_6),
    "4.3": _TRMS_FIGS,
    "4.4": _TRMS_FIGS,
    "4.4-aircraft": _FIGS_4_4,
    "4.5": _FIGS_4_5,
    "6.1": _FIGS_6_1,
    "6.2": _FIGS_6_2,
    "6.3": _FIGS_6_3,
    "6.4": _FIGS_6_4,
    "6.5": _FIGS_6_5,
}

# runs a table's figures need beyond the table's own runs (run only when figures are asked for)
EXTRA_RUNS: dict[str, tuple[Run, ...]] = {"4.2": (_TRMS_DIST,)}


# --------------------------------------------------------------------------- drawing


def figures_for(key: str) -> tuple[FigureSpec, ...]:
    """The figures of table ``key`` (ConfigError if it has none)."""
    specs = FIGURES.get(key)
    if not specs:
        raise ConfigError(f"no figures for table {key!r}; with figures: {', '.join(FIGURES)}")
    return specs


def extra_runs(key: str, table_runs: tuple[Run, ...]) -> tuple[Run, ...]:
    """The runs the figures of ``key`` need that are not among ``table_runs``."""
    needed = dict.fromkeys(r for spec in figures_for(key) for r in spec.runs)
    return tuple(r for r in needed if r not in table_runs)


def figure_paths(key: str, out_dir: str | Path) -> list[Path]:
    """Where :func:`make_figures` writes the figures of ``key``."""
    return [Path(out_dir) / spec.filename for spec in figures_for(key)]


def _import_matplotlib():
    try:
        import matplotlib  # noqa: F401  (first: a missing package fails here even if submodules are cached)
        from matplotlib import style
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise ConfigError(PLOTS_HINT) from None
    return style, Figure, FigureCanvasAgg


def check_plotting(key: str) -> None:
    """Fail early (ConfigError) if matplotlib is missing or ``key`` has no figures."""
    figures_for(key)
    _import_matplotlib()


def _column_names(res, curve: Curve, width: int) -> list[str]:
    trace, short = res.trace, curve.signal.removeprefix("ctrl/")
    names = trace.channel_names.get(curve.signal) or trace.channel_names.get(short)
    if names is None and curve.signal in ("q", "q_d", "e", "qdot"):
        from mjsmc.scenarios import get_scenario

        names = list(get_scenario(res.scenario).channels)
    if names is None or len(names) != width:
        names = [f"{short}[{j + 1}]" for j in range(width)]
    return names


def _draw_curve(ax, spec: FigureSpec, curve: Curve, results: Mapping[Run, object]) -> None:
    res = results[curve.run]
    sig = res.trace.signals.get(curve.signal)
    where = f"Fig. {spec.number}: {curve.run[0]} / {curve.run[1]}"
    if sig is None:
        raise ConfigError(f"{where} has no signal {curve.signal!r}; it has: {', '.join(res.trace.signals)}")
    y = sig[:, 0, :]
    cols = range(y.shape[1]) if curve.columns is None else curve.columns
    if any(j >= y.shape[1] for j in cols):
        raise ConfigError(f"{where}: {curve.signal!r} has {y.shape[1]} columns, the figure asks for {tuple(cols)}")
    names = list(curve.names) if curve.names is not None else [_column_names(res, curve, y.shape[1])[j] for j in cols]
    if len(names) != len(cols):
        raise ConfigError(f"{where}: {len(names)} names for the {len(cols)} columns of {curve.signal!r}")
    for j, name in zip(cols, names):
        label = f"{name}, {curve.label}" if curve.label else name
        baseline = curve.style == BASELINE         # lighter, so a chattering baseline does not hide the proposed
        ax.plot(res.trace.t, y[:, j], linestyle=curve.style, color=curve.color or f"C{j}",
                linewidth=1.0 if baseline else 1.3, alpha=0.6 if baseline else 1.0, label=label,
                zorder=_ZORDER[curve.style], drawstyle="steps-post" if curve.steps else "default")


def _draw(spec: FigureSpec, results: Mapping[Run, object], path: Path) -> None:
    style, Figure, FigureCanvasAgg = _import_matplotlib()
    n = len(spec.panels)
    with style.context("default"):     # the same look whatever the user's matplotlibrc
        fig = Figure(figsize=(8.0, 1.0 + 2.1 * n), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
        t_end = 0.0
        for ax, panel in zip(axes, spec.panels):
            if panel.shade is not None:
                ax.axvspan(*panel.shade, color="0.88", zorder=0)
            for curve in panel.curves:
                _draw_curve(ax, spec, curve, results)
                t_end = max(t_end, float(results[curve.run].trace.t[-1]))
            ax.set_ylabel(panel.ylabel)
            ax.grid(True, alpha=0.3)
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)
        axes[0].set_xlim(0.0, t_end or 1.0)
        axes[-1].set_xlabel("time t [s]")
        fig.suptitle(spec.title, fontsize="medium")
        fig.savefig(path, dpi=DPI, metadata={"Software": None})


def make_figures(key: str, results: Mapping[Run, object], out_dir: str | Path) -> list[Path]:
    """Write every figure of table ``key`` as ``out_dir/fig-<number>.png`` from ``results``
    ((scenario, controller) -> :class:`mjsmc.api.RunResult`, batch member 0 drawn); the paths."""
    specs = figures_for(key)
    _import_matplotlib()
    missing = sorted({r for spec in specs for r in spec.runs if r not in results})
    if missing:
        raise ConfigError(f"figures of table {key!r} need runs not given: "
                          + ", ".join(f"{s} / {c}" for s, c in missing))
    return [draw_figure(spec, results, out_dir) for spec in specs]


def draw_figure(spec: FigureSpec, results: Mapping[Run, object], out_dir: str | Path) -> Path:
    """Write one figure as ``out_dir/fig-<number>.png`` from ``results`` (which hold its runs); the path.
    :func:`make_figures` checks the runs first; ``reproduce all`` draws a figure several tables share once."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / spec.filename
    _draw(spec, results, path)
    return path

