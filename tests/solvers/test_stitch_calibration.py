"""Seed 000's pre-analysis of the simplified stitch model (``solvers.fe.stitch_calibration``)."""
import numpy as np
import pytest

from solvers.fe import stitch_calibration as sc
from solvers.modal.structure import overhead
from solvers.params import StitchSimplificationParams

from cases import STITCHED


def test_elasticity_is_the_static_uplift_per_newton():
    """b^T K^-1 b of the linear structure equals the FE static uplift under a small force
    (1 N: no dropper slackens), to round-off."""
    from solvers.fe import statics

    x = np.array([33.0, 45.0, 52.5])
    m, st = statics.built(STITCHED, 1.0)
    np.testing.assert_allclose(sc.elasticity(overhead(STITCHED, 1.0), x), statics.elasticity(m, st, x, 1.0),
                               rtol=1e-9)


def test_fit_recovers_the_parameters_that_made_the_target():
    """A target made by the simplified model itself is fitted back to its own d_S and K'_s,
    within the optimiser's stopping tolerance (1e-3 on d_S in m and on log10 K'_s; x10 margin)."""
    c, x = sc.fit_line(STITCHED, 4)
    truth = StitchSimplificationParams(spacing=14.0, stiffness=3e4)
    target = sc.elasticity(overhead(c, 1.0, truth), x)
    best, e, _ = sc.fit(c, x, target, 1.0)
    assert best.spacing == pytest.approx(14.0, abs=1e-2)
    assert np.log10(best.stiffness) == pytest.approx(np.log10(3e4), abs=1e-2)
    np.testing.assert_allclose(e, target, rtol=1e-3)


def test_calibration_beats_seed_000s_values_for_this_stitch_wire():
    """Seed 000's d_S = 19 m, K'_s = 7e5 N/m were fitted to its own line: on another stitch
    wire the fitted pair must match the direct stitch wire's elasticity better than they do."""
    cal = sc.calibrate(STITCHED, 1.0, spans=4)
    seed_err = cal.errors(sc.elasticity(overhead(cal.line, 1.0, StitchSimplificationParams()), cal.x))[0]
    assert cal.rms_error < 0.5 * seed_err
