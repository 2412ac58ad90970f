"""Linear extended state observer (section 4.5.1, eqs. 4.132-4.137, 4.142): gains, accuracy laws
and batching.

The test plant is the double integrator of (4.133) with n = 2, ẍ = f(t) + b0 u, y = x, u held
over each period (a digital loop) and f = A sin ωt (or A for ω = 0). Its samples are exact:
the plant is augmented with the oscillator ṡ = ω c, ċ = −ω s (f = A s) and discretised by
zero-order hold, which is exact for a held u. b0 = 57.78 is the VTOL's (4.139)-(4.140).

Reference law (derived in the ``LinearESO`` docstring). The continuous error ε = X − Z obeys
ε̇ = (A − LC) ε + E ḟ with u cancelling, so in steady state a sinusoidal f leaves errors of
amplitude A |H_i(jω)|, H_i(s) = s (s^{i−1} + δ1 s^{i−2} + … + δ_{i−1}) / (s + ω0)^{n+1}.
The sampled observer is exactly the continuous one driven by the staircase of y; the
staircase is within h·sup|ẏ| of y, so the sampled estimates are within
ALLOW_i = ‖g_i‖₁ · h · sup|ẏ| of the continuous ones, g_i(t) = [e^{(A − LC)t} L]_i the
impulse response from y to z_i (``_l1_norms``). Hence the measured steady amplitude must be
A|H_i(jω)| within 10 % + ALLOW_i.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import cont2discrete, impulse

from mjsmc.controllers.observers import LinearESO
from mjsmc.errors import ConfigError

B0 = 57.78                      # VTOL input gain, (4.140) [rad/s² per V]
OMEGA0_THESIS = 6.5             # (4.142)


def _plant(A: float, w: float, h: float):
    """Exact ZOH map of [x, ẋ, s, c]: ẍ = A s + b0 u, ṡ = ω c, ċ = −ω s."""
    Ac = np.array([[0, 1, 0, 0], [0, 0, A, 0], [0, 0, 0, w], [0, 0, -w, 0]], dtype=float)
    Bc = np.array([[0], [B0], [0], [0]], dtype=float)
    Phi, Gam, *_ = cont2discrete((Ac, Bc, np.eye(4), np.zeros((4, 1))), h, method="zoh")
    return Phi, Gam[:, 0]


def _run(leso: LinearESO, A, w, h, T, x0, u_of, z0=None):
    """Close the sampled loop for T seconds; members are rows of x0 (N, 4).

    u_of(t_k, state_k) gives u_k (N,). Returns t (K,), true X = [x, ẋ, f] (K, N, 3) and the
    estimates Z (K, N, 3), both at t_k (Z[k] = ``estimate`` after k updates).
    """
    Phi, Gam = _plant(A, w, h)
    K = round(T / h) + 1
    t = np.arange(K) * h
    w_ = np.array(x0, dtype=float)
    X = np.empty((K, w_.shape[0], 3))
    Z = np.empty_like(X)
    leso.reset(w_[:, 0], z0)
    for k in range(K):
        X[k] = np.column_stack([w_[:, 0], w_[:, 1], A * w_[:, 2]])
        Z[k] = leso.estimate
        u = u_of(t[k], w_)
        leso.update(w_[:, 0], u)
        w_ = w_ @ Phi.T + u[:, None] * Gam[None, :]
    return t, X, Z


def _H(leso: LinearESO, w: float) -> np.ndarray:
    """|H_i(jω)|, the closed-form error transfer functions from f (module docstring)."""
    s, d = 1j * w, leso.L
    p = (s + leso.omega0) ** (leso.n + 1)
    num = [s * np.polyval(np.r_[1.0, d[:i]], s) for i in range(leso.n + 1)]
    return np.abs(np.array(num) / p)


def _l1_norms(leso: LinearESO) -> np.ndarray:
    """‖g_i‖₁ of the impulse responses y → z_i of the continuous observer."""
    T = np.linspace(0.0, 40.0 / leso.omega0, 40001)
    k = leso.n + 1
    _, g = impulse((leso.A_obs, leso.L[:, None], np.eye(k), np.zeros((k, 1))), T=T)
    return np.trapezoid(np.abs(g), T, axis=0)


def _u_known(t, state):
    """A known, held input: 0.01 cos(1.3 t) V, the same for every member."""
    return np.full(state.shape[0], 0.01 * np.cos(1.3 * t))


@pytest.mark.parametrize("n", [1, 2, 3, 5])
@pytest.mark.parametrize("omega0", [0.5, 6.5, 30.0])
def test_gains_are_the_binomial_expansion_of_the_bandwidth_polynomial(n, omega0):
    leso = LinearESO(n, omega0, B0, 1e-3)
    target = np.poly(np.full(n + 1, -omega0))[1:]                  # (s + ω0)^{n+1}
    assert np.allclose(leso.L, target, rtol=1e-12, atol=0)
    # and (4.137) is the observer whose characteristic polynomial that is
    assert np.allclose(np.poly(leso.A_obs)[1:], target, rtol=1e-9, atol=0)


def test_gains_for_omega0_6_5_equal_the_printed_L_of_4_142():
    # (4.142): L = [19.5 126.75 274.625]ᵀ for ω0 = 6.5, n = 2 (3ω0, 3ω0², ω0³): exact in binary.
    assert np.array_equal(LinearESO(2, OMEGA0_THESIS, B0, 1e-4).L, [19.5, 126.75, 274.625])


def test_closed_form_error_transfer_functions_equal_the_state_space_ones():
    # ε̇ = (A − LC) ε + E ḟ gives ε(jω) = (jωI − A + LC)⁻¹ E jω F(jω); the closed form is H_i.
    leso = LinearESO(3, 5.0, B0, 1e-3)
    E = np.eye(4)[:, 3]
    for w in (0.3, 2.0, 20.0):
        ss = np.linalg.solve(1j * w * np.eye(4) - leso.A_obs, E * 1j * w)
        assert np.allclose(np.abs(ss), _H(leso, w), rtol=1e-10)


@pytest.mark.slow
def test_sinusoidal_disturbance_steady_error_is_the_observer_frequency_response():
    # Thesis bandwidth ω0 = 6.5, f = sin 2t, known input 0.01 cos 1.3t, step 0.1 ms (section
    # 4.5's RK4 step). ẋ(0) = −A/ω makes x a pure sinusoid plus the u part (no drift). The
    # observer starts at [y0, 0, 0]: ε(0) = [0, −0.5, 0]; it decays like (ω0 t)² e^{−ω0 t}, below
    # 1e-8 by t = 4 s. The steady window is one period of f after that.
    A, w, h = 1.0, 2.0, 1e-4
    leso = LinearESO(2, OMEGA0_THESIS, B0, h)
    t, X, Z = _run(leso, A, w, h, 4.0 + 2 * np.pi / w, [[0.0, -A / w, 0.0, 1.0]], _u_known)
    err = np.abs(Z - X)[:, 0, :]
    assert err[0, 1] == pytest.approx(A / w)                      # starts wrong in ẋ
    steady = err[t >= 4.0].max(axis=0)
    pred = A * _H(leso, w)                                          # ≈ [0.0064, 0.125, 0.82]
    allow = _l1_norms(leso) * h * np.abs(X[:, 0, 1]).max()           # ≈ [1.3e-4, 1e-3, 2.4e-3]
    assert np.all(np.abs(steady - pred) <= 0.1 * pred + allow)
    assert np.all(allow <= 0.05 * pred)                             # the allowance is small
    # So z1 tracks x to 0.7 % of |x| (A|H_1| = 0.0064 against max|x| ≈ 0.9: not asserted again,
    # the line above fixes it); z3 lags f by |H_3| = 0.82 A, because ω/ω0 = 0.31 is not small
    # (H_3 ≈ 3ω/ω0 for ω ≪ ω0): the LESO's disturbance estimate is only good well below its
    # bandwidth.


def test_constant_disturbance_is_estimated_with_zero_steady_error():
    # f ≡ A (ω = 0): H_i(0) = 0 for every i. A known PD input on the sampled plant state,
    # u = −(k_p x + k_d ẋ)/b0 (closed-loop poles −2, −2 in continuous time), brings the plant
    # to rest at x = A/k_p, where y and u are constant: the ZOH map has the continuous
    # observer's fixed point z = [y, 0, −b0 u] = [x, 0, f] exactly, so nothing is left.
    A, h, kp, kd = 0.3, 1e-3, 4.0, 4.0
    leso = LinearESO(2, OMEGA0_THESIS, B0, h)
    _, X, Z = _run(leso, A, 0.0, h, 20.0, [[0.1, 0.0, 1.0, 0.0]],
                   lambda t, s: -(kp * s[:, 0] + kd * s[:, 1]) / B0)
    err = np.abs(Z - X)[:, 0, :]
    assert err[0, 2] == pytest.approx(A)                            # f unknown at the start
    assert np.all(err[-1] <= 1e-9)                                  # err[-1, 2] is |ẑf − A|


def test_higher_bandwidth_converges_faster():
    # Plant at rest (f = 0, u = 0: y constant, so no hold error at all) and an initial error
    # in z1 only: ε1(t; ω0) = φ(ω0 t) ε1(0) exactly, φ fixed by (s + 1)³. So the settling time
    # (last time |ε1| > 1e-3 |ε1(0)|) scales as 1/ω0: decreasing, with t_s·ω0 constant up to
    # the sample grid (h ω0 ≤ 0.016).
    h, ts = 1e-3, []
    omegas = (4.0, 8.0, 16.0)
    for omega0 in omegas:
        leso = LinearESO(2, omega0, B0, h)
        t, X, Z = _run(leso, 0.0, 0.0, h, 4.0, [[0.0, 0.0, 0.0, 0.0]],
                       lambda t, s: np.zeros(s.shape[0]), z0=[0.1, 0.0, 0.0])
        e1 = np.abs(Z - X)[:, 0, 0]
        ts.append(t[np.nonzero(e1 > 1e-4)[0][-1]])
    ts = np.array(ts)
    assert np.all(np.diff(ts) < 0)
    assert np.allclose(ts * np.array(omegas), ts[0] * omegas[0], rtol=0.02)


@pytest.mark.slow
def test_higher_bandwidth_leaves_smaller_sinusoidal_errors():
    # Same signals as the frequency-response test at three bandwidths, h = 0.5 ms: each steady
    # amplitude is A|H_i(jω)| within 10 % + ALLOW_i, and they fall with ω0 (H_{n+1} ~ 3ω/ω0,
    # H_1 ~ ω/ω0³ for ω ≪ ω0).
    A, w, h = 1.0, 2.0, 5e-4
    meas = []
    for omega0 in (4.0, 8.0, 16.0):
        leso = LinearESO(2, omega0, B0, h)
        t0 = 24.0 / omega0                                         # (ω0 t)² e^{−ω0 t} < 2e-8
        t, X, Z = _run(leso, A, w, h, t0 + 2 * np.pi / w, [[0.0, -A / w, 0.0, 1.0]], _u_known)
        steady = np.abs(Z - X)[t >= t0, 0, :].max(axis=0)
        pred = A * _H(leso, w)
        allow = _l1_norms(leso) * h * np.abs(X[:, 0, 1]).max()
        assert np.all(np.abs(steady - pred) <= 0.1 * pred + allow)
        meas.append(steady)
    meas = np.array(meas)
    assert np.all(np.diff(meas, axis=0) < 0)


@pytest.mark.parametrize("substeps", [1, 4])
def test_batch_of_three_equals_three_single_runs_bit_for_bit(substeps):
    h, K = 1e-3, 1500
    t = np.arange(K) * h
    rng = np.random.default_rng(3)
    y = np.stack([np.sin(3 * t), 0.5 * t**2 - t + 0.01 * rng.uniform(-1, 1, K), np.exp(-t)], axis=1)
    u = np.stack([np.cos(t), np.zeros(K), 0.1 * np.sign(np.sin(7 * t))], axis=1)
    z0 = np.array([[0.0, 1.0, 0.0], [0.2, -1.0, 3.0], [1.0, 0.0, -0.5]])

    def run(cols):
        leso = LinearESO(2, OMEGA0_THESIS, B0, h, substeps)
        leso.reset(y[0, cols], z0[cols])
        return np.stack([leso.update(y[k, cols], u[k, cols]) for k in range(K)])

    batch = run(slice(0, 3))
    for i in range(3):
        assert np.array_equal(batch[:, i:i + 1], run(slice(i, i + 1)))
    assert not np.array_equal(batch[:, 0], batch[:, 1])


def test_exact_discretisation_is_stable_for_any_period_and_substeps_change_only_round_off():
    # Φ = e^{(A − LC)h}: all eigenvalues e^{−ω0 h}, even for ω0 h = 50 where forward Euler
    # (eigenvalues 1 − ω0 h) would diverge.
    for omega0, h in ((6.5, 1e-4), (50.0, 1.0)):
        leso = LinearESO(2, omega0, B0, h)
        assert np.max(np.abs(np.linalg.eigvals(leso.Phi))) <= np.exp(-omega0 * h) * 1.01 + 1e-12
    a, b = LinearESO(2, OMEGA0_THESIS, B0, 1e-2), LinearESO(2, OMEGA0_THESIS, B0, 1e-2, substeps=8)
    assert np.allclose(a.Phi, b.Phi, rtol=0, atol=1e-12) and np.allclose(a.Gamma, b.Gamma, rtol=0, atol=1e-12)


@pytest.mark.parametrize(("key", "value"), [
    ("omega0", 0.0), ("omega0", -6.5), ("omega0", np.nan), ("omega0", np.inf), ("omega0", [6.5]),
    ("n", 0), ("n", -1), ("n", 2.0), ("n", True),
    ("h", 0.0), ("h", -1e-3), ("h", np.inf), ("h", np.nan),
    ("b0", 0.0), ("b0", np.nan), ("substeps", 0),
])
def test_bad_configuration_raises_config_error(key, value):
    args = {"n": 2, "omega0": OMEGA0_THESIS, "b0": B0, "h": 1e-3, key: value}
    with pytest.raises(ConfigError):
        LinearESO(**args)


def test_update_before_reset_and_wrong_batch_size_are_rejected():
    leso = LinearESO(2, OMEGA0_THESIS, B0, 1e-3)
    with pytest.raises(RuntimeError):
        leso.update([0.0], [0.0])
    leso.reset(np.zeros(3))
    assert leso.estimate.shape == (3, 3)
    with pytest.raises(ValueError):
        leso.update(np.zeros(2), 0.0)
