"""What a scenario is, and the one way a case is built from it: :meth:`Scenario.setup`.

A scenario is data (a plain nested dict: ``plant``, ``nominal``, ``initial``, ``reference``,
``disturbance``, ``loop``, ``metrics``, ``controllers``) plus three factories, in dm_control's
shape (one MJCF or plant function, one short module, a registry):

- ``plant(members, loop)`` builds the *actual* plant; each member is ``{"plant": ..., "initial": ...,
  "disturbance": ...}`` and nothing else, so a plant never sees a controller's settings (a plant
  may compile the disturbance into its model as a native force, as the arm's does);
- ``controller(name, gains, nominal, loop)`` builds the controller from its gains and the
  *nominal* model only: its signature cannot receive ``plant.*``, which is what makes a mismatch
  experiment honest;
- ``signals(data)`` builds the reference and the disturbances from ``reference`` and
  ``disturbance``.

``--set`` keys address the data as the user types them: ``plant.m2``, ``nominal.m2``,
``controller.K`` (the gains of the controller being run), ``initial.q``, ``disturbance.scale``,
``loop.control_rate``. Every value is checked by :meth:`Scenario.setup` before anything runs.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mjsmc.errors import ConfigError
from mjsmc.loop import LoopConfig
from mjsmc.measurement import MeasurementSpec
from mjsmc.metrics import MetricSpec
from mjsmc.overrides import apply_overrides
from mjsmc.registry import registered

MEMBER_PREFIXES = ("plant.", "initial.")
"""The keys batch members may differ in: the actual plant and its initial state."""

SECTIONS = ("plant", "nominal", "initial", "sensors", "reference", "disturbance", "loop", "metrics", "controllers")

EXACT_DERIVATIVE = {"exact_derivative": True}
"""A scenario's ``sensors`` data when the controller may read the plant's exact derivatives (the
thesis's exact robust differentiator); ``--set sensors.exact_derivative=False`` removes them."""


@dataclass(frozen=True)
class Signals:
    """The case's exogenous signals.

    reference: t [s] -> (r, ṙ, r̈, …) per channel; disturbance: times (k,) -> generalised
    forces (k, nv) on the plant's joints, re-evaluated at every physics substep (None: none);
    input_disturbance: t -> (nu,) added to the applied command and held with it (None: none).
    """

    reference: Callable
    disturbance: Callable | None = None
    input_disturbance: Callable | None = None


@dataclass(frozen=True)
class Setup:
    """Everything one run (or one batch of runs) needs, built by :meth:`Scenario.setup`.

    ``data`` holds each member's resolved scenario data, with the running controller's gains
    under ``"controller"``."""

    scenario: str
    controller_name: str
    plant: Any
    controller: Any
    loop: LoopConfig
    metrics: MetricSpec
    signals: Signals
    channels: tuple[str, ...]
    views: Mapping[str, list[str]]
    data: tuple[dict, ...]
    measurements: tuple[str, ...] = ()
    who: str = "controller"

    def __post_init__(self) -> None:
        h = self.loop.control_period
        for who, period in (("plant", getattr(self.plant, "control_period", h)),
                            ("controller", getattr(self.controller, "control_period", h))):
            if not math.isclose(period, h, rel_tol=1e-12):
                raise ConfigError(f"the {who}'s control period {period!r} s differs from the loop's {h!r} s")

    @property
    def n_members(self) -> int:
        return len(self.data)


PlantFactory = Callable[[list[dict], LoopConfig], Any]
ControllerFactory = Callable[[str, dict, dict, LoopConfig], Any]
SignalsFactory = Callable[[dict], Signals]


@dataclass(frozen=True)
class Scenario:
    """A named thesis case: its data and the factories that build it.

    The controllers a scenario offers are the keys of ``data["controllers"]``; the first is the
    default (the thesis's proposed controller)."""

    name: str
    section: str
    description: str
    data: dict
    plant: PlantFactory
    controller: ControllerFactory
    signals: SignalsFactory
    channels: tuple[str, ...]
    views: Mapping[str, list[str]] = field(default_factory=dict)
    measurements: MeasurementSpec | None = None
    family: str = ""
    nominal_model: Callable[[dict], Any] | None = None

    def __post_init__(self) -> None:
        missing = [s for s in SECTIONS if s not in self.data]
        if missing or not self.data["controllers"]:
            raise ValueError(f"scenario {self.name!r}: data lacks {missing or ['controllers']}")
        if not isinstance(self.measurements, MeasurementSpec):
            raise ValueError(f"scenario {self.name!r}: no measurement spec declared")
        if not self.family or self.nominal_model is None:
            raise ValueError(f"scenario {self.name!r}: no plant family or nominal model declared")

    @property
    def controllers(self) -> tuple[str, ...]:
        """The thesis's controllers of this case, then those registered for its family."""
        return tuple(self.data["controllers"]) + tuple(registered(self.family))

    @property
    def default_controller(self) -> str:
        return self.controllers[0]

    def resolve_controller(self, controller: str | None) -> str:
        """The controller's name (the default for None); an unknown name is a ConfigError."""
        name = controller or self.default_controller
        if name not in self.controllers:
            raise ConfigError(f"unknown controller {name!r} for scenario {self.name!r}; "
                              f"known: {', '.join(self.controllers)} (a plug-in's controller needs its package "
                              "installed, or --plugin FILE)")
        return name

    def data_for(self, controller: str | None, overrides: Mapping[str, Any] | None = None) -> dict:
        """The data of one run: the running controller's gains under ``"controller"`` and the
        overrides applied by the dotted keys the user typed (errors name those keys)."""
        return self._data(self._gains(self.resolve_controller(controller)), overrides)

    def _gains(self, name: str) -> Mapping[str, Any]:
        if name in self.data["controllers"]:
            return self.data["controllers"][name]
        return registered(self.family)[name].gains

    def _data(self, gains: Mapping[str, Any], overrides: Mapping[str, Any] | None) -> dict:
        for key in overrides or {}:
            if key.split(".", 1)[0] == "controllers":
                raise ConfigError(f"unknown key {key!r}: set the running controller's gains as controller.<gain> "
                                  "(choose the controller with --controller)")
        base = {k: v for k, v in self.data.items() if k != "controllers"}
        base["controller"] = dict(gains)
        return apply_overrides(base, dict(overrides or {}))       # a deep copy

    def setup(self, members: Sequence[Mapping[str, Any]] | None = None, controller: Any = None,
              overrides: Mapping[str, Any] | None = None) -> Setup:
        """Build a case: N members (each its own ``plant.*`` / ``initial.*`` overrides, default one
        member with none) stepped together with one controller; ``overrides`` apply to all.

        ``controller``: a name (None: the default), or a user's controller given directly: a
        factory ``f(model, dt)`` called with the nominal model, or a ready controller object.

        Every value is checked here, before anything runs: unknown keys, bad shapes, loop
        settings, plant parameters, gains and the nominal model all raise :class:`ConfigError`."""
        if controller is None or isinstance(controller, str):
            name = self.resolve_controller(controller)
            if name in self.data["controllers"]:
                def make(d: dict, loop: LoopConfig):
                    return self.controller(name, copy.deepcopy(d["controller"]), copy.deepcopy(d["nominal"]), loop)
            else:
                factory = registered(self.family)[name].factory

                def make(d: dict, loop: LoopConfig):
                    return _call_factory(name, factory, self.nominal_model(copy.deepcopy(d["nominal"])),
                                         loop.control_period, copy.deepcopy(d["controller"]))
            return self._build(members, name, self._gains(name), overrides, make)
        given, name = controller, _label(controller)
        for key in overrides or {}:
            if key.split(".", 1)[0] == "controller":
                raise ConfigError(f"{key!r}: a controller given as an object or factory takes its gains in "
                                  "Python; register it (mjsmc.register_controller) to set them with controller.*")

        def make_given(d: dict, loop: LoopConfig):
            if _is_controller(given):
                return given
            return _call_factory(name, given, self.nominal_model(copy.deepcopy(d["nominal"])), loop.control_period, {})
        return self._build(members, name, {}, overrides, make_given)

    def _build(self, members, name: str, gains: Mapping[str, Any], overrides: Mapping[str, Any] | None,
               make: Callable[[dict, LoopConfig], Any]) -> Setup:
        """The case with controller ``name`` made by ``make(data of member 0, loop)``."""
        members = [dict(m) for m in (members if members else [{}])]
        for m in members:
            for key in m:
                if not key.startswith(MEMBER_PREFIXES):
                    raise ConfigError(f"batch members may differ only in plant.* and initial.*, got {key!r}")
        common = dict(overrides or {})
        datas = tuple(self._data(gains, {**common, **m}) for m in members)
        d0 = datas[0]
        loop = LoopConfig.from_data(d0["loop"])
        metrics = MetricSpec.from_data(d0["metrics"])
        plant = self.plant([{"plant": d["plant"], "initial": d["initial"], "disturbance": d["disturbance"]}
                            for d in datas], loop)
        ctrl = make(d0, loop)
        signals = self.signals({"reference": d0["reference"], "disturbance": d0["disturbance"]})
        exact = d0["sensors"]["exact_derivative"]
        if not isinstance(exact, bool):
            raise ConfigError(f"sensors.exact_derivative must be True or False, got {exact!r}")
        who = f"scenario {self.name!r}, controller {name!r}" + ("" if exact else " (sensors.exact_derivative is off)")
        return Setup(self.name, name, plant, ctrl, loop, metrics, signals, self.channels, dict(self.views), datas,
                     self.measurements.keys(exact), who)


def _label(given: Any) -> str:
    """A display name for a controller given as an object (its ``name``) or a factory (its ``__name__``)."""
    label = getattr(given, "name", None) if _is_controller(given) else getattr(given, "__name__", None)
    return label if isinstance(label, str) and label else type(given).__name__


def _is_controller(obj: Any) -> bool:
    """A controller object (not a class): it has ``reset`` and ``update``."""
    return not isinstance(obj, type) and callable(getattr(obj, "reset", None)) and callable(getattr(obj, "update", None))


def _call_factory(name: str, factory: Callable, model: Any, dt: float, gains: dict) -> Any:
    """``factory(model, dt, **gains)``, checked: a factory that raises or returns no controller is
    one line naming it."""
    try:
        ctrl = factory(model, dt, **gains)
    except ConfigError:
        raise
    except Exception as exc:              # a user's factory: any failure is one line naming it
        raise ConfigError(f"controller {name!r}: its factory raised {type(exc).__name__}: {exc}") from None
    if not _is_controller(ctrl):
        raise ConfigError(f"controller {name!r}: its factory returned {type(ctrl).__name__}, not a controller "
                          "(an object with reset and update)")
    return ctrl


# ------------------------------------------------------------------------------ data helpers

def ideal_loop(control_rate: float, duration: float, **physics) -> dict:
    """A scenario's ``loop`` data: rate [Hz], duration [s], physics settings (``substeps``, and
    ``integrator``: MuJoCo's, or a state-space plant's RK4 / DOP853), and every non-ideality off."""
    return {"control_rate": control_rate, **physics, "duration": duration, "noise_pos": 0.0, "noise_vel": 0.0,
            "noise_seed": 0, "quantization": 0.0, "delay_ticks": 0, "saturation": None}


def vector(data: Mapping, key: str, n: int, prefix: str) -> np.ndarray:
    """``data[key]`` as n finite numbers (a scalar is broadcast); else a ConfigError naming
    ``prefix.key``."""
    v = np.asarray(data[key], dtype=float).reshape(-1)
    if v.size == 1:
        v = np.repeat(v, n)
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise ConfigError(f"{prefix}.{key} must be {n} finite numbers, got {data[key]!r}")
    return v


def matrix(data: Mapping, key: str, shape: tuple[int, int] | None, prefix: str) -> np.ndarray:
    """``data[key]`` as a finite matrix (of ``shape``, if given); else a ConfigError naming it."""
    try:
        M = np.asarray(data[key], dtype=float)
    except (TypeError, ValueError):
        M = None
    if M is None or M.ndim != 2 or (shape is not None and M.shape != shape) or not np.all(np.isfinite(M)):
        want = f"a finite {shape[0]}x{shape[1]} matrix" if shape else "a finite matrix"
        raise ConfigError(f"{prefix}.{key} must be {want}, got {data[key]!r}")
    return M


def initial_states(members: list[dict], key: str, n: int) -> np.ndarray:
    """(N, n) initial states ``initial.<key>`` of the members."""
    return np.stack([vector(m["initial"], key, n, "initial") for m in members])


def params_of(cls, members: list[dict]) -> list:
    """Each member's ``plant`` data as a validated ``cls`` (the dataclass's public fields only)."""
    names = [f for f in cls.__dataclass_fields__ if not f.startswith("_")]
    return [cls(**{k: m["plant"][k] for k in names if k in m["plant"]}).validate("plant") for m in members]


def batched_params(cls, members: list[dict]):
    """One ``cls`` whose fields are (N,) arrays of the members' validated ``plant`` data (for
    batched state-space plants, whose ``f`` takes one parameter object)."""
    each = [cls(**m["plant"]).validate("plant") for m in members]
    return cls(**{f: np.array([getattr(p, f) for p in each]) for f in cls.__dataclass_fields__ if not f.startswith("_")})


def check_gains(name: str, gains: dict, known: Sequence[str]) -> None:
    """Every gain of the data is one the controller takes (a typo is a ConfigError, not ignored)."""
    extra = sorted(set(gains) - set(known))
    if extra:
        raise ConfigError(f"unknown gain controller.{extra[0]} of {name!r}; known: {', '.join(sorted(known))}")


def state_space_plant(f, params_cls, n: int, nu: int = 1) -> PlantFactory:
    """The plant factory of a batched state-space plant ẋ = f(t, x, u, params): ``initial.x``
    has n entries, ``plant.*`` are the fields of ``params_cls`` (one (N,) array each).

    ``loop.integrator``: ``"RK4"`` (None: RK4) with ``loop.substeps`` fixed steps per control
    period over the whole batch, or ``"DOP853"``, the adaptive per-member reference
    (:mod:`mjsmc.statespace`); any other name is a ConfigError naming ``loop.integrator``."""
    from mjsmc.statespace import StateSpacePlant, integrator_name

    def plant(members: list[dict], loop: LoopConfig):
        integrator = integrator_name(loop.integrator, "loop.integrator")
        return StateSpacePlant(f, initial_states(members, "x", n), nu, batched_params(params_cls, members),
                               loop.control_period, integrator=integrator, substeps=loop.substeps)

    plant.__doc__ = f"A batch of {f.__module__}.{f.__name__}, one {params_cls.__name__} per member."
    return plant


def linear_nominal(nominal: Mapping, n: int, m: int | None = 1) -> tuple[np.ndarray, np.ndarray]:
    """(A (n, n), B (n, m)) of a controller's linear nominal model ``nominal.A``, ``nominal.B``."""
    return matrix(nominal, "A", (n, n), "nominal"), matrix(nominal, "B", None if m is None else (n, m), "nominal")


def set_point_signals(data: dict) -> Signals:
    """A constant reference ``reference.value`` (a set-point per state) and no disturbance."""
    from mjsmc.signals import ConstantReference

    return Signals(ConstantReference(tuple(data["reference"]["value"])))


STATE_MEASUREMENTS = MeasurementSpec(("x",), ("xdot",))
"""A state-space plant's measurement spec: the state x, and ẋ with the exact-derivative sensor."""


def linear_model(n: int, m: int | None = 1) -> Callable[[dict], tuple[np.ndarray, np.ndarray]]:
    """The ``nominal_model`` of a family whose model is (A (n, n), B (n, m)) = ``nominal.A``, ``nominal.B``."""
    def nominal_model(nominal: dict) -> tuple[np.ndarray, np.ndarray]:
        """The family's nominal model for a plug-in: (A, B) of ``nominal.A``, ``nominal.B``."""
        return linear_nominal(nominal, n, m)

    return nominal_model


NONLINEAR_SURFACE_VIEWS = {"state x": ["q"], "input u": ["u"], "s and σ": ["ctrl/s", "ctrl/sigma"],
                           "Υ": ["ctrl/upsilon"], "adaptive gain T̂": ["ctrl/T_hat"]}


def nonlinear_surface_controller(n: int) -> ControllerFactory:
    """The controller factory of a regular-form plant of order n under the section 6.2 design:
    the adaptive SMC on the nonlinear (6.23) or linear (6.37) surface, on ``nominal.A``, ``nominal.B``."""
    from mjsmc.controllers import nonlinear_surface

    def controller(name: str, gains: dict, nominal: dict, loop: LoopConfig):
        return nonlinear_surface.design(loop.control_period, *linear_nominal(nominal, n), gains)

    return controller
