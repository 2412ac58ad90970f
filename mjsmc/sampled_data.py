"""Sampled-data primitives shared by plants and controllers: the zero-order-hold model.

x(k+1) = φ_τ x(k) + Γ_τ u(k) for ẋ = A x + B u with u held over each sampling period τ (6.49).
"""

from __future__ import annotations

import math

import numpy as np

from mjsmc.errors import ConfigError


def discretise(A: np.ndarray, B: np.ndarray, tau: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold (φ_τ, Γ_τ) of ẋ = A x + B u for the sampling time τ [s] (6.49)."""
    if isinstance(tau, bool) or not isinstance(tau, (int, float)) or not (math.isfinite(tau) and tau > 0):
        raise ConfigError(f"tau must be positive, got {tau!r}")
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or B.ndim != 2 or B.shape[0] != A.shape[0]:
        raise ConfigError(f"discretise needs A (n, n) and B (n, m), got {A.shape} and {B.shape}")
    n, m = B.shape
    from scipy.signal import cont2discrete      # here: scipy.signal costs ~0.6 s to import

    phi, gamma, *_ = cont2discrete((A, B, np.eye(n), np.zeros((n, m))), float(tau), method="zoh")
    return np.asarray(phi), np.asarray(gamma)
