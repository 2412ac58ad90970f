"""Defoort et al.'s higher-order sliding mode baseline (thesis refs [4], [61], [62]).

A finite-time nominal law u_nom (5.23)-(5.24) on the chain of integrators, plus a
discontinuous part on the integral sliding variable σ = e^{(n-1)} − ∫u_nom, realised with the
super-twisting form the thesis prints (5.26): u_disc = −ζ∫sign(σ) − ϑ|σ|^{1/2}sign(σ).

- :class:`DefoortChain`: a chain of n integrators with u entering the last (section 5.3).
- :class:`DefoortManipulator`: the manipulator version after Fig. 5.10,
  τ = M0 q̈_d + C0 q̇ + G0 + M0 u_nom + M0 u_disc with s = ė − ∫u_nom.
Integrals are accumulated at the control rate (rectangle rule, sample then increment).

Equations (section 5.3; :class:`DefoortManipulator` uses the same u_nom and u_disc per joint)
-------------------------------------------------------------------------------------------
(5.22)  u = u_nom + u_disc: ``u = u_nom + self.twist(sigma)`` in ``DefoortChain.update``
(5.23)  u_nom = −Σ k_i sign(x_i)|x_i|^{α_i}: ``DefoortChain._u_nom``
(5.24)  α_{i−1} = α_i α_{i+1}/(2α_{i+1} − α_i), α_{n+1} = 1: :func:`defoort_exponents`
(5.25)  n = 3: k = (1, 1.5, 1.5), α = (1/2, 3/5, 3/4) from α3 = 3/4: the ``DefoortChain`` defaults;
        σ = x3 − ∫u_nom: ``sigma`` in ``DefoortChain.update``
(5.26)  u_disc = −ζ∫sign(σ) − ϑ|σ|^{1/2} sign(σ): :class:`_TwistingPart`, ``DefoortManipulator.law``
"""

from __future__ import annotations

import numpy as np

from mjsmc.controllers.base import Controller, spow
from mjsmc.errors import ConfigError


def defoort_exponents(alpha_n: float, n: int) -> np.ndarray:
    """α_1..α_n of (5.24): α_{i-1} = α_i α_{i+1} / (2α_{i+1} − α_i), α_{n+1} = 1."""
    a = np.empty(n + 1)
    a[n], a[n - 1] = 1.0, alpha_n
    for i in range(n - 1, 0, -1):
        a[i - 1] = a[i] * a[i + 1] / (2 * a[i + 1] - a[i])
    return a[:n]


class _TwistingPart:
    """u_disc = −ζ∫sign(σ) − ϑ|σ|^{1/2} sign(σ) with the integral accumulated at rate 1/dt."""

    def __init__(self, zeta, vartheta, dt: float) -> None:
        self.zeta, self.vartheta, self.dt = np.asarray(zeta, float), np.asarray(vartheta, float), dt
        if np.any(self.zeta < 0) or np.any(self.vartheta < 0):
            raise ConfigError(f"controller.zeta and controller.vartheta must be >= 0, got {zeta!r}, {vartheta!r}")

    def reset(self, shape) -> None:
        self.w = np.zeros(shape)

    def __call__(self, sigma: np.ndarray) -> np.ndarray:
        u = -self.zeta * self.w - self.vartheta * spow(sigma, 0.5)
        self.w = self.w + self.dt * np.sign(sigma)
        return u


class DefoortChain(Controller):
    """Defoort's third-order SM for the triple integrator (5.22)-(5.26).

    Parameters: k (n,) gains of u_nom, alpha (n,) exponents (default from (5.24) with
    α_n = 3/4), zeta, vartheta of (5.26). Measures the full state x (stabilisation to x_d).
    """

    name = "defoort"

    def __init__(self, dt: float, *, k=(1.0, 1.5, 1.5), alpha=None, zeta=100.0, vartheta=5.0) -> None:
        super().__init__(dt)
        self.k = np.asarray(k, dtype=float)
        n = self.k.size
        self.alpha = defoort_exponents(0.75, n) if alpha is None else np.asarray(alpha, dtype=float)
        self.twist = _TwistingPart(zeta, vartheta, dt)
        self._sig: dict[str, np.ndarray] = {}

    def _u_nom(self, e: np.ndarray) -> np.ndarray:
        return -np.sum(self.k * spow(e, self.alpha), axis=1, keepdims=True)   # (5.23)

    def reset(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        nb = meas["x"].shape[0]
        self.z = np.zeros((nb, 1))
        self.twist.reset((nb, 1))
        return np.zeros((nb, 1))

    def update(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        e = meas["x"] - ref[0]
        u_nom = self._u_nom(e)
        sigma = e[:, -1:] - self.z                      # σ = x_n − ∫u_nom
        u = u_nom + self.twist(sigma)
        self.z = self.z + self.dt * u_nom
        self._sig = {"sigma": sigma, "u_nom": u_nom}
        return u

    def signals(self) -> dict[str, np.ndarray]:
        return self._sig


class DefoortManipulator(Controller):
    """Defoort's controller for an n-link arm, as given after Fig. 5.10.

    u_nom = −k1|e|^{α1}sign(e) − k2|ė|^{α2}sign(ė); s = ė − ∫u_nom;
    τ = M0 q̈_d + C0 q̇ + G0 + M0 (u_nom + u_disc).
    Parameters k1 = 40, k2 = 17, α1 = 3/5, α2 = 3/4, ζ = 15, ϑ = 1 (section 5.4.2).
    """

    name = "defoort"

    def __init__(self, nominal, dt: float, *, k1=40.0, k2=17.0, alpha1=0.6, alpha2=0.75,
                 zeta=15.0, vartheta=1.0) -> None:
        super().__init__(dt)
        self.nominal = nominal
        self.k1, self.k2 = np.asarray(k1, float), np.asarray(k2, float)
        self.alpha1, self.alpha2 = float(alpha1), float(alpha2)
        for key, v in (("alpha1", alpha1), ("alpha2", alpha2)):
            if not 0 < v <= 1:
                raise ConfigError(f"controller.{key} must lie in (0, 1], got {v!r}")
        self.twist = _TwistingPart(zeta, vartheta, dt)
        self._sig: dict[str, np.ndarray] = {}

    def reset(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        q = meas["q"]
        self.z = np.zeros_like(q)        # ∫u_nom
        self.w = np.zeros_like(q)        # ∫sign(s)
        return self.law(meas, ref, self.z, self.w)[0]

    def law(self, meas: dict[str, np.ndarray], ref: np.ndarray, z: np.ndarray, w: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """τ and the rates ż = u_nom, ẇ = sign(s) of the two integrals, at one instant. Pure."""
        nom = self.nominal
        q, qdot = meas["q"], meas["qdot"]
        e, edot = q - ref[0], qdot - ref[1]
        u_nom = -self.k1 * spow(e, self.alpha1) - self.k2 * spow(edot, self.alpha2)
        s = edot - z
        u_disc = -self.twist.zeta * w - self.twist.vartheta * spow(s, 0.5)
        tau = np.einsum("nij,nj->ni", nom.M(q), ref[2] + u_nom + u_disc) + nom.bias(q, qdot)
        return tau, u_nom, np.sign(s), {"s": s, "u_nom": u_nom, "u_disc": u_disc}

    def update(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        tau, zdot, wdot, self._sig = self.law(meas, ref, self.z, self.w)
        self.z = self.z + self.dt * zdot
        self.w = self.w + self.dt * wdot
        return tau

    def signals(self) -> dict[str, np.ndarray]:
        return self._sig
