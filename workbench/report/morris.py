"""Morris elementary effects: μ*/σ plane per speed and the μ* ranking (summary.json result)."""
from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from .data import as_map, find_block, output_columns
from .html import Note, Plot, Raw, Section, Table, esc
from .load import Results, speed_label
from .style import OUTPUTS, SpeedColours, fmt, output_label


def candidate_outputs(res: Results) -> list[str]:
    outs = [res.objective["output"]]
    listed = res.summary.get("outputs") or res.result.get("outputs")
    if isinstance(listed, list):
        outs += [o for o in listed if isinstance(o, str)]
    outs += output_columns(res) + list(OUTPUTS)
    return list(dict.fromkeys(outs))


def blocks_for(res: Results, marker: str) -> dict[str, dict[float, dict]]:
    """output -> speed -> index block (the dict holding ``marker``)."""
    speeds = res.speeds or [None]
    multi = len(speeds) > 1
    out: dict[str, dict[float, dict]] = {}
    for o in candidate_outputs(res):
        per = {}
        for v in speeds:
            b = find_block(res.result, v, o, marker, multi, res.objective["output"])
            if b is not None:
                per[v] = b
        if per:
            out[o] = per
    return out


def _clean(m):
    return {k: (v if v is not None and math.isfinite(v) else float("nan")) for k, v in (m or {}).items()}


def plane_figure(output: str, per: dict, names: list[str], colours: SpeedColours) -> go.Figure:
    speeds = sorted(per, key=lambda v: (v is None, v))
    fig = make_subplots(rows=1, cols=len(speeds), subplot_titles=[speed_label(v) if v is not None else "" for v in speeds],
                        horizontal_spacing=0.08)
    for j, v in enumerate(speeds):
        b = per[v]
        mu_star, sigma = _clean(as_map(b, "mu_star", names)), _clean(as_map(b, "sigma", names))
        conf = _clean(as_map(b, "mu_star_conf", names))
        ps = [p for p in mu_star if p in sigma]
        col = colours(v) if v is not None else "#0072B2"
        x = np.array([mu_star[p] for p in ps])
        y = np.array([sigma[p] for p in ps])
        fig.add_trace(go.Scatter(x=x, y=y, mode="markers+text", text=ps, textposition="top center",
                                 textfont=dict(size=10), marker=dict(color=col, size=10),
                                 error_x=dict(type="data", array=[conf.get(p, 0.0) for p in ps], visible=bool(conf),
                                              color=col, thickness=1),
                                 name=speed_label(v) if v is not None else output, showlegend=False,
                                 hovertemplate="%{text}<br>μ* %{x:.4g}<br>σ %{y:.4g}<extra></extra>"),
                      row=1, col=j + 1)
        top = float(np.nanmax(np.concatenate([x, y]))) if len(ps) else 1.0
        top = top if math.isfinite(top) and top > 0 else 1.0
        fig.add_trace(go.Scatter(x=[0, 1.1 * top], y=[0, 1.1 * top], mode="lines", showlegend=False,
                                 line=dict(color="#999", dash="dash", width=1), hoverinfo="skip"), row=1, col=j + 1)
        fig.update_xaxes(title_text=f"μ* ({OUTPUTS.get(output, ('', '', ''))[2] or '-'})", rangemode="tozero", row=1, col=j + 1)
        fig.update_yaxes(rangemode="tozero", row=1, col=j + 1)
    fig.update_yaxes(title_text="σ of the elementary effects", row=1, col=1)
    for a in fig.layout.annotations:
        for v in speeds:
            if v is not None and a.text == speed_label(v):
                a.font = dict(color=colours(v), size=14)
    fig.update_layout(height=460, title=f"Morris μ*–σ plane for {output_label(output, unit=False)} (dashed: σ = μ*)",
                      margin=dict(t=80))
    return fig


def ranked(per: dict, key: str, names: list[str]) -> tuple[list, list[str]]:
    """(speeds in order, parameters by their index ``key`` summed over the speeds, largest first)."""
    speeds = sorted(per, key=lambda v: (v is None, v))
    tot = {}
    for v in speeds:
        for p, val in _clean(as_map(per[v], key, names)).items():
            if math.isfinite(val):
                tot[p] = tot.get(p, 0.0) + val
    return speeds, sorted(tot, key=lambda p: -tot[p])


def ranking_figure(output: str, per: dict, names: list[str], colours: SpeedColours) -> go.Figure:
    speeds, order = ranked(per, "mu_star", names)
    fig = go.Figure()
    for v in speeds:
        ms, cf = _clean(as_map(per[v], "mu_star", names)), _clean(as_map(per[v], "mu_star_conf", names))
        fig.add_trace(go.Bar(y=order, x=[ms.get(p) for p in order], orientation="h",
                             name=speed_label(v) if v is not None else output,
                             marker_color=colours(v) if v is not None else "#0072B2",
                             error_x=dict(type="data", array=[cf.get(p, 0.0) for p in order], visible=bool(cf))))
    fig.update_layout(barmode="group", height=max(300, 90 + 24 * len(order) * len(speeds)),
                      title=f"Morris μ* ranking for {output_label(output, unit=False)} (bars: 95 % confidence)",
                      xaxis_title=f"μ* ({OUTPUTS.get(output, ('', '', ''))[2] or '-'})",
                      yaxis=dict(autorange="reversed", automargin=True), legend=dict(orientation="h", y=-0.15))
    return fig


def index_table(output: str, per: dict, names: list[str], keys: list[tuple[str, str]]) -> Table:
    speeds = sorted(per, key=lambda v: (v is None, v))
    maps = {v: {k: _clean(as_map(per[v], k, names)) for k, _ in keys} for v in speeds}
    params = list(dict.fromkeys(p for v in speeds for p in maps[v][keys[0][0]]))
    rows = []
    for p in params:
        cells = [Raw(f"<code>{esc(p)}</code>")]
        for v in speeds:
            cells += [fmt(maps[v][k].get(p), 3) for k, _ in keys]
        rows.append(cells)
    headers = ["parameter"]
    for v in speeds:
        lab = speed_label(v) if v is not None else ""
        headers += [f"{lab} {h}".strip() for _, h in keys]
    return Table(headers, rows, caption=f"Indices for {output}")


def section(res: Results, colours: SpeedColours) -> Section:
    s = Section("morris", "Morris screening",
                intro="Elementary effects over the parameter bounds: μ* (mean absolute effect) measures influence, "
                      "σ non-linearity or interaction (summary.json result).")
    blocks = blocks_for(res, "mu_star")
    if not blocks:
        s.add(Note("summary.json result holds no Morris indices (mu_star, sigma per parameter, per speed and output).",
                   "warn"))
        return s
    names = res.parameter_paths
    for o, per in blocks.items():
        missing = [v for v in res.speeds if v not in per]
        if missing:
            s.add(Note(f"{o}: no indices for " + ", ".join(speed_label(v) for v in missing), "warn"))
        s.add(Plot(plane_figure(o, per, names, colours)))
        s.add(Plot(ranking_figure(o, per, names, colours)))
        s.add(index_table(o, per, names, [("mu_star", "μ*"), ("mu_star_conf", "μ* conf"), ("mu", "μ"), ("sigma", "σ")]))
    return s
