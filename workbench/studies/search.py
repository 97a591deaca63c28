"""The search machinery of the design kinds (``optimise``, ``recommend``, ``pareto``), in one place.

* the grid: each parameter's bounds cut into ``segments`` steps, Gray-coded (``gray.Grid``);
  ``design`` turns a grid index into parameter values;
* the genetic algorithms (pymoo, on the concatenated Gray codes: bit-flip mutation, two-point
  or uniform crossover, duplicates eliminated): ``ga`` (single objective, feasibility-first
  tournament) and ``nsga`` (NSGA-II, NSGA-III beyond three objectives), both driven by
  ``evolve``, which asks pymoo for a generation, has it assessed in one batch and tells the
  values back;
* ``descent`` (grid descent: the 2k one-step neighbours together, move to the best while it
  improves) and ``pattern`` (compass search off the grid, steps halving);
* the Pareto machinery: ``nondominated`` and ``knee``.

The searches only call ``assess`` on what they are given (``optimise.Assessor``, or pareto's
designs), so they know no study kind.  A design is better if it failed less, violates less,
then has the lower objective (``Assessment.rank``); a failed design gets ``FAILED`` as its
objective and violations, so pymoo sees it infeasible.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Literal, Optional

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from .points import Eval
from .gray import Grid

FAILED = 1e30   # objective and constraint violation given to pymoo for a failed design


class _O(BaseModel):
    model_config = ConfigDict(extra="forbid")


class GAOptions(_O):
    population: int = Field(100, ge=2, le=100000, description="individuals per generation (seed 004: 100)")
    generations: int = Field(20, ge=1, le=10000, description="generations (seed 004: 20)")
    seed: int = Field(1, ge=0, description="random seed of the GA")
    crossover: Literal["two_point", "uniform"] = "two_point"
    mutation_rate: Optional[float] = Field(None, gt=0, le=0.5, description="bit-flip probability; default 1/bits")


class DescentOptions(_O):
    enabled: bool = True
    max_iterations: int = Field(100, ge=1, le=100000, description="moves at most")


class PatternOptions(_O):
    enabled: bool = False
    initial_step: float = Field(0.5, gt=0, le=100, description="first step, in grid cells")
    min_step: float = Field(0.05, gt=0, le=100, description="stop below this step, in grid cells")
    max_evaluations: int = Field(400, ge=1, le=1000000)


@dataclass
class Assessment:
    values: dict[str, float]
    f: float
    g: list[float]
    evals: dict[float, Eval]     # speed -> run, in the first scenario (the model itself without scenarios)
    sign: float = 1.0            # -1 when the objective is maximised
    cells: dict = None           # (scenario, speed) -> run, every scenario
    per: dict = None             # (scenario, speed) -> objective value

    @property
    def failed(self) -> str | None:
        """Why a run of this design failed (it is then infeasible, worse than any run that worked)."""
        return next((e.error for e in (self.cells or self.evals).values() if e.failed), None)

    @property
    def cv(self) -> float:
        if self.failed:
            return math.inf
        return float(sum(max(0.0, x) for x in self.g))

    def rank(self) -> tuple:
        return (self.failed is not None, self.cv > 0, self.cv, self.sign * self.f)

    def pymoo_fg(self, ng: int) -> tuple[float, list[float]]:
        """(F, G) for pymoo: a failed design gets the worst finite values, so it is infeasible."""
        if self.failed:
            return FAILED, [FAILED] * ng
        return self.sign * self.f, self.g


def design(ctx, grid: Grid, index) -> dict[str, float]:
    """The parameter values of a grid index (the study's parameters in order)."""
    return {p.path: grid.value(j, k) for j, (p, k) in enumerate(zip(ctx.params, index))}


# --------------------------------------------------------------------------- genetic algorithms
def _binary(nbits: int, nobj: int, ng: int):
    from pymoo.core.problem import Problem as PymooProblem

    return PymooProblem(n_var=nbits, n_obj=nobj, n_ieq_constr=ng, xl=0, xu=1, vtype=bool)


def _operators(opts: GAOptions) -> dict:
    from pymoo.operators.crossover.pntx import TwoPointCrossover
    from pymoo.operators.crossover.ux import UniformCrossover
    from pymoo.operators.mutation.bitflip import BitflipMutation
    from pymoo.operators.sampling.rnd import BinaryRandomSampling

    return dict(sampling=BinaryRandomSampling(),
                crossover=TwoPointCrossover() if opts.crossover == "two_point" else UniformCrossover(),
                mutation=BitflipMutation(prob_var=opts.mutation_rate), eliminate_duplicates=True)


def _setup(alg, pp, opts: GAOptions):
    from pymoo.termination import get_termination

    alg.setup(pp, termination=get_termination("n_gen", opts.generations), seed=opts.seed, verbose=False)
    return alg


def evolve(alg, pp, grid: Grid, ctx, generation: Callable) -> None:
    """Run a set-up pymoo algorithm to its end: each generation's chromosomes decoded to grid
    indices and designs, ``generation(gen, indices, designs) -> (F, G or None)`` assesses them
    (in one batch) and the values are told back."""
    from pymoo.core.evaluator import Evaluator
    from pymoo.problems.static import StaticProblem

    gen = 0
    while alg.has_next():
        pop = alg.ask()
        idx = [grid.decode(x.astype(int)) for x in pop.get("X")]
        F, G = generation(gen, idx, [design(ctx, grid, k) for k in idx])
        kw = {"F": F} if G is None else {"F": F, "G": G}
        Evaluator().eval(StaticProblem(pp, **kw), pop)
        alg.tell(infills=pop)
        gen += 1


def ga(assessor, grid: Grid, opts: GAOptions, label: str):
    """The single-objective GA on the grid: (best Assessment, its grid index, history)."""
    from pymoo.algorithms.soo.nonconvex.ga import GA

    ng = len(assessor.constraints)
    pp = _binary(grid.nbits, 1, ng)
    alg = _setup(GA(pop_size=opts.population, **_operators(opts)), pp, opts)
    history, state = [], {"best": None, "idx": None, "evaluations": 0}

    def generation(gen, idx, designs):
        tags = [{"phase": "ga", "generation": gen, "individual": i} for i in range(len(idx))]
        res = assessor.assess(designs, tags, f"{label} GA {gen + 1}/{opts.generations}")
        fg = [a.pymoo_fg(ng) for a in res]
        state["evaluations"] += len(res)
        top = min(res, key=Assessment.rank)
        if state["best"] is None or top.rank() < state["best"].rank():
            state["best"], state["idx"] = top, idx[res.index(top)]
        best = state["best"]
        history.append({"generation": gen, "best_objective": best.f, "best_feasible": best.cv == 0,
                        "offspring_best": top.f, "feasible": sum(a.cv == 0 for a in res),
                        "evaluations": state["evaluations"]})
        return np.array([[f] for f, _ in fg]), (np.array([g for _, g in fg]) if ng else None)

    evolve(alg, pp, grid, assessor.ctx, generation)
    return state["best"], state["idx"], history


def nsga_algorithm(nobj: int, nbits: int, ng: int, opts):
    """(set-up algorithm, pymoo problem, name): NSGA-II, or NSGA-III (Das-Dennis reference
    directions, ``opts.partitions``) beyond three objectives."""
    kw = _operators(opts)
    if nobj > 3:
        from pymoo.algorithms.moo.nsga3 import NSGA3
        from pymoo.util.ref_dirs import get_reference_directions

        parts = opts.partitions or max(1, 12 // (nobj - 1))
        alg, name = NSGA3(get_reference_directions("das-dennis", nobj, n_partitions=parts),
                          pop_size=opts.population, **kw), "NSGA-III"
    else:
        from pymoo.algorithms.moo.nsga2 import NSGA2

        alg, name = NSGA2(pop_size=opts.population, **kw), "NSGA-II"
    pp = _binary(nbits, nobj, ng)
    return _setup(alg, pp, opts), pp, name


def nsga(ctx, assess: Callable, grid: Grid, signs: np.ndarray, ng: int, opts):
    """The multi-objective GA on the grid: ``assess(designs, indices, tags, desc)`` gives designs
    with ``f`` (objectives, natural sign), ``g``, ``failed``, ``cv`` and ``index``; returns
    (archive {grid index: design} of every design assessed, history, evaluations, algorithm name)."""
    nobj = len(signs)
    alg, pp, name = nsga_algorithm(nobj, grid.nbits, ng, opts)
    archive: dict[tuple, object] = {}
    history, count = [], [0]

    def generation(gen, idx, designs):
        tags = [{"phase": "ga", "generation": gen, "individual": i} for i in range(len(idx))]
        res = assess(designs, idx, tags, f"NSGA {gen + 1}/{opts.generations}")
        F = np.array([[FAILED] * nobj if d.failed else list(signs * np.array(d.f)) for d in res])
        G = np.array([[FAILED] * ng if d.failed else d.g for d in res]) if ng else None
        count[0] += len(res)
        for d in res:
            archive.setdefault(tuple(d.index), d)
        feas = [d for d in archive.values() if d.cv == 0]
        history.append({"generation": gen, "evaluations": count[0], "feasible": sum(d.cv == 0 for d in res),
                        "front_size": len(nondominated(np.array([signs * np.array(d.f) for d in feas]))) if feas else 0})
        return F, G

    evolve(alg, pp, grid, ctx, generation)
    return archive, history, count[0], name


# --------------------------------------------------------------------------- local searches
def descent(assessor, grid: Grid, start: Assessment, index: list[int], opts: DescentOptions, label: str):
    """Grid descent from ``start``: (best Assessment, its grid index, path of the moves)."""
    cur, cur_idx, path = start, list(index), [{"values": start.values, "objective": start.f}]
    for it in range(opts.max_iterations):
        nbrs = []
        for j, (_, _, n) in enumerate(grid.axes):
            for d in (-1, 1):
                if 0 <= cur_idx[j] + d <= n:
                    k = list(cur_idx)
                    k[j] += d
                    nbrs.append(k)
        if not nbrs:
            break
        res = assessor.assess([design(assessor.ctx, grid, k) for k in nbrs],
                          [{"phase": "descent", "generation": it, "individual": i} for i in range(len(nbrs))],
                          f"{label} descent {it + 1}")
        top = min(range(len(res)), key=lambda i: res[i].rank())
        if not res[top].rank() < cur.rank():
            break
        cur, cur_idx = res[top], nbrs[top]
        path.append({"values": cur.values, "objective": cur.f})
    return cur, cur_idx, path


def pattern(assessor, grid: Grid, start: Assessment, opts: PatternOptions, label: str):
    """Compass search off the grid from ``start``: (best Assessment, its summary block)."""
    ctx = assessor.ctx
    cells = [grid.cell(j) for j in range(len(grid.axes))]
    step = [opts.initial_step * c for c in cells]
    cur, evals, moves, it = start, 0, 0, 0
    while evals < opts.max_evaluations and any(s >= opts.min_step * c for s, c in zip(step, cells)):
        polls = []
        for j, p in enumerate(ctx.params):
            lo, hi = p.bounds
            for d in (-1, 1):
                x = min(max(cur.values[p.path] + d * step[j], lo), hi)
                if x != cur.values[p.path]:
                    polls.append({**cur.values, p.path: x})
        polls = polls[: max(0, opts.max_evaluations - evals)]
        if not polls:
            break
        res = assessor.assess(polls, [{"phase": "pattern", "generation": it, "individual": i} for i in range(len(polls))],
                          f"{label} pattern {it + 1}")
        evals += len(res)
        it += 1
        top = min(res, key=Assessment.rank)
        if top.rank() < cur.rank():
            cur, moves = top, moves + 1
        else:
            step = [s / 2 for s in step]
    # stopped by max_evaluations before its step fell below min_step: it may still improve
    capped = evals >= opts.max_evaluations and any(s >= opts.min_step * c for s, c in zip(step, cells))
    return cur, {"moves": moves, "evaluations": evals, "values": cur.values, "objective": cur.f,
                 "max_evaluations": opts.max_evaluations, "capped": capped}


# --------------------------------------------------------------------------- Pareto fronts
KNEE = ("farthest front point from the hyperplane through the extreme points, objectives normalised "
        "to [0, 1] on the front (two objectives: the line between the two ends)")


def nondominated(F: np.ndarray) -> list[int]:
    """Indices of the non-dominated rows of F (all minimised), in row order."""
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    if len(F) == 0:
        return []
    return sorted(int(i) for i in NonDominatedSorting().do(np.asarray(F, float), only_non_dominated_front=True))


def knee(F: np.ndarray) -> int:
    """Index of the knee of a front F (minimised): ``KNEE``."""
    F = np.asarray(F, float)
    if len(F) <= 2:
        return int(np.argmin(np.linalg.norm(F - F.min(0), axis=1))) if len(F) else -1
    lo, hi = F.min(0), F.max(0)
    span = np.where(hi > lo, hi - lo, 1.0)
    N = (F - lo) / span
    m = F.shape[1]
    ext = N[[int(np.argmin(N[:, j])) for j in range(m)]]   # extreme point of each objective
    if len({tuple(r) for r in np.round(ext, 12)}) == m:
        # hyperplane n . x = 1 through the m extremes (for two: the line through the ends)
        try:
            nrm = np.linalg.solve(ext, np.ones(m))
            d = (1.0 - N @ nrm) / np.linalg.norm(nrm)          # > 0 on the ideal point's side
            return int(np.argmax(d))
        except np.linalg.LinAlgError:
            pass
    return int(np.argmin(np.linalg.norm(N, axis=1)))
