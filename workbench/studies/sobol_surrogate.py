"""``sobol`` with ``options.surrogate``: Sobol' indices from a polynomial chaos fitted to a
space-filling design, a tenth of the runs of the Saltelli scheme (docs/SURROGATES.md).

Per speed: ``runs`` points of a scrambled Sobol' sequence over the parameter bounds (every
output of a point comes from its one run), a least-squares Legendre chaos per output with the
degree and q-norm of lowest leave-one-out error (``workbench/studies/surrogate.py``), and the
indices from its coefficients (S1, ST, and S2 with ``second_order``).  The intervals are a
bootstrap over the design points (``resamples`` refits of the chosen basis on points drawn
with replacement; half-width z(conf_level) x the bootstrap standard deviation, as SALib's): they
hold the sampling error of the coefficients, not the truncation of the chaos, which Q2 measures.
With ``initial`` < ``runs`` the design grows: ``initial`` points, then doubling (the sequence
continued, so every stage keeps the points before it) until the chaos of every output has
leave-one-out Q2 >= ``target_q2`` and no ST of the objective moved by more than ``tolerance``
since the last stage, or ``runs`` is spent; each speed stops on its own.

The result is a plain ``sobol`` result (same keys), each output's block adding ``Q2``, and
each speed adding ``surrogate``: {"method": "pce", "cv": "leave-one-out", "runs" (used),
"budget", "q2_min", "stages": [runs per stage], "outputs": {output: {"Q2", "degree",
"q_norm", "terms", "simulated": [...], "predicted": [leave-one-out predictions]}}}.
``convergence.n`` holds the design sizes (runs) instead of base samples.  An output whose Q2
is below ``q2_min`` is named at the head of the headline: 1 - Q2 is the share of its variance
the chaos misses on points it was not fitted to, so an index smaller than that is not resolved.
"""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from pydantic import ConfigDict, Field
from scipy.stats import norm

from .. import outputs
from ..config import ConfigError
from . import surrogate as sg
from .context import Context
from .points import Point
from .sampling import listify
from .steps import speed_label


class SurrogateOptions(sg.Budget):
    model_config = ConfigDict(extra="forbid")
    runs: int = Field(description="design points per speed (the budget), at least (k + 1)(k + 2) for k parameters")
    method: Literal["pce"] = Field("pce", description="pce: least-squares polynomial chaos (Legendre)")
    initial: Optional[int] = Field(None, ge=1, description="adaptive: first stage's runs; doubles up to runs")
    target_q2: float = Field(0.99, gt=0, lt=1, description="adaptive: stop once every output's LOO Q2 reaches it")
    tolerance: float = Field(0.01, gt=0, le=1, description="adaptive: ... and no ST moved more than this [-]")
    q2_min: float = Field(sg.Q2_MIN, gt=0, lt=1, description="below it the headline says the surrogate is inaccurate")


def check(ctx: Context) -> None:
    s, k = ctx.options.surrogate, len(ctx.params)
    low = sg.min_runs(k)
    for name in ("runs", "initial"):
        m = getattr(s, name)
        if m is not None and m < low:
            raise ConfigError(f"{ctx.source}: options.surrogate.{name}: {m} runs are too few for a chaos in {k} "
                              f"parameters: at least {low} (twice the {low // 2} terms of degree 2)")
    for m in ctx.options.convergence or []:
        if not low <= m <= s.runs:
            raise ConfigError(f"{ctx.source}: options.convergence: {m} must lie in [{low}, runs = {s.runs}]")


def design(ctx: Context) -> np.ndarray:
    lo, hi = np.array([p.bounds for p in ctx.params], float).T
    return lo + (hi - lo) * sg.design(len(ctx.params), ctx.options.surrogate.runs, ctx.options.seed)


def plan(ctx: Context) -> list[Point]:
    return _points(ctx, design(ctx), range(ctx.options.surrogate.runs), ctx.speeds)


def _points(ctx: Context, X: np.ndarray, rows, speeds) -> list[Point]:
    return [Point({p.path: float(X[i, j]) for j, p in enumerate(ctx.params)}, v, {"sample": i, "phase": "surrogate"})
            for v in speeds for i in rows]


def stages(s: SurrogateOptions) -> list[int]:
    if s.initial is None:
        return [s.runs]
    out = [s.initial]
    while out[-1] < s.runs:
        out.append(min(2 * out[-1], s.runs))
    return out


def _fit(ctx: Context, X: np.ndarray, ys: dict[str, np.ndarray]):
    """(u, chaos per output) from the runs whose outputs are all finite."""
    u = sg.scale(X, [p.bounds for p in ctx.params])
    with sg.single_thread():
        return u, {o: sg.fit_chaos(u, y) for o, y in ys.items()}


def _converged(ctx: Context, fits: dict, prev) -> bool:
    s = ctx.options.surrogate
    st = fits[ctx.output].sobol()["ST"]
    return (prev is not None and all(c.q2 >= s.target_q2 for c in fits.values())
            and float(np.abs(st - prev).max()) <= s.tolerance)


def run(ctx: Context):
    s, k = ctx.options.surrogate, len(ctx.params)
    X = design(ctx)
    ys = {v: {out: np.full(s.runs, np.nan) for out in ctx.outputs} for v in ctx.speeds}
    done = {v: 0 for v in ctx.speeds}
    state = {v: None for v in ctx.speeds}     # ST of the objective at the last stage
    active, history = list(ctx.speeds), {v: [] for v in ctx.speeds}
    for m in stages(s):
        rows = range(done[active[0]], m)
        pts = _points(ctx, X, rows, active)
        evals = ctx.evaluate(pts, f"surrogate design {m} runs")
        for p, ev in zip(pts, evals):
            for out in ctx.outputs:
                ys[p.speed][out][p.tags["sample"]] = ctx.value(ev, out)
        still = []
        for v in active:
            done[v] = m
            history[v].append(m)
            ok = _ok(ys[v], m)
            if len(ok) < sg.min_runs(k):   # too many failed runs yet: grow the design
                still += [v] if m < s.runs else []
                continue
            _, fits = _fit(ctx, X[ok], {out: y[ok] for out, y in ys[v].items()})
            if m < s.runs and not _converged(ctx, fits, state[v]):
                still.append(v)
            state[v] = fits[ctx.output].sobol()["ST"]
        active = still
        if not active:
            break
    speeds, lines, warn = {}, [], []
    for v in ctx.speeds:
        node, text, bad = _speed(ctx, X, ys[v], done[v], history[v])
        speeds[speed_label(v)] = node
        lines.append(f"{speed_label(v)} km/h, {text}")
        warn += [f"{speed_label(v)} km/h: {b}" for b in bad]
    return {"speeds": speeds}, "\n".join(warn + lines)


def _ok(ys: dict[str, np.ndarray], m: int) -> np.ndarray:
    good = np.ones(m, bool)
    for y in ys.values():
        good &= np.isfinite(y[:m])
    return np.flatnonzero(good)


def _speed(ctx: Context, X: np.ndarray, ys: dict, m: int, history: list[int]):
    o, s, k = ctx.options, ctx.options.surrogate, len(ctx.params)
    ok = _ok(ys, m)
    dropped = sorted(set(range(m)) - set(ok.tolist()))
    if len(ok) < sg.min_runs(k):
        return ({"failed": f"{len(ok)} of {m} runs succeeded; a chaos in {k} parameters needs {sg.min_runs(k)}",
                 "excluded_samples": dropped, "ranking": []},
                f"no indices: {len(ok)} of {m} runs succeeded", [])
    u, fits = _fit(ctx, X[ok], {out: y[ok] for out, y in ys.items()})
    z = norm.ppf(0.5 + o.conf_level / 2)
    node, info = {}, {}
    for j, (out, c) in enumerate(fits.items()):
        idx = c.sobol()
        with sg.single_thread():
            boot = sg.bootstrap_sobol(u, ys[out][ok], c, o.resamples, o.seed + j)
        block = {"S1": idx["S1"], "S1_conf": z * boot["S1"].std(0), "ST": idx["ST"], "ST_conf": z * boot["ST"].std(0)}
        if o.second_order:   # upper triangle, zeros elsewhere (as the plain study's)
            block.update(S2=idx["S2"], S2_conf=z * boot["S2"].std(0))
        node[out] = {**listify(block), "Q2": c.q2}
        info[out] = {"Q2": c.q2, "degree": c.degree, "q_norm": c.q, "terms": len(c.alpha),
                     "simulated": ys[out][ok].tolist(), "predicted": c.loo.tolist()}
    sizes = [n for n in (o.convergence or _sizes(len(ok), k)) if n <= len(ok)]
    with sg.single_thread():
        conv = [sg.fit_chaos(u[:n], ys[ctx.output][ok][:n]).sobol() for n in sizes]
    st = np.array([c["ST"] for c in conv])
    node["convergence"] = {"n": sizes, "S1": [c["S1"].tolist() for c in conv], "ST": st.tolist(),
                           "max_change_ST": float(np.abs(st[-1] - st[-2]).max()) if len(conv) > 1 else None}
    if dropped:
        node["excluded_samples"] = dropped
    ST = node[ctx.output]["ST"]
    order = sorted(range(k), key=lambda j: -ST[j])
    node["ranking"] = [ctx.params[j].path for j in order]
    node["surrogate"] = {"method": s.method, "cv": "leave-one-out", "runs": len(ok), "budget": s.runs,
                         "q2_min": s.q2_min, "stages": history, "outputs": info}
    n_o = node[ctx.output]
    q2 = ", ".join(f"{outputs.short(out)} {c.q2:.3f}" for out, c in fits.items())
    text = (f"Sobol' indices of {outputs.short(ctx.output)} (dimensionless) from a polynomial chaos on {len(ok)} runs "
            f"(leave-one-out Q² {q2}): " + ", ".join(
                f"{ctx.params[j].path} S1 {n_o['S1'][j]:.3f} ST {n_o['ST'][j]:.3f} ± {n_o['ST_conf'][j]:.3f}"
                for j in order))
    if len(conv) > 1:
        text += f"; max |change of ST| from {sizes[-2]} to {sizes[-1]} runs: {node['convergence']['max_change_ST']:.3f}"
    if dropped:
        text += f" ({len(dropped)} of {m} runs left out: failed)"
    bad = [f"SURROGATE INACCURATE for {outputs.short(out)}: leave-one-out Q² {c.q2:.3f} < q2_min {s.q2_min:g}, "
           f"{100 * (1 - c.q2):.0f} % of its variance unexplained: indices below {1 - c.q2:.2f} are not resolved; "
           "give more runs or run a plain Sobol' study" for out, c in fits.items() if c.q2 < s.q2_min]
    return node, text, bad


def _sizes(n: int, k: int) -> list[int]:
    """Default convergence sizes: n/4, n/2, n (design prefixes), each raised to the fewest runs a
    chaos can be fitted from (k = 8, n = 128: 90, 128)."""
    return sorted({min(n, max(m, sg.min_runs(k))) for m in (n // 4, n // 2, n)})
