"""Every output path is checked before any work, and no output overwrites an input."""

from __future__ import annotations

import pytest

import mjsmc
from mjsmc.cli import main
from mjsmc.errors import ConfigError
from mjsmc.outputs import output_file, output_folder

SHORT = {"loop.duration": 0.1, "metrics.stop": 0.1}


@pytest.mark.parametrize("bad, match", [("", "is empty"), ("  ", "is empty")])
def test_an_empty_output_path_is_refused(bad, match):
    with pytest.raises(ConfigError, match=match):
        output_file(bad, "the recording")
    with pytest.raises(ConfigError, match=match):
        output_folder(bad, "the figures folder")


def test_a_file_output_that_is_a_folder_or_in_a_missing_folder_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="is a folder"):
        output_file(tmp_path, "the recording")
    with pytest.raises(ConfigError, match="there is no folder"):
        output_file(tmp_path / "missing" / "a.rrd", "the recording")


def test_a_folder_output_that_is_a_file_is_refused(tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    with pytest.raises(ConfigError, match="is a file, not a folder"):
        output_folder(f, "the recordings folder")
    assert output_folder(tmp_path / "new" / "deeper", "x") == tmp_path / "new" / "deeper"


def test_an_output_that_is_an_input_is_refused(tmp_path):
    src = tmp_path / "a.sqlite"
    src.write_text("")
    with pytest.raises(ConfigError, match="would be overwritten"):
        output_file(tmp_path / "." / "a.sqlite", "the export", inputs=[src])


def test_a_bad_recording_path_is_refused_before_the_run(tmp_path, monkeypatch):
    import mjsmc.api as api

    monkeypatch.setattr(api, "run_loop", lambda *a, **k: pytest.fail("the run started"))
    with pytest.raises(ConfigError, match="is a folder"):
        mjsmc.run("two-link", overrides=SHORT, rrd=tmp_path)


@pytest.mark.parametrize("argv", [
    ["reproduce", "6.4", "--rrd-dir", "{file}"],
    ["reproduce", "6.4", "--plots", "{file}"],
    ["compare", "two-link", "--controller", "atsm,feng", "--rrd-dir", "{file}"],
])
def test_the_cli_refuses_a_file_as_an_output_folder_in_one_line(argv, tmp_path, capsys):
    f = tmp_path / "taken"
    f.write_text("keep")
    assert main([a.replace("{file}", str(f)) for a in argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is a file, not a folder" in err[0]
    assert f.read_text() == "keep"


@pytest.mark.slow
def test_export_refuses_to_overwrite_its_results_file_and_writes_whole_files(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    db = tmp_path / "s.sqlite"
    assert main(["sweep", "two-link", "--grid", "plant.m2=1.2,1.5", "--duration", "0.5", "--out", str(db),
                 "--quiet"]) == 0
    before = db.read_bytes()
    assert main(["sweep", "export", str(db), "--out", str(db)]) == 2
    assert "would be overwritten" in capsys.readouterr().err
    assert db.read_bytes() == before
    assert main(["sweep", "export", str(db), "--out", "runs.csv"]) == 0
    assert (tmp_path / "runs.csv").read_text().count("\n") == 3 and not list(tmp_path.glob(".runs.csv.*"))


def test_sweep_report_refuses_a_file_as_its_maps_folder_before_reporting(tmp_path, capsys):
    from mjsmc.sweep.db import ResultsDB

    db = tmp_path / "s.sqlite"
    ResultsDB(db).close()
    f = tmp_path / "taken"
    f.write_text("keep")
    assert main(["sweep", "report", str(db), "--plots", str(f)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and "is a file, not a folder" in err
    assert f.read_text() == "keep"
