"""MuJoCo plant: N copies of one MJCF stepped together through ``mujoco.batch``.

The plant knows nothing of controllers. It gives measurements (q, q̇ and the true joint
acceleration q̈ at the current instant), takes actuator commands, and advances physics by an
integer number of substeps with an external generalised force (the disturbance) re-evaluated
at every substep. Each batch member may run its own compiled model (different *actual*
parameters); they must share the model structure, as models compiled from one MjSpec do.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import mujoco
import mujoco.batch
import numpy as np

Disturbance = Callable[[np.ndarray], np.ndarray]
"""Maps times (k,) [s] to generalised forces (k, nv) [N·m for hinge joints]."""

GeneralizedForce = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float], np.ndarray]
"""State-dependent generalised force of the plant itself (terms MuJoCo's rigid-body dynamics does
not produce, e.g. rotor thrust from actuator states): ``f(qpos (N, nq), qvel (N, nv), act (N, na),
ctrl (N, nu), physics_dt) -> (N, nv)``, the force to hold over the next ``physics_dt`` seconds from
this state (``physics_dt == 0``: the instantaneous force, used by ``measure``). The arrays are live views of the
batch state: read them, do not keep or write them. ``mujoco.batch`` accepts no Python callbacks,
so such a force cannot be re-evaluated at the integrator's stages; it is evaluated once per physics
step and held, and the function may look ahead over ``physics_dt`` (the physical TRMS variant's
returns its value at the step's predicted midpoint). A force evaluated at every stage is a native
one instead (:mod:`mjsmc.native`: an actuator with ``biastype="user"``, computed in C)."""


_NONE = np.zeros(0, dtype=np.intp)      # no member (unstable_members' usual answer)

BATCH_THREADS = 0
"""Threads of each ``mujoco.batch.Batch`` (0: MuJoCo's choice, up to every core for a large
batch). Sweep workers set 1, so that K worker processes share K cores without
oversubscription; the thread count does not change results."""


class MujocoPlant:
    """A batch of MuJoCo simulations of one plant structure.

    Parameters
    ----------
    models : one compiled MjModel per batch member (same structure, timestep and integrator).
    q0, qdot0 : (N, nq) and (N, nv) initial joint positions [rad] and velocities [rad/s].
    substeps : physics steps per control period; the physics step ``physics_dt`` is ``model.opt.timestep``.
    act0 : (N, na) initial actuator states (default zero); only for models with actuator dynamics.
    generalized_force : optional :data:`GeneralizedForce`, evaluated at the start of every physics
        step (and by ``measure``) and added to the disturbance. None (the default) leaves the
        stepping exactly as without it.
    joints : names of the joints ``measure`` reports as q, q̇, q̈ (default: all, in model order);
        e.g. the TRMS's yaw and pitch without its rotor spin joints.
    controls : how many leading actuators the controller commands (default: all). The others
        are the model's native force actuators (``biastype="user"``, :mod:`mjsmc.native`), whose
        force MuJoCo computes by mjsmc's C callback at every integrator stage.
    native_disturbance : the disturbance the models already apply as native force actuators
        (e.g. the arm's τ_d, :func:`mjsmc.plants.two_link.build_model`). ``measure`` and
        ``advance`` given this disturbance (or an equal one) leave it to MuJoCo; a different one
        is refused, as it would act twice.
    """

    output_key = "q"
    UNSTABLE = "MuJoCo found the simulation unstable and reset it"   # the loop's divergence reason

    def __init__(self, models: Sequence[mujoco.MjModel], q0: np.ndarray, qdot0: np.ndarray, substeps: int,
                 act0: np.ndarray | None = None, generalized_force: GeneralizedForce | None = None,
                 joints: Sequence[str] | None = None, controls: int | None = None,
                 native_disturbance: Disturbance | None = None) -> None:
        if not models:
            raise ValueError("MujocoPlant needs at least one model")
        self.models = list(models)
        self.model = self.models[0]
        self._nu = int(self.model.nu if controls is None else controls)
        self.native = bool(np.any(self.model.actuator_biastype == mujoco.mjtBias.mjBIAS_USER))
        if self.native:
            from mjsmc import native

            native.install()
        self.n_batch = len(self.models)
        self.substeps = int(substeps)
        self.physics_dt = float(self.model.opt.timestep)
        self._batch = mujoco.batch.Batch(self.model, nsim=self.n_batch, nthread=BATCH_THREADS)
        if self.n_batch > 1 or models[0] is not self.model:
            self._batch.set_models(self.models)
        self._qpos = self._batch.bind("qpos")
        self._qvel = self._batch.bind("qvel")
        self._ctrl = self._batch.bind("ctrl")
        self._qfrc = self._batch.bind("qfrc_applied")
        self._time = self._batch.bind("time")
        self._qacc = self._batch.bind("qacc")
        self._xpos = self._batch.bind("xpos")
        self._xquat = self._batch.bind("xquat")
        self._qpos[:] = np.broadcast_to(q0, self._qpos.shape)
        self._qvel[:] = np.broadcast_to(qdot0, self._qvel.shape)
        self._ctrl[:] = 0.0
        self._qfrc[:] = 0.0
        self._steps = 0
        self._force = generalized_force
        self.native_disturbance = native_disturbance
        self._seen = native_disturbance    # the last disturbance found equal to it
        self._act = self._batch.bind("act") if self.model.na else None
        # outputs are copied out only after calls made once they are bound: bind now
        self._act_dot = self._batch.bind("act_dot") if self.model.na else None
        if act0 is not None:
            if self._act is None:
                raise ValueError("act0 given for a model without actuator states")
            self._act[:] = np.broadcast_to(act0, self._act.shape)
        self._initial = (self._qpos.copy(), self._qvel.copy(), None if self._act is None else self._act.copy())
        self._retired = np.zeros(self.n_batch, dtype=bool)
        self._qidx = self._vidx = None
        if joints is not None:
            ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, name) for name in joints]
            if min(ids, default=0) < 0:
                raise ValueError(f"unknown joint in {list(joints)!r}")
            jt = self.model.jnt_type[ids]
            if np.any((jt != mujoco.mjtJoint.mjJNT_HINGE) & (jt != mujoco.mjtJoint.mjJNT_SLIDE)):
                raise ValueError("joints must be hinge or slide joints")
            self._qidx = self.model.jnt_qposadr[ids].copy()
            self._vidx = self.model.jnt_dofadr[ids].copy()

    @property
    def nu(self) -> int:
        """The commanded inputs (the leading ``controls`` actuators)."""
        return self._nu

    @property
    def control_period(self) -> float:
        """One ``advance``: ``substeps`` physics steps of ``physics_dt`` [s]."""
        return self.physics_dt * self.substeps

    def measure(self, t: float, disturbance: Disturbance | None = None) -> dict[str, np.ndarray]:
        """State at instant ``t``: q, q̇ and the true q̈ under the applied control and the
        disturbance acting at ``t`` (the acceleration a perfect differentiator would report)."""
        disturbance = self._python_part(disturbance)
        self._qfrc[:] = 0.0 if disturbance is None else disturbance(np.asarray([t]))[0]
        if self._force is not None:
            self._qfrc[:] += self._force(self._qpos, self._qvel, self._act_or_empty(), self._ctrl, 0.0)
        self._batch.forward()
        if self._qidx is None:
            out = {"q": self._qpos.copy(), "qdot": self._qvel.copy(), "qddot": self._qacc.copy()}
        else:
            out = {"q": self._qpos[:, self._qidx], "qdot": self._qvel[:, self._vidx],
                   "qddot": self._qacc[:, self._vidx]}
        if self._act is not None:   # actuator states and their derivatives (N, na)
            out["act"] = self._act.copy()
            out["act_dot"] = self._act_dot.copy()
        return out

    def _python_part(self, disturbance: Disturbance | None) -> Disturbance | None:
        """The part of ``disturbance`` left to Python: None where the models apply it natively."""
        if disturbance is None or self.native_disturbance is None:
            return disturbance
        if disturbance is not self._seen:
            if disturbance != self.native_disturbance:
                raise ValueError("the plant's models already apply their disturbance natively; a different "
                                 "one would act twice")
            self._seen = disturbance
        return None

    def _act_or_empty(self) -> np.ndarray:
        return self._act if self._act is not None else np.zeros((self.n_batch, 0))

    def apply(self, u: np.ndarray) -> None:
        """Set the actuator commands (N, nu), held until the next call (zero-order hold)."""
        self._ctrl[:, :self._nu] = u

    def advance(self, t0: float, disturbance: Disturbance | None) -> None:
        """Advance one control period: ``substeps`` physics steps, the disturbance evaluated
        at each substep's midpoint and held over that substep (plus the plant's own
        ``generalized_force``, if any, evaluated at each substep's start)."""
        if self.native:
            _check_native()
        disturbance = self._python_part(disturbance)
        if self._force is not None:
            forces = None if disturbance is None else disturbance(t0 + (np.arange(self.substeps) + 0.5) * self.physics_dt)
            act = self._act_or_empty()
            for j in range(self.substeps):
                f = self._force(self._qpos, self._qvel, act, self._ctrl, self.physics_dt)
                self._qfrc[:] = f if forces is None else f + forces[j]
                self._batch.step(nstep=1)
        elif disturbance is None:
            self._qfrc[:] = 0.0
            self._batch.step(nstep=self.substeps)
        else:
            mids = t0 + (np.arange(self.substeps) + 0.5) * self.physics_dt
            forces = disturbance(mids)
            for j in range(self.substeps):
                self._qfrc[:] = forces[j]
                self._batch.step(nstep=1)
        self._steps += self.substeps

    def unstable_members(self) -> np.ndarray:
        """Members MuJoCo reset after an instability (its clock restarted), as indices;
        retired members are not reported again."""
        expected = self._steps * self.physics_dt
        off = np.abs(self._time - expected) > 0.5 * self.physics_dt
        return np.flatnonzero(off & ~self._retired) if off.any() else _NONE

    def retire(self, members: np.ndarray) -> None:
        """Take diverged members out of the run: back to their initial state with zero command,
        so they stay finite while the others go on (their rows are masked by the loop)."""
        idx = np.asarray(members, dtype=int)
        self._retired[idx] = True
        q0, v0, a0 = self._initial
        self._qpos[idx], self._qvel[idx] = q0[idx], v0[idx]
        if a0 is not None:
            self._act[idx] = a0[idx]
        self._ctrl[idx] = 0.0

    def body_poses(self, member: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """World positions (nbody, 3) and quaternions (nbody, 4, w-x-y-z) of one member,
        as of the last ``measure``."""
        return self._xpos[member].copy(), self._xquat[member].copy()


def _check_native() -> None:
    from mjsmc import native

    if not native.installed():
        raise RuntimeError("mjsmc's mjcb_act_bias callback was replaced: the plant's native forces would be "
                           "wrong (something called mujoco.set_mjcb_act_bias)")


class DisplaySpinPlant(MujocoPlant):
    """A :class:`MujocoPlant` whose rotor bodies are drawn spinning although the model has no
    rotor joint: each body in ``ROTORS`` (name, unit axis in the body frame) is turned by an
    angle integrated from :meth:`rotor_speeds` per control period (trapezoid rule). Only
    :meth:`body_poses` (the recording) sees the angle; the dynamics are untouched."""

    ROTORS: tuple[tuple[str, np.ndarray], ...] = ()

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._bodies = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, n) for n, _ in self.ROTORS]
        if min(self._bodies, default=0) < 0:
            raise ValueError(f"{type(self).__name__}: a rotor body of {[n for n, _ in self.ROTORS]} is not in the model")
        self.spin_angle = np.zeros((self.n_batch, len(self.ROTORS)))   # drawn angles [rad]
        self.draw = True          # integrate the drawn angles (the loop turns it off when not recording)

    def rotor_speeds(self) -> np.ndarray:
        """Rotor speeds (N, len(ROTORS)) [rad/s] of the current state."""
        raise NotImplementedError

    def advance(self, t0: float, disturbance: Disturbance | None) -> None:
        if not self.draw:
            super().advance(t0, disturbance)
            return
        w0 = self.rotor_speeds()
        super().advance(t0, disturbance)
        self.spin_angle = self.spin_angle + 0.5 * (w0 + self.rotor_speeds()) * self.physics_dt * self.substeps

    def body_poses(self, member: int = 0) -> tuple[np.ndarray, np.ndarray]:
        xpos, xquat = super().body_poses(member)
        for (_, axis), b, ang in zip(self.ROTORS, self._bodies, self.spin_angle[member]):
            spin = np.concatenate([[np.cos(ang / 2)], np.sin(ang / 2) * axis])
            out = np.empty(4)
            mujoco.mju_mulQuat(out, xquat[b], spin)
            xquat[b] = out
        return xpos, xquat
