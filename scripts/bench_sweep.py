"""Sweep throughput benchmark (issue 5): the two-link ATSM sweep against open-loop MuJoCo.

Reported numbers, not a test; it asserts nothing. On this machine it measures:

1. Closed loop, batch sizes B = 1, 8, 64, 256 (members differ in ``plant.m2``, 1.2-1.8 kg):
   (a) one process, one core: ``run_unit(unit, 1)`` on one unit of B runs in a fresh
       subprocess (``mujoco.batch.Batch`` with nthread=1);
   (b) both cores: ``run_sweep(workers=2, batch_size=B)`` on 2B runs (one unit of B per
       worker) into a temp SQLite file, as the package runs it (its pool workers call
       ``run_unit(unit, 1)``: Batch(nthread=1)).
   Process start-up of the spawn pool is measured separately (a 2-run, 0.1 s sweep) and
   reported; "steady" throughput subtracts its median from each sweep's wall time.
2. Open loop, the same per-member models (built by ``Scenario.setup``, as a run builds them)
   and the same physics step count: ``mujoco.rollout.rollout`` with 1 MjData (1 thread) on the B
   models and with 2 MjData (2 threads) on the 2B models of the 2-worker sweep, zero control, in
   chunks of 2000 steps; and, at B <= 64 over a quarter run, ``Batch.step`` call patterns
   (one call of all steps; the plant's forward + 20 x step(nstep=1) per tick; forward + one
   ``Batch.rollout(nstep=20)`` per tick) with nthread 1 and 2, and their final qpos compared.
   These Batches are built here with an explicit nthread.
3. Ratios closed/open per B, one core and both cores; the 75 % target at B = 64, both cores.
4. Scaling: wall time against sweep size (64/128/256 runs of 5 s) and run duration
   (128 runs of 2/5/10 s), 2 workers, B = 64, with linear fits.
5. Peak memory per run: in the subprocess of 1(a), the peak RSS is reset after the imports
   and the planning (Linux /proc/self/clear_refs, then VmHWM); (peak during ``run_unit`` -
   RSS at the reset) / B, and a fit a + b B over the batch sizes; plus the tracemalloc peak
   (Python heap, NumPy included, MuJoCo's C heap not) of one unit of 8 runs.
6. Ray: the same sweep (128 runs, B = 32, 2 workers) on the local pool and on Ray; Ray's
   start-up (``ray.init``, run here, so run_sweep reuses the session) and shutdown are timed
   apart from the runs; a first (cold workers) and a second (warm workers) Ray sweep.
7. nthread: Batch(nthread=0) means one thread per logical CPU (2 here, capped at nsim), so
   two workers with it run 4 threads on 2 cores. The 2-worker sweeps of B <= 64 are also run
   with nthread=0 in each worker: the same units (``plan_units``) on a spawn pool of this
   script's own, each worker calling ``run_unit(unit, 0)`` (no SQLite, no progress); and B = 64
   with nthread=0 in one process. ``cProfile`` of one unit (B = 1 and B = 64, 2 s, nthread=1)
   gives the per-tick hotspots.
8. ``--target R``: only the B = 64 both-cores comparison, its cases interleaved R times.

Every measurement also records the CPU time other processes used meanwhile (``/proc/stat``
busy time minus this process tree's); a measurement taken while something else ran is
flagged with ``*``. The VM's timings vary 10-30 % between runs: compare medians.

Run:
  cd /work/main && python scripts/bench_sweep.py            # full, 11-14 min here (B = 256: ~5 min)
  python scripts/bench_sweep.py --quick                     # smoke version, < 1 min
  python scripts/bench_sweep.py --target 5                  # only the B = 64 target check, interleaved
  options: --repeats R (B <= 64; B <= 8 uses at least 3), --repeats-large R (B = 256),
           --sizes 1,8,64 (drops B = 256: about 7 min), --duration S, --json out.json,
           --no-ray, --no-profile
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from functools import partial
from pathlib import Path

import mujoco
import mujoco.batch
import mujoco.rollout
import numpy as np

from benchlib import (CONTROLLER, M2_RANGE, SCENARIO, Load, batch_steps, busy_flag, case, engine_batch, header,
                      initial_state, linfit, m2_members, m2_values, machine_info, measure, open_rollout, steps_per_run,
                      summary, write_json)

TARGET = 0.75


def _probe_nthread(nsim: int) -> int:
    """Threads MuJoCo gives a Batch(nsim, nthread=0) of the scenario's model (run in a pool
    worker too)."""
    return int(mujoco.batch.Batch(case().plant.model, nsim=nsim, nthread=0).nthread)


# ------------------------------------------------------------------ sweep building blocks

def sweep_spec(n: int, duration: float):
    from mjsmc.sweep.spec import GridAxis, make_spec

    return make_spec(SCENARIO, [CONTROLLER], base={"loop.duration": float(duration)},
                     grid=[GridAxis("plant.m2", m2_values(n))])


def plan(n: int, duration: float, batch: int, workers: int) -> list:
    """The work units run_sweep makes of the n-run sweep."""
    from mjsmc.sweep.execute import plan_units

    return plan_units(SCENARIO, sweep_spec(n, duration).runs(), batch, workers)


def one_unit(n: int, duration: float):
    units = plan(n, duration, n, 1)
    assert len(units) == 1 and units[0].size == n
    return units[0]


def scenario_case(n: int, duration: float):
    """The case (Setup) of the n members of one unit: its plant's models and initial state."""
    return case(m2_members(n), {"loop.duration": float(duration)})


LAST_OUT = [""]


def run_local_sweep(n: int, duration: float, batch: int, workers: int, tmp: str, backend: str = "local"):
    from mjsmc.sweep import run_sweep

    spec = sweep_spec(n, duration)
    out = tempfile.mktemp(suffix=".sqlite", dir=tmp)
    LAST_OUT[0] = out
    s = run_sweep(spec, out, backend=backend, workers=workers, batch_size=batch, progress=False)
    if s.ran != n or s.interrupted:
        raise RuntimeError(f"sweep ran {s.ran} of {n} runs (interrupted={s.interrupted})")
    return s


def unit_loop_times(out: str) -> list[float]:
    """run_loop wall time of each unit of a results file: a unit's rows all carry
    wall_s = its loop time / its size, so rows with equal wall_s are one unit."""
    from collections import Counter

    from mjsmc.sweep.db import ResultsDB

    with ResultsDB(out, create=False) as db:
        c = Counter(r["wall_s"] for r in db.rows())
    return sorted(w * k for w, k in c.items())


def run_pool(n: int, duration: float, batch: int, workers: int, threads: int) -> dict:
    """run_sweep's units of the n-run sweep on a spawn pool of this script's own whose workers
    call ``run_unit(unit, threads)`` (run_sweep's pool passes 1); no SQLite. Each unit's loop
    time (from its rows' wall_s) and the number of diverged runs."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    from mjsmc.sweep.execute import run_unit

    units = plan(n, duration, batch, workers)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")       # as run_sweep's pool: one core per worker process
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
        rows = list(pool.map(run_unit, units, [threads] * len(units)))
    if sum(map(len, rows)) != n:
        raise RuntimeError(f"pool ran {sum(map(len, rows))} of {n} runs")
    return {"unit_loop_s": sorted(sum(r["wall_s"] for r in u) for u in rows),
            "diverged": sum(r["diverged"] for u in rows for r in u)}


# ------------------------------------------------------------------ child processes

def child_closed_loop(n: int, duration: float, threads: int, tracemalloc: bool = False) -> dict:
    """``run_unit(unit, threads)`` on one unit of n runs in a fresh ``python`` process."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--_child", "cl", str(n), repr(duration), str(threads)]
    if tracemalloc:
        cmd.append("tm")
    r = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise RuntimeError(f"child failed: {r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def _status_bytes(key: str) -> int | None:
    """A /proc/self/status size (VmRSS, VmHWM) in bytes."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def _reset_peak_rss() -> bool:
    """Reset this process's peak RSS (VmHWM) to its current RSS (Linux clear_refs 5)."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def _child_main(args: list[str]) -> int:
    kind, n, duration, threads = args[0], int(args[1]), float(args[2]), int(args[3])
    trace_mem = len(args) > 4 and args[4] == "tm"
    assert kind == "cl"
    import gc

    from mjsmc.sweep.execute import run_unit

    unit = one_unit(n, duration)
    # warm the imports run_unit does lazily, on a 1-tick unit of the same plant (tiny)
    run_unit(one_unit(1, 0.1), threads)
    gc.collect()
    import_rss = _status_bytes("VmRSS")
    import_peak = _status_bytes("VmHWM")
    reset = _reset_peak_rss()
    base = _status_bytes("VmRSS") if reset else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    if trace_mem:
        import tracemalloc as tm

        tm.start()
    ld = Load()
    ld.start()
    t0 = time.perf_counter()
    rows = run_unit(unit, threads)
    wall = time.perf_counter() - t0
    other = ld.stop()
    out = {"B": n, "wall_s": wall, "loop_wall_s": sum(r["wall_s"] for r in rows), "other_cpu_s": other,
           "diverged": sum(r["diverged"] for r in rows), "rss_base": base, "import_rss": import_rss,
           "import_peak": import_peak, "peak_reset": reset,
           "rss_peak": _status_bytes("VmHWM") if reset else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
           "nthread": threads}
    if trace_mem:
        out["tracemalloc_peak"] = tm.get_traced_memory()[1]
        tm.stop()
    print(json.dumps(out))
    return 0


# ------------------------------------------------------------------ open loop

def open_batch_pattern(setup, ticks: int, substeps: int, nthread: int) -> np.ndarray:
    """The plant's call pattern without a controller: per tick one forward() (measure) and
    ``substeps`` x (write qfrc_applied, step(nstep=1)) (advance with a disturbance)."""
    b = engine_batch(setup, nthread)
    qfrc = b.bind("qfrc_applied")
    f = np.zeros((substeps, setup.plant.model.nv))
    for _ in range(ticks):
        b.forward()
        for j in range(substeps):
            qfrc[:] = f[j]
            b.step(nstep=1)
    return b.bind("qpos").copy()


def open_batch_rollout_pattern(setup, ticks: int, substeps: int, nthread: int) -> np.ndarray:
    """Alternative: per tick one forward() and one Batch.rollout(nstep=substeps) that sets
    ctrl and qfrc_applied before every substep from a (N, substeps, nu + nv) control array."""
    b = engine_batch(setup, nthread)
    spec = int(mujoco.mjtState.mjSTATE_CTRL) | int(mujoco.mjtState.mjSTATE_QFRC_APPLIED)
    nc = mujoco.mj_stateSize(setup.plant.model, spec)
    control = np.zeros((setup.plant.n_batch, substeps, nc))
    for _ in range(ticks):
        b.forward()
        b.rollout(substeps, control, spec, record=())
    return b.bind("qpos").copy()


# ------------------------------------------------------------------ profile

PROFILE_GROUPS = [
    # label, (file fragment, function name), what
    ("simulate (whole loop)", ("mjsmc/loop.py", "simulate")),
    ("  MujocoPlant.advance", ("mjsmc/plant.py", "advance")),
    ("    Batch.step wrapper (Python + C)", ("mujoco/batch.py", "step")),
    ("    Batch.step C call", ("~", "<built-in method mujoco._batch.step>")),
    ("    SinusoidDisturbance (20 substep times)", ("mjsmc/signals.py", "__call__@SinusoidDisturbance")),
    ("  MujocoPlant.measure", ("mjsmc/plant.py", "measure")),
    ("    Batch.forward C call", ("~", "<built-in method mujoco._batch.forward>")),
    ("    Batch.bind (qacc each tick)", ("mujoco/batch.py", "bind")),
    ("  AdaptiveTSM.update", ("controllers/terminal.py", "update")),
    ("    AdaptiveTSM.rates", ("controllers/terminal.py", "rates")),
    ("    TwoLinkDynamics (M, Minv, bias, Mdot, bias_dot, forward_accel)", ("mjsmc/plants/two_link.py", "*")),
    ("    AccelerationSource (q̈ source)", ("controllers/derivatives.py", "*")),
    ("  ExpSumReference.__call__", ("mjsmc/signals.py", "__call__@ExpSumReference")),
    ("  TraceBuffer.write", ("mjsmc/trace.py", "write")),
    ("  _bounded_members (divergence checks)", ("mjsmc/loop.py", "_bounded_members")),
    ("  MujocoPlant.unstable_members", ("mjsmc/plant.py", "unstable_members")),
    ("run_metrics + set_point_indices (after the loop)", ("mjsmc/metrics.py", "run_metrics|set_point_indices")),
    ("Scenario.setup (models, plant, controller)", ("mjsmc/scenarios/base.py", "setup")),
]


def profile_unit(n: int, duration: float, nthread: int, top: int = 22) -> dict:
    from mjsmc.sweep.execute import run_unit

    unit = one_unit(n, duration)
    run_unit(one_unit(1, 0.1), nthread)
    t0 = time.perf_counter()
    run_unit(unit, nthread)
    plain = time.perf_counter() - t0
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    run_unit(unit, nthread)
    prof.disable()
    profiled = time.perf_counter() - t0
    st = pstats.Stats(prof)
    stats = st.stats  # {(file, line, func): (cc, nc, tt, ct, callers)}
    total = sum(v[2] for v in stats.values())
    _, ticks, _ = steps_per_run(duration)

    # class of the __call__ functions in signals.py, by line number
    import inspect

    from mjsmc import signals

    call_lines = {}
    for cls in (signals.SinusoidDisturbance, signals.ExpSumReference):
        call_lines[inspect.getsourcelines(cls.__call__)[1]] = cls.__name__

    def match(key, frag, func) -> bool:
        f, line, name = key
        if frag == "~":
            return f == "~" and name == func
        if frag not in f.replace(os.sep, "/"):
            return False
        if func == "*":
            return True
        if "@" in func:
            fn, cls = func.split("@")
            return name == fn and call_lines.get(line) == cls
        return name in func.split("|")

    groups = []
    for label, (frag, func) in PROFILE_GROUPS:
        keys = [k for k in stats if match(k, frag, func)]
        cum = sum(stats[k][2 if func == "*" else 3] for k in keys)    # "*": tottime, these call each other
        calls = sum(stats[k][1] for k in keys)
        groups.append({"label": label, "cum_s": cum, "calls": calls, "per_tick_us": 1e6 * cum / ticks})
    rows = sorted(stats.items(), key=lambda kv: kv[1][2], reverse=True)[:top]
    hot = []
    for (f, line, name), (cc, nc, tt, ct, _) in rows:
        short = f if f == "~" else "/".join(Path(f).parts[-2:])
        hot.append({"func": f"{short}:{line}({name})", "ncalls": nc, "tottime_s": tt, "cumtime_s": ct,
                    "pct": 100 * tt / total if total else 0.0, "per_tick_us": 1e6 * tt / ticks})
    return {"B": n, "duration": duration, "nthread": nthread, "ticks": ticks, "plain_s": plain,
            "profiled_s": profiled, "total_tottime_s": total, "groups": groups, "top": hot}


# ------------------------------------------------------------------ machine

def _busy_loop_child(n: int) -> str:
    return f"import time\nt=time.perf_counter()\ns=0\nfor i in range({n}): s+=i\nprint(time.perf_counter()-t)"


def parallel_calibration(n: int = 6_000_000) -> dict:
    """Pure-Python loop alone and in 2 simultaneous processes: the parallelism the VM gives."""
    code = _busy_loop_child(n)
    one = float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
    ps = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True) for _ in range(2)]
    two = [float(p.communicate()[0]) for p in ps]
    return {"one_s": one, "two_s": two, "speedup_2proc": 2 * one / max(two)}


def ray_version() -> str | None:
    try:
        import ray
    except ImportError:
        return None
    return ray.__version__


# ------------------------------------------------------------------ main

def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--_child":
        return _child_main(argv[1:])
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="smoke version (< 1 min): 0.5 s runs, B up to 64, 1 repeat")
    ap.add_argument("--repeats", type=int, default=None, help="repeats for B <= 64 (default 2; B <= 8 uses at least 3)")
    ap.add_argument("--repeats-large", type=int, default=None, help="repeats for B > 64 (default 1)")
    ap.add_argument("--sizes", default=None, help="batch sizes, comma separated (default 1,8,64,256)")
    ap.add_argument("--duration", type=float, default=None, help="simulated seconds per run (default 10, the scenario's)")
    ap.add_argument("--json", type=Path, default=None, help="also write every measurement to this JSON file")
    ap.add_argument("--no-ray", action="store_true", help="skip the Ray comparison")
    ap.add_argument("--no-profile", action="store_true", help="skip the cProfile hotspot list")
    ap.add_argument("--target", type=int, default=None, metavar="R",
                    help="only the B = 64 both-cores target check, R interleaved repeats (about 75 s each)")
    args = ap.parse_args(argv)
    if args.target is not None:
        return target_main(args)

    quick = args.quick
    D = args.duration if args.duration is not None else (0.5 if quick else 10.0)
    sizes = [int(s) for s in args.sizes.split(",")] if args.sizes else ([1, 8, 64] if quick else [1, 8, 64, 256])
    R = args.repeats if args.repeats is not None else (1 if quick else 2)
    R_large = args.repeats_large if args.repeats_large is not None else 1
    nstep, ticks, substeps = steps_per_run(D)

    def reps(b: int) -> int:
        return (max(R, 1 if quick else 3) if b <= 8 else R) if b <= 64 else R_large

    res: dict = {"machine": machine_info(ray=ray_version()), "quick": quick, "duration_s": D,
                 "physics_steps_per_run": nstep, "ticks_per_run": ticks, "substeps": substeps, "sizes": sizes}
    print(header("bench_sweep", res["machine"]), flush=True)
    print(f"# scenario {SCENARIO}/{CONTROLLER}: {D:g} s per run, {ticks} ticks, {substeps} substeps/tick, "
          f"{nstep} physics steps per run; plant.m2 in {M2_RANGE[0]}..{M2_RANGE[1]} kg", flush=True)
    cal = parallel_calibration(2_000_000 if quick else 6_000_000)
    res["calibration_start"] = cal
    print(f"# 2-process parallel speed-up of a pure-Python loop: {cal['speedup_2proc']:.2f} "
          f"(1 proc {cal['one_s']:.2f} s, 2 procs {max(cal['two_s']):.2f} s)", flush=True)

    tmpdir = tempfile.TemporaryDirectory(prefix="bench_sweep_")
    tmp = tmpdir.name
    T0 = time.perf_counter()

    def log(msg: str) -> None:
        print(f"[{time.perf_counter() - T0:6.1f} s] {msg}", flush=True)

    # nthread the pool workers really get
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(1, mp_context=mp.get_context("spawn")) as pool:
        default_nt = pool.submit(_probe_nthread, 64).result()
    res["nthread_probe"] = {"default_nsim64": default_nt, "this_process_default_nsim64": _probe_nthread(64),
                            "default_nsim1": _probe_nthread(1)}
    log(f"Batch(nthread=0) threads in a pool worker (nsim=64): {default_nt} (run_sweep's workers pass nthread=1)")

    # warm-up (imports, first compile)
    from mjsmc.sweep.execute import run_unit

    run_unit(one_unit(2, 0.1))

    # ---- process start-up of the local pool
    startup = []
    for _ in range(1 if quick else 3):
        w, o, _ = measure(partial(run_local_sweep, 2, 0.1, 1, 2, tmp))
        startup.append(w)
    tiny_w, _, _ = measure(lambda: run_unit(one_unit(1, 0.1)))
    res["startup"] = {**summary(startup), "tiny_work_s": 2 * tiny_w}
    st_med = statistics.median(startup)
    log(f"pool start-up (2 workers, a 2-run 0.1 s sweep): median {st_med:.2f} s, min {min(startup):.2f} s "
        f"(its own work ~{2 * tiny_w * 1e3:.0f} ms)")

    # ---- closed loop and open loop per B
    res["cl_one"], res["cl_two"], res["ol_rollout"] = {}, {}, {}
    mem = {}
    for b in sizes:
        cl1, cl2, ol1, ol2, flags, loops = [], [], [], [], [], []
        setup = scenario_case(b, D)
        setup2 = scenario_case(2 * b, D)         # the 2B runs of the 2-worker sweep
        for r in range(reps(b)):
            c = child_closed_loop(b, D, 1)
            cl1.append(c["wall_s"])
            flags.append(("cl_one", c["other_cpu_s"], c["wall_s"]))
            if r == 0:
                mem[b] = c
            w, o, _ = measure(partial(open_rollout, setup, nstep, 1))
            ol1.append(w)
            flags.append(("ol1", o, w))
            w, o, _ = measure(partial(open_rollout, setup2, nstep, 2))
            ol2.append(w)
            flags.append(("ol2", o, w))
            sw, _, _ = measure(partial(run_local_sweep, 2, 0.1, 1, 2, tmp))
            startup.append(sw)
            w, o, s = measure(partial(run_local_sweep, 2 * b, D, b, 2, tmp))
            cl2.append(w)
            loops.append(max(unit_loop_times(LAST_OUT[0])))
            flags.append(("cl_two", o, w))
            if s.diverged:
                log(f"warning: {s.diverged} diverged runs at B={b}")
        busy = {k: [busy_flag(o, w) for kk, o, w in flags if kk == k] for k in ("cl_one", "ol1", "ol2", "cl_two")}
        other = {k: [o for kk, o, w in flags if kk == k] for k in ("cl_one", "ol1", "ol2", "cl_two")}
        res["cl_one"][b] = {**summary(cl1), "runs": b, "busy": busy["cl_one"], "other_cpu_s": other["cl_one"]}
        res["cl_two"][b] = {**summary(cl2), "runs": 2 * b, "busy": busy["cl_two"], "other_cpu_s": other["cl_two"],
                            "slowest_unit_loop_s": summary(loops)}
        res["ol_rollout"][b] = {1: {**summary(ol1), "busy": busy["ol1"], "other_cpu_s": other["ol1"]},
                                2: {**summary(ol2), "busy": busy["ol2"], "other_cpu_s": other["ol2"]}}
        log(f"B={b}: closed 1 core {statistics.median(cl1):.2f} s, 2 workers ({2 * b} runs) "
            f"{statistics.median(cl2):.2f} s; open rollout nt1 {statistics.median(ol1):.2f} s, "
            f"nt2 {statistics.median(ol2):.2f} s")

    res["startup"] = {**summary(startup), "tiny_work_s": 2 * tiny_w}
    log(f"pool start-up over {len(startup)} samples: median {statistics.median(startup):.2f} s")

    # ---- nthread: one process with nthread=0; 2 workers with nthread=0 (own pool); call patterns
    bn = max([b for b in sizes if b <= 64] or [min(sizes)])
    nb_list = sorted({b for b in sizes if b <= 64} | {bn})
    res["nthread"] = {"B": bn, "cl_two_nt0": {}, "open_variants": {}}
    t_def, oth = [], []
    two_nt0 = {b: ([], []) for b in nb_list}
    for r in range(R):
        if r == 0:
            c = child_closed_loop(bn, D, 0)
            t_def.append(c["wall_s"])
            oth.append(c["other_cpu_s"])
        for b in nb_list:
            if r > 0 and b > 8:
                continue                     # one repeat at B > 8; --target repeats B = 64
            w, o, pr = measure(partial(run_pool, 2 * b, D, b, 2, 0))
            two_nt0[b][0].append(w)
            two_nt0[b][1].append(max(pr["unit_loop_s"]))
            oth.append(o)
    res["nthread"]["cl_one_default"] = summary(t_def)
    for b, (w, lo) in two_nt0.items():
        res["nthread"]["cl_two_nt0"][b] = {**summary(w), "slowest_unit_loop_s": summary(lo)}
    res["nthread"]["other_cpu_s"] = oth
    # open-loop call patterns over a quarter run (the rate does not depend on the length)
    q_ticks = max(1, ticks // 4)
    q_steps = q_ticks * substeps
    for b in nb_list:
        setup = scenario_case(b, D)
        var: dict = {}
        for _ in range(1):
            for nt in (1, 2):
                w_all, _, q_all = measure(partial(batch_steps, setup, q_steps, nt))
                w_pat, _, q_pat = measure(partial(open_batch_pattern, setup, q_ticks, substeps, nt))
                w_rol, _, q_rol = measure(partial(open_batch_rollout_pattern, setup, q_ticks, substeps, nt))
                w_ro, _, _ = measure(partial(open_rollout, setup, q_steps, nt))
                v = var.setdefault(nt, {"steps": q_steps, "B": b, "batch_step_all_s": [], "batch_step_pattern_s": [],
                                        "batch_rollout_pattern_s": [], "rollout_s": [],
                                        "max_dq_pattern_vs_all": 0.0, "max_dq_rollout_pattern_vs_pattern": 0.0})
                v["batch_step_all_s"].append(w_all)
                v["batch_step_pattern_s"].append(w_pat)
                v["batch_rollout_pattern_s"].append(w_rol)
                v["rollout_s"].append(w_ro)
                v["max_dq_pattern_vs_all"] = max(v["max_dq_pattern_vs_all"], float(np.max(np.abs(q_pat - q_all))))
                v["max_dq_rollout_pattern_vs_pattern"] = max(v["max_dq_rollout_pattern_vs_pattern"],
                                                            float(np.max(np.abs(q_rol - q_pat))))
        res["nthread"]["open_variants"][b] = var
    log(f"nthread variants (B = {', '.join(map(str, nb_list))}) done")

    # ---- scaling: sweep size and duration (2 workers, B = 64); the 128-run, full-duration
    # point is the main table's
    bs = 16 if quick else 64
    n_fix = 2 * bs
    n_list = [bs, 2 * bs, 4 * bs]
    d_list = [0.25, 0.5, 1.0] if quick else [2.0, 5.0, 10.0]
    d_n = d_list[1]                          # duration of the sweep-size series
    cache: dict = {}
    if D == d_list[-1] and bs in res["cl_two"]:
        cache[(n_fix, D)] = res["cl_two"][bs]["median_s"]

    def timed(n: int, d: float) -> float:
        if (n, d) not in cache:
            cache[(n, d)] = measure(partial(run_local_sweep, n, d, bs, 2, tmp))[0]
        return cache[(n, d)]

    scale_n = {n: timed(n, d_n) for n in n_list}
    scale_d = {d: timed(n_fix, d) for d in d_list}
    res["scaling"] = {"B": bs, "workers": 2, "by_runs": {"duration_s": d_n, "wall_s": scale_n,
                                                         "fit": linfit(list(scale_n), list(scale_n.values()))},
                      "by_duration": {"runs": n_fix, "wall_s": scale_d,
                                      "fit": linfit(list(scale_d), list(scale_d.values()))}}
    log("scaling done")

    # ---- memory: tracemalloc on one unit of 8 runs
    tmb = 8
    tmr = child_closed_loop(tmb, D, 1, tracemalloc=True)
    bs_ = sorted(mem)
    res["memory"] = {"rss": {b: {"import_rss": mem[b]["import_rss"], "import_peak": mem[b]["import_peak"],
                                 "base": mem[b]["rss_base"], "peak": mem[b]["rss_peak"], "reset": mem[b]["peak_reset"],
                                 "per_run": (mem[b]["rss_peak"] - mem[b]["rss_base"]) / b} for b in bs_},
                     "fit": linfit(bs_, [mem[b]["rss_peak"] - mem[b]["rss_base"] for b in bs_]) if len(bs_) > 1 else None,
                     "tracemalloc": {"B": tmb, "peak": tmr["tracemalloc_peak"], "per_run": tmr["tracemalloc_peak"] / tmb}}
    log("memory done")

    # ---- Ray against local
    if not args.no_ray:
        try:
            import ray
        except ImportError:
            ray = None
        if ray is not None:
            nr, br = (32, 8) if quick else (128, 32)
            rr: dict = {"runs": nr, "B": br, "workers": 2, "duration_s": D}
            w, o, _ = measure(partial(run_local_sweep, nr, D, br, 2, tmp))
            rr["local_s"] = w
            t0 = time.perf_counter()
            ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
            rr["ray_init_s"] = time.perf_counter() - t0
            try:
                w, o, _ = measure(partial(run_local_sweep, nr, D, br, 2, tmp, backend="ray"))
                rr["ray_cold_s"] = w
                w, o, _ = measure(partial(run_local_sweep, nr, D, br, 2, tmp, backend="ray"))
                rr["ray_warm_s"] = w
            finally:
                t0 = time.perf_counter()
                ray.shutdown()
                rr["ray_shutdown_s"] = time.perf_counter() - t0
            res["ray"] = rr
            log("ray done")

    # ---- profile
    if not args.no_profile:
        res["profile"] = [profile_unit(pb, 0.5 if quick else 2.0, 1) for pb in sorted({1, bn})]
        log("profile done")

    res["calibration_end"] = parallel_calibration(2_000_000 if quick else 6_000_000)
    res["machine"]["loadavg_end"] = os.getloadavg()
    res["elapsed_s"] = time.perf_counter() - T0
    tmpdir.cleanup()
    report(res)
    write_json(args.json, res)
    return 0


# ------------------------------------------------------------------ target check

def target_main(args) -> int:
    """The B = 64, both-cores comparison alone, its cases interleaved in every repeat so that
    the VM's drift affects them alike: pool start-up; mujoco.rollout with 2 threads on the 128
    models; Batch.step(nstep=all) with 2 threads on them; the 128 runs on 2 workers as
    run_sweep(workers=2, batch_size=64) runs them (package default: nthread=1 in each worker)
    and on this script's own pool with nthread=0 in each worker."""
    D = args.duration if args.duration is not None else 10.0
    b = 64
    nstep, _, _ = steps_per_run(D)
    mi = machine_info(ray=ray_version())
    print(header(f"bench_sweep --target {args.target}", mi) + f"; {SCENARIO}/{CONTROLLER}, {D:g} s runs, B = {b}, "
          f"2 workers, {2 * b} runs", flush=True)
    from mjsmc.sweep.execute import run_unit

    run_unit(one_unit(2, 0.1))
    setup2 = scenario_case(2 * b, D)
    keys = ("startup", "rollout2", "batch2", "cl_nt1", "cl_nt0")
    t: dict = {k: [] for k in keys}
    busy: dict = {k: [] for k in keys}
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        cases = {"startup": partial(run_local_sweep, 2, 0.1, 1, 2, tmp),
                 "rollout2": partial(open_rollout, setup2, nstep, 2),
                 "batch2": partial(batch_steps, setup2, nstep, 2),
                 "cl_nt1": partial(run_local_sweep, 2 * b, D, b, 2, tmp),
                 "cl_nt0": partial(run_pool, 2 * b, D, b, 2, 0)}
        for r in range(args.target):
            for k in keys:
                w, o, _ = measure(cases[k])
                t[k].append(w)
                busy[k].append(busy_flag(o, w))
            st = t["startup"][-1]
            print(f"repeat {r + 1}: start-up {st:.2f} s, rollout {t['rollout2'][-1]:.2f} s, Batch.step "
                  f"{t['batch2'][-1]:.2f} s, sweep nt=1 {t['cl_nt1'][-1]:.2f} s, pool nt=0 {t['cl_nt0'][-1]:.2f} s; "
                  f"steady ratio vs rollout nt=1 {(t['rollout2'][-1]) / (t['cl_nt1'][-1] - st):.0%}, "
                  f"nt=0 {(t['rollout2'][-1]) / (t['cl_nt0'][-1] - st):.0%}"
                  + (" *" if any(busy[k][-1] for k in keys) else ""), flush=True)
    med = {k: statistics.median(v) for k, v in t.items()}
    st = med["startup"]
    print()
    print(f"medians of {args.target} (runs/s of {2 * b} runs; steady = without the {st:.2f} s start-up):")
    for k, label in (("rollout2", "open, mujoco.rollout, 2 threads"), ("batch2", "open, Batch.step(nstep=all), 2 threads")):
        print(f"  {label:48s} {med[k]:7.2f} s  {2 * b / med[k]:6.2f} runs/s  {2 * b * nstep / med[k] / 1e6:.3f} Msteps/s")
    for k, label in (("cl_nt1", "closed, run_sweep, nthread=1 (package default)"),
                     ("cl_nt0", "closed, own pool of run_unit, nthread=0")):
        steady = 2 * b / (med[k] - st)
        print(f"  {label:48s} {med[k]:7.2f} s  {2 * b / med[k]:6.2f} runs/s raw, {steady:6.2f} steady; "
              f"steady / rollout {steady / (2 * b / med['rollout2']):.0%}, / Batch.step {steady / (2 * b / med['batch2']):.0%}"
              f"; raw / rollout {med['rollout2'] / med[k]:.0%}")
    per = {k: [t["rollout2"][i] / (t[k][i] - t["startup"][i]) for i in range(args.target)] for k in ("cl_nt1", "cl_nt0")}
    print(f"  per-repeat steady ratio vs rollout: nthread=1 {', '.join(f'{x:.0%}' for x in per['cl_nt1'])}; "
          f"nthread=0 {', '.join(f'{x:.0%}' for x in per['cl_nt0'])}")
    ok = statistics.median(per["cl_nt1"]) >= TARGET
    print(f"Target (>= {TARGET:.0%} at B = 64, both cores, package default): {'MET' if ok else 'NOT MET'} "
          f"(median per-repeat steady ratio {statistics.median(per['cl_nt1']):.0%}; with nthread=0 "
          f"{statistics.median(per['cl_nt0']):.0%})")
    write_json(args.json, {"machine": mi, "duration_s": D, "B": b, "times_s": t, "busy": busy,
                           "ratio_nt1": per["cl_nt1"], "ratio_nt0": per["cl_nt0"]})
    return 0


# ------------------------------------------------------------------ report

def report(res: dict) -> None:
    D, nstep = res["duration_s"], res["physics_steps_per_run"]
    st = res["startup"]["median_s"]
    sizes = res["sizes"]
    print()
    print(f"== Sweep throughput, {SCENARIO}/{CONTROLLER}, {D:g} s runs ({nstep} physics steps each); "
          f"medians (min) of repeats; * = other processes used > 10 % of the cores meanwhile")
    print("'steady' = runs / (wall - pool start-up); 'loop-only' = runs / the slowest unit's run_loop time (from "
          "the rows' wall_s: no start-up, model building, metrics or SQLite)")
    print(f"pool start-up (spawn, 2 workers, imports, first model): median {st:.2f} s, min {res['startup']['min_s']:.2f} s "
          f"(n={res['startup']['n']}); 'steady' = runs / (wall - {st:.2f} s)")
    hdr = (f"{'B':>4} {'case':46s} {'runs':>5} {'R':>2} {'median s':>9} {'min s':>8} {'runs/s':>8} "
           f"{'Msteps/s':>9} {'steady runs/s':>13} {'steady Msteps/s':>15} {'loop-only r/s':>14}")
    print(hdr)

    def steady_rate(runs, med):
        """runs / (wall - start-up), or None where start-up is over 3/4 of the wall time."""
        return runs / (med - st) if med - st > 0.25 * med else None

    def line(b, case, runs, s, startup=False):
        med = s["median_s"]
        rate = runs / med
        flag = "*" if any(s.get("busy", [])) else " "
        extra = ""
        if startup:
            steady = steady_rate(runs, med)
            extra = (f" {steady:13.2f} {steady * nstep / 1e6:15.3f}" if steady else f" {'n/a':>13} {'n/a':>15}")
            lo = runs / s["slowest_unit_loop_s"]["median_s"]
            extra += f" {lo:14.2f}"
        print(f"{b:>4} {case:46s} {runs:>5} {s['n']:>2} {med:9.3f}{flag}{s['min_s']:8.3f} {rate:8.2f} "
              f"{rate * nstep / 1e6:9.3f}{extra}")

    for b in sizes:
        line(b, "closed, 1 process, 1 core (run_unit, nt=1)", b, res["cl_one"][b])
        line(b, "closed, 2 workers (run_sweep, nt=1 default)", 2 * b, res["cl_two"][b], True)
        line(b, "open, mujoco.rollout, 1 thread", b, res["ol_rollout"][b][1])
        line(b, "open, mujoco.rollout, 2 threads (the 2B runs)", 2 * b, res["ol_rollout"][b][2])
    print()
    print("Ratios closed/open (runs/s over runs/s, medians):")
    print(f"{'B':>4} {'1 core':>8} {'2 cores raw':>12} {'2 cores steady':>15} {'2 cores loop-only':>18}")
    res["ratios"] = {}
    for b in sizes:
        r1 = (b / res["cl_one"][b]["median_s"]) / (b / res["ol_rollout"][b][1]["median_s"])
        ol2 = 2 * b / res["ol_rollout"][b][2]["median_s"]
        raw = (2 * b / res["cl_two"][b]["median_s"]) / ol2
        sr = steady_rate(2 * b, res["cl_two"][b]["median_s"])
        steady = sr / ol2 if sr else None
        loop = (2 * b / res["cl_two"][b]["slowest_unit_loop_s"]["median_s"]) / ol2
        res["ratios"][b] = {"one_core": r1, "two_cores_raw": raw, "two_cores_steady": steady, "two_cores_loop": loop}
        print(f"{b:>4} {r1:8.2f} {raw:12.2f} {steady if steady else float('nan'):15.2f} {loop:18.2f}")
    if 64 in res["ratios"]:
        r = res["ratios"][64]
        ok = r["two_cores_steady"] is not None and r["two_cores_steady"] >= TARGET
        fmt = lambda v: "n/a" if v is None else f"{v:.0%}"
        print(f"Target (closed >= {TARGET:.0%} of open loop at B = 64, both cores, steady): "
              f"{'MET' if ok else 'NOT MET'} (steady {fmt(r['two_cores_steady'])}, raw {fmt(r['two_cores_raw'])}, "
              f"loop-only {fmt(r['two_cores_loop'])}; one core {fmt(r['one_core'])})")
    # per-tick overhead on one core
    _, ticks, _ = steps_per_run(D)
    print()
    print("Closed-loop time beyond the engine's, one core, per control tick: (closed - open rollout) / ticks")
    for b in sizes:
        over = res["cl_one"][b]["median_s"] - res["ol_rollout"][b][1]["median_s"]
        print(f"  B={b:>4}: {1e6 * over / ticks:9.1f} us per tick, {1e6 * over / ticks / b:8.2f} us per tick per run")

    nt = res["nthread"]
    bn = nt["B"]
    print()
    print(f"nthread (Batch(nthread=0) = one thread per logical CPU, capped at nsim: "
          f"{res['nthread_probe']['default_nsim64']} threads in a worker at nsim=64, "
          f"{res['nthread_probe']['default_nsim1']} at nsim=1), medians:")
    one_nt1 = res["cl_one"][bn]["median_s"]
    one_def = nt["cl_one_default"]["median_s"]
    print(f"  1 process, B = {bn}: nthread=1 {one_nt1:.2f} s ({bn / one_nt1:.2f} runs/s); nthread=0 (2 threads) "
          f"{one_def:.2f} s ({bn / one_def:.2f} runs/s)")
    print("  2 workers, 2B runs: nt=1 = run_sweep (the package default), nt=0 = the same units on this script's own "
          "spawn pool, run_unit(unit, 0) (no SQLite)")
    print(f"  {'':18s} {'B':>4} {'nt=1 s':>8} {'nt=0 s':>8} {'nt=1 steady r/s':>16} {'nt=0 steady r/s':>16} "
          f"{'nt=1 loop r/s':>14} {'nt=0 loop r/s':>14}")
    for b, v in nt["cl_two_nt0"].items():
        d1 = res["cl_two"][b]
        s1, s0 = steady_rate(2 * b, d1["median_s"]), steady_rate(2 * b, v["median_s"])
        f = lambda x: f"{x:16.2f}" if x else f"{'n/a':>16}"
        print(f"  {'':18s} {b:>4} {d1['median_s']:8.2f} {v['median_s']:8.2f} {f(s1)} {f(s0)} "
              f"{2 * b / d1['slowest_unit_loop_s']['median_s']:14.2f} {2 * b / v['slowest_unit_loop_s']['median_s']:14.2f}")
    print("  open-loop call patterns over a quarter run, Msteps/s (median): Batch.step(nstep=all); the plant's pattern "
          "(forward + 20 x step(nstep=1) per tick); forward + one Batch.rollout(nstep=20) per tick; mujoco.rollout")
    print(f"  {'B':>4} {'nthread':>7} {'step(all)':>10} {'plant pattern':>14} {'rollout/tick':>13} {'mj.rollout':>11}"
          f"   max|dq| pattern vs all, rollout/tick vs pattern")
    for b, var in nt["open_variants"].items():
        for k, v in var.items():
            def f(key, b=b, v=v):
                return b * v["steps"] / statistics.median(v[key]) / 1e6

            print(f"  {b:>4} {k:>7} {f('batch_step_all_s'):10.3f} {f('batch_step_pattern_s'):14.3f} "
                  f"{f('batch_rollout_pattern_s'):13.3f} {f('rollout_s'):11.3f}   "
                  f"{v['max_dq_pattern_vs_all']:.1e}, {v['max_dq_rollout_pattern_vs_pattern']:.1e}")
    if bn == 64 and 64 in nt["open_variants"] and 64 in nt["cl_two_nt0"]:
        v2 = nt["open_variants"][64][2]
        best = 64 * v2["steps"] / statistics.median(v2["batch_step_all_s"]) / nstep     # runs/s
        s1 = steady_rate(128, res["cl_two"][64]["median_s"])
        s0 = steady_rate(128, nt["cl_two_nt0"][64]["median_s"])
        res["ratios_vs_batch_step"] = {"open_runs_per_s": best, "nt1": s1 / best if s1 else None,
                                       "nt0": s0 / best if s0 else None}
        print(f"  B = 64, 2 workers, steady, against Batch.step(nstep=all) with 2 threads ({best:.2f} runs/s) instead "
              f"of mujoco.rollout: nthread=1 {s1 / best if s1 else float('nan'):.0%}, "
              f"nthread=0 {s0 / best if s0 else float('nan'):.0%}; against mujoco.rollout (2 threads): "
              f"nthread=0 {s0 / (128 / res['ol_rollout'][64][2]['median_s']) if s0 else float('nan'):.0%}")

    sc = res["scaling"]
    print()
    print(f"Scaling (2 workers, B = {sc['B']}; wall s including start-up):")
    bn_, bd = sc["by_runs"], sc["by_duration"]
    dd = bn_["duration_s"]
    print("  runs    : " + ", ".join(f"{n}: {w:.2f} s ({w / (n * dd) * 1e3:.1f} ms per run-second)" for n, w in bn_["wall_s"].items()))
    f = bn_["fit"]
    print(f"            fit wall = {f['intercept_s']:.2f} s + {f['slope']:.3f} s/run; max residual {f['max_rel_residual']:.1%}")
    print("  duration: " + ", ".join(f"{d:g} s: {w:.2f} s ({w / (bd['runs'] * d) * 1e3:.1f} ms per run-second)" for d, w in bd["wall_s"].items()))
    f = bd["fit"]
    print(f"            fit wall = {f['intercept_s']:.2f} s + {f['slope']:.3f} s per simulated s "
          f"({f['slope'] / bd['runs'] * 1e3:.1f} ms per run-second); max residual {f['max_rel_residual']:.1%}")

    mem = res["memory"]
    print()
    print("Peak memory per run (fresh subprocess; peak RSS (VmHWM, reset after imports and planning) during run_unit "
          "minus the RSS at the reset, / B):")
    for b, m in mem["rss"].items():
        print(f"  B={b:>4}: RSS after imports {m['import_rss'] / 2**20:6.1f} MiB (import-time peak "
              f"{m['import_peak'] / 2**20:6.1f}), peak during the unit {m['peak'] / 2**20:7.1f} MiB, "
              f"+{(m['peak'] - m['base']) / 2**20:6.1f} MiB = {m['per_run'] / 2**20:6.2f} MiB per run"
              + ("" if m["reset"] else " (no clear_refs: ru_maxrss)"))
    if mem.get("fit"):
        f = mem["fit"]
        print(f"  fit over B: +{f['intercept_s'] / 2**20:.1f} MiB per unit + {f['slope'] / 2**20:.3f} MiB per run")
    t = mem["tracemalloc"]
    print(f"  tracemalloc peak (Python heap incl. NumPy), B={t['B']}: {t['peak'] / 2**20:.2f} MiB, "
          f"{t['per_run'] / 2**20:.2f} MiB per run")

    if "ray" in res:
        r = res["ray"]
        print()
        print(f"Ray vs local ({r['runs']} runs, B = {r['B']}, 2 workers, {r['duration_s']:g} s runs):")
        print(f"  local (incl. pool start-up): {r['local_s']:.2f} s")
        print(f"  ray.init {r['ray_init_s']:.2f} s; Ray sweep, cold workers {r['ray_cold_s']:.2f} s, warm workers "
              f"{r['ray_warm_s']:.2f} s; ray.shutdown {r['ray_shutdown_s']:.2f} s")
        loc = r["local_s"]
        print(f"  overhead vs local: cold {r['ray_cold_s'] - loc:+.2f} s ({r['ray_cold_s'] / loc - 1:+.0%}), "
              f"warm {r['ray_warm_s'] - loc:+.2f} s ({r['ray_warm_s'] / loc - 1:+.0%}), "
              f"as one CLI call (init + cold + shutdown) {r['ray_init_s'] + r['ray_cold_s'] + r['ray_shutdown_s'] - loc:+.2f} s")

    for p in res.get("profile", []):
        print()
        print(f"cProfile of run_unit, B = {p['B']}, {p['duration']:g} s ({p['ticks']} ticks), nthread={p['nthread']}: "
              f"{p['plain_s']:.2f} s unprofiled, {p['profiled_s']:.2f} s profiled")
        print(f"  {'group (cumulative)':62s} {'s':>7} {'% loop':>7} {'us/tick':>9} {'calls':>9}")
        loop_s = p["groups"][0]["cum_s"] or 1.0
        for g in p["groups"]:
            print(f"  {g['label']:62s} {g['cum_s']:7.3f} {100 * g['cum_s'] / loop_s:6.1f}% {g['per_tick_us']:9.1f} {g['calls']:9d}")
        print("  top functions by own time:")
        for h in p["top"]:
            print(f"  {h['pct']:5.1f}% {h['tottime_s']:7.3f} s {h['per_tick_us']:8.1f} us/tick {h['ncalls']:>8}  {h['func']}")
    c0, c1 = res["calibration_start"], res["calibration_end"]
    print()
    print(f"VM parallelism check (2 pure-Python processes vs 1): speed-up {c0['speedup_2proc']:.2f} at start, "
          f"{c1['speedup_2proc']:.2f} at end; loadavg {res['machine']['loadavg_start'][0]:.2f} -> "
          f"{res['machine']['loadavg_end'][0]:.2f}; elapsed {res['elapsed_s']:.0f} s")


if __name__ == "__main__":
    sys.exit(main())
