"""Discrete integral sliding mode (ISM) and composite nonlinear feedback ISM, thesis section 6.3.

The controller is designed on the zero-order-hold model x(k+1) = φ_τ x(k) + Γ_τ (u(k) + d(k))
(6.49) of a continuous plant ẋ = A x + B (u + f_m) (6.45) and runs at the sampling period τ; the
plant itself stays continuous, so the design is checked against the real sampled-data loop.

- Surface (6.50): σ(k) = G x(k) − G x(0) + h(k), with h(0) = 0 and, as printed,
  h(k) = h(k−1) − (G Γ_τ u_c(k−1) + G φ_τ x(k−1))   (6.51).
  (Abidi et al. [7] accumulate G(φ_τ − I)x; the thesis's form adds Γ_τ(GΓ_τ)⁻¹G x(k) to the
  closed loop, which the thesis then carries as φ = φ_τ + Γ_τ(GΓ_τ)⁻¹G in (6.63)-(6.73), and
  which its printed K and P are designed for: notes 6-14.)
- Disturbance estimate d̂(k) = d(k−1) (section 6.3.1), obtained from the model (6.49):
  d(k−1) = (GΓ_τ)⁻¹ G (x(k) − φ_τ x(k−1) − Γ_τ u(k−1)); d̂(0) = 0.
- Control (6.57) / (6.66): u(k) = u_c(k) + (GΓ_τ)⁻¹(G x(0) − GΓ_τ d̂(k) − h(k)), with
  u_c(k) = K x(k) for the discrete ISM and, for CNF-ISM (6.65),
  u_c(k) = K x(k) + Υ(r, y) Γ_τᵀ P (φ + Γ_τ K) x(k), Υ(r, y) = −ϱ exp(−ψ (y − r)²) (6.83), y = C x.
- Design: K by pole placement on φ + Γ_τ K (:func:`design_K`), P from the discrete Lyapunov
  equation P = (φ + Γ_τ K)ᵀ P (φ + Γ_τ K) + R (6.64) (:func:`design_P`), G = (Γᵀ Γ)⁻¹ Γᵀ (6.86).

Closed loop (exact for the model (6.49), derived in docs/thesis-notes.md 6-14):
x(k+1) = (φ + Γ_τ K) x(k) + Γ_τ Υ Γ_τᵀ P (φ + Γ_τ K) x(k) + δ(k) − 2Π δ(k−1) + Π δ(k−2),
with δ(k) the sampled disturbance's effect and Π = Γ_τ(GΓ_τ)⁻¹G; cf. (6.72).

Equations (one per line; "not computed" marks the derivation steps of the ranges)
---------------------------------------------------------------------------------
(6.45)  ẋ = A x + B(u + f_m), y = C x: the continuous plant, simulated by the plant, not here
(6.47)  φ_τ = e^{Aτ}, Γ_τ = ∫_0^τ e^{At}B dt: ``discretise`` (mjsmc.sampled_data) in :func:`design`
(6.49)  x(k+1) = φ_τx(k) + Γ_τu(k) + Γ_τd(k): the model ``phi``, ``gamma``; d̂ from it (``resid``)
(6.50)  σ(k) = Gx(k) − Gx(0) + h(k): ``sigma`` in ``DiscreteISM.update``
(6.51)  h(k) = h(k−1) − (GΓ_τu_c(k−1) + Gφ_τx(k−1)): the ``self.h`` update
(6.53)  u(k) = u_c(k) + u_eq(k): ``u = uc + ueq``
(6.55)  u_eq with the true d(k): not computed (d(k) is unknown); GΓ_τ invertible is checked
(6.56)  u_eq = (GΓ_τ)⁻¹(Gx(0) − GΓ_τd̂(k) − h(k)), d̂(k) = d(k−1): ``ueq``, ``d_hat``
(6.57)  u(k) of the discrete ISM (rho = 0, u_c = K x): ``u``
(6.61)  u_c = u_L + u_N: ``uc``
(6.62)  u_L = K x + L r with r = 0: ``rows_times(x, self.K)``
(6.63)  u_N = Υ(r, y)Γ_τᵀP(φ + Γ_τK)x, φ = φ_τ + Γ_τ(GΓ_τ)⁻¹G: ``ups[:, None] * rows_times(x, self.N)``
        in ``uc``; N = :func:`cnf_row`, φ = :func:`ism_phi`
(6.64)  P = (φ + Γ_τK)ᵀP(φ + Γ_τK) + R: :func:`design_P`
(6.65)  u_c = K x + Υ(r, y)Γ_τᵀP(φ + Γ_τK)x: ``uc``
(6.66)  u(k) of the CNF-ISM (rho > 0): ``u``
(6.67)  x(k+1) = φ_τx(k) + Γ_τu(k) + Γ_τd(k) ((6.49) restated): the model behind ``d_hat``
(6.68)  closed loop with u = u_c + u_eq substituted: derivation, not computed
(6.69)  closed loop with (6.56) substituted: derivation, not computed
(6.70)  closed loop in terms of σ(k): derivation, not computed
(6.71)  σ(k) = GΓ_τ(d(k−1) − d(k−2)): not computed (the logged ``sigma`` shows it)
(6.72)  closed loop x(k+1): not computed (its corrected form is the "Closed loop" above)
(6.73)  x(k+1) = (φ_τ + Γ_τ(GΓ_τ)⁻¹G + Γ_τK)x + …: the matrix is ``ism_phi`` + Γ_τK (design_K/P)
(6.34)  ω_n = 4/(ξ t_s), z = exp(sτ): :func:`discrete_poles`
(6.82)  K by pole placement (SISO): :func:`design_K` (or the printed K given)
(6.83)  Υ(r, y) = −ϱ exp(−ψ(y − r)²): ``DiscreteISM.upsilon``
(6.84)  P of the SISO example: :func:`design_P` with R = 10 I (in :func:`design`)
(6.86)  G = (Γ_τᵀΓ_τ)⁻¹Γ_τᵀ: :func:`pseudo_inverse_G`
(6.87)  G of the SISO example: :func:`pseudo_inverse_G` of its Γ_τ (in :func:`design`)
(6.92)  Υ = −57.3871 exp(−8y²) (MIMO): ``DiscreteISM.upsilon`` with the scenario's ϱ, ψ
(6.93)  K of the MIMO example: passed in as ``K`` (the scenario negates the print); or :func:`design_K`
(6.94)  P of the MIMO example: :func:`design_P` with R = 0.1 I (in :func:`design`)
(6.95)  G of the MIMO example: passed in as ``G`` (printed, from [7])
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import solve_discrete_lyapunov

from mjsmc.controllers.base import Controller
from mjsmc.errors import ConfigError
from mjsmc.rowops import rows_times
from mjsmc.sampled_data import discretise


def discrete_poles(xi: float, ts: float, tau: float) -> np.ndarray:
    """The dominant pair z = exp(s τ) of s = −ξ ω_n ± j ω_n sqrt(1 − ξ²), ω_n = 4/(ξ t_s) (6.34);
    ξ in (0, 1), t_s [s], τ [s]. For ξ = 0.57, t_s = 0.42, τ = 0.01 this is 0.900 ± 0.125j."""
    if not (0.0 < xi < 1.0) or not ts > 0.0 or not tau > 0.0:
        raise ConfigError(f"need 0 < xi < 1, ts > 0 and tau > 0, got xi = {xi!r}, ts = {ts!r}, tau = {tau!r}")
    wn = 4.0 / (xi * ts)
    s = complex(-xi * wn, wn * math.sqrt(1.0 - xi ** 2))
    z = np.exp(s * tau)
    return np.array([z, z.conjugate()])


def pseudo_inverse_G(gamma: np.ndarray) -> np.ndarray:
    """G = (Γᵀ Γ)⁻¹ Γᵀ (6.86), (m, n)."""
    g = np.asarray(gamma, float)
    return np.linalg.solve(g.T @ g, g.T)


def ism_phi(phi: np.ndarray, gamma: np.ndarray, G: np.ndarray) -> np.ndarray:
    """φ = φ_τ + Γ_τ (G Γ_τ)⁻¹ G, the open-loop matrix the ISM leaves (6.63), (6.73)."""
    gamma, G = np.asarray(gamma, float), np.asarray(G, float)
    return np.asarray(phi, float) + gamma @ np.linalg.solve(G @ gamma, G)


def design_K(phi: np.ndarray, gamma: np.ndarray, G: np.ndarray, poles) -> np.ndarray:
    """K (m, n) with eig(φ + Γ_τ K) = poles, φ of :func:`ism_phi` (u_c = K x; pole placement)."""
    Phi = ism_phi(phi, gamma, G)
    from scipy.signal import place_poles        # here: scipy.signal costs ~0.6 s to import

    return -place_poles(Phi, np.asarray(gamma, float), np.asarray(poles)).gain_matrix


def design_P(phi: np.ndarray, gamma: np.ndarray, G: np.ndarray, K: np.ndarray, R: np.ndarray) -> np.ndarray:
    """P of (6.64): P = (φ + Γ_τ K)ᵀ P (φ + Γ_τ K) + R."""
    M = ism_phi(phi, gamma, G) + np.asarray(gamma, float) @ np.asarray(K, float)
    return solve_discrete_lyapunov(M.T, np.asarray(R, float))


def cnf_row(phi: np.ndarray, gamma: np.ndarray, G: np.ndarray, K: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Γ_τᵀ P (φ + Γ_τ K), (m, n): the nonlinear feedback's gain, multiplied by Υ in (6.65)."""
    gamma = np.asarray(gamma, float)
    return gamma.T @ np.asarray(P, float) @ (ism_phi(phi, gamma, G) + gamma @ np.asarray(K, float))


class DiscreteISM(Controller):
    """The discrete ISM (6.57) and, with ``rho > 0``, the discrete CNF-ISM (6.66).

    Parameters: ``dt`` = τ [s], the sampling period (the loop's control period); ``phi``,
    ``gamma`` the nominal ZOH model (6.49); ``G`` (m, n) the surface matrix; ``K`` (m, n) with
    u_c = K x; ``C`` (1, n) the output for Υ; ``rho``, ``psi``, ``r`` of Υ (6.83); ``P`` (n, n)
    of (6.64) (needed when rho > 0). Measurements ``x`` (N, n). Batched; every product is an
    element-wise row sum (``rows_times``), so a batch member equals its single run bit for bit.
    """

    def __init__(self, dt: float, phi, gamma, G, K, *, C, rho: float = 0.0, psi: float = 0.0,
                 r: float | None = 0.0, P=None, name: str = "controller") -> None:
        super().__init__(dt)
        self.phi, self.gamma = np.asarray(phi, float), np.asarray(gamma, float)
        n, m = self.gamma.shape
        self.G, self.K = np.asarray(G, float).reshape(m, n), np.asarray(K, float).reshape(m, n)
        self.C = np.asarray(C, float).reshape(1, n)
        self.GG = self.G @ self.gamma
        if not abs(np.linalg.det(self.GG)) > 1e-12:
            raise ConfigError(f"G Γ_τ must be invertible (6.55), got det = {np.linalg.det(self.GG):.3g}")
        for key, v in (("rho", rho), ("psi", psi)):
            if not (np.isfinite(v) and v >= 0):
                raise ConfigError(f"controller.{key} must be >= 0, got {v!r}")
        self.rho, self.psi = float(rho), float(psi)
        self.r = None if r is None else float(r)          # None: the set-point read from the reference
        self._r_given = self.r is not None
        self.N = np.zeros((m, n))
        if self.rho > 0:
            if P is None:
                raise ConfigError("controller.P is needed for the CNF part (rho > 0)")
            self.N = cnf_row(self.phi, self.gamma, self.G, self.K, P)                  # (6.65)
        self.GGinv_G = np.linalg.solve(self.GG, self.G)      # (GΓ)⁻¹G
        self.GGinv = np.linalg.inv(self.GG)
        self.Gphi = self.G @ self.phi
        self.name = name
        self._sig: dict[str, np.ndarray] = {}

    def upsilon(self, x: np.ndarray) -> np.ndarray:
        """Υ(r, y) = −ϱ exp(−ψ (y − r)²) (6.83) at y = C x, (N,)."""
        y = rows_times(x, self.C)[:, 0]
        return -self.rho * np.exp(-self.psi * (y - self.r) ** 2)

    def reset(self, t: float, meas, ref) -> np.ndarray:
        if not self._r_given:                        # the set-point of Υ = y_d of the (constant) reference
            self.r = float(np.asarray(ref[0], dtype=float).reshape(-1)[0])
        x = np.asarray(meas["x"], float)
        nb, m = x.shape[0], self.gamma.shape[1]
        self.x0 = x.copy()
        self.Gx0 = rows_times(x, self.G)
        self.h = np.zeros((nb, m))
        self.x_prev = self.uc_prev = self.u_prev = None
        return np.zeros((nb, m))

    def update(self, t: float, meas, ref) -> np.ndarray:
        x = np.asarray(meas["x"], float)
        if self.x_prev is None:                                          # k = 0
            d_hat = np.zeros_like(self.h)
        else:
            # d̂(k) = d(k−1) = (GΓ)⁻¹G (x(k) − φ x(k−1) − Γ u(k−1)), from (6.49)
            resid = x - rows_times(self.x_prev, self.phi) - rows_times(self.u_prev, self.gamma)
            d_hat = rows_times(resid, self.GGinv_G)
            # (6.51) h(k) = h(k−1) − (GΓ u_c(k−1) + Gφ x(k−1))
            self.h = self.h - (rows_times(self.uc_prev, self.GG) + rows_times(self.x_prev, self.Gphi))
        sigma = rows_times(x, self.G) - self.Gx0 + self.h                                      # (6.50)
        ups = self.upsilon(x) if self.rho > 0 else np.zeros(x.shape[0])
        uc = rows_times(x, self.K) + ups[:, None] * rows_times(x, self.N)                            # (6.65)
        ueq = rows_times(self.Gx0 - rows_times(d_hat, self.GG) - self.h, self.GGinv)                  # (6.56)
        u = uc + ueq                                                                  # (6.57)/(6.66)
        self._sig = {"sigma": sigma, "d_hat": d_hat, "upsilon": ups[:, None], "u_c": uc, "u_eq": ueq}
        self.x_prev, self.uc_prev, self.u_prev = x.copy(), uc, u.copy()
        return u

    def signals(self) -> dict[str, np.ndarray]:
        return dict(self._sig)


def design(dt: float, A, B, C, gains: dict, r: float | None = None) -> DiscreteISM:
    """The section 6.3 design procedure: a :class:`DiscreteISM` on the ZOH model (6.49) of the
    nominal (A, B) at τ = ``dt``, from the scenario's gains.

    G: given, or (6.86) :func:`pseudo_inverse_G`. K: given, or placed (:func:`design_K`) at a
    printed dominant pair ``dominant`` = [re, im] (or the pair :func:`discrete_poles` gives for
    ``xi``, ``ts``) and ``far_pole``. P: (6.64) :func:`design_P` with R = ``R``·I, when rho > 0."""
    g = dict(gains)
    phi, gamma = discretise(A, B, dt)
    n, m = gamma.shape
    G = np.asarray(g.pop("G"), float) if "G" in g else pseudo_inverse_G(gamma)
    if "K" in g:
        K = np.asarray(g.pop("K"), float)
    else:
        if "dominant" in g:           # a printed dominant pair re ± j·im
            re, im = np.asarray(g.pop("dominant"), float)
            pair = np.array([complex(re, im), complex(re, -im)])
        else:                         # from ξ, t_s by (6.34) and z = exp(sτ)
            pair = discrete_poles(g.pop("xi"), g.pop("ts"), dt)
        poles = np.append(pair, g.pop("far_pole"))
        K = design_K(phi, gamma, G, poles)
    for name, M in (("G", G), ("K", K)):
        if M.shape != (m, n) or not np.all(np.isfinite(M)):
            raise ConfigError(f"controller.{name} must be a finite {m}x{n} matrix, got {M.tolist()!r}")
    R = g.pop("R")
    rho = g.pop("rho")
    P = design_P(phi, gamma, G, K, R * np.eye(n)) if rho > 0 else None
    return DiscreteISM(dt, phi, gamma, G, K, C=C, rho=rho, P=P, r=r, **g)
