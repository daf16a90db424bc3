"""The package's import graph has no circle: what a module imports when it
is imported (module level, outside functions and TYPE_CHECKING), each
import also importing the packages above it. Imports inside functions are
the lazy ones (plug-ins, heavy libraries on first use) and are not edges."""
from __future__ import annotations

import ast
from pathlib import Path

import toonshade

ROOT = Path(toonshade.__file__).resolve().parent


def modules() -> dict[str, Path]:
    out = {}
    for path in ROOT.rglob("*.py"):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _imported(name: str, path: Path) -> set[str]:
    """Modules ``name`` (its file ``path``) names in module-level imports."""
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    found: set[str] = set()
    todo = list(ast.parse(path.read_text("utf-8")).body)
    while todo:
        node = todo.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            continue
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            todo.extend(node.orelse)
            continue
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package[:len(package) - node.level + 1] + ([node.module] if node.module else []))
            found.add(base)
            found.update(f"{base}.{a.name}" for a in node.names)
        else:
            todo.extend(ast.iter_child_nodes(node))
    return found


def graph() -> dict[str, set[str]]:
    mods = modules()
    edges = {}
    for name, path in mods.items():
        deps = set()
        for target in _imported(name, path):
            parts = target.split(".")
            deps.add(target)
            # importing a.b.c imports a.b first (not an edge where a.b holds this module: it is importing it)
            deps.update(q for k in range(2, len(parts)) if not name.startswith((q := ".".join(parts[:k])) + "."))
        edges[name] = {d for d in deps if d in mods and d != name}
    return edges


def circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out = []
    for root in sorted(edges):
        if root in index:
            continue
        work = [(root, iter(sorted(edges[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(edges[w]))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    out.append(sorted(comp))
    return out


def test_no_import_circle():
    edges = graph()
    assert len(edges) > 100 and "toonshade.render" in edges["toonshade"]
    assert circles(edges) == []


def test_a_circle_is_found():
    """The check itself: a module-level import back into render's importers is a circle."""
    edges = graph()
    edges["toonshade.mesh.mesh"] = edges["toonshade.mesh.mesh"] | {"toonshade.render"}
    found = circles(edges)
    assert found and any({"toonshade.render", "toonshade.mesh.mesh"} <= set(c) for c in found)
