"""Experiment files: a TOML file runs, compares and sweeps exactly as the equivalent command line."""

from __future__ import annotations

import json
import sqlite3

import numpy as np
import pytest

import mjsmc
from mjsmc.cli import main
from mjsmc.errors import ConfigError
from mjsmc.experiment import load_experiment
from mjsmc.sweep.db import ResultsDB

RUN = '''scenario = "two-link"
controller = "feng"

[set]
"loop.duration" = 0.5
plant = { m2 = 2.4, b1 = 0.1 }
"initial.q" = [0.1, 2.4]
'''

SWEEP = '''scenario = "triple-integrator"
controllers = ["atsm"]

[set]
"loop.duration" = 0.2

[sweep]
grid = ["plant.a=5:9:3"]
'''


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def _json_without_wall(out: str) -> dict:
    d = json.loads(out)
    d.pop("wall_s")
    return d


def test_a_file_run_equals_the_command_line_bit_for_bit(tmp_path, capsys):
    path = _write(tmp_path, "run.toml", RUN)
    exp = load_experiment(path)
    assert exp.overrides == {"loop.duration": 0.5, "plant.m2": 2.4, "plant.b1": 0.1, "initial.q": [0.1, 2.4]}
    a = mjsmc.run(exp.scenario, exp.controllers[0], exp.overrides)
    b = mjsmc.run("two-link", "feng", {"loop.duration": 0.5, "plant.m2": 2.4, "plant.b1": 0.1, "initial.q": [0.1, 2.4]})
    for key, v in a.trace.signals.items():
        assert np.array_equal(v, b.trace[key]), key
    assert main(["run", str(path), "--json"]) == 0
    from_file = _json_without_wall(capsys.readouterr().out)
    assert main(["run", "two-link", "--controller", "feng", "--set", "loop.duration=0.5", "--set", "plant.m2=2.4",
                 "--set", "plant.b1=0.1", "--set", "initial.q=[0.1,2.4]", "--json"]) == 0
    assert from_file == _json_without_wall(capsys.readouterr().out)


def test_the_command_line_applies_on_top_of_the_file(tmp_path, capsys):
    path = _write(tmp_path, "run.toml", RUN)
    assert main(["run", str(path), "--set", "plant.m2=1.5", "--controller", "atsm", "--json"]) == 0
    top = _json_without_wall(capsys.readouterr().out)
    assert main(["run", "two-link", "--set", "loop.duration=0.5", "--set", "plant.m2=1.5", "--set", "plant.b1=0.1",
                 "--set", "initial.q=[0.1,2.4]", "--json"]) == 0
    assert top == _json_without_wall(capsys.readouterr().out)


@pytest.mark.parametrize("text, names", [
    ('scenario = "two-link"\ncolour = "red"\n', "unknown key 'colour'"),
    ('scenario = "two-link"\n[set]\n"plant.m3" = 1.0\n', "'plant.m3'"),
    ('scenario = "two-link"\n[set]\nplant = { m2 = "heavy" }\n', "plant.m2"),
    ('scenario = "two-link"\n[set]\n"loop.noise_pos" = -1\n', "loop.noise_pos"),
    ('scenario = "two-arm"\n', "two-arm"),
    ('scenario = "two-link"\ncontroller = "pid"\n', "'pid'"),
    ('scenario = "two-link\n', "not valid TOML"),
    ('controller = "atsm"\n', "needs scenario"),
    ('scenario = "two-link"\n[sweep]\ngrid = ["plant.m2=1:2:2"]\n', "mjsmc sweep"),
])
def test_a_bad_file_is_one_line_naming_the_value_and_exit_2(tmp_path, capsys, text, names):
    path = _write(tmp_path, "bad.toml", text)
    assert main(["run", str(path), "--set", "loop.duration=0.1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and names in err[0]


def test_a_missing_file_is_one_line(tmp_path, capsys):
    assert main(["run", str(tmp_path / "none.toml")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_a_sweep_file_runs_like_the_command_line_resumes_and_stores_its_text(tmp_path, capsys):
    path = _write(tmp_path, "sweep.toml", SWEEP)
    out_f, out_c = tmp_path / "f.sqlite", tmp_path / "c.sqlite"
    assert main(["sweep", str(path), "--out", str(out_f), "--workers", "1", "--quiet"]) == 0
    assert "3 runs run, 0 already" in capsys.readouterr().out
    assert main(["sweep", "triple-integrator", "--controller", "atsm", "--set", "loop.duration=0.2",
                 "--grid", "plant.a=5:9:3", "--out", str(out_c), "--workers", "1", "--quiet"]) == 0
    capsys.readouterr()
    with ResultsDB(out_f, create=False) as f, ResultsDB(out_c, create=False) as c:
        rf, rc = f.rows(), c.rows()
        sweeps = f.sweeps()
    assert [(r["run_key"], r["metrics"]) for r in rf] == [(r["run_key"], r["metrics"]) for r in rc]
    assert sweeps[0]["spec"]["experiment"]["text"] == SWEEP
    assert main(["sweep", str(path), "--out", str(out_f), "--workers", "1", "--quiet"]) == 0
    assert "0 runs run, 3 already" in capsys.readouterr().out


def test_a_sweep_file_refuses_axes_on_the_command_line_and_an_output_over_itself(tmp_path, capsys):
    path = _write(tmp_path, "sweep.toml", SWEEP)
    assert main(["sweep", str(path), "--grid", "plant.a=1,2", "--out", str(tmp_path / "s.sqlite")]) == 2
    assert "gives the sweep" in capsys.readouterr().err
    assert main(["sweep", str(path), "--out", str(path)]) == 2
    assert "experiment file itself" in capsys.readouterr().err
    assert path.read_text() == SWEEP
    with pytest.raises(sqlite3.Error):
        sqlite3.connect(f"file:{path}?mode=ro", uri=True).execute("SELECT 1 FROM runs")


def test_a_compare_file_takes_its_controllers(tmp_path, capsys):
    path = _write(tmp_path, "cmp.toml", 'scenario = "two-link"\ncontrollers = ["atsm", "feng"]\n'
                                        '[set]\n"loop.duration" = 0.3\n')
    assert main(["compare", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["controllers"] == ["atsm", "feng"]


def test_a_file_may_not_give_a_key_twice(tmp_path):
    path = _write(tmp_path, "twice.toml", 'scenario = "two-link"\n[set]\n"plant.m2" = 1.0\nplant = { m2 = 2.0 }\n')
    with pytest.raises(ConfigError, match="twice"):
        load_experiment(path)
