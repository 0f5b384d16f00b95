"""The layout's rules (doc/develop.md, "Layers"): each layer imports only the layers below
it, and no module imports itself through others. Checked with import-linter's contracts
in pyproject.toml and, module by module, with grimp, so that a future upward import or a
cycle fails CI."""

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[1]
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
LAYERS = next(c for c in CONFIG["contracts"] if c["type"] == "layers")["layers"]


@pytest.fixture(scope="module")
def graph():
    return grimp.build_graph("skidsteer", include_external_packages=True)


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    return env


def test_import_linter_contracts_are_kept():
    lint = Path(sys.executable).with_name("lint-imports")
    cmd = [str(lint)] if lint.exists() else [sys.executable, "-m", "importlinter.cli"]
    out = subprocess.run(cmd + ["--config", str(ROOT / "pyproject.toml")], cwd=ROOT,
                         capture_output=True, text=True, env=_env(), timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    assert f"{len(CONFIG['contracts'])} kept, 0 broken" in out.stdout


def _sccs(graph, modules):
    """Strongly connected components (Tarjan) of the module-level import graph."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.find_modules_directly_imported_by(v):
            if w not in modules:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            out.append(comp)

    for m in sorted(modules):
        if m not in index:
            visit(m)
    return out


def test_no_import_cycle_between_any_two_modules(graph):
    # every import counts, also those inside functions (grimp reads them all)
    modules = {m for m in graph.modules if m.startswith("skidsteer")}
    cycles = [sorted(c) for c in _sccs(graph, modules) if len(c) > 1]
    assert cycles == []


def test_every_module_belongs_to_a_layer(graph):
    # a new top-level module or package must be placed in a layer (pyproject.toml)
    names = {n.strip() for layer in LAYERS for n in layer.split("|")}
    top = {".".join(m.split(".")[:2]) for m in graph.modules
           if m.startswith("skidsteer.") and m.count(".") >= 1}
    assert top - names <= {"skidsteer.__main__"}, top - names


def test_an_upward_import_would_be_caught(graph):
    # the check is not vacuous: add model -> kinematic, the layers contract must break
    graph.add_import(importer="skidsteer.model.robot", imported="skidsteer.kinematic.qkmap",
                     line_number=1, line_contents="from ..kinematic.qkmap import X")
    try:
        layers = [grimp.Layer(*[n.strip() for n in layer.split("|")], independent=True)
                  for layer in LAYERS]
        illegal = graph.find_illegal_dependencies_for_layers(layers=layers)
        assert any(d.importer == "skidsteer.model" and d.imported == "skidsteer.kinematic"
                   for d in illegal)
    finally:
        graph.remove_import(importer="skidsteer.model.robot",
                            imported="skidsteer.kinematic.qkmap")


def test_a_cycle_would_be_caught(graph):
    graph.add_import(importer="skidsteer.solve._engine", imported="skidsteer.solve.steady",
                     line_number=1, line_contents="from .steady import X")
    modules = {m for m in graph.modules if m.startswith("skidsteer")}
    try:
        assert any(len(c) > 1 for c in _sccs(graph, modules))
    finally:
        graph.remove_import(importer="skidsteer.solve._engine",
                            imported="skidsteer.solve.steady")
