"""Section 5.4.2: the two-link manipulator (Table 5.2) in MuJoCo, ``models/two_link_arm.xml``.

Actual plant: Table 5.1 (``plant.m1 m2 l1 l2 J1 J2 g``) plus joint friction ``b1 b2`` the
nominal model does not know. The controllers' nominal model is M0, C0, G0 of (5.47) at
``nominal.*`` (the thesis's m̂1 = 0.4, m̂2 = 1.2 kg).
"""

from __future__ import annotations

import math

import numpy as np

from mjsmc.controllers.terminal import AdaptiveTSM, FengNTSM
from mjsmc.controllers.twisting import DefoortManipulator
from mjsmc.errors import ConfigError
from mjsmc.loop import LoopConfig
from mjsmc.plant import MujocoPlant
from mjsmc.plants import two_link
from mjsmc.measurement import MeasurementSpec
from mjsmc.scenarios.base import EXACT_DERIVATIVE, Scenario, Signals, ideal_loop, initial_states
from mjsmc.signals import ExpSumReference, SinusoidDisturbance

DATA = {
    # Table 5.1; b1, b2: joint friction, zero in the thesis, unmodelled by the nominal model
    "plant": {"m1": 0.5, "m2": 1.5, "l1": 1.0, "l2": 0.85, "J1": 5.0, "J2": 5.0, "g": 9.81, "b1": 0.0, "b2": 0.0},
    "nominal": {"m1": 0.4, "m2": 1.2, "l1": 1.0, "l2": 0.85, "J1": 5.0, "J2": 5.0, "g": 9.81},  # m̂1, m̂2
    "initial": {"q": [0.0, 2.5], "qdot": [0.0, 0.0]},
    "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
    # q_d1 = 1.25 - (7/5) e^-t + (7/20) e^-4t,  q_d2 = 1.25 + e^-t - (1/4) e^-4t
    "reference": {"offset": [1.25, 1.25], "coeffs": [[-1.4, 0.35], [1.0, -0.25]], "rates": [1.0, 4.0]},
    # τ_d1 = 2 sin t + 0.5 sin 200πt,  τ_d2 = cos 2t + 0.5 sin 200πt  [N·m]
    "disturbance": {"scale": 1.0, "amplitude": [[2.0, 0.5], [1.0, 0.5]],
                    "omega": [[1.0, 200 * math.pi], [2.0, 200 * math.pi]],
                    "phase": [[0.0, 0.0], [math.pi / 2, 0.0]]},
    # 200 Hz = the thesis's fixed step 0.005 s; RK4 at 20 substeps (0.25 ms) chosen by
    # scripts/physics_convergence.py (open-loop error < 1e-6 rad, metrics within 1e-3)
    "loop": ideal_loop(200.0, 10.0, substeps=20, integrator="RK4"),
    # success_bound: the sweeps' tracking bound on max |e| after the transient [rad], 0.01 rad = 0.57°
    "metrics": {"start": 0.0, "stop": 10.0, "step": 0.05, "transient": 2.0, "success_bound": 0.01},
    "controllers": {
        "atsm": {"c": 45.0, "beta": 0.023, "p": 5, "q": 3, "K": 60.0, "gamma": [1.74, 1.45, 3.30],
                 "B0": [1.0, 1.0, 1.0], "epsilon": 0.01, "tau0": "equivalent", "derivative": "exact"},
        "feng": {"beta": 0.1, "p": 5, "q": 3, "rho": [16.0, 0.0, 0.51]},
        "defoort": {"k1": 40.0, "k2": 17.0, "alpha1": 0.6, "alpha2": 0.75, "zeta": 15.0, "vartheta": 1.0},
    },
}

VIEWS = {"q vs q_d": ["q", "q_d"], "tracking error e": ["e"], "torque τ": ["u"],
         "s and σ": ["ctrl/s", "ctrl/sigma"], "adaptive gains B̂": ["ctrl/B_hat"]}

CONTROLLERS = {"atsm": AdaptiveTSM, "feng": FengNTSM, "defoort": DefoortManipulator}


def plant(members: list[dict], loop: LoopConfig) -> MujocoPlant:
    """One MuJoCo arm per member, Table 5.1 parameters from ``plant.*``; the disturbance τ_d
    compiled into each model as native forces (evaluated at every RK4 stage)."""
    tau_d = sinusoid_disturbance(members[0]["disturbance"])
    models = [two_link.build_model(two_link.TwoLinkParams(**m["plant"]).validate("plant"), loop.physics_dt,
                                   loop.integrator, tau_d) for m in members]
    return MujocoPlant(models, initial_states(members, "q", 2), initial_states(members, "qdot", 2), loop.substeps,
                       controls=2, native_disturbance=tau_d)


def nominal_model(nominal: dict) -> two_link.TwoLinkDynamics:
    """M0, C0, G0 of (5.47) at the nominal parameters; M0 must be invertible."""
    model = two_link.TwoLinkDynamics(two_link.TwoLinkParams(**nominal).validate("nominal"))
    det = np.linalg.det(model.M(np.zeros((1, 2))))[0]
    if not det > 1e-12:
        raise ConfigError(f"nominal inertia M0 is singular (det = {det:.3g})")
    return model


def controller(name: str, gains: dict, nominal: dict, loop: LoopConfig):
    """The ATSM (5.33)-(5.44), Feng's NTSM (5.45)-(5.46) or Defoort's controller on the nominal model."""
    return CONTROLLERS[name](nominal_model(nominal), loop.control_period, **gains)


def exp_sum_reference(r: dict) -> ExpSumReference:
    """The reference of scenario data ``{"offset", "coeffs", "rates"}``."""
    return ExpSumReference(tuple(r["offset"]), tuple(map(tuple, r["coeffs"])), tuple(r["rates"]))


def sinusoid_disturbance(dd: dict) -> SinusoidDisturbance | None:
    """The disturbance of scenario data ``{"scale", "amplitude", "omega", "phase"}``; None if scale is 0."""
    if dd["scale"] == 0:
        return None
    return SinusoidDisturbance(tuple(map(tuple, dd["amplitude"])), tuple(map(tuple, dd["omega"])),
                               tuple(map(tuple, dd["phase"])), float(dd["scale"]))


def signals(data: dict) -> Signals:
    return Signals(exp_sum_reference(data["reference"]), sinusoid_disturbance(data["disturbance"]))


FAMILY = "two-link"

MEASUREMENTS = MeasurementSpec(("q", "qdot"), ("qddot",))   # joint angles, rates [rad, rad/s]; q̈ [rad/s²]


SCENARIOS = (
    Scenario("two-link", "5.4.2", "two-link manipulator tracking q_d under τ_d, nominal masses 0.4/1.2 (Table 5.2)",
             DATA, plant, controller, signals, ("joint-1", "joint-2"), VIEWS,
             measurements=MEASUREMENTS, family=FAMILY, nominal_model=nominal_model),
)
