"""The MuJoCo two-link arm against the analytic model of thesis eq. (5.47), Table 5.1."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mjsmc.errors import ConfigError
from mjsmc.plants.two_link import ACTUAL, NOMINAL, TwoLinkDynamics, TwoLinkParams, build_model

REL_TOL = 1e-9
OTHER = TwoLinkParams(m1=0.8, m2=2.1, l1=0.7, l2=1.1, J1=2.0, J2=3.0, g=9.7)


# --------------------------------------------------------------------------- inline reference


def ref_M(p: TwoLinkParams, q: np.ndarray) -> np.ndarray:
    """M(q) of (5.47), written out independently of the class."""
    c2 = np.cos(q[1])
    m11 = (p.m1 + p.m2) * p.l1**2 + p.m2 * p.l2**2 + 2 * p.m2 * p.l1 * p.l2 * c2 + p.J1
    m12 = p.m2 * p.l2**2 + p.m2 * p.l1 * p.l2 * c2
    return np.array([[m11, m12], [m12, p.m2 * p.l2**2 + p.J2]])


def ref_Cqd(p: TwoLinkParams, q: np.ndarray, qd: np.ndarray, thesis_typo: bool = False) -> np.ndarray:
    """C(q,qd)qd of (5.47); second entry uses qd1^2 (Lagrangian) unless ``thesis_typo``."""
    h = p.m2 * p.l1 * p.l2 * np.sin(q[1])
    second = qd[1] ** 2 if thesis_typo else qd[0] ** 2
    return np.array([-h * qd[1] ** 2 - 2 * h * qd[0] * qd[1], h * second])


def ref_G(p: TwoLinkParams, q: np.ndarray) -> np.ndarray:
    """G(q) of (5.47)."""
    c12 = p.m2 * p.l2 * p.g * np.cos(q[0] + q[1])
    return np.array([(p.m1 + p.m2) * p.l1 * p.g * np.cos(q[0]) + c12, c12])


def rel_err(a: np.ndarray, ref: np.ndarray) -> float:
    """Max-abs error relative to the max-abs entry of ``ref``."""
    return float(np.max(np.abs(np.asarray(a) - ref)) / np.max(np.abs(ref)))


def random_states(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` states with q in [-pi, pi] and qd in [-5, 5]."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (n, 2)), rng.uniform(-5.0, 5.0, (n, 2))


def mujoco_M_bias(m: mujoco.MjModel, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Dense inertia and qfrc_bias of MuJoCo at (q, qd)."""
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = q, qd
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    return M, d.qfrc_bias.copy()


# --------------------------------------------------------------------------- (a) MuJoCo == (5.47)


@pytest.mark.parametrize("params", [ACTUAL, OTHER], ids=["actual", "overridden"])
def test_mujoco_matches_eq_5_47(params: TwoLinkParams) -> None:
    m = build_model(params, timestep=0.0005)
    dyn = TwoLinkDynamics(params)
    qs, qds = random_states(50, seed=547)
    worst_M = worst_b = 0.0
    for q, qd in zip(qs, qds):
        M_mj, bias_mj = mujoco_M_bias(m, q, qd)
        M_ref, bias_ref = ref_M(params, q), ref_Cqd(params, q, qd) + ref_G(params, q)
        worst_M = max(worst_M, rel_err(M_mj, M_ref))
        worst_b = max(worst_b, rel_err(bias_mj, bias_ref))
    assert worst_M < REL_TOL, worst_M
    assert worst_b < REL_TOL, worst_b
    # the class against the same inline reference, batched
    M_ref = np.stack([ref_M(params, q) for q in qs])
    b_ref = np.stack([ref_Cqd(params, q, qd) + ref_G(params, q) for q, qd in zip(qs, qds)])
    assert rel_err(dyn.M(qs), M_ref) < 1e-14
    assert rel_err(dyn.bias(qs, qds), b_ref) < 1e-14
    assert rel_err(dyn.gravity(qs), np.stack([ref_G(params, q) for q in qs])) < 1e-14


def test_thesis_printed_coriolis_is_a_typo() -> None:
    """(5.47) prints m2 l1 l2 sin(q2) qd2^2 as the 2nd entry; MuJoCo agrees with qd1^2."""
    m = build_model(ACTUAL, timestep=0.0005)
    q, qd = np.array([0.3, 1.1]), np.array([1.2, -0.7])
    _, bias_mj = mujoco_M_bias(m, q, qd)
    derived = ref_Cqd(ACTUAL, q, qd) + ref_G(ACTUAL, q)
    assert rel_err(bias_mj, derived) < REL_TOL
    # so MuJoCo is off the printed form (ref_Cqd(..., thesis_typo=True)) by m2 l1 l2 sin q2
    # (qd1² − qd2²) = 1.08 N·m here: that follows from the line above and the two references
    # alone, so it is not asserted again


def test_class_inverse_and_forward_accel_match_mujoco() -> None:
    m = build_model(OTHER, timestep=0.0005)
    dyn = TwoLinkDynamics(OTHER)
    qs, qds = random_states(20, seed=3)
    tau = np.random.default_rng(4).uniform(-20, 20, (20, 2))
    assert np.allclose(dyn.Minv(qs) @ dyn.M(qs), np.eye(2), atol=1e-13)
    d = mujoco.MjData(m)
    acc = np.empty_like(qs)
    for i in range(len(qs)):
        d.qpos[:], d.qvel[:], d.ctrl[:] = qs[i], qds[i], tau[i]
        mujoco.mj_forward(m, d)
        acc[i] = d.qacc
    assert rel_err(dyn.forward_accel(qs, qds, tau), acc) < REL_TOL


# --------------------------------------------------------------------------- (b) time derivatives


def test_Mdot_and_bias_dot_match_finite_differences() -> None:
    rng = np.random.default_rng(11)
    dyn = TwoLinkDynamics(OTHER)
    q, qd = random_states(10, seed=12)
    qdd = rng.uniform(-10.0, 10.0, (10, 2))
    dt = 1e-6
    Mp, Mm = dyn.M(q + qd * dt), dyn.M(q - qd * dt)
    bp, bm = dyn.bias(q + qd * dt, qd + qdd * dt), dyn.bias(q - qd * dt, qd - qdd * dt)
    assert rel_err(dyn.Mdot(q, qd), (Mp - Mm) / (2 * dt)) < 1e-6
    assert rel_err(dyn.bias_dot(q, qd, qdd), (bp - bm) / (2 * dt)) < 1e-6


# --------------------------------------------------------------------------- (c) validation


@pytest.mark.parametrize(
    ("kwargs", "prefix", "message"),
    [({"m2": -1.0}, "plant", "plant.m2 must be positive, got -1.0"),
     ({"l1": 0.0}, "nominal", "nominal.l1 must be positive, got 0.0"),
     ({"J1": -0.5}, "plant", "plant.J1 must be zero or positive, got -0.5"),
     ({"g": float("nan")}, "plant", "plant.g must be finite, got nan")],
)
def test_validate_names_the_bad_value(kwargs: dict, prefix: str, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        TwoLinkParams(**kwargs).validate(prefix)
    assert str(info.value) == message


def test_valid_parameter_sets_pass() -> None:
    ACTUAL.validate("plant")
    NOMINAL.validate("nominal")
    TwoLinkParams(J1=0.0, J2=0.0).validate("plant")
    assert (NOMINAL.m1, NOMINAL.m2) == (0.4, 1.2)


def test_build_model_rejects_bad_input() -> None:
    with pytest.raises(ConfigError, match="plant.m2"):
        build_model(TwoLinkParams(m2=-1.0), timestep=0.0005)
    with pytest.raises(ConfigError, match="integrator"):
        build_model(ACTUAL, timestep=0.0005, integrator="leapfrog")
    with pytest.raises(ConfigError, match="timestep"):
        build_model(ACTUAL, timestep=0.0)


# --------------------------------------------------------------------------- (d) free motion


def energy(p: TwoLinkParams, q: np.ndarray, qd: np.ndarray) -> float:
    """Total mechanical energy of the arm [J] from the inline (5.47) model."""
    V = p.g * ((p.m1 + p.m2) * p.l1 * np.sin(q[0]) + p.m2 * p.l2 * np.sin(q[0] + q[1]))
    return float(0.5 * qd @ ref_M(p, q) @ qd + V)


def test_free_motion_no_warnings_finite_and_conservative() -> None:
    m = build_model(ACTUAL, timestep=0.0005, integrator="RK4")
    d = mujoco.MjData(m)
    q0, qd0 = random_states(1, seed=99)
    d.qpos[:], d.qvel[:] = q0[0], qd0[0]
    e0 = energy(ACTUAL, d.qpos.copy(), d.qvel.copy())
    for _ in range(1000):
        mujoco.mj_step(m, d)
    for name, value in mujoco.mjtWarning.__members__.items():
        if name != "mjNWARNING":
            assert d.warning[int(value)].number == 0, name
    assert np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))
    # RK4's energy error is O(T h⁴ ω⁵) ~ 1e-10 relative here (T = 0.5 s, h = 0.5 ms, rates
    # ≤ 5 rad/s); damping or a wrong bias term would change the energy by O(T), not O(h⁴)
    assert abs(energy(ACTUAL, d.qpos.copy(), d.qvel.copy()) - e0) < 1e-6 * max(1.0, abs(e0))


# --------------------------------------------------------------------------- (e) gravity sign


def test_arm_falls_from_horizontal_and_positive_q_raises_it() -> None:
    m = build_model(ACTUAL, timestep=0.0005)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert d.qacc[0] < 0.0
    assert TwoLinkDynamics(ACTUAL).forward_accel(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)))[0, 0] < 0.0
    d.qpos[:] = [0.5, 0.0]
    mujoco.mj_forward(m, d)
    tip = d.site_xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tip")]
    assert tip[2] == pytest.approx((ACTUAL.l1 + ACTUAL.l2) * np.sin(0.5), rel=1e-12)


def test_fused_terms_equal_the_separate_methods_bit_for_bit() -> None:
    """``TwoLinkDynamics.terms`` repeats the formulas of M, forward_accel, Mdot and bias_dot with
    shared trigonometry (the ATSM calls it every tick): it must stay their exact copy."""
    from mjsmc.plants.two_link import TwoLinkDynamics, TwoLinkParams

    dyn = TwoLinkDynamics(TwoLinkParams(m1=0.4, m2=1.2), prefix="nominal")
    rng = np.random.default_rng(5)
    for n in (1, 3, 64):
        for scale in (1e-3, 1.0, 10.0):
            q, qd, qdd, tau = (scale * rng.normal(size=(n, 2)) for _ in range(4))
            M, acc, Mdot, bdot = dyn.terms(q, qd, qdd, tau)
            assert np.array_equal(M, dyn.M(q))
            assert np.array_equal(acc, dyn.forward_accel(q, qd, tau))
            assert np.array_equal(Mdot, dyn.Mdot(q, qd))
            assert np.array_equal(bdot, dyn.bias_dot(q, qd, qdd))
