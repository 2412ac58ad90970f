"""Twin rotor MIMO system (TRMS) of thesis section 4.3.2: eqs (4.26)-(4.28), Table 4.1.

Units are SI: m, kg, kg*m^2, rad, rad/s, s, N, N*m; the motor inputs u_h, u_v and the motor
states x5, x6 are in volts (V), the rotor speeds omega_m, omega_t in rad/s.

State x = [x1, x2, x3, x4, x5, x6] = [yaw alpha_h, pitch alpha_v, yaw rate Omega_h, pitch rate
Omega_v, tail motor state i_h, main motor state i_v]; input u = [u_h (tail), u_v (main)].
The printed model (4.26), with j_h(x2) = D sin^2 x2 + E cos^2 x2 + G:

    x3' = [l_t S_f F_h(w_t(x5)) cos x2 - k_h x3 - x3 x4 (D - E) sin 2x2
           - j_mr w_m(x6) x4 sin x2 + (j_mr / T_mr)(u_v - x6) w_m'(x6) cos x2] / j_h(x2)
    x4' = a_v [l_m S_f F_v(w_m(x6)) - g (g_c cos x2 + g_s sin x2) - k_v x4
               - c_cf x3^2 sin 2x2 + (j_tr / T_tr)(u_h - x5) w_t'(x5)]
    x5' = (u_h - x5) / T_tr,   x6' = (u_v - x6) / T_mr

with a_v = 9.1, g_c = 0.0099, g_s = 0.0168, c_cf = 0.0252 as printed, and the (4.28) fits
w_m, w_t (rotor speed of motor state) and F_v, F_h (thrust of rotor speed).

MuJoCo realisation (variant ``"trms"``, ``models/trms.xml``; derivation in docs/trms-model.md):

* one beam body on a yaw hinge (world z) and a pitch hinge (beam -y, so +x2 raises the main
  rotor at +x). Its inertia about the pivot is diag(D, E, E) in the beam frame; the yaw joint
  carries armature G and the pitch joint armature 1/a_v - E. Then MuJoCo's M(q) is exactly
  diag(j_h(x2), 1/a_v), and its Coriolis terms are exactly -x3 x4 (D - E) sin 2x2 (yaw) and
  -(E - D)/2 x3^2 sin 2x2 (pitch). No single rigid body can carry the pitch inertia: a rigid
  body has I_pitch <= D + E = 0.0506 kg m^2 < 1/9.1 = 0.1099 kg m^2 (hence the armature).
* gravity: a centre of mass at (g_c, 0, -g_s)/m in the beam frame gives -g(g_c cos x2 + g_s sin x2).
* k_h, k_v: joint damping.
* x5, x6: activations of two ``dyntype="filter"`` actuators (gain 0: they apply no force) with
  time constants T_tr, T_mr. Under RK4 MuJoCo integrates ``filter`` with the other states
  (4th order); ``filterexact`` is exact only under Euler/implicit(fast) -- under RK4 it is first
  order (measured: 2.6e-3 error after 1 s at h = 0.01 s) -- so build_model picks ``filter`` for
  RK4 and ``filterexact`` otherwise.
* everything else is an explicit generalised force (:func:`explicit_forces`): the thrusts, the
  rotor gyroscopic and reaction terms, and the pitch centrifugal correction
  -(c_cf - (E - D)/2) x3^2 sin 2x2 (the printed 0.0252 is not (E - D)/2 = 0.02370).

These forces are **native**: two zero-gain actuators ``q_yaw``, ``q_pitch`` with
``biastype="user"`` whose bias MuJoCo gets from mjsmc's C callback (``mjsmc/native/forces.c``,
:mod:`mjsmc.native`) at every RK4 stage, inside ``mujoco.batch`` too, with the parameters in
``actuator_biasprm``. The plant is RK4 applied to exactly (4.26): fourth order, 4.1e-12 rad over
10 s at the 1 ms TIMESTEP against solve_ivp (tests/test_trms_plant.py), and one engine call per
control tick. (Before, a Python ``TRMSForce`` held their Simpson average over each step:
second order, 2.9e-7 rad.)

Variant ``"trms-physical"`` (``models/trms_physical.xml``) adds spinning rotor bodies (hinges
along the rotor axes with inertias j_mr, j_tr, speed-controlled to w_m(x6), w_t(x5) by an
explicit motor torque) so that the gyroscopic and reaction couplings come from the rigid-body
physics; its thrusts are F_v, F_h of the measured rotor speeds. Its thrusts and motor torques
are native too (forces.c kinds 5, 6: actuators ``q_yaw``, ``q_pitch``, ``q_main``, ``q_tail``),
so it is RK4 throughout (before: a Python force at the step's predicted midpoint, second order).

Equations (one per line)
------------------------
(4.26)  ẋ1 … ẋ6 of the TRMS: :func:`trms_rhs` / ``_terms`` (and the MJCF + :func:`explicit_forces`)
(4.27)  di_v/dt = (u_v − i_v)/T_mr, di_h/dt = (u_h − i_h)/T_tr: ``xdot[:, 4]``, ``xdot[:, 5]`` in
        ``_terms``; in MuJoCo the ``filter`` actuators with time constants T_tr, T_mr
(4.28)  ω_m(x6), ω_t(x5), F_v(ω_m), F_h(ω_t) fits: :func:`omega_m`, :func:`omega_t`, :func:`F_v`,
        :func:`F_h` (``OMEGA_M_COEFFS`` … ``F_H_COEFFS``; ``_horner2`` in ``_terms``)
(4.29)  Ẋ = f(X, u_h, u_v): :func:`trms_rhs`
(4.31)  Ā_h = ∂(f1, f3, f5)/∂(x1, x3, x5) at X = 0: ``A_h`` of :func:`linearization`
(4.32)  B̄_hᵀ = [0, 0, 1/T_tr]: ``B_h`` of :func:`linearization`
(4.33)  B̄_vᵀ = [0, 0, 1/T_mr]: ``B_v`` of :func:`linearization`
(4.34)  Ā_v = ∂(f2, f4, f6)/∂(x2, x4, x6) at X = 0: ``A_v`` of :func:`linearization`;
        the printed 301.88, 0.153, 1114.65: :func:`printed_linearization`
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, fields

import mujoco
import numpy as np

from mjsmc import native, paths
from mjsmc.errors import ConfigError
from mjsmc.plant import DisplaySpinPlant, MujocoPlant
from mjsmc.plants.validation import check_value, integrator_enum

VARIANTS = {"trms": "trms.xml", "trms-physical": "trms_physical.xml"}

BEAM_MASS = 1.0
"""[kg] Moving mass (beam, rotors, counterweight). Not in Table 4.1 and not in (4.26): only the
mass moments m*r = (g_c, g_s) enter, so the value only places the centre of mass."""

ROTOR_MASS = 1e-3
"""[kg] Rotor body mass of the physical variant (compensated in the beam: total mass, mass
moment and pivot inertia equal those of ``trms``)."""

ROTOR_TRACKING_TIME = 0.01
"""[s] Time constant of the physical variant's rotor speed loop (the motor holds the rotor
speed at w(x) of (4.28); this only removes the drift that beam rotation induces)."""

TIMESTEP = 0.001
"""[s] Physics step with RK4, chosen by the convergence study in docs/trms-model.md: open-loop
error against solve_ivp of (4.26) at most 2.9e-7 rad over 10 s (second order: 1.2e-6 at 2 ms,
7.3e-8 at 0.5 ms). With the thesis's 0.01 s control period that is 10 substeps."""

# (4.28), coefficients lowest order first
OMEGA_M_COEFFS = (0.0, 1283.41, 63.45, -1283.64, -129.26, 599.73, 90.99)
OMEGA_T_COEFFS = (0.0, 3768.83, 262.27, -4283.15, -194.69, 2020.0)
F_V_COEFFS = (0.0, 9.544e-2, -1.632e-4, 4.123e-6, 1.09e-9, -3.48e-12)
F_H_COEFFS = (0.0, 8.01e-2, -1.808e-4, 2.511e-7, -1.595e-11, -3e-14)

U_H_RANGE = (-0.653, 0.699)
"""[V] Tail input range: the interval about 0 where w_t(x5) (and so F_h(w_t(x5))) increases,
(-0.65309, 0.69951) V (critical points of w_t), rounded inward to 1 mV."""

U_V_RANGE = (-1.219, 1.222)
"""[V] Main input range: the interval about 0 where F_v(w_m(x6)) increases, (-1.21979, 1.22201) V
(w_m = -747.3 and 969.7 rad/s, the critical points of F_v; w_m itself increases up to 5.4 V),
rounded inward to 1 mV."""



# --------------------------------------------------------------------------- (4.28)


def _poly(c: Sequence[float], x):
    """Horner evaluation of sum c[k] x^k."""
    x = np.asarray(x, dtype=float)
    y = np.zeros_like(x) + c[-1]
    for a in c[-2::-1]:
        y = y * x + a
    return y


def _dpoly(c: Sequence[float], x):
    return _poly(tuple(k * c[k] for k in range(1, len(c))), x)


def omega_m(x6):
    """Main rotor speed w_m(x6) [rad/s] of the main motor state x6 [V], (4.28)."""
    return _poly(OMEGA_M_COEFFS, x6)


def domega_m(x6):
    """dw_m/dx6 [rad/s/V]."""
    return _dpoly(OMEGA_M_COEFFS, x6)


def omega_t(x5):
    """Tail rotor speed w_t(x5) [rad/s] of the tail motor state x5 [V], (4.28)."""
    return _poly(OMEGA_T_COEFFS, x5)


def domega_t(x5):
    """dw_t/dx5 [rad/s/V]."""
    return _dpoly(OMEGA_T_COEFFS, x5)


def F_v(w):
    """Main rotor propulsive force F_v(w_m) of (4.28) (scaled by S_f in (4.26))."""
    return _poly(F_V_COEFFS, w)


def dF_v(w):
    """dF_v/dw_m."""
    return _dpoly(F_V_COEFFS, w)


def F_h(w):
    """Tail rotor propulsive force F_h(w_t) of (4.28) (scaled by S_f in (4.26))."""
    return _poly(F_H_COEFFS, w)


def dF_h(w):
    """dF_h/dw_t."""
    return _dpoly(F_H_COEFFS, w)


def monotone_ranges() -> dict[str, tuple[float, float]]:
    """The intervals about 0 [V or rad/s] on which each (4.28) fit and the composite thrust
    increase, from the real roots of the derivatives: keys ``omega_m``, ``omega_t`` (in V),
    ``F_v``, ``F_h`` (in rad/s), ``main``, ``tail`` (composite F(w(x)), in V)."""

    def around_zero(coeffs: Sequence[float]) -> tuple[float, float]:
        d = np.polynomial.Polynomial(coeffs).deriv()
        r = np.array([z.real for z in d.roots() if abs(z.imag) < 1e-9 * max(1.0, abs(z))])
        lo, hi = r[r < 0], r[r > 0]
        return (float(lo.max()) if lo.size else -math.inf, float(hi.min()) if hi.size else math.inf)

    out = {"omega_m": around_zero(OMEGA_M_COEFFS), "omega_t": around_zero(OMEGA_T_COEFFS),
           "F_v": around_zero(F_V_COEFFS), "F_h": around_zero(F_H_COEFFS)}
    for key, w, wc, fc in (("main", "omega_m", OMEGA_M_COEFFS, "F_v"), ("tail", "omega_t", OMEGA_T_COEFFS, "F_h")):
        lo, hi = out[w]
        wp = np.polynomial.Polynomial(wc)
        bounds = []
        for side, (edge, target) in enumerate(((lo, out[fc][0]), (hi, out[fc][1]))):
            # the composite stops increasing where w leaves its own range or reaches F's critical speed
            roots = [z.real for z in (wp - target).roots() if abs(z.imag) < 1e-9 and (z.real < 0) == (side == 0)]
            cands = [edge] + [z for z in roots if (lo <= z <= hi)]
            bounds.append(max(cands) if side == 0 else min(cands))
        out[key] = (float(bounds[0]), float(bounds[1]))
    return out


# --------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class TRMSParams:
    """Physical parameters of the TRMS (Table 4.1 and the numbers printed in (4.26); SI).

    l_m, l_t: main / tail part of the beam [m]; k_v, k_h: friction of the vertical (pitch) /
    horizontal (yaw) axis [N m s/rad]; j_mr, j_tr: main / tail rotor inertia [kg m^2];
    T_mr, T_tr: main / tail motor time constants [s]; D, E, G: yaw inertia constants [kg m^2]
    (j_h = D sin^2 x2 + E cos^2 x2 + G); S_f: balance scale [-]; g [m/s^2].
    Printed in (4.26), not in the table: a_v = 9.1, the inverse pitch inertia [1/(kg m^2)];
    g_c = 0.0099, g_s = 0.0168, the gravity mass moments [kg m]; c_cf = 0.0252, the pitch
    centrifugal coefficient [kg m^2].

    Fields may also hold (N,) arrays (one value per batch member, see :func:`stack`); validate
    and build_model take scalars.
    """

    l_m: float = 0.236
    l_t: float = 0.25
    k_v: float = 0.0095
    k_h: float = 0.0054
    j_mr: float = 1.6543e-5
    j_tr: float = 2.65e-5
    T_mr: float = 1.432
    T_tr: float = 0.3842
    D: float = 1.6065e-3
    E: float = 4.90092e-2
    G: float = 6.3306e-3
    S_f: float = 8.43318e-4
    g: float = 9.81
    a_v: float = 9.1
    g_c: float = 0.0099
    g_s: float = 0.0168
    c_cf: float = 0.0252

    _RULES = {"l_m": "positive", "l_t": "positive", "k_v": "non-negative", "k_h": "non-negative",
              "j_mr": "non-negative", "j_tr": "non-negative", "T_mr": "positive", "T_tr": "positive",
              "D": "positive", "E": "positive", "G": "non-negative", "S_f": "non-negative", "g": "finite",
              "a_v": "positive", "g_c": "finite", "g_s": "finite", "c_cf": "finite"}

    def validate(self, prefix: str = "plant") -> "TRMSParams":
        """Raise ConfigError (one line naming the bad value) if a parameter is invalid; return self.

        Beyond sign and finiteness: the pitch inertia 1/a_v must be at least E - D (a beam with
        yaw constants D, E has pitch inertia >= E - D), and the beam's inertia about its centre
        of mass must stay physical once the gravity mass moments are moved to it."""
        for f in fields(self):
            check_value(f"{prefix}.{f.name}", getattr(self, f.name), self._RULES[f.name])
        if 1.0 / self.a_v < self.E - self.D:
            raise ConfigError(f"{prefix}.a_v = {self.a_v!r} gives a pitch inertia 1/a_v below E - D = "
                              f"{self.E - self.D:.6g} kg m^2, which no beam with these D, E has")
        _, _, icom = _beam_inertial(self, *_rotor_tensors(self, False))
        if not _physical_inertia(icom):
            raise ConfigError(f"{prefix}.D = {self.D!r} is too small for the gravity mass moments "
                              f"g_c = {self.g_c!r}, g_s = {self.g_s!r} on a {BEAM_MASS} kg beam")
        return self




ACTUAL = TRMSParams()
"""Table 4.1 with the coefficients printed in (4.26)."""


def stack(params: Sequence[TRMSParams]) -> TRMSParams:
    """One TRMSParams whose fields are (N,) arrays, member i from ``params[i]``."""
    return TRMSParams(**{f.name: np.array([getattr(p, f.name) for p in params], dtype=float) for f in fields(TRMSParams)})


def zero_input_pitch(params: TRMSParams = ACTUAL) -> float:
    """Pitch [rad] of the stable zero-input equilibrium: g_c cos x2 + g_s sin x2 = 0 with the
    centre of mass below the pivot (-0.5325 rad for the printed values)."""
    return math.atan2(-params.g_c, params.g_s)


# --------------------------------------------------------------------------- the printed model


def _pair_coeffs(a: Sequence[float], b: Sequence[float]) -> np.ndarray:
    """(K, 2) coefficients, highest power first, of two polynomials evaluated side by side."""
    k = max(len(a), len(b))
    out = np.zeros((k, 2))
    out[k - len(a):, 0], out[k - len(b):, 1] = a[::-1], b[::-1]
    return out


_C_W = _pair_coeffs(OMEGA_T_COEFFS, OMEGA_M_COEFFS)   # [w_t, w_m] of [x5, x6]
_C_F = _pair_coeffs(F_H_COEFFS, F_V_COEFFS)            # [F_h, F_v] of [w_t, w_m]


def _horner2(c: np.ndarray, z: np.ndarray, derivative: bool = True):
    """Values (and derivatives, else None) of the column polynomials ``c`` (K, 2) at z (N, 2),
    by Horner's scheme: element-wise, so a member's result does not depend on the batch size
    (a matrix product would round differently for different N)."""
    y = c[0] * z + c[1]
    dy = c[0] if derivative else None
    for ck in c[2:]:
        if derivative:
            dy = dy * z + y
        y = y * z + ck
    return y, dy


def _terms(x: np.ndarray, u: np.ndarray, p: TRMSParams, rhs: bool = True, forces: bool = True):
    """(x', Q) of a batch x (N, 6), u (N, 2): x' of (4.26) (or None) and the explicit
    generalised forces Q (N, 2) of the ``trms`` MJCF (or None), sharing one evaluation of the
    trigonometric terms and the (4.28) fits (this runs several times per physics step)."""
    x2, x3, x4, x5, x6 = x[:, 1], x[:, 2], x[:, 3], x[:, 4], x[:, 5]
    uh, uv = u[:, 0], u[:, 1]
    s2, c2 = np.sin(x2), np.cos(x2)
    s22 = 2.0 * s2 * c2
    w, dw = _horner2(_C_W, x[:, 4:6])
    f, _ = _horner2(_C_F, w, derivative=False)
    _, wm, dwt, dwm, fh, fv = w[:, 0], w[:, 1], dw[:, 0], dw[:, 1], f[:, 0], f[:, 1]
    yaw = p.l_t * p.S_f * fh * c2 - p.j_mr * wm * x4 * s2 + p.j_mr / p.T_mr * (uv - x6) * dwm * c2
    pitch = p.l_m * p.S_f * fv + p.j_tr / p.T_tr * (uh - x5) * dwt
    xdot = q = None
    if rhs:
        jh = p.D * s2 * s2 + p.E * c2 * c2 + p.G
        xdot = np.empty_like(x)
        xdot[:, 0] = x3
        xdot[:, 1] = x4
        xdot[:, 2] = (yaw - p.k_h * x3 - x3 * x4 * (p.D - p.E) * s22) / jh
        xdot[:, 3] = p.a_v * (pitch - p.g * (p.g_c * c2 + p.g_s * s2) - p.k_v * x4 - p.c_cf * x3 * x3 * s22)
        xdot[:, 4] = (uh - x5) / p.T_tr
        xdot[:, 5] = (uv - x6) / p.T_mr
    if forces:
        q = np.empty((x.shape[0], 2))
        q[:, 0] = yaw
        q[:, 1] = pitch - (p.c_cf - 0.5 * (p.E - p.D)) * x3 * x3 * s22
    return xdot, q


def trms_rhs(t: float, x: np.ndarray, u: np.ndarray, params: TRMSParams = ACTUAL) -> np.ndarray:
    """x' of (4.26)-(4.28) for a batch (python-control convention f(t, x, u, params)).

    x (N, 6) = [yaw, pitch, yaw rate, pitch rate, x5, x6]; u (N, 2) = [u_h, u_v] [V];
    params fields scalars or (N,) arrays. Returns (N, 6); 1-D x and u give a 1-D result.
    The inputs are used as given (saturation is the plant's, not the model's).
    """
    x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
    one = x.ndim == 1
    xdot, _ = _terms(np.atleast_2d(x), np.atleast_2d(u), params, forces=False)
    return xdot[0] if one else xdot


def explicit_forces(x: np.ndarray, u: np.ndarray, params: TRMSParams = ACTUAL) -> np.ndarray:
    """The generalised forces (N, 2) [N m] on (yaw, pitch) that the ``trms`` MJCF adds to
    MuJoCo's rigid-body dynamics to reproduce (4.26):

        Q_yaw   = l_t S_f F_h(w_t) cos x2 - j_mr w_m x4 sin x2 + (j_mr/T_mr)(u_v - x6) w_m' cos x2
        Q_pitch = l_m S_f F_v(w_m) + (j_tr/T_tr)(u_h - x5) w_t' - (c_cf - (E - D)/2) x3^2 sin 2x2
    """
    _, q = _terms(np.atleast_2d(np.asarray(x, dtype=float)), np.atleast_2d(np.asarray(u, dtype=float)),
                  params, rhs=False)
    return q


def linearization(params: TRMSParams = ACTUAL) -> dict[str, np.ndarray]:
    """A_h, B_h, A_v, B_v of (4.31)-(4.34): the Jacobian of (4.26) at X = 0, u = 0 for
    x_h = [x1, x3, x5], x_v = [x2, x4, x6] (B as (3, 1) columns). X = 0 is not an equilibrium
    (the gravity torque -g g_c is not zero there); the constant goes into Delta f_v."""
    p = params
    a_h23 = p.l_t * p.S_f * float(dF_h(0.0) * domega_t(0.0)) / (p.E + p.G)
    a_v23 = p.a_v * p.l_m * p.S_f * float(dF_v(0.0) * domega_m(0.0))
    A_h = np.array([[0.0, 1.0, 0.0], [0.0, -p.k_h / (p.E + p.G), a_h23], [0.0, 0.0, -1.0 / p.T_tr]])
    A_v = np.array([[0.0, 1.0, 0.0], [-p.a_v * p.g * p.g_s, -p.a_v * p.k_v, a_v23], [0.0, 0.0, -1.0 / p.T_mr]])
    B_h = np.array([[0.0], [0.0], [1.0 / p.T_tr]])
    B_v = np.array([[0.0], [0.0], [1.0 / p.T_mr]])
    return {"A_h": A_h, "B_h": B_h, "A_v": A_v, "B_v": B_v}


def printed_linearization(params: TRMSParams = ACTUAL) -> dict[str, np.ndarray]:
    """(4.31)-(4.34) with the printed numbers 301.88, 0.153 and 1114.65 (for comparison)."""
    p = params
    lin = linearization(p)
    lin["A_h"][1, 2] = 301.88 * p.l_t * p.S_f / (p.E + p.G)
    lin["A_v"][1, 0] = -0.153 * p.g
    lin["A_v"][1, 2] = 1114.65 * p.l_m * p.S_f
    return lin


# --------------------------------------------------------------------------- MuJoCo model


def _rotor_tensors(p: TRMSParams, physical: bool) -> tuple[float, np.ndarray, np.ndarray]:
    """Rotor bodies' total mass, mass moment (3,) and pivot inertia (3, 3) in the beam frame
    (spin joints at zero); zero for ``trms``. Main rotor: thin disc, axis beam z, at +l_m;
    tail rotor: thin disc, axis beam y, at -l_t."""
    if not physical:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    m = ROTOR_MASS
    moment = m * np.array([p.l_m - p.l_t, 0.0, 0.0])
    inertia = (np.diag([p.j_mr / 2, p.j_mr / 2, p.j_mr]) + m * np.diag([0.0, p.l_m ** 2, p.l_m ** 2])
               + np.diag([p.j_tr / 2, p.j_tr, p.j_tr / 2]) + m * np.diag([0.0, p.l_t ** 2, p.l_t ** 2]))
    return 2 * m, moment, inertia


def _pitch_body_inertia(p: TRMSParams) -> float:
    """Pitch moment of the beam about the pivot (<= 1/a_v; the armature carries the rest)."""
    return min(p.E, 1.0 / p.a_v)


def _beam_inertial(p: TRMSParams, rotor_mass: float, rotor_moment: np.ndarray, rotor_inertia: np.ndarray) -> tuple:
    """(mass, centre of mass (3,), inertia about it (3, 3)) of the beam body such that beam +
    rotors have mass BEAM_MASS, mass moment (g_c, 0, -g_s) and pivot inertia
    diag(D, I_pitch, E) in the beam frame."""
    m = BEAM_MASS - rotor_mass
    r = (np.array([p.g_c, 0.0, -p.g_s]) - rotor_moment) / m
    pivot = np.diag([p.D, _pitch_body_inertia(p), p.E]) - rotor_inertia
    icom = pivot - m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
    return m, r, icom


def _physical_inertia(i: np.ndarray) -> bool:
    ev = np.linalg.eigvalsh(0.5 * (i + i.T))
    return bool(np.all(ev > 0) and ev[0] + ev[1] >= ev[2] * (1 - 1e-12))


def build_model(params: TRMSParams = ACTUAL, timestep: float = TIMESTEP, integrator: str = "RK4",
                variant: str = "trms", saturation: bool = True) -> mujoco.MjModel:
    """Compile ``models/trms.xml`` (variant "trms") or ``models/trms_physical.xml``
    ("trms-physical") with ``params`` applied through MjSpec.

    Edits the beam's mass moments and inertia, armatures, damping, motor time constants,
    rotor inertias and positions, gravity, ``timestep`` [s] and ``integrator``. The motor
    dynamics are ``filter`` under RK4 and ``filterexact`` otherwise (each is the exact or
    consistent choice for that integrator). ``saturation``: clamp u_h, u_v to U_H_RANGE,
    U_V_RANGE (where (4.28) is monotone); off, the inputs are unlimited and the plant's ``apply``
    warns once when they leave those ranges.
    """
    if variant not in VARIANTS:
        raise ConfigError(f"variant must be one of {', '.join(VARIANTS)}, got {variant!r}")
    params.validate("plant")
    check_value("timestep", timestep, "positive")
    integ = integrator_enum(integrator)
    physical = variant == "trms-physical"
    spec = mujoco.MjSpec.from_file(str(paths.model_path(VARIANTS[variant])))
    p = params
    rotor_mass, rotor_moment, rotor_inertia = _rotor_tensors(p, physical)
    m, r, icom = _beam_inertial(p, rotor_mass, rotor_moment, rotor_inertia)
    if not _physical_inertia(icom):
        raise ConfigError("plant: the beam inertia left after the rotors and the mass moments is not physical")
    beam = spec.body("beam")
    beam.mass, beam.ipos = m, r
    beam.fullinertia = [icom[0, 0], icom[1, 1], icom[2, 2], icom[0, 1], icom[0, 2], icom[1, 2]]
    yaw, pitch = spec.joint("yaw"), spec.joint("pitch")
    yaw.armature, yaw.damping = p.G, [p.k_h, 0.0, 0.0]
    pitch.armature, pitch.damping = 1.0 / p.a_v - _pitch_body_inertia(p), [p.k_v, 0.0, 0.0]
    dyn = mujoco.mjtDyn.mjDYN_FILTER if integ == mujoco.mjtIntegrator.mjINT_RK4 else mujoco.mjtDyn.mjDYN_FILTEREXACT
    for name, tau, rng in (("u_h", p.T_tr, U_H_RANGE), ("u_v", p.T_mr, U_V_RANGE)):
        act = spec.actuator(name)
        act.dyntype = dyn
        act.dynprm[0] = tau
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE if saturation else mujoco.mjtLimited.mjLIMITED_FALSE
        act.ctrlrange = list(rng)
    if physical:   # thin discs: spin inertia j, transverse j/2
        for name, j, axis in (("main_rotor", p.j_mr, 2), ("tail_rotor", p.j_tr, 1)):
            body = spec.body(name)
            body.mass = ROTOR_MASS
            d = np.full(3, j / 2)
            d[axis] = j
            body.inertia = d
    ids = {name: i for i, name in enumerate(a.name for a in spec.actuators)}
    if not physical:   # the native torques of (4.26): forces.c kinds 1 (yaw) and 2 (pitch)
        spec.actuator("q_yaw").biasprm[:8] = [native.KINDS["trms-yaw"], p.l_t, p.S_f, p.j_mr, p.T_mr,
                                              ids["u_h"], ids["u_v"], ids["q_pitch"]]
        spec.actuator("q_pitch").biasprm[:9] = [native.KINDS["trms-pitch"], p.l_m, p.S_f, p.j_tr, p.T_tr,
                                                p.c_cf - 0.5 * (p.E - p.D), ids["u_h"], ids["u_v"], ids["q_yaw"]]
    else:              # thrusts (kind 5) and rotor motor torques (kind 6), from the rotor joint speeds
        jid = {j.name: i for i, j in enumerate(spec.joints)}
        thrust, motor = native.KINDS["trms-thrust"], native.KINDS["trms-rotor-motor"]
        spec.actuator("q_yaw").biasprm[:6] = [thrust, p.l_t, p.S_f, 1, jid["tail_spin"], jid["pitch"]]
        spec.actuator("q_pitch").biasprm[:6] = [thrust, p.l_m, p.S_f, 0, jid["main_spin"], -1]
        spec.actuator("q_main").biasprm[:6] = [motor, p.j_mr, p.T_mr, ROTOR_TRACKING_TIME, 0, ids["u_v"]]
        spec.actuator("q_tail").biasprm[:6] = [motor, p.j_tr, p.T_tr, ROTOR_TRACKING_TIME, 1, ids["u_h"]]
    spec.body("main_rotor_mount").pos = [p.l_m, 0.0, 0.0]
    spec.body("tail_rotor_mount").pos = [-p.l_t, 0.0, 0.0]
    spec.geom("beam_tube").fromto = [-p.l_t, 0.0, 0.0, p.l_m, 0.0, 0.0]
    spec.option.gravity = [0.0, 0.0, -p.g]
    spec.option.timestep = float(timestep)
    spec.option.integrator = int(integ)
    return spec.compile()


# --------------------------------------------------------------------------- plants


def _warn_outside(u: np.ndarray, lo: np.ndarray, hi: np.ndarray, stacklevel: int) -> bool:
    """Warn (RuntimeWarning) about the first input [u_h, u_v] outside [lo, hi], where the (4.28)
    fits are monotone; return whether it warned (callers warn once per plant)."""
    out = (u < lo) | (u > hi)
    if not np.any(out):
        return False
    bad = int(np.flatnonzero(np.any(out, axis=0))[0])
    warnings.warn(f"TRMS input {('u_h', 'u_v')[bad]} = {u[:, bad][out[:, bad]][0]:.6g} V is outside "
                  f"[{lo[bad]:g}, {hi[bad]:g}] V, where the (4.28) fits are monotone; saturation is off, "
                  "so the fits are used outside their valid range (warned once per plant)", RuntimeWarning,
                  stacklevel=stacklevel + 1)
    return True


class _WarnsOutsideRange:
    """``apply`` of a TRMS plant: with saturation off, the first command outside the range where
    the (4.28) fits are monotone warns once per plant (MuJoCo clamps it when saturation is on)."""

    _RANGE = np.array([U_H_RANGE, U_V_RANGE])

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        # saturated (ctrl-limited) inputs are clamped by MuJoCo: nothing to warn about
        self.warned = bool(np.all(self.model.actuator_ctrllimited[:2]))

    def apply(self, u: np.ndarray) -> None:
        """The commands [u_h, u_v] [V]."""
        if not self.warned:
            self.warned = _warn_outside(u, self._RANGE[:, 0], self._RANGE[:, 1], stacklevel=2)
        super().apply(u)


class TRMSPlant(_WarnsOutsideRange, DisplaySpinPlant):
    """The ``trms`` variant with its rotors spun for display at ω_m(x6), ω_t(x5): the printed
    model has no rotor joints."""

    ROTORS = (("main_rotor", np.array([0.0, 0.0, -1.0])), ("tail_rotor", np.array([0.0, 1.0, 0.0])))

    def rotor_speeds(self) -> np.ndarray:
        """[ω_m(x6), ω_t(x5)] (N, 2) [rad/s] of the current motor states."""
        act = self._act
        return np.stack([omega_m(act[:, 1]), omega_t(act[:, 0])], axis=1)


class TRMSPhysicalPlant(_WarnsOutsideRange, MujocoPlant):
    """The ``trms-physical`` variant: rotor bodies on spin joints; its thrusts and rotor motor
    torques are native (forces.c kinds 5, 6, evaluated at every RK4 stage)."""


def make_plant(params: TRMSParams | Sequence[TRMSParams] = ACTUAL, x0=(0.0, -0.5, 0.0, 0.0, 0.0, 0.0),
               substeps: int = 10, timestep: float = TIMESTEP, integrator: str = "RK4",
               variant: str = "trms", saturation: bool = True):
    """A :class:`mjsmc.plant.MujocoPlant` of the TRMS: one member per params entry, x0 (6,) or
    (N, 6) = [yaw, pitch, yaw rate, pitch rate, x5, x6] (default the thesis's x(0)). ``measure``
    reports q = [yaw, pitch], q' and q'' (the rotor spin joints of the physical variant are not
    measured) plus ``act`` = [x5, x6] and ``act_dot``."""

    x0 = np.atleast_2d(np.asarray(x0, dtype=float))
    if isinstance(params, TRMSParams):   # one plant for every initial state
        model = build_model(params, timestep, integrator, variant, saturation)
        models = [model] * x0.shape[0]
    else:
        models = [build_model(p, timestep, integrator, variant, saturation) for p in params]
    n = len(models)
    x0 = np.broadcast_to(x0, (n, 6))
    q0, v0 = x0[:, 0:2], x0[:, 2:4]
    if variant == "trms-physical":
        q0 = np.concatenate([q0, np.zeros((n, 2))], axis=1)
        v0 = np.concatenate([v0, omega_m(x0[:, 5:6]), omega_t(x0[:, 4:5])], axis=1)
    # every explicit force is native (forces.c), evaluated at every RK4 stage
    cls = TRMSPlant if variant == "trms" else TRMSPhysicalPlant
    return cls(models, q0, v0, substeps, act0=x0[:, 4:6], joints=("yaw", "pitch"), controls=2)
