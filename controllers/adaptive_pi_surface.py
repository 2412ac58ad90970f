"""Adaptive SMC with an adaptive (PI) sliding surface for the VTOL aircraft, thesis section 4.4.

Both laws share the adaptive surface of section 4.4.2 (equation numbers of the thesis):

- z = W_g x; s(t) = B⁺ + N(t) W_g (4.98); σ = s(t) x (4.97);
- N(t) = K2 + [φ̂2(t) + ρ] B̄⁺ (4.105), K2 = B̄⁺Ā, Ā = W_g A W_g⁺, B̄ = W_g A B (4.104),
  W_g⁺ = W_gᵀ(W_g W_gᵀ)⁻¹, B̄⁺ = B̄ᵀ(B̄B̄ᵀ)⁻¹ (= B̄⁻¹ here: n − m = m = 2);
- φ̂̇2 = θ‖z‖², φ̂2(0) = 0 (4.106); so Ṅ = θ‖z‖² B̄⁺ and ṡ = Ṅ W_g.

:class:`WenChengSMC` is the first-order adaptive SMC (4.127)-(4.129) on σ:
u = −s A x − (B̂0 + B̂1‖x‖ + η) σ/‖σ‖, B̂̇_i = θ_i ‖σ‖ ‖x‖^i (see ``adapt``).

:class:`AdaptivePISurfaceSMC` is the proposed second-order law (4.108)-(4.126):
σ' = s x − B⁺(A + BK) ∫x dτ (4.108), l = σ̇' + κσ' (4.114),
u̇ = −[ṡAx + sAẋ − B⁺(A+BK)ẋ + κσ̇'] − (B̂0 + B̂1‖x‖) sign l − τ l − η sign l (4.117)-(4.122),
B̂̇_i = −λ B̂_i + θ_i ‖l − ℘‖ ‖x‖^i ((4.126) and the laws printed in section 4.4.4); u is the
integral of u̇, so u is continuous.

Every adaptive state (φ̂2, B̂_i, ∫x, and u for the proposed law) is integrated by forward Euler
at the control rate: the rates are evaluated from the measurement at t_k and the states at t_k,
and the new states (and the command held on [t_k, t_k+1)) are state + h·rate. The controllers
measure ``meas["x"]`` (N, 4); the proposed law also uses ``meas["xdot"]`` when
``xdot="exact"`` (the default). The reference is ignored: the task is stabilisation to x = 0.
Ambiguities and how they are resolved: docs/vtol-aircraft.md.

Equations (one per line; "not computed" marks the derivation and proof steps of the ranges)
-------------------------------------------------------------------------------------------
The adaptive surface, :class:`AdaptiveSurface` (section 4.4.2), shared by both laws:

(4.97)   σ = s(t) x: ``s_times(N, x)`` (``sigma`` in both ``update`` methods)
(4.98)   s(t) = B⁺ + N(t)W_g, B⁺ = (BᵀB)⁻¹Bᵀ: ``s_times``, ``Bp``
(4.99)   [z; σ] = [W_g; s(t)] x: ``z = _rows_times(x, g.Wg)`` and ``sigma`` in ``update``
(4.100)  M(t)⁻¹ = [W(t) B], W(t) = W_g⁺ − BN(t): only W_g⁺ is formed (``Wgp``), W(t) never is
(4.101)  x = W(t)z + Bσ: used to write s(t)AW(t)z + s(t)ABσ as s(t)A x (``sA_times``)
(4.102)  ż of the transformed plant: derivation, not computed
(4.103)  σ̇ of the transformed plant: derivation, not computed
(4.104)  Ā = W_g A W_g⁺, B̄ = W_g A B: ``Abar``, ``Bbar``
(4.105)  N(t) = K2 + [φ̂2(t) + ρ]B̄⁺, K2 = B̄⁺Ā: ``AdaptiveSurface.N``, ``K2``, ``Bbarp``
(4.106)  φ̂2 = ∫θ‖z‖² dτ + φ̂2(t0): ``phi2_dot`` / the ``self.phi2`` update (forward Euler)
(4.107)  V̇2 ≤ −ρ‖z‖² (proof of Theorem 4.1): not computed

The proposed law, :class:`AdaptivePISurfaceSMC.update` (section 4.4.2):

(4.108)  σ' = s(t)x − B⁺(A + BK)∫x dτ: ``sig_pi`` (``Kpi`` = B⁺(A + BK), ∫x is ``self.I``)
(4.109)  Re λ(A + BK) < 0: K placed at ``poles`` by :func:`place_K` (or given)
(4.110)  σ̇' = ṡx + sẋ − B⁺(A + BK)x: ``sig_pi_dot``, from ẋ instead of the expanded form
(4.111)  d = Ṅz + ξ + s p: its known part Ṅz = θ‖W_g x‖²B̄⁺W_g x is in ``sig_pi_dot`` (ξ, p unknown)
(4.112)  σ̈': not formed; its known terms ṡAx + sAẋ − B⁺(A+BK)ẋ make up ``ueq``
(4.113)  ‖ḋ‖ ≤ Σ B̄_i‖x‖^i, used with r = 1: ``gain = B̂0 + B̂1‖x‖``
(4.114)  l = σ̇' + κσ': ``l``
(4.115)  l̇ expanded: derivation, not computed
(4.116)  l̇ = Φ + ψu̇ with ψ = 1: derivation, not computed
(4.117)  u̇_eq = −[ṡAWz + … − B⁺(A + BK)(Ẇz + Wż + Bσ̇) + κσ̇'] if l ≠ 0: ``ueq``
(4.118)  u̇_adp = −Σ B̂_i‖x‖^i sign l: ``uadp``
(4.119)  B̂̇_i = −θ_iρ_iB̂_i + θ_i‖l‖‖x‖^i: ``Bdot`` with wp = 0 (the leak is λ = ``leak``)
(4.120)  u̇_s = −τ l − η sign l: ``us``
(4.121)  u̇ = u̇_eq + u̇_adp + u̇_s: ``udot``, 0 where l = 0 (``active``); u = ∫u̇ (``self.u``)
(4.122)  u̇ in full (Theorem 4.2): ``udot``
(4.123)  Lyapunov function V0 of the proof: not computed
(4.124)  V̇0 ≤ −η‖l‖ − τl² + ρ_iB̄_i²/4 (proof step): not computed
(4.125)  ultimate bound on l: not computed
(4.126)  B̂̇_i = −θ_iρ_iB̂_i + θ_i‖l − ℘‖‖x‖^i: ``Bdot`` (``dev`` = ‖l − ℘‖, leak λ = ``leak``)

Wen and Cheng's law, :class:`WenChengSMC.update` (section 4.4.3):

(4.127)  u = u_f + u_adp + u_s: ``u``
(4.128)  u_f = −s(t)AW(t)z − s(t)ABσ = −s(t)A x, u_adp, u_s = −η σ/‖σ‖: ``u`` (``sA_times``, ``unit``)
(4.129)  B̂̇_i = θ_i‖x‖^i if σ ≠ 0: ``Bdot`` (adapt ``printed``; ``sigma`` multiplies by ‖σ‖)
"""

from __future__ import annotations

import numpy as np

from mjsmc.controllers.base import Controller
from mjsmc.controllers.derivatives import check_source
from mjsmc.errors import ConfigError
from mjsmc.rowops import member_times as _mv
from mjsmc.rowops import row_dot as _dot
from mjsmc.rowops import row_norm as _norm
from mjsmc.rowops import rows_times as _rows_times



def _nonneg(name: str, **vals) -> None:
    for key, v in vals.items():
        if not (np.isfinite(v) and v >= 0):
            raise ConfigError(f"{name}.{key} must be a finite number >= 0, got {v!r}")


def place_K(A, B, poles) -> np.ndarray:
    """K (m, n) with eig(A + B K) = poles (scipy's place_poles gives A − B K_pp, so K = −K_pp)."""
    from scipy.signal import place_poles        # here: scipy.signal costs ~0.6 s to import

    return -place_poles(np.asarray(A, float), np.asarray(B, float), np.asarray(poles, float)).gain_matrix


class AdaptiveSurface:
    """The geometry of section 4.4.2 and N(t) of (4.105)."""

    def __init__(self, A, B, Wg, rho: float = 0.1971, name: str = "surface") -> None:
        self.A, self.B, self.Wg = (np.asarray(M, dtype=float) for M in (A, B, Wg))
        n, m = self.B.shape
        if self.A.shape != (n, n) or self.Wg.shape != (n - m, n):
            raise ConfigError(f"{name}: A {self.A.shape}, B {self.B.shape}, W_g {self.Wg.shape} do not fit")
        if np.max(np.abs(self.Wg @ self.B)) > 1e-9:
            raise ConfigError(f"{name}: W_g B = 0 does not hold (max |W_g B| = {np.max(np.abs(self.Wg @ self.B)):.3g})")
        _nonneg(name, rho=rho)
        self.rho = float(rho)
        self.Bp = np.linalg.solve(self.B.T @ self.B, self.B.T)               # B⁺
        self.Wgp = self.Wg.T @ np.linalg.inv(self.Wg @ self.Wg.T)            # W_g⁺
        self.Abar = self.Wg @ self.A @ self.Wgp                              # Ā
        self.Bbar = self.Wg @ self.A @ self.B                                # B̄
        self.Bbarp = self.Bbar.T @ np.linalg.inv(self.Bbar @ self.Bbar.T)    # B̄⁺
        self.K2 = self.Bbarp @ self.Abar
        self.WgA = self.Wg @ self.A
        self.BpA = self.Bp @ self.A

    def N(self, phi2: np.ndarray) -> np.ndarray:
        """N(t) (N, m, n−m) of (4.105) for the batch's φ̂2 (N,)."""
        return self.K2[None] + (phi2 + self.rho)[:, None, None] * self.Bbarp[None]

    def s_times(self, N: np.ndarray, X: np.ndarray) -> np.ndarray:
        """s(t) X = B⁺X + N W_g X, row-wise (4.98)."""
        return _rows_times(X, self.Bp) + _mv(N, _rows_times(X, self.Wg))

    def sA_times(self, N: np.ndarray, X: np.ndarray) -> np.ndarray:
        """s(t) A X, row-wise."""
        return _rows_times(X, self.BpA) + _mv(N, _rows_times(X, self.WgA))


class WenChengSMC(Controller):
    """Wen & Cheng's adaptive first-order SMC (4.127)-(4.129) with N(t) of (4.105)-(4.106).

    kwargs (defaults: section 4.4.4): theta (φ̂2 rate θ = 0.3), theta0, theta1 (B̂ rates 0.21,
    0.27), eta (η = 4), rho (ρ of (4.105) = 1), B0_init / B1_init (B̂_i(0) = 0, (4.129)),
    adapt: ``"sigma"`` (B̂̇_i = θ_i‖σ‖‖x‖^i, the Lyapunov-consistent law of [3]) or ``"printed"``
    (B̂̇_i = θ_i‖x‖^i as printed in (4.129)).
    """

    name = "wen-cheng"

    def __init__(self, dt: float, *, theta: float = 0.3, theta0: float = 0.21, theta1: float = 0.27,
                 eta: float = 4.0, rho: float = 1.0, B0_init: float = 0.0, B1_init: float = 0.0,
                 adapt: str = "sigma", A, B, Wg) -> None:
        super().__init__(dt)
        _nonneg(self.name, theta=theta, theta0=theta0, theta1=theta1, eta=eta, B0_init=B0_init, B1_init=B1_init)
        if adapt not in ("sigma", "printed"):
            raise ConfigError(f"{self.name}.adapt must be 'sigma' or 'printed', got {adapt!r}")
        self.geo = AdaptiveSurface(A, B, Wg, rho, self.name)
        self.theta, self.theta_i = float(theta), np.array([theta0, theta1], dtype=float)
        self.eta, self.adapt = float(eta), adapt
        self.B_init = np.array([B0_init, B1_init], dtype=float)
        self._sig: dict[str, np.ndarray] = {}

    def reset(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        nb = meas["x"].shape[0]
        self.phi2 = np.zeros(nb)                        # φ̂2(0) = 0
        self.Bhat = np.tile(self.B_init, (nb, 1))       # [B̂0, B̂1]
        self.u = np.zeros((nb, self.geo.B.shape[1]))
        return self.u.copy()

    def update(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        g, x = self.geo, np.asarray(meas["x"], dtype=float)
        z = _rows_times(x, g.Wg)
        N = g.N(self.phi2)
        sigma = g.s_times(N, x)                                        # (4.97)
        nx, ns = _norm(x), _norm(sigma)
        unit = np.where(ns[:, None] > 0, sigma / np.where(ns > 0, ns, 1.0)[:, None], 0.0)
        gain = self.Bhat[:, 0] + self.Bhat[:, 1] * nx                  # Σ B̂_i ‖x‖^i, r = 1
        u = -g.sA_times(N, x) - (gain + self.eta)[:, None] * unit      # (4.127)-(4.128)
        powers = np.stack([np.ones_like(nx), nx], axis=1)
        Bdot = self.theta_i * powers * (ns > 0)[:, None]               # (4.129)
        if self.adapt == "sigma":
            Bdot = Bdot * ns[:, None]
        self._sig = {"sigma": sigma, "z": z, "phi2_hat": self.phi2[:, None].copy(), "B_hat": self.Bhat.copy(),
                     "sigma_norm": ns[:, None]}
        self.phi2 = self.phi2 + self.dt * self.theta * _dot(z, z)      # (4.106), forward Euler
        self.Bhat = self.Bhat + self.dt * Bdot
        self.u = u
        return u.copy()

    def signals(self) -> dict[str, np.ndarray]:
        return self._sig

    def channel_names(self) -> dict[str, list[str]]:
        return {"sigma": ["sigma1", "sigma2"], "z": ["z1", "z2"], "phi2_hat": ["phi2_hat"],
                "B_hat": ["B0_hat", "B1_hat"], "sigma_norm": ["|sigma|"]}


class AdaptivePISurfaceSMC(Controller):
    """The proposed adaptive SMC with the adaptive PI sliding surface (4.108)-(4.126).

    kwargs (defaults: section 4.4.4): theta (θ = 0.1474), rho (ρ of (4.105) = 0.1971),
    theta0, theta1 (0.1271, 0.1251), leak (λ, the B̂ leakage rate: 0.151 as in the printed
    stabilisation laws, i.e. the ρ_i = 0.1519 of the parameter list applied as −ρ_i B̂_i),
    eta (η = 2), tau (τ = 1), kappa (κ = diag(1.25, 1.25): scalar or 2 values), wp (℘ = 0.01),
    B0_init, B1_init (B̂0(0) = B̂1(0) = 1), poles (eig(A + BK) = −0.5, −0.7, −15, −25) or K,
    u_init (u(0) = 0), xdot: ``"exact"`` (ẋ = meas["xdot"], the plant's true derivative) or
    ``"nominal"`` (ẋ = A x + B u).
    """

    name = "adaptive-pi-surface"

    def __init__(self, dt: float, *, theta: float = 0.1474, rho: float = 0.1971, theta0: float = 0.1271,
                 theta1: float = 0.1251, leak: float = 0.151, eta: float = 2.0, tau: float = 1.0,
                 kappa=(1.25, 1.25), wp: float = 0.01, B0_init: float = 1.0, B1_init: float = 1.0,
                 poles=None, K=None, u_init=(0.0, 0.0), xdot: str = "exact", A, B, Wg) -> None:
        super().__init__(dt)
        _nonneg(self.name, theta=theta, theta0=theta0, theta1=theta1, leak=leak, eta=eta, tau=tau, wp=wp,
                B0_init=B0_init, B1_init=B1_init)
        check_source(self.name, "xdot", xdot, ("exact", "nominal"))
        self.geo = g = AdaptiveSurface(A, B, Wg, rho, self.name)
        m = g.B.shape[1]
        self.kappa = np.broadcast_to(np.asarray(kappa, dtype=float), (m,)).copy()
        _nonneg(self.name, kappa=float(np.min(self.kappa)))
        if K is None and poles is None:
            raise ConfigError(f"{self.name}: give the poles of A + BK or K")
        self.K = place_K(g.A, g.B, poles) if K is None else np.asarray(K, dtype=float)
        if self.K.shape != (m, g.A.shape[0]):
            raise ConfigError(f"{self.name}.K must be {m}x{g.A.shape[0]}, got {self.K.shape}")
        self.Kpi = g.Bp @ (g.A + g.B @ self.K)          # B⁺(A + BK) of (4.108)
        self.theta, self.theta_i = float(theta), np.array([theta0, theta1], dtype=float)
        self.leak, self.eta, self.tau, self.wp = float(leak), float(eta), float(tau), float(wp)
        self.B_init = np.array([B0_init, B1_init], dtype=float)
        self.u_init = np.broadcast_to(np.asarray(u_init, dtype=float), (m,)).copy()
        self.xdot_source = xdot
        self._sig: dict[str, np.ndarray] = {}

    def reset(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        nb, n = meas["x"].shape
        self.phi2 = np.zeros(nb)                        # φ̂2(0) = 0
        self.Bhat = np.tile(self.B_init, (nb, 1))       # [B̂0, B̂1](0) = [1, 1]
        self.I = np.zeros((nb, n))                      # ∫x dτ
        self.u = np.tile(self.u_init, (nb, 1))
        return self.u.copy()

    def update(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        g, x = self.geo, np.asarray(meas["x"], dtype=float)
        if self.xdot_source == "exact":
            xd = np.asarray(meas["xdot"], dtype=float)
        else:
            xd = _rows_times(x, g.A) + _rows_times(self.u, g.B)
        z = _rows_times(x, g.Wg)
        N = g.N(self.phi2)
        phi2_dot = self.theta * _dot(z, z)                              # (4.106)
        Ndot = phi2_dot[:, None, None] * g.Bbarp[None]                  # Ṅ = φ̂̇2 B̄⁺, ṡ = Ṅ W_g
        sigma = g.s_times(N, x)                                         # (4.97)
        sig_pi = sigma - _rows_times(self.I, self.Kpi)                  # σ' (4.108)
        sig_pi_dot = _mv(Ndot, z) + g.s_times(N, xd) - _rows_times(x, self.Kpi)   # ṡx + sẋ − B⁺(A+BK)x
        l = sig_pi_dot + self.kappa * sig_pi                            # (4.114)
        nx, nl = _norm(x), _norm(l)
        active = (nl > 0)[:, None]                                      # "if l(t) ≠ 0"
        sgn = np.sign(l)
        ueq = -(_mv(Ndot, _rows_times(x, g.WgA)) + g.sA_times(N, xd) - _rows_times(xd, self.Kpi)
                + self.kappa * sig_pi_dot)                              # (4.117)
        gain = self.Bhat[:, 0] + self.Bhat[:, 1] * nx
        uadp = -gain[:, None] * sgn                                     # (4.118)
        us = -self.tau * l - self.eta * sgn                             # (4.120)
        udot = np.where(active, ueq + uadp + us, 0.0)                   # (4.121)-(4.122)
        powers = np.stack([np.ones_like(nx), nx], axis=1)
        dev = _norm(l - self.wp)                                        # ‖l − ℘‖ (4.126)
        Bdot = np.where(active, -self.leak * self.Bhat + self.theta_i * dev[:, None] * powers, 0.0)
        self._sig = {"sigma_pi": sig_pi, "l": l, "sigma": sigma, "z": z,
                     "phi2_hat": self.phi2[:, None].copy(), "B_hat": self.Bhat.copy(), "u_dot": udot}
        # forward Euler at the control rate
        self.u = self.u + self.dt * udot
        self.phi2 = self.phi2 + self.dt * phi2_dot
        self.Bhat = self.Bhat + self.dt * Bdot
        self.I = self.I + self.dt * x
        return self.u.copy()

    def signals(self) -> dict[str, np.ndarray]:
        return self._sig

    def channel_names(self) -> dict[str, list[str]]:
        return {"sigma_pi": ["sigma_pi1", "sigma_pi2"], "l": ["l1", "l2"], "sigma": ["sigma1", "sigma2"],
                "z": ["z1", "z2"], "phi2_hat": ["phi2_hat"], "B_hat": ["B0_hat", "B1_hat"],
                "u_dot": ["u1_dot", "u2_dot"]}
