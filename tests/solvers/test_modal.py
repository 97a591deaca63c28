"""Modal superposition against the FE solver on the same assembly, and its building blocks."""
import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from solvers import fe, modal
from solvers.modal import basis as modal_basis, eigen as modal_eigen, kernel as modal_kernel, structure as modal_structure
from solvers.fe import statics
from solvers.params import (ContactParams, ModalParams, RunParams, StitchParams, StitchSimplificationParams, WireParams)

from cases import PANTO2, SMALL, STITCHED

KEYS = ("mean", "std", "max", "min")


def run(**kw):
    args = dict(speed=300 / 3.6, time_step=1e-3, element_length=0.5, window=(30.0, 60.0))
    args.update(kw)
    return RunParams(**args)


def modal_run(cat, r, contact=ContactParams(), pantos=(PANTO2,), **kw):
    return modal.simulate(cat, list(pantos), contact, r, ModalParams(**kw), cache_dir=None)


ALL = dict(cutoff_hz=None, modes=100000)   # every mode of the mesh: no truncation at all


@pytest.mark.parametrize("contact, n_panto", [(ContactParams(), 1), (ContactParams(), 2),
                                              (ContactParams(law="hunt_crossley", exponent=1.5, stiffness=5e6), 1)])
def test_all_modes_reproduce_fe(contact, n_panto):
    """With every mode kept the modal equations are the FE equations in another basis (classical
    Rayleigh damping, diagonal; a slack dropper loses its spring and its damper in both):
    agreement to round-off."""
    r = run(element_length=1.0, time_step=2e-3, n_pantographs=n_panto, spacing=20.0)
    f = fe.simulate(SMALL, [PANTO2], contact, r)
    m = modal_run(SMALL, r, contact, **ALL)
    assert f.info["slack_steps"] > 0   # the dropper nonlinearity is exercised
    np.testing.assert_allclose(m.force, f.force, atol=1e-6)   # forces ~100 N: round-off
    np.testing.assert_allclose(m.support_uplift, f.support_uplift, atol=1e-10)


def test_stitch_wire_modelled_directly_reproduces_fe():
    cat = dataclasses.replace(SMALL, stitch=StitchParams(WireParams(3500.0, 0.31, 10.0), 12.0))
    r = run(element_length=1.0, time_step=2e-3)
    f = fe.simulate(cat, [PANTO2], ContactParams(), r)
    m = modal_run(cat, r, **ALL)
    np.testing.assert_allclose(m.force, f.force, atol=1e-6)


@pytest.fixture(scope="module")
def small_fe():
    return fe.simulate(SMALL, [PANTO2], ContactParams(), run())


def test_default_modal_meets_the_issue_accuracy(small_fe):
    """Issue 3: modal vs FE mean within 1 %, sigma within 2 %, actual max/min within 5 %
    (default: 80 Hz, static correction, dropper residual modes)."""
    m = modal_run(SMALL, run())
    f = small_fe.stats[0]
    s = m.stats[0]
    assert abs(s["mean"] - f["mean"]) < 0.01 * f["mean"]
    assert abs(s["std"] - f["std"]) < 0.02 * f["std"]
    for k in ("max", "min"):
        assert abs(s[k] - f[k]) < 0.05 * abs(f[k])
    assert abs(s["uplift_max_mm"] - f["uplift_max_mm"]) < 0.02 * f["uplift_max_mm"]


def test_convergence_with_cutoff(small_fe):
    """Plain truncation at 80 Hz is far off (the issue measured sigma +19 N on EN 50318); each
    correction reduces the sigma error, and every variant converges as the cut-off rises."""
    f = small_fe.stats[0]["std"]
    err = {}
    for name, kw in {"plain": dict(static_correction=False, dropper_modes=False),
                     "static": dict(static_correction=True, dropper_modes=False),
                     "static+dropper": dict()}.items():
        err[name] = [abs(modal_run(SMALL, run(), cutoff_hz=c, **kw).stats[0]["std"] - f) / f for c in (40, 80, 200)]
    assert err["plain"][1] > 0.10                      # truncation alone: > 10 % on sigma
    assert err["static+dropper"][1] < err["static"][1] < err["plain"][1]
    for e in err.values():
        assert e[2] < e[0]
    # with the corrections, 200 Hz is within 1 % (plain truncation converges far more slowly:
    # the flexibility of the contact point lives in the highest modes)
    assert err["static"][2] < 0.01 and err["static+dropper"][2] < 0.01


@pytest.mark.parametrize("slice_size", [40, 7])
def test_sliced_eigensolver_matches_dense(slice_size):
    """Same modes as a dense solve, none missed or doubled, with few slices and with ~45 (whose
    bounds must keep clear of the clusters)."""
    m, _ = statics.built(SMALL, 0.5)
    w_d, v_d = modal_eigen.lowest_modes(m.K, m.M, cutoff_hz=120)
    w_s, v_s = modal_eigen.lowest_modes(m.K, m.M, cutoff_hz=120, slice_size=slice_size, dense_below=10)
    assert w_s.size == w_d.size == modal_eigen.count_below(m.K, m.M, (2 * np.pi * 120)**2)
    np.testing.assert_allclose(w_s, w_d, rtol=1e-9)          # both to round-off of the pencil
    # a doubled mode (and a missed one in its place) would break M-orthonormality at O(1); the
    # vectors' error is ~ TOL * slice width / GAP (1e-11 * 0.1 / 1e-4 = 1e-8) across slice bounds
    # and round-off within a slice (measured: 3e-12)
    np.testing.assert_allclose(v_s.T @ (m.M @ v_s), np.eye(w_s.size), atol=1e-8)   # M-orthonormal
    np.testing.assert_allclose(v_s.T @ (m.K @ v_s), np.diag(w_s), atol=1e-6 * w_s.max())


def test_stalled_slices_are_retried_with_more_eigenvalues(monkeypatch):
    """ARPACK cut off after 2 restarts: most slices fail first and are solved again asking for
    more eigenvalues; the modes are still the dense ones (tolerances as above)."""
    m, _ = statics.built(SMALL, 0.5)
    w_d, _ = modal_eigen.lowest_modes(m.K, m.M, cutoff_hz=120)
    stalls = []
    eigsh = spla.eigsh

    def counting(*args, **kw):
        try:
            return eigsh(*args, **kw)
        except spla.ArpackNoConvergence:
            stalls.append(args[1])
            raise

    monkeypatch.setattr(modal_eigen, "MAXITER", 2)
    monkeypatch.setattr(spla, "eigsh", counting)
    w_s, v_s = modal_eigen.lowest_modes(m.K, m.M, cutoff_hz=120, slice_size=7, dense_below=10)
    assert len(stalls) > 10
    np.testing.assert_allclose(w_s, w_d, rtol=1e-9)
    np.testing.assert_allclose(v_s.T @ (m.M @ v_s), np.eye(w_s.size), atol=1e-8)


def test_classical_damping_is_diagonal_in_the_augmented_basis():
    """The FE's C = alpha M + beta K (droppers Kelvin-Voigt, c = beta k) is diagonal,
    alpha + beta w^2, in the eigenmodes *and* in the dropper residual modes added to them (K-
    and M-orthogonal to the modes, re-orthogonalised by their reduced eigenproblem), so the
    kernel keeps no non-proportional part; R = K^-1 - Phi W^-2 Phi^T is positive
    semi-definite and, with the dropper residual modes in the basis, vanishes on the dropper
    forces."""
    s = modal_structure.overhead(SMALL, 1.0)
    m, _ = statics.built(SMALL, 1.0)
    C = SMALL.rayleigh_alpha * m.M + SMALL.rayleigh_beta * m.K
    assert abs(s.damping_matrix() - C).max() == 0.0 and s.damp_s.size == 0
    w2, V = modal_eigen.lowest_modes(s.K, s.M, cutoff_hz=60.0)
    B = s.dropper_B.toarray()
    wy, Vy = modal_basis.residual_modes(s.K, s.M, spla.splu(sp.csc_matrix(s.K)).solve(B), B, w2, V)
    Phi = np.hstack([V, Vy])
    w = np.concatenate([w2, wy])
    D = Phi.T @ (C @ Phi)
    # measured: off-diagonal 7e-14 on a largest term of 30 (round-off of the dense eigh this
    # small model uses); the kernel drops whatever coupling is left, so it must be round-off
    np.testing.assert_allclose(D, np.diag(SMALL.rayleigh_alpha + SMALL.rayleigh_beta * w), atol=1e-11 * np.abs(D).max())
    np.testing.assert_allclose(Phi.T @ (s.M @ Phi), np.eye(w.size), atol=1e-10)
    b = modal_basis.compute(s, None, 60.0)
    np.testing.assert_allclose(b.omega2, np.sort(w), rtol=1e-10)
    assert np.abs(b.R_dd).max() < 1e-12 * np.abs(b.R_e).max()
    assert np.all(np.linalg.eigvalsh(b.R_e[b.R_e.shape[0] // 2]) > -1e-12)


def test_mode_cache_round_trip(tmp_path):
    s = modal_structure.overhead(SMALL, 1.0)
    a = modal_basis.load_or_compute(s, None, 50.0, tmp_path)
    b = modal_basis.load_or_compute(s, None, 50.0, tmp_path)
    assert not a.from_cache and b.from_cache and len(list(tmp_path.glob("*.npz"))) == 1
    np.testing.assert_array_equal(a.phi_cw, b.phi_cw)
    other = modal_structure.overhead(dataclasses.replace(SMALL, steady_arm_mass=2.0), 1.0)
    assert modal_basis.cache_key(other, None, 50.0) != modal_basis.cache_key(s, None, 50.0)
    assert not list(tmp_path.glob("*.tmp"))   # atomic write leaves no partial file


def test_simplified_stitch_converges_in_stiffness():
    """Seed 000: mean and sigma converge once K'_s is large (>= 7e5 N/m there): the change from
    7e5 to 7e6 is smaller than from 7e4 to 7e5."""
    r = run(element_length=1.0, time_step=2e-3, window=(30.0, 90.0))
    out = {}
    for k in (7e4, 7e5, 7e6):
        res = modal.simulate(STITCHED, [PANTO2], ContactParams(), r,
                             ModalParams(stitch=StitchSimplificationParams(13.0, k)), cache_dir=None)
        out[k] = res.stats[0]
    for q in ("mean", "std"):
        assert abs(out[7e6][q] - out[7e5][q]) < abs(out[7e5][q] - out[7e4][q])


def test_simplified_stitch_needs_a_stitch_wire():
    with pytest.raises(ValueError, match="stitch wire"):
        modal_structure.overhead(SMALL, 1.0, StitchSimplificationParams())


def _screen_rows_and_vectors(rng, nd=13, m=300):
    """Dropper rows and modal vectors that strain the screen's bound: rows spanning 30 decades
    (float32 subnormals in the copy), a zero row, a row with one entry, vectors of mixed
    magnitudes and one with its norm past the float32 modes."""
    U = rng.normal(size=(nd, m)) * 10.0 ** rng.uniform(-30, 0, size=(nd, m))
    U[0] = 0.0
    U[1] = 0.0
    U[1, m - 1] = 3.0
    U[2, :modal.SCREEN_FLOAT_MODES] *= 1e20           # first modes far above the 16-bit part's scale
    U[5] = rng.normal(size=m)                          # a row whose 16-bit scale one large entry sets, ...
    U[5, m - 1] = 1e4
    G = rng.normal(size=(5, m)) * 10.0 ** rng.uniform(-8, 0, size=(5, m))
    G[4, :modal.SCREEN_FLOAT_MODES] = 0.0
    Ulo, Uhi, scale, _, _ = modal.screen_rows(U)
    rem = U[5] - scale[5] * np.concatenate([Ulo[5].astype(float), Uhi[5]])
    G[3] = rem / np.linalg.norm(rem)                   # ... and a vector along its copy's remainder
    return U, G


def test_the_slack_screen_bound_is_a_lower_bound_of_the_exact_force():
    """The screen's value of a dropper's predicted force (the 16-bit / float32 copy of its row,
    less the bound of the copy's remainder and of the single-precision round-off) never exceeds
    the force of the exact product, so a dropper it leaves taut is taut: the run's decisions,
    hence its numbers, are those of the exact product whatever the rows and vectors."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        U, G = _screen_rows_and_vectors(rng)
        nd, m = U.shape
        B = G.shape[0]
        exact = U @ G.T                                      # (nd, B): the extension per unit stiffness
        T0 = -exact.T * (1.0 + rng.uniform(-1e-3, 1e-3, size=(B, nd)))   # forces near zero: the bound decides
        k = np.ones(nd)
        Ulo, Uhi, scale, norm, err = modal.screen_rows(U)
        gn = np.zeros((B, 2))
        for b in range(B):
            modal_kernel._norms(G[b], Ulo.shape[1], gn[b])
        eps_fac = 2.0 * (m + 2) * modal_kernel.U32 / (1.0 - (m + 2) * modal_kernel.U32)
        flow = np.zeros((B, nd))
        for b in range(B):
            dm = modal_kernel.DropperModes(U, Ulo, Uhi, scale, norm, err, T0[b], k, np.zeros(nd), 0.0)
            modal_kernel._dropper_forces(dm, eps_fac, G[b:b + 1], G[b:b + 1].astype(np.float32), gn[b:b + 1],
                                         flow[b:b + 1], np.zeros((1, nd)), np.zeros((1, nd), np.bool_))
        true = T0 + exact.T
        # the exact product's own round-off (double precision, m terms) is below 1e-13 of |U_j| |g|
        slack = 1e-13 * np.linalg.norm(U, axis=1)[None, :] * np.linalg.norm(G, axis=1)[:, None]
        assert np.all(flow <= true + slack)
    # and it decides: with tension well above the bound every dropper is placed without the exact product
    dm = modal_kernel.DropperModes(U, Ulo, Uhi, scale, norm, err, np.abs(exact).max() * 10 + np.ones(nd), k,
                                   np.zeros(nd), 0.0)
    f1 = np.zeros((1, nd))
    modal_kernel._dropper_forces(dm, eps_fac, G[:1], G[:1].astype(np.float32), gn[:1], f1, np.zeros((1, nd)),
                                 np.zeros((1, nd), np.bool_))
    assert np.all(f1 > 0.0)


def test_the_screen_copy_never_overflows_its_16_bit_integers():
    """A row whose largest entry sits at (or a rounding away from) 32767 times a power of two
    keeps every integer in range: the copy plus its remainder is the row, to the remainder's norm."""
    m = modal.SCREEN_FLOAT_MODES + 50
    for top in (32767.0 * 2.0 ** -7, np.nextafter(32767.0 * 2.0 ** -7, 1.0), 32767.5 * 2.0 ** -7, 1.0, 3e-300):
        U = np.zeros((2, m))
        U[0, -1] = top
        U[1, -1] = -top
        U[:, modal.SCREEN_FLOAT_MODES] = top / 3.0
        Ulo, Uhi, scale, norm, err = modal.screen_rows(U)
        assert np.all(np.abs(Uhi.astype(int)) <= 32767)
        assert np.sign(Uhi[0, -1]) == 1 and np.sign(Uhi[1, -1]) == -1
        rebuilt = scale[:, None] * np.concatenate([Ulo.astype(float), Uhi], axis=1)
        assert np.all(np.linalg.norm(U - rebuilt, axis=1) <= err.sum(axis=1) + 1e-300)


def test_single_precision_slack_screen_keeps_the_exact_decisions():
    """The single-precision screen of the predicted dropper forces only skips droppers whose side of
    zero its rigorous rounding bound settles; the others are recomputed in double precision,
    so the run is the one of the exact product (the same kernel otherwise: bitwise here)."""
    r = run(element_length=1.0, time_step=2e-3)
    s = modal_structure.overhead(SMALL, r.element_length)
    b = modal_basis.compute(s, None, 80.0)
    out = [modal.run_prepared(modal.prepare_structure(s, b, r.time_step, 0.25, 0.5, True, screen=sc), [PANTO2],
                              ContactParams(), r) for sc in (True, False)]
    assert out[0].info["slack_steps"] > 0 and out[0].info["exact_dropper_forces"] > 0
    assert out[1].info["exact_dropper_forces"] == 0
    np.testing.assert_allclose(out[0].force, out[1].force, atol=1e-9)
    assert out[0].info["slack_steps"] == out[1].info["slack_steps"]
