"""Section 4.4: the linearised VTOL aircraft (4.90), (4.130), a state-space plant.

Actual plant: the scales ``plant.matched``, ``plant.mismatched`` of the perturbations ξ, p of
(4.130). Nominal model: ``nominal.A``, ``nominal.B`` of (4.90) and the surface matrix
``nominal.W_g`` (W_g B = 0). Every gain of section 4.4.4 is data.
"""

from __future__ import annotations

from mjsmc.controllers.adaptive_pi_surface import AdaptivePISurfaceSMC, WenChengSMC
from mjsmc.loop import LoopConfig
from mjsmc.plants import vtol_aircraft as va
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

DATA = {
    "plant": {"matched": 1.0, "mismatched": 1.0},            # scales of the perturbations ξ, p of (4.130)
    "nominal": {"A": va.A.tolist(), "B": va.B.tolist(), "W_g": va.WG.tolist()},
    "initial": {"x": [2.0, -2.0, 1.0, 1.0]},                 # section 4.4.4
    "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
    "reference": {"value": [0.0, 0.0, 0.0, 0.0]},
    "disturbance": {"scale": 0.0},
    # RK4, one step per 1 ms period: the proposed law's closed loop within 1e-9 of DOP853; Wen & Cheng's is
    # chaotic from 1.05 s on (docs/chapter6-plants.md "Integration of the state-space plants")
    "loop": ideal_loop(1000.0, 20.0, substeps=1, integrator="RK4"),
    # success_bound: every state within 0.1 after 10 s (the proposed controller's band, tests/test_vtol_aircraft.py)
    "metrics": {"start": 0.0, "stop": 20.0, "step": 0.05, "transient": 10.0, "success_bound": 0.1},
    "controllers": {
        # section 4.4.4 (docs/vtol-aircraft.md): θ = 0.1474, ρ = 0.1971, θ0 = 0.1271, θ1 = 0.1251, leakage
        # λ = 0.151, η = 2, τ = 1, κ = diag(1.25, 1.25), ℘ = 0.01, B̂0(0) = B̂1(0) = 1, eig(A + BK) =
        # −0.5, −0.7, −15, −25, u(0) = 0, ẋ from the plant's exact derivative
        "proposed": {"theta": 0.1474, "rho": 0.1971, "theta0": 0.1271, "theta1": 0.1251, "leak": 0.151,
                     "eta": 2.0, "tau": 1.0, "kappa": [1.25, 1.25], "wp": 0.01, "B0_init": 1.0, "B1_init": 1.0,
                     "poles": list(va.POLES), "K": None, "u_init": [0.0, 0.0], "xdot": "exact"},
        # Wen & Cheng [3] (4.127)-(4.129): θ = 0.3, θ0 = 0.21, θ1 = 0.27, η = 4, ρ = 1, B̂i(0) = 0
        "wen-cheng": {"theta": 0.3, "theta0": 0.21, "theta1": 0.27, "eta": 4.0, "rho": 1.0, "B0_init": 0.0,
                      "B1_init": 0.0, "adapt": "sigma"},
    },
}

VIEWS = {"state x": ["q"], "inputs u": ["u"], "adaptive gains": ["ctrl/B_hat", "ctrl/phi2_hat"]}


plant = state_space_plant(va.dynamics, va.VTOLParams, 4, nu=2)


def controller(name: str, gains: dict, nominal: dict, loop: LoopConfig):
    """The adaptive PI-surface SMC (4.108)-(4.126) or Wen & Cheng's (4.127)-(4.129)."""
    A, B = linear_nominal(nominal, 4, 2)
    model = {"A": A, "B": B, "Wg": matrix(nominal, "W_g", (2, 4), "nominal")}
    cls = AdaptivePISurfaceSMC if name == "proposed" else WenChengSMC
    return cls(loop.control_period, **gains, **model)


def nominal_model(nominal: dict):
    """The family's nominal model for a plug-in: (A, B, W_g) of (4.90) and the surface matrix."""
    return (*linear_nominal(nominal, 4, 2), matrix(nominal, "W_g", (2, 4), "nominal"))


FAMILY = "vtol-aircraft"



SCENARIOS = (
    Scenario("vtol-aircraft", "4.4", "linearised VTOL aircraft (4.130) from x(0) = [2, -2, 1, 1]: adaptive PI surface "
             "vs Wen & Cheng", DATA, plant, controller, set_point_signals, ("x1", "x2", "x3", "x4"), VIEWS,
                 measurements=STATE_MEASUREMENTS, family=FAMILY, nominal_model=nominal_model),
)
