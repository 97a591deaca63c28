"""``fe.simulate`` times its phases (``Result.phase_s``): every phase present, none negative,
together the run's wall time; the set-up phases are 0 when the cached factorisation is reused."""
from solvers import fe
from solvers.fe import statics
from solvers.params import CatenaryParams, ContactParams, PantographParams, RunParams, WireParams

PHASES = {"assembly", "statics", "factorisation", "time_loop", "post_processing", "other"}


def _case():
    cat = CatenaryParams(n_spans=2, span_length=20.0, encumbrance=1.0, contact=WireParams(1e4, 1.0, 100.0),
                         messenger=WireParams(1e4, 1.0, 100.0), dropper_positions=(5.0, 15.0))
    pan = PantographParams(masses=(5.0, 10.0), stiffness=(5e3, 50.0), damping=(10.0, 50.0), lift_force=100.0)
    return cat, [pan], ContactParams(), RunParams(speed=20.0, time_step=5e-3, element_length=2.0, window=(10.0, 30.0))


def test_phases_cover_the_run_and_a_cached_setup_costs_nothing():
    cat, pans, contact, run = _case()
    fe.prepare.cache_clear()
    statics.built.cache_clear()
    cold = fe.simulate(cat, pans, contact, run)
    assert set(cold.phase_s) == PHASES
    assert all(v >= 0.0 for v in cold.phase_s.values())
    assert cold.phase_s["assembly"] > 0.0 and cold.phase_s["factorisation"] > 0.0
    assert abs(sum(cold.phase_s.values()) - cold.wall_s) < 0.01 + 0.05 * cold.wall_s
    warm = fe.simulate(cat, pans, contact, run)
    assert warm.phase_s["assembly"] == warm.phase_s["statics"] == warm.phase_s["factorisation"] == 0.0
    assert (warm.force == cold.force).all()
    assert "phase_s" not in warm.info          # a profile, not part of a run's record
