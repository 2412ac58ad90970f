"""Terminal sliding mode controllers of thesis Chapter 5.

- :class:`AdaptiveTSM`: the proposed chattering-free adaptive TSM for n-link manipulators,
  eqs (5.33)-(5.44) with the dead zone (5.43). The discontinuity acts on τ̇; τ is its
  integral, computed at the control rate.
- :class:`AdaptiveTSMLinear`: the same law for ẋ = f(x) + B u + uncertainty, eqs (5.4)-(5.20)
  (used for the triple integrator of section 5.3).
- :class:`FengNTSM`: Feng et al.'s nonsingular TSM baseline (5.45)-(5.46), with its bounds
  ρ0, ρ1, ρ2 as stated parameters.

Every ambiguity resolved here is listed in docs/thesis-notes.md.

Equations (one per line; "not computed" marks the derivation and proof steps of the ranges)
-------------------------------------------------------------------------------------------
:class:`AdaptiveTSMLinear` (section 5.2), in ``AdaptiveTSMLinear.rates`` and ``update``:

(5.1)   ẋ = f(x) + Δf + d + B u: the plant form assumed; f(x) = A x, so ḟ = A ẋ (``fdot``)
(5.2)   e = x − x_d: ``e`` in ``rates``
(5.3)   ‖e‖ → 0: the control objective, not computed
(5.4)   s = cᵀe: ``s = _rows(e, self.cT)``
(5.5)   Hurwitz polynomial of the rows of c: a design condition on ``c``, not computed
(5.6)   ṡ = cᵀ(ẋ − ẋ_d): ``sdot``
(5.7)   ṡ with the plant (5.1) substituted: derivation, not computed
(5.8)   s̈ = cᵀ(ḟ + Δḟ + ḋ + B u̇ − ẍ_d): derivation, not computed (u̇ (5.12) is built from it)
(5.9)   σ = s + β ṡ^{p/q}: ``sigma``; p, q odd with 1 < p/q < 2 by ``check_odd_ratio``
(5.10)  σ̇ = β(p/q)ṡ^{p/q−1}(s̈ + β⁻¹(q/p)ṡ^{2−p/q}): derivation, not computed
(5.11)  ‖cᵀ(Δḟ + ḋ)‖ ≤ Σ B̄_i‖x‖^i, used with r = 1: ``rho = B[:, 0] + B[:, 1] * xn``
(5.12)  u̇ = −(cᵀB)⁻¹[cᵀḟ + β⁻¹(q/p)ṡ^{2−p/q} + ρ sign σ + K†σ − cᵀẍ_d]: ``udot`` (``bracket``)
(5.13)  u = ∫u̇ dτ with the estimates B̂_i: ``self.u + self.dt * udot`` in ``update``
(5.14)  B̂̇0 = (1/ν0)(p/q)‖β‖ ‖|ṡ|^{p/q−1}σ‖: ``Bdot[:, 0]`` (``gamma`` folds (1/ν0)(p/q)‖β‖)
(5.15)  B̂̇1 = (1/ν1)(p/q)‖β‖ ‖|ṡ|^{p/q−1}σ‖ ‖x‖: ``Bdot[:, 1]``
(5.16)  Lyapunov function V(t) of the proof: not computed
(5.17)  V̇ ≤ −K†‖σ‖ (proof step): not computed
(5.18)  reaching time t_f of s after σ = 0: not computed
(5.19)  B̂̇0 with the dead zone ‖σ‖ < ε: ``active`` in ``rates``
(5.20)  B̂̇1 with the dead zone ‖σ‖ < ε: ``active`` in ``rates``

:class:`AdaptiveTSM` (section 5.4), in ``AdaptiveTSM.rates`` and ``update``:

(5.28)  M0 q̈ + C0 q̇ + G0 = τ + τ_d + F: the controller's model ``nominal`` (M0, C0, G0)
(5.30)  ë = M0⁻¹[τ − C0q̇ − G0] − q̈_d, nominal part: ``qddot_nom`` (used in u̇0 (5.38))
(5.31)  d/dt ë with the lumped F̄: derivation, not computed
(5.32)  ‖F̄‖ ≤ B̄0 + B̄1‖q‖ + B̄2‖q̇‖²: the bound ``rho`` estimated by B̂0, B̂1, B̂2
(5.33)  s = ė + c e: ``s``
(5.34)  ṡ = ë + c ė: ``sdot`` (s̈ is not formed: it enters through u̇0 only)
(5.35)  σ = s + β ṡ^{p/q}: ``sigma``
(5.36)  σ̇ = β(p/q)ṡ^{p/q−1}(s̈ + (q/p)β⁻¹ṡ^{2−p/q}): derivation, not computed
(5.37)  τ̇ = u̇0 + u̇1: ``taudot`` (their M0 products formed as one); τ_k = τ_{k−1} + h τ̇_k in ``update``
(5.38)  u̇0 = M0 d/dt q̈_d + d/dt(C0q̇ + G0) − (q/p)β⁻¹M0ṡ^{2−p/q} − cM0ë − M0(M0⁻¹)˙(…): in ``taudot``
(5.39)  u̇1 with the known bounds B̄_i: (5.44) with gamma = 0 (B̂ stays at B0)
(5.40)  B̂̇0 = (1/ν0)(p/q)‖β‖ ‖|ṡ|^{p/q−1}σ‖: ``Bdot[:, 0]`` (``gamma[0]`` = (1/ν0)(p/q))
(5.41)  B̂̇1 = (1/ν1)(p/q)‖β‖ ‖|ṡ|^{p/q−1}σ‖ ‖q‖: ``Bdot[:, 1]``
(5.42)  B̂̇2 = (1/ν2)(p/q)‖β‖ ‖|ṡ|^{p/q−1}σ‖ ‖q̇‖²: ``Bdot[:, 2]``
(5.43)  the dead zone, B̂̇_i = 0 while ‖σ‖ < ε: ``w`` set to 0 there
(5.44)  u̇1 = −K†M0σ − M0(B̂0 + B̂1‖q‖ + B̂2‖q̇‖²) sign σ: the ``K * sigma`` and ``rho`` terms of ``taudot``

:class:`FengNTSM` (section 5.4.1), in ``FengNTSM._law``:

(5.29)  ‖F‖ ≤ ρ0 + ρ1‖q‖ + ρ2‖q̇‖²: ``bound``
(5.45)  τ = C0q̇ + G0 + M0q̈_d + u_a + u_b: ``tau``
(5.46)  u_a = −(q/p)M0β⁻¹ė^{2−p/q} and u_b: ``ua``, ``ub`` (‖X‖² in u_b, see the class docstring)
"""

from __future__ import annotations

import numpy as np

from mjsmc.controllers.base import Controller, check_odd_ratio, positive_vector, spow
from mjsmc.controllers.derivatives import AccelerationSource
from mjsmc.errors import ConfigError
from mjsmc.rowops import row_dot as _dot
from mjsmc.rowops import row_norm as _norm
from mjsmc.rowops import rows_times_2d as _rows

TAU0_MODES = ("equivalent", "gravity", "zero")


def _mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched matrix-vector product (N, n, n) x (N, n) or (n,) -> (N, n)."""
    return (A @ x[..., None])[..., 0]


def _model_terms(nominal, q: np.ndarray, qdot: np.ndarray, qddot: np.ndarray, tau: np.ndarray):
    """(M0, M0⁻¹(τ − C0q̇ − G0), Ṁ0, d/dt(C0q̇ + G0)): the nominal model's fused ``terms`` where it
    has one (shared trigonometry), else its separate methods."""
    terms = getattr(nominal, "terms", None)
    if terms is not None:
        return terms(q, qdot, qddot, tau)
    return (nominal.M(q), nominal.forward_accel(q, qdot, tau), nominal.Mdot(q, qdot),
            nominal.bias_dot(q, qdot, qddot))


class AdaptiveTSM(Controller):
    """Chattering-free adaptive terminal sliding mode control of a manipulator (5.33)-(5.44).

    Parameters
    ----------
    nominal : the controller's model M0, C0, G0 (e.g. ``TwoLinkDynamics(NOMINAL)``).
    dt : control period [s].
    c : linear surface gains (5.33) [1/s].
    beta : NTSM gains (5.35) [s^(p/q)·...]; ‖β‖ in (5.40)-(5.42) is the spectral norm max|β_i|.
    p, q : positive odd integers with 1 < p/q < 2 (5.9).
    K : K† (5.39) [1/s].
    gamma : adaptation gains of B̂0, B̂1, B̂2, i.e. (1/ν_i)(p/q) of (5.40)-(5.42).
    B0 : initial B̂0, B̂1, B̂2.
    epsilon : dead-zone width on ‖σ‖ (5.43).
    tau0 : initial torque τ(0): ``equivalent`` (the nominal torque that makes ṡ(0) = 0),
        ``gravity`` (G0(q(0))) or ``zero``.
    derivative : source of q̈ (``exact``, ``nominal``, ``difference``; controllers.derivatives).
    """

    name = "atsm"

    def __init__(self, nominal, dt: float, *, c=45.0, beta=0.023, p: int = 5, q: int = 3, K=60.0,
                 gamma=(1.74, 1.45, 3.30), B0=(1.0, 1.0, 1.0), epsilon: float = 0.01,
                 tau0: str = "equivalent", derivative: str = "exact", n: int = 2) -> None:
        super().__init__(dt)
        self.nominal = nominal
        self.r = check_odd_ratio(p, q, name="controller")
        self.c = positive_vector(c, n, "controller.c")
        self.beta = positive_vector(beta, n, "controller.beta")
        self.K = positive_vector(K, n, "controller.K")
        self.gamma = np.asarray(gamma, dtype=float)
        self.B_init = np.asarray(B0, dtype=float)
        if self.gamma.shape != (3,) or np.any(self.gamma < 0):
            raise ConfigError(f"controller.gamma must be 3 non-negative values, got {gamma!r}")
        if self.B_init.shape != (3,) or np.any(self.B_init < 0):
            raise ConfigError(f"controller.B0 must be 3 non-negative values, got {B0!r}")
        if not epsilon >= 0:
            raise ConfigError(f"controller.epsilon must be >= 0, got {epsilon!r}")
        if tau0 not in TAU0_MODES:
            raise ConfigError(f"controller.tau0 must be one of {', '.join(TAU0_MODES)}, got {tau0!r}")
        self.epsilon, self.tau0_mode = float(epsilon), tau0
        self.accel = AccelerationSource(derivative, nominal, dt)
        self.beta_norm = float(np.max(self.beta))
        self._sig: dict[str, np.ndarray] = {}

    def reset(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        q, qdot = meas["q"], meas["qdot"]
        nb = q.shape[0]
        self.B = np.tile(self.B_init, (nb, 1))
        self.accel.reset()
        if self.tau0_mode == "zero":
            tau = np.zeros_like(q)
        elif self.tau0_mode == "gravity":
            tau = self.nominal.gravity(q)
        else:  # nominal computed torque giving ë = -c ė, i.e. ṡ(0) = 0 on the nominal model
            edot = qdot - ref[1]
            tau = _mv(self.nominal.M(q), ref[2] - self.c * edot) + self.nominal.bias(q, qdot)
        self.tau = tau
        return tau.copy()

    def rates(self, meas: dict[str, np.ndarray], ref: np.ndarray, tau: np.ndarray, B: np.ndarray,
              qddot: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """τ̇ (5.37) and B̂̇ (5.43) at one instant, given the held torque τ, the estimates B̂ and
        the acceleration q̈; also the internal signals. Pure: no state is changed."""
        r = self.r
        q, qdot = meas["q"], meas["qdot"]
        e, edot, eddot = q - ref[0], qdot - ref[1], qddot - ref[2]
        s = edot + self.c * e                            # (5.33)
        sdot = eddot + self.c * edot                     # (5.34)
        abs_sdot, sign_sdot = np.abs(sdot), np.sign(sdot)     # spow(ṡ, a) = sign ṡ |ṡ|^a, shared
        sigma = s + self.beta * (sign_sdot * abs_sdot ** r)  # (5.35)
        M0, qddot_nom, M0dot, bias_dot = _model_terms(self.nominal, q, qdot, qddot, tau)
        qn, qdn2 = _norm(q), _dot(qdot, qdot)
        rho = B[:, 0] + B[:, 1] * qn + B[:, 2] * qdn2
        # (5.37) = (5.38) + (5.44): every M0 product of u̇0 and u̇1 as one; -M0 (M0⁻¹)˙ x = Ṁ0 M0⁻¹ x,
        # and c, β⁻¹ act before M0 (they are diagonal)
        taudot = (_mv(M0, ref[3] - sign_sdot * abs_sdot ** (2.0 - r) / (r * self.beta) - self.c * eddot
                      - self.K * sigma - rho[:, None] * np.sign(sigma))
                  + bias_dot + _mv(M0dot, qddot_nom))
        # adaptation (5.40)-(5.43): ‖β‖ ‖|ṡ|^{p/q-1} σ‖ [1, ‖q‖, ‖q̇‖²], frozen inside the dead zone
        w = self.beta_norm * _norm(abs_sdot ** (r - 1.0) * sigma)
        w[_norm(sigma) < self.epsilon] = 0.0
        Bdot = np.empty_like(B)
        Bdot[:, 0], Bdot[:, 1], Bdot[:, 2] = w, w * qn, w * qdn2
        Bdot *= self.gamma
        return taudot, Bdot, {"s": s, "sigma": sigma, "s_dot": sdot, "B_hat": B, "tau_dot": taudot}

    def update(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        tau = self.tau                                   # the torque held at t_k^-
        taudot, Bdot, self._sig = self.rates(meas, ref, tau, self.B, self.accel(meas, tau))
        self.B = self.B + self.dt * Bdot
        self.tau = tau + self.dt * taudot                # τ_k = τ_{k-1} + h τ̇_k (direct feedthrough)
        return self.tau.copy()

    def signals(self) -> dict[str, np.ndarray]:
        return self._sig

    def channel_names(self) -> dict[str, list[str]]:
        return {"ctrl/B_hat": ["B0", "B1", "B2"]}


class AdaptiveTSMLinear(Controller):
    """The adaptive TSM (5.9)-(5.20) for ẋ = A x + B u + matched uncertainty.

    Uses f(x) = A x (so ḟ = A ẋ), s = cᵀe (5.4), σ = s + β ṡ^{p/q} (5.9), the control law
    (5.13) and the dead-zone adaptation (5.19)-(5.20) with r = 1 (B̂0 + B̂1‖x‖).

    Parameters
    ----------
    A, B : the nominal model matrices (n, n), (n, m).
    c : surface coefficients, (n,) for m = 1 (s = Σ c_i e_i) or (m, n).
    beta, K : β (5.9) and K† (5.12), per sliding variable.
    gamma : (2,) adaptation gains of B̂0, B̂1 ((1/ν_i)(p/q)‖β‖ folded in, as printed in 5.3).
    B0 : (2,) initial B̂0, B̂1.
    derivative : ``exact`` (the plant's true ẋ) or ``nominal`` (A x + B u).
    """

    name = "atsm"

    def __init__(self, A, B, dt: float, *, c, beta=1.0, p: int = 5, q: int = 3, K=15.0,
                 gamma=(1.51, 1.71), B0=(0.0, 0.0), epsilon: float = 0.01, derivative: str = "exact") -> None:
        super().__init__(dt)
        self.A = np.asarray(A, dtype=float)
        self.Bm = np.asarray(B, dtype=float).reshape(self.A.shape[0], -1)
        self.cT = np.atleast_2d(np.asarray(c, dtype=float))
        m = self.Bm.shape[1]
        cB = self.cT @ self.Bm
        if self.cT.shape != (m, self.A.shape[0]) or abs(np.linalg.det(cB)) < 1e-12:
            raise ConfigError(f"controller.c gives a singular cᵀB = {cB.tolist()}")
        self.cB_inv = np.linalg.inv(cB)
        self.r = check_odd_ratio(p, q, name="controller")
        self.beta = positive_vector(beta, m, "controller.beta")
        self.K = positive_vector(K, m, "controller.K")
        self.gamma = np.asarray(gamma, dtype=float)
        self.B_init = np.asarray(B0, dtype=float)
        if derivative not in ("exact", "nominal"):
            raise ConfigError(f"unknown derivative source {derivative!r} for a state-space plant; choose exact or nominal")
        self.derivative, self.epsilon = derivative, float(epsilon)
        self._sig: dict[str, np.ndarray] = {}

    def reset(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        nb = meas["x"].shape[0]
        self.B = np.tile(self.B_init, (nb, 1))
        self.u = np.zeros((nb, self.Bm.shape[1]))
        return self.u.copy()

    def rates(self, meas: dict[str, np.ndarray], ref: np.ndarray, u: np.ndarray, B: np.ndarray,
              xdot: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """u̇ (5.13) and B̂̇ (5.19)-(5.20) at one instant, given the held u, B̂ and ẋ. Pure."""
        x, r = meas["x"], self.r
        e, edot = x - ref[0], xdot - ref[1]
        s = _rows(e, self.cT)                             # (5.4)
        sdot = _rows(edot, self.cT)                       # (5.6)
        sigma = s + self.beta * spow(sdot, r)             # (5.9)
        fdot = _rows(xdot, self.A)                        # d/dt f(x) for f = A x
        xn = _norm(x)
        rho = B[:, 0] + B[:, 1] * xn
        bracket = (_rows(fdot, self.cT) + spow(sdot, 2.0 - r) / (r * self.beta) + rho[:, None] * np.sign(sigma)
                   + self.K * sigma - _rows(ref[2], self.cT))
        udot = -_rows(bracket, self.cB_inv)               # (5.12)-(5.13)
        w = _norm(np.abs(sdot) ** (r - 1.0) * sigma)
        active = _norm(sigma) >= self.epsilon             # dead zone (5.19)-(5.20)
        Bdot = self.gamma * (w * active)[:, None] * np.stack([np.ones_like(xn), xn], axis=1)
        return udot, Bdot, {"s": s, "sigma": sigma, "s_dot": sdot, "B_hat": B}

    def update(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        x = meas["x"]
        xdot = meas["xdot"] if self.derivative == "exact" else _rows(x, self.A) + _rows(self.u, self.Bm)
        udot, Bdot, self._sig = self.rates(meas, ref, self.u, self.B, xdot)
        self.B = self.B + self.dt * Bdot
        self.u = self.u + self.dt * udot
        return self.u.copy()

    def signals(self) -> dict[str, np.ndarray]:
        return self._sig

    def channel_names(self) -> dict[str, list[str]]:
        return {"ctrl/B_hat": ["B0", "B1"]}


class FengNTSM(Controller):
    """Feng, Yu & Man's nonsingular TSM for manipulators, thesis eqs (5.45)-(5.46).

    s = e + β ė^{p/q};  τ = C0 q̇ + G0 + M0 q̈_d + u_a + u_b with
    u_a = -(q/p) M0 β⁻¹ ė^{2-p/q} and
    u_b = -(p/q) Xᵀ/‖X‖² · ‖s‖ ‖β D M0⁻¹‖ (ρ0 + ρ1‖q‖ + ρ2‖q̇‖²),  X = sᵀ β D M0⁻¹,
    D = diag(|ė|^{p/q-1}). The squared ‖X‖ in the denominator restores Feng's form (the
    extraction printed ‖X‖, which does not dominate ρ near s = 0; docs/thesis-notes.md).

    Parameters
    ----------
    nominal : the controller's model M0, C0, G0.
    beta : NTSM gains (per joint).  p, q : odd integers, 1 < p/q < 2.
    rho : (ρ0 [N·m], ρ1 [N·m/rad], ρ2 [N·m·s²/rad²]) bound (5.29) on the lumped uncertainty.
    delta : floor on ‖X‖² [same units] to keep u_b finite where X = 0 (at s = 0 or ė = 0).
    """

    name = "feng"

    def __init__(self, nominal, dt: float, *, beta=0.1, p: int = 5, q: int = 3, rho=(16.0, 0.0, 0.51),
                 delta: float = 1e-12, n: int = 2) -> None:
        super().__init__(dt)
        self.nominal = nominal
        self.r = check_odd_ratio(p, q, name="controller")
        self.beta = positive_vector(beta, n, "controller.beta")
        self.rho = np.asarray(rho, dtype=float)
        if self.rho.shape != (3,) or np.any(self.rho < 0):
            raise ConfigError(f"controller.rho must be 3 non-negative values, got {rho!r}")
        self.delta = float(delta)
        self._sig: dict[str, np.ndarray] = {}

    def _law(self, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        nom, r = self.nominal, self.r
        q, qdot = meas["q"], meas["qdot"]
        e, edot = q - ref[0], qdot - ref[1]
        s = e + self.beta * spow(edot, r)
        M0, M0inv = nom.M(q), nom.Minv(q)
        ua = -_mv(M0, spow(edot, 2.0 - r) / (r * self.beta))
        BDM = (self.beta * np.abs(edot) ** (r - 1.0))[:, :, None] * M0inv        # β D M0⁻¹
        X = np.einsum("ni,nij->nj", s, BDM)
        bound = self.rho[0] + self.rho[1] * _norm(q) + self.rho[2] * _norm(qdot) ** 2
        gain = r * _norm(s) * np.linalg.norm(BDM, ord=2, axis=(1, 2)) * bound
        ub = -X * (gain / np.maximum(np.sum(X * X, axis=1), self.delta))[:, None]
        tau = nom.bias(q, qdot) + _mv(M0, ref[2]) + ua + ub
        self._sig = {"s": s, "u_b": ub}
        return tau

    def reset(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        return self._law(meas, ref)

    def update(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        return self._law(meas, ref)

    def signals(self) -> dict[str, np.ndarray]:
        return self._sig
