"""Reports that read at a glance (issue 22): small simulated studies of the kinds a newcomer runs
first (OAT, optimise, recommend, pareto on a 6-span EN 50318 line, coarse steps), their reports
checked for each defect the issue lists, then laid out in headless Chromium and measured: no
legend over a plot area, no visible axis without data, no data outside its axis, no position axis
running past the data (``browser.glance_problems``)."""
from __future__ import annotations

import json
import re
import sys
from html import unescape
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "fixtures"))
import browser  # noqa: E402

import workbench  # noqa: E402

# 6 spans of 60 m, 1 m elements, 2 ms steps (as test_report_studies.py); the run stops one span after
# the analysis section, so the data end before the line does (the force plot's axis must too)
SIM = {"model": {"catenary": "en50318-2002", "pantograph": "dsa380", "overrides": {"catenary.spans.count": 6}},
       "solver": {"time_step": 0.002, "element_length": 1.0, "stop_after_window": True}, "speeds_kmh": [250, 300]}
GRID = [{"path": "pantograph.head.mass", "bounds": [5, 10], "segments": 7},
        {"path": "pantograph.lower_frame.damping", "bounds": [20, 120], "segments": 7}]
STUDIES = {
    "g_oat": {**SIM, "kind": "oat", "parameters": [{"path": "pantograph.head.mass"},
                                                   {"path": "pantograph.lower_frame.damping"},
                                                   {"path": "pantograph.lift_force.static"}]},
    # one GA generation of 4 and a descent capped at one move: the cap is hit while still improving
    "g_opt": {**SIM, "kind": "optimise", "speeds_kmh": [300], "parameters": GRID,
              "options": {"ga": {"population": 4, "generations": 1, "seed": 3}, "descent": {"max_iterations": 1},
                          "constraints": {"static_characteristic": {"working_range": [-0.1, 0.1],
                                                                    "tolerance_pct": 10}}}},
    "g_rec": {**SIM, "kind": "recommend", "parameters": GRID,
              "options": {"ga": {"population": 4, "generations": 2, "seed": 1}, "descent": {"max_iterations": 2}}},
    "g_par": {**SIM, "kind": "pareto", "speeds_kmh": [300], "parameters": GRID,
              "objectives": [{"output": "std"}, {"output": "mean"}],
              "options": {"ga": {"population": 6, "generations": 2, "seed": 1}}},
}


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    root = tmp_path_factory.mktemp("glance")
    out = {}
    for name, study in STUDIES.items():
        s = workbench.run_study({"schema": 1, "name": name, **study}, store=root / "store", results=root / "results")
        out[name] = (s, s.report(root / f"{name}.html"))
    return out


from test_report import figures, title  # noqa: E402  (plotly's JSON with its typed arrays decoded)


def text_of(html: str) -> str:
    html = re.sub(r"<(script|style).*?</\1>", " ", html, flags=re.S)
    return re.sub(r"\s+", " ", unescape(re.sub(r"<[^>]+>", " ", html)))


def section_text(html: str, sid: str) -> str:
    m = re.search(rf'<section id="{sid}">(.*?)</section>', html, flags=re.S)
    return text_of(m.group(1)).strip() if m else ""


def test_oat_tornado_is_sorted_per_speed_and_changes_are_drawn_per_statistic(pages):
    s, path = pages["g_oat"]
    figs = figures(path.read_text())
    ch = s.changes
    for v in (250, 300):
        tor = next(f for f in figs if title(f).startswith(f"One-at-a-time at {v} km/h"))
        order = [t for t in tor["data"] if t.get("xaxis") in (None, "x")][0]["y"]
        d = ch[(ch.speed_kmh == v) & (ch.output == "std")]
        expect = list(d.assign(a=d.change.abs()).groupby("parameter")["a"].max().sort_values(ascending=False).index)
        assert list(order) == expect, v          # the largest |Δσ| at this speed on top
    per = [f for f in figs if "change of each statistic from nominal" in title(f)]
    assert len(per) == 3
    fig = per[0]
    par = title(fig).split(":")[0]
    # each statistic in its own panel (own y axis), the bars are changes from nominal
    panels = {t["yaxis"] if "yaxis" in t else "y" for t in fig["data"]}
    assert len(panels) == 6
    std_bar = next(t for t in fig["data"] if t.get("yaxis") == "y4" and t["name"] == "+10 %")
    expect = ch[(ch.parameter == par) & (ch.output == "std") & (ch.step == 0.1)].sort_values("speed_kmh")["change"]
    assert std_bar["y"] == pytest.approx(list(expect))


def test_tables_and_numbers_carry_units_and_no_pantograph_word_column(pages):
    for name, (_, path) in pages.items():
        html = path.read_text()
        # one pantograph per run: no column whose every cell reads "pantograph"
        assert "<td>pantograph</td>" not in html, name
    html = pages["g_opt"][1].read_text()
    text = text_of(html)
    assert re.search(r"GA best std \d+(\.\d+)? N", text)
    # the constraint margins: every cell with its unit
    cons = re.search(r"Constraints g ≤ 0 \(worst.*?</table>", html, flags=re.S).group(0)
    cells = re.findall(r'<td class="(?:pass|fail)">(.*?)</td>', cons)
    assert cells and all(re.search(r"(N|%|N s/m)$", c) for c in cells if c not in ("feasible", "infeasible"))


def test_force_axis_ends_where_the_data_end(pages):
    for name, (_, path) in pages.items():
        for f in figures(path.read_text()):
            if "contact force" not in title(f).lower() or "xaxis2" not in f["layout"]:
                continue
            xs = [x for t in f["data"] for x in t["x"]]
            assert f["layout"]["xaxis2"]["range"] == pytest.approx([min(xs), max(xs)]), name
            assert max(xs) < 6 * 60.0 - 30.0        # the run stopped before the end of the line
            lines = [sh["x0"] for sh in f["layout"].get("shapes", []) if sh["type"] == "line"]
            assert lines and max(lines) <= max(xs)    # no support the pantograph never reached


def test_optimise_report_flags_the_capped_descent_and_draws_the_nominal_once(pages):
    s, path = pages["g_opt"]
    html = path.read_text()
    assert s.summary["result"]["targets"]["300"]["descent"]["capped"] is True
    todo = section_text(html, "next")
    assert "stopped at its cap, options.descent.max_iterations = 1" in todo
    figs = figures(html)
    nominal = [f for f in figs if any(t.get("name") == "nominal: 0–20 Hz" for t in f["data"])]
    assert len(nominal) == 1 and "Optimum against nominal" in title(nominal[0])
    # the descent: one strip per parameter (no two lines on one axis), the legend below the plots
    desc = next(f for f in figs if title(f).startswith("Descent from the GA's best"))
    strips = [t.get("yaxis") for t in desc["data"] if t["name"] in {p["path"] for p in GRID}]
    assert len(strips) == len(set(strips)) == 2
    assert desc["layout"]["legend"]["yref"] == "container"
    assert any("Static characteristic" in title(f) for f in figs)


def test_what_to_do_next_in_design_reports_only(pages):
    for name, (s, path) in pages.items():
        html = path.read_text()
        todo = section_text(html, "next")
        if name == "g_oat":
            assert todo == ""
            continue
        assert todo.startswith("What to do next"), name
    rec = pages["g_rec"][0]
    for p in rec.summary["result"]["recommended_at_bound"]:
        assert p in section_text(pages["g_rec"][1].read_text(), "next")


def test_every_simulation_report_shows_the_span_elasticity(pages):
    for name, (s, path) in pages.items():
        e = json.loads((s.folder / "elasticity.json").read_text())
        fig = next(f for f in figures(path.read_text()) if title(f).startswith("Static elasticity"))
        assert fig["data"][0]["y"] == pytest.approx(e["elasticity_mm_per_N"]), name
        # x from the span's support: 0 .. one span length (60 m)
        assert fig["data"][0]["x"][0] == 0 and fig["data"][0]["x"][-1] == pytest.approx(60.0)


@pytest.mark.parametrize("name", list(STUDIES))
def test_reports_read_at_a_glance_in_chromium(chromium, pages, name):
    lay = browser.layout(chromium, pages[name][1], width=1280)
    assert lay and lay["plots"], "the page did not finish drawing"
    problems = [p for plot in lay["plots"] for p in browser.glance_problems(plot)]
    assert problems == []
    for p in lay["plots"]:    # no overlapping texts (subplot titles of the strips, legends, ticks)
        ts = p["texts"]
        clash = [(a["text"], b["text"]) for i, a in enumerate(ts) for b in ts[i + 1:] if browser.overlap(a["box"], b["box"])]
        assert clash == [], f"{p['title']}: {clash}"


def test_the_glance_checker_catches_what_it_measures(chromium, tmp_path):
    """A legend over the plot, an empty axis, data cut off by a fixed range, a position axis past
    its data: each found."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    from workbench.report.html import Page, Plot, Section

    fig = make_subplots(rows=1, cols=2)
    fig.add_trace(go.Scatter(x=[0, 100, 420], y=[1, 2, 3], name="force"), row=1, col=1)
    fig.add_trace(go.Scatter(x=[0, 1], y=[float("nan"), float("nan")], name="nothing"), row=1, col=2)
    fig.update_layout(legend=dict(x=0.1, y=0.5), showlegend=True, title="bad")
    fig.update_xaxes(range=[0, 540], title_text="Contact-point position x (m)", row=1, col=1)
    cut = go.Figure(go.Scatter(x=[0, 10], y=[0, 1]))
    cut.update_layout(title="cut")
    cut.update_xaxes(range=[0, 5])
    page = Page("checker", "")
    page.add(Section("s", "s").add(Plot(fig), Plot(cut)))
    out = tmp_path / "bad.html"
    out.write_text(page.render())
    lay = browser.layout(chromium, out, width=1280)
    probs = " | ".join(p for plot in lay["plots"] for p in browser.glance_problems(plot))
    assert "legend lies over a plot area" in probs
    assert "axis x2" in probs and "has no data" in probs
    assert "outside the axis 0..5" in probs
    assert "runs 0..540 for data 0..420" in probs
