"""Sections every report has: model, provenance, nominal statistics with EN 50367 verdicts,
and the nominal contact-force histories."""
from __future__ import annotations

import json

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from .html import Note, Plot, Raw, Section, Table, details, esc, kv
from ..standards import FAIL, NA, PASS, en50367_checks, overall
from .load import History, Results, by_speed, speed_label
from .style import OUTPUTS, SpeedColours, fmt, output_label, parameter_unit

STAT_COLUMNS = list(OUTPUTS)   # the simulation outputs, in the catalogue's order (workbench/outputs.py)
MAX_POINTS = 20000  # per trace; longer histories are thinned by a constant stride (said in the caption)


def pantograph_name(i: int, count: int) -> str:
    if count <= 1:
        return "pantograph"
    if count == 2:
        return ["leading", "trailing"][i] if i < 2 else f"#{i}"
    return "leading" if i == 0 else f"#{i}"


def get(d, *path, default=None):
    for p in path:
        if not isinstance(d, dict) or p not in d:
            return default
        d = d[p]
    return d


# --------------------------------------------------------------------------- model
def _component_text(c: dict) -> str:
    """One real-line input component (catenary.irregularity, pantograph.base_motion) in words."""
    k = c.get("kind")
    ph = f", phase {fmt(c.get('phase'))} rad" if c.get("phase") else ""
    if k == "harmonic" and "wavelength" in c:
        return f"harmonic {fmt(1e3 * c['amplitude'])} mm, wavelength {fmt(c['wavelength'])} m{ph}"
    if k == "harmonic":
        return f"harmonic {fmt(1e3 * c['amplitude'])} mm at {fmt(c.get('frequency'))} Hz{ph}"
    if k == "random" and "wavelength_min" in c:
        return (f"random, rms {fmt(1e3 * c['rms'])} mm, wavelengths {fmt(c['wavelength_min'])}–"
                f"{fmt(c['wavelength_max'])} m (PSD ∝ n⁻²), seed {c.get('seed') or 0}")
    if k == "random":
        return (f"random, rms {fmt(1e3 * c['rms'])} mm, {fmt(c.get('frequency_min'))}–{fmt(c.get('frequency_max'))} Hz "
                f"(flat PSD), seed {c.get('seed') or 0}")
    if k == "local":
        return f"local {fmt(1e3 * c['amplitude'])} mm over {fmt(c['length'])} m at {fmt(c['position'])} m"
    if k in ("profile", "history"):
        return f"{k} {c.get('file')} (sha256 {str(c.get('digest'))[:12]})"
    return str(c)


def _inputs_text(items) -> str:
    return "; ".join(_component_text(c) for c in items) if items else "none"


def _contact_text(con: dict) -> str:
    """The contact law with its constants in words (docs/PHYSICS.md, "Contact")."""
    k = con.get("stiffness")
    if con.get("law") == "hunt_crossley":
        return (f"Hunt–Crossley F = K δⁿ (1 + 3(1 − e²)/4 · δ'/δ'⁻), no tension: K {fmt(k)} N/mⁿ, n {fmt(con.get('exponent'))}, "
                f"e {fmt(con.get('restitution'))}, impact-velocity floor {fmt(con.get('min_impact_velocity'))} m/s")
    return (f"penalty F = k_c δ for a gap closure δ > 0 (no tension), k_c {fmt(k)} N/m; σ depends on k_c "
            "(docs/PHYSICS.md, \"Contact\": EN 50318:2002 at 250 km/h, +1.1 % at half and −2.7 % at double "
            "the 50 000 N/m; with a 3 mm / 12 m irregularity +1.4 % / −2.8 %)")


def _stages_table(panto: dict) -> Table | None:
    rows = []
    for name in ("head", "upper_frame", "lower_frame"):
        st = panto.get(name)
        if isinstance(st, dict):
            rows.append([f"pantograph.{name}", fmt(st.get("mass")), fmt(st.get("stiffness")), fmt(st.get("damping"))])
    if not rows:
        return None
    return Table(["stage (mass, element below it)", "mass (kg)", "stiffness (N/m)", "damping (N·s/m)"], rows,
                 caption="Pantograph lumped masses")


def _wave_table(f: dict | None) -> Table | None:
    """The catenary's wave figures at each study speed (summary.json ``catenary_figures``, from
    workbench/plausibility.py; docs/PHYSICS.md); None for results without them."""
    if not isinstance(f, dict) or not f.get("by_speed"):
        return None
    rows = [[speed_label(r["speed_kmh"]), fmt(r["speed_ratio"]), fmt(r["doppler_factor"]),
             "unbounded (v ≥ c)" if r["amplification_coefficient"] is None else fmt(r["amplification_coefficient"])]
            for r in f["by_speed"]]
    return Table(["speed", "v/c (–)", "Doppler factor α (–)", "amplification coefficient γ = r/α (–)"], rows,
                 caption="Wave figures of the catenary: contact-wire wave speed "
                         f"c = {fmt(f['wave_speed_kmh'])} km/h, reflection coefficient "
                         f"r = {fmt(f['reflection_coefficient'])} (–); EN 50119 keeps v ≤ 0.7 c")


def model_section(res: Results) -> Section:
    s = Section("model", "Model", intro="The nominal case every run of this study starts from (resolved.json).")
    case = res.nominal_case()
    fn = (res.resolved or {}).get("model") if isinstance(res.resolved, dict) else None
    if case is None and isinstance(fn, str) and fn.startswith("function:"):
        s.add(Note(f"Model: the analytic test function '{fn.split(':', 1)[1]}' (no catenary or pantograph).", "info"))
    elif case is None:
        s.add(Note("resolved.json has no nominal case (catenary + pantograph): model summary not available.", "warn"))
    else:
        cat, pan = case.get("catenary", {}), case.get("pantograph", {})
        lift = "uplift" if "uplift" in pan else "lift_force"   # its name in results written before 2026-12-21
        op, an, sol, con = (case.get(k, {}) or {} for k in ("operation", "analysis", "solver", "contact"))
        spans = cat.get("spans", {}) or {}
        cw, mw, sw = cat.get("contact_wire", {}) or {}, cat.get("messenger_wire", {}) or {}, cat.get("stitch_wire")
        drop = cat.get("droppers", {}) or {}
        pairs = [
            ("catenary", cat.get("name", "—")),
            ("spans", f"{fmt(spans.get('count'))} × {fmt(spans.get('length'))} m, encumbrance {fmt(cat.get('encumbrance'))} m"),
            ("contact wire", f"{fmt(cw.get('tension'))} N, {fmt(cw.get('linear_mass'))} kg/m, EI {fmt(cw.get('bending_stiffness'))} N·m², pre-sag {fmt(cw.get('presag', 0))} m"),
            ("messenger wire", f"{fmt(mw.get('tension'))} N, {fmt(mw.get('linear_mass'))} kg/m, EI {fmt(mw.get('bending_stiffness'))} N·m²"),
            ("stitch wire", "none" if not sw else f"{fmt(sw.get('length'))} m at {fmt(sw.get('tension'))} N, {fmt(sw.get('linear_mass'))} kg/m"),
            ("droppers", f"{len(drop.get('positions') or [])} per span, stiffness "
                         + (f"{fmt(drop.get('stiffness'))} N/m" if drop.get("stiffness") is not None else f"EA {fmt(drop.get('axial_rigidity'))} N / length")),
            ("steady arm", f"{fmt(get(cat, 'steady_arm', 'mass'))} kg, spring {fmt(get(cat, 'steady_arm', 'stiffness'))} N/m, "
                           + ("holds the contact wire at its design height" if get(cat, "steady_arm", "holds_design_height", default=True)
                              else "contact wire hangs free under gravity")
                           + ("" if get(cat, "steady_arm", "permitted_uplift") is None else
                              f", room for uplift {fmt(1e3 * get(cat, 'steady_arm', 'permitted_uplift'))} mm")),
            ("messenger support", "rigid" if get(cat, "messenger_support", "stiffness") is None
             else f"{fmt(get(cat, 'messenger_support', 'stiffness'))} N/m"),
            ("wire damping", f"Rayleigh α {fmt(get(cat, 'damping', 'alpha'))} 1/s, β {fmt(get(cat, 'damping', 'beta'))} s"),
            ("contact-wire irregularity", _inputs_text(cat.get("irregularity")) if cat.get("irregularity")
             else "none (the design geometry)"),
            ("pantograph", pan.get("name", "—")),
            ("head modes", "none (a rigid head)" if not get(pan, "head", "modes") else "; ".join(
                f"{fmt(m.get('frequency'))} Hz, {fmt(m.get('modal_mass'))} kg, ζ {fmt(m.get('damping_ratio'))}"
                + (f", participation {fmt(m['participation'])}" if m.get("participation") is not None else "")
                for m in get(pan, "head", "modes"))),
            ("car-body motion", _inputs_text(pan.get("base_motion")) if pan.get("base_motion")
             else "none (the car body at rest)"),
            ("lift force", f"{fmt(get(pan, lift, 'static'))} N static on {get(pan, lift, 'applied_to', default='—')}"
                           + (lambda a: "" if not a or not any(a.get(k) for k in "abc") else
                              f" + aero {fmt(a.get('a'))}·v² + {fmt(a.get('b'))}·v + {fmt(a.get('c'))} N (v in km/h)")(get(pan, lift, "aero"))),
            ("contact", _contact_text(con)),
            ("pantographs", f"{fmt(op.get('pantograph_count', 1))}" + (f", {fmt(op.get('spacing'))} m apart" if (op.get("pantograph_count") or 1) > 1 else "")),
            ("speeds", ", ".join(speed_label(v) for v in res.speeds) or "—"),
            ("solver", f"{sol.get('kind', '—')}, time step {fmt(sol.get('time_step'))} s, element length {fmt(sol.get('element_length'))} m"
                       + (f", {fmt(sol.get('modes'))} modes" if sol.get("modes") else "")
                       + (f", modes up to {fmt(sol.get('cutoff_hz'))} Hz" if sol.get("cutoff_hz") else "")),
            ("analysis", ("spans " + "–".join(str(x) for x in an.get("spans")) if an.get("spans") else "middle two spans (default)")
                         + f", {fmt(an.get('filter_order'))}th-order Butterworth at {fmt(an.get('filter_cutoff_hz'))} Hz, zero phase"),
        ]
        s.add(kv(pairs))
        t = _stages_table(pan)
        if t:
            s.add(t)
        t = _wave_table(res.summary.get("catenary_figures"))
        if t:
            s.add(t)

    obj = res.objective
    s.add(kv([("study kind", res.kind),
              ("objective", f"{obj['output']} of pantograph {obj['pantograph']} ({output_label(obj['output'])})")]))
    params = res.parameters
    if params:
        rows = []
        for p in params:
            b = p.get("bounds") or [None, None]
            rows.append([Raw(f"<code>{esc(p['path'])}</code>"), parameter_unit(p["path"]) or "—", fmt(p.get("nominal")),
                         fmt(b[0] if len(b) > 0 else None), fmt(b[1] if len(b) > 1 else None)])
        s.add(Table(["parameter", "unit", "nominal", "lower bound", "upper bound"], rows, caption="Studied parameters"))
    else:
        s.add(Note("summary.json lists no studied parameters.", "warn"))
    if res.resolved is not None:
        s.add(details("resolved.json (every field)", json.dumps(res.resolved, indent=2, sort_keys=True)))
    if res.study_yaml is not None:
        s.add(details("study.yaml (as given)", res.study_yaml))
    return s


# --------------------------------------------------------------------------- provenance
def provenance_section(res: Results) -> Section:
    s = Section("provenance", "Provenance")
    prov = res.summary.get("provenance") or {}
    if not isinstance(prov, dict) or not prov:
        s.add(Note("summary.json has no provenance block.", "warn"))
        prov = {}
    pairs = []
    for key, label in [("workbench_version", "workbench version"), ("solver_version", "solver version"),
                       ("config_hash", "config hash"), ("python", "Python"), ("created", "created")]:
        if key in prov:
            pairs.append((label, prov[key]))
    if "runs" in prov:
        pairs.append(("runs", fmt(prov["runs"])))
    if "store_hits" in prov:
        hits = prov["store_hits"]
        share = f" ({100 * float(hits) / float(prov['runs']):.0f} % of runs)" if prov.get("runs") else ""
        pairs.append(("store hits", f"{fmt(hits)}{share}"))
    dmg = prov.get("damaged_records")
    if isinstance(dmg, dict) and dmg.get("count"):   # docs/STUDIES.md, "Records that check themselves"
        kinds = ", ".join(f"{k} {n}" for k, n in sorted((dmg.get("by_kind") or {}).items()))
        pairs.append(("damaged store records recomputed", f"{dmg['count']} ({kinds})"))
    if "wall_s" in prov:
        pairs.append(("wall time", f"{float(prov['wall_s']):.1f} s"))
    for k, v in prov.items():
        if k not in {"workbench_version", "solver_version", "config_hash", "python", "created", "runs",
                     "store_hits", "wall_s", "packages"} and not isinstance(v, (dict, list)):
            pairs.append((k.replace("_", " "), v))
    if pairs:
        s.add(kv(pairs))
    pk = prov.get("packages")
    if isinstance(pk, dict) and pk:
        s.add(Table(["package", "version"], [[k, str(v)] for k, v in sorted(pk.items())], caption="Packages"))
    runs = res.runs
    if runs is not None:
        n_rows = len(runs)
        keys = runs["run_key"].nunique() if "run_key" in runs else None
        store = int(runs.drop_duplicates("run_key")["from_store"].sum()) if {"run_key", "from_store"} <= set(runs) else None
        wall = float(runs.drop_duplicates("run_key")["wall_s"].sum()) if {"run_key", "wall_s"} <= set(runs) else None
        s.add(kv([("runs.parquet", f"{n_rows} rows (run × pantograph)"),
                  ("distinct runs", fmt(keys)),
                  ("of which from the store", fmt(store)),
                  ("summed solve time of the runs", "—" if wall is None else f"{wall:.1f} s")]))
    for p in res.problems:
        s.add(Note(p, "warn"))
    return s


# --------------------------------------------------------------------------- statistics
def _verdict_cell(v) -> tuple:
    cls = {PASS: "pass", FAIL: "fail", NA: "na"}[v.verdict]
    text = v.verdict if v.verdict != NA else "n/a"
    sub = v.limit if v.verdict != NA else v.why
    return (Raw(f'{esc(text)}<br><span class="lim">{esc(sub)}</span>' if sub else esc(text)), cls)


SINGLE = pantograph_name(0, 1)   # the label of the only pantograph of a run


def single_pantograph(lead_headers: list[str], leads: list[list]) -> tuple[list[str], list[list]]:
    """Leave out the 'pantograph' column when every row is a run's only pantograph (its cells would
    all read 'pantograph')."""
    if "pantograph" not in lead_headers:
        return lead_headers, leads
    j = lead_headers.index("pantograph")
    if any(lead[j] != SINGLE for lead in leads):
        return lead_headers, leads
    return lead_headers[:j] + lead_headers[j + 1:], [lead[:j] + lead[j + 1:] for lead in leads]


def stats_tables(rows: list[tuple[list, dict, float]], lead_headers: list[str], caption: str = "") -> list[Table]:
    """rows: (leading cells, statistics dict, speed).  Two tables that each fit the page: the
    EN 50367 verdicts first (what a reader looks for), then the statistics."""
    lead_headers, leads = single_pantograph(lead_headers, [list(lead) for lead, _, _ in rows])
    rows = [(lead, st, v) for lead, (_, st, v) in zip(leads, rows)]
    present = [c for c in STAT_COLUMNS if any(c in st for _, st, _ in rows)]
    headers = lead_headers + [f"{OUTPUTS[c][0]} ({OUTPUTS[c][2]})" if OUTPUTS[c][2] != "-" else OUTPUTS[c][0]
                              for c in present]
    verdict_rows, stat_rows = [], []
    for lead, st, v in rows:
        vs = en50367_checks(st, v)
        ov = overall(vs)
        verdict_rows.append(list(lead) + [_verdict_cell(x) for x in vs] + [(ov, {PASS: "pass", FAIL: "fail", NA: "na"}[ov])])
        stat_rows.append(list(lead) + [fmt(st.get(c), 5) for c in present])
    cap = f"{caption}: " if caption else ""
    return [Table(lead_headers + ["Fm window", "σ ≤ 0.3 Fm", "Fm − 3σ > 0", "no contact loss", "overall"], verdict_rows,
                  caption=f"{cap}EN 50367 verdicts"),
            Table(headers, stat_rows, caption=f"{cap}statistics of the 0–20 Hz filtered contact force")]


def statistics_section(res: Results) -> Section:
    s = Section("statistics", "Nominal statistics and EN 50367 verdicts",
                intro="Statistics of the 0–20 Hz filtered contact force over the analysis section (summary.json nominal). "
                      "Limits: 0.00047v²+60 ≤ Fm ≤ 0.00097v²+70 N for v > 200 km/h (EN 50367), σ ≤ 0.3·Fm, "
                      "Fm−3σ > 0 and no contact loss.")
    rows = []
    for v in res.speeds:
        stats = res.nominal_stats(v)
        for i, st in enumerate(stats):
            rows.append(([speed_label(v), pantograph_name(i, len(stats))], st, v))
    if not rows:
        s.add(Note("summary.json has no nominal statistics.", "warn"))
        return s
    if not any(c in st for _, st, _ in rows for c in STAT_COLUMNS):
        keys = list(dict.fromkeys(k for _, st, _ in rows for k in st))
        s.intro = "Outputs of the nominal design (summary.json nominal); not contact-force statistics, so no verdicts."
        s.add(Table(["speed", "pantograph"] + keys, [lead + [fmt(st.get(k), 5) for k in keys] for lead, st, _ in rows]))
        return s
    s.add(*stats_tables(rows, ["speed", "pantograph"]))
    spread = spread_table(res)
    if spread is not None:
        s.add(spread)
    return s


def spread_table(res: Results) -> Table | None:
    """With several realisations: each nominal statistic as mean ± 95 % half-width and the
    realisations' standard deviation (summary.json nominal_intervals)."""
    ivs = res.summary.get("nominal_intervals") or {}
    n = int((res.summary.get("realisations") or {}).get("count") or 1)
    if n < 2 or not ivs:
        return None
    rows = []
    for v in res.speeds:
        for i, per in enumerate(ivs.get(speed_label(v)) or []):
            for c in STAT_COLUMNS:
                iv = (per or {}).get(c)
                if iv:
                    rows.append([speed_label(v), pantograph_name(i, len(ivs[speed_label(v)])), output_label(c),
                                 f"{fmt(iv['mean'], 5)} ± {fmt(iv['ci95'], 3)}", f"{fmt(iv['low'], 5)} – {fmt(iv['high'], 5)}",
                                 fmt(iv["std"], 3)])
    heads, leads = single_pantograph(["speed", "pantograph"], [r[:2] for r in rows])
    rows = [lead + r[2:] for lead, r in zip(leads, rows)]
    return Table(heads + ["statistic", "mean ± 95 % half-width", "95 % interval",
                          "std over realisations"], rows,
                 caption=f"Spread over {n} realisations of the random inputs "
                         f"({', '.join((res.summary.get('realisations') or {}).get('random_inputs') or [])})")


# --------------------------------------------------------------------------- histories
def _thin(n: int) -> int:
    return max(1, int(np.ceil(n / MAX_POINTS)))


def _robust_range(hists, use_x: bool) -> list[float] | None:
    """y range of the contact force over the analysis section (wire-end transients outside it
    would otherwise flatten the plot), with a margin."""
    lo, hi = np.inf, -np.inf
    for _, h, _, _ in hists:
        w = h.get("window_x")
        for name in ("force", "force_filtered"):
            f = h.per_pantograph(name)
            if f is None:
                continue
            xs = h.per_pantograph("x") if use_x else None
            for p in range(f.shape[0]):
                sel = np.ones(f.shape[1], bool)
                if xs is not None and w is not None and np.size(w) >= 2:
                    w2 = np.asarray(w, float).ravel()
                    sel = (xs[p] >= w2[0]) & (xs[p] <= w2[1])
                if sel.any():
                    lo, hi = min(lo, float(np.min(f[p][sel]))), max(hi, float(np.max(f[p][sel])))
    if not np.isfinite(lo) or not np.isfinite(hi) or hi <= lo:
        return None
    pad = 0.15 * (hi - lo)
    return [lo - pad, hi + pad]


def history_figure(hists: list[tuple[str, History, str, str]], title: str) -> tuple[go.Figure, list[str]]:
    """hists: (label, history, colour, dash).  Contact force (raw and filtered) and uplift vs position."""
    notes: list[str] = []
    has_uplift = any(h.get("uplift") is not None for _, h, _, _ in hists)
    fig = make_subplots(rows=2 if has_uplift else 1, cols=1, shared_xaxes=True, vertical_spacing=0.07,
                        row_heights=[0.68, 0.32] if has_uplift else None)
    first = hists[0][1]
    use_x = all(h.get("x") is not None for _, h, _, _ in hists)
    for label, h, colour, dash in hists:
        t = np.asarray(h.get("t"), dtype=float)
        raw, filt = h.per_pantograph("force"), h.per_pantograph("force_filtered")
        xs = h.per_pantograph("x") if use_x else None
        up = h.per_pantograph("uplift")
        P = (filt if filt is not None else raw).shape[0]
        for p in range(P):
            step = _thin(t.size)
            if step > 1:
                notes.append(f"{label}: every {step}th of {t.size} samples drawn")
            xa = (xs[p] if xs is not None else t)[::step]
            pl = label if P == 1 else f"{label}, {pantograph_name(p, P)}"
            pdash = dash if p == 0 else "dot"
            if raw is not None:
                fig.add_trace(go.Scatter(x=xa, y=raw[p][::step], name=f"{pl}: raw", mode="lines",
                                         line=dict(color=colour, width=0.8, dash=pdash), opacity=0.35,
                                         customdata=t[::step], hovertemplate="x %{x:.1f} m, t %{customdata:.3f} s<br>%{y:.1f} N"),
                              row=1, col=1)
            if filt is not None:
                fig.add_trace(go.Scatter(x=xa, y=filt[p][::step], name=f"{pl}: 0–20 Hz", mode="lines",
                                         line=dict(color=colour, width=1.8, dash=pdash),
                                         customdata=t[::step], hovertemplate="x %{x:.1f} m, t %{customdata:.3f} s<br>%{y:.1f} N"),
                              row=1, col=1)
            if has_uplift and up is not None:
                fig.add_trace(go.Scatter(x=xa, y=1000.0 * up[p][::step], name=f"{pl}: uplift", mode="lines",
                                         line=dict(color=colour, width=1.2, dash=pdash), showlegend=False,
                                         hovertemplate="x %{x:.1f} m<br>%{y:.1f} mm"), row=2, col=1)
    shapes = []
    xr = _data_range(fig)
    if use_x:
        sx = first.get("support_x")
        if sx is not None and np.size(sx):
            for xv in np.asarray(sx, dtype=float).ravel():
                if xr is not None and not xr[0] <= xv <= xr[1]:
                    continue      # a support the pantograph never reached (the run stopped before it)
                shapes.append(dict(type="line", xref="x", yref="paper", x0=xv, x1=xv, y0=0, y1=1,
                                   line=dict(color="#9aa4ab", width=1, dash="dot"), layer="below"))
        else:
            notes.append("no support positions (support_x) in the npz: span markers not drawn")
        w = first.get("window_x")
        if w is not None and np.size(w) >= 2:
            w = np.asarray(w, dtype=float).ravel()
            shapes.append(dict(type="rect", xref="x", yref="paper", x0=w[0], x1=w[1], y0=0, y1=1,
                               fillcolor="rgba(11,83,148,0.07)", line=dict(width=0), layer="below"))
            fig.add_annotation(x=(w[0] + w[1]) / 2, y=1.0, xref="x", yref="paper", yanchor="bottom",
                               text=f"analysis section {w[0]:g}–{w[1]:g} m", showarrow=False, font=dict(size=11))
        else:
            notes.append("no analysis window (window_x) in the npz: not shaded")
    else:
        notes.append("no contact-point positions (x) in the npz: plotted against time, without span markers")
    fig.update_layout(title=title, height=560 if has_uplift else 420, shapes=shapes, hovermode="x unified",
                      legend=dict(orientation="h", y=-0.15), margin=dict(t=60, r=20, l=70, b=40))
    yr = _robust_range(hists, use_x)
    fig.update_yaxes(title_text="Contact force (N)", row=1, col=1, **({"range": yr} if yr else {}))
    if yr:
        notes.append("force axis fitted to the analysis section (double-click the plot to see all)")
    if has_uplift:
        fig.update_yaxes(title_text="Contact-point uplift (mm)", row=2, col=1)
    fig.update_xaxes(title_text="Contact-point position x (m)" if use_x else "Time t (s)", row=2 if has_uplift else 1, col=1)
    if xr is not None:      # the axis ends where the data ends, not at the last support of the line
        fig.update_xaxes(range=xr)
    return fig, sorted(set(notes))


def _data_range(fig: go.Figure) -> list[float] | None:
    """[min, max] of every trace's x (the position or time the runs covered)."""
    lo, hi = np.inf, -np.inf
    for tr in fig.data:
        x = np.asarray(tr.x if tr.x is not None else [], dtype=float)
        x = x[np.isfinite(x)]
        if x.size:
            lo, hi = min(lo, float(x.min())), max(hi, float(x.max()))
    return [lo, hi] if np.isfinite(lo) and hi > lo else None


def histories_section(res: Results, colours: SpeedColours, drawn: tuple = ()) -> Section:
    """``drawn``: the speeds whose nominal history a kind's section already drew (with the optimum):
    not drawn twice."""
    s = Section("histories", "Nominal contact force",
                intro="Raw and 0–20 Hz filtered contact force of the nominal case against the contact-point position; "
                      "dotted lines are the supports, the shaded band the analysis section (nominal/speed_<kmh>.npz).")
    if not res.nominal:
        s.add(Note("No nominal time histories (nominal/speed_<kmh>.npz) in the results folder.", "warn"))
        return s
    shown = [v for v in sorted(res.nominal) if v in drawn]
    if shown:
        s.add(Note("At " + ", ".join(speed_label(v) for v in shown) + " the nominal contact force is drawn with the "
                   "optimum's, above.", "info"))
    for v in (v for v in sorted(res.nominal) if v not in drawn):
        fig, notes = history_figure([("nominal", res.nominal[v], colours(v), "solid")],
                                    f"Nominal contact force at {speed_label(v)}")
        s.add(Plot(fig, "; ".join(notes)))
    missing = [v for v in res.speeds if v not in res.nominal]
    if missing:
        s.add(Note("No time history stored for " + ", ".join(speed_label(v) for v in missing) + ".", "warn"))
    return s
