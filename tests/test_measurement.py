"""The measurement spec: a controller reads exactly the signals its scenario declares."""

from __future__ import annotations

import numpy as np
import pytest

from mjsmc.cli import main
from mjsmc.controllers.base import Controller
from mjsmc.loop import run_loop
from mjsmc.measurement import Measurement, UndeclaredMeasurement
from mjsmc.scenarios import SCENARIOS


class Reader(Controller):
    """Zero torque; from tick ``at`` on it reads ``key`` and records what it was given."""

    def __init__(self, dt: float, key: str, at: int = 0) -> None:
        super().__init__(dt)
        self.key, self.at, self.ticks, self.seen = key, at, 0, None

    def reset(self, t, meas, ref):
        self.seen = set(meas)
        return np.zeros((meas["q"].shape[0], 2))

    def update(self, t, meas, ref):
        if self.ticks >= self.at:
            meas[self.key]
        self.ticks += 1
        return np.zeros((meas["q"].shape[0], 2))


def _with(controller, **over):
    from dataclasses import replace

    setup = SCENARIOS["two-link"].setup(None, "atsm", {"loop.duration": 0.1, **over})
    return replace(setup, controller=controller)


def test_a_controller_gets_exactly_the_declared_signals():
    c = Reader(0.005, "q")
    run_loop(_with(c))
    assert c.seen == {"q", "qdot", "qddot"}
    c = Reader(0.005, "q")
    run_loop(_with(c, **{"sensors.exact_derivative": False}))
    assert c.seen == {"q", "qdot"}


def test_reading_an_undeclared_signal_names_it_and_keeps_the_trace_up_to_that_tick():
    with pytest.raises(UndeclaredMeasurement, match=r"'act'.*available: q, qdot, qddot.*tick 3") as exc:
        run_loop(_with(Reader(0.005, "act", at=3)))
    assert len(exc.value.trace) == 3            # ticks 0, 1, 2 were run and recorded
    assert np.all(np.isfinite(exc.value.trace["q"]))


def test_without_an_exact_derivative_sensor_the_atsm_cannot_read_the_true_acceleration(capsys):
    assert main(["run", "two-link", "--duration", "0.1", "--set", "sensors.exact_derivative=False"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'qddot'" in err[0] and "sensors.exact_derivative is off" in err[0]
    # a realisable derivative source needs no such sensor
    assert main(["run", "two-link", "--duration", "0.1", "--set", "sensors.exact_derivative=False",
                 "--set", "controller.derivative=nominal"]) == 0


def test_the_measurement_passes_the_arrays_themselves():
    q = np.ones((2, 2))
    m = Measurement({"q": q, "secret": q}, ("q", "qdot"), "here")
    assert m["q"] is q and set(m) == {"q"} and m.get("secret") is None
    with pytest.raises(UndeclaredMeasurement, match="here: the controller read 'secret'"):
        m["secret"]


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_every_scenario_declares_what_its_controllers_read_and_nothing_the_plant_does_not_measure(name):
    scn = SCENARIOS[name]
    setup = scn.setup(None, None, {})
    measured = set(setup.plant.measure(0.0))
    assert set(setup.measurements) <= measured
    assert scn.data["sensors"] == {"exact_derivative": True}        # the thesis's assumption, every case
