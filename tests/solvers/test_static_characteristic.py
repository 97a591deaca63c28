"""The pantograph's static characteristic F(h) = F(h0) - k_s (h - h0) (solvers.step.pantograph)."""
from __future__ import annotations

import numpy as np
import pytest

from solvers.step.pantograph import chain_matrix, linear_form, static_force, static_stiffness
from solvers.params import PantographParams


def _chain(stiffness, modes=()):
    n = len(stiffness)
    return PantographParams(masses=(7.94, 8.22, 5.90)[:n], stiffness=tuple(stiffness), damping=(0.0,) * n,
                            lift_force=80.0, head_modes=tuple(modes))


def test_two_and_three_mass_chains_by_hand():
    # springs in series, by hand: 1 / (1/6650 + 1/74) = 6650 * 74 / 6724 = 492100 / 6724 N/m
    assert static_stiffness(_chain((6650.0, 74.0))) == pytest.approx(492100.0 / 6724.0, rel=1e-14)
    # seed 004's bound-sitting optimum k3, k2, k1 = 14000, 8000, 200 N/m: 1 / (1/14000 + 1/8000 + 1/200)
    # = 1 / (4/56000 + 7/56000 + 280/56000) = 56000 / 291 N/m = 192.44 N/m, i.e. 19.2 N per 0.1 m
    p = _chain((14000.0, 8000.0, 200.0))
    assert static_stiffness(p) == pytest.approx(56000.0 / 291.0, rel=1e-14)
    assert static_force(p, 80.0, [-0.1, 0.0, 0.1]) == pytest.approx([80.0 + 5600.0 / 291.0, 80.0,
                                                                     80.0 - 5600.0 / 291.0], rel=1e-14)
    # a zero spring lets the chain above it float at constant force: a flat characteristic
    assert static_stiffness(_chain((14000.0, 8000.0, 0.0))) == 0.0
    assert static_force(_chain((6650.0, 0.0)), 70.0, 0.3) == 70.0


@pytest.mark.parametrize("lift_on", [0, 1, 2])
def test_equal_to_a_static_solve_wherever_the_lift_force_acts(lift_on):
    """Statics of the chain with the contact point held at height h: K z + F_c e_0 = F_lift e_j + p0,
    z_0 = h (unknowns z, F_c), solved for two heights; dF_c/dh = -k_s whatever j and the preloads."""
    k = (14000.0, 8000.0, 200.0)
    K = chain_matrix(k)
    p0 = np.array([-7.94, -8.22, -5.90]) * 9.81 + np.array([3.0, -1.0, 2.0])   # gravity + some preload
    e = np.eye(3)

    def contact_force(h):
        A = np.zeros((4, 4))
        A[:3, :3], A[:3, 3], A[3, 0] = K, e[0], 1.0
        return np.linalg.solve(A, np.r_[120.0 * e[lift_on] + p0, h])[3]

    slope = (contact_force(0.2) - contact_force(-0.2)) / 0.4
    # the bordered solve is exact up to rounding of a 4 x 4 system with entries ~1e4
    assert slope == pytest.approx(-static_stiffness(_chain(k)), rel=1e-10)


def test_head_mode_is_a_spring_in_series_and_matches_the_linear_form():
    """With a head mode (strip on springs) the compliance gains 1 / (m (2 pi f)^2); the general
    1 / (c . K^-1 c) of the linear form (non-singular K) gives the same number."""
    mode = (60.0, 1.5, 0.05)     # 60 Hz, 1.5 kg, 5 %
    p = _chain((14000.0, 8000.0, 200.0), [mode])
    k_mode = 1.5 * (2 * np.pi * 60.0) ** 2
    assert static_stiffness(p) == pytest.approx(1.0 / (291.0 / 56000.0 + 1.0 / k_mode), rel=1e-14)
    f = linear_form(p)
    assert static_stiffness(p) == pytest.approx(1.0 / (f.contact @ np.linalg.solve(f.K, f.contact)), rel=1e-12)
