"""Banded matrices: storage, LDL^T factorisation, solves, products and the banded part of the
inverse (Takahashi recurrences) of symmetric ones; LU with partial pivoting for indefinite ones.

Storage: ``U[i, k] = A[i, i + k]`` for k = 0..p (upper band by rows), p = half-bandwidth.
The factor is stored the same way: ``L[j, k] = L_{j+k, j}`` (unit lower, k >= 1) and ``d``.
General (LU) storage: ``A[i, k] = A_{i, i + k - p}`` for k = 0..2p.
All kernels are serial numba with ``cache=True``.
"""
from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np
import scipy.sparse as sp


def bandwidth(A: sp.spmatrix) -> int:
    A = sp.coo_matrix(A)
    return int(np.max(np.abs(A.row - A.col))) if A.nnz else 0


def to_band(A: sp.spmatrix, p: int | None = None) -> np.ndarray:
    """Upper band storage of a symmetric sparse matrix."""
    A = sp.coo_matrix(A)
    if p is None:
        p = bandwidth(A)
    n = A.shape[0]
    U = np.zeros((n, p + 1))
    keep = A.col >= A.row
    r, c, v = A.row[keep], A.col[keep], A.data[keep]
    np.add.at(U, (r, c - r), v)
    return U


@nb.njit(cache=True)
def ldl_factor(U):
    """LDL^T of a symmetric positive-definite band matrix; returns (L, d)."""
    n, q = U.shape
    p = q - 1
    L = np.zeros((n, q))
    d = np.zeros(n)
    for j in range(n):
        s = U[j, 0]
        for k in range(max(0, j - p), j):
            lj = L[k, j - k]
            s -= lj * lj * d[k]
        if s <= 0.0:
            raise ValueError("matrix is not positive definite")
        d[j] = s
        for i in range(j + 1, min(n, j + p + 1)):
            s = U[j, i - j]
            for k in range(max(0, i - p), j):
                s -= L[k, i - k] * L[k, j - k] * d[k]
            L[j, i - j] = s / d[j]
    return L, d


PADDED = 8        # half-bandwidth of the padded storage ``ldl_solve`` takes its fast path on ...
PADDED_WIDE = 10  # ... and of the wide one, for half-bandwidths 9 and 10 (PADDED < p <= PADDED_WIDE)


def pad(L: np.ndarray) -> np.ndarray:
    """``L`` with zero bands up to ``PADDED`` (or ``PADDED_WIDE`` where it is wider; unchanged
    beyond): the storage on which ``ldl_solve`` runs its branch-free substitution. Zero bands
    add exact zeros only (s - 0 * w = s), so the result is that of the unpadded factor."""
    n, q = L.shape
    width = PADDED if q - 1 <= PADDED else PADDED_WIDE if q - 1 <= PADDED_WIDE else q - 1
    if q - 1 == width:
        return L
    out = np.zeros((n, width + 1))
    out[:, :q] = L
    return out


@nb.njit(cache=True)
def ldl_solve(L, d, b, x):
    """Solve (L D L^T) x = b; ``x`` may alias ``b``.

    A factor stored with exactly ``PADDED`` or ``PADDED_WIDE`` bands (``pad``: every preset
    catenary mesh here) takes ``_ldl_solve_registers``, the same operations in the same order
    with the band's last values held in registers and no branch (docs/PHYSICS.md, "Cost of a
    run"); any other the general one."""
    if L.shape[1] == PADDED + 1:
        _ldl_solve_registers(L, d, b, x, False)
    elif L.shape[1] == PADDED_WIDE + 1:
        _ldl_solve_registers(L, d, b, x, True)
    else:
        ldl_solve_general(L, d, b, x)


@nb.njit(cache=True)
def ldl_solve_general(L, d, b, x):
    """``ldl_solve`` for any half-bandwidth: column-oriented forward sweep, a division pass,
    row-oriented backward sweep with the newest value last (the reference order
    ``_ldl_solve_registers`` keeps)."""
    n, q = L.shape
    p = q - 1
    for i in range(n):
        x[i] = b[i]
    for k in range(n):  # forward, column oriented
        xk = x[k]
        if xk != 0.0:
            for m in range(1, min(p, n - 1 - k) + 1):
                x[k + m] -= L[k, m] * xk
    for i in range(n):
        x[i] /= d[i]
    for i in range(n - 1, -1, -1):  # backward, m = p .. 1
        s = x[i]
        for m in range(min(p, n - 1 - i), 0, -1):
            s -= L[i, m] * x[i + m]
        x[i] = s


@nb.njit(cache=True)
def _ldl_solve_registers(L, d, b, x, wide):
    """``ldl_solve`` on a factor stored with 8 bands, or 10 where ``wide`` (``pad``), its
    operations in the general order: the forward substitution row by row (row j subtracts
    L_{j,k} w_k for k = j - p .. j - 1, as the column-oriented sweep does; a zero w_k or a zero
    band adds an exact zero where the sweep skips it), 1/d_i applied at the start of each
    backward row (the division pass), the backward sums m = p .. 1. The last p values of each
    sweep live in scalars (w1 = the latest) instead of being stored and reloaded, and both
    sweeps take the newest value last, so a row waits on the previous one for one
    multiply-add. ``wide`` is the same for the whole call: the compiler splits the loops
    into a copy for each width, so the 8-band one does what it did before the wide one
    existed. The backward sums once ran m = 1 .. p (p dependent multiply-adds a row) and the
    rows tested their band: this order and the padding made the solve about 0.5x as long
    (``python -m bench``). The order moved the last bits: EN 50318:2002 contact forces by
    <= 1.4e-9 N, sigma by <= 3e-11 N, inside the numerics fingerprint's round-off tolerance,
    so NUMERICS_VERSION and the stored runs stand. The wide path (the Datong-Xi'an-like line
    at h 1 m, band 9) gives the general path's results bit for bit."""
    n = L.shape[0]
    p = 10 if wide else 8
    w1 = w2 = w3 = w4 = w5 = w6 = w7 = w8 = w9 = w10 = 0.0     # rows before the first: zero
    for j in range(n):
        s = b[j]
        if j >= p:
            if wide:
                s -= L[j - 10, 10] * w10
                s -= L[j - 9, 9] * w9
            s -= L[j - 8, 8] * w8
            s -= L[j - 7, 7] * w7
            s -= L[j - 6, 6] * w6
            s -= L[j - 5, 5] * w5
            s -= L[j - 4, 4] * w4
            s -= L[j - 3, 3] * w3
            s -= L[j - 2, 2] * w2
            s -= L[j - 1, 1] * w1
        else:   # the first rows: the terms that exist
            for k in range(p, 0, -1):
                if j >= k:
                    s -= L[j - k, k] * (w10, w9, w8, w7, w6, w5, w4, w3, w2, w1)[10 - k]
        x[j] = s
        w10, w9, w8, w7, w6, w5, w4, w3, w2, w1 = w9, w8, w7, w6, w5, w4, w3, w2, w1, s
    y1 = y2 = y3 = y4 = y5 = y6 = y7 = y8 = y9 = y10 = 0.0     # rows after the last: zero (so are their bands)
    for i in range(n - 1, -1, -1):
        s = x[i] / d[i]
        if wide:
            s -= L[i, 10] * y10
            s -= L[i, 9] * y9
        s -= L[i, 8] * y8
        s -= L[i, 7] * y7
        s -= L[i, 6] * y6
        s -= L[i, 5] * y5
        s -= L[i, 4] * y4
        s -= L[i, 3] * y3
        s -= L[i, 2] * y2
        s -= L[i, 1] * y1
        x[i] = s
        y10, y9, y8, y7, y6, y5, y4, y3, y2, y1 = y9, y8, y7, y6, y5, y4, y3, y2, y1, s


@nb.njit(cache=True)
def band_matvec(U, x, y):
    """y = A x for symmetric band A."""
    n, q = U.shape
    p = q - 1
    for i in range(n):
        y[i] = 0.0
    for i in range(n):
        xi = x[i]
        s = U[i, 0] * xi
        for k in range(1, min(p, n - 1 - i) + 1):
            a = U[i, k]
            s += a * x[i + k]
            y[i + k] += a * xi
        y[i] += s


@nb.njit(cache=True)
def band_inverse(L, d, W):
    """Entries of A^{-1} within half-bandwidth W (>= p): Z[i, k] = (A^{-1})[i, i + k]."""
    n, q = L.shape
    p = q - 1
    Z = np.zeros((n, W + 1))
    for i in range(n - 1, -1, -1):
        mmax = min(p, n - 1 - i)
        for j in range(min(n - 1, i + W), i, -1):
            s = 0.0
            for m in range(1, mmax + 1):
                r = i + m
                if j >= r:
                    s -= L[i, m] * Z[r, j - r]
                else:
                    s -= L[i, m] * Z[j, r - j]
            Z[i, j - i] = s
        s = 1.0 / d[i]
        for m in range(1, mmax + 1):
            s -= L[i, m] * Z[i, m]
        Z[i, 0] = s
    return Z


@nb.njit(cache=True)
def band_decay(Z):
    """Largest |Z_ij| / sqrt(Z_ii Z_jj) on the outermost stored diagonal."""
    n, q = Z.shape
    W = q - 1
    worst = 0.0
    for i in range(n - W):
        r = abs(Z[i, W]) / np.sqrt(Z[i, 0] * Z[i + W, 0])
        if r > worst:
            worst = r
    return worst


def local_inverse(L: np.ndarray, d: np.ndarray, tol: float = 1e-13, w_max: int = 4096) -> np.ndarray:
    """Band of the inverse wide enough that entries beyond it are below ``tol`` (relative).

    The inverse of a Newmark effective stiffness decays exponentially with distance (its
    Green's function has a length of about c*dt), so a narrow band holds all of it that
    matters to round-off; the width is grown until the outer diagonal is below ``tol``.
    """
    p = L.shape[1] - 1
    W = max(4 * p, 16)
    while True:
        W = min(W, L.shape[0] - 1)
        Z = band_inverse(L, d, W)
        if W >= L.shape[0] - 1 or band_decay(Z) < tol:
            return Z
        if W >= w_max:
            raise ValueError(
                f"inverse of the effective stiffness decays too slowly (band {W}); reduce the time step"
            )
        W *= 2


class Diagonals(NamedTuple):
    """Which off-diagonals of a band matrix by diagonals ``dia_matvec`` takes, and how:
    ``ks`` the nonzero ones (ascending); a sparse one (few nonzero entries) by its entries
    ``rows[ptr[c]:ptr[c + 1]]`` (i of each nonzero D[k, i]), a dense one (ptr[c] == ptr[c + 1])
    by whole rows."""

    ks: np.ndarray
    ptr: np.ndarray
    rows: np.ndarray


SPARSE_DIAGONAL = 1 / 8   # a diagonal with fewer nonzero entries than this share of n is taken entry by entry


def diagonals(D: np.ndarray) -> Diagonals:
    """The ``Diagonals`` of ``D`` (``D[k, i] = A[i, i + k]``): zero ones left out."""
    ks, ptr, rows = [], [0], []
    for k in range(1, D.shape[0]):
        nz = np.flatnonzero(D[k])
        if nz.size == 0:
            continue
        ks.append(k)
        if nz.size < SPARSE_DIAGONAL * D.shape[1]:
            rows.extend(nz)
        ptr.append(len(rows))
    return Diagonals(np.array(ks, np.int64), np.array(ptr, np.int64), np.array(rows, np.int64))


@nb.njit(cache=True)
def dia_matvec(D, dg, x, y):
    """y = A x for a symmetric band matrix stored by diagonals, D[k, i] = A[i, i + k], taking
    the off-diagonals of ``dg`` (``diagonals``: a zero entry adds an exact zero, so the ones
    left out change nothing). Row i gets its terms in the order diagonal, then for each k the
    one of A[i, i + k], then that of A[i, i - k]; on a dense diagonal the two are added in one
    contiguous loop over the rows that have both (one pass over y for each k, not two), so the
    loops vectorise."""
    q, n = D.shape
    ks, ptr, rows = dg
    for i in range(n):
        y[i] = D[0, i] * x[i]
    for c in range(ks.size):
        k = ks[c]
        if ptr[c + 1] > ptr[c]:                  # sparse: the terms A[i, i + k] of every row first
            for e in range(ptr[c], ptr[c + 1]):
                i = rows[e]
                y[i] += D[k, i] * x[i + k]
            for e in range(ptr[c], ptr[c + 1]):
                i = rows[e]
                y[i + k] += D[k, i] * x[i]
            continue
        for i in range(min(k, n - k)):          # rows above the lower band: A[i, i + k] only
            y[i] += D[k, i] * x[i + k]
        if n > 2 * k:
            _add_pair(y[k:n - k], D[k, k:n - k], x[2 * k:], D[k, :n - 2 * k], x[:n - 2 * k])
        for i in range(max(n - k, k), n):        # rows below the upper band: A[i, i - k] only
            y[i] += D[k, i - k] * x[i - k]


@nb.njit(cache=True)
def _add_pair(y, du, xu, dl, xl):
    """y += du xu, then + dl xl, entry by entry (views starting at 0, so the loop vectorises)."""
    for t in range(y.size):
        y[t] = (y[t] + du[t] * xu[t]) + dl[t] * xl[t]


@nb.njit(cache=True)
def dia_matvec_add(D, x, y):
    """y += A x for a symmetric band matrix stored by diagonals, D[k, i] = A[i, i + k]."""
    q, n = D.shape
    for i in range(n):
        y[i] += D[0, i] * x[i]
    for k in range(1, q):
        for i in range(n - k):
            y[i] += D[k, i] * x[i + k]
        for i in range(n - k):
            y[i + k] += D[k, i] * x[i]


def to_general(U: np.ndarray) -> np.ndarray:
    """General band storage ``A[i, k] = A_{i, i + k - p}`` (k = 0..2p) of a symmetric band ``U``."""
    n, q = U.shape
    p = q - 1
    A = np.zeros((n, 2 * p + 1))
    A[:, p:] = U
    for k in range(1, p + 1):
        A[k:, p - k] = U[:-k, k]
    return A


@nb.njit(cache=True)
def lu_factor(A):
    """LU with partial (row) pivoting of a general band matrix, ``A[i, k] = A_{i, i + k - p}``
    (k = 0..2p), as LAPACK's gbtrf: P A = L D V with L unit lower (half-bandwidth p) and V unit
    upper (the interchanges widen it to 2p). For indefinite matrices such as K - sigma M,
    where LDL^T without pivoting is unstable.

    Returns (Lm, V, rd, piv, info): multipliers ``Lm[j, m - 1] = L_{j + m, j}`` (m = 1..p),
    ``V[i, k] = V_{i, i + k}`` (k = 1..2p; column 0 unused), ``rd = 1 / diag(D)``, ``piv[j]``
    the row swapped with row j at step j, info = 1 + the first zero pivot (0: none). V and
    1/D rather than U = D V keep a division off the back substitution's critical path."""
    n, q = A.shape
    p = (q - 1) // 2
    W = np.zeros((n, 3 * p + 1))         # W[i, c] = working entry (i, i - p + c)
    W[:, :q] = A
    Lm = np.zeros((n, p))
    rd = np.zeros(n)
    piv = np.arange(n)
    info = 0
    for j in range(n):
        last = min(n - 1, j + p)
        end = min(n - 1, j + 2 * p)
        r_max, a_max = j, abs(W[j, p])
        for r in range(j + 1, last + 1):
            a = abs(W[r, j - r + p])
            if a > a_max:
                r_max, a_max = r, a
        piv[j] = r_max
        if r_max != j:
            for c in range(j, end + 1):
                t = W[j, c - j + p]
                W[j, c - j + p] = W[r_max, c - r_max + p]
                W[r_max, c - r_max + p] = t
        if a_max == 0.0:
            if info == 0:
                info = j + 1
            continue
        rd[j] = 1.0 / W[j, p]
        for c in range(j + 1, end + 1):
            W[j, c - j + p] *= rd[j]
        for r in range(j + 1, last + 1):
            m = W[r, j - r + p]
            Lm[j, r - j - 1] = m * rd[j]
            if m != 0.0:
                for c in range(j + 1, end + 1):
                    W[r, c - r + p] -= m * W[j, c - j + p]
    return Lm, np.ascontiguousarray(W[:, p:]), rd, piv, info


@nb.njit(cache=True)
def lu_solve(Lm, V, rd, piv, x):
    """x <- A^{-1} x from ``lu_factor``'s factors, in place. Each row's sum runs from the far
    end of the band inwards, so only its last term waits for the previous row."""
    n, p = Lm.shape
    w = V.shape[1] - 1
    for j in range(n):                  # L: interchange (a no-op when piv[j] == j), eliminate
        r = piv[j]
        xj = x[r]
        x[r] = x[j]
        x[j] = xj
        for m in range(1, min(p, n - 1 - j) + 1):
            x[j + m] -= Lm[j, m - 1] * xj
    for i in range(n - 1, -1, -1):      # D V
        s = x[i] * rd[i]
        for k in range(min(w, n - 1 - i), 0, -1):
            s -= V[i, k] * x[i + k]
        x[i] = s
