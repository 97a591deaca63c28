"""Conductor-rail catenary: beam frequencies, Hertz contact, a pantograph run."""
import dataclasses

import numpy as np
import pytest

from solvers.modal import eigen as modal_eigen
from solvers import rigid
from solvers.params import ContactParams, HertzParams, ModalParams, PantographParams, RigidParams, RunParams

# profile 2220 mm2 / I 3.2e-6 m4 (aluminium) + 120 mm2 Cu-Ag wire: EI and mass per length
RAIL = RigidParams(n_spans=1, span_length=10.0, bending_stiffness=72e9 * 3.2e-6 + 120e9 * 1.15e-9,
                   linear_mass=2800 * 2.22e-3 + 9183 * 1.2e-4, rayleigh_alpha=0.69, rayleigh_beta=1.9e-4)
HZ = HertzParams(wire_radius=6.2e-3, wire_modulus=120e9, wire_poisson=0.3, strip_modulus=12.7e9,
                 strip_poisson=0.35, contact_length=0.035)
METRO = PantographParams(masses=(11.0, 10.0, 12.0), stiffness=(13300.0, 7540.0, 3500.0),
                         damping=(0.0, 0.0, 120.0), lift_force=120.0)


def frequencies(p, h, count):
    s = rigid.structure(p, h)
    w2, _ = modal_eigen.lowest_modes(s.K, s.M, n_modes=count)
    return np.sqrt(w2) / (2 * np.pi)


def test_single_span_is_the_simply_supported_beam():
    """f_i = (i pi / L)^2 sqrt(EI/m) / 2 pi; Hermite elements converge as h^4: 0.25 m elements
    put the 5th mode (wavelength 4 m) within 1e-4."""
    np.testing.assert_allclose(frequencies(RAIL, 0.25, 5), rigid.span_frequencies(RAIL, 5), rtol=1e-4)


def test_continuous_beam_on_rigid_hangers_keeps_the_span_mode():
    """Over equal spans on rigid pins the lowest mode alternates sign span by span, with zero
    moment at the pins: each span is then exactly simply supported."""
    p = dataclasses.replace(RAIL, n_spans=6)
    f = frequencies(p, 0.25, 6)
    assert f[0] == pytest.approx(rigid.span_frequencies(p, 1)[0], rel=1e-5)
    assert np.all(f[1:] > f[0])                # the other modes of the group are stiffer


def test_elastic_hangers_and_their_masses_lower_the_frequencies():
    p = dataclasses.replace(RAIL, n_spans=6)
    soft = dataclasses.replace(p, hanger_stiffness=1e5, hanger_mass=5.0)
    assert frequencies(soft, 0.5, 1)[0] < frequencies(p, 0.5, 1)[0]


def test_hertz_pressure_integrates_to_the_force():
    """Elliptic line-contact pressure p0 sqrt(1 - x^2/a^2) over the width 2a and length L is F."""
    F = np.array([50.0, 120.0, 300.0])
    a, p0 = rigid.hertz(F, HZ)
    np.testing.assert_allclose(np.pi / 2 * a * p0 * HZ.contact_length, F, rtol=1e-12)
    E_star = 1 / ((1 - 0.3**2) / 120e9 + (1 - 0.35**2) / 12.7e9)
    np.testing.assert_allclose(a, np.sqrt(4 * F * HZ.wire_radius / (np.pi * E_star * HZ.contact_length)))
    assert np.all(np.diff(a) > 0) and rigid.hertz(np.array([-5.0]), HZ)[0][0] == 0.0


def test_metro_pantograph_on_the_rail():
    """At 60 km/h the force follows the rail's gravity sag and the hanger spacing; the mean is
    the uplift minus the base-spring term over whole spans (1 % of the uplift, as for FE)."""
    p = dataclasses.replace(RAIL, n_spans=12, hanger_stiffness=5e6, hanger_mass=3.0)
    r = RunParams(speed=60 / 3.6, time_step=1e-3, element_length=0.25, window=(30.0, 90.0))
    res = rigid.simulate(p, HZ, [METRO], ContactParams(), r, ModalParams(cutoff_hz=200.0), cache_dir=None)
    st = res.stats[0]
    sel = (res.x[0] >= 30.0) & (res.x[0] <= 90.0)
    base = METRO.stiffness[-1] * res.stages[0, -1, sel].mean()
    assert abs(res.force[0, sel].mean() - (METRO.lift_force - base)) < 0.01 * METRO.lift_force
    assert st["std"] > 0 and st["hertz_p0_max_mpa"] > st["hertz_p0_mean_mpa"] > 0
    assert res.info["modes"] < 200                         # a modal model, not a full one
