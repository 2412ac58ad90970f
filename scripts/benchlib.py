"""Measurement helpers shared by the benchmark scripts of scripts/.

Used by bench_sweep.py, bench_two_link.py, physics_convergence.py and thesis_ode4.py:

- the machine: CPU model, versions, and the one-line header every script prints;
- a monitor of the CPU time *other* processes use during a measurement (``/proc/stat`` busy
  time minus this process tree's), and the flag for a measurement taken while something ran;
- timing: repeats, their median and min, a linear fit, the JSON dump of the results;
- the two-link cases, built the one way the package builds a case (``Scenario.setup``);
- the engine floor: the case's MuJoCo models stepped open loop by a ``mujoco.batch.Batch``
  that the benchmark builds itself, with an explicit thread count;
- the analytic model (5.47) as scalar floats, the right-hand side solve_ivp integrates.

The scripts are run as ``python scripts/NAME.py`` with the package installed
(``pip install -e .``); scripts/ is then on sys.path, so ``import benchlib`` needs no path edit.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import resource
import statistics
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import mujoco
import mujoco.batch
import mujoco.rollout
import numpy as np
import scipy

from mjsmc.loop import LoopConfig
from mjsmc.plants import two_link
from mjsmc.scenarios import Setup, get_scenario

SCENARIO, CONTROLLER = "two-link", "atsm"
M2_RANGE = (1.2, 1.8)
"""The span of ``plant.m2`` [kg] over which batch members differ."""


# ------------------------------------------------------------------ machine

def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo ("?" where there is none)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "?"


def machine_info(**extra: Any) -> dict:
    """Date, CPU, cores, versions and load average, plus ``extra`` (e.g. ``ray=...``)."""
    return {"date_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"), "cpu": cpu_model(),
            "cores": os.cpu_count(), "affinity": len(os.sched_getaffinity(0)), "python": platform.python_version(),
            "mujoco": mujoco.__version__, "numpy": np.__version__, "scipy": scipy.__version__,
            "platform": platform.platform(), "loadavg_start": os.getloadavg(), **extra}


def header(title: str, mi: Mapping[str, Any]) -> str:
    """The first line a benchmark prints: what, when, on which CPU, with which versions."""
    ray = f", Ray {mi['ray']}" if "ray" in mi else ""
    return (f"# {title} ({mi['date_utc']}): {mi['cpu']}, {mi['cores']} cores, Python {mi['python']}, "
            f"MuJoCo {mi['mujoco']}, NumPy {mi['numpy']}, SciPy {mi['scipy']}{ray}")


# ------------------------------------------------------------------ load monitor

def _clk() -> int:
    return os.sysconf("SC_CLK_TCK")


def _system_busy_s() -> float:
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    idle = v[3] + (v[4] if len(v) > 4 else 0)
    return (sum(v[:8]) - idle) / _clk()


def _proc_table() -> dict[int, tuple[int, float]]:
    """pid -> (parent pid, CPU seconds) of every live process."""
    out = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                s = f.read()
        except OSError:
            continue
        fields = s[s.rfind(")") + 2:].split()
        out[int(d)] = (int(fields[1]), (int(fields[11]) + int(fields[12])) / _clk())
    return out


def _tree_cpu_s(table: dict[int, tuple[int, float]]) -> float:
    """CPU seconds of this process's live descendants (not itself)."""
    me, total = os.getpid(), 0.0
    for ppid, cpu in table.values():
        p, seen = ppid, 0
        while p > 1 and seen < 64:
            if p == me:
                total += cpu
                break
            p = table.get(p, (0, 0.0))[0]
            seen += 1
    return total


def cpu_s() -> float:
    """CPU seconds (user + system) of this process and its waited-for children."""
    r, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime + c.ru_utime + c.ru_stime


class Load:
    """CPU seconds used by other processes between start() and stop()."""

    def start(self) -> None:
        self.own0 = cpu_s()
        self.tree0 = _tree_cpu_s(_proc_table())
        self.busy0 = _system_busy_s()

    def stop(self) -> float:
        busy = _system_busy_s() - self.busy0
        own = cpu_s() - self.own0
        tree = max(0.0, _tree_cpu_s(_proc_table()) - self.tree0)
        return max(0.0, busy - own - tree)


def measure(fn: Callable[[], Any]) -> tuple[float, float, Any]:
    """(wall s, other processes' CPU s, result) of fn()."""
    ld = Load()
    ld.start()
    t0 = time.perf_counter()
    out = fn()
    wall = time.perf_counter() - t0
    return wall, ld.stop(), out


def busy_flag(other: float, wall: float, cores: int | None = None) -> bool:
    """Other processes used more than 10 % of the cores (and 0.2 CPU-s) meanwhile."""
    return other > max(0.10 * wall * (cores or os.cpu_count() or 1), 0.2)


# ------------------------------------------------------------------ timing

def summary(times: Sequence[float]) -> dict:
    return {"median_s": statistics.median(times), "min_s": min(times), "times_s": list(times), "n": len(times)}


def timeit(fn: Callable[[], Any], repeats: int) -> tuple[dict, Any]:
    """``fn`` run ``repeats`` times: the summary of the wall times (with each repeat's
    other-process CPU seconds and busy flag) and the last result."""
    times, other, out = [], [], None
    for _ in range(repeats):
        w, o, out = measure(fn)
        times.append(w)
        other.append(o)
    return {**summary(times), "other_cpu_s": other, "busy": [busy_flag(o, w) for o, w in zip(other, times)]}, out


def busy_mark(s: Mapping[str, Any]) -> str:
    """"*" where a repeat of the summary ``s`` was taken while other processes were busy."""
    return "*" if any(s.get("busy", ())) else " "


def linfit(x: Sequence[float], y: Sequence[float]) -> dict:
    A = np.vstack([np.ones(len(x)), np.asarray(x, float)]).T
    (a, b), *_ = np.linalg.lstsq(A, np.asarray(y, float), rcond=None)
    pred = a + b * np.asarray(x, float)
    rel = float(np.max(np.abs(pred - np.asarray(y)) / np.asarray(y)))
    return {"intercept_s": float(a), "slope": float(b), "max_rel_residual": rel}


def write_json(path: Path | None, res: dict) -> None:
    """Every measurement to ``path`` (nothing for None)."""
    if path is not None:
        path.write_text(json.dumps(res, indent=2, default=str))


# ------------------------------------------------------------------ cases

def m2_values(n: int) -> tuple[float, ...]:
    """``plant.m2`` of n members: evenly over M2_RANGE, the scenario's 1.5 kg for one."""
    if n == 1:
        return (1.5,)
    return tuple(float(v) for v in np.linspace(*M2_RANGE, n))


def m2_members(n: int) -> list[dict]:
    return [{"plant.m2": v} for v in m2_values(n)]


def case(members: Sequence[Mapping[str, Any]] | None = None, overrides: Mapping[str, Any] | None = None,
         controller: str = CONTROLLER) -> Setup:
    """The two-link case exactly as ``mjsmc.run`` / ``run_batch`` build it (``Scenario.setup``)."""
    return get_scenario(SCENARIO).setup(members, controller, overrides)


def loop_config(overrides: Mapping[str, Any] | None = None) -> LoopConfig:
    """The scenario's loop settings with ``loop.*`` overrides (keys without the prefix)."""
    return LoopConfig.from_data({**get_scenario(SCENARIO).data["loop"], **(overrides or {})})


def steps_per_run(duration: float) -> tuple[int, int, int]:
    """(physics steps, ticks, substeps) of one run of ``duration`` s."""
    loop = loop_config({"duration": float(duration)})
    return loop.n_ticks * loop.substeps, loop.n_ticks, loop.substeps


def initial_state(setup: Setup) -> tuple[np.ndarray, np.ndarray]:
    """(N, nq) q and (N, nv) q̇ at t = 0 of the case's members."""
    return (np.array([d["initial"]["q"] for d in setup.data], dtype=float),
            np.array([d["initial"]["qdot"] for d in setup.data], dtype=float))


# ------------------------------------------------------------------ open loop

def open_rollout(setup, nstep: int, nthread: int, chunk: int = 2000) -> None:
    """``mujoco.rollout.rollout`` of the case's models from its initial state, zero control,
    ``nstep`` steps in chunks (each chunk starts from the last state of the previous one)."""
    plant = setup.plant
    models = plant.models
    m0 = models[0]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    nstate = mujoco.mj_stateSize(m0, spec)
    d = mujoco.MjData(m0)
    x0 = np.empty((plant.n_batch, nstate))
    q0, qd0 = initial_state(setup)
    for i in range(plant.n_batch):
        d.qpos[:] = q0[i]
        d.qvel[:] = qd0[i]
        mujoco.mj_getState(m0, d, x0[i], spec)
    datas = [mujoco.MjData(m0) for _ in range(nthread)]
    chunk = min(chunk, nstep)
    state = np.empty((plant.n_batch, chunk, nstate))
    ctrl = np.zeros((plant.n_batch, chunk, m0.nu))
    init = x0
    done = 0
    while done < nstep:
        k = min(chunk, nstep - done)
        st = state if k == chunk else np.empty((plant.n_batch, k, nstate))
        c = ctrl if k == chunk else ctrl[:, :k]
        mujoco.rollout.rollout(models, datas, init, c, state=st, persistent_pool=nthread > 1)
        init = st[:, -1].copy()
        done += k


# ------------------------------------------------------------------ engine floor

def engine_batch(setup: Setup, nthread: int) -> mujoco.batch.Batch:
    """A Batch of the case's models at its initial state, with ``nthread`` threads (built
    here, not the plant's own)."""
    plant = setup.plant
    b = mujoco.batch.Batch(plant.model, nsim=plant.n_batch, nthread=nthread)
    if plant.n_batch > 1:
        b.set_models(plant.models)
    q0, qd0 = initial_state(setup)
    b.bind("qpos")[:] = q0
    b.bind("qvel")[:] = qd0
    return b


def batch_steps(setup: Setup, nstep: int, nthread: int, chunk: int | None = None) -> np.ndarray:
    """``nstep`` open-loop steps of :func:`engine_batch` in calls of ``chunk`` steps (None: one
    call of all); the final qpos."""
    b = engine_batch(setup, nthread)
    chunk = nstep if chunk is None else chunk
    for _ in range(nstep // chunk):
        b.step(nstep=chunk)
    return b.bind("qpos").copy()


# ------------------------------------------------------------------ analytic model (5.47)

def plant_params(data: Mapping[str, Any]) -> two_link.TwoLinkParams:
    """The actual plant parameters of one member's data (``data["plant"]``)."""
    return two_link.TwoLinkParams(**data["plant"])


def make_accel(params: two_link.TwoLinkParams, dist: Mapping[str, Any]) -> Callable[..., tuple[float, float]]:
    """Scalar q̈ = M⁻¹(τ + τ_d(t) − C q̇ − G) of (5.47) (Coriolis as derived in plants/two_link.py).

    Written with plain floats and ``math`` (what one would hand to solve_ivp); ``dist`` is the
    scenario's disturbance data (amplitude, omega, phase, scale), evaluated at the exact t.
    Viscous joint friction b1, b2 of the actual plant is included when the parameters have it.
    """
    p = params
    a = (p.m1 + p.m2) * p.l1 ** 2 + p.m2 * p.l2 ** 2 + p.J1
    b = p.m2 * p.l2 ** 2
    h = p.m2 * p.l1 * p.l2
    g1 = (p.m1 + p.m2) * p.l1 * p.g
    g2 = p.m2 * p.l2 * p.g
    m22 = b + p.J2
    b1, b2 = float(getattr(p, "b1", 0.0)), float(getattr(p, "b2", 0.0))  # viscous friction (0 in the thesis)
    scale = float(dist["scale"])
    terms = [[(scale * A, w, ph) for A, w, ph in zip(As, ws, phs)]
             for As, ws, phs in zip(dist["amplitude"], dist["omega"], dist["phase"])]
    (t1, t2) = terms
    sin, cos = math.sin, math.cos

    def accel(t, q1, q2, w1, w2, tau1, tau2):
        d1 = 0.0
        for A, w, ph in t1:
            d1 += A * sin(w * t + ph)
        d2 = 0.0
        for A, w, ph in t2:
            d2 += A * sin(w * t + ph)
        c2, s2 = cos(q2), sin(q2)
        hs = h * s2
        m11 = a + 2.0 * h * c2
        m12 = b + h * c2
        c12 = g2 * cos(q1 + q2)
        f1 = tau1 + d1 + hs * (w2 * w2 + 2.0 * w1 * w2) - g1 * cos(q1) - c12 - b1 * w1
        f2 = tau2 + d2 - hs * w1 * w1 - c12 - b2 * w2
        det = m11 * m22 - m12 * m12
        return (m22 * f1 - m12 * f2) / det, (m11 * f2 - m12 * f1) / det

    return accel


def make_rhs(accel):
    """solve_ivp right-hand side for y = [q1, q2, q̇1, q̇2] with the held torque as args."""

    def rhs(t, y, tau1, tau2):
        a1, a2 = accel(t, y[0], y[1], y[2], y[3], tau1, tau2)
        return [y[2], y[3], a1, a2]

    return rhs
