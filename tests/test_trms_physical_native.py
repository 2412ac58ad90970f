"""The trms-physical variant's thrusts and rotor motor torques, native (forces.c kinds 5, 6)."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from mjsmc import native
from mjsmc.plants import trms


def test_native_forces_equal_their_printed_formulas_at_random_states() -> None:
    p = trms.ACTUAL
    m = trms.build_model(p, variant="trms-physical", saturation=True)
    native.install()
    d = mujoco.MjData(m)
    act = {m.actuator(i).name: i for i in range(m.nu)}
    rng = np.random.default_rng(3)
    for _ in range(20):
        d.qpos[:] = rng.uniform(-1, 1, m.nq)
        d.qvel[:] = rng.uniform(-200, 200, m.nv)
        d.act[:] = rng.uniform(-0.6, 0.6, m.na)
        d.ctrl[:2] = rng.uniform(-2, 2, 2)                      # beyond the range: clamped, as MuJoCo does
        mujoco.mj_forward(m, d)
        u_h, u_v = np.clip(d.ctrl[0], *trms.U_H_RANGE), np.clip(d.ctrl[1], *trms.U_V_RANGE)
        x5, x6 = d.act[0], d.act[1]
        w_main, w_tail, pitch = d.qvel[2], d.qvel[3], d.qpos[1]
        expect = {
            "q_yaw": p.l_t * p.S_f * trms.F_h(w_tail) * math.cos(pitch),
            "q_pitch": p.l_m * p.S_f * trms.F_v(w_main),
            "q_main": p.j_mr * (trms.domega_m(x6) * (u_v - x6) / p.T_mr
                                + (trms.omega_m(x6) - w_main) / trms.ROTOR_TRACKING_TIME),
            "q_tail": p.j_tr * (trms.domega_t(x5) * (u_h - x5) / p.T_tr
                                + (trms.omega_t(x5) - w_tail) / trms.ROTOR_TRACKING_TIME),
        }
        for name, value in expect.items():
            assert math.isclose(d.actuator_force[act[name]], value, rel_tol=1e-12, abs_tol=1e-15), name


def _open_loop(h: float, t_end: float = 2.0) -> np.ndarray:
    plant = trms.make_plant(variant="trms-physical", substeps=int(round(t_end / h)), timestep=h)
    plant.apply(np.array([[0.3, 0.6]]))
    plant.advance(0.0, None)
    return plant.measure(t_end)["q"][0]


def test_physical_variant_self_converges_at_fourth_order() -> None:
    runs = [_open_loop(h) for h in (0.002, 0.001, 0.0005)]
    d1, d2 = np.abs(runs[0] - runs[1]).max(), np.abs(runs[1] - runs[2]).max()
    assert d2 < 1e-9
    assert 3.5 <= math.log2(d1 / d2) <= 4.5, (d1, d2)


def test_physical_plant_commands_only_the_two_motor_inputs() -> None:
    plant = trms.make_plant(variant="trms-physical")
    assert plant.nu == 2 and plant.model.nu == 6 and plant.native
