"""The triple integrator with a bounded matched perturbation, thesis sections 5.3, 3.4.1, 6.2.5.

One plant, three printings (Defoort et al. [62]): ẋ1 = x2, ẋ2 = x3, ẋ3 = u + p(x), y = x1,
p(x) = a sin(ω x1):

(5.21)  p(x) = 7 sin(10 x1),  x(0) = [1, 0, −1]ᵀ  (section 5.3)
(3.26)  p(x) = sin(10 x1),    x(0) = [1, 0, −1]ᵀ; simulated with ODE5, fixed step 0.005 s (section 3.4)
(6.43)  p(x) = sin(10 x1),    x(0) = [1, 0, −1]ᵀ; "discussed earlier in Section 5.3 ... reconsidered"

(6.43) says it reconsiders the system of section 5.3, yet prints p(x) = sin(10 x1), not
7 sin(10 x1) as (5.21) does; (3.26) prints the same sin(10 x1). Each scenario uses the amplitude
printed at its own equation (:data:`PARAMS_521`, :data:`PARAMS_326`, :data:`PARAMS_643`).
ω = 10 multiplies x1 (rad per unit of x1); t [s]; no units are printed. The controllers' nominal
model is the pure chain ẋ = A x + B u (p unknown to them). See docs/chapter6-plants.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjsmc.plants.linear import validate_finite

A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
B = np.array([[0.0], [0.0], [1.0]])
C = np.array([[1.0, 0.0, 0.0]])
X0 = (1.0, 0.0, -1.0)        # x(0) of (5.21), (3.26) and (6.43)
STEP_326 = 0.005             # fixed solver step of section 3.4 [s]


@dataclass(frozen=True)
class ChainParams:
    """p(x) = a sin(ω x1): a the perturbation amplitude, ω its spatial frequency. Fields may be
    (N,) arrays, one value per batch member."""

    a: float = 1.0
    omega: float = 10.0

    def validate(self, prefix: str = "plant") -> ChainParams:
        return validate_finite(self, prefix)


PARAMS_521 = ChainParams(7.0, 10.0)   # (5.21): p(x) = 7 sin(10 x1)
PARAMS_326 = ChainParams(1.0, 10.0)   # (3.26): p(x) = sin(10 x1)
PARAMS_643 = ChainParams(1.0, 10.0)   # (6.43): p(x) = sin(10 x1)


def perturbation(x: np.ndarray, params: ChainParams) -> np.ndarray:
    """p(x) = a sin(ω x1), (N,)."""
    x = np.asarray(x, dtype=float)
    return np.reshape(np.asarray(params.a, dtype=float), (-1,)) * np.sin(
        np.reshape(np.asarray(params.omega, dtype=float), (-1,)) * x[:, 0])


def dynamics(t: float, x: np.ndarray, u: np.ndarray, params: ChainParams = PARAMS_326) -> np.ndarray:
    """ẋ of (5.21) / (3.26) / (6.43) for a batch: x (N, 3), u (N, 1) -> (N, 3)."""
    x = np.asarray(x, dtype=float)
    xdot = np.empty_like(x)                 # called at every solver stage: no temporaries beyond need
    xdot[:, 0] = x[:, 1]
    xdot[:, 1] = x[:, 2]
    xdot[:, 2] = np.asarray(u, dtype=float)[:, 0] + params.a * np.sin(params.omega * x[:, 0])
    return xdot


def output(x: np.ndarray) -> np.ndarray:
    """y = x1, (N, 1)."""
    return np.asarray(x, dtype=float)[:, :1].copy()
