"""Worked example: a new pantograph model in one file, registered through the public registry
without editing the package, run end to end through the Python API (docs/EXTENDING.md,
"A pantograph model").

The model: the collector strip as its own mass on springs on the head (a strip suspension,
as seed 001's flexible strip seen through its first mode). Coordinates z = (strip, head,
frames ...), contact on the strip, the car body under the lowest stage as in the lumped chain.
Its parameters (``pantograph.parameters``) are the strip's mass, stiffness and damping; the
head's ``mass`` is the rest of the head.
"""
from __future__ import annotations

import numpy as np
import pytest
from pydantic import BaseModel, ConfigDict, Field

import workbench
from solvers.params import PantographParams
from solvers.step import pantograph
from workbench.config.convert import register_pantograph_model

NAME = "strip-on-springs"


class StripParameters(BaseModel):
    """The parameters the model takes in ``pantograph.parameters`` (checked with the case)."""

    model_config = ConfigDict(extra="forbid")
    strip_mass: float = Field(gt=0, le=50, description="mass of the strip [kg]")
    strip_stiffness: float = Field(gt=0, le=1e7, description="strip suspension stiffness [N/m]")
    strip_damping: float = Field(0.0, ge=0, le=1e4, description="strip suspension damping [N s/m]")


def strip_on_springs(p: PantographParams) -> pantograph.LinearForm:
    """The strip on its springs on top of the lumped chain: one more coordinate above the head."""
    par = dict(p.parameters)
    if p.head_modes:
        raise ValueError("strip-on-springs: the strip is the head's elastic part; give no head.modes")
    masses = (par["strip_mass"],) + tuple(p.masses)
    k = (par["strip_stiffness"],) + tuple(p.stiffness)
    c = (par["strip_damping"],) + tuple(p.damping)
    n = len(masses)
    contact, kb, cb = np.zeros(n), np.zeros(n), np.zeros(n)
    contact[0] = 1.0
    kb[-1], cb[-1] = k[-1], c[-1]
    return pantograph.LinearForm(np.diag(masses), pantograph.chain_matrix(c), pantograph.chain_matrix(k),
                                 contact, kb, cb)


register_pantograph_model(NAME, strip_on_springs, StripParameters)

# EN 50318:2002 reference pantograph (head 7.2 kg on 4200 N/m, frame 15 kg on 50 N/m, 120 N on
# the frame) with 0.5 kg of its head as a strip on a 50 kN/m suspension: the head keeps 6.7 kg
STRIP = {"strip_mass": 0.5, "strip_stiffness": 5e4, "strip_damping": 10.0}
PANTOGRAPH = {"name": "en50318-2002-strip", "model": NAME, "parameters": STRIP,
              "head": {"mass": 6.7, "stiffness": 4200.0, "damping": 10.0},
              "lower_frame": {"mass": 15.0, "stiffness": 50.0, "damping": 90.0},
              "lift_force": {"static": 120.0, "applied_to": "lower_frame"}}


def test_static_stiffness_is_the_springs_in_series():
    """At rest the contact point sees the strip, head and frame springs in series; the general
    1 / (c . K^-1 c) of the built form gives it to round-off (a 4 x 4 solve: 1e-12)."""
    case = workbench.simulation_case("en50318-2002", PANTOGRAPH, 300)
    p = workbench.config.convert.pantograph_params(case.pantograph, 300.0)
    assert p.model == NAME and dict(p.parameters)["strip_stiffness"] == 5e4
    analytic = 1.0 / (1.0 / 5e4 + 1.0 / 4200.0 + 1.0 / 50.0)
    assert pantograph.static_stiffness(p) == pytest.approx(analytic, rel=1e-12)


def test_runs_end_to_end_and_the_mean_force_is_the_lift_force():
    """Through ``workbench.simulate`` (FE) on the EN 50318:2002 reference catenary at 300 km/h:
    the strip changes the dynamics, not the quasi-static balance, so the mean contact force is
    the 120 N lift force less what the soft frame spring takes: EN 50318:2002 Annex A's range
    for this pantograph, 110-120 N. The strip is a coordinate of its own in the history."""
    r = workbench.simulate(catenary="en50318-2002", pantograph=PANTOGRAPH, speed_kmh=300, solver="fe")
    mean = float(r.statistics["mean"].iloc[0])
    assert 110.0 <= mean <= 120.0, mean
    assert r.info["unconverged_steps"] == 0
    assert r.case.pantograph.model_dump()["model"] == NAME


def test_a_case_without_a_model_dumps_as_before_and_bad_parameters_are_config_errors():
    """The lumped chain (model unset, or named) keeps the case dict it always had (run keys
    unchanged); a parameter out of its range is a ConfigError naming it."""
    plain = workbench.simulation_case("en50318-2002", "en50318-2002", 300).pantograph.model_dump()
    assert "model" not in plain and "parameters" not in plain
    named = workbench.simulation_case("en50318-2002", {**PANTOGRAPH, "model": "lumped", "parameters": {},
                                                       "head": {"mass": 7.2, "stiffness": 4200.0, "damping": 10.0}},
                                      300).pantograph.model_dump()
    assert named == {**plain, "name": "en50318-2002-strip"}
    with pytest.raises(workbench.ConfigError, match="strip_stiffness"):
        workbench.simulation_case("en50318-2002", {**PANTOGRAPH, "parameters": {**STRIP, "strip_stiffness": -1.0}},
                                  300)
    with pytest.raises(workbench.ConfigError, match="not a registered pantograph model"):
        workbench.simulation_case("en50318-2002", {**PANTOGRAPH, "model": "no-such-model"}, 300)


def test_a_study_varies_the_models_own_parameter(tmp_path):
    """``pantograph.parameters.<name>`` is a study path like any other: an OAT of the strip's
    suspension stiffness (+-10 %) runs its 3 runs, records the values in runs.parquet, and the
    rerun takes them from the store; the strip moves the dynamics, not the balance, so every
    variant's mean contact force stays in EN 50318:2002 Annex A's 110-120 N."""
    import yaml

    pan = tmp_path / "strip.yaml"
    pan.write_text(yaml.safe_dump(PANTOGRAPH))
    study = tmp_path / "strip_oat.yaml"
    study.write_text(yaml.safe_dump({
        "schema": 1, "kind": "oat", "speeds_kmh": [300], "model": {"catenary": "en50318-2002", "pantograph": str(pan)},
        "solver": {"kind": "fe"}, "parameters": [{"path": "pantograph.parameters.strip_stiffness"}]}))
    r = workbench.run_study(study, store=tmp_path / "store", results=tmp_path / "results")
    runs = r.runs
    assert sorted(runs["pantograph.parameters.strip_stiffness"].unique()) == pytest.approx([4.5e4, 5e4, 5.5e4])
    assert runs["mean"].between(110.0, 120.0).all(), runs["mean"].tolist()
    again = workbench.run_study(study, store=tmp_path / "store", results=tmp_path / "again")
    assert again.summary["provenance"]["computed"] == 0
    with pytest.raises(workbench.ConfigError, match="no registered pantograph model's parameter"):
        workbench.config.check_path("pantograph.parameters.no_such_parameter")
