"""Solver health: every solver reports how its per-step active-set / Newton iteration went
(``info["unconverged_steps"]``, ``info["max_active_set_iterations"]``), and the iteration
converges on the seed-003 Hunt-Crossley cases that used to cycle to the cap."""
import dataclasses

import pytest

from solvers.modal import batch
from solvers import fe, modal, rigid
from solvers.step.active_set import MAX_ITERATIONS
from solvers.params import ContactParams, ModalParams, PantographParams, RunParams

from cases import PANTO2, SMALL
from test_rigid import HZ, METRO, RAIL

KEYS = ("unconverged_steps", "max_active_set_iterations")

# seed 003's CX (bodies 4..2 = head, upper, lower frame; REFERENCE_CASES.md §5) with its 200 N
# on the head, Hunt-Crossley n 1.5, K 7.9e5 N/m^1.5 (4 mm static penetration, as the 5e4 N/m
# penalty), e 0.8, at seed 003's 80 m/s
CX = PantographParams(masses=(8.5, 4.63, 4.8), stiffness=(6045.0, 5400.0, 1.0), damping=(10.0, 5.0, 32.0),
                      lift_force=200.0, lift_stage=0)
SEED003_RUN = RunParams(speed=80.0, time_step=1e-3, element_length=1.0, window=(30.0, 60.0))


def seed003_contact(floor):
    return ContactParams(law="hunt_crossley", exponent=1.5, stiffness=7.9e5, restitution=0.8,
                         min_impact_velocity=floor)


def run(solver, contact, pantos, r, **kw):
    if solver == "fe":
        return fe.simulate(SMALL, pantos, contact, r, **kw)
    return modal.simulate(SMALL, pantos, contact, r, ModalParams(cutoff_hz=80.0), cache_dir=None, **kw)


@pytest.mark.parametrize("solver", ["fe", "modal"])
@pytest.mark.parametrize("floor", [0.01, 0.1, 1.0])
def test_seed003_hunt_crossley_steps_converge(solver, floor):
    """Seed 003 shortened to the 3-span line. Before the complementarity check used the law's
    force, a contact penetrating with a clipped (zero) Hunt-Crossley force was closed on its
    positive gap, solved to a force of +-round-off and opened again, to the 60-iteration cap:
    at floor 0.01 m/s in 6 (FE) and 79 (modal) of 1125 steps, at 0.1 m/s in 2 (modal)."""
    r = run(solver, seed003_contact(floor), [CX], SEED003_RUN)
    assert r.info["unconverged_steps"] == 0
    assert r.info["max_active_set_iterations"] < MAX_ITERATIONS


@pytest.mark.parametrize("solver", ["fe", "modal"])
def test_a_step_cut_off_at_the_cap_is_counted(solver):
    """With one iteration allowed, every step whose active set changes (a dropper going slack
    or taut, the contact opening or closing) ends unconverged, and is counted; with the
    default cap the same run converges in every step."""
    light = dataclasses.replace(PANTO2, lift_force=40.0)      # loses contact at 400 km/h
    r_run = RunParams(speed=400 / 3.6, time_step=2e-3, element_length=1.0, window=(30.0, 60.0))
    capped = run(solver, ContactParams(), [light], r_run, max_iterations=1)
    full = run(solver, ContactParams(), [light], r_run)
    assert full.info["unconverged_steps"] == 0 and full.info["slack_steps"] > 0
    assert capped.info["max_active_set_iterations"] == 1
    assert 0 < capped.info["unconverged_steps"] <= capped.info["steps"]


def test_every_solver_reports_its_iterations():
    """FE, modal, rigid (modal on the rail beam) and batched modal runs all carry the keys."""
    c, r_run = ContactParams(), RunParams(speed=250 / 3.6, time_step=2e-3, element_length=1.0,
                                          window=(30.0, 60.0))
    results = [run("fe", c, [PANTO2], r_run), run("modal", c, [PANTO2], r_run)]
    results.append(rigid.simulate(RAIL, HZ, [METRO], c, RunParams(speed=60 / 3.6, time_step=1e-3,
                                                                  element_length=0.25, window=(2.0, 8.0)),
                                  ModalParams(cutoff_hz=200.0), cache_dir=None))
    prep = modal.prepare(SMALL, ModalParams(cutoff_hz=80.0), 1.0, 2e-3, cache_dir=None)
    results += batch.run_batch(prep, [batch.Job((PANTO2,), c, r_run)] * 2, workers=1)
    for res in results:
        for k in KEYS:
            assert isinstance(res.info[k], int)
        assert res.info["unconverged_steps"] == 0 and res.info["max_active_set_iterations"] >= 1
