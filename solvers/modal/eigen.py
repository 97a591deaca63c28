"""Lowest modes of K phi = w^2 M phi for large banded K, M (shift-invert Lanczos, sliced).

A single shift-invert Lanczos run for ~2000 modes needs ~4000 Lanczos vectors, whose
orthogonalisation costs more than a dense solve. The spectrum is therefore cut into slices
of ~``slice_size`` eigenvalues (ARPACK's cost grows about quadratically with the slice, the
shift's factorisation is cheap on a band: on EN 50318 100 took twice as long as 20, and 12 to
24 cost about the same): the number of eigenvalues below a shift s is the number of negative
pivots of K - s M (Sylvester's law of inertia, a banded LDL^T costing ~0.2 ms), so slice bounds
are placed by bisection on that count, clear of eigenvalues (a bound inside one of the tight
clusters of the repeated spans would split it between two slices), and the count of the
eigenvalues a slice returns inside its bounds is checked against the inertia: no mode is missed
or found twice.

Each slice (lo, hi] is a standard symmetric problem: with M = C C^T (banded Cholesky) its
eigenvalues are the largest |nu| of OP = C^T (K - sigma M)^-1 C, lambda = sigma + 1/nu, and the
modes are phi = C^-T y. So ARPACK (``eigsh``, mode 1) needs neither M products nor M-inner
products, and each Lanczos step is one numba call: two band products and a band LU solve with
partial pivoting (K - sigma M is indefinite). The shift is the middle of the slice in lambda,
so the slice is exactly the k eigenvalues nearest to it and ARPACK is asked for k + 1 (each
extra one costs Lanczos steps: the k + 10 about the middle in frequency of the generalised form
took 1.5x as long). On EN 50318 (4791 DOFs, 1459 modes to 80 Hz) this is 2.6x faster than
the generalised shift-invert form with LAPACK band solves and a machine-precision tolerance.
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

from ..fe import banded


# ARPACK's convergence test, ||OP y - nu y|| <= TOL |nu| (default: machine precision, 10-15 %
# more Lanczos steps). The eigenvalues' error goes as TOL^2: they are the default's to round-off
# (both within 7e-13 of main's). The vectors' error goes as TOL: within a slice it only turns
# near-equal modes into one another (a slice's Ritz vectors are orthonormal to round-off), across
# a slice bound it is ~ TOL * slice width / GAP. Measured M-orthogonality, EN 50318 /
# datong-xian-like: 3e-11 / 5e-11 (default 2e-13 / 6e-13, main 4e-10 / 6e-12, TOL 1e-10 1e-9 /
# 6e-11), and sigma at 300 km/h main's to 3e-11 N (forces to 1e-8 N): far below what matters.
TOL = 1e-11
GAP = 1e-4       # relative clearance of a slice bound from the nearest eigenvalue
MAXITER = 50     # ARPACK restarts before a slice is retried with more eigenvalues (median 4)


@nb.njit(cache=True)
def _negative_pivots(Kb, Mb, lam):
    """Number of negative pivots of the LDL^T (no pivoting) of K - lam M, from the upper bands
    of K and M; right-looking, each pivot updating the p x p window below it."""
    n, q = Kb.shape
    p = q - 1
    W = Kb - lam * Mb                    # W[i, k] = working (K - lam M)[i, i + k]
    scale = 0.0
    for i in range(n):
        scale = max(scale, abs(W[i, 0]))
    l = np.empty(q)
    neg = 0
    for j in range(n):
        d = W[j, 0]
        if abs(d) < 1e-14 * scale:      # exactly singular shift: nudge (caller avoids eigenvalues)
            d = -1e-14 * scale
        if d < 0.0:
            neg += 1
        m = min(p, n - 1 - j)
        for a in range(1, m + 1):
            l[a] = W[j, a] / d
        for a in range(1, m + 1):
            la = l[a] * d
            for b in range(a, m + 1):
                W[j + a, b - a] -= la * l[b]
    return neg


class Pencil:
    """The pencil (K, M) in band form (built once): eigenvalue counts, the shift-inverted
    operator of the standard form, and the mode shapes from its eigenvectors."""

    def __init__(self, K, M):
        p = max(banded.bandwidth(K), banded.bandwidth(M))
        self.Kb, self.Mb = banded.to_band(K, p), banded.to_band(M, p)
        L, d = banded.ldl_factor(self.Mb)            # M = C C^T, C = L sqrt(d)
        sd = np.sqrt(d)
        C = L * sd[:, None]
        C[:, 0] = sd
        self.C = C                                   # C[j, k] = C_{j+k, j}
        self.D = np.ascontiguousarray(C.T)           # by diagonals, for the vectorised products

    def count(self, lam: float) -> int:
        """Number of eigenvalues below ``lam`` (Sylvester: negative pivots of K - lam M)."""
        return int(_negative_pivots(self.Kb, self.Mb, lam))

    def shift_invert(self, sigma: float) -> spla.LinearOperator:
        """OP = C^T (K - sigma M)^-1 C, whose eigenvalues are 1 / (lambda - sigma)."""
        Lm, V, rd, piv, info = banded.lu_factor(banded.to_general(self.Kb - sigma * self.Mb))
        if info != 0:
            raise np.linalg.LinAlgError(f"K - sigma M singular at sigma = {sigma:.6g} (pivot {info})")
        D = self.D
        n = D.shape[1]
        t = np.empty(n)

        def apply(x):
            y = np.empty(n)
            _apply(D, Lm, V, rd, piv, x.reshape(-1), y, t)
            return y

        return spla.LinearOperator((n, n), matvec=apply, dtype=float)

    def modes(self, Y: np.ndarray) -> np.ndarray:
        """phi = C^-T y for each column of Y, as a C-ordered array."""
        X = np.empty(Y.shape)
        _back_substitute(self.C, Y, X)
        return X


@nb.njit(cache=True)
def _apply(D, Lm, V, rd, piv, x, y, t):
    """y = C^T A^-1 C x: one call per Lanczos step (D[k, i] = C_{i+k, i}, A = LU factors)."""
    q, n = D.shape
    for i in range(n):
        t[i] = D[0, i] * x[i]
    for k in range(1, q):
        for i in range(n - k):
            t[i + k] += D[k, i] * x[i]
    banded.lu_solve(Lm, V, rd, piv, t)
    for i in range(n):
        y[i] = D[0, i] * t[i]
    for k in range(1, q):
        for i in range(n - k):
            y[i] += D[k, i] * t[i + k]


@nb.njit(cache=True)
def _back_substitute(C, Y, X):
    """X = C^-T Y, C lower band (C[j, k] = C_{j+k, j}). Row by row, so that a column-ordered Y
    (ARPACK's) is read through a few cache lines per column: transposed on the way."""
    n, q = C.shape
    for j in range(n - 1, -1, -1):
        for m in range(X.shape[1]):
            X[j, m] = Y[j, m]
        for k in range(1, min(q - 1, n - 1 - j) + 1):
            c = C[j, k]
            for m in range(X.shape[1]):
                X[j, m] -= c * X[j + k, m]
        r = 1.0 / C[j, 0]
        for m in range(X.shape[1]):
            X[j, m] *= r


def count_below(K: sp.spmatrix, M: sp.spmatrix, lam: float) -> int:
    """Number of eigenvalues w^2 < lam."""
    return Pencil(K, M).count(lam)


def _bound_for_count(count, target: int, lo: float, n_lo: int, slack: int) -> tuple[float, int]:
    """A shift hi > lo with target <= count(hi) <= target + slack, clear of eigenvalues: the
    count grows about linearly with frequency, so regula falsi in frequency (bisection where it
    stalls) aiming at the middle of the range; ~2 counts per slice."""
    aim = target + 0.5 * slack
    f_a, n_a = np.sqrt(max(lo, 0.0)), n_lo          # count(f_a^2) < target
    f_b = n_b = None                                 # count(f_b^2) > target + slack
    f = f_a * aim / n_a if n_a > 0 else 1.0
    for _ in range(60):
        n_f = count(f**2)
        if target <= n_f <= target + slack:
            break
        if f_b is not None and f_b - f_a < GAP * f_b:    # a cluster across the range: take it whole
            f = f_b
            break
        if n_f < target:
            f_a, n_a = f, n_f
        else:
            f_b, n_b = f, n_f
        if f_b is None:
            f = f_a * aim / n_a if n_a > 0 else 2.0 * f_a
        else:
            f = f_a + (aim - n_a) / (n_b - n_a) * (f_b - f_a)
            if not f_a + 0.05 * (f_b - f_a) < f < f_b - 0.05 * (f_b - f_a):
                f = 0.5 * (f_a + f_b)
    # clear of eigenvalues by GAP: a bound inside a tight cluster (the spans repeat: EN 50318 has
    # clusters 1e-8 wide) splits it between two slices, whose vectors are then orthogonal only
    # to ~ TOL * slice width / cluster width (EN 50318 in 16-mode slices: 2e-7, on main too)
    lam = f**2
    below = count(lam * (1 - GAP))
    for _ in range(20):
        above = count(lam * (1 + GAP))
        if below == above:
            return lam, above
        lam *= (1 + GAP) / (1 - GAP)        # the next window starts where this one ended
        below = above
    return lam, count(lam)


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
    """ARPACK's work is BLAS-2 on vectors of a few thousand entries, the modal basis's products
    after it a few GFlop: extra BLAS threads buy little and, on a busy machine, cost 3x
    (measured on the 2-core box: ARPACK 27 s vs 7.8 s, residual modes 0.5 s vs 0.17 s)."""
    handles = _openblas_threads()
    for put, _ in handles:
        put(1)
    try:
        yield
    finally:
        for put, n in handles:
            put(n)


def _slice(pencil: Pencil, lo: float, hi: float, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The k eigenpairs in (lo, hi], ascending; eigenvectors of the standard form (``Pencil.modes``)."""
    sigma = 0.5 * (lo + hi)      # the slice is then exactly the k eigenvalues nearest sigma
    op = pencil.shift_invert(sigma)      # one factorisation per shift, reused by every retry
    n = op.shape[0]
    v0 = np.random.default_rng(0).uniform(-1.0, 1.0, n)     # reproducible modes
    extra, keep = 1, np.zeros(0, int)
    for _ in range(6):
        try:
            nu, y = spla.eigsh(op, min(k + extra, n - 2), which="LM", tol=TOL, maxiter=MAXITER, v0=v0)
        except spla.ArpackNoConvergence:
            # a tight cluster across the edge of the wanted set stalls the restarts (a
            # thousand, seen with 12-mode slices): move the edge
            extra *= 4
            continue
        w = sigma + 1.0 / nu
        keep = np.flatnonzero((w > lo) & (w <= hi))
        if keep.size == k:
            keep = keep[np.argsort(w[keep])]
            return w[keep], y[:, keep]
        extra *= 4
    raise RuntimeError(f"eigsh found {keep.size} of the {k} eigenvalues in ({lo:.4g}, {hi:.4g}]")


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
    pencil = Pencil(K, M)
    count = pencil.count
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
                w, v = _slice(pencil, lo, hi, n_hi - n_lo)
                ws.append(w)
                vs.append(v)
                lo, n_lo = hi, n_hi
        w = np.concatenate(ws)[:N]                   # slices ascending and disjoint: sorted
        v = pencil.modes(np.hstack(vs)[:, :N])
    v /= np.sqrt(np.einsum("ij,ij->j", v, M @ v))
    return w, v
