"""The QNET VTOL plant (thesis section 4.5, Table 4.5, (4.139)-(4.140); Appendix A.1): mjsmc.plants.vtol.

The references here are this file's own transcriptions of (4.140) and of (A.1.1)-(A.1.9),
integrated by scipy (DOP853, rtol 1e-12); they share no code with mjsmc.plants.vtol.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mjsmc.errors import ConfigError
from mjsmc.paths import model_path
from mjsmc.plants import vtol

A_4140 = np.array([[0.0, 1.0], [-10.7, -0.576]])
B_4140 = np.array([[0.0], [57.78]])
TABLE = dict(L_m=0.0538, R_m=3.0, k_t=0.0108, j=0.00347, b_v=0.002, k=0.0373)
G = 9.81
M_MOMENT = 0.065 * 0.15 + 0.5 * 0.04 * 0.16 - 0.085 * 0.14   # my masses/lengths (docs/vtol-model.md)


def fd_linearization(model, eps=1e-6):
    """Continuous-time (A, B) at theta = 0, theta' = 0, act = 0, u = 0 by central differences of
    (qvel, qacc, act_dot) from mj_forward; state [qpos, qvel, act]."""
    d = mujoco.MjData(model)
    nx = 2 + model.na

    def f(x, u):
        d.qpos[0], d.qvel[0] = x[0], x[1]
        if model.na:
            d.act[0] = x[2]
        d.ctrl[0] = u
        mujoco.mj_forward(model, d)
        out = [d.qvel[0], d.qacc[0]] + ([d.act_dot[0]] if model.na else [])
        return np.array(out)

    A = np.zeros((nx, nx))
    for i in range(nx):
        e = np.zeros(nx)
        e[i] = eps
        A[:, i] = (f(e, 0.0) - f(-e, 0.0)) / (2 * eps)
    B = ((f(np.zeros(nx), eps) - f(np.zeros(nx), -eps)) / (2 * eps))[:, None]
    return A, B, f(np.zeros(nx), 0.0)


def test_vtol_small_signal_equals_4140():
    A, B, f0 = fd_linearization(vtol.build_model(variant="vtol"))
    np.testing.assert_allclose(A, A_4140, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(B, B_4140, rtol=1e-6)
    assert np.all(np.abs(f0) < 1e-10)   # the trim is an equilibrium
    Ad, Bd = vtol.thesis_model()
    np.testing.assert_array_equal(Ad, A_4140)
    np.testing.assert_array_equal(Bd, B_4140)


def test_physical_linearization_equals_physical_model():
    for p in (vtol.ACTUAL, dataclasses.replace(vtol.ACTUAL, l2=0.12)):
        A, B, f0 = fd_linearization(vtol.build_model(p, variant="vtol-physical"))
        # the MJCF's act is R_m (i_m - i_eq): transform to [theta, theta', i_m - i_eq]
        T = np.diag([1.0, 1.0, 1.0 / p.R_m])
        Ap, Bp = vtol.physical_model(p)
        np.testing.assert_allclose(T @ A @ np.linalg.inv(T), Ap, rtol=1e-6, atol=1e-9)
        np.testing.assert_allclose(T @ B, Bp, rtol=1e-6)
        # the trim is the nominal arm's: a moved counterweight leaves g m2 (l2_nominal - l2) unbalanced
        imbalance = -G * 0.085 * (0.14 - p.l2) / vtol.pivot_inertia(p)
        np.testing.assert_allclose(f0, [0.0, imbalance, 0.0], atol=1e-10)
    # and against the independent transcription of (A.1.5), (A.1.9) at the nominal l2
    t = TABLE
    A_ref = np.array([[0, 1, 0], [-t["k"] / t["j"], -t["b_v"] / t["j"], t["k_t"] / t["j"]],
                      [0, 0, -t["R_m"] / t["L_m"]]])
    np.testing.assert_allclose(vtol.physical_model()[0], A_ref, rtol=1e-12)
    np.testing.assert_allclose(vtol.physical_model()[1], [[0], [0], [1 / t["L_m"]]], rtol=1e-12)


def test_thesis_gain_check():
    """(4.140) as printed against the module's (A.1.13) from Table 4.5 (table_model): 10.7 = k/j
    and 0.576 = b_v/j to their printed digits; the input gain 57.78 is k_t/(j L_m) = 57.851
    (notes 4-15) only within the rounding of the table's three-digit k_t, j, L_m; with L_m -> 0
    (reduced_physical_model) the gain is k_t/(j R_m), the motor pole of physical_model times it."""
    (A, B), (Ad, Bd) = vtol.table_model(), vtol.thesis_model()
    assert round(A[1, 0], 1) == Ad[1, 0]                          # -10.749 -> -10.7
    assert round(A[1, 1], 3) == Ad[1, 1]                          # -0.5764 -> -0.576
    t = TABLE
    table_rounding = 0.5e-4 / t["k_t"] + 0.5e-5 / t["j"] + 0.5e-4 / t["L_m"]   # 7.0e-3 relative
    assert abs(B[1, 0] / Bd[1, 0] - 1) < table_rounding              # 57.851 vs 57.78: 1.2e-3
    Ap, Bp = vtol.physical_model()
    Ar, Br = vtol.reduced_physical_model()
    assert Br[1, 0] == pytest.approx(B[1, 0] / (-Ap[2, 2]), rel=1e-12)   # k_t/(j L_m) · L_m/R_m
    np.testing.assert_array_equal(Ar, A)


def _run(plant, u, T):
    n = int(round(T / (plant.control_period)))
    out = [plant.measure(0.0)]
    for i in range(n):
        plant.apply(np.full((plant.n_batch, 1), u))
        plant.advance(i * plant.control_period, None)
        out.append(plant.measure((i + 1) * plant.control_period))
    return out


@pytest.mark.slow
def test_vtol_step_response_vs_4140():
    """Step u = 0.01 V from the trim, 5 s, against (4.140) + the gravity curvature
    g M (1 - cos x1)/j that the MJCF has by construction (A.1.1): RK4 at 0.1 ms on a 3 rad/s
    system, error < 1e-9 rad -> tolerance 1e-8 rad, and 10x that in rate (ω_n = 3.3 rad/s times
    the angle error). Against (4.140) alone the MJCF differs by that curvature only (a torque
    g M x1^2/2 <= 5e-5 N m at x1max = 0.1 rad, about 2e-3 rad over the transient); that follows
    from this comparison and the two references, so it is not asserted separately."""
    u, T = 0.01, 5.0
    plant = vtol.make_plant(x0=(0.0, 0.0), substeps=10)
    out = _run(plant, u, T)
    ts = np.arange(len(out)) * plant.control_period
    q = np.array([o["q"][0, 0] for o in out])
    qd = np.array([o["qdot"][0, 0] for o in out])

    def curved(t, x):
        return A_4140 @ x + B_4140[:, 0] * u + np.array([0.0, G * M_MOMENT * (1 - math.cos(x[0])) / TABLE["j"]])

    ref = solve_ivp(curved, (0, T), [0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=ts)
    assert np.max(np.abs(q - ref.y[0])) < 1e-8, np.max(np.abs(q - ref.y[0]))
    assert np.max(np.abs(qd - ref.y[1])) < 1e-7


def test_physical_step_response_vs_A1():
    """vtol-physical vs (A.1.1)-(A.1.9) transcribed here: tolerance 1e-8 rad (RK4, 0.1 ms)."""
    t, u, T = TABLE, 0.5, 3.0
    plant = vtol.make_plant(x0=(0.0, 0.0), variant="vtol-physical")
    out = _run(plant, u, T)
    ts = np.arange(len(out)) * plant.control_period
    i_eq = G * M_MOMENT / t["k_t"]

    def rhs(_, x):
        th, w, i = x
        tau = t["k_t"] * i - G * M_MOMENT * math.cos(th)          # (A.1.1)-(A.1.2)
        return [w, (tau - t["b_v"] * w - t["k"] * th) / t["j"],   # (A.1.5)
                (u + t["R_m"] * i_eq - t["R_m"] * i) / t["L_m"]]  # (A.1.9), v_m = V_eq + u
    ref = solve_ivp(rhs, (0, T), [0.0, 0.0, i_eq], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=ts)
    q = np.array([o["q"][0, 0] for o in out])
    i_m = np.array([o["act"][0, 0] for o in out])
    assert np.max(np.abs(q - ref.y[0])) < 1e-8
    assert np.max(np.abs(i_m - ref.y[2])) < 1e-8


@pytest.mark.parametrize("variant", list(vtol.VARIANTS))
def test_trim_holds(variant):
    plant = vtol.make_plant(x0=(0.0, 0.0), variant=variant)
    out = _run(plant, 0.0, 2.0)
    assert np.max(np.abs([o["q"][0, 0] for o in out])) < 1e-12
    assert out[-1]["act"][0, 0] == pytest.approx(vtol.trim_current(), rel=1e-12)
    assert vtol.trim_current() == pytest.approx(G * M_MOMENT / 0.0108, rel=1e-12)


def test_measure_keys_and_thesis_x0():
    plant = vtol.make_plant()
    m = plant.measure(0.0)
    assert set(m) >= {"q", "qdot", "qddot", "act", "act_dot"}
    assert m["q"].shape == (1, 1) and m["q"][0, 0] == -0.45 and m["qdot"][0, 0] == 0.0
    # qddot at x(0), u = 0: (4.140) plus the gravity curvature
    expect = 10.7 * 0.45 + G * M_MOMENT * (1 - math.cos(0.45)) / TABLE["j"]
    assert m["qddot"][0, 0] == pytest.approx(expect, rel=1e-9)


def test_counterweight_position_changes_dynamics():
    p2 = vtol.with_counterweight(vtol.ACTUAL, 0.12)
    A0, _ = vtol.physical_model()
    A1, _ = vtol.physical_model(p2)
    assert A1[1, 0] != pytest.approx(A0[1, 0], rel=1e-3)
    # the trim current holds the gravity moment: moving m2 = 0.085 kg from 0.14 m to 0.12 m adds
    # 0.085·0.02 kg m to it (2.6 times the nominal moment)
    assert vtol.trim_current(p2) == pytest.approx(G * (M_MOMENT + 0.085 * (0.14 - 0.12)) / TABLE["k_t"], rel=1e-12)
    for variant in vtol.VARIANTS:
        a = _run(vtol.make_plant(variant=variant), 0.0, 1.0)[-1]["q"][0, 0]
        b = _run(vtol.make_plant(p2, variant=variant), 0.0, 1.0)[-1]["q"][0, 0]
        # the moved counterweight reaches each variant's simulation. The runs are deterministic,
        # so any difference is the parameter's. Its size is checked where it is derived: A[1, 0]
        # below ("vtol"), and the trim imbalance −g m2 (l2_nom − l2)/J in
        # test_physical_linearization_equals_physical_model ("vtol-physical").
        assert a != b
    A, _, _ = fd_linearization(vtol.build_model(p2, variant="vtol"))
    assert A[1, 0] == pytest.approx(-10.7 * TABLE["j"] / vtol.pivot_inertia(p2), rel=1e-6)
    assert A[1, 0] != pytest.approx(-10.7, rel=1e-3)


def test_batch_members_equal_single_runs():
    ps = [vtol.ACTUAL, vtol.with_counterweight(vtol.ACTUAL, 0.13)]
    both = _run(vtol.make_plant(ps, x0=[(-0.45, 0.0), (0.2, 0.1)], variant="vtol-physical"), 0.3, 0.5)[-1]
    for k, (p, x0) in enumerate(zip(ps, [(-0.45, 0.0), (0.2, 0.1)])):
        one = _run(vtol.make_plant(p, x0=x0, variant="vtol-physical"), 0.3, 0.5)[-1]
        np.testing.assert_array_equal(both["q"][k], one["q"][0])


@pytest.mark.parametrize("variant", list(vtol.VARIANTS))
@pytest.mark.parametrize("integrator", ["RK4", "Euler", "implicitfast"])
def test_steps_without_mujoco_warnings(variant, integrator):
    m = vtol.build_model(vtol.with_counterweight(vtol.ACTUAL, 0.1), integrator=integrator, variant=variant)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(1)
    d.qpos[:] = rng.uniform(-1, 1)
    for _ in range(3000):
        d.ctrl[:] = rng.uniform(-10, 10)
        mujoco.mj_step(m, d)
    assert not any(d.warning[i].number for i in range(len(mujoco.mjtWarning.__members__) - 1))
    for name in ("vtol.xml", "vtol_physical.xml"):
        m = mujoco.MjModel.from_xml_path(str(model_path(name)))
        assert [m.actuator(i).name for i in range(m.nu)] == ["u", "f_m"]     # the input, the native (4.141)
        assert m.actuator_biastype[1] == mujoco.mjtBias.mjBIAS_USER and m.actuator_gainprm[1, 0] == 0


@pytest.mark.parametrize("variant", list(vtol.VARIANTS))
def test_native_matched_uncertainty_is_4_141_through_the_input_channel(variant):
    """The native f_m actuator's torque is fm_amplitude sin(fm_omega θ) times the input's torque per
    volt, i.e. (4.141) entering through B as in (4.140), at any state (to the last bits of sin)."""
    from mjsmc import native

    native.install()
    p = dataclasses.replace(vtol.ACTUAL, fm_amplitude=0.25, fm_omega=0.1)
    m = vtol.build_model(p, variant=variant)
    d = mujoco.MjData(m)
    gain = m.actuator_gainprm[0, 0]
    for theta in np.linspace(-1.5, 1.5, 13):
        d.qpos[0] = theta
        mujoco.mj_forward(m, d)
        np.testing.assert_allclose(d.actuator_force[1], 0.25 * gain * np.sin(0.1 * theta), rtol=1e-15, atol=0)


def test_xml_matches_build_model_defaults():
    for variant, name in vtol.VARIANTS.items():
        a = mujoco.MjModel.from_xml_path(str(model_path(name)))
        b = vtol.build_model(variant=variant)
        np.testing.assert_allclose(a.dof_armature, b.dof_armature, rtol=1e-8)
        np.testing.assert_allclose(a.actuator_gainprm[0, 0], b.actuator_gainprm[0, 0], rtol=1e-6)
        np.testing.assert_allclose(a.actuator_biasprm[0, 0], b.actuator_biasprm[0, 0], rtol=1e-6)
        np.testing.assert_allclose(a.body_mass, b.body_mass)
        np.testing.assert_allclose(a.dof_damping, b.dof_damping)
        np.testing.assert_allclose(a.jnt_stiffness, b.jnt_stiffness)


@pytest.mark.parametrize("field,value", [("j", -1.0), ("R_m", 0.0), ("l2", 0.5), ("j", 1e-4), ("l1", 0.3)])
def test_validate_names_the_bad_value(field, value):
    with pytest.raises(ConfigError, match=field):
        dataclasses.replace(vtol.ACTUAL, **{field: value}).validate("plant")


def test_bad_variant_and_integrator():
    with pytest.raises(ConfigError, match="variant"):
        vtol.build_model(variant="vtol2")
    with pytest.raises(ConfigError, match="integrator"):
        vtol.build_model(integrator="rk45")


def test_scaled_plant_and_matched_uncertainty_enter_as_4_140_says():
    """scale_AB multiplies (4.140)'s A entries and B; f_m (4.141) adds B·f_m to x2'."""
    from mjsmc.plants import vtol

    base = vtol.make_plant(vtol.ACTUAL, (0.3, 0.0), substeps=1)
    scaled = vtol.make_plant(vtol.VTOLParams(scale_AB=1.25), (0.3, 0.0), substeps=1)
    with_fm = vtol.make_plant(vtol.VTOLParams(fm_amplitude=0.25, fm_omega=0.1), (0.3, 0.0), substeps=1)
    a0, a1, a2 = (p.measure(0.0)["qddot"][0, 0] for p in (base, scaled, with_fm))
    gravity = a0 - vtol.A21_THESIS * 0.3            # what gravity curvature adds beyond (4.140)
    assert a1 - gravity == pytest.approx(1.25 * vtol.A21_THESIS * 0.3, rel=1e-9)
    assert a2 - a0 == pytest.approx(vtol.B_THESIS * 0.25 * np.sin(0.1 * 0.3), rel=1e-9)
