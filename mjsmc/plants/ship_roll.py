"""Ship roll model, thesis section 6.2.4 (eqs. 6.38-6.39), taken by the thesis from Fulwani et al. [6].

(6.38)  A = [[0, 1, 0], [0, 0, 1], [-2, -2.7, -1.7]],  B = [0, 0, 1]ᵀ
(6.39)  C1 = [1, 0, 0]
(6.3)   ẋ = A x + B (u + f_m(x, t)),  y1 = C1 x,  f_m(x, t) = sin(10 t)   (text after 6.39)
        x(0) = [0.1, 0, 0]ᵀ   (section 6.2.4, citing [6])

Where: (6.38) :data:`A`, :data:`B`; (6.39) :data:`C`, :func:`output`; (6.3) :func:`dynamics`.

A is in phase-variable form, so the plant is y/u = 1/(s³ + 1.7 s² + 2.7 s + 2) (no transfer
function is printed; :func:`transfer_function` gives the one the printed A, B, C1 imply).  Its
poles are −1 and −0.35 ± 1.370j: (s + 1)(s² + 0.7 s + 2), all stable.

Units: t [s]; ω = 10 rad/s; x1 is the roll angle (unit not printed; x(0) = 0.1, so rad is the
natural reading), u and f_m in the same (unprinted) input unit.  See docs/chapter6-plants.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mjsmc.plants.linear import (
    SinusoidParams,
    matched_linear,
    sinusoid_in_time,
)
from mjsmc.rowops import rows_times

A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-2.0, -2.7, -1.7]])   # (6.38)
B = np.array([[0.0], [0.0], [1.0]])                                    # (6.38)
C = np.array([[1.0, 0.0, 0.0]])                                        # (6.39) C1
X0 = (0.1, 0.0, 0.0)                                                   # x(0), section 6.2.4


def transfer_function() -> tuple[np.ndarray, np.ndarray]:
    """(num, den), descending powers of s, implied by the phase-variable form of (6.38)-(6.39)."""
    return np.array([1.0]), np.concatenate([[1.0], -A[-1, ::-1]])


@dataclass(frozen=True)
class ShipRollParams(SinusoidParams):
    """f_m(x, t) = amplitude · sin(omega · t) (printed: sin(10 t)).  Fields may be (N,) arrays."""

    amplitude: float = 1.0
    omega: float = 10.0


def matched_uncertainty(t: float, x: np.ndarray, params: ShipRollParams) -> np.ndarray:
    """f_m(x, t) = sin(10 t), (N, 1)."""
    return sinusoid_in_time(t, np.asarray(x).shape[0], params.amplitude, params.omega)


def dynamics(t: float, x: np.ndarray, u: np.ndarray, params: ShipRollParams = ShipRollParams()) -> np.ndarray:
    """ẋ = A x + B (u + f_m) of (6.3)/(6.38) for a batch: x (N, 3), u (N, 1) -> (N, 3)."""
    return matched_linear(A, B, x, u, matched_uncertainty(t, x, params))


def output(x: np.ndarray) -> np.ndarray:
    """y1 = C1 x of (6.39), (N, 1)."""
    return rows_times(np.asarray(x, dtype=float), C)
