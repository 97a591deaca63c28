"""Batched evaluation: many pantograph variants (and speeds) on one catenary.

Everything that depends only on the catenary, the mode selection and the time step -- the
modal basis, its residual flexibility and the Newmark step blocks (``modal.Prepared``) -- is
built once and shared, read-only, by every run. Jobs at the same speed, contact law and run
settings are stepped together, ``size`` at a time, in one thread (``modal.run_variants``:
one blocked product screens the droppers of all of them, so each loaded row of the dropper
block feeds several variants); those groups go through a thread pool (the kernel releases
the GIL, and threads share the basis where processes would copy it).
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

from .. import modal
from ..params import ContactParams, PantographParams, RunParams
from ..step.results import Result

# variants stepped together: the screen's 4 x 4 register blocks are full from 4 on, and
# beyond 8 the variants' modal states (~10 arrays of m doubles each) leave the L2 cache
# (``python -m bench.modal_studies groups``, one thread: 1.02x at 2, 1.42x at 4, 1.45x at 8,
# 1.37x at 16, 1.32x at 32); 4 rather than 8 leaves twice as many groups for the threads
GROUP_SIZE = 4


@dataclass(frozen=True)
class Job:
    pantographs: tuple[PantographParams, ...]
    contact: ContactParams
    run: RunParams


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def groups(jobs: list[Job], size: int = GROUP_SIZE) -> list[list[int]]:
    """Indices of ``jobs`` in groups of at most ``size`` that share contact law and run settings."""
    by_key: dict = {}
    for i, j in enumerate(jobs):
        by_key.setdefault((j.contact, j.run), []).append(i)
    return [idx[k:k + size] for idx in by_key.values() for k in range(0, len(idx), size)]


def run_batch(prep: modal.Prepared, jobs: list[Job], workers: int | None = None,
              size: int = GROUP_SIZE) -> list[Result]:
    """Results in the order of ``jobs``; each equals ``modal.run_prepared`` on its own."""
    parts = groups(jobs, max(1, size))
    workers = min(workers or default_workers(), len(parts))

    def one(idx: list[int]) -> list[Result]:
        j0 = jobs[idx[0]]
        return modal.run_variants(prep, [list(jobs[i].pantographs) for i in idx], j0.contact, j0.run)

    if workers <= 1:
        done = [one(p) for p in parts]
    else:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            done = list(pool.map(one, parts))
    out: list[Result | None] = [None] * len(jobs)
    for idx, results in zip(parts, done):
        for i, r in zip(idx, results):
            out[i] = r
    return out
