"""PID baseline: one PID per output channel, u = −(Kp e + Ki ∫e dτ + Kd ė) with e = y − r.

The derivative acts on the measured rate (ė = ẏ − ṙ, no derivative kick), the integral is
accumulated at the control rate. Gains are stated parameters of the scenario.
"""

from __future__ import annotations

import numpy as np

from mjsmc.controllers.base import Controller
from mjsmc.errors import ConfigError


class PID(Controller):
    """Per-channel PID on the plant's position outputs ``q`` with measured rates ``qdot``.

    Parameters: kp, ki, kd per channel [V/rad, V/(rad·s), V·s/rad for the TRMS]; u0 the
    command at t = 0 (and the PID's bias).
    """

    name = "pid"

    def __init__(self, dt: float, *, kp, ki, kd, u0=0.0) -> None:
        super().__init__(dt)
        self.kp, self.ki, self.kd = (np.asarray(v, dtype=float) for v in (kp, ki, kd))
        for key, v in (("kp", self.kp), ("ki", self.ki), ("kd", self.kd)):
            if not np.all(np.isfinite(v)) or np.any(v < 0):
                raise ConfigError(f"controller.{key} must be non-negative, got {v.tolist()}")
        self.u0 = np.asarray(u0, dtype=float)
        self._sig: dict[str, np.ndarray] = {}

    def reset(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        self.I = np.zeros_like(meas["q"])
        return np.broadcast_to(self.u0, meas["q"].shape).copy()

    def update(self, t: float, meas: dict[str, np.ndarray], ref: np.ndarray) -> np.ndarray:
        e = meas["q"] - ref[0]
        edot = meas["qdot"] - ref[1]
        u = self.u0 - (self.kp * e + self.ki * self.I + self.kd * edot)
        self.I = self.I + self.dt * e
        self._sig = {"e_int": self.I.copy()}
        return u


def pid_by_pole_placement(b: float, den, poles) -> tuple[float, float, float]:
    """(Kp, Ki, Kd) placing the closed-loop poles of u = −(Kp e + Ki∫e + Kd ė) on b/den(s).

    The characteristic polynomial is s·den(s) + b (Kd s² + Kp s + Ki); with deg den = n the
    PID sets only its three lowest coefficients, so the n + 1 desired ``poles`` must reproduce
    the others (for n = 3: their sum is fixed by the plant). Raises ValueError otherwise.
    """
    den = np.asarray(den, dtype=float)
    char_plant = np.polymul([1.0, 0.0], den)
    want = np.real(np.poly(poles)) * char_plant[0]
    fixed = len(char_plant) - 3
    if not np.allclose(want[:fixed], char_plant[:fixed], rtol=1e-9, atol=1e-12):
        raise ValueError(f"poles {poles} cannot be placed by a PID: leading coefficients {want[:fixed]} "
                         f"must equal the plant's {char_plant[:fixed]}")
    kd, kp, ki = (want[fixed:] - char_plant[fixed:]) / b
    return float(kp), float(ki), float(kd)
