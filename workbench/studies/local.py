"""``local``: +-h one-at-a-time (default 1 %, seed 004 Fig. 4) sensitivities and elasticities.

For each output in ``outputs`` (default the objective) at each speed and parameter p with
nominal p0 and nominal output Y0, central differences over p0 (1 +- h):
sensitivity dY/dp = (Y+ - Y-) / (2 h p0), elasticity (p0/Y0) dY/dp, and the changes
delta_minus = Y- - Y0 and delta_plus = Y+ - Y0 (seed 004's Delta sigma).

result = {"step": h, "speeds": {"<kmh>": {"nominal": {output: Y0},
    "parameters": {path: {output: {"sensitivity", "elasticity", "delta_minus", "delta_plus"}}},
        # with operation.realisations > 1 also paired 95 % half-widths "sensitivity_ci95",
        # "delta_minus_ci95", "delta_plus_ci95"; the values are means over the realisations
    "ranking": [path, ...]}}}    # by |elasticity| of the objective, largest first

The headline gives the nominal objective with its unit ("σ 27.95 N") and the largest
elasticities, which are dimensionless.
"""
from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from .. import outputs, realisations
from .context import Context
from .points import Eval
from .oat import nominal_text
from .steps import by_speed, speed_label, step_points


class Options(BaseModel):
    model_config = ConfigDict(extra="forbid")
    step: float = Field(0.01, gt=0, le=0.5, description="relative step h [-]")


def plan(ctx: Context):
    h = ctx.options.step
    return step_points(ctx, [-h, h])


def _intervals(lo: Eval, hi: Eval, nominal: Eval, pan: int, o: str, dp: float) -> dict:
    """With several realisations: paired 95 % half-widths of the sensitivity and both changes."""
    if nominal.samples is None:
        return {}
    a, b, y = lo.sample(pan, o), hi.sample(pan, o), nominal.sample(pan, o)
    return {"sensitivity_ci95": realisations.paired(b, a).ci95 / dp,
            "delta_minus_ci95": realisations.paired(a, y).ci95, "delta_plus_ci95": realisations.paired(b, y).ci95}


def run(ctx: Context):
    h = ctx.options.step
    pts = plan(ctx)
    table = by_speed(ctx, pts, ctx.evaluate(pts, "local"))
    pan, obj = ctx.pantograph, ctx.output
    speeds, lines = {}, []
    for v, node in table.items():
        if node["nominal"].failed:
            speeds[speed_label(v)] = {"nominal": None, "failed": node["nominal"].error, "parameters": {},
                                      "ranking": []}
            lines.append(f"{speed_label(v)} km/h: the nominal run failed ({node['nominal'].error})")
            continue
        y0 = node["nominal"].outputs[pan]
        params, failed = {}, {}
        for p in ctx.params:
            lo_ev, hi_ev = node[p.path][-h], node[p.path][h]
            if lo_ev.failed or hi_ev.failed:   # no difference quotient without both sides
                failed[p.path] = (lo_ev.error or hi_ev.error)
                continue
            lo, hi = lo_ev.outputs[pan], hi_ev.outputs[pan]
            params[p.path] = {o: {"sensitivity": (hi[o] - lo[o]) / (2 * h * p.nominal),
                                  "elasticity": (hi[o] - lo[o]) / (2 * h * y0[o]) if y0[o] else None,
                                  "delta_minus": lo[o] - y0[o], "delta_plus": hi[o] - y0[o],
                                  **_intervals(lo_ev, hi_ev, node["nominal"], pan, o, 2 * h * p.nominal)}
                              for o in ctx.outputs}
        ranking = sorted(params, key=lambda k: -abs(params[k][obj]["elasticity"] or 0.0))
        speeds[speed_label(v)] = {"nominal": {o: y0[o] for o in ctx.outputs}, "parameters": params,
                                  "ranking": ranking, **({"failed": failed} if failed else {})}
        top = ", ".join(f"{k} {params[k][obj]['elasticity']:+.3g}" for k in ranking[:4]
                        if params[k][obj]["elasticity"] is not None)
        lines.append(f"{speed_label(v)} km/h: nominal {nominal_text(node['nominal'], pan, obj)}; elasticities of "
                     f"{outputs.short(obj)} (dimensionless): {top}"
                     + (f"; failed: {', '.join(failed)}" if failed else ""))
    return {"step": h, "speeds": speeds}, "\n".join(lines)
