"""Pantograph-wire contact, shared by every time-stepping kernel (numba, serial, cached):
where the contact point is on the contact wire, the contact law, and the complementarity
test the active-set loop (``solvers.step.active_set``) applies to each contact after a solve.

Two laws: penalty, F = K d, and Hunt-Crossley / Lankarani-Nikravesh, F = K d^n (1 + D d'),
D = 3 (1 - e^2) / (4 v_imp), d the penetration and d' its rate over the step.
"""
from __future__ import annotations

from typing import NamedTuple

import numba as nb

PENALTY, HUNT_CROSSLEY = 0, 1


class ContactLaw(NamedTuple):
    """The contact law as the kernels take it: ``law`` (PENALTY or HUNT_CROSSLEY), stiffness
    ``kc``, exponent ``expo``, ``restitution`` and the floor ``v_min`` on the impact velocity."""

    law: int
    kc: float
    expo: float
    restitution: float
    v_min: float


def contact_law(c) -> ContactLaw:
    """The kernels' contact law from ``params.ContactParams``."""
    return ContactLaw(PENALTY if c.law == "penalty" else HUNT_CROSSLEY, float(c.stiffness), float(c.exponent),
                      float(c.restitution), float(c.min_impact_velocity))


@nb.njit(cache=True)
def locate(xp, cw_x, e, w):
    """Contact-wire element holding xp, searching forward from e; Hermite weights into w."""
    while e < cw_x.size - 2 and cw_x[e + 1] <= xp:
        e += 1
    le = cw_x[e + 1] - cw_x[e]
    xi = (xp - cw_x[e]) / le
    w[0] = 1.0 - 3.0 * xi * xi + 2.0 * xi ** 3
    w[1] = le * (xi - 2.0 * xi * xi + xi ** 3)
    w[2] = 3.0 * xi * xi - 2.0 * xi ** 3
    w[3] = le * (-xi * xi + xi ** 3)
    return e


@nb.njit(cache=True, inline="always")
def contact_element(i, t, line, x, rows, w0, t0, elem, nw, nrow, z0):
    """Pantograph i at time t (``line``: ``timestep.Line``): False where it is not on the line;
    else its contact-wire element (``elem[i]``, searched forward among the nodes ``x``), the
    Hermite weights ``nw[i]`` of its point, the wire's rows of the element's four DOFs
    ``nrow[i]`` (``rows`` (n, 2): each node's displacement and rotation row, -1 fixed) and the
    static height ``z0[i]`` there (``w0``, ``t0``: each node's static height and slope)."""
    xp = line.x_start[i] + line.speed * t
    if not (xp >= 0.0 and xp <= line.x_end):
        return False
    e = locate(xp, x, elem[i], nw[i])
    elem[i] = e
    nrow[i, 0] = rows[e, 0]
    nrow[i, 1] = rows[e, 1]
    nrow[i, 2] = rows[e + 1, 0]
    nrow[i, 3] = rows[e + 1, 1]
    z0[i] = nw[i, 0] * w0[e] + nw[i, 1] * t0[e] + nw[i, 2] * w0[e + 1] + nw[i, 3] * t0[e + 1]
    return True


@nb.njit(cache=True)
def static_penetration(law, kc, expo, force):
    """Penetration at which the law carries ``force`` at rest (the reference state)."""
    if law == PENALTY:
        return force / kc
    return (force / kc) ** (1.0 / expo)


@nb.njit(cache=True)
def _contact_law(law, kc, expo, delta, ddelta, damp):
    """Force and tangent d F / d delta (the velocity term included through ``damp``)."""
    if delta <= 0.0:
        return 0.0, 0.0
    if law == PENALTY:
        return kc * delta, kc
    # Hunt-Crossley / Lankarani-Nikravesh: K d^n (1 + D d'), d' = penetration_rate(d, d_n, dt)
    dn = kc * delta ** expo
    fac = 1.0 + damp[0] * ddelta
    if fac <= 0.0:
        return 0.0, 0.0
    tangent = kc * expo * delta ** (expo - 1.0) * fac + dn * damp[0] * damp[1]
    return dn * fac, max(tangent, 1e-6 * kc)


@nb.njit(cache=True)
def hc_damping(restitution, v_imp):
    """Hunt-Crossley / Lankarani-Nikravesh damping factor 3 (1 - e^2) / (4 v_imp) [s/m]."""
    return 3.0 * (1.0 - restitution * restitution) / (4.0 * v_imp)


@nb.njit(cache=True)
def penetration_rate(delta, delta_prev, dt):
    """Rate of the contact penetration over a step, for the Hunt-Crossley damping term and
    the impact velocity: a backward difference. (The trapezoidal rate of the Newmark scheme,
    2 (d - d_n)/dt - d'_n, has a pole at -1: any kink in the penetration left an alternating
    +-component that never decayed, +-2 m/s for a 1 mm jump at dt = 1 ms, and it clipped the
    force of a persistent contact; docs/FINDINGS.md, seed 003.)"""
    return (delta - delta_prev) / dt


@nb.njit(cache=True)
def contact_pushes(law, gap, delta_prev, dt, dampc):
    """Whether the contact law gives a positive force at penetration ``gap``: any penetration
    for the penalty law; for Hunt-Crossley also a positive factor 1 + D d' (``dampc`` = D):
    a penetration that shrinks faster than 1/D carries no force (the law clips it), exactly
    as ``_contact_law`` evaluates it."""
    if gap <= 0.0:
        return False
    if law == PENALTY:
        return True
    return 1.0 + dampc * penetration_rate(gap, delta_prev, dt) > 0.0


@nb.njit(cache=True)
def contact_check(law, closed, own, gap, lin, pushes):
    """Complementarity check of one contact after a solve, given its force ``own``, the
    penetration ``gap`` it leaves and whether the law pushes there (``contact_pushes``): a
    closed contact must push (a positive law force at a positive penetration), an open one
    must leave a penetration at which the law would not push; a closed Hunt-Crossley contact
    is re-linearised at the new penetration until it stops moving. Returns (closed,
    linearisation point, changed).

    The criterion is the law's force, not the geometric penetration alone: a Hunt-Crossley
    contact whose penetration shrinks faster than the law allows is penetrating with zero
    force. Closing it on ``gap > 0`` gave a zero-force row whose solved force was +-round-off,
    and a negative one opened it again: the loop cycled open/closed to the iteration cap
    (107 of 7500 steps, seed 003 at a 0.01 m/s impact-velocity floor). The law's force is
    nondecreasing in the penetration, so "it pushes at the penetration the contact leaves
    open" decides the active set uniquely, and on the pushing side the law is convex: Newton
    started there (at the open gap) converges monotonically."""
    if closed:
        if own < 0.0 or not pushes:
            return False, lin, True
        if law != PENALTY and abs(gap - lin) > 1e-10 * (1.0 + abs(gap)):
            return True, gap, True
        return True, lin, False
    if pushes:
        return True, gap, True
    return False, lin, False


@nb.njit(cache=True)
def contact_row(law, kc, expo, restitution, v_imp, dt, dlin, delta_prev, damp):
    """(diagonal term, right-hand side) of a closed contact's row, the law linearised at dlin
    (exact for the penalty law; Newton for Hunt-Crossley)."""
    damp[0] = hc_damping(restitution, v_imp)
    damp[1] = 1.0 / dt   # d(rate)/d(delta)
    dd = penetration_rate(dlin, delta_prev, dt)
    f0, tg = _contact_law(law, kc, expo, max(dlin, 1e-12), dd, damp)
    if tg <= 0.0:   # separating faster than the damping law allows: no force
        tg = 1e-9 * kc
    return 1.0 / tg, -dlin + f0 / tg


@nb.njit(cache=True)
def contact_advance(i, dnew, delta_prev, v_imp, dlin, delta0, dt, v_min):
    """End of a step for contact i, which left penetration ``dnew``: the impact velocity of a
    new contact (at least ``v_min``), the previous penetration, and the next step's
    linearisation point (this penetration, or the static one where the contact is open)."""
    if delta_prev[i] <= 0.0 and dnew > 0.0:
        v_imp[i] = max(abs(penetration_rate(dnew, delta_prev[i], dt)), v_min)
    delta_prev[i] = dnew
    dlin[i] = dnew if dnew > 0.0 else delta0[i]
