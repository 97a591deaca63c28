"""Worked example: a new solver, registered from this one file (docs/EXTENDING.md, "A solver").

``HalfStepFE`` is the FE solver with another time-step rule: every run is integrated at half the
case's ``solver.time_step``. It subclasses ``workbench.engine.solvers.Solver`` (here through the
built-in ``FESolver``, whose ``prepare``, ``estimate`` and ``kernels`` it keeps), registers with
``@register`` and is then a ``solver.kind`` like ``fe`` and ``modal``: the schema accepts it,
``simulate --solver`` offers it, a study's YAML names it, the executor and the store run it.
Nothing in the package is edited.
"""
from __future__ import annotations

import dataclasses

import pytest

import workbench
from workbench import cli
from workbench.config import ConfigError, build_case
from workbench.engine import solvers
from workbench.engine.solvers import FESolver, register, solver_inputs
from cases import COARSE_STEPS, SMALL_LINE


class HalfStepFE(FESolver):
    """FE at half the case's time step (the case, and so its run key, keeps the step it names)."""

    name = kind = "fe-half-step"
    auto = False                       # never chosen by solver.kind auto: the studies' default stays
    description = "finite elements at half the case's time step"

    def run(self, prepared, job):
        from solvers import fe

        cat, stitch = prepared
        pantos, contact, run = solver_inputs(job.case)
        return fe.simulate(cat, pantos, contact, dataclasses.replace(run, time_step=run.time_step / 2),
                           stitch=stitch)


@pytest.fixture
def half_step():
    register(HalfStepFE)
    yield solvers.SOLVERS["fe-half-step"]
    solvers.unregister("fe-half-step")


def test_the_registry_offers_it_everywhere(half_step, capsys):
    assert "fe-half-step" in solvers.kinds()
    case = build_case(SMALL_LINE, "en50318-2002", 150.0, overrides={**COARSE_STEPS, "solver.kind": "fe-half-step"})
    assert solvers.for_case(case) is half_step
    with pytest.raises(ConfigError, match="not a registered solver; allowed: fe, modal, fe-half-step"):
        build_case(SMALL_LINE, "en50318-2002", 150.0, overrides={"solver.kind": "fe-quarter-step"})
    # the command line's --solver choices come from the registry: a bad one is exit 2, naming them
    assert cli.main(["simulate", "--catenary", "en50318-2002", "--pantograph", "en50318-2002", "--speed", "250",
                     "--solver", "fe-quarter-step"]) == 2
    assert "(choose from 'fe', 'modal', 'fe-half-step')" in capsys.readouterr().err


def test_it_steps_twice_as_often_and_converges_to_the_fe_run(half_step):
    """Newmark's average-acceleration rule is second order in the step (Hughes, The Finite
    Element Method, 1987, §9.1): halving it from dt to dt/2 divides the time-discretisation error
    of a statistic by 4, so the half-step run is nearer the dt/4 run than the FE run at dt is, by
    a factor ~4 (asserted: at least 2, leaving room for the contact's non-smoothness)."""
    fe_case = build_case(SMALL_LINE, "en50318-2002", 150.0, overrides=COARSE_STEPS)
    half = workbench.simulate(SMALL_LINE, "en50318-2002", 150.0, solver="fe-half-step", overrides=COARSE_STEPS)
    full = workbench.simulate(SMALL_LINE, "en50318-2002", 150.0, solver="fe", overrides=COARSE_STEPS)
    fine = workbench.simulate(SMALL_LINE, "en50318-2002", 150.0, solver="fe",
                              overrides={**COARSE_STEPS, "solver.time_step": 0.5e-3})
    assert half.case.solver.time_step == fe_case.solver.time_step      # the case names its own step
    assert len(half.history) == 2 * len(full.history) - 1               # t = 0 .. end, twice the samples
    s_half, s_full, s_fine = (float(r.statistics.loc[0, "std"]) for r in (half, full, fine))
    assert abs(s_half - s_fine) * 2 <= abs(s_full - s_fine)


def test_a_study_names_it_in_yaml_and_the_store_keeps_its_runs(half_step, tmp_path):
    """Through a study file: the runs go through the executor and the store under the plugin's
    kind (the case's solver.kind is in the key), and a second run serves every one from the store."""
    study = {"schema": 1, "name": "half", "kind": "oat", "speeds_kmh": [150],
             "model": {"catenary": SMALL_LINE, "pantograph": "en50318-2002"},
             "solver": {"kind": "fe-half-step", "time_step": 2e-3, "element_length": 1.0},
             "parameters": [{"path": "pantograph.head.mass"}], "options": {"steps": [-0.1, 0.1]}}
    first = workbench.run_study(study, store=tmp_path / "store", results=tmp_path / "results")
    assert first.summary["solver"]["chosen"] == "fe-half-step"
    assert set(first.runs["solver"]) == {"fe-half-step"} and first.summary["provenance"]["computed"] == 3
    again = workbench.run_study(study, store=tmp_path / "store", results=tmp_path / "results")
    assert again.summary["provenance"]["computed"] == 0
