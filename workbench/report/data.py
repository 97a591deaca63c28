"""Tables derived from runs.parquet and tolerant look-ups into summary.json's result block."""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from .load import Results, by_speed
from .style import OUTPUTS

RESERVED = {"run_key", "point", "speed_kmh", "pantograph", "from_store", "wall_s", "step", "generation",
            "individual", "phase", "parameter", "iteration", "objective", "feasible", "calibrated",
            "calibration_iteration", "sample"}


def output_columns(res: Results) -> list[str]:
    """Output columns of runs.parquet: the known statistics first, then any other numeric column
    that is neither a parameter nor bookkeeping (a test function's outputs)."""
    runs = res.runs
    if runs is None:
        return []
    params = set(res.parameter_paths)
    known = [c for c in OUTPUTS if c in runs.columns]
    other = [c for c in runs.columns if c not in OUTPUTS and c not in RESERVED and c not in params
             and "." not in c  # dotted names are model fields (e.g. a calibrated lift force), not outputs
             and pd.api.types.is_numeric_dtype(runs[c]) and not pd.api.types.is_bool_dtype(runs[c])]
    cols = known + other
    obj = res.objective["output"]
    if obj in cols:
        cols.remove(obj)
        cols.insert(0, obj)
    return cols


def runs_for(res: Results, pantograph: int | None = None) -> pd.DataFrame | None:
    """Rows of one pantograph (the objective's by default); speed 0 where the study has none."""
    runs = res.final_runs
    if runs is None:
        return None
    df = runs.copy()
    if "speed_kmh" not in df:
        df["speed_kmh"] = 0.0
    df["speed_kmh"] = pd.to_numeric(df["speed_kmh"], errors="coerce").fillna(0.0).astype(float)
    p = res.objective["pantograph"] if pantograph is None else pantograph
    if "pantograph" in df:
        sel = df[df["pantograph"] == p]
        if sel.empty and p != 0:
            sel = df[df["pantograph"] == df["pantograph"].max()]
        df = sel
    return df


def nominal_of(res: Results) -> dict[str, float]:
    return {p["path"]: float(p["nominal"]) for p in res.parameters if _isnum(p.get("nominal"))}


def _isnum(v) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def step_label(step: float) -> str:
    if step == 0:
        return "nominal"
    return f"{step * 100:+g} %".replace("-", "−")


def varied_parameter(row: pd.Series, params: list[str], nominal: dict[str, float]) -> str | None:
    """The parameter a one-at-a-time row moved: the one furthest (relatively) from nominal."""
    if "parameter" in row.index and isinstance(row["parameter"], str) and row["parameter"] in params:
        return row["parameter"]
    best, dev = None, 0.0
    for p in params:
        if p not in row.index or p not in nominal:
            continue
        v, n = float(row[p]), nominal[p]
        d = abs(v - n) / abs(n) if n != 0 else abs(v - n)
        if d > dev + 1e-12:
            best, dev = p, d
    return best if dev > 1e-12 else None


def oat_effects(res: Results, pantograph: int | None = None) -> tuple[pd.DataFrame, pd.DataFrame, list[str]]:
    """One-at-a-time table from runs.parquet.

    Returns (effects, nominal, notes): ``effects`` has speed_kmh, parameter, step, value and
    one column per output; ``nominal`` one row per speed (the step-0 run, else summary.json)."""
    notes: list[str] = []
    df = runs_for(res, pantograph)
    outs = output_columns(res)
    if df is None or df.empty:
        return pd.DataFrame(), pd.DataFrame(), ["runs.parquet has no rows for this pantograph"]
    if "step" not in df:
        return pd.DataFrame(), pd.DataFrame(), ["runs.parquet has no 'step' column: one-at-a-time steps unknown"]
    params, nominal = res.parameter_paths, nominal_of(res)
    df = df.copy()
    df["step"] = pd.to_numeric(df["step"], errors="coerce")
    nom_rows = []
    for v, g in df.groupby("speed_kmh"):
        base = g[np.isclose(g["step"], 0.0)]
        if not base.empty:
            rec = {"speed_kmh": v, **{o: float(base[o].mean()) for o in outs}}
        else:
            st = res.nominal_stats(v)
            p = res.objective["pantograph"] if pantograph is None else pantograph
            if st and p < len(st):
                rec = {"speed_kmh": v, **{o: float(st[p][o]) for o in outs if _isnum(st[p].get(o))}}
                notes.append(f"{v:g} km/h: no step-0 run; nominal taken from summary.json")
            else:
                notes.append(f"{v:g} km/h: no nominal run: changes cannot be computed")
                continue
        nom_rows.append(rec)
    nom = pd.DataFrame(nom_rows)
    eff_rows = []
    unknown = 0
    for _, row in df[~np.isclose(df["step"], 0.0)].iterrows():
        par = varied_parameter(row, params, nominal)
        if par is None:
            unknown += 1
            continue
        eff_rows.append({"speed_kmh": row["speed_kmh"], "parameter": par, "step": float(row["step"]),
                         "value": float(row[par]) if par in row.index else float("nan"),
                         **{o: float(row[o]) for o in outs if o in row.index}})
    if unknown:
        notes.append(f"{unknown} row(s) with a non-zero step move no studied parameter and were left out")
    eff = pd.DataFrame(eff_rows)
    if not eff.empty:
        eff = eff.groupby(["speed_kmh", "parameter", "step"], as_index=False).mean(numeric_only=True)
    return eff, nom, notes


def elasticities(eff: pd.DataFrame, nom: pd.DataFrame, outs: list[str], nominal: dict[str, float]) -> pd.DataFrame:
    """Per speed, parameter, output: Δ at the smallest negative and positive step, and the
    central elasticity (Δy/y0)/(Δx/x0) between them (one-sided where only one side exists)."""
    rows = []
    if eff.empty or nom.empty:
        return pd.DataFrame()
    for (v, par), g in eff.groupby(["speed_kmh", "parameter"]):
        n = nom[nom["speed_kmh"] == v]
        if n.empty:
            continue
        n = n.iloc[0]
        neg, pos = g[g["step"] < 0], g[g["step"] > 0]
        lo = neg.loc[neg["step"].idxmax()] if not neg.empty else None
        hi = pos.loc[pos["step"].idxmin()] if not pos.empty else None
        x0 = nominal.get(par, float("nan"))
        for o in outs:
            if o not in n.index or not _isnum(n[o]):
                continue
            y0 = float(n[o])
            dm = float(lo[o]) - y0 if lo is not None else float("nan")
            dp = float(hi[o]) - y0 if hi is not None else float("nan")
            a, b = lo, hi
            ya = float(a[o]) if a is not None else y0
            yb = float(b[o]) if b is not None else y0
            xa = float(a["value"]) if a is not None else x0
            xb = float(b["value"]) if b is not None else x0
            if _isnum(x0) and x0 != 0 and y0 != 0 and xb != xa:
                el = ((yb - ya) / y0) / ((xb - xa) / x0)
            else:
                el = float("nan")
            rows.append({"speed_kmh": v, "parameter": par, "output": o, "nominal": y0,
                         "delta_minus": dm, "delta_plus": dp,
                         "step_minus": float(lo["step"]) if lo is not None else float("nan"),
                         "step_plus": float(hi["step"]) if hi is not None else float("nan"),
                         "elasticity": el})
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------- result look-ups
def find_block(result: Any, speed: float | None, output: str | None, marker: str,
               multi_speed: bool, default_output: str | None) -> dict | None:
    """The dict holding ``marker`` for this speed and output inside a nested result block.

    Accepts nesting by speed then output, output then speed, either alone (when the study has
    one speed, or the output is the objective), under an 'indices'/'by_speed'/... key, and tidy
    record lists ([{speed_kmh, output, parameter, <marker>: value}, ...])."""

    def walk(n, used_speed, used_output, depth):
        if depth > 6:
            return None
        if isinstance(n, list) and n and all(isinstance(r, dict) for r in n):
            recs = [r for r in n if marker in r and "parameter" in r]
            if recs:
                if "speed_kmh" in recs[0] and speed is not None:
                    recs = [r for r in recs if _isnum(r.get("speed_kmh")) and math.isclose(float(r["speed_kmh"]), speed)]
                    used_speed = True
                if "output" in recs[0] and output is not None:
                    recs = [r for r in recs if r.get("output") == output]
                    used_output = True
                if recs and ok(used_speed, used_output):
                    keys = {k for r in recs for k in r if k not in ("parameter", "speed_kmh", "output")}
                    return {"names": [r["parameter"] for r in recs], **{k: [r.get(k) for r in recs] for k in keys}}
            return None
        if not isinstance(n, dict):
            return None
        if marker in n:
            return n if ok(used_speed, used_output) else None
        if not used_speed and speed is not None:
            sv = by_speed(n, speed)
            if sv is not None:
                r = walk(sv, True, used_output, depth + 1)
                if r is not None:
                    return r
        if not used_output and output is not None and output in n:
            r = walk(n[output], used_speed, True, depth + 1)
            if r is not None:
                return r
        for k in ("indices", "by_speed", "speeds", "per_speed", "outputs", "by_output", "results"):
            if k in n:
                r = walk(n[k], used_speed, used_output, depth + 1)
                if r is not None:
                    return r
        return None

    def ok(used_speed, used_output):
        return (used_speed or not multi_speed) and (used_output or output is None or output == default_output)

    return walk(result, False, False, 0)


def as_map(block: dict, key: str, names: list[str]) -> dict[str, float] | None:
    """``block[key]`` as parameter -> float, whether given as a mapping or a list aligned with
    ``block['names']`` (SALib's layout) or with the study's parameters."""
    if not isinstance(block, dict) or key not in block:
        return None
    val = block[key]
    if isinstance(val, dict):
        return {str(k): _f(v) for k, v in val.items()}
    if isinstance(val, (list, tuple)):
        ns = block.get("names") or block.get("parameters") or names
        if isinstance(ns, list) and len(ns) == len(val) and all(isinstance(x, str) for x in ns):
            return {n: _f(v) for n, v in zip(ns, val)}
    return None


def _f(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def values_map(obj: Any, names: list[str]) -> dict[str, float] | None:
    """A design as parameter -> value from a mapping or a list aligned with the parameters;
    looks inside 'values'/'parameters'/'x' keys."""
    if isinstance(obj, dict):
        for k in ("optimum", "values", "parameters", "x", "design"):
            if k in obj:
                m = values_map(obj[k], names)
                if m:
                    return m
        m = {k: _f(v) for k, v in obj.items() if k in names}
        return m or None
    if isinstance(obj, (list, tuple)) and len(obj) == len(names) and all(_isnum(v) for v in obj):
        return {n: float(v) for n, v in zip(names, obj)}
    return None


def first_key(d: Any, *keys):
    if not isinstance(d, dict):
        return None
    for k in keys:
        if k in d and d[k] is not None:
            return d[k]
    return None
