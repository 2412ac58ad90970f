"""Linearised VTOL aircraft in the vertical plane, thesis section 4.4 (eqs. 4.90-4.91, 4.130).

ẋ = A x + B [u + ξ(t, x)] + p(t, x)  (4.90), x = [x1 horizontal velocity (knots), x2 vertical
velocity (knots), x3 pitch rate (deg/s), x4 pitch angle (deg)], u = [u1 collective, u2
longitudinal cyclic].  ξ is the matched and p the mismatched perturbation of (4.130)::

    ξ(t, x) = [−5 sin(0.5 t) + x3,  2 cos(0.2 x1) x2 + 3]
    p(t, x) = [sin(0.1 x2)(0.1 x3 + 0.7 x4), −0.3 x4 cos(0.3 x4 t), −2 x1 − 0.3 x2,
               (0.2 x1 + 0.4 x4) sin(0.4 x3)]

**Misprint in B.** With the printed B (B11 = −0.4422) the printed W_g of (4.131) gives
W_g B = [[−0.0588, −0.0002], [−0.7853, 0.0002]], not 0.  Solving W_g B = 0 for any single entry of
B's first column, only B11 = +0.4422 is a sign-only change, and both rows of W_g agree on it
(0.4409 and 0.4423); this is also the value of the standard VTOL model (Narendra & Tripathi,
used by Wen & Cheng [3]).  :data:`B` therefore has B11 = +0.4422 (:data:`B_PRINTED` keeps the
printed one).  With it, W_g B ≈ 2e-4, the rounding of W_g's 3-4 printed digits; :data:`WG` is
the printed W_g projected onto the left null space of B (W_g (I − B B⁺)), which changes no entry
by more than 2.5e-5 and makes W_g B = 0 to machine precision, as (4.99)-(4.101) require.
See docs/vtol-aircraft.md.

Equations (one per line; the surface equations themselves are in controllers/adaptive_pi_surface.py)
----------------------------------------------------------------------------------------------------
(4.90)   ẋ = A x + B[u + ξ(t, x)] + p(t, x): :func:`dynamics`
(4.91)   x = [x1 … x4]ᵀ, u = [u1, u2]ᵀ: the (N, 4) state and (N, 2) input of :func:`dynamics`
(4.98)   B⁺ = (BᵀB)⁻¹Bᵀ: :data:`B_PINV`
(4.99)   [z; σ] = [W_g; s(t)]x needs W_g B = 0: :data:`WG` makes it exact (computed in the controller)
(4.100)  M(t)⁻¹ = [W(t) B], W(t) = W_g⁺ − BN(t): needs W_g B = 0 (:data:`WG`); the controller forms W_g⁺
(4.101)  x = W(t)z + Bσ: needs W_g B = 0 (:data:`WG`); used in the controller
(4.130)  A, B and ξ(t, x), p(t, x): :data:`A`, :data:`B` (B11 corrected), :func:`xi`, :func:`p`
(4.131)  the printed W_g: :data:`WG_PRINTED`; :data:`WG` its projection with W_g B = 0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from mjsmc.errors import ConfigError
from mjsmc.rowops import rows_times as _rows_times

A = np.array([
    [-0.0366, 0.0271, 0.0188, -0.4555],
    [0.0482, -1.0100, 0.0024, -4.0208],
    [0.1002, 0.3681, -0.7070, 1.4200],
    [0.0, 0.0, 1.0, 0.0],
])
B_PRINTED = np.array([[-0.4422, 0.1761], [3.5446, -7.5922], [-5.52, 4.49], [0.0, 0.0]])
B = B_PRINTED.copy()
B[0, 0] = 0.4422   # misprint: see module docstring
WG_PRINTED = np.array([[0.0666, 0.0076, 0.0102, 0.72], [0.8879, 0.1010, 0.136, -0.028]])
B_PINV = np.linalg.solve(B.T @ B, B.T)          # B⁺ = (BᵀB)⁻¹Bᵀ (4.98)
WG = WG_PRINTED @ (np.eye(4) - B @ B_PINV)      # exact W_g B = 0
X0 = (2.0, -2.0, 1.0, 1.0)                      # x(0) of section 4.4.4
POLES = (-0.5, -0.7, -15.0, -25.0)              # eig(A + B K) of section 4.4.4


@dataclass(frozen=True)
class VTOLParams:
    """Scales of the two perturbations (1 = the thesis's (4.130), 0 = the nominal model)."""

    matched: float = 1.0      # scale of ξ(t, x)
    mismatched: float = 1.0   # scale of p(t, x)

    def validate(self, prefix: str = "plant") -> VTOLParams:
        for f in fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ConfigError(f"{prefix}.{f.name} must be a finite number, got {v!r}")
        return self


NOMINAL = VTOLParams(0.0, 0.0)


def xi(t: float, x: np.ndarray) -> np.ndarray:
    """Matched perturbation ξ(t, x) of (4.130), (N, 2)."""
    out = np.empty((x.shape[0], 2))
    out[:, 0] = -5.0 * np.sin(0.5 * t) + x[:, 2]
    out[:, 1] = 2.0 * np.cos(0.2 * x[:, 0]) * x[:, 1] + 3.0
    return out


def p(t: float, x: np.ndarray) -> np.ndarray:
    """Mismatched perturbation p(t, x) of (4.130), (N, 4)."""
    x1, x2, x3, x4 = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
    out = np.empty((x.shape[0], 4))
    out[:, 0] = np.sin(0.1 * x2) * (0.1 * x3 + 0.7 * x4)
    out[:, 1] = -0.3 * x4 * np.cos(0.3 * x4 * t)
    out[:, 2] = -2.0 * x1 - 0.3 * x2
    out[:, 3] = (0.2 * x1 + 0.4 * x4) * np.sin(0.4 * x3)
    return out


def dynamics(t: float, x: np.ndarray, u: np.ndarray, params: VTOLParams = VTOLParams()) -> np.ndarray:
    """ẋ of (4.90) for a batch: x (N, 4), u (N, 2) -> (N, 4).

    Called at every integrator stage, so written with few NumPy calls (ξ and p fill their
    columns in place, no ``np.stack``). Every operation is row-wise (the linear maps through
    :func:`mjsmc.rowops.rows_times`, not ``@``): a member's ẋ does not depend on the batch."""
    x = np.asarray(x, dtype=float)
    v = np.asarray(u, dtype=float)
    # the scales may be per-member arrays (N,) in a batch, or scalars
    matched = np.reshape(np.asarray(params.matched, dtype=float), (-1, 1))
    mismatched = np.reshape(np.asarray(params.mismatched, dtype=float), (-1, 1))
    if matched.any():
        v = v + matched * xi(t, x)
    xdot = _rows_times(x, A) + _rows_times(v, B)
    if mismatched.any():
        xdot = xdot + mismatched * p(t, x)
    return xdot
