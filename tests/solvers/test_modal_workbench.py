"""The modal and rigid paths through the workbench: schema, conversion, the solver registry, run_jobs."""
import pytest

from workbench.engine import solvers
from workbench.config import ConfigError, build_case

SMALL = {"name": "small", "spans": {"count": 3, "length": 30.0}, "encumbrance": 1.2,
         "contact_wire": {"tension": 20000.0, "linear_mass": 1.35, "bending_stiffness": 195.0},
         "messenger_wire": {"tension": 16000.0, "linear_mass": 1.07, "bending_stiffness": 131.7},
         "droppers": {"positions": [3.0, 9.0, 15.0, 21.0, 27.0]}}
FAST = {"solver.time_step": 2e-3, "solver.element_length": 1.0}


@pytest.fixture(autouse=True)
def no_disk_cache(monkeypatch):
    monkeypatch.setenv("WORKBENCH_MODE_CACHE", "")


def case(speed, **over):
    return build_case(SMALL, "en50318-2002", speed, overrides={**FAST, "solver.kind": "modal", **over})


def test_run_cases_equals_run_case():
    cases = [case(250.0), case(300.0, **{"pantograph.head.mass": 8.0}), case(250.0, **{"solver.kind": "fe"})]
    batched = solvers.run_jobs(cases)
    for c, b in zip(cases, batched):
        one = solvers.run_case(c)
        assert b["pantographs"] == one["pantographs"]


def test_rigid_catenary_preset_runs_modal_only():
    c = build_case("metro-rigid", "metro-3mass", 60.0, overrides={"solver.kind": "modal",
                                                                  "catenary.spans.count": 8})
    out = solvers.run_case(c)["pantographs"][0]
    assert out["hertz_p0_max_mpa"] > 0 and out["contact_loss_pct"] == 0.0
    with pytest.raises(ConfigError, match="modal"):
        solvers.solve(build_case("metro-rigid", "metro-3mass", 60.0))


def test_catenary_kind_sections_are_checked():
    with pytest.raises(ConfigError, match="rigid"):
        build_case({**SMALL, "kind": "rigid"}, "en50318-2002", 100.0)
    bad = dict(SMALL)
    bad.pop("droppers")
    with pytest.raises(ConfigError, match="droppers"):
        build_case(bad, "en50318-2002", 100.0)


STITCHED = {**SMALL, "name": "small-stitched", "spans": {"count": 4, "length": 30.0},
            "stitch_wire": {"tension": 3500.0, "linear_mass": 0.31, "bending_stiffness": 10.0, "length": 12.0}}


def test_stitch_simplification_runs_on_fe_and_modal():
    """The same simplified-stitch case on both solvers: FE's sigma within 2 % of modal's at the
    default 80 Hz cut-off (issue 3's sigma accuracy, test_modal.py's
    ``test_default_modal_meets_the_issue_accuracy``; measured 0.3 %)."""
    over = {"catenary.stitch_simplification": {"spacing": 13.0, "stiffness": 7e5, "damping": 2000.0},
            "analysis.spans": [1, 3]}
    out = {kind: solvers.run_case(build_case(STITCHED, "en50318-2002", 300.0,
                                         overrides={**FAST, **over, "solver.kind": kind}))["pantographs"][0]
           for kind in ("fe", "modal")}
    assert 0.0 < out["fe"]["std"] < float("inf")
    assert abs(out["modal"]["std"] - out["fe"]["std"]) < 0.02 * out["fe"]["std"]
