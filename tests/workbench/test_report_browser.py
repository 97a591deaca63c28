"""Generated reports open in headless Chromium from a file URL without any JavaScript error and
with every plot drawn (a plotly div with its SVG and drawn traces).

Chromium is found on PATH (``make browser`` installs it; ``.ci/run`` calls that first); the
tests are skipped, naming ``make browser``, where there is none.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "fixtures"))
import browser  # noqa: E402
import report_results as rr  # noqa: E402

from workbench.report import load_results, render_report, write_report  # noqa: E402


@pytest.fixture(scope="session")
def reports(tmp_path_factory):
    root = tmp_path_factory.mktemp("reports")
    return {name: write_report(fn(root / name), root / f"{name}.html") for name, fn in rr.ALL.items()}


def n_plot_divs(html: str) -> int:
    return len(re.findall(r"<div class=\"plot\" id=\"plot-\d+\" data-plot>", html))


@pytest.mark.parametrize("kind", list(rr.ALL))
def test_report_renders_every_plot_without_js_errors(chromium, reports, kind):
    path = reports[kind]
    expected = n_plot_divs(path.read_text())
    assert expected >= 1
    r = browser.render(chromium, path)
    assert r.problems() == []
    assert r.js_errors == [] and r.plots_rendered == expected == len(r.plots)
    assert all(p.main_svgs >= 1 and p.traces >= 1 and p.drawn_paths >= 1 for p in r.plots)


def _variant(tmp_path: Path, name: str, edit) -> Path:
    folder = rr.local(tmp_path / "loc")
    html = edit(render_report(load_results(folder)))
    out = tmp_path / f"{name}.html"
    out.write_text(html)
    return out


def test_checker_catches_a_javascript_error(chromium, tmp_path):
    out = _variant(tmp_path, "jserror", lambda h: h.replace("</body>", "<script>null.boom();</script></body>"))
    r = browser.render(chromium, out)
    assert r.js_errors and any("boom" in e or "null" in e for e in r.js_errors)
    assert r.problems()


def test_checker_catches_a_plot_that_did_not_draw(chromium, tmp_path):
    # a figure whose JSON is damaged: that plot stays empty and the page records the error
    def damage(h):
        return h.replace('id="plot-2-json">{', 'id="plot-2-json">{oops', 1)

    r = browser.render(chromium, _variant(tmp_path, "badplot", damage))
    probs = r.problems()
    assert any("plot-2" in p for p in probs) and r.js_errors


def test_checker_catches_missing_plotly(chromium, tmp_path):
    folder = rr.local(tmp_path / "loc")
    out = tmp_path / "noplotly.html"
    out.write_text(render_report(load_results(folder), plotly_js="/* no plotly */"))
    r = browser.render(chromium, out)
    assert "plotly.js did not load" in " ".join(r.js_errors or [])
    assert r.plots_rendered is None and all(p.traces == 0 for p in r.plots)


# --------------------------------------------------------------------------- layout
CROWDED = ["pantograph.head.mass", "pantograph.head.stiffness", "pantograph.head.damping",
           "pantograph.upper_frame.mass", "pantograph.upper_frame.stiffness", "pantograph.upper_frame.damping",
           "pantograph.lower_frame.mass", "pantograph.lower_frame.stiffness", "pantograph.lower_frame.damping",
           "pantograph.lift_force.static", "catenary.contact_wire.tension", "catenary.messenger_wire.tension"]


def crowded_morris(root: Path) -> Path:
    """Morris results with 12 parameters, ten of them crowded at the origin of the μ*–σ plane
    (the usual picture: few parameters matter) and two nearly on top of each other far out."""
    import json

    folder = rr.morris(root)
    s = json.loads((folder / "summary.json").read_text())
    s["parameters"] = [{"path": p, "nominal": 1.0, "bounds": [0.5, 2.0]} for p in CROWDED]
    mu_star = [0.02 * (i % 5) + 0.001 * i for i in range(10)] + [9.0, 9.05]
    sigma = [0.01 * (i % 3) + 0.002 * i for i in range(10)] + [4.0, 4.02]
    block = {"mu_star": mu_star, "mu": mu_star, "sigma": sigma, "mu_star_conf": [0.1 * m for m in mu_star]}
    s["result"] = {"speeds": {"250": {"std": block, "ranking": CROWDED}, "300": {"std": block, "ranking": CROWDED}}}
    (folder / "summary.json").write_text(json.dumps(s))
    return folder


def failed_runs_variant(root: Path) -> Path:
    """OAT results where two runs failed with long reasons and long designs (text cells that wrap)."""
    import json

    folder = rr.oat(root)
    s = json.loads((folder / "summary.json").read_text())
    s["failed_runs"] = {"count": 2, "file": "failed_runs.json"}
    s["warnings"] = {"runs": 0, "by_code": {}}
    (folder / "summary.json").write_text(json.dumps(s))
    long = "RuntimeError: Newmark iteration did not converge " + "after halving the time step repeatedly " * 6
    rows = [{"run_key": f"k{i}", "speed_kmh": 300.0, "values": {p: 1.2345678 for p in rr.NAMES}, "error": long}
            for i in range(2)]
    (folder / "failed_runs.json").write_text(json.dumps(rows))
    return folder


@pytest.fixture(scope="session")
def layouts(chromium, reports, tmp_path_factory):
    """Every fixture report, the crowded Morris plane and the failed-runs page laid out in a
    1280-px-wide window."""
    root = tmp_path_factory.mktemp("layout")
    pages = dict(reports)
    pages["morris_crowded"] = write_report(crowded_morris(root / "mc"), root / "morris_crowded.html")
    pages["failed_runs"] = write_report(failed_runs_variant(root / "fr"), root / "failed_runs.html")
    return {name: browser.layout(chromium, path, width=1280) for name, path in pages.items()}


LABELLED = ("μ*–σ plane", "μ* ranking", "Sobol' indices")


@pytest.mark.parametrize("kind", list(rr.ALL) + ["morris_crowded", "failed_runs"])
def test_figure_labels_do_not_overlap_or_clip(layouts, kind):
    """Every visible SVG text of every figure -- point labels, tick labels, axis and subplot
    titles, legends -- has a box that overlaps no other and lies inside the figure (the Morris
    μ*–σ planes and rankings and the Sobol' bars above all); each plane's point labels sit right
    of their plot area, level with it."""
    from workbench.report.morris import short_labels

    lay = layouts[kind]
    assert lay, "the page did not finish drawing"
    if kind in ("morris", "morris_crowded", "sobol", "function_sobol"):
        assert any(any(k in p["title"] for k in LABELLED) for p in lay["plots"]), [p["title"] for p in lay["plots"]]
    for p in lay["plots"]:
        ts = p["texts"]
        clash = [(a["text"], b["text"]) for i, a in enumerate(ts) for b in ts[i + 1:] if browser.overlap(a["box"], b["box"])]
        assert clash == [], f"{p['title']}: overlapping texts {clash}"
        out = [a["text"] for a in ts if not browser.inside(a["box"], p["svg"])]
        assert out == [], f"{p['title']}: texts outside the figure {out}"
        # text on markers is clipped at the plot area: it must lie inside one
        cut = [a["text"] for a in ts if a["kind"] == "textpoint" and not any(browser.inside(a["box"], r) for r in p["areas"])]
        assert cut == [], f"{p['title']}: marker labels clipped by the plot area {cut}"
        if "plane" not in p["title"]:
            continue
        labels = set(short_labels(CROWDED if kind == "morris_crowded" else rr.NAMES).values())
        mine = [t for t in ts if t["kind"] == "annotation" and t["text"] in labels]
        assert len(mine) == 2 * len(labels)   # every parameter labelled at both speeds
        for t in mine:
            mid = (t["box"][1] + t["box"][3]) / 2
            assert any(t["box"][0] >= a[2] and a[1] <= mid <= a[3] for a in p["areas"]), t


@pytest.mark.parametrize("kind", list(rr.ALL) + ["morris_crowded", "failed_runs"])
def test_tables_fit_the_page_at_1280_px(layouts, kind):
    """No table is wider than the box that holds it (so nothing scrolls sideways) and no table
    box leaves its section, in a 1280-px-wide window."""
    lay = layouts[kind]
    assert lay["viewport"] == 1280 and lay["tables"]
    for t in lay["tables"]:
        assert t["table_width"] <= t["wrap_width"] + 1 and t["scroll_width"] <= t["wrap_width"] + 1, t
        assert t["section"] is None or t["wrap"][2] <= t["section"][2] + 0.5, t


@pytest.mark.parametrize("kind", list(rr.ALL) + ["morris_crowded", "failed_runs"])
def test_figures_read_at_a_glance(layouts, kind):
    """Measured from plotly's own layout in Chromium (issue 22, ``browser.glance_problems``): no
    legend over a plot area, no drawn axis without data, no trace outside its axis's range, no
    position axis running past its data."""
    lay = layouts[kind]
    assert lay, "the page did not finish drawing"
    assert [p for plot in lay["plots"] for p in browser.glance_problems(plot)] == []
