"""The run store's numerics version: stored runs are reused across refactors, and a change
that moves outputs without bumping ``solvers.version.NUMERICS_VERSION`` is caught."""
import copy
import subprocess
import sys

import pytest

import numerics_fingerprint as nf
from solvers.version import NUMERICS_VERSION


@pytest.fixture(scope="module")
def current():
    return nf.compute()


def test_outputs_match_the_fingerprint_of_this_numerics_version(current):
    problems = nf.check(nf.load(), current, NUMERICS_VERSION)
    assert not problems, "\n".join(problems)


def test_the_check_catches_moved_outputs_and_a_stale_fingerprint(current):
    fp = {"version": NUMERICS_VERSION, "cases": copy.deepcopy(current)}
    assert nf.check(fp, current, NUMERICS_VERSION) == []
    # round-off of a reordered sum: accepted
    fp["cases"]["modal"][0]["std"] *= 1 + 1e-12
    assert nf.check(fp, current, NUMERICS_VERSION) == []
    # a real change (1e-6 relative) with the version unchanged: caught, with the way out
    fp["cases"]["modal"][0]["std"] *= 1 + 1e-6
    problems = nf.check(fp, current, NUMERICS_VERSION)
    assert len(problems) == 2 and "modal[0].std" in problems[1]
    assert "bump" in problems[0] and "--update" in problems[0]
    # a statistic near zero is judged against the force scale, not its own size
    fp = {"version": NUMERICS_VERSION, "cases": copy.deepcopy(current)}
    fp["cases"]["rigid"][0]["uplift_max_mm"] += 1e-12
    assert nf.check(fp, current, NUMERICS_VERSION) == []
    # a dropped case, and a fingerprint of another version (bumped, not regenerated)
    del fp["cases"]["fe_penalty"]
    assert any("fe_penalty" in p for p in nf.check(fp, current, NUMERICS_VERSION))
    assert "regenerate" in nf.check({**fp, "version": "old"}, current, NUMERICS_VERSION)[0]


def test_the_simulation_runner_keys_runs_by_the_numerics_version():
    from workbench.engine import solvers
    from workbench.studies.model import SimulationRunner

    assert solvers.SOLVER_VERSION == NUMERICS_VERSION
    assert SimulationRunner().version == f"simulate:{NUMERICS_VERSION}"


def test_update_refuses_to_overwrite_the_same_version():
    # the documented command: with the version unchanged it refuses to overwrite (no --force)
    proc = subprocess.run([sys.executable, "-m", "tests.solvers.numerics_fingerprint", "--update"],
                          capture_output=True, text=True, cwd=nf.FILE.parents[2])
    assert proc.returncode == 1 and "refusing" in proc.stderr
