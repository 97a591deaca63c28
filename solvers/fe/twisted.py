"""Two-chain ("twisted") LDL^T of a symmetric positive-definite band matrix: the FE time
loop's substitution, two independent recurrences interleaved in each sweep.

A banded substitution is latency bound: each row waits on the previous row's value for a
multiply and a subtract. Eliminated from both ends at once, the rows split into a top block
T = [0, m) in natural order, a bottom block B = [m + s, n) in reversed order and a separator
S = [m, m + s) of s = p or p + 1 rows (n = 2m + s, so the two blocks have the same length).
T and B are more than p rows apart, so with the order (T, B reversed, S) the factor is

    L = [[L_T, 0, 0], [0, L_B, 0], [L_ST, L_SB, L_S]],

L_T (with L_ST) the leading rows of the natural factor, L_B (with L_SB) those of the
reversed matrix's factor, and L_S D_S L_S^T the small dense Schur complement on S. The
forward sweeps of T and B run interleaved in one loop, then S is solved densely, then the
backward sweeps of T and B run interleaved: two chains in flight, so the sweeps are bound by
throughput, not latency. The result is that of ``banded.ldl_solve`` to round-off (other
sums, other roundings: ``tests/solvers/test_banded.py``).

Storage (``Twisted``): ``LT[j, k] = L_{j + k, j}`` of T (rows j + k >= m are S), ``LB[j, k]``
the same of B in reversed numbering (row j is n - 1 - j; reversed rows m .. m + s - 1 are S
rows m + s - 1 .. m), k = 1 .. w, the band padded to w (``width``) with exact zeros; ``rT``,
``rB`` the reciprocal pivots 1 / d (a multiply in the backward sweeps: two divisions a row
pair would bound them); ``Ls`` (s, s) unit lower and ``ds`` the Schur complement's factor. A
matrix with n < 2p + 2 is all separator (m = 0): a dense LDL^T.

The sweeps contract each multiply and subtract into one fused multiply-add (``fastmath``
"contract" only: no reassociation, the order of the terms is the written one).
"""
from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from .banded import ldl_factor

# the widths with a register copy of the sweeps (each copy costs ~3 s of first-run compile);
# a band is padded to the next of them, one wider than the last takes the loop copy
REGISTER_WIDTHS = (5, 8, 10)


class Twisted(NamedTuple):
    LT: np.ndarray   # (m, w + 1): T's factor by columns, LT[j, k] = L_{j + k, j}
    LB: np.ndarray   # (m, w + 1): the same of B, reversed
    rT: np.ndarray   # (m,): 1 / d of T's pivots
    rB: np.ndarray   # (m,): the same of B
    Ls: np.ndarray   # (s, s): the separator's Schur complement, unit lower
    ds: np.ndarray   # (s,)


def width(p: int) -> int:
    """The band the sweeps run on for a half-bandwidth p: the next register width, else p."""
    return next((w for w in REGISTER_WIDTHS if p <= w), p)


def split(n: int, p: int) -> tuple[int, int]:
    """(m, s): block length and separator size, n = 2m + s, s = p or p + 1; (0, n) for n < 2p + 2."""
    if n < 2 * p + 2:
        return 0, n
    s = p + (n - p) % 2
    return (n - s) // 2, s


def twisted_factor(U: np.ndarray) -> Twisted:
    """The two-chain factor of the band matrix ``U`` (``banded.to_band`` storage)."""
    n, q = U.shape
    p = q - 1
    m, s = split(n, p)
    w = width(p)
    LT, LB = np.zeros((m, w + 1)), np.zeros((m, w + 1))
    dT, dB = np.zeros(m), np.zeros(m)
    if m > 0:
        Ur = np.zeros_like(U)             # the reversed matrix: Ur[i, k] = A[n-1-i, n-1-i-k]
        for k in range(q):
            Ur[:n - k, k] = U[:n - k, k][::-1]
        for V, L, d in ((U, LT, dT), (Ur, LB, dB)):
            Lc, dc = ldl_factor(np.ascontiguousarray(V[:m + s]))
            L[:, :q] = Lc[:m]
            d[:] = dc[:m]
    Ls, ds = _schur(U, LT, LB, dT, dB, s)
    return Twisted(LT, LB, 1.0 / dT, 1.0 / dB, Ls, ds)


@nb.njit(cache=True)
def _schur(U, LT, LB, dT, dB, s):
    """LDL^T of the separator's Schur complement A_SS - L_ST D_T L_ST^T - L_SB D_B L_SB^T."""
    m = dT.size
    p = U.shape[1] - 1
    S = np.zeros((s, s))
    for a in range(s):
        for c in range(a, s):
            v = U[m + a, c - a] if c - a <= p else 0.0
            for j in range(max(0, m + c - p), m):          # T rows reaching S rows a and c
                v -= dT[j] * LT[j, m + a - j] * LT[j, m + c - j]
            ta, tc = m + s - 1 - a, m + s - 1 - c           # reversed numbering: tc <= ta
            for j in range(max(0, ta - p), m):
                v -= dB[j] * LB[j, ta - j] * LB[j, tc - j]
            S[a, c] = v
            S[c, a] = v
    Ls = np.zeros((s, s))
    ds = np.zeros(s)
    for a in range(s):
        v = S[a, a]
        for c in range(a):
            v -= Ls[a, c] * Ls[a, c] * ds[c]
        if v <= 0.0:
            raise ValueError("matrix is not positive definite")
        ds[a] = v
        Ls[a, a] = 1.0
        for r in range(a + 1, s):
            v = S[r, a]
            for c in range(a):
                v -= Ls[r, c] * Ls[a, c] * ds[c]
            Ls[r, a] = v / ds[a]
    return Ls, ds


@nb.njit(cache=True, fastmath={"contract"})
def twisted_solve(f, b, x):
    """Solve A x = b on ``twisted_factor``'s factor ``f``; ``x`` may alias ``b``. One register
    copy of the sweeps for each of ``REGISTER_WIDTHS``, the loop copy for any other width."""
    w = f.LT.shape[1] - 1
    if w == 5:
        _sweeps(f, b, x, 5)
    elif w == 8:
        _sweeps(f, b, x, 8)
    elif w == 10:
        _sweeps(f, b, x, 10)
    else:
        _sweeps_loops(f, b, x)


@nb.njit(cache=True, fastmath={"contract"})
def _first_rows(f, b, x, rows):
    """Forward rows j < ``rows`` of both chains, their terms read back from x."""
    LT, LB = f.LT, f.LB
    w = LT.shape[1] - 1
    br, xr = b[::-1], x[::-1]        # B's rows in its own (reversed) numbering
    for j in range(rows):
        u = b[j]
        v = br[j]
        for k in range(min(j, w), 0, -1):
            u -= LT[j - k, k] * x[j - k]
            v -= LB[j - k, k] * xr[j - k]
        x[j] = u
        xr[j] = v


@nb.njit(cache=True)
def _separator(f, b, x):
    """The separator rows, between the sweeps: their right-hand side less T's and B's forward
    values, the dense Schur solve, the result into x[m: m + s]."""
    LT, LB, Ls, ds = f.LT, f.LB, f.Ls, f.ds
    m, q = LT.shape
    w = q - 1
    s = ds.size
    n = 2 * m + s
    for a in range(s):
        r = m + a
        v = b[r]
        for j in range(max(0, r - w), m):
            v -= LT[j, r - j] * x[j]
        t = m + s - 1 - a
        for j in range(max(0, t - w), m):
            v -= LB[j, t - j] * x[n - 1 - j]
        for c in range(a):
            v -= Ls[a, c] * x[m + c]
        x[r] = v
    for a in range(s - 1, -1, -1):
        v = x[m + a] / ds[a]
        for c in range(s - 1, a, -1):
            v -= Ls[c, a] * x[m + c]
        x[m + a] = v


@nb.njit(cache=True, fastmath={"contract"})
def _sweeps_loops(f, b, x):
    """Any width: the two chains with their terms read back from x."""
    LT, LB, rT, rB = f.LT, f.LB, f.rT, f.rB
    m, q = LT.shape
    w = q - 1
    s = f.ds.size
    xr = x[::-1]
    _first_rows(f, b, x, m)
    _separator(f, b, x)
    for j in range(m - 1, -1, -1):
        u = x[j] * rT[j]
        v = xr[j] * rB[j]
        for k in range(min(w, m + s - 1 - j), 0, -1):
            u -= LT[j, k] * x[j + k]
            v -= LB[j, k] * xr[j + k]
        x[j] = u
        xr[j] = v


@nb.njit(cache=True)
def _at(x, i, ok):
    """x[i] where ``ok`` (and i a row), else 0.0."""
    return x[i] if ok and 0 <= i < x.size else 0.0


@nb.njit(cache=True, inline="always")
def _sweeps(f, b, x, w):
    """Width ``w`` (a constant at each call: one copy of the loops per width): each chain's
    newest w values held in scalars (t1, r1 the newest), its terms taken oldest first, so a
    row waits on the previous one for one multiply and one subtract; the factor read flat at
    offsets the compiler knows."""
    m = f.rT.size
    s = f.ds.size
    n = 2 * m + s
    q = w + 1
    LT, LB, rT, rB = f.LT.ravel(), f.LB.ravel(), f.rT, f.rB
    br, xr = b[::-1], x[::-1]        # B's rows in its own (reversed) numbering
    _first_rows(f, b, x, min(m, w))
    full = m >= w             # the newest w rows of each chain, once there are w
    t1, t2, t3, t4, t5 = _at(x, w - 1, full), _at(x, w - 2, full), _at(x, w - 3, full), \
        _at(x, w - 4, full), _at(x, w - 5, full)
    t6, t7, t8, t9, t10 = _at(x, w - 6, full), _at(x, w - 7, full), _at(x, w - 8, full), \
        _at(x, w - 9, full), _at(x, w - 10, full)
    r1, r2, r3, r4, r5 = _at(x, n - w, full), _at(x, n - w + 1, full), _at(x, n - w + 2, full), \
        _at(x, n - w + 3, full), _at(x, n - w + 4, full)
    r6, r7, r8, r9, r10 = _at(x, n - w + 5, full), _at(x, n - w + 6, full), _at(x, n - w + 7, full), \
        _at(x, n - w + 8, full), _at(x, n - w + 9, full)
    for i in range(m - w):    # forward, row j = i + w; L[j - k, k] = flat[o + (w - k) q + k]
        j = i + w
        o = i * q
        u = b[j]
        v = br[j]
        if w >= 10:
            u -= LT[o + (w - 10) * q + 10] * t10
            v -= LB[o + (w - 10) * q + 10] * r10
        if w >= 9:
            u -= LT[o + (w - 9) * q + 9] * t9
            v -= LB[o + (w - 9) * q + 9] * r9
        if w >= 8:
            u -= LT[o + (w - 8) * q + 8] * t8
            v -= LB[o + (w - 8) * q + 8] * r8
        if w >= 7:
            u -= LT[o + (w - 7) * q + 7] * t7
            v -= LB[o + (w - 7) * q + 7] * r7
        if w >= 6:
            u -= LT[o + (w - 6) * q + 6] * t6
            v -= LB[o + (w - 6) * q + 6] * r6
        if w >= 5:
            u -= LT[o + (w - 5) * q + 5] * t5
            v -= LB[o + (w - 5) * q + 5] * r5
        if w >= 4:
            u -= LT[o + (w - 4) * q + 4] * t4
            v -= LB[o + (w - 4) * q + 4] * r4
        if w >= 3:
            u -= LT[o + (w - 3) * q + 3] * t3
            v -= LB[o + (w - 3) * q + 3] * r3
        if w >= 2:
            u -= LT[o + (w - 2) * q + 2] * t2
            v -= LB[o + (w - 2) * q + 2] * r2
        u -= LT[o + (w - 1) * q + 1] * t1
        v -= LB[o + (w - 1) * q + 1] * r1
        x[j] = u
        xr[j] = v
        t10, t9, t8, t7, t6, t5, t4, t3, t2, t1 = t9, t8, t7, t6, t5, t4, t3, t2, t1, u
        r10, r9, r8, r7, r6, r5, r4, r3, r2, r1 = r9, r8, r7, r6, r5, r4, r3, r2, r1, v
    _separator(f, b, x)
    # beyond each block's last row: the separator's values (k <= s), then zero bands
    a = m - 1                 # T's k-th row beyond: m + k - 1; B's: n - m - k
    t1, t2, t3, t4, t5 = _at(x, a + 1, s >= 1), _at(x, a + 2, s >= 2), _at(x, a + 3, s >= 3), \
        _at(x, a + 4, s >= 4), _at(x, a + 5, s >= 5)
    t6, t7, t8, t9, t10 = _at(x, a + 6, s >= 6), _at(x, a + 7, s >= 7), _at(x, a + 8, s >= 8), \
        _at(x, a + 9, s >= 9), _at(x, a + 10, s >= 10)
    c = n - m                 # B's k-th row beyond: n - m - k
    r1, r2, r3, r4, r5 = _at(x, c - 1, s >= 1), _at(x, c - 2, s >= 2), _at(x, c - 3, s >= 3), \
        _at(x, c - 4, s >= 4), _at(x, c - 5, s >= 5)
    r6, r7, r8, r9, r10 = _at(x, c - 6, s >= 6), _at(x, c - 7, s >= 7), _at(x, c - 8, s >= 8), \
        _at(x, c - 9, s >= 9), _at(x, c - 10, s >= 10)
    for j in range(m - 1, -1, -1):    # backward; L[j, k] = flat[j q + k]
        o = j * q
        u = x[j] * rT[j]
        v = xr[j] * rB[j]
        if w >= 10:
            u -= LT[o + 10] * t10
            v -= LB[o + 10] * r10
        if w >= 9:
            u -= LT[o + 9] * t9
            v -= LB[o + 9] * r9
        if w >= 8:
            u -= LT[o + 8] * t8
            v -= LB[o + 8] * r8
        if w >= 7:
            u -= LT[o + 7] * t7
            v -= LB[o + 7] * r7
        if w >= 6:
            u -= LT[o + 6] * t6
            v -= LB[o + 6] * r6
        if w >= 5:
            u -= LT[o + 5] * t5
            v -= LB[o + 5] * r5
        if w >= 4:
            u -= LT[o + 4] * t4
            v -= LB[o + 4] * r4
        if w >= 3:
            u -= LT[o + 3] * t3
            v -= LB[o + 3] * r3
        if w >= 2:
            u -= LT[o + 2] * t2
            v -= LB[o + 2] * r2
        u -= LT[o + 1] * t1
        v -= LB[o + 1] * r1
        x[j] = u
        xr[j] = v
        t10, t9, t8, t7, t6, t5, t4, t3, t2, t1 = t9, t8, t7, t6, t5, t4, t3, t2, t1, u
        r10, r9, r8, r7, r6, r5, r4, r3, r2, r1 = r9, r8, r7, r6, r5, r4, r3, r2, r1, v
