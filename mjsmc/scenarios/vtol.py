"""Section 4.5: the 1-DOF VTOL arm (QNET) in MuJoCo, ``models/vtol.xml`` / ``models/vtol_physical.xml``.

Actual plant: Table 4.5 plus ``l2`` (the counterweight), ``scale_AB`` (the (4.140) model scaled, for
the mismatch of Fig. 4.20), the matched f_m (4.141) and the model variant. Nominal model: the
controller's (A, B), ``nominal.A``, ``nominal.B``: (4.140) as printed for "vtol", the reduced
physical model k_t/(j R_m) for "vtol-physical" (docs/vtol-model.md). The nominal model is the
scenario's data, not derived from ``plant.variant``: a controller never sees the actual plant.
"""

from __future__ import annotations

from mjsmc.controllers.multivariable import AdaptiveSMCLaw, FirstOrderSMCLaw, ObserverBasedSMC
from mjsmc.controllers.observers import LinearESO
from mjsmc.errors import ConfigError
from mjsmc.loop import LoopConfig
from mjsmc.plants import vtol
from mjsmc.measurement import MeasurementSpec
from mjsmc.scenarios.base import (
    EXACT_DERIVATIVE,
    Scenario,
    ideal_loop,
    initial_states,
    linear_model,
    linear_nominal,
    params_of,
    set_point_signals,
)

_TABLE_4_5 = {f: float(getattr(vtol.ACTUAL, f)) for f in vtol.VTOLParams.__dataclass_fields__ if not f.startswith("_")}


def _model(A, B) -> dict:
    return {"A": A.tolist(), "B": B.tolist()}


NOMINAL_PRINTED = _model(*vtol.thesis_model())                       # (4.140) as printed
NOMINAL_PHYSICAL = _model(*vtol.reduced_physical_model(vtol.ACTUAL))  # k_t/(j R_m), Table 4.5


def data(variant: str = "vtol", scale: float = 1.0) -> dict:
    """A VTOL case: the plant variant and the scale of the actual (4.140) model."""
    return {
        "plant": {**_TABLE_4_5, "variant": variant, "scale_AB": scale, "fm_amplitude": 0.25, "fm_omega": 0.1},  # (4.141)
        "nominal": dict(NOMINAL_PRINTED if variant == "vtol" else NOMINAL_PHYSICAL),
        "initial": {"x": [-0.45, 0.0]},                        # section 4.5.2
        "sensors": dict(EXACT_DERIVATIVE),    # the thesis's exact differentiator (Remark 5.4)
        "reference": {"value": [0.0]},                         # x_d = 0: the horizontal
        "disturbance": {"scale": 0.0},
        # 1 kHz control, 10 RK4 substeps of 0.1 ms (the thesis's RK4 step); 30 s because on σ = 0
        # the design's κ = 0.25 gives s a 4 s time constant
        "loop": ideal_loop(1000.0, 30.0, substeps=10, integrator="RK4"),
        # every tick (a 0.05 s grid would hide a first-order SMC's chattering from TV); band_abs:
        # ε/(κ c1) = 0.05/(0.25·5) = 0.04 rad, the residual |e| the dead zone of (4.22) permits
        # (|σ| < ε keeps |s| < ε/κ through ṡ + κs = σ, and s = c1 e + ė keeps |e| < |s|max/c1)
        # success_bound: the band itself, max |e| after 20 s within 0.04 rad
        "metrics": {"start": 0.0, "stop": 30.0, "step": 0.001, "transient": 20.0, "band_abs": 0.04,
                    "success_bound": 0.04},
        "controllers": {
            # (4.22) with c = [5 1], κ = 0.25, k1 = 5, γ = 2 (T̂̇ = 0.5|σ|, T̂(0) = 0), dead zone 0.05;
            # ṡ from Levant (4.138) λ1 = 100, λ2 = 200; LESO ω0 = 6.5 (L of (4.142))
            # the Levant differentiator is integrated at 0.1 ms (10 Euler steps per tick), the thesis's RK4
            # step: at 1 ms its λ2 h = 0.2 chatter on ṡ stalls the loop (docs/thesis-notes.md 4-14)
            "asmc": {"c": [5.0, 1.0], "kappa": 0.25, "k1": 5.0, "rate": 0.5, "T0": 0.0, "eps": 0.05,
                     "sdot": "levant", "levant_gains": [100.0, 200.0], "levant_substeps": 10, "omega0": 6.5},
            # the first-order SMC on the same surface and observer, the chattering reference: K = 1 [1/s²]
            # exceeds the matched f_m's bound on ṡ, c2 b |0.25 sin(0.1 x1)| = 0.65 for |x1| ≤ 0.45, b = 57.78
            "smc1": {"c": [5.0, 1.0], "k1": 5.0, "K": 1.0, "omega0": 6.5},
        },
    }


VIEWS = {"pitch vs reference": ["q", "q_d"], "velocity: estimated vs true": ["ctrl/x_hat", "qdot"],
         "disturbance estimate": ["ctrl/f_hat"], "voltage u": ["u"], "s and σ": ["ctrl/s", "ctrl/sigma"],
         "adaptive gain T̂": ["ctrl/T_hat"]}


def plant(members: list[dict], loop: LoopConfig):
    """One MuJoCo VTOL arm per member: Table 4.5 values, the variant's MJCF."""
    variant = members[0]["plant"]["variant"]
    if variant not in vtol.VARIANTS:
        raise ConfigError(f"unknown VTOL variant {variant!r}; known: {', '.join(vtol.VARIANTS)}")
    return vtol.make_plant(params_of(vtol.VTOLParams, members), initial_states(members, "x", 2), loop.substeps,
                           loop.physics_dt, loop.integrator, variant)


def controller(name: str, gains: dict, nominal: dict, loop: LoopConfig):
    """LESO (4.134)-(4.137) + the adaptive SMC (4.22) with Levant's ṡ (4.138), or a first-order SMC."""
    h, g = loop.control_period, gains
    A, B = linear_nominal(nominal, 2)
    if name == "asmc":
        law = AdaptiveSMCLaw(A, B[:, 0], h, c=g["c"], kappa=g["kappa"], k1=g["k1"], rate=g["rate"], T0=g["T0"],
                             epsilon=g["eps"], sdot=g["sdot"], levant_gains=g["levant_gains"],
                             levant_substeps=g["levant_substeps"], name="controller")
    else:
        law = FirstOrderSMCLaw(A, B[:, 0], h, c=g["c"], k1=g["k1"], K=g["K"])
    observer = LinearESO(2, g["omega0"], float(B[1, 0]), h)
    return ObserverBasedSMC(law, observer, h, name=name)


nominal_model = linear_model(2)          # for a plug-in: (A, B) of the arm, x = [θ, θ̇], u [V]


FAMILY = "vtol"

MEASUREMENTS = MeasurementSpec(("q",), ("qdot", "qddot"))   # the encoder angle [rad]; rate and acceleration


SCENARIOS = (
    Scenario("vtol", "4.5", "1-DOF VTOL arm as (4.140) with f_m (4.141), LESO + Levant + adaptive SMC (4.22), "
             "x(0) = [-0.45, 0]", data("vtol"), plant, controller, set_point_signals, ("pitch",), VIEWS,
                 measurements=MEASUREMENTS, family=FAMILY, nominal_model=nominal_model),
    Scenario("vtol-mismatch", "4.5", "the VTOL with the plant's A and B 25 % larger than the controller's (Fig. 4.20)",
             data("vtol", 1.25), plant, controller, set_point_signals, ("pitch",), VIEWS,
             measurements=MEASUREMENTS, family=FAMILY, nominal_model=nominal_model),
    Scenario("vtol-physical", "4.5", "the VTOL from Table 4.5's physical parameters with the motor's electrical lag; "
             "nominal model k_t/(j R_m) (docs/vtol-model.md)", data("vtol-physical"), plant, controller, set_point_signals,
             ("pitch",), VIEWS, measurements=MEASUREMENTS, family=FAMILY, nominal_model=nominal_model),
)
