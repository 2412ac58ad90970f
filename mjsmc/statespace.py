"""State-space (ODE) plants for the thesis's non-mechanical examples, integrated by scipy.

A plant is ``f(t, x, u, params) -> ẋ`` in the python-control convention, evaluated on a batch:
``x`` is (N, n), ``u`` is (N, m). Between control ticks the input is held (zero-order hold) and
the ODE is integrated by ``scipy.integrate.solve_ivp`` (DOP853, tight tolerances), so the plant
side is accurate well beyond the controller's sampling effects.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

StateFunction = Callable[[float, np.ndarray, np.ndarray, Any], np.ndarray]


class StateSpacePlant:
    """A batch of ODE plants ẋ = f(t, x, u, params) + E d(t).

    Parameters
    ----------
    f : the plant function, batched (see module docstring).
    x0 : (N, n) initial state.
    nu : number of inputs.
    params : passed to ``f`` unchanged (the *actual* plant's parameters).
    control_period : h [s]; one ``advance`` integrates over it with the input held.
    disturbance_matrix : E (n, nd), how an external disturbance d(t) enters; None for none.
    """

    output_key = "x"

    def __init__(self, f: StateFunction, x0: np.ndarray, nu: int, params: Any, control_period: float,
                 disturbance_matrix: np.ndarray | None = None, rtol: float = 1e-10, atol: float = 1e-12) -> None:
        self.f = f
        self.x = np.array(x0, dtype=float, ndmin=2)
        self.n_batch, self.n = self.x.shape
        self._nu = int(nu)
        self.params = params
        self.control_period = float(control_period)
        self.E = None if disturbance_matrix is None else np.asarray(disturbance_matrix, dtype=float)
        self.rtol, self.atol = rtol, atol
        self.u = np.zeros((self.n_batch, self._nu))
        self._x0 = self.x.copy()
        self._retired = np.zeros(self.n_batch, dtype=bool)
        self.model = None  # no MuJoCo scene

    @property
    def nu(self) -> int:
        return self._nu

    def _rhs(self, t: float, x: np.ndarray, dist: Callable | None) -> np.ndarray:
        xdot = self.f(t, x, self.u, self.params)
        if dist is not None and self.E is not None:
            xdot = xdot + dist(np.asarray([t]))[0] @ self.E.T
        return xdot

    def measure(self, t: float, disturbance: Callable | None = None) -> dict[str, np.ndarray]:
        """Current state x and its true derivative ẋ under the held input."""
        return {"x": self.x.copy(), "xdot": self._rhs(t, self.x, disturbance)}

    def apply(self, u: np.ndarray) -> None:
        """Hold the input (N, m) until the next call."""
        self.u = np.array(u, dtype=float).reshape(self.n_batch, self._nu)

    def advance(self, t0: float, disturbance: Callable | None) -> None:
        """Integrate over one control period with the input held.

        Each member is integrated by its own ``solve_ivp`` call, so its adaptive steps (and
        so its result, bit for bit) do not depend on the other members of the batch."""
        for i in range(self.n_batch):
            if self._retired[i]:
                continue
            u_i = self.u[i : i + 1]

            def rhs(t: float, y: np.ndarray, u_i=u_i) -> np.ndarray:
                xdot = self.f(t, y[None, :], u_i, self._member_params(i))
                if disturbance is not None and self.E is not None:
                    xdot = xdot + disturbance(np.asarray([t]))[0] @ self.E.T
                return xdot[0]

            sol = solve_ivp(rhs, (t0, t0 + self.control_period), self.x[i], method="DOP853", rtol=self.rtol, atol=self.atol)
            if not sol.success:
                raise FloatingPointError(f"ODE integration failed at t={t0:.6g} s (member {i}): {sol.message}")
            self.x[i] = sol.y[:, -1]

    def _member_params(self, i: int) -> Any:
        """Member i's parameters: per-member array fields are sliced to that member."""
        p = self.params
        if p is None or not hasattr(p, "__dataclass_fields__"):
            return p
        vals = {k: (np.atleast_1d(v)[i : i + 1] if np.ndim(v) >= 1 and np.size(v) == self.n_batch else v)
                for k, v in vars(p).items()}
        return type(p)(**vals)

    def unstable_members(self) -> np.ndarray:
        return np.flatnonzero(~np.all(np.isfinite(self.x), axis=1) & ~self._retired)

    def retire(self, members: np.ndarray) -> None:
        """Take diverged members out of the run: held at their initial state, not integrated."""
        idx = np.asarray(members, dtype=int)
        self._retired[idx] = True
        self.x[idx] = self._x0[idx]
