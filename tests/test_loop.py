"""The sampled-data loop (mjsmc.loop.simulate) with small test controllers.

Plants: a free MuJoCo hinge of known inertia (body izz + armature, no gravity, a unit-gear
motor, RK4) and a StateSpacePlant double integrator x1' = x2, x2' = u / I. With the torque
held over a substep, both have constant acceleration there, which RK4 and DOP853 integrate
exactly: their results differ from the analytic zero-order-hold solution by rounding only.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

# mjsmc first: importing controllers.base before mjsmc is a circular import (see
# test_controller_interface_imports_on_its_own)
from mjsmc.errors import DivergenceError
from mjsmc.loop import LoopConfig, simulate
from mjsmc.controllers.base import Controller  # noqa: E402  (after mjsmc, see above)
from mjsmc.plant import MujocoPlant
from mjsmc.plants import two_link
from mjsmc.statespace import StateSpacePlant

RATE = 200.0
H = 1.0 / RATE  # 5 ms control period
PERIOD_NS = 5_000_000
SUB = 10
DT = H / SUB  # 0.5 ms physics step
IZZ, ARM = 0.2, 0.05
INERTIA = IZZ + ARM  # [kg m^2] about the hinge axis
EPS = np.finfo(float).eps

HINGE_XML = """
<mujoco>
  <option timestep="{dt!r}" gravity="0 0 0" integrator="RK4"/>
  <worldbody>
    <body name="rotor">
      <joint name="hinge" type="hinge" axis="0 0 1" armature="{arm!r}" damping="0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="{izz!r} {izz!r} {izz!r}"/>
    </body>
  </worldbody>
  <actuator><motor joint="hinge" gear="1"/></actuator>
</mujoco>
"""


def hinge_model(izz: float = IZZ, arm: float = ARM) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(HINGE_XML.format(dt=DT, izz=izz, arm=arm))


def hinge_plant(q0=(0.0,), v0=(0.0,), inertias=None) -> MujocoPlant:
    q0, v0 = np.asarray(q0, float).reshape(-1, 1), np.asarray(v0, float).reshape(-1, 1)
    if inertias is None:
        models = [hinge_model()] * q0.shape[0]
    else:
        models = [hinge_model(izz, ARM) for izz in inertias]
    return MujocoPlant(models, q0, v0, SUB)


def double_integrator(t, x, u, inertia):
    return np.stack([x[:, 1], u[:, 0] / inertia], axis=1)


def ss_plant(q0=(0.0,), v0=(0.0,)) -> StateSpacePlant:
    x0 = np.stack([np.asarray(q0, float), np.asarray(v0, float)], axis=1)
    return StateSpacePlant(double_integrator, x0, 1, INERTIA, H, disturbance_matrix=np.array([[0.0], [1.0 / INERTIA]]))


def make_plant(kind: str, **kw):
    return hinge_plant(**kw) if kind == "mujoco" else ss_plant(**kw)


def pos_vel(kind: str, trace) -> tuple[np.ndarray, np.ndarray]:
    """(T, N) position and velocity of the hinge / double integrator from a trace."""
    if kind == "mujoco":
        return trace["q"][:, :, 0], trace["ctrl/qdot"][:, :, 0]
    return trace["q"][:, :, 0], trace["q"][:, :, 1]


def zero_ref(t: float) -> np.ndarray:
    return np.zeros((4, 1))


def cfg(n_ticks: int, **kw) -> LoopConfig:
    return LoopConfig(control_rate=RATE, duration=n_ticks * H, **kw)


# --------------------------------------------------------------------------- test controllers


class Recording(Controller):
    """Base: keeps every measurement, time and returned command; exposes q̇ as a signal."""

    def __init__(self, dt: float = H) -> None:
        super().__init__(dt)
        self.times: list[float] = []
        self.meas: list[dict[str, np.ndarray]] = []
        self.returned: list[np.ndarray] = []
        self.reset_meas: dict[str, np.ndarray] | None = None
        self.reset_returned: np.ndarray | None = None

    def initial(self, meas) -> np.ndarray:
        return np.zeros((next(iter(meas.values())).shape[0], 1))

    def command(self, k: int, t: float, meas, ref) -> np.ndarray:
        raise NotImplementedError

    def reset(self, t, meas, ref):
        self.reset_meas = {k: v.copy() for k, v in meas.items()}
        out = np.array(self.initial(meas), dtype=float)
        self.reset_returned = out.copy()
        return out

    def update(self, t, meas, ref):
        k = len(self.times)
        self.times.append(t)
        self.meas.append({key: v.copy() for key, v in meas.items()})
        out = np.array(self.command(k, t, meas, ref), dtype=float)
        self.returned.append(out.copy())
        return out

    def signals(self):
        m = self.meas[-1]
        return {"qdot": m["qdot"]} if "qdot" in m else {}


class OpenLoop(Recording):
    """Returns seq[k] at tick k (seq (K, N, 1) or (K,) broadcast to one member)."""

    def __init__(self, seq, initial=0.0) -> None:
        super().__init__()
        self.seq = np.asarray(seq, dtype=float)
        self.init_value = float(initial)

    def initial(self, meas):
        n = next(iter(meas.values())).shape[0]
        return np.full((n, 1), self.init_value)

    def command(self, k, t, meas, ref):
        n = next(iter(meas.values())).shape[0]
        return np.broadcast_to(self.seq[k].reshape(-1, 1), (n, 1))


class PD(Recording):
    """u = -kp (q - q_d) - kd q̇ on the first joint(s); q̇ from qdot, or x[:, 1] for x."""

    def __init__(self, kp: float = 40.0, kd: float = 4.0, nu: int = 1) -> None:
        super().__init__()
        self.kp, self.kd, self.nu = kp, kd, nu

    def initial(self, meas):
        return np.zeros((next(iter(meas.values())).shape[0], self.nu))

    def command(self, k, t, meas, ref):
        if "q" in meas:
            q, qd = meas["q"][:, : self.nu], meas["qdot"][:, : self.nu]
        else:
            q, qd = meas["x"][:, :1], meas["x"][:, 1:2]
        return -self.kp * (q - ref[0][: self.nu]) - self.kd * qd


def zoh_hinge(q0: float, v0: float, applied: np.ndarray, inertia: float = INERTIA,
              accel_extra: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Exact states at t_0..t_K for torque applied[k] held on [t_k, t_k+1)."""
    a = np.asarray(applied, float) / inertia
    if accel_extra is not None:
        a = a + accel_extra
    q, v = [q0], [v0]
    for ak in a:
        q.append(q[-1] + v[-1] * H + 0.5 * ak * H * H)
        v.append(v[-1] + ak * H)
    return np.array(q), np.array(v)


def rounding_tol(n_ticks: int, scale: float) -> float:
    """Rounding bound for n_ticks·SUB constant-acceleration steps: each step adds a few
    ulps of the state's magnitude; 16 ulps per step is a generous constant."""
    return 16 * n_ticks * SUB * EPS * scale


TORQUES = np.array([1.0, -2.0, 0.5, 3.0, 0.0, -1.25, 2.5, -0.75, 1.5, -3.0, 0.25, 4.0, -0.5])  # ticks 0..12
KINDS = ["mujoco", "statespace"]


# --------------------------------------------------------------------------- (a) zero-order hold


@pytest.mark.parametrize("kind", KINDS)
def test_command_is_held_over_its_period_and_position_equals_analytic_zoh(kind):
    n = len(TORQUES) - 1
    q0, v0 = 0.3, -0.2
    ctrl = OpenLoop(TORQUES, initial=7.0)  # reset output only shows in the tick-0 q̈
    tr = simulate(make_plant(kind, q0=(q0,), v0=(v0,)), ctrl, zero_ref, cfg(n))
    q, v = pos_vel(kind, tr)
    q_ref, v_ref = zoh_hinge(q0, v0, TORQUES[:n])
    tol = rounding_tol(n, 1.0)
    np.testing.assert_allclose(q[:, 0], q_ref, rtol=0, atol=tol)
    np.testing.assert_allclose(v[:, 0], v_ref, rtol=0, atol=tol)
    # (the same torques applied one tick late or early move q by 9e-4 to 8e-3, 1e9 times the
    # rounding band: a fact about zoh_hinge and TORQUES alone, so not asserted)


# --------------------------------------------------------------------------- (b) trace layout


@pytest.mark.parametrize("kind", KINDS)
def test_trace_has_n_ticks_plus_one_rows_at_exact_integer_ns_ticks(kind):
    n = 12
    ctrl = OpenLoop(TORQUES)
    tr = simulate(make_plant(kind), ctrl, zero_ref, cfg(n))
    assert len(tr) == n + 1
    assert tr.ticks_ns.dtype.kind == "i"
    assert np.array_equal(tr.ticks_ns, np.arange(n + 1, dtype=np.int64) * PERIOD_NS)
    assert np.array_equal(tr.t, tr.ticks_ns / 1e9)
    np.testing.assert_allclose(tr.t, np.arange(n + 1) * H, rtol=0, atol=1e-15)
    # the controller was called at exactly these instants, once per row
    assert ctrl.times == list(tr.t)
    for name, col in tr.signals.items():
        assert col.shape[:2] == (n + 1, 1), name


@pytest.mark.parametrize("kind", KINDS)
def test_trace_u_row_k_is_what_the_controller_returned_at_tick_k(kind):
    n = 12
    ctrl = OpenLoop(TORQUES)
    tr = simulate(make_plant(kind), ctrl, zero_ref, cfg(n))
    returned = np.stack(ctrl.returned)
    assert returned.shape == (n + 1, 1, 1)
    assert np.array_equal(tr["u"], returned)
    assert np.array_equal(tr["u_cmd"], returned)
    assert np.array_equal(tr["u"][:, 0, 0], TORQUES[: n + 1])


def test_trace_q_d_and_e_follow_reference_at_each_tick():
    n = 8

    def ramp(t):
        return np.array([[0.5 * t], [0.5], [0.0], [0.0]])

    tr = simulate(hinge_plant(), OpenLoop(TORQUES), ramp, cfg(n))
    assert np.array_equal(tr["q_d"][:, 0, 0], 0.5 * tr.t)
    assert np.array_equal(tr["e"], tr["q"] - tr["q_d"])


# --------------------------------------------------------------------------- (c) delay


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("ticks", [1, 3])
def test_delay_shifts_applied_command_by_exactly_the_delay_ticks(kind, ticks):
    n = 12
    init = 0.6
    ctrl = OpenLoop(TORQUES, initial=init)
    tr = simulate(make_plant(kind), ctrl, zero_ref, cfg(n, delay_ticks=ticks))
    u, u_cmd = tr["u"][:, 0, 0], tr["u_cmd"][:, 0, 0]
    assert np.array_equal(u_cmd, TORQUES[: n + 1])
    assert np.array_equal(u[:ticks], np.full(ticks, init))  # the reset output fills the pipe
    assert np.array_equal(u[ticks:], u_cmd[: n + 1 - ticks])
    # and the plant received the delayed torque, not u_cmd
    q, v = pos_vel(kind, tr)
    q_ref, _ = zoh_hinge(0.0, 0.0, u[:n])
    np.testing.assert_allclose(q[:, 0], q_ref, rtol=0, atol=rounding_tol(n, 1.0))


# --------------------------------------------------------------------------- (d) saturation


@pytest.mark.parametrize("kind", KINDS)
def test_saturation_clips_applied_u_while_u_cmd_keeps_raw_value(kind):
    n = 12
    limit = 1.5
    ctrl = OpenLoop(TORQUES, initial=-5.0)
    tr = simulate(make_plant(kind), ctrl, zero_ref, cfg(n, saturation=limit))
    u, u_cmd = tr["u"][:, 0, 0], tr["u_cmd"][:, 0, 0]
    assert np.array_equal(u_cmd, TORQUES[: n + 1])
    assert np.array_equal(u, np.clip(TORQUES[: n + 1], -limit, limit))
    assert np.any(np.abs(u_cmd) > limit)  # the test exercises clipping
    q, _ = pos_vel(kind, tr)
    q_ref, _ = zoh_hinge(0.0, 0.0, u[:n])
    np.testing.assert_allclose(q[:, 0], q_ref, rtol=0, atol=rounding_tol(n, 1.0))


def test_saturation_also_clips_the_reset_command_applied_before_tick_0():
    ctrl = OpenLoop(TORQUES, initial=-5.0)
    simulate(hinge_plant(), ctrl, zero_ref, cfg(2, saturation=1.5))
    np.testing.assert_allclose(ctrl.meas[0]["qddot"], [[-1.5 / INERTIA]], rtol=1e-14)


# --------------------------------------------------------------------------- (e) disturbance per substep

OMEGA = 2 * math.pi * 100.0  # 100 Hz: sin(OMEGA t_k) = sin(pi k) = 0 at every control tick


def dist_100hz(t: np.ndarray) -> np.ndarray:
    return np.sin(OMEGA * np.asarray(t, float))[:, None]


def dist_100hz_at_control_rate(t: np.ndarray) -> np.ndarray:
    """The same signal sampled at t_k = k h and held over the period."""
    k = np.floor(np.asarray(t, float) / H + 1e-9)
    return np.sin(OMEGA * k * H)[:, None]


def test_disturbance_is_evaluated_at_every_substep_midpoint():
    calls: list[np.ndarray] = []

    def spy(t):
        calls.append(np.array(t, float))
        return np.zeros((len(t), 1))

    n = 4
    simulate(hinge_plant(), OpenLoop(np.zeros(n + 1)), zero_ref, cfg(n), disturbance=spy)
    substep_calls = [c for c in calls if c.size == SUB]
    assert len(substep_calls) == n
    for k, c in enumerate(substep_calls):
        np.testing.assert_allclose(c, k * H + (np.arange(SUB) + 0.5) * DT, rtol=0, atol=1e-15)
    tick_calls = sorted({float(c[0]) for c in calls if c.size == 1})
    np.testing.assert_allclose(tick_calls, np.arange(n + 1) * H, rtol=0, atol=1e-15)


def test_100hz_disturbance_acts_between_ticks_and_matches_its_integral_to_midpoint_error():
    n = 20
    full = simulate(hinge_plant(), OpenLoop(np.zeros(n + 1)), zero_ref, cfg(n), disturbance=dist_100hz)
    held = simulate(hinge_plant(), OpenLoop(np.zeros(n + 1)), zero_ref, cfg(n), disturbance=dist_100hz_at_control_rate)
    _, v_full = pos_vel("mujoco", full)
    _, v_held = pos_vel("mujoco", held)
    t = full.t
    # exact: v(t) = (1/I) ∫_0^t sin(ω s) ds = (1 - cos ω t) / (ω I), = 2/(ω I) at odd ticks
    v_exact = (1.0 - np.cos(OMEGA * t)) / (OMEGA * INERTIA)
    # the plant integrates the disturbance by the composite midpoint rule (force held over
    # each substep at its midpoint value, constant acceleration integrated exactly).  Its
    # error on [0, t] is <= t·DT²·max|f''|/24 with f'' = -ω² sin, so
    bound = t * DT**2 * OMEGA**2 / 24 / INERTIA + rounding_tol(n, 1.0)
    assert np.all(np.abs(v_full[:, 0] - v_exact) <= bound)
    # sampled only at the control rate the disturbance is sin(π k) ≈ 0: no velocity at all
    assert np.all(np.abs(v_held[:, 0]) <= n * H * 1e-13 / INERTIA)
    # (so the difference is the 100 Hz component, 2/(ω I) at odd ticks less the error bound, and
    # 2/(ω I) is over twice that bound: both follow from the two lines above and the constants)


# --------------------------------------------------------------------------- (f) measured q̈


def test_measured_qddot_is_held_torque_plus_disturbance_at_t_k_over_inertia():
    n = 12

    def dist(t):
        t = np.asarray(t, float)
        return (0.3 + 0.2 * np.cos(2 * math.pi * 37.0 * t))[:, None]

    init = 0.9
    ctrl = OpenLoop(TORQUES, initial=init)
    tr = simulate(hinge_plant(), ctrl, zero_ref, cfg(n), disturbance=dist)
    held = np.concatenate([[init], tr["u"][:-1, 0, 0]])  # torque acting at t_k: u_{k-1}, reset at k = 0
    t = tr.t
    expected = (held + 0.3 + 0.2 * np.cos(2 * math.pi * 37.0 * t)) / INERTIA
    got = np.array([m["qddot"][0, 0] for m in ctrl.meas])
    np.testing.assert_allclose(got, expected, rtol=1e-13, atol=0)
    # the reset measurement sees no torque yet (ctrl starts at 0), only d(0)
    np.testing.assert_allclose(ctrl.reset_meas["qddot"], [[0.5 / INERTIA]], rtol=1e-13)


def test_statespace_measured_xdot_is_held_input_plus_disturbance_at_t_k():
    n = 10

    def dist(t):
        return (0.4 * np.asarray(t, float) + 0.1)[:, None]

    ctrl = OpenLoop(TORQUES, initial=0.9)
    tr = simulate(ss_plant(), ctrl, zero_ref, cfg(n), disturbance=dist)
    held = np.concatenate([[0.9], tr["u"][:-1, 0, 0]])
    expected = (held + 0.4 * tr.t + 0.1) / INERTIA
    got = np.array([m["xdot"][0, 1] for m in ctrl.meas])
    np.testing.assert_allclose(got, expected, rtol=1e-13, atol=0)


# --------------------------------------------------------------------------- (g) divergence


class BadAtTick(OpenLoop):
    def __init__(self, tick: int, value: float, member: int | None = None) -> None:
        super().__init__(np.zeros(100))
        self.tick, self.value, self.member = tick, value, member

    def command(self, k, t, meas, ref):
        out = np.array(super().command(k, t, meas, ref))
        if k >= self.tick:
            if self.member is None:
                out[:] = self.value
            else:
                out[self.member] = self.value
        return out


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("value", [float("nan"), 1e12, -1e12, float("inf")])
def test_bad_controller_output_at_tick_7_raises_divergence_with_time_message_and_partial_trace(kind, value):
    with pytest.raises(DivergenceError) as info:
        simulate(make_plant(kind), BadAtTick(7, value), zero_ref, cfg(20))
    err = info.value
    assert err.t == 7 * PERIOD_NS / 1e9                 # = 7 H: the tick time from integer ns
    assert f"t={7 * H:.6g} s" in str(err)
    assert err.member == 0
    assert err.trace is not None and len(err.trace) == 7
    assert np.array_equal(err.trace.ticks_ns, np.arange(7) * PERIOD_NS)
    assert err.trace["u"].shape[0] == 7 and np.all(np.isfinite(err.trace["u"]))
    assert np.array_equal(err.state["u"], [value]) or (np.isnan(value) and np.isnan(err.state["u"]).all())


def test_divergence_names_the_batch_member_that_diverged():
    with pytest.raises(DivergenceError) as info:
        simulate(hinge_plant(q0=(0.0, 0.1, 0.2), v0=(0.0, 0.0, 0.0)), BadAtTick(7, float("nan"), member=2),
                 zero_ref, cfg(20))
    assert info.value.member == 2
    assert "member 2" in str(info.value)
    assert len(info.value.trace) == 7


# --------------------------------------------------------------------------- (h) determinism


def two_link_plant(q0=((0.1, 2.4),)):
    q0 = np.asarray(q0, float)
    models = [two_link.build_model(two_link.TwoLinkParams(), DT, "RK4")] * q0.shape[0]
    return MujocoPlant(models, q0, np.zeros_like(q0), SUB)


def _run_pd(plant_factory, ref, **kw):
    nu = 2 if plant_factory is two_link_plant else 1
    return simulate(plant_factory(), PD(kp=300.0, kd=30.0, nu=nu), ref, cfg(40, **kw), disturbance=sine_disturbance(nu))


def sine_disturbance(nv):
    def dist(t):
        t = np.asarray(t, float)
        return np.stack([np.sin(2 * t + i) + 0.5 * np.sin(OMEGA * t) for i in range(nv)], axis=1)

    return dist


def two_link_ref(t):
    out = np.zeros((4, 2))
    out[0] = [0.3 + 0.2 * t, 2.0]
    out[1] = [0.2, 0.0]
    return out


def assert_traces_identical(a, b):
    assert np.array_equal(a.t, b.t) and np.array_equal(a.ticks_ns, b.ticks_ns)
    assert set(a.signals) == set(b.signals)
    for k in a.signals:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.parametrize("noise", [{}, {"noise_pos": 1e-3, "noise_vel": 1e-2, "noise_seed": 42}])
@pytest.mark.parametrize("which", ["two-link", "hinge", "statespace"])
def test_two_identical_runs_give_bit_identical_traces(which, noise):
    factory, ref = {"two-link": (two_link_plant, two_link_ref), "hinge": (hinge_plant, zero_ref),
                    "statespace": (ss_plant, zero_ref)}[which]
    assert_traces_identical(_run_pd(factory, ref, **noise), _run_pd(factory, ref, **noise))


def test_noise_seed_changes_the_run_and_noise_reaches_only_the_controller():
    a = _run_pd(hinge_plant, zero_ref, noise_pos=1e-3, noise_vel=1e-2, noise_seed=1)
    b = _run_pd(hinge_plant, zero_ref, noise_pos=1e-3, noise_vel=1e-2, noise_seed=2)
    assert not np.array_equal(a["u"], b["u"])
    # what the controller measured is the true q (the trace's q) plus the seeded N(0, σ²)
    # stream, drawn pos then vel, once at reset and once per tick
    ctrl = PD(kp=300.0, kd=30.0)
    tr = simulate(hinge_plant(), ctrl, zero_ref, cfg(10, noise_pos=1e-3, noise_vel=1e-2, noise_seed=5))
    rng = np.random.default_rng(5)
    rng.standard_normal((1, 1)), rng.standard_normal((1, 1))  # reset
    for k, m in enumerate(ctrl.meas):
        zq, _ = rng.standard_normal((1, 1)), rng.standard_normal((1, 1))
        np.testing.assert_allclose(m["q"] - tr["q"][k], 1e-3 * zq, rtol=0, atol=1e-15)


# --------------------------------------------------------------------------- (i) batch


def test_batch_of_four_inertias_equals_four_single_runs_bit_for_bit():
    izz = (0.05, 0.1, 0.2, 0.4)
    q0 = (0.1, -0.2, 0.3, 0.0)
    v0 = (0.0, 0.5, -0.5, 1.0)
    dist = sine_disturbance(1)
    c = cfg(40)
    batch = simulate(hinge_plant(q0, v0, inertias=izz), PD(), zero_ref, c, disturbance=dist)
    for i in range(4):
        single = simulate(hinge_plant((q0[i],), (v0[i],), inertias=(izz[i],)), PD(), zero_ref, c, disturbance=dist)
        assert set(single.signals) == set(batch.signals)
        for k in batch.signals:
            assert np.array_equal(batch[k][:, i], single[k][:, 0]), (i, k)
    # the members really differ (different inertias)
    assert len({batch["q"][-1, i, 0] for i in range(4)}) == 4


def test_batch_members_follow_their_own_inertia_analytically():
    izz = (0.05, 0.1, 0.2, 0.4)
    n = 12
    tr = simulate(hinge_plant((0.0,) * 4, (0.0,) * 4, inertias=izz), OpenLoop(TORQUES), zero_ref, cfg(n))
    for i, z in enumerate(izz):
        q_ref, _ = zoh_hinge(0.0, 0.0, TORQUES[:n], inertia=z + ARM)
        np.testing.assert_allclose(tr["q"][:, i, 0], q_ref, rtol=0, atol=rounding_tol(n, 1.0))


# --------------------------------------------------------------------------- (j) LoopConfig


def test_loop_config_period_and_tick_count_are_exact_integers():
    c = LoopConfig(control_rate=200.0, duration=10.0)
    assert c.period_ns == 5_000_000 and isinstance(c.period_ns, int)
    assert c.n_ticks == 2000 and isinstance(c.n_ticks, int)
    assert LoopConfig(control_rate=1000.0, duration=0.1).n_ticks == 100
    assert LoopConfig(control_rate=128.0, duration=1.0).period_ns == 7_812_500


@pytest.mark.parametrize("rate", [3.0, 7.0, 6.0, 3e9])
def test_loop_config_rejects_rate_with_non_integer_ns_period(rate):
    with pytest.raises(ValueError, match="integer-nanosecond"):
        LoopConfig(control_rate=rate).period_ns


@pytest.mark.parametrize("rate", [0.0, -200.0, float("nan"), float("inf")])
def test_loop_config_rejects_non_positive_or_non_finite_rate(rate):
    # fails for 0 (ZeroDivisionError: the division in LoopConfig.period_ns precedes its
    # rate > 0 check) and for inf (period_ns == 0 is accepted): package bug, see report
    with pytest.raises(ValueError):
        LoopConfig(control_rate=rate).period_ns


@pytest.mark.parametrize("duration", [0.0125, 1.0001, 0.0, -1.0])
def test_loop_config_rejects_duration_not_a_whole_number_of_periods(duration):
    with pytest.raises(ValueError):
        LoopConfig(control_rate=200.0, duration=duration).n_ticks


def test_run_loop_refuses_bad_timing_before_touching_the_plant():
    ctrl = OpenLoop(TORQUES)
    with pytest.raises(ValueError):
        simulate(hinge_plant(), ctrl, zero_ref, LoopConfig(control_rate=200.0, duration=0.0125))
    with pytest.raises(ValueError):
        simulate(hinge_plant(), ctrl, zero_ref, LoopConfig(control_rate=3.0, duration=1.0))
    assert ctrl.times == [] and ctrl.reset_meas is None


# --------------------------------------------------------------------------- interface


@pytest.mark.slow
@pytest.mark.subprocess
def test_controller_interface_imports_on_its_own():
    # a user writing a controller starts with `from mjsmc.controllers.base import Controller`
    res = subprocess.run([sys.executable, "-c", "from mjsmc.controllers.base import Controller"],
                         cwd=Path(__file__).resolve().parents[1], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr.strip().splitlines()[-1]


@pytest.mark.subprocess
def test_no_generic_top_level_controllers_module_is_installed(tmp_path):
    # controllers/ installs as mjsmc.controllers; outside the checkout `import controllers` must fail
    res = subprocess.run([sys.executable, "-c", "import controllers"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=60, env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"})
    assert res.returncode != 0 and "ModuleNotFoundError" in res.stderr
