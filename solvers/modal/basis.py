"""Modal basis of a linear structure, reduced to what the time stepping reads, with the
residual flexibility of the truncated modes; cached on disk.

With mass-normalised modes Phi (n x m) and Omega^2, the static flexibility splits exactly as
K^{-1} = Phi Omega^{-2} Phi^T + R: R is the flexibility of the modes left out. The time stepping
adds R f quasi-statically for the forces that move or switch (contact, slack droppers), so the
static response is exact whatever the cut-off and only the dynamics of the modes above it is
lost. R is needed only between force locations and observed points: contact-wire element
blocks (4 x 4, from the band of K^{-1}), droppers x contact-wire DOFs, droppers x droppers and
supports x both.

Cache: one ``.npz`` per (structure content, mode selection); the key hashes the matrices
themselves, so anything that changes the assembly changes the key. Written to a temporary file
and renamed (atomic), so concurrent runs never read a partial file. Computing and writing an
entry is done under an exclusive ``fcntl.flock`` on ``<key>.lock`` beside it, so two processes
(e.g. joblib workers) that need the same basis compute it once: the second waits, then loads
it. Where ``fcntl`` is unavailable (Windows) there is no lock and both may compute it.
"""
from __future__ import annotations

import hashlib
import os
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass, fields
from pathlib import Path

import numba as nb
import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..fe import banded
from .eigen import lowest_modes, single_thread_blas
from .structure import Structure

FORMAT = 3   # bump when the content of the cache files changes

try:
    import fcntl
except ImportError:      # not POSIX: no lock (a duplicated analysis, never a partial file)
    fcntl = None


@dataclass
class ModalBasis:
    omega2: np.ndarray      # (m,) [rad^2/s^2]
    damping: np.ndarray     # (m,) modal damping alpha + beta w^2 [1/s] (classical Rayleigh)
    Ud: np.ndarray          # (nd, m) dropper extensions b_j^T Phi
    Uc: np.ndarray          # (r, m) discrete dampers: Phi^T C Phi = diag(damping) + Uc^T diag(s) Uc
    damp_s: np.ndarray      # (r,)
    cw_rows: np.ndarray     # (n_cw_nodes, 2) row in phi_cw of the w and rotation DOF (-1 = fixed)
    phi_cw: np.ndarray      # (r, m) mode shapes at the contact-wire DOFs
    phi_s: np.ndarray       # (ns, m) support DOFs (zero rows for fixed ones)
    R_e: np.ndarray         # (ne, 4, 4) residual flexibility on each contact-wire element
    R_dc: np.ndarray        # (nd, r) droppers x contact-wire DOFs
    R_dd: np.ndarray        # (nd, nd)
    R_sc: np.ndarray        # (ns, r)
    R_sd: np.ndarray        # (ns, nd)
    analysis_s: float = 0.0  # wall time of the modal analysis (when computed, not loaded)
    from_cache: bool = False

    @property
    def n_modes(self) -> int:
        return self.omega2.size

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.sqrt(self.omega2) / (2 * np.pi)


def cache_key(s: Structure, modes: int | None, cutoff_hz: float | None, dropper_modes: bool = True) -> str:
    h = hashlib.sha256(f"modal-basis-{FORMAT}|{modes}|{cutoff_hz!r}|{dropper_modes}|{s.alpha!r}|{s.beta!r}".encode())
    for A in (s.K, s.M, s.damp_B):
        A = sp.csr_matrix(A)
        A.sort_indices()
        for a in (A.indptr, A.indices, A.data):
            h.update(np.ascontiguousarray(a).tobytes())
    h.update(np.asarray(s.damp_s, float).tobytes())
    for a in (s.cw_w, s.cw_t, s.cw_x, s.dropper_cw, s.dropper_top, s.support_cw):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:32]


def _unit_columns(n: int, dofs: np.ndarray, sign: float = 1.0) -> sp.csr_matrix:
    ok = np.flatnonzero(dofs >= 0)
    return sp.coo_matrix((np.full(ok.size, sign), (dofs[ok], ok)), shape=(n, dofs.size)).tocsr()


def residual_modes(K, M, Kinv_B: np.ndarray, B, w2: np.ndarray, V: np.ndarray):
    """Ritz vectors of the static residual of the loads B (dense or sparse; modal truncation
    augmentation).

    Y = K^-1 B - V W^-2 V^T B is K- and M-orthogonal to the modes V; the Ritz vectors of span(Y)
    extend the basis so that it holds the static response to B exactly, and unlike a static
    correction they keep their inertia (the stiff dropper dynamics, ~100-120 Hz here)."""
    Y = Kinv_B - V @ ((B.T @ V).T / w2[:, None])
    Y -= V @ (V.T @ (M @ Y))   # M-orthogonal to the modes to round-off, not only to their accuracy
    wy, Z = sla.eigh(Y.T @ (K @ Y), Y.T @ (M @ Y))
    Vy = Y @ Z
    return wy, Vy / np.sqrt(np.einsum("ij,ij->j", Vy, M @ Vy))


@nb.njit(cache=True)
def _element_blocks(Z, dofs, rows, phi, iw):
    """R_e[e] = (K^-1 - Phi W^-2 Phi^T) on element e's DOFs ``dofs[e]`` (-1: fixed, zero row and
    column), from the band Z of K^-1 (Z[i, k] = (K^-1)[i, i + k]) and rows ``rows[e]`` of phi."""
    ne = dofs.shape[0]
    R = np.zeros((ne, 4, 4))
    for e in range(ne):
        for a in range(4):
            for b in range(a, 4):
                i, j = dofs[e, a], dofs[e, b]
                if i < 0 or j < 0:
                    continue
                ra, rb = rows[e, a], rows[e, b]
                s = 0.0
                for m in range(iw.size):
                    s += phi[ra, m] * phi[rb, m] * iw[m]
                R[e, a, b] = R[e, b, a] = Z[min(i, j), abs(j - i)] - s
    return R


@single_thread_blas()
def compute(s: Structure, modes: int | None, cutoff_hz: float | None, eig=None,
            dropper_modes: bool = True) -> ModalBasis:
    """``eig``: (w^2, modes) already computed for a larger selection, truncated here;
    ``dropper_modes``: add the residual modes of the dropper forces (``residual_modes``).
    One BLAS thread: the products here are a few GFlop at most, and on the shared box a second
    thread made the residual modes 3x slower (0.5 s vs 0.17 s)."""
    t0 = time.perf_counter()
    n = s.K.shape[0]
    if eig is None:
        w2, V = lowest_modes(s.K, s.M, modes, cutoff_hz)
    else:
        w2, V = eig
        keep = np.ones(w2.size, bool) if cutoff_hz is None else w2 <= (2 * np.pi * cutoff_hz)**2
        if modes is not None:
            keep &= np.arange(w2.size) < modes
        w2, V = w2[keep], V[:, keep]
    nd = s.dropper_cw.size
    B_d = s.dropper_B               # b_j = e_top - e_cw
    E_s = _unit_columns(n, s.support_cw)
    Kc = sp.csc_matrix(s.K)
    cols = sp.hstack([B_d, E_s]).toarray()
    X = spla.splu(Kc).solve(cols) if cols.shape[1] else np.zeros((n, 0))
    Xd, Xs = X[:, :nd], X[:, nd:]
    # contact-wire DOFs in node order
    cw_dofs = s.cw_dofs

    def read(V):
        """What the time stepping reads of mode shapes V: dropper extensions, discrete dampers,
        contact wire, supports (the n-row shapes themselves are not kept)."""
        return B_d.T @ V, s.damp_B.T @ V, V[cw_dofs], E_s.T @ V

    parts = [read(V)]
    if dropper_modes and nd and w2.size < n - nd:
        wy, Vy = residual_modes(s.K, s.M, Xd, B_d, w2, V)
        w2 = np.concatenate([w2, wy])
        parts.append(read(Vy))
    order = np.argsort(w2, kind="stable")
    w2 = w2[order]
    Ud, Uc, phi_cw, phi_s = (np.ascontiguousarray(np.hstack(p)[:, order]) for p in zip(*parts))
    damping = s.alpha + s.beta * w2
    row_of = -np.ones(n, int)
    row_of[cw_dofs] = np.arange(cw_dofs.size)
    cw_rows = np.stack([np.where(s.cw_w >= 0, row_of[np.maximum(s.cw_w, 0)], -1),
                        np.where(s.cw_t >= 0, row_of[np.maximum(s.cw_t, 0)], -1)], axis=1)
    # residual flexibility
    iw = 1.0 / w2
    R_dc = Xd[cw_dofs].T - (Ud * iw) @ phi_cw.T
    R_dd = B_d.T @ Xd - (Ud * iw) @ Ud.T
    R_sc = Xs[cw_dofs].T - (phi_s * iw) @ phi_cw.T
    R_sd = E_s.T @ Xd - (phi_s * iw) @ Ud.T
    # element blocks: K^{-1} within the band of K is exact from the Takahashi recurrences
    p = banded.bandwidth(Kc)
    Lf, df = banded.ldl_factor(banded.to_band(Kc, p))
    Z = banded.band_inverse(Lf, df, p)
    dofs = np.concatenate([np.stack([s.cw_w[:-1], s.cw_t[:-1]], 1), np.stack([s.cw_w[1:], s.cw_t[1:]], 1)], 1)
    R_e = _element_blocks(Z, dofs, np.concatenate([cw_rows[:-1], cw_rows[1:]], 1), phi_cw, iw)
    return ModalBasis(omega2=w2, damping=damping, Ud=Ud, Uc=Uc, damp_s=np.asarray(s.damp_s, float), cw_rows=cw_rows,
                      phi_cw=phi_cw, phi_s=phi_s, R_e=R_e, R_dc=R_dc, R_dd=R_dd, R_sc=R_sc, R_sd=R_sd,
                      analysis_s=time.perf_counter() - t0)


ARRAYS = [f.name for f in fields(ModalBasis) if f.name not in ("analysis_s", "from_cache")]


@contextmanager
def _locked(path: Path):
    """Exclusive lock on ``path`` (created if needed) for the block; none without fcntl or
    where the file system refuses locks."""
    if fcntl is None:
        yield
        return
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError:
        yield
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError:
            pass
        yield
    finally:
        os.close(fd)     # closing the descriptor releases the lock


def _load(path: Path) -> ModalBasis | None:
    if not path.exists():
        return None
    try:
        with np.load(path) as z:
            return ModalBasis(**{k: z[k] for k in ARRAYS}, analysis_s=float(z["analysis_s"]), from_cache=True)
    except (OSError, KeyError, ValueError):
        return None   # unreadable or from another format: recompute and overwrite


def cached(s: Structure, modes: int | None, cutoff_hz: float | None, cache_dir: str | os.PathLike | None,
           dropper_modes: bool = True) -> bool:
    """Whether ``load_or_compute`` would find this basis in ``cache_dir`` (no analysis)."""
    return cache_dir is not None and (Path(cache_dir) / f"{cache_key(s, modes, cutoff_hz, dropper_modes)}.npz").exists()


def load_or_compute(s: Structure, modes: int | None, cutoff_hz: float | None,
                    cache_dir: str | os.PathLike | None = None, dropper_modes: bool = True) -> ModalBasis:
    """The basis from ``cache_dir`` if there, else computed (and stored when a dir is given);
    one process computes a missing entry while the others wait for it (``<key>.lock``)."""
    if cache_dir is None:
        return compute(s, modes, cutoff_hz, dropper_modes=dropper_modes)
    folder = Path(cache_dir)
    key = cache_key(s, modes, cutoff_hz, dropper_modes)
    path = folder / f"{key}.npz"
    basis = _load(path)
    if basis is not None:
        return basis
    folder.mkdir(parents=True, exist_ok=True)
    with _locked(folder / f"{key}.lock"):
        basis = _load(path)          # computed by another process while this one waited
        if basis is not None:
            return basis
        basis = compute(s, modes, cutoff_hz, dropper_modes=dropper_modes)
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, **{k: getattr(basis, k) for k in ARRAYS}, analysis_s=basis.analysis_s)
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
    return basis
