"""The layout holds: few top-level modules, no import circle, every import points down the
layers, no function over 60 lines. Imports inside functions count: they are read from the
source, not from what happens to be loaded."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "p2a"

#: Low to high. A module may import its own layer or a lower one, never a higher one. The
#: root package ``p2a`` (its lazy public names) sits above everything and nothing inside
#: imports it for a name.
LAYERS = [
    {"p2a._lazy", "p2a.validation", "p2a.atomic", "p2a.config", "p2a.checkpoint", "p2a._calibration",
     "p2a._open_set"},
    {"p2a.geometry"},
    {"p2a.uncertainty", "p2a.prediction", "p2a.metrics", "p2a.datasets", "p2a.drawing"},
    {"p2a.alignment"},
    {"p2a.gp"},
    {"p2a.model"},
    {"p2a.predictors"},
    {"p2a.skills"},
    {"p2a.bench", "p2a.sim.physics"},
    {"p2a.sim.takeover"},
    {"p2a.sim.network"},
    {"p2a.sim.scenarios"},
    {"p2a.sim", "p2a.gui"},
]


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


MODULES = _modules()


def _imports(path: Path) -> set[str]:
    """The p2a modules ``path`` imports anywhere in its code (doctests are not code)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("p2a"):
            for alias in node.names:        # `from p2a.x import y` may name the module p2a.x.y
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in MODULES else node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("p2a")}
    return found


GRAPH = {name: _imports(path) - {name} for name, path in MODULES.items()}


def _layer(name: str) -> int:
    best, depth = None, -1
    for i, layer in enumerate(LAYERS):
        for prefix in layer:
            if (name == prefix or name.startswith(prefix + ".")) and prefix.count(".") > depth:
                best, depth = i, prefix.count(".")
    return len(LAYERS) if name == "p2a" else best


def test_every_module_has_a_layer():
    assert [m for m in MODULES if _layer(m) is None] == []


def test_at_most_twelve_top_level_modules():
    top = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(top) <= 12, top


def test_no_import_points_up_a_layer():
    """A lower layer never reaches into a higher one (the root ``p2a`` counts as the top)."""
    up = [(m, d) for m, deps in GRAPH.items() for d in deps
          if m != "p2a" and _layer(d) > _layer(m)]
    assert up == []


def test_no_import_circle():
    """Tarjan's strongly connected components over the module graph: each is one module."""
    index, low, stack, on, cycles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in GRAPH.get(v, ()):
            if w not in MODULES:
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
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(MODULES):
        if v not in index:
            visit(v)
    assert cycles == []


def _long_functions(folder: Path, limit: int = 60) -> list[str]:
    out = []
    for path in sorted(folder.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > limit:
                    out.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name} ({length} lines)")
    return out


@pytest.mark.parametrize("folder", ["p2a", "experiments"])
def test_no_function_over_sixty_lines(folder):
    assert _long_functions(ROOT / folder) == []


def test_the_checks_see_a_planted_circle_and_an_upward_import(monkeypatch):
    """The graph checks are not vacuous: an edge from the GP layer up to the model, and back,
    is both an upward import and a circle."""
    assert "p2a.gp.model_set" in GRAPH and "p2a.model.geogp" in GRAPH
    planted = {m: set(d) for m, d in GRAPH.items()}
    planted["p2a.gp.model_set"].add("p2a.model.geogp")
    monkeypatch.setitem(globals(), "GRAPH", planted)
    with pytest.raises(AssertionError):
        test_no_import_points_up_a_layer()
    with pytest.raises(AssertionError):
        test_no_import_circle()
