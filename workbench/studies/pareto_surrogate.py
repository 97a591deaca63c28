"""Surrogate-assisted search for ``pareto`` (``options.surrogate``): ParEGO (Knowles 2006, IEEE
Trans. Evol. Comput. 10, 50) on the grid of ``optimise``, with the pieces of ``optimise_surrogate``.

1. ``initial`` designs, a Latin hypercube on the grid, each simulated at every speed x scenario;
2. per iteration: one GP (``surrogate.fit_gp``) per objective and one per constraint over the
   designs simulated so far (hyperparameters refitted when the data grew by a fifth); the
   candidates are ``candidates`` random grid points plus every design one or two grid steps from
   the designs of the current front; for each of the ``batch`` picks a weight vector lambda drawn
   uniformly on the simplex scalarises the objectives, normalised to [0, 1] between the ideal and
   nadir points of the simulated front, by the augmented Tchebycheff function
   max_j(lambda_j f_j) + rho sum_j(lambda_j f_j), rho = 0.05 (Knowles' choice); a candidate's
   score is its expected improvement of that scalarisation over the best feasible simulated
   design (Monte Carlo over the objectives' GP marginals, the same normal draws for every
   candidate) times the probability that every constraint holds (only that while no design is
   feasible); each pick joins the objectives' GPs at its predicted values ("kriging believer"),
   then the batch is simulated together;
3. until ``runs`` designs are simulated (or no candidate is left).

The GPs only choose which designs to simulate.  Every design counts through its real runs, its
constraints are those runs' values, and the front is computed by ``pareto`` from the simulated
designs only, never from a prediction.  ``surrogate`` holds each objective's 5-fold
cross-validated Q2 of its GP on the final designs, with the held-out predictions.
"""
from __future__ import annotations

import numpy as np

from . import surrogate as sg
from .optimise_surrogate import SurrogateSearch, _candidates, _lhs, _Models, _u, fit_designs

RHO = 0.05           # augmented Tchebycheff's weight of the sum (Knowles 2006)
DRAWS = 128          # Monte Carlo draws of the objectives per candidate for the expected improvement
NEAR = 30            # front designs whose grid neighbours join the candidates


def _tchebycheff(F: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Augmented Tchebycheff scalarisation of normalised objectives F (..., m)."""
    w = F * lam
    return w.max(-1) + RHO * w.sum(-1)


def _score(mu, sd, lam, best, pof, z) -> np.ndarray:
    if best is None:
        return pof
    t = _tchebycheff(mu[None] + sd[None] * z[:, None, :], lam)     # (draws, candidates)
    return np.maximum(best - t, 0.0).mean(0) * pof


def search(ctx, assess, objs, grid, s: SurrogateSearch, signs, label: str = "pareto"):
    """(archive {grid index: _Design} of the simulated designs, history, evaluations, surrogate info);
    ``assess(designs, grid_indices, tags, desc)`` simulates designs (the pareto kind's ``_assess``)."""
    from scipy.stats import norm

    from .search import design, nondominated

    k, m = len(grid.axes), len(signs)
    top = np.array([a[2] for a in grid.axes])
    rng = np.random.default_rng(s.seed)
    done: dict = {}
    history: list[dict] = []
    models = _Models(s.seed)

    def front(ok):
        feas = [(c, d) for c, d in ok if d.cv == 0]
        F = np.array([signs * np.array(d.f) for _, d in feas]).reshape(len(feas), m)
        return [feas[i] for i in nondominated(F)]

    def simulate(idxs, it):
        res = assess([design(ctx, grid, list(c)) for c in idxs], [list(c) for c in idxs],
                     [{"phase": "surrogate", "generation": it, "individual": i} for i in range(len(idxs))],
                     f"{label} surrogate {len(done) + len(idxs)}/{s.runs}")
        done.update(zip(idxs, res))
        history.append({"generation": it, "evaluations": len(done), "feasible": sum(d.cv == 0 for d in res),
                        "front_size": len(front(list(done.items())))})

    simulate(_lhs(grid, min(s.first(k), s.runs), s.seed), 0)
    it = 0
    while len(done) < s.runs:
        it += 1
        ok, U, F, fitted = fit_designs(models, done, top, label, lambda d: signs * np.array(d.f))
        gps, cons = fitted[:m], fitted[m:]
        fr = front(ok)
        ref = np.array([signs * np.array(d.f) for _, d in fr]) if len(fr) >= 2 else F
        lo, span = ref.min(0), ref.max(0) - ref.min(0)
        span = np.where(span > 0, span, 1.0)
        feas = (np.array([signs * np.array(d.f) for _, d in ok if d.cv == 0]).reshape(-1, m) - lo) / span
        near = [c for c, _ in fr]
        rng.shuffle(near)
        cand = _candidates(rng, top, set(done), near, s.candidates, NEAR)
        Uc = _u(cand, top)
        pof = np.ones(len(cand))
        for g in cons:
            mu, sd = g.predict(Uc, return_std=True)
            pof *= norm.cdf(-mu / np.maximum(sd, 1e-12))
        Ub, Fb, picks = U, F, []
        for _ in range(min(s.batch, s.runs - len(done))):
            if not len(cand):
                break
            pred = [g.predict(Uc, return_std=True) for g in gps]
            mu = (np.array([p[0] for p in pred]).T - lo) / span
            sd = np.array([p[1] for p in pred]).T / span
            lam = rng.dirichlet(np.ones(m))
            best = float(_tchebycheff(feas, lam).min()) if len(feas) else None
            j = int(np.argmax(_score(mu, sd, lam, best, pof, rng.standard_normal((DRAWS, m)))))
            picks.append(tuple(int(v) for v in cand[j]))
            Ub, Fb = np.vstack([Ub, Uc[j:j + 1]]), np.vstack([Fb, mu[j] * span + lo])
            gps = [sg.fixed_gp(g.kernel_, Ub, Fb[:, i]) for i, g in enumerate(gps)]
            cand, Uc, pof = np.delete(cand, j, axis=0), np.delete(Uc, j, axis=0), np.delete(pof, j)
        if not picks:
            break
        simulate(picks, it)
    return done, history, len(done), _info(s, done, top, models, objs, signs)


def _info(s: SurrogateSearch, done: dict, top, models, objs, signs) -> dict:
    """Each objective's GP, 5-fold cross-validated Q2 on the final designs (natural sign)."""
    ok = [(c, d) for c, d in done.items() if not d.failed]
    U = _u([c for c, _ in ok], top)
    fit = {}
    for j, o in enumerate(objs.items):
        y = np.array([d.f[j] for _, d in ok])
        kern = models.kernels[j] if models.kernels else None

        def gp(u, v, kern=kern):
            return (sg.fixed_gp(kern, u, v) if kern is not None else sg.fit_gp(u, v, s.seed)).predict

        q2, pred = sg.q2_kfold(U, y, gp, folds=min(5, len(y)), seed=s.seed) if len(y) >= 4 else (float("nan"), y)
        fit[o["label"]] = {"Q2": q2, "simulated": y.tolist(), "predicted": pred.tolist()}
    return {"method": "gp-parego", "cv": "5-fold", "runs": len(done), "budget": s.runs,
            "initial": s.first(len(top)), "batch": s.batch, "q2_min": s.q2_min,
            "Q2": {lab: f["Q2"] for lab, f in fit.items()}, "objectives": fit}


def headline_lines(info: dict) -> tuple[list[str], str]:
    """(warnings that lead the headline, the note that closes it) of a surrogate pareto search."""
    q2 = ", ".join(f"{lab} {v:.3f}" for lab, v in info["Q2"].items())
    note = (f"GP search (ParEGO): {info['runs']} simulated designs ({info['initial']} Latin hypercube + infill by "
            f"expected improvement of a random Tchebycheff scalarisation, {info['batch']} a batch); 5-fold "
            f"cross-validated Q² {q2}; the front holds simulated designs only")
    warn = [f"SURROGATE INACCURATE: 5-fold Q² of the GP of {lab} {v:.3f} < q2_min {info['q2_min']:g}: the search "
            "may have missed part of the front (its designs are still simulated); give more runs or use NSGA-II"
            for lab, v in info["Q2"].items() if not v >= info["q2_min"]]
    return warn, note
