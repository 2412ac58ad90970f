"""The state-space plants' fixed-step RK4 (the scenarios' default) against the adaptive DOP853 reference.

Every scenario whose plant is a :class:`mjsmc.statespace.StateSpacePlant` is found by building it,
so a new one is covered (and must get a row in :data:`STUDY`). Checked here, per scenario:

- its loop data holds the studied ``substeps`` and ``integrator = "RK4"``; ``--set loop.substeps``
  and ``loop.integrator`` reach the plant; a name the plant does not know is a one-line ConfigError;
- a batch of 3 members with different parameters and initial states equals each member's single
  run bit for bit, under RK4 and DOP853;
- the default closed-loop run agrees with the DOP853 run (``loop.integrator=DOP853``, rtol 1e-10,
  atol 1e-12) within :data:`STUDY`'s state and metric bounds;
- open loop, RK4's error against DOP853 at rtol 1e-12, atol 1e-14 shrinks 16x when the step
  halves (fourth order).

The bounds come from the convergence study that chose the substeps (run it with
``python tests/test_statespace_integrator.py [scenario ...]``; docs/chapter6-plants.md,
"Integration of the state-space plants", has its table): closed loop, every controller of the
scenario at substeps 1, 2, 4, ... against DOP853 at rtol 1e-12, atol 1e-14. The chosen substeps
are the fewest (a power of 2) that keep every controller's closed-loop state within 1e-9 of the
reference; each bound is the worst controller's value there times about 10, rounded up to 1, 2 or 5.
"""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mjsmc import metrics as mx
from mjsmc.api import execute
from mjsmc.cli import main
from mjsmc.errors import ConfigError
from mjsmc.loop import run_loop
from mjsmc.scenarios import SCENARIOS
from mjsmc.statespace import StateSpacePlant

# scenario: chosen substeps; closed-loop bounds against DOP853: max |x - x_ref| over the run
# (``state``), max relative change of a metric (``metric``; final_error, a state value, is held to
# ``state``); and the open-loop order test's hold period [s] (a step where RK4's error is well
# above rounding) and horizon in periods.
STUDY = {
    "vtol-aircraft":     {"substeps": 1, "state": 1e-8, "metric": 1e-7, "order_period": 0.004, "order_periods": 25},
    "triple-integrator": {"substeps": 4, "state": 1e-9, "metric": 2e-8, "order_period": 0.01, "order_periods": 40},
    "integral-triple":   {"substeps": 4, "state": 2e-9, "metric": 1e-9, "order_period": 0.01, "order_periods": 40},
    "triple-nonlinear":  {"substeps": 1, "state": 1e-8, "metric": 5e-8, "order_period": 0.01, "order_periods": 40},
    "process-delay":     {"substeps": 4, "state": 1e-8, "metric": 5e-9, "order_period": 0.005, "order_periods": 40},
    "ship-roll":         {"substeps": 1, "state": 1e-8, "metric": 1e-5, "order_period": 0.01, "order_periods": 40},
    "discrete-siso":     {"substeps": 16, "state": 1e-8, "metric": 1e-6, "order_period": 0.01, "order_periods": 40},
    "discrete-mimo":     {"substeps": 1, "state": 1e-8, "metric": 2e-7, "order_period": 0.002, "order_periods": 40},
}
# Closed-loop windows shorter than the scenario's run (the metrics window cut to match):
# - VTOL aircraft, proposed: the DOP853 reference is slow at 1 kHz (20 s of it ~10 s CPU), so the
#   test runs the first 5 s (the transient, where the integration error is made; the study ran 20 s);
# - VTOL aircraft, Wen & Cheng: its closed loop is chaotic once it chatters on the surface (from
#   t ≈ 1.05 s): a change of one ulp in x1(0) = 2 moves its state by 0.27 and its TV by 9 % under
#   DOP853 itself, so any two integrators part there; the study and the test hold it to the 1 s
#   before (docs/chapter6-plants.md, "Integration of the state-space plants").
WINDOW = {("vtol-aircraft", "proposed"): {"loop.duration": 5.0, "metrics.stop": 5.0, "metrics.transient": 2.5},
          ("vtol-aircraft", "wen-cheng"): {"loop.duration": 1.0, "metrics.stop": 1.0, "metrics.transient": 0.5}}
STUDY_WINDOW = {k: v for k, v in WINDOW.items() if k != ("vtol-aircraft", "proposed")}
TIGHT = {"rtol": 1e-12, "atol": 1e-14}


def _state_space_names() -> list[str]:
    names = []
    for name, scn in SCENARIOS.items():
        plant = scn.setup(None, None, {"loop.duration": scn.data["loop"]["control_rate"] ** -1}).plant
        if isinstance(plant, StateSpacePlant):
            names.append(name)
    return names


STATE_SPACE = _state_space_names()


def _cases() -> list[tuple[str, str]]:
    return [(n, c) for n in STATE_SPACE for c in SCENARIOS[n].data["controllers"]]


def test_every_state_space_scenario_is_studied():
    assert sorted(STATE_SPACE) == sorted(STUDY), "a state-space scenario without a convergence study row"


# ------------------------------------------------------------------------------ loop data

@pytest.mark.parametrize("name", STATE_SPACE)
def test_the_studied_substeps_are_the_scenario_s_loop_data_and_reach_the_plant(name):
    loop = SCENARIOS[name].data["loop"]
    assert loop["integrator"] == "RK4" and loop["substeps"] == STUDY[name]["substeps"]
    plant = SCENARIOS[name].setup().plant
    assert (plant.integrator, plant.substeps) == ("RK4", STUDY[name]["substeps"])
    plant = SCENARIOS[name].setup(None, None, {"loop.substeps": 7, "loop.integrator": "dop853"}).plant
    assert (plant.integrator, plant.substeps) == ("DOP853", 7)


@pytest.mark.parametrize("name", STATE_SPACE)
def test_an_integrator_the_state_space_plant_does_not_have_is_a_config_error_naming_it(name):
    with pytest.raises(ConfigError, match=r"^loop\.integrator of a state-space plant must be one of RK4, DOP853, "
                                          r"got 'implicitfast'$"):
        SCENARIOS[name].setup(None, None, {"loop.integrator": "implicitfast"})
    with pytest.raises(ConfigError, match=r"loop\.integrator must be one of .*got 'leapfrog'"):
        SCENARIOS[name].setup(None, None, {"loop.integrator": "leapfrog"})


def test_a_bad_integrator_is_one_line_before_anything_runs(capsys, tmp_path):
    assert main(["run", "vtol-aircraft", "--set", "loop.integrator=Euler"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "loop.integrator" in err and "'Euler'" in err
    out = tmp_path / "s.sqlite"
    assert main(["sweep", "ship-roll", "--grid", "plant.amplitude=1,2", "--set", "loop.integrator=Euler",
                 "--out", str(out), "--quiet"]) == 2
    assert "'Euler'" in capsys.readouterr().err and not out.exists()
    # a MuJoCo plant still has no DOP853
    assert main(["run", "two-link", "--set", "loop.integrator=DOP853", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "'DOP853'" in err


# ------------------------------------------------------------------------------ bit for bit

def _members(name: str) -> list[dict]:
    """Three members: the scenario's plant, every plant field scaled by 0.5 (VTOL: its matched
    perturbation off), and every field scaled by 1.5 with the initial state scaled by 0.8."""
    data = SCENARIOS[name].data
    fields, x0 = data["plant"], np.asarray(data["initial"]["x"], dtype=float)
    half = {f"plant.{k}": 0.5 * v for k, v in fields.items()}
    if name == "vtol-aircraft":
        half["plant.matched"] = 0.0      # a zero scale skips its term: must not change the others
    return [{}, half, {**{f"plant.{k}": 1.5 * v for k, v in fields.items()}, "initial.x": (0.8 * x0 + 0.1).tolist()}]


@pytest.mark.parametrize("integrator", ["RK4", "DOP853"])
@pytest.mark.parametrize("name", STATE_SPACE)
def test_a_batch_member_equals_its_single_run_bit_for_bit(name, integrator):
    scn = SCENARIOS[name]
    rate = scn.data["loop"]["control_rate"]
    o = {"loop.duration": round(40 / rate, 9), "loop.integrator": integrator}   # 40 ticks
    members = _members(name)
    batch = run_loop(scn.setup(members, None, o))
    for i, m in enumerate(members):
        single = run_loop(scn.setup(None, None, {**o, **m}))
        for k, v in single.signals.items():
            assert np.array_equal(v[:, 0], batch[k][:, i]), (name, integrator, i, k)
    assert not np.array_equal(batch["q"][:, 0], batch["q"][:, 1])


# ------------------------------------------------------------------------------ RK4 vs DOP853

def _metrics(res) -> dict[str, np.ndarray]:
    """The run's metrics and the transient / regulation indices the reproduce tables print."""
    band = res.data["metrics"].get("band", 0.02)
    vals = {k: np.asarray(v, dtype=float) for k, v in res.metrics.items()}
    vals.update({f"step/{k}": np.asarray(v, dtype=float) for k, v in mx.transient_indices(res.trace, band).items()})
    vals.update({f"reg/{k}": np.asarray(v, dtype=float)
                 for k, v in mx.regulation_indices(res.trace, res.data["metrics"].get("band_abs")).items()})
    return vals


def _rel_change(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| / |b| over the entries (NaN where both are NaN; 0 where equal)."""
    a, b = np.ravel(a), np.ravel(b)
    assert np.array_equal(np.isnan(a), np.isnan(b))
    a, b = a[~np.isnan(b)], b[~np.isnan(b)]
    d = np.where(a == b, 0.0, np.abs(a - b) / np.maximum(np.abs(b), 1e-300))
    return float(d.max()) if d.size else 0.0


def _compare(rk4, ref) -> tuple[float, float, str]:
    """(max state difference, worst relative metric change, its metric) of two runs."""
    dx = float(np.max(np.abs(rk4.trace["q"] - ref.trace["q"])))
    m_rk4, m_ref = _metrics(rk4), _metrics(ref)
    assert np.max(np.abs(m_rk4["final_error"] - m_ref["final_error"])) <= dx
    rel = {k: _rel_change(m_rk4[k], m_ref[k]) for k in m_ref if k != "final_error"}
    worst = max(rel, key=rel.get)
    return dx, rel[worst], worst


@pytest.mark.slow
@pytest.mark.parametrize("name, controller", _cases())
def test_the_default_fixed_step_run_agrees_with_dop853(name, controller):
    scn = SCENARIOS[name]
    o = WINDOW.get((name, controller), {})
    rk4 = execute(scn.setup(None, controller, o))
    ref = execute(scn.setup(None, controller, {**o, "loop.integrator": "DOP853"}))
    dx, rel, worst = _compare(rk4, ref)
    assert dx <= STUDY[name]["state"], f"state differs by {dx:.3g}"
    assert rel <= STUDY[name]["metric"], f"{worst} differs by {rel:.3g} (relative)"
    assert dx > 0.0    # really two integrators


def _open_loop(f, params, nu: int, x0: np.ndarray, us: np.ndarray, period: float, **integrator) -> np.ndarray:
    """(K+1, n) states at the period ends with us[k] (1, nu) held over period k."""
    plant = StateSpacePlant(f, x0[None, :], nu, params, period, **integrator)
    xs = [plant.x[0].copy()]
    for k, u in enumerate(us):
        plant.apply(u)
        plant.advance(k * period, None)
        xs.append(plant.x[0].copy())
    return np.array(xs)


def _inputs(name: str, period: float, n: int) -> np.ndarray:
    """n held inputs (n, 1, nu): the scenario's own closed-loop command sampled every ``period``."""
    scn = SCENARIOS[name]
    rate = scn.data["loop"]["control_rate"]
    every = int(round(period * rate))
    tr = run_loop(scn.setup(None, None, {"loop.duration": round(n * every / rate, 9)}))
    return tr["u"][:-1:every][:n, :1]


@pytest.mark.parametrize("name", STATE_SPACE)
def test_open_loop_rk4_error_is_fourth_order(name):
    plant = SCENARIOS[name].setup().plant
    period, n = STUDY[name]["order_period"], STUDY[name]["order_periods"]
    us = _inputs(name, period, n)
    x0 = plant.x[0]
    ref = _open_loop(plant.f, plant.params, plant.nu, x0, us, period, integrator="DOP853", **TIGHT)
    errs = [float(np.max(np.abs(_open_loop(plant.f, plant.params, plant.nu, x0, us, period, integrator="RK4",
                                           substeps=s) - ref))) for s in (1, 2, 4)]
    assert errs[2] > 1e3 * np.finfo(float).eps * np.max(np.abs(ref)), errs    # above rounding
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((order >= 3.5) & (order <= 4.5)), (errs, order)


# ------------------------------------------------------------------------------ the DOP853 path

def test_dop853_is_one_solve_ivp_per_member_and_period_and_ignores_substeps():
    scn = SCENARIOS["vtol-aircraft"]
    members = _members("vtol-aircraft")
    plants = [scn.setup(members, None, {"loop.integrator": "DOP853", "loop.substeps": s}).plant for s in (1, 5)]
    x = plants[0].x.copy()
    u = np.array([[0.3, -0.2], [1.0, 0.5], [-2.0, 0.1]])
    for plant in plants:
        plant.apply(u)
        for k in range(3):
            plant.advance(k * plant.control_period, None)
    assert np.array_equal(plants[0].x, plants[1].x)
    p, h = plants[0], plants[0].control_period
    for i in range(3):
        y = x[i]
        for k in range(3):
            sol = solve_ivp(lambda t, y, i=i: p.f(t, y[None, :], u[i : i + 1], p._member_params(i))[0],
                            (k * h, k * h + h), y, method="DOP853", rtol=1e-10, atol=1e-12)
            y = sol.y[:, -1]
        assert np.array_equal(y, p.x[i])


# ------------------------------------------------------------------------------ the study

def study(names: list[str], substeps=(1, 2, 4, 8, 16, 32)) -> None:
    """Print the convergence study: per scenario and controller, DOP853 at rtol 1e-12, atol 1e-14
    as the reference; today's DOP853 (rtol 1e-10) and RK4 at each substeps against it, closed loop
    (max state / input difference, worst relative metric change), and RK4's error over one period
    from the reference's own state and input (open loop, the local error) with its log2 ratio."""
    for name in names:
        scn = SCENARIOS[name]
        for ctrl in scn.data["controllers"]:
            o = STUDY_WINDOW.get((name, ctrl), {})
            s_ref = scn.setup(None, ctrl, {**o, "loop.integrator": "DOP853"})
            s_ref.plant.rtol, s_ref.plant.atol = TIGHT["rtol"], TIGHT["atol"]
            ref = execute(s_ref)
            today = execute(scn.setup(None, ctrl, {**o, "loop.integrator": "DOP853"}))
            dx, rel, worst = _compare(today, ref)
            print(f"{name} / {ctrl}: max|x| {np.max(np.abs(ref.trace['q'])):.3g}; DOP853 rtol 1e-10: "
                  f"state {dx:.1e}, metric {rel:.1e}", flush=True)
            xr, ur, p = ref.trace["q"][:, 0], ref.trace["u"][:, 0], s_ref.plant
            prev = None
            for s in substeps:
                rk4 = execute(scn.setup(None, ctrl, {**o, "loop.substeps": s}))
                dx, rel, worst = _compare(rk4, ref)
                du = float(np.max(np.abs(rk4.trace["u"] - ref.trace["u"])))
                one = StateSpacePlant(p.f, xr[:1], p.nu, p.params, p.control_period, integrator="RK4", substeps=s)
                local = 0.0
                for k in range(len(xr) - 1):
                    one.x = xr[k : k + 1].copy()
                    one.apply(ur[k : k + 1])
                    one.advance(k * p.control_period, None)
                    local = max(local, float(np.max(np.abs(one.x[0] - xr[k + 1]))))
                ratio = f"{math.log2(prev / local):.2f}" if prev and local else "-"
                prev = local
                print(f"  substeps {s:3d}: one period {local:.2e} (log2 ratio {ratio}); closed loop state {dx:.2e}, "
                      f"u {du:.2e}, metric {rel:.1e} ({worst})", flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    steps = tuple(int(a) for a in args[args.index("--substeps") + 1].split(",")) if "--substeps" in args else None
    names = [a for a in args if not a.startswith("--") and not a[0].isdigit()]
    study(names or STATE_SPACE, *((steps,) if steps else ()))


def test_the_loop_validates_the_integrator_names_the_plant_takes():
    from mjsmc import loop, statespace

    assert loop.STATE_SPACE_INTEGRATORS == statespace.STATE_SPACE_INTEGRATORS
