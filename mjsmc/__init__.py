"""mjsmc: a MuJoCo-backed test bench for adaptive second-order sliding mode controllers."""

from __future__ import annotations

from mjsmc.api import RunResult, run, run_batch

__all__ = ["RunResult", "run", "run_batch"]
__version__ = "0.1.0"
