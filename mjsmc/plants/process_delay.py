"""Second-order process with a 0.5 s time delay, thesis section 6.2.3.1 (eqs. 6.29-6.32).

The thesis calls it a "second order process with time delay"; after the delay is replaced by a
rational approximation it is a third-order plant.  Everything below is as printed unless noted.

(6.29)  G(s) = 0.05 e^{-0.5 s} / ((1 + 0.1 s)(1 + s))          time in s, delay θ = 0.5 s
(6.30)  G(s) ≈ 0.05 / ((1 + 0.5 s)(1 + 0.1 s)(1 + s))
(6.31)  A = [[0, 1, 0], [0, 0, 1], [-20, -32, -13]],  B = [0, 0, 1]ᵀ,  C1 = [1, 0, 0]
(6.3)   ẋ = A x + B (u + f_m(x, t)),  y1 = C1 x,  with  f_m(x, t) = 0.5 sin(10 t)  (6.31 text)
(6.2)   Brunovsky form ẋ_i = x_{i+1}, ẋ_n = Σ a_ni x_i + B_n(u + f_m): :func:`realisation` builds it
(6.32)  a11 = [[0, 1], [0, 0]], a12 = [0, 1]ᵀ, a21 = [-20, -32], a22 = -13, B2 = 1: the blocks of
        :data:`A`, not stored here (controllers.nonlinear_surface.design slices a11, a12)

Where: (6.29) :func:`transfer_function_629`; (6.30) :func:`transfer_function_630` with
:func:`pade_delay`; (6.31) :data:`A`, :data:`B`, :data:`C` (= :data:`A_PRINTED` …), f_m
:func:`matched_uncertainty`; (6.3) :func:`dynamics`, :func:`output`.

**The "Padé approximation" of (6.30)** is e^{-θs} ≈ 1/(1 + θs): the [0/1] Padé approximant of
e^{-θs} (numerator order 0, denominator order 1), not the more common [1/1] approximant
(1 − θs/2)/(1 + θs/2).  :func:`pade_delay` builds it with ``scipy.interpolate.pade`` from the
Taylor series of e^{-θs}, and :func:`transfer_function_630` multiplies it into (6.29).

**(6.31) realises (6.30) exactly**: (1+0.5s)(1+0.1s)(1+s) = 0.05 s³ + 0.65 s² + 1.6 s + 1, so
(6.30) = 1/(s³ + 13 s² + 32 s + 20); the phase-variable (controllable canonical) form of that is
the printed A, B, C1, including the DC gain 1/20 = 0.05.  :data:`A`, :data:`B`, :data:`C` are the
matrices derived by :func:`realisation`; they equal :data:`A_PRINTED`, :data:`B_PRINTED`,
:data:`C_PRINTED` entry for entry (no misprint found).

Units: t [s], f_m in units of u, ω = 10 rad/s.  The output is called "angular position" in the
text (section 6.2.3.2); no unit and no initial state are printed (the reference is r = 1, 6.36).
See docs/chapter6-plants.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import pade

from mjsmc.plants.linear import (
    SinusoidParams,
    matched_linear,
    sinusoid_in_time,
)
from mjsmc.rowops import rows_times
from mjsmc.plants.validation import check_value

GAIN = 0.05                 # (6.29) numerator
DELAY = 0.5                 # (6.29) θ [s]
TIME_CONSTANTS = (0.1, 1.0)  # (6.29) lags [s]

A_PRINTED = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-20.0, -32.0, -13.0]])  # (6.31)
B_PRINTED = np.array([[0.0], [0.0], [1.0]])                                       # (6.31)
C_PRINTED = np.array([[1.0, 0.0, 0.0]])                                           # (6.31) C1


def pade_delay(theta: float = DELAY, num_order: int = 0, den_order: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """[num_order/den_order] Padé approximant of e^{-θ s}: (num, den), coefficients in
    descending powers of s.  The thesis's (6.30) uses the default [0/1] (= 1/(1 + θ s))."""
    check_value("theta", theta, "positive")
    n = num_order + den_order + 1
    taylor = [(-theta) ** k / math.factorial(k) for k in range(n)]
    p, q = pade(taylor, den_order, num_order)
    return np.asarray(p.coeffs, dtype=float), np.asarray(q.coeffs, dtype=float)


def transfer_function_629() -> tuple[np.ndarray, np.ndarray, float]:
    """(6.29) without the delay factor: (num, den, θ), G(s) = num/den · e^{-θ s}."""
    den = np.array([1.0])
    for T in TIME_CONSTANTS:
        den = np.polymul(den, [T, 1.0])
    return np.array([GAIN]), den, DELAY


def transfer_function_630(num_order: int = 0, den_order: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(6.30): (6.29) with e^{-θs} replaced by its Padé approximant (default [0/1], as printed)."""
    num, den, theta = transfer_function_629()
    pn, pd = pade_delay(theta, num_order, den_order)
    return np.polymul(num, pn), np.polymul(den, pd)


def realisation(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Phase-variable (controllable canonical) form of num/den, the form (6.2)-(6.3) assumes:
    ẋ_i = x_{i+1}, ẋ_n = −Σ a_{i} x_{i+1} + u, y = Σ b_i x_{i+1} (num, den descending, deg num < deg den)."""
    num = np.atleast_1d(np.asarray(num, dtype=float))
    den = np.atleast_1d(np.asarray(den, dtype=float))
    n = den.size - 1
    if n < 1 or num.size > n:
        raise ValueError(f"realisation needs a strictly proper transfer function, got deg num {num.size - 1}, deg den {n}")
    a = den / den[0]
    b = np.concatenate([np.zeros(n - num.size), num / den[0]])
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1, :] = -a[:0:-1]          # [-a_n, ..., -a_1] (ascending powers)
    B = np.zeros((n, 1))
    B[-1, 0] = 1.0
    C = b[::-1].reshape(1, n)     # ascending powers
    return A, B, C


A, B, C = realisation(*transfer_function_630())   # derived; equals the printed (6.31)


@dataclass(frozen=True)
class ProcessDelayParams(SinusoidParams):
    """f_m(x, t) = amplitude · sin(omega · t) (6.31 text: 0.5 sin(10 t)).  Fields may be (N,)
    arrays, one value per batch member."""

    amplitude: float = 0.5
    omega: float = 10.0


def matched_uncertainty(t: float, x: np.ndarray, params: ProcessDelayParams) -> np.ndarray:
    """f_m(x, t) of (6.31), (N, 1)."""
    return sinusoid_in_time(t, np.asarray(x).shape[0], params.amplitude, params.omega)


def dynamics(t: float, x: np.ndarray, u: np.ndarray, params: ProcessDelayParams = ProcessDelayParams()) -> np.ndarray:
    """ẋ = A x + B (u + f_m) of (6.3)/(6.31) for a batch: x (N, 3), u (N, 1) -> (N, 3)."""
    return matched_linear(A, B, x, u, matched_uncertainty(t, x, params))


def output(x: np.ndarray) -> np.ndarray:
    """y1 = C1 x of (6.31), (N, 1)."""
    return rows_times(np.asarray(x, dtype=float), C)
