"""``optimise``: binary GA on Gray-coded parameters, then descent (seed 004).

Each parameter's bounds are cut into ``segments`` (2^bits - 1) steps; a chromosome is the
parameters' Gray codes end to end, decoded Gray -> integer -> grid value.  A pymoo GA
(``ga.population``, ``ga.generations``, ``ga.seed``; two-point or uniform crossover,
bit-flip mutation, feasibility-first tournament selection) searches the grid; from its
best design a grid descent evaluates the 2k neighbours (one grid step in each parameter)
together and moves to the best one while it improves; an optional continuous pattern
search (compass search, steps halving from ``initial_step`` to ``min_step`` grid cells)
refines off the grid.  A design is better if it violates less, then if its objective is
lower.  The GA, the descent and the pattern search are ``workbench/studies/search.py``'s
(shared with ``recommend`` and ``pareto``); ``Assessor`` here gives them each design's
objective and constraints.

Constraints (``constraints``), each aggregated as its worst value over speeds and
pantographs, feasible when <= 0: ``en50367`` mean-force window 0.00047 v^2 + 60 <= Fm <=
0.00097 v^2 + 70 for v > 200 km/h (EN 50367 as seed 004 quotes it, docs/REFERENCES.md); ``std_ratio`` sigma <=
r Fm (r = 0.3); ``contact_loss`` no contact loss; ``limits`` on any output.  The first
three default to on for simulations and off for test functions.  ``static_characteristic``
(the static force over a working-height range within a band) and ``min_damping`` (a minimum
per stage, N s/m) come from the design's pantograph alone (``workbench/studies/buildable.py``).
``result.constraint_units`` gives each constraint's unit.  Speeds (``speeds``):
``each`` optimises every speed on its own; ``weighted`` optimises the weighted mean of the
objective over the speeds and ``worst`` its worst value, constraints holding at every
speed.  ``objective.goal: maximise`` maximises instead (e.g. ``stat_min``).
With the study's ``calibration`` every design's uplift is iterated to the target mean.
With the study's ``scenarios`` (``workbench/studies/scenarios.py``) every design is run in
every scenario too: ``aggregate`` (``worst`` | ``mean`` | ``mean_plus_k_std`` with ``k``;
default ``worst`` for ``speeds: worst``, else ``mean``) combines a target's speeds x scenarios
(weights: speed weight x scenario weight), the constraints hold in every run, and each
optimum and nominal adds ``by_scenario: {scenario: {"<kmh>": objective}}``; ``result`` adds
``aggregate`` and ``scenarios`` ([{name, weight}]).

result = {"mode", "constraints": [names], "targets": {"<kmh>" | "all": {
    "speeds", "nominal": {"objective", "feasible", "violations"},
    "ga": {"history": [{"generation", "best_objective" (best so far = the elitist population's
                        best), "best_feasible", "offspring_best" (best of the runs of that
                        generation), "feasible" (feasible runs in it), "evaluations"}],
           "best": {"values", "grid_index", "objective"}},
    "descent": {"moves", "path": [{"values", "objective"}], "max_iterations",
                "capped" (stopped by max_iterations while still improving)},
    "pattern_search": null | {"moves", "evaluations", "values", "objective", "max_evaluations", "capped"},
    "optimum": {"values", "grid_index", "at_bound": {path: "lower" | "upper"}, "beyond_bound": {path: {...}},
                "objective", "feasible", "violations", "outputs": {"<kmh>": {output: value}},
                "calibrated": {"<kmh>": force} | null},
    "improvement_pct",
    "static_characteristic": {"nominal" | "optimum": curve}   (with options.constraints.static_characteristic)}}}

``optimum.at_bound`` names the parameters of the optimum that sit on a bound: closer than half a
grid cell to it (for a grid point, exactly on it); {} when none.  A parameter on a bound says
the optimum may lie beyond it: widen the bounds if the design allows.  The headline marks them
("head.mass=5 kg [at lower bound]") and leads with one line per such parameter: its
``beyond_bound`` probe, the optimum with that parameter moved 10 % of its range past the bound
(buildable.beyond_bound; docs/RESULTS_FORMAT.md).
"""
from __future__ import annotations

import math
from typing import Literal, Optional, Union

from pydantic import Field, field_validator, model_validator

from .. import outputs
from ..config import ConfigError
from ..standards import EN50367_STD_RATIO, en50367_mean_window
from .buildable import (DesignConstraint, StaticCharacteristic, beyond_bound, bound_lines, check_min_damping,
                        constraint_unit, curve, design_constraints, margins_text)
from .context import Context
from .points import Point
from .gray import Grid
from .search import Assessment, DescentOptions, GAOptions, PatternOptions, _O, descent, ga, pattern
from .optimise_surrogate import SurrogateSearch
from .steps import speed_label


class Limit(_O):
    output: str
    pantograph: Union[int, Literal["leading", "trailing", "all"]] = "all"
    min: Optional[float] = None
    max: Optional[float] = None


class Constraints(_O):
    en50367: Optional[bool] = Field(None, description="EN 50367 mean-force window (v > 200 km/h); default on for simulations")
    std_ratio: Union[bool, float, None] = Field(None, description="sigma <= r Fm; true = 0.3; default 0.3 for simulations")
    contact_loss: Optional[bool] = Field(None, description="no contact loss; default on for simulations")
    limits: list[Limit] = Field(default_factory=list)
    static_characteristic: Optional[StaticCharacteristic] = Field(
        None, description="static contact force over a working-height range within a band (workbench/studies/buildable.py)")
    min_damping: dict[str, float] = Field(
        default_factory=dict, description="pantograph.<stage>.damping -> minimum [N s/m]")

    @field_validator("min_damping")
    @classmethod
    def _min_damping(cls, v):
        return check_min_damping(v)


class Options(_O):
    speeds: Literal["each", "weighted", "worst"] = "each"
    weights: Optional[dict[float, float]] = Field(None, description="speed_kmh -> weight for speeds: weighted")
    aggregate: Optional[Literal["worst", "mean", "mean_plus_k_std"]] = Field(
        None, description="combination over a target's speeds x scenarios; default worst for speeds: worst, else mean")
    k: float = Field(1.0, ge=0, le=10, description="mean_plus_k_std: standard deviations added [-]")
    ga: GAOptions = GAOptions()
    descent: DescentOptions = DescentOptions()
    pattern_search: PatternOptions = PatternOptions()
    constraints: Constraints = Constraints()
    surrogate: Optional[SurrogateSearch] = Field(
        None, description="GP expected-improvement search on the grid instead of the GA (optimise_surrogate.py)")

    @model_validator(mode="after")
    def _w(self):
        if self.pattern_search.min_step > self.pattern_search.initial_step:
            raise ValueError("pattern_search: min_step must not exceed initial_step")
        if self.speeds == "worst" and self.aggregate not in (None, "worst"):
            raise ValueError(f"aggregate: {self.aggregate} contradicts speeds: worst (leave aggregate out)")
        return self

    @property
    def method(self) -> str:
        return self.aggregate or ("worst" if self.speeds == "worst" else "mean")


# --------------------------------------------------------------------------- constraints
def constraint_set(ctx: Context, cons: Constraints) -> list[tuple[str, callable]]:
    """[(name, g(outputs per pantograph, speed) -> list of values, <= 0 feasible)]."""
    sim = ctx.model.is_simulation
    out = []
    for name in ("en50367", "std_ratio", "contact_loss"):
        if getattr(cons, name) not in (None, False) and not sim:
            raise ConfigError(f"{ctx.source}: options.constraints.{name}: needs a simulation model")
    if cons.en50367 if cons.en50367 is not None else sim:
        win = en50367_mean_window
        out.append(("en50367_min", lambda ps, v: [win(v)[0] - p["mean"] for p in ps] if win(v) else []))
        out.append(("en50367_max", lambda ps, v: [p["mean"] - win(v)[1] for p in ps] if win(v) else []))
    r, std_ratio = cons.std_ratio, EN50367_STD_RATIO
    r = (std_ratio if sim else None) if r is None else (std_ratio if r is True else (None if r is False else float(r)))
    if r is not None:
        out.append(("std_ratio", lambda ps, v, r=r: [p["std"] - r * p["mean"] for p in ps]))
    if cons.contact_loss if cons.contact_loss is not None else sim:
        out.append(("contact_loss", lambda ps, v: [p["contact_loss_pct"] for p in ps]))
    for i, lim in enumerate(cons.limits):
        if lim.output not in ctx.model.outputs:
            raise ConfigError(f"{ctx.source}: options.constraints.limits.{i}.output: '{lim.output}' is not an "
                              f"output; outputs: {', '.join(ctx.model.outputs)}")
        n = ctx.study.pantographs.count
        sel = {"all": list(range(n)), "leading": [0], "trailing": [n - 1]}.get(lim.pantograph, [lim.pantograph])
        for bound, sign in (("max", 1), ("min", -1)):
            b = getattr(lim, bound)
            if b is not None:
                out.append((f"{lim.output}_{bound}",
                            lambda ps, v, o=lim.output, b=b, s=sign, sel=sel: [s * (ps[j][o] - b) for j in sel]))
    return out + design_constraints(ctx, cons)


class Assessor:
    """The objective and constraints of one optimisation target (one speed, or all): assesses
    designs from their runs at each (scenario, speed) of the target."""

    def __init__(self, ctx: Context, speeds: list[float], opts: Options, scenarios=None):
        self.ctx, self.speeds, self.opts = ctx, speeds, opts
        self.constraints = constraint_set(ctx, opts.constraints)
        w = opts.weights or {}
        self.weights = [float(next((x for s, x in w.items() if abs(float(s) - v) < 1e-9), 1.0)) for v in speeds]
        self.sign = -1.0 if ctx.study.objective.goal == "maximise" else 1.0
        self.scenarios = ctx.scenarios if scenarios is None else scenarios
        # every run of a design: each (scenario, speed) that scenario runs at
        pairs = [((s, v), ws * wv) for s, ws in self.scenarios for v, wv in zip(speeds, self.weights)
                 if ctx.runs_at(s, v)]
        self.cells = [c for c, _ in pairs]
        self.cell_weights = [w for _, w in pairs]

    def run_cells(self, designs: list[dict], tags: list[dict], desc: str) -> list[dict]:
        """(scenario, speed) -> Eval of each design, every run of them asked for in one batch."""
        pts = [Point(d, v, t, s) for d, t in zip(designs, tags) for s, v in self.cells]
        evals = self.ctx.evaluate(pts, desc)
        n = len(self.cells)
        return [dict(zip(self.cells, evals[i * n:(i + 1) * n])) for i in range(len(designs))]

    def violations(self, cells: dict) -> list[float]:
        """Each constraint's worst value over the design's runs (every speed and scenario); a
        design constraint (buildable.py) from each run's design."""
        return [max(sum(((fn(s, e) if isinstance(fn, DesignConstraint) else fn(e.outputs, v))
                         for (s, v), e in cells.items()), []), default=0.0)
                for _, fn in self.constraints]

    def assess(self, designs: list[dict], tags: list[dict], desc: str) -> list[Assessment]:
        from .scenarios import aggregate

        out = []
        for d, cells in zip(designs, self.run_cells(designs, tags, desc)):
            evs = {}
            for (s, v), e in cells.items():   # the first scenario run at each speed
                evs.setdefault(v, e)
            if any(e.failed for e in cells.values()):
                out.append(Assessment(d, math.nan, [math.nan] * len(self.constraints), evs, self.sign, cells,
                                      {c: math.nan for c in cells}))
                continue
            per = {c: self.ctx.value(e) for c, e in cells.items()}
            f = aggregate([per[c] for c in self.cells], self.cell_weights, self.opts.method, self.opts.k, self.sign)
            out.append(Assessment(d, f, self.violations(cells), evs, self.sign, cells, per))
        return out


def _summary(assessor: Assessor, a: Assessment) -> dict:
    return {"objective": a.f, "feasible": a.cv == 0,
            "violations": {n: g for (n, _), g in zip(assessor.constraints, a.g)},
            **({"failed": a.failed} if a.failed else {}),
            **({"by_scenario": by_scenario(a.per)} if any(n for n, _ in assessor.scenarios) else {})}


def by_scenario(per: dict) -> dict:
    """{scenario: {"<kmh>": objective}} of a design's (scenario, speed) values."""
    out: dict = {}
    for (s, v), x in (per or {}).items():
        out.setdefault(s, {})[speed_label(v)] = x
    return out


def optimise_target(ctx: Context, speeds: list[float], opts: Options, label: str, scenarios=None) -> dict:
    ctx.require_bounds()
    assessor = Assessor(ctx, speeds, opts, scenarios)
    grid = Grid([(p.bounds[0], p.bounds[1], p.segments) for p in ctx.params])
    nominal = assessor.assess([{}], [{"phase": "nominal"}], f"{label} nominal")[0]
    info = None
    if opts.surrogate is not None:   # the best simulated design of a GP search, in the GA's place
        from .optimise_surrogate import search

        best, idx, history, info = search(assessor, grid, opts.surrogate, label)
    else:
        best, idx, history = ga(assessor, grid, opts.ga, label)
    out = {"speeds": speeds, "nominal": _summary(assessor, nominal),
           "ga": {"history": history, "best": {"values": best.values, "grid_index": idx, "objective": best.f}},
           "descent": None, "pattern_search": None, **({"surrogate": info} if info else {})}
    if opts.descent.enabled:
        best, idx, path = descent(assessor, grid, best, idx, opts.descent, label)
        # every iteration either moves or stops the descent: moves == max_iterations is a descent
        # stopped by its cap while still improving (the report flags it)
        out["descent"] = {"moves": len(path) - 1, "path": path, "max_iterations": opts.descent.max_iterations,
                          "capped": len(path) - 1 >= opts.descent.max_iterations}
    if opts.pattern_search.enabled:
        best, out["pattern_search"] = pattern(assessor, grid, best, opts.pattern_search, label)
        idx = None
    cal = ctx.calibration.path if ctx.calibration else None
    edge = at_bound(ctx, best.values)
    out["optimum"] = {"values": best.values, "grid_index": idx, "at_bound": edge,
                      "beyond_bound": beyond_bound(assessor, best, edge, label),
                      **_summary(assessor, best),
                      "outputs": {speed_label(v): e.outputs[ctx.pantograph] for v, e in best.evals.items()},
                      "calibrated": {speed_label(v): e.values[cal] for v, e in best.evals.items()} if cal else None}
    out["improvement_pct"] = 100 * (best.f - nominal.f) / abs(nominal.f) if nominal.f else None
    cons = opts.constraints
    if cons.static_characteristic is not None:
        out["static_characteristic"] = {"nominal": curve(ctx, cons, first_run_values(nominal)),
                                        "optimum": curve(ctx, cons, first_run_values(best))}
    return out


def first_run_values(a: Assessment) -> dict:
    """The values of a design's first run (its calibrated force included)."""
    return next(iter(a.evals.values())).values if a.evals else dict(a.values)



def targets(ctx: Context, opts: Options) -> dict[str, list[float]]:
    if opts.speeds == "each":
        return {speed_label(v): [v] for v in ctx.speeds}
    return {"all": list(ctx.speeds)}


def fmt_value(x: float, output: str | None = None) -> str:
    """A headline number with its output's unit ("27.95 N"), or 'failed' for the NaN of a failed run."""
    return outputs.value(output, x) if output else outputs.number(x)


def at_bound(ctx: Context, values: dict[str, float]) -> dict[str, str]:
    """path -> "lower" | "upper" for each parameter of ``values`` closer than half a grid cell to
    that bound (a grid point: exactly on it, as the next grid value is a whole cell away)."""
    out = {}
    for p in ctx.params:
        x = values.get(p.path)
        if x is None or p.bounds is None or not p.bounds[1] > p.bounds[0]:
            continue
        lo, hi = p.bounds
        half = 0.5 * (hi - lo) / max(p.segments, 1)
        if x - lo < half:
            out[p.path] = "lower"
        elif hi - x < half:
            out[p.path] = "upper"
    return out


def design_text(values: dict[str, float], bound: dict[str, str]) -> str:
    """'head.mass=5 kg [at lower bound], ...': short paths (the first part dropped), units, bounds."""
    return ", ".join(f"{k.split('.', 1)[-1]}={outputs.parameter_value(k, v)}"
                     + (f" [at {bound[k]} bound]" if k in bound else "") for k, v in values.items())


def headline(ctx: Context, name: str, t: dict) -> str:
    """The target's lines: first each parameter of the optimum on a bound and what moving that
    bound gives (buildable.bound_lines), then the result, then the optimum's constraint margins."""
    o = t["optimum"]
    vals = design_text(o["values"], o.get("at_bound") or {})
    imp = t["improvement_pct"]
    imp = f" ({imp:+.1f} %)" if imp is not None and math.isfinite(imp) else ""
    where = f"{name} km/h" if name != "all" else f"{ctx.options.speeds} over {', '.join(map(speed_label, t['speeds']))} km/h"
    if ctx.study.scenarios:
        where += f" ({ctx.options.method} over {len(ctx.study.scenarios)} scenarios)"
    lead = [f"{where}: {line}" for line in bound_lines(o["values"], o.get("at_bound") or {},
                                                        o.get("beyond_bound") or {}, ctx.output)]
    main = (f"{where}: {outputs.short(ctx.output)} {fmt_value(t['nominal']['objective'], ctx.output)} -> "
            f"{fmt_value(o['objective'], ctx.output)}{imp}"
            f"{'' if o['feasible'] else ' [INFEASIBLE]'} at {vals}")
    margins = [f"{where}: constraints at the optimum (g <= 0 holds): {margins_text(o['violations'])}"] \
        if o.get("violations") else []
    if t.get("surrogate"):
        from .optimise_surrogate import headline_lines

        warn, note = headline_lines(t["surrogate"], ctx.output)
        lead, margins = [f"{where}: {w}" for w in warn] + lead, margins + [f"{where}: {note}"]
    caps = [f"{where}: {what} stopped at its cap ({opt} = {n}) while still improving: raise it"
            for what, block, opt, key in (("descent", t.get("descent"), "options.descent.max_iterations", "max_iterations"),
                                          ("pattern search", t.get("pattern_search"),
                                           "options.pattern_search.max_evaluations", "max_evaluations"))
            if isinstance(block, dict) and block.get("capped") for n in [block.get(key)]]
    return "\n".join(lead + [main] + margins + caps)


def run(ctx: Context):
    opts = ctx.options
    names = [n for n, _ in constraint_set(ctx, opts.constraints)]
    result = {"mode": opts.speeds, "constraints": names, "constraint_units": {n: constraint_unit(n) for n in names},
              "aggregate": opts.method, "scenarios": scenario_list(ctx), "targets": {}}
    for name, speeds in targets(ctx, opts).items():
        result["targets"][name] = optimise_target(ctx, speeds, opts, name)
    return result, "\n".join(headline(ctx, n, t) for n, t in result["targets"].items())


def scenario_list(ctx: Context) -> list[dict]:
    """[{name, weight}] of the study's scenarios ([] without)."""
    return [{"name": s.name, "weight": s.weight} for s in ctx.study.scenarios]


def check(ctx: Context) -> None:
    """Everything a run would reject, found before running anything."""
    ctx.require_bounds()
    constraint_set(ctx, ctx.options.constraints)
    if ctx.options.surrogate is not None:
        from .optimise_surrogate import check as check_surrogate

        check_surrogate(ctx, ctx.options.surrogate)


def budget(ctx: Context) -> int:
    """Runs of the GA phase, or of the surrogate's design and infill (upper bound; descent and
    pattern search come on top)."""
    o = ctx.options
    per = o.surrogate.runs if o.surrogate is not None else o.ga.population * o.ga.generations
    return len(ctx.speeds) * len(ctx.scenarios) * (1 + per)
