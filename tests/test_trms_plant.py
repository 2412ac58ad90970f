"""The TRMS plant (thesis section 4.3.2, (4.26)-(4.28), Table 4.1): mjsmc.plants.trms.

The reference below is this file's own transcription of (4.26)-(4.28) and Table 4.1 (the
polynomials as printed, highest power first), integrated by scipy's DOP853 over each
zero-order-hold interval; it shares no code with mjsmc.plants.trms.

Tolerance of the MuJoCo-vs-reference comparison. The explicit forces (thrust, rotor terms,
centrifugal correction) are native (mjsmc/native/forces.c, MuJoCo's actuator-bias callback),
evaluated at every RK4 stage, so the plant is RK4 applied to exactly (4.26): fourth order.
Measured maximum errors over 10 s (``PYTHONPATH=. python tests/test_trms_plant.py`` reprints them):

    h        yaw        pitch      (worst of the three profiles)
    2 ms     6.1e-11    8.6e-11
    1 ms     4.1e-12    5.3e-12    <- TIMESTEP
    0.5 ms   3.2e-13    2.9e-13

Tested: the order between 2 ms and 1 ms is 4 (log2 of the error ratio in [3.5, 4.5]: a fourth-order
method on the reference's own equations; a wrong term would leave an O(1) floor instead), and at
1 ms the error is below 1e-9 rad, 300 times under the 2.9e-7 rad of the held Simpson-average
force this replaced (second order: 1.2e-6 at 2 ms, 7.3e-8 at 0.5 ms; holding the force from the
step's start state would be first order, 3.2e-3 rad at 1 ms).
The tolerance is tight enough to see any wrong sign or coefficient: flipping one term in the
reference moves the 10 s trajectories by (yaw, pitch, worst profile, rad):

    sign of the pitch centrifugal term  -0.0252 x3^2 sin 2x2      42,   35
    0.0252 -> (E-D)/2 = 0.0237 (the rigid-body value)            0.12, 0.094
    sign of the yaw Coriolis term  -x3 x4 (D-E) sin 2x2           3.5,  0.51
    sign of the gyroscopic term  -j_mr w_m x4 sin x2              0.12, 0.034
    sign of the yaw reaction term (j_mr/T_mr)(u_v-x6) w_m' cos x2 2.2,  0.24
    sign of the pitch reaction term (j_tr/T_tr)(u_h-x5) w_t'      14,   4.6

i.e. 1e8 to 4e10 times the 1e-9 rad tolerance (convergence_study() reprints them;
test_a_tolerance_catches_a_wrong_coefficient_in_the_plant checks > 1e3 for the c_cf row on the
MuJoCo plant itself).
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import mujoco
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mjsmc.errors import ConfigError
from mjsmc.paths import model_path
from mjsmc.plants import trms

# --------------------------------------------------------------------------- the reference

TABLE_4_1 = dict(l_m=0.236, l_t=0.25, k_v=0.0095, k_h=0.0054, j_mr=1.6543e-5, j_tr=2.65e-5, T_mr=1.432,
                 T_tr=0.3842, D=1.6065e-3, E=4.90092e-2, G=6.3306e-3, S_f=8.43318e-4, g=9.81)
# (4.28), highest power first, as printed
W_M = np.poly1d([90.99, 599.73, -129.26, -1283.64, 63.45, 1283.41, 0.0])
W_T = np.poly1d([2020.0, -194.69, -4283.15, 262.27, 3768.83, 0.0])
F_V = np.poly1d([-3.48e-12, 1.09e-9, 4.123e-6, -1.632e-4, 9.544e-2, 0.0])
F_H = np.poly1d([-3e-14, -1.595e-11, 2.511e-7, -1.808e-4, 8.01e-2, 0.0])
DW_M, DW_T = W_M.deriv(), W_T.deriv()

TERMS = ("centrifugal", "yaw_coriolis", "gyro", "yaw_reaction", "pitch_reaction")


def reference_rhs(x, u, c_cf=0.0252, flip=(), extra_gyro=False):
    """(4.26)-(4.27) for one state x (6,) and input u = (u_h, u_v); ``flip`` names terms whose
    sign is reversed, ``extra_gyro`` adds the pitch gyroscopic term a rigid rotor would add."""
    p = TABLE_4_1
    x1, x2, x3, x4, x5, x6 = x
    uh, uv = u
    sgn = {k: (-1.0 if k in flip else 1.0) for k in TERMS}
    jh = p["D"] * math.sin(x2) ** 2 + p["E"] * math.cos(x2) ** 2 + p["G"]
    wm, wt = W_M(x6), W_T(x5)
    x3dot = (p["l_t"] * p["S_f"] * F_H(wt) * math.cos(x2) - p["k_h"] * x3
             - sgn["yaw_coriolis"] * x3 * x4 * (p["D"] - p["E"]) * math.sin(2 * x2)
             - sgn["gyro"] * p["j_mr"] * wm * x4 * math.sin(x2)
             + sgn["yaw_reaction"] * p["j_mr"] / p["T_mr"] * (uv - x6) * DW_M(x6) * math.cos(x2)) / jh
    x4dot = 9.1 * (p["l_m"] * p["S_f"] * F_V(wm) - p["g"] * (0.0099 * math.cos(x2) + 0.0168 * math.sin(x2))
                   - p["k_v"] * x4 - sgn["centrifugal"] * c_cf * x3 ** 2 * math.sin(2 * x2)
                   + sgn["pitch_reaction"] * p["j_tr"] / p["T_tr"] * (uh - x5) * DW_T(x5))
    if extra_gyro:   # main rotor spin (about beam -z) times yaw rate
        x4dot += 9.1 * p["j_mr"] * wm * x3 * math.sin(x2)
    return np.array([x3, x4, x3dot, x4dot, (uh - x5) / p["T_tr"], (uv - x6) / p["T_mr"]])


HOLD = 0.05          # [s] zero-order-hold interval of the open-loop profiles
DURATION = 10.0
N_HOLD = int(round(DURATION / HOLD))
SUBSTEPS = int(round(HOLD / trms.TIMESTEP))   # 50 physics steps of 1 ms per hold


def u_const(t):
    return (0.3, 0.9)


def u_steps(t):
    return (0.0 if t < 1 else (0.5 if t < 5 else -0.4), 0.6 if t < 3 else (1.1 if t < 7 else 0.8))


def u_sine(t):
    return (0.5 * math.sin(2 * math.pi * 0.2 * t), 0.9 + 0.25 * math.sin(2 * math.pi * 0.1 * t + 1.0))


PROFILES = {"const": u_const, "steps": u_steps, "sine": u_sine}
X0 = {"const": (0.0, -0.5, 0.0, 0.0, 0.0, 0.0),          # the thesis's x(0)
      "steps": (0.2, 0.3, 1.0, -0.5, 0.2, 0.7),
      "sine": (0.0, -0.5, 0.0, 0.0, 0.0, 0.0)}


def reference_run(name, **kw):
    """(N_HOLD + 1, 6) states at the hold instants, DOP853 at rtol = atol = 1e-12."""
    x = np.array(X0[name], dtype=float)
    out = [x.copy()]
    for k in range(N_HOLD):
        u = PROFILES[name](k * HOLD)
        sol = solve_ivp(lambda t, y: reference_rhs(y, u, **kw), (k * HOLD, (k + 1) * HOLD), x,
                        method="DOP853", rtol=1e-12, atol=1e-12)
        x = sol.y[:, -1]
        out.append(x.copy())
    return np.array(out)


def mujoco_run(variant="trms", names=tuple(PROFILES), substeps=SUBSTEPS, timestep=trms.TIMESTEP, params=trms.ACTUAL):
    """All profiles as one batch through MujocoPlant; (N_HOLD + 1, n_profiles, 6)."""
    plant = trms.make_plant(params, np.array([X0[n] for n in names]), substeps, timestep, variant=variant)
    out = []
    for k in range(N_HOLD + 1):
        m = plant.measure(k * HOLD)
        out.append(np.concatenate([m["q"], m["qdot"], m["act"]], axis=1))
        if k == N_HOLD:
            break
        plant.apply(np.array([PROFILES[n](k * HOLD) for n in names]))
        plant.advance(k * HOLD, None)
    return np.array(out)


# under pytest -n one worker runs this module: its module fixtures (the reference and MuJoCo runs) are made once
pytestmark = pytest.mark.xdist_group("test_trms_plant")


@pytest.fixture(scope="module")
def references():
    return {n: reference_run(n) for n in PROFILES}


@pytest.fixture(scope="module")
def trms_runs():
    return mujoco_run("trms")


# --------------------------------------------------------------------------- (a) MJCF vs reference


@pytest.mark.slow
def test_a_trms_mjcf_matches_reference_integration(references, trms_runs):
    coarse = mujoco_run("trms", substeps=SUBSTEPS // 2, timestep=2 * trms.TIMESTEP)
    for j, name in enumerate(PROFILES):
        err = np.abs(trms_runs[:, j] - references[name]).max(axis=0)
        assert err[0] < 1e-9 and err[1] < 1e-9, (name, err)      # yaw, pitch [rad]
        assert err[2] < 2e-9 and err[3] < 2e-9, (name, err)      # rates [rad/s]
        assert err[4] < 1e-12 and err[5] < 1e-12, (name, err)    # motor states [V], RK4 of a linear ODE
        err2 = np.abs(coarse[:, j] - references[name]).max(axis=0)
        order = np.log2(err2[:2] / err[:2])                      # RK4 on exactly (4.26): 4
        assert np.all((3.5 < order) & (order < 4.5)), (name, order)
    # (the profiles exercise the model: yaw rate to 7.7 rad/s, pitch over -0.50..0.76 rad,
    # docs/trms-model.md §4; the references fix that, so it is not asserted here)


@pytest.mark.slow
def test_a_tolerance_catches_a_wrong_coefficient_in_the_plant(references):
    """The MuJoCo plant built with c_cf = (E-D)/2 instead of the printed 0.0252 leaves the 1e-9
    rad band of test_a_trms_mjcf_matches_reference_integration by > 1000x (the docstring's
    0.12 rad): the band sees a wrong coefficient in the code, not only in the reference."""
    p = dataclasses.replace(trms.ACTUAL, c_cf=0.5 * (trms.ACTUAL.E - trms.ACTUAL.D))
    names = ("steps", "sine")
    run = mujoco_run("trms", names=names, params=p)
    dev = max(np.abs(run[:, j, :2] - references[n][:, :2]).max() for j, n in enumerate(names))
    assert dev > 1e3 * 1e-9, dev


# --------------------------------------------------------------------------- (b) rhs, forces, M(q)


def random_states(n, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.uniform([-3, -1.2, -2, -2, -0.65, -1.2], [3, 1.2, 2, 2, 0.69, 1.2], (n, 6))
    u = rng.uniform([-0.65, -1.2], [0.69, 1.2], (n, 2))
    return x, u


def test_b_trms_rhs_equals_reference():
    x, u = random_states(200)
    got = trms.trms_rhs(0.0, x, u)
    want = np.array([reference_rhs(xi, ui) for xi, ui in zip(x, u)])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(trms.trms_rhs(0.0, x[0], u[0]), got[0])     # 1-D in, 1-D out


def test_b_per_member_params_broadcast():
    x, u = random_states(3, seed=4)
    ps = [trms.ACTUAL, dataclasses.replace(trms.ACTUAL, k_h=0.01, c_cf=0.02), dataclasses.replace(trms.ACTUAL, a_v=8.0)]
    stacked = trms.trms_rhs(0.0, x, u, trms.stack(ps))
    for i, p in enumerate(ps):
        np.testing.assert_allclose(stacked[i], trms.trms_rhs(0.0, x[i], u[i], p), rtol=1e-15, atol=0)


def test_b_mujoco_mass_matrix_and_acceleration_are_the_printed_model():
    """M(q) = diag(j_h(x2), 1/9.1) and qacc (rigid body + the native forces) = (4.26) to rounding;
    the native forces equal explicit_forces (the Python transcription) bit for bit."""
    from mjsmc import native

    native.install()
    p = trms.ACTUAL
    m = trms.build_model(p, saturation=False)
    d = mujoco.MjData(m)
    x, u = random_states(100, seed=1)
    M = np.zeros((2, 2))
    for xi, ui in zip(x, u):
        d.qpos[:], d.qvel[:], d.act[:], d.ctrl[:2] = xi[:2], xi[2:4], xi[4:], ui
        mujoco.mj_forward(m, d)
        np.testing.assert_array_equal(d.actuator_force[2:], trms.explicit_forces(xi, ui)[0])
        mujoco.mj_fullM(m, d, M)
        jh = p.D * math.sin(xi[1]) ** 2 + p.E * math.cos(xi[1]) ** 2 + p.G
        np.testing.assert_allclose(M, np.diag([jh, 1 / 9.1]), rtol=0, atol=1e-15)
        want = reference_rhs(xi, ui)
        np.testing.assert_allclose(np.r_[d.qacc, d.act_dot], want[2:], rtol=1e-12, atol=1e-12)


def test_b_measure_reports_true_acceleration_and_motor_states():
    x, u = random_states(4, seed=2)
    plant = trms.make_plant(trms.ACTUAL, x, 10)
    plant.apply(u)
    m = plant.measure(0.0)
    want = trms.trms_rhs(0.0, x, u)
    np.testing.assert_array_equal(m["q"], x[:, :2])
    np.testing.assert_array_equal(m["act"], x[:, 4:])
    np.testing.assert_allclose(m["qddot"], want[:, 2:4], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(m["act_dot"], want[:, 4:], rtol=1e-13, atol=1e-15)


def test_b_batch_members_are_independent():
    """A member in a batch of different plants equals its single run bit for bit."""
    ps = [trms.ACTUAL, dataclasses.replace(trms.ACTUAL, D=2e-3, k_v=0.02)]
    x0 = np.array([X0["steps"], X0["const"]])
    both = trms.make_plant(ps, x0, 10)
    one = trms.make_plant(ps[1], x0[1], 10)
    for k in range(20):
        u = np.array([u_sine(0.01 * k), u_steps(0.01 * k)])
        both.apply(u), one.apply(u[1:])
        both.advance(0.01 * k, None), one.advance(0.01 * k, None)
    np.testing.assert_array_equal(both.measure(0.2)["q"][1], one.measure(0.2)["q"][0])


def test_models_in_sync_with_build_model():
    """models/*.xml hold the values build_model writes for Table 4.1."""
    for variant, fname in trms.VARIANTS.items():
        a = mujoco.MjModel.from_xml_path(str(model_path(fname)))
        b = trms.build_model(variant=variant)
        for field in ("body_mass", "body_ipos", "body_inertia", "body_pos", "dof_armature", "dof_damping",
                      "actuator_dynprm", "actuator_ctrlrange", "actuator_gainprm", "actuator_biasprm",
                      "actuator_biastype", "jnt_axis"):
            np.testing.assert_allclose(getattr(a, field), getattr(b, field), rtol=1e-12, atol=1e-16, err_msg=field)
        np.testing.assert_allclose(a.body_iquat, b.body_iquat, atol=1e-9)
        assert list(a.actuator_dyntype[:2]) == list(b.actuator_dyntype[:2]) == [mujoco.mjtDyn.mjDYN_FILTER] * 2
        assert a.opt.timestep == b.opt.timestep == trms.TIMESTEP


def test_filter_dynamics_choice_per_integrator():
    """filter under RK4 (4th order); filterexact otherwise; filterexact under RK4 would be first order."""
    for integ, dyn in (("RK4", mujoco.mjtDyn.mjDYN_FILTER), ("Euler", mujoco.mjtDyn.mjDYN_FILTEREXACT),
                       ("implicitfast", mujoco.mjtDyn.mjDYN_FILTEREXACT)):
        m = trms.build_model(timestep=0.01, integrator=integ)
        assert list(m.actuator_dyntype[:2]) == [dyn, dyn]
        d = mujoco.MjData(m)
        d.ctrl[:2] = [0.5, 1.0]
        for _ in range(100):
            mujoco.mj_step(m, d)
        exact = np.array([0.5 * (1 - math.exp(-1 / 0.3842)), 1.0 * (1 - math.exp(-1 / 1.432))])
        assert np.abs(d.act - exact).max() < 1e-9, (integ, d.act - exact)
    m = trms.build_model(timestep=0.01)
    m.actuator_dyntype[:2] = mujoco.mjtDyn.mjDYN_FILTEREXACT
    d = mujoco.MjData(m)
    d.ctrl[:2] = [0.5, 1.0]
    for _ in range(100):
        mujoco.mj_step(m, d)
    assert np.abs(d.act[0] - 0.5 * (1 - math.exp(-1 / 0.3842))) > 1e-4


# --------------------------------------------------------------------------- (c) equilibrium


def test_c_zero_input_equilibrium_pitch():
    x2 = trms.zero_input_pitch()
    assert x2 == pytest.approx(-math.atan(0.0099 / 0.0168), abs=1e-15)      # -0.532504 rad
    assert abs(0.0099 * math.cos(x2) + 0.0168 * math.sin(x2)) < 1e-17
    plant = trms.make_plant(x0=(0.0, x2, 0.0, 0.0, 0.0, 0.0))
    assert np.abs(plant.measure(0.0)["qddot"]).max() < 1e-14
    # stable: the gravity torque restores, d/dx2 of x4' = -a_v g sqrt(g_c² + g_s²) < 0 (the
    # pendulum hangs below the pivot); central difference, error O(e²) + rounding / e << 1e-6
    e = 1e-6
    f = [trms.trms_rhs(0.0, np.array([0, x2 + s, 0, 0, 0, 0]), np.zeros(2))[3] for s in (-e, e)]
    assert (f[1] - f[0]) / (2 * e) == pytest.approx(-9.1 * TABLE_4_1["g"] * math.hypot(0.0099, 0.0168), rel=1e-6)


# --------------------------------------------------------------------------- (d) linearisation


def test_d_linearization_is_the_jacobian_at_zero():
    lin = trms.linearization()
    e = 1e-6
    x0, u0 = np.zeros(6), np.zeros(2)
    J = np.array([(reference_rhs(x0 + e * v, u0) - reference_rhs(x0 - e * v, u0)) / (2 * e) for v in np.eye(6)]).T
    Ju = np.array([(reference_rhs(x0, u0 + e * v) - reference_rhs(x0, u0 - e * v)) / (2 * e) for v in np.eye(2)]).T
    h, v = [0, 2, 4], [1, 3, 5]
    np.testing.assert_allclose(lin["A_h"], J[np.ix_(h, h)], rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(lin["A_v"], J[np.ix_(v, v)], rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(lin["B_h"][:, 0], Ju[h, 0], rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(lin["B_v"][:, 0], Ju[v, 1], rtol=1e-7, atol=1e-9)
    # the printed numbers of (4.31), (4.34) are the module's derived coefficients rounded to their
    # printed digits (half a unit of the last digit): 301.88 = ω_t'(0) F_h'(0), 1114.65 =
    # a_v ω_m'(0) F_v'(0), 0.153 = a_v g_s
    p = trms.ACTUAL
    assert lin["A_h"][1, 2] * (p.E + p.G) / (p.l_t * p.S_f) == pytest.approx(301.88, abs=5e-3)
    assert lin["A_v"][1, 2] / (p.l_m * p.S_f) == pytest.approx(1114.65, abs=5e-3)
    assert -lin["A_v"][1, 0] / p.g == pytest.approx(0.153, abs=5e-4)
    # so printed_linearization, which puts those three numbers in, is within the largest relative
    # rounding, 0.0005 / 0.153
    printed = trms.printed_linearization()
    for k in lin:
        np.testing.assert_allclose(printed[k], lin[k], rtol=0.0005 / 0.153)
    # cross-couplings the pseudo-decoupling leaves in Delta f, from the module's rhs: u_h -> pitch
    # (through x5) is a_v (j_tr/T_tr) ω_t'(0), 10.7 times a_v23
    Jc = np.array([(trms.trms_rhs(0.0, x0 + e * v, u0) - trms.trms_rhs(0.0, x0 - e * v, u0)) / (2 * e)
                   for v in np.eye(6)]).T
    assert Jc[3, 4] == pytest.approx(-9.1 * TABLE_4_1["j_tr"] / TABLE_4_1["T_tr"] * DW_T(0.0), rel=1e-6)
    assert abs(Jc[3, 4]) > 10 * lin["A_v"][1, 2]
    # X = 0 is not an equilibrium: x4' = -a_v g g_c there
    assert trms.trms_rhs(0.0, x0, u0)[3] == pytest.approx(-9.1 * TABLE_4_1["g"] * 0.0099, rel=1e-12)


# --------------------------------------------------------------------------- input range


def _first_sign_changes(g, span, n=200001):
    """The sign changes of g nearest 0 on (-span, 0) and (0, span) (±inf if none), by a dense
    scan and bisection: independent of the module's root finding."""
    from scipy.optimize import brentq

    out = []
    for side in (-1.0, 1.0):
        s = side * np.linspace(0.0, span, n)[1:]
        k = np.flatnonzero(np.sign(g(s)) != np.sign(g(s[0])))
        out.append(brentq(g, s[k[0] - 1], s[k[0]], xtol=1e-13) if k.size else side * math.inf)
    return tuple(out)


def test_monotone_ranges_and_saturation():
    r = trms.monotone_ranges()
    # the intervals about 0 where this file's (4.28) transcription increases: the zeros of the
    # derivatives (of the composite F(w(x)) for "tail" and "main")
    assert r["tail"] == pytest.approx(_first_sign_changes(lambda x: F_H.deriv()(W_T(x)) * DW_T(x), 3.0), abs=1e-9)
    assert r["main"] == pytest.approx(_first_sign_changes(lambda x: F_V.deriv()(W_M(x)) * DW_M(x), 3.0), abs=1e-9)
    assert r["F_v"] == pytest.approx(_first_sign_changes(F_V.deriv(), 5e3), rel=1e-9)
    assert r["omega_m"] == pytest.approx(_first_sign_changes(DW_M, 50.0), abs=1e-9)
    for key, rng in (("tail", trms.U_H_RANGE), ("main", trms.U_V_RANGE)):
        lo, hi = r[key]
        assert lo < rng[0] < lo + 1e-3 and hi - 1e-3 < rng[1] < hi
    # both fits strictly increase on the declared ranges (and the composites do)
    for (lo, hi), w, F in ((trms.U_H_RANGE, W_T, F_H), (trms.U_V_RANGE, W_M, F_V)):
        s = np.linspace(lo, hi, 20001)
        assert np.all(np.diff(w(s)) > 0) and np.all(np.diff(F(w(s))) > 0)
        # and just outside a range the composite turns
        s = np.linspace(hi, hi + 0.2, 2001)
        assert np.any(np.diff(F(w(s))) < 0) or np.any(np.diff(w(s)) < 0)
    m = trms.build_model()
    np.testing.assert_array_equal(m.actuator_ctrlrange[:2], [trms.U_H_RANGE, trms.U_V_RANGE])
    assert list(m.actuator_ctrllimited[:2]) == [1, 1]
    assert list(trms.build_model(saturation=False).actuator_ctrllimited[:2]) == [0, 0]


# --------------------------------------------------------------------------- (e) out-of-range warning


def _drive(plant, u, ticks=3):
    for k in range(ticks):
        plant.apply(np.atleast_2d(u))
        plant.advance(0.01 * k, None)


def test_e_out_of_range_input_warns_once_per_plant():
    plant = trms.make_plant(saturation=False)
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        _drive(plant, (0.2, 0.9))                 # in range: silent
        assert not rec
        _drive(plant, (0.2, 1.5))                 # u_v beyond 1.222 V
        _drive(plant, (-2.0, 2.0))
        plant.measure(0.1)
    assert len(rec) == 1 and issubclass(rec[0].category, RuntimeWarning)
    assert "u_v" in str(rec[0].message) and "1.5" in str(rec[0].message)
    other = trms.make_plant(saturation=False)     # a new plant warns again
    with pytest.warns(RuntimeWarning, match="u_h"):
        _drive(other, (0.8, 0.0))


def test_e_saturation_clamps_without_warning():
    sat, ref = trms.make_plant(), trms.make_plant(saturation=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _drive(sat, (5.0, -5.0), ticks=50)
        _drive(ref, (trms.U_H_RANGE[1], trms.U_V_RANGE[0]), ticks=50)
    a, b = sat.measure(0.5), ref.measure(0.5)
    np.testing.assert_array_equal(a["act"], b["act"])
    np.testing.assert_array_equal(a["q"], b["q"])


# --------------------------------------------------------------------------- (f) models step cleanly


@pytest.mark.parametrize("variant", list(trms.VARIANTS))
def test_f_models_step_without_mujoco_warnings(variant):
    rng = np.random.default_rng(3)
    x0 = np.c_[rng.uniform(-1, 1, (4, 4)), rng.uniform(-0.6, 0.6, (4, 2))]
    plant = trms.make_plant(trms.ACTUAL, x0, 10, variant=variant)
    for k in range(200):
        plant.apply(rng.uniform([-0.65, -1.2], [0.69, 1.2], (4, 2)))
        plant.advance(0.01 * k, None)
    assert not plant.unstable_members().size
    m = plant.measure(2.0)
    assert all(np.all(np.isfinite(v)) for v in m.values())
    assert not np.any(plant._batch.warning), plant._batch.warning


def test_params_validation_names_the_value():
    with pytest.raises(ConfigError, match=r"plant\.T_mr"):
        trms.TRMSParams(T_mr=0.0).validate()
    with pytest.raises(ConfigError, match=r"plant\.k_h"):
        trms.TRMSParams(k_h=-1.0).validate()
    with pytest.raises(ConfigError, match=r"plant\.a_v"):
        trms.TRMSParams(a_v=30.0).validate()    # 1/a_v < E - D: no beam has that pitch inertia
    with pytest.raises(ConfigError, match=r"plant\.g_s"):
        trms.TRMSParams(g_s=float("nan")).validate()
    with pytest.raises(ConfigError, match="variant"):
        trms.build_model(variant="trms-3d")
    with pytest.raises(ConfigError, match="integrator"):
        trms.build_model(integrator="rk45")


# --------------------------------------------------------------------------- (g) physical variant

@pytest.fixture(scope="module")
def physical_runs():
    return mujoco_run("trms-physical")


@pytest.mark.slow
def test_g_physical_variant_is_printed_model_with_consistent_terms(physical_runs):
    """The physical variant departs from the printed model (docs/trms-model.md §6: 0.08 to 0.37
    rad in yaw, reprinted by convergence_study()). The departure is explained by two terms:
    the rigid-body centrifugal coefficient (E-D)/2, and the main rotor's pitch gyroscopic term
    j_mr w_m x3 sin x2, which (4.26) lacks. The test checks that the physical run stays closer to
    the printed model with both corrections than either correction alone moves that model, on
    every profile. The remainder is therefore smaller than each term, so both are needed and
    nothing of their size is missing.

    No absolute tolerance on the remainder is asserted. The docs attribute it to the rotor speed
    loop (measured 4e-5 to 2.5e-4 rad), and no bound on that loop's effect over 10 s is derived
    yet. (That the departure itself is large follows from the references alone, so it is not
    asserted.)"""
    assert np.all(np.isfinite(physical_runs))
    rb = 0.5 * (TABLE_4_1["E"] - TABLE_4_1["D"])
    for j, name in enumerate(PROFILES):
        both = reference_run(name, c_cf=rb, extra_gyro=True)[:, :2]
        # what each correction alone contributes: the corrected model minus the corrected model
        # with that one correction undone
        by_cf = np.abs(both - reference_run(name, extra_gyro=True)[:, :2]).max()
        by_gyro = np.abs(both - reference_run(name, c_cf=rb)[:, :2]).max()
        dev = np.abs(physical_runs[:, j, :2] - both).max()
        assert dev < min(by_cf, by_gyro), (name, dev, by_cf, by_gyro)


def convergence_study() -> None:   # pragma: no cover - prints the numbers quoted above
    refs = {n: reference_run(n) for n in PROFILES}
    for h in (0.002, 0.001, 0.0005):
        run = mujoco_run("trms", substeps=int(round(HOLD / h)), timestep=h)
        err = np.array([np.abs(run[:, j] - refs[n]).max(axis=0) for j, n in enumerate(PROFILES)])
        print(f"trms h = {h * 1e3:g} ms: max error yaw {err[:, 0].max():.2e} pitch {err[:, 1].max():.2e} "
              f"yaw rate {err[:, 2].max():.2e} pitch rate {err[:, 3].max():.2e} motors {err[:, 4:].max():.1e}")
    phys = {h: mujoco_run("trms-physical", substeps=int(round(HOLD / h)), timestep=h) for h in (0.002, 0.001, 0.0005)}
    print("trms-physical self-convergence (yaw/pitch, rad): 2-1 ms", np.abs(phys[0.002] - phys[0.001])[..., :2].max(),
          " 1-0.5 ms", np.abs(phys[0.001] - phys[0.0005])[..., :2].max())
    for j, n in enumerate(PROFILES):
        print(f"trms-physical vs trms, {n}: yaw {np.abs(phys[0.001][:, j, 0] - refs[n][:, 0]).max():.3f} "
              f"pitch {np.abs(phys[0.001][:, j, 1] - refs[n][:, 1]).max():.3f} rad")
    for kw in [dict(flip=(k,)) for k in TERMS] + [dict(c_cf=0.5 * (TABLE_4_1["E"] - TABLE_4_1["D"]))]:
        dev = np.array([np.abs(reference_run(n, **kw)[:, :2] - refs[n][:, :2]).max(axis=0) for n in PROFILES])
        print(f"reference with {kw}: yaw {dev[:, 0].max():.2g} pitch {dev[:, 1].max():.2g} rad")


if __name__ == "__main__":   # pragma: no cover
    convergence_study()
