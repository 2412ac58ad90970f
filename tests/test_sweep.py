"""Parameter sweeps: specifications, batched execution, divergence masking, the results file
(resume after kill -9, Ctrl-C), local pool and Ray backends, replay, and the CLI."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import mjsmc
from mjsmc.cli import main
from mjsmc.errors import ConfigError
from mjsmc.loop import LoopConfig, simulate
from mjsmc.signals import ConstantReference
from mjsmc.statespace import StateSpacePlant
from mjsmc.sweep import make_spec, parse_grid, run_sweep
from mjsmc.sweep.db import ResultsDB
from mjsmc.sweep.execute import plan_units
from mjsmc.sweep.progress import Progress

REPO = Path(__file__).resolve().parents[1]
SHORT = {"loop.duration": 1.0}


def _cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# --- specifications ---------------------------------------------------------------------------

def test_grid_axis_gives_n_values_from_start_to_stop_inclusive():
    a = parse_grid("plant.m2=0.6:3.6:4")
    assert a.key == "plant.m2" and a.values == (0.6, 1.6, 2.6, 3.6)
    assert parse_grid("loop.delay_ticks=0:4:3").values == (0, 2, 4)          # integers stay integers
    assert parse_grid("plant.m1=0.3,0.5").values == (0.3, 0.5)


def test_grid_sweep_is_the_cartesian_product_for_every_controller():
    spec = make_spec("two-link", ["atsm", "feng"], base=SHORT, grid=["plant.m1=0.2:0.4:2", "plant.m2=1:3:3"])
    pts = spec.points()
    assert len(pts) == 6 and {(p["plant.m1"], p["plant.m2"]) for p in pts} == \
        {(m1, m2) for m1 in (0.2, 0.4) for m2 in (1.0, 2.0, 3.0)}
    runs = spec.runs()
    assert len(runs) == 12 and len({r.key for r in runs}) == 12
    assert [r.point for r in runs[:6]] == [r.point for r in runs[6:]]        # paired points
    assert all(r.overrides["loop.duration"] == 1.0 for r in runs)


def test_random_draws_are_reproducible_and_follow_their_distributions():
    def draw(seed, dist, n=4000):
        spec = make_spec("two-link", ["atsm"], random=[f"plant.m2={dist}"], samples=n, seed=seed)
        return np.array([p["plant.m2"] for p in spec.points()])

    u = draw(1, "uniform(0.6,3.6)")
    np.testing.assert_array_equal(u, draw(1, "uniform(0.6,3.6)"))
    assert not np.array_equal(u, draw(2, "uniform(0.6,3.6)"))
    assert u.min() >= 0.6 and u.max() < 3.6
    # the mean of n uniform draws is within 5 standard errors of the true mean
    assert abs(u.mean() - 2.1) < 5 * (3.0 / np.sqrt(12)) / np.sqrt(u.size)
    lg = np.log(draw(3, "loguniform(0.1,10)"))
    assert lg.min() >= np.log(0.1) and lg.max() < np.log(10)
    assert abs(lg.mean()) < 5 * (np.log(100) / np.sqrt(12)) / np.sqrt(lg.size)
    nm = draw(4, "normal(1.2,0.1)")
    # the sample standard deviation of n normal draws has standard error σ/√(2(n − 1))
    assert abs(nm.mean() - 1.2) < 5 * 0.1 / np.sqrt(nm.size) and abs(nm.std() - 0.1) < 5 * 0.1 / np.sqrt(2 * (nm.size - 1))


@pytest.mark.parametrize("argv, needle", [
    (["--grid", "plant.mass=1:2:3"], "plant.mass"),                    # unknown key
    (["--grid", "plant.m2=1:2:0"], "empty range"),
    (["--grid", "plant.m2=1:2"], "START:STOP:N"),
    (["--grid", "plant.m2=1:x:3"], "'x'"),
    (["--random", "plant.m2=uniform(1,2)", "--samples", "-3"], "-3"),
    (["--random", "plant.m2=uniform(1,2)"], "--samples"),
    (["--random", "plant.m2=gamma(1,2)", "--samples", "3"], "gamma"),
    (["--random", "plant.m2=uniform(2,1)", "--samples", "3"], "(2, 1)"),
    (["--random", "plant.m2=loguniform(0,1)", "--samples", "3"], "lo > 0"),
    (["--grid", "plant.m2=1:2:3", "--random", "plant.m1=uniform(1,2)", "--samples", "2"], "not both"),
    ([], "nothing to sweep"),
    (["--grid", "plant.m2=1:2:3", "--controller", "atsm,nope"], "'nope'"),
    (["--grid", "plant.m2=1:2:3", "--workers", "0"], "--workers"),
    (["--grid", "plant.m2=1:2:3", "--backend", "slurm"], "slurm"),
    (["--grid", "plant.m2=1:2:3", "--batch", "0"], "--batch"),
    (["--grid", "plant.m2=1:2:3", "--address", "127.0.0.1:6379"], "--address"),
    (["--grid", "controller.K=1:2:3", "--controller", "atsm,feng"], "one controller"),
])
def test_bad_sweep_specifications_give_one_line_and_exit_2(capsys, tmp_path, argv, needle):
    code, out, err = _cli(capsys, "sweep", "two-link", "--out", str(tmp_path / "s.sqlite"), "--quiet", *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("mjsmc: error:") and needle in err
    assert not (tmp_path / "s.sqlite").exists()        # checked before the results file is made


def test_sweep_tools_reject_a_missing_file_and_an_unknown_row(capsys, tmp_path):
    code, _, err = _cli(capsys, "sweep", "replay", str(tmp_path / "none.sqlite"), "3")
    assert code == 2 and "none.sqlite" in err
    ResultsDB(tmp_path / "e.sqlite").close()
    code, _, err = _cli(capsys, "sweep", "replay", str(tmp_path / "e.sqlite"), "3")
    assert code == 2 and "id 3" in err


def test_units_group_what_can_be_batched_and_split_for_the_workers():
    spec = make_spec("two-link", ["atsm", "feng"], base=SHORT, grid=["plant.m2=1:4:8"])
    units = plan_units(spec.scenario, spec.runs(), batch_size=3, workers=2)
    assert sorted(u.size for u in units) == [2, 2, 3, 3, 3, 3]              # 8 = 3 + 3 + 2 per controller
    assert all(len({dict(u.common).get("loop.duration")} ) == 1 for u in units)
    spec2 = make_spec("two-link", ["atsm"], base=SHORT, grid=["loop.control_rate=200,400"])
    assert [u.size for u in plan_units(spec2.scenario, spec2.runs(), 64, 1)] == [1, 1]   # not batchable


# --- execution ----------------------------------------------------------------------------------

def _metrics_of(path):
    with ResultsDB(path, create=False) as db:
        return {r["run_key"]: (r["controller"], r["params"], r["metrics"], r["diverged"], r["diverged_at"])
                for r in db.rows()}


@pytest.mark.slow
def test_sweep_rows_equal_single_runs_bit_for_bit(tmp_path):
    spec = make_spec("two-link", ["atsm", "defoort"], base=SHORT, grid=["plant.m2=0.6:3.6:3", "initial.q=0.0,0.3"])
    run_sweep(spec, tmp_path / "s.sqlite", workers=1, progress=False)
    with ResultsDB(tmp_path / "s.sqlite", create=False) as db:
        rows = db.rows()
    assert len(rows) == 12
    for r in rows[::5]:
        single = mjsmc.run("two-link", r["controller"], r["overrides"])
        for name in ("iae", "tv", "energy", "max_error_after_transient"):
            assert r["metrics"][name] == single.metrics[name][0].tolist()


def test_a_diverged_member_is_masked_with_its_time_and_the_others_run_undisturbed():
    """ẋ = a x from x(0) = 1: the a = 20 member's measured ẋ = 20 e^{20t} crosses the divergence
    bound 1e8 at t* = ln(1e8/20)/20 and it is retired at the next tick; the stable members equal
    their single runs."""
    from dataclasses import dataclass

    from mjsmc.controllers.base import Controller

    @dataclass
    class P:
        a: np.ndarray

    class Zero(Controller):
        def reset(self, t, meas, ref):
            return np.zeros((meas["x"].shape[0], 1))

        def update(self, t, meas, ref):
            return np.zeros((meas["x"].shape[0], 1))

    def f(t, x, u, p):
        return p.a[:, None] * x + u

    a = np.array([-1.0, 20.0, 0.5])
    cfg = LoopConfig(control_rate=100.0, duration=1.5, on_divergence="mask")
    tr = simulate(StateSpacePlant(f, np.ones((3, 1)), 1, P(a), 0.01), Zero(0.01), ConstantReference((0.0,)), cfg)
    t_star = np.log(1e8 / 20.0) / 20.0
    assert np.isnan(tr.meta["diverged_at"][[0, 2]]).all()
    assert t_star <= tr.meta["diverged_at"][1] < t_star + 0.01 + 1e-12
    k = int(round(tr.meta["diverged_at"][1] / 0.01))
    assert np.all(np.isfinite(tr["q"][:k, 1])) and np.all(np.isnan(tr["q"][k:, 1]))
    for i in (0, 2):
        single = simulate(StateSpacePlant(f, np.ones((1, 1)), 1, P(a[i : i + 1]), 0.01), Zero(0.01),
                          ConstantReference((0.0,)), LoopConfig(control_rate=100.0, duration=1.5))
        np.testing.assert_array_equal(tr["q"][:, i], single["q"][:, 0])
    with pytest.raises(mjsmc.errors.DivergenceError):   # the default still stops the run
        simulate(StateSpacePlant(f, np.ones((3, 1)), 1, P(a), 0.01), Zero(0.01), ConstantReference((0.0,)),
                 LoopConfig(control_rate=100.0, duration=1.5))


@pytest.mark.parametrize("scenario, key", [("two-link", "initial.qdot"), ("triple-integrator", "initial.x")])
def test_diverged_sweep_runs_are_stored_as_diverged_and_the_rest_as_their_single_runs(tmp_path, scenario, key):
    spec = make_spec(scenario, ["atsm"], base=SHORT, grid=[f"{key}=0.0,1e9"])
    s = run_sweep(spec, tmp_path / "s.sqlite", workers=1, progress=False)
    assert s.diverged == 1
    with ResultsDB(tmp_path / "s.sqlite", create=False) as db:
        ok, bad = sorted(db.rows(), key=lambda r: r["params"][key])
    assert bad["diverged"] and bad["metrics"] is None and bad["diverged_at"] == 0.0 and "unbounded" in bad["diverged_reason"]
    single = mjsmc.run(scenario, "atsm", ok["overrides"])
    assert not ok["diverged"] and ok["metrics"]["iae"] == single.metrics["iae"][0].tolist()


@pytest.mark.slow
@pytest.mark.subprocess
def test_process_pool_gives_the_same_rows_as_one_process(tmp_path):
    spec = make_spec("two-link", ["atsm"], base=SHORT, grid=["plant.m2=0.6:3.6:4"])
    run_sweep(spec, tmp_path / "a.sqlite", workers=1, progress=False)
    run_sweep(spec, tmp_path / "b.sqlite", workers=2, batch_size=2, progress=False)
    assert _metrics_of(tmp_path / "a.sqlite") == _metrics_of(tmp_path / "b.sqlite")


@pytest.mark.slow
@pytest.mark.ray
def test_ray_backend_gives_the_same_rows_as_the_local_one(tmp_path):
    pytest.importorskip("ray")
    spec = make_spec("two-link", ["atsm", "feng"], base=SHORT, grid=["plant.m2=0.6:3.6:3"])
    run_sweep(spec, tmp_path / "local.sqlite", workers=1, progress=False)
    s = run_sweep(spec, tmp_path / "ray.sqlite", backend="ray", workers=2, batch_size=2, progress=False)
    assert s.ran == 6 and not s.interrupted
    assert _metrics_of(tmp_path / "local.sqlite") == _metrics_of(tmp_path / "ray.sqlite")


# --- the results file ---------------------------------------------------------------------------

def _sweep_cmd(out: Path, n: int, workers: int = 1) -> list[str]:
    return [sys.executable, "-m", "mjsmc.cli", "sweep", "two-link", "--controller", "atsm", "--grid",
            f"plant.m2=0.6:3.6:{n}", "--duration", "0.5", "--workers", str(workers), "--batch", "1", "--out", str(out),
            "--quiet"]


def _env() -> dict:
    return {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _wait_rows(path: Path, n: int, proc: subprocess.Popen, timeout: float = 120.0) -> int:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if path.exists():
            try:
                with sqlite3.connect(str(path), timeout=5) as c:
                    k = c.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
                if k >= n:
                    return k
            except sqlite3.OperationalError:
                pass
        assert proc.poll() is None, "the sweep ended before it could be interrupted"
        time.sleep(0.05)
    raise AssertionError("no rows appeared")


@pytest.mark.slow
@pytest.mark.subprocess
def test_a_sweep_killed_with_sigkill_resumes_to_exactly_the_uninterrupted_rows(tmp_path):
    n = 30
    full = tmp_path / "full.sqlite"
    assert main(_sweep_cmd(full, n)[3:]) == 0           # the uninterrupted rows: in this process
    part = tmp_path / "part.sqlite"
    proc = subprocess.Popen(_sweep_cmd(part, n), env=_env())
    _wait_rows(part, 3, proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    with sqlite3.connect(str(part)) as c:
        k = c.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    assert 3 <= k < n
    r = subprocess.run(_sweep_cmd(part, n), env=_env(), check=True, timeout=300, capture_output=True, text=True)
    assert f"{n - k} runs run, {k} already in" in r.stdout
    assert _metrics_of(part) == _metrics_of(full)
    with sqlite3.connect(str(part)) as c:
        assert c.execute("SELECT COUNT(*), COUNT(DISTINCT run_key) FROM runs").fetchone() == (n, n)


@pytest.mark.slow
@pytest.mark.subprocess
def test_ctrl_c_stops_cleanly_and_keeps_every_finished_run(tmp_path):
    """Ctrl-C on a terminal signals the whole process group: the parent and its pool workers."""
    out = tmp_path / "s.sqlite"
    # SIGINT at its default in the sweep, as under an interactive shell: a background job (`cmd &`
    # in a non-interactive shell) starts with SIGINT ignored, and the child would inherit that
    proc = subprocess.Popen(_sweep_cmd(out, 60, workers=2), env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    _wait_rows(out, 2, proc)
    os.killpg(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "interrupted" in stdout and "Traceback" not in stderr
    with ResultsDB(out, create=False) as db:
        rows = db.rows()
    assert 2 <= len(rows) < 60 and all(r["metrics"] is not None for r in rows)


def test_rows_carry_parameters_seed_metrics_and_version(tmp_path):
    spec = make_spec("trms-step", ["asmc"], base={"loop.duration": 2.0, "loop.noise_seed": 7},
                     random=["plant.T_mr=uniform(1.0,2.0)"], samples=2, seed=11)
    run_sweep(spec, tmp_path / "s.sqlite", workers=1, progress=False)
    with ResultsDB(tmp_path / "s.sqlite", create=False) as db:
        rows, sweeps = db.rows(), db.sweeps()
    assert len(rows) == 2 and sweeps[0]["channels"] == ["yaw", "pitch"]
    for r, p in zip(rows, spec.points()):
        assert r["params"] == p and r["overrides"]["plant.T_mr"] == p["plant.T_mr"]
        assert r["seed"] == 11 and r["noise_seed"] == 7 and r["version"] == mjsmc.__version__
        assert set(r["metrics"]) >= {"iae", "tv", "energy", "final_error", "max_error_after_transient",
                                     "settling_time", "overshoot_pct"}
        assert r["wall_s"] > 0


def test_progress_bar_is_silent_off_a_terminal_and_shows_an_eta_on_one():
    import io

    quiet = io.StringIO()
    p = Progress(4, quiet)
    p.update(2)
    p.close()
    assert quiet.getvalue() == ""
    loud = io.StringIO()
    p = Progress(4, loud, enabled=True)
    p.update(1)
    assert "1/4 runs" in loud.getvalue() and "ETA" in loud.getvalue()


# --- CLI and replay ------------------------------------------------------------------------------

def test_cli_sweep_then_replay_a_row_into_a_recording(capsys, tmp_path):
    out = tmp_path / "s.sqlite"
    code, stdout, _ = _cli(capsys, "sweep", "two-link", "--controller", "atsm,feng", "--grid", "plant.m2=1.2,2.4",
                           "--duration", "0.5", "--workers", "1", "--out", str(out), "--quiet")
    assert code == 0 and "4 runs run, 0 already in" in stdout
    code, stdout, _ = _cli(capsys, "sweep", "two-link", "--controller", "atsm,feng", "--grid", "plant.m2=1.2,2.4",
                           "--duration", "0.5", "--workers", "1", "--out", str(out), "--quiet")
    assert code == 0 and "0 runs run, 4 already in" in stdout
    with ResultsDB(out, create=False) as db:
        row = db.rows()[3]
    rrd = tmp_path / "r.rrd"
    code, stdout, _ = _cli(capsys, "sweep", "replay", str(out), str(row["id"]), "--rrd", str(rrd))
    assert code == 0 and rrd.stat().st_size > 0
    from mjsmc.record import read_series

    _, q = read_series(rrd)["q"]
    single = mjsmc.run("two-link", row["controller"], row["overrides"])
    np.testing.assert_array_equal(q, single.trace["q"][:, 0])


def test_presets_build_valid_sweeps():
    from mjsmc.sweep.presets import PRESETS, preset_spec

    for name in PRESETS:
        spec = preset_spec(name, ["loop.duration=1.0"])
        assert len(spec.runs()) == len(spec.controllers) * len(spec.points()) > 0
    with pytest.raises(ConfigError, match="nope"):
        preset_spec("nope")


def _first_numeric_plant_key(scn) -> str:
    return next(f"plant.{k}" for k, v in scn.data["plant"].items() if isinstance(v, float) and v > 0)


@pytest.mark.parametrize("name", sorted(__import__("mjsmc.scenarios", fromlist=["SCENARIOS"]).SCENARIOS))
def test_every_scenario_can_be_swept_over_a_plant_parameter(tmp_path, name):
    from mjsmc.scenarios import get_scenario

    scn = get_scenario(name)
    key = _first_numeric_plant_key(scn)
    v = scn.data["plant"][key.split(".", 1)[1]]
    spec = make_spec(name, list(scn.controllers), base={"loop.duration": 0.1}, grid=[f"{key}={v},{1.1 * v}"])
    s = run_sweep(spec, tmp_path / "s.sqlite", workers=1, progress=False)
    assert s.ran == 2 * len(scn.controllers) and s.diverged == 0
    with ResultsDB(tmp_path / "s.sqlite", create=False) as db:
        rows = db.rows()
    assert all(np.isfinite(r["metrics"]["iae"]).all() for r in rows)
    for r in rows[1::2]:       # the batched member with the changed parameter is its single run
        single = mjsmc.run(name, r["controller"], r["overrides"])
        assert r["metrics"]["iae"] == single.metrics["iae"][0].tolist()


@pytest.mark.slow
def test_cli_report_and_export_of_a_sweep(capsys, tmp_path):
    out = tmp_path / "s.sqlite"
    assert _cli(capsys, "sweep", "two-link", "--controller", "atsm,feng", "--grid", "plant.m2=1.2,2.4,3.6",
                "--duration", "2", "--workers", "1", "--out", str(out), "--quiet")[0] == 0
    code, stdout, _ = _cli(capsys, "sweep", "report", str(out))
    assert code == 0 and "atsm" in stdout and "feng" in stdout and "0.01" in stdout    # the stated bound
    code, stdout, _ = _cli(capsys, "sweep", "export", str(out), "--format", "csv")
    assert code == 0 and "6 rows" in stdout and (tmp_path / "s.csv").stat().st_size > 0
    code, _, err = _cli(capsys, "sweep", "export", str(out), "--format", "xlsx")
    assert code == 2 and "xlsx" in err
