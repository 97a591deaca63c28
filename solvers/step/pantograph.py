"""Pantographs as general linear forms, and the lumped-mass chain that builds one (head
first; element i links mass i to mass i+1, the last one to the car body).

Every kernel sees a pantograph only as its linear form (``LinearForm``): mass, damping and
stiffness matrices M, C, K of its coordinates z, a contact vector c (the contact point's
height is c . z) and the base vectors k_b, c_b (the force of the car body's prescribed
motion z_b on the coordinates is k_b z_b + c_b z_b'). Reference state: the pantograph at
rest in static contact, contact force = total lift force; the constant lift force and the static
preloads balance there, so in displacements from that state

    M z'' + C z' + K z = (F_lift - F_c) c + k_b z_b + c_b z_b'

whichever mass the lift force acts on (the forces are constant at constant speed). A new
pantograph model (two strips, a multibody linearisation) is one builder of a ``LinearForm``,
registered by name (``register``; ``PantographParams.model`` picks it, its own parameters in
``PantographParams.parameters``); ``linear_form`` builds any registered model's form.

The built-in model "lumped" (``lumped_form``) is the lumped chain (c = e_head, the base on the
lowest stage) with the collector head's elastic modes (``head_modes``) appended as coordinates
after the chain's. ``pantograph_arrays`` gives every kernel the Newmark step matrices and the
base excitation per step of a set of pantographs (``PantographArrays``); ``pantograph_predict``
and ``pantograph_correct`` are the two halves of a step (numba).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, NamedTuple, Optional

import numba as nb
import numpy as np

from . import excitation
from ..params import PantographParams


def chain_matrix(values) -> np.ndarray:
    """Stiffness (or damping) matrix of a chain whose last element goes to ground."""
    s = len(values)
    A = np.zeros((s, s))
    for i, k in enumerate(values):
        A[i, i] += k
        if i + 1 < s:
            A[i + 1, i + 1] += k
            A[i, i + 1] -= k
            A[i + 1, i] -= k
    return A


@dataclass(frozen=True)
class LinearForm:
    """M z'' + C z' + K z = (F_lift - F_c) contact + base_k z_b + base_c z_b' (module docstring)."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    contact: np.ndarray
    base_k: np.ndarray
    base_c: np.ndarray

    @property
    def size(self) -> int:
        return self.M.shape[0]


def chain_form(p: PantographParams) -> LinearForm:
    """The lumped chain alone: diagonal masses, chain stiffness and damping, contact on the
    head (DOF 0), the car body under the lowest stage's spring and damper."""
    s = p.n
    c = np.zeros(s)
    c[0] = 1.0
    kb = np.zeros(s)
    cb = np.zeros(s)
    kb[-1] = p.stiffness[-1]
    cb[-1] = p.damping[-1]
    return LinearForm(np.diag(p.masses).astype(float), chain_matrix(p.damping), chain_matrix(p.stiffness), c, kb, cb)


def lumped_form(p: PantographParams) -> LinearForm:
    """The chain with the head's elastic modes appended (coordinates s .. s + n - 1).

    The head's vertical displacement is z_head (the head body's rigid translation) plus
    sum phi_k(x) q_k, the modes phi_k taken with the head body held and scaled to
    phi_k(x_c) = 1 at the contact point, so the contact point's height is z_head + sum q_k.
    With rho the head's mass density, the kinetic energy
    (1/2) int rho (z_h' + sum phi_k q_k')^2 gives M[h, h] = m_h = int rho (the head's total
    mass, masses[0]), M[q_k, q_k] = m_k = int rho phi_k^2 (the modal mass), M[q_j, q_k] = 0
    (held-body modes are mass-orthogonal) and M[h, q_k] = M[q_k, h] = L_k = int rho phi_k
    = Gamma_k m_k, Gamma_k the participation factor (mode k = (f_k, m_k, zeta_k[, Gamma_k]),
    Gamma_k = 1 when not given: the mode's mass lumped at the contact point, a strip mass on a
    spring on the head body). K[q_k, q_k] = m_k (2 pi f_k)^2, C[q_k, q_k] = 2 zeta_k m_k 2 pi f_k;
    a rigid translation strains nothing, so K and C do not couple z_head and q_k. M is positive
    definite iff the rigid part m_h - sum Gamma_k^2 m_k (the total less the modes' effective
    masses L_k^2 / m_k) is positive. Stiff modes (f_k -> inf) leave a rigid head of mass m_h."""
    base = chain_form(p)
    if not p.head_modes:
        return base
    s, n = p.n, len(p.head_modes)
    N = s + n
    M, C, K = (np.zeros((N, N)) for _ in range(3))
    M[:s, :s], C[:s, :s], K[:s, :s] = base.M, base.C, base.K
    c = np.zeros(N)
    c[0] = 1.0
    effective = 0.0
    for k, (f, m, zeta, *part) in enumerate(p.head_modes):
        q = s + k
        w = 2.0 * np.pi * f
        gamma = part[0] if part else 1.0
        M[0, q] = M[q, 0] = gamma * m
        M[q, q] = m
        K[q, q] = m * w * w
        C[q, q] = 2.0 * zeta * m * w
        c[q] = 1.0
        effective += gamma * gamma * m
    if not M[0, 0] - effective > 0.0:
        raise ValueError("the head's modes must leave a positive rigid part (head mass - sum of the modes' "
                         "effective masses participation^2 x modal mass)")
    kb = np.zeros(N)
    cb = np.zeros(N)
    kb[:s], cb[:s] = base.base_k, base.base_c
    return LinearForm(M, C, K, c, kb, cb)


@dataclass(frozen=True)
class Model:
    """A pantograph model: ``build(p)`` its linear form from ``PantographParams`` (its own
    parameters in ``p.parameters``); ``static_stiffness(p)`` [N/m] where a closed form keeps
    the model's own arithmetic (None: 1 / (c . K^-1 c) of the linear form)."""

    build: Callable[[PantographParams], LinearForm]
    static_stiffness: Optional[Callable[[PantographParams], float]] = None


MODELS: dict[str, Model] = {}


def register(name: str, build: Callable[[PantographParams], LinearForm],
             static_stiffness: Optional[Callable[[PantographParams], float]] = None) -> None:
    """Register pantograph model ``name`` (``PantographParams.model``): a builder of its linear
    form. Registering a name again replaces it (a test or a notebook may redefine a model)."""
    MODELS[name] = Model(build, static_stiffness)


def model(p: PantographParams) -> Model:
    try:
        return MODELS[p.model]
    except KeyError:
        raise ValueError(f"pantograph model {p.model!r} is not registered (registered: {sorted(MODELS)})") from None


def linear_form(p: PantographParams) -> LinearForm:
    """The linear form of ``p`` from its model's builder (``register``)."""
    return model(p).build(p)


def matrices(p: PantographParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, C, K) of the pantograph's linear form (the chain's, with any head modes)."""
    f = linear_form(p)
    return f.M, f.C, f.K


def lumped_static_stiffness(p: PantographParams) -> float:
    """k_s [N/m] of the lumped chain (with its head modes) in closed form; the pantograph's stiffness seen at the contact point at rest, dF/dh of the
    static contact force against the contact point's height (``static_force``).

    At rest, with the contact point held at height h above the reference state (contact force
    F_c), K z = F_lift e_j + p_0 - F_c c with c . z = h: the lift force (on whichever mass j) and
    the preloads p_0 (gravity, spring preloads) are constant, so a change dh gives
    K dz = -dF_c c and dF_c = -dh / (c . K^-1 c): k_s = 1 / (c . K^-1 c), independent of j.  For
    the chain (c = e_head) that compliance is the springs in series, sum 1 / k_i; each head mode
    adds its own spring m_k (2 pi f_k)^2 in series (its coordinate is pushed by the contact force
    alone).  A zero spring anywhere lets the chain above it float at constant force: k_s = 0."""
    k = np.asarray(p.stiffness, float)
    if np.any(k == 0):
        return 0.0
    compliance = float(np.sum(1.0 / k)) + sum(1.0 / (m * (2.0 * np.pi * f) ** 2) for f, m, _ in p.head_modes)
    return 1.0 / compliance


def static_stiffness(p: PantographParams) -> float:
    """k_s [N/m]: the pantograph's stiffness seen at the contact point at rest, 1 / (c . K^-1 c)
    of its linear form (``lumped_static_stiffness`` gives the reasoning), or its model's own
    closed form; a singular K (a mechanism: the contact point floats at constant force) gives 0."""
    own = model(p).static_stiffness
    if own is not None:
        return own(p)
    f = linear_form(p)
    try:
        compliance = float(f.contact @ np.linalg.solve(f.K, f.contact))
    except np.linalg.LinAlgError:
        return 0.0
    return 1.0 / compliance if compliance > 0.0 else 0.0


def static_force(p: PantographParams, force_at_reference: float, dh) -> np.ndarray:
    """Static contact force [N] with the contact point ``dh`` [m] above the reference state (the
    working height where the contact force is ``force_at_reference``, the static lift force):
    F(h0 + dh) = F(h0) - k_s dh, the pantograph's static characteristic (``static_stiffness``;
    no friction, so raising and lowering give the same line)."""
    return force_at_reference - static_stiffness(p) * np.asarray(dh, float)


def natural_frequencies(p: PantographParams) -> np.ndarray:
    """Natural frequencies [Hz] of the pantograph's linear form with its contact point free (no
    contact force; the car body held): the generalised eigenvalues of (K, M), any registered
    model's. Used by the head-mode checks (tests/solvers/test_solver_lines.py)."""
    from scipy.linalg import eigh

    M, _, K = matrices(p)
    w2 = eigh(K, M, eigvals_only=True)
    return np.sqrt(np.clip(w2, 0, None)) / (2 * np.pi)


class PantographArrays(NamedTuple):
    """The kernels' view of B x P pantographs (B variants of P pantographs; the FE kernel has
    B = 1), padded to the largest form (S coordinates): Mp, Cp, Kinv (B, P, S, S: M, C and the
    Newmark K_eff^-1), F_lift (B, P), n_stage (B, P: each form's size), contact (B, P, S: c),
    Kc (B, P, S: K_eff^-1 c), head (B, P: c . K_eff^-1 c, the head's own compliance in the
    contact row), base_k, base_c (B, P, S) and the base motion zb, zbd (B, P, nsteps + 1, or
    (B, P, 0): none)."""

    Mp: np.ndarray
    Cp: np.ndarray
    Kinv: np.ndarray
    F_lift: np.ndarray
    n_stage: np.ndarray
    contact: np.ndarray
    Kc: np.ndarray
    head: np.ndarray
    base_k: np.ndarray
    base_c: np.ndarray
    zb: np.ndarray
    zbd: np.ndarray


class PantographState(NamedTuple):
    """Each pantograph's coordinates z, z', z'' and this step's predictor zs (B, P, S)."""

    z: np.ndarray
    zd: np.ndarray
    zdd: np.ndarray
    zs: np.ndarray


def _expand(pantos: list[PantographParams], n: int) -> list[PantographParams]:
    if len(pantos) == 1 and n > 1:
        pantos = list(pantos) * n
    if len(pantos) != n:
        raise ValueError(f"{len(pantos)} pantograph definitions for {n} pantographs")
    return list(pantos)


def pantograph_arrays(pantos: list[PantographParams], n: int, dt: float, beta: float, gamma: float,
                      nsteps: int, variants: int = 1) -> PantographArrays:
    """The Newmark step arrays of ``n`` pantographs (one definition: the same for all), as
    ``variants`` x ``n / variants`` (``PantographArrays``), with their base motion."""
    pantos = _expand(pantos, n)
    forms = [linear_form(p) for p in pantos]
    S = max(f.size for f in forms)
    a0 = 1.0 / (beta * dt * dt)
    a1 = gamma / (beta * dt)
    Mp, Cp, Kinv = (np.zeros((n, S, S)) for _ in range(3))
    c, Kc, kb, cb = (np.zeros((n, S)) for _ in range(4))
    head = np.zeros(n)
    for i, f in enumerate(forms):
        s = f.size
        Mp[i, :s, :s], Cp[i, :s, :s] = f.M, f.C
        Kinv[i, :s, :s] = np.linalg.inv(f.K + a0 * f.M + a1 * f.C)
        c[i, :s], kb[i, :s], cb[i, :s] = f.contact, f.base_k, f.base_c
        # plain sums in a fixed order: with c = e_head they are exactly K_eff^-1[:, 0] and
        # K_eff^-1[0, 0] (a product by 1 and sums of exact zeros), the rigid chain's numbers
        for a in range(s):
            Kc[i, a] = sum(Kinv[i, a, b] * c[i, b] for b in range(s) if c[i, b] != 0.0)
        head[i] = sum(c[i, a] * Kc[i, a] for a in range(s) if c[i, a] != 0.0)
    zb, zbd = base_arrays(pantos, n, dt, nsteps)
    B = variants
    return PantographArrays(*(np.ascontiguousarray(x.reshape((B, n // B) + x.shape[1:])) for x in (
        Mp, Cp, Kinv, np.array([p.lift_force for p in pantos], float), np.array([f.size for f in forms], np.int64),
        c, Kc, head, kb, cb, zb, zbd)))


def base_arrays(pantos: list[PantographParams], n: int, dt: float, nsteps: int) -> tuple[np.ndarray, np.ndarray]:
    """(z_b, z_b') of each pantograph's base at every step (n, nsteps + 1); (n, 0) each when
    no pantograph has a base motion (the kernels then skip the term)."""
    pantos = _expand(pantos, n)
    if all(p.base_motion is None for p in pantos):
        return np.zeros((n, 0)), np.zeros((n, 0))
    t = np.arange(nsteps + 1) * dt
    zb, zbd = np.zeros((n, nsteps + 1)), np.zeros((n, nsteps + 1))
    for i, p in enumerate(pantos):
        if p.base_motion is not None:
            zb[i], zbd[i] = excitation.base_motion_at(p.base_motion, t)
    return zb, zbd


@nb.njit(cache=True, inline="always")
def pantograph_predict(b, i, pa, ps, step, rp, nc):
    """Newmark predictor of pantograph i of variant b without contact force:
    zs = K_eff^-1 (F_lift c + k_b z_b + c_b z_b' + history) at the end of step ``step``
    (``nc`` the Newmark constants a0..a5). Zero entries of c and zero base terms are
    skipped, so a rigid chain without base motion adds exactly what it always did."""
    a0, a1, a2, a3, a4, a5 = nc
    ns = pa.n_stage[b, i]
    Mp, Cp, Kinv_p = pa.Mp[b, i], pa.Cp[b, i], pa.Kinv[b, i]
    cvec, kb, cb = pa.contact[b, i], pa.base_k[b, i], pa.base_c[b, i]
    z, zd, zdd, zs = ps.z[b, i], ps.zd[b, i], ps.zdd[b, i], ps.zs[b, i]
    for a in range(ns):
        s = 0.0
        for c in range(ns):
            s += Mp[a, c] * (a0 * z[c] + a2 * zd[c] + a3 * zdd[c])
            s += Cp[a, c] * (a1 * z[c] + a4 * zd[c] + a5 * zdd[c])
        rp[a] = s
    for a in range(ns):
        if cvec[a] != 0.0:
            rp[a] += pa.F_lift[b, i] * cvec[a]
    if pa.zb.shape[2] > 0:
        zb, zbd = pa.zb[b, i, step], pa.zbd[b, i, step]
        if zb != 0.0 or zbd != 0.0:
            for a in range(ns):
                rp[a] += kb[a] * zb + cb[a] * zbd
    for a in range(ns):
        s = 0.0
        for c in range(ns):
            s += Kinv_p[a, c] * rp[c]
        zs[a] = s


@nb.njit(cache=True, inline="always")
def contact_point(ns, cvec, zs):
    """Height of a pantograph's contact point, c . zs over its ``ns`` coordinates (its rows of
    ``PantographArrays.contact`` and ``PantographState.zs``; zero entries of c skipped)."""
    s = 0.0
    for a in range(ns):
        if cvec[a] != 0.0:
            s += cvec[a] * zs[a]
    return s


@nb.njit(cache=True, inline="always")
def pantograph_correct(ns, fc, Kc, z, zd, zdd, zs, pan, step, nc, dt, gamma):
    """A pantograph at the end of the step under contact force fc: z = zs - fc K_eff^-1 c
    (its rows of ``PantographArrays.Kc`` and of the ``PantographState``); its coordinates into
    ``pan[:, step]``. (The kernels pass the rows, not the tuples: an array taken from a tuple
    costs a reference count, and this runs every step.)"""
    a0, _, a2, a3, _, _ = nc
    for a in range(ns):
        znew = zs[a] - fc * Kc[a]
        anew = a0 * (znew - z[a]) - a2 * zd[a] - a3 * zdd[a]
        zd[a] += dt * ((1.0 - gamma) * zdd[a] + gamma * anew)
        zdd[a] = anew
        z[a] = znew
        pan[a, step] = znew

register("lumped", lumped_form, lumped_static_stiffness)
