"""Two-link planar manipulator of thesis section 5.4.2: MuJoCo model and analytic model (5.47).

Units are SI throughout: m, kg, kg*m^2, rad, rad/s, rad/s^2, N*m, m/s^2.

The arm moves in a vertical plane; q1 is measured from the horizontal, q2 relative to
link 1, and a positive angle raises the arm against gravity.  The link masses are point
masses at the link ends (m1 at joint 2, m2 at the tip) and J1, J2 are the motor rotor
inertias, modelled as joint armature.  With h = m2 l1 l2:

    M(q)  = [[(m1+m2) l1^2 + m2 l2^2 + 2 h cos q2 + J1,  m2 l2^2 + h cos q2],
             [m2 l2^2 + h cos q2,                         m2 l2^2 + J2      ]]
    C q'  = [-h sin q2 (q2'^2 + 2 q1' q2'),  h sin q2 q1'^2]
    G(q)  = [(m1+m2) l1 g cos q1 + m2 l2 g cos(q1+q2),  m2 l2 g cos(q1+q2)]

Thesis typo: (5.47) prints the second entry of C q' as ``m2 l1 l2 sin(q2) q2'^2``.  The
Lagrangian of this arm gives ``h sin q2 q1'^2`` (see ``TwoLinkDynamics.coriolis``), which is
also what MuJoCo's ``qfrc_bias`` reports; this module implements the derived form.

Equations (one per line)
------------------------
(5.27)  M(q)q̈ + C(q, q̇)q̇ + G(q) = τ + τ_d: the MuJoCo arm (:func:`build_model`); τ_d(t) is native
        (force actuators computed in C at every RK4 stage, :func:`mjsmc.native.add_sinusoid_forces`)
(5.47)  M(q), C(q, q̇)q̇, G(q): ``TwoLinkDynamics.M``, ``coriolis``, ``gravity`` (the MJCF matches)
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import mujoco
import numpy as np

from mjsmc import native, paths
from mjsmc.plants.validation import check_value, integrator_enum
from mjsmc.signals import SinusoidDisturbance

MODEL_FILE = "two_link_arm.xml"



@dataclass(frozen=True)
class TwoLinkParams:
    """Physical parameters of the two-link arm (Table 5.1; SI units).

    m1, m2: link (point) masses [kg]; l1, l2: link lengths [m];
    J1, J2: motor rotor inertias at the joints [kg*m^2]; g: gravity [m/s^2];
    b1, b2: viscous joint friction [N*m*s/rad] -- zero in the thesis ("friction terms are
    ignored"); a mismatch knob for the actual plant only, since (5.47) and so the nominal
    model have no friction term.
    """

    m1: float = 0.5
    m2: float = 1.5
    l1: float = 1.0
    l2: float = 0.85
    J1: float = 5.0
    J2: float = 5.0
    g: float = 9.81
    b1: float = 0.0
    b2: float = 0.0

    def validate(self, prefix: str = "plant") -> "TwoLinkParams":
        """Raise ConfigError (one line naming the bad value) if a parameter is invalid.

        m1, m2, l1, l2 must be positive and finite; J1, J2 zero or positive and finite;
        g finite.  Returns self so calls can be chained.
        """
        rules = {"m1": "positive", "m2": "positive", "l1": "positive", "l2": "positive",
                 "J1": "non-negative", "J2": "non-negative", "g": "finite",
                 "b1": "non-negative", "b2": "non-negative"}
        for f in fields(self):
            check_value(f"{prefix}.{f.name}", getattr(self, f.name), rules[f.name])
        return self




ACTUAL = TwoLinkParams()
"""Actual plant parameters of Table 5.1."""

NOMINAL = TwoLinkParams(m1=0.4, m2=1.2)
"""Nominal model of Table 5.1 (hat m1 = 0.4 kg, hat m2 = 1.2 kg; other values as ACTUAL)."""


# --------------------------------------------------------------------------- MuJoCo model


def build_model(params: TwoLinkParams, timestep: float, integrator: str = "RK4",
                disturbance: SinusoidDisturbance | None = None) -> mujoco.MjModel:
    """Compile ``models/two_link_arm.xml`` with ``params`` applied through MjSpec.

    Edits the point masses, link lengths (link2 position, mass locations, tip site and
    visual geoms), armature J1/J2, gravity, ``timestep`` [s] and ``integrator``
    ("Euler", "RK4", "implicit", "implicitfast"; case-insensitive), then compiles.
    A ``disturbance`` τ_d(t) (section 5.4.2) is compiled in as native force actuators after
    tau1, tau2 (``tau_d1``, ``tau_d2``: :func:`mjsmc.native.add_sinusoid_forces`), so MuJoCo
    evaluates it at every integrator stage.
    Raises ConfigError for invalid parameters, timestep or integrator name.
    """
    params.validate("plant")
    check_value("timestep", timestep, "positive")
    spec = mujoco.MjSpec.from_file(str(paths.model_path(MODEL_FILE)))
    _apply_params(spec, params)
    if disturbance is not None:
        amp, omega, phase = (np.asarray(x, dtype=float) for x in (disturbance.amplitude, disturbance.omega,
                                                                    disturbance.phase))
        for i, joint in enumerate(("q1", "q2")):
            native.add_sinusoid_forces(spec, joint, zip(disturbance.scale * amp[i], omega[i], phase[i]),
                                       f"tau_d{i + 1}")
    spec.option.timestep = float(timestep)
    spec.option.integrator = int(integrator_enum(integrator))
    return spec.compile()


def _apply_params(spec: mujoco.MjSpec, p: TwoLinkParams) -> None:
    """Write masses, lengths, armature and gravity of ``p`` into ``spec`` (in place)."""
    link1, link2 = spec.body("link1"), spec.body("link2")
    link1.mass, link1.ipos = p.m1, [p.l1, 0.0, 0.0]
    link2.mass, link2.ipos = p.m2, [p.l2, 0.0, 0.0]
    link2.pos = [p.l1, 0.0, 0.0]
    spec.joint("q1").armature = p.J1
    spec.joint("q2").armature = p.J2
    spec.joint("q1").damping = [p.b1, 0.0, 0.0]
    spec.joint("q2").damping = [p.b2, 0.0, 0.0]
    spec.option.gravity = [0.0, 0.0, -p.g]
    spec.geom("link1_capsule").fromto = [0.0, 0.0, 0.0, p.l1, 0.0, 0.0]
    spec.geom("link2_capsule").fromto = [0.0, 0.0, 0.0, p.l2, 0.0, 0.0]
    spec.geom("mass1").pos = [p.l1, 0.0, 0.0]
    spec.geom("mass2").pos = [p.l2, 0.0, 0.0]
    motor2 = spec.geom("motor2")
    ft = np.array(motor2.fromto, dtype=float)
    ft[[0, 3]] = p.l1
    motor2.fromto = ft
    spec.site("tip").pos = [p.l2, 0.0, 0.0]


# --------------------------------------------------------------------------- analytic model


class TwoLinkDynamics:
    """Analytic dynamics (5.47) of the two-link arm, batched over a leading axis.

    Used as the controller's nominal model (M0, C0, G0).  Every method takes arrays of
    shape (N, 2) (angles q [rad], rates qd [rad/s], accelerations qdd [rad/s^2], torques
    tau [N*m]) and returns (N, 2, 2) matrices or (N, 2) vectors.
    """

    def __init__(self, params: TwoLinkParams = ACTUAL, prefix: str = "nominal") -> None:
        """Store ``params`` (validated; ``prefix`` names them in error messages)."""
        self.params = params.validate(prefix)
        p = params
        self._a = (p.m1 + p.m2) * p.l1 ** 2 + p.m2 * p.l2 ** 2 + p.J1  # M11 without cos term
        self._b = p.m2 * p.l2 ** 2  # m2 l2^2
        self._h = p.m2 * p.l1 * p.l2  # m2 l1 l2
        self._g1 = (p.m1 + p.m2) * p.l1 * p.g  # gravity coefficient of cos q1
        self._g2 = p.m2 * p.l2 * p.g  # gravity coefficient of cos(q1+q2)

    def M(self, q: np.ndarray) -> np.ndarray:
        """Inertia matrix M(q) [kg*m^2], shape (N, 2, 2)."""
        q = np.asarray(q, dtype=float)
        hc = self._h * np.cos(q[:, 1])
        m12 = self._b + hc
        m22 = np.full_like(hc, self._b + self.params.J2)
        return _stack2x2(self._a + 2.0 * hc, m12, m12, m22)

    def Minv(self, q: np.ndarray) -> np.ndarray:
        """Inverse inertia matrix M(q)^-1 [1/(kg*m^2)], shape (N, 2, 2), closed form."""
        m = self.M(q)
        det = m[:, 0, 0] * m[:, 1, 1] - m[:, 0, 1] * m[:, 1, 0]
        return _stack2x2(m[:, 1, 1], -m[:, 0, 1], -m[:, 1, 0], m[:, 0, 0]) / det[:, None, None]

    def coriolis(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Centripetal/Coriolis torque C(q, qd) qd [N*m], shape (N, 2).

        From the Lagrangian L = T - V with
        T = 1/2 ((m1+m2) l1^2 + J1) q1'^2 + 1/2 m2 l2^2 (q1'+q2')^2
            + m2 l1 l2 cos q2 q1' (q1'+q2') + 1/2 J2 q2'^2
        the velocity-product terms are [-h s2 (q2'^2 + 2 q1' q2'), h s2 q1'^2],
        h = m2 l1 l2.  (The thesis prints q2'^2 in the second entry: a typo.)
        """
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        hs = self._h * np.sin(q[:, 1])
        w1, w2 = qd[:, 0], qd[:, 1]
        return _pair(-hs * (w2 * w2 + 2.0 * w1 * w2), hs * w1 * w1)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torque G(q) [N*m], shape (N, 2)."""
        q = np.asarray(q, dtype=float)
        c12 = self._g2 * np.cos(q[:, 0] + q[:, 1])
        return _pair(self._g1 * np.cos(q[:, 0]) + c12, c12)

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Bias torque C(q, qd) qd + G(q) [N*m] (MuJoCo's ``qfrc_bias``), shape (N, 2)."""
        return self.coriolis(q, qd) + self.gravity(q)

    def Mdot(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Time derivative dM/dt = (dM/dq2) q2' [kg*m^2/s], shape (N, 2, 2)."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        d = -self._h * np.sin(q[:, 1]) * qd[:, 1]
        return _stack2x2(2.0 * d, d, d, np.zeros_like(d))

    def bias_dot(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Time derivative d/dt [C(q, qd) qd + G(q)] along (q, qd, qdd) [N*m/s], shape (N, 2)."""
        q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
        w1, w2, a1, a2 = qd[:, 0], qd[:, 1], qdd[:, 0], qdd[:, 1]
        hs, hc = self._h * np.sin(q[:, 1]), self._h * np.cos(q[:, 1])
        dc1 = -hc * w2 * (w2 * w2 + 2.0 * w1 * w2) - 2.0 * hs * (w2 * a2 + a1 * w2 + w1 * a2)
        dc2 = hc * w2 * w1 * w1 + 2.0 * hs * w1 * a1
        dg12 = -self._g2 * np.sin(q[:, 0] + q[:, 1]) * (w1 + w2)
        dg1 = -self._g1 * np.sin(q[:, 0]) * w1 + dg12
        return _pair(dc1 + dg1, dc2 + dg12)

    def terms(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
              tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(M(q), M(q)⁻¹(τ − C q̇ − G), Ṁ, d/dt(C q̇ + G)) at one state, the trigonometry shared:
        each equal bit for bit to :meth:`M`, :meth:`forward_accel`, :meth:`Mdot`, :meth:`bias_dot`
        (a controller's per-tick model terms in a few array operations)."""
        q1, q2 = q[:, 0], q[:, 1]
        w1, w2, a1, a2 = qd[:, 0], qd[:, 1], qdd[:, 0], qdd[:, 1]
        s2, c2 = np.sin(q2), np.cos(q2)
        hs, hc = self._h * s2, self._h * c2
        q12 = q1 + q2
        g12 = self._g2 * np.cos(q12)
        m11, m12, m22 = self._a + 2.0 * hc, self._b + hc, self._b + self.params.J2
        M = np.empty((q.shape[0], 2, 2))
        M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1] = m11, m12, m12, m22
        det = m11 * m22 - m12 * m12
        r1 = tau[:, 0] - (-hs * (w2 * w2 + 2.0 * w1 * w2) + (self._g1 * np.cos(q1) + g12))
        r2 = tau[:, 1] - (hs * w1 * w1 + g12)
        acc = np.empty_like(q)
        acc[:, 0] = (m22 / det) * r1 + (-m12 / det) * r2
        acc[:, 1] = (-m12 / det) * r1 + (m11 / det) * r2
        d = -hs * w2
        Mdot = np.empty_like(M)
        Mdot[:, 0, 0], Mdot[:, 0, 1], Mdot[:, 1, 0], Mdot[:, 1, 1] = 2.0 * d, d, d, 0.0
        dc1 = -hc * w2 * (w2 * w2 + 2.0 * w1 * w2) - 2.0 * hs * (w2 * a2 + a1 * w2 + w1 * a2)
        dc2 = hc * w2 * w1 * w1 + 2.0 * hs * w1 * a1
        dg12 = -self._g2 * np.sin(q12) * (w1 + w2)
        bdot = np.empty_like(q)
        bdot[:, 0] = dc1 + (-self._g1 * np.sin(q1) * w1 + dg12)
        bdot[:, 1] = dc2 + dg12
        return M, acc, Mdot, bdot

    def forward_accel(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Joint acceleration M(q)^-1 (tau - C qd - G) [rad/s^2], shape (N, 2)."""
        rhs = np.asarray(tau, dtype=float) - self.bias(q, qd)
        return np.einsum("nij,nj->ni", self.Minv(q), rhs)


def _stack2x2(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Four (N,) arrays as (N, 2, 2) matrices [[a, b], [c, d]] (filled, not np.stack: this runs
    several times per control tick on tiny arrays)."""
    out = np.empty((a.shape[0], 2, 2))
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1] = a, b, c, d
    return out


def _pair(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Two (N,) arrays as (N, 2) vectors."""
    out = np.empty((a.shape[0], 2))
    out[:, 0], out[:, 1] = a, b
    return out
