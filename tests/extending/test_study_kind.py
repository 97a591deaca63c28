"""Worked example: a new study kind in one file, registered through the public registry
(``workbench.study_kinds.register_kind``) without editing the package.

The ``grid`` kind runs a full-factorial grid over two parameters at one speed: ``points``
values per parameter, evenly spaced over its bounds, every combination run once.  This file
holds all of it: the options (``Options``), the plan (``plan``, which the dry run counts and
looks up in the store), the analysis (``run``: the table of the objective and its best point),
the report section (``section``), the results class (``GridResult``) and the registration.
The test writes a study YAML to tmp_path, runs it end to end through the API
(``workbench.run_study``), and checks what it wrote (summary.json, runs.parquet), the result
object, the command line's dry run and the HTML report.  The model is the ``quadratic`` test
function (workbench/studies/functions.py), so it takes a second; a catenary model runs the same.
"""
from __future__ import annotations

import sys

import numpy as np
import pandas as pd
import pytest
import yaml
from pydantic import BaseModel, ConfigDict, Field

import workbench
from workbench import cli
from workbench.config import ConfigError
from workbench.report.html import Note, Section, Table
from workbench.results import StudyResult
from workbench.study_kinds import find, register_kind, unregister_kind


# --------------------------------------------------------------------------- the kind
class Options(BaseModel):
    """``options`` of a grid study."""

    model_config = ConfigDict(extra="forbid")
    points: int = Field(5, ge=2, le=101, description="grid values per parameter, bounds included [-]")


def check(ctx) -> None:
    """What a run would reject, before anything runs (the dry run calls it too)."""
    ctx.require_bounds()
    if len(ctx.params) != 2 or len(ctx.speeds) != 1:
        raise ConfigError(f"{ctx.source}: kind 'grid': give two parameters and one speed "
                          f"(got {len(ctx.params)} and {len(ctx.speeds)})")


def axes(ctx) -> list[list[float]]:
    n = ctx.options.points
    return [list(np.linspace(p.bounds[0], p.bounds[1], n)) for p in ctx.params]


def plan(ctx):
    """Every combination of the two axes at the one speed, row-major (first parameter slowest)."""
    from workbench.studies.points import Point

    (a, b), (p, q) = axes(ctx), ctx.params
    return [Point({p.path: x, q.path: y}, ctx.speeds[0], {"individual": i * len(b) + j})
            for i, x in enumerate(a) for j, y in enumerate(b)]


def count(ctx) -> int:
    return ctx.options.points ** 2


def run(ctx):
    """(result, headline): the objective on the grid and its best point (the lowest, or the highest
    with ``objective.goal: maximise``)."""
    pts = plan(ctx)
    evals = ctx.evaluate(pts, "grid")
    (a, b), (p, q) = axes(ctx), ctx.params
    table = np.array([ctx.value(e) for e in evals]).reshape(len(a), len(b))
    sign = -1.0 if ctx.study.objective.goal == "maximise" else 1.0
    i, j = np.unravel_index(int(np.nanargmin(sign * table)), table.shape)
    best = {"values": {p.path: a[i], q.path: b[j]}, "objective": float(table[i, j])}
    result = {"axes": {p.path: a, q.path: b}, "objective": table.tolist(), "best": best}
    return result, (f"grid {len(a)} x {len(b)}: best {ctx.output} {best['objective']:.6g} at "
                    + ", ".join(f"{k}={v:g}" for k, v in best["values"].items()))


def section(res, colours) -> Section:
    """The report section: the objective on the grid, one row per value of the first parameter."""
    r = res.result
    (p, a), (q, b) = list(r["axes"].items())
    s = Section("grid", "Full-factorial grid", intro=f"{res.objective['output']} at every combination of {p} and {q}.")
    s.add(Table([f"{p} \\ {q}"] + [f"{y:g}" for y in b],
                [[f"{x:g}"] + [f"{v:.4g}" for v in row] for x, row in zip(a, r["objective"])]))
    s.add(Note(f"Best point: {', '.join(f'{k} = {v:g}' for k, v in r['best']['values'].items())}.", "good"))
    return s


class GridResult(StudyResult):
    """A grid study: ``table`` (one row per grid point: the two parameters and the objective)
    and ``best`` (the best point's values)."""

    @property
    def table(self):
        (p, a), (q, b) = list(self.result["axes"].items())
        return pd.DataFrame([{p: x, q: y, "objective": v}
                             for x, vs in zip(a, self.result["objective"]) for y, v in zip(b, vs)])

    @property
    def best(self) -> dict:
        return dict(self.result["best"]["values"])


KIND = register_kind("grid", module=sys.modules[__name__], title="full-factorial grid", nature="sensitivity",
                     sections=[section], result=GridResult,
                     realisations_use="the mean over the realisations at each grid point", replace=True)


# --------------------------------------------------------------------------- the test
CENTRE = {"x1": 0.25, "x2": 0.75}   # a grid point of 5 values over [0, 1]: the bowl's minimum
STUDY = {"schema": 1, "kind": "grid",
         "model": {"function": "quadratic", "options": {"centre": CENTRE, "offset": 0.0}},
         "speeds_kmh": [300], "parameters": [{"path": "x1", "bounds": [0, 1]}, {"path": "x2", "bounds": [0, 1]}],
         "options": {"points": 5}}


@pytest.fixture
def study_file(tmp_path):
    path = tmp_path / "grid_quadratic.yaml"
    path.write_text(yaml.safe_dump(STUDY, sort_keys=False))
    return path


def test_grid_kind_runs_end_to_end_from_yaml(tmp_path, study_file, capsys):
    assert find("grid") is KIND
    kw = dict(store=tmp_path / "store", results=tmp_path / "results", reports=tmp_path / "reports")
    # the dry run: the plan counted and looked up in the store, nothing run
    assert cli.main(["run", str(study_file), "--dry-run", "--store", str(kw["store"])]) == 0
    assert "25 runs planned (25 distinct), 0 already in the store" in capsys.readouterr().out

    res = workbench.run_study(study_file, **kw)
    assert isinstance(res, GridResult) and res.kind == "grid" and res.exit_status == 0
    # summary.json: the analysis, with the exact minimum of the quadratic on its grid point
    assert res.summary["provenance"]["runs"] == 25 and res.summary["failed_runs"]["count"] == 0
    assert res.best == CENTRE
    assert res.result["best"]["objective"] == pytest.approx(0.0, abs=1e-15)   # (x - c)^2 at x = c: rounding only
    # runs.parquet: one row per grid point, every value the study's
    runs = res.runs
    assert len(runs) == 25 and sorted(set(runs["x1"])) == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert not runs["from_store"].any() and set(runs["speed_kmh"]) == {300.0}
    # the result object's table is the runs' objective, point for point (quadratic: y = sum (x - c)^2 + offset)
    t = res.table
    assert np.allclose(t["objective"], (t["x1"] - 0.25) ** 2 + (t["x2"] - 0.75) ** 2, rtol=0, atol=1e-15)
    # the report: the kind's title and section, from its registry entry
    html = res.report().read_text(encoding="utf-8")
    assert "full-factorial grid" in html and "Full-factorial grid" in html and "Best point: x1 = 0.25, x2 = 0.75" in html
    # again: every run from the store
    again = workbench.run_study({**STUDY, "name": "again"}, **kw)
    assert again.summary["provenance"]["store_hits"] == 25


def test_grid_kind_is_checked_like_any_other(tmp_path, study_file, capsys):
    bad = {**STUDY, "speeds_kmh": [250, 300]}
    with pytest.raises(ConfigError, match="kind 'grid': give two parameters and one speed"):
        workbench.run_study(bad, store=tmp_path / "store", results=tmp_path / "results")
    with pytest.raises(ConfigError, match="options.points"):
        workbench.run_study({**STUDY, "options": {"points": 1}}, store=tmp_path / "store")
    # an unknown kind: the error lists the registered ones, this one included
    study_file.write_text(yaml.safe_dump({**STUDY, "kind": "gird"}))
    assert cli.main(["run", str(study_file), "--dry-run", "--store", str(tmp_path / "store")]) == 2
    err = capsys.readouterr().err
    assert "kind: unknown kind 'gird'" in err and "pareto, grid" in err


def test_unregistered_kind_is_refused(tmp_path):
    unregister_kind("grid")
    try:
        with pytest.raises(ConfigError, match="unknown kind 'grid'"):
            workbench.run_study(STUDY, store=tmp_path / "store")
    finally:
        register_kind("grid", module=sys.modules[__name__], title=KIND.title, nature=KIND.nature,
                      sections=KIND.sections, result=KIND.result, realisations_use=KIND.realisations_use)


def test_a_fresh_process_knows_the_kind_from_workbench_plugins(tmp_path, study_file):
    """Registration happens on import, so another process (``python -m workbench report`` of the
    results folder, later) knows the kind only if it imports this file: ``WORKBENCH_PLUGINS``
    naming it makes the registry import it when first read, and the report has the kind's section;
    without it, the report says the kind is not registered (and still has the common sections)."""
    import html
    import os
    import subprocess
    from pathlib import Path

    res = workbench.run_study(study_file, store=tmp_path / "store", results=tmp_path / "results")
    pages = {}
    for name, plugins in (("with", str(Path(__file__).resolve())), ("without", "")):
        out = tmp_path / f"{name}.html"
        env = {**os.environ, "WORKBENCH_PLUGINS": plugins}
        done = subprocess.run([sys.executable, "-m", "workbench", "report", str(res.folder), "--out", str(out)],
                              env=env, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        pages[name] = out.read_text(encoding="utf-8")
    assert "Best point: x1 = 0.25, x2 = 0.75" in pages["with"]
    assert "Best point: x1" not in pages["without"] and html.escape("No report sections for study kind 'grid'") in pages["without"]
