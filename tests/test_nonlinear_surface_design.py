"""Section 6.2.3's surface design recomputed from its stated procedure: poles from ξ, t_s (6.34),
F by pole placement, P from (6.9); the Υ families (6.26)-(6.28); stability on s = 0 (6.14)."""

from __future__ import annotations

import numpy as np
import pytest

from mjsmc.controllers import nonlinear_surface as ns
from mjsmc.errors import ConfigError

A11 = np.array([[0.0, 1.0], [0.0, 0.0]])          # (6.32)
A12 = np.array([[0.0], [1.0]])
F_PRINTED = np.array([[8.1633, 2.2857]])          # section 6.2.3
P_PRINTED = np.array([[0.2144, 0.0061], [0.0061, 0.0246]])   # (6.35), R = 0.1 I


def test_poles_F_and_P_equal_the_printed_design_to_its_digits():
    poles = ns.damping_poles(0.4, 3.5)
    np.testing.assert_allclose(poles, [-1.1429 + 2.6186j, -1.1429 - 2.6186j], atol=5e-5)
    F = ns.design_F(A11, A12, poles)
    np.testing.assert_allclose(F, F_PRINTED, atol=5e-5)
    P = ns.lyapunov_P(A11, A12, F, 0.1 * np.eye(2))
    np.testing.assert_allclose(P, P_PRINTED, atol=5e-5)
    Acl = A11 - A12 @ F
    np.testing.assert_allclose(Acl.T @ P + P @ Acl, -0.1 * np.eye(2), atol=1e-14)


def test_upsilon_families_fall_from_zero_to_minus_rho_at_the_reference():
    rho, r = 215.04, 1.0                            # (6.36)
    assert ns.upsilon_gaussian(r, r, rho, 10.0) == -rho
    assert abs(ns.upsilon_gaussian(-2.0, r, rho, 10.0)) < 1e-30
    assert ns.upsilon_laplace(r, r, rho, 10.0) == -rho
    assert ns.upsilon_shifted(0.0, r, 0.0, rho) == pytest.approx(0.0, abs=1e-12)
    assert ns.upsilon_shifted(r, r, 0.0, rho) == pytest.approx(-rho, rel=1e-12)
    y = np.linspace(0.0, 1.0, 101)                  # monotone on the way from y0 to r
    assert np.all(np.diff(ns.upsilon_gaussian(y, r, rho, 10.0)) <= 0)
    assert np.all(np.diff(ns.upsilon_shifted(y, r, 0.0, rho)) <= 0)


def test_sliding_mode_is_stable_for_every_negative_upsilon_and_damping_rises():
    """(6.14): with R > 0 and Υ < 0 the sliding dynamics (6.13) are stable; as Υ goes from 0 to
    −215.04 the damping ratio of the pair rises from the designed 0.4."""
    F = ns.design_F(A11, A12, ns.damping_poles(0.4, 3.5))
    P = ns.lyapunov_P(A11, A12, F, 0.1 * np.eye(2))
    zetas = []
    for ups in np.linspace(0.0, -215.04, 50):
        As = ns.sliding_matrix(A11, A12, F, P, ups)
        ev = np.linalg.eigvals(As)
        assert np.all(ev.real < 0)
        # companion form: s² + a1 s + a0, ζ = a1 / (2 sqrt(a0))
        a0, a1 = -As[1, 0], -As[1, 1]
        zetas.append(a1 / (2 * np.sqrt(a0)))
    assert zetas[0] == pytest.approx(0.4, rel=1e-9)
    assert np.all(np.diff(zetas) > 0) and zetas[-1] > 1.0


def test_surface_row_is_6_7():
    F = np.array([[8.0, 2.0]])
    P = np.array([[0.2, 0.01], [0.01, 0.03]])
    np.testing.assert_allclose(ns.surface_row(F, P, A12, -100.0), [8.0 + 1.0, 2.0 + 3.0, 1.0], rtol=1e-14)


@pytest.mark.parametrize("xi, ts", [(0.0, 3.5), (1.2, 3.5), (0.4, -1.0)])
def test_bad_damping_or_settling_time_is_rejected(xi, ts):
    with pytest.raises(ConfigError):
        ns.damping_poles(xi, ts)
