"""Surrogates of a study's outputs: space-filling designs, a least-squares polynomial chaos
(Legendre, uniform inputs) with analytic Sobol' indices, and a Gaussian process
(scikit-learn) for expected-improvement infill.  Pure numerics: no study, no I/O (``Budget``,
the check both kinds' surrogate options share, is the one schema piece).

Inputs are scaled to u in [-1, 1]^k (a parameter uniform on its bounds, as SALib's Sobol'
sampling assumes).  The chaos is y(u) = sum_a c_a psi_a(u), psi_a = prod_i sqrt(2 a_i + 1)
P_{a_i}(u_i) (orthonormal under the uniform density), over a hyperbolic index set
(sum a_i^q)^(1/q) <= p; the coefficients by ordinary least squares; the degree p and the
norm q chosen by the leave-one-out error, which least squares gives in closed form:
e_i = (y_i - yhat_i) / (1 - h_i), h the diagonal of the hat matrix (Blatman & Sudret 2010,
J. Comput. Phys. 230, 2345).  Q2 = 1 - mean(e^2) / var(y).  The Sobol' indices follow from
the coefficients (Sudret 2008, Reliab. Eng. Syst. Saf. 93, 964): V = sum_{a != 0} c_a^2,
S1_i = sum over a with only a_i > 0, ST_i = sum over a with a_i > 0, S2_ij over a with
exactly a_i, a_j > 0, each divided by V.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import legendre
from pydantic import BaseModel, model_validator

# 1 - Q2 is the share of an output's variance the surrogate misses on points it was not fitted
# to; below 0.95 that share exceeds 0.05, an index of that size is not resolved, and a study says so
Q2_MIN = 0.95


class Budget(BaseModel):
    """The base of a surrogate's options (sobol's and the design kinds'): each declares ``runs``
    (the budget) and ``initial`` (the first design's runs, None: its default); ``initial``
    may not exceed ``runs``."""

    @model_validator(mode="after")
    def _initial(self):
        if self.initial is not None and self.initial > self.runs:
            raise ValueError(f"initial: {self.initial} exceeds runs = {self.runs}")
        return self


NORMS = (1.0, 0.75, 0.5)   # q-norms tried (hyperbolic truncation, Blatman & Sudret 2010)
MAX_DEGREE = 20


def design(k: int, n: int, seed: int) -> np.ndarray:
    """The first ``n`` points of a scrambled Sobol' sequence in [0, 1)^k (balanced at powers of
    two; a prefix of a longer design is the shorter one, so a design can grow)."""
    import warnings

    from scipy.stats import qmc

    with warnings.catch_warnings():   # scipy warns on a size that is not a power of two
        warnings.simplefilter("ignore", UserWarning)
        return qmc.Sobol(d=k, scramble=True, seed=seed).random(n)


def scale(x: np.ndarray, bounds) -> np.ndarray:
    """Physical values -> u in [-1, 1]."""
    lo, hi = np.asarray(bounds, float).T
    return 2.0 * (np.asarray(x, float) - lo) / (hi - lo) - 1.0


def indices(k: int, p: int, q: float) -> np.ndarray:
    """Multi-indices a (rows) with (sum a_i^q)^(1/q) <= p, the constant first (built one input
    at a time, pruned on the partial q-norm: the full product (p + 1)^k is never formed)."""
    cap = p ** q + 1e-9
    out: list[tuple] = []

    def grow(prefix: tuple, used: float):
        if len(prefix) == k:
            out.append(prefix)
            return
        for a in range(p + 1):
            w = used + a ** q if a else used
            if w > cap:
                break
            grow(prefix + (a,), w)

    grow((), 0.0)
    out.sort(key=lambda a: (sum(a), tuple(-x for x in a)))
    return np.array(out, dtype=int).reshape(-1, k)


def terms(k: int, p: int, q: float = 1.0) -> int:
    return math.comb(k + p, p) if q == 1.0 else len(indices(k, p, q))


def basis(u: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """(n, terms) matrix of the orthonormal Legendre products at the points u (n, k)."""
    p = int(alpha.max(initial=0))
    # one-dimensional orthonormal polynomials up to degree p at every coordinate: (n, k, p + 1)
    one = np.stack([legendre.legvander(u[:, i], p) for i in range(u.shape[1])], axis=1)
    one *= np.sqrt(2 * np.arange(p + 1) + 1)
    return np.prod(one[:, np.arange(u.shape[1])[None, :], alpha], axis=2) if len(alpha) else np.ones((len(u), 0))


def _ols(phi: np.ndarray, y: np.ndarray):
    """Coefficients and leave-one-out residuals of least squares (thin QR: h_i = |Q_i|^2)."""
    Q, R = np.linalg.qr(phi)
    c = np.linalg.solve(R, Q.T @ y) if np.all(np.abs(np.diag(R)) > 1e-12 * np.abs(R).max()) else \
        np.linalg.lstsq(phi, y, rcond=None)[0]
    h = np.minimum(np.sum(Q * Q, axis=1), 1 - 1e-12)
    return c, (y - phi @ c) / (1 - h)


@dataclass
class Chaos:
    """A fitted polynomial chaos: multi-indices, coefficients, the choice and its LOO error."""

    alpha: np.ndarray
    coef: np.ndarray
    degree: int
    q: float
    q2: float            # 1 - leave-one-out error / variance of the data
    loo: np.ndarray      # the leave-one-out predictions at the design points

    def predict(self, u: np.ndarray) -> np.ndarray:
        return basis(np.atleast_2d(u), self.alpha) @ self.coef

    def sobol(self) -> dict:
        return sobol_from(self.alpha, self.coef)


def sobol_from(alpha: np.ndarray, coef: np.ndarray) -> dict:
    """S1, ST (k,) and S2 (k, k; upper triangle) of a chaos, from its coefficients."""
    k = alpha.shape[1]
    c2 = coef ** 2
    on = alpha > 0
    nz = on.any(axis=1)
    var = float(c2[nz].sum())
    if var <= 0:
        z = np.zeros(k)
        return {"S1": z, "ST": z.copy(), "S2": np.zeros((k, k)), "variance": 0.0}
    order = on.sum(axis=1)
    s1 = np.array([c2[on[:, i] & (order == 1)].sum() for i in range(k)]) / var
    st = np.array([c2[on[:, i]].sum() for i in range(k)]) / var
    s2 = np.zeros((k, k))
    for i, j in itertools.combinations(range(k), 2):
        s2[i, j] = c2[on[:, i] & on[:, j] & (order == 2)].sum() / var
    return {"S1": s1, "ST": st, "S2": s2, "variance": var}


def min_runs(k: int) -> int:
    """The fewest runs a chaos can be fitted from: the degree-2 total-degree basis (k + 1)(k + 2)/2
    terms, twice over so that the leave-one-out error means something (least squares needs at
    least as many points as terms; twice as many is Berveiller et al.'s (2006) rule of thumb)."""
    return 2 * terms(k, 2)


def _corrected(phi: np.ndarray, e: np.ndarray, var: float) -> float:
    """Leave-one-out error / variance times Chapelle et al.'s (2002) correction
    T = n / (n - P) (1 + tr((Phi^T Phi / n)^-1) / n), which penalises a basis picked among many
    (Blatman & Sudret 2011, J. Comput. Phys. 230, 2345, eq. 44)."""
    n, t = phi.shape
    try:
        tr = float(np.trace(np.linalg.inv(phi.T @ phi / n)))
    except np.linalg.LinAlgError:
        return math.inf
    return float(np.mean(e ** 2)) / var * n / (n - t) * (1 + tr / n)


def fit_chaos(u: np.ndarray, y: np.ndarray, max_terms: int | None = None, sparse: bool = True) -> Chaos:
    """The chaos of lowest corrected leave-one-out error (plain without ``sparse``) over degrees
    1.., the q-norms in NORMS and, with ``sparse``, the terms in the order least-angle regression (LARS, scikit-learn's
    ``lars_path``) lets them in: each candidate basis refitted by least squares ("hybrid LARS",
    Blatman & Sudret 2011).  A full basis holds at most ``max_terms`` (default n / 2) terms; a
    LARS candidate set up to 2 n, of which at most n / 2 enter."""
    n, k = u.shape
    cap = max_terms or n // 2
    var = float(np.var(y)) or 1.0
    best, best_err = None, math.inf
    for q in NORMS:
        worse = 0
        for p in range(1, MAX_DEGREE + 1):
            alpha = indices(k, p, q)
            if len(alpha) > (2 * n if sparse else cap):
                break
            phi = basis(u, alpha)
            err_p = math.inf
            for cols in _supports(phi, y, cap) if sparse else [np.arange(len(alpha))]:
                c, e = _ols(phi[:, cols], y)
                err = _corrected(phi[:, cols], e, var) if sparse else float(np.mean(e ** 2)) / var
                err_p = min(err_p, err)
                if err < best_err:
                    best_err = err
                    best = Chaos(alpha[cols], c, p, q, 1.0 - float(np.mean(e ** 2)) / var, y - e)
            worse = worse + 1 if err_p > best_err else 0
            if sparse and worse >= 2:   # two degrees in a row no better: higher ones overfit
                break
    if best is None:
        raise ValueError(f"{n} runs are too few for a chaos in {k} inputs")
    return best


def _supports(phi: np.ndarray, y: np.ndarray, cap: int) -> list[np.ndarray]:
    """The constant plus the first m terms LARS selects, m on a geometric ladder up to ``cap``."""
    from sklearn.linear_model import lars_path

    if phi.shape[1] <= 1:
        return [np.arange(phi.shape[1])]
    _, active, _ = lars_path(phi[:, 1:], y - y.mean(), method="lar", max_iter=min(cap, phi.shape[1] - 1))
    order = np.asarray(active, int) + 1
    ms = sorted({min(len(order), int(round(1.25 ** j))) for j in range(50)} - {0})
    return [np.r_[0, order[:m]] for m in ms if m + 1 <= cap]


def bootstrap_sobol(u: np.ndarray, y: np.ndarray, chaos: Chaos, resamples: int, seed: int) -> dict:
    """The indices of ``resamples`` refits of the chosen basis on design points drawn with
    replacement (counts w: normal equations (Phi^T W Phi) c = Phi^T W y, well conditioned for an
    orthonormal basis at n >= 2 terms), in chunks: arrays (resamples, k) and (resamples, k, k)."""
    rng = np.random.default_rng(seed)
    phi = basis(u, chaos.alpha)
    n, t = phi.shape
    out = {"S1": [], "ST": [], "S2": []}
    chunk = max(1, int(4e6 // (n * t)))
    for start in range(0, resamples, chunk):
        m = min(chunk, resamples - start)
        w = np.stack([np.bincount(rng.integers(0, n, n), minlength=n) for _ in range(m)]).astype(float)
        G = np.matmul((w[:, :, None] * phi[None]).transpose(0, 2, 1), phi)
        b = (w * y[None, :]) @ phi
        G += 1e-12 * np.trace(G, axis1=1, axis2=2)[:, None, None] / t * np.eye(t)
        for c in np.linalg.solve(G, b[..., None])[..., 0]:
            s = sobol_from(chaos.alpha, c)
            for key in out:
                out[key].append(s[key])
    return {key: np.array(v) for key, v in out.items()}


# --------------------------------------------------------------------------- Gaussian process
def fit_gp(u: np.ndarray, y: np.ndarray, seed: int = 0):
    """A scikit-learn GP (Matern 5/2, one length scale per input, a small nugget) on u in
    [-1, 1]^k and standardised y; hyperparameters by maximum likelihood with restarts."""
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

    import warnings

    k = u.shape[1]
    kern = ConstantKernel(1.0, (1e-3, 1e3)) * Matern(np.full(k, 0.5), (1e-2, 1e3), nu=2.5) \
        + WhiteKernel(1e-6, (1e-10, 1e-2))
    gp = GaussianProcessRegressor(kern, normalize_y=True, n_restarts_optimizer=2, random_state=seed)
    with warnings.catch_warnings(), single_thread():   # a hyperparameter on its bound: a warning, not an error
        warnings.simplefilter("ignore")
        return gp.fit(u, y)


def fixed_gp(kernel, u: np.ndarray, y: np.ndarray):
    """A GP with given (already fitted) hyperparameters on new data: no likelihood search."""
    from sklearn.gaussian_process import GaussianProcessRegressor

    with single_thread():
        return GaussianProcessRegressor(kernel, normalize_y=True, optimizer=None).fit(u, y)


def single_thread():
    """BLAS on one thread while fitting: the study's workers use the cores, and a small dense
    problem on many threads of a busy machine is slower, not faster (measured: 10x)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:   # threadpoolctl comes with scikit-learn
        import contextlib
        return contextlib.nullcontext()
    return threadpool_limits(1)


def expected_improvement(mu: np.ndarray, sd: np.ndarray, best: float) -> np.ndarray:
    """EI of a minimisation (Jones, Schonlau & Welch 1998): (best - mu) Phi(z) + sd phi(z)."""
    from scipy.stats import norm

    sd = np.maximum(sd, 1e-12)
    z = (best - mu) / sd
    return (best - mu) * norm.cdf(z) + sd * norm.pdf(z)


def q2_kfold(u: np.ndarray, y: np.ndarray, fit, folds: int = 5, seed: int = 0) -> tuple[float, np.ndarray]:
    """Q2 by k-fold cross-validation of any ``fit(u, y) -> predict(u)``: 1 - mean squared error of
    the held-out predictions / variance of y; the held-out predictions."""
    n = len(y)
    order = np.random.default_rng(seed).permutation(n)
    pred = np.empty(n)
    for f in range(folds):
        test = order[f::folds]
        train = np.setdiff1d(order, test)
        pred[test] = fit(u[train], y[train])(u[test])
    return 1.0 - float(np.mean((y - pred) ** 2)) / (float(np.var(y)) or 1.0), pred
