"""Every scenario with every controller runs finite and deterministic; every MJCF steps cleanly."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import mjsmc
from mjsmc.paths import models_dir
from mjsmc.scenarios import SCENARIOS

# every scenario with its default controller in the quick subset (-m "not slow"); the other pairs are slow
CASES = [pytest.param(s.name, c, marks=() if c == s.default_controller else pytest.mark.slow)
         for s in SCENARIOS.values() for c in s.controllers]


@pytest.mark.parametrize("scenario, controller", CASES)
def test_every_scenario_controller_pair_is_finite_and_deterministic(scenario, controller):
    a = mjsmc.run(scenario, controller, overrides={"loop.duration": 1.0})
    b = mjsmc.run(scenario, controller, overrides={"loop.duration": 1.0})
    assert len(a.trace) == round(a.data["loop"]["control_rate"]) + 1   # 1 s at the scenario's rate
    for k, v in a.trace.signals.items():
        assert np.all(np.isfinite(v)), k
        assert np.array_equal(v, b.trace[k]), k
    for k, v in a.metrics.items():
        assert np.all(np.isfinite(v)), k


@pytest.mark.parametrize("path", sorted(models_dir().glob("*.xml")), ids=lambda p: p.name)
def test_every_model_steps_without_mujoco_warnings(path):
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    d.qpos[:] = rng.uniform(-1, 1, m.nq)
    d.ctrl[:] = rng.uniform(-1, 1, m.nu)
    for _ in range(2000):
        mujoco.mj_step(m, d)
    warnings = {k: d.warning[v].number for k, v in mujoco.mjtWarning.__members__.items() if k != "mjNWARNING"}
    assert not any(warnings.values()), warnings
    assert np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))


def test_model_headers_say_what_they_reproduce():
    for path in models_dir().glob("*.xml"):
        head = path.read_text()[:3000]
        assert "Table" in head and "units" in head.lower(), path.name


def test_triple_integrator_batch_members_equal_single_runs():
    members = [{"initial.x": [1.0, 0.0, -1.0]}, {"initial.x": [0.5, 0.2, 0.0]}, {"plant.a": 5.0}]
    o = {"loop.duration": 1.0}
    batch = mjsmc.run_batch("triple-integrator", "atsm", members=members, overrides=o)
    for i, m in enumerate(members):
        single = mjsmc.run("triple-integrator", "atsm", overrides={**o, **m})
        for k, v in single.trace.signals.items():
            assert np.array_equal(v[:, 0], batch.trace[k][:, i]), (i, k)
