"""The adaptive SMC on the nonlinear surface (section 6.2.3.1, Table 6.1) against the linear
surfaces on the process with delay: the thesis's claims (lower overshoot, faster settling),
the surface derivatives, chattering-free input, and batching."""

from __future__ import annotations

import numpy as np
import pytest

import mjsmc
from mjsmc.controllers import nonlinear_surface as ns
from mjsmc import metrics as mx

CTRLS = ("nonlinear", "linear-1", "linear-2", "linear-3")

# The process-delay runs are test_convergence_bands.py's too (tests/conftest.py: shared_run).
pytestmark = pytest.mark.xdist_group("chapter-3-6-runs")


@pytest.fixture(scope="module")
def runs(shared_run):
    return {c: shared_run("process-delay", c) for c in CTRLS}


def _indices(res):
    t, y = res.trace.t, res.trace["q"][:, 0, 0]
    return mx.overshoot_pct(t, y, 0.0, 1.0), mx.settling_time(t, y, 1.0, 0.02, 0.0)


@pytest.mark.slow
def test_nonlinear_surface_beats_every_linear_surface_on_overshoot_and_settling(runs):
    ov_n, st_n = _indices(runs["nonlinear"])
    for c in CTRLS[1:]:
        ov, st = _indices(runs[c])
        assert ov_n < ov and st_n < st, (c, ov_n, ov, st_n, st)


@pytest.mark.slow
def test_linear_surfaces_order_their_overshoot_by_damping(runs):
    ov = [_indices(runs[c])[0] for c in CTRLS[1:]]
    assert ov[0] > ov[1] > ov[2]


@pytest.mark.slow
def test_every_surface_ends_in_the_2_percent_band_of_the_set_point(runs):
    for r in runs.values():
        y = r.trace["q"][:, 0, 0]
        assert abs(y[-1] - 1.0) < 0.02
        # the DC gain is 1/20, so holding y = 1 takes u = 20 (up to the zero-mean f_m). Exactly:
        # (6.31) is u = ẋ3 + 13 x3 + 32 x2 + 20 x1 − a sin ωt, so over the last T = 1 s (the 200
        # commands held there) mean u − 20 = (Δx3 + 13 Δx2 + 32 Δx1)/T + 20 (mean x1 − 1) − mean f_m,
        # |mean x1 − 1| ≤ max|x1 − 1| + h max|x2| on the samples, |mean f_m| ≤ 2a/(ωT)
        x, h = r.trace["q"][-201:, 0, :], r.trace.t[1] - r.trace.t[0]
        T = 200 * h
        a, om = float(r.data["plant"]["amplitude"]), float(r.data["plant"]["omega"])
        dx = x[-1] - x[0]
        bound = (abs(dx[2] + 13 * dx[1] + 32 * dx[0]) / T + 20 * (np.abs(x[:, 0] - 1.0).max() + h * np.abs(x[:, 1]).max())
                 + 2 * a / (om * T))
        assert abs(np.mean(r.trace["u"][-201:-1, 0, 0]) - 20.0) <= bound


def test_upsilon_derivatives_equal_finite_differences():
    y = np.linspace(0.5, 1.5, 11)
    ups, d1, d2 = ns.upsilon_gaussian_derivatives(y, 1.0, 215.04, 10.0)
    h = 1e-5
    up, _, _ = ns.upsilon_gaussian_derivatives(y + h, 1.0, 215.04, 10.0)
    um, _, _ = ns.upsilon_gaussian_derivatives(y - h, 1.0, 215.04, 10.0)
    np.testing.assert_allclose(d1, (up - um) / (2 * h), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(d2, (up - 2 * ups + um) / h ** 2, rtol=1e-4, atol=1e-3)


def test_builder_uses_the_printed_design():
    """The scenario computes F and P from ξ, t_s and R (the stated procedure); for ξ = 0.4,
    t_s = 3.5 s, R = 0.1 I that is the printed F = [8.1633 2.2857] and P of (6.35)."""
    from mjsmc.scenarios import get_scenario

    scn = get_scenario("process-delay")
    built = scn.setup(None, "nonlinear")
    np.testing.assert_allclose(built.controller.F, [[8.1633, 2.2857]], atol=5e-5)
    np.testing.assert_allclose(built.controller.P, [[0.2144, 0.0061], [0.0061, 0.0246]], atol=5e-5)


@pytest.mark.slow
def test_batch_equals_single_runs():
    o = {"loop.duration": 2.0}
    members = [{"plant.amplitude": 0.5}, {"plant.amplitude": 1.0}, {"initial.x": [0.2, 0.0, 0.0]}]
    batch = mjsmc.run_batch("process-delay", "nonlinear", members=members, overrides=o)
    for i, m in enumerate(members):
        single = mjsmc.run("process-delay", "nonlinear", overrides={**o, **m})
        np.testing.assert_array_equal(batch.trace["u"][:, i], single.trace["u"][:, 0])


# --- section 6.2.5, Table 6.3: the triple integrator (6.43) -------------------------------------

def test_triple_integrator_design_gives_the_printed_P_of_6_44_but_for_transposed_digits():
    """ξ = 0.3, t_s = 5 s, R = 0.1 I give P = [[0.2647, 0.0070], [0.0070, 0.0356]]; (6.44) prints
    P11 = 0.2674, the same digits transposed (notes 6-10); P12 and P22 agree."""
    from mjsmc.scenarios import get_scenario

    scn = get_scenario("triple-nonlinear")
    built = scn.setup(None, "nonlinear")
    P = built.controller.P
    np.testing.assert_allclose([P[0, 1], P[1, 0], P[1, 1]], [0.0070, 0.0070, 0.0356], atol=5e-5)
    assert round(P[0, 0], 4) == 0.2647             # so not the printed 0.2674


@pytest.fixture(scope="module")
def triple():
    return {c: mjsmc.run("triple-nonlinear", c) for c in ("nonlinear", "defoort")}


@pytest.mark.slow
def test_nonlinear_surface_settles_faster_with_less_overshoot_and_far_less_tv_than_defoort(triple):
    """Table 6.3's claims: lower overshoot, faster settling, lesser input variation."""
    idx = {}
    for c, r in triple.items():
        t, y = r.trace.t, r.trace["q"][:, 0, 0]
        idx[c] = (mx.overshoot_pct(t, y, 1.0, 0.0), mx.settling_time(t, y, 0.0, 0.02, 1.0), r.metrics["tv"][0, 0])
    assert idx["nonlinear"][0] < idx["defoort"][0]
    assert idx["nonlinear"][1] < idx["defoort"][1]
    # Table 6.3 prints TV 35.61 against 642.05, a ratio of 0.055: "far less" is that decade
    assert idx["nonlinear"][2] < 0.1 * idx["defoort"][2]
