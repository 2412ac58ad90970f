"""The ATSM choices the thesis leaves open behave as documented (docs/thesis-notes.md 5-7, 5-8)."""

from __future__ import annotations

import numpy as np
import pytest

from mjsmc.controllers.terminal import AdaptiveTSM
from mjsmc.errors import ConfigError
from mjsmc.plants.two_link import NOMINAL, TwoLinkDynamics
from mjsmc.plant import MujocoPlant
from mjsmc.plants.two_link import ACTUAL, build_model

NOM = TwoLinkDynamics(NOMINAL)
REF = np.array([[0.2, 2.0], [0.1, -0.2], [0.3, 0.4], [-0.5, 0.6]])   # q_d and three derivatives


def _meas(q=(0.0, 2.5), qdot=(0.3, -0.1)):
    return {"q": np.array([q]), "qdot": np.array([qdot])}


def test_equivalent_initial_torque_makes_nominal_sdot_zero():
    ctrl = AdaptiveTSM(NOM, 0.005, tau0="equivalent")
    meas = _meas()
    tau0 = ctrl.reset(0.0, meas, REF)
    qddot = NOM.forward_accel(meas["q"], meas["qdot"], tau0)
    sdot = (qddot - REF[2]) + ctrl.c * (meas["qdot"] - REF[1])
    assert np.allclose(sdot, 0.0, atol=1e-12)


def test_gravity_and_zero_initial_torques():
    meas = _meas()
    assert np.allclose(AdaptiveTSM(NOM, 0.005, tau0="gravity").reset(0.0, meas, REF), NOM.gravity(meas["q"]))
    assert np.array_equal(AdaptiveTSM(NOM, 0.005, tau0="zero").reset(0.0, meas, REF), np.zeros((1, 2)))


def test_adaptation_freezes_inside_the_dead_zone_and_runs_outside():
    meas = {**_meas(), "qddot": np.array([[1.5, -2.0]])}   # ṡ ≠ 0, so the rate is non-zero
    for eps, moves in ((1e9, False), (0.0, True)):
        ctrl = AdaptiveTSM(NOM, 0.005, epsilon=eps, derivative="exact")
        ctrl.reset(0.0, meas, REF)
        b0 = ctrl.B.copy()
        ctrl.update(0.0, meas, REF)
        assert (not np.array_equal(ctrl.B, b0)) == moves


def test_adaptation_rates_follow_5_43():
    ctrl = AdaptiveTSM(NOM, 0.005, epsilon=0.0)
    meas = _meas()
    ctrl.reset(0.0, meas, REF)
    qddot = np.array([[1.5, -2.0]])
    _, Bdot, sig = ctrl.rates(meas, REF, ctrl.tau, ctrl.B, qddot)
    w = 0.023 * np.linalg.norm(np.abs(sig["s_dot"][0]) ** (2 / 3) * sig["sigma"][0])
    expect = np.array([1.74 * w, 1.45 * w * np.linalg.norm(meas["q"]), 3.30 * w * np.linalg.norm(meas["qdot"]) ** 2])
    assert np.allclose(Bdot[0], expect, rtol=1e-12)


def test_torque_is_the_integral_of_its_derivative_at_the_control_rate():
    ctrl = AdaptiveTSM(NOM, 0.005, derivative="nominal")
    meas = _meas()
    tau0 = ctrl.reset(0.0, meas, REF)
    taudot, _, _ = ctrl.rates(meas, REF, tau0, ctrl.B, NOM.forward_accel(meas["q"], meas["qdot"], tau0))
    tau1 = ctrl.update(0.0, meas, REF)
    assert np.allclose(tau1, tau0 + 0.005 * taudot, rtol=1e-14, atol=0)


@pytest.mark.parametrize("kw", [{"tau0": "big"}, {"epsilon": -1.0}, {"gamma": (1.0, 2.0)}, {"K": 0.0}, {"beta": -0.1}])
def test_invalid_atsm_settings_are_rejected(kw):
    with pytest.raises(ConfigError):
        AdaptiveTSM(NOM, 0.005, **kw)


def test_plant_reports_a_member_mujoco_reset_as_unstable():
    m = build_model(ACTUAL, 0.0005)
    plant = MujocoPlant([m, m], np.zeros((2, 2)), np.zeros((2, 2)), 2)
    plant.advance(0.0, None)
    assert plant.unstable_members().size == 0
    plant._qvel[1] = np.nan            # MuJoCo resets a simulation whose state is not finite
    plant.advance(0.005, None)
    assert plant.unstable_members().tolist() == [1]


def test_a_mujoco_reset_stops_the_loop_naming_the_member_and_its_last_state():
    from mjsmc.controllers.base import Controller
    from mjsmc.errors import DivergenceError
    from mjsmc.loop import LoopConfig, simulate
    from mjsmc.signals import ConstantReference

    class Poison(Controller):
        """Zero torque; at tick 3 corrupts member 1's velocity, as a numerical blow-up would."""

        def reset(self, t, meas, ref):
            self.k = 0
            return np.zeros((2, 2))

        def update(self, t, meas, ref):
            self.k += 1
            if self.k == 3:
                plant._qvel[1] = np.inf
            return np.zeros((2, 2))

    m = build_model(ACTUAL, 0.0005)
    plant = MujocoPlant([m, m], np.zeros((2, 2)), np.zeros((2, 2)), 10)
    with pytest.raises(DivergenceError) as info:
        simulate(plant, Poison(0.005), ConstantReference((0.0, 0.0)), LoopConfig(duration=0.05))
    err = info.value
    assert err.member == 1 and err.t == pytest.approx(0.015) and "unstable" in str(err)
    assert len(err.trace) == 3 and np.all(np.isfinite(err.state["q"]))
