"""The thesis figures (mjsmc.figures): every table has them, they draw signals that exist, and
``--plots`` writes deterministic PNGs named after the thesis's figure numbers."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest

from mjsmc.api import run
from mjsmc.cli import main
from mjsmc.errors import ConfigError
from mjsmc.figures import EXTRA_RUNS, FIGURES, figure_paths, make_figures
from mjsmc.reproduce import TABLES, reproduce

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SHORT = {"loop.duration": 0.3}


def _all_runs() -> list[tuple[str, str]]:
    return sorted({r for specs in FIGURES.values() for spec in specs for r in spec.runs})


# under pytest -n one worker runs this module: its module fixtures (the short runs of every figure) are made once
pytestmark = pytest.mark.xdist_group("test_figures")


@pytest.fixture(scope="module")
def short_results():
    """A 0.3 s run of every (scenario, controller) any figure draws."""
    return {r: run(*r, overrides=SHORT) for r in _all_runs()}


def test_every_table_has_figures_drawn_from_its_own_runs():
    assert set(FIGURES) == set(TABLES)
    for key, specs in FIGURES.items():
        assert specs, key
        allowed = set(TABLES[key].runs) | set(EXTRA_RUNS.get(key, ()))
        for spec in specs:
            assert set(spec.runs) <= allowed, (key, spec.number, set(spec.runs) - allowed)
        numbers = [s.number for s in specs]
        assert len(numbers) == len(set(numbers)), key
        assert all(re.fullmatch(r"[3-6]\.\d{1,2}", n) for n in numbers), numbers
    for key, extra in EXTRA_RUNS.items():
        assert not set(extra) & set(TABLES[key].runs), key      # extra means not already run


def test_a_figure_number_means_the_same_figure_in_every_table():
    seen = {}
    for specs in FIGURES.values():
        for spec in specs:
            assert seen.setdefault(spec.number, spec) == spec, spec.number


@pytest.mark.slow
def test_every_drawn_signal_and_column_exists_in_a_short_run(short_results):
    for specs in FIGURES.values():
        for spec in specs:
            for panel in spec.panels:
                assert panel.ylabel and panel.curves
                for c in panel.curves:
                    sig = short_results[c.run].trace.signals
                    assert c.signal in sig, (spec.number, c.run, c.signal)
                    width = sig[c.signal].shape[2]
                    cols = range(width) if c.columns is None else c.columns
                    assert max(cols) < width, (spec.number, c.run, c.signal, width)
                    if c.names is not None:
                        assert len(c.names) == len(cols), (spec.number, c.signal)


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(FIGURES))
def test_make_figures_writes_a_png_per_figure_named_after_it(key, short_results, tmp_path):
    from matplotlib.image import imread

    paths = make_figures(key, short_results, tmp_path)
    assert [p.name for p in paths] == [f"fig-{s.number}.png" for s in FIGURES[key]]
    assert paths == figure_paths(key, tmp_path)
    for p in paths:
        assert p.read_bytes()[:8] == PNG_MAGIC
        img = imread(p)
        assert img.shape[0] >= 250 and img.shape[1] >= 600, (p.name, img.shape)
        assert img[..., :3].std() > 0.05, p.name          # not a blank canvas


@pytest.mark.slow
def test_same_inputs_give_byte_identical_pngs(short_results, tmp_path):
    a = make_figures("5.3", short_results, tmp_path / "a")
    b = make_figures("5.3", short_results, tmp_path / "b")
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]


@pytest.mark.slow
def test_make_figures_names_a_missing_run(short_results, tmp_path):
    partial = {r: v for r, v in short_results.items() if r != ("two-link", "feng")}
    with pytest.raises(ConfigError, match="two-link / feng"):
        make_figures("5.2", partial, tmp_path)


@pytest.mark.slow
def test_cli_reproduce_plots_writes_the_figures_after_the_table(capsys, tmp_path, reproduce_shares_runs):
    out_dir = tmp_path / "figs"
    assert main(["reproduce", "5.3", "--plots", str(out_dir)]) == 0
    out = capsys.readouterr().out
    names = ["fig-5.1.png", "fig-5.2.png", "fig-5.3.png"]
    assert sorted(p.name for p in out_dir.iterdir()) == names
    assert "Section 5.3" in out and all(f"wrote {out_dir / n}" in out for n in names)
    assert main(["reproduce", "5.3", "--json", "--plots", str(tmp_path / "j")]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["rows"] and [Path(p).name for p in d["figures"]] == names


@pytest.mark.slow
def test_extra_runs_are_drawn_but_give_no_rows(monkeypatch, tmp_path):
    import mjsmc.figures as figs

    monkeypatch.setitem(figs.EXTRA_RUNS, "5.3", (("integral-triple", "adaptive-ism"),))
    monkeypatch.setitem(figs.FIGURES, "5.3", figs.FIGURES["5.3"] + figs.FIGURES["3.4"][3:4])   # Fig. 3.4
    rows = reproduce("5.3", overrides=SHORT, plots_dir=tmp_path)
    assert {r["scenario"] for r in rows} == {"triple-integrator"}
    assert (tmp_path / "fig-3.4.png").is_file()


def test_plots_without_matplotlib_say_how_to_install_it(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "matplotlib", None)      # import matplotlib -> ImportError
    with pytest.raises(ConfigError, match=r"mjsmc\[plots\]"):
        reproduce("5.3", plots_dir=tmp_path)
    assert main(["reproduce", "5.3", "--plots", str(tmp_path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and "pip install 'mjsmc[plots]'" in err
    assert not any(tmp_path.iterdir())                        # failed before running anything
