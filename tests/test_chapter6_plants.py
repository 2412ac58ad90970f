"""Chapter 6 plants (and the 3.26 / 6.43 triple integrators) against the printed equations."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.signal import BadCoefficients, freqresp

from mjsmc.errors import ConfigError
from mjsmc.plants import integrator_chains as ic
from mjsmc.plants import process_delay as pd
from mjsmc.plants import sampled_examples as se
from mjsmc.plants import ship_roll as sr
from mjsmc.statespace import StateSpacePlant

RNG = np.random.default_rng(20240607)
W = np.logspace(-2, 2, 60)


# --- independent transcriptions of the printed equations (scalar, one state at a time) -------
def printed_629_631(t, x, u):            # (6.31) + f_m = 0.5 sin(10 t)
    x1, x2, x3 = x
    return [x2, x3, -20 * x1 - 32 * x2 - 13 * x3 + u[0] + 0.5 * math.sin(10 * t)]


def printed_638(t, x, u):                # (6.38) + f_m = sin(10 t)
    x1, x2, x3 = x
    return [x2, x3, -2 * x1 - 2.7 * x2 - 1.7 * x3 + u[0] + math.sin(10 * t)]


def printed_677(t, x, u):                # (6.77)-(6.78), f_m = 0.3 sin(2π t)
    x1, x2, x3 = x
    f = 0.3 * math.sin(2 * math.pi * t)
    return [10 * x1 + 15 * x2 + 13 * x3,
            -20 * x1 - 10 * x2 + 17 * x3 - 3 * (u[0] + f),
            15 * x2 + 15 * x3 + 5 * (u[0] + f)]


def printed_690(t, x, u):                # (6.90)-(6.91)
    x1, x2, x3 = x
    v1 = u[0] + 0.3 * math.sin(4 * math.pi * t)
    v2 = u[1] + 0.3 * math.cos(4 * math.pi * t)
    return [x1 - 2 * x2 + 3 * x3 + v1 - 2 * v2,
            -4 * x1 + 5 * x2 - 6 * x3 - 3 * v1 + 4 * v2,
            7 * x1 - 8 * x2 + 9 * x3 + 5 * v1 + 6 * v2]


def printed_326_643(t, x, u):            # (3.26) and (6.43): p(x) = sin(10 x1)
    return [x[1], x[2], u[0] + math.sin(10 * x[0])]


# (module dynamics, default params, params class, number of inputs, transcription, x0)
PLANTS = {
    "process_delay": (pd.dynamics, pd.ProcessDelayParams(), pd.ProcessDelayParams, 1, printed_629_631, (1.0, 0.0, 0.0)),
    "ship_roll": (sr.dynamics, sr.ShipRollParams(), sr.ShipRollParams, 1, printed_638, sr.X0),
    "siso_6_77": (se.siso_dynamics, se.SISOParams(), se.SISOParams, 1, printed_677, se.SISO_X0),
    "mimo_6_90": (se.mimo_dynamics, se.MIMOParams(), se.MIMOParams, 2, printed_690, se.MIMO_X0),
    "chain_3_26": (ic.dynamics, ic.PARAMS_326, ic.ChainParams, 1, printed_326_643, ic.X0),
    "chain_6_43": (ic.dynamics, ic.PARAMS_643, ic.ChainParams, 1, printed_326_643, ic.X0),
}
BATCH_PARAMS = {  # three members with different parameters
    "process_delay": {"amplitude": np.array([0.5, 1.0, 0.0]), "omega": np.array([10.0, 3.0, 7.0])},
    "ship_roll": {"amplitude": np.array([1.0, 0.2, 2.0]), "omega": np.array([10.0, 1.0, 5.0])},
    "siso_6_77": {"amplitude": np.array([0.3, 0.6, 0.1]), "omega": np.array([2 * math.pi, 1.0, 9.0])},
    "mimo_6_90": {"amplitude": np.array([0.3, 0.6, 0.1]), "omega": np.array([4 * math.pi, 1.0, 9.0])},
    "chain_3_26": {"a": np.array([1.0, 7.0, 0.5]), "omega": np.array([10.0, 10.0, 3.0])},
    "chain_6_43": {"a": np.array([1.0, 7.0, 0.5]), "omega": np.array([10.0, 10.0, 3.0])},
}


@pytest.mark.parametrize("name", PLANTS)
def test_dynamics_equal_independent_transcription_of_printed_equations(name):
    f, params, _, nu, printed, _ = PLANTS[name]
    for _ in range(20):
        t = RNG.uniform(0, 5)
        x = RNG.normal(size=(1, 3)) * 2
        u = RNG.normal(size=(1, nu)) * 3
        np.testing.assert_allclose(f(t, x, u, params)[0], printed(t, x[0], u[0]), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", PLANTS)
def test_batched_evaluation_equals_single_member_bit_for_bit(name):
    f, _, cls, nu, _, _ = PLANTS[name]
    kw = BATCH_PARAMS[name]
    x = RNG.normal(size=(3, 3))
    u = RNG.normal(size=(3, nu))
    batched = f(0.37, x, u, cls(**kw))
    for i in range(3):
        single = f(0.37, x[i:i + 1], u[i:i + 1], cls(**{k: v[i] for k, v in kw.items()}))
        assert np.array_equal(batched[i], single[0])
    assert not np.array_equal(batched[0], batched[1])


@pytest.mark.slow
@pytest.mark.parametrize("name", PLANTS)
def test_statespace_plant_step_of_0p1s_matches_solve_ivp(name):
    f, _, cls, nu, printed, x0 = PLANTS[name]
    kw = BATCH_PARAMS[name]
    params = cls(**kw).validate()
    x0s = np.array([x0, np.add(x0, 0.3), np.multiply(x0, -1.0)])
    u = np.linspace(-1.0, 1.0, 3 * nu).reshape(3, nu)
    plant = StateSpacePlant(f, x0s, nu, params, control_period=0.1)
    plant.apply(u)
    plant.advance(0.0, None)
    for i in range(3):
        p_i = cls(**{k: v[i] for k, v in kw.items()})
        ref = solve_ivp(lambda t, y, u_i=u[i:i + 1], p_i=p_i: f(t, y[None, :], u_i, p_i)[0], (0.0, 0.1), x0s[i],
                        method="Radau", rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(plant.x[i], ref.y[:, -1], rtol=1e-8, atol=1e-10)
    # default (printed) parameters and the printed transcription give the same step
    ref0 = solve_ivp(lambda t, y: printed(t, y, u[0]), (0.0, 0.1), x0s[0], method="Radau", rtol=1e-12, atol=1e-13)
    plant0 = StateSpacePlant(f, x0s[:1], nu, PLANTS[name][1], control_period=0.1)
    plant0.apply(u[:1])
    plant0.advance(0.0, None)
    np.testing.assert_allclose(plant0.x[0], ref0.y[:, -1], rtol=1e-8, atol=1e-10)


def _ss_response(A, B, C, w=W):
    with warnings.catch_warnings():   # ss->tf conversion inside freqresp warns about ~0 leading numerator terms
        warnings.simplefilter("ignore", BadCoefficients)
        return freqresp((A, B, C, np.zeros((C.shape[0], B.shape[1]))), w=w)[1]


# --- (6.29)-(6.31) ---------------------------------------------------------------------------
def test_derived_realisation_of_630_equals_printed_631_entry_for_entry():
    assert np.array_equal(pd.A, pd.A_PRINTED)
    assert np.array_equal(pd.B, pd.B_PRINTED)
    assert np.array_equal(pd.C, pd.C_PRINTED)


def test_printed_631_realises_printed_630_transfer_function():
    s = 1j * W
    g630 = 0.05 / ((1 + 0.5 * s) * (1 + 0.1 * s) * (1 + s))
    np.testing.assert_allclose(_ss_response(pd.A_PRINTED, pd.B_PRINTED, pd.C_PRINTED), g630, rtol=1e-9)


def test_thesis_pade_is_the_0_1_approximant_of_the_delay():
    num, den = pd.pade_delay(0.5)
    np.testing.assert_allclose(num, [1.0], rtol=1e-14)
    np.testing.assert_allclose(den, [0.5, 1.0], rtol=1e-14)       # 1/(1 + 0.5 s), as in (6.30)
    num11, den11 = pd.pade_delay(0.5, 1, 1)
    np.testing.assert_allclose(num11 / den11[-1], [-0.25, 1.0], rtol=1e-14)   # (1 - s/4)/(1 + s/4)
    np.testing.assert_allclose(den11 / den11[-1], [0.25, 1.0], rtol=1e-14)


def test_630_matches_delayed_629_at_low_frequency_only():
    w = np.array([0.01, 1.0, 2.0])
    s = 1j * w
    g629 = 0.05 * np.exp(-0.5 * s) / ((1 + 0.1 * s) * (1 + s))
    g630 = _ss_response(pd.A, pd.B, pd.C, w)
    rel = np.abs(g630 / g629 - 1)
    # the realisation's ratio to (6.29) is the Padé (0, 1) error e^{0.5 s}/(1 + 0.5 s): exact at
    # DC (1.2e-5 at 0.01 rad/s), 11 % at 1 rad/s, 34 % at 2 rad/s
    np.testing.assert_allclose(rel, np.abs(np.exp(0.5 * s) / (1 + 0.5 * s) - 1), rtol=1e-9)


def test_realisation_of_1_1_pade_reproduces_its_transfer_function():
    A, B, C = pd.realisation(*pd.transfer_function_630(1, 1))
    s = 1j * W
    g = 0.05 * (1 - 0.25 * s) / ((1 + 0.25 * s) * (1 + 0.1 * s) * (1 + s))
    np.testing.assert_allclose(_ss_response(A, B, C), g, rtol=1e-9)


def test_output_is_first_state():
    x = RNG.normal(size=(4, 3))
    for out in (pd.output, sr.output, se.siso_output, se.mimo_output, ic.output):
        assert np.array_equal(out(x)[:, 0], x[:, 0])


# --- (6.38)-(6.39) ---------------------------------------------------------------------------
def test_ship_roll_realisation_has_transfer_function_of_its_companion_row():
    s = 1j * W
    g = 1.0 / (s**3 + 1.7 * s**2 + 2.7 * s + 2.0)
    np.testing.assert_allclose(_ss_response(sr.A, sr.B, sr.C), g, rtol=1e-9)
    num, den = sr.transfer_function()
    np.testing.assert_allclose(num, [1.0], rtol=0)
    np.testing.assert_allclose(den, [1.0, 1.7, 2.7, 2.0], rtol=1e-15)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(sr.A)),
                               np.sort_complex(np.array([-1.0, -0.35 + 1.3702190j, -0.35 - 1.3702190j])), atol=1e-7)


# --- (6.77)-(6.81), (6.90)-(6.91) ------------------------------------------------------------
def _zoh_by_expm(A, B, tau):
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A, B
    E = expm(M * tau)
    return E[:n, :n], E[:n, n:]


@pytest.mark.parametrize("A,B,tau", [(se.SISO_A, se.SISO_B, se.SISO_TAU), (se.MIMO_A, se.MIMO_B, se.MIMO_TAU),
                                     (se.SISO_A, se.SISO_B, 0.1)])
def test_discretise_equals_expm_of_augmented_matrix(A, B, tau):
    phi, gamma = se.discretise(A, B, tau)
    phi2, gamma2 = _zoh_by_expm(A, B, tau)
    np.testing.assert_allclose(phi, phi2, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(gamma, gamma2, rtol=1e-12, atol=1e-12)


def test_printed_680_agrees_to_4_decimals_except_sign_of_phi_22():
    r = se.compare_with_printed()
    expected = np.ones((3, 3), dtype=bool)
    expected[1, 1] = False
    assert np.array_equal(r["agree_phi"], expected)
    assert np.all(r["agree_gamma"])
    # the one disagreement: printed -0.9022, computed +0.9022 (sign only)
    assert se.PHI_PRINTED[1, 1] == -round(r["phi"][1, 1], 4)
    assert r["rel_phi"][1, 1] == pytest.approx(2.0, abs=1e-4)
    # agreeing to 4 decimals is |printed − computed| ≤ 5e-5, i.e. rel ≤ 5e-5/|computed|
    assert r["rel_phi"][~expected].size == 1
    assert np.all(r["rel_phi"][expected] <= 5e-5 / np.abs(r["phi"][expected]) * (1 + 1e-12))
    # the ZOH φ = e^{Aτ} has the eigenvalues e^{λτ} (all near +1 for τ = 0.01 s), none on the
    # negative axis, where the misprinted φ has one near -0.9
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(r["phi"])),
                               np.sort_complex(np.exp(np.linalg.eigvals(se.SISO_A) * se.SISO_TAU)), rtol=1e-10)


# (6.87)'s G as the pseudo-inverse of the printed Γ is tested through the code that computes it,
# di.pseudo_inverse_G, in tests/test_discrete_ism.py.


def test_printed_681_cos_coefficient_is_half_tau_derivative_rounded_to_0p009():
    p = se.SISOParams()
    exact = 0.5 * se.SISO_TAU * p.amplitude * p.omega        # ½ τ a ω of (6.48): 0.0094248
    assert se.discrete_disturbance(0) == pytest.approx(exact, rel=1e-15)     # sin 0 = 0, cos 0 = 1
    assert se.discrete_disturbance_printed(0) == round(exact, 3)             # the printed 0.009
    k = np.arange(200)
    diff = se.discrete_disturbance(k) - se.discrete_disturbance_printed(k)
    assert np.max(np.abs(diff)) == pytest.approx(exact - 0.009, rel=1e-3)
    np.testing.assert_allclose(se.discrete_disturbance(k),
                               0.3 * np.sin(0.02 * math.pi * k) + exact * np.cos(0.02 * math.pi * k), atol=1e-15)


# --- (3.26), (6.43) --------------------------------------------------------------------------
def test_chains_326_643_differ_from_521_only_in_perturbation_amplitude():
    x = RNG.normal(size=(5, 3))
    u = RNG.normal(size=(5, 1))
    d521 = ic.dynamics(0.0, x, u, ic.PARAMS_521)
    for d in (ic.dynamics(0.0, x, u, ic.PARAMS_326), ic.dynamics(0.0, x, u, ic.PARAMS_643)):
        np.testing.assert_allclose(d[:, :2], d521[:, :2], rtol=0, atol=0)
        np.testing.assert_allclose(d521[:, 2] - d[:, 2], 6.0 * np.sin(10 * x[:, 0]), atol=1e-12)


# --- parameter validation --------------------------------------------------------------------
@pytest.mark.parametrize("params,field", [(pd.ProcessDelayParams(amplitude=float("nan")), "amplitude"),
                                          (sr.ShipRollParams(omega=np.array([1.0, np.inf])), "omega"),
                                          (se.SISOParams(amplitude="x"), "amplitude"),
                                          (ic.ChainParams(a=None), "a")])
def test_bad_parameter_raises_config_error_naming_it(params, field):
    with pytest.raises(ConfigError, match=rf"plant\.{field}"):
        params.validate()


def test_discretise_rejects_nonpositive_tau_and_bad_shapes():
    with pytest.raises(ConfigError, match="tau"):
        se.discretise(se.SISO_A, se.SISO_B, 0.0)
    with pytest.raises(ConfigError, match="discretise"):
        se.discretise(se.SISO_A, se.MIMO_B[:2], 0.01)
