"""Section 6.3.4: discrete ISM and CNF-ISM on the SISO (6.77)-(6.78) and MIMO (6.90)-(6.91) plants.

The plants are continuous (RK4 between ticks, ``loop.substeps`` steps per period); the controller
runs at τ = the control period on the ZOH model (6.49) of its nominal (``nominal.A``, ``nominal.B``,
output ``nominal.C``).
Actual plant: f_m = ``plant.amplitude`` sin(``plant.omega`` t) (MIMO: [sin, cos]).
"""

from __future__ import annotations

import math

from mjsmc.controllers import discrete_ism
from mjsmc.loop import LoopConfig
from mjsmc.plants import sampled_examples as se
from mjsmc.scenarios.base import (
    EXACT_DERIVATIVE,
    STATE_MEASUREMENTS,
    Scenario,
    ideal_loop,
    linear_nominal,
    matrix,
    set_point_signals,
    state_space_plant,
)

_SISO = {"far_pole": 0.1, "R": 10.0, "psi": 9.0}
DISCRETE_SISO = {
    "plant": {"amplitude": 0.3, "omega": 2.0 * math.pi},     # f_m = 0.3 sin(2π t)
    "nominal": {"A": se.SISO_A.tolist(), "B": se.SISO_B.tolist(), "C": se.SISO_C.tolist()},
    "initial": {"x": [-1.0, 1.0, 1.0]},
    "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
    "reference": {"value": [0.0, 0.0, 0.0]},
    "disturbance": {"scale": 0.0},
    # τ = 0.01 s; the plant: RK4, 16 steps per period (eigenvalues 13.6 ± 9.7j, −12.3): closed loop
    # within 1e-9 of DOP853 (docs/chapter6-plants.md "Integration of the state-space plants")
    "loop": ideal_loop(100.0, 2.0, substeps=16, integrator="RK4"),
    "metrics": {"start": 0.0, "stop": 2.0, "step": 0.01, "transient": 1.0, "band": 0.02, "success_bound": 0.02},
    "controllers": {
        # CNF-ISM: ξ = 0.57, t_s = 0.42 -> poles 0.900 ± 0.125j and 0.1; Υ = −20.5 exp(−9 y²) (6.83);
        # R = 10 I (6.84); G = (ΓᵀΓ)⁻¹Γᵀ (6.86)
        # The thesis places the pair it prints, 0.9000 ± 0.1250i; exp(sτ) of ξ = 0.57, t_s = 0.42 is
        # 0.9006 ± 0.1244j, and K is sensitive to that 4th digit (1.5 %): the printed pair is used
        # where it is printed (notes 6-14); ism-2 and ism-3 have only ξ, t_s.
        "cnf-ism": {"dominant": [0.9, 0.125], "rho": 20.5, **_SISO},
        # the three discrete ISM controllers (6.57) of Table 6.4
        "ism-1": {"dominant": [0.9, 0.125], "rho": 0.0, **_SISO},
        "ism-2": {"xi": 0.60, "ts": 0.40, "rho": 0.0, **_SISO},
        "ism-3": {"xi": 0.65, "ts": 0.37, "rho": 0.0, **_SISO},
    },
}
# (6.93) printed with u_c = −K x (its entries make φ + ΓK unstable with the + sign of (6.62)):
# stored here as the K of u_c = K x, i.e. with the sign flipped (notes 6-15)
MIMO_K_PRINTED = [[769.1649, 42.8508, 126.9456], [129.9735, 312.7895, 108.7556]]     # (6.93)
MIMO_G_PRINTED = [[0.2621, -0.3108, -0.0385], [3.4268, 2.4432, 1.1787]]              # (6.95), from [7]
_MIMO = {"K": [[-v for v in row] for row in MIMO_K_PRINTED], "G": MIMO_G_PRINTED, "R": 0.1, "psi": 8.0}
DISCRETE_MIMO = {
    "plant": {"amplitude": 0.3, "omega": 4.0 * math.pi},     # f_m = 0.3 [sin 4πt, cos 4πt]
    "nominal": {"A": se.MIMO_A.tolist(), "B": se.MIMO_B.tolist(), "C": se.MIMO_C.tolist()},
    "initial": {"x": [1.0, 1.0, -1.0]},
    "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
    "reference": {"value": [0.0, 0.0, 0.0]},
    "disturbance": {"scale": 0.0},
    # τ = 0.001 s; the plant: RK4, one step per period: closed loop within 1e-9 of DOP853
    # (docs/chapter6-plants.md "Integration of the state-space plants")
    "loop": ideal_loop(1000.0, 1.5, substeps=1, integrator="RK4"),
    "metrics": {"start": 0.0, "stop": 1.5, "step": 0.001, "transient": 1.0, "band": 0.02, "success_bound": 0.02},
    "controllers": {
        "cnf-ism": {"rho": 57.3871, **_MIMO},    # Υ = −57.3871 exp(−8 y²) (6.92), R = 0.1 I (6.94)
        "abidi-ism": {"rho": 0.0, **_MIMO},      # Abidi et al. [7]: (6.57) with the same K, G
    },
}

VIEWS = {"state x": ["q"], "input u": ["u"], "σ(k)": ["ctrl/sigma"], "d̂(k)": ["ctrl/d_hat"],
         "Υ": ["ctrl/upsilon"], "u_c and u_eq": ["ctrl/u_c", "ctrl/u_eq"]}


siso_plant = state_space_plant(se.siso_dynamics, se.SISOParams, 3)
mimo_plant = state_space_plant(se.mimo_dynamics, se.MIMOParams, 3, nu=2)


def controller(name: str, gains: dict, nominal: dict, loop: LoopConfig):
    """The discrete ISM (6.57) or CNF-ISM (6.66), designed on the ZOH model of the nominal plant."""
    A, B = linear_nominal(nominal, 3, None)
    return discrete_ism.design(loop.control_period, A, B, matrix(nominal, "C", (1, 3), "nominal"), gains)


def nominal_model(nominal: dict):
    """The family's nominal model for a plug-in: (A, B, C) of the continuous plant; sample it with
    :func:`mjsmc.sampled_data.discretise`."""
    return (*linear_nominal(nominal, 3, None), matrix(nominal, "C", (1, 3), "nominal"))


FAMILY = "discrete-linear"



SCENARIOS = (
    Scenario("discrete-siso", "6.3.4.1", "SISO plant (6.77)-(6.78) from x(0) = [-1, 1, 1] under 0.3 sin(2πt), "
             "sampled at τ = 0.01 s: discrete CNF-ISM (6.66) vs three discrete ISM (6.57) (Table 6.4)",
             DISCRETE_SISO, siso_plant, controller, set_point_signals, ("x1", "x2", "x3"), VIEWS,
                 measurements=STATE_MEASUREMENTS, family=FAMILY, nominal_model=nominal_model),
    Scenario("discrete-mimo", "6.3.4.3", "MIMO plant (6.90)-(6.91) from x(0) = [1, 1, -1], sampled at "
             "τ = 0.001 s: discrete CNF-ISM (6.66) vs Abidi et al.'s discrete ISM (Table 6.5)",
             DISCRETE_MIMO, mimo_plant, controller, set_point_signals, ("x1", "x2", "x3"), VIEWS,
                 measurements=STATE_MEASUREMENTS, family=FAMILY, nominal_model=nominal_model),
)
