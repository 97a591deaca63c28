"""Run jobs through the store: in this process, local processes (joblib) or Dask.

``execute(jobs, runner, store, ...)`` looks every job (``workbench.engine.job.Job``, built once
on the client) up in the store by its key, runs only the missing ones (each distinct job once) and stores each result as it finishes, so
a killed study loses only the runs in flight.  The order of the returned outcomes is the
order of ``jobs`` whatever the backend, so local, joblib and Dask runs give the same answers.

Where results are written.  In this process and in joblib workers (local processes, one
filesystem) the worker writes each record to the store itself the moment the run (or the
batch it belongs to) finishes, and also returns it.  Dask workers may not share the
client's filesystem, so they only return results; the client stores each chunk as it
arrives.

Claims.  Before computing a run this process claims its key in the store
(``RunStore.claim``); a run claimed by another live process (a second study on the same store)
is not computed here: its record is awaited (polled) and served from the store.  A claim of
a dead process (or one not refreshed for ``claim_timeout_s``) is taken over.  Claims
are refreshed by a heartbeat thread and released when the run is stored or given up.

Outputs registered later.  A runner may have ``complete(job, stored result, store) -> result |
None``: a stored record that lacks an output registered since it was written is completed there
(``SimulationRunner``: computed from the stored histories, ``workbench.outputs.complete_stored``),
or None, when the study needs that output and it cannot be computed: then the run is computed
again and stored with it (the same key: outputs are not in the key).

Failed runs.  A run whose runner raises an ``Exception``, or whose result has a non-finite
number in a pantograph statistic (a function model's outputs included), or whose worker
process died (joblib ``TerminatedWorkerError``, Dask ``KilledWorker``) is *failed*: stored as
``{"status": "failed", "error": reason}``, returned as ``Outcome(error=reason, result=
{"pantographs": []})``, never served as a hit, and computed again by the next study.  A
batched call that raises falls back to running its cases one by one, so only the bad case
fails.

Resources.  ``jobs`` > 1 starts ``pool_workers(jobs, tasks)`` = min(jobs, cores, tasks) worker
processes (min(jobs, tasks) with ``oversubscribe``; one line on stderr says when the cores
limit them); one worker is this process.  Each pool worker ends when its parent dies
(``_watch_parent``).  On Dask, the client waits on results in 1 s slices and checks the cluster
in between (``_Cluster``): no worker for ``LOST_WORKERS_GRACE_S`` or a lost scheduler is a
one-line ConfigError, distributed's own log kept quiet; what arrived is stored.

A *runner* is a picklable object with ``version`` (goes into the key: a job's ``version``),
``run(job, histories) -> result`` and, optionally, ``batched = True`` with ``iter_batch(jobs,
histories, threads)`` yielding ``(index, result)`` as each finishes, ``group(job) -> hashable``
and ``batch_size`` (jobs of one group, e.g. one catenary, are solved together, ``batch_size``
at a time) -- this is where a batched simulator plugs in.  Cheap runners set ``chunk_size`` so
that many jobs travel to a worker in one task (each is still stored as it finishes, except on
Dask).  The runner gets the job as the client built it: it neither validates nor serialises it.
"""
from __future__ import annotations

import itertools
import logging
import math
import numbers
import os
import re
import sys
import threading
import time
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from typing import Any, Iterable, Iterator

from ..config import ConfigError
from ..progress import Progress
from .job import Job
from .store import RunStore

POLL_S = 0.25                # how often a run claimed by another study is looked for
DASK_CONNECT_TIMEOUT_S = 10  # an unreachable scheduler is reported after this long
LOST_WORKERS_GRACE_S = 30.0  # a Dask cluster with no worker for this long, runs pending: error
PARENT_POLL_S = 0.5          # how often a pool worker checks that the process that started it lives


@dataclass
class Outcome:
    key: str
    result: dict          # statistics (no histories); {"pantographs": []} for a failed run
    from_store: bool
    error: str | None = None   # why the run failed (None: a valid result)


# ---------------------------------------------------------------------------- failures
def one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    text = f"{type(exc).__name__}: {text}" if text else type(exc).__name__
    return text if len(text) <= 300 else text[:297] + "..."


def invalid(result: Any) -> str | None:
    """Why a runner's result is not a valid one (None: it is)."""
    try:
        for i, stats in enumerate(result["pantographs"]):
            for name, v in stats.items():
                if isinstance(v, numbers.Real) and not isinstance(v, bool) and not math.isfinite(v):
                    return f"non-finite output: pantographs[{i}].{name} is {'not a number' if v != v else 'infinite'}"
    except (TypeError, KeyError, AttributeError):
        return "result is not {'pantographs': [{output: value, ...}, ...], ...}"
    return None


def _strip(result: dict) -> dict:
    return {n: v for n, v in result.items() if n != "histories"}


# ---------------------------------------------------------------------------- worker side
def _finish(store: RunStore | None, key: str, job: Job, result, error: str | None):
    """(key, result | None, error | None, stored): written to ``store`` when one is given."""
    if error is None:
        error = invalid(result)
    stored = False
    if store is not None:
        try:
            if error is None:
                try:
                    store.put(key, job.data, job.version, result)
                except (TypeError, ValueError) as exc:     # not JSON-able, histories not arrays
                    error = f"result cannot be stored: {one_line(exc)}"
            if error is not None:
                store.put_failed(key, job.data, job.version, error)
            stored = True
        except OSError:
            pass     # the client stores it
    if error is not None:
        return key, None, error, stored
    return key, (_strip(result) if stored else result), None, stored


def _run_items(runner, items, histories, threads, store, marks=False) -> Iterator[tuple]:
    """``marks``: note in the store (``running/<first key>``) which run this chunk is at:
    ``batch`` (all of them), ``at <key>``, ``done``; a process pool's workers may die."""
    chunk_id = items[0][0]
    mark = (lambda text: store.mark(chunk_id, text)) if marks and store is not None else (lambda text: None)
    if len(items) > 1 and getattr(runner, "batched", False):
        mark("batch")
        done: set[int] = set()
        try:
            for i, r in runner.iter_batch([c for _, c in items], histories, threads):
                if i in done or not 0 <= i < len(items):
                    raise RuntimeError(f"batch result for case {i} twice or out of range")
                done.add(i)
                yield _finish(store, items[i][0], items[i][1], r, None)
        except Exception:
            pass                  # find the bad case(s): the rest one by one below
        items = [kc for i, kc in enumerate(items) if i not in done]
    for k, c in items:
        mark(f"at {k}")
        try:
            r, err = runner.run(c, histories), None
        except Exception as exc:
            r, err = None, one_line(exc)
        yield _finish(store, k, c, r, err)
    mark("done")


def _work(runner, items: list[tuple[str, Job]], histories: bool, threads: int | None = None,
          store: RunStore | None = None, marks: bool = False) -> list[tuple]:
    """Run one chunk; ``threads``: how many threads a batched runner may use (1 in a worker of
    a process pool, whose siblings already fill the cores; None: its own choice); ``store``:
    write each record as it finishes (None: the client does); ``marks``: note progress (a
    process pool, whose workers may die)."""
    return list(_run_items(runner, items, histories, threads, store, marks))


_watched_parent: int | None = None


def _watch_parent() -> None:
    """In a pool worker: end this process when the process that started it dies (kill -9 or
    SIGTERM of a study leaves its loky workers orphaned, re-parented to init, computing on).
    A daemon thread polls ``os.getppid()`` every ``PARENT_POLL_S``; it needs the GIL, so a worker
    inside a kernel that holds it ends when that call returns."""
    global _watched_parent
    if _watched_parent is not None:
        return
    _watched_parent = os.getppid()

    def watch(parent=_watched_parent):
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="workbench-parent-watch", daemon=True).start()


def _pool_work(*args):
    """``_work`` in a process-pool worker, which ends with its parent."""
    _watch_parent()
    return _work(*args)


def _work_indexed(i, *args):
    return i, _pool_work(*args)


def cores() -> int:
    """The CPUs this process may use (affinity and cgroup quota respected: loky's count)."""
    from joblib import cpu_count

    return max(1, int(cpu_count()))


_said: set[str] = set()


def pool_workers(jobs: int, chunks: int, oversubscribe: bool = False) -> int:
    """Worker processes for ``chunks`` tasks asked to run on ``jobs``: min(jobs, cores, chunks),
    or min(jobs, chunks) with ``oversubscribe``; one line on stderr (once per process) when
    the cores are what limits them (or, oversubscribed, are exceeded)."""
    n, c = max(1, min(jobs, chunks)), cores()
    if n > c:
        if oversubscribe:
            note = f"--jobs {jobs} --oversubscribe: up to {jobs} worker processes on {c} cores"
        else:
            note = (f"--jobs {jobs}: at most {c} worker processes, one per core (--oversubscribe, or "
                    "execution.oversubscribe: true, to start more)")
            n = min(n, c)
        if note not in _said:
            _said.add(note)
            print(note, file=sys.stderr)
    return n


# ---------------------------------------------------------------------------- backends
def _chunks(todo: dict[str, Job], runner, size: int) -> list[list[tuple[str, Job]]]:
    groups: dict[Any, list[tuple[str, Job]]] = {}
    for k, c in todo.items():
        g = runner.group(c) if hasattr(runner, "group") else None
        groups.setdefault(g, []).append((k, c))
    out = []
    for items in groups.values():
        out += [items[i:i + size] for i in range(0, len(items), size)]
    return out


def _chunk_size(runner, n: int, workers: int) -> int:
    if getattr(runner, "batched", False):
        return max(1, int(getattr(runner, "batch_size", 1)))
    cheap = max(1, int(getattr(runner, "chunk_size", 1)))
    return max(1, min(cheap, math.ceil(n / (4 * workers))))


def _local(chunks, runner, histories, store) -> Iterator:
    for chunk in chunks:
        yield from _run_items(runner, chunk, histories, None, store)


def _joblib(chunks, runner, histories, jobs, store) -> Iterator:
    """Chunks on a loky process pool, dispatched lazily (so each is claimed just before it
    goes out).  If a worker process dies, loky breaks the whole pool: of the chunks in flight,
    the run each worker was at (its chunk's mark; every case of a batch) is a suspect and runs
    again alone in a fresh process, failing if that one dies too; the runs a chunk finished
    are read from the store; the runs not yet started go to a fresh pool with the chunks not
    yet dispatched."""
    from joblib import Parallel, delayed
    from joblib.externals.loky.process_executor import TerminatedWorkerError

    source = iter(chunks)
    again: list = []
    while True:
        inflight: dict[int, list] = {}

        def feed(first=again):
            for i, ch in enumerate(itertools.chain(first, source)):
                store.drop_mark(ch[0][0])          # none left over from an earlier study
                inflight[i] = ch
                yield delayed(_work_indexed)(i, runner, ch, histories, 1, store, True)

        try:
            for i, out in Parallel(n_jobs=jobs, return_as="generator_unordered")(feed()):
                store.drop_mark(inflight.pop(i)[0][0])
                yield from out
            return
        except TerminatedWorkerError as exc:
            reason = f"worker process died ({one_line(exc)[:160]})"
        fresh, suspects = [], []
        for ch in inflight.values():
            mark = store.read_mark(ch[0][0]) or ""
            store.drop_mark(ch[0][0])
            at = [k for k, _ in ch].index(mark[3:]) if mark.startswith("at ") and mark[3:] in dict(ch) else None
            for j, (k, c) in enumerate(ch):
                finished = mark == "done" or (at is not None and j < at)
                if mark == "batch":      # a streaming batch may have stored some of its cases
                    finished = store.get_valid(k) is not None and (not histories or store.has_histories(k))
                rec = store.get(k) if finished else None
                if rec is not None:
                    ok = rec.get("status", "ok") == "ok"
                    yield k, rec["result"] if ok else None, None if ok else rec.get("error", "failed"), True
                elif mark == "batch" or (at is not None and j == at) or finished:   # was at it
                    suspects.append((k, c))
                else:
                    fresh.append((k, c))
        if not suspects and fresh:   # nothing had started: the pool cannot run anything
            for k, _ in fresh:
                yield k, None, reason, False
            fresh = []
        for k, c in suspects:
            try:
                par = Parallel(n_jobs=2, return_as="list")   # 2: a separate process, never in-process
                yield from par([delayed(_pool_work)(runner, [(k, c)], histories, 1, store)])[0]
            except TerminatedWorkerError:
                yield k, None, reason, False
        again = _chunks(dict(fresh), runner, max(len(ch) for ch in inflight.values())) if fresh else []


_NETWORK = {"tcp", "tls", "ws", "wss", "ucx"}


def check_scheduler(address: str) -> str:
    """A Dask scheduler address as distributed accepts it: ``tcp://HOST:PORT`` (also
    ``tls://``, ``ws://``, ``wss://``, ``ucx://``; a bare ``HOST:PORT`` means tcp) or
    ``inproc://...``; anything else is a ConfigError naming the option."""
    expected = ("--scheduler / execution.scheduler: {!r} is not a scheduler address; expected "
                "tcp://HOST:PORT (or tls://HOST:PORT, inproc://...)")
    a = str(address).strip()
    scheme, sep, loc = a.partition("://")
    if not sep:
        scheme, loc = "tcp", a
    scheme = scheme.lower()
    if scheme == "inproc":
        if loc:
            return a
        raise ConfigError(expected.format(address))
    if scheme not in _NETWORK:
        raise ConfigError(expected.format(address))
    m = re.fullmatch(r"(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):(\d{1,5})", loc)
    if not m or not 0 < int(m.group(2)) < 65536:
        raise ConfigError(expected.format(address))
    return a


@contextmanager
def _quiet_distributed():
    """distributed's own log lines (and the tracebacks it logs when the scheduler goes away)
    stay out of the study's output: its faults reach the user as one ConfigError line."""
    names = [n for n in list(logging.root.manager.loggerDict) if n.split(".")[0] in ("distributed", "tornado")]
    loggers = [logging.getLogger(n) for n in names + ["distributed", "tornado", "asyncio"]]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


class _Cluster:
    """The client's view of the cluster while runs are pending: ``check()`` (at most once a
    second) raises a ConfigError once it has had no worker for ``LOST_WORKERS_GRACE_S`` or the
    scheduler is gone."""

    def __init__(self, client, address: str):
        self.client, self.address = client, address
        self.lost_since, self.checked = None, 0.0

    def lost_scheduler(self, exc: BaseException | None = None) -> ConfigError:
        why = f" ({one_line(exc)[:160]})" if exc is not None else ""
        return ConfigError(f"--scheduler {self.address}: lost the connection to the Dask scheduler{why}; the "
                           "finished runs are stored: rerun (with a scheduler, or locally) to resume")

    def check(self, pending: int) -> None:
        now = time.monotonic()
        if now - self.checked < 1.0:
            return
        self.checked = now
        if self.client.status != "running":
            raise self.lost_scheduler()
        try:
            workers = self.client.scheduler_info(n_workers=-1).get("workers")
        except Exception as exc:              # OSError, CommClosedError, a cancelled call
            raise self.lost_scheduler(exc) from None
        if workers:
            self.lost_since = None
        elif self.lost_since is None:
            self.lost_since = now
        elif now - self.lost_since > LOST_WORKERS_GRACE_S:
            raise ConfigError(f"--scheduler {self.address}: the Dask cluster has had no workers for "
                              f"{LOST_WORKERS_GRACE_S:.0f} s with {pending} tasks pending; start workers "
                              "(dask worker ...) or run locally, then rerun (finished runs are stored)")

    def result(self, fut, pending: int):
        """``fut.result()``, never waiting on it blindly: a finished task whose worker died before
        its result was fetched is recomputed by the scheduler, which needs a worker."""
        from concurrent.futures import CancelledError
        from dask.distributed import TimeoutError as DaskTimeout

        while True:
            try:
                return fut.result(timeout=1.0)
            except (TimeoutError, DaskTimeout):
                self.check(pending)
            except CancelledError:             # distributed's FutureCancelledError: scheduler lost
                raise self.lost_scheduler() from None


def _dask(chunks, runner, histories, address) -> Iterator:
    if not chunks:
        return
    from dask.distributed import Client, KilledWorker, as_completed

    with _quiet_distributed():
        try:
            client = Client(address, timeout=f"{DASK_CONNECT_TIMEOUT_S}s", set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise ConfigError(f"--scheduler / execution.scheduler {address}: cannot connect within "
                              f"{DASK_CONNECT_TIMEOUT_S} s ({one_line(exc)[:200]})") from None
        except Exception as exc:     # something answered, but not a Dask scheduler (or another version)
            raise ConfigError(f"--scheduler / execution.scheduler {address}: no Dask scheduler there "
                              f"({one_line(exc)[:200]})") from None
        cluster = _Cluster(client, address)
        try:
            futures = {client.submit(_work, runner, chunk, histories, 1, pure=False): chunk for chunk in chunks}
            ac = as_completed(list(futures), loop=client.loop)
            while not ac.is_empty():
                batch = ac.next_batch(block=False) if ac.has_ready() else []
                if not batch:
                    time.sleep(0.05)
                    cluster.check(len(futures))
                    continue
                for fut in batch:
                    try:
                        out = cluster.result(fut, len(futures))
                    except KilledWorker as exc:
                        out = [(k, None, f"worker process died ({one_line(exc)[:200]})", False)
                               for k, _ in futures[fut]]
                    futures.pop(fut)
                    fut.release()          # fetched: not recomputed if its worker dies later
                    yield from out
        finally:
            try:
                client.close(timeout=5)
            except Exception:
                pass                       # the scheduler is already gone


# ---------------------------------------------------------------------------- claims
class _Claims:
    """The keys this call holds, refreshed by a heartbeat thread, all released on exit."""

    def __init__(self, store: RunStore):
        self.store, self.keys, self._stop = store, set(), threading.Event()
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._beat, daemon=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        for k in list(self.keys):
            self.store.release(k)
        self.keys.clear()

    def _beat(self):
        while not self._stop.wait(self.store.heartbeat_s):
            with self._lock:
                keys = list(self.keys)
            self.store.refresh_claims(keys)

    def take(self, key: str) -> bool:
        if self.store.claim(key):
            with self._lock:
                self.keys.add(key)
            return True
        return False

    def release(self, key: str) -> None:
        with self._lock:
            self.keys.discard(key)
        self.store.release(key)


# ---------------------------------------------------------------------------- execute
def execute(runs: Iterable[Job], runner, store: RunStore, *, jobs: int = 1, scheduler: str | None = None,
            histories: bool = False, progress: bool | Progress = True, desc: str = "runs",
            oversubscribe: bool = False) -> list[Outcome]:
    """Outcomes of the jobs ``runs`` (or plain case dicts) in their order; ``progress``: a bar of this call's runs (True), none
    (False), or the study's ``Progress`` that this call advances.  ``jobs`` > 1: a process pool of
    ``pool_workers(jobs, tasks, oversubscribe)`` workers (at most one per core unless
    ``oversubscribe``; one worker: this process)."""
    if scheduler:
        check_scheduler(scheduler)
    # a plain case dict (a test function's, a runner of one's own) is its own job's case
    cases = [j if isinstance(j, Job) else Job.of(j, runner.version) for j in runs]
    keys = [j.key for j in cases]
    results: dict[str, dict] = {}
    errors: dict[str, str] = {}
    hits: set[str] = set()
    lock = threading.Lock()   # joblib may pull chunks (and so claim) from its dispatch thread

    by_key = dict(zip(keys, cases))
    complete = getattr(runner, "complete", None)

    def hit(k: str) -> bool:
        rec = store.get_valid(k)
        if rec is not None and (not histories or store.has_histories(k)):
            res = rec["result"] if complete is None else complete(by_key[k], rec["result"], store)
            if res is None:        # it lacks an output the study needs: computed again
                return False
            with lock:
                results[k] = res
                hits.add(k)
            return True
        return False

    todo = {k: c for k, c in by_key.items() if not hit(k)}
    if isinstance(progress, Progress):   # the study's one bar: this batch's store hits shorten it
        progress.planned(len(todo) + len(hits), len(todo))
    if not todo:
        return _outcomes(keys, results, errors, hits)
    label = f"{desc} ({len(hits)} from store)" if hits else desc
    own = not isinstance(progress, Progress)
    bar = Progress(len(todo), label, enabled=bool(progress)) if own else progress
    if not own:
        bar.describe(label)
    with _Claims(store) as held, (bar if own else nullcontext()):
        waiting: dict[str, dict] = {}      # claimed by another live process: its record is awaited

        def claimed(chunk):
            """The chunk's runs this process may compute, claimed; right before they go out."""
            mine = []
            for k, c in chunk:
                if hit(k):                 # stored by another study meanwhile (which may have died
                    bar.update(1)          # before releasing its claim: drop that stale claim)
                    state = store.claim_state(k)
                    if state is not None and not state["live"]:
                        store.drop_stale_claim(k, state)
                elif held.take(k):
                    if hit(k):             # ... between the look-up and the claim
                        held.release(k)
                        bar.update(1)
                    else:
                        mine.append((k, c))
                else:
                    with lock:
                        waiting[k] = c
            return mine

        while todo:
            for k, res, err, stored in _stream(todo, runner, store, jobs, scheduler, histories, claimed,
                                               oversubscribe):
                if not stored:
                    if err is None:
                        try:
                            store.put(k, todo[k].data, todo[k].version, res)
                        except (TypeError, ValueError) as exc:
                            err = f"result cannot be stored: {one_line(exc)}"
                    if err is not None:
                        store.put_failed(k, todo[k].data, todo[k].version, err)
                if err is None:
                    results[k] = _strip(res)
                else:
                    errors[k] = err
                held.release(k)
                bar.update(1)
            todo = {}
            while waiting and not todo:    # poll: served when stored, ours when given up
                for k in list(waiting):
                    state = store.claim_state(k)
                    if state is not None and state["live"]:
                        continue
                    if hit(k):
                        waiting.pop(k)
                        bar.update(1)
                        if state is not None:   # stored by a process that died before releasing it
                            store.drop_stale_claim(k, state)
                    else:
                        todo[k] = waiting.pop(k)   # released without a valid record, or stale
                if waiting and not todo:
                    time.sleep(POLL_S)
    return _outcomes(keys, results, errors, hits)


def _stream(todo, runner, store, jobs, scheduler, histories, claimed, oversubscribe=False) -> Iterator[tuple]:
    workers = 1 if scheduler else min(jobs, cores()) if not oversubscribe else jobs
    if jobs > 1 or scheduler or getattr(runner, "batched", False):
        size = _chunk_size(runner, len(todo), workers)
    else:
        size = 1
    plan = _chunks(todo, runner, size)
    chunks = (ch for ch in map(claimed, plan) if ch)   # lazy: claimed as dispatched
    if scheduler:
        return _dask(list(chunks), runner, histories, scheduler)
    workers = pool_workers(jobs, len(plan), oversubscribe) if jobs > 1 else 1
    if workers > 1:
        return _joblib(chunks, runner, histories, workers, store)
    return _local(chunks, runner, histories, store)


def _outcomes(keys, results, errors, hits) -> list[Outcome]:
    seen: set[str] = set()
    out = []
    for k in keys:
        if k in errors:
            out.append(Outcome(k, {"pantographs": []}, False, errors[k]))
        else:
            out.append(Outcome(k, results[k], k in hits or k in seen))
        seen.add(k)
    return out
