"""What a controller may read: a plant family's declared measurement spec, enforced by the loop.

A controller's ``reset`` and ``update`` receive the time, the reference (r, ṙ, r̈, … per
channel) and a :class:`Measurement`: a mapping holding exactly the signals the scenario
declares, each an array with a leading batch axis (N, k). Reading any other key (the actual
plant's acceleration without an exact-derivative sensor, its parameters, anything the plant
happens to compute) raises :class:`UndeclaredMeasurement`, one line naming the key and what is
available. The family declares the signals (:class:`MeasurementSpec`); the scenario's data says
whether an exact-derivative sensor is fitted (``sensors.exact_derivative``, the thesis's
assumption of an exact robust differentiator, Remark 5.4 / Assumption 6.1).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from mjsmc.errors import ConfigError


class UndeclaredMeasurement(ConfigError):
    """A controller read a signal its scenario does not declare. ``trace`` holds the run up to
    the tick where it happened (None before the first tick)."""

    def __init__(self, message: str, trace=None) -> None:
        super().__init__(message)
        self.trace = trace


@dataclass(frozen=True)
class MeasurementSpec:
    """The signals of a plant family a controller may read.

    signals: always measured, e.g. ("q", "qdot") for the arm [rad, rad/s], ("x",) for a
    state-space plant; exact_derivatives: measured only when the scenario fits an exact-derivative
    sensor, e.g. ("qddot",) [rad/s²] or ("xdot",)."""

    signals: tuple[str, ...]
    exact_derivatives: tuple[str, ...] = ()

    def keys(self, exact_derivative: bool) -> tuple[str, ...]:
        """The declared keys with or without the exact-derivative sensor."""
        return self.signals + (self.exact_derivatives if exact_derivative else ())


class Measurement(dict):
    """The measurement one tick hands a controller: only the declared keys."""

    __slots__ = ("_undeclared",)

    def __init__(self, values: Mapping[str, np.ndarray], keys: tuple[str, ...], undeclared: str) -> None:
        super().__init__((k, values[k]) for k in keys if k in values)
        self._undeclared = undeclared

    def __missing__(self, key: str):
        raise UndeclaredMeasurement(f"{self._undeclared}: the controller read {key!r}, which is not measured; "
                                    f"available: {', '.join(self) or 'nothing'}")
