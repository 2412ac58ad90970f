"""The cart-pole of thesis section 3.4.2 against the standard form of (3.27) (Table 3.1).

The reference is this file's own transcription of (3.27), independent of the plant module.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mjsmc import native
from mjsmc.errors import ConfigError
from mjsmc.plants import inverted_pendulum as ip

G, MC, M, L = 9.8, 1.0, 0.1, 0.5          # Table 3.1


def ref_acc(x1, x2, u, delta=True, m_c=MC, m=M, l=L, g=G):
    """(3.27), standard form, transcribed here."""
    mt = m_c + m
    den = l * (4.0 / 3.0 - m * np.cos(x1) ** 2 / mt)
    a = (g * np.sin(x1) - m * l * x2 ** 2 * np.cos(x1) * np.sin(x1) / mt) / den + np.cos(x1) / mt / den * u
    return a + (7.0 * np.sin(10.0 * x1) + np.cos(x2) if delta else 0.0)


def mujoco_acc(params, x1, x2, u, cart_v=0.0):
    model = ip.build_model(params)
    d = mujoco.MjData(model)
    d.qpos[:] = [0.3, x1]
    d.qvel[:] = [cart_v, x2]
    d.ctrl[0] = u
    native.install()                    # Δ is the native actuator "delta"
    mujoco.mj_forward(model, d)
    return d.qacc[1]


@pytest.mark.parametrize("delta", [True, False])
def test_pole_acceleration_equals_3_27(delta):
    rng = np.random.default_rng(3)
    p = ip.ACTUAL if delta else dataclasses.replace(ip.ACTUAL, delta_scale=0.0)
    for x1, x2, u, v in zip(rng.uniform(-1.2, 1.2, 20), rng.uniform(-3, 3, 20), rng.uniform(-20, 20, 20),
                            rng.uniform(-2, 2, 20)):
        np.testing.assert_allclose(mujoco_acc(p, x1, x2, u, v), ref_acc(x1, x2, u, delta), rtol=1e-9, atol=1e-9)


def test_other_table_values_enter_as_3_27_says():
    p = ip.PendulumParams(g=9.81, m_c=2.0, m=0.3, l=0.7, delta_scale=0.0)
    for x1, x2, u in [(0.4, -1.0, 3.0), (-0.9, 2.0, -5.0)]:
        np.testing.assert_allclose(mujoco_acc(p, x1, x2, u),
                                   ref_acc(x1, x2, u, False, m_c=2.0, m=0.3, l=0.7, g=9.81), rtol=1e-9)


def test_plant_trajectory_converges_to_3_27_at_fourth_order_in_the_step():
    """The loop's plant against solve_ivp of (3.27) with Delta, 0.5 s from x = [0.1, 0] under
    u = 1 N. Delta is native (evaluated at every RK4 stage), so the plant is RK4 on the whole of
    (3.27): halving the step must divide the error by about 16 (before, Delta was held over each
    step from its start: first order, 2x)."""
    sol = solve_ivp(lambda t, x: [x[1], ref_acc(x[0], x[1], 1.0)], (0, 0.5), [0.1, 0.0], method="DOP853",
                    rtol=1e-13, atol=1e-14)
    errs = []
    for h in (1e-3, 5e-4, ip.TIMESTEP):
        plant = ip.make_plant(ip.ACTUAL, (0.1, 0.0), substeps=int(round(0.005 / h)), timestep=h)
        plant.apply(np.array([[1.0]]))
        for k in range(100):
            plant.advance(0.005 * k, None)
        got = plant.measure(0.5)
        errs.append(abs(got["q"][0, 0] - sol.y[0, -1]))
    assert 3.5 < math.log2(errs[0] / errs[1]) < 4.5, errs
    assert errs[2] < 1e-12                          # and at the default step


def test_pendulum_rhs_is_the_standard_form():
    x = np.array([[0.2, -0.5], [1.0, 2.0]])
    u = np.array([[2.0], [-1.0]])
    got = ip.pendulum_rhs(0.0, x, u)
    np.testing.assert_allclose(got[:, 1], ref_acc(x[:, 0], x[:, 1], u[:, 0]), rtol=1e-14)
    np.testing.assert_allclose(ip.linear_gain(), 1 / ((MC + M) * L * (4 / 3 - M / (MC + M))), rtol=1e-14)


@pytest.mark.parametrize("field, value", [("m", 0.0), ("l", -0.5), ("m_c", float("nan"))])
def test_bad_parameters_name_the_value(field, value):
    with pytest.raises(ConfigError, match=f"plant.{field}"):
        ip.build_model(dataclasses.replace(ip.ACTUAL, **{field: value}))
