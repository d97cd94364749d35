"""The import graph of the four packages: no circle, no import against the layers.

The layers (docs/architecture.md) are refmodel <- adapters <- cases <- reports: a module
may import its own package and those to its left only. Every ``import``/``from ... import``
counts, also those inside functions (a deferred import that dodges a circle at run time
is still a circle in the design). The graph is read with :mod:`ast`, no third-party tool.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAYERS = ("refmodel", "adapters", "cases", "reports")


def module_files(root: Path, packages: Iterable[str]) -> dict[str, Path]:
    """Dotted module name -> file, for every .py file below the given top-level packages."""
    out = {}
    for pkg in packages:
        for path in sorted((root / pkg).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    return out


def _imported(node: ast.AST, module: str, is_package: bool, known: set[str]) -> list[str]:
    """The project modules an import node names (the most specific known module of each name)."""
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    elif isinstance(node, ast.ImportFrom):
        if node.level:
            base = module.split(".")
            base = base if is_package else base[:-1]
            base = base[: len(base) - (node.level - 1)]
            prefix = ".".join(base + ([node.module] if node.module else []))
        else:
            prefix = node.module or ""
        names = [f"{prefix}.{a.name}" for a in node.names] + [prefix]
    else:
        return []
    found = []
    for name in names:
        parts = name.split(".")
        while parts and ".".join(parts) not in known:
            parts.pop()
        if parts:
            found.append(".".join(parts))
    return found


def import_graph(root: Path, packages: Iterable[str] = LAYERS) -> dict[str, set[str]]:
    """Module -> the project modules it imports (self-imports and a package's own parents left out)."""
    files = module_files(root, packages)
    known = set(files)
    graph: dict[str, set[str]] = {}
    for module, path in files.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        is_package = path.name == "__init__.py"
        targets = set()
        for node in ast.walk(tree):
            targets.update(_imported(node, module, is_package, known))
        graph[module] = {t for t in targets if t != module and not module.startswith(t + ".")}
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def against_layers(graph: dict[str, set[str]], layers: tuple[str, ...] = LAYERS) -> list[str]:
    """Imports from a package into one to its right ("a -> b" lines)."""
    rank = {p: i for i, p in enumerate(layers)}
    return sorted(f"{a} -> {b}" for a, targets in graph.items() for b in targets
                  if rank[b.split(".")[0]] > rank[a.split(".")[0]])


def test_the_packages_have_no_import_circle() -> None:
    graph = import_graph(ROOT)
    assert len(graph) > 50  # the whole project was read
    assert circles(graph) == []


def test_no_import_runs_against_the_layers() -> None:
    assert against_layers(import_graph(ROOT)) == []


def _write(root: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")


def test_a_planted_circle_is_found(tmp_path: Path) -> None:
    """Three modules in a circle, one import deferred into a function, one relative."""
    _write(tmp_path, {
        "refmodel/__init__.py": "",
        "adapters/__init__.py": "",
        "cases/__init__.py": "",
        "reports/__init__.py": "",
        "cases/sub/__init__.py": "",
        "cases/sub/a.py": "from cases.sub import b\n",
        "cases/sub/b.py": "from .c import thing\n",
        "cases/sub/c.py": "def f():\n    import cases.sub.a\n",
        "cases/ok.py": "from cases.sub import a\nimport numpy\n",
    })
    graph = import_graph(tmp_path)
    assert graph["cases.sub.b"] == {"cases.sub.c"}
    assert circles(graph) == [["cases.sub.a", "cases.sub.b", "cases.sub.c"]]
    _write(tmp_path, {"cases/sub/c.py": "def f():\n    pass\n"})
    assert circles(import_graph(tmp_path)) == []


def test_a_planted_import_against_the_layers_is_found(tmp_path: Path) -> None:
    _write(tmp_path, {
        "refmodel/__init__.py": "",
        "refmodel/robot.py": "from reports.run import main\n",
        "adapters/__init__.py": "from refmodel import robot\n",
        "cases/__init__.py": "",
        "reports/__init__.py": "",
        "reports/run.py": "from adapters import registry\n",
    })
    assert against_layers(import_graph(tmp_path)) == ["refmodel.robot -> reports.run"]


@pytest.mark.parametrize("package", LAYERS)
def test_every_package_is_read(package: str) -> None:
    assert any(m == package or m.startswith(package + ".") for m in import_graph(ROOT))
