"""Run cases through the store: in this process, local processes (joblib) or Dask.

``execute(cases, runner, store, ...)`` looks every case up in the store by its key,
runs only the missing ones (each distinct case once) and stores each result the moment
it arrives, so a killed study loses nothing that finished.  The order of the returned
outcomes is the order of ``cases`` whatever the backend, so local, joblib and Dask runs
give the same answers.

A *runner* is a picklable object with ``version`` (goes into the key), ``run(case,
histories) -> result`` and, optionally, ``batched = True`` with ``run_batch(cases,
histories, threads) -> [result]``, ``group(case) -> hashable`` and ``batch_size`` (cases of one
group, e.g. one catenary, are solved together, ``batch_size`` at a time) -- this is where
a batched simulator plugs in.  Cheap runners set
``chunk_size`` so that many cases travel to a worker in one task.
"""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Any, Iterable, Iterator

from .model import ConfigError
from .store import Store, run_key


@dataclass
class Outcome:
    key: str
    result: dict          # statistics (no histories)
    from_store: bool


def _work(runner, items: list[tuple[str, dict]], histories: bool, threads: int | None = None) -> list[tuple[str, dict]]:
    """Run one chunk; ``threads``: how many threads a batched runner may use (1 in a worker of
    a process pool, whose siblings already fill the cores; None: its own choice)."""
    cases = [c for _, c in items]
    if len(cases) > 1 and getattr(runner, "batched", False):
        results = runner.run_batch(cases, histories, threads)
    else:
        results = [runner.run(c, histories) for c in cases]
    return [(k, r) for (k, _), r in zip(items, results)]


def _chunks(todo: dict[str, dict], runner, size: int) -> list[list[tuple[str, dict]]]:
    groups: dict[Any, list[tuple[str, dict]]] = {}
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


def _local(chunks, runner, histories) -> Iterator:
    for chunk in chunks:
        yield _work(runner, chunk, histories)


def _joblib(chunks, runner, histories, jobs) -> Iterator:
    from joblib import Parallel, delayed

    par = Parallel(n_jobs=jobs, return_as="generator_unordered")
    yield from par(delayed(_work)(runner, chunk, histories, 1) for chunk in chunks)


def _dask(chunks, runner, histories, address) -> Iterator:
    from dask.distributed import Client, as_completed

    try:
        client = Client(address, timeout="20s", set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ConfigError(f"scheduler {address}: cannot connect ({exc})") from None
    try:
        futures = [client.submit(_work, runner, chunk, histories, 1, pure=False) for chunk in chunks]
        for fut in as_completed(futures, loop=client.loop):
            yield fut.result()
    finally:
        client.close()


def execute(cases: Iterable[dict], runner, store: Store, *, jobs: int = 1, scheduler: str | None = None,
            histories: bool = False, progress: bool = True, desc: str = "runs") -> list[Outcome]:
    cases = list(cases)
    keys = [run_key(c, runner.version) for c in cases]
    results: dict[str, dict] = {}
    hits: set[str] = set()
    todo: dict[str, dict] = {}
    for k, c in zip(keys, cases):
        if k in results or k in todo:
            continue
        rec = store.get(k)
        if rec is not None and (not histories or store.has_histories(k)):
            results[k] = rec["result"]
            hits.add(k)
        else:
            todo[k] = c
    if todo:
        from tqdm import tqdm

        workers = 1 if scheduler else jobs
        if jobs > 1 or scheduler or getattr(runner, "batched", False):
            size = _chunk_size(runner, len(todo), workers)
        else:
            size = 1  # in this process: store every run as it finishes
        chunks = _chunks(todo, runner, size)
        if scheduler:
            stream = _dask(chunks, runner, histories, scheduler)
        elif jobs > 1:
            stream = _joblib(chunks, runner, histories, jobs)
        else:
            stream = _local(chunks, runner, histories)
        label = f"{desc} ({len(hits)} from store)" if hits else desc
        with tqdm(total=len(todo), desc=label, unit="run", disable=not progress, file=sys.stderr) as bar:
            for done in stream:
                for k, res in done:
                    store.put(k, todo[k], runner.version, res)
                    results[k] = {n: v for n, v in res.items() if n != "histories"}
                bar.update(len(done))
    seen: set[str] = set()
    out = []
    for k in keys:
        out.append(Outcome(k, results[k], k in hits or k in seen))
        seen.add(k)
    return out
