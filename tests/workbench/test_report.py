"""Report generation from stored results folders (no browser, no simulation)."""
from __future__ import annotations

import base64
import json
import re
import subprocess
from html import unescape
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

sys.path.insert(0, str(Path(__file__).parent / "fixtures"))
import report_results as rr  # noqa: E402

from workbench import cli  # noqa: E402
from workbench.config import ConfigError  # noqa: E402
from workbench.report import load_results, render_report, write_report  # noqa: E402
from workbench.standards import FAIL, NA, PASS, en50367_checks, en50367_mean_window, overall  # noqa: E402
from workbench.report.style import fmt, parameter_unit  # noqa: E402

FAKE_JS = "/* plotly.js stand-in for tests that do not run a browser */"


def page(folder: Path) -> str:
    return render_report(load_results(folder), plotly_js=FAKE_JS)


def text_of(html: str) -> str:
    """The visible text, roughly: tags and the embedded figure JSON removed."""
    html = re.sub(r"<(script|style).*?</\1>", " ", html, flags=re.S)
    return re.sub(r"\s+", " ", unescape(re.sub(r"<[^>]+>", " ", html)))


def n_plots(html: str) -> int:
    return len(re.findall(r"<div class=\"plot\" id=\"plot-\d+\" data-plot>", html))


def _decode(o):
    """plotly's JSON stores numpy arrays as {dtype, bdata (base64), shape}: back to lists."""
    if isinstance(o, dict):
        if "bdata" in o and "dtype" in o:
            a = np.frombuffer(base64.b64decode(o["bdata"]), dtype=np.dtype(o["dtype"]))
            if "shape" in o:
                a = a.reshape([int(x) for x in str(o["shape"]).split(",")])
            return a.tolist()
        return {k: _decode(v) for k, v in o.items()}
    if isinstance(o, list):
        return [_decode(v) for v in o]
    return o


def figures(html: str) -> list[dict]:
    return [_decode(json.loads(m.replace("<\\/", "</"))) for m in
            re.findall(r'<script type="application/json" id="plot-\d+-json">(.*?)</script>', html, flags=re.S)]


def title(fig: dict) -> str:
    t = fig["layout"].get("title", "")
    return t.get("text", "") if isinstance(t, dict) else str(t)


# --------------------------------------------------------------------------- limits
def test_en50367_window_and_verdicts():
    lo, hi = en50367_mean_window(300)
    assert lo == pytest.approx(0.00047 * 300 ** 2 + 60) and hi == pytest.approx(0.00097 * 300 ** 2 + 70)
    assert en50367_mean_window(200) is None and en50367_mean_window(160) is None
    good = {"mean": 130.0, "std": 30.0, "stat_min": 40.0, "contact_loss_pct": 0.0, "contact_loss_count": 0}
    vs = en50367_checks(good, 300)
    assert [v.verdict for v in vs] == [PASS, PASS, PASS, PASS] and overall(vs) == PASS
    bad = {"mean": 170.0, "std": 60.0, "stat_min": -10.0, "contact_loss_pct": 0.2, "contact_loss_count": 3}
    assert [v.verdict for v in en50367_checks(bad, 300)] == [FAIL, FAIL, FAIL, FAIL]
    low = en50367_checks({"mean": 100.0, "std": 31.0, "stat_min": 7.0, "contact_loss_pct": 0.0}, 300)
    assert low[0].verdict == FAIL and low[1].verdict == FAIL  # 100 < 102.3 N; 31 > 30 N
    slow = en50367_checks(good, 160)
    assert slow[0].verdict == NA and overall(slow) == PASS


def test_units_from_the_schema_and_number_format():
    assert parameter_unit("pantograph.head.mass") == "kg"
    assert parameter_unit("pantograph.head.stiffness") == "N/m"
    assert parameter_unit("catenary.contact_wire.tension") == "N"
    assert parameter_unit("x1") == ""
    assert fmt(None) == "—" and fmt(float("nan")) == "—" and fmt(3.0) == "3" and fmt(114.8234, 5) == "114.82"


# --------------------------------------------------------------------------- loading
def test_bad_folders_raise_config_error(tmp_path):
    with pytest.raises(ConfigError, match="no such results folder"):
        load_results(tmp_path / "nope")
    with pytest.raises(ConfigError, match="no summary.json"):
        load_results(tmp_path)
    (tmp_path / "summary.json").write_text("{not json")
    with pytest.raises(ConfigError, match="not valid JSON"):
        load_results(tmp_path)
    (tmp_path / "summary.json").write_text(json.dumps({"schema": 2}))
    with pytest.raises(ConfigError, match="schema 2 is not supported"):
        load_results(tmp_path)


def test_cli_report_and_its_errors(tmp_path, monkeypatch, capsys):
    folder = rr.oat(tmp_path / "oat")
    monkeypatch.setattr(cli, "COMMANDS", ["report"])
    out = tmp_path / "sub" / "oat.html"
    assert cli.main(["report", str(folder), "--out", str(out)]) == 0
    assert out.stat().st_size > 1_000_000  # plotly.js is embedded
    assert "report:" in capsys.readouterr().out
    assert cli.main(["report", str(tmp_path / "missing")]) == 2
    assert "error:" in capsys.readouterr().err and not out.with_suffix(".html.tmp").exists()
    monkeypatch.chdir(tmp_path)
    assert cli.main(["report", str(folder)]) == 0
    assert (tmp_path / "reports" / "oat.html").is_file()


def test_report_needs_no_simulator(tmp_path):
    """Generation from stored results imports neither the solvers nor numba nor the study layer."""
    folder = rr.sobol(tmp_path / "s")
    code = ("import sys; sys.modules['solvers'] = None; sys.modules['numba'] = None\n"
            "from workbench.report import write_report\n"
            f"p = write_report({str(folder)!r}, {str(tmp_path / 'r.html')!r})\n"
            "bad = [m for m, v in sys.modules.items() if v is not None and m.startswith(('solvers', 'numba', 'workbench.studies', "
            "'workbench.engine', 'dask', 'joblib'))]\n"
            "assert not bad, bad\nprint('ok', p.stat().st_size)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("ok")


# --------------------------------------------------------------------------- pages
def test_plotly_js_embedded_once_and_page_is_offline(tmp_path):
    from plotly.offline import get_plotlyjs

    folder = rr.oat(tmp_path / "oat")
    html = render_report(load_results(folder))
    js = get_plotlyjs()
    assert html.count(js[:200]) == 1
    assert n_plots(html) == 8
    for m in re.findall(r"""(?:src|href)=["']([^"'#]+)""", html.replace(js, "")):
        pytest.fail(f"external resource {m}")


def test_common_sections_show_numbers_from_the_files(tmp_path):
    folder = rr.oat(tmp_path / "oat")
    html = page(folder)
    text = text_of(html)
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["headline"] in text
    for v in ("250", "300"):
        st = summary["nominal"][v][0]
        assert fmt(st["mean"], 5) in text and fmt(st["std"], 5) in text and fmt(st["rvpcp_mm"], 5) in text
    lo, hi = en50367_mean_window(300)
    assert f"{lo:.1f} ≤ Fm ≤ {hi:.1f} N" in text
    assert "c0ffee1234" in text and "0.1.0" in text and "fe-test" in text
    runs = pd.read_parquet(folder / "runs.parquet")
    assert f"{len(runs)} rows" in text and f"{runs['from_store'].sum()}" in text
    for p in rr.NAMES:
        assert p in text
    # the model states the contact law and its stiffness (σ depends on it: docs/PHYSICS.md, "Contact")
    assert "penalty F = k_c δ for a gap closure δ > 0 (no tension), k_c 50000 N/m; σ depends on k_c" in text
    assert "en50318-2002" in text and "dsa380" in text and "60 m" in text
    # the nominal histories: supports as dashed lines, the window shaded, raw and filtered traces
    figs = figures(html)
    hist = [f for f in figs if "Nominal contact force" in title(f)]
    assert len(hist) == 2
    shapes = hist[0]["layout"]["shapes"]
    npz = np.load(folder / "nominal" / "speed_250.npz")
    # the supports the pantograph passed (the axis ends where the data ends, issue 22)
    x = npz["x"][0]
    passed = [xs for xs in npz["support_x"] if x.min() <= xs <= x.max()]
    assert sorted(s["x0"] for s in shapes if s["type"] == "line") == pytest.approx(passed)
    assert hist[0]["layout"]["xaxis2"]["range"] == pytest.approx([x.min(), x.max()])
    rect = [s for s in shapes if s["type"] == "rect"][0]
    assert [rect["x0"], rect["x1"]] == pytest.approx(list(npz["window_x"]))
    names = [t["name"] for t in hist[0]["data"]]
    assert "nominal: raw" in names and "nominal: 0–20 Hz" in names
    filt = [t for t in hist[0]["data"] if t["name"] == "nominal: 0–20 Hz"][0]
    assert filt["y"] == pytest.approx(list(npz["force_filtered"][0]))


def test_model_section_shows_the_wave_figures_per_speed(tmp_path):
    """summary.json's catenary_figures (the study layer's plausibility.wave_figures) as one table;
    results written before it existed show none."""
    from workbench.plausibility import wave_figures

    folder = rr.oat(tmp_path / "oat")
    assert "Doppler factor" not in text_of(page(folder))
    summary = json.loads((folder / "summary.json").read_text())
    cat = load_results(folder).nominal_case()["catenary"]
    summary["catenary_figures"] = f = wave_figures(cat, [250.0, 300.0])
    (folder / "summary.json").write_text(json.dumps(summary))
    text = text_of(page(folder))
    assert "Doppler factor α" in text and f"c = {fmt(f['wave_speed_kmh'])} km/h" in text
    for row in f["by_speed"]:
        assert fmt(row["doppler_factor"]) in text and fmt(row["amplification_coefficient"]) in text


def test_verdicts_in_page_follow_the_stored_statistics(tmp_path):
    folder = rr.oat(tmp_path / "oat")
    s = json.loads((folder / "summary.json").read_text())
    s["nominal"]["300"][0].update(mean=170.0, std=60.0, stat_min=-10.0, contact_loss_pct=0.5, contact_loss_count=2)
    (folder / "summary.json").write_text(json.dumps(s))
    html = page(folder)
    row300 = re.search(r"<tr><td>300 km/h</td>.*?</tr>", html).group(0)
    row250 = re.search(r"<tr><td>250 km/h</td>.*?</tr>", html).group(0)
    assert row300.count('class="fail"') == 5 and 'class="pass"' not in row300
    assert row250.count('class="pass"') == 5


def test_oat_changes_are_those_of_the_runs(tmp_path):
    folder = rr.oat(tmp_path / "oat", steps=(-0.1, 0.1))
    html = page(folder)
    figs = figures(html)
    tornado = [f for f in figs if "One-at-a-time at 250 km/h" in title(f)][0]
    runs = pd.read_parquet(folder / "runs.parquet")
    r250 = runs[runs["speed_kmh"] == 250]
    y0 = float(r250[r250["step"] == 0]["std"].iloc[0])
    m = r250[(r250["step"] == 0.1) & ~np.isclose(r250["pantograph.head.mass"], 7.94)]
    expect = float(m["std"].iloc[0]) - y0
    bar = [t for t in tornado["data"] if t["name"] == "+10 %" and t["xaxis"] == "x"][0]
    assert bar["y"][0] == "pantograph.head.mass"  # largest effect on top
    assert bar["x"][0] == pytest.approx(expect)
    text = text_of(html)
    assert "Unchanged by every step" in text and "contact_loss_pct" in text
    # one seed-002 style figure per parameter
    assert sum("change of each statistic from nominal" in title(f) for f in figs) == 4


def test_oat_with_two_pantographs_uses_the_objective_pantograph(tmp_path):
    folder = rr.oat(tmp_path / "oat2", pantographs=2)
    html = page(folder)
    text = text_of(html)
    assert "leading" in text and "trailing" in text
    figs = figures(html)
    tornado = [f for f in figs if "One-at-a-time at 300 km/h" in title(f)][0]
    runs = pd.read_parquet(folder / "runs.parquet")
    r = runs[(runs["speed_kmh"] == 300) & (runs["pantograph"] == 0)]
    y0 = float(r[r["step"] == 0]["std"].iloc[0])
    m = r[(r["step"] == -0.1) & ~np.isclose(r["pantograph.head.mass"], 7.94)]
    bar = [t for t in tornado["data"] if t["name"] == "−10 %" and t["xaxis"] == "x"][0]
    assert bar["x"][0] == pytest.approx(float(m["std"].iloc[0]) - y0)


def test_local_elasticities_and_ranking(tmp_path):
    folder = rr.local(tmp_path / "loc")
    html = page(folder)
    runs = pd.read_parquet(folder / "runs.parquet")
    r = runs[runs["speed_kmh"] == 300]
    y0 = float(r[r["step"] == 0]["std"].iloc[0])
    hm = ~np.isclose(r["pantograph.head.mass"], 7.94)
    yp = float(r[hm & (r["step"] > 0)]["std"].iloc[0])
    ym = float(r[hm & (r["step"] < 0)]["std"].iloc[0])
    el = ((yp - ym) / y0) / 0.02
    text = text_of(html)
    assert fmt(el, 3) in text
    assert re.search(r"pantograph\.head\.mass is the most influential on std", text)
    fig = figures(html)[0]
    bar = [t for t in fig["data"] if t["name"] == "300 km/h, +1 %"][0]
    assert bar["x"][0] == "pantograph.head.mass" and bar["y"][0] == pytest.approx(yp - y0)


@pytest.mark.parametrize("by_output_first", [False, True])
def test_sobol_bars_and_convergence(tmp_path, by_output_first):
    folder = rr.sobol(tmp_path / "sob", nested_by_output_first=by_output_first)
    html = page(folder)
    figs = figures(html)
    bars = [f for f in figs if title(f).startswith("Sobol' indices")]
    conv = [f for f in figs if "Convergence" in title(f)]
    assert len(bars) == 1 and len(conv) == 2
    st300 = [t for t in bars[0]["data"] if t["name"] == "300 km/h" and t["xaxis"] == "x2"][0]
    assert st300["y"][0] == "pantograph.head.mass" and st300["x"][0] == pytest.approx(0.63)
    assert st300["error_x"]["array"][0] == pytest.approx(0.05)
    assert conv[0]["layout"]["xaxis"]["tickvals"] == [64, 128, 256, 512]
    text = text_of(html)
    assert "ΣS1" in text and "S2" in text and "× pantograph.head.stiffness" in text


def test_morris_plane_and_missing_indices_are_reported(tmp_path):
    folder = rr.morris(tmp_path / "mor")
    html = page(folder)
    figs = figures(html)
    planes = [f for f in figs if "μ*–σ plane" in title(f)]
    assert len(planes) == 2  # std and mean
    s = json.loads((folder / "summary.json").read_text())
    tr = [t for t in planes[0]["data"] if t.get("mode") == "markers"][1]   # labels are annotations now
    assert tr["x"] == pytest.approx(s["result"]["speeds"]["300"]["std"]["mu_star"])
    s["result"] = {}
    (folder / "summary.json").write_text(json.dumps(s))
    text = text_of(page(folder))
    assert "holds no Morris indices" in text


def test_optimise_generations_descent_and_optimum(tmp_path):
    folder = rr.optimise(tmp_path / "opt")
    html = page(folder)
    figs = figures(html)
    runs = pd.read_parquet(folder / "runs.parquet")
    s = json.loads((folder / "summary.json").read_text())
    t = s["result"]["targets"]["300"]
    ga = runs[runs["phase"] == "ga"]
    f5 = [f for f in figs if "every individual per generation" in title(f)][0]
    dots = [tr for tr in f5["data"] if tr["name"].endswith("individuals")][0]
    assert len(dots["y"]) == len(ga) and dots["y"] == pytest.approx(list(ga["std"]))
    best = [tr for tr in f5["data"] if tr["name"].endswith("best so far")][0]
    assert best["y"] == pytest.approx([h["best_objective"] for h in t["ga"]["history"]])
    desc = [f for f in figs if "Descent" in title(f)]
    assert len(desc) == 1
    d = runs[runs["phase"] == "descent"]
    ev = [tr for tr in desc[0]["data"] if tr["name"].endswith("neighbours")][0]
    assert len(ev["y"]) == len(d)
    path = [tr for tr in desc[0]["data"] if tr["name"] == "accepted path"][0]
    assert path["y"] == pytest.approx([p["objective"] for p in t["descent"]["path"]])
    assert path["y"][-1] == pytest.approx(min(d["std"].min(), ga["std"].min()))
    text = text_of(html)
    opt = t["optimum"]["values"]
    at = runs[np.all([np.isclose(runs[p], v) for p, v in opt.items()], axis=0)].iloc[0]
    assert fmt(at["std"], 5) in text and fmt(t["improvement_pct"], 3)[:4] in text
    assert "Constraints g ≤ 0" in text and "feasible" in text
    comp = [f for f in figs if "Optimum against nominal at 300" in title(f)]
    assert len(comp) == 1
    # without the optimum histories the page says so
    for f in (folder / "optimum").iterdir():
        f.unlink()
    assert "optimum against nominal time histories not drawn" in text_of(page(folder))


def test_optimise_without_result_block_falls_back_on_the_runs(tmp_path):
    folder = rr.optimise(tmp_path / "opt", with_targets=False)
    html = page(folder)
    runs = pd.read_parquet(folder / "runs.parquet")
    search = runs[runs["phase"].isin(["ga", "descent"])]
    text = text_of(html)
    assert "lowest std in runs.parquet" in text and fmt(search["std"].min(), 5) in text
    f5 = [f for f in figures(html) if "every individual per generation" in title(f)][0]
    best = [tr for tr in f5["data"] if tr["name"].endswith("best so far")][0]
    ga = runs[runs["phase"] == "ga"]
    assert best["y"] == pytest.approx(list(ga.groupby("generation")["std"].min().cummin()))


def test_recommendation_table_change_and_curves(tmp_path):
    folder = rr.recommend(tmp_path / "rec")
    html = page(folder)
    s = json.loads((folder / "summary.json").read_text())
    runs = pd.read_parquet(folder / "runs.parquet")
    text = text_of(html)
    rec = s["result"]["recommended"]
    for p, v in rec.items():
        assert fmt(v, 5) in text
    figs = figures(html)
    ch = [f for f in figs if "nominal, optimum and recommended" in title(f)][0]
    recbar = [t for t in ch["data"] if t["name"] == "recommended"][0]
    r = runs[runs["phase"] == "recommended"].sort_values("speed_kmh")
    assert recbar["y"] == pytest.approx(list(r["std"]))
    assert recbar["y"] == pytest.approx([s["result"]["speeds"][k]["recommended"] for k in ("250", "300")])
    nom = [t for t in ch["data"] if t["name"] == "nominal"][0]
    assert nom["y"] == pytest.approx([s["nominal"][k][0]["std"] for k in ("250", "300")])
    cv = [f for f in figs if "Sensitivity around each speed's optimum" in title(f)][0]
    lines = [t for t in cv["data"] if t.get("mode") == "lines+markers"]
    assert len(lines) == 4 * 2  # every parameter at both speeds
    # each curve holds the runs that move that one parameter away from that speed's optimum
    opt250 = s["result"]["optima"]["250"]["optimum"]["values"]
    hm = [t for t in lines if t["name"] == "250 km/h"][0]
    sens = runs[(runs["phase"] == "sensitivity") & (runs["parameter"] == "pantograph.head.mass")
                & (runs["speed_kmh"] == 250)]
    assert set(np.round(sens["pantograph.head.mass"], 9)) <= set(np.round(hm["x"], 9))
    assert opt250["pantograph.head.mass"] == pytest.approx(
        [t for t in cv["data"] if t.get("marker", {}).get("symbol") == "star"][0]["x"][0])
    # how each value was chosen, and the per-speed searches
    sens_row = s["result"]["sensitivity"]["pantograph.head.mass"]
    assert f"{sens_row['score'][0]:+.2f} %" in text and "chosen" in text
    assert sum("Descent from the GA's best" in title(f) for f in figs) == 2


def test_function_study_without_model_or_speeds(tmp_path):
    folder = rr.function_sobol(tmp_path / "ish")
    html = page(folder)
    text = text_of(html)
    assert n_plots(html) == 1
    assert "Ishigami" in text and "no nominal statistics" in text and "analytic test function 'ishigami'" in text
    assert "npz" not in text  # no histories are expected of a function


def test_missing_files_are_said_not_fatal(tmp_path):
    folder = rr.optimise(tmp_path / "opt", with_targets=False)
    (folder / "runs.parquet").unlink()
    for f in (folder / "nominal").iterdir():
        f.unlink()
    (folder / "resolved.json").unlink()
    s = json.loads((folder / "summary.json").read_text())
    s.pop("provenance")
    s.pop("headline")
    (folder / "summary.json").write_text(json.dumps(s))
    text = text_of(page(folder))
    for msg in ("runs.parquet: missing", "resolved.json: missing", "no provenance block",
                "summary.json has no headline", "nominal/: no speed_<kmh>.npz", "has no runs"):
        assert msg in text, msg


def test_unknown_kind_is_said(tmp_path):
    folder = rr.oat(tmp_path / "x")
    s = json.loads((folder / "summary.json").read_text())
    s["kind"] = "frobnicate"   # not a kind (pareto became one, issue 14)
    (folder / "summary.json").write_text(json.dumps(s))
    assert "No report sections for study kind 'frobnicate'" in text_of(page(folder))


def test_write_report_is_atomic_and_complete(tmp_path):
    folder = rr.local(tmp_path / "loc")
    out = write_report(folder, tmp_path / "r" / "loc.html")
    html = out.read_text()
    assert html.rstrip().endswith("</html>") and not list(out.parent.glob("*.tmp"))


def test_fallback_optimum_follows_a_maximised_objective(tmp_path):
    folder = rr.optimise(tmp_path / "opt", with_targets=False)
    s = json.loads((folder / "summary.json").read_text())
    s["objective"]["goal"] = "maximise"
    (folder / "summary.json").write_text(json.dumps(s))
    html = page(folder)
    runs = pd.read_parquet(folder / "runs.parquet")
    search = runs[runs["phase"].isin(["ga", "descent"])]
    assert "highest std in runs.parquet" in text_of(html) and fmt(search["std"].max(), 5) in text_of(html)
    f5 = [f for f in figures(html) if "every individual per generation" in title(f)][0]
    best = [tr for tr in f5["data"] if tr["name"].endswith("best so far")][0]
    ga = runs[runs["phase"] == "ga"]
    assert best["y"] == pytest.approx(list(ga.groupby("generation")["std"].max().cummax()))


def test_morris_plane_labels_are_apart_by_layout():
    """The μ*–σ plane's labels are placed by rule, not by the browser: in pixels of their row they
    keep the order of their points, are LABEL_PITCH apart, stay inside the row; the right margin
    holds the longest label.  Checked for random clouds, crowded ones included."""
    from workbench.report import morris as m
    from workbench.report.style import SpeedColours

    rng = np.random.default_rng(7)
    for trial in range(200):
        n = int(rng.integers(1, 30))
        ys = list(rng.uniform(0, 1, n) ** (1 + 6 * rng.uniform()))   # often crowded near 0
        lo, hi = 0.02, 0.98
        gap = float(rng.uniform(0.001, 0.2))
        pos = m.spread(ys, lo, hi, gap)
        order = sorted(range(n), key=lambda i: (ys[i], i))
        p = [pos[i] for i in order]
        assert all(lo - 1e-12 <= x <= hi + 1e-12 for x in p)
        need = min(gap, (hi - lo) / (n - 1)) if n > 1 else 0
        assert all(b - a >= need - 1e-12 for a, b in zip(p, p[1:])), (trial, p)
    names = [f"pantograph.stage{i}.mass" for i in range(14)] + ["x"]
    per = {}
    for j, v in enumerate((250.0, 300.0)):
        ms = [0.01 * i for i in range(14)] + [5.0]
        per[v] = {"mu_star": ms, "sigma": [0.005 * i for i in range(14)] + [2.0], "mu_star_conf": [0.0] * 15}
    fig = m.plane_figure("std", per, names, SpeedColours([250, 300]))
    labels = [a for a in fig.layout.annotations if a.name == "plane-label"]
    assert len(labels) == 2 * len(names)
    row = fig.layout.meta["row_px"]
    for ax in ("y", "y2"):
        rng_y = fig.layout["yaxis" if ax == "y" else "yaxis2"].range
        px = sorted((a.y - rng_y[0]) / (rng_y[1] - rng_y[0]) * row for a in labels if a.yref == ax)
        assert len(px) == len(names)
        assert all(b - a >= m.LABEL_PITCH - 1e-9 for a, b in zip(px, px[1:]))
        assert px[0] >= m.LABEL_PITCH / 2 - 1e-9 and px[-1] <= row - m.LABEL_PITCH / 2 + 1e-9
    assert fig.layout.margin.r >= max(len(a.text) for a in labels) * m.CHAR_PX
    assert {a.text for a in labels} == {f"stage{i}.mass" for i in range(14)} | {"x"}
    assert m.short_labels(["pantograph.head.mass", "catenary.head.mass", "x1"]) == {
        "pantograph.head.mass": "pantograph.head.mass", "catenary.head.mass": "catenary.head.mass", "x1": "x1"}


def _header(html: str) -> str:
    return re.search(r"<header>.*?</header>", html, flags=re.S).group(0)


def test_headline_block_shows_the_nominal_en50367_verdict(tmp_path):
    folder = rr.oat(tmp_path / "oat")
    s = json.loads((folder / "summary.json").read_text())
    # no nominal_checks (older results): the report judges the stored nominal statistics
    head = _header(page(folder))
    assert '<div class="note good">Nominal design passes EN 50367 at 250 km/h, 300 km/h (judged from the nominal statistics).' in head
    # the study layer's verdict: a failing speed is a "bad" note with its reasons, at the top
    s["headline"] = ("250 km/h: nominal σ 13.44 N\nnominal design FAILS EN 50367 at 300 km/h "
                     "(pantograph 0: sigma 40.0 N > 0.3 Fm = 36.0 N)")
    s["nominal_checks"] = {"250": {"en50367": [{"pass": True, "failures": []}], "warnings": [], "failed": None},
                           "300": {"en50367": [{"pass": False, "failures": ["sigma 40.0 N > 0.3 Fm = 36.0 N"]}],
                                   "warnings": [], "failed": None}}
    (folder / "summary.json").write_text(json.dumps(s))
    head = _header(page(folder))
    assert '<div class="note bad">Nominal design FAILS EN 50367 at 300 km/h: sigma 40.0 N &gt; 0.3 Fm = 36.0 N.</div>' in head
    assert '<div class="note good">Nominal design passes EN 50367 at 250 km/h.</div>' in head
    headline = re.search(r'<div class="headline">(.*?)</div>', head, flags=re.S).group(1)
    assert "250 km/h: nominal σ 13.44 N" in headline and "FAILS" not in headline   # said once, in the note
    # a nominal run that failed
    s["nominal_checks"]["300"] = {"warnings": [], "failed": "RuntimeError: diverged"}
    (folder / "summary.json").write_text(json.dumps(s))
    assert "Nominal design at 300 km/h: its run failed (RuntimeError: diverged)" in _header(page(folder))
    # a test function: no verdict
    assert 'class="verdict"' not in _header(page(rr.function_sobol(tmp_path / "fn")))


def test_optimum_on_a_bound_is_marked_in_the_table(tmp_path):
    folder = rr.optimise(tmp_path / "opt")
    s = json.loads((folder / "summary.json").read_text())
    opt = s["result"]["targets"]["300"]["optimum"]
    path = rr.NAMES[0]
    opt["at_bound"] = {path: "lower"}
    (folder / "summary.json").write_text(json.dumps(s))
    html = page(folder)
    row = re.search(r"<tr><td><code>" + re.escape(path) + r"</code></td>.*?</tr>", html).group(0)
    assert '<td class="edge">' in row and "at lower bound" in row
    others = [re.search(r"<tr><td><code>" + re.escape(p) + r"</code></td>.*?</tr>", html).group(0) for p in rr.NAMES[1:]]
    assert not any("bound</span>" in r for r in others)   # the stored at_bound is the study's word
