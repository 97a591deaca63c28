"""Bad input as one readable line: ``ConfigError`` and the wording of a pydantic validation error
(the file, the field path, the allowed range). Below the schema, which raises them on assignment;
imports nothing of the workbench."""
from __future__ import annotations

import math
import re
from typing import Any

from pydantic import BaseModel, ValidationError


class ConfigError(ValueError):
    """Bad input: the message names the file, the field path and the allowed range (a ``ValueError``,
    as a newcomer from numpy or pandas expects; an assignment to a schema object raises it too)."""



def _field_model(model: type[BaseModel], name: str):
    """The pydantic model class of a sub-field, or None for a leaf."""
    import typing

    ann = model.model_fields[name].annotation
    for cand in (ann, *typing.get_args(ann)):
        if isinstance(cand, type) and issubclass(cand, BaseModel):
            return cand
    return None


def limits(info) -> tuple[Any, str, Any, str]:
    """(lower, '[' or '(', upper, ']' or ')') of a field from its ge/gt/le/lt metadata (None: unbounded)."""
    lo = hi = None
    lo_s = hi_s = ""
    for m in info.metadata:
        for attr, sym in (("ge", "["), ("gt", "(")):
            if getattr(m, attr, None) is not None:
                lo, lo_s = getattr(m, attr), sym
        for attr, sym in (("le", "]"), ("lt", ")")):
            if getattr(m, attr, None) is not None:
                hi, hi_s = getattr(m, attr), sym
    return lo, lo_s or "(", hi, hi_s or ")"


def range_text(info) -> str:
    """'(0, 600]' for a field with gt=0, le=600; '' when it has no bound."""
    lo, lo_s, hi, hi_s = limits(info)
    if lo is None and hi is None:
        return ""
    return f"{lo_s}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{hi_s}"


def value_kind(info) -> str:
    """What a field holds, in words: 'number', 'integer', 'true/false', 'text', 'list', 'section', ..."""
    import typing

    import types

    ann = info.annotation
    if typing.get_origin(ann) is typing.Literal:
        return "one of " + ", ".join(repr(a) for a in typing.get_args(ann))
    union = typing.get_origin(ann) in (typing.Union, types.UnionType)
    args = [a for a in (typing.get_args(ann) if union else (ann,)) if a is not type(None)]
    if len(args) != 1:
        return "a choice of types"
    t = args[0]
    if isinstance(t, type) and issubclass(t, BaseModel):
        return "section"
    origin = typing.get_origin(t) or t
    return {float: "number", int: "integer", bool: "true/false", str: "text", list: "list", tuple: "list",
            dict: "mapping"}.get(origin, getattr(origin, "__name__", str(origin)))


def _bounds(root: type[BaseModel], loc: tuple) -> str:
    """Allowed range of the field at ``loc`` from its ge/gt/le/lt metadata."""
    model: Any = root
    info = None
    for part in loc:
        if not (isinstance(model, type) and issubclass(model, BaseModel)):
            break
        if part not in model.model_fields:
            break
        info = model.model_fields[part]
        model = _field_model(model, part)
    if info is None:
        return ""
    desc = f" ({info.description})" if info.description else ""
    rng = range_text(info)
    return f"; allowed range {rng}{desc}" if rng else desc


def _allowed_here(root: type[BaseModel], loc: tuple) -> str:
    """'; allowed here: a, b, c' for the section at ``loc`` (its field names, as written in a file)."""
    model: Any = root
    for part in loc:
        if not (isinstance(model, type) and issubclass(model, BaseModel)) or part not in model.model_fields:
            return ""
        model = _field_model(model, part)
    if not (isinstance(model, type) and issubclass(model, BaseModel)):
        return ""
    return "; allowed here: " + ", ".join(f.alias or n for n, f in model.model_fields.items())


def _model_at(root: type[BaseModel], loc: tuple):
    model: Any = root
    for part in loc:
        if not (isinstance(model, type) and issubclass(model, BaseModel)) or part not in model.model_fields:
            return None
        model = _field_model(model, part)
    return model if isinstance(model, type) and issubclass(model, BaseModel) else None


# pydantic's names of the branches of a union ('str', 'dict[any,any]', ...) in an error location
_BRANCH = re.compile(r"^(str|int|float|bool|none|list\[.*\]|dict\[.*\]|tuple\[.*\]|literal\[.*\]|function-.*)$")


def _loc(err: dict) -> tuple:
    return tuple(p for p in err["loc"] if not (isinstance(p, str) and _BRANCH.match(p)))


def _non_finite(value: Any) -> bool:
    try:
        return isinstance(value, (float, str)) and not math.isfinite(float(value))
    except ValueError:
        return False


def _one_error(err: dict, source: str, root: type[BaseModel], prefix: str) -> str:
    loc = tuple(p for p in _loc(err) if isinstance(p, str))
    path = ".".join(str(p) for p in _loc(err))
    full = f"{prefix}{path}" if path else prefix.rstrip(".")
    msg = err["msg"].replace("Value error, ", "")
    if _non_finite(err.get("input")) and err["type"] in ("less_than_equal", "less_than", "greater_than",
                                                         "greater_than_equal", "finite_number"):
        msg = f"{err['input']} is not a finite number"     # not 'should be less than or equal to 500'
    if err["type"] == "extra_forbidden":
        return f"{source}: {full}: unknown field{_allowed_here(root, loc[:-1])}"
    # a section's validator that names its field ('droppers.positions: ...'): name it in the path
    m = re.match(r"([a-z_][a-z0-9_]*(?:\.[a-z0-9_]+)*): (.*)", msg)
    model = _model_at(root, loc)
    if m and model is not None and m.group(1).split(".")[0] in model.model_fields:
        full = f"{full}.{m.group(1)}" if full else m.group(1)
        return f"{source}: {full}: {m.group(2)}{_bounds(root, loc + tuple(m.group(1).split('.')))}"
    return f"{source}: {full or '(top level)'}: {msg}{_bounds(root, loc)}"


def format_validation_error(exc: ValidationError, source: str, root: type[BaseModel], prefix: str = "") -> str:
    """One line: the first error, and the fields of any others."""
    errors = exc.errors()
    line = _one_error(errors[0], source, root, prefix)
    first = _loc(errors[0])
    others = [f"{prefix}{'.'.join(str(p) for p in _loc(e))}" or "(top level)" for e in errors[1:]
              if _loc(e) != first]      # the other branches of one union are one error
    if others:
        line += f" (and {len(others)} more: {', '.join(others[:5])}{', ...' if len(others) > 5 else ''})"
    return line


