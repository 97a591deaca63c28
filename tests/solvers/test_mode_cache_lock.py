"""The mode cache computes a missing entry once when several processes need it at once."""
import threading
import time

import pytest

from cases import SMALL
from solvers.modal import basis as modal_basis, structure as modal_structure


@pytest.mark.skipif(modal_basis.fcntl is None, reason="no fcntl: the cache is not locked here")
def test_concurrent_load_or_compute_computes_the_basis_once(tmp_path, monkeypatch):
    s = modal_structure.overhead(SMALL, 1.0)
    real, calls = modal_basis.compute, []

    def slow_compute(*args, **kw):   # a long modal analysis: the others arrive while it runs
        calls.append(threading.get_ident())
        time.sleep(0.5)
        return real(*args, **kw)

    monkeypatch.setattr(modal_basis, "compute", slow_compute)
    out = [None] * 3
    # threads open the lock file each with its own descriptor: flock excludes them as it does processes
    threads = [threading.Thread(target=lambda i=i: out.__setitem__(i, modal_basis.load_or_compute(s, None, 50.0, tmp_path)))
               for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(calls) == 1                                   # one analysis ...
    assert sorted(b.from_cache for b in out) == [False, True, True]   # ... the others waited and loaded it
    assert len(list(tmp_path.glob("*.npz"))) == 1 and not list(tmp_path.glob("*.tmp"))


def test_without_fcntl_both_compute_and_nothing_breaks(tmp_path, monkeypatch):
    monkeypatch.setattr(modal_basis, "fcntl", None)
    s = modal_structure.overhead(SMALL, 1.0)
    a = modal_basis.load_or_compute(s, None, 50.0, tmp_path)
    b = modal_basis.load_or_compute(s, None, 50.0, tmp_path)
    assert not a.from_cache and b.from_cache
