"""What a file or folder given to a command is, so that giving the wrong one (a preset to
``run``, a study to ``--catenary``, a results folder to ``run``) is one line saying what it is
and which command takes it, not the schema errors of the kind that was expected."""
from __future__ import annotations

from pathlib import Path
from typing import Any

# what each kind of input is called, and the command that takes it ({path}: the input)
INPUT_KINDS = {
    "study": ("a study file", "`python -m workbench run {path}` runs it (docs/STUDIES.md)"),
    "catenary": ("a catenary file", "give it as `--catenary {path}` (simulate, elasticity, stitch-calibrate) "
                                    "or as model.catenary in a study"),
    "pantograph": ("a pantograph file", "give it as `--pantograph {path}` (simulate) or as model.pantograph "
                                        "in a study"),
    "results": ("a study's results folder", "`python -m workbench report {path}` rebuilds its report "
                                            "(docs/RESULTS_FORMAT.md)"),
    "store": ("a run store", "`python -m workbench store info --store {path}` describes it"),
}


STUDY_KEYS = {"kind", "model", "parameters", "speeds_kmh", "objective", "options", "execution", "scenarios"}


def _component_kind(data: dict) -> str | None:
    """'catenary' or 'pantograph' when most of a mapping's keys are that schema's fields."""
    from .schema import Catenary, Pantograph

    keys = {k for k in data if isinstance(k, str)} - {"name", "description", "source", "kind", "schema"}
    if not keys:
        return None
    best = max(((len(keys & set(m.model_fields)), name) for name, m in (("catenary", Catenary),
                                                                         ("pantograph", Pantograph))))
    return best[1] if best[0] * 2 > len(keys) else None


def data_kind(data: Any) -> str | None:
    """'study', 'catenary', 'pantograph' or 'results' (a summary.json) for a parsed YAML or JSON
    mapping that looks like one; None."""
    if not isinstance(data, dict):
        return None
    if {"study", "provenance"} <= set(data):      # a results folder's summary.json
        return "results"
    if "head" in data:     # a pantograph's own field; its model and parameters (a registered model) are a study's words too
        return _component_kind(data)
    if "model" in data and (STUDY_KEYS & set(data)) - {"model", "kind"}:
        return "study"
    if "parameters" in data and "kind" in data:
        return "study"
    return _component_kind(data)


def folder_kind(path: Path) -> str | None:
    """'results' (a folder with summary.json) or 'store' (runs/ and claims/ folders) or None."""
    if (path / "summary.json").is_file():
        return "results"
    if (path / "runs").is_dir() or ((path / "claims").is_dir() and (path / "histories").is_dir()):
        return "store"
    return None


def wrong_kind(path: str | Path, found: str, expected: str) -> str:
    """The one line: 'x.yaml is a study file, not a catenary file: `python -m workbench run x.yaml` runs it'."""
    what, use = INPUT_KINDS[found]
    return f"{path} is {what}, not {expected}: {use.format(path=path)}"
