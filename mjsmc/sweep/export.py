"""A results file as one flat table (CSV or Parquet), and reading such a table back.

One row per run. Columns, in order:

* the run's own columns: ``id``, ``run_key``, ``sweep_key``, ``scenario``, ``controller``,
  ``seed``, ``noise_seed``, ``diverged``, ``diverged_at``, ``diverged_reason``, ``wall_s``,
  ``version``, ``created_utc``;
* ``param.<key>`` for every swept key of any row (sorted by key; empty where a row's sweep
  did not sweep that key);
* ``metric.<name>[<channel>]`` for every metric and channel (metrics sorted by name,
  channels in their stored order); empty when the run diverged or the value is undefined.

Channel names: the input metrics (``tv``, ``energy``, ``control_index``, one value per plant
input) are named ``u1..um``; every other metric is per output channel and takes the names of
the run's sweep (its scenario's channels, e.g. ``joint-1``, ``joint-2``); an output value
beyond that list would be named ``y<i>`` (1-based).

In CSV an empty field is None, and ``diverged`` is ``True``/``False``; Parquet keeps typed
columns with nulls.
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mjsmc.errors import ConfigError
from mjsmc.sweep.db import ResultsDB

FORMATS = ("csv", "parquet")
RUN_COLUMNS = ("id", "run_key", "sweep_key", "scenario", "controller", "seed", "noise_seed", "diverged",
               "diverged_at", "diverged_reason", "wall_s", "version", "created_utc")
INPUT_METRICS = ("tv", "energy", "control_index")
INT_COLUMNS = ("id", "seed", "noise_seed")
FLOAT_COLUMNS = ("diverged_at", "wall_s")
BOOL_COLUMNS = ("diverged",)
PYARROW_HINT = "writing or reading Parquet needs pyarrow: pip install pyarrow"


def channel_label(metric: str, index: int, channels: Sequence[str]) -> str:
    """The name of channel ``index`` (0-based) of ``metric``: ``u<i>`` for an input metric,
    else the sweep's channel name (``y<i>`` past the end of ``channels``)."""
    if metric in INPUT_METRICS:
        return f"u{index + 1}"
    return channels[index] if index < len(channels) else f"y{index + 1}"


def metric_column(metric: str, label: str) -> str:
    """The column name of one metric channel: ``metric.<name>[<channel>]``."""
    return f"metric.{metric}[{label}]"


def sweep_channels(db: ResultsDB) -> dict[str, list[str]]:
    """Channel names per sweep key."""
    return {s["sweep_key"]: list(s["channels"]) for s in db.sweeps()}


def _scalar(v: Any) -> Any:
    """A param value as a table cell: numbers and strings as they are, anything else as JSON."""
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    return json.dumps(v, sort_keys=True)


def flatten(rows: Sequence[dict[str, Any]], channels: dict[str, list[str]]) -> tuple[list[str], list[dict[str, Any]]]:
    """The flat columns and records of ``rows`` (as from :meth:`ResultsDB.rows`);
    ``channels`` maps sweep keys to channel names."""
    params: set[str] = set()
    metric_cols: dict[str, list[str]] = {}   # metric -> its column names, in first-seen order
    records = []
    for r in rows:
        rec = {c: r[c] for c in RUN_COLUMNS}
        for k, v in (r["params"] or {}).items():
            params.add(k)
            rec[f"param.{k}"] = _scalar(v)
        chans = channels.get(r["sweep_key"], [])
        for name, values in (r["metrics"] or {}).items():
            cols = metric_cols.setdefault(name, [])
            for i, v in enumerate(values if isinstance(values, list) else [values]):
                col = metric_column(name, channel_label(name, i, chans))
                if col not in cols:
                    cols.append(col)
                rec[col] = None if v is None else float(v)
        records.append(rec)
    columns = list(RUN_COLUMNS) + [f"param.{k}" for k in sorted(params)]
    for name in sorted(metric_cols):
        columns += metric_cols[name]
    return columns, [{c: rec.get(c) for c in columns} for rec in records]


def _check_format(fmt: str) -> str:
    if fmt not in FORMATS:
        raise ConfigError(f"unknown export format {fmt!r}; known: {', '.join(FORMATS)}")
    return fmt


def _write_csv(columns: list[str], records: list[dict[str, Any]], out: Path) -> None:
    with open(out, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for rec in records:
            w.writerow(["" if rec[c] is None else rec[c] for c in columns])


def _import_pyarrow():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ConfigError(PYARROW_HINT) from None
    return pa, pq


def _arrow_type(pa, column: str, values: list[Any]):
    if column in INT_COLUMNS:
        return pa.int64()
    if column in BOOL_COLUMNS:
        return pa.bool_()
    if column in FLOAT_COLUMNS or column.startswith("metric."):
        return pa.float64()
    if column.startswith("param."):
        present = [v for v in values if v is not None]
        if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
            return pa.int64()
        if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
            return pa.float64()
    return pa.string()


def _write_parquet(columns: list[str], records: list[dict[str, Any]], out: Path) -> None:
    pa, pq = _import_pyarrow()
    arrays, fields = [], []
    for c in columns:
        values = [rec[c] for rec in records]
        typ = _arrow_type(pa, c, values)
        if typ == pa.string():
            values = [None if v is None else str(v) for v in values]
        elif typ == pa.float64():
            values = [None if v is None else float(v) for v in values]
        arrays.append(pa.array(values, type=typ))
        fields.append(pa.field(c, typ))
    pq.write_table(pa.Table.from_arrays(arrays, schema=pa.schema(fields)), str(out))


def export(db_path: str | Path, out_path: str | Path, fmt: str = "csv") -> int:
    """Write every run of the results file ``db_path`` to ``out_path`` as one flat table
    (``fmt`` "csv" or "parquet"); returns the number of rows written."""
    from mjsmc.outputs import output_file

    _check_format(fmt)
    out = output_file(out_path, "the export", inputs=[db_path])     # never the results file itself
    if fmt == "parquet":
        _import_pyarrow()   # fail before reading anything
    with ResultsDB(db_path, create=False) as db:
        columns, records = flatten(db.rows(), sweep_channels(db))
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")           # written whole, then renamed
    try:
        (_write_csv if fmt == "csv" else _write_parquet)(columns, records, tmp)
        os.replace(tmp, out)
    except OSError as exc:
        raise ConfigError(f"cannot write {str(out)!r}: {exc.strerror or exc}") from None
    finally:
        tmp.unlink(missing_ok=True)
    return len(records)


def _parse_param(text: str) -> Any:
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    try:
        return json.loads(text)
    except ValueError:
        return text


def _parse_cell(column: str, text: str) -> Any:
    if text == "":
        return None
    if column in INT_COLUMNS:
        return int(text)
    if column in BOOL_COLUMNS:
        return text == "True"
    if column in FLOAT_COLUMNS or column.startswith("metric."):
        return float(text)
    if column.startswith("param."):
        return _parse_param(text)
    return text


def _read_csv(path: Path) -> list[dict[str, Any]]:
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        return [{c: _parse_cell(c, v) for c, v in rec.items()} for rec in reader]


def _read_parquet(path: Path) -> list[dict[str, Any]]:
    _, pq = _import_pyarrow()
    out = pq.read_table(str(path)).to_pylist()
    for rec in out:
        for c, v in rec.items():
            if isinstance(v, float) and math.isnan(v):
                rec[c] = None
            elif c.startswith("param.") and isinstance(v, str):
                rec[c] = _parse_param(v)
    return out


def read_table(path: str | Path) -> list[dict[str, Any]]:
    """Read a table written by :func:`export` (CSV or Parquet, told apart by content) as
    one dict per row, with the column types of the export (None for an empty cell)."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"no table file {str(p)!r}")
    with open(p, "rb") as f:
        magic = f.read(4)
    return _read_parquet(p) if magic == b"PAR1" else _read_csv(p)
