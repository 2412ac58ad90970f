"""Benchmark: each scenario's default run beside its engine floor, in one process (reported numbers,
not a test).

For every case: the CPU and wall time of ``mjsmc.run(scenario)`` at its defaults, and, for a
MuJoCo plant, the engine floor: ``mujoco.mj_step(m, d, nstep=N)`` of the same compiled model
(native forces included) from the same initial state, N = the run's physics steps, with nothing
else. The cases are interleaved round by round, so machine load falls on all of them alike;
the minimum and median over the rounds are reported, and the ratio run / floor of the minimums.

With ``--batch 8,64``: closed-loop batch throughput, the two-link ATSM run of N members (plant.m2
over 1.2-1.8 kg, ``mjsmc.run_batch``, one thread) against open-loop ``mujoco.rollout.rollout`` of
the same N compiled models and physics steps (zero control, one thread): the ratio is
closed-loop runs/s over open-loop runs/s, also interleaved round by round.

Run:  cd /work/main && python scripts/bench_cases.py [--cases two-link,trms-step,vtol,...]
      [--rounds 3] [--batch 8,64] [--json out.json]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import mujoco
import mjsmc
from benchlib import SCENARIO, case, header, m2_members, machine_info, open_rollout, write_json
from mjsmc.scenarios import get_scenario

DEFAULT = ("two-link", "trms-step", "vtol", "vtol-aircraft", "pendulum")


def floor_fn(scenario: str):
    """``mj_step(nstep=N)`` of the case's own model from its initial state (None: no MuJoCo plant)."""
    setup = get_scenario(scenario).setup()
    plant = setup.plant
    if getattr(plant, "model", None) is None:
        return None, 0
    m = plant.model
    n = setup.loop.n_ticks * plant.substeps
    d = mujoco.MjData(m)
    q0, v0 = plant._initial[0][0], plant._initial[1][0]
    act0 = plant._initial[2]

    def run() -> None:
        mujoco.mj_resetData(m, d)
        d.qpos[:], d.qvel[:] = q0, v0
        if act0 is not None:
            d.act[:] = act0[0]
        mujoco.mj_step(m, d, nstep=n)

    return run, n


def timed(fn) -> tuple[float, float]:
    c0, w0 = time.process_time(), time.perf_counter()
    fn()
    return time.process_time() - c0, time.perf_counter() - w0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default=",".join(DEFAULT))
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--batch", default="", help="batch sizes N for the closed/open-loop throughput, e.g. 8,64")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    cases = [c for c in args.cases.split(",") if c]
    try:
        sizes = [int(x) for x in args.batch.split(",") if x]
    except ValueError:
        ap.error(f"--batch takes batch sizes like 8,64, got {args.batch!r}")
    if any(n < 1 for n in sizes):
        ap.error(f"--batch sizes must be >= 1, got {args.batch!r}")
    for c in cases:
        get_scenario(c)                               # a bad name fails before any timing
    res = {"machine": machine_info(), "rounds": args.rounds, "cases": {}}
    print(header(f"bench_cases, {args.rounds} rounds", res["machine"]), flush=True)
    floors = {c: floor_fn(c) for c in cases}
    for c in cases:
        mjsmc.run(c)                                   # warm-up: imports, compile, native library
    samples = {c: {"run_cpu": [], "run_wall": [], "floor_cpu": [], "floor_wall": []} for c in cases}
    for _ in range(max(1, args.rounds)):
        for c in cases:
            cpu, wall = timed(lambda: mjsmc.run(c))
            samples[c]["run_cpu"].append(cpu)
            samples[c]["run_wall"].append(wall)
            fn, _ = floors[c]
            if fn is not None:
                cpu, wall = timed(fn)
                samples[c]["floor_cpu"].append(cpu)
                samples[c]["floor_wall"].append(wall)
    print(f"\n{'case':<16} {'physics steps':>13} {'run CPU s (min/med)':>21} {'run wall s':>11} "
          f"{'floor CPU s':>12} {'run/floor (min CPU)':>20}")
    for c in cases:
        s, n = samples[c], floors[c][1]
        row = {k: {"min": min(v), "median": statistics.median(v), "all": v} for k, v in s.items() if v}
        row["physics_steps"] = n
        ratio = min(s["run_cpu"]) / min(s["floor_cpu"]) if s["floor_cpu"] else None
        row["ratio_min_cpu"] = ratio
        res["cases"][c] = row
        floor = f"{min(s['floor_cpu']):12.3f}" if s["floor_cpu"] else f"{'—':>12}"
        print(f"{c:<16} {n:>13} {min(s['run_cpu']):10.3f}/{statistics.median(s['run_cpu']):<10.3f} "
              f"{min(s['run_wall']):11.3f} {floor} {'' if ratio is None else f'{ratio:20.1f}'}")
    if sizes:
        res["batch"] = batch_throughput(sizes, args.rounds)
    write_json(args.json, res)
    return 0


def batch_throughput(sizes: list[int], rounds: int) -> dict:
    """Closed-loop ``run_batch`` of N two-link members against open-loop rollout of their models,
    both on one thread; prints and returns min CPU times and the throughput ratio per N."""
    from mjsmc import plant as plant_mod

    plant_mod.BATCH_THREADS = 1                        # one core each, as a sweep worker runs it
    out = {}
    print(f"\n{'N':>4} {'closed CPU s':>13} {'open CPU s':>11} {'closed/open throughput':>23}")
    for n in sizes:
        members = m2_members(n)
        setup = case(members)                          # the models a run builds
        nstep = setup.loop.n_ticks * setup.plant.substeps
        mjsmc.run_batch(SCENARIO, members=members)     # warm-up
        closed, opened = [], []
        for _ in range(max(1, rounds)):
            closed.append(timed(lambda: mjsmc.run_batch(SCENARIO, members=members))[0])
            opened.append(timed(lambda: open_rollout(setup, nstep, 1))[0])
        ratio = min(opened) / min(closed)
        out[n] = {"closed_cpu": closed, "open_cpu": opened, "ratio_min_cpu": ratio, "physics_steps": nstep}
        print(f"{n:>4} {min(closed):13.3f} {min(opened):11.3f} {ratio:23.2f}", flush=True)
    return out


if __name__ == "__main__":
    sys.exit(main())
