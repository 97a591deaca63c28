import dataclasses

import numpy as np
import pytest

from solvers.fe.assembly import CW, MW
from solvers.params import StitchParams, WireParams
from solvers.fe.statics import build, design_height, elasticity, static_uplift

from cases import EN50318, SMALL


def test_contact_wire_at_design_height_at_every_dropper():
    for presag in (0.0, 0.04):
        p = dataclasses.replace(SMALL, presag=presag)
        m, st = build(p, 0.5)
        x = m.layout.dropper_x
        w = np.interp(x, m.cw_x, st.cw_w)
        np.testing.assert_allclose(w, design_height(p, x), atol=1e-12)


def test_dropper_forces_carry_the_contact_wire_weight():
    """Vertical equilibrium of the CW: droppers + steady arms + ends carry its weight (the ends'
    share is the reaction of the pinned wire ends, the rest of the static field)."""
    m, st = build(EN50318, 0.5)
    p = EN50318
    weight = 9.81 * (p.length * p.contact.linear_mass
                     + p.dropper_positions.__len__() * p.n_spans * p.clamp_mass_contact
                     + (p.n_spans - 1) * p.steady_arm_mass)
    # an interior span is symmetric and carries one span of weight through its droppers
    F = st.dropper_force.reshape(p.n_spans, -1)
    np.testing.assert_allclose(F[5], F[5][::-1], rtol=1e-6)
    carried = F.sum() + st.support_force.sum()
    assert carried < weight and carried > 0.95 * weight   # the two end bays (5 m each) go to the wire ends
    assert np.all(st.dropper_length > 0) and np.all(st.dropper_length < p.encumbrance)


def test_steady_arm_holds_the_contact_wire_at_its_design_height():
    """The registration point: the static CW is at its design height at every steady arm, and the
    arm's reaction is its own weight plus half of each neighbouring dropper bay of wire (a taut
    string through three level points shares each bay's weight equally between its ends)."""
    p = dataclasses.replace(EN50318, presag=0.04)
    m, st = build(p, 0.5)
    w = np.interp(m.support_x, m.cw_x, st.cw_w)
    np.testing.assert_allclose(w, design_height(p, m.support_x), atol=1e-12)
    m, st = build(EN50318, 0.5)
    bays = EN50318.dropper_positions[0] + (EN50318.span_length - EN50318.dropper_positions[-1])
    expected = 9.81 * (EN50318.steady_arm_mass + EN50318.contact.linear_mass * bays / 2)
    # 1 %: the CW's bending boundary layer sqrt(EI/T) ~ 0.1 m is 2 % of a 5 m bay, shared by both ends
    np.testing.assert_allclose(st.support_force, expected, rtol=0.01)


def test_contact_wire_hangs_free_at_the_support_without_registration():
    """holds_design_height off: the CW between the two droppers around a support is a taut string
    of span L_b carrying its weight and the steady arm: sag q L_b^2 / (8 T) + P L_b / (4 T)."""
    p = dataclasses.replace(EN50318, steady_arm_holds_height=False)
    m, st = build(p, 0.5)
    bay = p.dropper_positions[0] + (p.span_length - p.dropper_positions[-1])
    T = p.contact.tension
    sag = 9.81 * p.contact.linear_mass * bay**2 / (8 * T) + 9.81 * p.steady_arm_mass * bay / (4 * T)
    w = np.interp(m.support_x, m.cw_x, st.cw_w)
    # 5 %: EI stiffens the wire over its boundary layer sqrt(EI/T) ~ 0.1 m at both bay ends and
    # at the steady arm's point load (~3 x 0.1 m against a 10 m bay)
    np.testing.assert_allclose(-w, sag, rtol=0.05)
    assert np.all(st.support_force == 0.0)


def test_messenger_sag_matches_cable_formula():
    """Mid-span sag of the messenger ~ q L^2 / (8 T) with q the distributed MW + CW weight."""
    m, st = build(EN50318, 0.5)
    p = EN50318
    x = m.wire_x[MW]
    w = np.where(m.wire_w[MW] >= 0, st.u[np.maximum(m.wire_w[MW], 0)], 0.0)
    mid = 5 * p.span_length + p.span_length / 2
    sag = -np.interp(mid, x, w)
    bays = p.dropper_positions[0] + (p.span_length - p.dropper_positions[-1])
    cw_on_droppers = (p.span_length - bays / 2) / p.span_length   # the steady arms carry half of each end bay
    q = 9.81 * (p.contact.linear_mass * cw_on_droppers + p.messenger.linear_mass
                + len(p.dropper_positions) * (p.clamp_mass_contact + p.clamp_mass_messenger) / p.span_length)
    est = q * p.span_length**2 / (8 * p.messenger.tension)
    assert abs(sag - est) < 0.05 * est   # droppers are discrete loads: a few % from the smeared formula


def test_elasticity_is_symmetric_and_largest_mid_span():
    m, st = build(EN50318, 0.5)
    x0 = 5 * 60.0
    e = elasticity(m, st, x0 + np.array([0.0, 15.0, 30.0, 45.0, 60.0]))
    assert abs(e[1] - e[3]) < 0.02 * e[1]
    assert e[2] > e[0] and e[2] > e[1]
    assert 2e-4 < e[2] < 1e-3      # mid-span elasticity of simple catenaries: 0.2 - 1 mm/N


def test_mid_span_elasticity_matches_the_independent_implementation():
    """EN 50318:2002 reference catenary (REFERENCE_CASES.md section 2), 1 N at mid-span of a
    middle span: an independent implementation (the one REFERENCE_CASES.md section 2 describes:
    linear FE about the static state, Hermite beams of 0.25 m, droppers 1e5 N/m, rigid messenger
    supports) gives 0.458 mm/N. That figure comes with the issue (issue 11), quoted to three
    digits; it is not printed in REFERENCE_CASES.md or in a paper, so it is as sure as that
    unpublished implementation [L], not a standard's value.

    Compared at the same element length (0.25 m), what still differs between the two:
    - the quoted value's rounding to three digits: +-0.0005 mm/N, the tolerance used here;
    - wire ends: pinned here, "fixed" there (whether the rotations are held is not said): an
      end moment decays over sqrt(EI/T) ~ 0.1 m, and the ends are 270 m from the point loaded;
    - clamp, steady-arm masses and the registration condition (steady arm at design height):
      they enter the static state as constant forces, not the stiffness, so not the
      elasticity (docs/VALIDATION.md).
    At the default 0.5 m elements the figure is 0.4572 mm/N (docs/VALIDATION.md: 0.457), the
    Hermite discretisation of the bending boundary layers at the droppers being 0.08 % coarser."""
    m, st = build(EN50318, 0.25)
    e = elasticity(m, st, np.array([5 * 60.0 + 30.0, 4 * 60.0 + 30.0]))
    assert abs(e[0] - 0.458e-3) <= 0.0005e-3, e[0] * 1e3
    assert abs(e[1] - e[0]) < 1e-12          # the two middle spans are mirror images


def test_large_static_force_slackens_droppers_and_is_nonlinear():
    m, st = build(EN50318, 0.5)
    x0 = 5 * 60.0 + 30.0
    small, _ = static_uplift(m, st, x0, 1.0)
    big, u = static_uplift(m, st, x0, 500.0)
    tension = st.dropper_force + m.dropper_k * (u[m.dropper_top] - u[m.dropper_cw])
    assert np.count_nonzero(tension < 0) >= 1      # 500 N exceeds the ~88 N dropper preload
    assert big / 500.0 > small * 1.05              # slack droppers make the wire softer


def test_stitched_catenary_builds():
    p = dataclasses.replace(
        SMALL, stitch=StitchParams(WireParams(3500.0, 0.31, 10.0), 12.0))
    m, st = build(p, 0.5)
    assert m.layout.dropper_on_stitch.sum() == 2 * 2   # two interior supports, 3 m droppers each side
    assert np.all(st.dropper_length > 0)


def test_unrealisable_presag_is_reported():
    p = dataclasses.replace(SMALL, presag=0.4)
    with pytest.raises(ValueError, match="dropper"):
        build(p, 0.5)
