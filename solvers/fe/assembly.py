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


def assemble(p: CatenaryParams, element_length: float, dropper_lengths: np.ndarray | None = None,
             dropper_masses: np.ndarray | None = None) -> FEAssembly:
    """Mesh and assemble. ``dropper_lengths`` (from the statics) set EA/L stiffness and the
    dropper wire mass; without them the encumbrance is used as a first guess."""
    lay = layout(p)
    Ltot = p.length
    h = element_length
    # ---- nodes of each wire
    cw_pts = np.concatenate([lay.supports, lay.dropper_x])
    mw_pts = np.concatenate([lay.supports, lay.dropper_x[~lay.dropper_on_stitch]]
                            + [np.array(s) for s in lay.stitch_spans])
    xs = {CW: grid(cw_pts, h), MW: grid(mw_pts, h)}
    sw_nodes = [grid([a, b, *lay.dropper_x[lay.dropper_on_stitch & (lay.dropper_x > a) & (lay.dropper_x < b)]], h)
                for a, b in lay.stitch_spans]
    # ---- DOF numbering in order of x (wire order breaks ties: CW, MW, SW)
    events = [(x, CW, 0, i) for i, x in enumerate(xs[CW])] + [(x, MW, 0, i) for i, x in enumerate(xs[MW])]
    for s, nodes in enumerate(sw_nodes):
        events += [(x, SW, s, i) for i, x in enumerate(nodes)]
    events.sort()
    rigid_mw = p.messenger_support_stiffness is None
    support_set = set(np.round(lay.supports, 9))
    end_set = {0.0, round(Ltot, 9)}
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
    n = nd
    trip = []

    f = np.zeros(n)

    def add_weight(x, wd, td, mass_per_len):
        q = -mass_per_len * GRAVITY
        for e in range(x.size - 1):
            l = x[e + 1] - x[e]
            fe = q * l * np.array([0.5, l / 12, 0.5, -l / 12])
            for a, dof in enumerate((wd[e], td[e], wd[e + 1], td[e + 1])):
                if dof >= 0:
                    f[dof] += fe[a]

    trip.append(beam_triplets(xs[CW], wdof[CW], tdof[CW], p.contact))
    trip.append(beam_triplets(xs[MW], wdof[MW], tdof[MW], p.messenger))
    add_weight(xs[CW], wdof[CW], tdof[CW], p.contact.linear_mass)
    add_weight(xs[MW], wdof[MW], tdof[MW], p.messenger.linear_mass)
    for s, nodes in enumerate(sw_nodes):
        trip.append(beam_triplets(nodes, sw_w[s], sw_t[s], p.stitch.wire))
        add_weight(nodes, sw_w[s], sw_t[s], p.stitch.wire.linear_mass)

    lumped = np.zeros(n)
    springs = np.zeros(n)
    # ---- droppers
    cw_index = {round(x, 9): i for i, x in enumerate(xs[CW])}
    nd_ = lay.dropper_x.size
    d_cw = np.empty(nd_, int)
    d_top = np.empty(nd_, int)
    for j, (x, on_sw) in enumerate(zip(lay.dropper_x, lay.dropper_on_stitch)):
        xr = round(x, 9)
        d_cw[j] = wdof[CW][cw_index[xr]]
        if on_sw:
            s = next(k for k, (a, b) in enumerate(lay.stitch_spans) if a < x < b)
            i = int(np.argmin(np.abs(sw_nodes[s] - x)))
            d_top[j] = sw_w[s][i]
        else:
            d_top[j] = wdof[MW][mw_index[xr]]
    if dropper_lengths is None:
        dropper_lengths = np.full(nd_, p.encumbrance)
    if p.dropper_stiffness is not None:
        dk = np.full(nd_, float(p.dropper_stiffness))
    else:
        dk = p.dropper_axial_rigidity / dropper_lengths
    dm = p.dropper_linear_mass * dropper_lengths if dropper_masses is None else dropper_masses
    for j in range(nd_):
        lumped[d_cw[j]] += p.clamp_mass_contact + dm[j] / 2
        if d_top[j] >= 0:
            lumped[d_top[j]] += p.clamp_mass_messenger + dm[j] / 2
    # ---- steady arms (interior supports) and messenger support springs
    sup_x = lay.supports[1:-1]
    sup_cw = np.array([wdof[CW][cw_index[round(x, 9)]] for x in sup_x], int)
    lumped[sup_cw] += p.steady_arm_mass
    springs[sup_cw] += p.steady_arm_stiffness
    if not rigid_mw:
        for x in lay.supports:
            dof = wdof[MW][mw_index[round(x, 9)]]
            if dof >= 0:
                springs[dof] += p.messenger_support_stiffness
    f -= lumped * GRAVITY
    rows, cols, kv, mv = (np.concatenate(a) for a in zip(*trip))
    K_w = sp.coo_matrix((kv, (rows, cols)), shape=(n, n)).tocsr() + sp.diags(springs)
    M = sp.coo_matrix((mv, (rows, cols)), shape=(n, n)).tocsr() + sp.diags(lumped)
    # dropper springs
    dr, dc, dv = [], [], []
    for j in range(nd_):
        a, b, k = d_cw[j], d_top[j], dk[j]
        dr.append(a); dc.append(a); dv.append(k)
        if b >= 0:
            dr += [b, a, b]; dc += [b, b, a]; dv += [k, -k, -k]
    K = K_w + sp.coo_matrix((dv, (dr, dc)), shape=(n, n)).tocsr()
    return FEAssembly(
        params=p, layout=lay, n=n, K=K.tocsr(), M=M.tocsr(), K_wires=K_w.tocsr(), f_gravity=f,
        cw_x=xs[CW], cw_w=wdof[CW], cw_t=tdof[CW],
        wire_x={CW: xs[CW], MW: xs[MW], **{SW + s: nodes for s, nodes in enumerate(sw_nodes)}},
        wire_w={CW: wdof[CW], MW: wdof[MW], **{SW + s: w for s, w in enumerate(sw_w)}},
        wire_t={CW: tdof[CW], MW: tdof[MW], **{SW + s: t for s, t in enumerate(sw_t)}},
        dropper_cw=d_cw, dropper_top=d_top, dropper_k=dk,
        support_cw=sup_cw, support_x=sup_x,
    )
