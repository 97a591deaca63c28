"""What a pantograph one can build needs, for ``optimise``, ``recommend`` and ``pareto``: two
design constraints taken from the design's pantograph itself (no run needed) and the probe
beyond each bound an optimum sits on.

``options.constraints.static_characteristic`` (``StaticCharacteristic``): the static contact
force over a working-height range stays within a band.  At rest the lumped chain's static
force at the contact point's height h0 + dh is F(dh) = F0 - k_s dh (``solvers.step.pantograph.
static_force``: k_s = 1 / (c . K^-1 c), the springs in series, wherever the lift force acts),
with F0 = the design's ``pantograph.lift_force.static`` (the static force at the working height
of the nominal case, the model's reference state; with a calibration of that path, the
calibrated value of each run).  The line is straight, so its extremes are at the ends of the
working range: g = F_min - min F and g = max F - F_max [N] (``static_force_min``,
``static_force_max``).  ``band: [F_min, F_max]`` N, or ``tolerance_pct``: F0 (1 -+ t / 100).

``options.constraints.min_damping``: {``pantograph.<stage>.damping``: minimum N s/m}, one
constraint per stage, g = minimum - damping [N s/m] (``pantograph.<stage>.damping_min``).  A
minimum in N s/m rather than a damping ratio: it is what the damper is specified by, it does
not move with the other parameters, and a stage ratio c / (2 sqrt(k m)) is meaningless where a
stage's spring is (nearly) zero (seed 004's lower frame: k1 in [0, 200] N/m).

``beyond_bound``: for each parameter of an optimum on a bound, the optimum with that parameter
alone moved ``BEYOND`` (10 %) of its range past the bound, clipped to the schema's range (half
way to an open limit such as mass > 0; a test function's input domain): what the optimum would
gain if the bound moved (``objective_change``: objective there - at the optimum).
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from .. import outputs
from ..config import ConfigError

BEYOND = 0.10   # probe distance past a bound, as a fraction of the parameter's range


class StaticCharacteristic(BaseModel):
    model_config = ConfigDict(extra="forbid")

    working_range: tuple[float, float] = Field(description=(
        "[h_min, h_max] m: contact-point heights relative to the working height of the nominal case "
        "(the model's reference state, where the static force is pantograph.lift_force.static)"))
    band: Optional[tuple[float, float]] = Field(None, description="[F_min, F_max] N the static force stays in")
    tolerance_pct: Optional[float] = Field(
        None, gt=0, le=100, description="or: +- % around each design's static force at the working height")

    @field_validator("working_range")
    @classmethod
    def _range(cls, v):
        lo, hi = v
        if not (math.isfinite(lo) and math.isfinite(hi) and -5.0 <= lo < hi <= 5.0):
            raise ValueError(f"{list(v)}: need -5 <= h_min < h_max <= 5 m (heights relative to the working height)")
        return v

    @field_validator("band")
    @classmethod
    def _band(cls, v):
        if v is not None and not (math.isfinite(v[0]) and math.isfinite(v[1]) and 0 <= v[0] < v[1] <= 1000):
            raise ValueError(f"{list(v)}: need 0 <= F_min < F_max <= 1000 N")
        return v

    @model_validator(mode="after")
    def _one(self):
        if (self.band is None) == (self.tolerance_pct is None):
            raise ValueError("give band: [F_min, F_max] (N) or tolerance_pct (+- % of the static force), one of them")
        return self

    def limits(self, f0: float) -> tuple[float, float]:
        """[F_min, F_max] N of a design whose static force at the working height is ``f0``."""
        if self.band is not None:
            return float(self.band[0]), float(self.band[1])
        t = self.tolerance_pct / 100.0
        return f0 * (1.0 - t), f0 * (1.0 + t)


def check_min_damping(v: dict) -> dict:
    for path, x in v.items():
        if not (math.isfinite(x) and 0 <= x <= 1e5):
            raise ValueError(f"{path}: {x:g} N s/m outside [0, 1e5] N s/m (the damping's schema range)")
    return v


class DesignConstraint:
    """A constraint of the design's pantograph: ``fn(chain, eval) -> [g]`` for one run."""

    def __init__(self, chains: "Chains", fn):
        self.chains, self.fn = chains, fn

    def __call__(self, scenario, ev) -> list[float]:
        return self.fn(self.chains(scenario, ev.values), ev)


class Chains:
    """(stage names, solvers PantographParams, static force at the working height) of a design
    in a scenario, cached: many runs share a design."""

    def __init__(self, ctx):
        self.ctx, self.cache = ctx, {}

    def __call__(self, scenario, values: dict):
        key = (scenario, tuple(sorted(values.items())))
        if key not in self.cache:
            from solvers.params import PantographParams

            model = self.ctx.model_for(scenario)
            case = model.build({**model.base, **values}, model.study.speeds_kmh[0], solver_kind="fe")
            stages = case.pantograph.stages()
            p = PantographParams(masses=tuple(s.mass for _, s in stages),
                                 stiffness=tuple(s.stiffness for _, s in stages),
                                 damping=tuple(s.damping for _, s in stages),
                                 lift_force=case.pantograph.lift_force.static,
                                 head_modes=tuple((m.frequency, m.modal_mass, m.damping_ratio)
                                                  for m in case.pantograph.head.modes))
            self.cache[key] = ([n for n, _ in stages], p, float(case.pantograph.lift_force.static))
        return self.cache[key]


def design_constraints(ctx, cons) -> list[tuple[str, DesignConstraint]]:
    """[(name, DesignConstraint)] of ``static_characteristic`` and ``min_damping``."""
    sc, md = cons.static_characteristic, cons.min_damping
    if sc is None and not md:
        return []
    for name, given in (("static_characteristic", sc is not None), ("min_damping", bool(md))):
        if given and not ctx.model.is_simulation:
            raise ConfigError(f"{ctx.source}: options.constraints.{name}: needs a simulation model (a pantograph)")
    chains, out = Chains(ctx), []
    if sc is not None:
        from solvers.step.pantograph import static_force

        def ends(chain):
            _, p, f0 = chain
            f = static_force(p, f0, sc.working_range)
            return float(np.min(f)), float(np.max(f)), sc.limits(f0)

        out.append(("static_force_min", DesignConstraint(chains, lambda c, e: [ends(c)[2][0] - ends(c)[0]])))
        out.append(("static_force_max", DesignConstraint(chains, lambda c, e: [ends(c)[1] - ends(c)[2][1]])))
    for path, minimum in md.items():
        parts = path.split(".")
        for sname in [None, *ctx.scenario_models]:
            stages = chains(sname, {})[0]
            if len(parts) != 3 or parts[0] != "pantograph" or parts[2] != "damping" or parts[1] not in stages:
                where = f" in scenario {sname}" if sname else ""
                raise ConfigError(f"{ctx.source}: options.constraints.min_damping.{path}: not a stage damping of "
                                  f"this pantograph{where}; give pantograph.<stage>.damping, stages: {', '.join(stages)}")
        out.append((f"{path}_min", DesignConstraint(
            chains, lambda c, e, st=parts[1], m=float(minimum): [m - c[1].damping[c[0].index(st)]])))
    return out


def curve(ctx, cons, values: dict, scenario=None) -> dict | None:
    """The static characteristic of a design for the report: heights (m, relative to the working
    height: the range's ends and 0 when inside), force (N), band (N), stiffness k_s (N/m) and the
    force at the working height (N)."""
    sc = cons.static_characteristic
    if sc is None:
        return None
    from solvers.step.pantograph import static_force, static_stiffness

    _, p, f0 = Chains(ctx)(scenario, values)
    h = sorted({*map(float, sc.working_range), *([0.0] if sc.working_range[0] < 0 < sc.working_range[1] else [])})
    return {"heights": h, "force": [float(x) for x in static_force(p, f0, h)], "band": list(sc.limits(f0)),
            "stiffness": static_stiffness(p), "force_at_working_height": f0}


CONSTRAINT_UNITS = {"en50367_min": "N", "en50367_max": "N", "std_ratio": "N", "contact_loss": "%",
                    "static_force_min": "N", "static_force_max": "N"}


def constraint_unit(name: str) -> str:
    """The unit of a constraint's value g (names of optimise.constraint_set)."""
    if name in CONSTRAINT_UNITS:
        return CONSTRAINT_UNITS[name]
    if name.endswith(".damping_min"):
        return "N s/m"
    for bound in ("_max", "_min"):
        if name.endswith(bound):
            return outputs.unit(name[: -len(bound)])
    return ""


def margins_text(violations: dict) -> str:
    """'static_force_min -3.1 N, pantograph.head.damping_min -5 N s/m' (g <= 0 holds)."""
    return ", ".join(f"{n} {outputs.with_unit(g, constraint_unit(n), 3, sign=True)}" for n, g in violations.items())


# --------------------------------------------------------------------------- probes beyond a bound
def schema_range(ctx, path: str) -> tuple[float, float, bool, bool]:
    """(low, high, low open, high open) a parameter may take: the schema field's range (a test
    function's input domain)."""
    if not ctx.model.is_simulation:
        lo, hi = ctx.model.default_bounds(path)
        return float(lo), float(hi), False, False
    from ..config.load import field_info

    lo, hi, lo_open, hi_open = -math.inf, math.inf, False, False
    for m in getattr(field_info(path), "metadata", []):
        for attr, low, open_ in (("ge", True, False), ("gt", True, True), ("le", False, False), ("lt", False, True)):
            x = getattr(m, attr, None)
            if x is None:
                continue
            if low:
                lo, lo_open = float(x), open_
            else:
                hi, hi_open = float(x), open_
    return lo, hi, lo_open, hi_open


def probe_value(ctx, param, side: str) -> float | None:
    """The value ``BEYOND`` of the range past ``side`` of the parameter's bounds, inside the
    schema's range; None when the schema's range ends at the bound."""
    lo, hi = param.bounds
    edge, step = (lo, -1.0) if side == "lower" else (hi, 1.0)
    x = edge + step * BEYOND * (hi - lo)
    slo, shi, lo_open, hi_open = schema_range(ctx, param.path)
    if x < slo or (lo_open and x <= slo):
        x = 0.5 * (slo + edge) if lo_open else slo
    if x > shi or (hi_open and x >= shi):
        x = 0.5 * (shi + edge) if hi_open else shi
    return None if x == edge else float(x)


def beyond_bound(assessor, a, bound: dict, label: str) -> dict:
    """{path: {side, bound, value, objective, objective_change, objective_change_pct, feasible,
    violations}} of the design ``a`` (an Assessment) with each parameter in ``bound`` moved past
    its bound alone (value null, and a ``reason``, where the schema's range ends there)."""
    ctx = assessor.ctx
    params = {p.path: p for p in ctx.params}
    out, designs, paths = {}, [], []
    for path, side in bound.items():
        p = params[path]
        x = probe_value(ctx, p, side)
        edge = p.bounds[0] if side == "lower" else p.bounds[1]
        out[path] = {"side": side, "bound": edge, "value": x}
        if x is None:
            out[path]["reason"] = "the schema's range ends at this bound"
            continue
        designs.append({**a.values, path: x})
        paths.append(path)
    if not designs:
        return out
    res = assessor.assess(designs, [{"phase": "beyond_bound", "parameter": q, "individual": i} for i, q in enumerate(paths)],
                      f"{label} beyond the bounds")
    for path, r in zip(paths, res):
        change = r.f - a.f
        out[path].update({"objective": r.f, "objective_change": change,
                          "objective_change_pct": 100.0 * change / abs(a.f) if a.f else None,
                          "feasible": r.cv == 0, "violations": {n: g for (n, _), g in zip(assessor.constraints, r.g)},
                          **({"failed": r.failed} if r.failed else {})})
    return out


def bound_lines(values: dict, bound: dict, beyond: dict, output: str) -> list[str]:
    """The headline's leading lines: each parameter on a bound and what moving the bound gives."""
    lines = []
    for path, side in bound.items():
        b = beyond.get(path) or {}
        short = path.split(".", 1)[-1]
        head = f"AT {side.upper()} BOUND: {short}={outputs.parameter_value(path, values[path])}"
        if b.get("value") is None:
            lines.append(f"{head} (the schema's range ends there: no probe beyond)")
            continue
        where = f"{BEYOND:.0%} of the range beyond, {short}={outputs.parameter_value(path, b['value'])}"
        text = probe_text(output, b, "but infeasible (breaks a constraint)")
        lines.append(f"{head}; {where}: " + ("the run failed" if b.get("failed") else f"{outputs.short(output)} {text}"))
    return lines


def probe_text(output: str, probe: dict, infeasible: str = "infeasible") -> str:
    """A probe's objective change in words: '-0.3 N (-1.3 %)', 'failed', with ``infeasible`` after
    it when the probed design breaks a constraint."""
    if probe.get("failed"):
        return "failed"
    pct = probe.get("objective_change_pct")
    return (outputs.value(output, probe["objective_change"], 3, sign=True)
            + (f" ({pct:+.1f} %)" if pct is not None else "")
            + ("" if probe.get("feasible", True) else f" {infeasible}"))
