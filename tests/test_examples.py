"""The shipped examples, installed as a user installs them (into a temporary site folder, so this
environment is unchanged), run through the command line and the Python API: ``run``, ``compare``
with overlays, a local and a Ray sweep with identical rows, and each example's own tests."""

from __future__ import annotations

import json
import os
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


# one worker runs this module under pytest -n: the examples are installed once
pytestmark = [pytest.mark.slow, pytest.mark.subprocess, pytest.mark.xdist_group("test_examples")]


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """Both example packages pip-installed (no dependencies, no network) into one folder. Each is
    built from a copy, so that the build (build/, *.egg-info) writes nothing into examples/ (which
    another checkout's or process's test run may be reading)."""
    site, src = tmp_path_factory.mktemp("site"), tmp_path_factory.mktemp("src")
    for pkg in ("mjsmc-supertwisting", "mjsmc-dcpendulum"):
        shutil.copytree(EXAMPLES / pkg, src / pkg, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
        pip = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
                              "--target", str(site), str(src / pkg)], capture_output=True, text=True, timeout=600)
        assert pip.returncode == 0, pip.stderr
    return site


def env_with(site: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(site)}


def mjsmc(site: Path, cwd: Path, *argv) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mjsmc.cli", *map(str, argv)], cwd=cwd, env=env_with(site),
                          capture_output=True, text=True, timeout=900)


def python(site: Path, cwd: Path, code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env_with(site), capture_output=True, text=True,
                          timeout=900)


def ok(proc: subprocess.CompletedProcess) -> str:
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def rows(path: Path) -> list[tuple]:
    return sqlite3.connect(path).execute(
        "SELECT run_key, controller, params, metrics, diverged, diverged_at FROM runs ORDER BY run_key").fetchall()


def sweep_both_backends(site: Path, cwd: Path, *argv) -> list[tuple]:
    for backend in ("local", "ray"):
        ok(mjsmc(site, cwd, "sweep", *argv, "--backend", backend, "--workers", 2, "--out", f"{backend}.sqlite",
                 "--quiet"))
    local, ray = rows(cwd / "local.sqlite"), rows(cwd / "ray.sqlite")
    assert local == ray
    return local


@pytest.mark.ray
def test_super_twisting_installed_runs_compares_and_sweeps_on_both_backends(site, tmp_path):
    listed = ok(mjsmc(site, tmp_path, "list"))
    assert "atsm (default), feng, defoort, super-twisting" in listed
    short = ("--duration", 3.0)          # compare's iae = run's holds at any horizon
    run = json.loads(ok(mjsmc(site, tmp_path, "run", "two-link", "--controller", "super-twisting", "--json", *short)))
    cmp = json.loads(ok(mjsmc(site, tmp_path, "compare", "two-link", "--controller", "atsm,defoort,super-twisting",
                              "--json", "--plots", "figs", *short)))
    assert cmp["controllers"] == ["atsm", "defoort", "super-twisting"]
    iae = [r["values"]["super-twisting"] for r in cmp["rows"] if r["metric"] == "iae"]
    assert iae == run["metrics"]["iae"]
    assert {p.name for p in (tmp_path / "figs").iterdir()} == {"compare-two-link-output.png",
                                                               "compare-two-link-input.png"}
    got = sweep_both_backends(site, tmp_path, "two-link", "--controller", "super-twisting,atsm",
                              "--grid", "plant.m2=1.2:3.0:3", "--duration", 3.0)
    assert len(got) == 6 and {r[1] for r in got} == {"super-twisting", "atsm"}


def test_super_twisting_as_a_python_object_equals_the_installed_plugin_bit_for_bit(site, tmp_path):
    code = """
import numpy as np, mjsmc
from mjsmc.scenarios import get_scenario
from mjsmc_supertwisting import PLUGIN, SuperTwisting
scn = get_scenario("two-link")
over = {"loop.duration": 3.0, "plant.m2": 2.4}
installed = mjsmc.run("two-link", "super-twisting", over)
obj = SuperTwisting(scn.nominal_model(scn.data["nominal"]), 0.005, **PLUGIN.gains)
given = mjsmc.run("two-link", obj, over)
assert installed.trace.signals.keys() == given.trace.signals.keys()
assert all(np.array_equal(v, given.trace[k]) for k, v in installed.trace.signals.items())
print("identical", len(installed.trace.t))
"""
    assert "identical 601" in ok(python(site, tmp_path, code))


@pytest.mark.ray
def test_dc_pendulum_installed_adds_its_plant_runs_and_sweeps_on_both_backends(site, tmp_path):
    listed = ok(mjsmc(site, tmp_path, "list"))
    assert "dc-pendulum" in listed and "plug-in, family dc-pendulum" in listed
    run = json.loads(ok(mjsmc(site, tmp_path, "run", "dc-pendulum", "--json")))
    assert run["scenario"] == "dc-pendulum" and run["controller"] == "pd"
    got = sweep_both_backends(site, tmp_path, "dc-pendulum", "--grid", "plant.m=0.1:0.3:3", "--duration", 2.0)
    assert len(got) == 3 and not any(r[4] for r in got)


@pytest.mark.parametrize("pkg", ["mjsmc-supertwisting", "mjsmc-dcpendulum"])
def test_each_example_passes_its_own_tests_installed(site, pkg):
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests"],
                          cwd=EXAMPLES / pkg, env=env_with(site), capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0 and " passed" in proc.stdout, proc.stdout + proc.stderr
