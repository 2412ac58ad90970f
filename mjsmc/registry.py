"""Controllers registered from outside the package, per plant family.

``mjsmc.register_controller("two-link", "pd", PD, gains={"kp": 100.0, "kd": 20.0})`` offers the
controller ``pd`` on every scenario of the family, beside the thesis's: ``mjsmc.run("two-link",
"pd")``, ``--set controller.kp=...``, ``mjsmc compare``. The factory is called as
``factory(model, dt, **gains)`` with the family's *nominal* model (``Scenario.nominal_model``; for
the arm M0, C0, G0 of (5.47) at ``nominal.*``) and the control period dt [s], and returns a
:class:`mjsmc.controllers.base.Controller`. It never sees the actual plant.

A registration lives in this process: a sweep with ``--workers 1`` sees it; pool and Ray workers
do not (installed plug-ins, discovered in every process, are the way for those).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from mjsmc.errors import ConfigError

ControllerFactory = Callable[..., Any]
"""``factory(model, dt, **gains) -> Controller``."""


@dataclass(frozen=True)
class ControllerPlugin:
    """A registered controller: its family, name, factory and default gains."""

    family: str
    name: str
    factory: ControllerFactory
    gains: Mapping[str, Any] = field(default_factory=dict)


_CONTROLLERS: dict[tuple[str, str], ControllerPlugin] = {}


def _check_gain(name: str, key: str, value: Any) -> None:
    ok = isinstance(value, (str, bool)) or (isinstance(value, (int, float)) and math.isfinite(value))
    if isinstance(value, (list, tuple)):
        ok = all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
    if not ok:
        raise ConfigError(f"controller {name!r}: gain {key!r} must be a finite number, a list of them, a name or "
                          f"True/False, got {value!r}")


def register_controller(family: str, name: str, factory: ControllerFactory,
                        gains: Mapping[str, Any] | None = None) -> ControllerPlugin:
    """Offer ``factory`` as controller ``name`` on every scenario of plant ``family``.

    A name may not shadow a built-in controller of the family or an earlier registration."""
    from mjsmc.scenarios import SCENARIOS, families

    if family not in families():
        raise ConfigError(f"unknown plant family {family!r}; known: {', '.join(families())}")
    if not isinstance(name, str) or not name or "," in name or "." in name:
        raise ConfigError(f"a controller name must be a non-empty name without ',' or '.', got {name!r}")
    built_in = {c for s in SCENARIOS.values() if s.family == family for c in s.data["controllers"]}
    if name in built_in:
        raise ConfigError(f"controller {name!r} would shadow the built-in {name!r} of family {family!r}")
    if (family, name) in _CONTROLLERS:
        raise ConfigError(f"controller {name!r} is already registered for family {family!r}")
    if not callable(factory):
        raise ConfigError(f"controller {name!r}: the factory must be callable, got {factory!r}")
    gains = dict(gains or {})
    for key, value in gains.items():
        _check_gain(name, key, value)
    plugin = ControllerPlugin(family, name, factory, copy.deepcopy(gains))
    _CONTROLLERS[(family, name)] = plugin
    return plugin


def unregister_controller(family: str, name: str) -> None:
    """Remove a registration (tests, notebooks)."""
    _CONTROLLERS.pop((family, name), None)


def registered(family: str) -> dict[str, ControllerPlugin]:
    """The controllers registered for ``family``, by name, in registration order."""
    return {n: p for (f, n), p in _CONTROLLERS.items() if f == family}
