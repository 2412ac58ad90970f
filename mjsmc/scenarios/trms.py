"""Section 4.3: the twin rotor MIMO system in MuJoCo, ``models/trms.xml`` / ``models/trms_physical.xml``.

Actual plant: Table 4.1 (``plant.T_mr``, ``plant.T_tr``, ``plant.S_f``, …), the model variant and
whether the input range saturates. Nominal model: the linearisation (4.31)-(4.34) at the
``nominal.*`` Table 4.1 values, as printed (``nominal.linearization=printed``) or derived.
"""

from __future__ import annotations

import numpy as np

from mjsmc.controllers.multivariable import AdaptiveSMCLaw, FirstOrderSMCLaw, TwinRotorSMC
from mjsmc.controllers.pid import PID
from mjsmc.errors import ConfigError
from mjsmc.loop import LoopConfig
from mjsmc.plants import trms
from mjsmc.measurement import MeasurementSpec
from mjsmc.scenarios.base import EXACT_DERIVATIVE, Scenario, Signals, ideal_loop, initial_states, params_of
from mjsmc.signals import PeriodicReference, PulseInput

_TABLE_4_1 = {f: float(getattr(trms.ACTUAL, f)) for f in trms.TRMSParams.__dataclass_fields__ if not f.startswith("_")}


def data(kind: tuple[str, str], amplitude: list[float], disturbance: float = 0.0) -> dict:
    """A TRMS case: reference kinds and amplitudes (yaw, pitch), input-disturbance scale."""
    return {
        "plant": {**_TABLE_4_1, "variant": "trms", "saturation": True},
        # the controller's model: Table 4.1 (the same values), linearised (4.31)-(4.34) as printed
        "nominal": {"linearization": "printed", **_TABLE_4_1},
        "initial": {"x": [0.0, -0.5, 0.0, 0.0, 0.0, 0.0]},       # section 4.3.11
        "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
        "reference": {"kind": list(kind), "amplitude": amplitude, "frequency": 0.025,
                      "phase": [0.0, 0.0], "offset": [0.0, 0.0]},
        # (4.89): 0.2 on both inputs [V] for 20 <= t <= 25 s (entering with the commands)
        "disturbance": {"scale": disturbance, "value": [0.2, 0.2], "start": 20.0, "stop": 25.0},
        "loop": ideal_loop(100.0, 50.0, substeps=10, integrator="RK4"),
        # success_bound: tracking is lost when yaw or pitch is more than 0.5 rad (half the yaw step)
        # off its reference after the 10 s transient (our nominal pitch is still 0.14 rad off at 10 s)
        "metrics": {"start": 0.0, "stop": 50.0, "step": 0.05, "transient": 10.0, "band": 0.02, "success_bound": 0.5},
        "controllers": {
            # sections 4.3.10-4.3.11; c_v, c_3v as the certificate (4.88) requires (thesis-notes 4-2)
            "asmc": {"c_h": [11.0, 7.0, 7.0], "kappa_h": 2.0, "k1_h": 1.0, "rate_h": 0.1, "T0_h": 0.7,
                     "eps_h": 0.005, "c_v": [11.0, 7.0, 12.0], "c3_v": [7.0, 0.8], "kappa_v": 2.0,
                     "k1_v": 1.3, "rate_v": 0.8, "T0_v": 0.5, "eps_v": 0.005, "sdot": "exact",
                     "levant_gains": [7.5, 27.5]},
            # the chattering reference: the same surfaces and reaching gains, switching gain K = 2 V, the
            # smallest of 0.5, 1, 2, 5 V with which it tracks the step at least as well as the adaptive SMC
            # (error index 29.7 / 45.6 against 46.5 / 64.2 over 30 s), so smoothness is compared fairly
            "smc1": {"c_h": [11.0, 7.0, 7.0], "c_v": [11.0, 7.0, 12.0], "c3_v": [7.0, 0.8],
                     "k1_h": 1.0, "k1_v": 1.3, "K_h": 2.0, "K_v": 2.0},
            # gains by pole placement with mjsmc.controllers.pid.pid_by_pole_placement (tests/test_trms_control.py
            # recomputes them): yaw on the printed linearisation (4.31) with its motor lag, 4 poles at
            # -0.675 (their sum is fixed by the plant); pitch on the linearisation at the step's operating
            # point (pitch 0.2 rad, trim x6 = 0.642 V, where the thrust gain is 4.9x that at X = 0), poles
            # -0.2±0.1j, -0.192±1.5j (the fastest slowest-mode that keeps all three gains non-negative)
            "pid": {"kp": [0.4111, 0.04008], "ki": [0.06939, 0.1517], "kd": [0.8287, 1.507], "u0": [0.0, 0.0]},
        },
    }


VIEWS = {"yaw, pitch vs reference": ["q", "q_d"], "tracking error": ["e"], "voltages u_h, u_v": ["u"],
         "motor states x5, x6": ["act"],
         "sliding variables s, σ": ["ctrl/s", "ctrl/sigma"], "adaptive gains T̂": ["ctrl/T_hat"]}


def plant(members: list[dict], loop: LoopConfig):
    """One MuJoCo TRMS per member: Table 4.1 parameters, the variant's MJCF, saturation on or off."""
    params = params_of(trms.TRMSParams, members)
    variant, saturation = members[0]["plant"]["variant"], members[0]["plant"]["saturation"]
    if variant not in ("trms", "trms-physical"):
        raise ConfigError(f"unknown TRMS variant {variant!r}; known: trms, trms-physical")
    if not isinstance(saturation, bool):
        raise ConfigError(f"plant.saturation must be True or False, got {saturation!r}")
    return trms.make_plant(params, initial_states(members, "x", 6), loop.substeps, loop.physics_dt,
                           loop.integrator, variant, saturation)


def nominal_linearization(nominal: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A_h, b_h, A_v, b_v) of (4.31)-(4.34) at the nominal Table 4.1 values."""
    fields = {k: v for k, v in nominal.items() if k != "linearization"}
    params = trms.TRMSParams(**fields).validate("nominal")
    kind = nominal["linearization"]
    if kind not in ("printed", "derived"):
        raise ConfigError(f"nominal.linearization must be printed or derived, got {kind!r}")
    lin = (trms.printed_linearization if kind == "printed" else trms.linearization)(params)
    return lin["A_h"], lin["B_h"][:, 0], lin["A_v"], lin["B_v"][:, 0]


def controller(name: str, gains: dict, nominal: dict, loop: LoopConfig):
    """The adaptive SMC per subsystem (4.43)-(4.57), (4.67)-(4.77), its first-order reference, or a PID."""
    h, g = loop.control_period, gains
    Ah, Bh, Av, Bv = nominal_linearization(nominal)          # checked for every controller
    if name == "pid":
        return PID(h, kp=g["kp"], ki=g["ki"], kd=g["kd"], u0=g["u0"])
    if name == "asmc":
        laws = (AdaptiveSMCLaw(Ah, Bh, h, c=g["c_h"], kappa=g["kappa_h"], k1=g["k1_h"], rate=g["rate_h"],
                               T0=g["T0_h"], epsilon=g["eps_h"], sdot=g["sdot"], levant_gains=g["levant_gains"],
                               name="controller"),
                AdaptiveSMCLaw(Av, Bv, h, c=g["c_v"], c3=g["c3_v"], kappa=g["kappa_v"], k1=g["k1_v"], rate=g["rate_v"],
                               T0=g["T0_v"], epsilon=g["eps_v"], sdot=g["sdot"], levant_gains=g["levant_gains"],
                               name="controller"))
    else:
        laws = (FirstOrderSMCLaw(Ah, Bh, h, c=g["c_h"], k1=g["k1_h"], K=g["K_h"]),
                FirstOrderSMCLaw(Av, Bv, h, c=g["c_v"], c3=g["c3_v"], k1=g["k1_v"], K=g["K_v"]))
    return TwinRotorSMC(laws, h, name)


def signals(data: dict) -> Signals:
    r = data["reference"]
    for k in r["kind"]:
        if k not in ("step", "sine", "square"):
            raise ConfigError(f"reference.kind must be step, sine or square, got {k!r}")
    reference = PeriodicReference(tuple(r["kind"]), tuple(r["amplitude"]), float(r["frequency"]),
                                  tuple(r["phase"]), tuple(r["offset"]))
    dd = data["disturbance"]
    pulse = None if dd["scale"] == 0 else PulseInput(tuple(float(dd["scale"]) * np.asarray(dd["value"])),
                                                     float(dd["start"]), float(dd["stop"]))
    return Signals(reference, None, pulse)


def nominal_model(nominal: dict):
    """The family's nominal model for a plug-in: (A_h, b_h, A_v, b_v) of (4.31)-(4.34)."""
    return nominal_linearization(nominal)


FAMILY = "trms"

MEASUREMENTS = MeasurementSpec(("q", "qdot", "act"), ("qddot", "act_dot"))   # yaw, pitch, rates, motor states x5, x6


def _scenario(name: str, description: str, case: dict) -> Scenario:
    return Scenario(name, "4.3.11", description, case, plant, controller, signals, ("yaw", "pitch"), VIEWS,
                    measurements=MEASUREMENTS, family=FAMILY, nominal_model=nominal_model)


SCENARIOS = (
    _scenario("trms-step", "TRMS steps of 1 rad (yaw) and 0.2 rad (pitch) from x(0) = [0, -0.5, 0, 0, 0, 0] (Table 4.2)",
              data(("step", "step"), [1.0, 0.2])),
    _scenario("trms-sine", "TRMS sine references at 0.025 Hz, 0.5 rad yaw and 0.2 rad pitch",
              data(("sine", "sine"), [0.5, 0.2])),
    _scenario("trms-square", "TRMS square references at 0.025 Hz, 0.5 rad yaw and 0.2 rad pitch",
              data(("square", "square"), [0.5, 0.2])),
    _scenario("trms-disturbance", "TRMS steps with the input disturbance (4.89) of 0.2 V for 20-25 s",
              data(("step", "step"), [1.0, 0.2], 1.0)),
)
