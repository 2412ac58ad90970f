"""Levant's first-order robust exact differentiator (4.86), sampled: accuracy laws and batching.

Reference scale used throughout. Write e0 = z0 − f(t_k), e1 = z1 − ḟ(t_k). For f̈ ≡ σL
(σ ∈ [−1, 1]) one forward-Euler step of (4.86) maps the errors by

    e0' = e0 + h(−λ1 |e0|^{1/2} sign e0 + e1) − σ L h²/2,   e1' = e1 − h λ2 sign e0 − σ L h,

which neither t, f(0) nor ḟ(0) enter. With x = e0/(L h²), y = e1/(L h), a = λ1/√L, b = λ2/L it
is the parameter-free map x' = x − a|x|^{1/2} sign x + y − σ/2, y' = y − b sign x − σ: h and L
drop out (discrete homogeneity). So after the transient |z1 − ḟ| ≤ C(a, b)·L·h exactly
where C is the steady-state envelope of that map (``_envelope`` computes it from an
ensemble of starts); this is Levant's sampling bound μ1 L h with μ1 made concrete. For a
sine f̈ sweeps σ slowly through [−1, 1] and the envelope is taken over σ (quasi-static).
"""

from __future__ import annotations

import numpy as np
import pytest

from mjsmc.controllers.derivatives import LEVANT_THESIS_GAINS, AccelerationSource
from mjsmc.controllers.observers import LevantDifferentiator
from mjsmc.errors import ConfigError

W = 2 * np.pi            # test sine ω [rad/s] (1 Hz): f = sin ωt, ḟ = ω cos ωt, |f̈| ≤ L = ω²
L_SINE = W**2


def _run(diff: LevantDifferentiator, f: np.ndarray, fdot0=0.0) -> np.ndarray:
    """Feed samples f[k] (k = 0..n, each (N, m)); return the estimates, z[0] from reset."""
    z = np.empty_like(f)
    diff.reset(f[0], fdot0)
    z[0] = diff.estimate
    for k in range(1, f.shape[0]):
        z[k] = diff.update(f[k])
    return z


def _envelope(a: float, b: float, sigmas, steps: int = 6000, burn: int = 1000, seed: int = 0) -> float:
    """max |z1 − ḟ(t_k)|/(L h) in steady state of the normalised Euler map (module docstring),
    over constant f̈ = σL for each σ, from 16 random starts each, with 1e-6 jitter on x
    standing for round-off. The reported estimate after update(f_k) is y_{k+1} + σ."""
    rng = np.random.default_rng(seed)
    sig = np.repeat(np.asarray(sigmas, dtype=float), 16)
    x, y = np.zeros(sig.size), rng.uniform(-3, 3, sig.size)
    env = np.zeros(sig.size)
    for k in range(steps):
        s = np.sign(x)
        x, y = x - a * np.sqrt(np.abs(x)) * s + y - sig / 2 + 1e-6 * rng.uniform(-1, 1, sig.size), y - b * s - sig
        if k >= burn:
            env = np.maximum(env, np.abs(y + sig))
    return float(env.max())


def _envelope_substeps(a: float, b: float, m: int, sigmas, steps: int = 6000, burn: int = 1000,
                       seed: int = 0) -> float:
    """As :func:`_envelope`, for m Euler substeps of δ = h/m per sample with the input
    extrapolated along the last two samples (LevantDifferentiator, m > 1). For f̈ ≡ σL the slope
    (f_k − f_{k−1})/h is ḟ_k − σLh/2. Let x = (z0 − f_k − jδḟ_k)/(L h²) and y = (z1 − ḟ_k)/(L h).
    Substep j sees the error e/(L h²) = x + (j/m)σ/2 and maps
    x ← x + (y − a|e|^{1/2} sign e)/m, y ← y − (b/m) sign e. After the m substeps the reported
    estimate is off ḟ(t_k) by y (in L h). Moving the reference to t_{k+1} gives x ← x − σ/2 and
    y ← y − σ. Again h and L drop out, so |z1 − ḟ| ≤ C_m(a, b) L h after the transient. For m = 1
    this is the map of :func:`_envelope`."""
    rng = np.random.default_rng(seed)
    sig = np.repeat(np.asarray(sigmas, dtype=float), 16)
    x, y = np.zeros(sig.size), rng.uniform(-3, 3, sig.size)
    env = np.zeros(sig.size)
    for k in range(steps):
        x = x + 1e-6 * rng.uniform(-1, 1, sig.size)
        for j in range(m):
            e = x + (j / m) * sig / 2
            s = np.sign(e)
            x, y = x + (y - a * np.sqrt(np.abs(e)) * s) / m, y - b * s / m
        if k >= burn:
            env = np.maximum(env, np.abs(y))
        x, y = x - sig / 2, y - sig
    return float(env.max())


SIGMAS = np.linspace(-1.0, 1.0, 41)
C_STD = _envelope(1.5, 1.1, SIGMAS)   # ≈ 2.7 for Levant's standard gains


def _sine(h: float, T: float, n_members: int = 1) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(int(round(T / h)) + 1) * h
    return t, np.broadcast_to(np.sin(W * t)[:, None, None], (t.size, n_members, 1)).copy()


def _order(hs, errs) -> float:
    """Least-squares slope of log(error) against log(h)."""
    return float(np.polyfit(np.log(hs), np.log(errs), 1)[0])


def test_standard_gains_are_levants_1_5_sqrt_L_and_1_1_L():
    d = LevantDifferentiator.from_lipschitz([4.0, 100.0], 1e-3)
    assert np.allclose(d.lam1, [3.0, 15.0]) and np.allclose(d.lam2, [4.4, 110.0])
    with pytest.raises(ConfigError):
        LevantDifferentiator(1.0, 0.0, 1e-3)
    with pytest.raises(ConfigError):
        LevantDifferentiator(1.0, 1.0, 1e-3, substeps=0)


def test_sine_derivative_error_is_first_order_in_the_sample_period():
    # Transient: reset(f(0) = 0, ḟ guess 0) gives e0 = 0, e1 = −ω. While e1 < 0, e0 cannot leave
    # e0 < 0 (at e0 = 0⁻, ė0 = e1 < 0), so ė1 = λ2 + ω² sin ωt, which lies in [λ2, λ2 + L] for
    # t ≤ π/ω: e1 reaches 0 by ω/λ2 = 1/(1.1 ω) ≈ 0.14 s, and is still ≤ −ω + (λ2 + L)t at
    # t = 0.2/ω (≤ −0.58 ω). What remains is a twist started O(L h) from the origin. The error
    # is measured over the second period [1 s, 2 s], 7 times that bound, covering all of f̈.
    hs = (1e-3, 5e-4, 2.5e-4)
    errs = []
    for h in hs:
        t, f = _sine(h, 2.0)
        z = _run(LevantDifferentiator.from_lipschitz(L_SINE, h), f)[:, 0, 0]
        err = np.abs(z - W * np.cos(W * t))
        k = int(round(0.2 / W / h))
        assert err[k] >= 0.5 * W                       # the transient is real
        errs.append(err[t >= 1.0].max())
    errs = np.array(errs)
    # first order: Levant's |z1 − ḟ| ≤ μ1 L h. The band: error/(L h) wanders inside the map's
    # envelope (about 1.6 to 2.7 over σ), so a single h may be ±25 % off the line; over a
    # factor 4 of h that moves the fitted slope by ≤ log(1.25/0.8)/log 4 ≈ 0.32 around 1. The
    # band [0.7, 1.5] still excludes 0.5 (a √h law, what an input that looks noisy gives).
    assert 0.7 <= _order(hs, errs) <= 1.5
    # and the level: within the quasi-static envelope, 25 % margin for the sweep of σ
    assert np.all(errs <= 1.25 * C_STD * L_SINE * np.array(hs))


def test_polynomial_derivative_is_exact_up_to_the_sampling_error():
    # f = a t² + b t: f̈ = 2a = L exactly (σ = +1). reset(0, 0): e1 = −b, and e0 < 0, so each
    # step adds exactly h(λ2 − L) to e1 (the map with sign e0 = −1): the transient is the ramp
    # e1 = −b + (λ2 − L)t, ending at T = b/(λ2 − L) = 1 s, then the O(L h) twist.
    a, b = 5.0, 1.0
    L = 2 * a
    c = _envelope(1.5, 1.1, [1.0])
    T = b / (1.1 * L - L)
    for h in (1e-3, 5e-4):
        t = np.arange(int(round(3 * T / h)) + 1) * h
        f = (a * t**2 + b * t)[:, None, None]
        z = _run(LevantDifferentiator.from_lipschitz(L, h), f)[:, 0, 0]
        err = z - (2 * a * t + b)
        ramp = t <= 0.8 * T
        assert np.allclose(err[ramp], -b + (1.1 * L - L) * t[ramp], rtol=0, atol=1e-9)
        tail = np.abs(err[t >= 1.5 * T])
        assert tail.max() <= 1.05 * c * L * h          # exact up to C·L·h, C from the map
        assert tail.max() >= 0.3 * c * L * h           # and that is the size, not a loose cap


def test_noise_error_grows_as_the_square_root_of_the_noise_level():
    # Levant: |z1 − ḟ| ≤ μ1 √(ε L) for |noise| ≤ ε. √(εL) = 0.63 at ε = 1e-2 against a sampling
    # error C L h ≈ 0.11 at h = 1e-3, so the noise term dominates. Quadrupling ε should double
    # the error; band [1.3, 3]: the max of a random noise's effect scatters, and the common
    # sampling part pulls the ratio toward 1; a linear differentiator (error ∝ ε/h) would give
    # 4, a noise-blind one 1.
    h, seeds = 1e-3, 4
    eps = np.repeat([1e-2, 4e-2], seeds)                       # 2 levels x 4 seeds, one batch
    t, f = _sine(h, 4.0, eps.size)
    rng = np.random.default_rng(12345)
    f = f + eps[None, :, None] * rng.uniform(-1.0, 1.0, f.shape)
    z = _run(LevantDifferentiator.from_lipschitz(L_SINE, h), f)[:, :, 0]
    err = np.abs(z - W * np.cos(W * t)[:, None])[t >= 1.0].max(axis=0)
    e_small, e_big = err[:seeds].max(), err[seeds:].max()
    assert e_small >= 3 * C_STD * L_SINE * h                   # noise-dominated indeed
    assert 1.3 <= e_big / e_small <= 3.0


@pytest.mark.parametrize("c", [0.5, 0.8])
def test_lambda2_below_the_lipschitz_bound_cannot_track(c):
    # |z1_{k+1} − z1_k| ≤ λ2 h, so z1 changes by at most λ2 T over T while ḟ = ω cos ωt falls by
    # 2ω sin(ωT/2) over the T centred on its zero: the error somewhere in there is at least
    # ω sin(ωT/2) − λ2 T/2, maximal at cos(ωT/2) = λ2/L: ω(√(1 − c²) − c·arccos c) for λ2 = cL.
    h = 5e-4
    t, f = _sine(h, 2.0, 2)
    lam1 = 1.5 * np.sqrt(L_SINE)
    lam2 = np.array([[c], [1.1]]) * L_SINE                       # member 0 too small, 1 standard
    z = _run(LevantDifferentiator(lam1, lam2, h), f)[:, :, 0]
    err = np.abs(z - W * np.cos(W * t)[:, None])[t >= 1.0].max(axis=0)
    bound = W * (np.sqrt(1 - c**2) - c * np.arccos(c))
    assert err[0] >= 0.95 * bound
    assert err[1] <= 1.25 * C_STD * L_SINE * h < 0.2 * bound


@pytest.mark.parametrize("substeps", [1, 4])
def test_batch_of_three_signals_equals_three_single_runs_bit_for_bit(substeps):
    h = 1e-3
    t = np.arange(1001) * h
    rng = np.random.default_rng(7)
    sigs = np.stack([np.stack([np.sin(3 * t), 0.5 * t**2 - t], axis=1),
                     np.stack([np.cos(t) + 0.01 * rng.uniform(-1, 1, t.size), 2 * np.sin(5 * t)], axis=1),
                     np.stack([t**3, np.exp(-t)], axis=1)], axis=1)         # (n+1, 3, 2)
    lam1, lam2 = np.array([6.0, 12.0]), np.array([20.0, 60.0])              # per channel
    fdot0 = np.array([[0.0, -1.0], [0.5, 10.0], [0.0, -1.0]])
    batch = _run(LevantDifferentiator(lam1, lam2, h, substeps), sigs, fdot0)
    for i in range(3):
        single = _run(LevantDifferentiator(lam1, lam2, h, substeps), sigs[:, i:i + 1], fdot0[i:i + 1])
        assert np.array_equal(batch[:, i:i + 1], single)
    assert not np.array_equal(batch[:, 0], batch[:, 1])


def test_thesis_vtol_gains_converge_on_a_signal_with_second_derivative_below_150():
    # (4.138): λ1 = 100, λ2 = 200; f = 1.5 sin 10t has |f̈| ≤ L = 150 < λ2, and
    # λ1² = 1e4 ≥ 4L(λ2 + L)/(λ2 − L) = 4200 (Levant 1998's sufficient condition).
    # Settling bound (continuous time): a half-turn from e0 = 0, |e1| = E lasts at most
    # E/(λ2 − L) (|e1| falls at ≥ λ2 − L) plus 2√e0max/λ1 (ė0 ≤ −λ1√e0 once e1 has turned),
    # with e0max ≤ E²/(2(λ2 − L)); it ends with |e1| ≤ qE, q = √2(λ2 + L)/(λ1√(λ2 − L)) = 0.70.
    # Summing the geometric series from E0 = |ḟ(0)| = 15: T ≤ E0·d/(1 − q) ≈ 1.1 s.
    lam1, lam2, L, A, w = *LEVANT_THESIS_GAINS, 150.0, 1.5, 10.0
    assert lam1**2 >= 4 * L * (lam2 + L) / (lam2 - L)
    q = np.sqrt(2) * (lam2 + L) / (lam1 * np.sqrt(lam2 - L))
    d = 1 / (lam2 - L) + np.sqrt(2) / (lam1 * np.sqrt(lam2 - L))
    T = A * w * d / (1 - q)
    assert q < 1 and T < 1.2
    h = 1e-4                                   # the VTOL study's RK4 step, 0.1 ms (section 4.5)
    t = np.arange(int(round((T + 2 * np.pi / w) / h)) + 1) * h
    z = _run(LevantDifferentiator(lam1, lam2, h), (A * np.sin(w * t))[:, None, None])[:, 0, 0]
    err = np.abs(z - A * w * np.cos(w * t))
    assert err[int(round(0.02 / h))] >= A * w - (lam2 + L) * 0.02     # not yet converged
    c = _envelope(lam1 / np.sqrt(L), lam2 / L, SIGMAS)                # ≈ 17: large λ1/√L
    assert err[t >= T].max() <= 1.25 * c * L * h                      # ≈ 0.25 rad/s of 15


@pytest.mark.slow
def test_substeps_with_extrapolated_input_stay_first_order_and_gain_accuracy():
    # Substeps integrate (4.86) with the input extrapolated linearly from the last two samples,
    # off f by ≤ L h² over the period: a perturbation of size ε = L h² whose effect √(ε L) = L h
    # is again first order. Fewer Euler kicks of λ2 h make the constant smaller. The constant
    # is derived from the substep map (_envelope_substeps): C_8 ≈ 0.40 against C_1 = C_STD ≈ 2.7.
    # So the expected ratio e8/e1 is about C_8/C_1 ≈ 0.15. It is not asserted as a ratio, because
    # e1's lower side (1.6 to 2.7 over σ, first test) is not derived. Instead, e8 must lie within
    # its own derived level, with the same 25 % allowance for the sweep of σ as the first test,
    # and below e1: the "gain accuracy" of the test's name, an ordering.
    c8 = _envelope_substeps(1.5, 1.1, 8, SIGMAS)
    hs = (1e-3, 5e-4)
    e1, e8 = [], []
    for h in hs:
        t, f = _sine(h, 2.0)
        for m, out in ((1, e1), (8, e8)):
            z = _run(LevantDifferentiator.from_lipschitz(L_SINE, h, substeps=m), f)[:, 0, 0]
            out.append(np.abs(z - W * np.cos(W * t))[t >= 1.0].max())
    assert 0.7 <= _order(hs, e8) <= 1.5
    assert np.all(np.array(e8) <= 1.25 * c8 * L_SINE * np.array(hs))
    assert np.all(np.array(e8) < np.array(e1))


class _ConstAccelNominal:
    """Stand-in nominal model: forward_accel returns a fixed guess."""

    def __init__(self, value: float) -> None:
        self.value = value

    def forward_accel(self, q, qdot, tau):
        return np.full_like(qdot, self.value)


def test_levant_acceleration_source_differentiates_the_measured_velocity():
    # q̇ = (sin ωt, 0.5 cos ωt) per joint, a batch of 2 arms; q̈ = ω(cos ωt, −0.5 sin ωt).
    # |q⃛| ≤ ω² ≈ 39 < λ2 = 200, so the thesis gains converge; first tick is the nominal guess.
    h = 1e-3
    src = AccelerationSource("levant", _ConstAccelNominal(0.25), h)
    src.reset()
    t = np.arange(2001) * h
    out = []
    for tk in t:
        qdot = np.array([[np.sin(W * tk), 0.5 * np.cos(W * tk)]] * 2)
        out.append(src({"q": np.zeros((2, 2)), "qdot": qdot}, np.zeros((2, 2))))
    out = np.array(out)
    assert np.array_equal(out[0], np.full((2, 2), 0.25))
    true = W * np.stack([np.cos(W * t), -0.5 * np.sin(W * t)], axis=1)
    c = _envelope(100.0 / W, 200.0 / L_SINE, SIGMAS)
    assert np.abs(out[t >= 1.0] - true[t >= 1.0, None, :]).max() <= 1.25 * c * L_SINE * h
    with pytest.raises(ConfigError):
        AccelerationSource("levant", _ConstAccelNominal(0.0), h, levant_gains=(100.0, -1.0))
