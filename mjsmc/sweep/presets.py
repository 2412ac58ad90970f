"""The thesis's parameter-mismatch experiments as ready-made sweeps (``mjsmc sweep --preset``).

* ``arm-masses``: the two-link arm (section 5.4.2) with the actual m1, m2 from 0.5x to 3x the
  controller's nominal 0.4 / 1.2 kg, for the ATSM, Feng's NTSM and Defoort's controller.
* ``vtol-scale``: the VTOL's 25 % change of section 4.5 (Fig. 4.20) widened to a sweep of the
  actual (4.140) scale 0.5x-2x and the counterweight position 0.125-0.15 m in 5 mm steps
  (nominal 0.14; beyond 0.152 m the counterweight side outweighs the fan and the horizontal
  cannot be held; the trim stays the nominal arm's), for the
  thesis's adaptive SMC and the first-order SMC on the same surface.
* ``trms-motors``: the TRMS step (Table 4.2) with the actual motor time constants T_mr, T_tr
  at 0.5x, 1x, 2x each and the thrust scale S_f (it multiplies both thrusts in (4.26)) at
  0.8x, 1x, 1.2x, adaptive SMC vs PID; the controllers keep the nominal model.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mjsmc.errors import ConfigError
from mjsmc.sweep.spec import GridAxis, SweepSpec, make_spec


def _grid(key: str, values) -> GridAxis:
    return GridAxis(key, tuple(round(float(v), 12) for v in values))


@dataclass(frozen=True)
class Preset:
    """A named sweep: scenario, controllers, axes and fixed overrides."""

    description: str
    scenario: str
    controllers: tuple[str, ...]
    grid: tuple[GridAxis, ...]
    base: dict = field(default_factory=dict)


_TRMS_T = (1.432, 0.3842)          # T_mr, T_tr of Table 4.1
_TRMS_S_F = 8.43318e-4

PRESETS: dict[str, Preset] = {
    "arm-masses": Preset(
        "two-link arm, actual m1 x m2 at 0.5x-3x the nominal 0.4 / 1.2 kg (6 x 6); atsm, feng, defoort",
        "two-link", ("atsm", "feng", "defoort"),
        (_grid("plant.m1", np.linspace(0.2, 1.2, 6)), _grid("plant.m2", np.linspace(0.6, 3.6, 6)))),
    "vtol-scale": Preset(
        "VTOL, actual (4.140) scale 0.5x-2x x counterweight l2 0.125-0.15 m (7 x 6); asmc, smc1",
        "vtol", ("asmc", "smc1"),
        (_grid("plant.scale_AB", np.linspace(0.5, 2.0, 7)), _grid("plant.l2", np.linspace(0.125, 0.15, 6)))),
    "trms-motors": Preset(
        "TRMS step, actual motor time constants T_mr, T_tr x0.5-2 and thrust scale S_f x0.8-1.2 (3 x 3 x 3); asmc, pid",
        "trms-step", ("asmc", "pid"),
        (_grid("plant.T_mr", _TRMS_T[0] * np.array([0.5, 1.0, 2.0])),
         _grid("plant.T_tr", _TRMS_T[1] * np.array([0.5, 1.0, 2.0])),
         _grid("plant.S_f", _TRMS_S_F * np.array([0.8, 1.0, 1.2])))),
}


def preset_spec(name: str, sets: list[str] | None = None, duration: float | None = None) -> SweepSpec:
    """The preset's :class:`SweepSpec`, with extra ``--set`` overrides and duration."""
    from mjsmc.overrides import parse_assignment

    pr = PRESETS.get(name)
    if pr is None:
        raise ConfigError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}")
    base = {**pr.base, **dict(parse_assignment(s) for s in (sets or []))}
    if duration is not None:
        base["loop.duration"] = duration
    return make_spec(pr.scenario, list(pr.controllers), base=base, grid=list(pr.grid))
