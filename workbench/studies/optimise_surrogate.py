"""Surrogate-assisted search for ``optimise`` / ``recommend`` (``options.surrogate``): efficient
global optimisation (Jones, Schonlau & Welch 1998, J. Global Optim. 13, 455) on the GA's grid.

1. ``initial`` designs, a Latin hypercube on the grid, each simulated (every speed x scenario
   of the target, as a GA individual);
2. per iteration: a Gaussian process (``surrogate.fit_gp``) of the objective and one of each
   constraint over the designs simulated so far; ``candidates`` random grid points plus every
   design one or two grid steps from the best few; each scored by expected improvement over the
   best feasible simulated design times the probability that every constraint holds (Schonlau,
   Welch & Jones 1998; only that probability while no design is feasible); ``batch`` designs
   picked one after the other, each added to the objective's GP at its predicted value ("kriging
   believer", Ginsbourger et al. 2010) so the batch spreads, then all simulated together;
3. until ``runs`` designs are simulated (or no candidate is left).  The hyperparameters are
   refitted by maximum likelihood whenever the data grew by a fifth since the last fit.

Every design counts only through its real runs: constraints are those runs' (the GPs only pick
the next candidates), and the optimum handed on (to the grid descent, the pattern search, and the
result) is the best simulated design, never a prediction.  ``ga.history`` holds the iterations
(generation 0 = the initial design) in the GA's format; ``surrogate`` adds the GP's k-fold
(5) cross-validated Q2 on the final designs, with the simulated and held-out predicted objective.
"""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from pydantic import ConfigDict, Field

from ..config import ConfigError
from . import surrogate as sg

REFIT_GROWTH = 1.2   # refit the GP hyperparameters when the data grew by this factor


class SurrogateSearch(sg.Budget):
    model_config = ConfigDict(extra="forbid")
    runs: int = Field(description="designs simulated by the initial design and the infill, at least 2 (k + 1)")
    method: Literal["gp"] = Field("gp", description="gp: Gaussian process, constrained expected improvement")
    initial: Optional[int] = Field(None, ge=1,
                                   description="initial Latin-hypercube designs; default min(10 k, runs / 2)")
    batch: int = Field(4, ge=1, le=1000, description="designs per infill iteration (simulated together)")
    candidates: int = Field(4000, ge=10, le=1000000, description="random grid points scored per infill pick")
    seed: int = Field(1, ge=0, description="seed of the design and the candidates")
    q2_min: float = Field(sg.Q2_MIN, gt=0, lt=1, description="below it the headline says the GP is inaccurate")

    def first(self, k: int) -> int:
        return self.initial or max(k + 1, min(10 * k, self.runs // 2))


def check(ctx, s: SurrogateSearch) -> None:
    k = len(ctx.params)
    if s.runs < 2 * (k + 1):
        raise ConfigError(f"{ctx.source}: options.surrogate.runs: {s.runs} are too few for a GP search in {k} "
                          f"parameters: at least {2 * (k + 1)} (k + 1 initial designs and as many infill)")
    if s.initial is not None and s.initial < k + 1:
        raise ConfigError(f"{ctx.source}: options.surrogate.initial: {s.initial} designs cannot fit a GP in {k} "
                          f"parameters: at least k + 1 = {k + 1}")


def _lhs(grid, n: int, seed: int) -> list[tuple]:
    from scipy.stats import qmc

    top = np.array([a[2] for a in grid.axes])
    x = qmc.LatinHypercube(d=len(top), seed=seed).random(n)
    return list(dict.fromkeys(tuple(int(v) for v in r) for r in np.minimum(np.floor(x * (top + 1)), top)))


def fit_designs(models: "_Models", done: dict, top, label: str, objectives):
    """The GPs of a search on its simulated designs: (the designs that did not fail, their unit
    coordinates U, objectives F = ``objectives(design)``, the fitted models); a search of whose
    designs fewer than two ran has nothing to fit on (RuntimeError)."""
    ok = [(c, a) for c, a in done.items() if not a.failed]
    if len(ok) < 2:
        raise RuntimeError(f"{label}: surrogate search: {len(done) - len(ok)} of {len(done)} designs failed; "
                           "no GP can be fitted")
    U = _u([c for c, _ in ok], top)
    F = np.array([objectives(a) for _, a in ok])
    G = np.array([a.g for _, a in ok], float).reshape(len(ok), -1)
    return ok, U, F, models.fit(U, F, G)


def _u(idx, top) -> np.ndarray:
    return 2.0 * np.asarray(idx, float) / top - 1.0


def _candidates(rng, top, seen: set, ranked: list[tuple], n: int, near: int = 5) -> np.ndarray:
    rand = rng.integers(0, top + 1, size=(n, len(top)))
    local = []
    k = len(top)
    for c in ranked[:near]:                   # one and two grid steps from the best designs
        for j in range(k):
            for d in (-2, -1, 1, 2):
                x = list(c)
                x[j] += d
                if 0 <= x[j] <= top[j]:
                    local.append(x)
        for a in range(k):
            for b in range(a + 1, k):
                for da in (-1, 1):
                    for db in (-1, 1):
                        x = list(c)
                        x[a] += da
                        x[b] += db
                        if 0 <= x[a] <= top[a] and 0 <= x[b] <= top[b]:
                            local.append(x)
    allc = np.unique(np.vstack([rand, np.array(local, int).reshape(-1, k)]), axis=0)
    return np.array([c for c in allc if tuple(int(v) for v in c) not in seen], int).reshape(-1, k)


class _Models:
    """The GPs of the objective and constraints, hyperparameters refitted as the data grows."""

    def __init__(self, seed: int):
        self.seed, self.kernels, self.fitted_at = seed, None, 0

    def fit(self, U, F, G):
        """GPs of the objective F (or of each column of a 2-D F) and of each constraint column of G."""
        ys = [*np.asarray(F, float).reshape(len(U), -1).T, *G.T]
        if self.kernels is None or len(U) >= REFIT_GROWTH * self.fitted_at:
            models = [sg.fit_gp(U, y, self.seed) for y in ys]
            self.kernels, self.fitted_at = [m.kernel_ for m in models], len(U)
            return models
        return [sg.fixed_gp(kern, U, y) for kern, y in zip(self.kernels, ys)]


def _score(models, U, best: float | None) -> np.ndarray:
    from scipy.stats import norm

    pof = np.ones(len(U))
    for m in models[1:]:
        mu, sd = m.predict(U, return_std=True)
        pof *= norm.cdf(-mu / np.maximum(sd, 1e-12))
    if best is None:
        return pof
    mu, sd = models[0].predict(U, return_std=True)
    return sg.expected_improvement(mu, sd, best) * pof


def search(assessor, grid, s: SurrogateSearch, label: str):
    """(best simulated Assessment, its grid index, history in the GA's format, surrogate info)."""
    from .search import Assessment, design

    k = len(grid.axes)
    top = np.array([a[2] for a in grid.axes])
    rng = np.random.default_rng(s.seed)
    done: dict[tuple, Assessment] = {}
    history: list[dict] = []
    models = _Models(s.seed)

    def simulate(idxs, it):
        res = assessor.assess([design(assessor.ctx, grid, list(c)) for c in idxs],
                          [{"phase": "surrogate", "generation": it, "individual": i} for i in range(len(idxs))],
                          f"{label} surrogate {len(done) + len(idxs)}/{s.runs}")
        done.update(zip(idxs, res))
        best = min(done.values(), key=Assessment.rank)
        top_run = min(res, key=Assessment.rank)
        history.append({"generation": it, "best_objective": best.f, "best_feasible": best.cv == 0,
                        "offspring_best": top_run.f, "feasible": sum(a.cv == 0 for a in res),
                        "evaluations": len(done)})

    simulate(_lhs(grid, min(s.first(k), s.runs), s.seed), 0)
    it = 0
    while len(done) < s.runs:
        it += 1
        ok, U, F, fitted = fit_designs(models, done, top, label, lambda a: a.sign * a.f)
        feas = [a.sign * a.f for _, a in ok if a.cv == 0]
        best = min(feas) if feas else None
        ranked = [c for c, _ in sorted(done.items(), key=lambda ca: ca[1].rank())]
        cand = _candidates(rng, top, set(done), ranked, s.candidates)
        picks: list[tuple] = []
        Ub, Fb, gp = U, F, fitted[0]
        for _ in range(min(s.batch, s.runs - len(done))):
            if not len(cand):
                break
            Uc = _u(cand, top)
            j = int(np.argmax(_score([gp, *fitted[1:]], Uc, best)))
            picks.append(tuple(int(v) for v in cand[j]))
            mu = gp.predict(Uc[j:j + 1])
            Ub, Fb = np.vstack([Ub, Uc[j:j + 1]]), np.append(Fb, mu)
            gp = sg.fixed_gp(gp.kernel_, Ub, Fb)
            cand = np.delete(cand, j, axis=0)
        if not picks:
            break
        simulate(picks, it)
    best = min(done.values(), key=Assessment.rank)
    idx = list(next(c for c, a in done.items() if a is best))
    return best, idx, history, _info(s, done, top, models)


def _info(s: SurrogateSearch, done: dict, top, models) -> dict:
    """The GP's 5-fold cross-validated Q2 of the objective on the final designs."""
    ok = [(c, a) for c, a in done.items() if not a.failed]
    U, F = _u([c for c, _ in ok], top), np.array([a.f for _, a in ok])
    kern = models.kernels[0] if models.kernels else None

    def fit(u, y):
        return (sg.fixed_gp(kern, u, y) if kern is not None else sg.fit_gp(u, y, s.seed)).predict

    q2, pred = sg.q2_kfold(U, F, fit, folds=min(5, len(F)), seed=s.seed) if len(F) >= 4 else (float("nan"), F)
    return {"method": "gp-ei", "cv": "5-fold", "runs": len(done), "budget": s.runs, "initial": s.first(len(top)),
            "batch": s.batch, "Q2": q2, "q2_min": s.q2_min, "simulated": F.tolist(), "predicted": pred.tolist()}


def headline_lines(info: dict, output: str) -> tuple[list[str], str]:
    """(warnings that lead the target's headline, the note that closes it) of a surrogate search."""
    from .. import outputs

    q2 = info["Q2"]
    note = (f"GP search: {info['runs']} simulated designs ({info['initial']} Latin hypercube + infill by expected "
            f"improvement, {info['batch']} a batch); 5-fold cross-validated Q² of {outputs.short(output)} {q2:.3f}; "
            "the optimum is the best simulated design")
    warn = [] if not q2 < info["q2_min"] else [
        f"SURROGATE INACCURATE: 5-fold Q² of the GP {q2:.3f} < q2_min {info['q2_min']:g}: its expected improvement "
        "may have missed a basin (the optimum is still a simulated design); give more runs or use the GA"]
    return warn, note
