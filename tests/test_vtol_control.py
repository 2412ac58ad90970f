"""The observer-based adaptive SMC on the MuJoCo VTOL arm (section 4.5): LESO convergence on the
plant, settling into the band the design derives, nominal / 25 % mismatch / physical plant, and
smoothness against a first-order SMC on the same surface and observer.

Bounds, all from the design, none read off a run:

* LESO. The estimation error ε = X − Z (X = [x1, x2, f], f = ẍ − b0 u) obeys
  ε̇ = (A − LC) ε + E ḟ − L n (continuous observer, n = y_k − y(t) the sampling of y, |n| <= h |ẏ|).
  Over a window [t − W, t] with W = 13 / ω0 (the free response then below 1e-4 of ε(t − W)),
  |ε_i(t)| <= ‖h_i‖₁ sup|ḟ| + ‖g_i‖₁ h sup|ẏ|, with h_i, g_i the impulse responses from ḟ and n
  (‖h_i‖₁ = 1/ω0³, 3/ω0², 3/ω0 in closed form). ḟ and ẏ are the plant's, from the trace.
* Band. Inside the dead zone |σ| < ε, ṡ + κ s = σ drives |s| to ε/κ, and s = c1 e + ė drives |e|
  to ε/(κ c1) = 0.04 rad for the thesis's ε = 0.05, κ = 0.25, c1 = 5. From the reaching instant
  t_r (the last exit of σ from the dead zone: an event of the run) the transient |s(t_r)| e^{−κ t}
  is below 5 % of the band after Δ = ln(20 κ |s(t_r)| / ε) / κ; from t_r + Δ the true pitch must
  stay within 1.05 ε/(κ c1) plus the LESO's x1 error bound and the innovation term δ1 η1 / c1 (the
  estimate ẑ1 obeys ż1 = ẑ2 + δ1 (y − ẑ1)).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from scipy import signal

import mjsmc
from mjsmc.controllers.observers import LinearESO
from mjsmc import metrics
from mjsmc.plants import vtol

EPS, KAPPA, C1, OMEGA0 = 0.05, 0.25, 5.0, 6.5          # section 4.5.2
CASES = ("vtol", "vtol-mismatch", "vtol-physical")

# The 30 s runs are Table 4.5's (test_cli.py reproduces it): one worker makes them for both.
pytestmark = pytest.mark.xdist_group("vtol-thesis-runs")


@pytest.fixture(scope="module")
def runs(shared_run):
    out = {(sc, "asmc"): shared_run(sc, "asmc") for sc in CASES}
    out[("vtol", "smc1")] = shared_run("vtol", "smc1")
    return out


def _b0(scenario: str) -> float:
    A, B = vtol.reduced_physical_model() if scenario == "vtol-physical" else vtol.thesis_model()
    return float(B[1, 0])


def _l1(A: np.ndarray, b: np.ndarray, i: int, horizon: float = 4.0) -> float:
    """‖impulse response from input b to error state i‖₁ of ε̇ = A ε + b w."""
    t = np.linspace(0.0, horizon, 40001)
    _, y = signal.impulse((A, b[:, None], np.eye(3)[i][None, :], np.zeros((1, 1))), T=t)
    return float(np.trapezoid(np.abs(y), t))


@functools.lru_cache
def _error_norms(b0: float, h: float) -> list[tuple[float, float]]:
    """Per error state i, (‖h_i‖₁, ‖g_i‖₁) of the LESO with b0 at period h (the same for every test)."""
    obs = LinearESO(2, OMEGA0, b0, h)
    return [(_l1(obs.A_obs, np.array([0.0, 0.0, 1.0]), i), _l1(obs.A_obs, -obs.L, i)) for i in range(3)]


def _leso_bounds(res, b0: float, t_eval: np.ndarray):
    """Per test instant, the bound on |x1 − ẑ1|, |x2 − ẑ2|, |f − ẑf| and the actual errors."""
    tr = res.trace
    h = tr.t[1] - tr.t[0]
    x1, x2, u = tr["q"][:, 0, 0], tr["qdot"][:, 0, 0], tr["u"][:, 0, 0]
    f_bar = np.diff(x2) / h - b0 * u[:-1]               # f averaged over [t_k, t_k+1): ẍ − b0 u
    f_dot = np.diff(f_bar) / h
    z = np.concatenate([tr["ctrl/x_hat"][:, 0, :], tr["ctrl/f_hat"][:, 0, :]], axis=1)
    norms = _error_norms(b0, float(h))
    window = 13.0 / OMEGA0
    rows = []
    for te in t_eval:
        k = int(np.rint(te / h))
        w = slice(int(np.rint((te - window) / h)), k)
        sup_fd, sup_yd = np.abs(f_dot[w]).max(), np.abs(x2[w]).max()
        bound = np.array([hf * sup_fd + hn * h * sup_yd for hf, hn in norms])
        bound[2] += 0.5 * h * sup_fd                    # f̄ is the interval mean, ẑf the value at t_k
        actual = np.abs(np.array([z[k, 0] - x1[k], z[k, 1] - x2[k], z[k, 2] - f_bar[k]]))
        rows.append((bound, actual))
    return norms, rows


def test_leso_error_norms_have_their_closed_forms():
    obs = LinearESO(2, OMEGA0, 57.78, 1e-3)
    got = [_l1(obs.A_obs, np.array([0.0, 0.0, 1.0]), i) for i in range(3)]
    np.testing.assert_allclose(got, [1 / OMEGA0 ** 3, 3 / OMEGA0 ** 2, 3 / OMEGA0], rtol=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("scenario", CASES)
def test_leso_estimates_converge_on_the_mujoco_plant_within_the_observer_bound(runs, scenario):
    res = runs[(scenario, "asmc")]
    _, rows = _leso_bounds(res, _b0(scenario), np.arange(2.5, 29.5, 0.5))
    for bound, actual in rows:
        assert np.all(actual <= bound), (actual, bound)
    # and the bound is informative: from 5 s on, the observation's share of the band of
    # test_pitch_settles_into_the_dead_zone_band, η1 (1 + δ1/c1) with δ1 = 3 ω0, is below the
    # control's 1.05 ε/(κ c1), so that test is about the control, not the observation
    eta1 = max(b[0] for b, _ in rows[5:])
    assert eta1 * (1 + 3 * OMEGA0 / C1) < 1.05 * EPS / (KAPPA * C1)


@pytest.mark.slow
@pytest.mark.parametrize("scenario", CASES)
def test_pitch_settles_into_the_dead_zone_band(runs, scenario):
    res = runs[(scenario, "asmc")]
    tr = res.trace
    t, x1 = tr.t, tr["q"][:, 0, 0]
    sigma, s = tr["ctrl/sigma"][:, 0, 0], tr["ctrl/s"][:, 0, 0]
    outside = np.flatnonzero(np.abs(sigma) >= EPS)
    k_r = outside[-1] + 1
    delta = np.log(20.0 * KAPPA * abs(s[k_r]) / EPS) / KAPPA
    t_settle = t[k_r] + delta
    assert t_settle < t[-1] - 1.0, f"no time left to settle: t_r = {t[k_r]:.2f} s, Δ = {delta:.2f} s"
    _, rows = _leso_bounds(res, _b0(scenario), np.arange(max(2.5, t[k_r]), 29.5, 0.5))
    eta1 = max(b[0] for b, _ in rows)
    band = 1.05 * EPS / (KAPPA * C1) + eta1 + 19.5 * eta1 / C1
    after = t >= t_settle
    assert np.max(np.abs(x1[after])) <= band
    # the estimated surface obeys the same band (the law acts on the estimate)
    assert np.max(np.abs(s[after])) <= 1.05 * EPS / KAPPA + C1 * eta1 + 19.5 * eta1


@pytest.mark.slow
def test_adaptive_control_is_far_smoother_than_first_order_smc_that_tracks_better(runs):
    """Same surface, observer and reaching gain: (4.22) integrates the switching, the first-order
    SMC applies it. TV on every tick (a coarse grid would hide the chattering)."""
    a, f = runs[("vtol", "asmc")].trace, runs[("vtol", "smc1")].trace
    tv_a, tv_f = (metrics.tv(x["u"][:, 0, 0]) for x in (a, f))
    assert tv_a < tv_f                   # the claim is an ordering, with no factor to derive
    # per tick, by construction: (4.22) moves u by h|u̇| per tick. The first-order law
    # u = −(cB)⁻¹[cA E + k1 s + K sign s] acts on the estimated E = [x̂1 − r, x̂2]. At every sign
    # change of s it jumps by at least (2K − |cA ΔE + k1 Δs|)/|cB|, computed from the run and
    # the gains. Every step of the adaptive voltage is below the smallest such jump.
    from mjsmc.scenarios import get_scenario

    law = get_scenario("vtol").setup(None, "smc1").controller.law
    u_a, u_f, s = a["u"][:, 0, 0], f["u"][:, 0, 0], f["ctrl/s"][:, 0, 0]
    E = f["ctrl/x_hat"][:, 0, :] - np.array([f["q_d"][0, 0, 0], 0.0])
    flips = np.flatnonzero(s[1:] * s[:-1] < 0) + 1
    jumps = np.abs(u_f[flips] - u_f[flips - 1])
    cont = np.abs((E[flips] - E[flips - 1]) @ (law.c @ law.A) + law.k1 * (s[flips] - s[flips - 1]))
    assert flips.size and np.all(jumps >= (2 * law.K - cont) / abs(law.cB) - 1e-12)
    assert np.max(np.abs(np.diff(u_a))) < jumps.min()
    # the comparison is fair: the first-order SMC is not losing on tracking
    assert np.sum(np.abs(f["e"][:, 0, 0])) <= np.sum(np.abs(a["e"][:, 0, 0]))


@pytest.mark.slow
def test_first_order_smc_reaches_its_surface_in_the_reaching_time(runs):
    """ṡ = −k1 s − K sign s + d with |d| <= 0.65 < K = 1 (the matched f_m): |s| reaches 0 by
    t <= ln(1 + k1 |s(0)| / (K − 0.65)) / k1, plus the LESO's initial transient (5 / ω0)."""
    tr = runs[("vtol", "smc1")].trace
    t, s = tr.t, tr["ctrl/s"][:, 0, 0]
    t_reach = np.log(1 + 5.0 * abs(s[0]) / (1.0 - 0.65)) / 5.0 + 5.0 / OMEGA0
    k = np.flatnonzero(np.sign(s[1:]) != np.sign(s[:-1]))
    assert k.size and t[k[0] + 1] <= t_reach


@pytest.mark.slow
def test_batch_of_vtols_equals_single_runs():
    o = {"loop.duration": 2.0, "metrics.stop": 2.0}
    members = [{"plant.scale_AB": 1.0}, {"plant.scale_AB": 1.25}, {"plant.l2": 0.12}]
    batch = mjsmc.run_batch("vtol", "asmc", members=members, overrides=o)
    for i, m in enumerate(members):
        single = mjsmc.run("vtol", "asmc", overrides={**o, **m})
        for key in ("q", "u", "ctrl/x_hat", "ctrl/f_hat", "ctrl/T_hat"):
            np.testing.assert_array_equal(batch.trace[key][:, i], single.trace[key][:, 0])


def test_propeller_is_drawn_turning_at_the_display_speed():
    """Held at the trim (u = 0, i_m = i_eq) the drawn speed is DISPLAY_FAN_SPEED, so after 0.5 s
    the propeller has turned 0.5 DISPLAY_FAN_SPEED about the fan axis; the physics is unaffected."""
    import mujoco

    plant = vtol.make_plant(vtol.ACTUAL, (0.0, 0.0), substeps=10)
    plant.apply(np.zeros((1, 1)))
    for k in range(500):
        plant.advance(1e-3 * k, None)
    m = plant.measure(0.5)
    assert abs(m["q"][0, 0]) < 1e-12                      # the trim holds
    np.testing.assert_allclose(plant.spin_angle[0, 0], 0.5 * vtol.DISPLAY_FAN_SPEED, rtol=1e-12)
    _, xquat = plant.body_poses(0)
    b = mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_BODY, "propeller")
    rel = np.empty(4)
    mount = plant._xquat[0][b]
    mujoco.mju_mulQuat(rel, np.array([mount[0], *-mount[1:]]), xquat[b])
    ang = 0.5 * vtol.DISPLAY_FAN_SPEED
    np.testing.assert_allclose(rel, [np.cos(ang / 2), 0.0, 0.0, np.sin(ang / 2)], atol=1e-12)
