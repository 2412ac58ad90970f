"""Section 6.2.3.1: the process with delay (6.29)-(6.32), nonlinear vs linear sliding surfaces (Table 6.1).

Actual plant: the matched f_m = ``plant.amplitude`` sin(``plant.omega`` t). Nominal model:
the [0/1] Padé realisation ``nominal.A``, ``nominal.B`` of (6.31).
"""

from __future__ import annotations

from mjsmc.plants import process_delay as pd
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

_COMMON = {"kappa": 15.0, "k1": 10.0, "nu": 0.015, "T0": 0.0, "epsilon": 0.01, "R": 0.1, "psi": 10.0}
DATA = {
    "plant": {"amplitude": 0.5, "omega": 10.0},          # f_m = 0.5 sin(10 t) (6.31 text)
    "nominal": {"A": pd.A.tolist(), "B": pd.B.tolist()},
    "initial": {"x": [0.0, 0.0, 0.0]},                    # not printed (notes 6-9)
    "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
    "reference": {"value": [1.0, 0.0, 0.0]},              # r = 1 (6.36); z_d = [r, 0, 0]
    "disturbance": {"scale": 0.0},
    # 200 Hz = the thesis's fixed step 0.005 s (section 6.2.3: ODE8 at 0.005 s); the plant: RK4, 4 steps
    # per period (the pole at −10): closed loop within 1e-9 of DOP853 (docs/chapter6-plants.md "Integration ...")
    "loop": ideal_loop(200.0, 10.0, substeps=4, integrator="RK4"),
    "metrics": {"start": 0.0, "stop": 10.0, "step": 0.05, "transient": 5.0, "band": 0.02, "success_bound": 0.05},
    "controllers": {
        # F from ξ, t_s by (6.34) and pole placement, P from (6.9) with R = 0.1 I; Υ (6.36): ϱ = 215.04,
        # ψ = 10; κ = 15, k1 = 10, T̂̇ = 0.015|σ|, T̂(0) = 0; ε = 0.01 (not given, notes 6-9)
        "nonlinear": {"xi": 0.4, "ts": 3.5, "rho": 215.04, **_COMMON},
        "linear-1": {"xi": 0.4, "ts": 3.5, "rho": 0.0, **_COMMON},     # (6.37), the three linear surfaces
        "linear-2": {"xi": 0.5, "ts": 3.0, "rho": 0.0, **_COMMON},
        "linear-3": {"xi": 0.7, "ts": 2.5, "rho": 0.0, **_COMMON},
    },
}

plant = state_space_plant(pd.dynamics, pd.ProcessDelayParams, 3)


SCENARIOS = (
    Scenario("process-delay", "6.2.3.1", "process with delay (6.29)-(6.31), unit step under f_m = 0.5 sin(10t): "
             "adaptive SMC on the nonlinear surface vs three linear surfaces (Table 6.1)",
             DATA, plant, nonlinear_surface_controller(3), set_point_signals, ("x1", "x2", "x3"),
             NONLINEAR_SURFACE_VIEWS,
             measurements=STATE_MEASUREMENTS, family="process-delay", nominal_model=linear_model(3)),
)
