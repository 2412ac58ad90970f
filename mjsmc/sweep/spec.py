"""What a sweep runs: a scenario, controllers, fixed overrides, and grid or random axes.

A grid axis ``KEY=START:STOP:N`` gives N evenly spaced values from START to STOP inclusive
(``KEY=a,b,c`` lists them); the grid is the Cartesian product of its axes. A random axis
``KEY=DIST`` draws ``samples`` independent values, DIST one of ``uniform(lo,hi)``,
``normal(mean,std)``, ``loguniform(lo,hi)``; the draws come from one
``numpy.random.default_rng(seed)`` in axis order, so a specification gives the same points
every time. Every controller runs on the same points (paired comparison).

KEY is any ``--set`` key of the scenario. Each run is identified by a key hashed from the
scenario, the controller and its full override set: that is what makes a sweep resumable.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mjsmc.errors import ConfigError
from mjsmc.overrides import parse_value, split_assignment

DISTRIBUTIONS = ("uniform", "normal", "loguniform")
_DIST = re.compile(r"^\s*([a-z_]+)\s*\(\s*([^,()]+)\s*,\s*([^,()]+)\s*\)\s*$")


@dataclass(frozen=True)
class GridAxis:
    """One swept key and its values."""

    key: str
    values: tuple[Any, ...]


@dataclass(frozen=True)
class RandomAxis:
    """One key drawn from ``dist`` with parameters (a, b): (lo, hi) or (mean, std)."""

    key: str
    dist: str
    a: float
    b: float

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.dist == "uniform":
            return rng.uniform(self.a, self.b, n)
        if self.dist == "normal":
            return rng.normal(self.a, self.b, n)
        return np.exp(rng.uniform(math.log(self.a), math.log(self.b), n))


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its key, controller, swept values and full overrides."""

    key: str
    index: int
    controller: str
    point: dict[str, Any]
    overrides: dict[str, Any]


@dataclass(frozen=True)
class SweepSpec:
    """A sweep: ``scenario`` × ``controllers`` × (grid points or random samples).

    ``base`` holds the fixed ``--set`` overrides (and ``loop.duration``); ``grid`` and
    ``random`` the axes (one kind per sweep); ``samples`` and ``seed`` the random draws.
    """

    scenario: str
    controllers: tuple[str, ...]
    base: dict[str, Any] = field(default_factory=dict)
    grid: tuple[GridAxis, ...] = ()
    random: tuple[RandomAxis, ...] = ()
    samples: int = 0
    seed: int = 0

    def points(self) -> list[dict[str, Any]]:
        """The parameter points, in a fixed order."""
        if self.grid:
            keys = [a.key for a in self.grid]
            return [dict(zip(keys, combo)) for combo in itertools.product(*(a.values for a in self.grid))]
        rng = np.random.default_rng(self.seed)
        cols = {a.key: a.draw(rng, self.samples) for a in self.random}
        return [{k: float(v[i]) for k, v in cols.items()} for i in range(self.samples)]

    def runs(self) -> list[RunSpec]:
        """Every run, controllers outermost; each with its resumable key."""
        out = []
        for c in self.controllers:
            for i, p in enumerate(self.points()):
                ov = {**self.base, **p}
                out.append(RunSpec(run_key(self.scenario, c, ov), i, c, p, ov))
        return out

    def to_json(self) -> dict[str, Any]:
        return {"scenario": self.scenario, "controllers": list(self.controllers), "base": self.base,
                "grid": [{"key": a.key, "values": list(a.values)} for a in self.grid],
                "random": [{"key": a.key, "dist": a.dist, "a": a.a, "b": a.b} for a in self.random],
                "samples": self.samples, "seed": self.seed}

    @property
    def swept_keys(self) -> list[str]:
        return [a.key for a in self.grid] or [a.key for a in self.random]


def _canonical(value: Any) -> Any:
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    return value


def run_key(scenario: str, controller: str, overrides: dict[str, Any]) -> str:
    """A stable 20-hex-digit identity of a run (floats by their exact repr)."""
    text = json.dumps({"scenario": scenario, "controller": controller,
                       "overrides": {k: _canonical(v) for k, v in sorted(overrides.items())}},
                      sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _number(text: str, what: str) -> float | int:
    v = parse_value(text)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ConfigError(f"{what}: {text.strip()!r} is not a finite number")
    return v


def _split(item: str, flag: str) -> tuple[str, str]:
    return split_assignment(item, flag, "KEY=...")


def parse_grid(item: str) -> GridAxis:
    """``KEY=START:STOP:N`` (N >= 1 values, START..STOP inclusive) or ``KEY=a,b,c``."""
    key, rhs = _split(item, "--grid")
    if ":" in rhs:
        parts = rhs.split(":")
        if len(parts) != 3:
            raise ConfigError(f"malformed --grid {item!r}: expected KEY=START:STOP:N")
        lo, hi = _number(parts[0], f"--grid {key} start"), _number(parts[1], f"--grid {key} stop")
        n = parse_value(parts[2])
        if isinstance(n, bool) or not isinstance(n, int):
            raise ConfigError(f"--grid {key}: N must be an integer, got {parts[2].strip()!r}")
        if n < 1:
            raise ConfigError(f"--grid {key}: empty range (N = {n}); N must be >= 1")
        if n == 1 and lo != hi:
            raise ConfigError(f"--grid {key}: N = 1 needs START == STOP, got {lo}:{hi}")
        vals = np.linspace(lo, hi, n)
        if isinstance(lo, int) and isinstance(hi, int) and np.all(vals == np.round(vals)):
            values = tuple(int(v) for v in vals)
        else:
            values = tuple(float(v) for v in vals)
    else:
        if not rhs:
            raise ConfigError(f"--grid {key}: empty range (no values)")
        values = tuple(_number(p, f"--grid {key} value") for p in rhs.split(","))
    if len(set(values)) != len(values):
        raise ConfigError(f"--grid {key}: repeated values {list(values)}")
    return GridAxis(key, values)


def parse_random(item: str) -> RandomAxis:
    """``KEY=uniform(lo,hi)``, ``KEY=normal(mean,std)`` or ``KEY=loguniform(lo,hi)``."""
    key, rhs = _split(item, "--random")
    m = _DIST.match(rhs)
    if not m:
        raise ConfigError(f"malformed --random {item!r}: expected KEY=DIST(a,b), DIST one of {', '.join(DISTRIBUTIONS)}")
    dist = m.group(1)
    if dist not in DISTRIBUTIONS:
        raise ConfigError(f"--random {key}: unknown distribution {dist!r}; known: {', '.join(DISTRIBUTIONS)}")
    a, b = _number(m.group(2), f"--random {key}"), _number(m.group(3), f"--random {key}")
    if dist == "normal":
        if b < 0:
            raise ConfigError(f"--random {key}: normal std must be >= 0, got {b}")
    elif not a < b:
        raise ConfigError(f"--random {key}: {dist} needs lo < hi, got ({a}, {b})")
    if dist == "loguniform" and a <= 0:
        raise ConfigError(f"--random {key}: loguniform needs lo > 0, got {a}")
    return RandomAxis(key, dist, float(a), float(b))


def make_spec(scenario: str, controllers: list[str] | tuple[str, ...], *, base: dict[str, Any] | None = None,
              grid: list[str] | list[GridAxis] = (), random: list[str] | list[RandomAxis] = (),
              samples: int | None = None, seed: int = 0) -> SweepSpec:
    """Build and validate a :class:`SweepSpec` (axes as CLI strings or parsed); every key is
    checked against the scenario, so a bad specification fails before any run starts."""
    from mjsmc.scenarios import get_scenario

    scn = get_scenario(scenario)
    ctrls = tuple(scn.resolve_controller(c) for c in (controllers or [None]))
    if len(set(ctrls)) != len(ctrls):
        raise ConfigError(f"--controller repeats a name: {', '.join(ctrls)}")
    g = tuple(a if isinstance(a, GridAxis) else parse_grid(a) for a in grid)
    r = tuple(a if isinstance(a, RandomAxis) else parse_random(a) for a in random)
    if g and r:
        raise ConfigError("use --grid or --random, not both")
    if not g and not r:
        raise ConfigError("nothing to sweep: give --grid KEY=START:STOP:N or --random KEY=DIST")
    if r:
        if samples is None:
            raise ConfigError("--random needs --samples M")
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise ConfigError(f"--samples must be a positive integer, got {samples!r}")
    elif samples is not None:
        raise ConfigError("--samples applies to --random only")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"--seed must be a non-negative integer, got {seed!r}")
    keys = [a.key for a in g + r]
    for k in keys:
        if keys.count(k) > 1:
            raise ConfigError(f"key {k!r} is swept twice")
        if k.startswith("controller.") and len(ctrls) > 1:
            raise ConfigError(f"{k!r} sets a gain of one controller; sweep one controller at a time for it")
    spec = SweepSpec(scn.name, ctrls, dict(base or {}), g, r, int(samples or 0), int(seed))
    # validate exactly as a run does, before any run starts: the case is built (Scenario.setup,
    # every key and value checked) for the base and the first and last value of every axis, with
    # every controller
    probes = [{}] + [{a.key: v} for a in g for v in (a.values[0], a.values[-1])] + \
             [{p: v} for pt in spec.points()[:1] for p, v in pt.items()]
    for c in ctrls:
        for probe in probes:
            scn.setup(None, c, {**spec.base, **probe})
    return spec
