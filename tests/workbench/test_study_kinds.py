"""The study-kind registry (workbench/study_kinds.py): the package's kinds resolve, registration
is checked, entry points register, and the lists that read it agree with it."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

from workbench import study_kinds
from workbench.study_kinds import get, register_kind, unregister_kind

PACKAGE = ("oat", "local", "morris", "sobol", "optimise", "recommend", "pareto")


def test_package_kinds_resolve():
    from workbench.results import StudyResult

    assert study_kinds.names()[:len(PACKAGE)] == PACKAGE
    for name in PACKAGE:
        k = get(name)
        mod = k.study
        assert hasattr(mod, "Options") and hasattr(mod, "run") and (hasattr(mod, "plan") or hasattr(mod, "budget"))
        # a sensitivity kind plans its runs; a design kind searches (its budget bounds the runs)
        assert hasattr(mod, "plan") == k.sensitivity, name
        assert [fn.__module__ for fn in k.report_sections()] == [f"workbench.report.{name}"]
        assert issubclass(k.result_class(), StudyResult) and k.result_class() is not StudyResult
    assert [k.name for k in study_kinds.kinds() if k.design] == ["optimise", "recommend", "pareto"]
    assert [k.name for k in study_kinds.kinds() if k.multi_objective] == ["pareto"]
    assert get("oat").failed_exit_status(2) == 3 and get("optimise").failed_exit_status(2) == 0
    assert get("sobol").failed_exit_status(0) == 0


def test_unknown_kind_names_the_registered_ones_and_the_closest():
    with pytest.raises(ValueError, match=r"unknown kind 'optimize' \(did you mean 'optimise'\?\); allowed: oat, "):
        get("optimize")
    assert study_kinds.find("optimize") is None   # no alias: one name for one kind


@pytest.mark.parametrize("kw, message", [
    ({"name": "2d"}, "a plain identifier"),
    ({"nature": "screening"}, "nature 'screening': allowed: sensitivity, design"),
    ({"name": "oat"}, "a study kind 'oat' is registered already"),
])
def test_registration_is_checked(kw, message):
    args = {"name": "tmp_kind", "module": __name__, "title": "t", "nature": "sensitivity", **kw}
    name = args.pop("name")
    with pytest.raises(ValueError, match=message):
        register_kind(name, **args)
    assert study_kinds.find("tmp_kind") is None and get("oat").module == "workbench.studies.oat"


def test_entry_points_register_kinds(monkeypatch):
    class EntryPoint:
        def load(self):
            register_kind("from_entry_point", module=__name__, title="t", nature="design")

    import importlib.metadata

    monkeypatch.setattr(study_kinds, "_entry_points_loaded", False)
    monkeypatch.setattr(importlib.metadata, "entry_points",
                        lambda group: [EntryPoint()] if group == study_kinds.ENTRY_POINTS else [])
    try:
        assert "from_entry_point" in study_kinds.names()
        assert get("from_entry_point").realisations == study_kinds.REALISATIONS_USE["design"]
    finally:
        unregister_kind("from_entry_point")


def test_report_of_an_unregistered_kind_says_so(tmp_path):
    sys.path.insert(0, str(Path(__file__).parent / "fixtures"))
    import report_results as rr
    from workbench.report import kind_sections, load_results

    res = load_results(rr.sobol(tmp_path / "s"))
    res.summary["kind"] = "not_registered"
    (sec,) = kind_sections(res)
    assert "No report sections for study kind 'not_registered'" in sec.parts[0].text
