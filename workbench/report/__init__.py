"""HTML reports of a study's results folder (``docs/REPORTS.md``).

``write_report(results_dir, out)`` reads ``results/<study>/`` (never simulates) and writes one
self-contained HTML page with plotly.js embedded once.  Sections: headline, model,
provenance, failed runs and warnings, nominal statistics with EN 50367 verdicts, nominal contact-force histories, then
the sections of the study's kind (one module each, named by the kind's entry in ``workbench/study_kinds.py``).
"""
from __future__ import annotations

import sys
import types
from pathlib import Path

from . import next_steps, statics, trust
from .. import study_kinds
from .common import histories_section, model_section, provenance_section, statistics_section
from .html import Note, Page, Section
from ..standards import FAIL, PASS, en50367_checks, overall
from .load import Results, load_results, speed_label
from .style import SpeedColours

__all__ = ["Results", "default_output", "kind_sections", "load_results", "render_report", "write_report"]

def kind_sections(res: Results, colours: SpeedColours | None = None) -> list[Section]:
    """The report sections of the study's kind (its registry entry); for a kind not registered in
    this process, one section saying so."""
    kind = study_kinds.find(res.kind)
    if kind is None:
        s = Section("kind", f"{res.kind} results")
        s.add(Note(f"No report sections for study kind '{res.kind}' (registered: {', '.join(study_kinds.names())}; "
                   "a kind from outside the package is registered by importing its module: "
                   "WORKBENCH_PLUGINS=my_kind.py names it for every process).", "warn"))
        return [s]
    colours = colours if colours is not None else SpeedColours(res.speeds)
    return [fn(res, colours) for fn in kind.report_sections()]


FAIL_LINE = "nominal design FAILS EN 50367"   # the study layer's headline line (pipeline.nominal_checks)


def verdict_notes(res: Results) -> list[Note]:
    """The nominal design's EN 50367 verdict for the top of the page: summary.json
    ``nominal_checks`` (the study layer's verdict, with its reasons), else the report's own
    verdict on the nominal statistics (``workbench/standards.py``); nothing for a test function."""
    checks = res.summary.get("nominal_checks")
    passed, notes = [], []
    if isinstance(checks, dict) and checks:
        for key, node in sorted(checks.items(), key=lambda kv: _speed(kv[0])):
            node = node if isinstance(node, dict) else {}
            where = speed_label(_speed(key))
            if node.get("failed"):
                notes.append(Note(f"Nominal design at {where}: its run failed ({node['failed']}), so it has no "
                                  "EN 50367 verdict.", "bad"))
                continue
            ver = node.get("en50367")
            if not isinstance(ver, list) or not ver:
                continue
            bad = [(j, v.get("failures") or []) for j, v in enumerate(ver) if isinstance(v, dict) and not v.get("pass")]
            if bad:
                why = "; ".join((f"pantograph {j}: " if len(ver) > 1 else "") + ("; ".join(f) or "fails")
                                for j, f in bad)
                notes.append(Note(f"Nominal design FAILS EN 50367 at {where}: {why}.", "bad"))
            else:
                passed.append(where)
        source = ""
    else:
        for v in res.speeds:
            stats = res.nominal_stats(v)
            if not stats or not any(k in st for st in stats for k in ("mean", "std")):
                continue
            judged = [(j, en50367_checks(st, v)) for j, st in enumerate(stats)]
            bad = [(j, vs) for j, vs in judged if overall(vs) == FAIL]
            if bad:
                why = "; ".join((f"pantograph {j}: " if len(stats) > 1 else "")
                                + ", ".join(x.criterion for x in vs if x.verdict == FAIL) for j, vs in bad)
                notes.append(Note(f"Nominal design FAILS EN 50367 at {speed_label(v)}: {why} "
                                  "(judged from the nominal statistics).", "bad"))
            elif any(overall(vs) == PASS for _, vs in judged):
                passed.append(speed_label(v))
        source = " (judged from the nominal statistics)"
    if passed:
        notes.insert(0, Note(f"Nominal design passes EN 50367 at {', '.join(passed)}{source}.", "good"))
    return notes


def _speed(key) -> float:
    try:
        return float(key)
    except (TypeError, ValueError):
        return float("nan")


def build_page(res: Results) -> Page:
    colours = SpeedColours(res.speeds)
    prov = res.summary.get("provenance") or {}
    meta = " · ".join(x for x in [
        f"study kind '{res.kind}'",
        ", ".join(speed_label(v) for v in res.speeds),
        f"created {prov['created']}" if isinstance(prov, dict) and prov.get("created") else "",
        f"results: {res.path}",
    ] if x)
    headline = str(res.summary.get("headline") or "").strip()
    banner = verdict_notes(res)
    if any(n.level == "bad" and "FAILS" in n.text for n in banner):   # said in the banner, with its reasons
        headline = "\n".join(line for line in headline.splitlines() if not line.startswith(FAIL_LINE))
    kind = study_kinds.find(res.kind)
    page = Page(f"{res.study} — {kind.title if kind else res.kind + ' study'}", headline, meta)
    page.banner = banner
    if not res.summary.get("headline"):
        page.headline = "summary.json has no headline."
    sections = kind_sections(res, colours)
    has_case = res.nominal_case() is not None
    page.add(trust.section(res))
    todo = next_steps.section(res)
    if todo is not None:
        page.add(todo)
    for sec in sections:
        page.add(sec)
    page.add(statistics_section(res))
    if has_case or res.nominal:   # optimise and recommend draw the nominal with the optimum
        drawn = tuple(v for v in res.nominal if v in res.optimum) if kind and kind.optimum_histories else ()
        page.add(histories_section(res, colours, drawn))
    st = statics.section(res)
    if st is not None:
        page.add(st)
    page.add(model_section(res))
    page.add(provenance_section(res))
    return page


def render_report(res: Results, plotly_js: str | None = None) -> str:
    return build_page(res).render(plotly_js)


def default_output(res: Results) -> Path:
    return Path("reports") / f"{res.study}.html"


def write_report(results_dir: str | Path, out: str | Path | None = None) -> Path:
    """Read ``results_dir`` and write its report (default ``reports/<study>.html``); returns the path."""
    res = load_results(results_dir)
    path = Path(out) if out is not None else default_output(res)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(render_report(res), encoding="utf-8")
    tmp.replace(path)
    return path


class _ReportModule(types.ModuleType):
    """``workbench.report`` is this package (``workbench.report.write_report``, ...) and, called,
    the API's ``report`` function: ``workbench.report(results_dir_or_study_result, out=None)``."""

    def __call__(self, study, out: str | Path | None = None) -> Path:
        if hasattr(study, "report"):      # a ``run_study`` result (workbench.results.StudyResult)
            return study.report(out)
        return write_report(study, out)


sys.modules[__name__].__class__ = _ReportModule
