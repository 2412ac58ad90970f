"""Plug-ins from files (--plugin) and installed packages (entry points), in a fresh process each,
as a user runs them: found by run, compare and sweep on every backend; a bad one is one line.
Input refused before anything is kept (a bad plug-in file, a bad ``mjsmc new``) goes through
mjsmc.cli.main in this process instead: the same exit code and stderr, without a process start
per case."""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

PD = '''
import mjsmc


class PD(mjsmc.Controller):
    """Joint PD with the nominal gravity torque."""

    name = "pd"

    def __init__(self, model, dt, kp=100.0, kd=20.0):
        super().__init__(dt)
        self.model, self.kp, self.kd = model, kp, kd

    def reset(self, t, meas, ref):
        return self.update(t, meas, ref)

    def update(self, t, meas, ref):
        return -self.kp * (meas["q"] - ref[0]) - self.kd * (meas["qdot"] - ref[1]) + self.model.gravity(meas["q"])
'''
REGISTER = PD + '\nmjsmc.register_controller("two-link", "pd", PD, gains={"kp": 100.0, "kd": 20.0})\n'
PLUGIN_OBJECT = PD + '\nPLUGIN = mjsmc.ControllerPlugin("two-link", "pd", PD, {"kp": 100.0, "kd": 20.0})\n'
SHORT = ["--duration", "0.5"]


def mjsmc(*argv, cwd: Path, site: Path | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    if site is not None:
        env["PYTHONPATH"] = str(site) + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-m", "mjsmc.cli", *map(str, argv)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


@pytest.fixture
def mjsmc_here(capsys, monkeypatch):
    """``mjsmc ARGV...`` run by mjsmc.cli.main in this process, in ``cwd``, as a CompletedProcess."""
    from mjsmc.cli import main

    def run(*argv, cwd: Path) -> subprocess.CompletedProcess:
        monkeypatch.chdir(cwd)
        capsys.readouterr()
        code = main([str(a) for a in argv])
        out, err = capsys.readouterr()
        return subprocess.CompletedProcess(argv, code, out, err)

    return run


def one_error_line(proc: subprocess.CompletedProcess, code: int, *names: str) -> str:
    assert proc.returncode == code, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for n in names:
        assert n in lines[0], lines[0]
    return lines[0]


def fake_dist(site: Path, dist: str, module: str, source: str, entry_points: dict[str, dict[str, str]]) -> Path:
    """An installed distribution as importlib.metadata finds it: a module and a dist-info folder."""
    site.mkdir(exist_ok=True)
    (site / f"{module}.py").write_text(source)
    info = site / f"{dist}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("".join(
        f"[{group}]\n" + "".join(f"{k} = {v}\n" for k, v in eps.items()) for group, eps in entry_points.items()))
    return site


def metrics(proc: subprocess.CompletedProcess) -> dict:
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)["metrics"]


# --------------------------------------------------------------------------------- plug-in files

@pytest.mark.slow
@pytest.mark.subprocess
def test_a_plugin_file_offers_its_controller_to_run_and_compare(tmp_path):
    (tmp_path / "pd.py").write_text(REGISTER)
    run = metrics(mjsmc("run", "two-link", "--controller", "pd", "--plugin", "pd.py", "--json", *SHORT, cwd=tmp_path))
    cmp = mjsmc("compare", "two-link", "--controller", "atsm,pd", "--plugin", "pd.py", "--json", *SHORT, cwd=tmp_path)
    assert cmp.returncode == 0, cmp.stderr
    iae = [r["values"]["pd"] for r in json.loads(cmp.stdout)["rows"] if r["metric"] == "iae"]
    assert iae == run["iae"]
    listed = mjsmc("list", "--plugin", "pd.py", cwd=tmp_path)
    assert "atsm (default), feng, defoort, pd" in listed.stdout
    without = mjsmc("run", "two-link", "--controller", "pd", *SHORT, cwd=tmp_path)
    one_error_line(without, 2, "'pd'", "--plugin")


BAD_FILES = [
    ("missing.py", None, ["'missing.py'", "no such file"]),
    ("syntax.py", "def f(:\n", ["syntax.py", "SyntaxError", "line 1"]),
    ("imports.py", "import no_such_module_here\n", ["imports.py", "ModuleNotFoundError", "no_such_module_here"]),
    ("raises.py", "x = 1\nraise RuntimeError('boom')\n", ["raises.py", "RuntimeError: boom", "line 2"]),
    ("nothing.py", "x = 1\n", ["nothing.py", "registered no controller"]),
    ("shadow.py", PD + '\nmjsmc.register_controller("two-link", "atsm", PD)\n', ["shadow.py", "shadow the built-in 'atsm'"]),
    ("family.py", PD + '\nmjsmc.register_controller("no-such", "pd", PD)\n', ["family.py", "'no-such'"]),
    ("notpy.txt", "x = 1\n", ["notpy.txt", "*.py"]),
]


@pytest.mark.parametrize("name, source, names", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_a_bad_plugin_file_is_one_line_naming_it_exit_2_and_nothing_runs(tmp_path, mjsmc_here, name, source, names):
    if source is not None:
        (tmp_path / name).write_text(source)
    proc = mjsmc_here("run", "two-link", "--plugin", name, "--rrd", "out.rrd", *SHORT, cwd=tmp_path)
    one_error_line(proc, 2, *names)
    assert not (tmp_path / "out.rrd").exists()


@pytest.mark.slow
@pytest.mark.subprocess
def test_two_plugin_files_offering_one_name_clash_naming_both(tmp_path):
    (tmp_path / "a.py").write_text(REGISTER)
    (tmp_path / "b.py").write_text(REGISTER.replace("kp=100.0", "kp=50.0"))
    line = one_error_line(mjsmc("run", "two-link", "--plugin", "a.py", "--plugin", "b.py", *SHORT, cwd=tmp_path), 2,
                          "b.py", "'pd' is already registered")
    assert "a.py" in line


@pytest.mark.slow
@pytest.mark.subprocess
def test_a_fault_at_run_time_is_exit_1_naming_the_plugin_and_the_tick_with_the_recording_kept(tmp_path):
    late_nan = REGISTER.replace("    def update(self, t, meas, ref):\n",
                                "    def update(self, t, meas, ref):\n        if t > 0.1:\n"
                                "            return meas['q'] * float('nan')\n")
    (tmp_path / "nan.py").write_text(late_nan)
    proc = mjsmc("run", "two-link", "--controller", "pd", "--plugin", "nan.py", "--rrd", "out.rrd", *SHORT,
                 cwd=tmp_path)
    one_error_line(proc, 1, "'pd'", "tick 21", "t=0.105 s", "u=[nan,nan]")
    assert (tmp_path / "out.rrd").stat().st_size > 0
    (tmp_path / "nan0.py").write_text(REGISTER.replace("return -self.kp", "return float('nan') * self.kp"))
    proc = mjsmc("run", "two-link", "--controller", "pd", "--plugin", "nan0.py", *SHORT, cwd=tmp_path)
    one_error_line(proc, 1, "'pd'", "reset", "t=0 s")     # before MuJoCo is handed the command


@pytest.mark.slow
@pytest.mark.subprocess
@pytest.mark.ray
def test_a_sweep_runs_the_plugin_file_in_every_worker_identically_on_pool_and_ray(tmp_path):
    (tmp_path / "pd.py").write_text(REGISTER)
    sweep = ["sweep", "two-link", "--controller", "pd,atsm", "--plugin", "pd.py", "--grid", "plant.m2=1.2:2.4:3",
             "--quiet", *SHORT]
    for backend, out in (("local", "pool.sqlite"), ("ray", "ray.sqlite")):
        proc = mjsmc(*sweep, "--backend", backend, "--workers", 2, "--out", out, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
    rows = [sqlite3.connect(tmp_path / f).execute("SELECT run_key, controller, metrics FROM runs ORDER BY run_key")
            .fetchall() for f in ("pool.sqlite", "ray.sqlite")]
    assert len(rows[0]) == 6 and rows[0] == rows[1]
    spec = json.loads(sqlite3.connect(tmp_path / "pool.sqlite").execute("SELECT spec FROM sweeps").fetchone()[0])
    assert spec["plugins"]["files"][0]["source"] == REGISTER
    assert "pd.py" in spec["plugins"]["origins"]["pd"]["controller"]
    # the results file replays the run from the stored source, with the file gone
    (tmp_path / "pd.py").unlink()
    pd_id = sqlite3.connect(tmp_path / "pool.sqlite").execute("SELECT id FROM runs WHERE controller = 'pd'").fetchone()[0]
    replay = mjsmc("sweep", "replay", "pool.sqlite", pd_id, "--rrd", "r.rrd", cwd=tmp_path)
    assert replay.returncode == 0 and "two-link / pd" in replay.stdout, replay.stderr
    # a resumed sweep refuses changed plug-in code instead of mixing results
    (tmp_path / "pd.py").write_text(REGISTER.replace("kp=100.0", "kp=90.0"))
    one_error_line(mjsmc(*sweep, "--workers", 1, "--out", "pool.sqlite", cwd=tmp_path), 2, "pool.sqlite", "new --out")


@pytest.mark.slow
@pytest.mark.subprocess
def test_an_experiment_file_names_its_plugin_files_relative_to_itself(tmp_path):
    (tmp_path / "exp").mkdir()
    (tmp_path / "exp" / "pd.py").write_text(REGISTER)
    (tmp_path / "exp" / "e.toml").write_text('scenario = "two-link"\ncontroller = "pd"\nplugins = ["pd.py"]\n'
                                             '[set]\n"loop.duration" = 0.5\n')
    by_file = metrics(mjsmc("run", "exp/e.toml", "--json", cwd=tmp_path))
    by_line = metrics(mjsmc("run", "two-link", "--controller", "pd", "--plugin", "exp/pd.py", "--json", *SHORT,
                            cwd=tmp_path))
    assert by_file == by_line


def test_a_controller_registered_in_python_only_is_refused_for_pool_workers(tmp_path):
    import mjsmc
    from mjsmc.errors import ConfigError
    from mjsmc.sweep import make_spec, run_sweep

    ns: dict = {}
    exec(PD, ns)
    mjsmc.register_controller("two-link", "pd-local", ns["PD"])
    try:
        spec = make_spec("two-link", ["pd-local"], base={"loop.duration": 0.2}, grid=["plant.m2=1.2:2.4:2"])
        with pytest.raises(ConfigError, match="'pd-local' is registered in this process only"):
            run_sweep(spec, tmp_path / "s.sqlite", workers=2, progress=False)
        assert not (tmp_path / "s.sqlite").exists()
        assert run_sweep(spec, tmp_path / "s.sqlite", workers=1, progress=False).ran == 2
    finally:
        mjsmc.unregister_controller("two-link", "pd-local")


# ------------------------------------------------------------------------------ installed packages

@pytest.mark.slow
@pytest.mark.subprocess
def test_an_installed_entry_point_is_found_by_run_and_equals_the_plugin_file(tmp_path):
    site = fake_dist(tmp_path / "site", "pd-plugin", "pd_plugin", PLUGIN_OBJECT,
                     {"mjsmc.controllers": {"pd": "pd_plugin:PLUGIN"}})
    (tmp_path / "pd.py").write_text(REGISTER)
    installed = metrics(mjsmc("run", "two-link", "--controller", "pd", "--json", *SHORT, cwd=tmp_path, site=site))
    as_file = metrics(mjsmc("run", "two-link", "--controller", "pd", "--plugin", "pd.py", "--json", *SHORT,
                            cwd=tmp_path))
    assert installed == as_file


BAD_ENTRY_POINTS = [
    ("missing-object", PLUGIN_OBJECT, {"pd": "pd_plugin:NOT_THERE"}, ["'pd'", "pd_plugin:NOT_THERE", "AttributeError"]),
    ("import-error", "import no_such_module_here\n", {"pd": "pd_plugin:PLUGIN"}, ["'pd'", "ModuleNotFoundError"]),
    ("wrong-kind", PLUGIN_OBJECT, {"pd": "pd_plugin:PD"}, ["'pd'", "not a mjsmc.ControllerPlugin"]),
    ("wrong-name", PLUGIN_OBJECT, {"pid": "pd_plugin:PLUGIN"}, ["'pid'", "entry-point name"]),
    ("shadow", PLUGIN_OBJECT.replace('"two-link", "pd"', '"two-link", "atsm"'), {"atsm": "pd_plugin:PLUGIN"},
     ["'atsm'", "shadow the built-in"]),
]


@pytest.mark.slow
@pytest.mark.subprocess
@pytest.mark.parametrize("case, source, eps, names", BAD_ENTRY_POINTS, ids=[b[0] for b in BAD_ENTRY_POINTS])
def test_a_bad_installed_plugin_is_one_line_naming_it_and_its_package_exit_2(tmp_path, case, source, eps, names):
    site = fake_dist(tmp_path / "site", "pd-plugin", "pd_plugin", source, {"mjsmc.controllers": eps})
    one_error_line(mjsmc("list", cwd=tmp_path, site=site), 2, "pd-plugin 0.1", *names)


@pytest.mark.slow
@pytest.mark.subprocess
def test_an_installed_scenario_adds_a_plant_family_a_controller_can_join(tmp_path):
    scenario = textwrap.dedent('''
        import copy
        from mjsmc.scenarios import two_link
        from mjsmc.scenarios.base import Scenario

        data = copy.deepcopy(two_link.DATA)
        data["plant"]["m2"] = 2.0
        SCENARIOS = (Scenario("heavy-arm", "user", "the arm with a 2 kg second link", data, two_link.plant,
                              two_link.controller, two_link.signals, ("joint-1", "joint-2"),
                              measurements=two_link.MEASUREMENTS, family="heavy-arm",
                              nominal_model=two_link.nominal_model),)
    ''')
    site = fake_dist(tmp_path / "site", "heavy-arm", "heavy_arm", scenario,
                     {"mjsmc.scenarios": {"heavy-arm": "heavy_arm:SCENARIOS"}})
    fake_dist(site, "pd-plugin", "pd_plugin", PLUGIN_OBJECT.replace('"two-link", "pd"', '"heavy-arm", "pd"'),
              {"mjsmc.controllers": {"pd": "pd_plugin:PLUGIN"}})
    listed = mjsmc("list", cwd=tmp_path, site=site)
    assert "heavy-arm            plug-in, family heavy-arm" in listed.stdout, listed.stderr
    heavy = metrics(mjsmc("run", "heavy-arm", "--controller", "pd", "--json", *SHORT, cwd=tmp_path, site=site))
    (tmp_path / "pd.py").write_text(REGISTER)
    arm = metrics(mjsmc("run", "two-link", "--controller", "pd", "--plugin", "pd.py", "--set", "plant.m2=2.0",
                        "--json", *SHORT, cwd=tmp_path))
    assert heavy == arm


# ------------------------------------------------------------------------------- mjsmc new

@pytest.mark.slow
@pytest.mark.subprocess
def test_new_controller_writes_a_package_whose_own_tests_pass_once_installed(tmp_path):
    proc = mjsmc("new", "controller", "my-smc", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    root = tmp_path / "mjsmc-my-smc"
    assert {p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file()} == {
        "pyproject.toml", "README.md", "mjsmc_my_smc/__init__.py", "mjsmc_my_smc/controller.py",
        "tests/test_mjsmc_my_smc.py"}
    site = tmp_path / "site"
    pip = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
                          "--target", str(site), str(root)], capture_output=True, text=True, timeout=300)
    assert pip.returncode == 0, pip.stderr
    run = mjsmc("run", "two-link", "--controller", "my-smc", "--json", *SHORT, cwd=tmp_path, site=site)
    assert run.returncode == 0, run.stderr
    env = {**os.environ, "PYTHONPATH": str(site)}
    tests = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests"], cwd=root,
                           env=env, capture_output=True, text=True, timeout=300)
    assert tests.returncode == 0 and "4 passed" in tests.stdout, tests.stdout + tests.stderr


@pytest.mark.parametrize("argv, names", [
    (["new", "controller", "My_SMC"], ["'My_SMC'"]),
    (["new", "controller", "atsm"], ["'atsm' already exists"]),
    (["new", "controller", "x", "--family", "no-such"], ["'no-such'"]),
    (["new", "controller", "x", "--family", "vtol-aircraft"], ["'vtol-aircraft'", "needs q and qdot"]),
    (["new", "widget", "x"], ["'widget'"]),
])
def test_new_refuses_bad_input_in_one_line_and_writes_nothing(tmp_path, mjsmc_here, argv, names):
    one_error_line(mjsmc_here(*argv, cwd=tmp_path), 2, *names)
    assert not any(tmp_path.iterdir())


def test_new_does_not_write_over_an_existing_folder(tmp_path, mjsmc_here):
    (tmp_path / "mjsmc-my-smc").mkdir()
    (tmp_path / "mjsmc-my-smc" / "keep.txt").write_text("mine")
    one_error_line(mjsmc_here("new", "controller", "my-smc", cwd=tmp_path), 2, "exists")
    assert [p.name for p in (tmp_path / "mjsmc-my-smc").iterdir()] == ["keep.txt"]


# --------------------------------------------------------------------- a user's state-space plant

def test_a_user_state_space_plant_registers_and_follows_its_equations():
    """m ẍ + c ẋ + k x = u (x [m], u [N]): with u = 0 it must follow the analytic free response."""
    import dataclasses
    import math

    import numpy as np

    import mjsmc
    from mjsmc.errors import ConfigError
    from mjsmc.measurement import MeasurementSpec
    from mjsmc.scenarios.base import (EXACT_DERIVATIVE, Scenario, ideal_loop, linear_model, set_point_signals,
                                      state_space_plant)

    @dataclasses.dataclass
    class MSD:
        m: float = 1.0      # kg
        c: float = 0.4      # N s/m
        k: float = 4.0      # N/m

        def validate(self, prefix):
            for f in ("m", "c", "k"):
                if not np.all(np.asarray(getattr(self, f)) > 0):
                    raise ConfigError(f"{prefix}.{f} must be > 0")
            return self

    def f(t, x, u, p):
        return np.stack([x[:, 1], (u[:, 0] - p.c * x[:, 1] - p.k * x[:, 0]) / p.m], axis=1)

    class Zero(mjsmc.Controller):
        def reset(self, t, meas, ref):
            return np.zeros((meas["x"].shape[0], 1))

        update = reset

    data = {"plant": {"m": 1.0, "c": 0.4, "k": 4.0}, "nominal": {"A": [[0, 1], [-4, -0.4]], "B": [[0], [1]]},
            "initial": {"x": [1.0, 0.0]}, "sensors": dict(EXACT_DERIVATIVE), "reference": {"value": [0.0, 0.0]},
            "disturbance": {"scale": 0.0}, "loop": ideal_loop(100.0, 3.0),
            "metrics": {"start": 0.0, "stop": 3.0, "step": 0.05, "transient": 1.0, "success_bound": 1.0},
            "controllers": {"zero": {}}}
    scenario = Scenario("msd", "user", "mass-spring-damper", data, state_space_plant(f, MSD, 2),
                        lambda name, gains, nominal, loop: Zero(loop.control_period), set_point_signals, ("x", "v"),
                        measurements=MeasurementSpec(("x",)), family="msd", nominal_model=linear_model(2))
    mjsmc.register_scenario(scenario)
    try:
        with pytest.raises(ConfigError, match="already registered"):
            mjsmc.register_scenario(scenario)
        with pytest.raises(ConfigError, match="shadow the built-in 'two-link'"):
            mjsmc.register_scenario(dataclasses.replace(scenario, name="two-link"))
        res = mjsmc.run("msd")
        t, x = res.trace.t, res.trace["q"][:, 0, 0]
        wn, zeta = 2.0, 0.4 / (2 * 2.0)
        wd = wn * math.sqrt(1 - zeta ** 2)
        exact = np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
        assert np.max(np.abs(x - exact)) < 1e-8     # the plant's RK4 (no loop.substeps given: one step per period)
        with pytest.raises(ConfigError, match="plant.k must be > 0"):
            mjsmc.run("msd", None, {"plant.k": -1.0})
    finally:
        mjsmc.unregister_scenario("msd")
    assert "msd" not in mjsmc.scenarios.SCENARIOS
