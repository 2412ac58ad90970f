"""State-space (ODE) plants for the thesis's non-mechanical examples.

A plant is ``f(t, x, u, params) -> ẋ`` in the python-control convention, evaluated on a batch:
``x`` is (N, n), ``u`` is (N, m). Between control ticks the input is held (zero-order hold) and
the ODE is integrated over the control period h by one of two integrators (``loop.integrator``):

- ``"RK4"`` (the default of every scenario): classic fourth-order Runge-Kutta with a fixed step
  h / ``loop.substeps``, over the whole batch at once (four calls of ``f`` per substep, each on
  all N members); the input is held and the disturbance d(t) is evaluated at every stage time.
  Every operation is row-wise, so member i of a batch equals its single run bit for bit provided
  ``f`` is row-wise too (its linear maps through :mod:`mjsmc.rowops`, not ``@``). Each scenario
  sets ``loop.substeps`` from a convergence study (docs/chapter6-plants.md, "Integration of the
  state-space plants"): its closed loop stays within 1e-9 of DOP853 at rtol 1e-12.
- ``"DOP853"``: the adaptive reference, ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-10,
  atol 1e-12) once per period per member, so a member's adaptive steps (and its result) do not
  depend on the batch. ``loop.substeps`` is ignored. Per member and period, so slower: 3× on one
  VTOL aircraft, 40-100× on a batch of 16-64.

No scenario plant is linear time-invariant between ticks (each has a time- or state-dependent
perturbation inside ``f``), so the exact ZOH discretisation (expm) is not used: RK4 handles every
``f`` alike.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from mjsmc.errors import ConfigError

STATE_SPACE_INTEGRATORS = ("RK4", "DOP853")
"""A state-space plant's integrators (``loop.integrator``; any case): fixed-step RK4 over the
batch, or the adaptive per-member reference DOP853 (the loop keeps the same tuple to validate
the name, since it imports no plant)."""

StateFunction = Callable[[float, np.ndarray, np.ndarray, Any], np.ndarray]


def integrator_name(name: str | None, key: str = "integrator") -> str:
    """The canonical state-space integrator name ("RK4" or "DOP853", any case; None: "RK4");
    anything else is a :class:`ConfigError` naming ``key`` and the value."""
    if name is None:
        return "RK4"
    canon = {i.lower(): i for i in STATE_SPACE_INTEGRATORS}
    if not isinstance(name, str) or name.lower() not in canon:
        raise ConfigError(f"{key} of a state-space plant must be one of {', '.join(STATE_SPACE_INTEGRATORS)}, "
                          f"got {name!r}")
    return canon[name.lower()]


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
    rtol, atol : DOP853's tolerances.
    integrator : ``"DOP853"`` (the default when the class is built directly: adaptive, needs no
        step count) or ``"RK4"`` with ``substeps`` fixed steps per period (what a scenario builds,
        from ``loop.integrator`` / ``loop.substeps``).
    substeps : RK4 steps per control period (ignored by DOP853).
    """

    output_key = "x"
    UNSTABLE = "the state-space plant's integration went non-finite"   # the loop's divergence reason

    def __init__(self, f: StateFunction, x0: np.ndarray, nu: int, params: Any, control_period: float,
                 disturbance_matrix: np.ndarray | None = None, rtol: float = 1e-10, atol: float = 1e-12,
                 integrator: str = "DOP853", substeps: int = 1) -> None:
        self.f = f
        self.x = np.array(x0, dtype=float, ndmin=2)
        self.n_batch, self.n = self.x.shape
        self._nu = int(nu)
        self.params = params
        self.control_period = float(control_period)
        self.E = None if disturbance_matrix is None else np.asarray(disturbance_matrix, dtype=float)
        self.rtol, self.atol = rtol, atol
        self.integrator = integrator_name(integrator)
        if isinstance(substeps, bool) or not float(substeps).is_integer() or substeps < 1:
            raise ConfigError(f"substeps must be an integer >= 1, got {substeps!r}")
        self.substeps = int(substeps)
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
        """Integrate over one control period [t0, t0 + h] with the input held (RK4 or DOP853)."""
        if self.integrator == "RK4":
            self._advance_rk4(t0, disturbance)
        else:
            self._advance_dop853(t0, disturbance)

    def _advance_rk4(self, t0: float, disturbance: Callable | None) -> None:
        """``substeps`` classic RK4 steps over the whole batch at once.

        Stage times are t0 + h·j / (2 substeps), j = 0 … 2 substeps (the last is t0 + h); the
        disturbance term E d(t) is evaluated at all of them in one call (it is the same row for
        every member). Every update is element-wise, so a member's result depends on its own row
        only. A member that overflows becomes non-finite and is reported by the loop through
        :meth:`unstable_members` (no warning printed)."""
        n_sub, period = self.substeps, self.control_period
        h = period / n_sub
        half, sixth = 0.5 * h, h / 6.0
        times = [t0 + period * j / (2 * n_sub) for j in range(2 * n_sub + 1)]
        push = None
        if disturbance is not None and self.E is not None:
            push = disturbance(np.asarray(times)) @ self.E.T          # (2 n_sub + 1, n), batch-free
        f, u, p = self.f, self.u, self.params

        def rhs(j: int, x: np.ndarray) -> np.ndarray:
            xdot = f(times[j], x, u, p)
            return xdot if push is None else xdot + push[j]

        x = self.x
        with np.errstate(over="ignore", invalid="ignore"):
            for s in range(n_sub):
                j = 2 * s
                k1 = rhs(j, x)
                k2 = rhs(j + 1, x + half * k1)
                k3 = rhs(j + 1, x + half * k2)
                k4 = rhs(j + 2, x + h * k3)
                x = x + sixth * (k1 + 2.0 * (k2 + k3) + k4)
        if self._retired.any():
            x[self._retired] = self._x0[self._retired]
        self.x = x

    def _advance_dop853(self, t0: float, disturbance: Callable | None) -> None:
        """Each member is integrated by its own ``solve_ivp`` call, so its adaptive steps (and
        so its result, bit for bit) do not depend on the other members of the batch."""
        from scipy.integrate import solve_ivp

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
