"""What the model offers, for people: the presets with their sources and uncertain values, and
every parameter path of the schema with its unit, range, value and whether a study may vary it.
``python -m workbench presets`` and ``python -m workbench params`` print these."""
from __future__ import annotations

import re
import typing
from dataclasses import dataclass
from importlib import resources
from typing import Any

from pydantic import BaseModel

from .config.load import preset_names, range_text, value_kind
from .config.schema import Case

UNIT = re.compile(r"\[([^\]]*)\]")   # the first bracketed group of a description: its unit


@dataclass
class Preset:
    kind: str
    name: str
    source: str                 # the file's first comment line: what it is and where it comes from
    uncertain: list[str]        # "dotted.path: comment" of each value the file marks uncertain


def _preset_text(kind: str, name: str) -> str:
    return (resources.files("workbench") / "presets" / kind / f"{name}.yaml").read_text(encoding="utf-8")


def preset(kind: str, name: str) -> Preset:
    """A preset's source line and the values its file marks 'uncertain' (by their dotted paths)."""
    lines = _preset_text(kind, name).splitlines()
    head = " ".join(ln.lstrip("#").strip() for ln in lines[:next((i for i, ln in enumerate(lines)
                                                                  if not ln.startswith("#")), len(lines))])
    source = re.split(r"(?<=[.\]])\s+(?=[A-Z])", head, maxsplit=1)[0]   # its first sentence
    stack: list[tuple[int, str]] = []
    uncertain = []
    for ln in lines:
        body, _, comment = ln.partition("#")
        m = re.match(r"^(\s*)([A-Za-z_][\w]*)\s*:", body)
        if m:
            indent = len(m.group(1))
            while stack and stack[-1][0] >= indent:
                stack.pop()
            stack.append((indent, m.group(2)))
        if "uncertain" in comment.lower() and m:
            uncertain.append(f"{'.'.join(k for _, k in stack)}: {comment.strip()}")
    return Preset(kind, name, source, uncertain)


def presets() -> list[Preset]:
    return [preset(kind, n) for kind in ("catenary", "pantograph") for n in preset_names(kind)]


@dataclass
class Param:
    path: str
    unit: str
    range: str
    kind: str                   # number, integer, true/false, one of ..., list, ...
    value: Any                  # the preset's (or the default) value; None when not resolved
    variable: bool              # a study may vary it (a real-valued field)
    description: str


def _leaves(model: type[BaseModel], prefix: str):
    for name, info in model.model_fields.items():
        path = f"{prefix}{name}"
        sub, listed = None, typing.get_origin(info.annotation) is list
        for cand in (info.annotation, *typing.get_args(info.annotation)):
            if isinstance(cand, type) and issubclass(cand, BaseModel):
                sub = cand
        if sub is not None:   # a list of sections: its items by index, e.g. catenary.irregularity.<i>.rms
            yield from _leaves(sub, path + (".<i>." if listed else "."))
        else:
            yield path, info


def params(case: dict | None = None, sections: tuple[str, ...] = ("catenary", "pantograph", "contact", "operation",
                                                                   "analysis", "solver")) -> list[Param]:
    """Every leaf field of the case schema under ``sections``; with a resolved ``case`` (a dict),
    the value it holds, and only the fields that this model has (e.g. a 2-mass pantograph has no
    upper_frame)."""
    out = []
    for section in sections:
        for path, info in _leaves(_section(section), section + "."):
            value = None
            if case is not None and ".<i>." in path:
                value = None      # one row per item field; the case's own items are in its YAML
            elif case is not None:
                parent = _get(case, path.rsplit(".", 1)[0])
                if not isinstance(parent, dict):
                    continue          # a section this model leaves out (null)
                value = parent.get(path.rsplit(".", 1)[1])
            desc = info.description or ""
            kind = value_kind(info)
            if path == "solver.kind":   # the solver registry's kinds (workbench/engine/solvers.py)
                from .solver_kinds import kinds

                kind = "one of " + ", ".join(repr(k) for k in kinds())
            m = UNIT.search(desc) if kind in ("number", "integer") else None   # text and choices have none
            out.append(Param(path, m.group(1) if m else "", range_text(info), kind, value,
                             kind == "number", UNIT.sub("", desc, count=1).strip()))
    return out


def _get(case: dict, path: str) -> Any:
    node: Any = case
    for part in path.split("."):
        node = node.get(part) if isinstance(node, dict) else None
    return node


def _section(name: str) -> type[BaseModel]:
    ann = Case.model_fields[name].annotation
    for cand in (ann, *typing.get_args(ann)):
        if isinstance(cand, type) and issubclass(cand, BaseModel):
            return cand
    raise KeyError(name)
