"""Seed 000's "pre-analysis" of the simplified stitch model: d_S and K'_s such that the
catenary is as stiff as with the stitch wire itself.

Seed 000 folds the stitch wire into the messenger, held at each mast by two spring-dampers
d_S apart of stiffness K'_s each, and chooses both "to ensure that the stiffness of the
catenary at the stitch wire part is equal to the original stiffness". Here that is done on
the linearised structures (droppers taut): the contact-wire elasticity e(x) = b(x)^T K^-1 b(x)
(uplift per newton at x) of the simplified structure is fitted, in least squares over the two
spans around a middle mast, to that of the same catenary with the stitch wire modelled
directly. ``elasticity`` and ``calibrate`` are pure functions of the catenary parameters.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.optimize as so
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..modal.structure import Structure, overhead
from ..params import CatenaryParams, StitchSimplificationParams


def elasticity(s: Structure, x: np.ndarray) -> np.ndarray:
    """Static elasticity [m/N] of the contact wire at the points x of a linear structure."""
    B = s.cw_vectors(x).toarray()
    U = spla.splu(sp.csc_matrix(s.K)).solve(B)
    return np.einsum("ij,ij->j", B, U)


def relative_error(e: np.ndarray, target: np.ndarray) -> tuple[float, float]:
    """(rms, max) of e - target, relative to the mean of target."""
    scale = float(np.mean(target))
    return float(np.sqrt(np.mean((e - target) ** 2)) / scale), float(np.max(np.abs(e - target)) / scale)


@dataclass(frozen=True)
class Calibration:
    params: StitchSimplificationParams   # the fitted d_S [m] and K'_s [N/m]
    line: CatenaryParams                 # the shortened line the elasticities were compared on
    x: np.ndarray                        # m, where they were compared
    direct: np.ndarray                   # m/N, stitch wire modelled directly
    simplified: np.ndarray               # m/N, the fitted simplified model
    evaluations: int

    def errors(self, e: np.ndarray) -> tuple[float, float]:
        """(rms, max) error of an elasticity e at ``x`` against the direct stitch wire's."""
        return relative_error(e, self.direct)

    @property
    def rms_error(self) -> float:
        return self.errors(self.simplified)[0]


def fit_line(cat: CatenaryParams, spans: int) -> tuple[CatenaryParams, np.ndarray]:
    """A shorter line (``spans`` spans) and the points of the two spans around its middle mast."""
    c = dataclasses.replace(cat, n_spans=min(cat.n_spans, spans))
    mast = (c.n_spans // 2) * c.span_length
    return c, np.linspace(mast - c.span_length, mast + c.span_length, 89)[1:-1]


def fit(cat: CatenaryParams, x: np.ndarray, target: np.ndarray, element_length: float = 1.0,
        start: StitchSimplificationParams | None = None,
        stiffness_bounds: tuple[float, float] = (1e3, 1e8)) -> tuple[StitchSimplificationParams, np.ndarray, int]:
    """(d_S, K'_s fitted, their elasticity at x, evaluations): least squares of the simplified
    structure's elasticity against ``target`` (Nelder-Mead in d_S and log10 K'_s, which stops
    when both move by less than 1e-3: 1 mm and 0.23 %)."""
    start = start or StitchSimplificationParams(spacing=cat.stitch.length + 1.0)
    d_lo, d_hi = 0.5 * element_length, cat.span_length - element_length
    count = [0]
    best = [np.inf, None, None]         # cost, parameters and elasticity of the best point seen

    def params(z) -> StitchSimplificationParams:
        return dataclasses.replace(start, spacing=float(z[0]), stiffness=float(10.0 ** z[1]))

    def cost(z) -> float:
        count[0] += 1
        p = params(z)
        e = elasticity(overhead(cat, element_length, p), x)
        c = relative_error(e, target)[0]
        if c < best[0]:
            best[:] = [c, p, e]
        return c

    z0 = np.array([np.clip(start.spacing, d_lo, d_hi), np.log10(start.stiffness)])
    so.minimize(cost, z0, method="Nelder-Mead", bounds=[(d_lo, d_hi), tuple(np.log10(stiffness_bounds))],
                options={"xatol": 1e-3, "fatol": 1e-9, "initial_simplex": [z0, z0 + [2.0, 0.0], z0 + [0.0, -1.0]]})
    return best[1], best[2], count[0]


def calibrate(cat: CatenaryParams, element_length: float = 1.0, spans: int = 6,
              start: StitchSimplificationParams | None = None) -> Calibration:
    """d_S and K'_s of the simplified stitch (its damping kept from ``start``) whose
    contact-wire elasticity best matches the directly modelled stitch wire of ``cat``,
    compared over the two spans around the middle mast of a ``spans``-span line."""
    if cat.stitch is None:
        raise ValueError("the stitch calibration needs a catenary with a stitch wire")
    c, x = fit_line(cat, spans)
    direct = elasticity(overhead(c, element_length), x)
    best, e_best, n = fit(c, x, direct, element_length, start)
    return Calibration(best, c, x, direct, e_best, n)
