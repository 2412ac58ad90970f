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
