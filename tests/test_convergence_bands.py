"""Convergence bands of the Chapter 3 and section 6.2 adaptive SMCs, each derived from the
controller's own equations, its gains, the known disturbance and the control period h, then
checked against the simulated trace. Derivations, constants and measured margins:
docs/convergence-bands.md (section numbers below refer to it).

Common notation: samples k at t_k = k h (h = 5 ms), σ_k, s_k, T̂_k the controller's values at
tick k (T̂ before its update), u_k the command held on [t_k, t_{k+1}), Δu_k = u_k − u_{k−1}.
The plant's derivative at tick k is measured under the held u_{k−1} (mjsmc.loop), so the
sampled σ-dynamics of both laws are first-order maps driven by sign(σ_k); every band below is a
bounding sequence for one of these maps, so each can fail if the trace leaves it.

The thesis's continuous-time arguments ((3.24), (6.24)) only give "σ → 0 once T̂ exceeds the
uncertainty's rate". The bands add what sampling at h does to that: the sign term overshoots by
h T̂ per tick (the floor of σ), and the controller's one-step backward differences / held input
leave O(h) terms that are bounded here explicitly, not absorbed in a fitted factor.

The TV orderings the thesis claims are already tested elsewhere (section 5 of the doc lists
where); Table 6.1 makes no TV claim.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mjsmc
from mjsmc.controllers import nonlinear_surface as ns
from mjsmc.scenarios import get_scenario

PD_SURFACES = ("nonlinear", "linear-1", "linear-2", "linear-3")

# The pendulum, process-delay and ship-roll runs are those of test_integral_smc.py,
# test_nonlinear_surface_control.py and test_ship_roll_control.py (tests/conftest.py: shared_run):
# one worker makes them for all four modules. Every test here checks a thesis-horizon run.
pytestmark = [pytest.mark.xdist_group("chapter-3-6-runs"), pytest.mark.slow]


def _ctrl_object(scenario: str, controller: str):
    """The controller the scenario builds (its F, P, a12ᵀP, gains), without running it."""
    setup = get_scenario(scenario).setup(None, controller)
    # reset with the first measurement and reference, as the loop does: the set-point r of Υ
    # comes from the reference
    setup.controller.reset(0.0, setup.plant.measure(0.0), setup.signals.reference(0.0))
    return setup.controller


def _last_outside_dead_zone(sigma: np.ndarray, eps: float) -> int | None:
    """Index of the last sample with |σ| ≥ ε (None if there is none)."""
    idx = np.flatnonzero(np.abs(sigma) >= eps)
    return int(idx[-1]) if idx.size else None


# =============================================================================================
# Chapter 3: the adaptive integral SMC (3.17), (3.22), (3.25)

class Ch3Run:
    """A Chapter 3 adaptive-ism run as arrays (one member, channel 0)."""

    def __init__(self, res):
        tr = res.trace
        g = res.data["controller"]
        self.data = res.data
        self.h = float(tr.t[1] - tr.t[0])
        self.t = tr.t
        self.x = tr["q"][:, 0]
        self.qdot = tr["qdot"][:, 0] if "qdot" in tr.signals else None
        self.u = tr["u"][:, 0, 0]
        self.s = tr["ctrl/s"][:, 0, 0]
        self.sigma = tr["ctrl/sigma"][:, 0, 0]
        self.T = tr["ctrl/T_hat"][:, 0, 0]
        self.w = tr["ctrl/w_nom"][:, 0, 0]
        self.kappa, self.eps, self.nu = float(g["kappa"]), float(g["epsilon"]), float(g["nu"])
        self.du = np.diff(self.u, prepend=float(g.get("u0", 0.0)))     # Δu_k = u_k − u_{k−1}


@pytest.fixture(scope="module")
def ch3_triple():
    # 20 s: with the thesis's gains T̂ still creeps up until ≈ 15.5 s (doc §1.1); 10 s would end
    # before the dead zone holds for good
    return Ch3Run(mjsmc.run("integral-triple", "adaptive-ism", overrides={"loop.duration": 20.0}))


@pytest.fixture(scope="module")
def ch3_pendulum(shared_run):
    return Ch3Run(shared_run("pendulum", "adaptive-ism"))


def _triple_x2_bound(r: Ch3Run) -> np.ndarray:
    """X2_k ≥ max |x2| on [t_k, t_{k+1}] (k = 0..n−2): the larger endpoint plus h·max|x3| (x2 can
    only leave its endpoint interval by turning inside the step, which ẋ2 = x3 bounds)."""
    x2, x3 = np.abs(r.x[:, 1]), np.abs(r.x[:, 2])
    return np.maximum(x2[:-1], x2[1:]) + r.h * np.maximum(x3[:-1], x3[1:])


def _triple_sigma_map_bound(r: Ch3Run) -> np.ndarray:
    """D̄_k ≥ |D_k| (k = 1..n−2; entry 0 is inf) in the exact sampled map of (3.17) on the chain
    (3.26) (b = 1, a = 0; doc §1.2):

        σ_{k+1} = σ_k − h T̂_k sign σ_k + h D_k,
        h D_k = (p_{k+1} − p_k) − Δ²w_k + κ h Δu_k + κ h (p̄_k − p_k),

    p = a sin(ω x1), p̄_k its mean over the step, Δ²w_k = w_{k+1} − 2w_k + w_{k−1} the second
    difference of (3.9) that the backward difference ẇ_nom leaves uncancelled. |ṗ| ≤ a ω |x2|
    bounds the p terms."""
    a, om = float(r.data["plant"]["a"]), float(r.data["plant"]["omega"])
    X2 = _triple_x2_bound(r)
    D = np.full(len(r.t) - 1, np.inf)
    k = np.arange(1, len(r.t) - 1)
    d2w = r.w[k + 1] - 2 * r.w[k] + r.w[k - 1]
    D[k] = a * om * X2[k] * (1 + r.kappa * r.h / 2) + np.abs(d2w) / r.h + r.kappa * np.abs(r.du[k])
    return D


def test_integral_triple_sigma_enters_the_dead_zone_and_the_adaptive_gain_freezes(ch3_triple):
    """Fig. 3.4's claim (T̂ converges): from the last sample t* with |σ| ≥ ε on, (3.25) stops
    T̂. The window after t* must be long enough (3/κ) for the s band below to be tested."""
    r = ch3_triple
    k_star = _last_outside_dead_zone(r.sigma, r.eps)
    assert k_star is not None and r.t[-1] - r.t[k_star] >= 3.0 / r.kappa, (k_star and r.t[k_star])
    assert np.all(r.T[k_star + 1:] == r.T[k_star + 1])
    assert np.all(np.abs(r.sigma[k_star + 1:]) < r.eps)


def test_integral_triple_sigma_stays_in_the_sampled_sliding_band(ch3_triple):
    """doc §1.2. One step of the map gives |σ_{k+1}| ≤ max(|σ_k| − h(T̂_k − D̄_k), h(T̂_k + D̄_k)),
    so β_{k+1} = max(β_k − h(T̂_k − D̄_k), h(T̂_k + D̄_k)), β_{k0} = |σ_{k0}|, bounds |σ| from any k0.
    From k0 = the instant after which T̂ > D̄ for good (the sampled form of (3.24)'s T > |ΔḞ|),
    β falls at h(T̂ − D̄) per tick to the floor h(T̂ + D̄): the resolution of the sampled law,
    ≈ ε itself here (h T̂ = 0.0098), which is why the dead zone only just captures σ."""
    r = ch3_triple
    D = _triple_sigma_map_bound(r)
    below = r.T[:-1] > D
    k0 = int(np.flatnonzero(~below)[-1]) + 1
    assert r.t[k0] < r.t[-1] - 1.0, "T̂ never exceeds the sampled perturbation rate for good"
    beta = np.empty(len(r.t) - k0)
    beta[0] = abs(r.sigma[k0])
    for i, k in enumerate(range(k0, len(r.t) - 1)):
        beta[i + 1] = max(beta[i] - r.h * (r.T[k] - D[k]), r.h * (r.T[k] + D[k]))
    ratio = np.abs(r.sigma[k0:]) / beta
    assert np.all(ratio <= 1.0 + 1e-9), (r.t[k0 + np.argmax(ratio)], ratio.max())


def test_integral_triple_s_decays_into_eps_over_kappa_after_the_dead_zone_engages(ch3_triple):
    """doc §1.3. The controller's s_k = x3(t_k) − x3(0) − h Σ_{j<k} w_j (3.10) (rectangle rule)
    and σ_k = ṡ_k + κ s_k (3.17) satisfy exactly (1 + κh) s_{k+1} = s_k + h σ_{k+1} + h ρ_k with
    ρ_k = (w_{k+1} − w_k) + (p̄_k − p_{k+1}), |p̄_k − p_{k+1}| ≤ (h/2) a ω X2_k. With |σ| < ε after
    t*: B_{k+1} = (B_k + h(ε + |ρ|_k))/(1 + κh), B_{k*} = |s_{k*}|, i.e.
    |s| ≤ |s(t*)| (1+κh)^{−m} + (ε + ρ̄)/κ (1 − (1+κh)^{−m}), the ε/κ band of ṡ + κ s = σ plus
    the rectangle rule's ρ̄/κ."""
    r = ch3_triple
    a, om = float(r.data["plant"]["a"]), float(r.data["plant"]["omega"])
    k_star = _last_outside_dead_zone(r.sigma, r.eps)
    rho = np.abs(np.diff(r.w)) + 0.5 * r.h * a * om * _triple_x2_bound(r)
    B = np.empty(len(r.t) - k_star)
    B[0] = abs(r.s[k_star])
    for i, k in enumerate(range(k_star, len(r.t) - 1)):
        B[i + 1] = (B[i] + r.h * (r.eps + rho[k])) / (1 + r.kappa * r.h)
    assert np.all(np.abs(r.s[k_star:]) <= B * (1 + 1e-12)), np.max(np.abs(r.s[k_star:]) / B)


@pytest.mark.xfail(strict=True, reason=(
    "doc §1.4: (3.24) needs T̂ > |Δ̇| ≈ 70|x2| ≈ 112, but with the printed ν = 5.5, T̂(0) = 0 T̂ is "
    "only 75 at 10 s, so σ is never held (|σ| up to 1.8 in the last second); and even then the "
    "sampled law's resolution h T̂/2 ≈ 0.3 would exceed ε = 0.01 (notes 3-7). T̂ keeps growing "
    "(≈ 2.8/s at the end: Remark 3.2's drift)"))
def test_pendulum_sigma_enters_the_dead_zone_and_the_adaptive_gain_freezes(ch3_pendulum):
    r = ch3_pendulum
    k_star = _last_outside_dead_zone(r.sigma, r.eps)
    assert k_star is not None and r.t[-1] - r.t[k_star] >= 3.0 / r.kappa


def test_pendulum_adaptive_gain_stays_below_the_perturbation_rate_so_3_24_never_applies(ch3_pendulum):
    """The premise of (3.24), T > |ΔḞ|, is what a σ band needs. For (3.27),
    Δ̇ = 7·10 cos(10 x1) x2 − sin(x2) ẋ2 along the trace (ẋ2 from (3.27) with the held u_k);
    the printed ν = 5.5 from T̂(0) = 0 leaves T̂ below it through the whole run, which is why no σ
    band is derivable for the pendulum and the dead-zone test above is an expected failure."""
    from mjsmc.plants import inverted_pendulum as ip

    r = ch3_pendulum
    x = np.stack([r.x[:, 0], r.qdot[:, 0]], axis=1)
    x2dot = ip.pendulum_rhs(0.0, x, r.u[:, None])[:, 1]
    ddelta = 70.0 * np.cos(10.0 * x[:, 0]) * x[:, 1] - np.sin(x[:, 1]) * x2dot
    last = r.t >= r.t[-1] - 1.0
    assert r.T[-1] < np.max(np.abs(ddelta[last])), (r.T[-1], np.max(np.abs(ddelta[last])))
    assert r.T[-1] > r.T[np.flatnonzero(last)[0]]          # and it is still adapting at the end


# =============================================================================================
# Section 6.2: the adaptive SMC on the nonlinear sliding surface (6.18), (6.22)-(6.24)

class NSRun:
    """A NonlinearSurfaceASMC run with the per-tick quantities of doc §2.1.

    For the chains here (ż1 = z2, ż2 = z3, ż3 = a21ᵀz + u + f_m): y = z1, ẏ = z2, ÿ = z3,
    c = [F − Υ w, 1] (w = a12ᵀP), ċ = −Υ̇ [w, 0], c̈ = −Ϋ [w, 0], c⃛ = −Υ⃛ [w, 0]. With
    ż⁺ = A z_k + B(u_k + f_k) (the held u_k), the sampled (6.18) is

        σ_{k+1} = (1 − k1 h) σ_k − h T̂_k sign σ_k + h d̃_k,
        d̃_k = d_k + (cᵀAB + 2ċᵀB + κ cᵀB) Δu_k + r_k / h,   d_k = (cᵀAB + 2ċᵀB) f_k + cᵀB ḟ_k,

    |r_k| ≤ (h²/2) |Ġ| on the step, G = s̈ + κ ṡ with u held. D̄_k bounds |d̃_k|.
    """

    def __init__(self, res, ctrl, f, fdot, fddot):
        tr = res.trace
        self.h = float(tr.t[1] - tr.t[0])
        self.t, self.c = tr.t, ctrl
        self.z = tr["q"][:, 0]
        self.u = tr["u"][:, 0, 0]
        self.s = tr["ctrl/s"][:, 0, 0]
        self.sigma = tr["ctrl/sigma"][:, 0, 0]
        self.T = tr["ctrl/T_hat"][:, 0, 0]
        self.ups_trace = tr["ctrl/upsilon"][:, 0, 0]
        self.du = np.diff(self.u, prepend=0.0)          # the controller starts from u = 0
        # R = r·I: λmin(R) = r; NaN where the controller takes a printed P instead (ship roll)
        self.R = float(res.data["controller"].get("R", np.nan))
        h, A, B, kap = self.h, ctrl.A, ctrl.B, ctrl.kappa
        zdot_plus = self.z @ A.T + np.outer(self.u + f(self.t, self.z), B)     # ż(t_k⁺)
        zdot_minus = np.vstack([zdot_plus[:1], self.z[1:] @ A.T + np.outer(self.u[:-1] + f(self.t[1:], self.z[1:]), B)])
        Gd = []
        for zd in (zdot_plus, zdot_minus):            # |Ġ| at both ends of the step (doc §2.1)
            q = self._terms(self.z, zd, f, fdot, fddot)
            Gd.append(np.abs(q["Gdot"]))
            if zd is zdot_plus:
                self.d, cAB, cdB, cB = q["d"], q["cAB"], q["cdB"], q["cB"]
        Gd_step = np.maximum(Gd[0][:-1], Gd[1][1:])      # step k: ż⁺ at t_k, ż⁻ at t_{k+1}
        self.rem = np.append(0.5 * h * Gd_step, 0.5 * h * Gd[0][-1])
        self.coef = np.abs(cAB + 2 * cdB + kap * cB)
        self.D = np.abs(self.d) + self.coef * np.abs(self.du) + self.rem
        self.cB = cB

    def _terms(self, z, zdot, f, fdot, fddot):
        ctrl, t = self.c, self.t
        A, B, kap, w = ctrl.A, ctrl.B, ctrl.kappa, ctrl.w
        y, yd, ydd, yddd = z[:, 0], z[:, 1], z[:, 2], zdot[:, 2]
        d = y - ctrl.r
        ups = ns.upsilon_gaussian(y, ctrl.r, ctrl.rho, ctrl.psi)
        d1, d2 = -2 * ctrl.psi * d * ups, (4 * ctrl.psi ** 2 * d ** 2 - 2 * ctrl.psi) * ups
        d3 = (-8 * ctrl.psi ** 3 * d ** 3 + 12 * ctrl.psi ** 2 * d) * ups
        u1 = d1 * yd
        u2 = d2 * yd ** 2 + d1 * ydd
        u3 = d3 * yd ** 3 + 3 * d2 * yd * ydd + d1 * yddd
        W = np.append(w, 0.0)
        c = np.concatenate([ctrl.F - ups[:, None] * w, np.ones((len(t), 1))], axis=1)
        cd, cdd, cddd = (-v[:, None] * W for v in (u1, u2, u3))
        e = z - ctrl.zd
        fv, fdv, fddv = f(t, z), fdot(t, z, zdot), fddot(t, z, zdot)
        zdd = zdot @ A.T + np.outer(fdv, B)
        zddd = zdd @ A.T + np.outer(fddv, B)
        def dot(a, b):
            return np.sum(a * b, axis=1)

        cAB, cdB, cB = c @ ctrl.AB, cd @ B, c @ B
        Gdot = (dot(cddd, e) + 3 * dot(cdd, zdot) + 3 * dot(cd, zdd) + dot(c, zddd)
                + kap * (dot(cdd, e) + 2 * dot(cd, zdot) + dot(c, zdd)))
        return {"d": (cAB + 2 * cdB) * fv + cB * fdv, "cAB": cAB, "cdB": cdB, "cB": cB, "Gdot": Gdot}

    # --- the bounding sequences of doc §2.2-§2.4 -----------------------------------------------

    def sigma_envelope(self) -> np.ndarray:
        """β_{k+1} = max((1 − k1 h) β_k, h T̂_k) + h D̄_k, β_0 = |σ_0| (doc §2.2)."""
        k1, h = self.c.k1, self.h
        beta = np.empty(len(self.t))
        beta[0] = abs(self.sigma[0])
        for k in range(len(self.t) - 1):
            beta[k + 1] = max((1 - k1 * h) * beta[k], h * self.T[k]) + h * self.D[k]
        return beta

    def s_envelope(self, beta: np.ndarray) -> np.ndarray:
        """S_{k+1} = e^{−κh} S_k + (1 − e^{−κh}) Σ_k/κ, S_0 = |s_0|, Σ_k ≥ sup |σ(t)| on the step:
        σ jumps by cᵀB Δu_k at t_k, then runs to σ_{k+1}; off its chord by ≤ (h²/8)|Ġ| (doc §2.3)."""
        kap, h = self.c.kappa, self.h
        q = math.exp(-kap * h)
        S = np.empty(len(self.t))
        S[0] = abs(self.s[0])
        for k in range(len(self.t) - 1):
            sig_sup = max(beta[k] + abs(self.cB[k] * self.du[k]), beta[k + 1]) + 0.25 * h * self.rem[k]
            S[k + 1] = q * S[k] + (1 - q) * sig_sup / kap
        return S

    def lyapunov(self):
        """V = e1ᵀ P e1 with e1 = [z1 − r, z2], and the constants of doc §2.4."""
        P = self.c.P
        e1 = self.z[:, :2] - self.c.zd[:2]
        V = np.einsum("ti,ij,tj->t", e1, P, e1)
        lam = np.linalg.eigvalsh(P)
        Pa12 = np.linalg.norm(P @ self.c.a12[:, 0])
        nu = self.R / (2 * lam[-1])                          # V̇ ≤ −ν V + (2‖Pa12‖²/λmin R) s²
        gain = 2 * Pa12 ** 2 / (self.R * nu)                 # V∞ = gain · S²
        return V, lam, Pa12, nu, gain


def _sin_time_run(scenario: str, controller: str, run=mjsmc.run) -> NSRun:
    """A run of a plant whose matched uncertainty is f_m = a sin(ω t) (process with delay, ship roll)."""
    res = run(scenario, controller)
    a, om = float(res.data["plant"]["amplitude"]), float(res.data["plant"]["omega"])
    return NSRun(res, _ctrl_object(scenario, controller),
                 f=lambda t, z: a * np.sin(om * t),
                 fdot=lambda t, z, zd: a * om * np.cos(om * t),
                 fddot=lambda t, z, zd: -a * om ** 2 * np.sin(om * t))


def _pd_run(controller: str, run=mjsmc.run) -> NSRun:
    return _sin_time_run("process-delay", controller, run)


def _tn_run() -> NSRun:
    res = mjsmc.run("triple-nonlinear", "nonlinear", overrides={"loop.duration": 10.0})
    a, om = float(res.data["plant"]["a"]), float(res.data["plant"]["omega"])
    # f = p(x) = a sin(ω x1): ḟ = a ω cos(ω x1) x2, f̈ = a ω (cos(ω x1) x3 − ω sin(ω x1) x2²)
    return NSRun(res, _ctrl_object("triple-nonlinear", "nonlinear"),
                 f=lambda t, z: a * np.sin(om * z[:, 0]),
                 fdot=lambda t, z, zd: a * om * np.cos(om * z[:, 0]) * z[:, 1],
                 fddot=lambda t, z, zd: a * om * (np.cos(om * z[:, 0]) * z[:, 2] - om * np.sin(om * z[:, 0]) * z[:, 1] ** 2))


@pytest.fixture(scope="module")
def pd_runs(shared_run):
    return {c: _pd_run(c, shared_run) for c in PD_SURFACES}


@pytest.fixture(scope="module")
def tn_run():
    return _tn_run()


def _bands(run: NSRun):
    beta = run.sigma_envelope()
    return beta, run.s_envelope(beta)


def test_nonlinear_surface_quantities_reproduce_the_controller_surface(pd_runs, tn_run):
    """The bands' Υ(y) and d are computed from the trace state; check Υ against the controller's
    own recorded value so a drift between the two cannot pass silently."""
    for run in (*pd_runs.values(), tn_run):
        ups = ns.upsilon_gaussian(run.z[:, 0], run.c.r, run.c.rho, run.c.psi)
        np.testing.assert_allclose(ups, run.ups_trace, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("surface", PD_SURFACES)
def test_process_delay_sigma_stays_in_its_k1_iss_band(pd_runs, surface):
    """doc §2.2: |σ_k| ≤ β_k from t = 0, where β's floor is the proportional-reaching band
    sup D̄/k1 ≈ (a√((cᵀAB)² + ω²) + O(h))/k1: T̂ ≈ 0.2 stays far below sup|d| ≈ 5.7-7.3, so it is
    k1, not T̂ sign σ, that holds σ."""
    run = pd_runs[surface]
    beta, _ = _bands(run)
    ratio = np.abs(run.sigma) / beta
    assert np.all(ratio <= 1.0 + 1e-9), (run.t[np.argmax(ratio)], ratio.max())


@pytest.mark.xfail(strict=True, reason=(
    "doc §2.5: Fig. 6.2's 'convergence of T̂' needs |σ| < ε; with the printed ν = 0.015, T̂ rises "
    "0.004-0.005/s and is ≈ 0.2 at 10 s, far below sup|d| ≈ 5.7-7.3, so σ is held only by k1, in "
    "|σ| ≈ 0.4-0.5 ≫ ε = 0.01 (notes 6-9), and T̂ never freezes within the run"))
def test_process_delay_sigma_enters_the_dead_zone_on_every_surface(pd_runs):
    for run in pd_runs.values():
        k_star = _last_outside_dead_zone(run.sigma, run.c.eps)
        assert k_star is not None and run.t[-1] - run.t[k_star] >= 3.0 / run.c.kappa


@pytest.mark.parametrize("surface", PD_SURFACES)
def test_process_delay_s_stays_in_the_band_implied_by_sigma(pd_runs, surface):
    """doc §2.3: ṡ + κ s = σ (6.18) with |σ(t)| ≤ Σ_k gives |s_k| ≤ S_k from t = 0."""
    run = pd_runs[surface]
    _, S = _bands(run)
    ratio = np.abs(run.s) / S
    assert np.all(ratio <= 1.0 + 1e-9), (run.t[np.argmax(ratio)], ratio.max())


def _e1_band(run: NSRun, S: np.ndarray):
    """doc §2.4. S̄_k = max(S_k, S_{k+1}) bounds |s| on step k. Let Ŝ = max S̄ over the last 2 s
    (over three periods of the 10 rad/s forcing) and t_s the instant after which the derived
    envelope stays within 1 % of it, S̄ ≤ 1.01 Ŝ. After t_s the level set V ≤ L = gain·max S̄² is
    invariant (V̇ ≤ −ν(V − gain s²) < 0 above it): the ultimate band. Returns V after the entry
    k_e (the first sample ≥ t_s inside), L, k_e and the constants."""
    V, lam, _, _, gain = run.lyapunov()
    Sbar = np.append(np.maximum(S[:-1], S[1:]), S[-1])
    S_hat = Sbar[run.t >= run.t[-1] - 2.0].max()
    above = np.flatnonzero(Sbar > 1.01 * S_hat)
    ks = int(above[-1]) + 1 if above.size else 0
    assert run.t[ks] < run.t[-1] - 2.0, run.t[ks]
    L = gain * Sbar[ks:].max() ** 2
    inside = np.flatnonzero(V[ks:] <= L)
    assert inside.size, "e1 never enters the Lyapunov level set of its s band"
    ke = ks + int(inside[0])
    return V[ke:], L, ke, lam, gain


@pytest.mark.parametrize("surface", PD_SURFACES)
def test_process_delay_e1_stays_in_the_lyapunov_iss_band_of_6_13(pd_runs, surface):
    """doc §2.4: with (6.9), Υ ≤ 0 and e2 = s − (F − Υ a12ᵀP) e1, V = e1ᵀPe1 obeys
    V̇ ≤ −λmin(R)|e1|² + 2‖Pa12‖|e1||s| ≤ −ν V + (2‖Pa12‖²/λmin(R)) s², ν = λmin(R)/(2λmax(P)):
    ultimately |e1| ≤ 2‖Pa12‖ sup|s| / λmin(R) · √(λmax(P)/λmin(P))."""
    run = pd_runs[surface]
    _, S = _bands(run)
    V, L, ke, _, _ = _e1_band(run, S)
    assert run.t[ke] < run.t[-1] - 1.0, run.t[ke]
    assert np.all(V <= L), (run.t[ke + np.argmax(V)], V.max() / L)


# --- section 6.2.5: the triple integrator (6.43) ----------------------------------------------

def test_triple_nonlinear_sigma_band_predicts_the_dead_zone_and_the_gain_freezes(tn_run):
    """doc §2.2, §2.5: the same σ-envelope β from t = 0. Once T̂ exceeds D̄ (p(x) → 0 with x),
    β settles on its sampled floor ≈ max(h(T̂ + D̄), D̄/k1) ≈ 0.0027 < ε (D̄ is then the held-input
    term C|Δu| ≈ (c2 + κ) h T̂), so the dead-zone entry is derived, not only observed: β < ε for
    good from some t_β, and T̂ is constant after it."""
    run = tn_run
    beta, _ = _bands(run)
    ratio = np.abs(run.sigma) / beta
    assert np.all(ratio <= 1.0 + 1e-9), (run.t[np.argmax(ratio)], ratio.max())
    above = np.flatnonzero(beta >= run.c.eps)
    k_beta = int(above[-1]) + 1
    assert run.t[-1] - run.t[k_beta] >= 3.0 / run.c.kappa, run.t[k_beta]
    assert np.all(run.T[k_beta + 1:] == run.T[k_beta + 1])


def test_triple_nonlinear_sigma_settles_on_the_sampled_two_cycle(tn_run):
    """doc §2.6: writing Δu_k = −h T̂_k sign σ_k + η_k, the map becomes
    σ_{k+1} = (1 − k1 h)σ_k − h T̂'_k sign σ_k + h δ_k, T̂' = T̂(1 + h C), C = cᵀAB + 2ċᵀB + κ cᵀB
    (= c2 + κ on the chain), δ_k = d_k + C η_k + r_k/h. While σ alternates in sign every tick,
    e_k = |σ_k| − A*_k with A* = h T̂'/(2 − k1 h) obeys e_{k+1} = −(1 − k1 h) e_k − h δ_k sign σ_k
    − ΔA*_k, so |e_k| ≤ E_k, E_{k+1} = (1 − k1 h)E_k + h δ̄_k + |ΔA*_k|; and E_k < A*_k makes the
    next sign flip certain, so once E < A* the alternation is derived from E, not assumed."""
    run = tn_run
    k1, h = run.c.k1, run.h
    sig = run.sigma
    alt = np.sign(sig[1:]) == -np.sign(sig[:-1])
    kc = int(np.flatnonzero(~alt)[-1]) + 1            # start of the final alternating run
    assert run.t[kc] < run.t[-1] - 2.0, run.t[kc]
    A = h * run.T * (1 + h * run.coef) / (2 - k1 * h)
    eta = run.du + h * run.T * np.sign(sig)
    delta = np.abs(run.d) + run.coef * np.abs(eta) + run.rem
    dA = np.abs(np.diff(A, append=A[-1]))
    E = np.empty(len(run.t) - kc)
    E[0] = abs(abs(sig[kc]) - A[kc])
    for i, k in enumerate(range(kc, len(run.t) - 1)):
        E[i + 1] = (1 - k1 * h) * E[i] + h * delta[k] + dA[k]
    dev = np.abs(np.abs(sig[kc:]) - A[kc:])
    assert np.all(dev <= E * (1 + 1e-9) + 1e-15), np.max(dev - E)
    # from the first k with E_k < A*_k on, E stays below A*: the alternation sustains itself there
    below = E < A[kc:]
    kE = int(np.flatnonzero(~below)[-1]) + 1 if not below.all() else 0
    assert run.t[kc + kE] < run.t[-1] - 1.0, run.t[kc + kE]


def test_triple_nonlinear_s_decays_into_eps_over_kappa(tn_run):
    """doc §2.3: the s-envelope S from t = 0 (driven by β) bounds s; once the dead zone holds it
    settles on (β floor + |Δu|)/κ ≈ 0.0016, inside the ε/κ = 0.0033 band of ṡ + κ s = σ."""
    run = tn_run
    _, S = _bands(run)
    ratio = np.abs(run.s) / S
    assert np.all(ratio <= 1.0 + 1e-9), (run.t[np.argmax(ratio)], ratio.max())
    assert S[-1] < run.c.eps / run.c.kappa


def test_triple_nonlinear_e1_stays_in_the_lyapunov_iss_band_of_6_13(tn_run):
    """doc §2.4, as for the process with delay: P of (6.44) (computed, notes 6-10), R = 0.1 I."""
    run = tn_run
    _, S = _bands(run)
    V, L, ke, _, _ = _e1_band(run, S)
    assert run.t[ke] < run.t[-1] - 1.0, run.t[ke]
    assert np.all(V <= L), (run.t[ke + np.argmax(V)], V.max() / L)


# --- section 6.2.4: ship roll (6.38)-(6.41) ---------------------------------------------------

SHIP = ("nonlinear", "nonlinear-6.9")


@pytest.fixture(scope="module")
def ship_runs(shared_run):
    return {c: _sin_time_run("ship-roll", c, shared_run) for c in SHIP}


@pytest.mark.parametrize("controller", SHIP)
def test_ship_roll_sigma_and_s_stay_in_their_derived_bands(ship_runs, controller):
    """doc §2.2-§2.3 on the ship roll: the same sampled σ-envelope β (the plant's last row enters
    through cᵀAB and cᵀA²z, which NSRun takes from the controller's A) and the s-envelope S."""
    run = ship_runs[controller]
    beta, S = _bands(run)
    assert np.all(np.abs(run.sigma) <= beta * (1 + 1e-9)), np.max(np.abs(run.sigma) / beta)
    assert np.all(np.abs(run.s) <= S * (1 + 1e-9)), np.max(np.abs(run.s) / S)
    last = run.t >= run.t[-1] - 2.0
    assert np.max(np.abs(run.s[last]) / S[last]) > 0.05        # not vacuous


def test_ship_roll_e1_stays_in_the_lyapunov_band_with_the_6_9_design(ship_runs):
    run = ship_runs["nonlinear-6.9"]
    _, S = _bands(run)
    V, L, ke, _, _ = _e1_band(run, S)
    assert run.t[ke] < run.t[-1] - 1.0 and np.all(V <= L)


def test_printed_ship_roll_P_gives_no_lyapunov_certificate(ship_runs):
    """With the printed P (6.40), −(Aclᵀ P + P Acl) is indefinite, so the V = e1ᵀPe1 argument of
    doc §2.4 gives no band (notes 6-12); the sliding dynamics are stable all the same
    (tests/test_ship_roll_control.py)."""
    c = ship_runs["nonlinear"].c
    acl = c.A[:2, :2] - c.a12 @ c.F
    assert np.linalg.eigvalsh(-(acl.T @ c.P + c.P @ acl)).min() < 0

