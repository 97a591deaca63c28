"""The prepared modal run on disk (``solvers.modal.cache``): a hit gives the run it would have
computed, bit for bit, without assembling the catenary; a change of any input is a new entry."""
import dataclasses

import numpy as np

from cases import PANTO2, SMALL
from solvers import modal
from solvers.modal import cache as modal_cache, structure as modal_structure
from solvers.params import ContactParams, ModalParams, RunParams

RUN = RunParams(speed=250 / 3.6, time_step=2e-3, element_length=1.0, window=(30.0, 60.0))
MODAL = ModalParams(cutoff_hz=50.0)


def _run(cache_dir):
    modal.prepare.cache_clear()
    return modal.simulate(SMALL, [PANTO2], ContactParams(), RUN, MODAL, cache_dir=cache_dir)


def test_a_hit_reproduces_the_run_without_assembling(tmp_path, monkeypatch):
    fresh = _run(None)
    stored = _run(str(tmp_path))          # computes, stores the entry
    assert len(list((tmp_path / "prepared").iterdir())) == 1
    calls = []
    monkeypatch.setattr(modal, "overhead", lambda *a: calls.append(a) or modal_structure.overhead(*a))
    hit = _run(str(tmp_path))
    assert calls == []                    # served from the entry: no assembly, no statics
    assert hit.info["modes_from_cache"] and not fresh.info["modes_from_cache"]
    for r in (stored, hit):               # same numbers, bit for bit (the same arrays, mapped)
        np.testing.assert_array_equal(r.force, fresh.force)
        np.testing.assert_array_equal(r.support_uplift, fresh.support_uplift)
        assert r.stats == fresh.stats
    assert isinstance(modal.prepare(SMALL, MODAL, 1.0, 2e-3, cache_dir=str(tmp_path)).basis.phi_cw, np.memmap)


def test_a_miss_keeps_the_stored_entry_mapped(tmp_path):
    """Issue 23 item 4: after a miss the prepared run a process keeps (lru_cache) is the stored
    entry memory-mapped, not the built arrays on its heap; the same numbers, bit for bit."""
    fresh = _run(None)
    modal.prepare.cache_clear()
    prep = modal.prepare(SMALL, MODAL, 1.0, 2e-3, cache_dir=str(tmp_path))
    assert isinstance(prep.basis.phi_cw, np.memmap) and not prep.basis.from_cache   # computed here
    r = modal.run_prepared(prep, [PANTO2], ContactParams(), RUN)
    np.testing.assert_array_equal(r.force, fresh.force)
    assert r.stats == fresh.stats


def test_every_input_changes_the_key():
    base = (SMALL, MODAL, 1.0, 2e-3, 0.25, 0.5)
    keys = {modal_cache.key(*base),
            modal_cache.key(dataclasses.replace(SMALL, dropper_stiffness=1.1e5), *base[1:]),
            modal_cache.key(SMALL, dataclasses.replace(MODAL, cutoff_hz=60.0), *base[2:]),
            modal_cache.key(SMALL, MODAL, 0.5, *base[3:]),
            modal_cache.key(SMALL, MODAL, 1.0, 1e-3, 0.25, 0.5)}
    assert len(keys) == 5


def test_an_unreadable_entry_is_rebuilt(tmp_path):
    _run(str(tmp_path))
    (entry,) = (tmp_path / "prepared").iterdir()
    (entry / "meta.json").write_text("{")
    np.testing.assert_array_equal(_run(str(tmp_path)).force, _run(None).force)
    assert modal_cache.load(tmp_path, entry.name) is not None          # replaced by a good one
    assert not list((tmp_path / "prepared").glob("*.tmp"))


def test_an_entry_of_another_layout_is_rebuilt(tmp_path):
    _run(str(tmp_path))
    (entry,) = (tmp_path / "prepared").iterdir()
    (entry / "Hc.npy").rename(entry / "Hx.npy")          # readable, but not what this code wrote
    meta = (entry / "meta.json").read_text().replace('"Hc"', '"Hx"')
    (entry / "meta.json").write_text(meta)
    np.testing.assert_array_equal(_run(str(tmp_path)).force, _run(None).force)
    assert "Hc" in modal_cache.load(tmp_path, entry.name)[0]                # replaced
