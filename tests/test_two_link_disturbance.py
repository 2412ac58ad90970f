"""The arm's disturbance τ_d (section 5.4.2) as native forces, evaluated at every RK4 stage."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mjsmc import native
from mjsmc.plant import MujocoPlant
from mjsmc.plants import two_link
from mjsmc.scenarios import get_scenario
from mjsmc.scenarios.two_link import DATA, sinusoid_disturbance
from mjsmc.signals import SinusoidDisturbance

TAU_D = sinusoid_disturbance(DATA["disturbance"])
PARAMS = two_link.TwoLinkParams(**DATA["plant"])


def test_the_compiled_tau_d_equals_the_printed_disturbance_at_any_instant() -> None:
    m = two_link.build_model(PARAMS, 0.001, "RK4", TAU_D)
    native.install()
    d = mujoco.MjData(m)
    assert m.nu == 4 and list(m.actuator_biastype[2:]) == [mujoco.mjtBias.mjBIAS_USER] * 2
    for t in np.random.default_rng(1).uniform(0.0, 10.0, 20):
        d.time = t
        mujoco.mj_forward(m, d)
        np.testing.assert_allclose(d.qfrc_actuator, TAU_D(t), rtol=1e-13, atol=1e-13)


def test_more_than_three_terms_per_joint_take_more_actuators() -> None:
    five = SinusoidDisturbance(((1.0, 2.0, 3.0, 4.0, 5.0), (1.0, 0.0, 0.0, 0.0, 0.0)),
                               ((1.0, 2.0, 3.0, 4.0, 5.0),) * 2, ((0.1, 0.2, 0.3, 0.4, 0.5),) * 2, 0.5)
    m = two_link.build_model(PARAMS, 0.001, "RK4", five)
    native.install()
    d = mujoco.MjData(m)
    assert m.nu == 2 + 2 + 1            # joint 1: 3 + 2 terms, joint 2: one non-zero term
    d.time = 0.7
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.qfrc_actuator, five(0.7), rtol=1e-13)


def _reference_solution(t_end: float) -> np.ndarray:
    """(5.47) with the actual parameters and τ_d, zero torque, by DOP853 at tight tolerances."""
    dyn = two_link.TwoLinkDynamics(PARAMS, prefix="plant")

    def rhs(t, y):
        q, qd = y[None, :2], y[None, 2:]
        return np.concatenate([y[2:], dyn.forward_accel(q, qd, TAU_D(t)[None, :])[0]])

    y0 = np.array([*DATA["initial"]["q"], *DATA["initial"]["qdot"]])
    return solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=1e-13, atol=1e-13).y[:2, -1]


def _native_open_loop(dt: float, t_end: float) -> np.ndarray:
    m = two_link.build_model(PARAMS, dt, "RK4", TAU_D)
    plant = MujocoPlant([m], np.array([DATA["initial"]["q"]]), np.array([DATA["initial"]["qdot"]]),
                        substeps=int(round(t_end / dt)), controls=2, native_disturbance=TAU_D)
    plant.advance(0.0, TAU_D)
    return plant.measure(t_end, TAU_D)["q"][0]


def test_open_loop_arm_under_tau_d_converges_at_fourth_order_to_the_ode() -> None:
    ref = _reference_solution(0.5)
    errs = [np.max(np.abs(_native_open_loop(dt, 0.5) - ref)) for dt in (1e-3, 5e-4)]
    assert errs[1] < 1e-9
    assert 3.5 <= math.log2(errs[0] / errs[1]) <= 4.5, errs


def test_a_native_plant_refuses_a_second_different_disturbance() -> None:
    setup = get_scenario("two-link").setup()
    other = SinusoidDisturbance(((1.0,), (1.0,)), ((1.0,), (1.0,)), ((0.0,), (0.0,)))
    with pytest.raises(ValueError, match="act twice"):
        setup.plant.advance(0.0, other)
    setup.plant.advance(0.0, sinusoid_disturbance(DATA["disturbance"]))   # an equal one is the native one


def test_the_scenario_compiles_its_disturbance_data_into_the_model() -> None:
    setup = get_scenario("two-link").setup(overrides={"disturbance.scale": 0.5})
    m = setup.plant.model
    assert m.nu == 4 and setup.plant.nu == 2
    assert m.actuator_biasprm[2, 1] == pytest.approx(0.5 * 2.0)
    assert get_scenario("two-link").setup(overrides={"disturbance.scale": 0.0}).plant.model.nu == 2
