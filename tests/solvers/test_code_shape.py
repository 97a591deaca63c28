"""Code shape (issue 21): no function in ``solvers/`` or ``workbench/`` takes more than
``MAX_PARAMS`` parameters or spans more than ``MAX_LINES`` lines (a kernel's arguments grouped
in small tuples, a long kernel split into helpers). ``KNOWN_LONG`` lists the workbench
functions over either limit when the check came in, with their numbers at the time; the list
only shrinks (a listed function that is now within both limits fails the test until it is
taken off, so the list stays true). ``solvers/`` has no allow-list.

Run ``python -m tests.solvers.test_code_shape`` for the table of every offender."""
from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MAX_PARAMS = 20      # issue 21: "no function takes more than ~20 parameters"
MAX_LINES = 150      # issue 21: "... or spans more than ~150 lines"

# "path:qualified name": (lines, parameters) when the check came in; the lead shrinks it
KNOWN_LONG: dict[str, tuple[int, int]] = {
}


def _params(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    a = fn.args
    n = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs)
    return n + (a.vararg is not None) + (a.kwarg is not None)


def functions(folder: str):
    """(``path:qualname``, lines, parameters) of every function under ``folder``."""
    for path in sorted((ROOT / folder).rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=rel)

        def walk(node, prefix):
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    name = prefix + child.name
                    yield f"{rel}:{name}", child.end_lineno - child.lineno + 1, _params(child)
                    yield from walk(child, name + ".")
                elif isinstance(child, ast.ClassDef):
                    yield from walk(child, prefix + child.name + ".")
                else:
                    yield from walk(child, prefix)

        yield from walk(tree, "")


def offenders(folder: str) -> dict[str, tuple[int, int]]:
    return {k: (n, p) for k, n, p in functions(folder) if n > MAX_LINES or p > MAX_PARAMS}


def test_solvers_functions_are_short_and_take_few_parameters():
    bad = offenders("solvers")
    assert not bad, "over the limits (lines, parameters): " + ", ".join(f"{k} {v}" for k, v in bad.items())


def test_workbench_offenders_are_the_known_ones():
    bad = offenders("workbench")
    new = {k: v for k, v in bad.items() if k not in KNOWN_LONG}
    assert not new, "new functions over the limits (lines, parameters): " + ", ".join(f"{k} {v}" for k, v in new.items())
    fixed = sorted(k for k in KNOWN_LONG if k not in bad)
    assert not fixed, f"within the limits now: take them off KNOWN_LONG: {fixed}"


if __name__ == "__main__":
    for folder in ("solvers", "workbench"):
        for k, (n, p) in sorted(offenders(folder).items()):
            print(f"{k}: {n} lines, {p} parameters")
    sys.exit(0)
