"""mjsmc: a MuJoCo-backed test bench for adaptive second-order sliding mode controllers."""

from __future__ import annotations

from mjsmc.api import RunResult, run, run_batch
from mjsmc.controllers.base import Controller
from mjsmc.registry import register_controller, unregister_controller

__all__ = ["Controller", "RunResult", "register_controller", "run", "run_batch", "unregister_controller"]
__version__ = "0.1.0"
