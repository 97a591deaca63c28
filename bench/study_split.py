"""A small study's wall time split into the runs' kernel, their preparation, the run store and
the rest (scheduling, the kind's own work, the results files), so the next bottleneck of a
study is visible (issue 23 item 5). ``python -m bench.study_split [study.yaml]``.

The study (default ``studies/quickstart.yaml``, 30 runs on one catenary) runs in this process
(``jobs: 1``: the timers see every call) from an empty store and an empty mode cache, numba's
kernel cache warm. Timed by wrapping, outermost call only:

- preparation: ``solvers.modal.prepare``, ``solvers.fe.prepare``, ``solvers.rigid.prepare``
  (assembly, statics, the modal analysis or the mode cache, the step blocks);
  inside the runs or before them (the first run's modes, computed and announced up front);
- kernel: the runner's calls (``SimulationRunner.run``, ``iter_batch``) less
  the preparation inside them: the time loop and the result's statistics;
- store: every ``workbench.engine.store.FileStore`` method (look-ups, records, histories, claims, marks);
- scheduling and the rest: the study's wall time less the three.
"""
from __future__ import annotations

import functools
import json
import os
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


class Timers:
    def __init__(self):
        self.s = {"preparation": 0.0, "runner": 0.0, "store": 0.0, "preparation_in_runs": 0.0}
        self.depth = {k: 0 for k in self.s}
        self.undo = []

    def _timed(self, what, f):
        @functools.wraps(f)
        def wrapper(*a, **kw):
            self.depth[what] += 1
            t = time.perf_counter()
            try:
                return f(*a, **kw)
            finally:
                self.depth[what] -= 1
                if self.depth[what] == 0:
                    self.s[what] += time.perf_counter() - t
                    if what == "preparation" and self.depth["runner"]:
                        self.s["preparation_in_runs"] += time.perf_counter() - t
        return wrapper

    def _timed_gen(self, what, f):
        @functools.wraps(f)
        def wrapper(*a, **kw):
            it = f(*a, **kw)
            while True:
                self.depth[what] += 1
                t = time.perf_counter()
                try:
                    item = next(it)
                except StopIteration:
                    return
                finally:
                    self.depth[what] -= 1
                    if self.depth[what] == 0:
                        self.s[what] += time.perf_counter() - t
                yield item
        return wrapper

    def patch(self, owner, name, what, gen=False):
        f = owner.__dict__[name] if isinstance(owner, type) else getattr(owner, name)
        if isinstance(f, staticmethod):
            return
        self.undo.append((owner, name, f))
        setattr(owner, name, (self._timed_gen if gen else self._timed)(what, f))

    def restore(self):
        for owner, name, f in reversed(self.undo):
            setattr(owner, name, f)


@contextmanager
def timed():
    from solvers import fe, modal, rigid
    from workbench.engine.store import FileStore
    from workbench.studies.model import SimulationRunner

    t = Timers()
    for mod in (modal, fe, rigid):
        t.patch(mod, "prepare", "preparation")
    t.patch(SimulationRunner, "run", "runner")
    t.patch(SimulationRunner, "iter_batch", "runner", gen=True)
    for name, f in list(vars(FileStore).items()):
        if callable(f) and not name.startswith("__"):
            t.patch(FileStore, name, "store")
    try:
        yield t
    finally:
        t.restore()


def split(study: str | Path) -> dict:
    """The split of one cold (empty store and mode cache) in-process run of ``study``."""
    from workbench.engine import solvers
    from workbench.studies.pipeline import prepare, run_study

    with tempfile.TemporaryDirectory() as tmp:
        old = os.environ.get("WORKBENCH_MODE_CACHE")
        os.environ["WORKBENCH_MODE_CACHE"] = str(Path(tmp) / "modes")
        try:
            for root in {s.kernels() for s in solvers.SOLVERS.values()}:
                root()                     # kernels loaded before the clock starts
            with timed() as t:
                t0 = time.perf_counter()
                ctx = prepare(study, jobs=1, store=Path(tmp) / "store", progress=False)
                summary = run_study(ctx, Path(tmp) / "results")
                wall = time.perf_counter() - t0
        finally:
            if old is None:
                os.environ.pop("WORKBENCH_MODE_CACHE", None)
            else:
                os.environ["WORKBENCH_MODE_CACHE"] = old
    s = t.s
    outside = s["preparation"] - s["preparation_in_runs"]   # e.g. the modes computed before the runs
    parts = {"kernel_s": s["runner"] - s["preparation_in_runs"], "preparation_s": s["preparation"],
             "store_s": s["store"], "scheduling_and_rest_s": wall - s["runner"] - s["store"] - outside}
    return {"name": f"study split {Path(study).name} ({summary['provenance']['computed']} runs computed, "
                    f"jobs 1, empty store and mode cache)", "wall_s": wall, **parts,
            **{k.replace("_s", "_share"): v / wall for k, v in parts.items()}}


def run() -> list[dict]:
    return [split(ROOT / "studies" / "quickstart.yaml")]


if __name__ == "__main__":
    rows = [split(a) for a in sys.argv[1:]] or run()
    print(json.dumps(rows, indent=1))
