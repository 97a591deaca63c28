"""``python -m bench.single_runs fe|modal N``: CPU seconds of single runs (median of N) of EN 50318:2002
at 300 km/h in one process, after a warm-up run; FE with its set-up rebuilt each time, modal on the
prepared run in memory; and σ, to compare two trees bit for bit (run it from each tree's root)."""
import statistics
import sys
import time

from workbench.config import build_case

try:
    from workbench.engine.solvers import run_case
except ImportError:            # the tree before the run engine
    from workbench.dispatch import run_case
from solvers import fe

kind, n = sys.argv[1], int(sys.argv[2])
case = build_case("en50318-2002", "en50318-2002", 300.0, overrides={"solver.kind": kind})
run_case(case)
ts = []
for _ in range(n):
    fe.prepare.cache_clear()
    t = time.process_time()
    r = run_case(case)
    ts.append(time.process_time() - t)
print(f"{kind} median {statistics.median(ts):.4f} s  min {min(ts):.4f}  std {r['pantographs'][0]['std']!r}")
