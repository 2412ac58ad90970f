"""Reference trajectories and external disturbances as explicit functions of time.

A reference returns its value and derivatives stacked as an array of shape ``(order + 1, n)``:
row ``i`` is the ``i``-th time derivative. Controllers need up to the third derivative
(the ATSM's u̇0 (5.38) contains d/dt q̈_d), so references are analytic, never differentiated
numerically. A disturbance returns a generalised force of shape ``(n,)`` at time ``t``.

Equations (one per line)
------------------------
(4.89)  d(t) = 0.2 for 20 s ≤ t ≤ 25 s, else 0: :class:`PulseInput` (value, start, stop)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ExpSumReference:
    """q_d,i(t) = a_i + sum_j b_ij exp(-λ_j t), with analytic derivatives (section 5.4.2).

    Parameters
    ----------
    offset : (n,) constant part a_i [rad]
    coeffs : (n, J) coefficients b_ij [rad]
    rates : (J,) decay rates λ_j [1/s]
    """

    offset: tuple[float, ...]
    coeffs: tuple[tuple[float, ...], ...]
    rates: tuple[float, ...]

    def __call__(self, t: float, order: int = 3) -> np.ndarray:
        return self.at(np.array([t], dtype=float), order)[0]

    def at(self, times: np.ndarray, order: int = 3) -> np.ndarray:
        """The reference at every time of ``times`` (K,): shape (K, order + 1, n)."""
        a = np.asarray(self.offset, dtype=float)
        b = np.asarray(self.coeffs, dtype=float)
        lam = np.asarray(self.rates, dtype=float)
        ex = np.exp(-lam * np.asarray(times, dtype=float)[:, None])           # (K, J)
        out = np.zeros((ex.shape[0], order + 1, a.size))
        for i in range(order + 1):
            term = (-lam) ** i * ex
            for j in range(lam.size):                  # elementwise, in order: the same bits at any K
                out[:, i] += term[:, j, None] * b[:, j]
        out[:, 0] += a
        return out


@dataclass(frozen=True)
class ConstantReference:
    """A constant set point x_d (all derivatives zero); used for stabilisation problems."""

    value: tuple[float, ...]

    def __call__(self, t: float, order: int = 3) -> np.ndarray:
        return self.at(np.array([t], dtype=float), order)[0]

    def at(self, times: np.ndarray, order: int = 3) -> np.ndarray:
        """The reference at every time of ``times`` (K,): shape (K, order + 1, n)."""
        out = np.zeros((len(times), order + 1, len(self.value)))
        out[:, 0] = self.value
        return out


@dataclass(frozen=True)
class SinusoidDisturbance:
    """d_i(t) = scale * sum_j A_ij sin(ω_ij t + φ_ij)  [N·m per joint for the arm].

    The thesis's τ_d1 = 2 sin t + 0.5 sin 200πt, τ_d2 = cos 2t + 0.5 sin 200πt (section 5.4.2)
    is three terms per joint with cos written as a phase of π/2.
    """

    amplitude: tuple[tuple[float, ...], ...]
    omega: tuple[tuple[float, ...], ...]
    phase: tuple[tuple[float, ...], ...]
    scale: float = 1.0

    def __call__(self, t: float | np.ndarray) -> np.ndarray:
        """Disturbance at time(s) t: shape (n,) for scalar t, (len(t), n) for an array."""
        a = np.asarray(self.amplitude, dtype=float)
        w = np.asarray(self.omega, dtype=float)
        p = np.asarray(self.phase, dtype=float)
        tt = np.asarray(t, dtype=float)[..., None, None]
        return self.scale * np.sum(a * np.sin(w * tt + p), axis=-1)


@dataclass(frozen=True)
class PeriodicReference:
    """Per-channel step, sine or square references (section 4.3.11).

    ``kind`` per channel: ``step`` (offset + amplitude for t >= 0), ``sine``
    (offset + A sin(2πf t + φ)) or ``square`` (offset + A sign(sin(2πf t + φ)), +A at the
    switching instants' right limits); amplitude [rad], frequency [Hz], phase [rad]. Derivatives
    are analytic for the sine and zero elsewhere (a square wave's jumps are not differentiated).
    """

    kind: tuple[str, ...]
    amplitude: tuple[float, ...]
    frequency: float
    phase: tuple[float, ...]
    offset: tuple[float, ...]

    def __call__(self, t: float, order: int = 3) -> np.ndarray:
        return self.at(np.array([t], dtype=float), order)[0]

    def at(self, times: np.ndarray, order: int = 3) -> np.ndarray:
        """The reference at every time of ``times`` (K,): shape (K, order + 1, n)."""
        t = np.asarray(times, dtype=float)
        out = np.zeros((t.size, order + 1, len(self.kind)))
        w = 2 * np.pi * self.frequency
        for i, kind in enumerate(self.kind):
            a, ph = self.amplitude[i], self.phase[i]
            if kind == "step":
                out[:, 0, i] = a
            elif kind == "sine":
                for d in range(order + 1):
                    out[:, d, i] = a * w**d * np.sin(w * t + ph + d * np.pi / 2)
            else:
                out[:, 0, i] = np.where(np.sin(w * t + ph) >= 0, a, -a)
            out[:, 0, i] += self.offset[i]
        return out


@dataclass(frozen=True)
class PulseInput:
    """An actuator-side disturbance: ``value`` (per input) for start <= t <= stop, else 0 (4.89)."""

    value: tuple[float, ...]
    start: float
    stop: float

    def __call__(self, t: float) -> np.ndarray:
        return np.asarray(self.value, dtype=float) * (self.start <= t <= self.stop)
