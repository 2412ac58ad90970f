"""Discrete ISM (6.50)-(6.57) and CNF-ISM (6.61)-(6.66), section 6.3: the printed design
matrices against the stated procedure, and the sampled-data loop on the continuous plants."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.linalg import expm

from mjsmc.controllers import discrete_ism as di
from mjsmc.api import run
from mjsmc.errors import ConfigError
from mjsmc.plants import sampled_examples as se
from mjsmc.metrics import transient_indices
from mjsmc.scenarios import get_scenario
from mjsmc.scenarios.sampled import MIMO_G_PRINTED, MIMO_K_PRINTED

SISO_K_PRINTED = -np.array([[9.9668, 11.5170, 48.8051]])                                  # (6.82)
SISO_P_PRINTED = np.array([[426.0891, 116.4046, 93.5674], [116.4046, 129.6438, 90.8654],
                           [93.5674, 90.8654, 79.2154]])                                  # (6.84)
SISO_ROW_PRINTED = np.array([[1.8311, 1.0123, 0.8646]])                                   # (6.85)
SISO_G_PRINTED = np.array([[0.4254, -7.4143, 15.7706]])                                   # (6.87)
MIMO_P_PRINTED = np.array([[397.5233, 167.4345, 20.2155], [167.4345, 70.7267, 8.0097],
                           [20.2155, 8.0097, 4.1436]])                                    # (6.94)
PHI, GAMMA = se.discretise(se.SISO_A, se.SISO_B, se.SISO_TAU)
MPHI, MGAMMA = se.discretise(se.MIMO_A, se.MIMO_B, se.MIMO_TAU)
SISO_POLES = np.array([0.9 + 0.125j, 0.9 - 0.125j, 0.1])                               # as printed


def _spread(f, x, dx) -> np.ndarray:
    """Σ_j |f(x + dx_j e_j) − f(x)|, entry by entry: to first order, how far f moves when each
    entry of x is off by up to dx_j (half a unit of its last printed digit, say)."""
    x = np.asarray(x, dtype=float)
    dx = np.broadcast_to(np.asarray(dx, dtype=float), x.shape)
    f0 = np.asarray(f(x))
    out = np.zeros(f0.shape)
    for idx in np.ndindex(x.shape):
        d = np.zeros_like(x)
        d[idx] = dx[idx]
        out += np.abs(np.asarray(f(x + d)) - f0)
    return out


def _siso_design(ph, ga) -> dict[str, np.ndarray]:
    G = di.pseudo_inverse_G(ga)
    K = di.design_K(ph, ga, G, SISO_POLES)
    P = di.design_P(ph, ga, G, K, 10.0 * np.eye(3))
    return {"G": G, "K": K, "P": P, "row": di.cnf_row(ph, ga, G, K, P)}


def _printed_digits_tol(name: str) -> np.ndarray:
    """How far our SISO design quantity (from the exact φ_τ, Γ_τ) may lie from the printed one if
    the thesis computed it from the 4-decimal φ_τ, Γ_τ of (6.80) and printed it to 4 decimals:
    the first-order spread over half a unit (5e-5) of every entry of φ_τ and Γ_τ, plus 5e-5."""
    return (_spread(lambda ph: _siso_design(ph, GAMMA)[name], PHI, 5e-5)
            + _spread(lambda ga: _siso_design(PHI, ga)[name], GAMMA, 5e-5) + 5e-5)


def _controller(scenario: str, controller: str):
    setup = get_scenario(scenario).setup(None, controller)
    # reset with the first measurement and reference, as the loop does: the set-point r of Υ
    # comes from the reference
    setup.controller.reset(0.0, setup.plant.measure(0.0), setup.signals.reference(0.0))
    return setup.controller


# --- design matrices -------------------------------------------------------------------------

def test_stated_damping_and_settling_time_give_the_printed_discrete_poles():
    # "0.9000 ± 0.1250i" (6.3.4.1) against our 0.9006 ± 0.1244j: ξ = 0.57 and t_s = 0.42 are stated
    # to 2 decimals, which fixes the poles only to the spread over half a unit (5e-3) of each
    def poles(v):
        return np.array(sorted(di.discrete_poles(v[0], v[1], 0.01), key=np.imag))

    tol = _spread(poles, [0.57, 0.42], 5e-3) + 5e-5
    assert np.all(np.abs(poles([0.57, 0.42]) - [0.9 - 0.125j, 0.9 + 0.125j]) <= tol)


def test_printed_G_of_6_87_is_the_pseudo_inverse_of_the_printed_gamma():
    assert np.array_equal(np.round(di.pseudo_inverse_G(se.GAMMA_PRINTED), 4), SISO_G_PRINTED)
    # from the exact Γ: 0.16 % apart, within what Γ's printed rounding moves G
    assert np.all(np.abs(di.pseudo_inverse_G(GAMMA) - SISO_G_PRINTED) <= _printed_digits_tol("G"))


def test_printed_siso_K_places_the_poles_of_phi_plus_ism_term_not_of_phi_tau():
    """(6.82) is the pole placement on φ = φ_τ + Γ(GΓ)⁻¹G (the matrix (6.73) carries), not on φ_τ."""
    G = di.pseudo_inverse_G(GAMMA)
    K = di.design_K(PHI, GAMMA, G, SISO_POLES)
    tol_K = _printed_digits_tol("K")
    assert np.all(np.abs(K - SISO_K_PRINTED) <= tol_K)                   # ours vs printed: 0.08 %
    # so the printed K places the poles on φ to within what that tolerance on K moves them
    M = di.ism_phi(PHI, GAMMA, G)
    on_phi = np.sort_complex(np.linalg.eigvals(M + GAMMA @ SISO_K_PRINTED))
    tol_eig = _spread(lambda k: np.sort_complex(np.linalg.eigvals(M + GAMMA @ k)), K, tol_K)
    assert np.all(np.abs(on_phi - np.sort_complex(SISO_POLES)) <= tol_eig)
    on_phi_tau = np.linalg.eigvals(PHI + GAMMA @ SISO_K_PRINTED)
    assert np.max(np.abs(on_phi_tau)) > 1.0                             # unstable: not the design


def test_siso_P_and_cnf_row_equal_the_printed_6_84_and_6_85():
    G = di.pseudo_inverse_G(GAMMA)
    K = di.design_K(PHI, GAMMA, G, SISO_POLES)
    P = di.design_P(PHI, GAMMA, G, K, 10.0 * np.eye(3))
    assert np.all(np.abs(P - SISO_P_PRINTED) <= _printed_digits_tol("P"))                        # 0.2 %
    assert np.all(np.abs(di.cnf_row(PHI, GAMMA, G, K, P) - SISO_ROW_PRINTED) <= _printed_digits_tol("row"))


def test_printed_mimo_K_places_the_poles_of_xi_0_7_ts_0_5_not_the_printed_pair():
    """With u_c = −K x, (6.93) places 0.9920 ± 0.0081j (= exp(sτ) for ξ = 0.7, t_s = 0.5 s at
    τ = 0.001 s) and 0.1, not the printed 0.9510 ± 0.1520i (notes 6-15)."""
    G, K = np.array(MIMO_G_PRINTED), np.array(MIMO_K_PRINTED)

    def eigs(g, k):
        return np.sort_complex(np.linalg.eigvals(di.ism_phi(MPHI, MGAMMA, g) - MGAMMA @ k))

    eig = eigs(G, K)
    want = np.sort_complex(np.append(di.discrete_poles(0.7, 0.5, 0.001), 0.1))
    # G and K are printed to 4 decimals: the poles sit within what half a unit of each entry moves
    # them (the pair: 3e-5 of 9e-5); the third pole is stated as "0.1", to one decimal
    tol = _spread(lambda g: eigs(g, K), G, 5e-5) + _spread(lambda k: eigs(G, k), K, 5e-5)
    tol[np.isclose(want, 0.1)] += 0.05
    assert np.all(np.abs(eig - want) <= tol)
    assert np.min(np.abs(eig[:, None] - np.array([0.951 + 0.152j, 0.951 - 0.152j]))) > np.max(tol)
    plus = np.linalg.eigvals(di.ism_phi(MPHI, MGAMMA, G) + MGAMMA @ np.array(MIMO_K_PRINTED))
    assert np.max(np.abs(plus)) > 1.0                                    # the + sign of (6.62) is unstable


def test_mimo_P_of_6_94_follows_from_6_64_and_G_of_6_95_is_not_a_pseudo_inverse():
    G = np.array(MIMO_G_PRINTED)
    K = np.array(MIMO_K_PRINTED)

    def design_P(g, k):
        return di.design_P(MPHI, MGAMMA, g, -k, 0.1 * np.eye(3))

    # 0.1 to 0.7 % apart: G and K are printed to 4 decimals (half a unit each), and P too
    tol = _spread(lambda g: design_P(g, K), G, 5e-5) + _spread(lambda k: design_P(G, k), K, 5e-5) + 5e-5
    assert np.all(np.abs(design_P(G, K) - MIMO_P_PRINTED) <= tol)
    assert not np.allclose(G, di.pseudo_inverse_G(MGAMMA), rtol=0.1)
    assert not np.allclose(G, np.linalg.pinv(se.MIMO_B), rtol=0.1)
    assert abs(np.linalg.det(G @ MGAMMA)) > 1e-6


def test_scenarios_use_the_stated_designs():
    siso = _controller("discrete-siso", "cnf-ism")
    assert np.allclose(np.sort_complex(np.linalg.eigvals(di.ism_phi(siso.phi, siso.gamma, siso.G) + siso.gamma @ siso.K)),
                       np.sort_complex(SISO_POLES), atol=1e-9)
    assert np.all(np.abs(siso.N - SISO_ROW_PRINTED) <= _printed_digits_tol("row"))
    mimo = _controller("discrete-mimo", "cnf-ism")
    assert np.array_equal(mimo.K, -np.array(MIMO_K_PRINTED)) and np.array_equal(mimo.G, np.array(MIMO_G_PRINTED))


# --- the sampled-data loop on the continuous plant ---------------------------------------------

def _delta(A, B, tau, amp, omega, k, mimo):
    """δ(k) = ∫₀^τ e^{As} B f_m((k+1)τ − s) ds, exactly, by the matrix exponential of the plant
    augmented with the oscillator w = [sin ωt, cos ωt] that generates f_m."""
    n = B.shape[0]
    E = amp * (np.eye(2) if mimo else np.array([[1.0, 0.0]]))             # f_m = E w
    Om = np.array([[0.0, omega], [-omega, 0.0]])
    big = np.zeros((n + 2, n + 2))
    big[:n, :n], big[:n, n:], big[n:, n:] = A, B @ E, Om
    block = expm(big * tau)[:n, n:]
    t = np.asarray(k) * tau
    return np.stack([np.sin(omega * t), np.cos(omega * t)], axis=-1) @ block.T   # (K, n)


CASES = {"siso": ("discrete-siso", se.SISO_A, se.SISO_B, se.SISO_TAU, 0.3, 2 * math.pi, False),
         "mimo": ("discrete-mimo", se.MIMO_A, se.MIMO_B, se.MIMO_TAU, 0.3, 4 * math.pi, True)}


# under pytest -n one worker runs this module: its module fixtures (the closed loops) are made once
pytestmark = pytest.mark.xdist_group("test_discrete_ism")


@pytest.fixture(scope="module")
def loops():
    out = {}
    for key, (scn, *_rest) in CASES.items():
        for c in get_scenario(scn).controllers:
            out[key, c] = run(scn, c)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("key,controller", [("siso", "ism-1"), ("siso", "cnf-ism"), ("mimo", "abidi-ism"),
                                            ("mimo", "cnf-ism")])
def test_continuous_plant_follows_the_derived_closed_loop_recursion(loops, key, controller):
    """x(k+1) = (φ + ΓK) x + Γ Υ N x + δ(k) − 2Π δ(k−1) + Π δ(k−2), Π = Γ(GΓ)⁻¹G (cf. 6.72): the
    controller on the continuous plant reproduces the closed loop the design assumes."""
    scn, A, B, tau, amp, om, mimo = CASES[key]
    ctrl = _controller(scn, controller)
    x = loops[key, controller].trace["q"][:, 0, :]
    k = np.arange(len(x))
    d = _delta(A, B, tau, amp, om, k, mimo)
    dm1 = np.vstack([np.zeros((1, 3)), d[:-1]])
    dm2 = np.vstack([np.zeros((2, 3)), d[:-2]])
    Pi = ctrl.gamma @ np.linalg.solve(ctrl.G @ ctrl.gamma, ctrl.G)
    M = di.ism_phi(ctrl.phi, ctrl.gamma, ctrl.G) + ctrl.gamma @ ctrl.K
    ups = ctrl.upsilon(x) if ctrl.rho > 0 else np.zeros(len(x))
    pred = x @ M.T + ups[:, None] * (x @ ctrl.N.T) @ ctrl.gamma.T + d - 2 * dm1 @ Pi.T + dm2 @ Pi.T
    # the recursion is exact; the plant's RK4 (the studied substeps, within 1e-9 of DOP853) leaves ~1e-10
    # of |x| per step, and a wrong sign or a one-tick shift in the law changes x(k+1) by O(δ) >> 1e-7
    assert np.max(np.abs(pred[:-1] - x[1:])) < 1e-7 * max(1.0, np.max(np.abs(x)))


@pytest.mark.slow
@pytest.mark.parametrize("key,controller", [("siso", "ism-1"), ("siso", "cnf-ism"), ("mimo", "abidi-ism"),
                                            ("mimo", "cnf-ism")])
def test_surface_stays_within_the_disturbance_variation_bound_of_6_60(loops, key, controller):
    """σ(k+1) = G(δ(k) − δ(k−1)) (6.60), and |f_m(t + τ) − f_m(t)| ≤ τ sup|ḟ_m| gives
    |σ_i| ≤ τ sup|ḟ_m| ∫₀^τ Σ_j |(G e^{As} B)_ij| ds = O(τ²)."""
    scn, A, B, tau, amp, om, _ = CASES[key]
    ctrl = _controller(scn, controller)
    m = B.shape[1]
    bound = np.array([tau * amp * om * quad(lambda s, i=i: np.abs(ctrl.G @ expm(A * s) @ B)[i].sum(), 0.0, tau)[0]
                      for i in range(m)])
    sigma = loops[key, controller].trace["ctrl/sigma"][2:, 0, :]      # σ(0) = 0, σ(1) = Gδ(0): d̂(0) = 0
    assert np.all(np.abs(sigma) <= bound * (1 + 1e-6) + 1e-12)
    assert np.max(np.abs(sigma) / bound) > 0.3                      # and the bound is not vacuous


def _gain_sum(M: np.ndarray) -> float:
    """Σ_j ‖M^j‖₂ (M Schur stable), the ℓ∞ gain bound of x(k+1) = M x(k) + w(k)."""
    assert np.max(np.abs(np.linalg.eigvals(M))) < 1
    total, Mj = 0.0, np.eye(M.shape[0])
    for _ in range(200000):
        nrm = np.linalg.norm(Mj, 2)
        total += nrm
        if nrm < 1e-13:
            return total
        Mj = M @ Mj
    raise AssertionError("Σ‖M^j‖ did not converge")


@pytest.mark.slow
@pytest.mark.parametrize("key,controller", [("siso", "ism-1"), ("siso", "cnf-ism"), ("mimo", "abidi-ism"),
                                            ("mimo", "cnf-ism")])
def test_state_ends_in_its_derived_ultimate_bound(loops, key, controller):
    """Near the origin Υ → −ϱ, so write x(k+1) = M_ϱ x(k) + w(k) + v(k) with M_ϱ = φ + ΓK − ϱΓ·row
    (M for the plain ISM, ϱ = 0), w(k) = δ(k) − 2Πδ(k−1) + Πδ(k−2) and v(k) = (Υ + ϱ)Γ·row·x; since
    0 ≤ Υ + ϱ ≤ ϱψy², ‖v‖ ≤ ϱψy²‖Γ·row·x‖. From k0 on, ‖x(k)‖ ≤ ‖M_ϱ^{k−k0} x(k0)‖ + (W + V) Σ_j ‖M_ϱ^j‖,
    W = sup over a period of ‖w‖ (exact δ), V = sup of the bound on ‖v‖ after k0 (cf. 6.73-6.76)."""
    scn, A, B, tau, amp, om, mimo = CASES[key]
    ctrl = _controller(scn, controller)
    Pi = ctrl.gamma @ np.linalg.solve(ctrl.G @ ctrl.gamma, ctrl.G)
    period = round(2 * math.pi / om / tau)
    k = np.arange(2, 2 + period)
    w = _delta(A, B, tau, amp, om, k, mimo) - 2 * _delta(A, B, tau, amp, om, k - 1, mimo) @ Pi.T \
        + _delta(A, B, tau, amp, om, k - 2, mimo) @ Pi.T
    W = np.max(np.linalg.norm(w, axis=1))
    M = di.ism_phi(ctrl.phi, ctrl.gamma, ctrl.G) + ctrl.gamma @ ctrl.K - ctrl.rho * ctrl.gamma @ ctrl.N
    x = loops[key, controller].trace["q"][:, 0, :]
    k0 = len(x) // 2
    y = x[k0:] @ ctrl.C[0]
    V = np.max(ctrl.rho * ctrl.psi * y ** 2 * np.linalg.norm(x[k0:] @ (ctrl.gamma @ ctrl.N).T, axis=1))
    bound = (W + V) * _gain_sum(M)
    Mk = np.eye(3)
    for kk in range(k0, len(x)):
        assert np.linalg.norm(x[kk]) <= np.linalg.norm(Mk @ x[k0]) + bound
        Mk = M @ Mk
    # (V, the nonlinearity's share, is in the bound already; how small it is (0 to 0.09 W) is a
    # number of the run, so it gets no threshold)
    assert np.max(np.linalg.norm(x[-period:], axis=1)) > 0.01 * bound      # within two decades


# --- the thesis's claims ---------------------------------------------------------------------

@pytest.mark.slow
def test_cnf_ism_overshoots_less_and_settles_sooner_than_every_plain_discrete_ism(loops):
    cnf = transient_indices(loops["siso", "cnf-ism"].trace, 0.02)
    for c in ("ism-1", "ism-2", "ism-3"):
        ism = transient_indices(loops["siso", c].trace, 0.02)
        assert cnf["overshoot_pct"][0, 0] < ism["overshoot_pct"][0, 0]
        assert cnf["settling_time"][0, 0] < ism["settling_time"][0, 0]
    m_cnf, m_ism = transient_indices(loops["mimo", "cnf-ism"].trace, 0.02), transient_indices(loops["mimo", "abidi-ism"].trace, 0.02)
    assert m_cnf["overshoot_pct"][0, 0] < m_ism["overshoot_pct"][0, 0]


@pytest.mark.slow
def test_higher_damping_orders_the_plain_ism_overshoot_as_table_6_4(loops):
    over = [transient_indices(loops["siso", c].trace, 0.02)["overshoot_pct"][0, 0] for c in ("ism-1", "ism-2", "ism-3")]
    assert over[0] > over[1] > over[2] > 0


@pytest.mark.slow
def test_cnf_ism_spends_slightly_more_energy_than_the_discrete_ism(loops):
    """Section 6.3.4.1: 43.65 against 43.44 ("0.5 % more"). The claim's direction is asserted.
    Its size has no tolerance that could be derived. The printed energies, to their 2 decimals,
    put the ratio in [1.00460, 1.00507]. Ours is 1.0056, so the thesis's number is not
    reproduced to its digits. Our energies (43.77, 43.52) are themselves 0.2 to 0.3 % above the
    printed ones: a different integration or sampling of the norm, not resolved. An upper
    factor here would be read off our run."""
    ratio = loops["siso", "cnf-ism"].metrics["energy"][0, 0] / loops["siso", "ism-1"].metrics["energy"][0, 0]
    assert ratio > 1.0


# --- bad input -------------------------------------------------------------------------------

def test_singular_G_gamma_is_rejected():
    with pytest.raises(ConfigError, match="G Γ_τ must be invertible"):
        di.DiscreteISM(0.01, PHI, GAMMA, np.zeros((1, 3)), SISO_K_PRINTED, C=se.SISO_C)


def test_wrong_K_shape_is_rejected_with_the_value():
    with pytest.raises(ConfigError, match="controller.K"):
        run("discrete-mimo", "cnf-ism", overrides={"controller.K": [[1.0, 2.0, 3.0]], "loop.duration": 0.01})


@pytest.mark.parametrize("xi,ts,tau", [(1.0, 0.4, 0.01), (0.5, 0.0, 0.01), (0.5, 0.4, -1.0)])
def test_bad_pole_specification_is_rejected(xi, ts, tau):
    with pytest.raises(ConfigError, match="need 0 < xi < 1"):
        di.discrete_poles(xi, ts, tau)
