"""Performance metrics exactly as the thesis defines them.

Every metric takes arrays with a leading *time* axis and optional trailing
channel axes -- shape ``(T,)``, ``(T, k)`` or ``(T, N, k)`` -- and reduces the
time axis only: a ``(T,)`` input gives a scalar (``numpy.float64``), a
``(T, *C)`` input gives an array of shape ``C`` (one value per channel / batch
member).  All sums are over *sampling instants*; no metric is multiplied by the
sample time.

Definitions (``x_k`` is the k-th retained sample, k = 1..n)
------------------------------------------------------------
``iae(e)``            -- IAE, section 5.4.2 ("Output Performance", Table 5.2)::

                            IAE = sum_{k=1}^{n} |q(k) - q_d(k)|

                         The thesis calls it the "integrated absolute error" but
                         defines it as a plain SUM over the n sampling instants;
                         it is *not* multiplied by the sample time (it is the
                         integral of |e| divided by tau, approximately).
``tv(u)``             -- total variation, eq. (5.48) (section 5.4.2), repeated as
                         eq. (6.42) (section 6.2.4), after ref. [101]::

                            TV = sum_{i=1}^{n-1} |u_{i+1} - u_i|

                         The thesis prints the upper limit as n for a sequence
                         u_1..u_n, which would need the non-existent u_{n+1}; it
                         is an off-by-one and the n-1 successive differences of
                         the retained sequence are summed.
``energy(u)``         -- "energy of the input ... by using the 2-norm method"
                         (section 5.4.2, Table 5.2 "2-norm of input"; section
                         6.2.4, Table 6.2 "Control Energy"; section 6.3.4,
                         "energy norm of the input")::

                            energy = ||u||_2 = sqrt( sum_{k=1}^{n} u_k^2 )

                         i.e. the 2-norm, not its square and not scaled by the
                         sample time.  It is computed per channel; the single
                         "energy norm" quoted for a two-input system in section
                         6.3.4.3 is the 2-norm over all channels together, which
                         is ``numpy.linalg.norm(energy(u))``.
``error_index(e)``    -- section 4.3.11 (Table 4.3, after refs. [84], [8])::

                            error index = sum_{k=1}^{n} |x(k) - x_d(k)|

                         (same formula as the IAE; the thesis uses both names.)
``control_index(u)``  -- section 4.3.11 (Table 4.4)::

                            control index = sum_{k=1}^{n} |u(k)|

Step-response (transient) metrics, used by Table 4.2 (section 4.3.11) and
Tables 6.1, 6.3, 6.4, 6.5 (sections 6.2.3.2, 6.2.5, 6.3.4.2, 6.3.4.3).  The
thesis uses them without defining them; the conventions below are the standard
ones (they coincide with MATLAB ``stepinfo`` defaults).  With ``y0`` the initial
value and ``y_ref`` the final reference, the step is ``D = y_ref - y0`` (``D``
may be negative) and ``s(t) = (y(t) - y0) / D`` is the normalised response
(0 at the start, 1 at the reference), so negative steps are handled exactly like
positive ones.  Times are read at the sampling instants (no interpolation; the
thesis' tables are on its 0.05 s grid) and measured from ``t[0]``, which is
taken as the step instant.

``overshoot_pct``     -- peak overshoot in % of the step size:
                         ``100 * max(0, max_t s(t) - 1)``; 0 for a response that
                         never passes the reference.
``rise_time``         -- 10 %-90 % rise time: ``t_hi - t_lo`` where ``t_lo``
                         (``t_hi``) is the first sampling instant with
                         ``s >= lo`` (``s >= hi``); ``lo = 0.1``, ``hi = 0.9`` by
                         default.  ``nan`` if the response never reaches ``hi``.
``settling_time``     -- the first sampling instant after which
                         ``|y - y_ref| <= band * |D|`` holds for every remaining
                         sample; ``band = 0.02`` (2 % of the step size) by
                         default.  ``nan`` if the last sample is outside the
                         band (never settles within the trace).
``peak_time``         -- the first sampling instant at which ``s`` attains its
                         maximum.  ``nan`` when there is no overshoot (the
                         maximum would then just be wherever the trace happens to
                         end), unless ``require_overshoot=False``.

Sampling-grid convention
------------------------
The thesis evaluates the indices on a fixed sampling grid, not on the
simulator's time step: 0..50 s every 0.05 s for Tables 4.3/4.4 (section 4.3.11),
0..10 s every 0.05 s for Table 5.2 (section 5.4.2; 201 samples), 0..5 s every
0.01 s for Table 6.2 (section 6.2.4), 0..20 s every 0.01 s for Table 6.3
(section 6.2.5).  ``sample_grid(t, start, stop, step)`` returns the indices of
the grid points ``start, start + step, ..., stop`` (both ends included) in a
uniformly sampled trace ``t`` whose spacing divides ``step``;
``tracking_summary`` applies a grid (default ``(0.0, 10.0, 0.05)``, the Table 5.2
grid) before computing the indices.

Bad input (non-finite values, mismatched lengths, a zero step, a grid that does
not fit the trace) raises :class:`mjsmc.errors.ConfigError`, a ``ValueError``;
``nan`` is only ever returned where documented as "undefined".

Equations (one per line; the other indices are defined in the text, not numbered)
---------------------------------------------------------------------------------
(5.48)  TV = Σ |u_{i+1} − u_i|: :func:`tv`
(6.42)  TV = Σ |u_{i+1} − u_i| (repeated in section 6.2.4): :func:`tv`
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mjsmc.errors import ConfigError

__all__ = [
    "sample_grid",
    "iae",
    "tv",
    "energy",
    "error_index",
    "control_index",
    "overshoot_pct",
    "rise_time",
    "settling_time",
    "peak_time",
    "max_abs_error_after",
    "tracking_summary",
]

_REL_TOL = 1e-9  # grid-point matching tolerance (relative)
_UNIFORM_RTOL = 1e-6  # allowed relative jitter of the trace spacing


# --------------------------------------------------------------------------- input checks


def _real_array(x, name: str, shown: str) -> np.ndarray:
    """``x`` as a real float array; ConfigError naming ``name`` (and ``shown``) otherwise."""
    arr = np.asarray(x)
    if np.iscomplexobj(arr):
        raise ConfigError(f"{name} must be real, got {shown}")
    try:
        return arr.astype(float, copy=False)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{name} must be numeric, got {shown}") from exc


def _series(x, name: str, min_len: int = 1) -> np.ndarray:
    """``x`` as a float array with a leading time axis of length >= min_len, all finite."""
    arr = _real_array(x, name, f"dtype {np.asarray(x).dtype}")
    if arr.ndim == 0:
        raise ConfigError(f"{name} must have a leading time axis, got a scalar")
    if arr.shape[0] < min_len:
        raise ConfigError(f"{name} needs at least {min_len} sample(s) along axis 0, got shape {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        first = np.argwhere(bad)[0]
        raise ConfigError(
            f"{name} contains {int(bad.sum())} non-finite value(s); first at index "
            f"{tuple(int(i) for i in first)} = {float(arr[tuple(first)])}"
        )
    return arr


def _time(t, name: str = "t", min_len: int = 1) -> np.ndarray:
    """1-D finite strictly increasing time vector."""
    t = _series(t, name, min_len)
    if t.ndim != 1:
        raise ConfigError(f"{name} must be 1-D, got shape {t.shape}")
    if t.size > 1:
        d = np.diff(t)
        if not (d > 0).all():
            i = int(np.argmin(d > 0))
            raise ConfigError(f"{name} must be strictly increasing; {name}[{i + 1}]={float(t[i + 1])!r} <= {name}[{i}]={float(t[i])!r}")
    return t


def _scalar(v, name: str) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{name} must be a real number, got {v!r}") from exc
    if not math.isfinite(f):
        raise ConfigError(f"{name} must be finite, got {v!r}")
    return f


def _finite_value(v, name: str) -> np.ndarray:
    """A real, finite scalar or array (for y0 / y_ref)."""
    arr = _real_array(v, name, repr(v))
    if not np.isfinite(arr).all():
        raise ConfigError(f"{name} must be finite, got {v!r}")
    return arr


def _check_len(t: np.ndarray, x: np.ndarray, name: str) -> None:
    if x.shape[0] != t.shape[0]:
        raise ConfigError(f"{name} has {x.shape[0]} samples along axis 0 but t has {t.shape[0]}")


# --------------------------------------------------------------------------- sampling grid


def sample_grid(t: np.ndarray, start: float, stop: float, step: float) -> np.ndarray:
    """Indices into ``t`` of the grid points ``start, start+step, ..., stop`` (inclusive).

    ``t`` must be uniformly sampled with a spacing ``dt`` that divides ``step``.
    Each grid point ``g`` is matched to sample ``rint((g - t[0]) / dt)``; the match
    must hold to 1e-9 relative, both against the ideal uniform grid and against
    the stored ``t`` value.  Raises ``ValueError`` (``ConfigError``) naming the
    mismatch when ``step`` is not a multiple of the spacing, ``stop - start`` is
    not a multiple of ``step``, a grid point falls between samples, the grid
    leaves the trace, or ``t`` is not uniform.

    Example: Table 5.2's grid (0..10 s every 0.05 s) on a 0.005 s trace gives 201
    indices 0, 10, 20, ..., 2000.
    """
    t = _time(t, "t", min_len=2)
    start = _scalar(start, "start")
    stop = _scalar(stop, "stop")
    step = _scalar(step, "step")
    if step <= 0:
        raise ConfigError(f"grid step must be > 0, got {step!r}")
    if stop < start:
        raise ConfigError(f"grid stop {stop!r} is before start {start!r}")

    n_t = t.size
    dt = (t[-1] - t[0]) / (n_t - 1)
    jitter = np.max(np.abs(np.diff(t) - dt))
    if jitter > _UNIFORM_RTOL * dt:
        raise ConfigError(f"t is not uniformly sampled: spacing deviates by {jitter:.3g} from its mean {dt:.6g}")

    ratio = step / dt
    m = round(ratio)
    if m < 1 or abs(ratio - m) > _REL_TOL * ratio:
        raise ConfigError(
            f"grid step {step!r} is not a multiple of the trace spacing {dt:.9g} (step/spacing = {ratio:.9g})"
        )

    span = (stop - start) / step
    n = round(span)
    if abs(span - n) > _REL_TOL * max(1.0, span):
        raise ConfigError(
            f"grid stop - start = {stop - start!r} is not a multiple of step {step!r} ((stop-start)/step = {span:.9g})"
        )

    grid = start + step * np.arange(n + 1)
    pos = (grid - t[0]) / dt
    idx = np.rint(pos).astype(np.int64)
    if idx[0] < 0 or idx[-1] > n_t - 1:
        raise ConfigError(
            f"grid [{start!r}, {stop!r}] leaves the trace [{float(t[0])!r}, {float(t[-1])!r}]"
        )
    off = np.abs(pos - idx) > _REL_TOL * np.maximum(1.0, np.abs(pos))
    off |= np.abs(t[idx] - grid) > _REL_TOL * np.maximum(np.abs(grid), step)
    if off.any():
        j = int(np.argmax(off))
        raise ConfigError(
            f"grid point {float(grid[j])!r} does not fall on a sample of t (nearest t[{int(idx[j])}] = {float(t[idx[j]])!r}, "
            f"spacing {dt:.9g}, trace starts at {float(t[0])!r})"
        )
    return idx


# --------------------------------------------------------------------------- sums over time


def iae(e) -> np.ndarray:
    """IAE (section 5.4.2): ``sum_{k=1}^{n} |e(k)|`` over axis 0, a plain sum (no sample time)."""
    e = _series(e, "e")
    return np.sum(np.abs(e), axis=0)


def tv(u) -> np.ndarray:
    """Total variation, eq. (5.48)/(6.42): ``sum_{i=1}^{n-1} |u_{i+1} - u_i|`` over axis 0.

    The thesis prints the upper limit as ``n`` for a sequence ``u_1..u_n``; that
    would need ``u_{n+1}``, so it is read as the n-1 successive differences (an
    off-by-one in the printed formula).  A single sample has TV 0.
    """
    u = _series(u, "u")
    return np.sum(np.abs(np.diff(u, axis=0)), axis=0)


def energy(u) -> np.ndarray:
    """Input energy, "2-norm method" (sections 5.4.2, 6.2.4, 6.3.4): ``sqrt(sum_k u_k^2)`` over axis 0."""
    u = _series(u, "u")
    return np.sqrt(np.sum(np.square(u), axis=0))


def error_index(e) -> np.ndarray:
    """Error index (section 4.3.11, Table 4.3): ``sum_{k=1}^{n} |x(k) - x_d(k)|`` over axis 0."""
    e = _series(e, "e")
    return np.sum(np.abs(e), axis=0)


def control_index(u) -> np.ndarray:
    """Control index (section 4.3.11, Table 4.4): ``sum_{k=1}^{n} |u(k)|`` over axis 0."""
    u = _series(u, "u")
    return np.sum(np.abs(u), axis=0)


# --------------------------------------------------------------------------- step response


def _step_setup(t, y, y0, y_ref):
    """Validated t (T,), normalised response s (T, M), channel shape, y (T, M), y_ref (M,), step (M,)."""
    t = _time(t, "t")
    y = _series(y, "y")
    _check_len(t, y, "y")
    chan = y.shape[1:]
    try:
        y0b = np.broadcast_to(_finite_value(y0, "y0"), chan).reshape(-1)
        yrb = np.broadcast_to(_finite_value(y_ref, "y_ref"), chan).reshape(-1)
    except ValueError as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(
            f"y0 (shape {np.shape(y0)}) and y_ref (shape {np.shape(y_ref)}) must broadcast to the channel shape {chan}"
        ) from exc
    d = yrb - y0b
    if (d == 0).any():
        j = int(np.argmax(d == 0))
        raise ConfigError(f"step size y_ref - y0 is zero (channel {j}: y0 = y_ref = {float(yrb[j])!r}); the step is undefined")
    y2 = y.reshape(y.shape[0], -1)
    s = (y2 - y0b) / d
    return t, s, chan, y2, yrb, d


def _shape_out(vals: np.ndarray, chan: tuple):
    if chan == ():
        return float(vals[0])
    return vals.reshape(chan)


def overshoot_pct(t, y, y0, y_ref):
    """Peak overshoot in % of the step size: ``100 * max(0, max_t (y - y0)/(y_ref - y0) - 1)``.

    Works for negative steps (the response is normalised by the signed step).
    Returns 0 for a response that never passes ``y_ref``; always defined.
    """
    _, s, chan, *_ = _step_setup(t, y, y0, y_ref)
    return _shape_out(100.0 * np.maximum(0.0, s.max(axis=0) - 1.0), chan)


def rise_time(t, y, y0, y_ref, lo: float = 0.1, hi: float = 0.9):
    """Rise time from ``lo`` to ``hi`` of the step (10 %-90 % by default).

    ``t_hi - t_lo`` where ``t_lo`` / ``t_hi`` are the first sampling instants at
    which the normalised response ``(y - y0)/(y_ref - y0)`` is ``>= lo`` /
    ``>= hi``.  Read at the sampling instants (resolution = the trace spacing).
    Returns ``nan`` (undefined) if the response never reaches ``hi``.
    """
    t, s, chan, *_ = _step_setup(t, y, y0, y_ref)
    lo = _scalar(lo, "lo")
    hi = _scalar(hi, "hi")
    if not (0.0 <= lo < hi):
        raise ConfigError(f"rise-time levels must satisfy 0 <= lo < hi, got lo={lo!r}, hi={hi!r}")
    out = np.full(s.shape[1], np.nan)
    for j in range(s.shape[1]):
        above_hi = s[:, j] >= hi
        if not above_hi.any():
            continue
        i_lo = int(np.argmax(s[:, j] >= lo))  # exists: s >= hi > lo somewhere
        out[j] = t[int(np.argmax(above_hi))] - t[i_lo]
    return _shape_out(out, chan)


def settling_time(t, y, y_ref, band: float = 0.02, y0=None):
    """Settling time: first sampling instant after which ``|y - y_ref| <= band * |y_ref - y0|`` holds for good.

    ``band`` is a fraction of the step size (default 0.02, the 2 % criterion);
    ``y0`` defaults to ``y[0]``.  Measured from ``t[0]`` (the step instant).
    Returns ``t[0] - t[0] = 0`` if the whole trace is inside the band, and ``nan``
    (undefined: never settles within the trace) if the last sample is outside.
    """
    band = _scalar(band, "band")
    if band <= 0:
        raise ConfigError(f"settling band must be > 0, got {band!r}")
    if y0 is None:
        y_arr = _series(y, "y")
        y0 = y_arr[0]
    t, _, chan, y2, yrb, d = _step_setup(t, y, y0, y_ref)
    outside = np.abs(y2 - yrb) > band * np.abs(d)
    out = np.full(y2.shape[1], np.nan)
    n = t.size
    for j in range(y2.shape[1]):
        if not outside[:, j].any():
            out[j] = 0.0
            continue
        last = n - 1 - int(np.argmax(outside[::-1, j]))
        if last < n - 1:
            out[j] = t[last + 1] - t[0]
    return _shape_out(out, chan)


def peak_time(t, y, y0, y_ref, *, require_overshoot: bool = True):
    """Peak time: first sampling instant at which ``(y - y0)/(y_ref - y0)`` is largest, from ``t[0]``.

    Returns ``nan`` (undefined) when the response never passes ``y_ref`` (zero
    overshoot), because the "peak" of a monotone response is just the end of the
    trace.  With ``require_overshoot=False`` the instant of the maximum is
    returned anyway (MATLAB ``stepinfo`` convention).
    """
    t, s, chan, *_ = _step_setup(t, y, y0, y_ref)
    out = np.full(s.shape[1], np.nan)
    for j in range(s.shape[1]):
        i = int(np.argmax(s[:, j]))
        if s[i, j] > 1.0 or not require_overshoot:
            out[j] = t[i] - t[0]
    return _shape_out(out, chan)


# --------------------------------------------------------------------------- tracking summary


def max_abs_error_after(t, e, t0: float) -> np.ndarray:
    """``max |e(t)|`` over the samples with ``t >= t0`` (axis 0 reduced).

    ``t0`` is compared with a 1e-9 relative tolerance so a grid time such as 5.0
    includes the sample stored as 4.999999999999.  Raises if no sample remains.
    """
    t = _time(t, "t")
    e = _series(e, "e")
    _check_len(t, e, "e")
    t0 = _scalar(t0, "t0")
    keep = t >= t0 - _REL_TOL * max(1.0, abs(t0))
    if not keep.any():
        raise ConfigError(f"no sample at or after t0 = {t0!r} (trace ends at {float(t[-1])!r})")
    return np.max(np.abs(e[keep]), axis=0)


def tracking_summary(
    t,
    e,
    u,
    grid: tuple[float, float, float] | None = (0.0, 10.0, 0.05),
    t_after: float | None = None,
) -> dict[str, np.ndarray]:
    """Thesis indices of a tracking run, computed on a sampling grid.

    ``grid = (start, stop, step)`` selects the samples (see :func:`sample_grid`;
    the default is Table 5.2's 0..10 s every 0.05 s, 201 samples); ``grid=None``
    uses every sample of the trace.  ``e`` (tracking error) and ``u`` (input)
    share the time axis of ``t`` and may have different channel shapes.

    Returns ``iae``, ``error_index`` (of ``e``), ``tv``, ``energy``,
    ``control_index`` (of ``u``), ``final_error`` (``|e|`` at the last grid
    point) and, if ``t_after`` is given, ``max_abs_error_after`` (max ``|e|`` over
    the grid points with ``t >= t_after``), each per channel.
    """
    t = _time(t, "t")
    e = _series(e, "e")
    u = _series(u, "u")
    _check_len(t, e, "e")
    _check_len(t, u, "u")
    if grid is None:
        idx = np.arange(t.size)
    else:
        if len(grid) != 3:
            raise ConfigError(f"grid must be (start, stop, step), got {grid!r}")
        idx = sample_grid(t, *grid)
    tg, eg, ug = t[idx], e[idx], u[idx]
    out = {
        "iae": np.asarray(iae(eg)),
        "tv": np.asarray(tv(ug)),
        "energy": np.asarray(energy(ug)),
        "error_index": np.asarray(error_index(eg)),
        "control_index": np.asarray(control_index(ug)),
        "final_error": np.abs(eg[-1]),
    }
    if t_after is not None:
        out["max_abs_error_after"] = np.asarray(max_abs_error_after(tg, eg, t_after))
    return out


# --------------------------------------------------------------------------- a scenario's metrics


@dataclass(frozen=True)
class MetricSpec:
    """How a scenario's runs are scored: the grid (start, stop, step) [s] of the thesis's sums,
    the transient [s] after which max |e| counts, the sweeps' success bound on it, the relative
    settling band (fraction of the step) and an optional absolute band."""

    start: float
    stop: float
    step: float
    transient: float
    success_bound: float
    band: float = 0.02
    band_abs: float | None = None

    @classmethod
    def from_data(cls, d: dict) -> MetricSpec:
        """A scenario's ``metrics`` data, checked (a bad value names ``metrics.<key>``)."""
        known = {f for f in cls.__dataclass_fields__}
        for key in d:
            if key not in known:
                raise ConfigError(f"unknown key 'metrics.{key}'; known here: {', '.join(sorted(known))}")
        vals = {}
        for key in known:
            if key not in d:
                continue
            v = d[key]
            if v is None and key == "band_abs":
                vals[key] = None
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v < 0:
                raise ConfigError(f"metrics.{key} must be a finite number >= 0, got {v!r}")
            vals[key] = float(v)
        missing = [k for k in ("start", "stop", "step", "transient", "success_bound") if k not in vals]
        if missing:
            raise ConfigError(f"metrics.{missing[0]} is missing")
        if not vals["step"] > 0:
            raise ConfigError(f"metrics.step must be > 0, got {vals['step']!r}")
        return cls(**vals)


def run_metrics(trace, spec: MetricSpec) -> dict[str, np.ndarray]:
    """A trace's metrics on the scenario's grid, per member and channel (arrays (N, k)):
    :func:`tracking_summary` plus max |e| after the transient (a run shorter than the transient
    reports its last sample)."""
    stop = min(spec.stop, float(trace.t[-1]))
    out = tracking_summary(trace.t, trace["e"], trace["u"], grid=(spec.start, stop, spec.step))
    out["max_error_after_transient"] = max_abs_error_after(trace.t, trace["e"], min(spec.transient, float(trace.t[-1])))
    return out


def step_indices(t, y, y0, y_ref, band: float = 0.02) -> dict[str, float]:
    """Rise (10-90 %), settling (into ``band`` of the step), peak time and overshoot [%] of one
    channel's step from ``y0`` to ``y_ref``."""
    return {"rise_time": rise_time(t, y, y0, y_ref),
            "settling_time": settling_time(t, y, y_ref, band, y0),
            "peak_time": peak_time(t, y, y0, y_ref, require_overshoot=False),
            "overshoot_pct": overshoot_pct(t, y, y0, y_ref)}


def transient_indices(trace, band: float = 0.02) -> dict[str, np.ndarray]:
    """:func:`step_indices` per channel of member 0, from the initial output to the reference's
    final value, as (1, k) arrays; NaN on a channel without a step (y(0) = r)."""
    t, y = trace.t, trace["q"][:, 0]
    y0, y_ref = y[0], trace["q_d"][-1, 0]
    keys = ("rise_time", "settling_time", "peak_time", "overshoot_pct")
    out: dict[str, list] = {k: [] for k in keys}
    for j in range(y.shape[1]):
        vals = dict.fromkeys(keys, np.nan) if y0[j] == y_ref[j] else step_indices(t, y[:, j], y0[j], y_ref[j], band)
        for k in keys:
            out[k].append(vals[k])
    return {k: np.asarray(v)[None, :] for k, v in out.items()}


def settle_into(t, e, band: float) -> float:
    """First instant after which |e| stays within ``band`` (NaN: outside at the end, or no band)."""
    out = np.flatnonzero(np.abs(e) > band)
    if band == 0 or (out.size and out[-1] == len(t) - 1):
        return np.nan
    return float(t[out[-1] + 1]) if out.size else float(t[0])


def regulation_indices(trace, band_abs: float | None = None) -> dict[str, np.ndarray]:
    """Regulation indices of member 0 per channel: settling of |e| into 2 % of |e(0)| and, with
    ``band_abs``, into that absolute band; peak |u| per input."""
    t, e, u = trace.t, trace["e"][:, 0], trace["u"][:, 0]
    out = {"settling_time": np.array([[settle_into(t, e[:, j], 0.02 * abs(e[0, j])) for j in range(e.shape[1])]]),
           "peak_u": np.max(np.abs(u), axis=0)[None, :]}
    if band_abs is not None:
        out["settling_band"] = np.array([[settle_into(t, e[:, j], float(band_abs)) for j in range(e.shape[1])]])
    return out


def set_point_indices(t, y, q_d, band: float = 0.02) -> dict[str, list]:
    """Settling time (into ``band`` of the step) and overshoot [%] per channel of one member's
    output y (T, k) toward the final reference q_d[-1]; None where a channel has no step or the
    index is undefined (the metrics a sweep stores for a set-point scenario)."""
    settle, over = [], []
    for j in range(y.shape[1]):
        y0, yr = float(y[0, j]), float(q_d[-1, j])
        if y0 == yr:
            settle.append(None)
            over.append(None)
            continue
        st = settling_time(t, y[:, j], yr, band, y0)
        settle.append(None if not np.isfinite(st) else float(st))
        ov = overshoot_pct(t, y[:, j], y0, yr)
        over.append(None if not np.isfinite(ov) else float(ov))
    return {"settling_time": settle, "overshoot_pct": over}
