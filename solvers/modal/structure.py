"""The linear structures the modal solver reduces, each with its static state.

- the overhead catenary from the FE assembly and statics (stitch wire, if any, modelled
  directly: its modes come from the same assembly);
- seed 000's simplified stitch: the stitch wire folded into the messenger, whose support at
  each interior mast is replaced by two spring-dampers K'_s, C'_s a distance d_S apart
  (assembled by ``solvers.fe.stitch_simplified``, which the FE solver shares);
- the conductor rail (``solvers.rigid`` builds it).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..fe import statics, stitch_simplified
from ..fe.assembly import FEAssembly, wire_weights
from ..params import CatenaryParams, StitchSimplificationParams


@dataclass
class Structure:
    K: sp.csr_matrix            # linear stiffness about the static state (droppers as springs) [N/m]
    M: sp.csr_matrix            # [kg]
    alpha: float                # damping C = alpha M + beta K + B diag(s) B^T: classical Rayleigh
    beta: float                 # on the whole linear structure (droppers: c = beta k), ...
    damp_B: sp.csr_matrix       # (n, r) ... plus genuinely discrete dampers (seed 000's stitch
    damp_s: np.ndarray          # (r,) [N s/m]   simplification), the only non-proportional part
    cw_x: np.ndarray            # contact-wire (or rail) nodes and their DOFs (-1 = fixed)
    cw_w: np.ndarray
    cw_t: np.ndarray
    cw_w0: np.ndarray           # static height and slope at the nodes [m, -]
    cw_t0: np.ndarray
    dropper_x: np.ndarray
    dropper_cw: np.ndarray
    dropper_top: np.ndarray
    dropper_k: np.ndarray
    dropper_T0: np.ndarray      # static tension [N]
    dropper_ratio: np.ndarray   # compression stiffness / tensile stiffness
    support_x: np.ndarray
    support_cw: np.ndarray      # DOF whose uplift is reported at each support (-1 = fixed)
    length: float
    span_length: float

    @property
    def dropper_B(self) -> sp.csr_matrix:
        """(n, nd): column j = e_top - e_cw, the extension of dropper j."""
        return dropper_vectors(self.K.shape[0], self.dropper_cw, self.dropper_top)

    @property
    def cw_dofs(self) -> np.ndarray:
        """The free contact-wire DOFs in node order (the rows of a basis's ``phi_cw``)."""
        return np.sort(np.concatenate([self.cw_w[self.cw_w >= 0], self.cw_t[self.cw_t >= 0]]))

    def cw_vectors(self, x) -> sp.csc_matrix:
        """(n, len(x)): column c = the contact-wire displacement at x[c] as a row of Hermite
        weights (a unit upward force there, as a load vector)."""
        rows, cols, vals = [], [], []
        for c, xi in enumerate(np.atleast_1d(np.asarray(x, float))):
            dofs, N = wire_weights(self.cw_x, self.cw_w, self.cw_t, xi)
            rows += list(dofs)
            cols += [c] * dofs.size
            vals += list(N)
        return sp.csc_matrix((vals, (rows, cols)), shape=(self.K.shape[0], c + 1))

    def damping_matrix(self) -> sp.csr_matrix:
        B = self.damp_B
        return (self.alpha * self.M + self.beta * self.K + B @ sp.diags(self.damp_s) @ B.T).tocsr()


def _ratio(cat: CatenaryParams, k: np.ndarray) -> np.ndarray:
    cp = cat.dropper_compression_stiffness
    return np.minimum(cp / k, 1.0) if cp > 0 else np.zeros(k.size)


def dropper_vectors(n: int, cw: np.ndarray, top: np.ndarray) -> sp.csr_matrix:
    """(n, nd): column j = e_top - e_cw, the dropper's extension (fixed tops dropped)."""
    j = np.arange(cw.size)
    ok = top >= 0
    return sp.coo_matrix((np.r_[-np.ones(cw.size), np.ones(ok.sum())],
                          (np.r_[cw, top[ok]], np.r_[j, j[ok]])), shape=(n, cw.size)).tocsr()


def from_fe(m: FEAssembly, st: statics.StaticState, dampers=()) -> Structure:
    """FE damping is classical Rayleigh, alpha M + beta K with K holding the dropper springs
    (each dropper a Kelvin-Voigt element k_j, beta k_j), so it is diagonal in any K- and
    M-orthogonal basis; only the discrete ``dampers`` (dofs, weights, c) are kept apart."""
    p = m.params
    cols = [sp.csr_matrix((m.n, 0))]
    s = [np.zeros(0)]
    for dofs, w, c in dampers:
        cols.append(sp.coo_matrix((w, (dofs, np.zeros(len(dofs), int))), shape=(m.n, 1)).tocsr())
        s.append([c])
    return Structure(
        K=m.K, M=m.M, alpha=p.rayleigh_alpha, beta=p.rayleigh_beta,
        damp_B=sp.hstack(cols).tocsr(), damp_s=np.concatenate(s).astype(float),
        cw_x=m.cw_x, cw_w=m.cw_w, cw_t=m.cw_t, cw_w0=st.cw_w, cw_t0=st.cw_t,
        dropper_x=m.layout.dropper_x, dropper_cw=m.dropper_cw, dropper_top=m.dropper_top,
        dropper_k=m.dropper_k, dropper_T0=st.dropper_force, dropper_ratio=_ratio(p, m.dropper_k),
        support_x=m.support_x, support_cw=m.support_cw, length=p.length, span_length=p.span_length)


def simplified_stitch(cat: CatenaryParams, s: StitchSimplificationParams, h: float) -> Structure:
    """Seed 000's simplified stitch (``stitch_simplified``, the assembly the FE solver shares)."""
    m, st, dampers = stitch_simplified.assemble_simplified(cat, s, h)
    out = from_fe(m, st, dampers)
    out.dropper_ratio = _ratio(cat, m.dropper_k)
    return out


def overhead(cat: CatenaryParams, h: float, stitch: StitchSimplificationParams | None = None) -> Structure:
    if stitch is not None:
        return simplified_stitch(cat, stitch, h)
    m, st = statics.built(cat, h)
    return from_fe(m, st)
