"""Time integration: against a plain dense reference, and physical invariants."""
import dataclasses

import numpy as np
import pytest

import reference_newmark
from solvers.step import contact
from solvers import fe
from solvers.params import ContactParams, RunParams

from cases import EN50318, PANTO2, SMALL


def small_run(**kw):
    args = dict(speed=250 / 3.6, time_step=2e-3, element_length=1.0, window=(30.0, 60.0))
    args.update(kw)
    return RunParams(**args)


def test_matches_dense_reference_with_slack_droppers():
    run = small_run()
    r = fe.simulate(SMALL, [PANTO2], ContactParams(), run)
    assert r.info["slack_steps"] > 0          # the nonlinearity is exercised
    prep = fe.prepare(SMALL, 1.0, run.time_step)
    F = reference_newmark.run(prep.model, prep.static, PANTO2, 5e4, run.speed, run.time_step,
                              r.force.shape[1] - 1)
    # same discrete equations: agreement to round-off (forces ~100 N)
    np.testing.assert_allclose(r.force[0], F, atol=1e-7)


def test_hunt_crossley_without_dissipation_is_the_penalty_law():
    """n = 1 and e = 1 remove the hysteresis term: the two laws are the same equation."""
    run = small_run()
    a = fe.simulate(SMALL, [PANTO2], ContactParams(), run)
    b = fe.simulate(SMALL, [PANTO2], ContactParams(law="hunt_crossley", exponent=1.0, restitution=1.0), run)
    np.testing.assert_allclose(a.force, b.force, atol=1e-6)


def penetration(r, uplift, contact):
    """Penetration of pantograph 0 from its head and the contact-wire height under it:
    delta = delta0 + z_head - (z_static + w), delta0 the static penetration of the uplift."""
    d0 = uplift / contact.stiffness if contact.law == "penalty" else (uplift / contact.stiffness) ** (1 / contact.exponent)
    d = d0 + r.stages[0, 0] - r.height[0]
    d[0] = d0                    # static contact at t = 0
    return d


def test_hunt_crossley_force_follows_the_law_and_dissipates():
    """Hunt-Crossley F = K d^n (1 + D d'), D = 3 (1 - e^2) / (4 v_imp), clipped at zero
    (docs/PHYSICS.md, seed 003), at the penetration rebuilt from the head and the wire: the
    solver applies the law it states, and its hysteresis term only dissipates -- each step's
    (F - K d^n) (d_k - d_k-1) = D K d^n d'^2 dt >= 0 (or -K d^n times a shrinking d where
    the law clips), positive in sum; the penalty law's is zero."""
    run = small_run()
    c = ContactParams(law="hunt_crossley", exponent=1.5, stiffness=5e6, restitution=0.5)
    b = fe.simulate(SMALL, [PANTO2], c, run)
    a = fe.simulate(SMALL, [PANTO2], ContactParams(), run)
    assert b.info["unconverged_steps"] == 0
    on = np.nonzero((b.x[0] >= 0.0) & (b.x[0] <= SMALL.length))[0]
    k = on[on >= 1]
    d = penetration(b, PANTO2.lift_force, c)
    rate = (d[k] - d[k - 1]) / run.time_step          # the solver's backward difference
    v_imp = np.full(k.size, c.min_impact_velocity)    # a new impact sets the approach velocity
    v = c.min_impact_velocity
    for j, (dk, dp, rk) in enumerate(zip(d[k], d[k - 1], rate)):
        if dp <= 0.0 < dk:
            v = max(abs(rk), c.min_impact_velocity)
        v_imp[j] = v
    elastic = c.stiffness * np.clip(d[k], 0.0, None) ** c.exponent
    D = 3.0 * (1.0 - c.restitution ** 2) / (4.0 * v_imp)
    law = np.maximum(elastic * (1.0 + D * rate), 0.0)
    # tolerance: the step's Newton tolerance on the penetration (1e-10 m, contact.contact_check)
    # times the law's largest tangent dF/dd = K n d^(n-1) (1 + D d') + K d^n D / dt
    dp = np.clip(d[k], 0.0, None)
    tangent = c.stiffness * c.exponent * dp ** (c.exponent - 1) * np.abs(1 + D * rate) + elastic * D / run.time_step
    tol = 1e-10 * tangent.max()
    np.testing.assert_allclose(b.force[0, k], law, rtol=0, atol=tol)
    step_work = (b.force[0, k] - elastic) * (d[k] - d[k - 1])
    assert step_work.min() >= -tol * np.abs(d[k] - d[k - 1]).max()
    assert step_work.sum() > 0.0
    da = penetration(a, PANTO2.lift_force, ContactParams())
    pen_work = (a.force[0, k] - 5e4 * np.clip(da[k], 0.0, None)) * (da[k] - da[k - 1])
    # penalty: F = k d exactly; what is left is the round-off of the rebuilt penetration, a
    # difference of heights ~0.1 m: a few ulps of it times k
    tol_pen = 10 * np.finfo(float).eps * np.abs(a.height[0]).max() * 5e4
    assert abs(pen_work.sum()) <= tol_pen * np.abs(da[k] - da[k - 1]).sum()


def test_hunt_crossley_keeps_a_persistent_contact_closed():
    """A contact that never opens under the penalty law must not open under Hunt-Crossley with
    e = 0.5 either: the law clips its force only when the penetration opens faster than
    4 v_imp / (3 (1 - e^2)) = 1.8 m/s (v_imp = 1 m/s), while the head moves at well under
    0.5 m/s over the analysis window. (The trapezoidal penetration rate used before rang after every kink and gave
    18 % false contact loss on this run.)"""
    run = small_run()
    a = fe.simulate(SMALL, [PANTO2], ContactParams(), run)
    b = fe.simulate(SMALL, [PANTO2], ContactParams(law="hunt_crossley", exponent=1.5, stiffness=7.9e5,
                                                   restitution=0.5, min_impact_velocity=1.0), run)
    sel = (b.x[0] >= run.window[0]) & (b.x[0] <= run.window[1])
    head_speed = np.abs(np.gradient(b.stages[0, 0], run.time_step))[sel]
    assert a.stats[0]["contact_loss_pct"] == 0.0 and head_speed.max() < 0.5
    assert b.stats[0]["contact_loss_pct"] == 0.0


@pytest.fixture(scope="module")
def en50318_300():
    run = RunParams(speed=300 / 3.6, time_step=1e-3, element_length=0.5, window=(240.0, 360.0),
                    stop_after_window=True)
    return run, fe.simulate(EN50318, [PANTO2], ContactParams(), run)


def test_mean_contact_force_equals_uplift_minus_base_spring(en50318_300):
    """Over whole spans the inertia and damping terms average out: Fm = F_lift - k_base z_base.
    Bound: 1 % of the uplift (the residual inertia term m dz'/T is well below that)."""
    run, r = en50318_300
    sel = (r.x[0] >= 240.0) & (r.x[0] <= 360.0)
    base = PANTO2.stiffness[-1] * r.stages[0, -1, sel].mean()
    assert abs(r.force[0, sel].mean() - (PANTO2.lift_force - base)) < 0.01 * PANTO2.lift_force


def test_stopping_after_the_window_changes_nothing(en50318_300):
    """Statistics are causal: the rest of the line matters only through the zero-phase
    filter's end effect, which one extra span keeps out (differences ~1e-3 N)."""
    run, short = en50318_300
    full = fe.simulate(EN50318, [PANTO2], ContactParams(), dataclasses.replace(run, stop_after_window=False))
    for k in ("mean", "std", "max", "min", "uplift_max_mm"):
        assert abs(short.stats[0][k] - full.stats[0][k]) < 0.01


def test_convergence_in_time_step_and_element_length(en50318_300):
    """Issue 2: sigma changes < 2 % when the time step or the element length is halved."""
    run, r = en50318_300
    s = r.stats[0]["std"]
    for change in (dict(time_step=5e-4), dict(element_length=0.25)):
        r2 = fe.simulate(EN50318, [PANTO2], ContactParams(), dataclasses.replace(run, **change))
        assert abs(r2.stats[0]["std"] - s) < 0.02 * s


def test_two_pantographs_are_reported_separately():
    run = small_run(n_pantographs=2, spacing=20.0, window=(30.0, 60.0))
    r = fe.simulate(SMALL, [PANTO2], ContactParams(), run)
    assert len(r.stats) == 2
    # the trailing one enters the line 20 m later: zero force until then
    lag = int(round(20.0 / run.speed / run.time_step))
    assert np.all(r.force[1, 1:lag - 1] == 0.0) and r.force[1, lag + 5] > 0
    assert r.stats[0]["std"] != r.stats[1]["std"]


def test_contact_loss_is_detected_and_regained():
    """A light pantograph (40 N) at 400 km/h on the small line leaves the wire and comes back:
    inside the analysis window a stretch of zero force in which the head is below the wire
    (negative penetration: a real separation, not a force that rounds to zero), with contact
    force before it and after it."""
    light = dataclasses.replace(PANTO2, lift_force=40.0)
    run = small_run(speed=400 / 3.6)
    r = fe.simulate(SMALL, [light], ContactParams(), run)
    st = r.stats[0]
    assert st["contact_loss_pct"] > 0 and st["contact_loss_count"] >= 1
    f = r.force[0]
    inside = (r.x[0] >= run.window[0]) & (r.x[0] <= run.window[1])
    lost = np.nonzero(inside & (f == 0.0))[0][0]            # first step without force
    regained = lost + np.nonzero(f[lost:] > 0.0)[0][0]      # first step with force again
    assert f[lost - 1] > 0.0 and inside[regained]
    t_lost, t_regained = r.t[lost], r.t[regained]
    # a flight of more than one step that ends within the span it started in
    assert run.time_step < t_regained - t_lost < SMALL.span_length / run.speed
    d = penetration(r, light.lift_force, ContactParams())
    assert np.all(d[lost:regained] < 0.0) and d[regained] > 0.0


def test_one_and_three_mass_pantographs_run():
    from solvers.params import PantographParams

    one = PantographParams(masses=(10.0,), stiffness=(0.0,), damping=(50.0,), lift_force=100.0)
    three = PantographParams(masses=(8.5, 4.63, 4.8), stiffness=(6045.0, 5400.0, 1.0),
                             damping=(10.0, 5.0, 32.0), lift_force=170.0)
    run = RunParams(speed=250 / 3.6, window=(240.0, 360.0), stop_after_window=True)
    for p in (one, three):
        r = fe.simulate(EN50318, [p], ContactParams(), run)
        # free (k = 0) or near-free (1 N/m) base: over whole spans the mean force equals the
        # uplift; same 1 % bound as the base-spring test above
        assert abs(r.stats[0]["mean"] - p.lift_force) < 0.01 * p.lift_force


def test_a_contact_the_law_clips_stays_open():
    """Complementarity on the law's force (contact.contact_check): a Hunt-Crossley contact
    whose penetration shrinks faster than 1/D (here 3 mm -> 2.9 mm in 1 ms against
    1/D = 3.7 cm/s at e = 0.8, v_imp = 0.01 m/s) penetrates with zero force. Open, it stays
    open; closed, it opens -- the old geometric test (close on gap > 0) reclosed it forever.
    A contact the law pushes at closes; the penalty law pushes at any penetration."""
    HC, PEN = contact.HUNT_CROSSLEY, contact.PENALTY
    D = contact.hc_damping(0.8, 0.01)
    gap, prev, dt = 2.9e-3, 3.0e-3, 1e-3
    clipped = contact.contact_pushes(HC, gap, prev, dt, D)
    assert not clipped and 1.0 + D * (gap - prev) / dt <= 0.0
    assert contact.contact_check(HC, False, 0.0, gap, 1e-3, clipped) == (False, 1e-3, False)
    assert contact.contact_check(HC, True, 0.0, gap, gap, clipped)[::2] == (False, True)
    slow = contact.contact_pushes(HC, 2.99e-3, prev, dt, D)     # 1 cm/s: the law pushes
    assert slow and contact.contact_check(HC, False, 0.0, 2.99e-3, 1e-3, slow) == (True, 2.99e-3, True)
    assert contact.contact_pushes(PEN, gap, prev, dt, D) and not contact.contact_pushes(PEN, -1e-9, prev, dt, D)


def test_a_narrower_dof_order_gives_the_same_run(monkeypatch):
    """Where the reverse Cuthill-McKee order narrows K_eff's band (a stitched line, h 1 m: 9 ->
    8), the time loop runs on the rows in that order (``fe.narrower_order``); the run (with
    slack droppers, so the dropper DOFs' rows are exercised) is the mesh order's to round-off,
    the numerics fingerprint's tolerance (``numerics_fingerprint.RTOL``, relative to the force)."""
    from numerics_fingerprint import RTOL
    from workbench.config import build_case, convert
    from workbench.engine import solvers

    case = build_case("datong-xian-like", "dsa380", 300,
                      overrides={"solver.element_length": 1.0, "catenary.spans.count": 6})
    args = (convert.catenary_params(case.catenary), *solvers.solver_inputs(case))
    fe.prepare.cache_clear()
    narrow = fe.simulate(*args)
    monkeypatch.setattr(fe, "narrower_order", lambda A: None)
    fe.prepare.cache_clear()
    mesh = fe.simulate(*args)
    fe.prepare.cache_clear()
    assert (narrow.info["band"], mesh.info["band"]) == (8, 9) and narrow.info["slack_steps"] > 0
    scale = np.abs(mesh.force).max()
    assert np.abs(narrow.force - mesh.force).max() <= RTOL * scale
    for a, b in ((narrow.height, mesh.height), (narrow.support_uplift, mesh.support_uplift)):
        assert np.nanmax(np.abs(a - b)) <= RTOL * np.nanmax(np.abs(b))


def test_the_dof_order_carries_the_discrete_dampers(monkeypatch):
    """The order's permutation applied to every matrix the loop uses, the discrete dampers' C_d
    too: seed 000's simplified stitch with dampers, the run in the reverse Cuthill-McKee order
    forced (it is not narrower there) against the mesh order, to the numerics fingerprint's
    round-off tolerance (``numerics_fingerprint.RTOL``, relative to the force)."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    from numerics_fingerprint import RTOL
    from cases import STITCHED
    from solvers.params import StitchSimplificationParams

    stitch = StitchSimplificationParams(13.0, 7e5, 2000.0)
    fe.prepare.cache_clear()
    mesh = fe.simulate(STITCHED, [PANTO2], ContactParams(), small_run(), stitch=stitch)
    monkeypatch.setattr(fe, "narrower_order", lambda A: reverse_cuthill_mckee(sp.csr_matrix(A), True))
    fe.prepare.cache_clear()
    forced = fe.simulate(STITCHED, [PANTO2], ContactParams(), small_run(), stitch=stitch)
    fe.prepare.cache_clear()
    assert np.abs(forced.force - mesh.force).max() <= RTOL * np.abs(mesh.force).max()
    assert not np.array_equal(forced.force, mesh.force)      # the order did change the sums
