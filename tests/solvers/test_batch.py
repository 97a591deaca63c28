"""Batched runs share one modal basis and give the one-at-a-time results."""
import dataclasses

import numpy as np
import pytest

from solvers.modal import batch
from solvers import modal
from solvers.params import ContactParams, ModalParams, RunParams, StitchSimplificationParams

from cases import PANTO2, SMALL, STITCHED


def test_batch_equals_one_at_a_time():
    m = ModalParams(cutoff_hz=80.0)
    prep = modal.prepare(SMALL, m, 1.0, 2e-3, cache_dir=None)
    jobs = [batch.Job((dataclasses.replace(PANTO2, masses=(mh, 15.0)),), ContactParams(),
                      RunParams(speed=v / 3.6, time_step=2e-3, element_length=1.0, window=(30.0, 60.0)))
            for mh, v in [(6.0, 250.0), (7.2, 300.0), (9.0, 200.0), (7.2, 250.0)]]
    many = batch.run_batch(prep, jobs, workers=2)
    for job, res in zip(jobs, many):
        one = modal.simulate(SMALL, list(job.pantographs), job.contact, job.run, m, cache_dir=None)
        np.testing.assert_array_equal(res.force, one.force)    # same kernel, same inputs: bitwise
        assert res.stats == one.stats
    assert many[0].stats[0]["std"] != many[1].stats[0]["std"]


@pytest.mark.parametrize("stitch, pantographs", [(None, 1), (StitchSimplificationParams(13.0, 7e5), 2)])
def test_variants_stepped_together_equal_their_runs_alone(stitch, pantographs):
    """Six variants in one kernel call (one full 4 x 4 screen block, two left over; with the
    stitch simplification's discrete dampers and two pantographs in the second case) give
    each variant's own run bit for bit: the screen only decides, exactly, and everything else
    is the variant's own arithmetic in the same order."""
    cat = STITCHED if stitch else SMALL
    m = ModalParams(cutoff_hz=80.0, stitch=stitch)
    run = RunParams(speed=280 / 3.6, time_step=2e-3, element_length=1.0, window=(30.0, 60.0),
                    n_pantographs=pantographs, spacing=40.0)
    prep = modal.prepare(cat, m, 1.0, 2e-3, cache_dir=None)
    variants = [[dataclasses.replace(PANTO2, masses=(mh, 15.0), lift_force=f)] for mh, f in
                [(6.0, 120.0), (7.2, 110.0), (9.0, 140.0), (8.0, 100.0), (6.5, 130.0), (7.0, 125.0)]]
    together = modal.run_variants(prep, variants, ContactParams(), run)
    assert {r.info["batch_size"] for r in together} == {6}
    for v, res in zip(variants, together):
        alone = modal.run_prepared(prep, v, ContactParams(), run)
        np.testing.assert_array_equal(res.force, alone.force)
        np.testing.assert_array_equal(res.support_uplift, alone.support_uplift)
        assert res.stats == alone.stats
    assert len({r.stats[0]["std"] for r in together}) == len(variants)


def test_groups_share_contact_and_run_settings():
    r1 = RunParams(speed=250 / 3.6, time_step=2e-3, element_length=1.0, window=(30.0, 60.0))
    r2 = dataclasses.replace(r1, speed=300 / 3.6)
    jobs = [batch.Job((PANTO2,), ContactParams(), r) for r in (r1, r2, r1, r1, r2, r1, r1)]
    parts = batch.groups(jobs, size=4)
    assert parts == [[0, 2, 3, 5], [6], [1, 4]]
