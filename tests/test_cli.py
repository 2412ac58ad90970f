"""The command line: output shapes, and one clear line with exit 2 for every bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mjsmc.cli import main


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_run_json_has_the_documented_fields(capsys):
    code, out, _ = _run(capsys, "run", "two-link", "--duration", "0.5", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["scenario"] == "two-link" and d["controller"] == "atsm"   # the proposed controller by default
    for k in ("iae", "tv", "energy"):
        assert len(d["metrics"][k]) == 2
    assert len(d["final_error"]) == 2 and d["wall_s"] > 0


def test_run_prints_a_metrics_table(capsys):
    code, out, _ = _run(capsys, "run", "two-link", "--controller", "defoort", "--duration", "0.2", "--control-rate", "1000")
    assert code == 0 and "iae" in out and "joint-2" in out


def test_list_names_scenarios_controllers_and_tables(capsys):
    code, out, _ = _run(capsys, "list")
    assert code == 0
    for word in ("two-link", "triple-integrator", "atsm", "feng", "defoort", "5.2"):
        assert word in out


@pytest.mark.parametrize("argv, names", [
    (["run", "nope"], "'nope'"),
    (["run", "two-link", "--controller", "pid"], "'pid'"),
    (["run", "two-link", "--set", "plant.mass=2"], "plant.mass"),
    (["run", "two-link", "--set", "plant.m2=-1"], "plant.m2"),
    (["run", "two-link", "--set", "plant.l1=0"], "plant.l1"),
    (["run", "two-link", "--set", "nominal.m1=0"], "nominal.m1"),
    (["run", "two-link", "--set", "controller.p=4"], "controller.p"),
    (["run", "two-link", "--set", "controller.q=7"], "p/q"),
    (["run", "two-link", "--set", "controller.p=7"], "p/q"),
    (["run", "two-link", "--set", "controller.K=-1"], "controller.K"),
    (["run", "two-link", "--set", "plant.m2"], "plant.m2"),
    (["run", "two-link", "--set", "plant.m2=[1,"], "[1,"),
    (["run", "two-link", "--set", "plant.m2=__import__('os').system('true')"], "__import__"),
    (["run", "two-link", "--set", "initial.q=[1,2,3]"], "initial.q"),
    (["run", "two-link", "--control-rate", "300"], "300"),
    (["run", "two-link", "--duration", "-1"], "-1"),
    (["run", "two-link", "--set", "controller.tau0=big"], "big"),
    (["run", "two-link", "--set", "controller.derivative=magic"], "magic"),
    (["run", "triple-integrator", "--set", "controller.c=[0,0,0]"], "cᵀB"),
    (["reproduce", "9.9"], "9.9"),
    (["frobnicate"], "frobnicate"),
])
def test_bad_input_gives_one_line_naming_it_and_exit_2(capsys, argv, names):
    code, out, err = _run(capsys, *argv)
    assert code == 2
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert names in lines[0] and "Traceback" not in err


def test_singular_nominal_inertia_is_rejected(capsys):
    code, _, err = _run(capsys, "run", "two-link", "--set", "nominal.J1=0", "--set", "nominal.J2=0",
                        "--set", "nominal.m2=1e-300", "--set", "nominal.m1=1e-300")
    assert code == 2 and "singular" in err


def test_diverging_run_names_time_and_state_and_exits_1(capsys, tmp_path):
    rrd = tmp_path / "div.rrd"
    code, _, err = _run(capsys, "run", "two-link", "--set", "controller.K=1e5", "--rrd", str(rrd))
    assert code == 1
    assert "diverged at t=" in err and "q=" in err and "Traceback" not in err
    from mjsmc.record import read_series

    assert read_series(rrd)["q"][1].shape[0] >= 1    # the recording was closed and holds the rows up to the failure


@pytest.mark.slow
def test_reproduce_json_rows_have_ours_beside_thesis(capsys, reproduce_shares_runs):
    code, out, _ = _run(capsys, "reproduce", "5.2", "--json")
    assert code == 0
    rows = json.loads(out)["rows"]
    assert len(rows) == 3 * 2 * 3
    assert {r["controller"] for r in rows} == {"atsm", "feng", "defoort"}
    for r in rows:
        assert set(r) >= {"controller", "channel", "metric", "ours", "thesis"}
        assert r["ours"] > 0 and np.isfinite(r["ours"])


@pytest.mark.slow
@pytest.mark.xdist_group("vtol-thesis-runs")      # test_vtol_control.py makes four of its five runs
def test_reproduce_4_5_prints_figure_quantities_without_thesis_values(capsys, reproduce_shares_runs):
    code, out, _ = _run(capsys, "reproduce", "4.5", "--json")
    assert code == 0
    rows = json.loads(out)["rows"]
    assert {r["scenario"] for r in rows} == {"vtol", "vtol-mismatch", "vtol-physical"}
    assert {r["controller"] for r in rows} == {"asmc", "smc1"}
    assert {r["metric"] for r in rows} == {"settling_time", "settling_band", "peak_u", "tv"}
    assert all(r["thesis"] is None and r["rel_diff"] is None for r in rows)
    assert all(r["ours"] is None or np.isfinite(r["ours"]) for r in rows)
