"""Quanser QNET 1-DOF VTOL of thesis section 4.5 (Table 4.5, (4.139)-(4.140)) and Appendix A.1.

Units are SI: m, kg, kg*m^2, rad, rad/s, s, N*m; the input u in V, the motor current in A.

The input u (MuJoCo ctrl) is the motor voltage *about its trim value* V_eq = R_m i_eq, and the
pitch theta (the thesis's x1) is measured from the horizontal, which is the trim (A.1.4): u = 0
holds theta = 0. (4.140) has no gravity term and an equilibrium at x = 0, u = 0, so its u can
only be the voltage deviation; the thesis calls it "the motor voltage V_m" (4.139).

Variants (derivation, numbers and the thesis's typos in docs/vtol-model.md):

* ``"vtol"`` (``models/vtol.xml``): (4.140) exactly in the small signal. One arm body on a
  pitch hinge; pivot inertia j (rigid arm + hub armature), joint damping 0.576 j and stiffness
  10.7 j (the printed (4.140) coefficients, not Table 4.5's b_v = 0.002, k = 0.0373, which give
  0.5764 and 10.749), gravity from the masses (A.1.1), an actuator of gain 57.78 j [N*m/V]
  (torques: j is the inertia at l2_nominal, so moving the counterweight changes only the
  inertia and the gravity moment) with a constant bias
  k_t i_eq (the trim torque). No electrical state: (4.140) has none. Its linearisation at
  theta = 0 is (4.140) (gravity -g M cos(theta) has zero slope there); the only
  nonlinearity is the gravity curvature g M (1 - cos theta).
* ``"vtol-physical"`` (``models/vtol_physical.xml``): the same arm with the motor (A.1.9) as a
  first-order actuator state (``filter`` under RK4, ``filterexact`` otherwise), gain k_t/R_m:
  x = [theta, theta', i_m - i_eq], see :func:`physical_model`.

Everything is native MuJoCo (no generalised-force callback), so ``mujoco.batch`` steps it as is.

Equations (one per line)
------------------------
(4.139)  G(s) = 57.78/(s² + 0.576 s + 10.7): the ``vtol`` MJCF's coefficients (``B_THESIS``,
         ``A21_THESIS``, ``A22_THESIS``, set in :func:`build_model`)
(4.140)  ẋ = [[0, 1], [−10.7, −0.576]]x + [0, 57.78]ᵀ(u + f_m): :func:`thesis_model`; the ``vtol``
         MJCF in the small signal (:func:`build_model`); f_m enters through B (:func:`input_gain`)
(4.141)  f_m(x, t) = 0.25 sin(0.1 x1): the native actuator ``f_m`` (mjsmc/native/forces.c kind 3,
         at every RK4 stage; ``fm_amplitude``, ``fm_omega`` in its biasprm, :func:`build_model`)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields, replace

import mujoco
import numpy as np

from mjsmc import native, paths
from mjsmc.errors import ConfigError
from mjsmc.plant import DisplaySpinPlant
from mjsmc.plants.validation import check_value, integrator_enum

VARIANTS = {"vtol": "vtol.xml", "vtol-physical": "vtol_physical.xml"}

TIMESTEP = 1e-4
"""[s] Physics step (RK4): the thesis's simulation step (section 4.5.2, "Runge Kutta 4 ... 0.1 ms")."""

B_THESIS = 57.78
"""[rad/(V s^2)] Input gain printed in (4.139)-(4.140)."""
A21_THESIS = -10.7
A22_THESIS = -0.576

POINT_INERTIA = 1e-9
"""[kg m^2] Principal inertias given to the point-mass bodies (MuJoCo needs positive ones);
compensated in the armature so the pivot inertia is exact."""

ENCODER_COUNTS_PER_REV = 4096
"""Recommended encoder resolution for ``loop.quantization`` (2 pi / 4096 = 1.534e-3 rad): the
QNET VTOL's quadrature encoder as I recall the Quanser spec (not verified here, see the doc)."""



@dataclass(frozen=True)
class VTOLParams:
    """Table 4.5 (QNET manual [88]) plus masses and lengths of my choosing (Table 4.5 has none).

    L_m [H] 53.8 mH, R_m [ohm] 3, k_t [N*m/A] 0.0108, j [kg*m^2] 0.00347 (pivot inertia with the
    counterweight at l2_nominal), b_v [N*m*s/rad] 0.002, k [N*m/rad] 0.0373, g [m/s^2].
    Not in the thesis (plausible for the QNET arm, docs/vtol-model.md): m1 fan+motor [kg] at
    l1 [m] (fan side, +x), m_h arm [kg] of length L_h [m] from the pivot toward the fan (centre of
    mass at L_h/2, as (A.1.1) has it), m2 counterweight [kg] at l2 [m] on the other side.
    l2 is the adjustable counterweight position; l2_nominal is where the pivot inertia equals j
    (the hub armature j - I_rigid(l2_nominal) is fixed, so moving the counterweight changes the
    inertia by m2 (l2^2 - l2_nominal^2) and the gravity moment by -m2 (l2 - l2_nominal)).
    """

    L_m: float = 0.0538
    R_m: float = 3.0
    k_t: float = 0.0108
    j: float = 0.00347
    b_v: float = 0.002
    k: float = 0.0373
    g: float = 9.81
    m1: float = 0.065
    l1: float = 0.15
    m_h: float = 0.04
    L_h: float = 0.16
    m2: float = 0.085
    l2: float = 0.14
    l2_nominal: float = 0.14
    # "vtol" only: scale of (4.140)'s A and B in the actual plant (the Fig. 4.20 experiment reads
    # "Â = 1.25A, B̂ = 1.25B" as spring, damping and input gain ×1.25, inertia unchanged)
    scale_AB: float = 1.0
    # the matched uncertainty (4.141) f_m = fm_amplitude sin(fm_omega x1) [V], entering through B
    fm_amplitude: float = 0.0
    fm_omega: float = 0.1

    _RULES = {"L_m": "positive", "R_m": "positive", "k_t": "positive", "j": "positive", "b_v": "non-negative",
              "k": "non-negative", "g": "finite", "m1": "positive", "l1": "positive", "m_h": "positive",
              "L_h": "positive", "m2": "positive", "l2": "non-negative", "l2_nominal": "non-negative",
              "scale_AB": "positive", "fm_amplitude": "finite", "fm_omega": "finite"}

    def validate(self, prefix: str = "plant") -> "VTOLParams":
        """Raise ConfigError (one line naming the bad value) if a parameter is invalid; return self."""
        for f in fields(self):
            check_value(f"{prefix}.{f.name}", getattr(self, f.name), self._RULES[f.name])
        if self.l1 > self.L_h:
            raise ConfigError(f"{prefix}.l1 = {self.l1!r} m puts the fan beyond the arm end L_h = {self.L_h!r} m")
        if hub_armature(self) < 0.0:
            raise ConfigError(f"{prefix}.j = {self.j!r} kg m^2 is below the arm's rigid-body inertia "
                              f"{rigid_inertia(self, self.l2_nominal):.6g} kg m^2 at l2_nominal")
        if trim_current(self) <= 0.0:
            raise ConfigError(f"{prefix}.l2 = {self.l2!r} m: the counterweight outweighs the fan side, so the "
                              f"trim current {trim_current(self):.4g} A is not positive (the fan cannot pull down)")
        return self


ACTUAL = VTOLParams()


def mass_moment(p: VTOLParams) -> float:
    """Fan-side mass moment M = m1 l1 + m_h L_h/2 - m2 l2 [kg m] of (A.1.1)."""
    return p.m1 * p.l1 + 0.5 * p.m_h * p.L_h - p.m2 * p.l2


def rigid_inertia(p: VTOLParams, l2: float | None = None) -> float:
    """Rigid-body pivot inertia (A.1.6) [kg m^2]: point masses m1, m2, uniform rod m_h L_h^2/3
    (plus the POINT_INERTIA the point bodies carry in MuJoCo)."""
    l2 = p.l2 if l2 is None else l2
    return p.m1 * p.l1 ** 2 + p.m_h * p.L_h ** 2 / 3.0 + p.m2 * l2 ** 2 + 2 * POINT_INERTIA


def hub_armature(p: VTOLParams) -> float:
    """Hub/shaft inertia [kg m^2] making the pivot inertia j at l2_nominal."""
    return p.j - rigid_inertia(p, p.l2_nominal)


def pivot_inertia(p: VTOLParams) -> float:
    """Total pivot inertia at the current counterweight position [kg m^2] (= j at l2_nominal)."""
    return hub_armature(p) + rigid_inertia(p)


def trim_current(params: VTOLParams = ACTUAL) -> float:
    """i_eq of (A.1.4) [A]: k_t i_eq = g (m1 l1 + m_h L_h/2 - m2 l2) (0.9537 A for ACTUAL)."""
    return params.g * mass_moment(params) / params.k_t


def nominal_trim_current(params: VTOLParams = ACTUAL) -> float:
    """The trim current at the counterweight's nominal position l2_nominal [A]. The rig's trim
    voltage V_eq = R_m i_eq is set for the nominal arm, and u is measured from it, so moving
    the counterweight leaves the trim where it was: the changed gravity moment
    g m2 (l2_nominal - l2) cos(theta) is a torque the controller has to reject."""
    return trim_current(replace(params, l2=params.l2_nominal))


def trim_voltage(params: VTOLParams = ACTUAL) -> float:
    """V_eq = R_m i_eq(l2_nominal) [V], the motor voltage that u is measured from."""
    return params.R_m * nominal_trim_current(params)


def thesis_model() -> tuple[np.ndarray, np.ndarray]:
    """(A (2, 2), B (2, 1)) of (4.140) as printed: x = [theta, theta'], u [V]."""
    return (np.array([[0.0, 1.0], [A21_THESIS, A22_THESIS]]), np.array([[0.0], [B_THESIS]]))


def table_model(params: VTOLParams = ACTUAL) -> tuple[np.ndarray, np.ndarray]:
    """(A.1.13) evaluated from the parameters (k/j, b_v/j, k_t/(j L_m)) instead of the printed
    rounding: what the ``vtol`` MJCF would be with 57.78 recomputed (57.851, see the doc)."""
    J = pivot_inertia(params)
    return (np.array([[0.0, 1.0], [-params.k / J, -params.b_v / J]]),
            np.array([[0.0], [params.k_t / (J * params.L_m)]]))


def physical_model(params: VTOLParams = ACTUAL) -> tuple[np.ndarray, np.ndarray]:
    """(A (3, 3), B (3, 1)) of the ``vtol-physical`` MJCF linearised at the trim.

    x = [theta, theta', i_m - i_eq], u = v_m - V_eq [V]:
        theta''  = (-k theta - b_v theta' + k_t (i_m - i_eq)) / J     (A.1.5) + (A.1.1)-(A.1.4)
        i_m'     = (u - R_m (i_m - i_eq)) / L_m                        (A.1.9)
    J = pivot_inertia(params) (j at l2_nominal); gravity -g M cos(theta) adds nothing at theta = 0.
    """
    p = params
    J = pivot_inertia(p)
    A = np.array([[0.0, 1.0, 0.0], [-p.k / J, -p.b_v / J, p.k_t / J], [0.0, 0.0, -p.R_m / p.L_m]])
    B = np.array([[0.0], [0.0], [1.0 / p.L_m]])
    return A, B


def reduced_physical_model(params: VTOLParams = ACTUAL) -> tuple[np.ndarray, np.ndarray]:
    """The correct form of (A.1.12)-(A.1.13): the motor pole neglected (L_m -> 0, i_m = V/R_m), so
    the input gain is k_t/(j R_m) = 1.0375 rad/(V s^2), not k_t/(j L_m)."""
    p = params
    J = pivot_inertia(p)
    return (np.array([[0.0, 1.0], [-p.k / J, -p.b_v / J]]), np.array([[0.0], [p.k_t / (J * p.R_m)]]))


def build_model(params: VTOLParams = ACTUAL, timestep: float = TIMESTEP, integrator: str = "RK4",
                variant: str = "vtol") -> mujoco.MjModel:
    """Compile ``models/vtol.xml`` ("vtol") or ``models/vtol_physical.xml`` ("vtol-physical")
    with ``params`` applied through MjSpec: masses, positions and inertias, hub armature,
    damping and stiffness (0.576 j, 10.7 j for "vtol"; b_v, k for "vtol-physical"), the actuator
    gain (57.78 j for "vtol", k_t/R_m for "vtol-physical"), the motor time
    constant L_m/R_m (``filter`` under RK4, ``filterexact`` otherwise), the trim bias k_t i_eq,
    gravity, ``timestep`` [s] and ``integrator``."""
    if variant not in VARIANTS:
        raise ConfigError(f"variant must be one of {', '.join(VARIANTS)}, got {variant!r}")
    p = params.validate("plant")
    check_value("timestep", timestep, "positive")
    integ = integrator_enum(integrator)
    spec = mujoco.MjSpec.from_file(str(paths.model_path(VARIANTS[variant])))
    arm = spec.body("arm")
    arm.mass, arm.ipos = p.m_h, [0.5 * p.L_h, 0.0, 0.0]
    i_rod = p.m_h * p.L_h ** 2 / 12.0   # about the rod's centre
    arm.inertia = [POINT_INERTIA, i_rod, i_rod]
    fan, cw = spec.body("fan"), spec.body("counterweight")
    fan.mass, fan.pos = p.m1, [p.l1, 0.0, 0.0]
    cw.mass, cw.pos = p.m2, [-p.l2, 0.0, 0.0]
    for b in (fan, cw):
        b.inertia = [POINT_INERTIA] * 3
    spec.geom("arm_tube").fromto = [-max(p.l2, 0.02), 0.0, 0.0, p.L_h, 0.0, 0.0]
    # the rod's own POINT_INERTIA about x does not enter the pitch (y) axis: rigid_inertia counts
    # the two point bodies' only
    joint = spec.joint("pitch")
    joint.armature = hub_armature(p)
    if variant == "vtol":   # (4.140)'s printed coefficients times j (torques at l2_nominal)
        joint.damping = [-A22_THESIS * p.j * p.scale_AB, 0.0, 0.0]
        joint.stiffness = [-A21_THESIS * p.j * p.scale_AB, 0.0, 0.0]
    else:
        joint.damping = [p.b_v, 0.0, 0.0]
        joint.stiffness = [p.k, 0.0, 0.0]
    act = spec.actuator("u")
    bias = p.k_t * nominal_trim_current(p)   # the trim torque of the nominal arm
    act.biasprm[:3] = [bias, 0.0, 0.0]
    if variant == "vtol":
        act.gainprm[0] = B_THESIS * p.j * p.scale_AB
    else:
        act.gainprm[0] = p.k_t / p.R_m
        act.dyntype = mujoco.mjtDyn.mjDYN_FILTER if integ == mujoco.mjtIntegrator.mjINT_RK4 \
            else mujoco.mjtDyn.mjDYN_FILTEREXACT
        act.dynprm[0] = p.L_m / p.R_m
    # (4.141) as a native torque (mjsmc/native/forces.c kind 3), at every integrator stage
    spec.actuator("f_m").biasprm[:3] = [native.KINDS["vtol-fm"], p.fm_amplitude * input_gain(p, variant), p.fm_omega]
    spec.option.gravity = [0.0, 0.0, -p.g]
    spec.option.timestep = float(timestep)
    spec.option.integrator = int(integ)
    return spec.compile()


def input_gain(p: VTOLParams, variant: str) -> float:
    """Torque per volt of the input channel [N·m/V] (f_m enters through B, (4.140))."""
    return B_THESIS * p.j * p.scale_AB if variant == "vtol" else p.k_t / p.R_m


DISPLAY_FAN_SPEED = 2.0 * np.pi * 2.0
"""[rad/s] Drawn propeller speed at the trim current (display only: the thesis's model has no
fan-speed state, and the real fan's thousands of rpm would alias at the recording's frame
rate). Thrust grows as the speed squared and is k_t i_m here, so the drawn speed is
DISPLAY_FAN_SPEED * sqrt(max(i_m, 0) / i_eq)."""


class VTOLPlant(DisplaySpinPlant):
    """MujocoPlant whose ``measure`` reports ``act`` = [i_m] [A] (absolute motor current) and
    ``act_dot`` = [i_m'] [A/s]; the propeller body is drawn spinning (:data:`DISPLAY_FAN_SPEED`).

    "vtol-physical": from the actuator state R_m (i_m - i_eq). "vtol": (4.140) has no electrical
    state; ``act`` is the current that gives (4.140)'s torque, i_eq + 57.78 J u / k_t (algebraic,
    ``act_dot`` = 0)."""

    ROTORS = (("propeller", np.array([0.0, 0.0, 1.0])),)

    def __init__(self, models, q0, qdot0, substeps, params: Sequence[VTOLParams], variant: str, act0=None):
        super().__init__(models, q0, qdot0, substeps, act0=act0, joints=("pitch",), controls=1)
        self.variant = variant
        self._i_eq = np.array([[nominal_trim_current(p)] for p in params])
        self._R = np.array([[p.R_m] for p in params])
        self._ga = np.array([[B_THESIS * p.j / p.k_t] for p in params])

    def motor_current(self) -> np.ndarray:
        """i_m (N, 1) [A] of the current state and held command."""
        if self.variant == "vtol-physical":
            return self._i_eq + self._act / self._R
        return self._i_eq + self._ga * self._ctrl[:, :1]

    def rotor_speeds(self) -> np.ndarray:
        """Drawn propeller speed (N, 1) [rad/s], display only (:data:`DISPLAY_FAN_SPEED`)."""
        return DISPLAY_FAN_SPEED * np.sqrt(np.maximum(self.motor_current(), 0.0) / self._i_eq)

    def measure(self, t, disturbance=None):
        out = super().measure(t, disturbance)
        out["act"] = self.motor_current()
        out["act_dot"] = out["act_dot"] / self._R if self.variant == "vtol-physical" else np.zeros((self.n_batch, 1))
        return out


def make_plant(params: VTOLParams | Sequence[VTOLParams] = ACTUAL, x0=(-0.45, 0.0), substeps: int = 10,
               timestep: float = TIMESTEP, integrator: str = "RK4", variant: str = "vtol") -> VTOLPlant:
    """A :class:`VTOLPlant`: one member per params entry (or per row of x0 for one VTOLParams).

    x0 (2,) or (N, 2) = [theta, theta'] [rad, rad/s], default the thesis's x(0) = [-0.45, 0];
    the motor current starts at the trim, i_m(0) = i_eq. ``measure`` gives q = [theta] (rad from
    the horizontal = the trim, the thesis's x1), qdot, qddot, act = [i_m] [A], act_dot. The
    input (``apply``) is u = v_m - V_eq [V], shape (N, 1). Default: 10 substeps of 0.1 ms (1 kHz).
    """
    if variant not in VARIANTS:
        raise ConfigError(f"variant must be one of {', '.join(VARIANTS)}, got {variant!r}")
    x0 = np.atleast_2d(np.asarray(x0, dtype=float))
    if x0.shape[1] != 2:
        raise ConfigError(f"initial state must be [theta, theta_dot], got shape {x0.shape}")
    if isinstance(params, VTOLParams):
        model = build_model(params, timestep, integrator, variant)
        plist = [params] * x0.shape[0]
        models = [model] * x0.shape[0]
    else:
        plist = list(params)
        models = [build_model(p, timestep, integrator, variant) for p in plist]
    n = len(models)
    x0 = np.broadcast_to(x0, (n, 2))
    act0 = np.zeros((n, 1)) if variant == "vtol-physical" else None
    return VTOLPlant(models, x0[:, :1], x0[:, 1:2], substeps, plist, variant, act0=act0)


def with_counterweight(params: VTOLParams, l2: float) -> VTOLParams:
    """``params`` with the counterweight moved to l2 [m] (j stays the inertia at l2_nominal)."""
    return replace(params, l2=float(l2))
