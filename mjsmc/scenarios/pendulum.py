"""Section 3.4.2: the inverted pendulum (3.27) on a MuJoCo cart, ``models/inverted_pendulum.xml``.

Actual plant: Table 3.1 (``plant.g m_c m l``) and the scale of the injected Δ = 7 sin(10 x1) + cos x2
(``plant.delta_scale``). Nominal model: (3.27) without Δ at ``nominal.*``.
"""

from __future__ import annotations

import functools

from mjsmc.controllers.integral import AdaptiveIntegralSMC, IntegralSMC, PendulumModel
from mjsmc.loop import LoopConfig
from mjsmc.plants import inverted_pendulum as ip
from mjsmc.measurement import MeasurementSpec
from mjsmc.scenarios.base import EXACT_DERIVATIVE, Scenario, Signals, ideal_loop, initial_states, params_of
from mjsmc.signals import PeriodicReference

DATA = {
    "plant": {"g": 9.8, "m_c": 1.0, "m": 0.1, "l": 0.5, "delta_scale": 1.0},   # Table 3.1; Δ of (3.27)
    "nominal": {"g": 9.8, "m_c": 1.0, "m": 0.1, "l": 0.5},                     # the controller's (3.27), no Δ
    "initial": {"x": [0.0, 0.0]},                                               # not printed (notes 3-8)
    "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
    "reference": {"amplitude": 1.0, "frequency": 0.25},                         # sin(0.5 π t): 0.25 Hz
    "disturbance": {"scale": 0.0},
    # 200 Hz = the thesis's 0.005 s step; physics RK4 at 0.1 ms (50 substeps)
    "loop": ideal_loop(200.0, 10.0, substeps=50, integrator="RK4"),
    # success_bound: tracking within 0.05 rad after 2 s
    "metrics": {"start": 0.0, "stop": 10.0, "step": 0.05, "transient": 2.0, "success_bound": 0.05},
    "controllers": {
        # n = 2, k1 = 3, k2 = 2.5, exponents (3/5, 3/4) (printed 3/4, 3/5 violate Theorem 3.1: notes 3-5),
        # κ = 30, T̂̇ = 5.5|σ|, T̂(0) = 0; ε = 0.01 (not given, notes 3-7)
        "adaptive-ism": {"k": [3.0, 2.5], "alpha": [0.6, 0.75], "kappa": 30.0, "nu": 5.5, "T0": 0.0, "epsilon": 0.01},
        # Defoort's ISM (3.13) with the stated G = 10 > |Δ| <= 8
        "defoort-ism": {"k": [3.0, 2.5], "alpha": [0.6, 0.75], "G": 10.0},
    },
}

VIEWS = {"pole angle vs x_d": ["q", "q_d"], "tracking error": ["e"], "cart force u": ["u"],
         "s and σ": ["ctrl/s", "ctrl/sigma"], "adaptive gain T̂": ["ctrl/T_hat"]}


def plant(members: list[dict], loop: LoopConfig):
    """One MuJoCo cart-pole per member with Δ injected as a generalised force."""
    return ip.make_plant(params_of(ip.PendulumParams, members), initial_states(members, "x", 2), loop.substeps,
                         loop.physics_dt, loop.integrator)


def controller(name: str, gains: dict, nominal: dict, loop: LoopConfig):
    """The adaptive integral SMC (3.22) or Defoort's ISM (3.13) on the nominal (3.27) without Δ."""
    params = ip.PendulumParams(**nominal, delta_scale=0.0).validate("nominal")
    model = PendulumModel(2, drift_and_gain=functools.partial(ip.drift_and_gain, p=params))
    return (AdaptiveIntegralSMC if name == "adaptive-ism" else IntegralSMC)(loop.control_period, model, **gains)


def signals(data: dict) -> Signals:
    r = data["reference"]
    return Signals(PeriodicReference(("sine",), (float(r["amplitude"]),), float(r["frequency"]), (0.0,), (0.0,)))


def nominal_model(nominal: dict):
    """The family's nominal model for a plug-in: x -> (f(x), g(x)) of (3.27) without Δ, ẍ1 = f + g u."""
    return functools.partial(ip.drift_and_gain, p=ip.PendulumParams(**nominal, delta_scale=0.0).validate("nominal"))


FAMILY = "pendulum"

MEASUREMENTS = MeasurementSpec(("q", "qdot"), ("qddot",))   # pole angle, rate; its acceleration


SCENARIOS = (
    Scenario("pendulum", "3.4.2", "inverted pendulum (3.27) on a MuJoCo cart tracking x_d = sin(0.5πt) under "
             "Δ = 7 sin(10 x1) + cos x2: adaptive integral SMC (3.22) vs Defoort's ISM (3.13)",
             DATA, plant, controller, signals, ("pole",), VIEWS,
             measurements=MEASUREMENTS, family=FAMILY, nominal_model=nominal_model),
)
