"""Execution: kill and resume, joblib and Dask give the local results, batch runners plug in."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from studies_util import run, runs_table, write_study
from workbench.execute import execute
from workbench.store import Store

# a GA + descent study on a function that sleeps 30 ms per run: long enough to kill mid-way
SLOW_OPT = {"kind": "optimise",
            "model": {"function": "rastrigin", "options": {"centre": {"x1": 1.0, "x2": -2.0}, "sleep_s": 0.03}},
            "parameters": [{"path": "x1", "bounds": [-3.0, 4.5]}, {"path": "x2", "bounds": [-5.0, 2.5]}],
            "options": {"ga": {"population": 16, "generations": 5, "seed": 4}}}
MORRIS = {"kind": "morris", "model": {"function": "ishigami"},
          "parameters": [{"path": "x1"}, {"path": "x2"}, {"path": "x3"}], "options": {"trajectories": 12}}


def _same_results(a: Path, b: Path, name: str = "study"):
    sa, sb = (json.loads((p / "results" / name / "summary.json").read_text()) for p in (a, b))
    assert sa["result"] == sb["result"] and sa["headline"] == sb["headline"] and sa["nominal"] == sb["nominal"]
    ta, tb = (runs_table(p, name).drop(columns=["from_store", "wall_s"]) for p in (a, b))
    pd.testing.assert_frame_equal(ta, tb)


def _stored(store: Path) -> int:
    return len(list((store / "runs").glob("*/*.json"))) if store.exists() else 0


def test_killed_study_resumes_reusing_finished_runs(tmp_path):
    ref, killed = tmp_path / "ref", tmp_path / "killed"
    ref.mkdir()
    killed.mkdir()
    uninterrupted = run(ref, SLOW_OPT)
    total = uninterrupted["provenance"]["computed"]

    path = write_study(killed, SLOW_OPT)
    cmd = [sys.executable, "-m", "workbench", "run", str(path), "--store", str(killed / "store"),
           "--results", str(killed / "results"), "--quiet"]
    proc = subprocess.Popen(cmd, cwd=killed, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while _stored(killed / "store") < total // 3 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    done = _stored(killed / "store")
    assert total // 3 <= done < total                        # killed mid-way
    assert not (killed / "results").exists()                 # nothing half-written as a result
    resumed = run(killed, SLOW_OPT)
    assert resumed["provenance"]["store_hits"] >= done        # every finished run reused
    assert resumed["provenance"]["computed"] == total - done  # and nothing finished recomputed
    _same_results(ref, killed)


def test_joblib_processes_give_the_local_results(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    run(tmp_path / "a", MORRIS)
    s = run(tmp_path / "b", MORRIS, jobs=2)
    assert s["provenance"]["store_hits"] == 0
    _same_results(tmp_path / "a", tmp_path / "b")


def test_dask_local_cluster_gives_the_local_results(tmp_path):
    from dask.distributed import LocalCluster

    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    study = {**MORRIS, "model": {"function": "ishigami", "options": {"sleep_s": 0.001}}}
    run(tmp_path / "a", study)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        s = run(tmp_path / "b", study, scheduler=cluster.scheduler_address)
        assert len(cluster.workers) == 2
    assert s["provenance"]["store_hits"] == 0 and s["provenance"]["computed"] > 0
    _same_results(tmp_path / "a", tmp_path / "b")


class _BatchRunner:
    """A batched evaluator: cases of one group are solved together, batch_size at a time."""
    version, batched, batch_size = "batch:1", True, 3

    def __init__(self):
        self.batches = []
        self.threads = []

    @staticmethod
    def group(case):
        return case["line"]

    def run(self, case, histories):
        return {"pantographs": [{"y": case["x"] * 2.0}], "wall_s": 0.0}

    def run_batch(self, cases, histories, threads=None):
        self.batches.append([(c["line"], c["x"]) for c in cases])
        self.threads.append(threads)
        return [self.run(c, histories) for c in cases]


def test_batched_runner_gets_grouped_batches_and_results_keep_their_order(tmp_path):
    runner, store = _BatchRunner(), Store(tmp_path)
    cases = [{"line": "AB"[i % 2], "x": float(i)} for i in range(10)] + [{"line": "A", "x": 0.0}]
    out = execute(cases, runner, store, progress=False)
    assert [o.result["pantographs"][0]["y"] for o in out] == [2.0 * c["x"] for c in cases]
    assert all(len({line for line, _ in b}) == 1 and len(b) <= 3 for b in runner.batches)
    assert sum(len(b) for b in runner.batches) == 10         # the repeated case ran once
    assert [o.from_store for o in out][-1] is True
    assert set(runner.threads) == {None}      # in this process: the runner picks its threads
    again = execute(cases, runner, store, progress=False)
    assert all(o.from_store for o in again) and sum(len(b) for b in runner.batches) == 10
