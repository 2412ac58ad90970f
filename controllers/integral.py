"""Integral sliding mode control of thesis Chapter 3 on an integrator chain, batched.

The plant in the regular form (3.7): ż_i = z_{i+1} (i < n), ż_n = a(z) + b(z) u + ΔF(z, t).

- Nominal finite-time control (3.9): w_nom(z) = −Σ k_i sign(z_i)|z_i|^{α_i}, the exponents by
  Theorem 3.1's recursion α_{i−1} = α_i α_{i+1}/(2α_{i+1} − α_i), α_{n+1} = 1
  (:func:`controllers.twisting.defoort_exponents`).
- Integral sliding surface (3.10): s = z_n − z_n(0) − ∫ w_nom dt, so ṡ = ż_n − w_nom (3.11).
- :class:`IntegralSMC` (``defoort``, Defoort et al.'s ISM, (3.13)):
  u = b⁻¹(−a + w_nom − G sign s).
- :class:`AdaptiveIntegralSMC` (the proposed law, (3.17), (3.22), (3.25)): σ = ṡ + κ s and
  u̇ = −b⁻¹{ȧ + ḃ u − ẇ_nom + κ(ż_n − w_nom) + T̂ sign σ}, T̂̇ = ν|σ| outside |σ| < ε;
  u is the integral of u̇ at the control rate, so it is continuous. (3.22) prints "b̄(z)u" where
  (3.21) and the derivation (3.15) have ḃ(z)u: the dot is lost in the extraction (notes 3-6).

The time derivatives ȧ, ḃ, ẇ_nom are backward differences over one control period (what a
sampled implementation has; the thesis's Simulink model is not described), zero at the first
tick. The nominal model (a, b) is the controller's, never the plant's: :class:`ChainModel`
(measurements ``x``, ``xdot`` of a state-space chain) or :class:`PendulumModel` (the cart-pole's
``q``, ``qdot``, ``qddot`` and the nominal (3.27) without Δ, tracking a reference).

Equations (one per line)
------------------------
(3.7)   regular form ż_n = ā(z) + b̄(z)u + ΔF: ``ChainModel.evaluate`` returns (z, ż_n, ā, b̄)
(3.9)   w_nom = −Σ k_i sign(z_i)|z_i|^{α_i}: ``_ChainISM.w_nom``
(3.10)  s = z_n − z_n(0) − ∫w_nom dt: ``_ChainISM._surface`` (∫w_nom is ``self.I``)
(3.11)  ṡ = ż_n − w_nom: ``sdot`` in ``AdaptiveIntegralSMC.update``
(3.13)  u = b̄⁻¹(−ā + w_nom − G sign s): ``u`` in ``IntegralSMC.update``
(3.17)  σ = ṡ + κ s: ``sigma`` in ``AdaptiveIntegralSMC.update``
(3.21)  u̇ with a fixed gain ρ: ``udot`` with nu = 0 (T̂ stays at T0 = ρ)
(3.22)  u̇ = −b̄⁻¹{ȧ + ḃu − ẇ_nom + κ(ż_n − w_nom) + T̂ sign σ}: ``udot``; u = ∫u̇ (``self.u``)
(3.23)  T̂̇ = ν|σ|: the ``self.T`` update (epsilon = 0)
(3.25)  T̂̇ = ν|σ| for |σ| ≥ ε, 0 inside the dead zone: the ``self.T`` update
(3.27)  nominal cart-pole ẋ2 = f(x) + g(x)u without Δ: ``PendulumModel.evaluate`` (``drift_and_gain``)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from mjsmc.controllers.base import Controller, spow
from mjsmc.controllers.twisting import defoort_exponents
from mjsmc.errors import ConfigError


@dataclass(frozen=True)
class ChainModel:
    """The controller's nominal ż_n = a(z) + b(z) u of an n-chain whose state is measured as
    ``x`` / ``xdot``: a pure chain by default (a = 0, b = b0). Subclasses override
    :meth:`evaluate` for a nonlinear nominal model or other measurements."""

    n: int
    b0: float = 1.0

    def evaluate(self, meas: dict[str, np.ndarray], ref) -> tuple[np.ndarray, ...]:
        """(z (N, n), ż_n (N,), a (N,), b (N,)) from the measurement and the reference."""
        z = meas["x"] - np.asarray(ref[0], dtype=float)
        nb = z.shape[0]
        return z, meas["xdot"][:, -1], np.zeros(nb), np.full(nb, self.b0)


def _check(name: str, k, alpha, n: int) -> tuple[np.ndarray, np.ndarray]:
    k = np.asarray(k, dtype=float).reshape(-1)
    if k.shape != (n,) or not np.all(np.isfinite(k)) or np.any(k <= 0):
        raise ConfigError(f"{name}.k must be {n} positive gains, got {k.tolist()}")
    a = defoort_exponents(0.75, n) if alpha is None else np.asarray(alpha, dtype=float).reshape(-1)
    if a.shape != (n,) or np.any(a <= 0) or np.any(a >= 1):
        raise ConfigError(f"{name}.alpha must be {n} exponents in (0, 1), got {a.tolist()}")
    return k, a


class _ChainISM(Controller):
    """Shared part: the nominal control (3.9) and the integral surface (3.10)."""

    name = "ism"

    def __init__(self, dt: float, model: ChainModel, k, alpha=None) -> None:
        super().__init__(dt)
        self.model = model
        self.k, self.alpha = _check(self.name, k, alpha, model.n)
        self._sig: dict[str, np.ndarray] = {}

    def w_nom(self, z: np.ndarray) -> np.ndarray:
        """(3.9): −Σ k_i sign(z_i)|z_i|^{α_i}, (N,)."""
        return -np.sum(self.k * spow(z, self.alpha), axis=1)


    def _reset_surface(self, z: np.ndarray) -> None:
        self.zn0 = z[:, -1].copy()
        self.I = np.zeros(z.shape[0])                 # ∫ w_nom dt
        self.w_prev = None

    def _surface(self, z: np.ndarray, w: np.ndarray) -> np.ndarray:
        return z[:, -1] - self.zn0 - self.I              # (3.10)

    def _advance_integral(self, w: np.ndarray) -> None:
        self.I = self.I + self.dt * w

    def signals(self) -> dict[str, np.ndarray]:
        return {k: v[:, None] for k, v in self._sig.items()}


class IntegralSMC(_ChainISM):
    """Defoort et al.'s integral SMC (3.13): u = b⁻¹(−a + w_nom − G sign s); G > |ΔF| rejects
    the matched uncertainty, with the discontinuity on u itself (chattering)."""

    name = "defoort"

    def __init__(self, dt: float, model: ChainModel, *, k, G: float, alpha=None) -> None:
        super().__init__(dt, model, k, alpha)
        if not (np.isfinite(G) and G >= 0):
            raise ConfigError(f"defoort.G must be >= 0, got {G!r}")
        self.G = float(G)

    def reset(self, t: float, meas, ref) -> np.ndarray:
        z = self.model.evaluate(meas, ref)[0]
        self._reset_surface(z)
        return self.update(t, meas, ref, first=True)

    def update(self, t: float, meas, ref, first: bool = False) -> np.ndarray:
        z, _, a, b = self.model.evaluate(meas, ref)
        w = self.w_nom(z)
        s = self._surface(z, w)
        u = (-a + w - self.G * np.sign(s)) / b                                  # (3.13)
        if not first:
            self._advance_integral(w)
        self._sig = {"s": s, "w_nom": w}
        return u[:, None]


class AdaptiveIntegralSMC(_ChainISM):
    """The proposed adaptive integral chattering-free SMC (3.17), (3.22), (3.25).

    Parameters: k, alpha (3.9); kappa (3.17); nu [1/s per unit |σ|] the adaptation rate (3.23);
    T0 = T̂(0); epsilon the dead zone (3.25); u0 the initial control.
    """

    name = "adaptive-ism"

    def __init__(self, dt: float, model: ChainModel, *, k, kappa: float, nu: float, T0: float = 0.0,
                 epsilon: float = 0.0, u0: float = 0.0, alpha=None) -> None:
        super().__init__(dt, model, k, alpha)
        for key, v in (("kappa", kappa), ("nu", nu), ("T0", T0), ("epsilon", epsilon)):
            if not (np.isfinite(v) and v >= 0):
                raise ConfigError(f"adaptive-ism.{key} must be >= 0, got {v!r}")
        self.kappa, self.nu, self.T0, self.eps, self.u0 = float(kappa), float(nu), float(T0), float(epsilon), float(u0)

    def reset(self, t: float, meas, ref) -> np.ndarray:
        z = self.model.evaluate(meas, ref)[0]
        nb = z.shape[0]
        self._reset_surface(z)
        self.T = np.full(nb, self.T0)
        self.u = np.full(nb, self.u0)
        self._prev = None
        self._sig = {}
        return self.u[:, None].copy()

    def update(self, t: float, meas, ref) -> np.ndarray:
        z, zn_dot, a, b = self.model.evaluate(meas, ref)
        w = self.w_nom(z)
        s = self._surface(z, w)
        sdot = zn_dot - w                                 # (3.11)
        sigma = sdot + self.kappa * s                     # (3.17)
        if self._prev is None:
            a_dot = b_dot = w_dot = np.zeros_like(w)
        else:
            a0, b0, w0 = self._prev
            a_dot, b_dot, w_dot = (a - a0) / self.dt, (b - b0) / self.dt, (w - w0) / self.dt
        self._prev = (a, b, w)
        udot = -(a_dot + b_dot * self.u - w_dot + self.kappa * sdot + self.T * np.sign(sigma)) / b   # (3.22)
        self._sig = {"s": s, "sigma": sigma, "T_hat": self.T.copy(), "w_nom": w}
        self.T = self.T + self.dt * self.nu * np.abs(sigma) * (np.abs(sigma) >= self.eps)   # (3.23), (3.25)
        self._advance_integral(w)
        self.u = self.u + self.dt * udot
        return self.u[:, None].copy()


@dataclass(frozen=True)
class PendulumModel(ChainModel):
    """The nominal (3.27) without Δ for tracking x_d (section 3.4.2): z = [x1 − x_d, x2 − ẋ_d],
    ż2 = f(x) − ẍ_d + g(x) u, so a = f(x) − ẍ_d and b = g(x). ``drift_and_gain`` maps the
    state x (N, 2) to (f, g) of the controller's *nominal* model (the scenario binds it to the
    nominal parameters; the controller never sees the actual plant's)."""

    drift_and_gain: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None

    def evaluate(self, meas, ref):
        x = np.concatenate([meas["q"], meas["qdot"]], axis=1)
        xd, xd1, xd2 = (float(ref[i][0]) for i in range(3))
        z = np.stack([x[:, 0] - xd, x[:, 1] - xd1], axis=1)
        f, g = self.drift_and_gain(x)
        return z, meas["qddot"][:, 0] - xd2, f - xd2, g
