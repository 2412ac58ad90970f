"""Closed-loop behaviour of the section 5.4.2 case: tracking, smoothness, batching, determinism.

The tracking bound is derived, not read off a run (docs/thesis-notes.md, "tracking bound"):
after the finite-time transient, a second-order sliding mode sampled every h keeps
|s| <= L h^2, where L bounds |s̈| contributions the controller cannot cancel within one tick:
the disturbance derivative through the inverse inertia, plus the switching term. With
s = ė + c e, |e| <= |s| / c once s is small. L = ‖M⁻¹‖ max‖τ̇_d‖ + ρ_max with ‖M⁻¹‖ <= 1/J_min
(M = M_links + diag(J1, J2), M_links ⪰ 0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mjsmc
from mjsmc.scenarios.two_link import DATA as TWO_LINK


def _derived_error_bound(result) -> float:
    d = result.data
    h = 1.0 / d["loop"]["control_rate"]
    c = d["controller"]["c"]
    J_min = min(d["plant"]["J1"], d["plant"]["J2"])
    dist = d["disturbance"]
    # max ‖τ̇_d‖: every term at its peak, per joint (amplitude × ω)
    tau_d_dot = math.hypot(*(sum(a * w for a, w in zip(A, W)) for A, W in zip(dist["amplitude"], dist["omega"])))
    # the switching gain the controller actually used: B̂0 + B̂1‖q‖ + B̂2‖q̇‖² with its final (largest) B̂
    B = result.trace["ctrl/B_hat"][-1, 0]
    q_max = np.max(np.linalg.norm(result.trace["q"][:, 0], axis=1))
    rho = B[0] + B[1] * q_max + B[2] * 1.0   # ‖q̇‖ stays below 1 rad/s after the transient (checked below)
    L = tau_d_dot / J_min + rho
    return L * h**2 / c


def _transient_end(result) -> float:
    """Finite reaching time of the NTSM (5.18), corrected: t_f = p/(p-q) β^{q/p} |s0|^{1-q/p}, plus 1 s margin."""
    g = result.data["controller"]
    s0 = np.max(np.abs(result.trace["ctrl/s"][0, 0]))
    t_f = g["p"] / (g["p"] - g["q"]) * g["beta"] ** (g["q"] / g["p"]) * s0 ** (1 - g["q"] / g["p"])
    return t_f + 1.0


# under pytest -n one worker runs this module: its module fixtures (the thesis runs) are made once
pytestmark = pytest.mark.xdist_group("test_two_link_control")


@pytest.fixture(scope="module")
def thesis_runs(shared_run):
    return {c: shared_run("two-link", c) for c in ("atsm", "feng", "defoort")}     # also Table 5.2's


def _check_tracking(res) -> None:
    t0 = _transient_end(res)
    after = res.trace.t >= t0
    assert t0 < 3.0
    assert np.max(np.linalg.norm(joint_velocity(res)[after], axis=1)) < 1.0   # used in the bound
    err = np.max(np.abs(res.trace["e"][after, 0]))
    assert err < _derived_error_bound(res), (err, _derived_error_bound(res))


def joint_velocity(res) -> np.ndarray:
    """Joint velocity from the trace: ė + q̇_d (the reference's derivative is analytic)."""
    from mjsmc.scenarios.two_link import exp_sum_reference

    ref = exp_sum_reference(res.data["reference"])
    qd_dot = np.stack([ref(t, order=1)[1] for t in res.trace.t])
    s = res.trace["ctrl/s"][:, 0]
    c = res.data["controller"]["c"]
    edot = s - c * res.trace["e"][:, 0]
    return edot + qd_dot


@pytest.mark.slow
def test_atsm_tracks_within_derived_bound_after_transient(thesis_runs):
    _check_tracking(thesis_runs["atsm"])


@pytest.mark.slow
def test_atsm_tracks_with_actual_masses_a_further_25_percent_off():
    res = mjsmc.run("two-link", "atsm", overrides={"plant.m1": 0.5 * 1.25, "plant.m2": 1.5 * 1.25})
    _check_tracking(res)


@pytest.mark.slow
def test_atsm_control_has_lower_total_variation_than_both_baselines(thesis_runs):
    tv = {c: r.metrics["tv"][0] for c, r in thesis_runs.items()}
    assert np.all(tv["atsm"] < tv["feng"]) and np.all(tv["atsm"] < tv["defoort"]), tv


@pytest.mark.slow
def test_baselines_also_track_so_the_comparison_is_fair(thesis_runs):
    for c in ("feng", "defoort"):
        res = thesis_runs[c]
        after = res.trace.t >= 3.0
        # the scenario's stated tracking bound (metrics.success_bound, 0.01 rad = 0.6°, the bound the
        # sweeps count a run as tracking by): both converge, not just bounded
        bound = res.data["metrics"]["success_bound"]
        assert np.max(np.abs(res.trace["e"][after, 0])) < bound, c


def test_same_scenario_gives_bit_identical_traces():
    a = mjsmc.run("two-link", "atsm", overrides={"loop.duration": 2.0})
    b = mjsmc.run("two-link", "atsm", overrides={"loop.duration": 2.0})
    assert a.trace.signals.keys() == b.trace.signals.keys()
    for k in a.trace.signals:
        assert np.array_equal(a.trace[k], b.trace[k], equal_nan=True), k


def test_same_noise_seed_gives_bit_identical_traces_and_other_seed_differs():
    o = {"loop.duration": 1.0, "loop.noise_pos": 1e-4, "loop.noise_vel": 1e-3, "controller.derivative": "difference"}
    a = mjsmc.run("two-link", "atsm", overrides=o)
    b = mjsmc.run("two-link", "atsm", overrides=o)
    c = mjsmc.run("two-link", "atsm", overrides={**o, "loop.noise_seed": 1})
    assert np.array_equal(a.trace["u"], b.trace["u"])
    assert not np.array_equal(a.trace["u"], c.trace["u"])


@pytest.mark.slow
def test_batch_of_8_arms_equals_8_single_runs_member_by_member():
    masses = [(0.3, 0.9), (0.4, 1.2), (0.5, 1.5), (0.6, 1.8), (0.7, 2.1), (0.8, 2.4), (0.9, 2.7), (1.0, 3.0)]
    members = [{"plant.m1": a, "plant.m2": b} for a, b in masses]
    o = {"loop.duration": 3.0}
    batch = mjsmc.run_batch("two-link", "atsm", members=members, overrides=o)
    assert batch.trace["q"].shape[1] == 8
    for i, m in enumerate(members):
        single = mjsmc.run("two-link", "atsm", overrides={**o, **m})
        for k, v in single.trace.signals.items():
            assert np.array_equal(v[:, 0], batch.trace[k][:, i]), (i, k)
    # and the members really differ (the masses reached the physics)
    assert not np.array_equal(batch.trace["u"][:, 0], batch.trace["u"][:, 7])


def test_controller_sees_only_the_nominal_model():
    """With a model-based derivative the first command is a function of the measured state and
    the nominal model alone: changing the actual plant changes the motion but not that command."""
    o = {"loop.duration": 0.5, "controller.derivative": "nominal"}
    a = mjsmc.run("two-link", "atsm", overrides=o)
    b = mjsmc.run("two-link", "atsm", overrides={**o, "plant.m2": 2.0})
    assert np.array_equal(a.trace["u"][0], b.trace["u"][0])
    assert not np.array_equal(a.trace["q"], b.trace["q"])


def test_nominal_override_changes_the_controller_not_the_plant():
    a = mjsmc.run("two-link", "atsm", overrides={"loop.duration": 0.2})
    b = mjsmc.run("two-link", "atsm", overrides={"loop.duration": 0.2, "nominal.m2": 1.5})
    assert not np.array_equal(a.trace["u"][0], b.trace["u"][0])


@pytest.mark.slow
@pytest.mark.parametrize("source", [
    pytest.param("nominal", marks=pytest.mark.xfail(strict=True, reason=(
        "the nominal estimate M0⁻¹(τ − C0q̇ − G0) misses τ_d and the mass mismatch "
        "(docs/thesis-notes.md 5-9): max|e| after the transient is ≈ 0.014 rad (joint 2), above "
        "the scenario's 0.01 rad"))),
    "difference"])
def test_realisable_derivative_sources_still_track(source):
    """The project's own tracking criterion (mjsmc/sweep/report.py): every channel's
    max |e| after the scenario's transient (metrics.transient) is at most metrics.success_bound
    (0.01 rad). No tighter bound is derived for these sources. The L h²/c bound above assumes the
    exact q̈, and with an estimated q̈ the residual depends on the estimate's error in a way the
    thesis does not bound."""
    res = mjsmc.run("two-link", "atsm", overrides={"controller.derivative": source})
    bound = res.data["metrics"]["success_bound"]
    err = res.metrics["max_error_after_transient"][0]
    assert np.all(np.isfinite(err)) and np.all(err <= bound), (source, err)


def test_default_scenario_data_is_the_thesis_case():
    g = TWO_LINK["controllers"]["atsm"]
    assert (g["p"], g["q"], g["beta"], g["c"], g["K"]) == (5, 3, 0.023, 45.0, 60.0)
    assert g["gamma"] == [1.74, 1.45, 3.30] and g["B0"] == [1.0, 1.0, 1.0]
    assert TWO_LINK["initial"]["q"] == [0.0, 2.5]
    assert TWO_LINK["nominal"]["m1"] == 0.4 and TWO_LINK["nominal"]["m2"] == 1.2
