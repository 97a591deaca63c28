"""``oat``: one-at-a-time steps around the nominal design (seed 002: +-10 %).

Options: ``steps`` (relative, default [-0.1, 0.1]).  Every output of the objective's
pantograph is compared with nominal at each speed (runs.parquet has every pantograph).

result = {"steps": [...], "speeds": {"<kmh>": {
    "nominal": {output: value},
    "parameters": {path: {"<step>": {"value", "outputs", "change", "change_pct"}}},
        # with operation.realisations > 1 also "change_ci95" (paired) and "change_ci95_unpaired":
        # {output: half-width of the change's 95 % interval}; "outputs" and "change" are means
    "ranking": [{"path", "max_abs_change", "change_pct_at_max", "step_at_max"}]   # by |change of objective|
}}}

The headline gives each number with its unit (workbench/outputs.py): the nominal objective
("σ 27.95 N") and, for the three parameters that move it most, the change at that step in the
output's unit and in % of nominal.
"""
from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, field_validator

from .. import outputs, realisations
from .context import Context
from .points import Eval
from .steps import by_speed, speed_label, step_points


class Options(BaseModel):
    model_config = ConfigDict(extra="forbid")
    steps: list[float] = Field([-0.1, 0.1], min_length=1, description="relative steps, e.g. [-0.1, 0.1]")

    @field_validator("steps")
    @classmethod
    def _steps(cls, v):
        for s in v:
            if s == 0 or not -1 < s <= 10:
                raise ValueError(f"step {s}: need a nonzero relative step in (-1, 10]")
        return v


def plan(ctx: Context):
    return step_points(ctx, ctx.options.steps)


def _pct(new: float, old: float) -> float | None:
    return None if old == 0 else 100.0 * (new - old) / abs(old)


def nominal_text(ev: Eval, pan: int, obj: str) -> str:
    """"σ 27.95 N", or with several realisations "σ 27.95 ± 1.20 N (mean, 95 % interval, 10 realisations)"."""
    if ev.intervals is None or obj not in ev.intervals[pan]:
        return outputs.quantity(obj, ev.outputs[pan][obj])
    iv = ev.intervals[pan][obj]
    return (f"{outputs.quantity(obj, iv['mean'])} ± {outputs.value(obj, iv['ci95'], 2)} "
            f"(mean, 95 % interval, {iv['n']} realisations)")


def change_intervals(ev: Eval, nominal: Eval, pan: int) -> dict:
    """With several realisations: the 95 % half-width of each output's change, paired (the same
    realisations for variant and nominal: what the study reports) and, for comparison, unpaired."""
    if ev.samples is None or nominal.samples is None:
        return {}
    out: dict = {"change_ci95": {}, "change_ci95_unpaired": {}}
    for k in ev.outputs[pan]:
        a, b = ev.sample(pan, k), nominal.sample(pan, k)
        out["change_ci95"][k] = realisations.paired(a, b).ci95
        out["change_ci95_unpaired"][k] = realisations.unpaired(a, b).ci95
    return out


def run(ctx: Context):
    pts = plan(ctx)
    table = by_speed(ctx, pts, ctx.evaluate(pts, "oat"))
    pan, obj = ctx.pantograph, ctx.output
    speeds, lines = {}, []
    for v, node in table.items():
        if node["nominal"].failed:   # nothing to compare with: the failure is the finding
            speeds[speed_label(v)] = {"nominal": None, "failed": node["nominal"].error, "parameters": {},
                                      "ranking": []}
            lines.append(f"{speed_label(v)} km/h: the nominal run failed ({node['nominal'].error})")
            continue
        nom = node["nominal"].outputs[pan]
        params, ranking = {}, []
        for p in ctx.params:
            cells = {}
            for s, ev in node[p.path].items():
                if ev.failed:
                    cells[f"{s:g}"] = {"value": ev.values[p.path], "failed": ev.error}
                    continue
                out = ev.outputs[pan]
                cells[f"{s:g}"] = {"value": ev.values[p.path], "outputs": out,
                                   "change": {k: out[k] - nom[k] for k in out},
                                   "change_pct": {k: _pct(out[k], nom[k]) for k in out},
                                   **change_intervals(ev, node["nominal"], pan)}
            params[p.path] = cells
            valid = {k: c for k, c in cells.items() if "failed" not in c}
            if not valid:
                continue
            step, worst = max(valid.items(), key=lambda c: abs(c[1]["change"][obj]))
            ranking.append({"path": p.path, "max_abs_change": abs(worst["change"][obj]),
                            "change_pct_at_max": worst["change_pct"][obj], "step_at_max": float(step),
                            **({"change_ci95_at_max": worst["change_ci95"][obj]} if "change_ci95" in worst else {}),
                            "failed_steps": sorted(float(k) for k in cells if k not in valid)})
        ranking.sort(key=lambda r: -r["max_abs_change"])
        speeds[speed_label(v)] = {"nominal": nom, "parameters": params, "ranking": ranking}
        q = outputs.short(obj)

        def change(r):
            c = params[r["path"]][f"{r['step_at_max']:g}"]["change"][obj]
            pct = "" if r["change_pct_at_max"] is None else f" ({r['change_pct_at_max']:+.1f} %)"
            ci = "" if "change_ci95_at_max" not in r else f" ± {outputs.value(obj, r['change_ci95_at_max'], 2)}"
            return f"{r['path']} {100 * r['step_at_max']:+g} %: {outputs.value(obj, c, 3, sign=True)}{ci}{pct}"

        top = ", ".join(change(r) for r in ranking[:3])
        lines.append(f"{speed_label(v)} km/h: nominal {nominal_text(node['nominal'], pan, obj)}; "
                     f"largest changes of {q}: {top}")
    return {"steps": ctx.options.steps, "speeds": speeds}, "\n".join(lines)
