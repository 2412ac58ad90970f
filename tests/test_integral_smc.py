"""Chapter 3's integral SMC on the triple integrator (3.26): the nominal control's exponents,
the ISM surface bound, chattering of (3.13) against the adaptive law (3.22), and batching."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import mjsmc
from mjsmc.controllers.integral import ChainModel, IntegralSMC
from mjsmc.controllers.twisting import defoort_exponents
from mjsmc.errors import ConfigError
from mjsmc.metrics import tv

H = 0.005

# The pendulum runs are test_convergence_bands.py's too (tests/conftest.py: shared_run).
pytestmark = pytest.mark.xdist_group("chapter-3-6-runs")


def test_exponents_satisfy_theorem_3_1_and_the_printed_pendulum_pair_does_not():
    a = defoort_exponents(0.75, 3)
    np.testing.assert_allclose(a, [0.5, 0.6, 0.75], rtol=1e-12)
    ext = np.append(a, 1.0)
    for i in range(1, 3):     # α_{i-1} = α_i α_{i+1} / (2 α_{i+1} − α_i)
        assert ext[i - 1] == pytest.approx(ext[i] * ext[i + 1] / (2 * ext[i + 1] - ext[i]), rel=1e-12)
    # section 3.4.2 prints α1 = 3/4, α2 = 3/5 for n = 2; the recursion gives α1 = 3/5 from α2 = 3/4,
    # and from the printed α2 = 3/5 it gives α1 = (3/5)/(2 − 3/5) = 3/7, not the printed 3/4
    assert defoort_exponents(0.6, 2)[0] == pytest.approx(3 / 7, rel=1e-12)
    np.testing.assert_allclose(defoort_exponents(0.75, 2), [0.6, 0.75], rtol=1e-12)


def test_nominal_control_is_3_9():
    c = IntegralSMC(H, ChainModel(3), k=[1.0, 1.5, 1.5], G=1.5)
    z = np.array([[0.3, -0.2, 0.1], [-1.0, 0.0, 2.0]])
    ref = -(1.0 * np.sign(z[:, 0]) * np.abs(z[:, 0]) ** 0.5 + 1.5 * np.sign(z[:, 1]) * np.abs(z[:, 1]) ** 0.6
            + 1.5 * np.sign(z[:, 2]) * np.abs(z[:, 2]) ** 0.75)
    np.testing.assert_allclose(c.w_nom(z), ref, rtol=1e-14)


@pytest.fixture(scope="module")
def runs():
    return {c: mjsmc.run("integral-triple", c) for c in ("adaptive-ism", "defoort-ism")}


@pytest.mark.slow
def test_defoort_ism_holds_its_surface_within_one_sampling_step(runs):
    """ṡ = p(x) − G sign s with |p| <= 1 < G = 1.5 and s(0) = 0: sampled at h, |s| cannot leave
    (G + max|p|) h = 0.0125."""
    s = runs["defoort-ism"].trace["ctrl/s"][:, 0, 0]
    assert s[0] == 0.0 and np.max(np.abs(s)) <= (1.5 + 1.0) * H


@pytest.mark.slow
def test_adaptive_integral_control_is_smooth_where_3_13_chatters(runs):
    tv_a = tv(runs["adaptive-ism"].trace["u"][:, 0, 0])
    tv_d = tv(runs["defoort-ism"].trace["u"][:, 0, 0])
    # the thesis claims an ordering (smooth where (3.13) chatters), with no factor, so the TV
    # check is the ordering. The per-tick argument below is what holds by construction.
    assert tv_a < tv_d
    # u is the integral of u̇: per-tick steps are h |u̇|, small. (3.13) on the chain (a = 0, b = 1)
    # is u = w_nom − G sign s, so at every sign switch of s it jumps by at least 2G − |Δw_nom|;
    # every step of (3.22) is below the smallest of those jumps
    d = runs["defoort-ism"]
    u_d, s, w = d.trace["u"][:, 0, 0], d.trace["ctrl/s"][:, 0, 0], d.trace["ctrl/w_nom"][:, 0, 0]
    flips = np.flatnonzero(s[1:] * s[:-1] < 0) + 1
    jumps = np.abs(u_d[flips] - u_d[flips - 1])
    G = float(d.data["controller"]["G"])
    assert flips.size and np.all(jumps >= 2 * G - np.abs(w[flips] - w[flips - 1]) - 1e-12)
    assert np.max(np.abs(np.diff(runs["adaptive-ism"].trace["u"][:, 0, 0]))) < jumps.min()


@pytest.mark.slow
def test_adaptive_gain_grows_only_outside_the_dead_zone(runs):
    tr = runs["adaptive-ism"].trace
    T, sig = tr["ctrl/T_hat"][:, 0, 0], tr["ctrl/sigma"][:, 0, 0]
    dT = np.diff(T)
    assert T[0] == 0.5 and np.all(dT >= 0)
    np.testing.assert_allclose(dT, H * 0.8 * np.abs(sig[:-1]) * (np.abs(sig[:-1]) >= 0.01), rtol=1e-9, atol=1e-15)


@pytest.mark.slow
def test_both_controllers_bring_the_state_down_from_x0(runs):
    """The scenario's stated success criterion, the one the sweeps use (mjsmc/sweep/report.py).
    Every channel's max |x| after metrics.transient = 5 s must be at most
    metrics.success_bound = 0.5. That is half of |x1(0)| = 1. The scenario's rationale: the
    linear chain with the same k decays at 0.25/s at its slowest, e^{−1.25} = 0.29. No state
    band is derived for the homogeneous nominal loop (docs/convergence-bands.md §1.4)."""
    for r in runs.values():
        bound = r.data["metrics"]["success_bound"]
        assert np.all(r.metrics["max_error_after_transient"][0] <= bound), r.metrics["max_error_after_transient"]


@pytest.mark.slow
def test_batch_equals_single_runs():
    o = {"loop.duration": 2.0}
    members = [{"plant.a": 1.0}, {"plant.a": 0.5}, {"initial.x": [0.5, 0.0, 0.0]}]
    for c in ("adaptive-ism", "defoort-ism"):
        batch = mjsmc.run_batch("integral-triple", c, members=members, overrides=o)
        for i, m in enumerate(members):
            single = mjsmc.run("integral-triple", c, overrides={**o, **m})
            np.testing.assert_array_equal(batch.trace["u"][:, i], single.trace["u"][:, 0])


@pytest.mark.parametrize("kw", [{"k": [1.0, 1.5]}, {"k": [1.0, -1.5, 1.5]}, {"alpha": [0.5, 0.6, 1.2]}])
def test_bad_gains_are_rejected_with_the_value(kw):
    with pytest.raises(ConfigError):
        IntegralSMC(H, ChainModel(3), **{"k": [1.0, 1.5, 1.5], "G": 1.5, **kw})


# --- section 3.4.2: the MuJoCo cart-pole tracking sin(0.5 π t) ---------------------------------

@pytest.fixture(scope="module")
def pendulum(shared_run):
    return {c: shared_run("pendulum", c) for c in ("adaptive-ism", "defoort-ism")}


@pytest.mark.slow
def test_pendulum_ism_surface_stays_within_one_step_of_its_reaching_law(pendulum):
    """The nominal model equals the plant but for Δ, so ṡ = Δ − G sign s with |Δ| <= 7 + 1 = 8
    < G = 10 and s(0) = 0: sampled at h, |s| <= (G + 8) h = 0.09."""
    s = pendulum["defoort-ism"].trace["ctrl/s"][:, 0, 0]
    assert s[0] == 0.0 and np.max(np.abs(s)) <= (10.0 + 8.0) * H


@pytest.mark.slow
def test_pendulum_adaptive_control_is_far_smoother_than_3_13(pendulum):
    u_a = pendulum["adaptive-ism"].trace["u"][:, 0, 0]
    u_d = pendulum["defoort-ism"].trace["u"][:, 0, 0]
    assert tv(u_a) < tv(u_d)             # the claim is an ordering (as for the triple integrator)
    assert np.max(np.abs(np.diff(u_d))) > 10.0     # (3.13) switches by 2G/b ≈ 13.7 N (b ≈ 1.46 upright)
    # the integrated law moves by h |u̇| per tick: less than any switch of (3.13) (sign flips of s)
    s = pendulum["defoort-ism"].trace["ctrl/s"][:, 0, 0]
    flips = np.flatnonzero(s[1:] * s[:-1] < 0) + 1
    assert flips.size and np.max(np.abs(np.diff(u_a))) < np.min(np.abs(u_d[flips] - u_d[flips - 1]))


def test_pendulum_nominal_model_is_3_27_without_delta():
    from mjsmc.controllers.integral import PendulumModel
    from mjsmc.plants import inverted_pendulum as ip

    model = PendulumModel(2, drift_and_gain=functools.partial(ip.drift_and_gain, p=ip.PendulumParams(delta_scale=0.0)))
    meas = {"q": np.array([[0.3]]), "qdot": np.array([[-0.4]]), "qddot": np.array([[1.0]])}
    ref = np.array([[0.1], [0.2], [0.5]])
    z, zn_dot, a, b = model.evaluate(meas, ref)
    x = np.array([[0.3, -0.4]])
    f0 = ip.pendulum_rhs(0.0, x, np.zeros((1, 1)), with_delta=False)[0, 1]
    f1 = ip.pendulum_rhs(0.0, x, np.ones((1, 1)), with_delta=False)[0, 1]
    np.testing.assert_allclose(z, [[0.2, -0.6]], rtol=1e-15)
    np.testing.assert_allclose([zn_dot[0], a[0], b[0]], [0.5, f0 - 0.5, f1 - f0], rtol=1e-12)
