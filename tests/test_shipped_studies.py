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
    "dsa380_sobol_surrogate": "128 runs planned (128 distinct)",   # surrogate.runs: a tenth of the above
    "dsa380_optimise_surrogate300": "surrogate search: up to 321 runs",   # surrogate.runs 320 + nominal
    "stitch_model": "34 runs planned (34 distinct)",      # 2 speeds x (1 + 2 params x 8 steps)
    "dsa380_optimise": "GA phase: up to 6003 runs",   # 3 speeds x (100 x 20 + nominal)
    "dsa380_recommend": "GA phase: up to 6003 runs",
    "dsa380_recommend_fe_reduced": "GA phase: up to 303 runs",   # 3 x (20 x 5 + nominal)
    "dsa380_optimise_fe300": "GA phase: up to 2001 runs",        # 100 x 20 + nominal
    "metro_rigid": "102 runs planned (102 distinct)",    # 6 speeds x (1 + 8 x 2)
    "dsa380_pareto": "GA phase: up to 4002 runs",         # 2 speeds x (100 x 20 + nominal)
    "dsa380_recommend_robust": "GA phase: up to 6003 runs",   # optima on the nominal line, as dsa380_recommend
    "dsa380_recommend_buildable": "GA phase: up to 1203 runs (each of 4 realisations)",   # 3 x (40 x 10 + nominal)
    "quickstart": "runs planned",
    # 3 speeds x (1 + 2 params x 2), each on 10 realisations of the random inputs
    "dsa380_irregular": "15 runs planned x 10 realisations (150 distinct)",
    "dsa380_irregular_recommended": "15 runs planned x 10 realisations (150 distinct)",
    # 3 speeds x (1 + 3 params x 2) on 7 catenaries, 3 runs each: FE under solver auto
    "catenary_oat": "solver auto: FE for 21 planned runs on 7 catenaries",
    "dsa380_catenary_oat": "solver auto: FE for 21 planned runs on 7 catenaries",
}

MODAL_RUNS = importlib.util.find_spec("solvers.modal") is not None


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


def test_robust_recommend_and_pareto_share_the_nominal_settings():
    """dsa380_recommend_robust's per-speed optima are dsa380_recommend's runs (optima: model and
    the same model, parameters and GA), and its first scenario is that study's line unchanged;
    dsa380_pareto uses the same model, parameters and constraints."""
    a = yaml.safe_load((STUDIES / "dsa380_recommend.yaml").read_text())
    b = yaml.safe_load((STUDIES / "dsa380_recommend_robust.yaml").read_text())
    c = yaml.safe_load((STUDIES / "dsa380_pareto.yaml").read_text())
    for key in ("model", "speeds_kmh", "analysis", "solver", "objective", "parameters"):
        assert a[key] == b[key], key
    for key in ("ga", "descent", "constraints", "prefer_nominal_within_pct", "include_nominal"):
        assert a["options"][key] == b["options"][key], key
    assert b["options"]["optima"] == "model"
    assert b["scenarios"][0] == {"name": "nominal line"}
    assert {s["name"] for s in b["scenarios"][1:]} == {"CW tension +5 %", "CW tension -5 %", "EN 50318:2002 line"}
    for key in ("model", "analysis", "solver", "parameters"):
        assert a[key] == c[key], key
    assert a["options"]["constraints"] == c["options"]["constraints"]


def _run(path: Path, tmp_path: Path) -> dict:
    assert cli.main(["run", str(path), "--store", str(tmp_path / "store"),
                     "--results", str(tmp_path / "results"), "--quiet"]) == 0
    name = yaml.safe_load(path.read_text()).get("name") or path.stem
    return json.loads((tmp_path / "results" / name / "summary.json").read_text())


@pytest.mark.slow
def test_cx_oat_findings(tmp_path):
    """Seed 002 (docs/FINDINGS.md, seed 002): the static force is the most influential
    parameter: it is the one that moves the mean, in proportion (+-10 % -> +-10 %), and it
    moves the maximum and minimum most at every speed and sigma most at 250 and 350 km/h;
    sigma grows with speed far more than any +-10 % change moves it; no contact loss at 250
    and 300 km/h.

    Not reproduced, so not asserted: seed 002's static force moving sigma most at 300 km/h too
    (here the head mass leads there by 0.07 N, -0.91/+0.81 against -0.45/+0.84 N, on a
    stand-in line); "no contact loss in any case" at 350 km/h (here 0.8 -
    1.2 % in every variant: the stand-in EN 50318:2002 line is a 20 kN catenary validated to
    300 km/h, and seed 002's LN2 line is not printed); seed 002's magnitudes (its figures are
    not readable from the text). The agreement is in kind, on another line."""
    s = _run(STUDIES / "cx_oat.yaml", tmp_path)["result"]["speeds"]
    sig = [s[v]["nominal"]["std"] for v in ("250", "300", "350")]
    assert sig[0] < sig[1] < sig[2]
    for v, node in s.items():
        params = node["parameters"]
        for step, cell in params["pantograph.lift_force.static"].items():
            assert cell["change_pct"]["mean"] == pytest.approx(100 * float(step), abs=1.0)
        dmean = {p: max(abs(c["change"]["mean"]) for c in cells.values()) for p, cells in params.items()}
        assert max(dmean, key=dmean.get) == "pantograph.lift_force.static"
        for out in ("max", "min") + (("std",) if v in ("250", "350") else ()):
            d = {p: max(abs(c["change"][out]) for c in cells.values()) for p, cells in params.items()}
            assert max(d, key=d.get) == "pantograph.lift_force.static", (v, out, d)
        dstd = max(abs(c["change"]["std"]) for cells in params.values() for c in cells.values())
        assert dstd < sig[2] - sig[0]
    assert s["250"]["nominal"]["contact_loss_pct"] == 0 and s["300"]["nominal"]["contact_loss_pct"] == 0


@pytest.mark.slow
def test_dsa380_local_head_mass_dominates(tmp_path):
    """Seed 004 Fig. 4 (section 4.1): "when the equivalent mass of the pan-head, m3, decreases,
    delta sigma is negative, and vice versa" (asserted at every speed), and m3 changes sigma
    more than any other parameter (asserted: it ranks first at every speed).

    Not reproduced, so not asserted: "three times higher than that of the other parameters".
    Here m3 leads by 1.7x (next: k2) at 250, 2.2x (k3) at 300 and 1.1x (k3) at 350 km/h
    (docs/FINDINGS.md); the factor depends on the catenary's unprinted values (wire masses, EI,
    dropper positions, steady-arm and clamp masses): on the earlier static state, with the
    contact wire hanging free at the steady arms, the same study gave 2.4x / 4.3x / 2.9x."""
    r = _run(STUDIES / "dsa380_local.yaml", tmp_path)
    for v, node in r["result"]["speeds"].items():
        assert node["ranking"][0] == "pantograph.head.mass", (v, node["ranking"][:3])
        m3 = node["parameters"]["pantograph.head.mass"]["std"]
        assert m3["delta_minus"] < 0 < m3["delta_plus"], (v, m3)


# Seed 004 (Wu et al. 2022): Table 2 sigma (N) of the DSA380, of each speed's optimum X*_v and
# of the recommended X*_DSA380; the mean contact forces measured on the line (section 3.2) and
# those of X*_DSA380 with the lifting forces held (section 5.2); the measured sigma is the
# model's minus its printed deviation from the measurement (+2.65 / +1.98 / -4.53 N, section 3.2).
SEED004_STD = {"250": (18.17, 12.76, 15.53), "300": (28.94, 20.35, 22.70), "350": (35.72, 26.21, 26.27)}
SEED004_MEASURED_STD = {"250": 18.17 + 4.53, "300": 28.94 - 1.98, "350": 35.72 - 2.65}
SEED004_MEASURED_MEAN = {"250": 132.71, "300": 157.67, "350": 192.39}
SEED004_RECOMMENDED_MEAN = {"250": 128.38, "300": 149.33, "350": 182.69}
# Tolerances: EN 50318:2018's for a model against a reference, as seed 004 section 3.2 applies
# them to accept its model against the line measurements ("within the allowable tolerances of
# +-2.5 N", "within the given tolerances of +-20%"): mean contact force +-2.5 N, sigma +-20 %.
# Against the measurements they are the standard's own use; against seed 004's model values
# (Table 2, section 5.2) they say the two models agree as well as seed 004 asks of its own.
EN50318_2018_MEAN_N = 2.5
EN50318_2018_STD_REL = 0.20


@pytest.mark.slow
def test_dsa380_recommendation(tmp_path):
    """Seed 004 sections 3.2, 4-5, the whole study (GA 100 x 20 + descent at three speeds, then
    the recommendation; about 7 minutes on 2 cores), with EN 50318:2018's tolerances as seed 004
    uses them (above):
    - the nominal DSA380 (refitted uplift law, held for every design): mean within 2.5 N and
      sigma within 20 % of the line measurements;
    - sigma of the DSA380, of each speed's optimum and of the recommended setting within 20 % of
      seed 004's Table 2; every optimum and the recommendation lower sigma below the DSA380's;
    - at every speed the optimum takes k1 to its upper bound, 200 N/m ("the optimum equivalent
      stiffness of the lower frame, k1, was all 200"), and c1 to 240 and k2 to 8000 N/m, as seed
      004's 300 and 350 km/h optima do; the recommendation shares X*_DSA380's k3, k2, k1, c1;
    - the recommended setting's mean, with the lifting forces held, within 2.5 N of seed 004's
      (182.69 / 149.33 / 128.38 N) and above EN 50367's 0.00047 v^2 + 60 (section 5.2).

    Not reproduced, so not asserted (docs/FINDINGS.md): the size of the reductions (optima
    -34.6 / -20.8 / -23.9 % here against -29.8 / -29.7 / -26.6 %, recommended -33.8 / -10.8 /
    -19.8 % against -14.5 / -21.6 / -26.5 % at 250 / 300 / 350 km/h: only the sigma values are
    held to the 20 %); the optima's m2, m1, c2 and c3, k3 at 350 km/h (10000 against 14000 N/m),
    k2 and c1 at 250 km/h (8000 against 20000 N/m, 240 against 141.43 N s/m); X*_DSA380's m2
    (8.00 against 8.22 kg), m1 (DSA380's 5.90 kept against 3.00 kg), c3 (14.29 against 0) and c2
    (0 against 11.90 N s/m). These move with the catenary's values that seed 004 does not print
    (dropper layout, wire and clamp masses, damping), with which this line is a stand-in."""
    import pandas as pd

    summary = _run(STUDIES / "dsa380_recommend.yaml", tmp_path)
    r = summary["result"]
    runs = pd.read_parquet(tmp_path / "results" / "dsa380_recommend" / "runs.parquet")
    rec_runs = runs[(runs["phase"] == "recommended") & (runs["pantograph"] == 0)]
    for v, row in r["speeds"].items():
        assert row["feasible"]
        assert row["optimum"] <= row["recommended"] < row["nominal"], (v, row)
        for got, paper in zip((row["nominal"], row["optimum"], row["recommended"]), SEED004_STD[v]):
            assert abs(got - paper) <= EN50318_2018_STD_REL * paper, (v, got, paper)
        assert abs(row["nominal"] - SEED004_MEASURED_STD[v]) <= EN50318_2018_STD_REL * SEED004_MEASURED_STD[v]
        nominal_mean = summary["nominal"][v][0]["mean"]
        assert abs(nominal_mean - SEED004_MEASURED_MEAN[v]) <= EN50318_2018_MEAN_N, (v, nominal_mean)
        rec_mean = rec_runs[np.isclose(rec_runs["speed_kmh"], float(v))]["mean"]
        assert len(rec_mean) >= 1
        rec_mean = float(rec_mean.iloc[-1])
        assert abs(rec_mean - SEED004_RECOMMENDED_MEAN[v]) <= EN50318_2018_MEAN_N, (v, rec_mean)
        assert rec_mean > 0.00047 * float(v) ** 2 + 60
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
    # No seed claim to reproduce: seed 004 has only the local +-1 % ranking (head mass first),
    # about a parameter this global study does not vary (the head mass is fixed in the design
    # box). Consistent with seed 004's optima, not a reproduction of a number: c1 leads, and
    # seed 004's optima take c1 to its upper bound at 300 and 350 km/h.
    r = _run(STUDIES / "dsa380_sobol.yaml", tmp_path)["result"]["speeds"]["300"]
    names = [p["path"] for p in yaml.safe_load((STUDIES / "dsa380_sobol.yaml").read_text())["parameters"]]
    st, conf = r["std"]["ST"], r["std"]["ST_conf"]
    c1 = names.index("pantograph.lower_frame.damping")
    assert r["ranking"][0] == "pantograph.lower_frame.damping"
    assert all(st[c1] - conf[c1] > st[i] + conf[i] for i in range(len(names)) if i != c1), (st, conf)
    st_mean = r["mean"]["ST"]
    assert int(np.argmax(st_mean)) == names.index("pantograph.lower_frame.stiffness")


@pytest.mark.slow
def test_dsa380_sobol_surrogate_agrees_with_the_plain_study(tmp_path):
    """Issue 24 (docs/FINDINGS.md): the chaos on 128 runs ranks sigma as the plain 1280-run
    study does, c1 first and ahead of every other parameter by more than both half-widths, the
    lower-frame stiffness alone sets the mean, and its leave-one-out Q2 of sigma clears q2_min."""
    r = _run(STUDIES / "dsa380_sobol_surrogate.yaml", tmp_path)["result"]["speeds"]["300"]
    names = [p["path"] for p in yaml.safe_load((STUDIES / "dsa380_sobol_surrogate.yaml").read_text())["parameters"]]
    st, conf = r["std"]["ST"], r["std"]["ST_conf"]
    c1 = names.index("pantograph.lower_frame.damping")
    assert r["ranking"][0] == "pantograph.lower_frame.damping" and r["surrogate"]["runs"] == 128
    assert all(st[c1] - conf[c1] > st[i] + conf[i] for i in range(len(names)) if i != c1), (st, conf)
    assert int(np.argmax(r["mean"]["ST"])) == names.index("pantograph.lower_frame.stiffness")
    assert r["std"]["Q2"] >= r["surrogate"]["q2_min"]


@pytest.mark.slow
def test_dsa380_surrogate_optimiser_reaches_the_ga_optimum(tmp_path):
    """Issue 24's criterion (docs/FINDINGS.md): at 300 km/h the GP search's sigma is within 1 % of
    the modal GA's 18.86 N (dsa380_optimise.yaml, 300 km/h target) from at most a fifth of the
    GA's ~2020 runs at that speed (100 x 20 + nominal + descent)."""
    s = _run(STUDIES / "dsa380_optimise_surrogate300.yaml", tmp_path)
    t = s["result"]["targets"]["300"]
    assert t["optimum"]["feasible"] and t["optimum"]["objective"] <= 18.86 * 1.01
    assert s["provenance"]["runs"] <= 2020 / 5


@pytest.mark.slow
def test_stitch_model_findings(tmp_path):
    """Seed 000 Figs. 3-4 on the stand-in line (docs/FINDINGS.md, seed 000). Seed 000's claim
    reproduced and asserted: the mean and sigma have converged in K'_s from 7e5 N/m on (from
    0.9x to 2x that stiffness each changes by less than 1 %, the modal solver's own sigma error
    against FE on this line, below which "converged" cannot be told apart between the two
    solvers; its mean error is 0.01 %). Solver auto runs the study on FE (2 runs a catenary).

    Asserted although it is this line's finding, not seed 000's: sigma rises with K'_s over the
    whole range 7e3 - 1.4e6 N/m (seed 000: sigma decreases with increasing K'_s). Kept so that a
    model change that reverses it shows up.

    Not reproduced, so not asserted: seed 000's minimum of sigma at d_S = 19 m (none on this
    line once the contact wire is held at its design height at the steady arms; with it hanging
    free there was one, tied to the 9 mm dip at every mast), and seed 000's "with d_S 19 m and
    K'_s 7e5 the simplified model gives the standard values" (here +30 / +68 % in sigma against
    the directly modelled stitch wire: those values belong to EN 50318:2018's line, whose
    tables are not public; this line's own pair from the pre-analysis is d_S 23.31 m,
    K'_s 1589 N/m)."""
    r = _run(STUDIES / "stitch_model.yaml", tmp_path)["result"]["speeds"]
    for v, row in r.items():
        sig0, mean0 = row["nominal"]["std"], row["nominal"]["mean"]
        cells = row["parameters"]["catenary.stitch_simplification.stiffness"]
        k = {float(s): x["outputs"]["std"] for s, x in cells.items()}
        km = {float(s): x["outputs"]["mean"] for s, x in cells.items()}
        assert abs(k[1.0] - k[-0.1]) < 0.01 * sig0, v
        assert abs(km[1.0] - km[-0.1]) < 0.01 * mean0, v
        steps = sorted(k)
        assert [k[s] for s in steps] == sorted(k[s] for s in steps), (v, k)


# The 300 km/h FE GA (15 minutes) and the reduced FE recommendation (13 minutes) are the
# earlier FE cross-checks of the modal optimisation: only dry-run here (docs/FINDINGS.md has
# their measured results and timings).
@pytest.mark.slow
@pytest.mark.skipif(not MODAL_RUNS, reason="the modal solver (solvers/modal/__init__.py) is not in this build")
def test_metro_rigid_sigma_grows_with_speed(tmp_path):
    """Seed 001 set-up: on the rigid catenary sigma grows with speed (span mode ~2.8 Hz),
    no contact loss at 20-120 km/h.

    These are this workbench's findings, not seed 001's: seed 001 publishes no contact-force
    statistics against speed (its line test measured strip accelerations at 20 and 48 km/h).
    Seed 001's own claims are not reproduced and cannot be by this model (docs/FINDINGS.md,
    seed 001): the strip's bending modes (116 / 339 / 653 / 1005 / 1431 Hz) and the damping
    treatment's effect (3rd-mode damping ratio 0.39 % -> 7.7 %) need a flexible strip, while
    the lumped head is rigid and the statistics are of the 0-20 Hz filtered force."""
    r = _run(STUDIES / "metro_rigid.yaml", tmp_path)["result"]["speeds"]
    sig = [r[v]["nominal"]["std"] for v in ("20", "60", "100", "120")]
    assert sig == sorted(sig)
    assert all(r[v]["nominal"]["contact_loss_pct"] == 0 for v in r)


@pytest.mark.slow
def test_real_line_findings(tmp_path):
    """docs/FINDINGS.md, "Real lines": a 2 mm rms random contact-wire irregularity raises sigma
    of both designs by more than 20 % at every speed (measured +25 ... +76 % against the
    practically perfect line), the 1 mm rms car-body motion moves it by less than 2 %, and the
    workbench's seed-004 recommendation still has the lower sigma on the irregular line, at
    2 and 4 mm rms, at every speed."""
    res = {n: _run(STUDIES / f"{n}.yaml", tmp_path)["result"]["speeds"]
           for n in ("dsa380_irregular", "dsa380_irregular_recommended")}
    for v in ("250", "300", "350"):
        for n, node in res.items():
            cells = node[v]["parameters"]
            nominal = node[v]["nominal"]["std"]
            perfect = cells["catenary.irregularity.0.rms"]["-0.995"]["outputs"]["std"]
            assert nominal > 1.2 * perfect, (n, v)
            for step in ("-0.995", "1"):
                moved = cells["pantograph.base_motion.0.rms"][step]["outputs"]["std"]
                assert abs(moved / nominal - 1) < 0.02, (n, v, step)
        d, r = res["dsa380_irregular"][v], res["dsa380_irregular_recommended"][v]
        assert r["nominal"]["std"] < d["nominal"]["std"], v
        key = ("catenary.irregularity.0.rms", "1")
        assert (r["parameters"][key[0]][key[1]]["outputs"]["std"]
                < d["parameters"][key[0]][key[1]]["outputs"]["std"]), v


@pytest.mark.slow
def test_dsa380_pareto_front(tmp_path):
    """studies/dsa380_pareto.yaml (NSGA-II 100 x 20 on seed 004's 29-bit grid, sigma at 250
    against sigma at 350 km/h; about 8 minutes cold on 2 cores, docs/FINDINGS.md):
    - every front design is feasible and lowers sigma at both speeds by more than 15 % against
      the DSA380 (seed 004: its optima lower it by 26.6-29.8 %);
    - the front's end at each speed is within EN 50318:2018's 20 % of seed 004's optimum there
      (12.76 N at 250, 26.21 N at 350 km/h, section 5.1), and within 2 % of the per-speed
      optima that dsa380_optimise finds on this line (12.94 / 22.15 N, docs/FINDINGS.md):
      NSGA-II reaches the ends nearly as well as the single-objective GA + descent;
    - every front design takes k2 to its lower bound (8000 N/m) and c1 to its upper (240 N s/m),
      and k1 into the top quarter of its range (>= 150 N/m; 200 in seed 004's optima: "k1 was
      all 200"): the trade-off between the speeds is carried by the frame masses, k3 and c2;
    - the knee costs at most 5 % of sigma against the front's best at each speed: one setting
      nearly as good as both ends exists (the recommendation of dsa380_recommend costs 1.2 % /
      5.6 % against the per-speed optima at 250 / 350 km/h, docs/FINDINGS.md);
    - seed 004's recommended set X*_DSA380 (options.compare) is dominated by a front design on
      this line."""
    summary = _run(STUDIES / "dsa380_pareto.yaml", tmp_path)
    r = summary["result"]
    front = r["front"]
    assert len(front) >= 5
    nom = r["nominal"]["objectives"]
    F = np.array([d["objectives"] for d in front])
    assert (F <= 0.85 * np.array(nom)).all(), (F, nom)
    best = F.min(0)
    for got, paper in zip(best, (12.76, 26.21)):
        assert abs(got - paper) <= EN50318_2018_STD_REL * paper, (got, paper)
    for got, single in zip(best, (12.94, 22.15)):
        assert got <= 1.02 * single, (got, single)
    for d in front:
        x = d["parameters"]
        assert x["pantograph.upper_frame.stiffness"] == 8000, x
        assert x["pantograph.lower_frame.damping"] == 240, x
        assert x["pantograph.lower_frame.stiffness"] >= 150, x
    knee = np.array(r["knee"]["objectives"])
    assert (knee <= 1.05 * best).all(), (knee, best)
    seed = next(c for c in r["compare"] if c["name"].startswith("seed 004"))
    assert seed["feasible"]
    assert any((f <= np.array(seed["objectives"])).all() and (f < np.array(seed["objectives"])).any() for f in F)


@pytest.mark.slow
def test_dsa380_robust_recommendation(tmp_path):
    """studies/dsa380_recommend_robust.yaml (dsa380_recommend's per-speed optima, candidates
    scored by their worst cost over the nominal line, its contact-wire tension +-5 % and the
    EN 50318:2002 line at 250/300 km/h; about 12 minutes cold on 2 cores, docs/FINDINGS.md):
    - the per-speed optima are the nominal line's (k1 = 200, c1 = 240, k2 = 8000 N/m at every
      speed, as dsa380_recommend and seed 004's 300/350 km/h optima);
    - the optima of 250 and 350 km/h are not robust: each breaks a constraint (contact loss on
      the EN 50318:2002 line at 300 km/h), and so does the nominal-line recommendation
      (m2 = 8 kg, docs/FINDINGS.md); the robust setting is feasible in every scenario at every speed;
    - it shares X*_DSA380's k3, k2, k1, c1 (seed 004 section 5.2) and differs from the
      nominal-line recommendation by the upper-frame mass only, at its lower bound 5 kg;
    - it lowers sigma against the DSA380 by at least 10 % in every scenario of the Datong-Xi'an
      line at every speed, and is within 1 % of the DSA380 (no worse) on the EN 50318:2002 line."""
    summary = _run(STUDIES / "dsa380_recommend_robust.yaml", tmp_path)
    r = summary["result"]
    for v, opt in r["optima"].items():
        x = opt["optimum"]["values"]
        assert x["pantograph.lower_frame.stiffness"] == 200 and x["pantograph.lower_frame.damping"] == 240, v
        assert x["pantograph.upper_frame.stiffness"] == 8000, v
    tab = r["scenario_table"]
    assert [s["name"] for s in tab["scenarios"]] == ["nominal line", "CW tension +5 %", "CW tension -5 %",
                                                     "EN 50318:2002 line"]
    st = tab["settings"]
    assert st["recommended"]["feasible"]
    assert not st["optimum 250"]["feasible"] and not st["optimum 350"]["feasible"]
    rec = r["recommended"]
    assert rec["pantograph.head.stiffness"] == 14000 and rec["pantograph.upper_frame.stiffness"] == 8000
    assert rec["pantograph.lower_frame.stiffness"] == 200 and rec["pantograph.lower_frame.damping"] == 240
    assert rec["pantograph.upper_frame.mass"] == 5
    nom, got = st["nominal"]["objective"], st["recommended"]["objective"]
    assert set(got["EN 50318:2002 line"]) == {"250", "300"}
    for sc, speeds in got.items():
        for v, y in speeds.items():
            limit = 1.01 if sc.startswith("EN 50318") else 0.90
            assert y <= limit * nom[sc][v], (sc, v, y, nom[sc][v])


@pytest.mark.slow
def test_dsa380_buildable_recommendation(tmp_path):
    """docs/FINDINGS.md, "a recommendation a pantograph could be built to"
    (studies/dsa380_recommend_buildable.yaml; ~7000 runs, over an hour on a shared 2-core box):
    the recommended setting satisfies its own design constraints (static force inside the
    +-10 % band over +-0.1 m, head and upper-frame damping at least 5 N s/m), its lower stage is
    softer than seed 004's k1 = 200 N/m (which breaks the band), every flagged bound got its
    probe, and its sigma (mean over 4 realisations) is below the DSA380's at every speed."""
    s = _run(STUDIES / "dsa380_recommend_buildable.yaml", tmp_path)
    r = s["result"]
    rec = r["recommended"]
    assert rec["pantograph.lower_frame.stiffness"] < 200
    assert rec["pantograph.head.damping"] >= 5 and rec["pantograph.upper_frame.damping"] >= 5
    curve = r["static_characteristic"]["recommended"]
    lo, hi = curve["band"]
    assert all(lo <= f <= hi for f in curve["force"])
    assert set(r["recommended_beyond_bound"]) == set(r["recommended_at_bound"])
    assert s["realisations"]["count"] == 4
    for v, node in r["speeds"].items():
        assert node["feasible"] and node["recommended"] < node["nominal"], v
