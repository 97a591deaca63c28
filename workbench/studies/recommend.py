"""``recommend``: one robust setting for all speeds from the per-speed optima
(generalising seed 004 section 5.2).

1. Optimise each speed on its own (as ``optimise`` with ``speeds: each``; its runs come
   from the store when an optimise study with the same settings ran before).
2. Candidates for each parameter: its optimal value at each speed, plus the nominal
   value (``include_nominal``).
3. Sensitivity around each optimum: at each speed s, the optimum of s with only that
   parameter moved to each candidate; cost(s, c) = relative worsening of the objective [%]
   (infinite when that breaks a constraint).
4. Each parameter takes the candidate with the lowest ``aggregate`` (``worst`` = max over
   speeds, or ``mean``) cost; the nominal value is kept when its cost is within
   ``prefer_nominal_within_pct`` of the best (do not change a design for nothing).  A candidate
   that breaks a constraint somewhere has an infinite cost; where every candidate does, the one
   with the least violation (summed over speeds and scenarios) wins, then the lowest cost
   (``sensitivity.<path>.violation`` and ``score_unconstrained`` are then given).
5. The combined setting is run at every speed and compared with nominal and the optimum.

Each optimum in ``optima`` has ``optimum.at_bound`` (``workbench/studies/optimise.py``): the
parameters on a bound (closer than half a grid cell); the headline names them per speed and
marks a recommended value on a bound ("head.mass=5 kg [at lower bound]").

Options: those of ``optimise`` (ga, descent, pattern_search, constraints) plus
``aggregate`` (``worst``, ``mean``, ``mean_plus_k_std`` with ``k``), ``include_nominal``,
``prefer_nominal_within_pct``, ``optima``.

Scenarios (the study's ``scenarios:``, ``workbench/studies/scenarios.py``): every cost is
taken per (speed, scenario): cost(s, c, sc) = relative worsening against the optimum of s in
scenario sc, and a candidate's score is its ``aggregate`` over speeds x scenarios (weights of
the scenarios).  ``optima: scenarios`` (default) searches each speed's optimum on the
aggregate over the scenarios at that speed (robust per-speed optima); ``optima: model``
searches them on the study's model alone (the nominal study's runs, from the store) and
keeps the robustness for the choice between candidates.  ``speeds.<kmh>`` then holds the
aggregates over the scenarios at that speed, and ``scenario_table`` how the nominal design,
each speed's optimum and the recommended setting do in each scenario at each speed:
  "scenario_table": {"scenarios": [{name, weight}], "aggregate", "settings": {"nominal" |
     "recommended" | "optimum <kmh>": {"values": {path: value}, "objective": {scenario:
     {"<kmh>": value}}, "aggregate": value (over all speeds x scenarios), "feasible"}}}
and each ``sensitivity.<path>`` adds ``cost_pct_by_scenario: {scenario: {"<kmh>": [...]}}``.

result = {"optima": {"<kmh>": optimise target result},
  "sensitivity": {path: {"candidates": [...], "cost_pct": {"<kmh>": [...]}, "score": [...],
                         "chosen": value}},
  "recommended": {path: value},
  "recommended_at_bound": {path: "lower" | "upper"},   # as optimise's optimum.at_bound
  "recommended_beyond_bound": {path: {side, bound, value, speeds: {"<kmh>": {objective, objective_change,
                               objective_change_pct, feasible, violations}}}},   # leads the headline
  "constraint_units": {name: unit},
  "static_characteristic": {"nominal" | "recommended": curve},   # with options.constraints.static_characteristic
  "speeds": {"<kmh>": {"nominal", "optimum", "recommended", "cost", "cost_pct",
                       "change_vs_nominal_pct", "feasible", "violations"}}}
"""
from __future__ import annotations

import math
from typing import Literal

from pydantic import Field

from .. import outputs
from .buildable import BEYOND, beyond_bound, constraint_unit, curve, margins_text, probe_text
from .context import Context
from .optimise import Options as OptimiseOptions
from .optimise import (Assessor, at_bound, by_scenario, check, design_text, fmt_value,  # noqa: F401 (check: kind hook)
                       first_run_values, optimise_target, scenario_list)
from .scenarios import aggregate
from .steps import speed_label


class Options(OptimiseOptions):
    speeds: Literal["each"] = "each"
    aggregate: Literal["worst", "mean", "mean_plus_k_std"] = "worst"
    include_nominal: bool = True
    prefer_nominal_within_pct: float = Field(0.5, ge=0, le=100)
    optima: Literal["scenarios", "model"] = Field(
        "scenarios", description="per-speed optima on the aggregate over the scenarios, or on the study's model alone")


def budget(ctx: Context) -> int:
    """Runs of the GA phases, or of the surrogate searches (upper bound; descent, sensitivity and
    checks come on top)."""
    o = ctx.options
    n = len(ctx.scenarios) if o.optima == "scenarios" else 1
    per = o.surrogate.runs if o.surrogate is not None else o.ga.population * o.ga.generations
    return len(ctx.speeds) * n * (1 + per)


def _pct(new: float, ref: float) -> float:
    return 100.0 * (new - ref) / abs(ref) if ref else 0.0


def _score(costs: list[float], weights: list[float], opts) -> float:
    if any(math.isinf(c) or math.isnan(c) for c in costs):
        return math.inf
    return aggregate(costs, weights, opts.aggregate, opts.k)


def run(ctx: Context):
    opts = ctx.options
    robust = bool(ctx.study.scenarios)
    opt_scen = None if opts.optima == "scenarios" else [(None, 1.0)]
    optima = {v: optimise_target(ctx, [v], opts, speed_label(v), opt_scen) for v in ctx.speeds}
    best = {v: {p.path: optima[v]["optimum"]["values"][p.path] for p in ctx.params} for v in ctx.speeds}
    assessors = {v: Assessor(ctx, [v], opts) for v in ctx.speeds}
    scen = ctx.scenarios
    cells = [(s, v) for s, _ in scen for v in ctx.speeds if ctx.runs_at(s, v)]
    weights = [w for s, w in scen for v in ctx.speeds if ctx.runs_at(s, v)]
    at = {v: [(s, w) for s, w in scen if ctx.runs_at(s, v)] for v in ctx.speeds}   # scenarios run at v
    if robust:   # each speed's optimum in every scenario: the reference of the costs
        every = Assessor(ctx, list(ctx.speeds), opts)
        opt_runs = every.assess([best[v] for v in ctx.speeds], [{"phase": "optimum"}] * len(ctx.speeds),
                                "optima in every scenario")
        ref = {(s, v): opt_runs[i].per[(s, v)] for i, v in enumerate(ctx.speeds) for s, _ in at[v]}
        f_opt = {v: aggregate([ref[(s, v)] for s, _ in at[v]], [w for _, w in at[v]], assessors[v].opts.method,
                              opts.k, assessors[v].sign) for v in ctx.speeds}
    else:
        ref = {(None, v): optima[v]["optimum"]["objective"] for v in ctx.speeds}
        f_opt = {v: ref[(None, v)] for v in ctx.speeds}

    cands = {}
    for p in ctx.params:
        c = {round(best[v][p.path], 12) for v in ctx.speeds}
        if opts.include_nominal and p.nominal is not None and p.bounds[0] <= p.nominal <= p.bounds[1]:
            c.add(round(p.nominal, 12))
        cands[p.path] = sorted(c)
    sens, chosen = {}, {}
    for p in ctx.params:
        n = len(cands[p.path])
        cost, raw = {}, {}   # (scenario, speed) -> [cost of each candidate]: inf when infeasible / always
        viol = [0.0] * n     # each candidate's constraint violation summed over speeds (and scenarios)
        for v in ctx.speeds:
            designs = [{**best[v], p.path: c} for c in cands[p.path]]
            tags = [{"phase": "sensitivity", "parameter": p.path, "individual": i} for i in range(len(designs))]
            res = assessors[v].assess(designs, tags, f"{speed_label(v)} sensitivity {p.path}")
            for s, _ in at[v]:
                raw[(s, v)] = [a.sign * _pct(a.per[(s, v)], ref[(s, v)]) for a in res]
                cost[(s, v)] = [x if a.cv == 0 else math.inf for x, a in zip(raw[(s, v)], res)]
            viol = [x + a.cv for x, a in zip(viol, res)]
        score = [_score([cost[c][i] for c in cells], weights, opts) for i in range(n)]
        # feasible first, then less violation, then the lower score (the optimisers' rule): where
        # every candidate breaks a constraint somewhere, the least violating one wins
        order = [_score([raw[c][i] for c in cells], weights, opts) for i in range(n)]
        rank = [(viol[i] > 0, viol[i], order[i]) for i in range(n)]
        i_best = min(range(n), key=rank.__getitem__)
        pick = cands[p.path][i_best]
        if opts.include_nominal and p.nominal is not None and round(p.nominal, 12) in cands[p.path]:
            i_nom = cands[p.path].index(round(p.nominal, 12))
            if viol[i_nom] <= viol[i_best] and order[i_nom] <= order[i_best] + opts.prefer_nominal_within_pct:
                pick = cands[p.path][i_nom]
        chosen[p.path] = pick
        per_speed = {speed_label(v): [_score([cost[(s, v)][i] for s, _ in at[v]], [w for _, w in at[v]], opts)
                                      for i in range(n)] for v in ctx.speeds}
        sens[p.path] = {"candidates": cands[p.path], "cost_pct": per_speed, "score": score, "chosen": pick}
        if any(x > 0 for x in viol):
            sens[p.path]["violation"] = viol
            sens[p.path]["score_unconstrained"] = order
        if robust:
            sens[p.path]["cost_pct_by_scenario"] = {s: {speed_label(v): cost[(s, v)] for v in ctx.speeds
                                                        if (s, v) in cost} for s, _ in scen}

    speeds, lines, recs = {}, [], {}
    for v in ctx.speeds:
        nom, rec = recs[v] = assessors[v].assess([{}, dict(chosen)], [{"phase": "nominal"}, {"phase": "recommended"}],
                                   f"{speed_label(v)} recommended")
        speeds[speed_label(v)] = {
            "nominal": nom.f, "optimum": f_opt[v], "recommended": rec.f, "cost": rec.f - f_opt[v],
            "cost_pct": _pct(rec.f, f_opt[v]), "change_vs_nominal_pct": _pct(rec.f, nom.f),
            "feasible": rec.cv == 0, "violations": {n: g for (n, _), g in zip(assessors[v].constraints, rec.g)}}
        s = speeds[speed_label(v)]
        if rec.failed:
            s["failed"] = rec.failed
        o = ctx.output
        costs = (f" [FAILED: {rec.failed}]" if rec.failed else
                 f" (costs {outputs.value(o, s['cost'], 3, sign=True)} = {s['cost_pct']:+.1f} % vs optimum, "
                 f"{s['change_vs_nominal_pct']:+.1f} % vs nominal){'' if s['feasible'] else ' [INFEASIBLE]'}")
        edge = optima[v]["optimum"].get("at_bound") or {}
        edge = ("; this speed's optimum is at a bound: "
                + ", ".join(f"{k.split('.', 1)[-1]} ({b})" for k, b in edge.items())) if edge else ""
        agg = f" ({assessors[v].opts.method} over {len(at[v])} scenarios)" if robust else ""
        lines.append(f"{speed_label(v)} km/h{agg}: {outputs.short(o)} nominal {fmt_value(nom.f, o)}, "
                     f"optimum {fmt_value(f_opt[v], o)}, recommended {fmt_value(rec.f, o)}{costs}{edge}")
    rec_bound = at_bound(ctx, chosen)
    beyond = {v: beyond_bound(assessors[v], recs[v][1], rec_bound, f"{speed_label(v)} recommended") for v in ctx.speeds}
    rec_beyond = {path: {**{k: x for k, x in beyond[ctx.speeds[0]][path].items() if k in ("side", "bound", "value", "reason")},
                         "speeds": {speed_label(v): {k: x for k, x in beyond[v][path].items()
                                                     if k not in ("side", "bound", "value", "reason")}
                                    for v in ctx.speeds}} for path in rec_bound}
    cons = {n: max(speeds[speed_label(v)]["violations"][n] for v in ctx.speeds)
            for n in (speeds[speed_label(ctx.speeds[0])]["violations"] if ctx.speeds else {})}
    lines[:0] = (recommended_bound_lines(ctx, chosen, rec_bound, rec_beyond)
                 + ["recommended: " + design_text(chosen, rec_bound)]
                 + ([f"constraints at the recommended setting, worst over speeds (g <= 0 holds): {margins_text(cons)}"]
                    if cons else []))
    names = [n for n, _ in assessors[ctx.speeds[0]].constraints]
    result = {"optima": {speed_label(v): optima[v] for v in ctx.speeds}, "sensitivity": sens,
              "recommended": chosen, "recommended_at_bound": rec_bound, "recommended_beyond_bound": rec_beyond,
              "speeds": speeds, "constraint_units": {n: constraint_unit(n) for n in names}}
    if opts.constraints.static_characteristic is not None:
        result["static_characteristic"] = {
            "nominal": curve(ctx, opts.constraints, first_run_values(recs[ctx.speeds[0]][0])),
            "recommended": curve(ctx, opts.constraints, first_run_values(recs[ctx.speeds[0]][1]))}
    if robust:
        result["scenario_table"] = _table(ctx, opts, best, chosen)
        lines += _table_lines(ctx, result["scenario_table"])
    if opts.surrogate is not None:   # each per-speed optimum's GP search: its error
        from .optimise_surrogate import headline_lines

        for v in ctx.speeds:
            warn, note = headline_lines(optima[v]["surrogate"], ctx.output)
            lines[:0] = [f"{speed_label(v)} km/h optimum: {w}" for w in warn]
            lines.append(f"{speed_label(v)} km/h optimum: {note}")
    return result, "\n".join(lines)


def recommended_bound_lines(ctx: Context, chosen: dict, bound: dict, beyond: dict) -> list[str]:
    """The headline's first lines: each recommended value on a bound and the objective change at
    each speed with that value moved past the bound alone (``recommended_beyond_bound``)."""
    o, lines = ctx.output, []
    for path, side in bound.items():
        b, short = beyond[path], path.split(".", 1)[-1]
        head = f"AT {side.upper()} BOUND: recommended {short}={outputs.parameter_value(path, chosen[path])}"
        if b.get("value") is None:
            lines.append(f"{head} (the schema's range ends there: no probe beyond)")
            continue
        per = [f"{k} km/h {probe_text(o, x)}" for k, x in b["speeds"].items()]
        lines.append(f"{head}; {BEYOND:.0%} of the range beyond, {short}={outputs.parameter_value(path, b['value'])}: "
                     f"{outputs.short(o)} " + ", ".join(per))
    return lines


def _table(ctx: Context, opts, best: dict, chosen: dict) -> dict:
    """How the nominal design, each speed's optimum and the recommended setting do in each
    scenario at each speed (runs mostly from the store: the study asked for them before)."""
    every = Assessor(ctx, list(ctx.speeds), opts)
    names = ["nominal", "recommended"] + [f"optimum {speed_label(v)}" for v in ctx.speeds]
    designs = [{}, dict(chosen)] + [best[v] for v in ctx.speeds]
    res = every.assess(designs, [{"phase": "scenario_table", "individual": i} for i in range(len(designs))],
                       "scenario table")
    nominal = {p.path: p.nominal for p in ctx.params}
    settings = {n: {"values": d or nominal, "objective": by_scenario(a.per),
                    "aggregate": aggregate([a.per[c] for c in every.cells], every.cell_weights, opts.aggregate,
                                           opts.k, every.sign),
                    "feasible": a.cv == 0} for n, d, a in zip(names, designs, res)}
    return {"scenarios": scenario_list(ctx), "aggregate": opts.aggregate, "settings": settings}


def _table_lines(ctx: Context, table: dict) -> list[str]:
    o, out = ctx.output, []
    nom, rec = table["settings"]["nominal"]["objective"], table["settings"]["recommended"]["objective"]
    for sc in table["scenarios"]:
        n = sc["name"]
        out.append(f"scenario {n}: {outputs.short(o)} nominal -> recommended "
                   + ", ".join(f"{k} km/h {fmt_value(nom[n][k], o)} -> {fmt_value(rec[n][k], o)}"
                               for k in nom.get(n, {})))
    return out
