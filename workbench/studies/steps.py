"""One-at-a-time relative steps around the nominal design, shared by ``oat`` and ``local``."""
from __future__ import annotations

from ..config import ConfigError
from .context import Context
from .points import Eval, Point


def step_points(ctx: Context, steps: list[float]) -> list[Point]:
    """At each speed: the nominal point, then each parameter at nominal * (1 + step)."""
    ctx.require_nominal()
    for p in ctx.params:
        if p.nominal == 0:
            raise ConfigError(f"{ctx.source}: parameters.{p.index}: nominal of '{p.path}' is 0, "
                              "so relative steps do not move it; give parameters.nominal")
    pts = []
    for v in ctx.speeds:
        pts.append(Point({}, v, {"parameter": None, "step": 0.0}))
        for p in ctx.params:
            for s in steps:
                pts.append(Point({p.path: p.nominal * (1 + s)}, v, {"parameter": p.path, "step": s}))
    return pts


def by_speed(ctx: Context, pts: list[Point], evals: list[Eval]) -> dict:
    """{speed: {"nominal": Eval, path: {step: Eval}}} in plan order."""
    out: dict = {}
    for pt, ev in zip(pts, evals):
        node = out.setdefault(pt.speed, {})
        if pt.tags["parameter"] is None:
            node["nominal"] = ev
        else:
            node.setdefault(pt.tags["parameter"], {})[pt.tags["step"]] = ev
    return out


def speed_label(v: float) -> str:
    return f"{v:g}"
