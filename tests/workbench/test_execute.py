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
from workbench.engine.execute import execute
from workbench.engine.store import FileStore, run_key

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
    def group(job):
        return job.case["line"]

    def run(self, job, histories):
        return {"pantographs": [{"y": job.case["x"] * 2.0}], "wall_s": 0.0}

    def iter_batch(self, jobs, histories, threads=None):
        self.batches.append([(j.case["line"], j.case["x"]) for j in jobs])
        self.threads.append(threads)
        results = [self.run(j, histories) for j in jobs]   # all of the batch, then each stored
        yield from enumerate(results)


def test_batched_runner_gets_grouped_batches_and_results_keep_their_order(tmp_path):
    runner, store = _BatchRunner(), FileStore(tmp_path)
    cases = [{"line": "AB"[i % 2], "x": float(i)} for i in range(10)] + [{"line": "A", "x": 0.0}]
    out = execute(cases, runner, store, progress=False)
    assert [o.result["pantographs"][0]["y"] for o in out] == [2.0 * c["x"] for c in cases]
    assert all(len({line for line, _ in b}) == 1 and len(b) <= 3 for b in runner.batches)
    assert sum(len(b) for b in runner.batches) == 10         # the repeated case ran once
    assert [o.from_store for o in out][-1] is True
    assert set(runner.threads) == {None}      # in this process: the runner picks its threads
    again = execute(cases, runner, store, progress=False)
    assert all(o.from_store for o in again) and sum(len(b) for b in runner.batches) == 10


# --------------------------------------------------------------------------- failed runs
class _Flaky:
    """x = 1 raises, x = 2 gives a NaN statistic, x = 3 an infinite one, others are fine."""
    version, chunk_size = "flaky:1", 1

    def __init__(self, fixed=False):
        self.calls, self.fixed = [], fixed

    def run(self, job, histories):
        case = job.case
        x = case["x"]
        self.calls.append(x)
        if x == 1 and not self.fixed:
            raise ValueError("cannot set up\nthis geometry")
        y = {2: float("nan"), 3: float("inf")}.get(x, 2.0 * x) if not self.fixed else 2.0 * x
        return {"pantographs": [{"y": y, "n": 1}], "wall_s": 0.0}


def test_raising_and_non_finite_runs_are_failed_kept_and_recomputed(tmp_path):
    store, runner = FileStore(tmp_path), _Flaky()
    cases = [{"x": float(x)} for x in (0, 1, 2, 3, 4, 1)]
    out = execute(cases, runner, store, progress=False)
    assert [o.error is None for o in out] == [True, False, False, False, True, False]
    assert out[1].error == "ValueError: cannot set up this geometry"      # one line
    assert out[2].error == "non-finite output: pantographs[0].y is not a number" and "infinite" in out[3].error
    assert all(o.result == {"pantographs": []} and not o.from_store for o in out if o.error)
    assert out[5].error == out[1].error and runner.calls.count(1.0) == 1   # the duplicate ran once
    rec = store.get(out[2].key)
    assert rec["status"] == "failed" and "not a number" in rec["error"] and store.get_valid(out[2].key) is None
    assert store.get_valid(out[0].key)["status"] == "ok" and store.info()["failed"] == 3
    # a rerun serves the valid runs and computes the failed ones again (kept only for diagnosis)
    fixed = _Flaky(fixed=True)
    again = execute(cases, fixed, store, progress=False)
    assert sorted(set(fixed.calls)) == [1.0, 2.0, 3.0]
    assert all(o.error is None for o in again) and [o.from_store for o in again][:5] == [True, False, False, False, True]
    assert [o.result["pantographs"][0]["y"] for o in again] == [2.0 * c["x"] for c in cases]
    assert store.info()["failed"] == 0


class _BadBatch(_BatchRunner):
    """A batched evaluator whose case x = 4 raises (so its whole batch call raises)."""
    version = "badbatch:1"

    def run(self, job, histories):
        case = job.case
        if case["x"] == 4.0:
            raise RuntimeError("diverged")
        return super().run(job, histories)


def test_a_batch_with_one_bad_case_fails_only_that_case(tmp_path):
    runner, store = _BadBatch(), FileStore(tmp_path)
    cases = [{"line": "A", "x": float(i)} for i in range(6)]
    out = execute(cases, runner, store, progress=False)
    assert [o.error for o in out] == [None] * 4 + ["RuntimeError: diverged", None]
    assert [o.result["pantographs"][0]["y"] for o in out if o.error is None] == [0.0, 2.0, 4.0, 6.0, 10.0]
    assert runner.batches == [[("A", 0.0), ("A", 1.0), ("A", 2.0)], [("A", 3.0), ("A", 4.0), ("A", 5.0)]]


class _Dies:
    """Kills its own (worker) process on x = 13: joblib's TerminatedWorkerError."""
    version = "dies:1"

    def __init__(self, chunk_size):
        self.chunk_size = chunk_size

    def run(self, job, histories):
        case = job.case
        if case["x"] == 13.0:
            os.kill(os.getpid(), signal.SIGKILL)
        time.sleep(0.02)
        return {"pantographs": [{"y": case["x"]}]}


@pytest.mark.parametrize("chunk_size", [1, 4])   # 4: runs before and after it in its chunk survive
def test_a_worker_process_that_dies_fails_only_its_run(tmp_path, chunk_size):
    store = FileStore(tmp_path)
    cases = [{"x": float(i)} for i in range(32)]
    out = execute(cases, _Dies(chunk_size), store, jobs=2, progress=False)
    assert [i for i, o in enumerate(out) if o.error] == [13]
    assert out[13].error.startswith("worker process died") and store.get(out[13].key)["status"] == "failed"
    assert [o.result["pantographs"][0]["y"] for o in out if o.error is None] == [i for i in range(32) if i != 13]
    assert store.info()["claims"] == 0 and not list((tmp_path / "running").glob("*"))   # all released


# --------------------------------------------------------------------------- claims
HERE = Path(__file__).parent


def _slow_study(store: Path, log: Path, n: int, sleep_s: float) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE.parents[1]), os.environ.get("PYTHONPATH", "")])}
    return subprocess.Popen([sys.executable, str(HERE / "slow_runner.py"), str(store), str(log), str(n), str(sleep_s)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def _kill_when_stored(proc, store: Path, count: int):
    deadline = time.time() + 60
    while _stored(store) < count and time.time() < deadline and proc.poll() is None:
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL


def test_killed_study_rerun_computes_only_what_was_in_flight_or_not_started(tmp_path):
    from slow_runner import SlowRunner, cases, started

    n, log, root = 16, tmp_path / "log", tmp_path / "store"
    _kill_when_stored(_slow_study(root, log, n, 0.1), root, 6)
    done = _stored(root)
    stale = FileStore(root).claims()
    assert 6 <= done < n and len(stale) <= 1 and not any(c["live"] for c in stale)   # at most one in flight
    in_flight = len(stale)
    before = len(started(log))
    out = execute(cases(n), SlowRunner(str(log), 0.0), FileStore(root), progress=False)
    rerun = [i for _, i in started(log)[before:]]
    assert len(rerun) == n - done and sum(o.from_store for o in out) == done      # finished runs reused
    assert len([i for i in rerun if i in {j for _, j in started(log)[:before]}]) == in_flight  # only the one in flight again
    assert FileStore(root).info()["claims"] == 0
    print(f"killed after {done} of {n} stored, {in_flight} in flight; rerun computed {len(rerun)}")


def test_two_studies_on_one_store_share_the_runs_and_survive_a_kill(tmp_path):
    from slow_runner import started

    n, log, root = 20, tmp_path / "log", tmp_path / "store"
    a = _slow_study(root, log, n, 0.1)
    b = _slow_study(root, log, n, 0.1)
    _kill_when_stored(a, root, 8)                     # A dies mid-study; B must not hang or recompute
    out, err = b.communicate(timeout=60)
    assert b.returncode == 0, err
    runs = started(log)
    by_a = {i for pid, i in runs if pid == a.pid}
    by_b = {i for pid, i in runs if pid == b.pid}
    assert by_a and by_b and by_a | by_b == set(range(n))          # both worked, every run done
    twice = by_a & by_b
    assert len(twice) <= 1 and len(runs) == n + len(twice)         # only A's run in flight at the kill ran twice
    assert json.loads(out)["computed"] == len(by_b)                 # B served the others from the store
    assert _stored(root) == n and FileStore(root).info()["claims"] == 0
    print(f"A computed {len(by_a)}, B {len(by_b)}, twice (A's run in flight at the kill): {len(twice)}")


# --------------------------------------------------------------------------- Dask
@pytest.mark.parametrize("address", ["tcp://127.0.0.1:8786", "tls://sched.example.org:8786", "localhost:8786",
                                     "tcp://[::1]:8786", "inproc://10.0.0.1/1234/1"])
def test_scheduler_addresses_that_distributed_accepts(address):
    from workbench.engine.execute import check_scheduler

    assert check_scheduler(address) == address


@pytest.mark.parametrize("address", ["not an address", "tcp://host", "http://host:8786", "tcp://host:99999",
                                     "tcp://:8786"])
def test_a_bad_scheduler_address_is_a_config_error_before_anything_runs(tmp_path, address):
    from workbench.config import ConfigError

    runner = _Flaky()
    with pytest.raises(ConfigError, match=r"--scheduler / execution.scheduler: .* expected tcp://HOST:PORT"):
        execute([{"x": 0.0}], runner, FileStore(tmp_path), scheduler=address, progress=False)
    assert runner.calls == [] and not (tmp_path / "claims").exists()


def test_an_unreachable_scheduler_fails_quickly(tmp_path, monkeypatch):
    import socket

    from workbench.engine import execute as ex
    from workbench.config import ConfigError

    with socket.socket() as s:             # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    monkeypatch.setattr(ex, "DASK_CONNECT_TIMEOUT_S", 3)
    t0 = time.perf_counter()
    with pytest.raises(ConfigError, match="cannot connect within 3 s"):
        execute([{"x": 0.0}], _Flaky(), FileStore(tmp_path), scheduler=f"tcp://127.0.0.1:{port}", progress=False)
    assert time.perf_counter() - t0 < 10
    assert FileStore(tmp_path).info()["claims"] == 0          # claims given back


class _Sleepy:
    version, chunk_size = "sleepy:1", 1

    def run(self, job, histories):
        case = job.case
        time.sleep(0.5)
        return {"pantographs": [{"y": case["x"]}]}


def test_a_cluster_that_loses_all_its_workers_says_so(tmp_path, monkeypatch):
    import threading

    from dask.distributed import LocalCluster

    from workbench.engine import execute as ex
    from workbench.config import ConfigError

    monkeypatch.setattr(ex, "LOST_WORKERS_GRACE_S", 1.5)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        threading.Timer(1.0, lambda: cluster.scale(0)).start()
        t0 = time.perf_counter()
        with pytest.raises(ConfigError, match="no workers for 2 s with .* tasks pending"):
            execute([{"x": float(i)} for i in range(40)], _Sleepy(), FileStore(tmp_path),
                    scheduler=cluster.scheduler_address, progress=False)
        assert time.perf_counter() - t0 < 20
    assert _stored(tmp_path) >= 1 and FileStore(tmp_path).info()["claims"] == 0   # what finished is stored


class _Streaming(_BatchRunner):
    """A batched evaluator that yields each result as it finishes, and fails on x = 2."""
    version = "stream:1"

    def __init__(self, store):
        super().__init__()
        self.store, self.seen_stored = store, []

    def iter_batch(self, jobs, histories, threads=None):
        self.batches.append([(j.case["line"], j.case["x"]) for j in jobs])
        for i, j in enumerate(jobs):
            # every earlier result of this batch is in the store before the next one starts
            self.seen_stored.append(sum(self.store.get_valid(d.key) is not None for d in jobs))
            yield i, self.run(j, histories)

    def run(self, job, histories):
        if job.case["x"] == 2.0:
            raise RuntimeError("diverged")
        return super().run(job, histories)


def test_a_streaming_batch_stores_each_result_as_it_finishes(tmp_path):
    store = FileStore(tmp_path)
    runner = _Streaming(store)
    cases = [{"line": "A", "x": float(i)} for i in range(3)]
    out = execute(cases, runner, store, progress=False)
    assert runner.seen_stored == [0, 1, 2] and runner.batches == [[("A", 0.0), ("A", 1.0), ("A", 2.0)]]
    assert [o.error for o in out] == [None, None, "RuntimeError: diverged"]   # x = 2 alone failed
