"""The sweep results database: one SQLite file, one row per run.

Each work unit's rows are written in one transaction (WAL journal, synchronous FULL), and a
run's key is UNIQUE: a sweep killed at any moment (kill -9 included) loses at most the units
in flight, and re-running the same command skips every stored key, so the file ends with the
rows of an uninterrupted sweep, none lost and none duplicated.

Columns: ``id``, ``run_key``, ``sweep_key`` (the first sweep that ran it), ``scenario``,
``controller``, ``params`` (JSON: the swept values), ``overrides`` (JSON: every override of
the run), ``seed`` (the sweep's sampling seed), ``noise_seed`` (the run's measurement-noise
seed), ``metrics`` (JSON {name: [per channel]}; NULL when diverged), ``diverged`` (0/1),
``diverged_at`` [s], ``diverged_reason``, ``wall_s`` (this run's share of its batch's wall
time), ``version`` (mjsmc), ``created_utc``.
"""

from __future__ import annotations

import datetime as _dt
import json
import sqlite3
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from mjsmc.errors import ConfigError

SCHEMA = """
CREATE TABLE IF NOT EXISTS sweeps (
    sweep_key TEXT PRIMARY KEY,
    spec TEXT NOT NULL,
    channels TEXT NOT NULL,
    created_utc TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    run_key TEXT NOT NULL UNIQUE,
    sweep_key TEXT NOT NULL REFERENCES sweeps(sweep_key),
    scenario TEXT NOT NULL,
    controller TEXT NOT NULL,
    params TEXT NOT NULL,
    overrides TEXT NOT NULL,
    seed INTEGER NOT NULL,
    noise_seed INTEGER NOT NULL,
    metrics TEXT,
    diverged INTEGER NOT NULL,
    diverged_at REAL,
    diverged_reason TEXT,
    wall_s REAL NOT NULL,
    version TEXT NOT NULL,
    created_utc TEXT NOT NULL
);
"""

COLUMNS = ("id", "run_key", "sweep_key", "scenario", "controller", "params", "overrides", "seed", "noise_seed",
           "metrics", "diverged", "diverged_at", "diverged_reason", "wall_s", "version", "created_utc")
JSON_COLUMNS = ("params", "overrides", "metrics")


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


class ResultsDB:
    """A sweep results file: created on first use (``create=True``, the sweep that writes it), or
    an existing one opened read-only (``create=False``: report, export, maps, replay), which is
    never changed, not even its journal mode."""

    def __init__(self, path: str | Path, create: bool = True) -> None:
        self.path = Path(path)
        if not create and not self.path.is_file():
            raise ConfigError(f"no results file {str(self.path)!r}")
        try:
            if create:
                self.conn = sqlite3.connect(str(self.path), timeout=30.0, isolation_level=None)
                self.conn.execute("PRAGMA journal_mode=WAL")
                self.conn.execute("PRAGMA synchronous=FULL")
                self.conn.executescript(SCHEMA)
            else:
                self.conn = sqlite3.connect(self.path.resolve().as_uri() + "?mode=ro", uri=True, timeout=30.0,
                                            isolation_level=None)
                tables = {r[0] for r in self.conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
                if not {"runs", "sweeps"} <= tables:
                    self.conn.close()
                    raise ConfigError(f"{str(self.path)!r} is not a results file (no sweeps and runs tables)")
        except sqlite3.DatabaseError as exc:
            raise ConfigError(f"{str(self.path)!r} is not a results file: {exc}") from None

    def close(self) -> None:
        self.conn.close()

    def __enter__(self) -> ResultsDB:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def register_sweep(self, sweep_key: str, spec: dict[str, Any], channels: Sequence[str]) -> None:
        self.conn.execute("INSERT OR IGNORE INTO sweeps VALUES (?, ?, ?, ?)",
                          (sweep_key, json.dumps(spec, sort_keys=True), json.dumps(list(channels)), _now()))

    def sweep_spec(self, sweep_key: str) -> dict[str, Any] | None:
        """The stored specification of a sweep (None: not in this file)."""
        row = self.conn.execute("SELECT spec FROM sweeps WHERE sweep_key = ?", (sweep_key,)).fetchone()
        return None if row is None else json.loads(row[0])

    def plugin_files(self) -> list:
        """The ``--plugin`` files stored with this file's sweeps (for replay and report)."""
        from mjsmc.plugins import PluginFile

        files = {}
        for (spec,) in self.conn.execute("SELECT spec FROM sweeps ORDER BY created_utc"):
            for f in json.loads(spec).get("plugins", {}).get("files", []):
                files.setdefault(f["sha256"], PluginFile(f["path"], f["source"]))
        return list(files.values())

    def done_keys(self) -> set[str]:
        return {k for (k,) in self.conn.execute("SELECT run_key FROM runs")}

    def insert(self, rows: Iterable[dict[str, Any]]) -> int:
        """Insert rows in one transaction; a key already stored is skipped. Returns the count
        inserted."""
        from mjsmc import __version__

        now = _now()
        vals = [(r["run_key"], r["sweep_key"], r["scenario"], r["controller"],
                 json.dumps(r["params"], sort_keys=True), json.dumps(r["overrides"], sort_keys=True),
                 int(r["seed"]), int(r["noise_seed"]),
                 None if r["metrics"] is None else json.dumps(r["metrics"], sort_keys=True),
                 int(r["diverged"]), r["diverged_at"], r["diverged_reason"], float(r["wall_s"]), __version__, now)
                for r in rows]
        cur = self.conn.cursor()
        cur.execute("BEGIN IMMEDIATE")
        try:
            before = self.conn.total_changes
            cur.executemany(
                "INSERT OR IGNORE INTO runs (run_key, sweep_key, scenario, controller, params, overrides, seed, "
                "noise_seed, metrics, diverged, diverged_at, diverged_reason, wall_s, version, created_utc) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)", vals)
            n = self.conn.total_changes - before
            cur.execute("COMMIT")
        except BaseException:       # e.g. Ctrl-C, which may land after COMMIT has already finished
            if self.conn.in_transaction:
                cur.execute("ROLLBACK")
            raise
        return n

    def rows(self, where: str = "", args: Sequence[Any] = ()) -> list[dict[str, Any]]:
        """Rows as dicts, JSON columns decoded, in id order."""
        cur = self.conn.execute(f"SELECT {', '.join(COLUMNS)} FROM runs {where} ORDER BY id", tuple(args))
        out = []
        for rec in cur:
            d = dict(zip(COLUMNS, rec))
            for c in JSON_COLUMNS:
                d[c] = None if d[c] is None else json.loads(d[c])
            d["diverged"] = bool(d["diverged"])
            out.append(d)
        return out

    def row(self, row_id: int) -> dict[str, Any]:
        rows = self.rows("WHERE id = ?", (int(row_id),))
        if not rows:
            raise ConfigError(f"no run with id {row_id} in {str(self.path)!r}")
        return rows[0]

    def sweeps(self) -> list[dict[str, Any]]:
        cur = self.conn.execute("SELECT sweep_key, spec, channels, created_utc FROM sweeps ORDER BY created_utc")
        return [{"sweep_key": k, "spec": json.loads(s), "channels": json.loads(c), "created_utc": t}
                for k, s, c, t in cur]

    def count(self) -> int:
        return int(self.conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0])
