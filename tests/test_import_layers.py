"""The import graph of the packages: one-way layers and no circles (docs/EXTENDING.md, "The house").

Every import is read from the source (module level and inside functions alike: an import
deferred into a function to dodge a circle is still a circle), resolved to the file it loads,
and checked against the layer order below; a layer imports only from layers below it or
from itself, and no set of files imports itself round.
"""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# lowest first: a module may import from its own layer and the layers before it
LAYERS = [
    ("solvers",),
    ("workbench.plugins", "workbench.solver_kinds", "workbench.study_kinds"),   # the registries: nothing of ours
    ("workbench.validation", "workbench.standards", "workbench.progress", "workbench.realisations",
     "workbench.config"),
    ("workbench.catalogue", "workbench.outputs", "workbench.plausibility", "workbench.statics"),
    ("workbench.engine", "workbench.firstrun"),
    ("workbench.studies",),
    ("workbench.report",),
    ("workbench.results",),
    ("workbench.api", "workbench"),
    ("workbench.commands", "workbench.cli", "workbench.__main__"),
]


def _module_of(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _files() -> dict[str, Path]:
    out = {}
    for pkg in ("solvers", "workbench"):
        for p in (ROOT / pkg).rglob("*.py"):
            out[_module_of(p)] = p
    return out


def _is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def _imports(mod: str, path: Path, known: dict[str, Path]) -> set[str]:
    pkg = mod if _is_package(path) else mod.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name in known:
                    found.add(a.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target not in known:
                continue
            subs = [f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in known]
            found.update(subs)
            if len(subs) < len(node.names):
                found.add(target)
    found.discard(mod)
    return found


def _graph() -> dict[str, set[str]]:
    known = _files()
    return {m: _imports(m, p, known) for m, p in known.items()}


def _layer(mod: str) -> int:
    best, rank = -1, None
    for i, names in enumerate(LAYERS):
        for n in names:
            if (mod == n or mod.startswith(n + ".")) and len(n) > best:
                best, rank = len(n), i
    assert rank is not None, f"{mod} is in no layer of LAYERS: add it"
    return rank


def test_no_module_imports_from_a_layer_above_its_own():
    graph = _graph()
    upward = sorted(f"{m} -> {t}" for m, ts in graph.items() for t in ts
                    if _layer(t) > _layer(m) and not (t == "workbench" or m.startswith(t + ".")))
    assert not upward, "imports that run back up:\n" + "\n".join(upward)


def test_no_circles():
    graph = _graph()
    # package __init__ files that only re-export their submodules are not edges back up
    index, low, stack, on, circles, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w.startswith(v + ".") or v.startswith(w + "."):
                continue   # a package and its own submodules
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
                circles.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert not circles, "files that import each other round:\n" + "\n".join(" <-> ".join(c) for c in circles)
