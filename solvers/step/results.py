"""What every solver returns: the ``Result`` of a run, built from the integrated histories
(filtered force, uplift, EN 50317/50318 window statistics per pantograph), and the length
of time a run simulates."""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from . import excitation, signals
from ..params import RunParams


@dataclass
class Result:
    t: np.ndarray                 # s, [n]
    x: np.ndarray                 # m, contact-point position per pantograph [P, n]
    force: np.ndarray             # N, raw contact force [P, n]
    force_filtered: np.ndarray    # N, low-passed [P, n]
    height: np.ndarray            # m, the wire's height (FE/modal position, without dz) at the contact point [P, n]
    uplift: np.ndarray            # m, that height above its static position [P, n]
    stages: np.ndarray            # m, pantograph mass displacements [P, S, n]
    support_x: np.ndarray         # m, interior supports
    support_uplift: np.ndarray    # m, CW uplift at each interior support [n_sup, n]
    window: tuple[float, float]
    stats: list[dict]
    wall_s: float
    simulated_s: float
    info: dict = field(default_factory=dict)
    # wall time [s] of this call by phase, where a solver measures it (FE: assembly, statics,
    # factorisation, time_loop, post_processing, other); a profile, kept out of run records
    phase_s: dict = field(default_factory=dict)


def end_time(line, run: RunParams) -> float:
    """Simulated time [s] of a run on ``line`` (anything with ``length`` and ``span_length``:
    catenary parameters, a modal ``Structure``): the last pantograph to the end of the line,
    or one span past the analysis window where ``run.stop_after_window``."""
    lag = (run.n_pantographs - 1) * run.spacing
    if run.stop_after_window:
        # statistics are causal; one more span keeps the zero-phase filter's end effects out
        return min(run.window[1] + line.span_length + lag, line.length + lag) / run.speed
    return (line.length + lag) / run.speed


def result(force, height, stages, sup, x_start, run: RunParams, cw_x, cw_w0, support_x, span: float,
           t_start: float, info: dict) -> Result:
    """Filter, window statistics per pantograph and the Result of an integration (any solver)."""
    dt = run.time_step
    t = np.arange(force.shape[1]) * dt
    x = x_start[:, None] + run.speed * t[None, :]
    filtered = np.vstack([signals.lowpass(f, dt, run.filter_cutoff_hz, run.filter_order) for f in force])
    static_h = np.vstack([np.interp(xi, cw_x, cw_w0) for xi in x])
    uplift = np.where(np.isfinite(height), height - static_h, 0.0)
    # the contact point follows the wire's surface: its position plus the irregularity dz(x)
    # that enters the contact gap (docs/PHYSICS.md, "Real lines"); RVPCP is its range
    point = height if run.irregularity is None else height + excitation.irregularity_at(run.irregularity, x)
    stats = [window_statistics(i, x, filtered, force, point, support_x, sup, run.window, span)
             for i in range(force.shape[0])]
    return Result(t=t, x=x, force=force, force_filtered=filtered, height=height, uplift=uplift,
                  stages=stages, support_x=support_x, support_uplift=sup, window=run.window,
                  stats=stats, wall_s=time.perf_counter() - t_start, simulated_s=float(t[-1]), info=info)


def window_statistics(i, x, filtered, raw, point, support_x, support_uplift, window, span) -> dict:
    """Statistics of pantograph i over the analysis window (``point``: the contact point's
    height, wire position + irregularity), with the largest uplift of the supports inside it
    while the pantograph is within a span of them."""
    a, b = window
    sel = (x[i] >= a) & (x[i] <= b)
    if not np.any(sel):
        raise ValueError(f"pantograph {i} never crosses the analysis window {window}")
    st = signals.contact_statistics(filtered[i, sel], raw[i, sel], point[i, sel])
    up = 0.0
    for s, xs in enumerate(support_x):
        if a - 1e-9 <= xs <= b + 1e-9:
            near = np.abs(x[i] - xs) <= span
            if np.any(near):
                up = max(up, float(np.max(support_uplift[s, near])))
    st["uplift_max_mm"] = 1e3 * up
    return st
