"""Single inverted pendulum on a cart of thesis section 3.4.2 (Table 3.1, (3.27)).

Units are SI: m, kg, rad, rad/s, N (the input u, a force on the cart), s.

``models/inverted_pendulum.xml`` is a cart-pole whose pole angle x1 (from upright, positive
away from the force direction) obeys the standard form of (3.27):

    x2' = [g sin x1 - m l x2^2 cos x1 sin x1/(m_c+m)] / (l [4/3 - m cos^2 x1/(m_c+m)])
          + [cos x1/(m_c+m)] / (l [4/3 - m cos^2 x1/(m_c+m)]) u + Delta

(:func:`pendulum_rhs` transcribes it). The perturbation Delta = 7 sin(10 x1) + cos x2 enters as
stated, added to x2': the plant applies the generalised force f = [0, Delta / (M^-1)_pp]
(zero on the cart, M the cart-pole's mass matrix), which changes the pole's acceleration by
exactly Delta. It is native: the force actuator ``delta``, computed in C at every RK4 stage
(``mjsmc/native/forces.c`` kind 7). The cart's position and speed are simulated but not part of (3.27).

Equations (one per line)
------------------------
(3.27)  ẋ1 = x2, ẋ2 = f(x) + g(x)u + Δ, y = x1: :func:`pendulum_rhs`, :func:`drift_and_gain`,
        Δ :func:`perturbation`; the MuJoCo cart-pole (:func:`build_model`, Δ native: forces.c kind 7)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields

import mujoco
import numpy as np

from mjsmc import native, paths
from mjsmc.plant import MujocoPlant
from mjsmc.plants.validation import check_value, integrator_enum

MODEL_FILE = "inverted_pendulum.xml"
TIMESTEP = 1e-4
"""[s] Default physics step (RK4)."""


@dataclass(frozen=True)
class PendulumParams:
    """Table 3.1: g [m/s^2] 9.8, m_c cart mass [kg] 1, m pole mass [kg] 0.1, l effective
    length [m] 0.5 (the pole's half-length); delta_scale multiplies Delta (1 = (3.27))."""

    g: float = 9.8
    m_c: float = 1.0
    m: float = 0.1
    l: float = 0.5
    delta_scale: float = 1.0

    _RULES = {"g": "finite", "m_c": "positive", "m": "positive", "l": "positive", "delta_scale": "finite"}

    def validate(self, prefix: str = "plant") -> "PendulumParams":
        """Raise ConfigError (one line naming the bad value) if a parameter is invalid."""
        for f in fields(self):
            check_value(f"{prefix}.{f.name}", getattr(self, f.name), self._RULES[f.name])
        return self


ACTUAL = PendulumParams()


DELTA_AMPLITUDE, DELTA_OMEGA = 7.0, 10.0
"""Δ = 7 sin(10 x1) + cos x2 of (3.27): the amplitude [rad/s²] and the factor of x1 [1/rad]."""


def perturbation(x1, x2):
    """Delta of (3.27): 7 sin(10 x1) + cos x2 [rad/s^2]."""
    return DELTA_AMPLITUDE * np.sin(DELTA_OMEGA * x1) + np.cos(x2)


def drift_and_gain(x, p: PendulumParams = ACTUAL):
    """(f(x), g(x)) of (3.27) without Δ, x2' = f + g u: the two fractions of the standard form."""
    x1, x2 = x[..., 0], x[..., 1]
    mt = p.m_c + p.m
    c, sn = np.cos(x1), np.sin(x1)
    den = p.l * (4.0 / 3.0 - p.m * c ** 2 / mt)
    return (p.g * sn - p.m * p.l * x2 ** 2 * c * sn / mt) / den, c / mt / den


def pendulum_rhs(t: float, x, u, p: PendulumParams = ACTUAL, with_delta: bool = True):
    """(3.27) in the standard form, ``f(t, x, u, params)``: x = [x1, x2], u the cart force [N]."""
    x1, x2 = x[..., 0], x[..., 1]
    f, g = drift_and_gain(x, p)
    acc = f + g * np.asarray(u)[..., 0]
    if with_delta:
        acc = acc + p.delta_scale * perturbation(x1, x2)
    return np.stack([x2, acc], axis=-1)


def build_model(params: PendulumParams = ACTUAL, timestep: float = TIMESTEP, integrator: str = "RK4") -> mujoco.MjModel:
    """Compile the MJCF with ``params`` applied through MjSpec (masses, pole length and
    inertia, gravity, timestep, integrator)."""
    p = params.validate("plant")
    check_value("timestep", timestep, "positive")
    spec = mujoco.MjSpec.from_file(str(paths.model_path(MODEL_FILE)))
    spec.body("cart").mass = p.m_c
    pole = spec.body("pole")
    pole.mass, pole.ipos = p.m, [0.0, 0.0, p.l]
    i_t = p.m * (2.0 * p.l) ** 2 / 12.0
    pole.inertia = [i_t, i_t, 1e-9]
    spec.geom("pole_rod").fromto = [0.0, 0.0, 0.0, 0.0, 0.0, 2.0 * p.l]
    spec.option.gravity = [0.0, 0.0, -p.g]
    spec.option.timestep = float(timestep)
    spec.option.integrator = int(integrator_enum(integrator))
    # Δ of (3.27) as the native torque [0, Δ / (M^-1)_pp] on the pole (forces.c kind 7)
    spec.actuator("delta").biasprm[:7] = [native.KINDS["pendulum-delta"], p.m_c + p.m, p.delta_scale, p.m * p.l,
                                          4.0 / 3.0 * p.m * p.l ** 2, DELTA_AMPLITUDE, DELTA_OMEGA]
    return spec.compile()


def make_plant(params: PendulumParams | Sequence[PendulumParams] = ACTUAL, x0=(0.0, 0.0), substeps: int = 50,
               timestep: float = TIMESTEP, integrator: str = "RK4") -> MujocoPlant:
    """A :class:`MujocoPlant` of the cart-pole: x0 (2,) or (N, 2) = [x1, x2] (pole angle, rate;
    the cart starts at rest at 0). ``measure`` reports q = [x1] (the pole, not the cart), q', q''.
    Input (``apply``): the cart force u [N], shape (N, 1)."""
    x0 = np.atleast_2d(np.asarray(x0, dtype=float))
    plist = [params] * x0.shape[0] if isinstance(params, PendulumParams) else list(params)
    models = [build_model(p, timestep, integrator) for p in plist]
    n = len(models)
    x0 = np.broadcast_to(x0, (n, 2))
    q0 = np.stack([np.zeros(n), x0[:, 0]], axis=1)
    v0 = np.stack([np.zeros(n), x0[:, 1]], axis=1)
    return MujocoPlant(models, q0, v0, substeps, joints=("pole",), controls=1)


def linear_gain(p: PendulumParams = ACTUAL) -> float:
    """Input gain of (3.27) at x1 = 0: 1/((m_c+m) l (4/3 - m/(m_c+m))) [rad/(N s^2)]."""
    mt = p.m_c + p.m
    return 1.0 / (mt * p.l * (4.0 / 3.0 - p.m / mt))

