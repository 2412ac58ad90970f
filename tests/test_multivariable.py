"""The Chapter 4 adaptive SMC law: the thesis's stability certificates and closed-loop behaviour."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from mjsmc.controllers.base import Controller
from mjsmc.controllers.multivariable import AdaptiveSMCLaw, FirstOrderSMCLaw
from mjsmc.errors import ConfigError
from mjsmc.loop import LoopConfig, simulate
from mjsmc.metrics import tv
from mjsmc.signals import ConstantReference
from mjsmc.statespace import StateSpacePlant

# Table 4.1 and the linearisation (4.31)-(4.34) as printed
LM, LT, KV, KH = 0.236, 0.25, 0.0095, 0.0054
D, E_, G, SF, GR, TTR, TMR = 1.6065e-3, 4.90092e-2, 6.3306e-3, 8.43318e-4, 9.81, 0.3842, 1.432
A_H = np.array([[0, 1, 0], [0, -KH / (E_ + G), 301.88 * LT * SF / (E_ + G)], [0, 0, -1 / TTR]])
B_H = np.array([0, 0, 1 / TTR])
A_V = np.array([[0, 1, 0], [-0.153 * GR, -9.1 * KV, 1114.65 * LM * SF], [0, 0, -1 / TMR]])
B_V = np.array([0, 0, 1 / TMR])


def _a_vv(c1, c2, c3, A=A_V):
    """(4.79)-(4.81): the PI sliding dynamics on χ = [∫e11v, e11v, e12v]."""
    a11, a12 = A[:2, :2], A[:2, 2:]
    avs = a11 - a12 @ np.array([c1]) / c2
    avt = a12 @ np.array([c3]) / c2
    return np.array([[0, 1, 0], [0, 0, 1], [-avt[1, 0], avs[1, 0] - avt[1, 1], avs[1, 1]]])


def _unit_matrices(n):
    return [np.outer(np.eye(n)[i], np.eye(n)[j]) for i in range(n) for j in range(n)]


def test_horizontal_certificate_4_87_matches_the_scenarios_surface():
    """The TRMS scenario's c_h on the module's (4.31) makes the printed P_h (4.87) solve (4.60)
    with the printed R_h, to the printed digits: P and R are printed to 0.01, so P is within
    0.005 + 0.005 max Σ_kl |L⁻¹(E_kl)| (L the Lyapunov operator, E_kl the unit matrices)."""
    from mjsmc.plants import trms
    from mjsmc.scenarios import get_scenario

    c = np.array(get_scenario("trms-step").data["controllers"]["asmc"]["c_h"])     # [c1h, c2h]
    A = trms.printed_linearization()["A_h"]
    a_hs = A[:2, :2] - A[:2, 2:] @ c[None, :2] / c[2]                               # (4.59)
    R_h = np.array([[98.61, 7.98], [7.98, 78.29]])
    P = solve_continuous_lyapunov(a_hs.T, -R_h)                                    # (4.60)
    tol = 0.005 + 0.005 * np.max(sum(np.abs(solve_continuous_lyapunov(a_hs.T, -E)) for E in _unit_matrices(2)))
    np.testing.assert_allclose(P, [[122.27, 27.28], [27.28, 53.24]], rtol=0, atol=tol)


def test_vertical_certificate_4_88_needs_c1v_11_7_and_c3v_7_0p8_not_the_printed_values():
    """R_v = −(a_vvᵀP_v + P_v a_vv) with the printed P_v (4.88): the printed c1v = [11 8], c3v = [7 0.5]
    miss R_v by 7.4; the scenario's c1v = [11 7], c3v = [7 0.8] reproduce it to its printed digits:
    R_v is printed to 0.1 and P_v to 0.01, so within 0.05 + 0.005 max Σ_kl |a_vvᵀE_kl + E_kl a_vv|."""
    from mjsmc.plants import trms
    from mjsmc.scenarios import get_scenario

    g = get_scenario("trms-step").data["controllers"]["asmc"]
    c, c3 = np.array(g["c_v"]), np.array(g["c3_v"])
    A_v = trms.printed_linearization()["A_v"]
    Pv = np.array([[105.10, 30.49, 59.89], [30.49, 288.55, 28.08], [59.89, 28.08, 199.89]])
    Rv = np.array([[15.5, 1.5, 8.3], [1.5, 35.6, 1.3], [8.3, 1.3, 30.1]])

    def miss_and_tol(c1, c3):
        A = _a_vv(c1, c[2], c3, A_v)
        tol = 0.05 + 0.005 * np.max(sum(np.abs(A.T @ E + E @ A) for E in _unit_matrices(3)))
        return np.max(np.abs(-(A.T @ Pv + Pv @ A) - Rv)), tol

    miss, tol = miss_and_tol([11, 8], [7, 0.5])
    assert miss > tol                                    # the printed gains: off by 7.4
    miss, tol = miss_and_tol(c[:2], c3)
    assert miss <= tol
    assert np.all(np.linalg.eigvals(_a_vv(c[:2], c[2], c3, A_v)).real < 0)


class _Subsystem(Controller):
    """Adapter: a law on a 3-state plant measured in full (E = x − [r, 0, 0])."""

    def __init__(self, law, dt):
        super().__init__(dt)
        self.law = law

    def reset(self, t, meas, ref):
        E = meas["x"] - ref[0]
        self.law.reset(E.shape[0], E)
        self.u = np.zeros((E.shape[0],))
        return self.u[:, None].copy()

    def update(self, t, meas, ref):
        E = meas["x"] - ref[0]
        self.u, self.sig = self.law.step(E, meas["xdot"] - ref[1], self.u)
        return self.u[:, None].copy()

    def signals(self):
        return {k: np.atleast_1d(v).reshape(self.u.shape[0], -1) for k, v in self.sig.items()}


def _run(law, A, B, x0, r, f_extra=None, duration=30.0, rate=100.0):
    def f(t, x, u, p):
        xd = x @ A.T + u * B
        if f_extra is not None:
            xd = xd + f_extra(x)
        return xd

    plant = StateSpacePlant(f, np.array([x0]), 1, None, 1.0 / rate)
    ref = ConstantReference((r, 0.0, 0.0))
    return simulate(plant, _Subsystem(law, 1.0 / rate), ref, LoopConfig(control_rate=rate, duration=duration))


def _hs_law(**kw):
    g = dict(c=[11.0, 7.0, 7.0], kappa=2.0, k1=1.0, rate=0.1, T0=0.7, epsilon=1e-3)
    g.update(kw)
    return AdaptiveSMCLaw(A_H, B_H, 0.01, **g)


@pytest.mark.slow
def test_adaptive_smc_drives_the_linear_horizontal_model_to_the_set_point():
    tr = _run(_hs_law(), A_H, B_H, [0.0, 0.0, 0.0], 1.0)
    # on the nominal model (no uncertainty) the sliding dynamics a_hs has eigenvalues -0.62 ± 1.19j:
    # after 25 s the error is below e^{-0.62·(25-5)} of the initial 1 rad, allowing 5 s to reach σ = 0
    assert abs(tr["e"][-1, 0, 0]) < np.exp(-0.62 * 20)
    assert np.all(np.isfinite(tr["u"]))


def test_adaptive_gain_grows_only_outside_the_dead_zone():
    tr = _run(_hs_law(epsilon=1e9), A_H, B_H, [0.0, 0.0, 0.0], 1.0, duration=2.0)
    assert np.all(tr["ctrl/T_hat"] == 0.7)
    tr = _run(_hs_law(epsilon=0.0), A_H, B_H, [0.0, 0.0, 0.0], 1.0, duration=2.0)
    assert tr["ctrl/T_hat"][-1, 0, 0] > 0.7


@pytest.mark.slow
def test_pi_surface_removes_the_pitch_offset_that_the_plain_surface_leaves():
    """Holding the pitch at r needs a non-zero motor state x6 (gravity (4.34)), but E_v's third
    component is x6 itself (r_2v = 0, (4.40)): on s = c E = 0 that forces an offset e1. The
    steady state of A_V with s = 0 gives it in closed form; the PI surface (4.67) removes it."""
    r = 0.2
    c = np.array([11.0, 7.0, 12.0])
    # steady state: a21 (r + e1) + a23 x6 = 0 and c1 e1 + c3 x6 = 0 (x4 = 0)
    M = np.array([[A_V[1, 0], A_V[1, 2]], [c[0], c[2]]])
    e1_ss = np.linalg.solve(M, [-A_V[1, 0] * r, 0.0])[0]
    kw = dict(kappa=2.0, k1=1.3, rate=0.8, T0=0.5, epsilon=1e-3)
    p = _run(AdaptiveSMCLaw(A_V, B_V, 0.01, c=c, **kw), A_V, B_V, [0.0, 0.0, 0.0], r, duration=80.0)
    pi = _run(AdaptiveSMCLaw(A_V, B_V, 0.01, c=c, c3=[7.0, 0.8], **kw), A_V, B_V, [0.0, 0.0, 0.0], r, duration=80.0)
    # 1 %: the slowest sliding eigenvalue is −0.108 (plain, a_vs) and −0.070 (PI, _a_vv), so 80 s
    # leave e^{−0.108·80} = 2e-4 and e^{−0.070·80} = 3.7e-3 of the initial offset (|r| = 1.14 |e1_ss|):
    # 0.02 % and 0.4 % of e1_ss, with a factor 2.4 left for the reaching phase and the modes' shape
    assert p["e"][-1, 0, 0] == pytest.approx(e1_ss, rel=0.01)
    assert abs(pi["e"][-1, 0, 0]) < 0.01 * abs(e1_ss)


@pytest.mark.slow
def test_second_order_smc_input_is_smoother_than_first_order_smc_on_the_same_surface():
    cfg = dict(c=[11.0, 7.0, 7.0], k1=1.0)
    adaptive = _run(_hs_law(), A_H, B_H, [0.0, 0.0, 0.0], 1.0, duration=20.0)
    K = 0.7
    first = _run(FirstOrderSMCLaw(A_H, B_H, 0.01, K=K, **cfg), A_H, B_H, [0.0, 0.0, 0.0], 1.0, duration=20.0)
    u_a, u_f = adaptive["u"][:, 0, 0], first["u"][:, 0, 0]
    # the claim is an ordering, with no factor to derive
    assert tv(u_a) < tv(u_f)
    # per tick, by construction: (4.22) integrates u̇, so each step is h|u̇|. The first-order law
    # u = −(cB)⁻¹[cA E + k1 s + K sign s] jumps at every sign change of s. The jump is at least
    # (2K − |cA ΔE + k1 Δs|)/|cB|, computed from the run and the gains. Every step of the
    # adaptive input is below the smallest such jump.
    c, k1 = np.array(cfg["c"]), cfg["k1"]
    cB, cA = float(c @ B_H), c @ A_H
    E, s = first["e"][:, 0, :], first["ctrl/s"][:, 0, 0]
    flips = np.flatnonzero(s[1:] * s[:-1] < 0) + 1
    jumps = np.abs(u_f[flips] - u_f[flips - 1])
    cont = np.abs((E[flips] - E[flips - 1]) @ cA + k1 * (s[flips] - s[flips - 1]))
    assert flips.size and np.all(jumps >= (2 * K - cont) / abs(cB) - 1e-12)
    assert np.max(np.abs(np.diff(u_a))) < jumps.min()


@pytest.mark.slow
@pytest.mark.parametrize("source", ["nominal", "difference", "levant"])
def test_realisable_sdot_sources_still_reach_the_set_point(source):
    """Levant's standard gains λ1 = 1.5√L, λ2 = 1.1L for L = 25, a bound on |s̈| over the whole
    run (the exact-ṡ run peaks at 22.4 in its first second): every realisable ṡ drives the
    nominal horizontal model into a 5 % band."""
    tr = _run(_hs_law(sdot=source, levant_gains=(7.5, 27.5)), A_H, B_H, [0.0, 0.0, 0.0], 1.0)
    assert abs(tr["e"][-1, 0, 0]) < 0.05


def test_singular_cb_is_rejected():
    with pytest.raises(ConfigError):
        AdaptiveSMCLaw(A_H, B_H, 0.01, c=[1.0, 1.0, 0.0], kappa=2.0, k1=1.0, rate=0.1, T0=0.7, epsilon=0.0)
