"""End to end on a real simulation: the EN 50318:2002 catenary cut to 4 spans, coarse steps."""
from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from studies_util import run, runs_table
from workbench.engine import solvers
from workbench.config import build_case

SMALL = {"model": {"catenary": "en50318-2002", "pantograph": "en50318-2002",
                   "overrides": {"catenary.spans.count": 4}},
         "speeds_kmh": [250], "solver": {"element_length": 1.0, "time_step": 0.002}}


def test_oat_on_a_small_catenary_writes_the_results_contract(tmp_path):
    study = {**SMALL, "kind": "oat",
             "parameters": [{"path": "pantograph.lift_force.static"}, {"path": "catenary.contact_wire.tension"}]}
    s = run(tmp_path, study)
    folder = tmp_path / "results" / "study"
    assert yaml.safe_load((folder / "study.yaml").read_text())["kind"] == "oat"
    resolved = json.loads((folder / "resolved.json").read_text())
    assert resolved["nominal_case"]["250"]["catenary"]["spans"]["count"] == 4

    # the study's nominal is exactly a direct simulation of the same case
    case = build_case("en50318-2002", "en50318-2002", 250, overrides={"catenary.spans.count": 4},
                      extra={"solver": {"element_length": 1.0, "time_step": 0.002}})
    direct = solvers.run_case(case)["pantographs"][0]
    nominal = s["nominal"]["250"][0]
    for k in ("mean", "std", "stat_min", "max", "uplift_max_mm"):
        assert nominal[k] == pytest.approx(direct[k], rel=1e-12)   # same numerics, same case

    # seed 002: the mean force moves with the static force. +10 % of 120 N is +12 N; the window's
    # mean is 3 % below the uplift (residual inertia/damping terms), so allow 10 % of 12 N
    node = s["result"]["speeds"]["250"]["parameters"]["pantograph.lift_force.static"]
    assert node["0.1"]["change"]["mean"] == pytest.approx(12.0, rel=0.1)
    assert node["-0.1"]["change"]["mean"] == pytest.approx(-12.0, rel=0.1)

    table = runs_table(tmp_path)
    for col in ("run_key", "point", "speed_kmh", "pantograph", "pantograph.lift_force.static",
                "catenary.contact_wire.tension", "mean", "std", "stat_max", "stat_min", "max", "min",
                "contact_loss_pct", "contact_loss_count", "uplift_max_mm", "rvpcp_mm", "from_store", "wall_s", "step"):
        assert col in table.columns, col
    assert len(table) == 5 and not table["from_store"].any()

    with np.load(folder / "nominal" / "speed_250.npz") as h:
        n = h["t"].shape[0]
        assert h["force"].shape == h["force_filtered"].shape == h["x"].shape == h["uplift"].shape == (1, n)
        assert h["window_x"].shape == (2,) and h["support_x"].ndim == 1

    again = run(tmp_path, study)                              # rerun: everything from the store
    assert again["provenance"]["store_hits"] == again["provenance"]["runs"] == 5
    assert again["provenance"]["computed"] == 0 and again["result"] == s["result"]


def test_uplift_calibration_hits_the_target_mean(tmp_path):
    study = {**SMALL, "kind": "local", "parameters": [{"path": "pantograph.head.mass"}],
             "calibration": {"target_mean": {250: 105.0}, "tolerance": 0.3}}
    s = run(tmp_path, study)
    table = runs_table(tmp_path)
    final = table.sort_values("calibration_iteration").groupby("step").last()
    assert s["provenance"]["calibration_unconverged"] == 0
    # every design point's mean within the requested tolerance of the target (0.3 N)
    assert np.all(np.abs(final["mean"] - 105.0) <= 0.3)
    assert table["calibration_iteration"].max() <= 3       # secant on a near-linear law: few iterations


def test_optimise_writes_the_optimum_time_histories(tmp_path):
    study = {**SMALL, "kind": "optimise",
             "parameters": [{"path": "pantograph.head.stiffness", "bounds": [3000, 6000], "segments": 3}],
             "options": {"ga": {"population": 4, "generations": 1, "seed": 1}, "descent": {"max_iterations": 1},
                         "constraints": {"en50367": False}}}
    s = run(tmp_path, study)
    folder = tmp_path / "results" / "study"
    opt = s["result"]["targets"]["250"]["optimum"]
    # on the solver the study chose (auto: modal once the mode cache holds this catenary's basis)
    case = build_case("en50318-2002", "en50318-2002", 250, overrides={"catenary.spans.count": 4, **opt["values"]},
                      extra={"solver": {"element_length": 1.0, "time_step": 0.002, "kind": s["solver"]["chosen"]}})
    direct = solvers.run_case(case, histories=True)
    with np.load(folder / "optimum" / "speed_250.npz") as h:
        np.testing.assert_array_equal(h["force"], direct["histories"]["force"])   # the optimum's own run


def test_each_run_is_computed_once_nominal_included(tmp_path, monkeypatch):
    """Issue 23 item 4: the nominal runs once per speed, with its histories, and serves the kind,
    the final nominal evaluation and nominal/speed_<kmh>.npz from the store (and still counts
    as computed by this study, not as a store hit)."""
    from workbench.engine.store import FileStore

    puts = []
    real = FileStore.put

    def counting(self, key, case, version, result):
        puts.append(key)
        return real(self, key, case, version, result)

    monkeypatch.setattr(FileStore, "put", counting)
    study = {**SMALL, "kind": "oat", "parameters": [{"path": "pantograph.lift_force.static"}]}
    s = run(tmp_path, study)
    assert len(puts) == len(set(puts)) == 3   # nominal, -10 %, +10 %: each stored once
    assert s["provenance"]["computed"] == 3 and s["provenance"]["store_hits"] == 0
    assert not runs_table(tmp_path)["from_store"].any()
    assert (tmp_path / "results" / "study" / "nominal" / "speed_250.npz").exists()
