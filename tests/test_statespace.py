"""StateSpacePlant (fixed-step RK4 over the batch, or solve_ivp DOP853 per member; input held over
each period) against exact ZOH discretisations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import cont2discrete

from mjsmc.errors import ConfigError
from mjsmc.rowops import rows_times
from mjsmc.statespace import StateSpacePlant

H = 0.01  # control period [s]
ZOH_TOL = 1e-9
# the two integrators: the class's default (DOP853) and RK4 with 4 steps per period (|λ| h <= 0.005
# here, so RK4's error per period is ~1e-15, far below ZOH_TOL)
INTEGRATORS = {"DOP853": {}, "RK4": {"integrator": "RK4", "substeps": 4}}

SYSTEMS = {
    # double integrator: x1' = x2, x2' = u
    "double-integrator": (np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])),
    # stable, eigenvalues -1 and -2
    "stable-2-state": (np.array([[0.0, 1.0], [-2.0, -3.0]]), np.array([[0.0], [1.0]])),
}


def linear(A: np.ndarray, B: np.ndarray):
    """Batched f(t, x, u, params) = A x + B u."""

    def f(t, x, u, params):
        return rows_times(x, A) + rows_times(u, B)     # row-wise: no BLAS rounding that depends on N

    return f


def zoh(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    n, m = B.shape
    Ad, Bd, *_ = cont2discrete((A, B, np.eye(n), np.zeros((n, m))), h, method="zoh")
    return Ad, Bd


def simulate(plant: StateSpacePlant, us: np.ndarray) -> np.ndarray:
    """Hold us[k] (N, m) over period k; return the states (K+1, N, n) at the period ends."""
    xs = [plant.measure(0.0)["x"]]
    for k, u in enumerate(us):
        plant.apply(u)
        plant.advance(k * H, None)
        xs.append(plant.measure((k + 1) * H)["x"])
    return np.stack(xs)


@pytest.mark.parametrize("integ", list(INTEGRATORS))
@pytest.mark.parametrize("name", list(SYSTEMS))
def test_state_after_k_periods_equals_exact_zoh_discretisation(name, integ):
    A, B = SYSTEMS[name]
    Ad, Bd = zoh(A, B, H)
    rng = np.random.default_rng(5)
    us = rng.uniform(-3, 3, (40, 1, 1))
    x0 = np.array([[0.8, -0.4]])
    xs = simulate(StateSpacePlant(linear(A, B), x0, 1, None, H, **INTEGRATORS[integ]), us)
    x = x0[0]
    for k in range(len(us)):
        x = Ad @ x + Bd @ us[k, 0]
        np.testing.assert_allclose(xs[k + 1, 0], x, rtol=0, atol=ZOH_TOL)


@pytest.mark.parametrize("integ", list(INTEGRATORS))
@pytest.mark.parametrize("name", list(SYSTEMS))
def test_zoh_holds_input_over_the_whole_period_not_its_start_or_end(name, integ):
    # the input switches at every period boundary; integrating with u_{k+1} (or u_{k-1})
    # over period k would miss the exact ZOH state by far more than ZOH_TOL
    A, B = SYSTEMS[name]
    Ad, Bd = zoh(A, B, H)
    us = np.array([[[1.0]], [[-1.0]]] * 5)
    xs = simulate(StateSpacePlant(linear(A, B), np.zeros((1, 2)), 1, None, H, **INTEGRATORS[integ]), us)
    x_right = np.zeros(2)
    for k in range(len(us)):
        x_right = Ad @ x_right + Bd @ us[k, 0]
    np.testing.assert_allclose(xs[-1, 0], x_right, rtol=0, atol=ZOH_TOL)
    # (the shifted input sequence ends ~1e-3 away from x_right, 1e6 x ZOH_TOL: a fact about the
    # exact ZOH matrices and the inputs alone, so not asserted)


@pytest.mark.parametrize("integ", list(INTEGRATORS))
@pytest.mark.parametrize("name", list(SYSTEMS))
def test_batch_of_three_equals_three_single_runs_bit_for_bit(name, integ):
    # DOP853: one solve_ivp per member, so no member's adaptive steps depend on another's error
    # (one call over the flattened batch coupled them); RK4: every operation is row-wise
    A, B = SYSTEMS[name]
    f = linear(A, B)
    x0 = np.array([[1.0, 0.0], [0.0, 1.0], [-0.5, 2.0]])
    rng = np.random.default_rng(9)
    us = rng.uniform(-2, 2, (15, 3, 1))
    kw = INTEGRATORS[integ]
    batch = simulate(StateSpacePlant(f, x0, 1, None, H, **kw), us)
    for i in range(3):
        single = simulate(StateSpacePlant(f, x0[i : i + 1], 1, None, H, **kw), us[:, i : i + 1])
        assert np.array_equal(batch[:, i], single[:, 0]), (
            f"member {i}: max |batch - single| = {np.max(np.abs(batch[:, i] - single[:, 0])):.3g}")


@pytest.mark.parametrize("name", list(SYSTEMS))
def test_measure_returns_state_derivative_under_held_input(name):
    A, B = SYSTEMS[name]
    x0 = np.array([[0.3, -1.2], [2.0, 0.5]])
    plant = StateSpacePlant(linear(A, B), x0, 1, None, H)
    m0 = plant.measure(0.0)
    assert np.array_equal(m0["x"], x0)
    np.testing.assert_allclose(m0["xdot"], x0 @ A.T, rtol=0, atol=1e-15)  # u = 0 before any apply
    u = np.array([[1.5], [-0.25]])
    plant.apply(u)
    for k in range(3):
        m = plant.measure(k * H)
        x = m["x"]
        expected = np.stack([A[0, 0] * x[:, 0] + A[0, 1] * x[:, 1] + B[0, 0] * u[:, 0],
                             A[1, 0] * x[:, 0] + A[1, 1] * x[:, 1] + B[1, 0] * u[:, 0]], axis=1)
        np.testing.assert_allclose(m["xdot"], expected, rtol=1e-15, atol=1e-15)
        plant.advance(k * H, None)


def test_measure_of_double_integrator_is_exact():
    A, B = SYSTEMS["double-integrator"]
    plant = StateSpacePlant(linear(A, B), np.array([[0.3, -1.2]]), 1, None, H)
    plant.apply(np.array([[0.7]]))
    assert np.array_equal(plant.measure(0.0)["xdot"], [[-1.2, 0.7]])


def test_measure_returns_a_copy_of_the_state():
    A, B = SYSTEMS["stable-2-state"]
    plant = StateSpacePlant(linear(A, B), np.array([[1.0, 2.0]]), 1, None, H)
    m = plant.measure(0.0)
    m["x"][:] = 99.0
    assert np.array_equal(plant.measure(0.0)["x"], [[1.0, 2.0]])


def test_measure_adds_disturbance_through_E_at_the_given_time():
    A, B = SYSTEMS["stable-2-state"]
    E = np.array([[0.0], [2.0]])
    plant = StateSpacePlant(linear(A, B), np.array([[1.0, -1.0]]), 1, None, H, disturbance_matrix=E)
    plant.apply(np.array([[0.5]]))

    def dist(t):
        return (3.0 * t)[:, None]

    x = np.array([1.0, -1.0])
    for t in (0.0, 0.25, 1.0):
        expected = A @ x + B[:, 0] * 0.5 + E[:, 0] * 3.0 * t
        np.testing.assert_allclose(plant.measure(t, dist)["xdot"][0], expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("integ", list(INTEGRATORS))
def test_disturbance_is_integrated_in_absolute_time(integ):
    # double integrator with d(t) = t entering the velocity: over [t0, t0 + h] with u held,
    # v(t0+h) = v0 + u h + ((t0+h)^2 - t0^2)/2,
    # x(t0+h) = x0 + v0 h + u h^2/2 + ((t0+h)^3 - t0^3)/6 - t0^2 h/2.
    # (RK4 is exact here too: the solution is a cubic in t)
    A, B = SYSTEMS["double-integrator"]
    plant = StateSpacePlant(linear(A, B), np.zeros((1, 2)), 1, None, H, disturbance_matrix=B, **INTEGRATORS[integ])

    def dist(t):
        return np.asarray(t, dtype=float)[:, None]

    x, v = 0.0, 0.0
    for k in range(30):
        u = 0.5 * (-1) ** k
        t0, t1 = k * H, (k + 1) * H
        plant.apply(np.array([[u]]))
        plant.advance(t0, dist)
        x, v = (x + v * H + u * H**2 / 2 + (t1**3 - t0**3) / 6 - t0**2 * H / 2,
                v + u * H + (t1**2 - t0**2) / 2)
        np.testing.assert_allclose(plant.x[0], [x, v], rtol=0, atol=ZOH_TOL)


def test_rk4_evaluates_f_and_the_disturbance_at_every_stage_time_with_the_input_held():
    calls, dist_times = [], []

    def f(t, x, u, params):
        calls.append((t, u.copy()))
        return np.zeros_like(x)

    def dist(t):
        dist_times.append(np.array(t, dtype=float))
        return np.zeros((len(t), 1))

    plant = StateSpacePlant(f, np.zeros((2, 2)), 1, None, H, disturbance_matrix=np.ones((2, 1)),
                            integrator="RK4", substeps=3)
    u = np.array([[0.5], [-2.0]])
    plant.apply(u)
    plant.advance(0.7, dist)
    stages = [0.7 + H * j / 6 for j in (0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6)]
    assert [t for t, _ in calls] == stages and stages[-1] == 0.7 + H
    assert all(np.array_equal(ui, u) for _, ui in calls)
    assert len(dist_times) == 1 and np.array_equal(dist_times[0], [0.7 + H * j / 6 for j in range(7)])


def test_rk4_step_is_classic_runge_kutta():
    # ẋ = x over one period in s steps: x(h) = (1 + z + z²/2 + z³/6 + z⁴/24)^s with z = h/s
    for s in (1, 2, 5):
        plant = StateSpacePlant(lambda t, x, u, p: x.copy(), np.ones((1, 1)), 1, None, 0.3, integrator="RK4",
                                substeps=s)
        plant.advance(0.0, None)
        z = 0.3 / s
        np.testing.assert_allclose(plant.x[0, 0], (1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) ** s, rtol=1e-15)


@pytest.mark.parametrize("integ", list(INTEGRATORS))
def test_a_retired_member_is_held_at_its_initial_state_and_the_others_run_on(integ):
    A, B = SYSTEMS["stable-2-state"]
    x0 = np.array([[1.0, 0.0], [0.0, 1.0], [-0.5, 2.0]])
    plant = StateSpacePlant(linear(A, B), x0, 1, None, H, **INTEGRATORS[integ])
    single = StateSpacePlant(linear(A, B), x0[2:], 1, None, H, **INTEGRATORS[integ])
    plant.retire(np.array([1]))
    for k in range(5):
        plant.advance(k * H, None)
        single.advance(k * H, None)
    assert np.array_equal(plant.x[1], x0[1]) and np.array_equal(plant.x[2], single.x[0])
    assert not np.array_equal(plant.x[0], x0[0])


def test_an_unknown_integrator_or_a_bad_step_count_is_a_config_error():
    A, B = SYSTEMS["stable-2-state"]
    with pytest.raises(ConfigError, match=r"RK4, DOP853.*'Euler'"):
        StateSpacePlant(linear(A, B), np.zeros((1, 2)), 1, None, H, integrator="Euler")
    for bad in (0, 1.5, True):
        with pytest.raises(ConfigError, match="substeps"):
            StateSpacePlant(linear(A, B), np.zeros((1, 2)), 1, None, H, integrator="RK4", substeps=bad)
    assert StateSpacePlant(linear(A, B), np.zeros((1, 2)), 1, None, H, integrator="rk4").integrator == "RK4"
