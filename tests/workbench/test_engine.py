"""The run engine (workbench/engine/): the job built once, the solver and output registries,
the store protocol."""
from __future__ import annotations

import dataclasses

import pytest

from workbench import outputs
from workbench.config import ConfigError, build_case, convert
from workbench.engine import solvers
from workbench.engine.execute import execute
from workbench.engine.job import Job
from workbench.engine.store import FileStore, RunStore
from workbench.studies.model import SimulationRunner
from cases import COARSE_STEPS, SMALL_LINE


def test_a_job_is_frozen_hashable_and_keyed_on_its_case():
    a = Job.of({"x": 1.0}, "v1")
    b = Job.of({"x": 1.0}, "v1")
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert a != Job.of({"x": 1.0}, "v2")
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.key = "other"
    case = build_case(SMALL_LINE, "en50318-2002", 150.0, overrides=COARSE_STEPS)
    job = Job.of(case, "simulate:v")
    assert job.case is case and job.solver == "fe" and job.data == case.model_dump(mode="json")


def test_the_case_a_study_built_is_the_one_the_solver_reads(tmp_path, monkeypatch):
    """The trail of operation.speed_kmh: the Case validated on the client (``SimulationModel.jobs``)
    is the very object the solver's conversion reads (``convert.run_params``), not a dict
    rebuilt on the way; a second look-up of the same job is a store hit."""
    from workbench.studies.model import SimulationModel
    from workbench.studies.spec import Study

    study = Study.model_validate({"schema": 1, "kind": "oat", "name": "trail", "speeds_kmh": [150],
                                  "model": {"catenary": SMALL_LINE, "pantograph": "en50318-2002", "overrides": COARSE_STEPS},
                                  "solver": {"kind": "fe", "time_step": 2e-3, "element_length": 1.0},
                                  "parameters": [{"path": "pantograph.head.mass"}]})
    model = SimulationModel(study, "trail.yaml", tmp_path)
    runner = SimulationRunner()
    (job,) = model.point_jobs({}, 150.0, runner.version)
    seen, real = [], convert.run_params
    monkeypatch.setattr(convert, "run_params", lambda case: seen.append(case) or real(case))
    (out,) = execute([job], runner, FileStore(tmp_path / "store"), progress=False)
    assert out.error is None and seen and all(c is job.case for c in seen)
    assert job.case.operation.speed_kmh == 150.0 and job.data["operation"]["speed_kmh"] == 150.0
    (again,) = execute([job], runner, FileStore(tmp_path / "store"), progress=False)
    assert again.from_store and again.key == out.key


def test_the_solver_registry():
    assert solvers.kinds() == ("fe", "modal")
    assert [type(s).__name__ for s in solvers.SOLVERS.values()] == ["FESolver", "ModalSolver", "RigidSolver"]
    rigid = build_case("metro-rigid", "metro-3mass", 60.0, overrides={"solver.kind": "modal"})
    assert solvers.for_case(rigid).name == "rigid"
    with pytest.raises(ConfigError, match="solved by modal superposition: use solver.kind = modal"):
        solvers.for_case(build_case("metro-rigid", "metro-3mass", 60.0, overrides={"solver.kind": "fe"}))
    with pytest.raises(ValueError, match="registered already"):
        @solvers.register
        class Other(solvers.Solver):
            name = kind = "fe"


def test_the_hertz_outputs_are_in_the_catalogue_for_a_rigid_catenary_only():
    hertz = ("hertz_half_width_mean_mm", "hertz_half_width_max_mm", "hertz_p0_mean_mpa", "hertz_p0_max_mpa")
    rigid = build_case("metro-rigid", "metro-3mass", 60.0, overrides={"solver.kind": "modal"})
    overhead = build_case("en50318-2002", "en50318-2002", 250.0)
    assert set(hertz) <= set(outputs.names_for(rigid)) and not set(hertz) & set(outputs.names_for(overhead))
    assert outputs.names_for(rigid.model_dump(mode="json")) == outputs.names_for(rigid)
    assert [outputs.unit(h) for h in hertz] == ["mm", "mm", "MPa", "MPa"]


def test_the_file_store_is_a_run_store(tmp_path):
    store = FileStore(tmp_path)
    assert isinstance(store, RunStore)
    job = Job.of({"x": 2.0}, "v1")
    store.put(job.key, job.data, job.version, {"pantographs": [{"y": 4.0}]})
    assert store.keys() == [job.key] and store.get_valid(job.key)["result"]["pantographs"] == [{"y": 4.0}]
    assert store.verify()["intact"] == 1
