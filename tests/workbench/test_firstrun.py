"""A first run says what takes long before it happens, and the progress ETA leaves it out:
the kernels' compilation (numba's disk cache cold) is announced with an estimate, a study
compiles before its progress bar's clock starts, and the bar's lines count every run of a
batch that finished together."""
from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

from studies_util import write_study
from workbench import firstrun
from workbench.progress import Progress

ROOT = Path(__file__).parents[2]


class FakeClock:
    def __init__(self, t: float = 0.0):
        self.t = t

    def __call__(self) -> float:
        return self.t


def test_eta_extrapolates_the_runs_since_the_bar_started():
    clock = FakeClock(100.0)              # 100 s of warm-up before the bar: not in its clock
    bar = Progress(30, "oat", stream=io.StringIO(), every_s=3600, tty=False, clock=clock)
    clock.t += 6.0
    bar.update(3)                         # 2 s a run
    assert bar.eta_s() == 54.0            # 27 runs left x 2 s, exactly: no warm-up in it
    assert bar.line() == "oat: 3/30 runs (10 %), elapsed 0:06, ETA 0:54"
    bar.close()


def test_a_line_counts_the_whole_batch_that_finished_together():
    buf, clock = io.StringIO(), FakeClock()
    bar = Progress(32, "oat", stream=buf, every_s=3600, tty=False, clock=clock)
    clock.t = 8.0
    for _ in range(8):                    # a batch of 8 designs stepped together arrives at once
        bar.update(1)
    assert buf.getvalue() == ""           # no line for the batch's first run (ETA 31 x 8 s)
    bar.tick()                            # the timer's line, after the batch
    assert buf.getvalue().strip() == "oat: 8/32 runs (25 %), elapsed 0:08, ETA 0:24"
    bar.close()


def test_a_study_compiles_before_its_progress_clock_starts(tmp_path, monkeypatch):
    from workbench.studies import pipeline

    clock = FakeClock()
    made = []

    class Recorded(Progress):
        def __init__(self, *a, **kw):
            super().__init__(*a, **{**kw, "clock": clock, "stream": io.StringIO(), "tty": False, "every_s": 3600})
            made.append(self)

    def warm_up_study(ctx):
        clock.t += 75.0                    # the compilation of a first run
        return 75.0

    monkeypatch.setattr("workbench.progress.Progress", Recorded)
    monkeypatch.setattr("workbench.studies.warm_up.warm_up_study", warm_up_study)
    path = write_study(tmp_path, {"kind": "oat", "model": {"function": "linear"},
                                  "parameters": [{"path": "x1"}]}, "fn")
    ctx = pipeline.prepare(path, store=tmp_path / "store")
    pipeline.run_study(ctx, tmp_path / "results")
    assert made and made[0].t0 == 75.0     # the bar was made after the warm-up


def test_kernels_of_a_solver_are_found_and_inlined_ones_left_out():
    from solvers import fe, modal

    names = {d.py_func.__qualname__ for d in firstrun.kernels(fe.warm_up)}
    assert {"integrate", "ldl_factor", "settle"} <= names
    assert "entry" not in names            # inline="always": compiled into its callers, never cached alone
    modal_names = {d.py_func.__qualname__ for d in firstrun.kernels(modal.warm_up)}
    assert {"_apply", "_back_substitute"} <= modal_names   # the Lanczos kernels of a real catenary's modes


def test_cold_cache_is_announced_before_compiling(tmp_path):
    """With an empty numba cache every kernel is cold, and the line says so with an estimate
    (the warm-up is replaced here, so nothing is compiled)."""
    code = ("from solvers import fe; from workbench import firstrun\n"
            "cold = firstrun.cold_kernels(fe.warm_up); print(len(cold), len(firstrun.kernels(fe.warm_up)))\n"
            "firstrun.compile_kernels([fe.warm_up], lambda: None)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300,
                          env={**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")})
    assert proc.returncode == 0, proc.stderr
    cold, total = map(int, proc.stdout.split())
    assert cold == total > 10
    lines = proc.stderr.strip().splitlines()
    assert lines[0].startswith(f"compiling the solver kernels ({total} numba functions; first run on this machine "
                               "only, ~"), lines
    assert lines[1].startswith("compiled the solver kernels in ")


def test_after_a_warm_up_no_kernel_is_cold():
    """Every kernel the walk finds is compiled (and cached) by the solver's warm-up, so a second
    run never announces a compilation it will not do."""
    from solvers import fe, modal

    for root in (fe.warm_up, modal.warm_up):
        root()
        assert [d.py_func.__qualname__ for d in firstrun.cold_kernels(root)] == []
