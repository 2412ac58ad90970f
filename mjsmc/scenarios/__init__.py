"""The registry of scenarios: one module per plant family, each a list of :class:`Scenario`.

Adding a plant is an MJCF in ``models/`` (or a state function), a plant module in
``mjsmc/plants/``, a scenario module here, and one line in :data:`MODULES`.
"""

from __future__ import annotations

from mjsmc.errors import ConfigError
from mjsmc.scenarios import (
    integrator_chains,
    pendulum,
    process_delay,
    sampled,
    ship_roll,
    trms,
    two_link,
    vtol,
    vtol_aircraft,
)
from mjsmc.scenarios.base import Scenario, Setup, Signals

MODULES = (two_link, trms, vtol, vtol_aircraft, integrator_chains, pendulum, process_delay, ship_roll, sampled)
"""The scenario modules, in the order ``mjsmc list`` shows them."""

SCENARIOS: dict[str, Scenario] = {s.name: s for m in MODULES for s in m.SCENARIOS}


def get_scenario(name: str) -> Scenario:
    """The scenario called ``name``; an unknown name is a ConfigError listing the known ones."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ConfigError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}") from None


__all__ = ["MODULES", "SCENARIOS", "Scenario", "Setup", "Signals", "get_scenario"]
