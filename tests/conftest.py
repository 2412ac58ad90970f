"""Suite-wide set-up: shared runs, and the order the suite runs in.

Markers (registered in pyproject.toml, which also sets ``--strict-markers``):

* ``slow``: over about half a second of CPU, or using a module fixture that is: a
  thesis-horizon run, a sweep, figures, a subprocess, a Ray cluster, a pip install.
  ``python -m pytest -q -m "not slow"`` is the quick subset.
* ``subprocess``: starts a process (the command line as a user runs it, pip, pytest, rerun, a
  sweep's process pool); all but a bare interpreter start are also ``slow``.
* ``ray``: starts a local Ray cluster (the sweep's Ray backend); also ``slow``.

Under ``-n 2 --dist loadgroup`` (README) tests are handed to the two workers one by one in
collection order, except that the tests of one ``xdist_group`` go to one worker together (a
module whose tests share an expensive module fixture, or the examples' one install). The
collection puts modules holding Ray or slow tests first, so the long units start first and the
short ones even out the end; xdist's own reordering (by group size) is turned off for that.
"""

from __future__ import annotations

import numpy as np
import pytest


# ------------------------------------------------------------------------------ shared runs

def _read_only(res):
    """The result's arrays made read-only: a test that writes into a shared run fails there."""
    arrays = [res.trace.t, res.trace.ticks_ns, *res.trace.signals.values(), *res.metrics.values()]
    for a in arrays:
        if isinstance(a, np.ndarray):
            a.flags.writeable = False
    return res


@pytest.fixture(scope="session")
def shared_run():
    """``mjsmc.run(scenario, controller, overrides)``, each distinct call run once per test
    process and its result shared (read-only arrays). Runs are deterministic (tested in
    test_two_link_control.py, test_structure.py, test_scenarios.py), so a shared result is the one
    each test would have made. A call with ``rrd`` is not shared: it runs (and records) again."""
    from mjsmc.api import run

    cache: dict = {}

    def shared(scenario, controller=None, overrides=None, rrd=None):
        if rrd is not None:
            return run(scenario, controller, overrides=overrides, rrd=rrd)
        key = (scenario, controller, repr(sorted((overrides or {}).items())))
        if key not in cache:
            cache[key] = _read_only(run(scenario, controller, overrides=overrides))
        return cache[key]

    return shared


@pytest.fixture
def reproduce_shares_runs(monkeypatch, shared_run):
    """``mjsmc reproduce TABLE`` (mjsmc.reproduce.reproduce) in this test makes its runs through
    :func:`shared_run`: a table whose runs another test makes too runs them once."""
    import mjsmc.reproduce

    monkeypatch.setattr(mjsmc.reproduce, "run", shared_run)


# ------------------------------------------------------------------------------------ order

@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(config, items):
    """Modules holding a Ray test first (the longest waits), then those holding a slow test, then
    the rest; each module's tests stay together, in their order."""
    rank: dict = {}
    for i, item in enumerate(items):
        mod = item.nodeid.split("::", 1)[0]
        r = 0 if item.get_closest_marker("ray") else 1 if item.get_closest_marker("slow") else 2
        first = rank.get(mod, (r, i))
        rank[mod] = (min(first[0], r), first[1])
    items.sort(key=lambda it: rank[it.nodeid.split("::", 1)[0]])


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_make_scheduler(config, log):
    """``--dist loadgroup`` in collection order (see above) instead of largest group first."""
    if config.getoption("dist") == "loadgroup":
        from xdist.scheduler import LoadGroupScheduling

        config.option.loadscopereorder = False
        return LoadGroupScheduling(config, log)
    return None
