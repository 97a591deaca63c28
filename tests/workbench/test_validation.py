"""EN 50318:2002 reference case through `validate`, FE and modal (four full 600 m runs and
one modal analysis, ~10 s).

With the documented reference values (docs/VALIDATION.md) every quantity is in the standard's
range at both speeds, for both solvers; with the contact wire hanging free at the steady arms
(the former reading) sigma at 250 km/h leaves its range, which is what the registration
condition of the static state changes."""
import argparse

import pytest

from workbench.commands.validate import run_validation
from workbench.validation import compare


def _validate(solver, *sets):
    return run_validation("en50318-2002", argparse.Namespace(solver=solver, modes=None, cutoff_hz=None,
                                                             set=list(sets)))


@pytest.mark.parametrize("solver", ["fe", "modal"])
def test_every_quantity_in_range_at_both_speeds(solver):
    out = _validate(solver)
    bad = {(s, k): r["value"] for s, b in out["speeds"].items() for k, r in b["quantities"].items() if not r["ok"]}
    assert out["passed"] and not bad, bad


def test_free_hanging_wire_at_the_steady_arms_leaves_the_250_kmh_sigma_range():
    q = _validate("fe", "catenary.steady_arm.holds_design_height=false")["speeds"]["250"]["quantities"]
    assert q["std"]["value"] > q["std"]["range"][1]
    assert q["mean"]["ok"] and q["uplift_max_mm"]["ok"]


def test_compare_bounds_are_inclusive():
    rows = compare({"a": 1.0, "b": 2.0, "c": 0.0}, {"a": (1, 2), "b": (0, 1.99), "c": (0, 0)})
    assert rows["a"]["ok"] and not rows["b"]["ok"] and rows["c"]["ok"]
