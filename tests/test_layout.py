"""The source tree's shape: poise's modules import each other without a cycle, and no file is long.

Every import of a poise module counts, at module level and inside functions
alike: a function-local import hides a cycle from the interpreter, not from
the reader. ``from poise.a import b`` is an import of ``poise.a.b`` when that
is a module, else of ``poise.a``; a package's ``__init__`` is the module of
the package's own name, and importing ``poise.a.b`` from outside ``poise.a``
imports ``poise.a`` too (Python runs its ``__init__`` first).
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "src" / "poise"
#: The most lines a source file under src/poise may have.
MAX_LINES = 500



def _module_name(path: Path) -> str:
    """``src/poise/experiments/sweep/__init__.py`` → ``poise.experiments.sweep``."""
    parts = path.relative_to(SOURCE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    """Every poise module's name and file."""
    return {_module_name(path): path for path in sorted(SOURCE.rglob("*.py"))}


def _imported(node: ast.Import | ast.ImportFrom, module: str, is_package: bool, known: set[str]) -> Iterator[str]:
    """The poise modules one import statement of ``module`` names."""
    if isinstance(node, ast.Import):
        for alias in node.names:
            yield alias.name
        return
    if node.level:  # relative: from the package of ``module`` (itself, for a package's __init__)
        package = module.split(".")
        package = package if is_package else package[:-1]
        base = ".".join(package[:len(package) - node.level + 1] + ([node.module] if node.module else []))
    else:
        base = node.module or ""
    for alias in node.names:
        yield f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base


def import_graph() -> dict[str, set[str]]:
    """Module → the poise modules it imports (anywhere in its file)."""
    modules = _modules()
    known = set(modules)
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        targets: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target in _imported(node, name, is_package, known):
                    targets |= {t for t in _with_packages(target, name) if t in known and t != name}
        graph[name] = targets
    return graph


def _with_packages(target: str, importer: str) -> list[str]:
    """``target`` and the packages whose ``__init__`` importing it runs: those not already above ``importer``.

    Importing ``poise.a.b`` from outside ``poise.a`` runs ``poise/a/__init__.py`` first: what that imports
    must not lead back to the importer.
    """
    parts = target.split(".")
    above = {".".join(importer.split(".")[:n]) for n in range(1, importer.count(".") + 2)}
    return [".".join(parts[:n]) for n in range(1, len(parts) + 1) if ".".join(parts[:n]) not in above]


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in sorted(graph[node]):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def _cycle_path(graph: dict[str, set[str]], component: list[str]) -> str:
    """The shortest closed import path through a component's first module: ``a → b → c → a``."""
    members = set(component)
    start = component[0]
    came_from: dict[str, str] = {}
    frontier = [start]
    while frontier:  # breadth first, inside the component, back to start
        following = []
        for node in frontier:
            for target in sorted(graph[node] & members):
                if target == start:
                    path = [node]
                    while path[-1] != start:
                        path.append(came_from[path[-1]])
                    return " → ".join([*reversed(path), start])
                if target not in came_from:
                    came_from[target] = node
                    following.append(target)
        frontier = following
    raise AssertionError(f"{component} is not a cycle")


def test_a_cycle_is_found_and_shown_as_a_closed_path() -> None:
    """a → b → c → a is one component (d, importing into it, is not part of it); a package's __init__ counts."""
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c"]]
    assert _cycle_path(graph, ["a", "b", "c"]) == "a → b → c → a"
    assert _with_packages("poise.x.y", "poise.z") == ["poise.x", "poise.x.y"]
    assert _with_packages("poise.x.y", "poise.x.w") == ["poise.x.y"]  # poise.x is already running


def test_the_import_graph_can_be_walked_and_resolves_submodules() -> None:
    """Imports inside functions count, and a package's ``__init__`` is a module of the graph."""
    graph = import_graph()
    assert "poise.experiments.run" in graph["poise.cli"]  # inside a function
    assert "poise.epsac.controller" in graph["poise.epsac"]  # a package's __init__


def test_poise_modules_import_each_other_without_a_cycle() -> None:
    """No strongly connected component in poise's import graph."""
    graph = import_graph()
    found = [f"{_cycle_path(graph, component)} (all of: {', '.join(component)})" for component in cycles(graph)]
    assert not found, "import cycles:\n" + "\n".join(found)


def test_no_source_file_is_longer_than_the_limit() -> None:
    """No file under src/poise over :data:`MAX_LINES` lines."""
    lengths = {path.relative_to(SOURCE).as_posix(): len(path.read_text().splitlines())
               for path in SOURCE.rglob("*.py")}
    long = {name: n for name, n in lengths.items() if n > MAX_LINES}
    assert not long, f"files over {MAX_LINES} lines: {long}"
