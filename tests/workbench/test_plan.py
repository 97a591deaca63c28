"""``solver: {kind: auto}``: one solver for the whole study, chosen from the cost of all its
runs over all its catenaries; what counts as a catenary, the cost model behind the choice, and
what the results say about it (workbench/engine/plan.py)."""
from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from studies_util import run, runs_table, write_study
from workbench.config import build_case
from workbench.engine.store import run_key
from workbench.studies.pipeline import describe, prepare
from workbench.engine.plan import estimate, structural, weyl_modes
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


def test_the_plan_counts_the_band_the_fe_time_loop_runs_on():
    """The FE cost is counted on the band of the DOF order the time loop runs in
    (``fe.narrower_order``): the Datong-Xi'an-like line at h 1 m is band 9 in the mesh's order
    and 8 in the time loop's, so its sweeps take the 8-wide copy (``twisted.width``)."""
    from solvers import fe
    from solvers.fe import banded, twisted
    from workbench.config import convert

    for cat, pan, h in (("en50318-2002", "en50318-2002", 0.5), ("datong-xian-like", "dsa380", 1.0)):
        case = build_case(cat, pan, 300.0, overrides={"solver.element_length": h})
        prep = fe.prepare(convert.catenary_params(case.catenary), h, case.solver.time_step)
        e = estimate(case, [1000])
        assert e.band == prep.band and e.dofs == prep.model.n
        assert twisted.width(e.band) in twisted.REGISTER_WIDTHS
    assert banded.bandwidth(prep.model.K) == 9 and prep.band == 8     # the Datong line at h 1 m


def case_dofs(case) -> int:
    from solvers.fe import assembly as catenary_fe
    from workbench.config import convert

    return catenary_fe.assemble(convert.catenary_params(case.catenary), case.solver.element_length).n


def test_pantograph_study_goes_modal_catenary_study_goes_fe(tmp_path, monkeypatch):
    """All runs on one catenary: the analysis pays (63 runs on the EN 50318:2002 line, whose
    break-even is ~26, docs/PERFORMANCE.md §5.8). One catenary per design and a single speed: it
    cannot (the break-even is several runs). The mode cache is empty, so the plan costs every
    analysis (a cached basis costs none: ``test_a_basis_in_the_mode_cache_costs_no_analysis``)."""
    monkeypatch.setenv("WORKBENCH_MODE_CACHE", str(tmp_path / "modes"))
    panto = {**SMALL, "model": {"catenary": "en50318-2002", "pantograph": "en50318-2002"}, "solver": {},
             "kind": "oat", "speeds_kmh": [200, 250, 300],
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
    assert named["solver"] == {"requested": "fe", "chosen": "fe", "unit": "study", "runs": {"fe": 26},
                               "reason": "given by the study (solver.kind)"}
    assert set(runs_table(tmp_path, "named_fe")["solver"]) == {"fe"}
    modal = run(tmp_path, {**base, "solver": {**SMALL["solver"], "kind": "modal"}}, "named_modal")
    auto = run(tmp_path, base, "auto")
    assert auto["solver"]["requested"] == "auto" and auto["solver"]["runs"] == {"modal": 26}
    assert auto["solver"]["chosen"] == "modal" and auto["solver"]["catenaries"] == {"modal": 1}
    est = auto["solver"]["estimate"]
    assert est["catenaries"] == 1 and est["planned_runs"] == 26 and est["modal_s"] < est["fe_s"]
    assert auto["provenance"]["store_hits"] == 26 and auto["result"] == modal["result"]
    (g,) = auto["solver"]["groups"]
    assert g["solver"] == "modal" and g["planned_runs"] == 26 and "modal analysis" in g["reason"]
    assert "solver auto: modal for 26 planned runs on 1 catenary" in auto["headline"]
    table = runs_table(tmp_path, "auto")
    assert set(table["solver"]) == {"modal"}
    # the report's trust section says the same
    from workbench.report.html import Section, Table
    from workbench.report.trust import _solver

    sec = Section("trust", "t")
    _solver(sec, auto["solver"])
    note, tab = sec.parts
    assert "One solver for the whole study (solver.kind: auto): modal 26 runs" in note.text
    assert "26 planned runs on 1 catenary: modal analysis" in note.text
    assert isinstance(tab, Table) and len(tab.rows) == 1


def test_iterative_kind_counts_the_budget_or_the_design(tmp_path, monkeypatch):
    """An optimisation over pantograph parameters runs its whole budget on one catenary (82 runs
    on the EN 50318:2002 line: the analysis pays, with an empty mode cache); over a catenary
    parameter, each design is its own catenary with its speeds' runs (one group that stands for
    all the GA's designs)."""
    monkeypatch.setenv("WORKBENCH_MODE_CACHE", str(tmp_path / "modes"))
    ga = {"ga": {"population": 10, "generations": 4}, "descent": {"enabled": False}}
    panto = {**SMALL, "model": {"catenary": "en50318-2002", "pantograph": "en50318-2002"}, "solver": {},
             "kind": "optimise", "speeds_kmh": [250, 300],
             "parameters": [{"path": "pantograph.head.mass", "bounds": [5, 10]}], "options": ga}
    ctx = prepare(write_study(tmp_path, panto, "p"), store=tmp_path / "store", progress=False)
    assert ctx.point_case(ctx_point(ctx, {"pantograph.head.mass": 6.0}))["solver"]["kind"] == "modal"
    (g,) = ctx.solver_plan.groups.values()
    assert len(g.speeds) == 2 * (1 + 10 * 4)

    cat = {**panto, "parameters": [{"path": "catenary.contact_wire.tension", "bounds": [18000, 22000]}]}
    ctx = prepare(write_study(tmp_path, cat, "c"), store=tmp_path / "store", progress=False)
    assert ctx.point_case(ctx_point(ctx, {"catenary.contact_wire.tension": 19000.0}))["solver"]["kind"] == "fe"
    (g,) = ctx.solver_plan.groups.values()
    assert g.speeds == [250, 300] and g.count == 1 + 10 * 4
    assert ctx.solver_plan.choice.catenaries == 41 and ctx.solver_plan.choice.planned_runs == 2 * 41


def ctx_point(ctx, values):
    from workbench.studies.points import Point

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
    assert "modal superposition only" in ctx.solver_plan.choice.why
    assert all(g.rigid for g in ctx.solver_plan.groups.values())
    assert run_key(ctx.point_case(ctx.kind.plan(ctx)[0]), ctx.runner.version)


def test_what_counts_as_a_catenary_of_its_own():
    """A catenary of its own is a modal basis of its own: the irregularity enters the contact gap,
    base motion the pantograph, neither K nor M; tensions, droppers, damping (the basis holds
    the modal damping) and the mesh do."""
    for path in ("catenary.contact_wire.tension", "catenary.droppers.stiffness", "catenary.damping.alpha",
                 "catenary.stitch_simplification.spacing", "catenary.rigid.hangers.stiffness",
                 "solver.element_length", "solver.cutoff_hz"):
        assert structural(path), path
    for path in ("catenary.irregularity.0.rms", "catenary.irregularity.1.amplitude", "pantograph.head.mass",
                 "pantograph.base_motion.0.rms", "pantograph.lift_force.static", "contact.stiffness",
                 "solver.time_step", "operation.speed_kmh", "analysis.filter_cutoff_hz"):
        assert not structural(path), path


def test_irregularity_and_base_motion_stay_on_one_catenary(tmp_path):
    """studies/dsa380_irregular.yaml's OAT (irregularity rms, car-body motion rms) on auto: all
    15 design points x 10 realisations share the nominal catenary's basis, so the study counts
    one catenary, not three, with every realisation a run of its own."""
    study = yaml.safe_load((Path(__file__).parents[2] / "studies" / "dsa380_irregular.yaml").read_text())
    study["solver"] = {**study["solver"], "kind": "auto"}
    study.pop("schema")
    ctx = prepare(write_study(tmp_path, study), store=tmp_path / "store", progress=False)
    (g,) = ctx.solver_plan.groups.values()
    assert len(g.planned) == 15 * 10 and g.values == {}
    assert ctx.solver_plan.choice.solver == "modal" and ctx.solver_plan.choice.catenaries == 1


def test_scenarios_differing_in_irregularity_share_the_catenary(tmp_path):
    study = {**SMALL, "kind": "optimise", "speeds_kmh": [250],
             "parameters": [{"path": "pantograph.head.mass", "bounds": [5, 10]}],
             "options": {"ga": {"population": 4, "generations": 2}, "descent": {"enabled": False}},
             "scenarios": [{"name": "smooth"},
                           {"name": "rough", "overrides": {"catenary.irregularity": [
                               {"kind": "harmonic", "amplitude": 0.002, "wavelength": 20.0}]}}]}
    ctx = prepare(write_study(tmp_path, study), store=tmp_path / "store", progress=False)
    assert ctx.solver_plan._key("smooth", {}) == ctx.solver_plan._key("rough", {})
    (g,) = ctx.solver_plan.groups.values()
    assert len(g.planned) == 2 * (1 + 4 * 2)


def test_a_mixed_study_runs_on_one_solver(tmp_path):
    """Pantograph parameters (many runs on the nominal catenary) with a catenary parameter (two
    catenaries of two runs each): every run on the solver chosen for the whole study, the
    choice the cost over all three catenaries."""
    study = {**SMALL, "kind": "oat", "speeds_kmh": [250, 300],
             "parameters": [{"path": p} for p in ("pantograph.head.mass", "pantograph.head.stiffness",
                                                   "pantograph.lower_frame.mass", "catenary.droppers.stiffness")],
             "options": {"steps": [-0.2, -0.1, 0.1, 0.2]}}
    ctx = prepare(write_study(tmp_path, study), store=tmp_path / "store", progress=False)
    kinds = {ctx.point_case(p)["solver"]["kind"] for p in ctx.kind.plan(ctx)}
    c = ctx.solver_plan.choice
    assert kinds == {c.solver} and c.catenaries == 5
    gs = list(ctx.solver_plan.groups.values())
    assert c.fe_s == pytest.approx(sum(g.estimate.fe_s for g in gs))
    assert c.analysis_s == pytest.approx(sum(g.estimate.analysis_s for g in gs))
    assert (c.solver == "modal") == (c.analysis_s + c.modal_runs_s < c.fe_s)
    text = describe(ctx)
    assert f"solver auto: {'FE' if c.solver == 'fe' else 'modal'} for 34 planned runs on 5 catenaries, " \
           "one solver for the whole study" in text


ISSUE_PANTOGRAPH = ("pantograph.head.mass", "pantograph.head.stiffness", "pantograph.head.damping",
                    "pantograph.lower_frame.mass", "pantograph.lower_frame.damping", "pantograph.lift_force.static")


def _oat_deltas(summary: dict) -> dict:
    """(speed, path, step) -> delta sigma [N] of an OAT summary."""
    return {(v, path, step): cell["change"]["std"] for v, node in summary["result"]["speeds"].items()
            for path, cells in node["parameters"].items() for step, cell in cells.items()}


def _oat(tmp_path, pantograph_params, name, kind=None):
    study = {"model": {"catenary": "en50318-2002", "pantograph": "en50318-2002"}, "kind": "oat",
             "speeds_kmh": [250, 300],
             "parameters": [{"path": p} for p in (*pantograph_params, "catenary.droppers.stiffness")],
             "options": {"steps": [-0.1, 0.1]}}
    if kind is not None:
        study["solver"] = {"kind": kind}
    return run(tmp_path, study, name)


def _issue_oat(tmp_path, pantograph_params):
    """Issue 19's OAT: EN 50318:2002 catenary and pantograph, +-10 % at 250 and 300 km/h on
    pantograph parameters and the dropper stiffness. Under the per-catenary choice the nominal
    catenary (all pantograph variants) ran modal and each dropper variant FE, so the dropper
    stiffness's delta sigma was FE(variant) - modal(nominal): +0.129 N at -10 %, 300 km/h,
    against -0.118 N on FE alone, the solver difference larger than the effect."""
    auto = _oat(tmp_path, pantograph_params, "auto")
    solver = auto["solver"]
    assert solver["chosen"] in ("fe", "modal") and set(solver["runs"]) == {solver["chosen"]}
    n = 2 * (1 + 2 * (len(pantograph_params) + 1))
    assert solver["runs"][solver["chosen"]] == n and solver["estimate"]["catenaries"] == 3
    assert set(runs_table(tmp_path, "auto")["solver"]) == {solver["chosen"]}
    one = _oat(tmp_path, pantograph_params, "one", solver["chosen"])
    assert one["provenance"]["store_hits"] == n      # the same runs, by key
    got, want = _oat_deltas(auto), _oat_deltas(one)
    assert got.keys() == want.keys() and len(got) == 2 * 2 * (len(pantograph_params) + 1)
    for k, d in want.items():
        # the issue's bound: the one-solver delta within 0.02 N, a sixth of the dropper
        # stiffness's own effect (0.09-0.12 N at 300 km/h), with its sign; the runs being the
        # same, the deltas agree to round-off
        assert math.copysign(1, got[k]) == math.copysign(1, d) and abs(got[k] - d) <= 0.02, (k, got[k], d)
    return auto


def test_issue_oat_dropper_stiffness_on_one_solver(tmp_path):
    """The issue's OAT reduced to two pantograph parameters and the dropper stiffness (the case
    that went wrong): 2 speeds x (1 + 3 x 2) = 14 runs. Auto runs it on FE (~7 s estimated
    against ~10 s on modal for 3 catenaries); the per-catenary choice ran the nominal's 10 runs
    modal (past the break-even of ~8) and the dropper variants FE. Dropper stiffness -10 % /
    +10 % at 300 km/h: -0.118 / +0.090 N, the issue's FE-alone values."""
    _issue_oat(tmp_path, ISSUE_PANTOGRAPH[:2])


@pytest.mark.slow
def test_issue_oat_on_one_solver(tmp_path):
    """The issue's OAT in full: six pantograph parameters and the dropper stiffness, 30 runs,
    which auto runs on modal (~12.6 s estimated against ~15.0 s on FE); dropper stiffness -10 % /
    +10 % at 300 km/h: -0.121 / +0.087 N, the issue's modal-alone values (+0.129 / +0.336 N
    under the per-catenary choice). ~45 s on the 2-core box: slow."""
    _issue_oat(tmp_path, ISSUE_PANTOGRAPH)


def test_a_basis_in_the_mode_cache_costs_no_analysis(tmp_path, monkeypatch):
    """Issue 23 item 4: the plan counts a catenary whose modes are already in the mode cache
    as free of analysis, so a few runs that chose FE cold choose modal once the modes are there."""
    from workbench.engine import solvers

    monkeypatch.setenv("WORKBENCH_MODE_CACHE", str(tmp_path / "modes"))
    study = {**SMALL, "kind": "oat", "parameters": [{"path": "pantograph.head.mass"}]}
    path = write_study(tmp_path, study)
    cold = prepare(path, store=tmp_path / "store", progress=False)
    assert cold.solver_plan.choice.solver == "fe"       # 3 runs never pay for an analysis here
    (g,) = cold.solver_plan.groups.values()
    assert not g.estimate.modes_cached and g.estimate.analysis_s > 0

    model = cold.model
    case = model.build(dict(model.base), 250, solver_kind="modal")
    assert solvers.modes_pending(case)
    solvers.run_case(case)                             # puts the basis in the mode cache
    assert solvers.modes_cached(case) and not solvers.modes_pending(case)

    warm = prepare(path, store=tmp_path / "store", progress=False)
    assert warm.solver_plan.choice.solver == "modal"    # the runs alone: modal is the cheaper
    (g,) = warm.solver_plan.groups.values()
    assert g.estimate.modes_cached and g.estimate.analysis_s == 0.0
