"""docs/extending.md, run as written: every file it shows is written, every command it shows is
run in order in one folder (``pip install -e X`` into a temporary site folder instead of this
environment), and the Ray sweep's rows equal the local sweep's."""

from __future__ import annotations

import os
import re
import shlex
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[1] / "docs" / "extending.md"
pytestmark = [pytest.mark.slow, pytest.mark.subprocess, pytest.mark.ray]
FENCE = re.compile(r"^```(\S+)([^\n]*)\n(.*?)^```$", re.M | re.S)


def blocks() -> list[tuple[str, dict[str, str], str]]:
    """(language, attributes, body) of every fenced block, in order."""
    out = []
    for lang, attrs, body in FENCE.findall(DOC.read_text(encoding="utf-8")):
        out.append((lang, dict(a.split("=", 1) for a in attrs.split() if "=" in a), body))
    return out


def as_run_here(command: str, site: Path) -> str:
    """``pip install -e PATH`` installs into ``site`` (not this environment); else unchanged."""
    words = shlex.split(command)
    if words[:3] == ["pip", "install", "-e"]:
        return (f"{shlex.quote(sys.executable)} -m pip install -q --no-deps --no-build-isolation --target "
                f"{shlex.quote(str(site))} {shlex.quote(words[3])}")
    return command


def test_the_tutorial_runs_as_written(tmp_path):
    site = tmp_path / "site"
    env = {**os.environ, "PYTHONPATH": str(site), "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    ran = []
    for lang, attrs, body in blocks():
        if "file" in attrs:
            path = tmp_path / "work" / attrs["file"]
            assert path.parent.exists() or attrs["file"].count("/") == 0, f"{attrs['file']}: folder not made yet"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(body, encoding="utf-8")
            continue
        if lang != "console":
            continue
        for line in body.splitlines():
            assert line.startswith("$ "), f"a console block holds only commands: {line!r}"
            command = line[2:]
            (tmp_path / "work").mkdir(exist_ok=True)
            proc = subprocess.run(["bash", "-c", as_run_here(command, site)], cwd=tmp_path / "work", env=env,
                                  capture_output=True, text=True, timeout=900)
            want = int(attrs.get("exit", 0))
            assert proc.returncode == want, f"$ {command}\n{proc.stdout}\n{proc.stderr}"
            if want:
                assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
            ran.append((command, proc.stdout))
    commands = [c for c, _ in ran]
    assert "mjsmc new controller my-smc" in commands and any("--backend ray" in c for c in commands)
    listed = dict(ran)["mjsmc list"]
    assert "atsm (default), feng, defoort, my-smc" in listed
    work = tmp_path / "work"
    assert (work / "figures" / "compare-two-link-output.png").exists() and any((work / "maps").iterdir())
    local, ray = ([tuple(r) for r in sqlite3.connect(work / f).execute(
        "SELECT run_key, controller, params, metrics, diverged FROM runs ORDER BY run_key")]
        for f in ("m2.sqlite", "m2-ray.sqlite"))
    assert len(local) == 14 and local == ray
