"""Parameter-mismatch sweeps: specification, batched execution, results database, reports.

``make_spec`` builds a :class:`SweepSpec` (grid or random axes over any ``--set`` key);
``run_sweep`` runs it into a resumable SQLite file on a local pool or on Ray.
"""

from mjsmc.sweep.run import SweepSummary, run_sweep
from mjsmc.sweep.spec import GridAxis, RandomAxis, RunSpec, SweepSpec, make_spec, parse_grid, parse_random

__all__ = ["GridAxis", "RandomAxis", "RunSpec", "SweepSpec", "SweepSummary", "make_spec", "parse_grid",
           "parse_random", "run_sweep"]
