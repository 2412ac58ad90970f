"""The nonlinear sliding surface of thesis section 6.2: its design (this module so far).

- Υ(r, y), a negative function that falls from 0 far from the reference to −ϱ at it:
  (6.26) −ϱ exp(−ψ (y − r)²), (6.27) −ϱ exp(−ψ |y − r|), (6.28) −ϱ/(1 − e⁻¹)·(exp(−(1 − (y − y0)/(r − y0))²) − e⁻¹).
- The surface row (6.7): cᵀ(t) = [F − Υ(r, y) a12ᵀ P, 1], with F placing the poles of
  a11 − a12 F for a damping ratio ξ and settling time t_s, ω_n = 4/(ξ t_s) (6.34)
  (``scipy.signal.place_poles``), and P from the Lyapunov equation (6.9)
  (a11 − a12 F)ᵀ P + P (a11 − a12 F) = −R (``scipy.linalg.solve_continuous_lyapunov``).
- On s = 0 the error obeys ė1 = (a11 − a12 F + a12 Υ a12ᵀ P) e1 (6.13): :func:`sliding_matrix`.

The adaptive law (6.21)-(6.24) that uses this surface is not built yet.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import solve_continuous_lyapunov
from scipy.signal import place_poles

from mjsmc.errors import ConfigError


def upsilon_gaussian(y, r: float, rho: float, psi: float):
    """(6.26): −ϱ exp(−ψ (y − r)²)."""
    return -rho * np.exp(-psi * (np.asarray(y) - r) ** 2)


def upsilon_laplace(y, r: float, rho: float, psi: float):
    """(6.27): −ϱ exp(−ψ |y − r|)."""
    return -rho * np.exp(-psi * np.abs(np.asarray(y) - r))


def upsilon_shifted(y, r: float, y0: float, rho: float):
    """(6.28): −ϱ/(1 − e⁻¹)·(exp(−(1 − (y − y0)/(r − y0))²) − e⁻¹); 0 at y = y0, −ϱ at y = r."""
    if r == y0:
        raise ConfigError(f"upsilon (6.28) needs r != y0, got r = y0 = {r!r}")
    frac = (np.asarray(y) - y0) / (r - y0)
    return -rho / (1.0 - math.exp(-1.0)) * (np.exp(-(1.0 - frac) ** 2) - math.exp(-1.0))


def damping_poles(xi: float, ts: float) -> np.ndarray:
    """The dominant pair for damping ratio ξ in (0, 1) and settling time t_s [s]:
    ω_n = 4/(ξ t_s) (6.34), poles −ξ ω_n ± j ω_n sqrt(1 − ξ²)."""
    if not (0.0 < xi < 1.0) or not (ts > 0.0):
        raise ConfigError(f"need 0 < xi < 1 and ts > 0, got xi = {xi!r}, ts = {ts!r}")
    wn = 4.0 / (xi * ts)
    w = wn * math.sqrt(1.0 - xi ** 2)
    return np.array([complex(-xi * wn, w), complex(-xi * wn, -w)])


def design_F(a11: np.ndarray, a12: np.ndarray, poles) -> np.ndarray:
    """F (1, n−1) with eig(a11 − a12 F) = poles (pole placement)."""
    return place_poles(np.asarray(a11, float), np.asarray(a12, float).reshape(-1, 1), poles).gain_matrix


def lyapunov_P(a11: np.ndarray, a12: np.ndarray, F: np.ndarray, R: np.ndarray) -> np.ndarray:
    """P of (6.9): (a11 − a12 F)ᵀ P + P (a11 − a12 F) = −R."""
    Acl = np.asarray(a11, float) - np.asarray(a12, float).reshape(-1, 1) @ np.asarray(F, float)
    return solve_continuous_lyapunov(Acl.T, -np.asarray(R, float))


def surface_row(F: np.ndarray, P: np.ndarray, a12: np.ndarray, upsilon: float) -> np.ndarray:
    """cᵀ of (6.7) for one value of Υ: [F − Υ a12ᵀ P, 1]."""
    a12 = np.asarray(a12, float).reshape(-1, 1)
    return np.append(np.asarray(F, float).reshape(-1) - upsilon * (a12.T @ P).reshape(-1), 1.0)


def sliding_matrix(a11: np.ndarray, a12: np.ndarray, F: np.ndarray, P: np.ndarray, upsilon: float) -> np.ndarray:
    """(6.13): a11 − a12 F + a12 Υ a12ᵀ P, the error dynamics on s = 0."""
    a12 = np.asarray(a12, float).reshape(-1, 1)
    return np.asarray(a11, float) - a12 @ np.asarray(F, float) + upsilon * a12 @ a12.T @ P
