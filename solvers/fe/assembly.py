"""2D finite-element catenary: mesh, element matrices and assembly.

Contact (CW), messenger (MW) and optional stitch (SW) wires are pre-tensioned
Euler-Bernoulli beams (Hermite cubic elements: bending EI plus geometric stiffness of the
tension T, consistent mass). Vertical displacement ``w`` (up positive) and rotation per node.
Droppers are tension-only springs between a CW node and the MW (or SW) node above it; clamp
masses and the steady arm are lumped masses; messenger supports are rigid or springs; wire
ends are pinned. Nodes of all wires are numbered together in order of x, so the matrices are
narrow-banded.

The dynamic model is linear about the static state (``solvers.fe.statics``); dropper slack and
contact are the nonlinear terms, handled in the time integration.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..params import GRAVITY, CatenaryParams

CW, MW, SW = 0, 1, 2


def beam_matrices(length: float, tension: float, EI: float, linear_mass: float):
    """Stiffness (bending + tension) and consistent mass of a Hermite beam element."""
    l = length
    kb = EI / l**3 * np.array([
        [12, 6 * l, -12, 6 * l],
        [6 * l, 4 * l * l, -6 * l, 2 * l * l],
        [-12, -6 * l, 12, -6 * l],
        [6 * l, 2 * l * l, -6 * l, 4 * l * l]])
    kg = tension / (30 * l) * np.array([
        [36, 3 * l, -36, 3 * l],
        [3 * l, 4 * l * l, -3 * l, -l * l],
        [-36, -3 * l, 36, -3 * l],
        [3 * l, -l * l, -3 * l, 4 * l * l]])
    m = linear_mass * l / 420 * np.array([
        [156, 22 * l, 54, -13 * l],
        [22 * l, 4 * l * l, 13 * l, -3 * l * l],
        [54, 13 * l, 156, -22 * l],
        [-13 * l, -3 * l * l, -22 * l, 4 * l * l]])
    return kb + kg, m


def hermite(xi: float, l: float) -> np.ndarray:
    """Hermite shape functions at xi in [0, 1] on an element of length l."""
    return np.array([1 - 3 * xi**2 + 2 * xi**3, l * (xi - 2 * xi**2 + xi**3),
                     3 * xi**2 - 2 * xi**3, l * (-xi**2 + xi**3)])


def wire_weights(xs: np.ndarray, wdof: np.ndarray, tdof: np.ndarray, x: float) -> tuple[np.ndarray, np.ndarray]:
    """(DOFs, Hermite weights) interpolating a wire's displacement at x, from its nodes ``xs``
    and their w / rotation DOFs (-1: fixed, dropped)."""
    e = int(np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2))
    le = xs[e + 1] - xs[e]
    dofs = np.array([wdof[e], tdof[e], wdof[e + 1], tdof[e + 1]])
    N = hermite((x - xs[e]) / le, le)
    keep = dofs >= 0
    return dofs[keep], N[keep]


def beam_triplets(x: np.ndarray, wdof: np.ndarray, tdof: np.ndarray, wire):
    """COO triplets (rows, cols, K values, M values) of a wire through nodes x; DOF -1 = fixed.

    Element by element, each element's free entries row-major (the order the sparse sums
    of duplicates follow); the element matrices are computed once per distinct element
    length (a mesh has a few), the same numbers as element by element."""
    l = x[1:] - x[:-1]
    if l.size == 0:
        return (np.zeros(0, int), np.zeros(0, int), np.zeros(0), np.zeros(0))
    lengths, which = np.unique(l, return_inverse=True)
    pairs = [beam_matrices(le, wire.tension, wire.bending_stiffness, wire.linear_mass) for le in lengths]
    ke = np.stack([k for k, _ in pairs])[which]          # (elements, 4, 4)
    me = np.stack([m for _, m in pairs])[which]
    dofs = np.stack([wdof[:-1], tdof[:-1], wdof[1:], tdof[1:]], axis=1)   # (elements, 4)
    free = dofs >= 0
    keep = free[:, :, None] & free[:, None, :]
    rows = np.broadcast_to(dofs[:, :, None], ke.shape)[keep]
    cols = np.broadcast_to(dofs[:, None, :], ke.shape)[keep]
    return rows, cols, ke[keep], me[keep]


def pinned_wire(x: np.ndarray, wire) -> tuple[sp.csr_matrix, sp.csr_matrix, np.ndarray, np.ndarray]:
    """K, M of one wire through nodes x with both ends pinned; returns (K, M, w DOFs, rotation DOFs)."""
    n = x.size
    wdof = -np.ones(n, int)
    wdof[1:-1] = np.arange(n - 2) * 2 + 1
    tdof = np.zeros(n, int)
    tdof[0] = 0
    tdof[1:-1] = wdof[1:-1] + 1
    tdof[-1] = 2 * (n - 2) + 1
    nd = 2 * (n - 2) + 2
    r, c, k, m = beam_triplets(x, wdof, tdof, wire)
    return (sp.coo_matrix((k, (r, c)), shape=(nd, nd)).tocsr(),
            sp.coo_matrix((m, (r, c)), shape=(nd, nd)).tocsr(), wdof, tdof)


def grid(points, h: float) -> np.ndarray:
    """Nodes through every special point, elements no longer than h."""
    pts = np.unique(np.round(np.asarray(points, float), 9))
    out = [pts[:1]]
    for a, b in zip(pts[:-1], pts[1:]):
        n = max(1, int(np.ceil((b - a) / h - 1e-9)))
        out.append(np.linspace(a, b, n + 1)[1:])
    return np.concatenate(out)


@dataclass
class Layout:
    """Where everything is along the line."""

    supports: np.ndarray          # x of all supports (including the two ends)
    dropper_x: np.ndarray         # x of every dropper
    dropper_on_stitch: np.ndarray  # bool: hangs from the stitch wire
    stitch_spans: list            # (x_start, x_end) of each stitch wire


def layout(p: CatenaryParams) -> Layout:
    L = p.span_length
    supports = np.arange(p.n_spans + 1) * L
    rel = np.asarray(p.dropper_positions, float)
    dx = (supports[:-1, None] + rel[None, :]).ravel()
    on_sw = np.zeros(dx.size, bool)
    stitch = []
    if p.stitch is not None:
        half = p.stitch.length / 2
        for xs in supports[1:-1]:
            stitch.append((xs - half, xs + half))
            on_sw |= np.abs(dx - xs) < half - 1e-9
    return Layout(supports, dx, on_sw, stitch)


@dataclass
class FEAssembly:
    """Assembled linear catenary about its static state, DOFs numbered in order of x."""

    params: CatenaryParams
    layout: Layout
    n: int                        # number of free DOFs
    K: sp.csr_matrix              # wires + droppers + supports + steady arms [N/m]
    M: sp.csr_matrix              # consistent wire mass + lumped masses [kg]
    K_wires: sp.csr_matrix        # K without the dropper springs (used by the statics)
    f_gravity: np.ndarray         # gravity load [N]
    # contact-wire nodes (all, constrained ones included) for the moving contact point
    cw_x: np.ndarray
    cw_w: np.ndarray              # DOF of w at each CW node, -1 if fixed
    cw_t: np.ndarray              # DOF of rotation
    # per wire: node x and DOFs
    wire_x: dict
    wire_w: dict
    wire_t: dict
    # droppers
    dropper_cw: np.ndarray        # DOF (w) on the contact wire
    dropper_top: np.ndarray       # DOF (w) on the messenger or stitch wire, -1 if fixed
    dropper_k: np.ndarray         # tensile stiffness [N/m]
    support_cw: np.ndarray        # DOF of the CW at each interior support (steady arm)
    support_x: np.ndarray         # x of those supports

    @property
    def damping(self) -> tuple[float, float]:
        return self.params.rayleigh_alpha, self.params.rayleigh_beta

    def cw_shape_vector(self, x: float) -> tuple[np.ndarray, np.ndarray]:
        """(DOFs, weights) interpolating the CW displacement at x (fixed DOFs dropped)."""
        return wire_weights(self.cw_x, self.cw_w, self.cw_t, x)


@dataclass
class Mesh:
    """The catenary's nodes and DOFs, what every element assembly function reads: the layout,
    each wire's nodes ``xs`` (CW, MW) and ``sw_nodes`` (one array per stitch wire) with their
    w / rotation DOFs (-1: fixed), node lookups by x rounded to 1e-9 m, the droppers' DOFs
    (``d_cw``, ``d_top``), stiffness ``dk`` and wire mass ``dm``, the steady arms' CW DOFs."""

    p: CatenaryParams
    lay: Layout
    n: int
    xs: dict
    wdof: dict
    tdof: dict
    sw_nodes: list
    sw_w: list
    sw_t: list
    cw_index: dict
    mw_index: dict
    rigid_mw: bool
    d_cw: np.ndarray = None
    d_top: np.ndarray = None
    dk: np.ndarray = None
    dm: np.ndarray = None
    sup_x: np.ndarray = None
    sup_cw: np.ndarray = None


@dataclass
class Parts:
    """What the element assembly functions add to, in the order they run (the order of the
    sparse sums and of the load vector's sums): beam triplets (rows, cols, K, M), the gravity
    load ``f``, lumped masses and grounded springs on the diagonal."""

    trip: list
    f: np.ndarray
    lumped: np.ndarray
    springs: np.ndarray


def number(p: CatenaryParams, element_length: float) -> Mesh:
    """The nodes of each wire and their DOFs numbered in order of x (wire order breaks ties:
    CW, MW, SW), so the matrices are narrow-banded."""
    lay = layout(p)
    h = element_length
    cw_pts = np.concatenate([lay.supports, lay.dropper_x])
    mw_pts = np.concatenate([lay.supports, lay.dropper_x[~lay.dropper_on_stitch]]
                            + [np.array(s) for s in lay.stitch_spans])
    xs = {CW: grid(cw_pts, h), MW: grid(mw_pts, h)}
    sw_nodes = [grid([a, b, *lay.dropper_x[lay.dropper_on_stitch & (lay.dropper_x > a) & (lay.dropper_x < b)]], h)
                for a, b in lay.stitch_spans]
    events = [(x, CW, 0, i) for i, x in enumerate(xs[CW])] + [(x, MW, 0, i) for i, x in enumerate(xs[MW])]
    for s, nodes in enumerate(sw_nodes):
        events += [(x, SW, s, i) for i, x in enumerate(nodes)]
    events.sort()
    rigid_mw = p.messenger_support_stiffness is None
    support_set = set(np.round(lay.supports, 9))
    end_set = {0.0, round(p.length, 9)}
    wdof = {CW: -np.ones(xs[CW].size, int), MW: -np.ones(xs[MW].size, int)}
    tdof = {CW: -np.ones(xs[CW].size, int), MW: -np.ones(xs[MW].size, int)}
    sw_w = [-np.ones(n.size, int) for n in sw_nodes]
    sw_t = [-np.ones(n.size, int) for n in sw_nodes]
    mw_index = {round(x, 9): i for i, x in enumerate(xs[MW])}
    nd = 0
    for x, wire, s, i in events:
        xr = round(x, 9)
        if wire == SW:
            if i == 0 or i == sw_nodes[s].size - 1:   # clamped to the messenger
                sw_w[s][i] = wdof[MW][mw_index[xr]]
            else:
                sw_w[s][i] = nd
                nd += 1
            sw_t[s][i] = nd
            nd += 1
            continue
        fixed = xr in end_set or (wire == MW and rigid_mw and xr in support_set)
        if not fixed:
            wdof[wire][i] = nd
            nd += 1
        tdof[wire][i] = nd
        nd += 1
    cw_index = {round(x, 9): i for i, x in enumerate(xs[CW])}
    return Mesh(p, lay, nd, xs, wdof, tdof, sw_nodes, sw_w, sw_t, cw_index, mw_index, rigid_mw)


def _add_weight(f, x, wd, td, mass_per_len):
    q = -mass_per_len * GRAVITY
    for e in range(x.size - 1):
        l = x[e + 1] - x[e]
        fe = q * l * np.array([0.5, l / 12, 0.5, -l / 12])
        for a, dof in enumerate((wd[e], td[e], wd[e + 1], td[e + 1])):
            if dof >= 0:
                f[dof] += fe[a]


def wires(m: Mesh, parts: Parts) -> None:
    """Contact, messenger and stitch wires: Hermite beams (stiffness, consistent mass) and
    their weight."""
    p = m.p
    parts.trip.append(beam_triplets(m.xs[CW], m.wdof[CW], m.tdof[CW], p.contact))
    parts.trip.append(beam_triplets(m.xs[MW], m.wdof[MW], m.tdof[MW], p.messenger))
    _add_weight(parts.f, m.xs[CW], m.wdof[CW], m.tdof[CW], p.contact.linear_mass)
    _add_weight(parts.f, m.xs[MW], m.wdof[MW], m.tdof[MW], p.messenger.linear_mass)
    for s, nodes in enumerate(m.sw_nodes):
        parts.trip.append(beam_triplets(nodes, m.sw_w[s], m.sw_t[s], p.stitch.wire))
        _add_weight(parts.f, nodes, m.sw_w[s], m.sw_t[s], p.stitch.wire.linear_mass)


def dropper_clamps(m: Mesh, parts: Parts) -> None:
    """Clamp masses and half of each dropper's wire at each end."""
    p = m.p
    for j in range(m.d_cw.size):
        parts.lumped[m.d_cw[j]] += p.clamp_mass_contact + m.dm[j] / 2
        if m.d_top[j] >= 0:
            parts.lumped[m.d_top[j]] += p.clamp_mass_messenger + m.dm[j] / 2


def steady_arms(m: Mesh, parts: Parts) -> None:
    """The steady arm at each interior support: a lumped mass and a grounded spring on the CW."""
    parts.lumped[m.sup_cw] += m.p.steady_arm_mass
    parts.springs[m.sup_cw] += m.p.steady_arm_stiffness


def messenger_supports(m: Mesh, parts: Parts) -> None:
    """Elastic messenger supports (rigid ones are fixed DOFs)."""
    if not m.rigid_mw:
        for x in m.lay.supports:
            dof = m.wdof[MW][m.mw_index[round(x, 9)]]
            if dof >= 0:
                parts.springs[dof] += m.p.messenger_support_stiffness


# the linear catenary's elements, assembled in this order (a new element: one function here)
ELEMENTS = [wires, dropper_clamps, steady_arms, messenger_supports]


def _droppers(m: Mesh, dropper_lengths, dropper_masses) -> None:
    """Each dropper's CW and top DOF, stiffness (EA / length, or the given one) and wire mass."""
    p, lay = m.p, m.lay
    nd_ = lay.dropper_x.size
    d_cw = np.empty(nd_, int)
    d_top = np.empty(nd_, int)
    for j, (x, on_sw) in enumerate(zip(lay.dropper_x, lay.dropper_on_stitch)):
        xr = round(x, 9)
        d_cw[j] = m.wdof[CW][m.cw_index[xr]]
        if on_sw:
            s = next(k for k, (a, b) in enumerate(lay.stitch_spans) if a < x < b)
            i = int(np.argmin(np.abs(m.sw_nodes[s] - x)))
            d_top[j] = m.sw_w[s][i]
        else:
            d_top[j] = m.wdof[MW][m.mw_index[xr]]
    if dropper_lengths is None:
        dropper_lengths = np.full(nd_, p.encumbrance)
    if p.dropper_stiffness is not None:
        dk = np.full(nd_, float(p.dropper_stiffness))
    else:
        dk = p.dropper_axial_rigidity / dropper_lengths
    m.d_cw, m.d_top, m.dk = d_cw, d_top, dk
    m.dm = p.dropper_linear_mass * dropper_lengths if dropper_masses is None else dropper_masses
    m.sup_x = lay.supports[1:-1]
    m.sup_cw = np.array([m.wdof[CW][m.cw_index[round(x, 9)]] for x in m.sup_x], int)


def dropper_springs(m: Mesh) -> sp.csr_matrix:
    """The droppers' tensile springs between their CW and top DOFs (K - K_wires)."""
    dr, dc, dv = [], [], []
    for j in range(m.d_cw.size):
        a, b, k = m.d_cw[j], m.d_top[j], m.dk[j]
        dr.append(a); dc.append(a); dv.append(k)
        if b >= 0:
            dr += [b, a, b]; dc += [b, b, a]; dv += [k, -k, -k]
    return sp.coo_matrix((dv, (dr, dc)), shape=(m.n, m.n)).tocsr()


def assemble(p: CatenaryParams, element_length: float, dropper_lengths: np.ndarray | None = None,
             dropper_masses: np.ndarray | None = None) -> FEAssembly:
    """Mesh (``number``) and assemble every element of ``ELEMENTS``. ``dropper_lengths`` (from
    the statics) set EA/L stiffness and the dropper wire mass; without them the encumbrance is
    used as a first guess."""
    m = number(p, element_length)
    _droppers(m, dropper_lengths, dropper_masses)
    n = m.n
    parts = Parts([], np.zeros(n), np.zeros(n), np.zeros(n))
    for element in ELEMENTS:
        element(m, parts)
    f = parts.f - parts.lumped * GRAVITY
    rows, cols, kv, mv = (np.concatenate(a) for a in zip(*parts.trip))
    K_w = sp.coo_matrix((kv, (rows, cols)), shape=(n, n)).tocsr() + sp.diags(parts.springs)
    M = sp.coo_matrix((mv, (rows, cols)), shape=(n, n)).tocsr() + sp.diags(parts.lumped)
    K = K_w + dropper_springs(m)
    xs, wdof, tdof = m.xs, m.wdof, m.tdof
    return FEAssembly(
        params=p, layout=m.lay, n=n, K=K.tocsr(), M=M.tocsr(), K_wires=K_w.tocsr(), f_gravity=f,
        cw_x=xs[CW], cw_w=wdof[CW], cw_t=tdof[CW],
        wire_x={CW: xs[CW], MW: xs[MW], **{SW + s: nodes for s, nodes in enumerate(m.sw_nodes)}},
        wire_w={CW: wdof[CW], MW: wdof[MW], **{SW + s: w for s, w in enumerate(m.sw_w)}},
        wire_t={CW: tdof[CW], MW: tdof[MW], **{SW + s: t for s, t in enumerate(m.sw_t)}},
        dropper_cw=m.d_cw, dropper_top=m.d_top, dropper_k=m.dk,
        support_cw=m.sup_cw, support_x=m.sup_x,
    )
