"""Random inputs as distributions (workbench/realisations.py, ``operation.realisations``)."""
from __future__ import annotations

import json
import math

import pandas as pd
import pytest

import workbench
from studies_util import write_study
from workbench import realisations
from workbench.cli import main
from workbench.config import build_case
from workbench.engine.store import run_key

SHORT = {"catenary.spans.count": 4}
RANDOM = [{"kind": "random", "rms": 0.002, "wavelength_min": 2.0, "wavelength_max": 55.0, "seed": 1}]


def _case(**ov) -> dict:
    return build_case("en50318-2002", "en50318-2002", 250, overrides={**SHORT, **ov}).model_dump(mode="json")


def test_one_realisation_leaves_the_case_and_its_run_key_as_before():
    plain = _case()
    assert "realisations" not in plain["operation"]      # the default is not dumped
    one = _case(**{"operation.realisations": 1})
    assert run_key(one, "v") == run_key(plain, "v")
    assert realisations.expand(plain) == [plain]


def test_realisations_have_their_own_reproducible_seeds_and_the_first_is_the_named_run():
    named = _case(**{"catenary.irregularity": RANDOM})
    cases = realisations.expand(_case(**{"catenary.irregularity": RANDOM, "operation.realisations": 5}))
    assert len(cases) == 5 and cases[0] == named         # realisation 0 = the run the model names
    seeds = [c["catenary"]["irregularity"][0]["seed"] for c in cases]
    assert len(set(seeds)) == 5 and all(0 <= s < 2 ** 32 for s in seeds)
    again = realisations.expand(_case(**{"catenary.irregularity": RANDOM, "operation.realisations": 3}))
    assert again == cases[:3]                           # N = 3 shares its runs with N = 5
    assert len({run_key(c, "v") for c in cases}) == 5
    # another seed's realisations do not reuse these (SeedSequence((seed, r)), not seed + r)
    other = realisations.expand(_case(**{"catenary.irregularity": [{**RANDOM[0], "seed": 2}],
                                         "operation.realisations": 5}))
    assert not {c["catenary"]["irregularity"][0]["seed"] for c in other[1:]} & set(seeds)


def test_interval_is_students_t():
    iv = realisations.interval([1.0, 2.0, 3.0])
    assert iv.mean == 2.0 and iv.std == 1.0
    # t(0.975, 2) = 4.303 (Student's t table, 4 significant digits)
    assert iv.ci95 == pytest.approx(4.303 / math.sqrt(3), rel=1e-4)
    assert math.isnan(realisations.interval([5.0]).ci95)


def test_pairing_removes_the_shared_realisation_noise():
    line = [0.0, 3.0, -2.0, 5.0, 1.0]                 # what each realisation's line adds to both designs
    a = [10.0 + x for x in line]
    b = [9.5 + x + e for x, e in zip(line, [0.1, -0.1, 0.05, 0.0, -0.05])]
    p, u = realisations.paired(a, b), realisations.unpaired(a, b)
    assert p.mean == pytest.approx(u.mean) and p.mean == pytest.approx(0.5)
    assert p.ci95 < u.ci95 / 10


def test_simulate_reports_means_with_intervals_and_realisations_differ():
    r = workbench.simulate(speed_kmh=250, overrides={**SHORT, "catenary.irregularity": RANDOM,
                                                     "operation.realisations": 3})
    js = r.as_json()
    samples = js["realisations"]["samples"]
    assert js["realisations"]["count"] == 3 and len(samples) == 3
    sigmas = [s[0]["std"] for s in samples]
    assert len(set(sigmas)) == 3                         # each realisation is another line
    assert js["pantographs"][0]["std"] == pytest.approx(sum(sigmas) / 3, rel=1e-12)
    iv = js["realisations"]["intervals"][0]["std"]
    assert iv["low"] < js["pantographs"][0]["std"] < iv["high"] and iv["n"] == 3
    # realisation 0 is the single run of the named seed
    one = workbench.simulate(speed_kmh=250, overrides={**SHORT, "catenary.irregularity": RANDOM})
    assert one.statistics.loc[0, "std"] == sigmas[0]


def test_a_paired_oat_change_has_a_narrower_interval_than_the_unpaired(tmp_path, capsys):
    study = {"name": "real_oat", "kind": "oat",
             "model": {"catenary": "en50318-2002", "pantograph": "en50318-2002",
                       "overrides": {**SHORT, "catenary.irregularity": RANDOM, "operation.realisations": 4}},
             "speeds_kmh": [250], "solver": {"kind": "fe"}, "objective": {"output": "std"},
             "parameters": [{"path": "pantograph.head.mass"}], "options": {"steps": [0.1]}}
    path = write_study(tmp_path, study, "real_oat")
    assert main(["run", str(path), "--store", str(tmp_path / "s"), "--results", str(tmp_path / "r"),
                 "--no-report", "-q"]) == 0
    out = capsys.readouterr().out
    assert "4 realisations" in out and "±" in out
    summary = json.loads((tmp_path / "r" / "real_oat" / "summary.json").read_text())
    assert summary["realisations"]["count"] == 4
    cell = summary["result"]["speeds"]["250"]["parameters"]["pantograph.head.mass"]["0.1"]
    assert 0 < cell["change_ci95"]["std"] < cell["change_ci95_unpaired"]["std"]
    per = pd.read_parquet(tmp_path / "r" / "real_oat" / "realisations.parquet")
    assert len(per) == 2 * 4 and set(per["realisation"]) == {0, 1, 2, 3}
    runs = pd.read_parquet(tmp_path / "r" / "real_oat" / "runs.parquet")
    assert len(runs) == 2 and "std_ci95" in runs and (runs["realisations"] == 4).all()
    # the change is the mean of the paired differences
    std = per.pivot(index="realisation", columns="point", values="std")
    assert cell["change"]["std"] == pytest.approx((std[1] - std[0]).mean(), rel=1e-9)
    # the result object carries the intervals in its tables (docs/API.md)
    import workbench

    r = workbench.load_results(tmp_path / "r" / "real_oat")
    row = r.changes.set_index(["parameter", "output"]).loc[("pantograph.head.mass", "std")]
    assert row["change_ci95"] == cell["change_ci95"]["std"] and row["change_ci95_unpaired"] == \
        cell["change_ci95_unpaired"]["std"]
    assert r.nominal.loc[0, "std_ci95"] == summary["nominal_intervals"]["250"][0]["std"]["ci95"]


@pytest.mark.parametrize("value, match", [("-1", "operation.realisations"), ("0", "operation.realisations"),
                                          ("2.5", "operation.realisations")])
def test_a_bad_realisation_count_is_one_line(value, match, capsys):
    assert main(["simulate", "--catenary", "en50318-2002", "--pantograph", "en50318-2002", "--speed", "250",
                 "--set", f"operation.realisations={value}"]) == 2
    err = capsys.readouterr().err.strip()
    assert match in err and len(err.splitlines()) == 1


def test_realisations_without_a_random_input_are_refused(capsys):
    assert main(["simulate", "--catenary", "en50318-2002", "--pantograph", "en50318-2002", "--speed", "250",
                 "--set", "operation.realisations=3"]) == 2
    err = capsys.readouterr().err
    assert "operation.realisations" in err and "no random input" in err


def test_an_optimiser_sees_the_mean_or_mean_plus_k_std_of_the_realisations(tmp_path):
    from workbench.studies.points import Eval
    from workbench.studies.pipeline import prepare

    study = {"schema": 1, "name": "real_opt", "kind": "optimise",
             "model": {"catenary": "en50318-2002", "pantograph": "en50318-2002",
                       "overrides": {**SHORT, "catenary.irregularity": RANDOM, "operation.realisations": 3}},
             "speeds_kmh": [250], "solver": {"kind": "fe"},
             "parameters": [{"path": "pantograph.head.mass", "bounds": [6, 8]}]}
    samples = [[{"std": s, "mean": 110.0}] for s in (20.0, 22.0, 27.0)]
    ev = Eval({}, [{"std": 23.0, "mean": 110.0}], "k", samples=samples)
    ctx = prepare(study, store=tmp_path / "s", progress=False)
    assert ctx.realisations == 3 and ctx.value(ev) == 23.0
    study["objective"] = {"realisations": "mean_plus_k_std", "realisations_k": 2}
    ctx = prepare(study, store=tmp_path / "s", progress=False)
    # mean + 2 s, s = sample standard deviation of 20, 22, 27 (= 3.6056)
    assert ctx.value(ev) == pytest.approx(23.0 + 2 * 3.605551, rel=1e-6)
    with pytest.raises(workbench.ConfigError, match="objective.realisations"):
        prepare({**study, "kind": "oat", "parameters": [{"path": "pantograph.head.mass"}]},
                store=tmp_path / "s", progress=False)
