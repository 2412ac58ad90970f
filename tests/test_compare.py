"""``mjsmc compare``: every metric per controller and channel, the values of ``mjsmc.run``, the
ordering per metric, figures and recordings, and one line with exit 2 for bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import mjsmc
from mjsmc import metrics as mx
from mjsmc.cli import main
from mjsmc.compare import RUN_METRICS, STEP_METRICS, compare, format_comparison, order_of
from mjsmc.scenarios import get_scenario

SHORT = ("--duration", "0.5")


def _cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _json(capsys, *argv) -> dict:
    code, out, err = _cli(capsys, "compare", *argv, "--json")
    assert code == 0, err
    return json.loads(out)


def _table(d: dict) -> dict[tuple[str, str], dict]:
    return {(r["metric"], r["channel"]): r for r in d["rows"]}


def _expected(scenario: str, ctrl: str, overrides: dict) -> dict[tuple[str, str], float | None]:
    """The values of ``mjsmc.run`` for the same case, by (metric, channel)."""
    res = mjsmc.run(scenario, ctrl, overrides)
    chans = get_scenario(scenario).channels
    vals = {k: np.atleast_1d(res.metrics[k][0]) for k in RUN_METRICS}
    q, q_d = res.trace["q"][:, 0], res.trace["q_d"][:, 0]
    step = [bool(np.all(q_d[:, j] == q_d[0, j]) and q[0, j] != q_d[-1, j]) for j in range(len(chans))]
    if any(step):
        ti = mx.transient_indices(res.trace, res.data["metrics"].get("band", 0.02))
        vals.update({k: np.where(step, ti[k][0], np.nan) for k in STEP_METRICS})
    out = {}
    for m, v in vals.items():
        labels = [f"u{i + 1}" for i in range(v.size)] if v.size != len(chans) else chans
        for ch, x in zip(labels, v, strict=True):
            out[(m, ch)] = float(x) if math.isfinite(x) else None
    return out


@pytest.mark.parametrize("scenario, ctrls, has_steps", [
    ("two-link", ("atsm", "feng", "defoort"), False),          # tracking: no step indices
    ("triple-nonlinear", ("nonlinear", "defoort"), True),      # set-point, one input for three outputs
])
def test_json_has_every_metric_for_every_controller_and_channel_equal_to_run(capsys, scenario, ctrls, has_steps):
    d = _json(capsys, scenario, "--controller", ",".join(ctrls), *SHORT)
    assert d["scenario"] == scenario and d["controllers"] == list(ctrls)
    assert d["overrides"] == {"loop.duration": 0.5}
    rows = _table(d)
    metrics = {m for m, _ in rows}
    assert metrics == set(RUN_METRICS) | (set(STEP_METRICS) if has_steps else set())
    for c in ctrls:
        want = _expected(scenario, c, {"loop.duration": 0.5})
        assert set(want) == set(rows)                           # every (metric, channel), per input where fewer
        for key, v in want.items():
            assert rows[key]["values"][c] == v, (c, key)         # bit for bit (None where undefined)
    if scenario == "triple-nonlinear":
        assert ("tv", "u1") in rows and ("tv", "x1") not in rows
        assert rows[("overshoot_pct", "x2")]["values"] == dict.fromkeys(ctrls)     # x2(0) = r: no step


def test_the_order_of_every_row_is_sorted_by_its_values(capsys):
    d = _json(capsys, "triple-nonlinear", *SHORT)                # default: every controller of the scenario
    assert d["controllers"] == list(get_scenario("triple-nonlinear").controllers)
    for r in d["rows"]:
        vals, order = r["values"], r["order"]
        assert sorted(order) == sorted(d["controllers"])
        defined = [c for c in order if vals[c] is not None]
        assert order[:len(defined)] == defined                  # undefined last
        score = [abs(vals[c]) if r["metric"] == "overshoot_pct" else vals[c] for c in defined]
        assert score == sorted(score), r


def test_order_keeps_ties_in_the_given_order_and_compares_overshoot_by_magnitude():
    assert order_of({"a": 2.0, "b": 1.0, "c": 1.0, "d": None}, "iae") == ["b", "c", "a", "d"]
    assert order_of({"a": None, "b": -3.0, "c": 1.0}, "overshoot_pct") == ["c", "b", "a"]


def test_table_has_a_column_per_controller_and_names_the_best(capsys):
    res = compare("triple-nonlinear", ["defoort", "nonlinear"], {"loop.duration": 0.5})
    text = format_comparison(res)
    head = next(line for line in text.splitlines() if line.startswith("metric"))
    assert head.split() == ["metric", "channel", "defoort", "nonlinear", "best"]
    for r in res.rows:
        line = next(s for s in text.splitlines() if s.split()[:2] == [r["metric"], r["channel"]])
        best = line.split()[-1]
        assert best == "-" if r["values"][r["order"][0]] is None else best.split("=")[0] == r["order"][0]
    assert "n/a" in text                                         # x2 has no step
    code, out, _ = _cli(capsys, "compare", "triple-nonlinear", "--controller", "defoort,nonlinear", *SHORT)
    assert code == 0 and out.strip() == text


def test_a_gain_override_is_allowed_with_one_controller(capsys):
    d = _json(capsys, "two-link", "--controller", "atsm", "--set", "controller.K=30", *SHORT)
    want = _expected("two-link", "atsm", {"controller.K": 30, "loop.duration": 0.5})
    assert {k: r["values"]["atsm"] for k, r in _table(d).items()} == want
    assert want != _expected("two-link", "atsm", {"loop.duration": 0.5})     # the gain took effect


@pytest.mark.parametrize("argv, names", [
    (["two-link", "--controller", "atsm,nope"], "'nope'"),
    (["nope"], "'nope'"),
    (["two-link", "--controller", "atsm,feng,atsm"], "repeats"),
    (["two-link", "--controller", "atsm,"], "--controller"),
    (["two-link", "--controller", "atsm,feng", "--set", "controller.K=30"], "controller.K"),
    (["two-link", "--set", "controller.K=30"], "controller.K"),      # default: every controller
    (["two-link", "--controller", "atsm,feng", "--set", "plant.m2=-1"], "plant.m2"),
    (["two-link", "--set", "plant.mass=2"], "plant.mass"),
    (["two-link", "--set", "plant.m2"], "plant.m2"),
    (["two-link", "--duration", "-1"], "-1"),
])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(capsys, tmp_path, argv, names):
    rrd, plots = tmp_path / "rrd", tmp_path / "plots"
    code, out, err = _cli(capsys, "compare", *argv, "--rrd-dir", str(rrd), "--plots", str(plots))
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("mjsmc: error:") and names in err
    assert not rrd.exists() and not plots.exists()


def test_rrd_dir_gets_one_recording_per_controller(capsys, tmp_path):
    d = _json(capsys, "two-link", "--controller", "feng,atsm", "--duration", "0.2", "--rrd-dir", str(tmp_path / "r"))
    assert d["controllers"] == ["feng", "atsm"]
    files = sorted(p.name for p in (tmp_path / "r").iterdir())
    assert files == ["two-link-atsm.rrd", "two-link-feng.rrd"]
    assert all((tmp_path / "r" / f).stat().st_size > 0 for f in files)


@pytest.mark.slow
def test_plots_writes_the_two_overlays_deterministically(capsys, tmp_path):
    pytest.importorskip("matplotlib")
    code, out, err = _cli(capsys, "compare", "two-link", "--controller", "atsm,defoort", "--duration", "0.2",
                          "--plots", str(tmp_path / "a"))
    assert code == 0, err
    names = ["compare-two-link-output.png", "compare-two-link-input.png"]
    assert [line for line in out.splitlines() if line.startswith("wrote ")] == \
        [f"wrote {tmp_path / 'a' / n}" for n in names]
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == sorted(names)
    res = compare("two-link", ["atsm", "defoort"], {"loop.duration": 0.2}, plots_dir=tmp_path / "b")
    assert [p.name for p in res.figures] == names
    for n in names:
        png = (tmp_path / "a" / n).read_bytes()
        assert png.startswith(b"\x89PNG") and png == (tmp_path / "b" / n).read_bytes()
