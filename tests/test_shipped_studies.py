"""The paper-reproduction studies shipped in ``studies/`` (issue 6, docs/FINDINGS.md).

Fast: every shipped study validates and plans the expected number of runs (dry run: nothing
is simulated). Slow (``make validate`` / ``pytest -m slow``): the studies run and the
findings docs/FINDINGS.md reports hold, so a change to the model that changes a finding
shows up here.
"""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from workbench import cli

STUDIES = Path(__file__).parents[1] / "studies"
SHIPPED = sorted(STUDIES.glob("*.yaml"))

# study -> what its dry run must announce
PLANNED = {
    "cx_oat": "63 runs planned (63 distinct)",            # 3 speeds x (1 + 10 params x 2 steps)
    "dsa380_local": "57 runs planned (57 distinct)",      # 3 speeds x (1 + 9 params x 2)
    "dsa380_sobol": "1280 runs planned (1280 distinct)",    # n (k + 2) = 128 x 10
    "stitch_model": "34 runs planned (34 distinct)",      # 2 speeds x (1 + 2 params x 8 steps)
    "dsa380_optimise": "GA phase: up to 6003 runs",   # 3 speeds x (100 x 20 + nominal)
    "dsa380_recommend": "GA phase: up to 6003 runs",
    "dsa380_recommend_fe_reduced": "GA phase: up to 303 runs",   # 3 x (20 x 5 + nominal)
    "dsa380_optimise_fe300": "GA phase: up to 2001 runs",        # 100 x 20 + nominal
    "metro_rigid": "102 runs planned (102 distinct)",    # 6 speeds x (1 + 8 x 2)
    "quickstart": "runs planned",
}

MODAL_RUNS = importlib.util.find_spec("solvers.modal") is not None


def _kind_and_solver(path: Path) -> tuple[str, str]:
    s = yaml.safe_load(path.read_text())
    return s["kind"], (s.get("solver") or {}).get("kind", "fe")


def test_every_paper_study_is_shipped():
    names = {p.stem for p in SHIPPED}
    for n in ("cx_oat", "dsa380_local", "dsa380_optimise", "dsa380_recommend", "dsa380_sobol",
              "stitch_model"):
        assert n in names, f"studies/{n}.yaml is missing"


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_study_dry_run(tmp_path, capsys, path):
    assert cli.main(["run", str(path), "--dry-run", "--store", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert PLANNED.get(path.stem, "runs planned") in out, out


def test_mapping_overrides_are_not_mutated_by_parameters():
    """Every stitch_model design point is its own case (a mapping-valued override of
    catenary.stitch_simplification was mutated by the parameters' dotted overrides, so later
    points repeated earlier ones; the study sets the section leaf by leaf)."""
    from workbench.studies.pipeline import prepare

    ctx = prepare(STUDIES / "stitch_model.yaml", progress=False)
    for p in ctx.kind.plan(ctx):
        got = ctx.model.point_case(p.values, p.speed)["catenary"]["stitch_simplification"]
        for path, value in p.values.items():
            assert got[path.rsplit(".", 1)[1]] == value
        others = {"spacing": 19.0, "stiffness": 7e5}
        for k, v in others.items():
            if f"catenary.stitch_simplification.{k}" not in p.values:
                assert got[k] == v, (p.values, got)


def test_optimise_and_recommend_share_their_settings():
    """The recommendation reuses the optimisation's runs through the store only when the
    model, parameters, bounds, segments and GA/descent options are the same."""
    a = yaml.safe_load((STUDIES / "dsa380_optimise.yaml").read_text())
    b = yaml.safe_load((STUDIES / "dsa380_recommend.yaml").read_text())
    for key in ("model", "speeds_kmh", "analysis", "solver", "objective", "parameters"):
        assert a[key] == b[key], key
    for key in ("ga", "descent", "constraints"):
        assert a["options"][key] == b["options"][key], key
    # seed 004: 29 bits, 100 x 20, head mass fixed (not a decision variable)
    bits = sum(int(p["segments"] + 1).bit_length() - 1 for p in a["parameters"])
    assert bits == 29
    assert a["options"]["ga"]["population"] == 100 and a["options"]["ga"]["generations"] == 20
    assert all(p["path"] != "pantograph.head.mass" for p in a["parameters"])


def _run(path: Path, tmp_path: Path) -> dict:
    assert cli.main(["run", str(path), "--store", str(tmp_path / "store"),
                     "--results", str(tmp_path / "results"), "--quiet"]) == 0
    name = yaml.safe_load(path.read_text()).get("name") or path.stem
    return json.loads((tmp_path / "results" / name / "summary.json").read_text())


@pytest.mark.slow
def test_cx_oat_findings(tmp_path):
    """Seed 002: the static force is the only parameter that moves the mean, in proportion;
    sigma grows with speed far more than any +-10 % change moves it."""
    s = _run(STUDIES / "cx_oat.yaml", tmp_path)["result"]["speeds"]
    sig = [s[v]["nominal"]["std"] for v in ("250", "300", "350")]
    assert sig[0] < sig[1] < sig[2]
    for v, node in s.items():
        params = node["parameters"]
        for step, cell in params["pantograph.uplift.static"].items():
            assert cell["change_pct"]["mean"] == pytest.approx(100 * float(step), abs=1.0)
        dmean = {p: max(abs(c["change"]["mean"]) for c in cells.values()) for p, cells in params.items()}
        assert max(dmean, key=dmean.get) == "pantograph.uplift.static"
        dstd = max(abs(c["change"]["std"]) for cells in params.values() for c in cells.values())
        assert dstd < sig[2] - sig[0]
    assert s["250"]["nominal"]["contact_loss_pct"] == 0 and s["300"]["nominal"]["contact_loss_pct"] == 0


@pytest.mark.slow
def test_dsa380_local_head_mass_dominates(tmp_path):
    """Seed 004 Fig. 4: the head mass changes sigma more than any other parameter, and sigma
    grows with it."""
    r = _run(STUDIES / "dsa380_local.yaml", tmp_path)
    for v, node in r["result"]["speeds"].items():
        assert node["ranking"][0] == "pantograph.head.mass", (v, node["ranking"][:3])


@pytest.mark.slow
def test_dsa380_recommendation(tmp_path):
    """Seed 004 sections 4-5, the whole study (GA 100 x 20 + descent at three speeds, then
    the recommendation; about 7 minutes on 2 cores): every speed's optimum and the single
    recommended setting lower sigma below the DSA380's; at every speed the optimum takes the
    lower-frame damping and stiffness to their upper bounds and the upper-frame stiffness to
    its lower bound, and the recommendation shares seed 004's X*_DSA380 values of k3, k2, k1
    and c1 (docs/FINDINGS.md)."""
    r = _run(STUDIES / "dsa380_recommend.yaml", tmp_path)["result"]
    for v, row in r["speeds"].items():
        assert row["feasible"]
        assert row["optimum"] <= row["recommended"] < row["nominal"], (v, row)
    for v, opt in r["optima"].items():
        x = opt["optimum"]["values"]
        assert x["pantograph.lower_frame.damping"] == 240, v
        assert x["pantograph.lower_frame.stiffness"] == 200, v
        assert x["pantograph.upper_frame.stiffness"] == 8000, v
    rec = r["recommended"]
    assert rec["pantograph.head.stiffness"] == 14000
    assert rec["pantograph.upper_frame.stiffness"] == 8000
    assert rec["pantograph.lower_frame.stiffness"] == 200
    assert rec["pantograph.lower_frame.damping"] == 240


@pytest.mark.slow
def test_dsa380_sobol_lower_frame_governs_sigma(tmp_path):
    """Beyond seed 004 (docs/FINDINGS.md): over the design box at 300 km/h the lower-frame
    damping has the largest total index of sigma, ahead of every other parameter by more than
    both bootstrap 95 % half-widths (the order behind it is not resolved at n = 128, so it is
    not asserted), and the lower-frame stiffness alone sets the mean."""
    r = _run(STUDIES / "dsa380_sobol.yaml", tmp_path)["result"]["speeds"]["300"]
    names = [p["path"] for p in yaml.safe_load((STUDIES / "dsa380_sobol.yaml").read_text())["parameters"]]
    st, conf = r["std"]["ST"], r["std"]["ST_conf"]
    c1 = names.index("pantograph.lower_frame.damping")
    assert r["ranking"][0] == "pantograph.lower_frame.damping"
    assert all(st[c1] - conf[c1] > st[i] + conf[i] for i in range(len(names)) if i != c1), (st, conf)
    st_mean = r["mean"]["ST"]
    assert int(np.argmax(st_mean)) == names.index("pantograph.lower_frame.stiffness")


@pytest.mark.slow
def test_stitch_model_findings(tmp_path):
    """Seed 000 Figs. 3-4 on the stand-in line (docs/FINDINGS.md): sigma has converged in K'_s
    from 7e5 N/m on (from 0.9x to 2x that stiffness it changes by less than the modal solver's
    own sigma error against FE on this line, below 1 %), and, unlike seed 000, it rises with
    K'_s over the whole range 7e3 - 1.4e6 N/m. (Seed 000's minimum at d_S = 19 m is not a
    property of this line, so it is not asserted.)"""
    r = _run(STUDIES / "stitch_model.yaml", tmp_path)["result"]["speeds"]
    for v, row in r.items():
        sig0 = row["nominal"]["std"]
        k = {float(s): x["outputs"]["std"] for s, x in row["parameters"]["catenary.stitch_simplification.stiffness"].items()}
        assert abs(k[1.0] - k[-0.1]) < 0.01 * sig0, v
        steps = sorted(k)
        assert [k[s] for s in steps] == sorted(k[s] for s in steps), (v, k)


# The 300 km/h FE GA (15 minutes) and the reduced FE recommendation (13 minutes) are the
# earlier FE cross-checks of the modal optimisation: only dry-run here (docs/FINDINGS.md has
# their measured results and timings).
@pytest.mark.slow
@pytest.mark.skipif(not MODAL_RUNS, reason="the modal solver (solvers/modal.py) is not in this build")
def test_metro_rigid_sigma_grows_with_speed(tmp_path):
    """Seed 001 set-up: on the rigid catenary sigma grows with speed (span mode ~2.8 Hz),
    no contact loss at 20-120 km/h."""
    r = _run(STUDIES / "metro_rigid.yaml", tmp_path)["result"]["speeds"]
    sig = [r[v]["nominal"]["std"] for v in ("20", "60", "100", "120")]
    assert sig == sorted(sig)
    assert all(r[v]["nominal"]["contact_loss_pct"] == 0 for v in r)
