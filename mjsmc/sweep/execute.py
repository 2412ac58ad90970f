"""Running a sweep's runs: work units of batched plants, on a local process pool or on Ray.

A work unit is a list of runs of one scenario and controller that differ only in numeric
``plant.*`` and ``initial.*`` values: it is stepped as one ``mujoco.batch`` (or one batched
state-space plant) with one vectorised controller. A member that diverges is retired by the loop
(``on_divergence="mask"``) and reported with its time; the others run on. A batch member equals
its single run bit for bit, so how runs are grouped into units (and which units a resumed sweep
still has to run) never changes a result.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from mjsmc.errors import ConfigError
from mjsmc.plugins import PluginFile
from mjsmc.sweep.spec import RunSpec

BATCHABLE_PREFIXES = ("plant.", "initial.")
BACKENDS = ("local", "ray")


@dataclass(frozen=True)
class WorkUnit:
    """Runs stepped together: shared overrides ``common`` and per-member (key, overrides);
    ``plugins``: the ``--plugin`` files the worker runs first (their source travels with the unit)."""

    scenario: str
    controller: str
    common: tuple[tuple[str, Any], ...]
    members: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...]
    plugins: tuple[PluginFile, ...] = ()

    @property
    def size(self) -> int:
        return len(self.members)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _batchable(key: str, value: Any) -> bool:
    """Numeric actual-plant and initial-state values can differ inside one batch."""
    if not key.startswith(BATCHABLE_PREFIXES):
        return False
    return _is_number(value) or (isinstance(value, (list, tuple)) and all(_is_number(x) for x in value))


def _freeze(d: dict[str, Any]) -> tuple[tuple[str, Any], ...]:
    return tuple(sorted((k, tuple(v) if isinstance(v, list) else v) for k, v in d.items()))


def _thaw(items: Iterable[tuple[str, Any]]) -> dict[str, Any]:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in items}


def plan_units(scenario: str, runs: Sequence[RunSpec], batch_size: int = 64, workers: int = 1,
               plugins: tuple[PluginFile, ...] = ()) -> list[WorkUnit]:
    """Group runs into work units of at most ``batch_size`` members. Groups share everything
    but batchable values; a group is split evenly, into at least ``workers`` units when it
    has that many runs, so every worker gets work."""
    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise ConfigError(f"--batch must be a positive integer, got {batch_size!r}")
    groups: dict[tuple, list[tuple[str, tuple]]] = {}
    for r in runs:
        common = {k: v for k, v in r.overrides.items() if not _batchable(k, v)}
        member = {k: v for k, v in r.overrides.items() if _batchable(k, v)}
        groups.setdefault((r.controller, _freeze(common)), []).append((r.key, _freeze(member)))
    units = []
    for (ctrl, common), members in groups.items():
        n_units = max(math.ceil(len(members) / batch_size), min(workers, len(members)))
        size = math.ceil(len(members) / n_units)
        for i in range(0, len(members), size):
            units.append(WorkUnit(scenario, ctrl, common, tuple(members[i : i + size]), plugins))
    return units


def _clean(v: Any) -> Any:
    """JSON-safe: NaN/inf -> None, arrays -> lists."""
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_clean(x) for x in np.asarray(v, dtype=float).tolist()]
    v = float(v)
    return v if math.isfinite(v) else None


def run_unit(unit: WorkUnit, threads: int = 0) -> list[dict[str, Any]]:
    """Run one work unit; one result row per member (metrics None for a diverged member).

    ``threads``: MuJoCo batch threads (0: MuJoCo's choice; pool and Ray workers pass 1)."""
    from mjsmc import plant as plant_mod
    from mjsmc.plugins import activate

    activate(unit.plugins)          # installed plug-ins and the sweep's --plugin files, once per process
    saved = plant_mod.BATCH_THREADS
    plant_mod.BATCH_THREADS = int(threads)
    try:
        return _run_unit(unit)
    finally:
        plant_mod.BATCH_THREADS = saved


def _run_unit(unit: WorkUnit) -> list[dict[str, Any]]:
    from mjsmc import metrics as mx
    from mjsmc.loop import run_loop
    from mjsmc.scenarios import get_scenario

    setup = get_scenario(unit.scenario).setup([_thaw(m) for _, m in unit.members], unit.controller,
                                              _thaw(unit.common))
    setup = replace(setup, loop=replace(setup.loop, on_divergence="mask"))
    trace = run_loop(setup)
    div_at = trace.meta["diverged_at"]
    reasons = trace.meta["diverged_reason"]
    q_d = trace["q_d"][:, 0]
    constant_ref = bool(np.all(q_d == q_d[0]))
    wall = float(trace.meta["wall_s"]) / len(unit.members)
    rows = []
    for i, (key, _) in enumerate(unit.members):
        diverged = bool(np.isfinite(div_at[i]))
        metrics = None
        if not diverged:
            tr = trace.member(i)
            m = {k: _clean(v[0]) for k, v in mx.run_metrics(tr, setup.metrics).items()}
            if constant_ref:
                m.update(mx.set_point_indices(tr.t, tr["q"][:, 0], tr["q_d"][:, 0], setup.metrics.band))
            metrics = m
        rows.append({"run_key": key, "metrics": metrics, "diverged": diverged,
                     "diverged_at": float(div_at[i]) if diverged else None,
                     "diverged_reason": reasons.get(i), "wall_s": wall,
                     "noise_seed": int(setup.data[i]["loop"]["noise_seed"])})
    return rows


def _local(units: Sequence[WorkUnit], workers: int, on_result: Callable) -> None:
    if workers == 1:
        for u in units:
            on_result(u, run_unit(u))
        return
    spawn_pool([(u, run_unit, (u, 1)) for u in units], workers, _ignore_sigint, on_result)   # one core per worker


def spawn_pool(jobs: Sequence[tuple[Any, Callable, tuple]], workers: int, initializer: Callable,
               on_result: Callable[[Any, Any], None]) -> None:
    """Run each job ``(key, fn, args)`` as ``fn(*args)`` on a spawn pool of ``workers`` one-core
    processes, in the given order, calling ``on_result(key, result)`` here as each finishes. The
    workers start with Ctrl-C ignored (inherited while they spawn, not only once ``initializer``
    runs after their imports); on Ctrl-C or a failure they are terminated and the error re-raised."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")       # one core per worker process
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"), initializer=initializer)
    try:
        with _sigint_ignored():
            futures = {pool.submit(fn, *args): key for key, fn, args in jobs}
        for fut in as_completed(futures):
            on_result(futures[fut], fut.result())
    except BaseException:                    # Ctrl-C (or a failure): stop the workers now
        procs = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            p.terminate()
        raise
    pool.shutdown()


@contextlib.contextmanager
def _sigint_ignored():
    """SIGINT ignored in this process meanwhile (main thread only), so that processes started
    meanwhile inherit it; the parent's handler is restored after."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _ignore_sigint() -> None:
    """Worker initializer: Ctrl-C goes to the parent, which stops the pool cleanly."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _ray(units: Sequence[WorkUnit], workers: int, address: str | None, on_result: Callable) -> None:
    try:
        import ray
    except ImportError:
        raise ConfigError("--backend ray needs Ray: pip install 'mjsmc[ray]'") from None
    started = not ray.is_initialized()
    if started:
        kw = {"address": address} if address else {"num_cpus": workers}
        ray.init(include_dashboard=False, log_to_driver=False, configure_logging=False, **kw)
    remote = ray.remote(num_cpus=1)(run_unit)
    pending = {remote.remote(u, 1): u for u in units}            # one core per task
    try:
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            ref = done[0]
            on_result(pending.pop(ref), ray.get(ref))
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise
    finally:
        if started:
            ray.shutdown()


def execute(units: Sequence[WorkUnit], on_result: Callable[[WorkUnit, list[dict]], None], *,
            backend: str = "local", workers: int | None = None, address: str | None = None) -> None:
    """Run ``units``, calling ``on_result(unit, rows)`` in this process as each finishes (in
    completion order). ``workers`` defaults to every core."""
    workers = check_execution(backend, workers, address)
    if backend == "local":
        _local(units, workers, on_result)
    else:
        _ray(units, workers, address, on_result)


def check_execution(backend: str, workers: int | None, address: str | None, batch_size: int = 1) -> int:
    """Check how a sweep is to run (before anything is written); return the worker count."""
    if backend not in BACKENDS:
        raise ConfigError(f"unknown backend {backend!r}; known: {', '.join(BACKENDS)}")
    workers = default_workers() if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"--workers must be a positive integer, got {workers!r}")
    if address is not None and backend != "ray":
        raise ConfigError("--address applies to --backend ray only")
    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise ConfigError(f"--batch must be a positive integer, got {batch_size!r}")
    return workers


def default_workers() -> int:
    """Every core this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1
