"""The adaptive SMC on the TRMS (section 4.3.11): tracking by derived times, disturbance
recovery, smoothness against first-order SMC, and the batch path.

The settling bounds come from the thesis's own sliding-mode certificates: on s = 0 the error
e1 obeys V = e1ᵀPe1, V̇ <= −λmin(R)|e1|² ((4.60)-(4.65), (4.81)-(4.85)), so
|e1(t)| <= sqrt(λmax(P)/λmin(P)) |e1(t_r)| exp(−λmin(R)/(2λmax(P)) (t − t_r)) from the reaching
instant t_r (the first zero crossing of σ, read from the run: an event time, not a threshold).
"""

from __future__ import annotations

import numpy as np
import pytest

import mjsmc
from mjsmc.controllers.pid import pid_by_pole_placement

P_H = np.array([[122.27, 27.28], [27.28, 53.24]])
R_H = np.array([[98.61, 7.98], [7.98, 78.29]])
P_V = np.array([[105.10, 30.49, 59.89], [30.49, 288.55, 28.08], [59.89, 28.08, 199.89]])
R_V = np.array([[15.5, 1.5, 8.3], [1.5, 35.6, 1.3], [8.3, 1.3, 30.1]])


def _rate_and_gain(P, R):
    ev = np.linalg.eigvalsh(P)
    return np.linalg.eigvalsh(R)[0] / (2 * ev[-1]), np.sqrt(ev[-1] / ev[0])


def _reaching_time(res, channel):
    sig = res.trace["ctrl/sigma"][:, 0, channel]
    z = np.flatnonzero(np.sign(sig[1:]) != np.sign(sig[:-1]))
    assert z.size, "σ never reached zero"
    return z[0] + 1


# under pytest -n one worker runs this module: its module fixtures (the 50 s trms-step run) are made once
pytestmark = pytest.mark.xdist_group("test_trms_control")


@pytest.fixture(scope="module")
def step():
    return mjsmc.run("trms-step", "asmc")


@pytest.mark.slow
def test_yaw_enters_the_2_percent_band_by_the_certificate_time(step):
    alpha, gain = _rate_and_gain(P_H, R_H)
    k = _reaching_time(step, 0)
    t, e, w = step.trace.t, step.trace["e"][:, 0, 0], step.trace["qdot"][:, 0, 0]
    e1_tr = np.hypot(e[k], w[k])
    t_bound = t[k] + np.log(gain * e1_tr / 0.02) / alpha          # 2 % of the 1 rad step
    after = t >= t_bound
    # the band must be checked over a real window, not a few end samples. The window is at
    # least three time constants 3/α of the certificate's envelope, the rule of
    # docs/convergence-bands.md §1.1 (3/κ there). It is derived from α, not from the run's length.
    assert t[-1] - t_bound >= 3.0 / alpha, (t_bound, 3.0 / alpha)
    assert np.max(np.abs(e[after])) <= 0.02


@pytest.mark.slow
def test_pitch_error_stays_inside_the_pi_certificate_envelope(step):
    alpha, gain = _rate_and_gain(P_V, R_V)
    k = _reaching_time(step, 1)
    t, e, w = step.trace.t, step.trace["e"][:, 0, 1], step.trace["qdot"][:, 0, 1]
    h = t[1] - t[0]
    chi = np.stack([np.cumsum(e) * h, e, w], axis=1)              # χ = [∫e11v, e11v, e12v] (4.81)
    norm = np.linalg.norm(chi - chi[-1] * [1, 0, 0], axis=1)     # ∫e settles at a constant (the trim)
    envelope = gain * norm[k] * np.exp(-alpha * (t[k:] - t[k]))
    assert np.all(np.abs(e[k:]) <= envelope + 1e-9)
    assert abs(e[-1]) <= 0.02 * 0.7                               # and ends inside 2 % of the 0.7 rad step


@pytest.mark.slow
def test_disturbance_4_89_is_felt_and_rejected():
    res = mjsmc.run("trms-disturbance", "asmc")
    t, e = res.trace.t, res.trace["e"][:, 0]
    before = np.max(np.abs(e[(t > 15) & (t < 20)]), axis=0)
    during = np.max(np.abs(e[(t > 20) & (t < 30)]), axis=0)
    # the 0.2 V pulse moves the yaw: its error during the pulse window exceeds the residual just
    # before it. This is an ordering. How large the closed loop lets the deviation get is not
    # derived, so it carries no factor.
    assert during[0] > before[0]
    assert np.all(np.abs(e[-1]) <= 0.02 * np.array([1.0, 0.7]))    # and the loop recovers by 50 s


@pytest.mark.slow
def test_voltages_are_smoother_than_first_order_smc_tracking_as_well_on_the_same_surface(step):
    first = mjsmc.run("trms-step", "smc1")
    # a fair reference: the first-order SMC tracks at least as well ...
    assert np.all(first.metrics["error_index"][0] <= step.metrics["error_index"][0])
    # ... and its voltages move more, on both subsystems
    assert np.all(step.metrics["tv"][0] < first.metrics["tv"][0])
    # per tick: (4.22) integrates its switching, so it moves by h|u̇|; the first-order law
    # u = −(cB)⁻¹[cAE + c3 e1 + k1 s + K sign s] jumps by about 2K/(cB) at every sign change of s.
    # Every step of the adaptive voltages is below every such switch
    for ch in range(2):
        u1, s1 = first.trace["u"][:, 0, ch], first.trace["ctrl/s"][:, 0, ch]
        flips = np.flatnonzero(s1[1:] * s1[:-1] < 0) + 1
        assert flips.size, ch
        assert np.max(np.abs(np.diff(step.trace["u"][:, 0, ch]))) < np.min(np.abs(u1[flips] - u1[flips - 1])), ch


def test_trms_batch_members_equal_single_runs():
    members = [{"plant.k_v": 0.0095}, {"plant.k_v": 0.012}]
    o = {"loop.duration": 3.0}
    batch = mjsmc.run_batch("trms-step", "asmc", members=members, overrides=o)
    for i, m in enumerate(members):
        single = mjsmc.run("trms-step", "asmc", overrides={**o, **m})
        assert np.array_equal(single.trace["u"][:, 0], batch.trace["u"][:, i])
    assert not np.array_equal(batch.trace["q"][:, 0], batch.trace["q"][:, 1])


def test_pid_pole_placement_puts_the_linear_closed_loop_poles_where_asked():
    b, den = 1.15, np.polymul([1, 0.0976, 0], [0.3842, 1])
    p = (1 + 0.0976 * 0.3842) / 0.3842 / 4
    kp, ki, kd = pid_by_pole_placement(b, den, [-p] * 4)
    char = np.polyadd(np.polymul([1, 0], den), b * np.array([kd, kp, ki]))
    assert np.allclose(np.sort(np.roots(char).real), -p, atol=1e-3)
    with pytest.raises(ValueError):
        pid_by_pole_placement(b, den, [-1.0] * 4)                 # sum of poles is fixed by the plant


def test_pid_gains_are_the_stated_pole_placement_design():
    """The scenario's PID gains are recomputed here from the design rule in scenarios.py."""
    from scipy.optimize import brentq

    from mjsmc.plants import trms
    from mjsmc.scenarios import SCENARIOS

    g = SCENARIOS["trms-step"].data["controllers"]["pid"]
    p = trms.ACTUAL
    lin = trms.printed_linearization(p)
    a, bh, Th = -lin["A_h"][1, 1], lin["A_h"][1, 2], p.T_tr
    den_h = np.polymul([1, a, 0], [Th, 1])
    ph = (1 + a * Th) / Th / 4
    yaw = pid_by_pole_placement(bh, den_h, [-ph] * 4)
    x2 = 0.2
    x6 = brentq(lambda v: p.l_m * p.S_f * float(trms.F_v(trms.omega_m(v))) - p.g * (p.g_c * np.cos(x2) + p.g_s * np.sin(x2)), 0, 1.2)
    bv = p.a_v * p.l_m * p.S_f * float(trms.dF_v(trms.omega_m(x6)) * trms.domega_m(x6))
    a1 = p.a_v * p.g * (-p.g_c * np.sin(x2) + p.g_s * np.cos(x2))
    den_v = np.polymul([1, p.a_v * p.k_v, a1], [p.T_mr, 1])
    r2 = (1 + p.a_v * p.k_v * p.T_mr) / p.T_mr / 2 - 0.2
    pitch = pid_by_pole_placement(bv, den_v, [-0.2 + 0.1j, -0.2 - 0.1j, -r2 + 1.5j, -r2 - 1.5j])
    for j, (kp, ki, kd) in enumerate((yaw, pitch)):
        assert (g["kp"][j], g["ki"][j], g["kd"][j]) == pytest.approx((kp, ki, kd), rel=2e-3)


@pytest.mark.slow
def test_pid_baseline_reaches_both_set_points(step):
    res = mjsmc.run("trms-step", "pid")
    assert np.all(np.abs(res.trace["e"][-1, 0]) <= 0.02 * np.array([1.0, 0.7]))


def test_recorded_rotors_spin_at_the_simulated_rotor_speed():
    """At constant motor states the rotor speeds are constant, so the drawn angle is ω·t exactly,
    and the rotor body's drawn pose is its mount's turned by that angle about the rotor axis."""
    from mjsmc.plants import trms

    x0 = [0.0, -0.532504, 0.0, 0.0, 0.3, 0.4]
    plant = trms.make_plant(trms.ACTUAL, x0, substeps=10, timestep=0.001)
    plant.apply(np.array([[0.3, 0.4]]))                    # inputs equal to the motor states: they stay
    for k in range(50):
        plant.advance(0.01 * k, None)
    plant.measure(0.5)
    w = np.array([float(trms.omega_m(0.4)), float(trms.omega_t(0.3))])
    assert np.allclose(plant.spin_angle[0], w * 0.5, rtol=1e-12)
    xpos, xquat = plant.body_poses(0)
    import mujoco

    for (name, axis), ang in zip(trms.TRMSPlant.ROTORS, plant.spin_angle[0]):
        b = mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_BODY, name)
        mount = plant._xquat[0][b]
        rel = np.empty(4)
        mujoco.mju_mulQuat(rel, np.array([mount[0], *-mount[1:]]), xquat[b])   # mount⁻¹ · drawn
        assert abs(abs(rel[0]) - abs(np.cos(ang / 2))) < 1e-9
