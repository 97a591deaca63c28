"""Seed 000's simplified stitch on the FE solver: the same structure as the modal solver's
(``solvers.fe.stitch_simplified``), the discrete dampers C'_s in its Newmark step, and the same
results as modal superposition on that structure."""
import numpy as np
import pytest

from solvers import fe, modal
from solvers.modal import structure as modal_structure
from solvers.fe import statics, stitch_simplified
from solvers.params import ContactParams, ModalParams, RunParams, StitchSimplificationParams

from cases import PANTO2, SMALL, STITCHED

ALL = dict(cutoff_hz=None, modes=100000)   # every mode of the mesh: no truncation at all


def run():
    return RunParams(speed=300 / 3.6, time_step=2e-3, element_length=1.0, window=(30.0, 90.0))


@pytest.mark.parametrize("damping", [0.0, 2000.0])
def test_fe_reproduces_modal_with_every_mode(damping):
    """With every mode kept the modal equations are the FE equations in another basis, the
    dampers C'_s included (modal: B diag(c) B^T, FE: C_d in K_eff and in the predictor), so the
    two agree to round-off -- the tolerance of test_modal.py's
    ``test_stitch_wire_modelled_directly_reproduces_fe`` (forces ~100 N; measured 6e-10 N)."""
    s = StitchSimplificationParams(13.0, 7e5, damping)
    r = run()
    f = fe.simulate(STITCHED, [PANTO2], ContactParams(), r, stitch=s)
    m = modal.simulate(STITCHED, [PANTO2], ContactParams(), r, ModalParams(**ALL, stitch=s), cache_dir=None)
    assert f.info["slack_steps"] > 0   # the dropper nonlinearity is exercised
    np.testing.assert_allclose(m.force, f.force, atol=1e-6)
    np.testing.assert_allclose(m.support_uplift, f.support_uplift, atol=1e-10)


def test_stitch_dampers_change_the_fe_run():
    """C'_s = 2000 N s/m moves sigma by ~0.03 N (measured) against C'_s = 0, 1e7 times the
    round-off agreement above: the damper path is live, not a no-op that matched modal's."""
    r = run()
    s0 = fe.simulate(STITCHED, [PANTO2], ContactParams(), r, stitch=StitchSimplificationParams(13.0, 7e5))
    s1 = fe.simulate(STITCHED, [PANTO2], ContactParams(), r, stitch=StitchSimplificationParams(13.0, 7e5, 2000.0))
    assert abs(s1.stats[0]["std"] - s0.stats[0]["std"]) > 1e-3


def test_fe_factorises_the_modal_structure():
    """FE's model is the modal solver's, bit for bit: one builder (``assemble_simplified``);
    so are the static state and the static elasticity along the contact wire."""
    s = StitchSimplificationParams(13.0, 7e5, 2000.0)
    prep = fe.prepare(STITCHED, 1.0, 2e-3, stitch=s)
    ms = modal_structure.overhead(STITCHED, 1.0, s)
    assert (prep.model.K != ms.K).nnz == 0 and (prep.model.M != ms.M).nnz == 0
    assert np.array_equal(prep.static.cw_w, ms.cw_w0) and np.array_equal(prep.static.dropper_force, ms.dropper_T0)
    m, st, dampers = stitch_simplified.assemble_simplified(STITCHED, s, 1.0)
    x = np.linspace(30.0, 90.0, 7)
    np.testing.assert_array_equal(statics.elasticity(prep.model, prep.static, x), statics.elasticity(m, st, x))
    # the FE damping matrix's discrete part is the modal B diag(c) B^T
    Cd = stitch_simplified.damping_matrix(m.n, dampers).toarray()
    B = ms.damp_B.toarray()
    np.testing.assert_allclose(Cd, B @ np.diag(ms.damp_s) @ B.T, rtol=0, atol=1e-12 * np.abs(Cd).max())  # round-off
    # and the simplification is not the stitch wire modelled directly
    direct, _ = statics.built(STITCHED, 1.0)
    assert direct.n != m.n


def test_no_dampers_take_the_rayleigh_only_path():
    """C'_s = 0 (and no simplification at all): an empty (0, n) damper band, so the kernel's
    step is the Rayleigh-only one every existing run takes."""
    s = fe.prepare(STITCHED, 1.0, 2e-3, stitch=StitchSimplificationParams(13.0, 7e5))
    assert s.Cb.shape == (0, s.model.n)
    plain = fe.prepare(SMALL, 1.0, 2e-3)
    assert plain.Cb.shape == (0, plain.model.n)
    damped = fe.prepare(STITCHED, 1.0, 2e-3, stitch=StitchSimplificationParams(13.0, 7e5, 2000.0))
    assert damped.Cb.shape == damped.Mb.shape


def test_fe_refuses_what_modal_refuses():
    with pytest.raises(ValueError, match="needs a catenary with a stitch wire"):
        fe.prepare(SMALL, 1.0, 2e-3, stitch=StitchSimplificationParams())
    with pytest.raises(ValueError, match="must be shorter than a span"):
        fe.prepare(STITCHED, 1.0, 2e-3, stitch=StitchSimplificationParams(spacing=31.0))
