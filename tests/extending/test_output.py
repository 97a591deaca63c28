"""Worked example: a new output statistic, registered from this one file (docs/EXTENDING.md,
"An output statistic").

``force_q997`` is the 99.7 % quantile of the 0-20 Hz contact force over the analysis section:
for a Gaussian force it is Fm + 2.75 σ, a distribution-free neighbour of EN 50367's statistical
maximum Fm + 3 σ. It is registered with ``workbench.outputs.register`` as a function of a run's
histories, and from then on it is in ``simulate``'s statistics, in a study's ``runs.parquet`` and
can be a study's objective. Registering it changes no run key: a store filled before is still
served, the output computed from the stored histories where they are kept, and a run without
them computed again once, only when a study asks for the new output.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import workbench
from workbench import outputs
from workbench.engine.store import FileStore
from cases import COARSE_STEPS, SMALL_LINE


def force_q997(run: outputs.Run, i: int) -> float:
    """99.7 % quantile of pantograph ``i``'s filtered contact force in the analysis section [N]."""
    return float(np.quantile(np.asarray(run.histories["force_filtered"])[i][run.window(i)], 0.997))


Q997 = outputs.Output("F99.7", "99.7 % quantile of the contact force", "N",
                      "99.7 % quantile of the 0-20 Hz contact force in the analysis section", compute=force_q997)


@pytest.fixture
def q997():
    outputs.register("force_q997", Q997)
    yield
    outputs.unregister("force_q997")


STUDY = {"schema": 1, "name": "q997", "kind": "oat", "speeds_kmh": [150],
         "model": {"catenary": SMALL_LINE, "pantograph": "en50318-2002", "overrides": COARSE_STEPS},
         "solver": {"kind": "fe", "time_step": 2e-3, "element_length": 1.0},
         "parameters": [{"path": "pantograph.head.mass"}], "options": {"steps": [-0.1, 0.1]}}


def test_simulate_has_it_between_the_mean_and_the_maximum(q997):
    """The value is numpy's quantile of the section's samples, and lies between bounds that hold
    for it: at most the maximum (the 100 % quantile) and, by Cantelli's one-sided inequality
    P(F - Fm >= l) <= s^2 / (s^2 + l^2), at most Fm + s sqrt(0.997 / 0.003) (s the samples'
    standard deviation); above Fm, the force being near Gaussian (EN 50367's Fm +- 3 sigma
    premise: ~Fm + 2.75 sigma). The catalogue gives its unit to --json's units map."""
    r = workbench.simulate(SMALL_LINE, "en50318-2002", 150.0, overrides=COARSE_STEPS)
    st = r.statistics.loc[0]
    h = r.history[r.history.pantograph == 0]
    inside = (h.x >= r.window_x[0]) & (h.x <= r.window_x[1])
    assert st["force_q997"] == pytest.approx(np.quantile(h.force_filtered[inside], 0.997), rel=1e-12)
    f = h.force_filtered[inside].to_numpy()
    assert st["mean"] < st["force_q997"] <= min(st["max"], f.mean() + f.std() * np.sqrt(0.997 / 0.003))
    assert r.as_json()["pantographs"][0]["force_q997"] == st["force_q997"]
    assert outputs.key_unit("force_q997") == "N"


def test_a_study_records_it_and_optimises_on_it(q997, tmp_path):
    s = workbench.run_study({**STUDY, "objective": {"output": "force_q997"}}, store=tmp_path / "store",
                            results=tmp_path / "results")
    runs = pd.read_parquet(tmp_path / "results" / "q997" / "runs.parquet")
    assert runs["force_q997"].notna().all() and (runs["force_q997"] <= runs["max"]).all()
    assert "force_q997" in s.summary["nominal"]["150"][0]
    assert "F99.7" in s.summary["headline"] or "force_q997" in s.summary["headline"]


def test_a_store_filled_before_it_was_registered_keeps_serving(tmp_path):
    """Filled without the output: the same study (objective σ) after registering it computes
    nothing; asking for the output itself recomputes only the runs whose histories are not stored
    (the nominal's are: its output comes from them), with the same keys and the same σ."""
    store = tmp_path / "store"
    before = workbench.run_study({**STUDY, "objective": {"output": "std"}}, store=store, results=tmp_path / "r0")
    keys = set(FileStore(store).keys())
    assert before.summary["provenance"]["computed"] == 3
    outputs.register("force_q997", Q997)
    try:
        same = workbench.run_study({**STUDY, "objective": {"output": "std"}}, store=store, results=tmp_path / "r1")
        assert same.summary["provenance"]["computed"] == 0
        asked = workbench.run_study({**STUDY, "objective": {"output": "force_q997"}}, store=store,
                                    results=tmp_path / "r2")
        assert asked.summary["provenance"]["computed"] == 2          # the two variants; the nominal: histories
        assert set(FileStore(store).keys()) == keys                   # no key moved
        runs = pd.read_parquet(tmp_path / "r2" / "q997" / "runs.parquet")
        assert runs["force_q997"].notna().all()
        old = pd.read_parquet(tmp_path / "r0" / "q997" / "runs.parquet")
        assert list(runs.sort_values("run_key")["std"]) == list(old.sort_values("run_key")["std"])
    finally:
        outputs.unregister("force_q997")
