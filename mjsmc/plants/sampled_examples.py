"""SISO and MIMO plants of thesis section 6.3.4 (eqs. 6.77-6.81, 6.90-6.91), in continuous time.

The discrete CNF-ISM controller of section 6.3 is designed on the zero-order-hold model
x(k+1) = φ_τ x(k) + Γ_τ u(k) + Γ_τ d(k)  (6.49); :func:`discretise` computes φ_τ, Γ_τ with
``scipy.signal.cont2discrete(..., method="zoh")``.  The plants themselves are simulated in
continuous time by :func:`siso_dynamics` / :func:`mimo_dynamics`.

SISO, section 6.3.4.1 (from [119]):
(6.77)  ẋ = A x + B u + B f_m(x, t),  y = C x
(6.78)  A = [[10, 15, 13], [-20, -10, 17], [0, 15, 15]],  B = [0, -3, 5]ᵀ,  C = [1, 0, 0]
        f_m = 0.3 sin(2π t),  x(0) = [-1, 1, 1]ᵀ,  τ = 0.01 s
(6.79)  x(k+1) = φ_τ x(k) + Γ_τ u(k) + Γ_τ d(k),  y(k) = C x(k): the ZOH model (6.49) of (6.77),
        :func:`discretise` (mjsmc.sampled_data) of :data:`SISO_A`, :data:`SISO_B`
(6.80)  printed φ_τ = [[1.0890, 0.1604, 0.1606], [-0.2002, -0.9022, 0.1609], [-0.0158, 0.1541, 1.1748]],
        Γ_τ = [0.0014, -0.0244, 0.0519]ᵀ
(6.81)  d(k) = 0.3 sin(0.02π k) + 0.009 cos(0.02π k)

**(6.80) vs ZOH of (6.78) at τ = 0.01 s**: all twelve entries agree with the computed φ_τ, Γ_τ
rounded to the printed 4 decimals, except φ_τ(2,2) (1-based): printed −0.9022, computed
+0.902216 — a sign misprint (relative difference 2.0).  exp(Aτ) ≈ I + Aτ gives φ(2,2) ≈
1 − 0.1 = 0.9, so the sign is certainly wrong in the print; the printed matrix would have an
eigenvalue at −0.899.  (6.87)'s G = (Γᵀ Γ)⁻¹ Γᵀ matches the printed Γ_τ (which is correct).
:data:`PHI_PRINTED` keeps the misprint; use :func:`discretise` for the model.

(6.81) is d(k) = f_m(kτ) + ½ τ ḟ_m(kτ) of (6.48): 0.3 sin(2π kτ) + 0.3 π τ cos(2π kτ), i.e. the
cos coefficient is 0.3π·0.01 = 0.0094248, printed to one significant figure as 0.009 (4.5 % low).
:func:`discrete_disturbance` evaluates (6.48); :data:`D_COS_PRINTED` keeps the printed 0.009.

MIMO, section 6.3.4.3 (from [7]):
(6.90)  ẋ = A x + B (u + f_m(x, t))
(6.91)  A = [[1, -2, 3], [-4, 5, -6], [7, -8, 9]],  B = [[1, -2], [-3, 4], [5, 6]],
        f_m = [0.3 sin(4π t), 0.3 cos(4π t)]ᵀ,  x(0) = [1, 1, -1]ᵀ,  τ = 0.001 s
No output matrix and no discretised φ_τ, Γ_τ are printed for the MIMO plant.  The nonlinear
function Υ(r, y) = −57.3871 e^{−8 y²} (6.92) needs a scalar y and Fig. 6.16 plots x1, so
:data:`MIMO_C` = [1, 0, 0] is an assumption, not a transcription.

Where, and the section 6.3 equations the module evaluates:
(6.47)  φ_τ = e^{Aτ}, Γ_τ = ∫_0^τ e^{At}B dt: :func:`discretise`, compared in :func:`compare_with_printed`
(6.48)  d(k) = f_m(kτ) + ½τ ḟ_m(kτ): :func:`discrete_disturbance`
(6.49)  x(k+1) = φ_τ x(k) + Γ_τ u(k) + Γ_τ d(k): the model :func:`discretise` gives (φ_τ, Γ_τ)
SISO: (6.77)-(6.78) :func:`siso_dynamics`, :func:`siso_output`, :data:`SISO_A` …; (6.80)
:data:`PHI_PRINTED`, :data:`GAMMA_PRINTED`; (6.81) :func:`discrete_disturbance_printed`.
MIMO: (6.90)-(6.91) :func:`mimo_dynamics`, :func:`mimo_uncertainty`, :data:`MIMO_A`, :data:`MIMO_B`.

Units: t [s], τ [s]; states and inputs are dimensionless in the source.
See docs/chapter6-plants.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjsmc.plants.linear import (
    SinusoidParams,
    column,
    matched_linear,
    sinusoid_in_time,
)
from mjsmc.rowops import rows_times
from mjsmc.sampled_data import discretise

# --- SISO (6.77)-(6.81) ---------------------------------------------------------------------
SISO_A = np.array([[10.0, 15.0, 13.0], [-20.0, -10.0, 17.0], [0.0, 15.0, 15.0]])  # (6.78)
SISO_B = np.array([[0.0], [-3.0], [5.0]])                                         # (6.78)
SISO_C = np.array([[1.0, 0.0, 0.0]])                                              # (6.78)
SISO_X0 = (-1.0, 1.0, 1.0)
SISO_TAU = 0.01                                                                   # [s]
PHI_PRINTED = np.array([[1.0890, 0.1604, 0.1606],
                        [-0.2002, -0.9022, 0.1609],      # (2,2): sign misprint, see docstring
                        [-0.0158, 0.1541, 1.1748]])      # (6.80)
GAMMA_PRINTED = np.array([[0.0014], [-0.0244], [0.0519]])                         # (6.80)
D_COS_PRINTED = 0.009                                                             # (6.81)

# --- MIMO (6.90)-(6.91) ---------------------------------------------------------------------
MIMO_A = np.array([[1.0, -2.0, 3.0], [-4.0, 5.0, -6.0], [7.0, -8.0, 9.0]])        # (6.91)
MIMO_B = np.array([[1.0, -2.0], [-3.0, 4.0], [5.0, 6.0]])                         # (6.91)
MIMO_C = np.array([[1.0, 0.0, 0.0]])   # NOT printed: assumed y = x1 (see docstring)
MIMO_X0 = (1.0, 1.0, -1.0)
MIMO_TAU = 0.001                                                                  # [s]


def compare_with_printed(tau: float = SISO_TAU) -> dict[str, np.ndarray]:
    """Entry-by-entry comparison of (6.80) with :func:`discretise` of (6.78).

    Returns phi/gamma (computed), rel_phi/rel_gamma = |printed − computed| / |computed|, and
    agree_phi/agree_gamma: whether the computed entry rounds to the printed 4 decimals."""
    phi, gamma = discretise(SISO_A, SISO_B, tau)
    out = {"phi": phi, "gamma": gamma}
    for name, printed, comp in (("phi", PHI_PRINTED, phi), ("gamma", GAMMA_PRINTED, gamma)):
        out[f"rel_{name}"] = np.abs(printed - comp) / np.abs(comp)
        out[f"agree_{name}"] = np.abs(np.round(comp, 4) - printed) < 1e-12
    return out


@dataclass(frozen=True)
class SISOParams(SinusoidParams):
    """f_m(x, t) = amplitude · sin(omega · t) (printed 0.3 sin(2π t)).  Fields may be (N,) arrays."""

    amplitude: float = 0.3
    omega: float = 2.0 * math.pi


@dataclass(frozen=True)
class MIMOParams(SinusoidParams):
    """f_m(x, t) = [amplitude sin(omega t), amplitude cos(omega t)] (printed 0.3, 4π)."""

    amplitude: float = 0.3
    omega: float = 4.0 * math.pi




def siso_uncertainty(t: float, x: np.ndarray, params: SISOParams) -> np.ndarray:
    """f_m(x, t) of section 6.3.4.1, (N, 1)."""
    return sinusoid_in_time(t, np.asarray(x).shape[0], params.amplitude, params.omega)


def mimo_uncertainty(t: float, x: np.ndarray, params: MIMOParams) -> np.ndarray:
    """f_m(x, t) of (6.91), (N, 2)."""
    n = np.asarray(x).shape[0]
    a, w = column(params.amplitude), column(params.omega)
    return np.broadcast_to(np.concatenate([a * np.sin(w * t), a * np.cos(w * t)], axis=1), (n, 2))


def siso_dynamics(t: float, x: np.ndarray, u: np.ndarray, params: SISOParams = SISOParams()) -> np.ndarray:
    """ẋ = A x + B u + B f_m of (6.77)-(6.78): x (N, 3), u (N, 1) -> (N, 3)."""
    return matched_linear(SISO_A, SISO_B, x, u, siso_uncertainty(t, x, params))


def mimo_dynamics(t: float, x: np.ndarray, u: np.ndarray, params: MIMOParams = MIMOParams()) -> np.ndarray:
    """ẋ = A x + B (u + f_m) of (6.90)-(6.91): x (N, 3), u (N, 2) -> (N, 3)."""
    return matched_linear(MIMO_A, MIMO_B, x, u, mimo_uncertainty(t, x, params))


def siso_output(x: np.ndarray) -> np.ndarray:
    """y = C x of (6.77)-(6.78), (N, 1)."""
    return rows_times(np.asarray(x, dtype=float), SISO_C)


def mimo_output(x: np.ndarray) -> np.ndarray:
    """y = x1 (assumed, see module docstring), (N, 1)."""
    return rows_times(np.asarray(x, dtype=float), MIMO_C)


def discrete_disturbance(k: np.ndarray, tau: float = SISO_TAU, params: SISOParams = SISOParams()) -> np.ndarray:
    """d(k) = f_m(kτ) + ½ τ ḟ_m(kτ) of (6.48) for the SISO f_m; the thesis prints it as (6.81)
    with the cos coefficient a·ω·τ/2 = 0.0094248 rounded to 0.009."""
    t = np.asarray(k, dtype=float) * tau
    a, w = params.amplitude, params.omega
    return a * np.sin(w * t) + 0.5 * tau * a * w * np.cos(w * t)


def discrete_disturbance_printed(k: np.ndarray) -> np.ndarray:
    """(6.81) exactly as printed: 0.3 sin(0.02π k) + 0.009 cos(0.02π k)."""
    k = np.asarray(k, dtype=float)
    return 0.3 * np.sin(0.02 * math.pi * k) + D_COS_PRINTED * np.cos(0.02 * math.pi * k)
