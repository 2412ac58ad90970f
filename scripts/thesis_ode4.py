"""Emulate the thesis's own simulation of section 5.4.2 to explain Table 5.2 deviations.

The thesis ran the whole closed loop in Simulink with ODE4 (classical fixed-step RK4) at
h = 0.005 s: plant (5.47), the controller's integrators (τ for the ATSM, ∫u_nom and ∫sign(s)
for Defoort) and the disturbance all evaluated at the RK4 stage times. mjsmc instead runs a
sampled-data controller at 200 Hz on a MuJoCo plant stepped every 0.5 ms. This script runs
the thesis-style continuous closed loop with the same controller laws (their pure ``rates`` /
``law`` methods) on the analytic model, with the Coriolis term as derived or as printed
(docs/thesis-notes.md 5-1), and prints the three beside the thesis's Table 5.2.

scipy has no fixed-step RK4 (its RK45 is adaptive), and ODE4's fixed stages are the point of
the emulation, so the 4-stage step is written out here.

Usage: cd /work/main && python scripts/thesis_ode4.py [--json]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

import mjsmc
from benchlib import case, plant_params
from mjsmc import metrics as mx
from mjsmc.plants.two_link import TwoLinkDynamics, TwoLinkParams
from mjsmc.reproduce import TABLES

H = 0.005
T_END = 10.0


class PrintedCoriolis(TwoLinkDynamics):
    """(5.47) exactly as printed: the second entry of C q̇ is h sin q2 q̇2² (thesis typo)."""

    def __init__(self, params: TwoLinkParams) -> None:
        super().__init__(params)
        self._h = params.m2 * params.l1 * params.l2

    def coriolis(self, q, qd):
        c = super().coriolis(q, qd).copy()
        c[:, 1] = self._h * np.sin(q[:, 1]) * qd[:, 1] ** 2
        return c


def simulate(controller: str, printed: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ODE4 closed loop; returns t, e (T, 2), τ (T, 2) at the major steps."""
    setup = case(controller=controller)   # the scenario's controller (period H), reference and τ_d
    assert setup.loop.control_period == H
    d, ref, dist, ctrl = setup.data[0], setup.signals.reference, setup.signals.disturbance, setup.controller
    actual_params = plant_params(d)
    plant = TwoLinkDynamics(actual_params)
    if printed:
        plant = PrintedCoriolis(actual_params)
    q0 = np.array([d["initial"]["q"]]); qd0 = np.array([d["initial"]["qdot"]])
    meas0 = {"q": q0, "qdot": qd0}
    tau0 = ctrl.reset(0.0, meas0, ref(0.0))

    # closed-loop state y = [q, q̇, controller states]
    if controller == "atsm":
        y = np.concatenate([q0[0], qd0[0], tau0[0], ctrl.B[0]])
    elif controller == "defoort":
        y = np.concatenate([q0[0], qd0[0], np.zeros(2), np.zeros(2)])
    else:
        y = np.concatenate([q0[0], qd0[0]])

    def torque_and_rates(t, y):
        q, qd = y[None, 0:2], y[None, 2:4]
        meas = {"q": q, "qdot": qd}
        r = ref(t)
        if controller == "atsm":
            tau, B = y[None, 4:6], y[None, 6:9]
            qdd = plant.forward_accel(q, qd, tau + dist(t))
            taudot, Bdot, _ = ctrl.rates(meas, r, tau, B, qdd)
            return tau, qdd, np.concatenate([taudot[0], Bdot[0]])
        if controller == "defoort":
            tau, zdot, wdot, _ = ctrl.law(meas, r, y[None, 4:6], y[None, 6:8])
            qdd = plant.forward_accel(q, qd, tau + dist(t))
            return tau, qdd, np.concatenate([zdot[0], wdot[0]])
        tau = ctrl._law(meas, r)
        return tau, plant.forward_accel(q, qd, tau + dist(t)), np.zeros(0)

    def f(t, y):
        _, qdd, extra = torque_and_rates(t, y)
        return np.concatenate([y[2:4], qdd[0], extra])

    n = int(round(T_END / H))
    ts = np.arange(n + 1) * H
    es, taus = np.empty((n + 1, 2)), np.empty((n + 1, 2))
    for k in range(n + 1):
        t = ts[k]
        tau, _, _ = torque_and_rates(t, y)
        es[k], taus[k] = y[0:2] - ref(t)[0], tau[0]
        if k == n:
            break
        k1 = f(t, y); k2 = f(t + H / 2, y + H / 2 * k1); k3 = f(t + H / 2, y + H / 2 * k2); k4 = f(t + H, y + H * k3)
        y = y + H / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ts, es, taus


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    spec = TABLES["5.2"]
    rows = []
    for _, c in spec.runs:
        ours = mjsmc.run("two-link", c).metrics
        emu = {}
        for printed in (False, True):
            t, e, u = simulate(c, printed)
            emu[printed] = mx.tracking_summary(t, e, u, grid=(0.0, 10.0, 0.05))
        for j, ch in enumerate(spec.channels):
            for m in spec.metrics:
                rows.append({"controller": c, "channel": ch, "metric": m, "ours": float(ours[m][0][j]),
                             "ode4": float(emu[False][m][j]), "ode4_printed_C": float(emu[True][m][j]),
                             "thesis": spec.thesis[("two-link", c, ch, m)]})
    if args.json:
        print(json.dumps(rows))
        return
    print(f"{'controller':<9}{'channel':<9}{'metric':<8}{'mjsmc':>10}{'ODE4':>10}{'ODE4,C(5.47)':>14}{'thesis':>10}")
    for r in rows:
        print(f"{r['controller']:<9}{r['channel']:<9}{r['metric']:<8}{r['ours']:>10.2f}{r['ode4']:>10.2f}"
              f"{r['ode4_printed_C']:>14.2f}{r['thesis']:>10.2f}")


if __name__ == "__main__":
    main()
