"""Analytic checks of the wire elements and of the assembled catenary."""
import dataclasses

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from solvers.fe import banded
from solvers.fe.assembly import assemble, hermite, pinned_wire
from solvers.params import WireParams

from cases import EN50318, SMALL, STITCHED

CW = WireParams(20000.0, 1.35, 195.0)


def test_tensioned_beam_frequencies_match_formula():
    """Pinned tensioned beam: f_n = n/(2L) sqrt(T/m) sqrt(1 + EI/T (n pi/L)^2).
    Issue 2 asks for FE vs formula within 1 %; 0.5 m elements do far better."""
    L = 60.0
    x = np.linspace(0, L, 121)
    K, M, _, _ = pinned_wire(x, CW)
    w2 = sla.eigh(K.toarray(), M.toarray(), eigvals_only=True)[:20]
    f = np.sqrt(w2) / (2 * np.pi)
    n = np.arange(1, 21)
    exact = n / (2 * L) * np.sqrt(CW.tension / CW.linear_mass) * np.sqrt(
        1 + CW.bending_stiffness / CW.tension * (n * np.pi / L) ** 2)
    np.testing.assert_allclose(f, exact, rtol=0.01)


def test_static_stiffness_of_a_single_wire():
    """Point load F at a on a pinned string: w(a) = F a (L - a) / (T L); bending adds a
    boundary layer of length sqrt(EI/T) ~ 0.1 m, far below 1 % of the deflection."""
    L, a, F = 60.0, 20.0, 100.0
    x = np.linspace(0, L, 241)
    K, _, wdof, _ = pinned_wire(x, CW)
    f = np.zeros(K.shape[0])
    i = int(np.argmin(np.abs(x - a)))
    f[wdof[i]] = F
    u = spla.spsolve(K.tocsc(), f)
    exact = F * a * (L - a) / (CW.tension * L)
    assert abs(u[wdof[i]] - exact) < 0.01 * exact


def test_wave_speed_of_a_pulse():
    """A Gaussian pulse on a long string splits into two travelling at c = sqrt(T/m)."""
    L, h, dt = 200.0, 0.25, 2e-4
    wire = WireParams(20000.0, 1.35, 0.0)
    x = np.arange(0, L + h / 2, h)
    K, M, wdof, _ = pinned_wire(x, wire)
    keff = K + (4 / dt**2) * M
    p = banded.bandwidth(keff)
    Lf, d = banded.ldl_factor(banded.to_band(keff, p))
    Mb = banded.to_band(M, p)
    Kb = banded.to_band(K, p)
    n = K.shape[0]
    u = np.zeros(n)
    free = wdof >= 0
    u[wdof[free]] = np.exp(-((x[free] - L / 2) / 2.0) ** 2) * 0.01
    v = np.zeros(n)
    r = np.zeros(n)
    Ku = np.zeros(n)
    banded.band_matvec(Kb, u, Ku)
    a = spla.spsolve(M.tocsc(), -Ku)
    T = 0.5
    for _ in range(int(round(T / dt))):
        banded.band_matvec(Mb, 4 / dt**2 * u + 4 / dt * v + a, r)
        un = np.zeros(n)
        banded.ldl_solve(Lf, d, r, un)
        an = 4 / dt**2 * (un - u) - 4 / dt * v - a
        v = v + dt / 2 * (a + an)
        u, a = un, an
    w = np.zeros(x.size)
    w[free] = u[wdof[free]]
    right = x > L / 2
    x_peak = x[right][np.argmax(w[right])]
    c = np.sqrt(wire.tension / wire.linear_mass)
    # the peak sits on a 0.25 m node: position error <= h/2, i.e. < 0.5 % of the 61 m travelled
    assert abs((x_peak - L / 2) / T - c) <= (h / 2) / T + 1e-9


def test_assembly_is_symmetric_banded_and_positive():
    m = assemble(EN50318, 0.5)
    assert abs(m.K - m.K.T).max() < 1e-9 * abs(m.K).max()
    assert banded.bandwidth(m.K) <= 8          # nodes numbered in order of x
    assert m.M.diagonal().min() > 0


def _translation_mass(m) -> float:
    """u^T M u for a unit vertical translation u of every free w DOF (rotations 0): the mass
    the assembled matrix moves in a rigid vertical translation."""
    u = np.zeros(m.n)
    for w in m.wire_w.values():
        u[w[w >= 0]] = 1.0
    return float(u @ (m.M @ u))


def test_assembled_mass_is_the_wires_clamps_and_steady_arms():
    """The assembled mass equals the analytic mass of the model, to round-off:
    wires rho_A x length (contact, messenger, and each stitch wire), plus the lumped masses the
    model puts on the wires (a CW and an MW clamp at every dropper, each carrying half of the
    dropper's own mass, and a steady arm on the CW at every interior support), minus what the
    fixed w DOFs take out of the matrix. A Hermite element's consistent mass moves rho_A l in a
    rigid translation ((156 + 54 + 54 + 156) / 420 of rho_A l, both ends); with one end fixed,
    u^T M u keeps only its free node's 156 / 420, so each fixed node loses (54 + 54 + 156) / 420
    rho_A l of each adjacent element. Fixed w DOFs: the two ends of every wire, and the
    messenger at every interior support when the messenger supports are rigid (the stitch
    wires' ends share the messenger's DOFs, so nothing of them is fixed)."""
    h = 0.5
    lost = 264.0 / 420.0 * h                   # per fixed node and adjacent element, times rho_A
    # EN 50318:2002 line: massless droppers, rigid messenger supports
    p = EN50318
    m = assemble(p, h)
    n_drop = len(p.dropper_positions) * p.n_spans
    wires = p.length * (p.contact.linear_mass + p.messenger.linear_mass)
    lumped = n_drop * (p.clamp_mass_contact + p.clamp_mass_messenger) + (p.n_spans - 1) * p.steady_arm_mass
    fixed = lost * (2 * p.contact.linear_mass                  # CW: the two wire ends
                    + 2 * p.n_spans * p.messenger.linear_mass)  # MW: two ends + both sides of n-1 supports
    np.testing.assert_allclose(_translation_mass(m), wires + lumped - fixed, rtol=1e-12)
    # stitched line with massive droppers (EN 50318:2018-like 0.117 kg/m, lengths given):
    # the dropper mass is split between its two clamps, the stitch wires add rho_A x length
    p = dataclasses.replace(STITCHED, dropper_linear_mass=0.117)
    n_drop = len(p.dropper_positions) * p.n_spans
    lengths = np.linspace(0.6, 1.1, n_drop)
    m = assemble(p, h, dropper_lengths=lengths)
    wires = (p.length * (p.contact.linear_mass + p.messenger.linear_mass)
             + (p.n_spans - 1) * p.stitch.length * p.stitch.wire.linear_mass)
    lumped = (n_drop * (p.clamp_mass_contact + p.clamp_mass_messenger) + 0.117 * lengths.sum()
              + (p.n_spans - 1) * p.steady_arm_mass)
    fixed = lost * (2 * p.contact.linear_mass + 2 * p.n_spans * p.messenger.linear_mass)
    np.testing.assert_allclose(_translation_mass(m), wires + lumped - fixed, rtol=1e-12)
    # with messenger support springs the messenger is free at the supports: only the 4 wire ends are fixed
    p = dataclasses.replace(EN50318, messenger_support_stiffness=5e4)
    m = assemble(p, h)
    n_drop = len(p.dropper_positions) * p.n_spans
    wires = p.length * (p.contact.linear_mass + p.messenger.linear_mass)
    lumped = n_drop * (p.clamp_mass_contact + p.clamp_mass_messenger) + (p.n_spans - 1) * p.steady_arm_mass
    fixed = lost * 2 * (p.contact.linear_mass + p.messenger.linear_mass)
    np.testing.assert_allclose(_translation_mass(m), wires + lumped - fixed, rtol=1e-12)


def test_weight_in_the_load_vector():
    """The gravity load of the free w DOFs equals the weight of the wires and lumped masses
    minus what rests directly on the fixed ends."""
    m = assemble(SMALL, 0.5)
    p = SMALL
    weight = 9.81 * (p.length * (p.contact.linear_mass + p.messenger.linear_mass)
                     + len(p.dropper_positions) * p.n_spans * (p.clamp_mass_contact + p.clamp_mass_messenger)
                     + (p.n_spans - 1) * p.steady_arm_mass)
    free_w = np.concatenate([m.cw_w[m.cw_w >= 0], m.wire_w[1][m.wire_w[1] >= 0]])
    # each fixed w DOF takes half of each adjacent 0.5 m element: two CW ends, and on the
    # messenger two ends plus two sides of every interior rigid support = 2 n_spans halves
    on_fixed = 9.81 * 0.25 * (2 * p.contact.linear_mass + 2 * p.n_spans * p.messenger.linear_mass)
    assert abs(-m.f_gravity[free_w].sum() - (weight - on_fixed)) < 1e-9 * weight  # exact up to round-off


def test_hermite_interpolation_reproduces_cubics():
    l = 0.7
    for xi in np.linspace(0, 1, 7):
        N = hermite(xi, l)
        s = xi * l
        f = lambda t: 2 + 3 * t - t**2 + 0.5 * t**3
        df = lambda t: 3 - 2 * t + 1.5 * t**2
        assert abs(N @ np.array([f(0), df(0), f(l), df(l)]) - f(s)) < 1e-12


def test_a_new_element_is_one_assembly_function(monkeypatch):
    """``assembly.ELEMENTS`` is the catenary's element list: an element added as one function
    (here a 2 kg registration mass with a 500 N/m spring at each interior support's contact wire)
    adds exactly its own terms: M and K change on those diagonal entries only, by the element's
    values, and its weight enters the load (to the round-off of entries of a few kg, N/m and N:
    1e-9 absolute; anywhere else they are unchanged bit for bit, equality)."""
    from solvers.fe import assembly

    base = assemble(SMALL, 1.0)

    def registration_arms(m, parts):
        parts.lumped[m.sup_cw] += 2.0
        parts.springs[m.sup_cw] += 500.0

    monkeypatch.setattr(assembly, "ELEMENTS", assembly.ELEMENTS + [registration_arms])
    new = assemble(SMALL, 1.0)
    dM = (new.M - base.M).toarray()
    dK = (new.K - base.K).toarray()
    expected = np.zeros(base.n)
    expected[base.support_cw] = 1.0
    np.testing.assert_allclose(dM, np.diag(2.0 * expected), rtol=0, atol=1e-9)
    np.testing.assert_allclose(dK, np.diag(500.0 * expected), rtol=0, atol=1e-9)
    off = expected == 0
    assert not dM[off].any() and not dK[off].any() and not dM[~off][:, off].any()
    np.testing.assert_allclose(new.f_gravity - base.f_gravity, -2.0 * 9.81 * expected, rtol=0, atol=1e-9)
