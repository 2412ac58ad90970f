"""Ship roll stabilisation, section 6.2.4 (Table 6.2): the printed design and the closed loop."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from mjsmc.controllers import nonlinear_surface as ns
from mjsmc.api import run
from mjsmc.plants import ship_roll as sr
from mjsmc.scenarios.ship_roll import P_PRINTED as SHIP_P_PRINTED

A11, A12 = sr.A[:2, :2], sr.A[:2, 2:]
F = np.array([[25.0, 4.0]])
ACL = A11 - A12 @ F
P_PRINTED = np.array(SHIP_P_PRINTED)

# The closed-loop runs are test_convergence_bands.py's too (tests/conftest.py: shared_run).
pytestmark = pytest.mark.xdist_group("chapter-3-6-runs")


@pytest.fixture(scope="module")
def runs(shared_run):
    return {c: shared_run("ship-roll", c) for c in ("nonlinear", "nonlinear-6.9")}


def test_printed_P_of_6_40_does_not_solve_6_9_with_the_stated_R():
    residual = ACL.T @ P_PRINTED + P_PRINTED @ ACL + 0.34 * np.eye(2)
    # off by the size of R itself: tr(AclᵀP + P Acl) = 2 tr(Acl P) is the same for the transposed
    # equation, which the printed P solves with R = 0.034 I to its 4 decimals (next test), so
    # tr(residual) = 2 (0.34 − 0.034), up to 2 tr(Acl δP) ≤ 2·5e-5·Σ|Acl| from the rounding δP
    assert abs(np.trace(residual) - 2 * (0.34 - 0.034)) <= 2 * 5e-5 * np.abs(ACL).sum()
    derived = ns.lyapunov_P(A11, A12, F, 0.34 * np.eye(2))
    assert not np.allclose(derived, P_PRINTED, atol=1e-3)


def test_printed_P_solves_the_transposed_equation_with_R_of_0_034():
    P = solve_continuous_lyapunov(ACL, -0.034 * np.eye(2))        # Acl P + P Aclᵀ = −R
    assert np.array_equal(np.round(P, 4), P_PRINTED)


@pytest.mark.parametrize("P", [P_PRINTED, ns.lyapunov_P(A11, A12, F, 0.34 * np.eye(2))], ids=["printed", "6.9"])
def test_sliding_dynamics_6_13_are_stable_over_the_range_of_upsilon(P):
    for ups in np.linspace(-50.0, 0.0, 51):            # Υ of (6.41) runs from −50 (at y = 0) to 0
        assert np.max(np.linalg.eigvals(ns.sliding_matrix(A11, A12, F, P, ups)).real) < 0


@pytest.mark.slow
def test_printed_P_stabilises_without_overshoot_as_fig_6_4_claims(runs):
    x1 = runs["nonlinear"].trace["q"][:, 0, 0]
    assert x1.min() > -0.01 * 0.1                  # "no overshoot": within 1 % of the 0.1 step
    assert abs(x1[-1]) < 0.02 * 0.1                # and settled: inside the 2 % band of the step


@pytest.mark.slow
def test_derived_P_damps_less_than_the_printed_one(runs):
    """(6.13) on s = 0 with Υ = −50: ζ from the printed P is 0.97, from (6.9)'s P 0.62, so the
    (6.9) design overshoots where the printed one does not. A second-order step overshoots by
    exp(−πζ/√(1 − ζ²)), under the 1 % of the test above iff ζ > ζ₁ = ln 100/√(π² + ln² 100) = 0.826."""
    def zeta(P):
        c = ns.surface_row(F, P, A12, -50.0)
        return c[1] / (2.0 * np.sqrt(c[0]))
    zeta_1pct = np.log(100.0) / np.hypot(np.pi, np.log(100.0))
    assert zeta(P_PRINTED) > zeta_1pct > zeta(ns.lyapunov_P(A11, A12, F, 0.34 * np.eye(2)))
    assert runs["nonlinear-6.9"].trace["q"][:, 0, 0].min() < runs["nonlinear"].trace["q"][:, 0, 0].min()


@pytest.mark.slow
def test_rejecting_sin_10t_costs_at_least_the_disturbance_total_variation(runs):
    """Once x has settled, u ≈ −f_m, so TV(u) on the 0.01 s grid cannot fall below TV(sin 10t)
    there: this is why the thesis's TV of 8.35 over 0..5 s is out of reach (notes 6-13).
    Bound: at the grid points t_i where f_m = sin 10t turns, |u(t_i) + f_m(t_i)| ≤ m = max|u + f_m|,
    so TV(u) ≥ Σ|u(t_{i+1}) − u(t_i)| ≥ Σ|f_m(t_{i+1}) − f_m(t_i)| − 2 m (number of intervals);
    and TV over 2..5 s is at most TV over 0..5 s. That bound above 8.35 puts the run's TV above
    the thesis's, and says the cancellation u ≈ −f_m is what costs it."""
    t = runs["nonlinear"].trace.t
    grid = np.flatnonzero((t >= 2.0 - 1e-9) & (np.round(t / 0.01) * 0.01 == np.round(t, 9)))
    f = np.sin(10.0 * t[grid])
    d = np.diff(f)
    turns = np.r_[0, np.flatnonzero(d[1:] * d[:-1] < 0) + 1, f.size - 1]      # grid extrema of f_m
    for res in runs.values():
        u = res.trace["u"][grid, 0, 0]
        m = np.max(np.abs(u + f))
        lower = np.abs(np.diff(f[turns])).sum() - 2 * m * (turns.size - 1)
        assert lower > 8.35, (lower, m)


def test_bad_printed_P_shape_is_rejected_with_the_value():
    from mjsmc.errors import ConfigError

    with pytest.raises(ConfigError, match="controller.P"):
        run("ship-roll", "nonlinear", overrides={"controller.P": [[1.0, 0.0, 0.0]], "loop.duration": 0.1})
