"""Every shipped example study validates and plans (dry run: nothing is simulated), and runs end
to end with what it writes checked (summary.json and runs.parquet, docs/RESULTS_FORMAT.md, read
through ``workbench.load_results``): the test-function examples as shipped; the simulation
examples' study design (kind, speeds, parameters, options) on a stand-in test function whose
answer is known, so that the check takes seconds, not the hours of the catenary runs."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import workbench
from workbench import cli
from workbench.studies.functions import ishigami_indices
from workbench.studies.pipeline import prepare, run_study
from workbench.study_kinds import get, kinds

EXAMPLES = sorted((Path(__file__).parents[2] / "studies" / "examples").glob("*.yaml"))
SIMULATION = [p for p in EXAMPLES if "function" not in yaml.safe_load(p.read_text())["model"]]


def test_an_example_for_every_kind():
    package = {k.name for k in kinds() if str(getattr(k.module, "__name__", k.module)).startswith("workbench.")}
    assert {yaml.safe_load(p.read_text())["kind"] for p in EXAMPLES} == package   # not tests/extending's


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_dry_run(tmp_path, capsys, path):
    assert cli.main(["run", str(path), "--dry-run", "--store", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "runs planned" in out or "GA phase" in out


def _run(tmp_path: Path, study) -> workbench.StudyResult:
    ctx = prepare(study, store=tmp_path / "store", progress=False)
    summary = run_study(ctx, tmp_path / "results")
    res = workbench.load_results(tmp_path / "results" / summary["study"])
    assert res.exit_status == 0 and summary["failed_runs"]["count"] == 0
    assert len(res.runs) == summary["provenance"]["runs"]   # one row per run asked for (one pantograph)
    return res


# --------------------------------------------------------------------------- test-function examples
def test_sobol_ishigami_example_finds_the_analytic_indices(tmp_path):
    path = next(p for p in EXAMPLES if p.stem == "sobol_ishigami")
    res = _run(tmp_path, path)
    o = yaml.safe_load(path.read_text())["options"]
    assert len(res.runs) == o["n"] * (2 * 3 + 2)   # Saltelli with second order: n (2k + 2), k = 3
    idx, exact = res.indices.set_index("parameter"), ishigami_indices()
    for k in ("S1", "ST"):
        # tolerance: SALib's own 95 % bootstrap half-width of each index (seeded, deterministic)
        assert np.all(np.abs(idx[k].to_numpy() - exact[k]) <= idx[f"{k}_conf"].to_numpy()), k
    assert list(res.ranking["parameter"]) == ["x1", "x2", "x3"]   # by ST: 0.558 > 0.442 > 0.244


def test_pareto_zdt1_example_finds_the_analytic_front(tmp_path):
    path = next(p for p in EXAMPLES if p.stem == "pareto_zdt1")
    res = _run(tmp_path, path)
    ga = yaml.safe_load(path.read_text())["options"]["ga"]
    r = res.result
    assert len(res.runs) == 1 + r["evaluations"] and r["evaluations"] <= ga["population"] * ga["generations"]
    F = res.front[["f1", "f2"]].to_numpy()
    # on the grid's front points x2..x4 = 0 (a grid value), where f2 = 1 - sqrt(f1) exactly (ZDT1):
    # the distance is the float rounding of sqrt only
    assert np.abs(F[:, 1] - (1 - np.sqrt(F[:, 0]))).max() <= 1e-12
    assert F[:, 0].min() == 0.0 and F[:, 0].max() == 1.0   # both ends of the front: x1 = 0 and 1 on the grid
    knee = res.knee_params
    assert all(0.0 <= x <= 1.0 for x in knee.values()) and set(knee) == {"x1", "x2", "x3", "x4"}


# --------------------------------------------------------------------------- simulation examples
def _stand_in(path: Path) -> tuple[dict, list[dict]]:
    """The example with its model replaced by a test function over the same parameter paths:
    ``linear`` for a sensitivity kind (coefficient j + 1 per unit of parameter j's range, so the
    parameters rank in reverse order), ``quadratic`` for a design kind (minimum at a grid point
    a third of the way along each parameter's range, weights 1 / range^2); the parts only a
    simulation has (calibration, EN 50367 constraints, outputs, solver, workers) left out."""
    study = yaml.safe_load(path.read_text())
    params = [dict(p) for p in study["parameters"]]
    for p in params:
        if "bounds" in p:   # the test function's own nominal (1) may lie outside the example's bounds
            p["nominal"] = sum(p["bounds"]) / 2
    span = {p["path"]: (p["bounds"][1] - p["bounds"][0]) if "bounds" in p else 1.0 for p in params}
    if get(study["kind"]).sensitivity:
        model = {"function": "linear", "options": {"coefficients": {q: (j + 1) / span[q] for j, q in enumerate(span)}}}
    else:
        centre = {p["path"]: p["bounds"][0] + span[p["path"]] * round(p["segments"] / 3) / p["segments"] for p in params}
        model = {"function": "quadratic", "options": {"centre": centre, "offset": 0.0,
                                                   "weights": {q: 1 / s ** 2 for q, s in span.items()}}}
    for key in ("calibration", "outputs", "objective", "solver", "execution", "description"):
        study.pop(key, None)
    study["options"] = {k: v for k, v in (study.get("options") or {}).items() if k != "constraints"}
    return {**study, "name": path.stem, "model": model, "parameters": params}, params


@pytest.mark.parametrize("path", SIMULATION, ids=[p.stem for p in SIMULATION])
def test_simulation_example_design_on_a_stand_in(tmp_path, path):
    study, params = _stand_in(path)
    res = _run(tmp_path, study)
    kind, opts, k, speeds = study["kind"], study["options"], len(params), study["speeds_kmh"]
    runs = res.runs
    assert sorted(set(runs["speed_kmh"])) == sorted(speeds)
    for p in params:   # every run inside the bounds the example gives
        lo, hi = p.get("bounds", (-math.inf, math.inf))
        assert runs[p["path"]].between(lo, hi).all(), p["path"]
    if get(kind).sensitivity:
        per_speed = {"oat": 1 + k * len(opts.get("steps", [])), "local": 1 + 2 * k,
                     "morris": opts.get("trajectories", 0) * (k + 1), "sobol": opts.get("n", 0) * (k + 2)}[kind]
        assert len(runs) == per_speed * len(speeds)   # the kind's plan (docs/STUDIES.md, "runs")
        reverse = [p["path"] for p in reversed(params)]
        for v in speeds:   # linear: each parameter's effect is its coefficient times its range
            assert list(res.ranking[res.ranking["speed_kmh"] == v]["parameter"]) == reverse, v
        return
    centre = study["model"]["options"]["centre"]
    optima = res.optima
    for _, row in optima.iterrows():
        assert row["objective"] <= row["nominal_objective"] and bool(row["feasible"])
        values = {p["path"]: row[p["path"]] for p in params}
        assert all(p["bounds"][0] <= values[p["path"]] <= p["bounds"][1] for p in params)
    targets = res.result.get("targets") or res.result.get("optima")
    for t in targets.values():   # an uncapped grid descent on a separable convex bowl ends at its minimum
        if not t["descent"]["capped"]:
            assert t["optimum"]["values"] == pytest.approx(centre, rel=1e-12)
            assert t["optimum"]["objective"] == pytest.approx(0.0, abs=1e-12)   # rounding only
    ga = opts["ga"]
    ga_rows = (runs["phase"] == "ga").sum()
    assert ga_rows <= len(targets) * ga["population"] * ga["generations"]
    assert ga_rows == sum(t["ga"]["history"][-1]["evaluations"] for t in targets.values())
    if kind == "recommend":
        rec = res.best_params
        assert set(rec) == set(centre) and all(rec[q] in res.result["sensitivity"][q]["candidates"] for q in rec)
        assert list(res.costs["speed_kmh"]) == speeds
