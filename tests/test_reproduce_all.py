"""``mjsmc reproduce all``: every table's runs planned together, each distinct run made once (on a
process pool), and each table's rows, figures and recordings exactly as ``reproduce TABLE`` makes them."""

from __future__ import annotations

import functools
import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import mjsmc.reproduce as rp
from mjsmc.cli import main
from mjsmc.errors import ConfigError, DivergenceError
from mjsmc.figures import FIGURES, figure_paths
from mjsmc.reproduce import TABLES, format_table, plan_all, reproduce, reproduce_all, table_keys

SHORT = {"loop.duration": 1.0}
CHEAP = ["6.4", "4.4", "4.3"]         # 4.3 and 4.4 share their six TRMS runs; given out of chapter order


def test_the_plan_makes_each_distinct_run_once():
    plan = plan_all()
    assert plan.keys == tuple(table_keys())
    pairs = {r for spec in TABLES.values() for r in spec.runs}
    assert set(plan.runs) == pairs and len(plan.runs) == len(pairs) == 36
    assert plan.total == sum(len(spec.runs) for spec in TABLES.values()) == 43
    assert set(plan.needs["4.3"]) == set(plan.needs["4.4"]) and len(plan.needs["4.3"]) == 6
    assert plan.shared("4.3") == plan.shared("4.4") == 6 and plan.shared("4.2") == 1 and plan.shared("5.2") == 0
    assert all(plan.needs[k] == TABLES[k].runs for k in plan.keys)
    assert all(c > 0 for c in plan.cost.values())
    longest = max(plan.runs, key=plan.cost.get)
    assert longest[0].startswith("vtol")          # 30 s at 1 kHz: scheduled first
    with_plots = plan_all(plots=True)
    assert len(with_plots.runs) == 37 and with_plots.total == 44      # + the figure-only trms-disturbance
    assert ("trms-disturbance", "asmc") in with_plots.needs["4.2"]


def test_a_subset_is_planned_in_chapter_order_and_bad_input_fails_at_planning():
    assert plan_all(["6.4", "3.4", "6.4"]).keys == ("3.4", "6.4")
    with pytest.raises(ConfigError, match="unknown table 'nope'"):
        plan_all(["nope"])
    with pytest.raises(ConfigError, match="plant.nope"):
        plan_all(["6.4"], overrides={"plant.nope": 1})


def test_a_figure_file_is_one_figure_whichever_table_draws_it():
    """reproduce all draws a figure several tables share once: sound only if its file name means one figure."""
    by_name = {}
    for specs in FIGURES.values():
        for spec in specs:
            assert by_name.setdefault(spec.filename, spec) == spec, spec.filename
    assert len(by_name) == 52 and sum(map(len, FIGURES.values())) == 58


@pytest.mark.slow
@pytest.mark.parametrize("jobs", [1, pytest.param(2, marks=pytest.mark.subprocess)])     # 2: a spawn pool
def test_rows_equal_reproduce_of_each_table_whatever_the_jobs(jobs, tmp_path):
    lines = []
    out = reproduce_all(CHEAP, jobs=jobs, overrides=SHORT, rrd_dir=tmp_path / "rrd", progress=lines.append)
    assert list(out) == ["4.3", "4.4", "6.4"]                    # chapter order
    for key, rows in out.items():
        assert json.dumps(rows) == json.dumps(reproduce(key, overrides=SHORT)), key
    assert len(lines) == 3 and sorted(line.split()[1] for line in lines) == ["4.3", "4.4", "6.4"]
    assert [line.split()[0] for line in lines] == ["[1/3]", "[2/3]", "[3/3]"]
    assert any(line.startswith(("[1/3] 4.3 done (6 runs, 6 shared)", "[2/3] 4.3 done (6 runs, 6 shared)",
                                "[3/3] 4.3 done (6 runs, 6 shared)")) for line in lines)
    names = sorted(p.name for p in (tmp_path / "rrd").iterdir())     # one recording per distinct run
    assert names == sorted(f"{s}-{c}.rrd" for s, c in plan_all(CHEAP).runs) and len(names) == 10


@pytest.mark.slow
def test_figures_are_the_single_tables_figures(tmp_path):
    pytest.importorskip("matplotlib")
    keys = ["4.2", "4.3"]                        # share Figs. 4.2 and 4.3; 4.2 has a figure-only run
    reproduce_all(keys, jobs=1, overrides=SHORT, plots_dir=tmp_path / "all")
    for key in keys:
        reproduce(key, overrides=SHORT, plots_dir=tmp_path / key)
    single = {p.name: p.read_bytes() for key in keys for p in (tmp_path / key).iterdir()}
    together = {p.name: p.read_bytes() for p in (tmp_path / "all").iterdir()}
    assert together == single and len(together) == 5
    assert set(together) == {p.name for key in keys for p in figure_paths(key, tmp_path)}


def _short_all(monkeypatch, keys):
    """The CLI's reproduce all on ``keys`` with short runs (the CLI itself always runs every table)."""
    monkeypatch.setattr(rp, "reproduce_all", functools.partial(rp.reproduce_all, keys, overrides=SHORT))


@pytest.mark.slow
def test_cli_prints_each_table_as_reproduce_does_and_a_progress_line_per_table(monkeypatch, capsys):
    _short_all(monkeypatch, CHEAP)
    keys = ["4.3", "4.4", "6.4"]
    single = {k: reproduce(k, overrides=SHORT) for k in keys}
    assert main(["reproduce", "all", "--jobs", "1"]) == 0
    out, err = capsys.readouterr()
    assert out == "\n\n".join(format_table(k, single[k]) for k in keys) + "\n"
    lines = err.splitlines()
    assert len(lines) == 3 and all(" done (" in line for line in lines)
    assert main(["reproduce", "all", "--jobs", "1", "--json"]) == 0
    out, err = capsys.readouterr()
    assert list(json.loads(out)) == keys and len(err.splitlines()) == 3
    assert out == json.dumps(single) + "\n"        # each rows list as `reproduce TABLE --json` prints it


@pytest.mark.parametrize("jobs", ["0", "-1", "1.5", "two", ""])
def test_bad_jobs_is_one_line_exit_2_before_anything(jobs, monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(rp, "_run_case", lambda *a: pytest.fail("ran"))
    args = ["reproduce", "all", "--jobs", jobs, "--plots", str(tmp_path / "p"), "--rrd-dir", str(tmp_path / "r")]
    assert main(args) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and "--jobs must be a positive integer, got" in err and jobs in err
    assert not any(tmp_path.iterdir())


def test_jobs_is_for_all_only_and_an_unknown_table_keeps_its_line(capsys):
    assert main(["reproduce", "6.4", "--jobs", "2"]) == 2
    assert capsys.readouterr().err == "mjsmc: error: --jobs applies to reproduce all only\n"
    assert main(["reproduce", "nope", "--jobs", "2"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("mjsmc: error: unknown table 'nope'; reproducible: 3.4, 4.2")
    with pytest.raises(ConfigError, match="--jobs must be a positive integer, got 0"):
        reproduce_all(["6.4"], jobs=0)


def test_a_worker_s_divergence_is_raised_here_with_its_message():
    state = {"q": np.array([1.0, np.nan])}
    expected = str(DivergenceError(1.5, 0, state, "non-finite state"))
    out = pickle.loads(pickle.dumps((None, ("diverged", 1.5, 0, state, "non-finite state"))))
    with pytest.raises(DivergenceError) as exc:
        rp._unwrap(out)
    assert str(exc.value) == expected


@pytest.mark.slow
@pytest.mark.subprocess
@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="reads a process's children from /proc")
def test_ctrl_c_stops_the_pool_with_one_line():
    """Ctrl-C on a terminal signals the whole process group: the parent and its pool workers."""
    proc = subprocess.Popen([sys.executable, "-m", "mjsmc.cli", "reproduce", "all", "--jobs", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    children = Path(f"/proc/{proc.pid}/task/{proc.pid}/children")
    deadline = time.monotonic() + 120
    while len(children.read_text().split()) < 3:      # the resource tracker and both workers
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    time.sleep(1.0)                                    # past the submission (SIGINT ignored meanwhile)
    os.killpg(proc.pid, signal.SIGINT)
    try:
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, stderr
    assert stdout == "" and stderr == "mjsmc: reproduce all interrupted\n"
