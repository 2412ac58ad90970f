"""The results file's transactions under an interrupt."""

from __future__ import annotations

import pytest

from mjsmc.sweep.db import ResultsDB


def _row(key: str) -> dict:
    return {"run_key": key, "sweep_key": "sk", "scenario": "two-link", "controller": "atsm", "params": {},
            "overrides": {}, "seed": 0, "noise_seed": 0, "metrics": {"iae": [1.0]}, "diverged": False,
            "diverged_at": None, "diverged_reason": None, "wall_s": 0.1}


class _InterruptAfterCommit:
    """A connection whose cursors raise KeyboardInterrupt just after COMMIT has gone through, as
    a Ctrl-C landing between the commit and the return does."""

    def __init__(self, conn):
        self._conn = conn

    def __getattr__(self, name):
        return getattr(self._conn, name)

    def cursor(self):
        cur = self._conn.cursor()

        class Cursor:
            def __getattr__(self, name):
                return getattr(cur, name)

            def execute(self, sql, *args):
                out = cur.execute(sql, *args)
                if sql == "COMMIT":
                    raise KeyboardInterrupt
                return out

        return Cursor()


def test_a_ctrl_c_just_after_commit_stays_a_ctrl_c_and_keeps_the_row(tmp_path):
    db = ResultsDB(tmp_path / "r.sqlite")
    real = db.conn
    db.conn = _InterruptAfterCommit(real)
    with pytest.raises(KeyboardInterrupt):
        db.insert([_row("a")])
    db.conn = real
    assert [r["run_key"] for r in db.rows()] == ["a"]
    db.close()


def test_reading_tools_open_the_results_file_read_only_and_never_change_it(tmp_path, capsys, monkeypatch):
    import hashlib
    import sqlite3

    from mjsmc.cli import main

    monkeypatch.chdir(tmp_path)
    db = tmp_path / "s.sqlite"
    with ResultsDB(db) as w:
        w.insert([_row("a"), _row("b")])
    digest = hashlib.sha256(db.read_bytes()).hexdigest()
    with ResultsDB(db, create=False) as r:
        assert [x["run_key"] for x in r.rows()] == ["a", "b"]
        with pytest.raises(sqlite3.OperationalError, match="readonly"):
            r.conn.execute("DELETE FROM runs")
    assert hashlib.sha256(db.read_bytes()).hexdigest() == digest


@pytest.mark.parametrize("content", [b"", b"not a database at all, just text\n", None])
def test_a_file_that_is_not_a_results_file_is_one_line_and_left_alone(tmp_path, content):
    import sqlite3

    from mjsmc.errors import ConfigError

    path = tmp_path / "x.sqlite"
    if content is None:                       # a foreign SQLite database
        con = sqlite3.connect(path)
        con.execute("CREATE TABLE t (a)")
        con.commit()
        con.close()
    else:
        path.write_bytes(content)
    before = path.read_bytes()
    with pytest.raises(ConfigError, match="not a results file"):
        ResultsDB(path, create=False)
    assert path.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["x.sqlite"]
