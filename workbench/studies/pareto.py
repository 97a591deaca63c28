"""``pareto``: multi-objective search on the Gray-coded grid of ``optimise`` (NSGA-II).

The study's ``objectives:`` (top level, beside ``objective``) is a list, each entry like
``objective`` (``output``, ``pantograph``, ``goal``) plus an optional ``speed`` (km/h, one of
``speeds_kmh``) and ``label``.  Every design is run at every speed of ``speeds_kmh`` in every
scenario; an objective with a ``speed`` takes its value at that speed (aggregated over the
scenarios with ``aggregate``), one without aggregates over speeds x scenarios.  Constraints
as ``optimise`` (``constraints``: EN 50367, sigma <= r Fm, contact loss, limits), each its worst
value over every run of the design, feasible when <= 0.

Search: pymoo's NSGA-II (NSGA-III with Das-Dennis reference directions for more than three
objectives) on the chromosome of ``optimise`` (``segments`` per parameter, Gray-coded),
two-point or uniform crossover, bit-flip mutation, constrained domination (feasible first,
then less violation).  Every design evaluated goes into an archive; the front is the
archive's non-dominated feasible designs (not only the last population's).  A failed run
makes a design infeasible.

Knee: on the front with each objective normalised to [0, 1] (0 = its best value on the
front), the design farthest from the hyperplane through the front's extreme points (with two
objectives: the line between the two ends), on the side of the ideal point; where that
plane is degenerate (fewer than three distinct extremes), the design closest to the ideal point.

result = {"objectives": [{"label", "output", "pantograph", "goal", "speed"}], "aggregate",
  "scenarios": [{name, weight}], "constraints": [names], "algorithm": "NSGA-II" | "NSGA-III",
  "front": [{"parameters": {path: value}, "objectives": [value per objective], "grid_index",
             "outputs": {"<kmh>": {output: value}} (first scenario, objective's pantograph)}],
  "knee": {"index" (into front), "parameters", "objectives", "definition"},
  "optima": [{"objective" (label), "index", "parameters", "objectives"}] (best of each objective on the front),
  "nominal": {"parameters", "objectives", "feasible", "violations"},
  "compare": [{"name", "parameters", "objectives", "feasible", "violations"}] (options.compare),
  "history": [{"generation", "evaluations", "feasible", "front_size"}], "evaluations",
  "surrogate" (options.surrogate only: pareto_surrogate.py, the objectives' GP Q2)}

With ``options.surrogate`` a GP search (ParEGO, ``pareto_surrogate``) replaces NSGA-II; the front
is still the archive's (every design simulated), never a prediction.
"""
from __future__ import annotations

import math
from typing import Literal, Optional

import numpy as np
from pydantic import Field

from .. import outputs
from ..config import ConfigError
from .context import Context
from .gray import Grid
from .buildable import constraint_unit
from .optimise import Assessor, Constraints, constraint_set, scenario_list
from .search import KNEE, GAOptions, _O, knee, nondominated, nsga
from .optimise_surrogate import SurrogateSearch
from .scenarios import aggregate
from .steps import speed_label

class NSGAOptions(GAOptions):
    population: int = Field(60, ge=4, le=100000, description="individuals per generation")
    generations: int = Field(30, ge=1, le=10000, description="generations")
    partitions: Optional[int] = Field(None, ge=1, le=100, description="NSGA-III: Das-Dennis partitions; default 12/(m-1)")


class Compare(_O):
    name: str
    parameters: dict[str, float] = Field(description="path -> value; other parameters at nominal")


class Options(_O):
    ga: NSGAOptions = NSGAOptions()
    constraints: Constraints = Constraints()
    aggregate: Literal["worst", "mean", "mean_plus_k_std"] = Field(
        "mean", description="an objective's combination over its speeds x scenarios")
    k: float = Field(1.0, ge=0, le=10, description="mean_plus_k_std: standard deviations added [-]")
    compare: list[Compare] = Field(default_factory=list, description="designs evaluated and shown beside the front")
    surrogate: Optional[SurrogateSearch] = Field(
        None, description="GP-assisted search (ParEGO) instead of NSGA-II (pareto_surrogate.py)")

    # what optimise's Assessor reads
    weights: None = None
    speeds: Literal["each"] = "each"

    @property
    def method(self) -> str:
        return self.aggregate


def _label(o) -> str:
    if o.label:
        return o.label
    return f"{o.output} @ {o.speed:g} km/h" if o.speed is not None else o.output


class Objectives:
    """The objectives of the study, resolved: output, pantograph index, sign, speed."""

    def __init__(self, ctx: Context):
        self.items = []
        n = ctx.study.pantographs.count if ctx.model.is_simulation else 1
        for i, o in enumerate(ctx.study.objectives):
            out = o.output or ctx.output
            pan = {"leading": 0, "trailing": n - 1}.get(o.pantograph, o.pantograph)
            if not 0 <= int(pan) < n:
                raise ConfigError(f"{ctx.source}: objectives.{i}.pantograph: {o.pantograph} outside 0..{n - 1}")
            self.items.append({"label": _label(o.model_copy(update={"output": out})), "output": out,
                               "pantograph": int(pan), "goal": o.goal, "speed": o.speed,
                               "sign": -1.0 if o.goal == "maximise" else 1.0})
        labels = [o["label"] for o in self.items]
        if len(set(labels)) != len(labels):
            raise ConfigError(f"{ctx.source}: objectives: two objectives are the same ({', '.join(labels)}); "
                              "give different outputs, speeds or labels")

    def values(self, ctx: Context, assessor: Assessor, cells: dict) -> list[float]:
        """Each objective's value (natural sign) from a design's (scenario, speed) runs."""
        out = []
        for o in self.items:
            keys = [c for c in assessor.cells if o["speed"] is None or abs(c[1] - o["speed"]) < 1e-9]
            ws = [assessor.cell_weights[assessor.cells.index(c)] for c in keys]
            xs = [float(cells[c].outputs[o["pantograph"]][o["output"]]) for c in keys]
            out.append(aggregate(xs, ws, ctx.options.aggregate, ctx.options.k, o["sign"]))
        return out


class _Design:
    __slots__ = ("values", "index", "f", "g", "failed", "cells")

    def __init__(self, values, index, f, g, failed, cells):
        self.values, self.index, self.f, self.g, self.failed, self.cells = values, index, f, g, failed, cells

    @property
    def cv(self) -> float:
        return math.inf if self.failed else float(sum(max(0.0, x) for x in self.g))


def _assess(ctx, assessor, objs, designs, index, tags, desc) -> list[_Design]:
    out = []
    for d, k, cells in zip(designs, index, assessor.run_cells(designs, tags, desc)):
        failed = next((e.error for e in cells.values() if e.failed), None)
        if failed:
            out.append(_Design(d, k, [math.nan] * len(objs.items), [math.nan] * len(assessor.constraints), failed, cells))
        else:
            out.append(_Design(d, k, objs.values(ctx, assessor, cells), assessor.violations(cells), None, cells))
    return out


def _node(ctx, objs, assessor, d: _Design) -> dict:
    first = assessor.scenarios[0][0]
    return {"parameters": d.values, "objectives": d.f, "grid_index": d.index,
            "outputs": {speed_label(v): e.outputs[ctx.pantograph] for (s, v), e in d.cells.items() if s == first}}


def run(ctx: Context):
    ctx.require_bounds()
    opts = ctx.options
    objs = Objectives(ctx)
    assessor = Assessor(ctx, list(ctx.speeds), opts)
    grid = Grid([(p.bounds[0], p.bounds[1], p.segments) for p in ctx.params])
    signs = np.array([o["sign"] for o in objs.items])
    nobj = len(objs.items)
    nominal = _assess(ctx, assessor, objs, [{}], [None], [{"phase": "nominal"}], "nominal")[0]
    info = None
    if opts.surrogate is not None:   # the simulated designs of a GP search, in NSGA-II's place
        from .pareto_surrogate import search

        def assess(designs, index, tags, desc):
            return _assess(ctx, assessor, objs, designs, index, tags, desc)

        archive, history, evaluations, info = search(ctx, assess, objs, grid, opts.surrogate, signs)
        algo_name = "ParEGO (GP)"
    else:
        archive, history, evaluations, algo_name = nsga(
            ctx, lambda *a: _assess(ctx, assessor, objs, *a), grid, signs, len(assessor.constraints), opts.ga)
    feas = [d for d in archive.values() if d.cv == 0]
    FF = np.array([signs * np.array(d.f) for d in feas]) if feas else np.zeros((0, nobj))
    front = [feas[i] for i in nondominated(FF)]
    front.sort(key=lambda d: [s * x for s, x in zip(signs, d.f)])
    Ff = np.array([signs * np.array(d.f) for d in front]) if front else np.zeros((0, nobj))
    result = {"objectives": [{k: o[k] for k in ("label", "output", "pantograph", "goal", "speed")} for o in objs.items],
              "aggregate": opts.aggregate, "scenarios": scenario_list(ctx), "algorithm": algo_name,
              "constraints": [n for n, _ in assessor.constraints],
              "constraint_units": {n: constraint_unit(n) for n, _ in assessor.constraints},
              "front": [_node(ctx, objs, assessor, d) for d in front], "knee": None, "optima": [],
              "evaluations": evaluations, "history": history, **({"surrogate": info} if info else {})}
    if front:
        i = knee(Ff)
        result["knee"] = {"index": i, "parameters": front[i].values, "objectives": front[i].f, "definition": KNEE}
        for j, o in enumerate(objs.items):
            b = min(range(len(front)), key=lambda r: (Ff[r, j], float(Ff[r].sum())))
            result["optima"].append({"objective": o["label"], "index": b, "parameters": front[b].values,
                                     "objectives": front[b].f})
    cons = assessor.constraints

    def info(d: _Design) -> dict:
        return {"objectives": d.f, "feasible": d.cv == 0, "violations": {n: g for (n, _), g in zip(cons, d.g)},
                **({"failed": d.failed} if d.failed else {})}

    result["nominal"] = {"parameters": {p.path: p.nominal for p in ctx.params}, **info(nominal)}
    if opts.compare:
        for c in opts.compare:
            for path in c.parameters:
                if path not in [p.path for p in ctx.params]:
                    raise ConfigError(f"{ctx.source}: options.compare.{c.name}: '{path}' is not a parameter of the study")
        res = _assess(ctx, assessor, objs, [dict(c.parameters) for c in opts.compare], [None] * len(opts.compare),
                      [{"phase": "compare", "individual": i} for i in range(len(opts.compare))], "compare")
        result["compare"] = [{"name": c.name, "parameters": c.parameters, **info(d)} for c, d in zip(opts.compare, res)]
    else:
        result["compare"] = []
    return result, headline(ctx, result)


def _fmt(o: dict, x: float) -> str:
    return outputs.value(o["output"], x) if o["output"] in outputs.OUTPUTS else outputs.number(x)


def headline(ctx: Context, r: dict) -> str:
    objs = r["objectives"]
    labels = " vs ".join(o["label"] for o in objs)
    warn, note = [], None
    if r.get("surrogate"):
        from .pareto_surrogate import headline_lines

        warn, note = headline_lines(r["surrogate"])
    if not r["front"]:
        return "\n".join([*warn, f"pareto ({labels}): no feasible design among {r['evaluations']} evaluated",
                          *([note] if note else [])])
    lines = [*warn, f"pareto front of {labels}: {len(r['front'])} non-dominated designs ({r['algorithm']}, "
             f"{r['evaluations']} designs evaluated)"]
    nom = r["nominal"]["objectives"]
    lines.append("nominal: " + ", ".join(f"{o['label']} {_fmt(o, x)}" for o, x in zip(objs, nom)))
    for opt in r["optima"]:
        lines.append(f"best {opt['objective']}: " + ", ".join(f"{o['label']} {_fmt(o, x)}"
                                                                 for o, x in zip(objs, opt["objectives"])))
    k = r["knee"]
    from .optimise import at_bound, design_text

    lines.append("knee: " + ", ".join(f"{o['label']} {_fmt(o, x)}" for o, x in zip(objs, k["objectives"]))
                 + " at " + design_text(k["parameters"], at_bound(ctx, k["parameters"])))
    return "\n".join(lines + ([note] if note else []))


def check(ctx: Context) -> None:
    ctx.require_bounds()
    constraint_set(ctx, ctx.options.constraints)
    Objectives(ctx)
    if len(ctx.study.objectives) < 2:
        raise ConfigError(f"{ctx.source}: objectives: give at least two (one objective: kind optimise)")
    if ctx.options.surrogate is not None:
        from .optimise_surrogate import check as check_surrogate

        check_surrogate(ctx, ctx.options.surrogate)


def budget(ctx: Context) -> int:
    o = ctx.options
    per = o.surrogate.runs if o.surrogate is not None else o.ga.population * o.ga.generations
    return len(ctx.speeds) * len(ctx.scenarios) * (1 + per)
