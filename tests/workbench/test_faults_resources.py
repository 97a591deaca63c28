"""Faults of resources and of the cluster (issue 20, items 3-6): worker processes bounded by the
cores, pool workers that end with the study that started them, a dry run that counts a huge
plan without building it, Dask worker and scheduler loss as one line and a resume from the
store.  Each asserts that nothing wrong is served and nothing finished is lost."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from slow_runner import SlowRunner, cases, started
from studies_util import write_study
from workbench import cli
from workbench.engine import execute as ex
from workbench.config import ConfigError
from workbench.engine.store import FileStore

HERE = Path(__file__).parent
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(HERE.parents[1]), str(HERE), os.environ.get("PYTHONPATH", "")])}


def _stored(store: Path) -> int:
    return len(list((store / "runs").glob("*/*.json"))) if store.exists() else 0


def _alive(pid: int) -> bool:
    """A process that exists and is not a zombie (an orphan's exit may wait for its reaper)."""
    try:
        with open(f"/proc/{pid}/status") as fh:
            return not any(line.startswith("State:") and "Z" in line.split()[1] for line in fh)
    except FileNotFoundError:
        return False


def _resumes(root: Path, n: int) -> None:
    """The rerun serves every stored run, computes the rest, and every value is right."""
    done = _stored(root)
    out = execute_slow(root, n)
    assert sum(o.from_store for o in out) == done                  # nothing finished is lost
    assert [o.result["pantographs"][0]["y"] for o in out] == [2.0 * i for i in range(n)]   # nothing wrong
    # no live claim is left (a dead study's stale claims are swept by the store, test_faults_store.py)
    assert not any(c["live"] for c in FileStore(root).claims())


def execute_slow(root: Path, n: int, **kw):
    return ex.execute(cases(n), SlowRunner(str(root.parent / "rerun.log"), 0.0), FileStore(root), progress=False, **kw)


# --------------------------------------------------------------------------- workers <= cores
def test_worker_count_is_min_of_jobs_cores_and_tasks(monkeypatch, capsys):
    monkeypatch.setattr(ex, "cores", lambda: 2)
    monkeypatch.setattr(ex, "_said", set())
    assert ex.pool_workers(2, 5) == 2 and ex.pool_workers(4, 1) == 1 and ex.pool_workers(2, 2) == 2
    assert capsys.readouterr().err == ""                  # nothing to say within the cores
    assert ex.pool_workers(1024, 2) == 2 and capsys.readouterr().err == ""   # the 2 tasks limit it, not the cores
    assert ex.pool_workers(1024, 8) == 2 and ex.pool_workers(16, 5) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == ["--jobs 1024: at most 2 worker processes, one per core (--oversubscribe, or "
                   "execution.oversubscribe: true, to start more)",
                   "--jobs 16: at most 2 worker processes, one per core (--oversubscribe, or "
                   "execution.oversubscribe: true, to start more)"]
    assert ex.pool_workers(16, 5) == 2 and capsys.readouterr().err == ""   # said once per process
    assert ex.pool_workers(16, 5, oversubscribe=True) == 5               # asked for explicitly: said so
    assert "--jobs 16 --oversubscribe: up to 16 worker processes on 2 cores" in capsys.readouterr().err
    assert ex.pool_workers(1024, 2, oversubscribe=True) == 2             # never more than the tasks


def test_jobs_16_on_a_5_run_study_starts_at_most_one_worker_per_core(tmp_path, capfd):
    """The issue's check: ``run --jobs 16`` on a 5-run study; the workers are counted by their pids."""
    n, log, root = 5, tmp_path / "log", tmp_path / "store"
    c = ex.cores()
    out = ex.execute(cases(n), SlowRunner(str(log), 0.3), FileStore(root), jobs=16, progress=False)
    pids = {pid for pid, _ in started(log)}
    assert len(pids) <= min(c, n) and os.getpid() not in pids or (min(c, n) == 1 and pids == {os.getpid()})
    assert [o.result["pantographs"][0]["y"] for o in out] == [2.0 * i for i in range(n)]
    if c < 16:
        assert f"--jobs 16: at most {c} worker processes" in capfd.readouterr().err
    # the same through the command line: one line on stderr, at most one loky worker per core
    study = write_study(tmp_path, {"kind": "oat", "name": "five", "model": {"function": "linear",
                                   "options": {"sleep_s": 0.2}}, "parameters": [{"path": "x1"}, {"path": "x2"}]})
    assert cli.main(["run", str(study), "--jobs", "16", "--store", str(tmp_path / "s2"), "--results",
                     str(tmp_path / "results"), "--no-report", "-q"]) == 0
    text = capfd.readouterr()
    assert "5 runs (0 from the store)" in text.out
    from joblib.externals.loky import reusable_executor

    pool = reusable_executor._executor
    assert pool is None or pool._max_workers <= c


# --------------------------------------------------------------------------- workers end with the main process
SCRIPT = textwrap.dedent("""
    import sys
    from slow_runner import SlowRunner, cases
    from workbench.engine.execute import execute
    from workbench.engine.store import FileStore
    execute(cases(int(sys.argv[3])), SlowRunner(sys.argv[2], float(sys.argv[4])), FileStore(sys.argv[1]), jobs=2,
            progress=False)
""")


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["kill-9", "sigterm"])
def test_pool_workers_end_within_seconds_when_the_main_process_dies(tmp_path, sig):
    n, log, root = 12, tmp_path / "log", tmp_path / "store"
    main = subprocess.Popen([sys.executable, "-c", SCRIPT, str(root), str(log), str(n), "1.0"], env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 90
    while time.time() < deadline and main.poll() is None:
        workers = {pid for pid, _ in started(log)} if log.exists() else set()
        if len(workers) >= 2 and _stored(root) >= 2:
            break
        time.sleep(0.05)
    assert main.poll() is None and len(workers) == 2, main.stderr.read().decode()
    os.kill(main.pid, sig)
    main.wait()
    t0 = time.perf_counter()
    while any(map(_alive, workers)) and time.perf_counter() - t0 < 20:
        time.sleep(0.05)
    gone = time.perf_counter() - t0
    # PARENT_POLL_S (0.5 s) after the parent's death, plus process exit: a few seconds at most
    assert not any(map(_alive, workers)) and gone < 5, gone
    stored = _stored(root)
    time.sleep(1.5)                 # longer than a run: a surviving worker would store another
    assert _stored(root) == stored
    print(f"{sig.name}: both workers gone {gone:.2f} s after the main process; {stored} of {n} runs stored")
    _resumes(root, n)


# --------------------------------------------------------------------------- dry run of a huge plan
def test_dry_run_counts_a_sobol_plan_of_five_million_runs_without_building_it(tmp_path, capsys):
    """n = 2^20 (the largest allowed) x (k + 2) = 5 242 880 runs: counted, not sampled, keyed or
    looked up (at ~2 ms per run built, the plan itself would take hours)."""
    study = write_study(tmp_path, {"kind": "sobol", "model": {"function": "ishigami"}, "options": {"n": 2 ** 20},
                                   "parameters": [{"path": "x1"}, {"path": "x2"}, {"path": "x3"}]})
    t0 = time.perf_counter()
    assert cli.main(["run", str(study), "--dry-run", "--store", str(tmp_path / "store")]) == 0
    wall = time.perf_counter() - t0
    out = capsys.readouterr().out
    assert f"{2 ** 20 * 5} runs planned; not looked up in the store" in out
    assert wall < 10, wall          # bounded: independent of n (a few ms here)
    # a plan under the bound is still looked up exactly
    small = write_study(tmp_path, {"kind": "sobol", "model": {"function": "ishigami"}, "options": {"n": 16},
                                   "parameters": [{"path": "x1"}, {"path": "x2"}, {"path": "x3"}]}, "small")
    assert cli.main(["run", str(small), "--dry-run", "--store", str(tmp_path / "store")]) == 0
    assert "80 runs planned (80 distinct), 0 already in the store" in capsys.readouterr().out


def test_dry_run_count_matches_the_plan_it_does_not_build(tmp_path):
    from workbench.studies import morris, sobol
    from workbench.studies.pipeline import prepare

    for kind, mod, options in [("sobol", sobol, {"n": 16}), ("sobol", sobol, {"n": 16, "second_order": True}),
                               ("morris", morris, {"trajectories": 6}),
                               ("morris", morris, {"trajectories": 10, "optimal_trajectories": 4})]:
        path = write_study(tmp_path, {"kind": kind, "model": {"function": "ishigami"}, "options": options,
                                      "parameters": [{"path": "x1"}, {"path": "x2"}, {"path": "x3"}]})
        ctx = prepare(path, store=tmp_path / "store", progress=False)
        assert mod.count(ctx) == len(mod.plan(ctx)), (kind, options)


# --------------------------------------------------------------------------- a study parameter its component lacks
def test_a_profile_component_has_no_rms_to_vary(tmp_path, capsys):
    (tmp_path / "wire.csv").write_text("x,dz\n0,0\n600,0.001\n")
    study = write_study(tmp_path, {"kind": "oat", "speeds_kmh": [250], "model": {
        "catenary": "en50318-2002", "pantograph": "en50318-2002",
        "overrides": {"catenary.irregularity": [{"kind": "profile", "file": "wire.csv"}]}},
        "parameters": [{"path": "catenary.irregularity.0.rms"}]})
    assert cli.main(["run", str(study), "--dry-run", "--store", str(tmp_path / "store")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err and "internal error" not in err
    assert "parameters.0.path: 'catenary.irregularity.0.rms': item 0 of catenary.irregularity is kind profile, " \
           "which has no rms (its fields: file)" in err


# --------------------------------------------------------------------------- Dask: workers and scheduler lost
class _Sleepy:
    version, chunk_size = "sleepy:1", 1

    def run(self, job, histories):
        case = job.case
        time.sleep(0.3)
        return {"pantographs": [{"y": 2.0 * case["i"]}]}


def test_a_finished_task_whose_worker_died_is_not_awaited_forever(monkeypatch):
    """The 11.5-minute hang: a task reported finished whose worker died before its result was
    fetched is recomputed by the scheduler, so ``fut.result()`` waited for a new worker.  The
    client now waits in 1 s slices, checking the cluster in between."""
    from dask.distributed import TimeoutError as DaskTimeout

    class Fut:
        def result(self, timeout=None):
            time.sleep(timeout or 0)
            raise DaskTimeout("not yet")

    class Client:
        status = "running"

        def scheduler_info(self, n_workers=-1):
            return {"workers": {}}

    monkeypatch.setattr(ex, "LOST_WORKERS_GRACE_S", 1.5)
    t0 = time.perf_counter()
    with pytest.raises(ConfigError, match="no workers for 2 s with 7 tasks pending"):
        ex._Cluster(Client(), "tcp://h:1").result(Fut(), 7)
    assert time.perf_counter() - t0 < 6


def test_losing_every_dask_worker_fails_in_the_grace_and_the_rerun_resumes(tmp_path, monkeypatch, capfd):
    from dask.distributed import LocalCluster

    monkeypatch.setattr(ex, "LOST_WORKERS_GRACE_S", 2.0)
    n, root = 30, tmp_path / "store"
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        threading.Timer(1.5, lambda: cluster.scale(0)).start()
        t0 = time.perf_counter()
        with pytest.raises(ConfigError, match="no workers for 2 s"):
            ex.execute(cases(n), _Sleepy(), FileStore(root), scheduler=cluster.scheduler_address, progress=False)
        assert time.perf_counter() - t0 < 20
    assert "Traceback" not in capfd.readouterr().err
    done = _stored(root)
    assert 1 <= done < n and FileStore(root).info()["claims"] == 0
    out = ex.execute(cases(n), _Sleepy(), FileStore(root), progress=False)       # the rerun, here locally
    assert sum(o.from_store for o in out) == done
    assert [o.result["pantographs"][0]["y"] for o in out] == [2.0 * i for i in range(n)]


def test_a_lost_dask_scheduler_is_one_line_and_the_rerun_resumes(tmp_path, capfd):
    from dask.distributed import LocalCluster

    n, root = 30, tmp_path / "store"
    cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)
    try:
        def lose():
            while _stored(root) < 2:
                time.sleep(0.05)
            cluster.close()

        threading.Thread(target=lose, daemon=True).start()
        t0 = time.perf_counter()
        with pytest.raises(ConfigError, match="lost the connection to the Dask scheduler; the finished runs are stored"):
            ex.execute(cases(n), _Sleepy(), FileStore(root), scheduler=cluster.scheduler_address, progress=False)
        assert time.perf_counter() - t0 < 30
    finally:
        cluster.close()
    err = capfd.readouterr().err
    assert "Traceback" not in err and "distributed" not in err, err     # no foreign log lines
    done = _stored(root)
    assert 2 <= done < n and FileStore(root).info()["claims"] == 0
    out = ex.execute(cases(n), _Sleepy(), FileStore(root), progress=False)
    assert sum(o.from_store for o in out) == done
    assert [o.result["pantographs"][0]["y"] for o in out] == [2.0 * i for i in range(n)]


@pytest.mark.slow
def test_kill_9_of_a_real_dask_scheduler_ends_the_study_in_one_line(tmp_path):
    """``dask scheduler`` and ``dask worker`` processes; the scheduler killed with SIGKILL mid-study;
    the study (``workbench run --scheduler``) exits 2 with one line; the rerun resumes."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    dask = str(Path(sys.executable).parent / "dask")
    sched = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                             env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = subprocess.Popen([dask, "worker", f"tcp://127.0.0.1:{port}", "--nthreads", "1", "--no-dashboard"],
                              env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        study = write_study(tmp_path, {"kind": "sobol", "model": {"function": "ishigami", "options": {"sleep_s": 0.2}},
                                       "options": {"n": 8}, "parameters": [{"path": "x1"}, {"path": "x2"}, {"path": "x3"}]})
        root = tmp_path / "store"
        argv = [sys.executable, "-m", "workbench", "run", str(study), "--store", str(root), "--results",
                str(tmp_path / "results"), "--no-report", "-q"]
        proc = subprocess.Popen([*argv, "--scheduler", f"tcp://127.0.0.1:{port}"], env=ENV, cwd=HERE.parents[1],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 120
        while _stored(root) < 3 and time.time() < deadline and proc.poll() is None:
            time.sleep(0.05)
        sched.kill()
        out, err = proc.communicate(timeout=60)
        assert proc.returncode == 2, err
        assert err.strip().splitlines() == [err.strip()] and "lost the connection to the Dask scheduler" in err
        assert "Traceback" not in err
        done = _stored(root)
        rerun = subprocess.run(argv, env=ENV, cwd=HERE.parents[1], capture_output=True, text=True, timeout=120)
        assert rerun.returncode == 0, rerun.stderr
        assert f"({done} from the store)" in rerun.stdout
    finally:
        for p in (worker, sched):
            p.kill()
            p.wait()


# --------------------------------------------------------------------------- a large profile parsed once
def test_a_large_profile_is_parsed_once_and_shared(tmp_path, monkeypatch):
    """The first process parses a large CSV and writes its columns under the digest; any other
    (here: this one with its caches cleared) maps them without reading or parsing the CSV."""
    import numpy as np

    from workbench.config import schema, shared_inputs
    from workbench.config.schema import IrregularityComponent, file_digest

    monkeypatch.setenv("WORKBENCH_INPUT_CACHE", str(tmp_path / "cache"))
    x = np.linspace(0.0, 600.0, 60001)
    wire = tmp_path / "wire.csv"
    wire.write_text("x,dz\n" + "".join(f"{a:.6f},{0.002 * np.sin(a / 7):.9e}\n" for a in x))
    assert wire.stat().st_size >= shared_inputs.SHARED_MIN_BYTES
    digest = file_digest(str(wire))
    shared_inputs.columns.cache_clear()
    first = IrregularityComponent.model_validate({"kind": "profile", "file": str(wire)}).columns()
    entry = tmp_path / "cache" / f"{digest}-x-dz.npy"
    assert entry.exists() and len(first[0]) == 60001
    shared_inputs.columns.cache_clear()
    schema.read_columns.cache_clear()

    def no_parse(*a):
        raise AssertionError("parsed again")

    read_columns = schema.read_columns
    monkeypatch.setattr(schema, "read_columns", no_parse)
    again = IrregularityComponent.model_validate({"kind": "profile", "file": str(wire)}).columns()
    assert again == first                               # the same numbers, bit for bit
    monkeypatch.setattr(schema, "read_columns", read_columns)
    # content-addressed: an edited file has another digest, so its own entry (never the old one)
    wire.write_text("x,dz\n" + "".join(f"{a:.6f},{0.003 * np.sin(a / 7):.9e}\n" for a in x))
    edited = IrregularityComponent.model_validate({"kind": "profile", "file": str(wire)}).columns()
    assert edited[1] != first[1] and len(list((tmp_path / "cache").glob("*.npy"))) == 2


# --------------------------------------------------------------------------- a head mode the step does not resolve
def test_a_head_mode_above_a_tenth_of_the_step_rate_is_a_warning():
    """Newmark average acceleration: numerical period T (pi f dt) / arctan(pi f dt), 3.2 % long at
    10 steps per period (f dt = 0.1), the limit; 10 kHz at dt = 1 ms: 0.1 step per period."""
    from workbench.config.load import build_case
    from workbench.plausibility import head_mode_warnings, run_warnings

    def case(f, dt=1e-3):
        return build_case("en50318-2002", "en50318-2002", 250, extra={"solver": {"time_step": dt}}, overrides={
            "pantograph.head.modes": [{"frequency": f, "modal_mass": 1.0, "damping_ratio": 0.01}]})

    assert head_mode_warnings(case(100.0)) == [] and head_mode_warnings(case(1e4, 1e-5)) == []   # f dt = 0.1
    (w,) = head_mode_warnings(case(1e4))
    assert w["code"] == "head_mode_unresolved" and "0 (10000 Hz, 0.1 steps per period" in w["message"]
    assert "resolves a mode only up to 100 Hz" in w["message"]
    assert [x["code"] for x in run_warnings(case(1e4), {"pantographs": []})] == ["head_mode_unresolved"]


def test_oversubscribe_from_the_study_or_the_command_line(tmp_path, monkeypatch, capsys):
    from workbench.studies.pipeline import prepare

    study = {"kind": "oat", "model": {"function": "linear"}, "parameters": [{"path": "x1"}]}
    path = write_study(tmp_path, study)
    assert prepare(path, store=tmp_path / "s", progress=False).oversubscribe is False
    assert prepare(path, store=tmp_path / "s", progress=False, oversubscribe=True).oversubscribe is True
    path = write_study(tmp_path, {**study, "execution": {"jobs": 4, "oversubscribe": True}}, "over")
    assert prepare(path, store=tmp_path / "s", progress=False).oversubscribe is True
    seen = {}

    def stop(ctx, results):        # the context the command line prepared; nothing is run
        seen["ctx"] = ctx
        raise SystemExit

    monkeypatch.setattr("workbench.studies.pipeline.run_study", stop)
    with pytest.raises(SystemExit):
        cli.main(["run", str(write_study(tmp_path, study, "flag")), "--jobs", "4", "--oversubscribe",
                  "--store", str(tmp_path / "s"), "--results", str(tmp_path / "r"), "--no-report"])
    assert seen["ctx"].oversubscribe is True and seen["ctx"].jobs == 4
