"""Pieces of the control laws checked against the thesis's equations."""

from __future__ import annotations

import numpy as np
import pytest

from mjsmc.controllers.base import check_odd_ratio, spow
from mjsmc.controllers.terminal import FengNTSM
from mjsmc.controllers.twisting import defoort_exponents
from mjsmc.errors import ConfigError
from mjsmc.plants.two_link import NOMINAL, TwoLinkDynamics


def test_fractional_power_of_a_negative_number_is_the_real_odd_root():
    # x^{5/3} with odd p, q is the real root: (-8)^{5/3} = -32
    assert spow(np.array([-8.0]), 5 / 3)[0] == pytest.approx(-32.0)
    assert spow(np.array([8.0]), 5 / 3)[0] == pytest.approx(32.0)
    assert spow(np.array([0.0]), 1 / 3)[0] == 0.0


@pytest.mark.parametrize("p, q", [(4, 3), (5, 2), (3, 3), (7, 3), (5, 5), (-5, 3)])
def test_p_q_outside_the_thesis_condition_are_rejected(p, q):
    with pytest.raises(ConfigError):
        check_odd_ratio(p, q)


def test_defoort_exponents_follow_5_24():
    # α3 = 3/4 gives α2 = 3/5, α1 = 1/2 as printed in (5.25); n = 2 gives the arm's 3/5, 3/4
    assert np.allclose(defoort_exponents(0.75, 3), [0.5, 0.6, 0.75])
    assert np.allclose(defoort_exponents(0.75, 2), [0.6, 0.75])


def _feng_quantities(rng):
    nom = TwoLinkDynamics(NOMINAL)
    q = rng.uniform(-2, 2, (200, 2))
    qdot = rng.uniform(-2, 2, (200, 2))
    e = rng.uniform(-1, 1, (200, 2)) * np.logspace(-6, 0, 200)[:, None]
    edot = rng.uniform(-1, 1, (200, 2))
    return nom, q, qdot, e, edot


def test_feng_switching_term_satisfies_the_lyapunov_condition():
    """With the restored ‖X‖², X·u_b = -(p/q)‖s‖‖βDM0⁻¹‖ρ <= -(p/q)‖X‖ρ: it dominates any
    ‖F‖ <= ρ, so V̇ = (p/q) X (u_b + F) < 0 (docs/thesis-notes.md, eq. 5.46)."""
    rng = np.random.default_rng(0)
    nom, q, qdot, e, edot = _feng_quantities(rng)
    ctrl = FengNTSM(nom, 0.005, rho=(5.0, 0.0, 0.0))
    meas = {"q": q, "qdot": qdot}
    # put the error into the reference so that e, ė are the drawn ones
    ref_b = np.stack([q - e, qdot - edot, np.zeros_like(q), np.zeros_like(q)])
    tau = ctrl._law(meas, ref_b)
    ub = ctrl.signals()["u_b"]
    r = 5 / 3
    s = e + 0.1 * spow(edot, r)
    BDM = (0.1 * np.abs(edot) ** (r - 1))[:, :, None] * nom.Minv(q)
    X = np.einsum("ni,nij->nj", s, BDM)
    lhs = np.sum(X * ub, axis=1)
    assert np.all(lhs <= -r * np.linalg.norm(X, axis=1) * 5.0 * (1 - 1e-9))
    assert np.all(np.isfinite(tau))


# (The extraction's u_b, with ‖X‖ not squared, has X·u_b = -(p/q)‖X‖‖s‖‖βDM0⁻¹‖ρ, which falls
# below ‖X‖ρ whenever ‖s‖‖βDM0⁻¹‖ < q/p: docs/thesis-notes.md, eq. 5.46. That is a property of
# the printed formula, which no code here implements, so it is not a test.)


@pytest.mark.slow
def test_triple_integrator_atsm_input_has_lower_total_variation_than_defoort(shared_run):
    """Section 5.3 (Figs. 5.1, 5.2): the proposed input is smoother than Defoort et al.'s. The
    claim is an ordering, so the test is one. No state bound is asserted at 10 s. Defoort's
    nominal loop (5.23) is a homogeneous finite-time controller, and its sampled residual under
    the super-twisting part has a constant the thesis does not give (as in
    docs/convergence-bands.md §1.4). The run is also still converging at 10 s: max|x| over
    the last 0.5 s is 0.05 (x3). A number put here would be read off the run."""
    atsm = shared_run("triple-integrator", "atsm")          # Table 5.3's runs (test_figures.py)
    defoort = shared_run("triple-integrator", "defoort")
    assert atsm.metrics["tv"][0][0] < defoort.metrics["tv"][0][0]
