"""The failures a user meets: bad input, a controller that failed while running, and a simulation
that diverged."""

from __future__ import annotations

import numpy as np


class ConfigError(ValueError):
    """Bad user input (unknown name, out-of-range value, malformed override).

    The message is one line that names the bad value; the CLI prints it and exits 2.
    """


class DivergenceError(RuntimeError):
    """The closed loop produced a non-finite or unstable state.

    Carries the time, the batch member and the state at failure, and the partial trace.
    """

    def __init__(self, t: float, member: int, state: dict[str, np.ndarray], reason: str, trace=None):
        self.t = t
        self.member = member
        self.state = state
        self.reason = reason
        self.trace = trace
        parts = ", ".join(f"{k}={np.array2string(np.asarray(v), precision=4, separator=',')}" for k, v in state.items())
        super().__init__(f"simulation diverged at t={t:.6g} s (member {member}): {reason}; state {parts}")


class ControllerError(RuntimeError):
    """A controller raised, or returned a command of the wrong shape, while the loop ran.

    The message is one line naming the controller, the tick and the problem (the CLI prints it and
    exits 1); ``trace`` holds the run up to that tick (None if it failed in ``reset``)."""

    def __init__(self, message: str, trace=None) -> None:
        super().__init__(message)
        self.trace = trace
