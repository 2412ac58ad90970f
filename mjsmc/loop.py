"""The sampled-data closed loop: a controller at a fixed rate driving a (batched) plant.

At tick k (t_k = k·h):
  1. measure the plant at t_k (q, q̇ and the true q̈ with the held command and the
     disturbance at t_k),
  2. pass the measurement through noise and quantisation,
  3. the controller returns u_k from the measurement and the reference at t_k,
  4. u_k goes through the delay and the saturation and is held on [t_k, t_k+1),
  5. the plant advances by its substeps, the disturbance re-evaluated at every substep.
Before tick 0 the controller's initial output (``reset``) is applied, so the first
measurement already sees the controller's initial torque τ(0).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from mjsmc.errors import ConfigError, ControllerError, DivergenceError
from mjsmc.measurement import Measurement, UndeclaredMeasurement
from mjsmc.nonideal import Delay, MeasurementNoise, Quantizer, Saturation
from mjsmc.trace import Trace, TraceBuffer

DIVERGENCE_BOUND = 1e8  # |state| or |u| above this is treated as divergence (MuJoCo resets at 1e10)


INTEGRATORS = ("Euler", "RK4", "implicit", "implicitfast")
"""MuJoCo's integrators by name (``loop.integrator``; any case)."""

STATE_SPACE_INTEGRATORS = ("RK4", "DOP853")     # = mjsmc.statespace's (the loop imports no plant; tested)
"""A state-space plant's integrators (``loop.integrator``; any case; None: RK4): fixed-step RK4
with ``substeps`` steps per period, or the adaptive reference DOP853 (``mjsmc.statespace``)."""


@dataclass(frozen=True)
class LoopConfig:
    """Timing and non-idealities of the loop: the one place they are parsed and checked.

    control_rate [Hz] (default 200 Hz = the thesis's fixed step 0.005 s): its period
    :attr:`control_period` [s] is the one source of the sampling period for the plant and the
    controller; duration [s]; substeps: physics steps per control period, so the physics step is
    :attr:`physics_dt` = control_period / substeps (MuJoCo's step, or a state-space plant's RK4
    step); integrator: MuJoCo's integrator name (:data:`INTEGRATORS`), or a state-space plant's
    (:data:`STATE_SPACE_INTEGRATORS`: RK4, or DOP853, which is adaptive and ignores substeps), or
    None (a state-space plant: RK4); each plant factory rejects a name not its own; noise_pos
    [rad] / noise_vel [rad/s] standard deviations and noise_seed; quantization [rad per count]
    (0: off); delay_ticks (0 or more); saturation [N·m] (None: off);
    record_member: which batch member a recorder shows; block: rows per streamed block;
    on_divergence: ``"raise"`` (stop the run with :class:`DivergenceError`) or ``"mask"`` (retire
    the diverged member: its rows become NaN from that tick, its time goes to
    ``trace.meta["diverged_at"]``, and the other members run on undisturbed).
    """

    control_rate: float = 200.0
    duration: float = 10.0
    noise_pos: float = 0.0
    noise_vel: float = 0.0
    noise_seed: int = 0
    quantization: float = 0.0
    delay_ticks: int = 0
    saturation: float | tuple[float, ...] | None = None
    record_member: int = 0
    block: int = 200
    on_divergence: str = "raise"
    substeps: int = 1
    integrator: str | None = None

    @classmethod
    def from_data(cls, loop: Mapping[str, Any]) -> LoopConfig:
        """A scenario's ``loop`` data, parsed and every value checked; a bad value raises
        :class:`ConfigError` naming it as ``loop.<key>``."""
        known = {"control_rate", "duration", "noise_pos", "noise_vel", "noise_seed", "quantization",
                 "delay_ticks", "saturation", "substeps", "integrator"}
        unknown = sorted(set(loop) - known)
        if unknown:
            raise ConfigError(f"unknown loop setting loop.{unknown[0]}; known: {', '.join(sorted(known))}")

        def number(key: str, integer: bool = False, default=None):
            v = loop.get(key, default)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or (integer and not float(v).is_integer()):
                kind = "an integer" if integer else "a finite number"
                raise ConfigError(f"loop.{key} must be {kind}, got {v!r}")
            return int(v) if integer else float(v)

        rate = loop.get("control_rate")
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not (rate > 0 and math.isfinite(rate)):
            raise ConfigError(f"loop.control_rate must be a positive number of Hz, got {rate!r}")
        sat = loop.get("saturation")
        if sat is not None:
            vals = np.asarray(sat, dtype=object).reshape(-1)
            if vals.size == 0 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                                         for x in vals):
                raise ConfigError(f"loop.saturation must be None or finite numbers, got {sat!r}")
            sat = tuple(float(x) for x in sat) if isinstance(sat, (list, tuple)) else float(sat)
        integrator = loop.get("integrator")
        if integrator is not None and (not isinstance(integrator, str) or integrator.lower() not in
                                       {i.lower() for i in INTEGRATORS + STATE_SPACE_INTEGRATORS}):
            raise ConfigError(f"loop.integrator must be one of {', '.join(INTEGRATORS)} (MuJoCo plants) or "
                              f"{', '.join(STATE_SPACE_INTEGRATORS)} (state-space plants), got {integrator!r}")
        cfg = cls(control_rate=float(rate), duration=number("duration"), noise_pos=number("noise_pos", default=0.0),
                  noise_vel=number("noise_vel", default=0.0), noise_seed=number("noise_seed", True, 0),
                  quantization=number("quantization", default=0.0), delay_ticks=number("delay_ticks", True, 0),
                  saturation=sat, substeps=number("substeps", True, 1), integrator=integrator)
        cfg.check()
        return cfg

    def check(self) -> None:
        """Raise :class:`ConfigError` naming the first setting that cannot run."""
        try:
            self.period_ns, self.n_ticks
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
        for key in ("noise_pos", "noise_vel", "quantization"):
            if getattr(self, key) < 0:
                raise ConfigError(f"loop.{key} must be >= 0, got {getattr(self, key)}")
        if self.delay_ticks < 0:
            raise ConfigError(f"loop.delay_ticks must be >= 0, got {self.delay_ticks}")
        if self.saturation is not None and np.any(np.asarray(self.saturation) <= 0):
            raise ConfigError(f"loop.saturation must be positive, got {self.saturation}")
        if self.substeps < 1:
            raise ConfigError(f"loop.substeps must be >= 1, got {self.substeps}")

    @property
    def period_ns(self) -> int:
        ok = self.control_rate > 0 and np.isfinite(self.control_rate)
        ns = 1e9 / self.control_rate if ok else 0.0
        if not (ok and ns >= 1 and abs(ns - round(ns)) < 1e-6):
            raise ValueError(f"control rate {self.control_rate} Hz does not give an integer-nanosecond period")
        return int(round(ns))

    @property
    def control_period(self) -> float:
        """h [s]: the sampling period of the controller and the zero-order hold of the plant."""
        return self.period_ns / 1e9

    @property
    def physics_dt(self) -> float:
        """The physics step [s] of a MuJoCo plant: control_period / substeps."""
        return self.control_period / self.substeps

    @property
    def n_ticks(self) -> int:
        n = self.duration * 1e9 / self.period_ns
        if not (self.duration > 0 and abs(n - round(n)) < 1e-6):
            raise ValueError(f"duration {self.duration} s is not a whole number of control periods")
        return int(round(n))


def _pos_vel_keys(plant) -> tuple[str, str]:
    return (plant.output_key, "qdot") if plant.output_key == "q" else (plant.output_key, "xdot")


def run_loop(setup, recorder=None) -> Trace:
    """Run a built case (a :class:`mjsmc.scenarios.Setup`: plant, controller, loop config and
    signals) and return its trace; see :func:`simulate`."""
    sig = setup.signals
    return simulate(setup.plant, setup.controller, sig.reference, setup.loop, sig.disturbance, recorder,
                    sig.input_disturbance, setup.measurements, setup.who)


def simulate(plant, controller, reference: Callable[[float], np.ndarray], cfg: LoopConfig,
             disturbance: Callable[[np.ndarray], np.ndarray] | None = None, recorder=None,
             input_disturbance: Callable[[float], np.ndarray] | None = None,
             measurements: tuple[str, ...] | None = None, who: str = "controller") -> Trace:
    """Run the closed loop for ``cfg.duration`` and return the trace (T = n_ticks + 1 rows).

    ``disturbance`` is a generalised force on the plant's joints, re-evaluated at every physics
    substep; ``input_disturbance`` (t -> (nu,)) is added to the applied command at each tick and
    held with it (an actuator-side disturbance: the trace's ``u`` is the controller's command, the
    plant receives ``u + d_u(t_k)``).

    ``measurements``: the keys the controller may read (a :class:`mjsmc.measurement.Measurement`
    of them is what ``reset`` / ``update`` receive; None: everything the plant measures). Reading
    another key raises :class:`UndeclaredMeasurement` naming ``who``, the key and the tick, with the
    trace up to that tick.

    On divergence a :class:`DivergenceError` is raised carrying the trace up to that tick; a
    recorder gets every finished block and is left for the caller to close.
    """
    period_ns, n_ticks = cfg.period_ns, cfg.n_ticks
    pos_key, vel_key = _pos_vel_keys(plant)
    noise = MeasurementNoise(cfg.noise_pos, cfg.noise_vel, cfg.noise_seed) if (cfg.noise_pos or cfg.noise_vel) else None
    quant = Quantizer(cfg.quantization) if cfg.quantization else None
    sat = Saturation(cfg.saturation) if cfg.saturation is not None else None
    buf = TraceBuffer(n_ticks + 1, period_ns)
    poses: list[tuple[np.ndarray, np.ndarray]] = []
    flushed = 0
    wall0 = time.perf_counter()

    def sense(t: float) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """(true state, what the controller measures)."""
        raw = plant.measure(t, disturbance)
        meas = noise(raw, pos_key, vel_key) if noise is not None else raw
        # a new mapping either way (the declared keys, or a copy), so quantisation never touches raw
        meas = Measurement(meas, measurements, who) if measurements is not None else dict(meas)
        if quant is not None and pos_key in meas:
            meas[pos_key] = quant(meas[pos_key])
        return raw, meas

    def flush(upto: int) -> None:
        nonlocal flushed
        if recorder is None or upto <= flushed:
            return
        ticks, cols = buf.block(flushed, upto)
        m = cfg.record_member
        xpos = np.stack([p[0] for p in poses[flushed:upto]]) if plant.model is not None else None
        xquat = np.stack([p[1] for p in poses[flushed:upto]]) if plant.model is not None else None
        recorder.log_block(ticks, {k: v[:, m] for k, v in cols.items()}, xpos, xquat)
        flushed = upto

    def fail(k: int, t: float, meas: dict, u: np.ndarray | None, reason: str, member: int | None = None) -> None:
        flush(buf.rows)
        bad = _first_bad_member(meas, u) if member is None else member
        state = {key: np.asarray(v[bad]) for key, v in meas.items()}
        if u is not None:
            state["u"] = np.asarray(u[bad])
        tr = buf.trace(controller.channel_names(), {"diverged_at": t, "wall_s": time.perf_counter() - wall0})
        raise DivergenceError(t, bad, state, reason, tr)

    if cfg.on_divergence not in ("raise", "mask"):
        raise ValueError(f"on_divergence must be 'raise' or 'mask', got {cfg.on_divergence!r}")
    masking = cfg.on_divergence == "mask"
    alive: np.ndarray | None = None                  # (N,) members still running (mask mode)
    diverged_at: np.ndarray | None = None
    reasons: dict[int, str] = {}

    def diverge(k: int, t: float, bad: np.ndarray, meas: dict, u: np.ndarray | None, reason: str) -> None:
        """Members ``bad`` (bool (N,)) diverged at t: raise, or retire them (mask mode)."""
        new = bad & alive
        if not new.any():
            return
        if not masking:
            fail(k, t, meas, u, reason, member=int(np.flatnonzero(new)[0]))
        idx = np.flatnonzero(new)
        alive[idx] = False
        diverged_at[idx] = t
        for i in idx:
            reasons[int(i)] = f"{reason} at t={t:.6g} s"
        plant.retire(idx)

    t0 = 0.0
    ref_at = getattr(reference, "at", None)           # the reference at every tick, as one array
    refs = ref_at(period_ns * np.arange(n_ticks + 1) / 1e9) if ref_at is not None else None
    if hasattr(plant, "draw"):                           # display-only work (drawn rotor spin) only when recording
        plant.draw = recorder is not None
    command_shape = (plant.n_batch, plant.nu)           # what reset and update must return
    raw, meas = sense(t0)
    try:
        u_prev = _checked_command(controller.reset(t0, meas, reference(t0) if refs is None else refs[0]),
                                  command_shape)
    except Exception as exc:
        raise _controller_fault(exc, who, "reset", "t=0 s", None) from None
    n_batch = u_prev.shape[0]
    alive = np.ones(n_batch, dtype=bool)
    diverged_at = np.full(n_batch, np.nan)
    def check_command(k: int, t: float, u: np.ndarray, raw: dict, where: str) -> None:
        """Members whose command is non-finite or unbounded diverge (never handed to the plant)."""
        bad = ~_bounded_rows(u)
        if bad.any():
            diverge(k, t, bad, raw, u, f"non-finite or unbounded control from {who}{where}")

    def check_tick(k: int, t: float, u: np.ndarray | None, raw: dict) -> None:
        """The tick's one divergence check, state and command together; only if it fails are the
        members and the reason (the state first) found."""
        if _all_bounded(raw, u):
            return
        diverge(k, t, ~_bounded_members(raw), raw, None, "non-finite or unbounded state")
        if u is not None:
            check_command(k, t, u, raw, f" at tick {k}")

    check_command(0, t0, u_prev, raw, "'s reset")
    if not alive.all():
        u_prev = np.where(alive[:, None], u_prev, 0.0)
    delay = Delay(cfg.delay_ticks, u_prev) if cfg.delay_ticks else None
    plant.apply(sat(u_prev) if sat is not None else u_prev)
    q_d = None if refs is None else np.broadcast_to(refs[:, None, 0], (refs.shape[0], *raw[pos_key].shape))
    for k in range(n_ticks + 1):
        t = period_ns * k / 1e9
        raw, meas = sense(t)
        ref = reference(t) if refs is None else refs[k]
        try:
            u_cmd = _checked_command(controller.update(t, meas, ref), command_shape)
        except Exception as exc:             # the run so far is kept with the error
            check_tick(k, t, None, raw)      # a diverged state is reported as such
            flush(buf.rows)
            tr = buf.trace(controller.channel_names(), {"wall_s": time.perf_counter() - wall0})
            raise _controller_fault(exc, who, "update", f"tick {k}, t={t:.6g} s", tr) from None
        check_tick(k, t, u_cmd, raw)
        u = delay(u_cmd) if delay is not None else u_cmd
        if sat is not None:
            u = sat(u)
        y = raw[pos_key]
        row = {"q": y, "q_d": np.broadcast_to(ref[0], y.shape) if q_d is None else q_d[k], "e": y - ref[0],
               "u": u, "u_cmd": u_cmd}
        if vel_key in raw:
            row["qdot"] = raw[vel_key]
        if "act" in raw:   # actuator states, e.g. the TRMS motor states x5, x6
            row["act"] = raw["act"]
        for name, v in controller.signals().items():
            row["ctrl/" + name] = v
        if not alive.all():                          # retired members: NaN rows, zero command
            row = {name: _masked(v, alive) for name, v in row.items()}
            u = np.where(alive.reshape(-1, *([1] * (u.ndim - 1))), u, 0.0)
        buf.write(k, row)
        if recorder is not None and plant.model is not None:
            poses.append(plant.body_poses(cfg.record_member))
        if recorder is not None and buf.rows - flushed >= cfg.block:
            flush(buf.rows)
        if k == n_ticks or not alive.any():
            break
        plant.apply(u if input_disturbance is None else u + input_disturbance(t))
        plant.advance(t, disturbance)
        bad = plant.unstable_members()
        if bad.size:   # e.g. MuJoCo reset the member: report the last state before the failing period
            unstable = np.zeros(n_batch, dtype=bool)
            unstable[bad] = True
            t_next = period_ns * (k + 1) / 1e9
            why = getattr(plant, "UNSTABLE", "the plant became unstable")
            diverge(k + 1, t_next, unstable, raw, u, f"{why} after t={t:.6g} s; state shown at that time")
    flush(buf.rows)
    meta = {"wall_s": time.perf_counter() - wall0}
    if masking:
        meta.update({"diverged_at": diverged_at, "diverged_reason": reasons})
        if buf.rows < n_ticks + 1:                   # every member retired: the rest stays NaN
            buf.rows = n_ticks + 1
    return buf.trace(controller.channel_names(), meta)


class _BadCommand(Exception):
    """A command that is not an (N, nu) array of numbers (turned into a ControllerError)."""


def _checked_command(u, shape: tuple[int, int]) -> np.ndarray:
    """The controller's command as an (N, nu) = ``shape`` float array (the array itself when it is one)."""
    if not (isinstance(u, np.ndarray) and u.dtype == float):
        try:
            u = np.asarray(u, dtype=float)
        except (TypeError, ValueError):
            raise _BadCommand("a non-numeric value") from None
    if u.shape != shape:
        raise _BadCommand(f"shape {u.shape}, expected (N, nu) = {shape}")
    return u


def _controller_fault(exc: Exception, who: str, phase: str, where: str, trace) -> Exception:
    """The one-line error for an exception out of a controller's ``phase`` at ``where``: an
    undeclared read or bad input as such, anything else a :class:`ControllerError`; each carries
    the trace so far."""
    if isinstance(exc, UndeclaredMeasurement):
        return UndeclaredMeasurement(f"{exc} ({where})", trace)
    if isinstance(exc, ConfigError):
        return exc
    if isinstance(exc, _BadCommand):
        return ControllerError(f"{who}: {phase} returned {exc} ({where})", trace)
    return ControllerError(f"{who}: {phase} raised {type(exc).__name__}: {exc} ({where})", trace)


def _masked(v: np.ndarray, alive: np.ndarray) -> np.ndarray:
    v = np.array(v, dtype=float)
    v[~alive] = np.nan
    return v


def _bounded_rows(v: np.ndarray) -> np.ndarray:
    """(N,) True where every entry of the member's row is finite and below DIVERGENCE_BOUND."""
    a = np.abs(np.asarray(v))
    return np.all((a < DIVERGENCE_BOUND).reshape(a.shape[0], -1), axis=1)


def _all_bounded(values: dict[str, np.ndarray], u: np.ndarray | None) -> bool:
    """Whether every entry of every value (and of ``u``) is finite and below DIVERGENCE_BOUND in
    magnitude: one reduction over all of them (NaN fails the comparison)."""
    arrays = [*values.values()] if u is None else [*values.values(), u]
    return bool(np.abs(np.concatenate(arrays, axis=None)).max(initial=0.0) < DIVERGENCE_BOUND)


def _bounded_members(values: dict[str, np.ndarray]) -> np.ndarray:
    """(N,) True where every value of the member is finite and below DIVERGENCE_BOUND."""
    ok = None
    for v in values.values():
        m = _bounded_rows(v)
        ok = m if ok is None else ok & m
    return ok


def _first_bad_member(meas: dict[str, np.ndarray], u: np.ndarray | None) -> int:
    arrays = list(meas.values()) + ([u] if u is not None else [])
    bad = np.zeros(arrays[0].shape[0], dtype=bool)
    for a in arrays:
        bad |= ~np.all(np.abs(a.reshape(a.shape[0], -1)) < DIVERGENCE_BOUND, axis=1)
    idx = np.flatnonzero(bad)
    return int(idx[0]) if idx.size else 0
