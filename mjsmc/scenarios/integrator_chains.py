"""The triple integrator (5.21) / (3.26) / (6.43) as a state-space plant: sections 5.3, 3.4.1, 6.2.5.

Actual plant: ``plant.a``, ``plant.omega`` of p(x) = a sin(ω x1) (:mod:`mjsmc.plants.integrator_chains`).
Nominal model: the pure chain, ``nominal.A``, ``nominal.B`` (ATSM, nonlinear surface) or its input
gain ``nominal.b0`` (integral SMC).
"""

from __future__ import annotations

import numpy as np

from mjsmc.controllers import nonlinear_surface
from mjsmc.controllers.integral import AdaptiveIntegralSMC, ChainModel, IntegralSMC
from mjsmc.controllers.terminal import AdaptiveTSMLinear
from mjsmc.controllers.twisting import DefoortChain
from mjsmc.loop import LoopConfig
from mjsmc.plants import integrator_chains as ic
from mjsmc.scenarios.base import (
    EXACT_DERIVATIVE,
    STATE_MEASUREMENTS,
    Scenario,
    ideal_loop,
    linear_nominal,
    set_point_signals,
    state_space_plant,
)

LINEAR_NOMINAL = {"A": ic.A.tolist(), "B": ic.B.tolist()}      # the pure chain ẋ = A x + B u
REGULATION = {"value": [0.0, 0.0, 0.0]}

# Section 5.3: the triple integrator (5.21)
TRIPLE_INTEGRATOR = {
    "plant": {"a": 7.0, "omega": 10.0},
    "nominal": dict(LINEAR_NOMINAL),
    "initial": {"x": [1.0, 0.0, -1.0]},
    "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
    "reference": dict(REGULATION),
    "disturbance": {"scale": 0.0},
    # RK4, 4 steps per period (1.25 ms): closed loop within 1e-10 of DOP853 (convergence study,
    # docs/chapter6-plants.md "Integration of the state-space plants")
    "loop": ideal_loop(200.0, 10.0, substeps=4, integrator="RK4"),
    "metrics": {"start": 0.0, "stop": 10.0, "step": 0.05, "transient": 5.0, "success_bound": 0.01},
    "controllers": {
        "atsm": {"c": [3.0, 2.0, 1.0], "beta": 1.0, "p": 5, "q": 3, "K": 15.0, "gamma": [1.51, 1.71],
                 "B0": [0.0, 0.0], "epsilon": 0.01, "derivative": "exact"},
        "defoort": {"k": [1.0, 1.5, 1.5], "zeta": 100.0, "vartheta": 5.0},
    },
}

# Section 3.4.1: the triple integrator (3.26) under the adaptive integral SMC
INTEGRAL_TRIPLE = {
    "plant": {"a": 1.0, "omega": 10.0},                   # p(x) = sin(10 x1) of (3.26)
    "nominal": {"b0": 1.0},                               # the nominal chain: a = 0, b = b0
    "initial": {"x": [1.0, 0.0, -1.0]},
    "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
    "reference": dict(REGULATION),
    "disturbance": {"scale": 0.0},
    # 200 Hz = the thesis's fixed step 0.005 s (section 3.4: ODE5 at 0.005 s); the plant: RK4, 4 steps
    # per period: closed loop within 2e-10 of DOP853 (docs/chapter6-plants.md "Integration ...")
    "loop": ideal_loop(200.0, 10.0, substeps=4, integrator="RK4"),
    # success_bound: within half the initial |x1(0)| = 1 after 5 s (the nominal chain's slowest mode decays at 0.25/s)
    "metrics": {"start": 0.0, "stop": 10.0, "step": 0.05, "transient": 5.0, "success_bound": 0.5},
    "controllers": {
        # k = (1, 1.5, 1.5) of (3.9), exponents (1/2, 3/5, 3/4) by Theorem 3.1 from α3 = 3/4 (Defoort
        # et al.'s [62] choice, notes 3-5); κ = 2 (3.17); T̂̇ = 0.8|σ|, T̂(0) = 0.5 (3.23); ε = 0.01 (not
        # given, notes 3-7)
        "adaptive-ism": {"k": [1.0, 1.5, 1.5], "kappa": 2.0, "nu": 0.8, "T0": 0.5, "epsilon": 0.01},
        # Defoort et al.'s ISM (3.13), G = 1.5 > |p| = 1
        "defoort-ism": {"k": [1.0, 1.5, 1.5], "G": 1.5},
    },
}

# Section 6.2.5: the triple integrator (6.43), nonlinear surface vs Defoort et al.'s controller
TRIPLE_NONLINEAR = {
    "plant": {"a": 1.0, "omega": 10.0},                  # p(x) = sin(10 x1) of (6.43)
    "nominal": dict(LINEAR_NOMINAL),
    "initial": {"x": [1.0, 0.0, -1.0]},
    "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
    "reference": dict(REGULATION),
    "disturbance": {"scale": 0.0},
    # RK4, one step per period: closed loop within 1e-9 of DOP853 (docs/chapter6-plants.md "Integration ...")
    "loop": ideal_loop(200.0, 20.0, substeps=1, integrator="RK4"),
    # Table 6.3: input performance over 0..20 s sampled every 0.01 s
    "metrics": {"start": 0.0, "stop": 20.0, "step": 0.01, "transient": 10.0, "band": 0.02, "success_bound": 0.05},
    "controllers": {
        # ξ = 0.3, t_s = 5 s, R = 0.1 I (P of (6.44)); Υ(y) = −60.07 exp(−10 y²); κ = 3, k1 = 5, T̂̇ = 0.1|σ|,
        # T̂(0) = 0; ε = 0.01 (not given)
        "nonlinear": {"xi": 0.3, "ts": 5.0, "R": 0.1, "rho": 60.07, "psi": 10.0, "kappa": 3.0, "k1": 5.0,
                      "nu": 0.1, "T0": 0.0, "epsilon": 0.01},
        # Defoort et al.'s third-order controller, as in section 5.3 (the same [4], [62] parameters)
        "defoort": {"k": [1.0, 1.5, 1.5], "zeta": 100.0, "vartheta": 5.0},
    },
}


plant = state_space_plant(ic.dynamics, ic.ChainParams, 3)


def controller(name: str, gains: dict, nominal: dict, loop: LoopConfig):
    """ATSM (5.9)-(5.20), Defoort's (5.22)-(5.26), the integral SMCs (3.13) / (3.22) or the
    nonlinear-surface SMC (6.23) on the nominal chain."""
    h = loop.control_period
    if name == "atsm":
        return AdaptiveTSMLinear(*linear_nominal(nominal, 3), h, **gains)
    if name == "defoort":
        return DefoortChain(h, **gains)
    if name == "nonlinear":
        return nonlinear_surface.design(h, *linear_nominal(nominal, 3), gains)
    model = ChainModel(3, float(nominal["b0"]))
    return (AdaptiveIntegralSMC if name == "adaptive-ism" else IntegralSMC)(h, model, **gains)


_VIEWS = {"state x": ["q"], "input u": ["u"], "s and σ": ["ctrl/s", "ctrl/sigma"]}
_CHANNELS = ("x1", "x2", "x3")

def nominal_model(nominal: dict):
    """The family's nominal model for a plug-in: (A, B) of the chain (``nominal.A``, ``nominal.B``, or
    the pure chain with input gain ``nominal.b0``)."""
    if "A" in nominal:
        return linear_nominal(nominal, 3)
    return ic.A.copy(), np.array([[0.0], [0.0], [float(nominal["b0"])]])


FAMILY = "integrator-chain"



SCENARIOS = (
    Scenario("triple-integrator", "5.3", "triple integrator (5.21) with p(x) = 7 sin(10 x1), x(0) = [1, 0, -1]",
             TRIPLE_INTEGRATOR, plant, controller, set_point_signals, _CHANNELS, {**_VIEWS, "adaptive gains B̂": ["ctrl/B_hat"]},
                 measurements=STATE_MEASUREMENTS, family=FAMILY, nominal_model=nominal_model),
    Scenario("integral-triple", "3.4.1", "triple integrator (3.26) with p(x) = sin(10 x1), x(0) = [1, 0, -1]: "
             "adaptive integral SMC (3.22) vs Defoort's ISM (3.13)",
             INTEGRAL_TRIPLE, plant, controller, set_point_signals, _CHANNELS, {**_VIEWS, "adaptive gain T̂": ["ctrl/T_hat"]},
                 measurements=STATE_MEASUREMENTS, family=FAMILY, nominal_model=nominal_model),
    Scenario("triple-nonlinear", "6.2.5", "triple integrator (6.43) from x(0) = [1, 0, -1]: adaptive SMC on the "
             "nonlinear surface vs Defoort et al.'s controller (Table 6.3)",
             TRIPLE_NONLINEAR, plant, controller, set_point_signals, _CHANNELS, {**_VIEWS, "adaptive gain T̂": ["ctrl/T_hat"]},
                 measurements=STATE_MEASUREMENTS, family=FAMILY, nominal_model=nominal_model),
)
