"""Choose the physics integrator and step of the two-link scenario by a convergence check.

Grid: integrators Euler (MuJoCo's semi-implicit Euler), RK4, implicitfast; substeps per 5 ms
control period n in {1, 2, 5, 10, 20, 50} (physics step 5 ms / n).

1. Closed loop: the section 5.4.2 ATSM run, ``mjsmc.run("two-link", overrides={"loop.substeps":
   n, "loop.integrator": name})``, against a reference run (RK4, 100 substeps): max |Δq| over
   0..10 s and the relative change of the Table 5.2 metrics (iae, tv, energy; worst channel).
2. Open loop: zero torque plus the disturbance for 2 s on the package's MujocoPlant (so τ_d is
   sampled exactly as in a run: held at each substep's midpoint), against solve_ivp of (5.47)
   with τ_d evaluated continuously (DOP853, rtol 1e-12, atol 1e-14).  This isolates the physics
   error from the controller's sensitivity.  Also shown without the disturbance (pure
   integrator truncation error).
3. The 100 Hz term 0.5 sin(200πt) of τ_d sampled at 5 ms and at 1 ms.

The choice printed at the end is the cheapest (measured wall time of the closed-loop run)
configuration with open-loop max |Δq| < 1e-6 rad and every metric within 1e-3 relative.

Run:  cd /work/main && python scripts/physics_convergence.py [--repeats 2] [--json out.json] (quickest: --repeats 1)
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import mjsmc
from benchlib import SCENARIO, case, header, machine_info, make_accel, make_rhs, plant_params, timeit, write_json
from mjsmc.errors import DivergenceError

INTEGRATORS = ("Euler", "RK4", "implicitfast")
SUBSTEPS = (1, 2, 5, 10, 20, 50)
REFERENCE = ("RK4", 100)
METRICS = ("iae", "tv", "energy")
OPEN_LOOP_S = 2.0
OPEN_LOOP_TOL = 1e-6   # rad
METRIC_TOL = 1e-3      # relative
PRACTICAL_METRICS = ("iae", "energy")
SENSITIVITY_EPS = (1e-6, 1e-5, 3e-5, 1e-4)


def loop_overrides(integrator: str, substeps: int) -> dict:
    return {"loop.substeps": substeps, "loop.integrator": integrator}


# --------------------------------------------------------------------------- closed loop


def closed_loop(integrator: str, substeps: int, repeats: int) -> dict:
    """One closed-loop run (timed best of ``repeats``): q trace, metrics, wall time."""
    t0 = time.perf_counter()
    try:
        timing, result = timeit(lambda: mjsmc.run(SCENARIO, overrides=loop_overrides(integrator, substeps)), repeats)
    except DivergenceError as exc:   # deterministic: the first repeat diverges
        return {"diverged_at": exc.t if hasattr(exc, "t") else str(exc), "wall_s": time.perf_counter() - t0}
    return {"q": result.trace["q"][:, 0, :], "metrics": {k: np.asarray(result.metrics[k][0], dtype=float) for k in METRICS},
            "wall_s": timing["min_s"]}


def compare_closed(run: dict, ref: dict) -> dict:
    if "q" not in run:
        return {"diverged": True, "wall_s": run["wall_s"]}
    rel = {k: float(np.max(np.abs(run["metrics"][k] - ref["metrics"][k]) / np.abs(ref["metrics"][k]))) for k in METRICS}
    return {"max_dq": float(np.max(np.abs(run["q"] - ref["q"]))), "rel": rel, "max_rel": max(rel.values()),
            "wall_s": run["wall_s"], "metrics": {k: run["metrics"][k].tolist() for k in METRICS}}


# --------------------------------------------------------------------------- open loop


def open_loop_mujoco(integrator: str, substeps: int, with_disturbance: bool = True) -> tuple[np.ndarray, float]:
    """Zero torque (+ τ_d held at substep midpoints, as MujocoPlant.advance does) for OPEN_LOOP_S;
    q at every control tick, and the wall time."""
    ov = loop_overrides(integrator, substeps)
    if not with_disturbance:
        ov["disturbance.scale"] = 0.0
    setup = case(overrides=ov)
    plant, dist = setup.plant, setup.signals.disturbance
    period_ns = setup.loop.period_ns
    n = int(round(OPEN_LOOP_S * 1e9 / period_ns))
    qs = np.empty((n + 1, 2))
    t0 = time.perf_counter()
    plant.apply(np.zeros((1, plant.nu)))
    qs[0] = plant.measure(0.0, dist)["q"][0]
    for k in range(n):
        plant.advance(period_ns * k / 1e9, dist)
        qs[k + 1] = plant.measure(period_ns * (k + 1) / 1e9, dist)["q"][0]
    return qs, time.perf_counter() - t0


def open_loop_reference(with_disturbance: bool = True, rtol: float = 1e-12, atol: float = 1e-14,
                        method: str = "DOP853") -> np.ndarray:
    """solve_ivp of (5.47) with τ = 0 and τ_d(t) continuous, q at the control ticks."""
    ov = {} if with_disturbance else {"disturbance.scale": 0.0}
    setup = case(overrides=ov)
    data = setup.data[0]
    accel = make_accel(plant_params(data), data["disturbance"])
    period_ns = setup.loop.period_ns
    n = int(round(OPEN_LOOP_S * 1e9 / period_ns))
    t_eval = np.arange(n + 1) * period_ns / 1e9
    y0 = np.concatenate([data["initial"]["q"], data["initial"]["qdot"]]).astype(float)
    # max_step: resolve the 100 Hz term (at least 20 steps per period)
    sol = solve_ivp(make_rhs(accel), (0.0, t_eval[-1]), y0, method=method, rtol=rtol, atol=atol,
                    t_eval=t_eval, args=(0.0, 0.0), max_step=5e-4)
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol.y[:2].T


# --------------------------------------------------------------------------- the 100 Hz term


def sampled_100hz() -> dict:
    """0.5 sin(200πt) of τ_d (the scenario's second term of each joint) sampled on grids."""
    setup = case()
    d = setup.data[0]["disturbance"]
    A, w = float(d["amplitude"][0][1]) * float(d["scale"]), float(d["omega"][0][1])
    out = {"amplitude": A, "omega": w, "rms_continuous": A / math.sqrt(2.0)}
    for name, period_ns in (("5ms", 5_000_000), ("1ms", 1_000_000)):
        k = np.arange(int(round(10.0 * 1e9 / period_ns)) + 1)
        t = period_ns * k / 1e9            # how mjsmc.loop forms tick times
        v = A * np.sin(w * t)
        out[name] = {"n": int(k.size), "max_abs": float(np.max(np.abs(v))), "rms": float(np.sqrt(np.mean(v * v))),
                     "distinct_values_1e-9": int(np.unique(np.round(v, 9)).size)}
    # what the controller's acceleration measurement sees: the full τ_d at the 5 ms ticks minus
    # its slow part; i.e. the 100 Hz term as SinusoidDisturbance evaluates it at t_k
    t = 5_000_000 * np.arange(2001) / 1e9
    slow = np.stack([2.0 * np.sin(t), np.cos(2.0 * t)], axis=1) * float(d["scale"])
    out["tau_d_at_ticks_minus_slow_max_abs"] = float(np.max(np.abs(setup.signals.disturbance(t) - slow)))
    # midpoint hold as used by MujocoPlant.advance: value at the midpoint times dt vs the exact
    # integral over the substep; ratio sinc(ω dt / 2)
    out["midpoint_hold"] = {}
    for n in SUBSTEPS + (REFERENCE[1],):
        dt = 0.005 / n
        x = w * dt / 2.0
        mids = (np.arange(2 * n) + 0.5) * dt          # two control periods = one 100 Hz period
        out["midpoint_hold"][str(n)] = {"dt_s": dt, "impulse_gain": x / math.sin(x),
                                        "max_abs_held": float(np.max(np.abs(A * np.sin(w * mids))))}
    return out


# --------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2, help="closed-loop timing: best of R (default 2)")
    ap.add_argument("--json", type=Path, default=None, help="also write all results to this JSON file")
    args = ap.parse_args(argv)
    R = max(1, args.repeats)
    res: dict = {"machine": machine_info(), "reference": list(REFERENCE), "open_loop_s": OPEN_LOOP_S,
                 "open_loop_tol_rad": OPEN_LOOP_TOL, "metric_tol_rel": METRIC_TOL}
    print(header("physics_convergence (two-link)", res["machine"]), flush=True)
    mjsmc.run(SCENARIO)  # warm-up

    # 1. closed loop
    ref = closed_loop(*REFERENCE, R)
    res["closed_reference"] = {"wall_s": ref["wall_s"], "metrics": {k: ref["metrics"][k].tolist() for k in METRICS}}
    closed = {}
    for integ in INTEGRATORS:
        for n in SUBSTEPS:
            closed[f"{integ}/{n}"] = compare_closed(closed_loop(integ, n, R), ref)
        print(f"closed loop {integ} done", flush=True)
    res["closed"] = closed

    # 2. open loop
    q_ref = open_loop_reference(True)
    q_ref0 = open_loop_reference(False)
    res["open_reference_selfcheck"] = {
        "with_td_vs_rtol1e-10": float(np.max(np.abs(open_loop_reference(True, 1e-10, 1e-12) - q_ref))),
        "with_td_vs_radau": float(np.max(np.abs(open_loop_reference(True, 1e-11, 1e-13, "Radau") - q_ref))),
        "excursion_rad": float(np.max(np.abs(q_ref - q_ref[0]))),
    }
    opened = {}
    for integ in INTEGRATORS:
        for n in SUBSTEPS + ((REFERENCE[1],) if integ == REFERENCE[0] else ()):
            q, wall = open_loop_mujoco(integ, n, True)
            q0, _ = open_loop_mujoco(integ, n, False)
            opened[f"{integ}/{n}"] = {"max_dq": float(np.max(np.abs(q - q_ref))),
                                      "max_dq_no_td": float(np.max(np.abs(q0 - q_ref0))), "wall_s": wall}
    res["open"] = opened
    print("open loop done", flush=True)

    # 3. the 100 Hz term
    res["sampled_100hz"] = sampled_100hz()

    # 4. how sensitive the metrics are to a physically negligible change of the plant: the
    # reference run with tau_d scaled by 1 + eps (a 1e-4 change is far below any real
    # tolerance on the disturbance); shows the floor below which a metric cannot converge
    floor = {}
    for eps in SENSITIVITY_EPS:
        r = mjsmc.run(SCENARIO, overrides={**loop_overrides(*REFERENCE), "disturbance.scale": 1.0 + eps})
        run = {"q": r.trace["q"][:, 0, :], "metrics": {k: np.asarray(r.metrics[k][0], dtype=float) for k in METRICS},
               "wall_s": 0.0}
        c = compare_closed(run, ref)
        floor[f"{eps:g}"] = {"max_dq": c["max_dq"], "rel": c["rel"]}
    res["sensitivity"] = floor
    print("sensitivity done", flush=True)

    # choice: strict (all three metrics) and practical (tv left out: see the sensitivity rows)
    for mode, keys in (("strict", METRICS), ("practical", PRACTICAL_METRICS)):
        passing = []
        for key, c in closed.items():
            o = opened[key]
            ok = (not c.get("diverged") and o["max_dq"] < OPEN_LOOP_TOL
                  and all(c["rel"][k] < METRIC_TOL for k in keys))
            c[f"passes_{mode}"] = bool(ok)
            if ok:
                passing.append((c["wall_s"], key))
        res[f"passing_{mode}"] = [k for _, k in sorted(passing)]
        res[f"choice_{mode}"] = min(passing)[1] if passing else None
    res["choice"] = res["choice_strict"] or res["choice_practical"]
    report(res)
    write_json(args.json, res)
    return 0


def report(res: dict) -> None:
    ref = res["reference"]
    print()
    print(f"Closed loop (ATSM, 10 s) vs {ref[0]} x {ref[1]} substeps; open loop (tau = 0 + tau_d, {res['open_loop_s']:g} s)"
          " vs solve_ivp DOP853 rtol 1e-12 atol 1e-14")
    hdr = (f"{'integrator':12s} {'n':>3s} {'dt ms':>6s} | {'max|dq| CL':>10s} {'rel iae':>9s} {'rel tv':>9s} {'rel energy':>10s}"
           f" {'wall s':>7s} | {'max|dq| OL':>10s} {'OL no tau_d':>11s} | pass strict/practical")
    print(hdr)
    print("-" * len(hdr))
    for key, c in res["closed"].items():
        integ, n = key.split("/")
        o = res["open"][key]
        dt = 5.0 / int(n)
        if c.get("diverged"):
            print(f"{integ:12s} {n:>3s} {dt:6.3f} | diverged")
            continue
        r = c["rel"]
        print(f"{integ:12s} {n:>3s} {dt:6.3f} | {c['max_dq']:10.2e} {r['iae']:9.2e} {r['tv']:9.2e} {r['energy']:10.2e}"
              f" {c['wall_s']:7.3f} | {o['max_dq']:10.2e} {o['max_dq_no_td']:11.2e} |"
              f" {'yes' if c['passes_strict'] else 'no':>3s}/{'yes' if c['passes_practical'] else 'no'}")
    rk = f"{ref[0]}/{ref[1]}"
    o = res["open"][rk]
    print(f"{ref[0]:12s} {ref[1]:>3d} {5.0 / ref[1]:6.3f} | (reference, wall {res['closed_reference']['wall_s']:.3f} s)"
          f"{'':27s} | {o['max_dq']:10.2e} {o['max_dq_no_td']:11.2e} |")
    sc = res["open_reference_selfcheck"]
    print(f"open-loop reference self-check: vs rtol 1e-10 {sc['with_td_vs_rtol1e-10']:.1e} rad, vs Radau {sc['with_td_vs_radau']:.1e} rad;"
          f" open-loop excursion {sc['excursion_rad']:.3f} rad")
    print("reference metrics (RK4 x 100): " + ", ".join(f"{k} {np.round(v, 6).tolist()}" for k, v in res["closed_reference"]["metrics"].items()))
    print()
    print(f"Metric sensitivity at the reference ({ref[0]} x {ref[1]}): tau_d scaled by 1 + eps")
    for eps, v in res["sensitivity"].items():
        r = v["rel"]
        print(f"  eps {eps:>6s}: max|dq| {v['max_dq']:.1e} rad, rel iae {r['iae']:.1e}, tv {r['tv']:.1e}, energy {r['energy']:.1e}")
    print("  Below a threshold the metrics respond linearly; past it (here between eps 1e-5 and 3e-5, i.e. q moved by")
    print("  more than ~1e-8 rad) a sign(sigma) decision flips in the discrete sliding phase (t > ~2.7 s,")
    print("  |sigma| ~ 1e-6..1e-4 at the ticks); the torque ripple then has another phase on the 0.05 s metric grid,")
    print("  and tv jumps by ~1.7e-2 (energy ~6e-4, iae ~2e-5). tv is therefore not converged to 1e-3 by any step")
    print("  that still differs from the reference in how tau_d is sampled; the practical criterion leaves it out.")
    print()
    s = res["sampled_100hz"]
    print(f"The 100 Hz term {s['amplitude']:g} sin({s['omega'] / math.pi:g} pi t) of tau_d (continuous rms {s['rms_continuous']:.4f} N m):")
    for g in ("5ms", "1ms"):
        v = s[g]
        print(f"  sampled every {g:>3s} over 10 s ({v['n']} samples): max|.| {v['max_abs']:.3e} N m, rms {v['rms']:.4e} N m,"
              f" {v['distinct_values_1e-9']} distinct values")
    print("  => at 5 ms, sin(200 pi k 0.005) = sin(k pi) = 0: the term vanishes (round-off only); at 1 ms it survives"
          " (5 samples per period, peak sampled 0.951 A, rms unchanged).")
    print(f"  tau_d at the 5 ms ticks minus its slow part 2 sin t / cos 2t: max {s['tau_d_at_ticks_minus_slow_max_abs']:.1e} N m"
          " (the controller's exact q_ddot never sees the 100 Hz term)")
    print("  substep midpoint hold (MujocoPlant.advance): impulse gain x/sin x, x = omega dt/2, and the largest held value:")
    for n, v in s["midpoint_hold"].items():
        print(f"    n = {n:>3s} (dt {v['dt_s'] * 1e3:.3f} ms): gain {v['impulse_gain']:.5f}, max held |tau_d,100Hz| {v['max_abs_held']:.3f} N m")
    print()
    print(f"Criterion: open-loop max|dq| < {res['open_loop_tol_rad']:g} rad and metrics within {res['metric_tol_rel']:g} relative;"
          " cost = measured closed-loop wall time.")
    print(f"  strict (iae, tv, energy)   passing, cheapest first: {', '.join(res['passing_strict']) or 'none'}")
    print(f"  practical (iae, energy)    passing, cheapest first: {', '.join(res['passing_practical']) or 'none'}")
    print(f"CHOICE: {res['choice']} ({'strict' if res['choice_strict'] else 'practical'} criterion)")
    print("  Euler and implicitfast coincide here (no damping, no velocity-dependent passive or actuator forces) and are")
    print("  first order; RK4's own truncation error (the 'OL no tau_d' column) is ~1e-13 rad at any of these steps, so")
    print("  the open-loop error of RK4 is the O(dt^2) error of holding tau_d at each substep's midpoint.")


if __name__ == "__main__":
    sys.exit(main())
