"""Lowest modes of K phi = w^2 M phi for large banded K, M (sparse shift-invert, sliced).

A single shift-invert Lanczos run for ~2000 modes needs ~4000 Lanczos vectors, whose
orthogonalisation costs more than a dense solve. The spectrum is therefore cut into slices
of ~``slice_size`` eigenvalues (ARPACK's cost grows about quadratically with the slice, the
shift's factorisation is cheap on a band: 20 is the fastest measured on EN 50318, 5.3 s vs
11.5 s for 100): the number of eigenvalues below a shift s is the number of
negative pivots of K - s M (Sylvester's law of inertia, a banded LDL^T costing milliseconds),
so slice bounds are placed by bisection on that count, each slice is solved by ``eigsh`` in
shift-invert mode about its middle, and the count of the eigenvalues it returns inside its
bounds is checked against the inertia: no mode is missed or found twice.
Small problems go to a dense ``eigh``.
"""
from __future__ import annotations

import ctypes
from contextlib import contextmanager

import numba as nb
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import banded


# ARPACK's convergence test, ||OP y - nu y|| <= TOL |nu| (default: machine precision). 1e-10 cuts
# the Lanczos steps by ~20 %; measured on EN 50318 against the default the eigenvalues agree to
# 1e-14 (their error goes as TOL^2) and the M-orthogonality of the modes stays ~1e-9, the level
# the round-off of the shifted solves sets: far below the FE discretisation error.
TOL = 1e-10


@nb.njit(cache=True)
def _negative_pivots(U):
    """Number of negative pivots of the LDL^T (no pivoting) of a symmetric band matrix."""
    n, q = U.shape
    p = q - 1
    L = np.zeros((n, q))
    d = np.zeros(n)
    neg = 0
    scale = 0.0
    for i in range(n):
        scale = max(scale, abs(U[i, 0]))
    for j in range(n):
        s = U[j, 0]
        for k in range(max(0, j - p), j):
            lj = L[k, j - k]
            s -= lj * lj * d[k]
        if abs(s) < 1e-14 * scale:      # exactly singular shift: nudge (caller avoids eigenvalues)
            s = -1e-14 * scale
        d[j] = s
        if s < 0.0:
            neg += 1
        for i in range(j + 1, min(n, j + p + 1)):
            s2 = U[j, i - j]
            for k in range(max(0, i - p), j):
                s2 -= L[k, i - k] * L[k, j - k] * d[k]
            L[j, i - j] = s2 / d[j]
    return neg


class Inertia:
    """Eigenvalue counts of the pencil (K, M) from the bands of K and M (built once)."""

    def __init__(self, K, M):
        p = max(banded.bandwidth(K), banded.bandwidth(M))
        self.Kb, self.Mb = banded.to_band(K, p), banded.to_band(M, p)

    def __call__(self, lam: float) -> int:
        return int(_negative_pivots(self.Kb - lam * self.Mb))


def count_below(K: sp.spmatrix, M: sp.spmatrix, lam: float) -> int:
    """Number of eigenvalues w^2 < lam."""
    return Inertia(K, M)(lam)


def _bound_for_count(count, target: int, lo: float, n_lo: int, slack: int) -> tuple[float, int]:
    """A shift hi > lo with target <= count(hi) <= target + slack: a guess from the mode
    density below lo (counts grow about linearly with frequency), then bisection in frequency."""
    f_lo = np.sqrt(max(lo, 0.0))
    f_hi = f_lo * target / n_lo * 1.02 if n_lo > 0 else 1.0
    n_hi = count(f_hi**2)
    while n_hi < target:
        f_lo, n_lo = f_hi, n_hi
        f_hi *= 1.5
        n_hi = count(f_hi**2)
    for _ in range(60):
        if n_hi <= target + slack:
            break
        f_mid = 0.5 * (f_lo + f_hi)
        n_mid = count(f_mid**2)
        if n_mid >= target:
            f_hi, n_hi = f_mid, n_mid
        else:
            f_lo, n_lo = f_mid, n_mid
    return f_hi**2, n_hi


def shift_invert(K, M, sigma: float) -> spla.LinearOperator:
    """(K - sigma M)^-1 by banded LU with partial pivoting (LAPACK gbtrf/gbtrs): the catenary
    is banded (half-bandwidth ~5), where this solve is ~10x cheaper than SuperLU's."""
    A = sp.coo_matrix(K - sigma * M)
    n = A.shape[0]
    p = int(np.max(np.abs(A.row - A.col))) if A.nnz else 0
    ab = np.zeros((3 * p + 1, n))
    np.add.at(ab, (2 * p + A.row - A.col, A.col), A.data)
    lu, piv, info = sla.lapack.dgbtrf(ab, p, p)
    if info != 0:
        raise np.linalg.LinAlgError(f"K - sigma M singular at sigma = {sigma:.6g} (gbtrf info {info})")

    def solve(x):
        y, inf = sla.lapack.dgbtrs(lu, p, p, np.asarray(x, float).ravel(), piv)
        return y

    return spla.LinearOperator((n, n), matvec=solve, dtype=float)


def _openblas_threads():
    """(set, previous count) of every OpenBLAS loaded in this process (Linux; else none)."""
    out = []
    try:
        with open("/proc/self/maps") as f:
            paths = {line.split()[-1] for line in f if "openblas" in line.lower() and line.rstrip().endswith(".so")}
    except OSError:
        return out
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for suffix in ("64_", "", "_"):
            get = getattr(lib, f"scipy_openblas_get_num_threads{suffix}", None)
            put = getattr(lib, f"scipy_openblas_set_num_threads{suffix}", None)
            if get is None or put is None:
                get = getattr(lib, f"openblas_get_num_threads{suffix}", None)
                put = getattr(lib, f"openblas_set_num_threads{suffix}", None)
            if get is not None and put is not None:
                put.argtypes = [ctypes.c_int]
                out.append((put, int(get())))
                break
    return out


@contextmanager
def single_thread_blas():
    """ARPACK's work is BLAS-2 on vectors of a few thousand entries: extra BLAS threads buy
    nothing and, on a busy machine, cost 3x (measured on the 2-core box: 27 s vs 7.8 s)."""
    handles = _openblas_threads()
    for put, _ in handles:
        put(1)
    try:
        yield
    finally:
        for put, n in handles:
            put(n)


def _slice(K, M, lo: float, hi: float, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The k eigenpairs in (lo, hi]."""
    sigma = (0.5 * (np.sqrt(lo) + np.sqrt(hi)))**2
    extra = max(10, k // 3)
    op = shift_invert(K, M, sigma)      # one factorisation per shift, reused by every retry
    for _ in range(6):
        nev = min(k + extra, K.shape[0] - 2)
        w, v = spla.eigsh(K, nev, M, sigma=sigma, which="LM", OPinv=op, tol=TOL)
        keep = (w > lo) & (w <= hi)
        if np.count_nonzero(keep) == k:
            return w[keep], v[:, keep]
        extra *= 2
    raise RuntimeError(f"eigsh found {np.count_nonzero(keep)} of the {k} eigenvalues in ({lo:.4g}, {hi:.4g}]")


def lowest_modes(K: sp.spmatrix, M: sp.spmatrix, n_modes: int | None = None,
                 cutoff_hz: float | None = None, slice_size: int = 20,
                 dense_below: int = 1200) -> tuple[np.ndarray, np.ndarray]:
    """(w^2 ascending, M-orthonormal mode shapes as columns): the ``n_modes`` lowest, or all
    with frequency <= ``cutoff_hz`` (both given: the smaller set)."""
    K = sp.csr_matrix(K)
    M = sp.csr_matrix(M)
    n = K.shape[0]
    if n_modes is None and cutoff_hz is None:
        raise ValueError("give the number of modes or a cut-off frequency")
    N = n if n_modes is None else min(int(n_modes), n)
    lam_c = np.inf if cutoff_hz is None else (2 * np.pi * cutoff_hz)**2
    count = Inertia(K, M)
    if np.isfinite(lam_c):
        N = min(N, count(lam_c))
    if N == 0:
        return np.zeros(0), np.zeros((n, 0))
    if n <= dense_below or N > n - 3:
        w, v = sla.eigh(K.toarray(), M.toarray(), subset_by_index=[0, N - 1])
    else:
        ws, vs = [], []
        lo, n_lo = 0.0, 0
        with single_thread_blas():
            while n_lo < N:
                target = min(n_lo + slice_size, N)
                if target == N and np.isfinite(lam_c) and n_modes is None:
                    hi, n_hi = lam_c, N
                else:
                    hi, n_hi = _bound_for_count(count, target, lo, n_lo, max(2, slice_size // 4))
                w, v = _slice(K, M, lo, hi, n_hi - n_lo)
                ws.append(w)
                vs.append(v)
                lo, n_lo = hi, n_hi
        w = np.concatenate(ws)
        v = np.hstack(vs)
        order = np.argsort(w)
        w, v = w[order][:N], v[:, order][:, :N]
    v = v / np.sqrt(np.einsum("ij,ij->j", v, M @ v))
    return w, v
