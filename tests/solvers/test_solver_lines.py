"""Real-line inputs in the solvers: contact-wire irregularity, car-body (base) motion, head modes.

The analytic cases run a pantograph on a very stiff line -- a conductor rail with
EI = 1e10 N m^2 on rigid hangers, 10 m apart -- so that the wire stands still and the
pantograph with its penalty contact is a linear chain driven by the prescribed wire height
or base motion. Its steady harmonic response has a closed form, computed here from matrices
written out independently of ``solvers.step.pantograph``:

    (K + k_c c c^T - w^2 M + i w C) Z = k_c R c + (k_b + i w c_b) Zb e_low,
    F = k_c (c^T Z - R)                       (the contact force's harmonic part).

Tolerance of the amplitude comparison, 1e-3 relative, derived:
- the line is not rigid: the rail's static compliance under the moving load is at most
  L^3 / (48 EI) = 2.1e-9 m/N (mid-span, simply supported; less on the continuous beam)
  against the contact's 1 / k_c = 2e-5 m/N: 1e-4 of the force;
- Newmark's average-acceleration rule (trapezoidal) responds to a sampled harmonic exactly
  as the continuous system at the warped frequency (2 / dt) tan(w dt / 2): a relative
  frequency shift (w dt)^2 / 12 = 3e-5 at 3 Hz and dt = 1 ms, which moves the response by
  that times d ln|H| / d ln w (< 1 away from resonance), and the contact resonance
  (~14 Hz) is shifted by (w_r dt)^2 / 12 = 6e-4, which moves |H| at 3 Hz by
  6e-4 x 2 r^2 / (1 - r^2) < 5e-5 (r = 3 / 14);
- the fit: the transient decays as exp(-zeta w_r t) with zeta w_r >= 5 1/s for the damped
  test chains here, so after 2 s it is below e^-10 of its start; the least-squares fit over
  a whole number of periods then sees round-off only.
So the error budget is ~2e-4; 1e-3 leaves a factor of 5.
"""
from __future__ import annotations

import numpy as np
import pytest

from solvers.step import excitation, pantograph
from solvers import modal, rigid
from solvers.params import (BaseMotion, ContactParams, HertzParams, Irregularity, ModalParams, PantographParams, RigidParams, RunParams)

KC = 5e4
LINE = RigidParams(n_spans=10, span_length=10.0, bending_stiffness=1e10, linear_mass=10.0)
HZ = HertzParams(0.006, 1.2e11, 0.3, 3e10, 0.25, 0.04)
SPEED = 20.0
DT = 1e-3
# a damped two-mass chain (the EN 50318 pantograph with a damped head, so transients die fast)
CHAIN = PantographParams(masses=(7.2, 15.0), stiffness=(4200.0, 50.0), damping=(100.0, 90.0), lift_force=120.0)


def _run(pan, irr=None, dt=DT):
    run = RunParams(speed=SPEED, time_step=dt, element_length=0.5, window=(30.0, 70.0), irregularity=irr)
    return rigid.simulate(LINE, HZ, [pan], ContactParams(stiffness=KC), run, ModalParams(modes=5))


def _amplitude(res, f, t0=2.0):
    """Amplitude of the contact force's harmonic at f [Hz], fitted over whole periods after t0."""
    t, F = res.t, res.force[0]
    n_per = int((t[-1] - t0) * f)
    sel = (t >= t0) & (t < t0 + n_per / f)
    w = 2 * np.pi * f
    A = np.column_stack([np.ones(sel.sum()), np.cos(w * t[sel]), np.sin(w * t[sel])])
    c = np.linalg.lstsq(A, F[sel], rcond=None)[0]
    return float(np.hypot(c[1], c[2]))


def _closed_form(M, C, K, c, f, R=0.0, Zb=0.0, kb=None, cb=None):
    w = 2 * np.pi * f
    n = M.shape[0]
    rhs = KC * R * c.astype(complex)
    if Zb:
        rhs = rhs + (kb + 1j * w * cb) * Zb
    Z = np.linalg.solve(K + KC * np.outer(c, c) - w * w * M + 1j * w * C, rhs)
    return abs(KC * (c @ Z - R)) if n else 0.0


def _chain_matrices():
    m1, m2 = CHAIN.masses
    k1, k2 = CHAIN.stiffness
    c1, c2 = CHAIN.damping
    M = np.diag([m1, m2])
    K = np.array([[k1, -k1], [-k1, k1 + k2]])
    C = np.array([[c1, -c1], [-c1, c1 + c2]])
    return M, C, K, np.array([1.0, 0.0])


@pytest.mark.parametrize("wavelength", [10.0, 20.0 / 3.0])
def test_harmonic_irregularity_matches_the_closed_form_chain_response(wavelength):
    a = 0.5e-3
    f = SPEED / wavelength
    res = _run(CHAIN, Irregularity(harmonics=((a, wavelength, 0.3),)))
    M, C, K, c = _chain_matrices()
    want = _closed_form(M, C, K, c, f, R=a)
    assert _amplitude(res, f) == pytest.approx(want, rel=1e-3)
    assert res.force[0].min() > 0      # in contact throughout: the linear response applies


def _window_range(res, h, window=(30.0, 70.0)):
    sel = (res.x[0] >= window[0]) & (res.x[0] <= window[1])
    return float(np.max(h[sel]) - np.min(h[sel]))


def test_rvpcp_follows_the_irregularity():
    """RVPCP is the range of the contact point's height, which follows the wire's surface: the
    wire's displaced position plus dz(x). Exactly (triangle inequality), |RVPCP - range(dz)| <=
    range(wire height). On the stiff line the wire stands still (its height varies by ~0.1 um
    over the window), so a harmonic of amplitude a gives RVPCP = 2a up to that and the
    sampling: the contact point moves v dt = 0.02 m a step, so the sample nearest a crest is
    within 0.01 m of it, a phase of 2 pi 0.01 / 10 = 6.3e-3 rad, i.e. 2e-5 of a below the crest.
    Every solver builds its statistics in ``results.result``: the rigid line's (``modal.
    run_prepared``) and a batch's (``modal.run_variants``) are checked here, the FE's and
    the modal FE's in tests/workbench/test_real_lines.py. Without an irregularity RVPCP is
    the wire's own range, as before, bit for bit."""
    a, wavelength = 0.5e-3, 10.0
    irr = Irregularity(harmonics=((a, wavelength, 0.3),))
    nominal = _run(CHAIN)
    assert nominal.stats[0]["rvpcp_mm"] == 1e3 * _window_range(nominal, nominal.height[0])
    res = _run(CHAIN, irr)
    wire = _window_range(res, res.height[0])
    dz = _window_range(res, a * np.cos(2 * np.pi * res.x[0] / wavelength + 0.3))
    assert wire < 1e-3 * a            # the stiff line: the wire stands still
    assert abs(res.stats[0]["rvpcp_mm"] - 1e3 * dz) <= 1e3 * wire
    assert abs(res.stats[0]["rvpcp_mm"] - 2e3 * a) <= 1e3 * (wire + 2e-5 * a)
    prep = rigid.prepare(LINE, ModalParams(modes=5), 0.5, DT)
    run = RunParams(speed=SPEED, time_step=DT, element_length=0.5, window=(30.0, 70.0), irregularity=irr)
    moded = PantographParams(**{**CHAIN.__dict__, "head_modes": ((100.0, 1.0, 0.1),)})
    for r in modal.run_variants(prep, [[CHAIN], [moded]], ContactParams(stiffness=KC), run):
        assert abs(r.stats[0]["rvpcp_mm"] - 2e3 * a) <= 1e3 * (_window_range(r, r.height[0]) + 2e-5 * a)


def test_harmonic_base_motion_matches_the_closed_form_chain_response():
    a, f = 10e-3, 3.0
    pan = PantographParams(**{**CHAIN.__dict__, "base_motion": BaseMotion(harmonics=((a, f, 0.0),))})
    res = _run(pan)
    M, C, K, c = _chain_matrices()
    kb = np.array([0.0, CHAIN.stiffness[1]])
    cb = np.array([0.0, CHAIN.damping[1]])
    want = _closed_form(M, C, K, c, f, Zb=a, kb=kb, cb=cb)
    assert _amplitude(res, f) == pytest.approx(want, rel=1e-3)


def test_one_head_mode_is_a_strip_mass_on_a_spring():
    """One mode (30 Hz, 2 kg of the 7.2 kg head) against the lumped model it stands for: a
    rigid head of 5.2 kg, a 2 kg strip on a spring k = 2 (2 pi 30)^2 with damper 2 zeta m w
    above it, the contact on the strip -- written out here in absolute coordinates.
    The strip-contact resonance is at sqrt((k + k_c) / m) / 2 pi = 39 Hz, where Newmark's
    period error (w_r dt)^2 / 12 is 5e-3 at dt = 1 ms (measured: 1.7e-3 off at 10 Hz); at
    dt = 0.25 ms it is 16x smaller, 3e-4 (with the 10 Hz warp, 2e-5), inside the 1e-3."""
    fm, mm, zeta = 30.0, 2.0, 0.05
    pan = PantographParams(**{**CHAIN.__dict__, "head_modes": ((fm, mm, zeta),)})
    a, wavelength = 0.5e-3, 2.0            # 10 Hz: between the chain's and the strip's resonances
    res = _run(pan, Irregularity(harmonics=((a, wavelength, 0.0),)), dt=2.5e-4)
    ks = mm * (2 * np.pi * fm) ** 2
    cs = 2 * zeta * mm * 2 * np.pi * fm
    k1, k2 = CHAIN.stiffness
    c1, c2 = CHAIN.damping
    # DOFs: strip, rigid head, frame
    M = np.diag([mm, CHAIN.masses[0] - mm, CHAIN.masses[1]])
    K = np.array([[ks, -ks, 0], [-ks, ks + k1, -k1], [0, -k1, k1 + k2]])
    C = np.array([[cs, -cs, 0], [-cs, cs + c1, -c1], [0, -c1, c1 + c2]])
    want = _closed_form(M, C, K, np.array([1.0, 0.0, 0.0]), SPEED / wavelength, R=a)
    assert _amplitude(res, SPEED / wavelength) == pytest.approx(want, rel=1e-3)


def test_stiff_head_modes_give_the_rigid_head():
    """Modes at 1e5 Hz: their compliance 1 / (m w^2) = 2.5e-12 m/N (1 kg) is 1e-7 of the
    contact's, and with w dt = 630 the Newmark step treats them quasi-statically (effective
    stiffness m (w^2 + 4 / dt^2), w^2 dominating), so the head is rigid with its total mass:
    sigma agrees to ~1e-6; 1e-5 allowed."""
    irr = Irregularity(harmonics=((0.5e-3, 7.0, 0.0),))
    rigid_head = _run(CHAIN, irr)
    stiff = _run(PantographParams(**{**CHAIN.__dict__, "head_modes": ((1e5, 1.0, 0.02), (2e5, 0.5, 0.02))}), irr)
    assert stiff.stats[0]["std"] == pytest.approx(rigid_head.stats[0]["std"], rel=1e-5)
    assert stiff.stages.shape[1] == 4 and rigid_head.stages.shape[1] == 2


def test_zero_amplitudes_are_the_nominal_run_bit_for_bit():
    nominal = _run(CHAIN)
    zero = _run(PantographParams(**{**CHAIN.__dict__, "base_motion": BaseMotion(harmonics=((0.0, 2.0, 0.0),))}),
                Irregularity(harmonics=((0.0, 12.0, 0.0),), local=((50.0, 2.0, 0.0),)))
    assert np.array_equal(zero.force, nominal.force)
    assert np.array_equal(zero.height, nominal.height)
    assert np.array_equal(zero.stages, nominal.stages)


def test_a_batch_mixing_inputs_gives_each_variant_its_own_result():
    """In one modal batch a variant without base motion next to one with it is bit for bit
    its run alone (the kernel skips the zero base terms)."""
    prep = rigid.prepare(LINE, ModalParams(modes=5), 0.5, DT)
    run = RunParams(speed=SPEED, time_step=DT, element_length=0.5, window=(30.0, 70.0))
    moved = PantographParams(**{**CHAIN.__dict__, "base_motion": BaseMotion(harmonics=((5e-3, 2.0, 0.0),))})
    alone = modal.run_prepared(prep, [CHAIN], ContactParams(stiffness=KC), run)
    both = modal.run_variants(prep, [[CHAIN], [moved]], ContactParams(stiffness=KC), run)
    assert np.array_equal(both[0].force, alone.force)
    assert not np.array_equal(both[1].force, alone.force)


class PinnedStrip:
    """A collector strip as a uniform Euler-Bernoulli beam (mass mu l, length l) pinned at both
    ends to a rigid head body (mass m_b) on a spring k_h to ground, the contact at mid-span.
    With the body held its modes are phi_n = +-sin(n pi x / l), omega_n = (n pi / l)^2
    sqrt(EI / mu); the odd ones, scaled to 1 at mid-span, have modal mass m_n = mu l / 2 and
    participation Gamma_n = int mu phi_n / m_n = (-1)^((n-1)/2) 4 / (n pi), effective mass
    8 mu l / (n pi)^2 (these sum to mu l); the even ones are 0 at the contact and orthogonal to
    the body's motion, so they drop out. Exactly, the beam on its moving supports has the
    apparent mass M(omega) = mu (tan(beta l / 2) + tanh(beta l / 2)) / beta, beta^4 = mu omega^2 / EI
    (w = A cos(beta (x - l/2)) + B cosh(beta (x - l/2)) with w = y, w'' = 0 at the ends, integrated),
    and the natural frequencies are the roots of h(omega) = k_h - omega^2 (m_b + M(omega))."""

    strip, length, f1, body, kh = 4.0, 1.5, 100.0, 6.0, 1e4

    def __init__(self):
        self.mu = self.strip / self.length
        self.w1 = 2 * np.pi * self.f1
        self.EI = self.mu * (self.w1 * (self.length / np.pi) ** 2) ** 2

    def h(self, w, kept=None):
        """h(omega) exactly, or (kept: mode numbers) of the model with only those modes."""
        if kept is None:
            b = (self.mu * w * w / self.EI) ** 0.25
            M = self.mu * (np.tan(b * self.length / 2) + np.tanh(b * self.length / 2)) / b
        else:
            M = self.strip + sum(self.effective(n) * w * w / ((n * n * self.w1) ** 2 - w * w) for n in kept)
        return self.kh - w * w * (self.body + M)

    def effective(self, n):
        return 8 * self.strip / (n * np.pi) ** 2

    def mode(self, n, participation=True):
        gamma = (-1) ** ((n - 1) // 2) * 4 / (n * np.pi)
        return (n * n * self.f1, self.strip / 2, 0.0) + ((gamma,) if participation else ())

    def pantograph(self, kept, participation=True):
        return PantographParams(masses=(self.body + self.strip,), stiffness=(self.kh,), damping=(0.0,),
                                lift_force=100.0, head_modes=tuple(self.mode(n, participation) for n in kept))


@pytest.mark.parametrize("kept", [(1,), (1, 3)])
def test_head_modes_with_their_participation_give_the_pinned_strip_frequencies(kept):
    """The lumped head with the strip's first (or first two) modes against the exact roots.
    The model is the exact beam with the omitted modes' dynamic mass
    sum_omitted eff_n omega^2 / (omega_n^2 - omega^2) replaced by their static mass (they stay in
    the rigid part), so to first order each root is off by -(that mass) omega^2 / h'(omega), h'
    the model's: computed here, the error must be it within 20 % (the second-order terms;
    measured: within 0.4 %), and below 1e-3 of the frequency.
    Without the participation (Gamma = 1: the modal mass lumped at the contact) the coupled
    strip mode lands 8 % low (111.8 Hz against 121.7), ~500x the first-order error."""
    from scipy.optimize import brentq

    b = PinnedStrip()
    model = pantograph.natural_frequencies(b.pantograph(kept))
    assert model.size == 1 + len(kept)
    for f in model:
        w = 2 * np.pi * f
        exact = brentq(b.h, 0.98 * w, 1.02 * w) / (2 * np.pi)     # no mode of the held strip within 2 %
        d = 1e-6 * w
        slope = (b.h(w + d, kept) - b.h(w - d, kept)) / (2 * d)
        omitted = sum(b.effective(n) * w * w / ((n * n * b.w1) ** 2 - w * w) for n in range(1, 2001, 2) if n not in kept)
        first_order = -w * w * omitted / slope / (2 * np.pi)
        assert f - exact == pytest.approx(first_order, rel=0.2) and abs(first_order) < 1e-3 * f
    lumped = pantograph.natural_frequencies(b.pantograph(kept, participation=False))
    assert abs(lumped[1] - model[1]) > 0.05 * model[1]


def test_linear_form_of_a_chain_and_of_head_modes():
    f = pantograph.linear_form(CHAIN)
    assert np.array_equal(f.contact, [1.0, 0.0]) and np.array_equal(f.base_k, [0.0, 50.0])
    g = pantograph.linear_form(PantographParams(**{**CHAIN.__dict__, "head_modes": ((100.0, 1.0, 0.1),)}))
    assert g.size == 3 and np.array_equal(g.contact, [1.0, 0.0, 1.0])
    assert g.M[0, 0] == 7.2 and g.M[0, 2] == g.M[2, 2] == 1.0
    with pytest.raises(ValueError, match="rigid part"):
        pantograph.linear_form(PantographParams(**{**CHAIN.__dict__, "head_modes": ((100.0, 7.2, 0.1),)}))
    # a participation factor Gamma couples the mode by Gamma m; its effective mass Gamma^2 m counts
    h = pantograph.linear_form(PantographParams(**{**CHAIN.__dict__, "head_modes": ((100.0, 1.0, 0.1, -0.5),)}))
    assert h.M[0, 2] == h.M[2, 0] == -0.5 and h.M[2, 2] == 1.0 and h.K[2, 2] == g.K[2, 2]
    assert np.array_equal(pantograph.linear_form(PantographParams(**{**CHAIN.__dict__, "head_modes": (
        (100.0, 1.0, 0.1, 1.0),)})).M, g.M)          # Gamma = 1 is the default, bit for bit
    with pytest.raises(ValueError, match="rigid part"):
        pantograph.linear_form(PantographParams(**{**CHAIN.__dict__, "head_modes": ((100.0, 2.0, 0.1, 1.9),)}))


def test_random_realisation_has_its_rms_and_band():
    h = excitation.random_harmonics(2e-3, 1 / 50.0, 1 / 2.0, seed=7, exponent=2.0)
    a = np.array([x[0] for x in h])
    n = np.array([x[1] for x in h])
    assert np.sqrt(np.sum(a * a) / 2) == pytest.approx(2e-3, rel=1e-12)
    assert n.min() >= 1 / 50.0 and n.max() <= 1 / 2.0
    assert h == excitation.random_harmonics(2e-3, 1 / 50.0, 1 / 2.0, seed=7, exponent=2.0)
    # sampled over a long line, the realisation's rms is the given one (to the sampling's spread)
    x = np.arange(0.0, 20000.0, 0.25)
    dz = excitation.irregularity_at(Irregularity(harmonics=tuple((ai, 1 / ni, ph) for ai, ni, ph in h)), x)
    assert np.std(dz) == pytest.approx(2e-3, rel=0.05)
