"""Shared by ``morris`` and ``sobol``: the SALib problem, sample -> points at every speed,
and outputs back as one array per (speed, output)."""
from __future__ import annotations

import numpy as np

from .context import Context
from .points import Point


def problem(ctx: Context) -> dict:
    ctx.require_bounds()
    return {"num_vars": len(ctx.params), "names": [p.path for p in ctx.params],
            "bounds": [list(p.bounds) for p in ctx.params]}


def sample_points(ctx: Context, X: np.ndarray) -> list[Point]:
    return [Point({p.path: float(x[j]) for j, p in enumerate(ctx.params)}, v, {"sample": i})
            for v in ctx.speeds for i, x in enumerate(X)]


def outputs_by_speed(ctx: Context, X: np.ndarray, desc: str) -> dict[float, dict[str, np.ndarray]]:
    evals = ctx.evaluate(sample_points(ctx, X), desc)
    n = len(X)
    return {v: {o: np.array([ctx.value(e, o) for e in evals[s * n:(s + 1) * n]]) for o in ctx.outputs}
            for s, v in enumerate(ctx.speeds)}


def listify(d: dict) -> dict:
    return {k: np.asarray(v).tolist() for k, v in d.items()}


def complete_blocks(ys: dict[str, np.ndarray], block: int) -> np.ndarray:
    """Indices of the blocks of ``block`` consecutive rows (a Morris trajectory, a Saltelli base
    sample) whose runs all succeeded: the estimators are sums over such blocks, so a block with a
    failed run is left out whole and the indices rest on the others (the left-out ones are named in
    the result and failed_runs.json)."""
    bad = np.zeros(len(next(iter(ys.values()))), bool)
    for y in ys.values():
        bad |= ~np.isfinite(y)
    return np.flatnonzero(~bad.reshape(-1, block).any(axis=1))


def block_rows(blocks: np.ndarray, block: int) -> np.ndarray:
    return (blocks[:, None] * block + np.arange(block)[None, :]).ravel()
