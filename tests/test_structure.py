"""The bench's structure, enforced: layering of the imports, the controller factory's blindness to
the actual plant, and one invariant over every scenario x controller (batch = single runs)."""

from __future__ import annotations

import ast
import inspect
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from mjsmc.loop import LoopConfig, run_loop
from mjsmc.scenarios import SCENARIOS

ROOT = Path(__file__).resolve().parents[1]


def _module_files() -> dict[str, Path]:
    """Every module of the package by its import name (controllers/ installs as mjsmc.controllers)."""
    out = {}
    for base, pkg in ((ROOT / "mjsmc", "mjsmc"), (ROOT / "controllers", "mjsmc.controllers")):
        for path in base.rglob("*.py"):
            rel = path.relative_to(base).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            out[".".join([pkg, *parts])] = path
    return out


MODULES = _module_files()


def _imports(name: str) -> set[str]:
    """The package-internal modules ``name`` imports directly (anywhere in the file)."""
    tree = ast.parse(MODULES[name].read_text())
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        else:
            continue
        found |= {t for t in targets if t in MODULES and t != "mjsmc"}
    return found


def _closure(name: str) -> set[str]:
    seen, todo = set(), [name]
    while todo:
        for m in _imports(todo.pop()):
            if m not in seen:
                seen.add(m)
                todo.append(m)
    return seen


def _under(names: set[str], *prefixes: str) -> set[str]:
    return {n for n in names if any(n == p or n.startswith(p + ".") for p in prefixes)}


CONTROLLERS = sorted(n for n in MODULES if n.startswith("mjsmc.controllers."))
PLANTS = sorted(n for n in MODULES if n.startswith("mjsmc.plants.")) + ["mjsmc.plant", "mjsmc.statespace"]


@pytest.mark.parametrize("module", CONTROLLERS)
def test_a_controller_imports_no_plant_loop_or_scenario(module):
    bad = _under(_closure(module), "mjsmc.plants", "mjsmc.plant", "mjsmc.statespace", "mjsmc.loop",
                 "mjsmc.scenarios", "mjsmc.api", "mjsmc.sweep", "mjsmc.reproduce", "mjsmc.record")
    assert not bad, f"{module} imports {sorted(bad)}"


@pytest.mark.parametrize("module", PLANTS)
def test_a_plant_imports_no_controller_scenario_or_loop(module):
    bad = _under(_closure(module), "mjsmc.controllers", "mjsmc.scenarios", "mjsmc.loop", "mjsmc.api",
                 "mjsmc.sweep", "mjsmc.reproduce")
    assert not bad, f"{module} imports {sorted(bad)}"


def test_the_loop_imports_only_its_own_leaves():
    assert _closure("mjsmc.loop") <= {"mjsmc.errors", "mjsmc.measurement", "mjsmc.nonideal", "mjsmc.trace"}


def test_the_layering_walk_sees_a_forbidden_import(tmp_path, monkeypatch):
    # the walker itself: a controller module that imports a plant is caught
    fake = tmp_path / "fake.py"
    fake.write_text("from mjsmc.plants import two_link\n")
    monkeypatch.setitem(MODULES, "mjsmc.controllers.fake", fake)
    assert "mjsmc.plants.two_link" in _closure("mjsmc.controllers.fake")


# ------------------------------------------------------------------ the controller factory

@pytest.mark.parametrize("name", list(SCENARIOS))
def test_controller_factory_takes_gains_nominal_and_loop_only(name):
    params = list(inspect.signature(SCENARIOS[name].controller).parameters)
    assert params == ["name", "gains", "nominal", "loop"]


def _numeric_plant_keys(scn, k: int = 2) -> list[str]:
    """The first k non-zero scalar numbers of the scenario's actual plant."""
    keys = [f for f, v in scn.data["plant"].items()
            if isinstance(v, float) and not isinstance(v, bool) and v != 0.0]
    return keys[:k]


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_controller_factory_gets_the_same_arguments_whatever_the_actual_plant(name):
    scn = SCENARIOS[name]
    seen = []

    def spy(cname, gains, nominal, loop):
        seen.append((cname, gains, nominal, loop))
        return scn.controller(cname, gains, nominal, loop)

    spied = replace(scn, controller=spy)
    keys = _numeric_plant_keys(scn)
    for c in scn.data["controllers"]:       # the scenario's own (a plug-in's factory is not the spied one)
        seen.clear()
        spied.setup(None, c)
        spied.setup([{f"plant.{k}": scn.data["plant"][k] * 1.3 for k in keys}], c)
        (n0, g0, nom0, l0), (n1, g1, nom1, l1) = seen
        assert (n0, g0, nom0, l0) == (n1, g1, nom1, l1)
        assert isinstance(l0, LoopConfig) and g0 == scn.data["controllers"][c] and nom0 == scn.data["nominal"]


# ------------------------------------------------------------------ batch = single, everywhere

# every scenario with its default controller in the quick subset (-m "not slow"); the other pairs are slow
CASES = [pytest.param(s.name, c, marks=() if c == s.default_controller else pytest.mark.slow)
         for s in SCENARIOS.values() for c in s.controllers]


@pytest.mark.parametrize("name, controller", CASES)
def test_a_batch_of_three_actual_plants_equals_three_single_runs_bit_for_bit(name, controller):
    scn = SCENARIOS[name]
    k1, *rest = _numeric_plant_keys(scn)
    k2 = rest[0] if rest else k1
    v1, v2 = scn.data["plant"][k1], scn.data["plant"][k2]
    members = [{f"plant.{k1}": v1 * 1.1}, {f"plant.{k2}": v2 * 0.9}, {f"plant.{k1}": v1 * 0.95, f"plant.{k2}": v2 * 1.05}]
    common = {"loop.duration": 0.25 if scn.data["loop"]["control_rate"] <= 200 else 0.1}
    batch = run_loop(scn.setup(members, controller, common))
    for i, m in enumerate(members):
        single = run_loop(scn.setup([m], controller, common))
        assert batch.signals.keys() == single.signals.keys()
        for key, v in single.signals.items():
            assert np.array_equal(v[:, 0], batch[key][:, i]), (i, key)


# ------------------------------------------------------------------ the README's architecture

def _architecture_block() -> list[str]:
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Architecture"):]
    block = section[section.index("```\nmodels/") + 4:]
    return block[: block.index("```")].splitlines()


def test_readme_architecture_names_every_module_and_only_existing_ones():
    lines = _architecture_block()
    for base in ("mjsmc", "controllers"):
        for path in sorted((ROOT / base).rglob("*.py")):
            if path.name == "__init__.py" and path.parent != ROOT / "mjsmc" / "scenarios":
                continue
            folder = path.parent.relative_to(ROOT).as_posix() + "/"
            assert any(folder in line and path.name in line.split(folder, 1)[1] for line in lines), \
                f"README architecture omits {path.relative_to(ROOT)}"
    for line in lines:
        first = line.split()[0] if line.split() else ""
        if first.endswith((".py", ".xml", ".md")) and "/" in first:
            assert (ROOT / first.rstrip(",")).exists(), f"README architecture names a missing {first}"


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_plant_controller_and_loop_share_one_control_period(name):
    scn = SCENARIOS[name]
    for c in scn.controllers:
        s = scn.setup(None, c, {"loop.control_rate": 2 * scn.data["loop"]["control_rate"]})
        h = s.loop.control_period
        assert h == 0.5 / scn.data["loop"]["control_rate"]
        assert s.controller.control_period == h
        assert s.plant.control_period == pytest.approx(h, rel=1e-12)


def test_a_setup_whose_parts_disagree_on_the_control_period_is_refused():
    from mjsmc.errors import ConfigError

    s = SCENARIOS["two-link"].setup()
    other = SCENARIOS["two-link"].setup(None, None, {"loop.control_rate": 400.0})
    with pytest.raises(ConfigError, match="control period"):
        replace(s, controller=other.controller)
