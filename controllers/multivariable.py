"""Adaptive chattering-free sliding mode control of thesis Chapter 4 (sections 4.2-4.3).

One single-input subsystem Ė = A E + B u + ΔF (regular form (4.2), (4.41)-(4.42)):

- surface s = c E (4.3), (4.43), or the PI surface s = c E + c3 ∫e1 dτ (4.67), where e1 are
  the first len(c3) components of E;
- σ = ṡ + κ s (4.15), (4.47);
- u̇ = −(cB)⁻¹[(cA² + κcA)E + (cAB + κcB)u + c3 ė1 + κ c3 e1 + k1 σ + T̂ sign σ] (4.22), (4.53),
  (4.73); u is its integral at the control rate, so u is continuous;
- T̂̇ = (1/γ)|σ| outside the dead zone |σ| < ε (4.55)-(4.57), (4.75)-(4.77).

:class:`AdaptiveSMCLaw` is that law on (E, Ė) arrays with a leading batch axis, reusable by any
plant that supplies its error state; :class:`FirstOrderSMCLaw` is the sign-switching first-order
SMC on the same surface, the chattering reference.

Equations (one per line; "not computed" marks the proof steps inside the ranges above)
--------------------------------------------------------------------------------------
Section 4.2, the law of :class:`AdaptiveSMCLaw` (``rates`` and ``step``):

(4.2)   regular form of ẋ = Ax + Bu + f: the form the nominal (A, B) is given in, not computed
(4.3)   s = c x: ``_surface``
(4.12)  ṡ = c(Ax + Bu + f): ``sd`` (sdot ``exact``: c Ė measured; ``nominal``: c ``Edot_nom``)
(4.15)  σ = ṡ + κ s: ``sigma``
(4.17)  σ̇ expanded: its known coefficients cA² + κcA and cAB + κcB are ``_gE`` and ``_gu``
(4.18)  reaching law σ̇ = −k1σ − k2 sign σ: the gains ``k1`` and T̂ in ``udot``
(4.19)  u̇ with a fixed k2: ``udot`` with rate = 0 (T̂ stays at T0 = k2)
(4.22)  u̇ = −(cB)⁻¹[(cA² + κcA)x + (cAB + κcB)u + k1σ + T̂ sign σ]: ``udot``
(4.23)  T̂̇ = (1/γ)|σ|: ``Tdot`` (epsilon = 0)
(4.25)  T̂̇ with the dead zone |σ| < ε: ``Tdot``

Section 4.3, the TRMS (:class:`TwinRotorSMC`, one :class:`AdaptiveSMCLaw` per subsystem):

(4.30)  pseudo-decoupled subsystems ẋ_h, ẋ_v: one law per subsystem in ``TwinRotorSMC.laws``
(4.40)  error vectors e = z − r: ``TwinRotorSMC.errors``
(4.41)  Ė_v = A_v E_v + B_v u_v + ΔF_v: the vertical law's (A, B); ``Edot_nom`` in ``step``
(4.42)  Ė_h = A_h E_h + B_h u_h + ΔF_h: the horizontal law's (A, B); ``Edot_nom`` in ``step``
(4.43)  s_h = c_h E_h: ``_surface`` (c3 None)
(4.44)  ṡ_h = c_h Ė_h: ``sd``
(4.45)  s̈_h expanded: derivation, not computed
(4.46)  ẏ1 = y2, ẏ2 = F + G v_h (chain of integrators in u̇_h): derivation, not computed
(4.47)  σ_h = ṡ_h + κ_h s_h: ``sigma``
(4.48)  σ̇_h = ẏ2 + κ_h ẏ1: derivation, not computed
(4.49)  ẏ1, ẏ2 substituted: derivation, not computed
(4.50)  σ̇_h expanded: the coefficients ``_gE``, ``_gu``
(4.51)  reaching law σ̇_h = −k1h σ_h − k2h sign σ_h: ``k1`` and T̂ in ``udot``
(4.52)  u̇_h with a fixed k2h: ``udot`` with rate = 0
(4.53)  u̇_h with T̂_h: ``udot``
(4.54)  u_h = ∫u̇_h dτ: ``u + self.dt * udot`` in ``step``
(4.55)  T̂̇_h = (1/γ_h)|σ_h|: ``Tdot``
(4.56)  V̇_1h ≤ −η_h|σ_h| (proof step): not computed
(4.57)  T̂̇_h with the dead zone |σ_h| < ε_h: ``Tdot``
(4.66)  Ė_v = A_v E_v + B_v u_v + ΔF_v ((4.41) restated): ``Edot_nom``
(4.67)  s_v = c_v E_v + c_3v ∫e_1v dτ: ``_surface`` with c3 (∫e1 is ``self.I``)
(4.68)  ṡ_v = c_v Ė_v + c_3v e_1v: ``sd`` (c3 branch)
(4.69)  s̈_v expanded: derivation, not computed
(4.70)  σ̇_v expanded: ``_gE``, ``_gu`` and c_3v ė_1v + κ c_3v e_1v (``pi``)
(4.71)  reaching law σ̇_v = −k1v σ_v − k2v sign σ_v: ``k1`` and T̂ in ``udot``
(4.72)  u̇_v with a fixed k2v: ``udot`` with rate = 0
(4.73)  u̇_v with T̂_v: ``udot`` (with ``pi``)
(4.74)  u_v = ∫u̇_v dτ: ``u + self.dt * udot`` in ``step``
(4.75)  T̂̇_v = (1/γ_v)|σ_v|: ``Tdot``
(4.76)  V̇_1v ≤ −η_v|σ_v| (proof step): not computed
(4.77)  T̂̇_v with the dead zone |σ_v| < ε_v: ``Tdot``
(4.86)  Levant's differentiator for ṡ: sdot ``levant`` (controllers/observers.py)

Section 4.5, the 1-DOF VTOL (:class:`ObserverBasedSMC`: the law (4.22) on the ESO's estimate):

(4.134)  LESO ż_i = z_{i+1} − δ_i e1, …: the ``observer`` (``LinearESO``) giving E = [x̂1 − r, x̂2]
(4.135)  extended model Ẋ = AX + Bu + Ev: inside ``LinearESO`` (controllers/observers.py)
(4.136)  A, B, C of the extended model: inside ``LinearESO``
(4.137)  Ż = AZ + Bu + L(y − CZ): ``self.observer.update`` in ``ObserverBasedSMC.update``
(4.138)  Levant's derivative estimator for ṡ: the law's sdot ``levant``
"""

from __future__ import annotations

import numpy as np

from mjsmc.controllers.base import Controller
from mjsmc.controllers.derivatives import check_source
from mjsmc.errors import ConfigError
from mjsmc.rowops import row_dot as _dot
from mjsmc.rowops import rows_times as _rows_times



class AdaptiveSMCLaw:
    """The adaptive second-order SMC of one single-input subsystem.

    Parameters
    ----------
    A, B : nominal error model Ė = A E + B u, (n, n) and (n,).
    dt : control period [s].
    c : surface coefficients (n,).  c3 : PI coefficients on ∫e1 (k,), or None.
    kappa, k1 : σ = ṡ + κ s and the proportional reaching gain (4.18).
    rate : 1/γ of (4.55) [T̂ units per unit |σ| per second].  T0 : T̂(0).
    epsilon : dead-zone width on |σ|.
    sdot : source of ṡ: ``exact`` (c Ė from the plant's true derivatives), ``nominal``
        (c (A E + B u)), ``difference`` (backward difference of s), ``levant`` (Levant's
        differentiator (4.86) on s, gains ``levant_gains`` = (λ1, λ2), integrated with
        ``levant_substeps`` Euler steps per control period).
    """

    def __init__(self, A, B, dt: float, *, c, c3=None, kappa: float, k1: float, rate: float, T0: float,
                 epsilon: float, sdot: str = "exact", levant_gains=(7.5, 27.5), levant_substeps: int = 1,
                 name: str = "controller") -> None:
        self.A = np.asarray(A, dtype=float)
        self.B = np.asarray(B, dtype=float).reshape(-1)
        n = self.A.shape[0]
        self.c = np.asarray(c, dtype=float).reshape(-1)
        if self.c.shape != (n,):
            raise ConfigError(f"{name}.c must have {n} entries, got {list(self.c)}")
        self.c3 = None if c3 is None else np.asarray(c3, dtype=float).reshape(-1)
        self.cB = float(self.c @ self.B)
        if abs(self.cB) < 1e-12:
            raise ConfigError(f"{name}.c gives a singular cB = {self.cB:.3g}")
        for key, v, lo in (("kappa", kappa, 0.0), ("k1", k1, 0.0), ("rate", rate, 0.0), ("T0", T0, 0.0),
                           ("epsilon", epsilon, 0.0)):
            if not (np.isfinite(v) and v >= lo):
                raise ConfigError(f"{name}.{key} must be >= {lo:g}, got {v!r}")
        check_source(name, "sdot", sdot)
        self.dt, self.kappa, self.k1, self.rate, self.T0, self.eps = float(dt), kappa, k1, rate, T0, epsilon
        self.sdot_source, self.levant_gains, self.levant_substeps = sdot, levant_gains, int(levant_substeps)
        cA = self.c @ self.A
        self._gE = cA @ self.A + kappa * cA                     # cA² + κcA
        self._gu = float(cA @ self.B + kappa * self.cB)         # cAB + κcB

    def reset(self, nb: int, E: np.ndarray) -> None:
        self.T = np.full(nb, float(self.T0))
        k = 0 if self.c3 is None else self.c3.size
        self.I = np.zeros((nb, k))                              # ∫e1 dτ
        self.s_prev = None
        self._lev = None
        if self.sdot_source == "levant":
            from mjsmc.controllers.observers import LevantDifferentiator

            self._lev = LevantDifferentiator(self.levant_gains[0], self.levant_gains[1], self.dt,
                                             substeps=self.levant_substeps)
            self._lev.reset(self._surface(E)[:, None])

    def _surface(self, E: np.ndarray) -> np.ndarray:
        s = _dot(E, self.c)
        if self.c3 is not None:
            s = s + _dot(self.I, self.c3)
        return s

    def rates(self, E: np.ndarray, Edot: np.ndarray, u: np.ndarray, sdot: np.ndarray | None = None,
              s: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """u̇ and T̂̇ at one instant from E, Ė (used for ė1 and, unless ``sdot`` is given, ṡ); ``s``:
        the surface of E, if already formed."""
        s = self._surface(E) if s is None else s
        if self.c3 is not None:
            k = self.c3.size
            e1, e1dot = E[:, :k], Edot[:, :k]
            pi = _dot(e1dot, self.c3) + self.kappa * _dot(e1, self.c3)   # c3 ė1 + κ c3 e1
            sd = _dot(Edot, self.c) + _dot(e1, self.c3) if sdot is None else sdot    # (4.68)
        else:
            pi = 0.0
            sd = _dot(Edot, self.c) if sdot is None else sdot   # (4.44)
        sigma = sd + self.kappa * s                             # (4.47)
        udot = -(_dot(E, self._gE) + self._gu * u + pi + self.k1 * sigma + self.T * np.sign(sigma)) / self.cB
        Tdot = self.rate * np.abs(sigma) * (np.abs(sigma) >= self.eps)
        return udot, Tdot, {"s": s, "s_dot": sd, "sigma": sigma, "T_hat": self.T.copy()}

    def step(self, E: np.ndarray, Edot_meas: np.ndarray | None, u: np.ndarray) -> tuple[np.ndarray, dict]:
        """One tick: return the new u (N,) (u + h u̇) and the internal signals; updates T̂, ∫e1."""
        if self.sdot_source == "exact" and Edot_meas is not None:
            Edot = Edot_meas
        else:
            Edot = _rows_times(E, self.A) + u[:, None] * self.B          # the nominal Ė
        sdot = s = None
        if self.sdot_source == "difference":
            s = self._surface(E)
            sdot = (s - self.s_prev) / self.dt if self.s_prev is not None else None
            self.s_prev = s
        elif self.sdot_source == "levant":
            s = self._surface(E)
            sdot = self._lev.update(s[:, None])[:, 0]
        udot, Tdot, sig = self.rates(E, Edot, u, sdot, s)
        self.T = self.T + self.dt * Tdot
        if self.c3 is not None:
            self.I = self.I + self.dt * E[:, : self.c3.size]
        sig["u_dot"] = udot
        return u + self.dt * udot, sig


class FirstOrderSMCLaw:
    """Conventional first-order SMC on the same surface: u = −(cB)⁻¹[c A E + c3 e1 + k1 s + K sign s].

    The discontinuity acts on u itself, so u chatters: the reference for the TV comparison.
    """

    def __init__(self, A, B, dt: float, *, c, c3=None, k1: float, K: float) -> None:
        self.A, self.B = np.asarray(A, float), np.asarray(B, float).reshape(-1)
        self.c = np.asarray(c, float).reshape(-1)
        self.c3 = None if c3 is None else np.asarray(c3, float).reshape(-1)
        self.cB, self.dt, self.k1, self.K = float(self.c @ self.B), float(dt), k1, K

    def reset(self, nb: int, E: np.ndarray) -> None:
        self.I = np.zeros((nb, 0 if self.c3 is None else self.c3.size))

    def step(self, E: np.ndarray, Edot_meas: np.ndarray | None, u: np.ndarray) -> tuple[np.ndarray, dict]:
        s = _dot(E, self.c)
        extra = 0.0
        if self.c3 is not None:
            s = s + _dot(self.I, self.c3)
            extra = _dot(E[:, : self.c3.size], self.c3)
            self.I = self.I + self.dt * E[:, : self.c3.size]
        u_new = -(_dot(E, self.c @ self.A) + extra + self.k1 * s + self.K * np.sign(s)) / self.cB
        return u_new, {"s": s}


class TwinRotorSMC(Controller):
    """Both TRMS subsystems, pseudo-decoupled (4.30): horizontal (yaw) and vertical (pitch).

    Error states (4.40): E_h = [x1 − r_h, x3, x5], E_v = [x2 − r_v, x4, x6]; the references
    only set the angles (r for the rates and motor states is zero, as in the thesis).
    Measurements: ``q`` = [yaw, pitch], ``qdot``, ``qddot``, ``act`` = [x5, x6] (tail, main motor
    states), ``act_dot``. Commands u = [u_h, u_v] [V].
    """

    def __init__(self, laws: tuple, dt: float, name: str) -> None:
        super().__init__(dt)
        self.laws, self.name = laws, name
        self._sig: dict[str, np.ndarray] = {}

    @staticmethod
    def errors(meas: dict[str, np.ndarray], ref: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray | None]]:
        """(E_h, E_v) and their true derivatives (None where the plant gives no derivatives)."""
        q, qd, act = meas["q"], meas["qdot"], meas["act"]
        exact = "qddot" in meas and "act_dot" in meas
        qdd, ad = (meas["qddot"], meas["act_dot"]) if exact else (None, None)
        Es, Eds = [], []
        for i in range(2):       # filled column by column: np.stack of three (N,) columns costs more
            E = np.empty((q.shape[0], 3))
            E[:, 0], E[:, 1], E[:, 2] = q[:, i] - ref[0][i], qd[:, i], act[:, i]
            Es.append(E)
            if exact:
                Ed = np.empty((q.shape[0], 3))
                Ed[:, 0], Ed[:, 1], Ed[:, 2] = qd[:, i] - ref[1][i], qdd[:, i], ad[:, i]
                Eds.append(Ed)
            else:
                Eds.append(None)
        return Es, Eds

    def reset(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        Es, _ = self.errors(meas, ref)
        for law, E in zip(self.laws, Es):
            law.reset(E.shape[0], E)
        self.u = np.zeros((Es[0].shape[0], 2))
        return self.u.copy()

    def update(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        Es, Eds = self.errors(meas, ref)
        u = np.empty_like(self.u)
        parts = []
        for i, (law, E, Ed) in enumerate(zip(self.laws, Es, Eds)):
            u[:, i], s = law.step(E, Ed, self.u[:, i])
            parts.append(s)
        sig: dict[str, np.ndarray] = {}
        for k in dict.fromkeys(k for s in parts for k in s):      # a signal one law lacks is NaN there
            col = sig[k] = np.empty((u.shape[0], 2))
            col[:, 0], col[:, 1] = parts[0].get(k, np.nan), parts[1].get(k, np.nan)
        self.u = u
        self._sig = sig
        return u.copy()

    def signals(self) -> dict[str, np.ndarray]:
        return self._sig

    def channel_names(self) -> dict[str, list[str]]:
        return {f"ctrl/{k}": ["horizontal", "vertical"] for k in self._sig}


class ObserverBasedSMC(Controller):
    """The adaptive SMC (4.22) on a position-measured second-order plant (section 4.5).

    A linear extended state observer (4.134)-(4.137) estimates x = [x1, x2] (and the lumped
    disturbance) from the measured x1 alone; the law acts on the estimated error state
    E = [x̂1 − r, x̂2] with ṡ from the law's own source (the thesis: Levant (4.138)).
    Measurement: ``q`` (N, 1), the (possibly quantised) angle. Command u (N, 1).
    """

    def __init__(self, law: AdaptiveSMCLaw, observer, dt: float, name: str = "asmc") -> None:
        super().__init__(dt)
        self.law, self.observer, self.name = law, observer, name
        self._sig: dict[str, np.ndarray] = {}

    def _error(self, z: np.ndarray, ref: np.ndarray) -> np.ndarray:
        E = np.empty((z.shape[0], 2))
        E[:, 0], E[:, 1] = z[:, 0] - ref[0][0], z[:, 1] - ref[1][0]
        return E

    def reset(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        y = meas["q"][:, 0]
        self.observer.reset(y[:, None])
        z = self.observer.estimate
        self.law.reset(y.shape[0], self._error(z, ref))
        self.u = np.zeros(y.shape[0])
        return self.u[:, None].copy()

    def update(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        z = self.observer.estimate                      # Z(t_k), from y and u up to t_{k-1}
        self.u, sig = self.law.step(self._error(z, ref), None, self.u)
        self.observer.update(meas["q"][:, 0], self.u)    # y_k and u_k held over [t_k, t_k+1)
        self._sig = {**sig, "x_hat": z[:, :2], "f_hat": z[:, 2:3]}
        return self.u[:, None].copy()

    def signals(self) -> dict[str, np.ndarray]:
        return {k: (v if v.ndim == 2 else v[:, None]) for k, v in self._sig.items()}
