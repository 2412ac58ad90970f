"""Where a controller's acceleration (and so ṡ, ë) comes from.

The thesis assumes an exact robust differentiator (Remark 5.4). Offered sources:

- ``exact``: the plant's true acceleration at the tick (what a perfect differentiator gives;
  the loop measures it with the command currently held and the disturbance at t_k);
- ``nominal``: the nominal-model estimate q̈ ≈ M0⁻¹(τ − C0 q̇ − G0), realisable from q, q̇ and
  the controller's own torque; it misses the disturbance and the parameter mismatch;
- ``difference``: backward difference of the measured velocity, (q̇_k − q̇_{k−1})/h, realisable
  and one half-period late; its first tick uses the nominal estimate;
- ``levant``: Levant's robust exact differentiator (4.86)/(4.138) applied to the measured q̇,
  one per joint (controllers.observers.LevantDifferentiator, forward Euler at the control
  period); realisable, exact after a finite transient up to O(L h) where |q⃛| ≤ L. Its first
  tick returns the nominal estimate, which also initialises z1. Gains default to the
  thesis's VTOL values λ1 = 100, λ2 = 200 (4.138), i.e. they cover |q⃛| < 200 rad/s³.

Equations (one per line)
------------------------
(4.86)   Levant's differentiator, here on f = q̇ (z1 ≈ q̈): the ``levant`` branch of ``__call__``
(4.138)  its thesis gains λ1 = 100, λ2 = 200: :data:`LEVANT_THESIS_GAINS`
(5.28)   M0 q̈ + C0 q̇ + G0 = τ solved for q̈ (τ_d, F unknown): the ``nominal`` source (``forward_accel``)
"""

from __future__ import annotations

import numpy as np

from mjsmc.controllers.observers import LevantDifferentiator
from mjsmc.errors import ConfigError

SOURCES = ("exact", "nominal", "difference", "levant")
"""Where a controller takes a derivative from (q̈ of the arm, ṡ of a surface, ẋ of a state): the
one vocabulary of every controller's ``derivative`` / ``sdot`` / ``xdot`` gain."""


def check_source(name: str, key: str, value: str, allowed: tuple[str, ...] = SOURCES) -> str:
    """``value`` if it is one of ``allowed`` (a subset of :data:`SOURCES`), else a ConfigError
    naming ``name.key``."""
    if value not in allowed:
        raise ConfigError(f"{name}.{key} must be one of {', '.join(allowed)}, got {value!r}")
    return value


#: (λ1, λ2) of (4.138), the thesis's derivative-estimator gains; the ``levant`` default.
LEVANT_THESIS_GAINS = (100.0, 200.0)


class AccelerationSource:
    """Joint acceleration for a manipulator controller, from one of ``SOURCES``.

    ``levant`` takes its gains from ``levant_gains`` = (λ1 [(rad/s)^{1/2}/s], λ2 [rad/s³]),
    scalars or per joint, default ``LEVANT_THESIS_GAINS``; ``levant_substeps`` is the
    differentiator's Euler substeps per tick (default 1, see LevantDifferentiator).
    """

    def __init__(self, mode: str, nominal, dt: float, *, levant_gains=LEVANT_THESIS_GAINS,
                 levant_substeps: int = 1) -> None:
        check_source("controller", "derivative", mode)
        self.mode, self.nominal, self.dt = mode, nominal, float(dt)
        self._qdot_prev: np.ndarray | None = None
        self._levant: LevantDifferentiator | None = None
        if mode == "levant":
            lam1, lam2 = levant_gains
            self._levant = LevantDifferentiator(lam1, lam2, self.dt, levant_substeps)

    def reset(self) -> None:
        self._qdot_prev = None

    def __call__(self, meas: dict[str, np.ndarray], tau_applied: np.ndarray) -> np.ndarray:
        q, qdot = meas["q"], meas["qdot"]
        if self.mode == "exact":
            return meas["qddot"]
        if self.mode == "levant":
            if self._qdot_prev is not None:
                acc = self._levant.update(qdot)      # ż1 of (4.86) on f = q̇: z1 ≈ q̈
            else:                                    # first tick: nominal, and z1(0) from it
                acc = self.nominal.forward_accel(q, qdot, tau_applied)
                self._levant.reset(qdot, acc)
            self._qdot_prev = qdot
            return acc
        if self.mode == "difference" and self._qdot_prev is not None:
            acc = (qdot - self._qdot_prev) / self.dt
        else:
            acc = self.nominal.forward_accel(q, qdot, tau_applied)
        self._qdot_prev = qdot
        return acc
