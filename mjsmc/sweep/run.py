"""``run_sweep``: plan a sweep's units, skip what the results file holds, run, store."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

from mjsmc.sweep.db import ResultsDB
from mjsmc.sweep.execute import execute, plan_units
from mjsmc.sweep.progress import Progress
from mjsmc.sweep.spec import SweepSpec


@dataclass
class SweepSummary:
    """What a ``run_sweep`` call did."""

    total: int
    skipped: int
    ran: int
    diverged: int
    interrupted: bool
    out: str


def sweep_key(spec: SweepSpec) -> str:
    return hashlib.sha256(json.dumps(spec.to_json(), sort_keys=True).encode()).hexdigest()[:20]


def run_sweep(spec: SweepSpec, out: str | Path = "sweep.sqlite", *, backend: str = "local", workers: int | None = None,
              batch_size: int = 64, address: str | None = None, progress: bool | None = None,
              experiment: dict | None = None) -> SweepSummary:
    """Run every run of ``spec`` not yet in ``out``; rows are committed per work unit.

    ``progress``: draw a bar on stderr (default: when stderr is a terminal). Ctrl-C stops the
    sweep, keeps every finished unit and returns with ``interrupted=True``. ``experiment``
    (``{"path", "text"}`` of an experiment file) is stored with the sweep's specification.
    """
    from mjsmc.scenarios import get_scenario
    from mjsmc.sweep.execute import default_workers

    runs = spec.runs()
    skey = sweep_key(spec)
    by_key = {r.key: r for r in runs}
    summary = SweepSummary(len(runs), 0, 0, 0, False, str(out))
    with ResultsDB(out) as db:
        stored = {**spec.to_json(), **({"experiment": experiment} if experiment is not None else {})}
        db.register_sweep(skey, stored, get_scenario(spec.scenario).channels)
        done = db.done_keys()
        todo = [r for r in runs if r.key not in done]
        summary.skipped = len(runs) - len(todo)
        w = default_workers() if workers is None else workers
        units = plan_units(spec.scenario, todo, batch_size, w)
        bar = Progress(len(todo), enabled=progress)

        def store(unit, rows) -> None:
            full = []
            for r in rows:
                rs = by_key[r["run_key"]]
                full.append({**r, "sweep_key": skey, "scenario": spec.scenario, "controller": rs.controller,
                             "params": rs.point, "overrides": rs.overrides, "seed": spec.seed})
            db.insert(full)
            summary.ran += len(rows)
            summary.diverged += sum(r["diverged"] for r in rows)
            bar.update(len(rows))

        try:
            execute(units, store, backend=backend, workers=workers, address=address)
        except KeyboardInterrupt:
            summary.interrupted = True
        finally:
            bar.close()
    return summary
