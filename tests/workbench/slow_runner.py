"""A slow test runner, and a script that runs it through ``execute`` on a given store: the
claims tests run two of these processes on one store and kill one with SIGKILL.

    python tests/workbench/slow_runner.py STORE LOG N SLEEP_S
"""
from __future__ import annotations

import json
import os
import sys
import time


class SlowRunner:
    """y = 2 i after ``sleep_s``; every run it starts is logged as 'pid i' to ``log``."""
    version, chunk_size = "slow:1", 1

    def __init__(self, log: str, sleep_s: float):
        self.log, self.sleep_s = log, sleep_s

    def run(self, job, histories):
        case = job.case
        with open(self.log, "a") as fh:
            fh.write(f"{os.getpid()} {case['i']}\n")
        time.sleep(self.sleep_s)
        return {"pantographs": [{"y": case["i"] * 2.0}], "wall_s": self.sleep_s}


def cases(n: int) -> list[dict]:
    return [{"i": i} for i in range(n)]


def started(log) -> list[tuple[int, int]]:
    """(pid, i) of every run started, in order."""
    with open(log) as fh:
        return [tuple(map(int, line.split())) for line in fh if line.strip()]


if __name__ == "__main__":
    from workbench.engine.execute import execute
    from workbench.engine.store import FileStore

    root, log, n, sleep_s = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
    out = execute(cases(n), SlowRunner(log, sleep_s), FileStore(root), progress=False)
    assert [o.result["pantographs"][0]["y"] for o in out] == [2.0 * i for i in range(n)]
    print(json.dumps({"computed": sum(not o.from_store for o in out), "served": sum(o.from_store for o in out)}))
