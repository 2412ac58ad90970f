"""The nonlinear sliding surface of thesis section 6.2: its design (this module so far).

- Υ(r, y), a negative function that falls from 0 far from the reference to −ϱ at it:
  (6.26) −ϱ exp(−ψ (y − r)²), (6.27) −ϱ exp(−ψ |y − r|), (6.28) −ϱ/(1 − e⁻¹)·(exp(−(1 − (y − y0)/(r − y0))²) − e⁻¹).
- The surface row (6.7): cᵀ(t) = [F − Υ(r, y) a12ᵀ P, 1], with F placing the poles of
  a11 − a12 F for a damping ratio ξ and settling time t_s, ω_n = 4/(ξ t_s) (6.34)
  (``scipy.signal.place_poles``), and P from the Lyapunov equation (6.9)
  (a11 − a12 F)ᵀ P + P (a11 − a12 F) = −R (``scipy.linalg.solve_continuous_lyapunov``).
- On s = 0 the error obeys ė1 = (a11 − a12 F + a12 Υ a12ᵀ P) e1 (6.13): :func:`sliding_matrix`.

- :class:`NonlinearSurfaceASMC`: the adaptive law (6.18), (6.22)-(6.24) on that surface.

Equations (one per line)
------------------------
(6.5)   ż = A_reg z + B u + B f_m: the nominal (A, B) of :class:`NonlinearSurfaceASMC` (``Az``, ``A2z``)
(6.6)   A_reg = [[a11, a12], [a21, a22]], B = [0, B2]ᵀ: a11, a12 sliced from A in :func:`design`
(6.7)   cᵀ(t) = [F − Υ(r, y)a12ᵀP, 1]: :func:`surface_row`; ``NonlinearSurfaceASMC._rows``
(6.8)   s = cᵀ(t)e, e = z − z_d: ``s`` in ``_terms``
(6.9)   (a11 − a12F)ᵀP + P(a11 − a12F) = −R: :func:`lyapunov_P`
(6.13)  ė1 = (a11 − a12F + a12Υa12ᵀP)e1 on s = 0: :func:`sliding_matrix`
(6.15)  ṡ = ċᵀe + cᵀż (z_d constant): ``sdot`` in ``_terms``
(6.16)  s̈: not formed; its known terms (c̈ᵀe, 2ċᵀA z, cᵀA²z, …) make up ``bracket``
(6.18)  σ = ṡ + κ s: ``sigma`` in ``update``
(6.20)  σ̇ expanded: its known terms are ``bracket`` less k1σ + T̂ sign σ
(6.21)  reaching law σ̇ = −k1σ − k2 sign σ: ``k1`` and T̂ in ``bracket``
(6.22)  u̇ = −(cᵀB)⁻¹[cᵀA²z + 2ċᵀAz + c̈ᵀe + cᵀABu + 2ċᵀBu + k1σ + k2 sign σ + κṡ]: ``udot``, nu = 0
(6.23)  the same with T̂ for k2: ``udot = -bracket / cB`` (with (6.22)'s 2ċᵀA z, see the class)
(6.24)  T̂̇ = ν|σ|, frozen while |σ| < ε: the ``self.T`` update
(6.26)  Υ = −ϱ exp(−ψ(y − r)²): :func:`upsilon_gaussian` (:func:`upsilon_gaussian_derivatives`)
(6.27)  Υ = −ϱ exp(−ψ|y − r|): :func:`upsilon_laplace`
(6.28)  Υ = −ϱ/(1 − e⁻¹)(exp(−(1 − (y − y0)/(r − y0))²) − e⁻¹): :func:`upsilon_shifted`
(6.32)  a11, a12 of the process-delay plant (6.31): sliced from A in :func:`design`
(6.33)  cᵀ(t) of (6.7) recalled: :func:`surface_row`
(6.34)  ω_n = 4/(ξ t_s): :func:`damping_poles`; F by pole placement in :func:`design_F`
(6.35)  P of the process-delay example: :func:`lyapunov_P` with R = 0.1 I (in :func:`design`)
(6.36)  Υ = −215.04 exp(−ψ(y − r)²): :func:`upsilon_gaussian` with the scenario's ϱ = 215.04
(6.37)  the law on a linear surface: :class:`NonlinearSurfaceASMC` with rho = 0
(6.40)  the printed P of the ship roll: passed to :func:`design` as ``P`` (the scenario's data)
(6.41)  Υ(y) = −50 exp(−100y²) (ship roll): :func:`upsilon_gaussian` with r = 0, ϱ = 50, ψ = 100
(6.44)  P of the triple-integrator example: :func:`lyapunov_P` with R = 0.1 I (in :func:`design`)
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from mjsmc.controllers.base import Controller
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
    from scipy.signal import place_poles        # here: scipy.signal costs ~0.6 s to import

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


def upsilon_gaussian_derivatives(y, r: float, rho: float, psi: float):
    """(Υ, dΥ/dy, d²Υ/dy²) of (6.26)."""
    d = np.asarray(y) - r
    ups = upsilon_gaussian(y, r, rho, psi)
    return ups, -2.0 * psi * d * ups, (4.0 * psi ** 2 * d ** 2 - 2.0 * psi) * ups


class NonlinearSurfaceASMC(Controller):
    """The adaptive chattering-free SMC on the nonlinear surface (6.7), (6.18), (6.23)-(6.24),
    for a single-input plant in regular form ż = A z + B (u + f_m), y = z1, set-point r.

    Surface s = cᵀ(t)(z − z_d), cᵀ = [F − Υ(r, y) a12ᵀ P, 1]; ċ and c̈ follow from Υ's
    derivatives along y (ẏ = z2, ÿ = z3 for the chains of section 6.2). σ = ṡ + κ s, with ṡ
    from the measured ż (Assumption 6.1, an exact differentiator). For a constant z_d,
    u̇ = −(cᵀB)⁻¹[cᵀA²z + 2ċᵀA z + c̈ᵀ(z − z_d) + cᵀA B u + 2ċᵀB u + k1 σ + T̂ sign σ + κ ṡ];
    (6.23) prints "2ċᵀA_reg B z" where (6.22) and the derivation (6.16) have 2ċᵀA_reg z
    (notes 6-8). T̂̇ = ν|σ| outside |σ| < ε. ``rho = 0`` gives the linear surface of (6.37).
    Measurements ``x`` (N, n), ``xdot`` (N, n). Batched, element-wise.
    """

    def __init__(self, dt: float, A, B, *, F, P, r: float | None = None, rho: float, psi: float, kappa: float,
                 k1: float, nu: float, T0: float = 0.0, epsilon: float = 0.0) -> None:
        super().__init__(dt)
        self.A, self.B = np.asarray(A, float), np.asarray(B, float).reshape(-1)
        n = self.A.shape[0]
        self.F, self.P = np.asarray(F, float).reshape(1, -1), np.asarray(P, float)
        if self.F.shape[1] != n - 1:
            raise ConfigError(f"F must have {n - 1} entries, got {self.F.size}")
        self.a12 = self.A[: n - 1, n - 1:]
        self.w = (self.a12.T @ self.P).reshape(-1)            # a12ᵀ P, (n−1,)
        self.r = None if r is None else float(r)          # None: the set-point read from the reference
        self.rho, self.psi = float(rho), float(psi)
        for key, v in (("kappa", kappa), ("k1", k1), ("nu", nu), ("T0", T0), ("epsilon", epsilon), ("rho", rho)):
            if not (np.isfinite(v) and v >= 0):
                raise ConfigError(f"controller.{key} must be >= 0, got {v!r}")
        self.kappa, self.k1, self.nu, self.T0, self.eps = float(kappa), float(k1), float(nu), float(T0), float(epsilon)
        self.AB = self.A @ self.B                                 # constant: computed once
        self.zd = np.zeros(n)
        self._r_given = self.r is not None
        if self._r_given:
            self.zd[0] = self.r
        self._sig: dict[str, np.ndarray] = {}

    def _rows(self, ups, dups, ddups):
        """c, ċ, c̈ per member, (N, n): c = [F − Υ w, 1], ċ = [−Υ̇ w, 0], c̈ = [−Ϋ w, 0]."""
        nb = ups.shape[0]
        c = np.concatenate([self.F - ups[:, None] * self.w, np.ones((nb, 1))], axis=1)
        cd = np.concatenate([-dups[:, None] * self.w, np.zeros((nb, 1))], axis=1)
        cdd = np.concatenate([-ddups[:, None] * self.w, np.zeros((nb, 1))], axis=1)
        return c, cd, cdd

    def _terms(self, meas):
        z, zdot = meas["x"], meas["xdot"]
        y, yd, ydd = z[:, 0], z[:, 1], z[:, 2] if z.shape[1] > 2 else zdot[:, 1]
        ups, du, ddu = upsilon_gaussian_derivatives(y, self.r, self.rho, self.psi)
        c, cd, cdd = self._rows(ups, du * yd, ddu * yd ** 2 + du * ydd)
        e = z - self.zd
        s = np.sum(c * e, axis=1)
        sdot = np.sum(cd * e, axis=1) + np.sum(c * zdot, axis=1)
        return z, e, c, cd, cdd, s, sdot, ups

    def reset(self, t: float, meas, ref) -> np.ndarray:
        nb = meas["x"].shape[0]
        if not self._r_given:                        # the set-point r = y_d of the (constant) reference
            self.r = float(np.asarray(ref[0], dtype=float).reshape(-1)[0])
            self.zd[0] = self.r
        self.T = np.full(nb, self.T0)
        self.u = np.zeros(nb)
        return self.u[:, None].copy()

    def update(self, t: float, meas, ref) -> np.ndarray:
        z, e, c, cd, cdd, s, sdot, ups = self._terms(meas)
        sigma = sdot + self.kappa * s                                       # (6.18)
        Az = np.sum(z[:, None, :] * self.A[None, :, :], axis=-1)
        A2z = np.sum(Az[:, None, :] * self.A[None, :, :], axis=-1)
        cB = np.sum(c * self.B, axis=1)
        cdB = np.sum(cd * self.B, axis=1)
        bracket = (np.sum(c * A2z, axis=1) + 2 * np.sum(cd * Az, axis=1) + np.sum(cdd * e, axis=1)
                   + np.sum(c * self.AB, axis=1) * self.u + 2 * cdB * self.u + self.k1 * sigma
                   + self.T * np.sign(sigma) + self.kappa * sdot)
        udot = -bracket / cB                                                # (6.22)/(6.23)
        self._sig = {"s": s, "sigma": sigma, "T_hat": self.T.copy(), "upsilon": ups}
        self.T = self.T + self.dt * self.nu * np.abs(sigma) * (np.abs(sigma) >= self.eps)   # (6.24)
        self.u = self.u + self.dt * udot
        return self.u[:, None].copy()

    def signals(self) -> dict[str, np.ndarray]:
        return {k: v[:, None] for k, v in self._sig.items()}



def design(dt: float, A, B, gains: dict, r: float | None = None) -> NonlinearSurfaceASMC:
    """The section 6.2 design procedure: a :class:`NonlinearSurfaceASMC` for a nominal plant
    (A, B) already in regular form (z2 = the last state), from the scenario's gains.

    F: given as ``F``, or placed from ``xi``, ``ts`` ((6.34), :func:`damping_poles`,
    :func:`design_F`). P: given as ``P`` (a printed matrix), or solved from the Lyapunov
    equation (6.9) with R = ``R``·I (:func:`lyapunov_P`). The other gains pass through."""
    g = dict(gains)
    A = np.asarray(A, float)
    B = np.asarray(B, float)
    n = A.shape[0]
    a11, a12 = A[: n - 1, : n - 1], A[: n - 1, n - 1:]
    if "F" in g:
        F = np.asarray(g.pop("F"), float).reshape(1, -1)
    else:
        F = design_F(a11, a12, damping_poles(g.pop("xi"), g.pop("ts")))
    if "P" in g:
        P = np.asarray(g.pop("P"), float)
        g.pop("R", None)
        if P.shape != (n - 1, n - 1) or not np.all(np.isfinite(P)):
            raise ConfigError(f"controller.P must be a finite {n - 1}x{n - 1} matrix, got {P.tolist()!r}")
    else:
        P = lyapunov_P(a11, a12, F, g.pop("R") * np.eye(n - 1))
    return NonlinearSurfaceASMC(dt, A, B, F=F, P=P, r=r, **g)
