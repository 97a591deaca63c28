"""Small dense vector kernels of the time stepping (numba, serial, cached), with the
floating-point freedom that lets their dot products vectorise."""
from __future__ import annotations

import numba as nb

FAST = {"reassoc", "contract"}   # lets the dot products vectorise


@nb.njit(cache=True, fastmath=FAST)
def dot(a, b):
    s = 0.0
    for k in range(a.size):
        s += a[k] * b[k]
    return s


@nb.njit(cache=True, fastmath=FAST)
def dot3(a, b, c):
    s = 0.0
    for k in range(a.size):
        s += a[k] * b[k] * c[k]
    return s


@nb.njit(cache=True, fastmath=FAST)
def axpy(a, x, y):
    for k in range(x.size):
        y[k] += a * x[k]


@nb.njit(cache=True)
def matvec(A, x, y):
    for i in range(A.shape[0]):
        y[i] = dot(A[i], x)


@nb.njit(cache=True, fastmath=FAST)
def matvec4(A, x, y, zero):
    """y = A x, four rows per pass over x (the rows stream once, the pass is bandwidth-bound),
    summed in the type of ``zero``: 0.0 for double precision, np.float32(0.0) with float32
    A and x for the single-precision dropper screen (half the bytes)."""
    nr, m = A.shape
    j = 0
    while j + 4 <= nr:
        s0 = zero
        s1 = zero
        s2 = zero
        s3 = zero
        for k in range(m):
            xk = x[k]
            s0 += A[j, k] * xk
            s1 += A[j + 1, k] * xk
            s2 += A[j + 2, k] * xk
            s3 += A[j + 3, k] * xk
        y[j] = s0
        y[j + 1] = s1
        y[j + 2] = s2
        y[j + 3] = s3
        j += 4
    for i in range(j, nr):
        s = zero
        for k in range(m):
            s += A[i, k] * x[k]
        y[i] = s
