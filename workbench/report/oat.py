"""One-at-a-time studies (seed 002): tornado charts per speed for every statistic and, per
parameter, the statistics at each step next to the nominal ones."""
from __future__ import annotations

import math

import pandas as pd
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from .data import oat_effects, output_columns, step_label
from .html import Note, Plot, Raw, Section, Table, esc
from .load import Results, speed_label
from .style import TOP_LEGEND, FORCE_OUTPUTS, NOMINAL_COLOUR, OUTPUTS, SpeedColours, fmt, output_label

NEG = ["#2166ac", "#4393c3", "#92c5de", "#053061"]
POS = ["#b2182b", "#d6604d", "#f4a582", "#67001f"]


def step_colours(steps: list[float]) -> dict[float, str]:
    neg = sorted((s for s in steps if s < 0), reverse=True)
    pos = sorted(s for s in steps if s > 0)
    out = {0.0: NOMINAL_COLOUR}
    out.update({s: NEG[i % len(NEG)] for i, s in enumerate(neg)})
    out.update({s: POS[i % len(POS)] for i, s in enumerate(pos)})
    return out


def order_parameters(eff: pd.DataFrame, nom: pd.DataFrame, output: str) -> list[str]:
    """Parameters by decreasing largest |change of the output from nominal| over all speeds and
    steps (the tornado order)."""
    if eff.empty:
        return []
    if output not in eff or output not in nom:
        return sorted(eff["parameter"].unique())
    base = nom.set_index("speed_kmh")[output]
    d = (eff[output] - eff["speed_kmh"].map(base)).abs()
    return list(d.groupby(eff["parameter"]).max().sort_values(ascending=False, kind="stable").index)


def _title(o: str) -> str:
    """A panel title that fits half the figure: the long label, or the short one when that is long."""
    long = output_label(o)
    if len(long) <= 36 or o not in OUTPUTS:
        return long
    u = OUTPUTS[o][2]
    return f"{OUTPUTS[o][0]} ({u})" if u and u != "-" else OUTPUTS[o][0]


def _quantity(o: str, x) -> str:
    """'σ 13.44 N' (label, value, unit), 'y 6' for an output without a unit."""
    short, _, u = OUTPUTS.get(o, (o, o, ""))
    return f"{short} {fmt(x, 5)}" + (f" {u}" if u and u != "-" else "")


def change_ci(res: Results, speed: float, par: str, step: float, output: str) -> float | None:
    """The paired 95 % half-width of an OAT change (summary.json, several realisations), or None."""
    try:
        cell = res.summary["result"]["speeds"][speed_label(speed)]["parameters"][par][f"{step:g}"]
        return float(cell["change_ci95"][output])
    except (KeyError, TypeError, ValueError):
        return None


def tornado_figure(eff_v: pd.DataFrame, nom_v: pd.Series, outs: list[str], order: list[str],
                   speed: float, colour: str, what: str, ci=None) -> go.Figure:
    """``ci(parameter, step, output)``: the change's 95 % half-width (error bars), or None."""
    cols = 2 if len(outs) > 1 else 1
    rows = math.ceil(len(outs) / cols)
    fig = make_subplots(rows=rows, cols=cols, subplot_titles=[f"Δ {_title(o)}" for o in outs],
                        horizontal_spacing=0.22, vertical_spacing=min(0.12, 0.5 / max(rows, 1)))
    steps = sorted(eff_v["step"].unique())
    sc = step_colours(list(steps))
    for i, o in enumerate(outs):
        r, c = i // cols + 1, i % cols + 1
        for s in steps:
            g = eff_v[eff_v["step"] == s].set_index("parameter").reindex(order)
            d = g[o] - float(nom_v[o])
            half = [ci(par, s, o) for par in order] if ci is not None else []
            err = (dict(type="data", array=[h if h is not None else 0.0 for h in half], color="#333", thickness=1)
                   if any(h is not None for h in half) else None)
            fig.add_trace(go.Bar(y=order, x=d.values, orientation="h", name=step_label(s), legendgroup=str(s),
                                 showlegend=i == 0, marker_color=sc[s], error_x=err,
                                 customdata=g[o].values,
                                 hovertemplate="%{y}<br>Δ %{x:.4g}<br>value %{customdata:.5g}<extra>" + step_label(s) + "</extra>"),
                          row=r, col=c)
    per_row = max(160, 26 * len(order) * max(1, len(steps)) // 2 + 60)
    fig.update_layout(barmode="group", height=min(4000, 80 + rows * per_row),
                      title=dict(text=f"{what} at {speed_label(speed)}: change from nominal", font=dict(color=colour)),
                      legend=TOP_LEGEND,
                      margin=dict(l=10, r=20, t=90, b=80))
    fig.update_yaxes(automargin=True, autorange="reversed")
    # the zero line of every panel (one axis setting: add_vline per panel cost 25 ms each)
    fig.update_xaxes(zeroline=True, zerolinewidth=1, zerolinecolor="#333")
    return fig


def parameter_figure(eff: pd.DataFrame, nom: pd.DataFrame, par: str, outs: list[str],
                     colours: SpeedColours) -> go.Figure:
    """The change of every statistic from nominal when ``par`` moves alone: one panel per statistic
    (each on its own axis, in its unit: a change of σ by 1 N and of the maximum by 20 N both
    read), the speeds along x, one bar per step."""
    speeds = sorted(nom["speed_kmh"].unique())
    g_all = eff[eff["parameter"] == par]
    ncol = min(3, len(outs))
    nrow = math.ceil(len(outs) / ncol)
    fig = make_subplots(rows=nrow, cols=ncol, subplot_titles=[f"Δ {_title(o)}" for o in outs],
                        horizontal_spacing=0.09, vertical_spacing=0.5 / max(nrow, 1) if nrow > 1 else 0.0)
    steps = sorted(s for s in g_all["step"].unique() if s != 0.0)
    sc = step_colours(steps)
    xs = [speed_label(v) for v in speeds]
    base = nom.set_index("speed_kmh")
    for i, o in enumerate(outs):
        r, c = i // ncol + 1, i % ncol + 1
        for s in steps:
            g = g_all[g_all["step"] == s].set_index("speed_kmh").reindex(speeds)
            d = g[o] - base[o].reindex(speeds)
            pct = 100 * d / base[o].reindex(speeds).abs().where(base[o].reindex(speeds) != 0)
            fig.add_trace(go.Bar(x=xs, y=d.values, name=step_label(s), legendgroup=str(s), showlegend=i == 0,
                                 marker_color=sc[s], customdata=list(zip(g[o].values, pct.values, g["value"].values)),
                                 hovertemplate="%{x}: Δ %{y:.4g} (%{customdata[1]:+.1f} %)<br>value %{customdata[0]:.5g}"
                                               f"<br>{esc(par)} = " + "%{customdata[2]:.5g}<extra>" + step_label(s)
                                               + "</extra>"),
                          row=r, col=c)
    unit = {OUTPUTS[o][2] for o in outs if o in OUTPUTS}
    fig.update_layout(barmode="group", height=120 + 260 * nrow,
                      title=f"{par}: change of each statistic from nominal" + (" (N)" if unit == {"N"} else ""),
                      legend=TOP_LEGEND, margin=dict(t=80, b=70))
    fig.update_xaxes(type="category")
    fig.update_yaxes(zeroline=True, zerolinewidth=1, zerolinecolor="#333")
    return fig


def values_table(eff: pd.DataFrame, nom: pd.DataFrame, output: str, order: list[str]) -> Table:
    speeds = sorted(nom["speed_kmh"].unique())
    rows = [["nominal", "—"] + [fmt(nom[nom["speed_kmh"] == v].iloc[0][output], 5) for v in speeds]]
    for par in order:
        for s in sorted(eff[eff["parameter"] == par]["step"].unique()):
            cells = [Raw(f"<code>{esc(par)}</code>"), step_label(s)]
            for v in speeds:
                g = eff[(eff["parameter"] == par) & (eff["step"] == s) & (eff["speed_kmh"] == v)]
                if g.empty:
                    cells.append("—")
                    continue
                y, y0 = float(g.iloc[0][output]), float(nom[nom["speed_kmh"] == v].iloc[0][output])
                pct = f" ({100 * (y - y0) / y0:+.1f} %)" if y0 else ""
                cells.append(f"{fmt(y, 5)}{pct}")
            rows.append(cells)
    return Table(["parameter", "step"] + [speed_label(v) for v in speeds], rows,
                 caption=f"{output_label(output)} at each step (change from nominal)")


def section(res: Results, colours: SpeedColours) -> Section:
    s = Section("oat", "One-at-a-time sensitivity",
                intro="Each parameter moved alone by the study's steps at each speed; bars are the change of each "
                      "statistic from the nominal run (runs.parquet).")
    eff, nom, notes = oat_effects(res)
    for n in notes:
        s.add(Note(n, "warn"))
    if eff.empty or nom.empty:
        s.add(Note("No one-at-a-time runs to show.", "warn"))
        return s
    outs = [o for o in output_columns(res) if o in eff and o in nom]
    flat = [o for o in outs if o != res.objective["output"]
            and (eff[o] - eff["speed_kmh"].map(nom.set_index("speed_kmh")[o])).abs().max() == 0]
    if flat:
        s.add(Note("Unchanged by every step (not charted): " + ", ".join(
            f"{o} = {', '.join(fmt(x, 5) for x in sorted(set(nom[o])))}" for o in flat) + ".", "info"))
        outs = [o for o in outs if o not in flat]
    objective = res.objective["output"] if res.objective["output"] in outs else outs[0]
    order = order_parameters(eff, nom, objective)
    s.add(Note(f"Pantograph {res.objective['pantograph']} (0 = leading); in each speed's chart the parameters are "
               f"ordered by their largest |change| of {objective} at that speed, below by that over all speeds.",
               "info"))
    n_real = int((res.summary.get("realisations") or {}).get("count") or 1)
    if n_real > 1:
        s.add(Note(f"Every run is the mean of {n_real} realisations of the random inputs; the error bars are the "
                   "95 % intervals of each change, paired (variant and nominal on the same realisations).", "info"))
    for v in sorted(nom["speed_kmh"].unique()):
        ev = eff[eff["speed_kmh"] == v]
        if ev.empty:
            s.add(Note(f"{speed_label(v)}: no stepped runs.", "warn"))
            continue
        nv = nom[nom["speed_kmh"] == v].iloc[0]
        ci = (lambda par, st, o, v=v: change_ci(res, v, par, st, o)) if n_real > 1 else None
        # each speed's tornado in its own order: largest |Δ objective| at this speed first
        order_v = order_parameters(ev, nom[nom["speed_kmh"] == v], objective)
        s.add(Plot(tornado_figure(ev, nv, outs, order_v, v, colours(v), "One-at-a-time", ci),
                   f"Change of every statistic at {speed_label(v)}; nominal {_quantity(objective, nv[objective])}"
                   + (f" (mean of {n_real} realisations)" if n_real > 1 else "") + "."))
    force = [o for o in FORCE_OUTPUTS if o in outs]
    per_par = Section("oat-parameters", "Change of each statistic per parameter (the data of seed 002, Figs. 8–17)")
    for par in order:
        per_par.add(Plot(parameter_figure(eff, nom, par, force or outs, colours)))
    s.add(per_par)
    s.add(values_table(eff, nom, objective, order))
    return s
