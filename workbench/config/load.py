"""Presets, YAML loading, dotted-path overrides and readable validation errors."""
from __future__ import annotations

import copy
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import yaml
from pydantic import BaseModel, ValidationError

from .errors import (ConfigError, _field_model, format_validation_error, limits, range_text,  # noqa: F401
                     value_kind)
from .renames import RENAMED
from .schema import Case, Catenary, Pantograph


COMPONENTS = {"catenary": Catenary, "pantograph": Pantograph}


def preset_names(kind: str) -> list[str]:
    folder = resources.files("workbench") / "presets" / kind
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


# No study or model file nests anywhere near this deep or holds this many values; past these
# limits a file is hostile or broken (and a deep one would exhaust the parser's recursion).
MAX_DEPTH = 32
MAX_NODES = 200_000


def _check_shape(data: Any, source: str) -> None:
    """Reject nesting deeper than MAX_DEPTH and more than MAX_NODES values (aliases counted each
    time they are used, so a YAML 'billion laughs' is caught), iteratively and in bounded time."""
    stack, nodes = [(data, 0)], 0
    while stack:
        node, depth = stack.pop()
        nodes += 1
        if nodes > MAX_NODES:
            raise ConfigError(f"{source}: more than {MAX_NODES} values; not a study or model file")
        if isinstance(node, (dict, list)):
            if depth >= MAX_DEPTH:
                raise ConfigError(f"{source}: nested deeper than {MAX_DEPTH} levels; not a study or model file")
            stack.extend((v, depth + 1) for v in (node.values() if isinstance(node, dict) else node))


def parse_yaml(text: str, source: str) -> Any:
    """YAML text -> data; every failure (syntax, nesting, size) is a one-line ConfigError."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{source}: not valid YAML: {' '.join(str(exc).split())}") from None
    except RecursionError:
        raise ConfigError(f"{source}: nested too deeply (at most {MAX_DEPTH} levels)") from None
    _check_shape(data, source)
    return data


def read_yaml(path: Path, source: str, what: str = "file") -> Any:
    """Read and parse a UTF-8 YAML file; unreadable, binary or non-UTF-8 files are ConfigErrors."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{source}: cannot read {what} ({exc.strerror})") from None
    if b"\0" in raw:
        raise ConfigError(f"{source}: a binary file, not a YAML {what}")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{source}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start}); "
                          f"save the {what} as UTF-8") from None
    return parse_yaml(text, source)


def load_component(kind: str, ref: str | Mapping) -> tuple[dict, str]:
    """Return (raw dict, source label) for a preset name, a YAML file path or an inline dict."""
    if isinstance(ref, Mapping):
        return copy.deepcopy(dict(ref)), f"inline {kind}"
    if not str(ref).strip():
        raise ConfigError(f"{kind} '{ref}': empty; give a preset ({', '.join(preset_names(kind))}) or a YAML file")
    if ref in preset_names(kind):
        path = resources.files("workbench") / "presets" / kind / f"{ref}.yaml"
        data = yaml.safe_load(path.read_text())
        resolve_files(kind, data, Path(str(path)).parent)
        return data, f"preset {kind} '{ref}'"
    path = Path(ref)
    if path.suffix in (".yaml", ".yml") or path.exists():
        from .kinds import data_kind, folder_kind, wrong_kind

        if not path.exists():
            raise ConfigError(f"{ref}: no such file")
        if path.is_dir() and folder_kind(path):
            raise ConfigError(wrong_kind(ref, folder_kind(path), f"a {kind} file"))
        data = read_yaml(path, str(path), f"{kind} file")
        if data_kind(data) not in (None, kind):
            raise ConfigError(wrong_kind(ref, data_kind(data), f"a {kind} file"))
        if not isinstance(data, dict):
            raise ConfigError(f"{ref}: expected a mapping of {kind} fields")
        resolve_files(kind, data, path.resolve().parent)
        return data, str(path)
    raise ConfigError(
        f"{kind} '{ref}': neither a preset ({', '.join(preset_names(kind))}) nor a YAML file"
    )


# --------------------------------------------------------------------------- overrides
def _is_list(model: type[BaseModel], name: str) -> bool:
    """Whether a field holds a list of sections (its items are addressed by index: 'a.0.b')."""
    import typing

    ann = model.model_fields[name].annotation
    return typing.get_origin(ann) is list and _field_model(model, name) is not None


# dotted paths renamed, old -> new (renames.py): a study or ``--set`` written with the old name still reads
RENAMED_PATHS = {f"{section}.{old}": f"{section}.{new}" for section, names in RENAMED.items()
                 for old, new in names.items()}


def current_path(path: str) -> str:
    """``path`` under today's field names (``RENAMED_PATHS``): 'pantograph.uplift.static' ->
    'pantograph.lift_force.static'."""
    for old, new in RENAMED_PATHS.items():
        if path == old or path.startswith(old + "."):
            return new + path[len(old):]
    return path


def _walk(path: str, root: type[BaseModel]):
    """(FieldInfo of the last named field, None) along a dotted path whose list fields take an
    item index ('catenary.irregularity.0.amplitude'), or (None, why) where it names no field."""
    path = current_path(path) if root is Case else path
    model: type[BaseModel] | None = root
    info = None
    parts = path.split(".")
    index = False
    for i, part in enumerate(parts):
        if index:
            if not part.isdigit():
                return None, (f"'{path}': '{'.'.join(parts[:i])}' is a list; address an item by its index, "
                              f"e.g. '{'.'.join(parts[:i])}.0{'.' + '.'.join(parts[i:])}'")
            index = False
            continue
        if model is None:
            return None, f"'{path}': '{'.'.join(parts[:i])}' is a value, not a section"
        if part not in model.model_fields:
            return None, f"'{path}': unknown field '{part}'; allowed here: {', '.join(model.model_fields)}"
        info = model.model_fields[part]
        if model is Pantograph and part == "parameters" and i + 1 < len(parts):
            return _model_parameter(path, parts[i + 1:])
        index = _is_list(model, part)
        model = _field_model(model, part)
    return info, None


def _model_parameter(path: str, rest: list[str]):
    """A registered pantograph model's own parameter ('pantograph.parameters.strip_mass'): the
    field of a registered model's parameter schema that has it (the case's validation then
    checks it against the model the case names, ``Pantograph._model_parameters``)."""
    from .schema import PANTOGRAPH_MODELS

    for schema in PANTOGRAPH_MODELS.values():
        if rest[0] in schema.model_fields:
            return _walk(".".join(rest), schema)
    known = sorted({f for s in PANTOGRAPH_MODELS.values() for f in s.model_fields})
    return None, (f"'{path}': '{rest[0]}' is no registered pantograph model's parameter; "
                  f"registered: {', '.join(known) or 'none (pantograph.model is the lumped chain)'}")


def field_info(path: str, root: type[BaseModel] = Case):
    """The pydantic FieldInfo of a dotted path (list items by index: 'catenary.irregularity.0.rms'),
    or None if the path names no field; a path ending in an index gives the list's field."""
    info, why = _walk(path, root)
    return None if why else info


def check_path(path: str, root: type[BaseModel] = Case) -> None:
    """Raise ConfigError unless ``path`` (e.g. 'pantograph.head.mass', 'pantograph.head.modes.0.frequency')
    names a schema field."""
    _, why = _walk(path, root)
    if why:
        raise ConfigError(why)


def _item(node: list, part: str, path: str, where: str):
    if not part.isdigit():
        raise ConfigError(f"'{path}': '{where}' is a list; address an item by its index")
    k = int(part)
    if k >= len(node):
        raise ConfigError(f"'{path}': '{where}' has {len(node)} item{'s' * (len(node) != 1)}, no item {k}; "
                          f"give the list first (e.g. --set '{where}=[{{...}}]')")
    return k


def set_path(data: dict, path: str, value: Any) -> None:
    """Set ``data[a][b][c] = value`` for path 'a.b.c', creating sections as needed; a list item by
    its index ('a.0.c': the list must already have that item)."""
    parts = current_path(path).split(".")
    node = data
    for i, part in enumerate(parts[:-1]):
        where = ".".join(parts[:i + 1])
        if isinstance(node, list):
            nxt = node[_item(node, part, path, ".".join(parts[:i]))]
        else:
            nxt = node.get(part)
            if nxt is None:
                if parts[i + 1].isdigit():
                    raise ConfigError(f"'{path}': this model has no list '{where}'; give it first "
                                      f"(e.g. --set '{where}=[{{...}}]')")
                nxt = node[part] = {}
        if not isinstance(nxt, (dict, list)):
            raise ConfigError(f"'{path}': '{part}' is a value, not a section")
        node = nxt
    if isinstance(node, list):
        node[_item(node, parts[-1], path, ".".join(parts[:-1]))] = copy.deepcopy(value)
    else:
        node[parts[-1]] = copy.deepcopy(value)   # never alias the caller's mapping: later paths write into it


def get_path(obj: Any, path: str) -> Any:
    for part in current_path(path).split("."):
        if isinstance(obj, (list, tuple)):
            obj = obj[int(part)]
        else:
            obj = obj[part] if isinstance(obj, Mapping) else getattr(obj, part)
    return obj


# list fields whose items may name a file, relative to the YAML file that names it
FILE_LISTS = {"catenary": ("irregularity",), "pantograph": ("base_motion",)}


def resolve_files(kind: str, data: Any, base: Path) -> None:
    """Make the relative ``file`` of each item of ``kind``'s file lists relative to ``base``."""
    if not isinstance(data, dict):
        return
    for key in FILE_LISTS.get(kind, ()):
        items = data.get(key)
        for item in items if isinstance(items, list) else ():
            f = item.get("file") if isinstance(item, dict) else None
            if isinstance(f, str) and f.strip() and not Path(f).is_absolute():
                item["file"] = str(base / f)


def resolve_override_files(overrides: Mapping[str, Any], base: Path) -> dict[str, Any]:
    """``overrides`` with relative ``file`` names made relative to ``base`` (the YAML file that
    holds them): whole lists (``catenary.irregularity``) and single items' files
    (``catenary.irregularity.0.file``)."""
    out = {}
    for path, value in overrides.items():
        kind, _, rest = path.partition(".")
        if rest in FILE_LISTS.get(kind, ()) and isinstance(value, list):
            value = copy.deepcopy(value)
            resolve_files(kind, {rest: value}, base)
        elif (path.endswith(".file") and rest.split(".")[0] in FILE_LISTS.get(kind, ()) and isinstance(value, str)
              and value.strip() and not Path(value).is_absolute()):
            value = str(base / value)
        out[path] = value
    return out


def parse_assignment(text: str) -> tuple[str, Any]:
    """'pantograph.head.mass=7.0' -> ('pantograph.head.mass', 7.0); value parsed as YAML."""
    if "=" not in text:
        raise ConfigError(f"--set '{text}': expected dotted.path=value, e.g. pantograph.head.mass=7.0")
    path, raw = text.split("=", 1)
    path = path.strip()
    if not path:
        raise ConfigError(f"--set '{text}': no field path before '='; expected dotted.path=value")
    try:
        check_path(path)
    except ConfigError as exc:
        raise ConfigError(f"--set '{text}': {exc}") from None
    try:
        value = parse_yaml(raw, f"--set '{text}'")
    except ConfigError as exc:
        if "not valid YAML" not in str(exc):
            raise
        value = raw     # not YAML (e.g. an unclosed '['): the schema reports the string as the wrong type
    return path, value


def validate(model: type[BaseModel], data: Any, source: str, prefix: str = ""):
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(exc, source, model, prefix)) from None


# --------------------------------------------------------------------------- cases
def build_catenary(catenary: str | Mapping, overrides: Mapping[str, Any] | None = None,
                   source: str = "command line") -> Catenary:
    """A catenary alone (for its statics: elasticity, stitch calibration), with dotted
    ``catenary.*`` overrides; no pantograph or speed is needed."""
    cat, cat_src = load_component("catenary", catenary)
    validate(Catenary, cat, cat_src, "catenary.")
    data: dict[str, Any] = {"catenary": copy.deepcopy(cat)}
    for path, value in (overrides or {}).items():
        check_path(path)
        if not path.startswith("catenary."):
            raise ConfigError(f"{source}: '{path}': only catenary.* fields apply to a catenary alone")
        set_path(data, path, value)
    return validate(Catenary, data["catenary"], source, "catenary.")


def build_case(
    catenary: str | Mapping,
    pantograph: str | Mapping,
    speed_kmh: float,
    *,
    pantograph_count: int = 1,
    spacing: float | None = None,
    overrides: Mapping[str, Any] | None = None,
    extra: Mapping[str, Any] | None = None,
    source: str = "command line",
    components_checked: bool = False,
) -> Case:
    """Resolve presets/files, apply dotted overrides and validate the whole case, once;
    ``components_checked``: the two components were validated on their own already (a study's
    model, which builds many cases from them), else they are first, so errors name the file."""
    cat, cat_src = load_component("catenary", catenary)
    pan, pan_src = load_component("pantograph", pantograph)
    if not components_checked:
        validate(Catenary, cat, cat_src, "catenary.")
        validate(Pantograph, pan, pan_src, "pantograph.")
    data: dict[str, Any] = copy.deepcopy(dict(extra or {}))
    data["catenary"] = cat
    data["pantograph"] = pan
    op = data.setdefault("operation", {})
    op["speed_kmh"] = speed_kmh
    op["pantograph_count"] = pantograph_count
    if spacing is not None:
        op["spacing"] = spacing
    for path, value in (overrides or {}).items():
        try:
            check_path(path)
            set_path(data, path, value)
        except ConfigError as exc:
            raise ConfigError(f"{source}: {exc}") from None
    return validate(Case, data, source)
