"""Seed 000's simplified stitch, assembled once for both solvers (FE and modal).

The stitch wire is folded into the messenger, whose support at each interior mast is replaced
by two spring-dampers K'_s, C'_s at x_s -+ d_S/2: the catenary is assembled without its stitch
wire and with freed messenger supports, the springs are added to K as Hermite outer products
on the messenger, and the static state follows from ``statics.settle`` on that assembly. The
dampers C'_s (non-proportional, discrete) are returned apart as (dofs, weights, c): the modal
solver keeps them as B diag(c) B^T, the FE solver adds them to its damping matrix.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp

from . import statics
from .assembly import MW, FEAssembly, assemble, wire_weights
from ..params import CatenaryParams, StitchSimplificationParams


def outer(dofs, wts, n) -> sp.csr_matrix:
    """(n, n) w w^T of a vector given by its DOFs and weights."""
    r, c = np.meshgrid(dofs, dofs, indexing="ij")
    return sp.coo_matrix((np.outer(wts, wts).ravel(), (r.ravel(), c.ravel())), shape=(n, n)).tocsr()


def check(cat: CatenaryParams, s: StitchSimplificationParams) -> None:
    """ValueError where the simplification does not apply to ``cat``."""
    if cat.stitch is None:
        raise ValueError("the stitch simplification needs a catenary with a stitch wire")
    if s.spacing >= cat.span_length:
        raise ValueError(f"stitch spacing d_S = {s.spacing} m must be shorter than a span ({cat.span_length} m)")


def base_params(cat: CatenaryParams) -> CatenaryParams:
    """The stitch-free catenary the simplification assembles (its messenger supports freed:
    a unit placeholder spring, taken out again by ``simplified_fe``)."""
    return dataclasses.replace(cat, stitch=None, messenger_support_stiffness=1.0)


def simplified_fe(base: CatenaryParams, s: StitchSimplificationParams, h: float,
                  dropper_lengths=None) -> tuple[FEAssembly, list]:
    """Assemble the stitch-free catenary with free messenger supports, then add the two
    spring(-damper)s at x_s -+ d_S/2 of every interior support; (assembly, dampers)."""
    m = assemble(base, h, dropper_lengths=dropper_lengths)
    n = m.n
    K_w = m.K_wires.tolil()
    mw_x = m.wire_x[MW]
    unit = base.messenger_support_stiffness  # placeholder spring that freed the support DOF
    for xs in m.layout.supports[1:-1]:
        i = int(np.argmin(np.abs(mw_x - xs)))
        K_w[m.wire_w[MW][i], m.wire_w[MW][i]] -= unit
    K_w = K_w.tocsr()
    dampers = []
    for xs in m.layout.supports[1:-1]:
        for x in (xs - s.spacing / 2, xs + s.spacing / 2):
            dofs, N = wire_weights(m.wire_x[MW], m.wire_w[MW], m.wire_t[MW], x)
            K_w = K_w + s.stiffness * outer(dofs, N, n)
            if s.damping > 0:
                dampers.append((dofs, N, s.damping))
    K = K_w + (m.K - m.K_wires)
    return dataclasses.replace(m, K=K.tocsr(), K_wires=K_w.tocsr()), dampers


def assemble_simplified(cat: CatenaryParams, s: StitchSimplificationParams,
                        h: float) -> tuple[FEAssembly, statics.StaticState, list]:
    """(assembly, static state, dampers) of ``cat`` with its stitch wire simplified; dampers
    = [(dofs, weights, C'_s)], empty where C'_s = 0. The assembly's params are the stitch-free
    base (``base_params``): take catenary-level values (dropper compression) from ``cat``."""
    check(cat, s)
    base = base_params(cat)
    return statics.settle(base, lambda lengths: simplified_fe(base, s, h, dropper_lengths=lengths))


def damping_matrix(n: int, dampers) -> sp.csr_matrix:
    """C_d = sum c w w^T of the discrete dampers [N s/m] (an empty (n, n) matrix if none)."""
    C = sp.csr_matrix((n, n))
    for dofs, w, c in dampers:
        C = C + c * outer(dofs, w, n)
    return C.tocsr()
