"""The Newmark scheme's constants, shared by the FE and modal kernels and the pantographs."""
from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np


class Stepping(NamedTuple):
    """The time stepping of a run: step ``dt`` [s], ``nsteps``, Newmark ``beta`` and ``gamma``,
    and the cap ``max_iter`` on a step's active-set / Newton iterations."""

    dt: float
    nsteps: int
    beta: float
    gamma: float
    max_iter: int


class Line(NamedTuple):
    """Where the pantographs run: start positions ``x_start`` (P) [m] at t = 0, ``speed``
    [m/s], the line's end ``x_end`` [m] and the contact wire's height offset ``irr``
    (P, nsteps + 1) at each step's contact point ((P, 0): none)."""

    x_start: np.ndarray
    speed: float
    x_end: float
    irr: np.ndarray


@nb.njit(cache=True)
def newmark_constants(dt, beta, gamma):
    """a0..a5 of the Newmark scheme: u'' = a0 (u - u_n) - a2 u'_n - a3 u''_n and
    u' = a1 (u - u_n) - a4 u'_n - a5 u''_n at the end of a step."""
    return (1.0 / (beta * dt * dt), gamma / (beta * dt), 1.0 / (beta * dt), 1.0 / (2.0 * beta) - 1.0,
            gamma / beta - 1.0, dt / 2.0 * (gamma / beta - 2.0))
