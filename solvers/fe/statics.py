"""Initial configuration and static elasticity.

The contact wire is held at its design shape (level, or a parabolic pre-sag) at every
dropper and, by default, at every steady arm (the registration point, where the design
height is set on a real line): the dropper forces and the steady arms' vertical reactions are
the unknowns of a static solve of the contact wire under gravity, and the messenger (and
stitch wire) then carries the dropper forces. Dropper lengths follow from the two static
shapes, so nothing about the initial state is assumed. A steady arm's static reaction is a
constant force (its inclination under the registration pull); it adds no vertical stiffness.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .assembly import FEAssembly, assemble
from ..params import CatenaryParams


@dataclass
class StaticState:
    u: np.ndarray                # static displacement of every DOF from the straight wires [m]
    dropper_force: np.ndarray    # tension of each dropper [N]
    support_force: np.ndarray    # upward static reaction of each steady arm (interior supports) [N]
    dropper_length: np.ndarray   # [m]
    cw_w: np.ndarray             # static CW height at each CW node (fixed nodes included) [m]
    cw_t: np.ndarray             # static CW slope at each CW node [-]
    # wall time [s] of building this state (``settle``): "assembly" (every ``make``) and
    # "statics" (every static solve); a profile, not part of the state
    phase_s: dict = field(default_factory=dict, compare=False, repr=False)


def design_height(p: CatenaryParams, x: np.ndarray) -> np.ndarray:
    xi = np.mod(x, p.span_length) / p.span_length
    return -p.presag * 4.0 * xi * (1.0 - xi)


def _solve_static(m: FEAssembly) -> StaticState:
    p = m.params
    cw_dofs = np.concatenate([m.cw_w[m.cw_w >= 0], m.cw_t])
    is_cw = np.zeros(m.n, bool)
    is_cw[cw_dofs] = True
    C = np.flatnonzero(is_cw)
    R = np.flatnonzero(~is_cw)
    pos = -np.ones(m.n, int)
    pos[C] = np.arange(C.size)
    K = m.K_wires.tocsc()
    lu_c = spla.splu(K[C][:, C].tocsc())
    nd = m.dropper_cw.size
    held, held_x = m.dropper_cw, m.layout.dropper_x
    if p.steady_arm_holds_height:
        held, held_x = np.concatenate([held, m.support_cw]), np.concatenate([held_x, m.support_x])
    B = np.zeros((C.size, held.size))
    B[pos[held], np.arange(held.size)] = 1.0
    X = lu_c.solve(B)
    y = lu_c.solve(m.f_gravity[C])
    target = design_height(p, held_x)
    # B^T X and B^T y pick the held DOFs' rows (B is one-hot): gathered, not multiplied
    # (the same numbers: a product by 1 plus exact zeros; a dense product on a busy
    # multithreaded BLAS took up to 70 ms of the statics)
    rows = pos[held]
    R_all = np.linalg.solve(X[rows], target - y[rows])
    u = np.zeros(m.n)
    u[C] = y + X @ R_all
    F = R_all[:nd]
    support_force = R_all[nd:] if p.steady_arm_holds_height else np.zeros(m.support_cw.size)
    rhs = m.f_gravity.copy()
    top = m.dropper_top
    np.add.at(rhs, top[top >= 0], -F[top >= 0])
    u[R] = spla.splu(K[R][:, R].tocsc()).solve(rhs[R])
    if np.any(F <= 0):
        j = int(np.argmin(F))
        raise ValueError(
            f"dropper at x = {m.layout.dropper_x[j]:.2f} m would push ({F[j]:.1f} N) to hold the "
            "design contact-wire shape: the geometry is not realisable with tension-only droppers")
    top_u = np.where(top >= 0, u[np.maximum(top, 0)], 0.0)
    length = p.encumbrance + top_u - u[m.dropper_cw]
    if np.any(length <= 0):
        j = int(np.argmin(length))
        raise ValueError(f"dropper at x = {m.layout.dropper_x[j]:.2f} m has non-positive length "
                         f"{length[j]:.3f} m: increase the encumbrance or the messenger tension")
    cw_w = np.where(m.cw_w >= 0, u[np.maximum(m.cw_w, 0)], 0.0)
    return StaticState(u=u, dropper_force=F, support_force=support_force, dropper_length=length,
                       cw_w=cw_w, cw_t=u[m.cw_t])


def settle(p: CatenaryParams, make, iterations: int = 4):
    """(model, static state, extra) at the fixed point of assembly and statics. Dropper
    lengths enter the dropper mass and (for EA-defined droppers) the stiffness, so
    ``make(dropper_lengths or None) -> (FEAssembly, extra)`` and the static solve are iterated
    until the lengths stop moving (1 um); with massless fixed-stiffness droppers once is exact."""
    clock = {"assembly": 0.0, "statics": 0.0}

    def timed(key, f, *a):
        t = time.perf_counter()
        out = f(*a)
        clock[key] += time.perf_counter() - t
        return out

    m, extra = timed("assembly", make, None)
    st = timed("statics", _solve_static, m)
    if not (p.dropper_linear_mass == 0.0 and p.dropper_stiffness is not None):
        for _ in range(iterations):
            m, extra = timed("assembly", make, st.dropper_length)
            new = timed("statics", _solve_static, m)
            done = np.max(np.abs(new.dropper_length - st.dropper_length)) < 1e-6
            st = new
            if done:
                break
    st.phase_s = clock
    return m, st, extra


def build(p: CatenaryParams, element_length: float, iterations: int = 4) -> tuple[FEAssembly, StaticState]:
    """Assemble and find the static state (``settle``)."""
    m, st, _ = settle(p, lambda lengths: (assemble(p, element_length, dropper_lengths=lengths), None), iterations)
    return m, st


@lru_cache(maxsize=8)
def built(p: CatenaryParams, element_length: float) -> tuple[FEAssembly, StaticState]:
    """``build``, cached: the FE and modal solvers and the commands share one model per
    catenary and element length."""
    return build(p, element_length)


def static_uplift(m: FEAssembly, st: StaticState, x: float, force: float) -> tuple[float, np.ndarray]:
    """Uplift [m] of the contact wire at x under a static upward force [N], with droppers that
    slacken (nonlinear, solved by active set); returns (uplift at x, displacement field)."""
    dofs, N = m.cw_shape_vector(x)
    f = np.zeros(m.n)
    f[dofs] += force * N
    top, cw, k = m.dropper_top, m.dropper_cw, m.dropper_k
    slack = np.zeros(cw.size, bool)
    for _ in range(100):
        Kmod = m.K.tolil()
        rhs = f.copy()
        for j in np.flatnonzero(slack):
            a, b = cw[j], top[j]
            Kmod[a, a] -= k[j]
            rhs[a] -= st.dropper_force[j]  # the slack dropper no longer holds the CW up
            if b >= 0:
                Kmod[b, b] -= k[j]
                Kmod[a, b] += k[j]
                Kmod[b, a] += k[j]
                rhs[b] += st.dropper_force[j]  # ... nor pulls the messenger down
        u = spla.spsolve(sp.csc_matrix(Kmod), rhs)
        ext = np.where(top >= 0, u[np.maximum(top, 0)], 0.0) - u[cw]
        tension = st.dropper_force + k * ext
        new = tension < 0
        if np.array_equal(new, slack):
            break
        slack = new
    return float(N @ u[dofs]), u


def elasticity(m: FEAssembly, st: StaticState, x: np.ndarray, force: float = 1.0) -> np.ndarray:
    """Static elasticity [m/N] of the contact wire at the points x (uplift per newton)."""
    return np.array([static_uplift(m, st, float(xi), force)[0] / force for xi in x])
