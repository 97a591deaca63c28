"""Generated reports open in headless Chromium from a file URL without any JavaScript error and
with every plot drawn (a plotly div with its SVG and drawn traces).

Chromium is found on PATH or installed with apt-get (root); the tests are skipped, saying why,
only where no browser can be had.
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
