"""Shared pieces of the linear state-space plants (Chapters 3 and 6): batch-size independent
row products, per-member parameter columns, finite-field validation and the matched form
ẋ = A x + B (u + f_m).

Equations (one per line)
------------------------
(6.3)   ẋ = A x + B(u + f_m(x, t)): :func:`matched_linear` (process delay, ship roll)
(6.45)  ẋ = A x + B(u + f_m(x, t)) of section 6.3: :func:`matched_linear`
(6.77)  ẋ = A x + B u + B f_m(x, t) (SISO example): :func:`matched_linear`
(6.90)  ẋ = A x + B(u + f_m(x, t)) (MIMO example): :func:`matched_linear`
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from mjsmc.plants.validation import check_value
from mjsmc.rowops import rows_times


def column(v) -> np.ndarray:
    """A scalar or a per-member (N,) field as an (N or 1, 1) column."""
    return np.reshape(np.asarray(v, dtype=float), (-1, 1))


def validate_finite(params, prefix: str = "plant"):
    """Raise ConfigError naming the first non-finite field value (scalars or (N,) arrays)."""
    for f in fields(params):
        for v in np.ravel(np.asarray(getattr(params, f.name), dtype=object)):
            check_value(f"{prefix}.{f.name}", v, "finite")
    return params


def sinusoid_in_time(t: float, n: int, amplitude, omega) -> np.ndarray:
    """amplitude · sin(omega · t) for n members, (n, 1)."""
    return np.broadcast_to(column(amplitude) * np.sin(column(omega) * t), (n, 1))


def matched_linear(A: np.ndarray, B: np.ndarray, x, u, f_m: np.ndarray) -> np.ndarray:
    """ẋ = A x + B (u + f_m) for a batch: x (N, n), u and f_m (N, m) -> (N, n)."""
    x = np.asarray(x, dtype=float)
    return rows_times(x, A) + rows_times(np.asarray(u, dtype=float) + f_m, B)


@dataclass(frozen=True)
class SinusoidParams:
    """A matched perturbation amplitude · sin(omega · t) [units of u; rad/s]; fields may be (N,)
    arrays, one value per batch member. Plants subclass it to set the printed defaults."""

    amplitude: float = 1.0
    omega: float = 10.0

    def validate(self, prefix: str = "plant"):
        return validate_finite(self, prefix)
