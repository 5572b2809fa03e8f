"""The package's layers point one way (docs: model → system → solvers → analyses → study → cli).

Reference: the import statements themselves, read with ``ast`` (no module is imported): no
module-level import cycle, and no package importing one from a higher layer.
"""

from __future__ import annotations

import ast
from pathlib import Path

import rotordesign

ROOT = Path(rotordesign.__file__).parent

# top-level module or subpackage -> layer (a package may import its own layer and the ones below)
LAYER = {
    **dict.fromkeys(
        ("errors", "strict_yaml", "typed_mapping", "units", "linalg", "progress", "casadi_calls"), 0
    ),
    "system": 1,
    "forces": 2,  # laws on a SecondOrderSystem's DOFs
    "model": 3,  # assembles the system and its forces from the rotor's description
    **dict.fromkeys(("hb", "continuation", "integrate", "stability", "bifurcations"), 4),
    **dict.fromkeys(("optimise", "plots"), 5),
    "analyses": 6,
    **dict.fromkeys(("study", "calibrate"), 7),
    **dict.fromkeys(("cli", "__main__"), 8),
}
KNOWN_CYCLES: list[set[str]] = []


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    modules = {module_name(p): p for p in ROOT.rglob("*.py")}
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for name, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                for alias in node.names:
                    full = f"{node.module}.{alias.name}"
                    target = full if full in modules else node.module
                    if target in modules:
                        graph[name].add(target)
            elif isinstance(node, ast.Import):
                graph[name].update(a.name for a in node.names if a.name in modules)
        graph[name].discard(name)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[set[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(component)

    for v in graph:
        if v not in index:
            visit(v)
    return found


def layer(module: str) -> int | None:
    parts = module.split(".")
    return LAYER.get(parts[1]) if len(parts) > 1 else None


def test_no_import_cycles():
    found = [c for c in cycles(import_graph()) if c not in KNOWN_CYCLES]
    assert found == []


def test_no_package_imports_from_a_higher_layer():
    upward = [
        f"{a} imports {b}"
        for a, targets in import_graph().items()
        for b in targets
        if layer(a) is not None and layer(b) is not None and layer(b) > layer(a)
    ]
    assert upward == []


def test_the_checker_sees_a_cycle_and_an_upward_import():
    """The checks above can fail: a made-up graph with both faults."""
    graph = {"rotordesign.model.a": {"rotordesign.study.b"}, "rotordesign.study.b": set()}
    graph["rotordesign.study.b"].add("rotordesign.model.a")
    assert cycles(graph) == [{"rotordesign.model.a", "rotordesign.study.b"}]
    assert layer("rotordesign.study.b") > layer("rotordesign.model.a")
