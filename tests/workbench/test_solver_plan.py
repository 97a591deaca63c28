"""``solver: {kind: auto}``: the plan counts the runs of each catenary, the cost model behind
the choice, and what the results say about it (workbench/studies/solver_plan.py)."""
from __future__ import annotations

import math

import pytest

from studies_util import run, runs_table, write_study
from workbench.config import build_case
from workbench.store import run_key
from workbench.studies.pipeline import describe, prepare
from workbench.studies.solver_plan import estimate, weyl_modes
from solvers.params import CatenaryParams, StitchParams, WireParams

SMALL = {"model": {"catenary": "en50318-2002", "pantograph": "en50318-2002",
                   "overrides": {"catenary.spans.count": 4}},
         "speeds_kmh": [250], "solver": {"element_length": 1.0, "time_step": 0.002}}


def _line(ei: float, stitch=None) -> CatenaryParams:
    return CatenaryParams(n_spans=10, span_length=60.0, encumbrance=1.2, contact=WireParams(20000.0, 1.35, ei),
                          messenger=WireParams(16000.0, 1.07, ei), dropper_positions=(30.0,), stitch=stitch)


def test_weyl_count_is_the_pinned_string_and_beam_count():
    """Pinned tensioned beam of length L: w_n^2 = (T k_n^2 + EI k_n^4) / rho, k_n = n pi / L, so
    the modes below w number floor(L k(w) / pi); without bending the string's 2 L f / c. Weyl's
    law is that count without the floor: within one mode a wire."""
    f, L = 80.0, 600.0
    for ei in (0.0, 195.0):
        cat = _line(ei)
        exact = 0
        for w in (cat.contact, cat.messenger):
            n = 0
            while True:
                k = (n + 1) * math.pi / L
                if math.sqrt((w.tension * k * k + w.bending_stiffness * k ** 4) / w.linear_mass) > 2 * math.pi * f:
                    break
                n += 1
            exact += n
        assert abs(weyl_modes(cat, f) - exact) <= 2      # one mode per wire (the floor)
    strings = sum(2 * L * f / math.sqrt(w.tension / w.linear_mass) for w in (_line(0).contact, _line(0).messenger))
    assert weyl_modes(_line(0.0), f) == pytest.approx(strings, rel=1e-12)
    # bending stiffens the wires: fewer modes below the same frequency
    assert weyl_modes(_line(195.0), f) < weyl_modes(_line(0.0), f)
    # a stitch wire adds its own length's worth
    st = StitchParams(WireParams(3500.0, 0.31, 0.0), 18.0)
    extra = 2 * 18.0 * 9 * f / math.sqrt(3500.0 / 0.31)
    assert weyl_modes(_line(0.0, st), f) == pytest.approx(weyl_modes(_line(0.0), f) + extra, rel=1e-12)


def test_estimate_scales_with_runs_and_has_a_finite_break_even():
    case = build_case("en50318-2002", "en50318-2002", 300.0)
    one, ten = estimate(case, [7200]), estimate(case, [7200] * 10)
    assert one.dofs == case_dofs(case) and one.band >= 1
    assert ten.fe_s == pytest.approx(10 * one.fe_s) and ten.analysis_s == one.analysis_s
    assert 1 < one.break_even < math.inf
    # one run never pays for an analysis, many always do
    assert one.fe_s < one.modal_s
    assert estimate(case, [7200] * 100).modal_s < estimate(case, [7200] * 100).fe_s


def case_dofs(case) -> int:
    from solvers import catenary_fe
    from workbench.config import convert

    return catenary_fe.assemble(convert.catenary_params(case.catenary), case.solver.element_length).n


def test_pantograph_study_goes_modal_catenary_study_goes_fe(tmp_path):
    """All runs on one catenary: the analysis pays. One catenary per design and a single speed:
    it cannot (the break-even is several runs)."""
    panto = {**SMALL, "kind": "oat", "speeds_kmh": [200, 250, 300],
             "parameters": [{"path": p} for p in ("pantograph.head.mass", "pantograph.head.stiffness",
                                                   "pantograph.head.damping", "pantograph.lower_frame.mass",
                                                   "pantograph.lower_frame.stiffness")],
             "options": {"steps": [-0.2, -0.1, 0.1, 0.2]}}
    ctx = prepare(write_study(tmp_path, panto, "panto"), store=tmp_path / "store", progress=False)
    assert ctx.study.solver.kind == "auto"
    kinds = {ctx.point_case(p)["solver"]["kind"] for p in ctx.kind.plan(ctx)}
    assert kinds == {"modal"}
    (g,) = ctx.solver_plan.groups.values()
    assert len(g.speeds) == 3 * (1 + 5 * 4) and g.estimate.modal_s < g.estimate.fe_s

    cat = {**SMALL, "kind": "oat", "parameters": [{"path": "catenary.contact_wire.tension"},
                                                   {"path": "catenary.droppers.stiffness"}]}
    ctx = prepare(write_study(tmp_path, cat, "cat"), store=tmp_path / "store", progress=False)
    kinds = {ctx.point_case(p)["solver"]["kind"] for p in ctx.kind.plan(ctx)}
    assert kinds == {"fe"}
    assert len(ctx.solver_plan.groups) == 1 + 2 * 2
    assert all(len(g.speeds) == 1 for g in ctx.solver_plan.groups.values())
    assert "solver auto: FE for 5 planned runs on 5 catenaries" in describe(ctx)


def test_named_solver_is_kept_and_auto_shares_its_runs(tmp_path):
    """A run's key is its resolved case: the auto study's modal runs are those of a study that
    names modal (served from the store), and a named kind is never changed."""
    params = [{"path": "pantograph.head.mass"}, {"path": "pantograph.head.stiffness"},
              {"path": "pantograph.lower_frame.mass"}]
    base = {**SMALL, "kind": "oat", "speeds_kmh": [250, 300], "parameters": params,
            "options": {"steps": [-0.2, -0.1, 0.1, 0.2]}}
    named = run(tmp_path, {**base, "solver": {**SMALL["solver"], "kind": "fe"}}, "named_fe")
    assert named["solver"] == {"requested": "fe", "runs": {"fe": 26}, "reason": "given by the study (solver.kind)"}
    assert set(runs_table(tmp_path, "named_fe")["solver"]) == {"fe"}
    modal = run(tmp_path, {**base, "solver": {**SMALL["solver"], "kind": "modal"}}, "named_modal")
    auto = run(tmp_path, base, "auto")
    assert auto["solver"]["requested"] == "auto" and auto["solver"]["runs"] == {"modal": 26}
    assert auto["provenance"]["store_hits"] == 26 and auto["result"] == modal["result"]
    (g,) = auto["solver"]["groups"]
    assert g["solver"] == "modal" and g["planned_runs"] == 26 and "modal analysis" in g["reason"]
    assert "solver auto: modal for 26 planned runs on 1 catenary" in auto["headline"]
    table = runs_table(tmp_path, "auto")
    assert set(table["solver"]) == {"modal"}


def test_iterative_kind_counts_the_budget_or_the_design(tmp_path):
    """An optimisation over pantograph parameters runs its whole budget on one catenary; over a
    catenary parameter, each design is its own catenary with its speeds' runs."""
    ga = {"ga": {"population": 10, "generations": 4}, "descent": {"enabled": False}}
    panto = {**SMALL, "kind": "optimise", "speeds_kmh": [250, 300],
             "parameters": [{"path": "pantograph.head.mass", "bounds": [5, 10]}], "options": ga}
    ctx = prepare(write_study(tmp_path, panto, "p"), store=tmp_path / "store", progress=False)
    assert ctx.point_case(ctx_point(ctx, {"pantograph.head.mass": 6.0}))["solver"]["kind"] == "modal"
    (g,) = ctx.solver_plan.groups.values()
    assert len(g.speeds) == 2 * (1 + 10 * 4)

    cat = {**panto, "parameters": [{"path": "catenary.contact_wire.tension", "bounds": [18000, 22000]}]}
    ctx = prepare(write_study(tmp_path, cat, "c"), store=tmp_path / "store", progress=False)
    assert ctx.point_case(ctx_point(ctx, {"catenary.contact_wire.tension": 19000.0}))["solver"]["kind"] == "fe"
    g = ctx.solver_plan.groups[ctx.solver_plan._key(None, {"catenary.contact_wire.tension": 19000.0})]
    assert g.speeds == [250, 300]


def ctx_point(ctx, values):
    from workbench.studies.context import Point

    return Point(values, ctx.speeds[0])


def test_same_catenary_in_two_scenarios_is_one_group(tmp_path):
    """Scenarios that change only the pantograph share the catenary, hence one analysis."""
    study = {**SMALL, "kind": "optimise", "speeds_kmh": [250],
             "parameters": [{"path": "pantograph.head.mass", "bounds": [5, 10]}],
             "options": {"ga": {"population": 4, "generations": 2}, "descent": {"enabled": False}},
             "scenarios": [{"name": "a"}, {"name": "b", "overrides": {"pantograph.head.damping": 20.0}}]}
    ctx = prepare(write_study(tmp_path, study), store=tmp_path / "store", progress=False)
    keys = {ctx.solver_plan._key(sc, {}) for sc in ("a", "b")}
    assert len(keys) == 1


def test_rigid_catenary_is_always_modal(tmp_path):
    study = {"kind": "oat", "model": {"catenary": "metro-rigid", "pantograph": "metro-3mass",
                                      "overrides": {"catenary.spans.count": 8}},
             "speeds_kmh": [60], "parameters": [{"path": "catenary.rigid.hangers.stiffness"}]}
    ctx = prepare(write_study(tmp_path, study), store=tmp_path / "store", progress=False)
    kinds = {ctx.point_case(p)["solver"]["kind"] for p in ctx.kind.plan(ctx)}
    assert kinds == {"modal"}
    assert all("modal superposition only" in g.reason for g in ctx.solver_plan.groups.values() if g.solver)
    assert run_key(ctx.point_case(ctx.kind.plan(ctx)[0]), ctx.runner.version)
