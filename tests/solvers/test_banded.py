import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from solvers.fe import banded, twisted


def random_spd_band(n=60, p=4, seed=0):
    rng = np.random.default_rng(seed)
    A = np.zeros((n, n))
    for k in range(1, p + 1):
        v = rng.normal(size=n - k)
        A += np.diag(v, k) + np.diag(v, -k)
    A += np.diag(np.abs(A).sum(1) + 1.0)      # diagonally dominant -> SPD
    return A


def test_factor_solve_matvec_match_dense():
    A = random_spd_band()
    U = banded.to_band(sp.csr_matrix(A))
    L, d = banded.ldl_factor(U)
    b = np.arange(A.shape[0], dtype=float)
    x = np.zeros_like(b)
    banded.ldl_solve(L, d, b, x)
    np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-12, atol=1e-12)
    y = np.zeros_like(b)
    banded.band_matvec(U, b, y)
    np.testing.assert_allclose(y, A @ b, rtol=1e-13)


def test_register_substitution_is_bit_identical_to_the_general_one():
    """``ldl_solve`` (band values in registers on the padded factor: 8 bands for p <= 8, 10
    for p = 9, 10) against the column-oriented reference order on the factor as computed,
    byte for byte, with zero runs in the right-hand side (terms the reference skips) and
    small n (rows near both ends), aliasing included; p > 10 stays on the reference path."""
    for p in range(0, 13):
        for n in (1, 3, p + 1, 40):
            A = random_spd_band(n=n, p=min(p, max(n - 1, 0)), seed=p + n)
            L, d = banded.ldl_factor(banded.to_band(sp.csr_matrix(A), min(p, max(n - 1, 0))))
            rng = np.random.default_rng(n)
            b = rng.normal(size=n)
            b[n // 3: n // 2] = 0.0
            b[-1:] = -0.0
            x, y = np.zeros(n), np.zeros(n)
            Lp = banded.pad(L)
            q = L.shape[1] - 1
            assert Lp.shape[1] == (banded.PADDED if q <= banded.PADDED else
                                   banded.PADDED_WIDE if q <= banded.PADDED_WIDE else q) + 1
            banded.ldl_solve(Lp, d, b, x)
            banded.ldl_solve_general(L, d, b, y)
            # every value bit for bit; only the sign of an exact zero may differ (the fast
            # path adds the +0 terms the reference skips: -0 - (-0) = +0), and a signed zero
            # changes nothing it enters (a * (-0) + c = c)
            assert np.array_equal(x, y) and x[x != 0].tobytes() == y[y != 0].tobytes(), (p, n)
            z = b.copy()
            banded.ldl_solve(Lp, d, z, z)
            assert np.array_equal(z, y) and z[z != 0].tobytes() == y[y != 0].tobytes(), (p, n)


def test_band_inverse_is_exact_inside_the_band():
    A = random_spd_band(p=3)
    L, d = banded.ldl_factor(banded.to_band(sp.csr_matrix(A)))
    W = 10
    Z = banded.band_inverse(L, d, W)
    Ainv = np.linalg.inv(A)
    n = A.shape[0]
    for i in range(n):
        for k in range(min(W, n - 1 - i) + 1):
            assert abs(Z[i, k] - Ainv[i, i + k]) < 1e-12 * abs(Ainv[i, i])


def test_local_inverse_drops_only_negligible_entries():
    A = random_spd_band(n=300, p=2)
    L, d = banded.ldl_factor(banded.to_band(sp.csr_matrix(A)))
    Z = banded.local_inverse(L, d, tol=1e-13)
    W = Z.shape[1] - 1
    Ainv = np.linalg.inv(A)
    far = np.abs(np.triu(Ainv, W + 1)).max()
    assert far < 1e-12 * np.abs(np.diag(Ainv)).min()


def general_band(A, p):
    n = A.shape[0]
    G = np.zeros((n, 2 * p + 1))
    for k in range(-p, p + 1):
        i = np.arange(max(0, -k), min(n, n - k))
        G[i, p + k] = A[i, i + k]
    return G


def lu_solve(A, p, b):
    Lm, V, rd, piv, info = banded.lu_factor(general_band(A, p))
    assert info == 0
    x = b.copy()
    banded.lu_solve(Lm, V, rd, piv, x)
    return x, piv


def test_lu_with_pivoting_matches_lapack_on_a_general_band():
    """Non-symmetric band with a small diagonal: most steps interchange rows."""
    rng = np.random.default_rng(1)
    n, p = 200, 5
    A = sum(np.diag(rng.normal(size=n - abs(k)), k) for k in range(-p, p + 1))
    A[np.diag_indices(n)] *= 1e-3
    b = rng.normal(size=n)
    x, piv = lu_solve(A, p, b)
    assert np.count_nonzero(piv != np.arange(n)) > n // 2
    ab = np.zeros((2 * p + 1, n))                  # LAPACK's (l, u) band layout
    for k in range(-p, p + 1):
        ab[p - k, max(0, k):n + min(0, k)] = np.diagonal(A, k)
    x_ref = sla.solve_banded((p, p), ab, b)
    # backward-stable LU with partial pivoting: relative error ~ eps * cond(A) (growth small
    # on random bands); 10x margin
    tol = 10 * np.finfo(float).eps * np.linalg.cond(A)
    assert np.abs(x - x_ref).max() < tol * np.abs(x_ref).max()


def test_lu_solves_an_indefinite_symmetric_band_that_needs_pivoting():
    """K - sigma M with sigma between eigenvalues, and a zero diagonal entry: LDL^T without
    pivoting breaks down there; LU with row interchanges solves it to round-off."""
    A = random_spd_band(n=80, p=3, seed=2)
    M = np.diag(np.linspace(1.0, 2.0, 80))
    lam = sla.eigh(A, M, eigvals_only=True)
    S = A - 0.5 * (lam[30] + lam[31]) * M
    S[0, 0] = 0.0
    U = banded.to_band(sp.csr_matrix(S))
    G = banded.to_general(U)
    np.testing.assert_array_equal(G, general_band(S, 3))
    b = np.linspace(-1.0, 1.0, 80)
    x, piv = lu_solve(S, 3, b)
    assert piv[0] != 0
    # round-off scaled by the condition number, 10x margin
    tol = 10 * np.finfo(float).eps * np.linalg.cond(S)
    x_ref = np.linalg.solve(S, b)
    assert np.abs(x - x_ref).max() < tol * np.abs(x_ref).max()


def test_lu_reports_a_singular_matrix():
    A = random_spd_band(n=20, p=2)
    A[:, 7] = 0.0
    *_, info = banded.lu_factor(general_band(A, 2))
    assert info > 0


def dense_ldl(L, d):
    """L D L^T as a dense matrix, from ``ldl_factor``'s band storage."""
    n, q = L.shape
    Lm = np.eye(n)
    for k in range(1, q):
        Lm[np.arange(k, n), np.arange(n - k)] = L[:n - k, k]
    return Lm @ np.diag(d) @ Lm.T


def roundoff_bound(A, p):
    """Forward error bound of a banded LDL^T solve of an SPD matrix: its backward error is at
    most ~(p + 1) eps |L| D |L^T| (Higham, Accuracy and Stability, Thm 10.3, Cholesky with p + 1
    terms a row), so the relative error of x is at most (p + 1) eps cond(A), here with a
    factor 4 for the separator's dense block and the Schur update."""
    return 4 * (p + 1) * np.finfo(float).eps * np.linalg.cond(A)


def test_twisted_solve_matches_a_dense_solve_for_every_band_and_size():
    """The two-chain factorisation (T natural, B reversed, a separator of p or p + 1 rows and
    its dense Schur complement) against LAPACK's dense solve, for bands 0..12 (the register
    copies 5, 8, 10 and the loop copy) and n from 1 (all separator: n < 2p + 2) to a few
    hundred, in place too, and the loop copy (any width) on the same factor."""
    for p in range(0, 13):
        for n in sorted({1, 2, 3, p + 1, 2 * p + 1, 2 * p + 2, 2 * p + 3, 40, 41, 257}):
            q = min(p, max(n - 1, 0))
            A = random_spd_band(n=n, p=q, seed=7 * p + n)
            f = twisted.twisted_factor(banded.to_band(sp.csr_matrix(A), q))
            m, s = twisted.split(n, q)
            assert f.LT.shape == (m, twisted.width(q) + 1) and f.Ls.shape == (s, s) and 2 * m + s == n
            b = np.random.default_rng(n).normal(size=n)
            x = np.zeros(n)
            twisted.twisted_solve(f, b, x)
            ref = np.linalg.solve(A, b)
            assert np.abs(x - ref).max() <= roundoff_bound(A, q) * np.abs(ref).max(), (p, n)
            z = b.copy()
            twisted.twisted_solve(f, z, z)
            assert np.array_equal(z, x), (p, n)
            y = np.zeros(n)
            twisted._sweeps_loops(f, b, y)
            assert np.abs(y - ref).max() <= roundoff_bound(A, q) * np.abs(ref).max(), (p, n)


def test_twisted_solve_on_a_real_effective_stiffness():
    """K_eff of a 3-span catenary (``fe.prepare``: h 1 m, dt 2 ms) and of a stitched one: the
    time loop's two-chain solve equals the one-chain ``ldl_solve`` of the same matrix to
    round-off (the bound of ``roundoff_bound``)."""
    from solvers import fe
    from cases import SMALL, STITCHED

    for cat in (SMALL, STITCHED):
        prep = fe.prepare(cat, 1.0, 2e-3)
        n = prep.df.size
        A = dense_ldl(prep.Lf, prep.df)
        b = np.random.default_rng(0).normal(size=n)
        x, y = np.zeros(n), np.zeros(n)
        twisted.twisted_solve(prep.Kf, b, x)
        banded.ldl_solve(banded.pad(prep.Lf), prep.df, b, y)
        assert np.abs(x - y).max() <= roundoff_bound(A, prep.band) * np.abs(y).max()


def test_dia_matvec_is_the_two_pass_product_bit_for_bit():
    """``dia_matvec`` (zero diagonals left out, a sparse one entry by entry, a dense one in one
    pass for both triangles) gives the two-pass order's result (diagonal, then for each k all
    A[i, i + k] terms, then all A[i, i - k]) bit for bit, for small n (rows near both ends)
    and large."""
    rng = np.random.default_rng(3)
    for n in (1, 2, 3, 5, 8, 13, 200):
        p = 6
        D = rng.normal(size=(p + 1, n))
        D[1] = 0.0                                  # a zero diagonal
        D[3, rng.random(n) < 0.97] = 0.0            # a sparse one
        for k in range(1, p + 1):
            D[k, max(n - k, 0):] = 0.0              # beyond the matrix
        dg = banded.diagonals(D)
        assert 1 not in dg.ks and (n < 200 or (np.diff(dg.ptr) > 0).any())   # n 200: k = 3 sparse
        x = rng.normal(size=n)
        y = np.zeros(n)
        banded.dia_matvec(D, dg, x, y)
        ref = D[0] * x
        for k in range(1, p + 1):
            if n > k:
                ref[:n - k] += D[k, :n - k] * x[k:]
                ref[k:] += D[k, :n - k] * x[:n - k]
        assert np.array_equal(y, ref), n
