"""Sweep export and report: Wilson intervals, success fractions, worst runs, flat tables, maps.

Every results file here is built from synthetic rows through ResultsDB.insert (no simulation).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

from mjsmc.errors import ConfigError
from mjsmc.scenarios import get_scenario
from mjsmc.sweep.db import ResultsDB
from mjsmc.sweep.export import export, read_table
from mjsmc.sweep.maps import robustness_maps
from mjsmc.sweep.report import (
    FALLBACK_BOUND,
    default_bound,
    format_report,
    success,
    summarize,
    wilson_interval,
)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
MET = "max_error_after_transient"


def _row(key: str, controller: str, params: dict, metrics: dict | None, *, sweep_key: str = "sk",
         scenario: str = "two-link", diverged_at: float | None = None, reason: str | None = None) -> dict:
    diverged = metrics is None
    return {"run_key": key, "sweep_key": sweep_key, "scenario": scenario, "controller": controller,
            "params": params, "overrides": {"loop.duration": 1.0, **params}, "seed": 3, "noise_seed": 7,
            "metrics": metrics, "diverged": diverged, "diverged_at": diverged_at if diverged else None,
            "diverged_reason": reason if diverged else None, "wall_s": 0.25}


def _db(path: Path, rows: list[dict], channels=("joint-1", "joint-2"), spec: dict | None = None,
        sweeps: dict[str, tuple] | None = None) -> Path:
    with ResultsDB(path) as db:
        for key, chans in (sweeps or {"sk": channels}).items():
            db.register_sweep(key, spec or {"grid": [], "random": []}, chans)
        db.insert(rows)
    return path


def _wilson_reference(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson's interval written out independently: the roots in p of (p̂ - p)² = z² p(1-p)/n."""
    p_hat = k / n
    a = 1 + z * z / n
    b = -(2 * p_hat + z * z / n)
    c = p_hat * p_hat
    disc = math.sqrt(max(b * b - 4 * a * c, 0.0))
    return (-b - disc) / (2 * a), (-b + disc) / (2 * a)


# --------------------------------------------------------------------------- Wilson interval


def test_wilson_interval_matches_published_values():
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=5e-5)
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=5e-5)
    lo, hi = wilson_interval(10, 10)
    assert hi == 1.0 and lo == pytest.approx(0.7225, abs=5e-5)


@pytest.mark.parametrize("k,n", [(0, 1), (1, 1), (3, 7), (7, 10), (12, 40), (99, 100), (250, 1000)])
def test_wilson_interval_equals_the_quadratic_roots_and_scipy(k, n):
    assert wilson_interval(k, n) == pytest.approx(_wilson_reference(k, n), abs=1e-12)
    stats = pytest.importorskip("scipy.stats")
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert wilson_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-9)


def test_wilson_interval_of_no_trials_is_the_unit_interval():
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_wilson_interval_narrows_with_a_smaller_z():
    lo95, hi95 = wilson_interval(5, 10)
    lo68, hi68 = wilson_interval(5, 10, z=1.0)
    assert lo95 < lo68 < 0.5 < hi68 < hi95


@pytest.mark.parametrize("k,n", [(11, 10), (-1, 10), (1.5, 10)])
def test_wilson_interval_rejects_impossible_counts(k, n):
    with pytest.raises(ConfigError):
        wilson_interval(k, n)


# --------------------------------------------------------------------------- success and bounds


def test_success_needs_every_channel_finite_and_within_the_bound():
    ok = _row("a", "atsm", {}, {MET: [0.01, 0.05]})
    assert success(ok, 0.05)                                    # equal to the bound counts
    assert not success(_row("b", "atsm", {}, {MET: [0.01, 0.051]}), 0.05)   # one channel above
    assert not success(_row("c", "atsm", {}, {MET: [0.01, None]}), 0.05)    # undefined channel
    assert not success(_row("d", "atsm", {}, {MET: [0.01, float("nan")]}), 0.05)
    assert not success(_row("e", "atsm", {}, None, diverged_at=0.3), 0.05)  # diverged
    assert not success(_row("f", "atsm", {}, {"iae": [0.0, 0.0]}), 0.05)    # metric absent


def test_success_uses_the_named_metric():
    r = _row("a", "atsm", {}, {MET: [0.5, 0.5], "iae": [0.01, 0.02]})
    assert not success(r, 0.05)
    assert success(r, 0.05, metric="iae")


def test_default_bound_reads_the_scenario_success_bound(monkeypatch):
    metrics = get_scenario("two-link").data["metrics"]
    monkeypatch.setitem(metrics, "success_bound", 0.125)
    assert default_bound("two-link") == 0.125


def test_default_bound_falls_back_without_a_stated_bound(monkeypatch):
    metrics = get_scenario("two-link").data["metrics"]
    monkeypatch.delitem(metrics, "success_bound", raising=False)
    assert default_bound("two-link") == FALLBACK_BOUND == 0.05


# --------------------------------------------------------------------------- summary and report


def _seven_of_ten(tmp_path: Path) -> Path:
    rows = [_row(f"ok{i}", "atsm", {"plant.m2": 1.0 + i}, {MET: [0.01, 0.02], "iae": [1.0, 1.0]}) for i in range(7)]
    rows += [_row("big1", "atsm", {"plant.m2": 20.0}, {MET: [0.3, 0.02], "iae": [2.0, 1.0]}),
             _row("big2", "atsm", {"plant.m2": 21.0}, {MET: [0.01, 0.9], "iae": [3.0, 1.0]}),
             _row("div", "atsm", {"plant.m2": 22.0}, None, diverged_at=0.4, reason="non-finite state")]
    rows += [_row(f"f{i}", "feng", {"plant.m2": 1.0 + i}, {MET: [0.01, 0.01], "iae": [1.0, 1.0]}) for i in range(4)]
    return _db(tmp_path / "s.sqlite", rows)


def test_summary_fraction_and_interval_of_7_successes_in_10(tmp_path):
    s = summarize(_seven_of_ten(tmp_path), bound=0.05)
    st = s["scenarios"]["two-link"]["controllers"]["atsm"]
    assert (st["n"], st["successes"], st["diverged"]) == (10, 7, 1)
    assert st["fraction"] == pytest.approx(0.7)
    assert st["ci"] == pytest.approx(_wilson_reference(7, 10), abs=1e-12)
    feng = s["scenarios"]["two-link"]["controllers"]["feng"]
    assert (feng["n"], feng["successes"], feng["ci"][1]) == (4, 4, 1.0)


def test_summary_bound_decides_success(tmp_path):
    s = summarize(_seven_of_ten(tmp_path), bound=1.0)
    assert s["scenarios"]["two-link"]["controllers"]["atsm"]["successes"] == 9   # only the diverged run fails
    assert s["scenarios"]["two-link"]["bound_source"] == "given"


def test_summary_without_bound_uses_the_scenario_default(tmp_path, monkeypatch):
    monkeypatch.setitem(get_scenario("two-link").data["metrics"], "success_bound", 0.5)
    s = summarize(_seven_of_ten(tmp_path))
    assert s["scenarios"]["two-link"]["bound"] == 0.5
    assert s["scenarios"]["two-link"]["controllers"]["atsm"]["successes"] == 8   # 0.3 passes, 0.9 does not


def test_worst_runs_list_diverged_first_then_by_largest_channel(tmp_path):
    s = summarize(_seven_of_ten(tmp_path), bound=0.05, worst=3)
    worst = s["scenarios"]["two-link"]["controllers"]["atsm"]["worst"]
    assert [w["params"]["plant.m2"] for w in worst] == [22.0, 21.0, 20.0]
    assert worst[0]["diverged"] and worst[0]["value"] is None and worst[0]["diverged_at"] == 0.4
    assert worst[1]["value"] == 0.9 and not worst[1]["success"]
    assert all(isinstance(w["id"], int) for w in worst)


def test_worst_zero_lists_none_and_negative_is_rejected(tmp_path):
    path = _seven_of_ten(tmp_path)
    assert summarize(path, bound=0.05, worst=0)["scenarios"]["two-link"]["controllers"]["atsm"]["worst"] == []
    with pytest.raises(ConfigError, match="worst"):
        summarize(path, bound=0.05, worst=-1)


def test_summary_rejects_an_unknown_metric_naming_it(tmp_path):
    with pytest.raises(ConfigError, match="'settle_tme'"):
        summarize(_seven_of_ten(tmp_path), metric="settle_tme")


def test_summary_rejects_a_negative_bound(tmp_path):
    with pytest.raises(ConfigError, match="-0.1"):
        summarize(_seven_of_ten(tmp_path), bound=-0.1)


def test_report_states_the_success_definition_and_the_interval(tmp_path):
    text = format_report(summarize(_seven_of_ten(tmp_path), bound=0.05))
    assert MET in text and "<= the bound" in text and "B = 0.05" in text and "Wilson" in text
    lo, hi = _wilson_reference(7, 10)
    atsm_line = next(line for line in text.splitlines() if line.strip().startswith("atsm"))
    assert atsm_line.split()[1:4] == ["10", "7", "0.700"]
    assert f"[{lo:.3f}, {hi:.3f}]" in atsm_line
    assert "diverged at t = 0.4 s (non-finite state)" in text


# --------------------------------------------------------------------------- export


def _export_db(tmp_path: Path) -> Path:
    """Two sweeps: three output channels and two inputs, then a sweep of another key."""
    rows = [
        _row("r1", "proposed", {"plant.a": 0.5, "loop.substeps": 2},
             {"iae": [1.5, 2.5, 0.1], "tv": [3.0, 4.0], MET: [0.01, None, 0.02]}),
        _row("r2", "proposed", {"plant.a": 0.75, "loop.substeps": 3}, None, diverged_at=1.25, reason="|x| > 1e6"),
        _row("r3", "wen-cheng", {"plant.a": 0.5, "loop.substeps": 2},
             {"iae": [0.1 + 0.2, 1e-300, 7.0], "tv": [0.0, 1.0 / 3.0], MET: [0.5, 0.25, 0.125]}),
        _row("r4", "wen-cheng", {"plant.b": -1.0}, {"iae": [1.0, 2.0, 3.0], "tv": [5.0, 6.0], MET: [0.0, 0.0, 0.0]},
             sweep_key="sk2"),
    ]
    return _db(tmp_path / "e.sqlite", [dict(r, scenario="vtol-aircraft") for r in rows],
               sweeps={"sk": ("x1", "x2", "x3"), "sk2": ("x1", "x2", "x3")})


def _expected_flat(db_path: Path) -> list[dict]:
    """The flat table as the documented rule states it, built from the db rows directly."""
    with ResultsDB(db_path, create=False) as db:
        rows = db.rows()
    out = []
    for r in rows:
        flat = {c: r[c] for c in ("id", "run_key", "sweep_key", "scenario", "controller", "seed", "noise_seed",
                                  "diverged", "diverged_at", "diverged_reason", "wall_s", "version", "created_utc")}
        for k in ("plant.a", "loop.substeps", "plant.b"):
            flat[f"param.{k}"] = r["params"].get(k)
        m = r["metrics"] or {}
        for i, ch in enumerate(("x1", "x2", "x3")):
            flat[f"metric.iae[{ch}]"] = m["iae"][i] if m else None
            flat[f"metric.{MET}[{ch}]"] = m[MET][i] if m else None
        for i in range(2):
            flat[f"metric.tv[u{i + 1}]"] = m["tv"][i] if m else None
        out.append(flat)
    return out


def test_export_columns_name_outputs_by_channel_and_inputs_u1_to_um(tmp_path):
    out = tmp_path / "t.csv"
    export(_export_db(tmp_path), out, "csv")
    header = out.read_text().splitlines()[0].split(",")
    assert header[:13] == ["id", "run_key", "sweep_key", "scenario", "controller", "seed", "noise_seed", "diverged",
                           "diverged_at", "diverged_reason", "wall_s", "version", "created_utc"]
    assert header[13:16] == ["param.loop.substeps", "param.plant.a", "param.plant.b"]
    assert set(header[16:]) == {"metric.iae[x1]", "metric.iae[x2]", "metric.iae[x3]", "metric.tv[u1]",
                                "metric.tv[u2]", f"metric.{MET}[x1]", f"metric.{MET}[x2]", f"metric.{MET}[x3]"}


def test_csv_export_round_trip_equals_the_db_rows(tmp_path):
    db = _export_db(tmp_path)
    out = tmp_path / "t.csv"
    assert export(db, out, "csv") == 4
    back = read_table(out)
    assert back == _expected_flat(db)
    assert back[1]["diverged"] is True and back[1]["metric.iae[x1]"] is None and back[1]["diverged_at"] == 1.25
    assert back[0]["diverged"] is False and back[0]["diverged_reason"] is None
    assert back[0]["metric.max_error_after_transient[x2]"] is None          # an undefined value stays None
    assert back[2]["metric.iae[x1]"] == 0.1 + 0.2                           # floats exact, not rounded
    assert back[0]["param.loop.substeps"] == 2 and isinstance(back[0]["param.loop.substeps"], int)
    assert back[3]["param.plant.a"] is None and back[3]["param.plant.b"] == -1.0


def test_parquet_export_round_trip_equals_the_db_rows(tmp_path):
    pytest.importorskip("pyarrow")
    db = _export_db(tmp_path)
    out = tmp_path / "t.parquet"
    assert export(db, out, "parquet") == 4
    assert out.read_bytes()[:4] == b"PAR1"
    back = read_table(out)
    assert back == _expected_flat(db)
    assert back[1]["diverged"] is True and back[1]["metric.tv[u2]"] is None


def test_parquet_columns_are_typed(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    out = tmp_path / "t.parquet"
    export(_export_db(tmp_path), out, "parquet")
    schema = pq.read_schema(out)
    assert str(schema.field("id").type) == "int64"
    assert str(schema.field("diverged").type) == "bool"
    assert str(schema.field("metric.iae[x1]").type) == "double"
    assert str(schema.field("param.loop.substeps").type) == "int64"


def test_export_of_an_empty_file_writes_the_header_only(tmp_path):
    db = _db(tmp_path / "empty.sqlite", [])
    out = tmp_path / "t.csv"
    assert export(db, out, "csv") == 0
    assert read_table(out) == []


def test_export_rejects_an_unknown_format_naming_it(tmp_path):
    with pytest.raises(ConfigError, match="'xlsx'"):
        export(_export_db(tmp_path), tmp_path / "t.xlsx", "xlsx")


def test_missing_results_file_raises_config_error(tmp_path):
    missing = tmp_path / "nope.sqlite"
    with pytest.raises(ConfigError, match="nope.sqlite"):
        export(missing, tmp_path / "t.csv", "csv")
    with pytest.raises(ConfigError, match="nope.sqlite"):
        summarize(missing)
    with pytest.raises(ConfigError, match="nope.csv"):
        read_table(tmp_path / "nope.csv")
    assert not missing.exists()                                  # reading never creates a file


def test_parquet_without_pyarrow_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    with pytest.raises(ConfigError, match="pip install pyarrow"):
        export(_export_db(tmp_path), tmp_path / "t.parquet", "parquet")


# --------------------------------------------------------------------------- robustness maps


def _grid_db(tmp_path: Path, diverge: bool = True) -> Path:
    """A 3 x 3 x 2 grid over plant.m1, plant.m2, plant.m3 for two controllers; with ``diverge``,
    feng diverges at the largest plant.m2."""
    rows = []
    for c in ("atsm", "feng"):
        for m1 in (0.4, 0.8, 1.2):
            for m2 in (0.6, 2.1, 3.6):
                for m3 in (1.0, 2.0):
                    p = {"plant.m1": m1, "plant.m2": m2, "plant.m3": m3}
                    key = f"{c}-{m1}-{m2}-{m3}"
                    if diverge and c == "feng" and m2 == 3.6:
                        rows.append(_row(key, c, p, None, diverged_at=0.5, reason="non-finite"))
                    else:
                        v = m1 + m2 * (2 if c == "feng" else 1) + m3
                        rows.append(_row(key, c, p, {"iae": [v, 2 * v], MET: [0.01, 0.01]}))
    grid = [{"key": k, "values": v} for k, v in
            (("plant.m1", [0.4, 0.8, 1.2]), ("plant.m2", [0.6, 2.1, 3.6]), ("plant.m3", [1.0, 2.0]))]
    return _db(tmp_path / f"g{int(diverge)}.sqlite", rows, spec={"grid": grid, "random": []})


def _red_pixels(path: Path) -> int:
    from matplotlib.image import imread

    img = imread(path)
    return int(((img[..., 0] > 0.8) & (img[..., 1] < 0.3) & (img[..., 2] < 0.3)).sum())


@pytest.mark.slow
def test_maps_are_png_files_one_per_parameter_and_per_pair_and_controller(tmp_path):
    pytest.importorskip("matplotlib")
    paths = robustness_maps(_grid_db(tmp_path), tmp_path / "maps")
    names = {p.name for p in paths}
    assert len(paths) == len(names) == 3 + 3 * 2
    assert {"iae-joint-1-vs-plant.m1.png", "iae-joint-1-vs-plant.m2.png", "iae-joint-1-vs-plant.m3.png"} <= names
    for pair in ("plant.m1-plant.m2", "plant.m1-plant.m3", "plant.m2-plant.m3"):
        assert {f"iae-joint-1-{pair}-atsm.png", f"iae-joint-1-{pair}-feng.png"} <= names
    for p in paths:
        assert p.parent == tmp_path / "maps"
        assert p.read_bytes()[:8] == PNG_SIGNATURE


@pytest.mark.slow
def test_maps_mark_diverged_runs(tmp_path):
    pytest.importorskip("matplotlib")
    with_div = robustness_maps(_grid_db(tmp_path, diverge=True), tmp_path / "a")
    without = robustness_maps(_grid_db(tmp_path, diverge=False), tmp_path / "b")
    name = "iae-joint-1-plant.m1-plant.m2-feng.png"
    assert _red_pixels(tmp_path / "a" / name) > 100               # hatched cells where every run diverged
    assert _red_pixels(tmp_path / "b" / name) == 0
    assert len(with_div) == len(without)


@pytest.mark.slow
def test_maps_of_a_named_channel_carry_its_name(tmp_path):
    pytest.importorskip("matplotlib")
    paths = robustness_maps(_grid_db(tmp_path), tmp_path / "maps", channel="joint-2")
    assert all("joint-2" in p.name for p in paths) and len(paths) == 9
    with pytest.raises(ConfigError, match="joint-9"):
        robustness_maps(_grid_db(tmp_path), tmp_path / "maps", channel="joint-9")


@pytest.mark.slow
def test_maps_of_a_random_sweep_bin_the_samples(tmp_path):
    pytest.importorskip("matplotlib")
    import numpy as np

    rng = np.random.default_rng(0)
    rows = []
    for i in range(60):
        a, b = float(rng.uniform(0, 1)), float(np.exp(rng.uniform(-2, 2)))
        m = None if a > 0.9 else {"iae": [a + b, 1.0], MET: [0.0, 0.0]}
        rows.append(_row(f"r{i}", "atsm", {"plant.a": a, "plant.b": b}, m, diverged_at=0.1))
    spec = {"grid": [], "random": [{"key": "plant.a", "dist": "uniform", "a": 0, "b": 1},
                                   {"key": "plant.b", "dist": "loguniform", "a": 0.135, "b": 7.39}]}
    paths = robustness_maps(_db(tmp_path / "r.sqlite", rows, spec=spec), tmp_path / "maps")
    assert sorted(p.name for p in paths) == ["iae-joint-1-plant.a-plant.b-atsm.png", "iae-joint-1-vs-plant.a.png",
                                             "iae-joint-1-vs-plant.b.png"]
    assert all(p.read_bytes()[:8] == PNG_SIGNATURE for p in paths)
    assert _red_pixels(tmp_path / "maps" / "iae-joint-1-plant.a-plant.b-atsm.png") > 0


def test_maps_reject_an_unknown_metric(tmp_path):
    pytest.importorskip("matplotlib")
    with pytest.raises(ConfigError, match="'iea'"):
        robustness_maps(_grid_db(tmp_path), tmp_path / "maps", metric="iea")


def test_maps_without_matplotlib_say_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(ConfigError, match=r"pip install 'mjsmc\[plots\]'"):
        robustness_maps(_grid_db(tmp_path), tmp_path / "maps")
