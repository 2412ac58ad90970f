"""VTOL aircraft of thesis section 4.4: the W_g B check, K, and both adaptive SMCs in the loop.

Control rate 1 kHz: the thesis's fixed step (ODE4, h = 0.001 s, section 4.4.4). The closed-loop
runs are shared by a module fixture (about 20 s in all). ``PYTHONPATH=. python
tests/test_vtol_aircraft.py`` prints the numbers quoted in docs/vtol-aircraft.md (20 s runs).
"""

from __future__ import annotations

import numpy as np
import pytest

from mjsmc.controllers.adaptive_pi_surface import (
    AdaptivePISurfaceSMC,
    AdaptiveSurface,
    WenChengSMC,
    place_K,
)
from mjsmc.loop import LoopConfig, simulate
from mjsmc.metrics import tv
from mjsmc.plants import vtol_aircraft as vtol
from mjsmc.signals import ConstantReference
from mjsmc.statespace import StateSpacePlant

RATE = 1000.0
DT = 1.0 / RATE
REF = ConstantReference((0.0, 0.0, 0.0, 0.0))
T_PI, T_WC = 9.0, 7.0          # horizons of the convergence runs [s]
T_SHORT = 0.5                  # horizon of the batch / determinism runs [s]
BAND_PI, BAND_WC = 0.1, 1.0    # ‖x‖ bands (mixed units: knots, deg/s, deg)
REACH = 0.05                   # ‖l‖ (proposed) / ‖σ‖ (Wen & Cheng) below which the manifold is reached


MODEL = {"A": vtol.A, "B": vtol.B, "Wg": vtol.WG}   # the controllers' nominal model: (4.130) without ξ, p


def make(ctrl_cls, **kw):
    """A controller on the nominal model; the proposed law with the poles of section 4.4.4."""
    poles = {"poles": vtol.POLES} if ctrl_cls is AdaptivePISurfaceSMC and "K" not in kw else {}
    return ctrl_cls(DT, **{**MODEL, **poles, **kw})


def run(ctrl_cls, x0, duration, **kw):
    x0 = np.atleast_2d(np.asarray(x0, dtype=float))
    plant = StateSpacePlant(vtol.dynamics, x0, 2, vtol.VTOLParams(), DT)
    return simulate(plant, make(ctrl_cls, **kw), REF, LoopConfig(control_rate=RATE, duration=duration))


def slowest_pi_sliding(phi_max: float, rho: float = 0.1971) -> float:
    """max Re eig(A + BK − B N(φ̂2) W_g A) over φ̂2 ∈ [0, phi_max]: on σ' ≡ 0 the nominal closed loop is
    ẋ = (A + BK − B N W_g A) x (from σ̇' = 0 solved for the input, see docs/vtol-aircraft.md §4)."""
    g, K = AdaptiveSurface(vtol.A, vtol.B, vtol.WG, rho=rho), place_K(vtol.A, vtol.B, vtol.POLES)
    worst = -np.inf
    for phi in np.linspace(0.0, phi_max, 41):
        N = g.N(np.array([phi]))[0]
        worst = max(worst, np.max(np.linalg.eigvals(vtol.A + vtol.B @ K - vtol.B @ N @ g.Wg @ vtol.A).real))
    return float(worst)


def _stays_in(t, nx, band):
    out = np.flatnonzero(nx > band)
    return 0.0 if out.size == 0 else (np.inf if out[-1] + 1 >= len(t) else t[out[-1] + 1])


def convergence_pi(trace, band: float):
    """(t_reach, T_c, t_in) of the proposed law. t_reach: first ‖l‖ < REACH. On l ≡ 0, σ' decays
    at κ = 1.25 and x obeys ẋ = (A+BK−BNW_gA)x + (σ' forcing), so the slowest rate is
    λ = max(−κ, slowest_pi_sliding) and T_c = t_reach + ln(‖x(t_reach)‖/band)/|λ|;
    t_in: the measured time after which ‖x‖ stays in the band."""
    t, nx = trace.t, np.linalg.norm(trace["q"][:, 0], axis=1)
    nl = np.linalg.norm(trace["ctrl/l"][:, 0], axis=1)
    lam = max(-1.25, slowest_pi_sliding(float(trace["ctrl/phi2_hat"][-1, 0, 0])))
    k = int(np.flatnonzero(nl < REACH)[0])
    return t[k], t[k] + max(0.0, np.log(nx[k] / band)) / abs(lam), _stays_in(t, nx, band)


def convergence_wc(trace, band: float, rho: float = 1.0):
    """(t_reach, T_c, t_in) of Wen & Cheng's law. t_reach: first ‖σ‖ < REACH. Afterwards
    ‖z‖ ≤ ‖z(t_reach)‖e^{−ρ(t−t_reach)} (ż = −(φ̂2+ρ)z on σ = 0, (4.104)-(4.105)) and
    x = W(t)z + Bσ (4.101), so ‖x‖ ≤ w‖z‖ + ‖B‖ σ_max with w = max ‖W(t)‖₂ over the run's φ̂2 and
    σ_max = max ‖σ‖ after t_reach: T_c = t_reach + ln(w‖z(t_reach)‖/(band − ‖B‖σ_max))/ρ."""
    t, nx = trace.t, np.linalg.norm(trace["q"][:, 0], axis=1)
    ns = np.linalg.norm(trace["ctrl/sigma"][:, 0], axis=1)
    nz = np.linalg.norm(trace["ctrl/z"][:, 0], axis=1)
    g = AdaptiveSurface(vtol.A, vtol.B, vtol.WG, rho=rho)
    phis = trace["ctrl/phi2_hat"][:, 0, 0]
    w = max(np.linalg.norm(g.Wgp - vtol.B @ g.N(np.array([ph]))[0], 2)
            for ph in np.linspace(phis.min(), phis.max(), 41))
    k = int(np.flatnonzero(ns < REACH)[0])
    margin = band - np.linalg.norm(vtol.B, 2) * ns[k:].max()
    assert margin > 0, "the sliding band of σ is too wide for this band of x"
    return t[k], t[k] + max(0.0, np.log(w * nz[k] / margin)) / rho, _stays_in(t, nx, band)


# under pytest -n one worker runs this module: its module fixtures (the 9 s and 7 s runs) are made once
pytestmark = pytest.mark.xdist_group("test_vtol_aircraft")


@pytest.fixture(scope="module")
def runs():
    return {"pi": run(AdaptivePISurfaceSMC, vtol.X0, T_PI), "wc": run(WenChengSMC, vtol.X0, T_WC)}


def test_wg_b_printed_misprint_and_corrected():
    # The printed B (B11 = -0.4422) violates W_g B = 0 by O(1) in its first column (2 B11 W_g[:, 0]
    # = 0.06, 0.79), and solving W_g B = 0 for B11 alone gives +0.4422 from both printed rows:
    # facts about the printed numbers only, so not asserted; the module's B is the printed one
    # with that sign corrected,
    assert vtol.B[0, 0] == -vtol.B_PRINTED[0, 0] and np.array_equal(vtol.B[1:], vtol.B_PRINTED[1:])
    # and with it the printed W_g is orthogonal to B to the printed rounding: half a unit of the
    # last printed digit of each entry (W_g to 4 decimals but 0.72, 0.136, -0.028; B to 4 decimals
    # but -5.52, 4.49), |(W_g B)_ik| <= Σ_j ε(W)_ij |B_jk| + Σ_j |W_ij| ε(B)_jk
    eps_w = np.array([[5e-5, 5e-5, 5e-5, 5e-3], [5e-5, 5e-5, 5e-4, 5e-4]])
    eps_b = np.array([[5e-5, 5e-5], [5e-5, 5e-5], [5e-3, 5e-3], [0.0, 0.0]])
    tol = eps_w @ np.abs(vtol.B) + np.abs(vtol.WG_PRINTED) @ eps_b
    assert np.all(np.abs(vtol.WG_PRINTED @ vtol.B) <= tol)
    # the projected W_g (used by the controllers) is orthogonal exactly, and stays within that
    # printed rounding of every entry
    np.testing.assert_allclose(vtol.WG @ vtol.B, 0.0, atol=1e-14)
    assert np.all(np.abs(vtol.WG - vtol.WG_PRINTED) <= eps_w)


def test_surface_geometry():
    g = AdaptiveSurface(vtol.A, vtol.B, vtol.WG)
    np.testing.assert_allclose(g.Bp @ vtol.B, np.eye(2), atol=1e-13)
    N = g.N(np.array([0.3]))[0]
    s = g.Bp + N @ g.Wg
    M = np.vstack([g.Wg, s])
    Minv = np.hstack([g.Wgp - vtol.B @ N, vtol.B])                        # (4.100)
    np.testing.assert_allclose(M @ Minv, np.eye(4), atol=1e-12)
    # the reduced dynamics (4.104) with v = −N z: ż = −(φ̂2 + ρ) z
    np.testing.assert_allclose(g.Abar - g.Bbar @ N, -(0.3 + 0.1971) * np.eye(2), atol=1e-12)


def test_K_places_the_eigenvalues():
    K = place_K(vtol.A, vtol.B, vtol.POLES)
    eig = np.sort(np.linalg.eigvals(vtol.A + vtol.B @ K).real)
    np.testing.assert_allclose(eig, np.sort(vtol.POLES), rtol=1e-9)
    assert np.max(np.abs(np.linalg.eigvals(vtol.A + vtol.B @ K).imag)) < 1e-9


def test_dynamics_batched_and_nominal():
    rng = np.random.default_rng(1)
    x, u = rng.normal(size=(3, 4)), rng.normal(size=(3, 2))
    f = vtol.dynamics(0.7, x, u, vtol.NOMINAL)
    np.testing.assert_allclose(f, x @ vtol.A.T + u @ vtol.B.T, atol=1e-14)
    full = vtol.dynamics(0.7, x, u)
    np.testing.assert_allclose(full, f + vtol.xi(0.7, x) @ vtol.B.T + vtol.p(0.7, x), atol=1e-13)
    np.testing.assert_array_equal(vtol.dynamics(0.7, x[1:2], u[1:2]), full[1:2])


@pytest.mark.slow
def test_proposed_converges_into_band(runs):
    tr = runs["pi"]
    # the sliding dynamics are stable over the run's φ̂2 (their rate enters T_c); the reaching
    # time enters T_c too, so neither gets a bound of its own
    assert slowest_pi_sliding(float(tr["ctrl/phi2_hat"][-1, 0, 0])) < 0
    t_reach, t_c, t_in = convergence_pi(tr, BAND_PI)
    assert t_in <= t_c < T_PI - 0.5, (t_reach, t_c, t_in)


@pytest.mark.slow
def test_wen_cheng_converges_into_band(runs):
    tr = runs["wc"]
    t_reach, t_c, t_in = convergence_wc(tr, BAND_WC)          # t_reach enters T_c
    assert t_in <= t_c < T_WC - 0.5, (t_reach, t_c, t_in)


@pytest.mark.slow
def test_proposed_has_less_control_variation(runs):
    T = min(T_PI, T_WC)
    n = round(T * RATE) + 1
    tv_pi = tv(runs["pi"]["u"][:n, 0])
    tv_wc = tv(runs["wc"]["u"][:n, 0])
    assert np.all(tv_pi < tv_wc), (tv_pi, tv_wc)      # the claim is an ordering, with no factor
    # Per tick, by construction. The proposed law integrates u̇, so each step is h‖u̇‖. Wen &
    # Cheng's u = −s(t)A x − (B̂0 + B̂1‖x‖ + η) σ/‖σ‖ switches direction whenever σ_k·σ_{k−1} < 0.
    # Two unit vectors with a negative dot product are more than √2 apart. So, with
    # g = B̂0 + B̂1‖x‖ + η ≥ η, ‖Δ(g σ/‖σ‖)‖ > √2 min(g_k, g_{k−1}) ≥ √2 η. The jump is then
    # ‖Δu‖ ≥ √2 η − ‖Δ(s(t)A x)‖, computed from the run and the gains. Every step of the
    # proposed input is below the smallest such jump.
    wc, pi = runs["wc"], runs["pi"]
    ctrl = make(WenChengSMC)                            # the run's controller: its surface and η
    g, eta = ctrl.geo, ctrl.eta
    sig = wc["ctrl/sigma"][:n, 0]
    rev = np.flatnonzero(np.sum(sig[1:] * sig[:-1], axis=1) < 0) + 1
    sAx = g.sA_times(g.N(wc["ctrl/phi2_hat"][:n, 0, 0]), wc["q"][:n, 0])
    u_wc, u_pi = wc["u"][:n, 0], pi["u"][:n, 0]
    jumps = np.linalg.norm(u_wc[rev] - u_wc[rev - 1], axis=1)
    lower = np.sqrt(2) * eta - np.linalg.norm(sAx[rev] - sAx[rev - 1], axis=1)
    assert rev.size and np.all(jumps >= lower - 1e-12)
    assert np.max(np.linalg.norm(np.diff(u_pi, axis=0), axis=1)) < jumps.min()


@pytest.mark.slow
@pytest.mark.parametrize("cls,key", [(AdaptivePISurfaceSMC, "pi"), (WenChengSMC, "wc")])
def test_batch_equals_single_runs_and_determinism(runs, cls, key):
    x0b = np.array([vtol.X0, [-1.0, 0.5, 0.0, -0.5]])
    batch = run(cls, x0b, T_SHORT)
    single1 = run(cls, x0b[1], T_SHORT)
    n = len(batch)
    full = runs[key]            # member 0 = the convergence run truncated (and a rerun of it)
    for name in ("q", "u", "ctrl/B_hat", "ctrl/phi2_hat"):
        np.testing.assert_array_equal(batch[name][:, 0], full[name][:n, 0])
        np.testing.assert_array_equal(batch[name][:, 1], single1[name][:, 0])


@pytest.mark.slow
def test_determinism(runs):
    again = run(AdaptivePISurfaceSMC, vtol.X0, T_SHORT)
    n = len(again)
    for name in again.signals:
        np.testing.assert_array_equal(again[name], runs["pi"][name][:n])


if __name__ == "__main__":
    for key, cls, band in (("wc", WenChengSMC, BAND_WC), ("pi", AdaptivePISurfaceSMC, BAND_PI)):
        tr = run(cls, vtol.X0, 20.0)
        u = tr["u"][:, 0]
        nx = np.linalg.norm(tr["q"][:, 0], axis=1)
        for b in (0.5, 0.1, 0.05):
            print(f"{cls.__name__}: stays in ||x|| <= {b} from t = {_stays_in(tr.t, nx, b):.3f} s (20 s run)")
        conv = convergence_wc(tr, band) if key == "wc" else convergence_pi(tr, band)
        print(f"  band {band}: (t_reach, derived T_c, measured t_in) = {conv}")
        if key == "pi":
            print("  slowest PI sliding eigenvalue", slowest_pi_sliding(float(tr["ctrl/phi2_hat"][-1, 0, 0])))
        for T in (7.0, 20.0):
            n = round(T * RATE) + 1
            print(f"  0-{T:g} s: peak |u| = {np.abs(u[:n]).max(axis=0)}, TV = {tv(u[:n])}")
        print("  final phi2_hat, B_hat:", tr["ctrl/phi2_hat"][-1, 0], tr["ctrl/B_hat"][-1, 0])
