"""The Newmark scheme's constants, shared by the FE and modal kernels and the pantographs."""
from __future__ import annotations

import numba as nb


@nb.njit(cache=True)
def newmark_constants(dt, beta, gamma):
    """a0..a5 of the Newmark scheme: u'' = a0 (u - u_n) - a2 u'_n - a3 u''_n and
    u' = a1 (u - u_n) - a4 u'_n - a5 u''_n at the end of a step."""
    return (1.0 / (beta * dt * dt), gamma / (beta * dt), 1.0 / (beta * dt), 1.0 / (2.0 * beta) - 1.0,
            gamma / beta - 1.0, dt / 2.0 * (gamma / beta - 2.0))
