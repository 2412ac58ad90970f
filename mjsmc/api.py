"""The Python API: ``run`` one scenario, or ``run_batch`` many actual plants stepped together.

Both build the case with :meth:`mjsmc.scenarios.Scenario.setup`, the one way a case is built.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mjsmc.loop import run_loop
from mjsmc.metrics import run_metrics
from mjsmc.scenarios import Setup, get_scenario
from mjsmc.trace import Trace


@dataclass
class RunResult:
    """A finished run: its trace, its metrics (per member and channel) and timing."""

    scenario: str
    controller: str
    trace: Trace
    metrics: dict[str, np.ndarray]
    wall_s: float
    data: dict

    def to_json(self, member: int = 0) -> dict[str, Any]:
        """The JSON object ``mjsmc run --json`` prints (one batch member)."""
        m = {k: np.atleast_1d(v[member]).tolist() for k, v in self.metrics.items()}
        return {"scenario": self.scenario, "controller": self.controller,
                "metrics": {k: m[k] for k in ("iae", "tv", "energy", "error_index", "control_index", "max_error_after_transient")},
                "final_error": m["final_error"], "wall_s": self.wall_s}


def execute(setup: Setup, rrd: str | Path | None = None) -> RunResult:
    """Run a built case, optionally into a Rerun recording; return its trace and metrics."""
    recorder = None
    if rrd is not None:
        from mjsmc.outputs import output_file
        from mjsmc.record import Recorder

        output_file(rrd, "the recording")

        names = {"q": list(setup.channels), "q_d": list(setup.channels), "e": list(setup.channels)}
        names.update(setup.controller.channel_names())
        tag = f"{setup.scenario}-{setup.controller_name}"
        recorder = Recorder(rrd, setup.plant.model, views=dict(setup.views), app_id=f"mjsmc-{tag}",
                            recording_id=tag, channel_names=names)
    try:
        trace = run_loop(setup, recorder)
    finally:
        if recorder is not None:
            recorder.close()
    trace.meta.update({"scenario": setup.scenario, "controller": setup.controller_name})
    return RunResult(setup.scenario, setup.controller_name, trace, run_metrics(trace, setup.metrics),
                     trace.meta["wall_s"], setup.data[0])


def run(scenario: str, controller: str | None = None, overrides: dict[str, Any] | None = None,
        rrd: str | Path | None = None) -> RunResult:
    """Run one scenario with one controller; return the trace and metrics.

    ``overrides`` maps dotted keys to values (``{"plant.m2": 2.0, "controller.K": 60}``);
    ``rrd`` writes a Rerun recording there.
    """
    return execute(get_scenario(scenario).setup(None, controller, overrides), rrd)


def run_batch(scenario: str, controller: str | None = None, members: list[dict[str, Any]] | None = None,
              overrides: dict[str, Any] | None = None, rrd: str | Path | None = None) -> RunResult:
    """Run N actual plants together (one ``mujoco.batch``, vectorised controller).

    ``members`` gives each member's own overrides, restricted to ``plant.*`` and ``initial.*``
    (the actual plant and its initial state); ``overrides`` applies to all.
    """
    return execute(get_scenario(scenario).setup(members, controller, overrides), rrd)
