"""Section 6.2.4: ship roll stabilisation (6.38)-(6.41), Table 6.2.

Actual plant: f_m = ``plant.amplitude`` sin(``plant.omega`` t). Nominal model: (6.38) as
``nominal.A``, ``nominal.B``.

F = [25 4], κ = 30, k1 = 20, T̂̇ = 4|σ|, T̂(0) = 0, Υ(y) = −50 exp(−100 y²) (6.41), x(0) = [0.1, 0, 0].
P: the printed (6.40) is what (6.9) is not: it solves the transposed equation Acl P + P Aclᵀ = −R
with R = 0.034 I (notes 6-12). "nonlinear" uses the printed P; "nonlinear-6.9" the P that (6.9)
gives for the stated R = 0.34 I. ε (dead zone) is not given: 0.01, as in 6.2.3.
"""

from __future__ import annotations

from mjsmc.plants import ship_roll as sr
from mjsmc.scenarios.base import (
    EXACT_DERIVATIVE,
    NONLINEAR_SURFACE_VIEWS,
    STATE_MEASUREMENTS,
    Scenario,
    ideal_loop,
    linear_model,
    nonlinear_surface_controller,
    set_point_signals,
    state_space_plant,
)

_COMMON = {"F": [25.0, 4.0], "rho": 50.0, "psi": 100.0, "kappa": 30.0, "k1": 20.0, "nu": 4.0,
           "T0": 0.0, "epsilon": 0.01}
P_PRINTED = [[0.0071, -0.0170], [-0.0170, 0.1105]]           # (6.40)
DATA = {
    "plant": {"amplitude": 1.0, "omega": 10.0},          # f_m = sin(10 t)
    "nominal": {"A": sr.A.tolist(), "B": sr.B.tolist()},
    "initial": {"x": [0.1, 0.0, 0.0]},
    "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
    "reference": {"value": [0.0, 0.0, 0.0]},
    "disturbance": {"scale": 0.0},
    # RK4, one step per period: closed loop within 1e-9 of DOP853 (docs/chapter6-plants.md "Integration ...")
    "loop": ideal_loop(200.0, 5.0, substeps=1, integrator="RK4"),
    # Table 6.2: TV (6.42) and 2-norm energy of u over 0..5 s sampled every 0.01 s
    "metrics": {"start": 0.0, "stop": 5.0, "step": 0.01, "transient": 3.0, "band": 0.02, "success_bound": 0.01},
    "controllers": {
        "nonlinear": {**_COMMON, "P": P_PRINTED},
        "nonlinear-6.9": {**_COMMON, "R": 0.34},
    },
}

plant = state_space_plant(sr.dynamics, sr.ShipRollParams, 3)


SCENARIOS = (
    Scenario("ship-roll", "6.2.4", "ship roll (6.38)-(6.39) from x(0) = [0.1, 0, 0] under f_m = sin(10t): "
             "adaptive SMC on the nonlinear surface Υ = −50 exp(−100 y²) (Table 6.2)",
             DATA, plant, nonlinear_surface_controller(3), set_point_signals, ("x1", "x2", "x3"),
             NONLINEAR_SURFACE_VIEWS,
             measurements=STATE_MEASUREMENTS, family="ship-roll", nominal_model=linear_model(3)),
)
