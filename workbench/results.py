"""A finished study as an object (docs/API.md, "Studies"): one class per kind, each table of its
``summary.json`` as a tidy DataFrame (one row per observation, units in a ``unit`` column or the
schema's), and ``plot()`` / ``figures()``: the figures of the kind's report section, in the
reports' theme (they are built by ``workbench/report/<kind>.py`` from the same folder).

``workbench.run_study`` returns one; ``workbench.load_results("results/<study>")`` opens a
folder written earlier (by the command line or a notebook).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from .config import ConfigError
from .outputs import parameter_unit, unit as output_unit


def _speeds(block: dict) -> list[tuple[float | None, str, dict]]:
    """(speed in km/h or None for 'all', key, block) of a ``{"<kmh>": ...}`` mapping, by speed."""
    out = []
    for key, node in (block or {}).items():
        try:
            v = float(key)
        except (TypeError, ValueError):
            v = None
        out.append((v, key, node))
    return sorted(out, key=lambda t: (t[0] is None, t[0] or 0.0))


def _frame(rows: list[dict], columns: list[str]) -> pd.DataFrame:
    """A DataFrame of ``rows`` with ``columns`` first (in that order) even when ``rows`` is empty."""
    df = pd.DataFrame(rows)
    if df.empty:
        return pd.DataFrame(columns=columns)
    return df[[c for c in columns if c in df] + [c for c in df if c not in columns]]


@dataclass
class StudyResult:
    """A finished study: ``summary`` (summary.json), ``runs`` (runs.parquet), ``folder``
    (results/<study>/), ``exit_status`` (0, or 3 for a sensitivity study with failed runs),
    ``parameters`` and ``nominal`` as DataFrames, ``report()``, ``figures()`` and ``plot()``."""

    summary: dict
    folder: Path
    reports: Path | None = None

    # ---------------------------------------------------------------- every kind
    @property
    def name(self) -> str:
        return str(self.summary["study"])

    @property
    def kind(self) -> str:
        return str(self.summary["kind"])

    @property
    def runs(self) -> pd.DataFrame:
        return pd.read_parquet(self.folder / "runs.parquet")

    @property
    def headline(self) -> str:
        return self.summary["headline"]

    @property
    def exit_status(self) -> int:
        from .study_kinds import find

        kind = find(self.kind)   # a kind not registered in this process: no exit status of its own
        return kind.failed_exit_status(self.summary["failed_runs"]["count"]) if kind is not None else 0

    @property
    def result(self) -> dict:
        """summary.json ``result``: the kind's nested block (the DataFrames below are read from it)."""
        return self.summary.get("result") or {}

    @property
    def objective(self) -> str:
        return str((self.summary.get("objective") or {}).get("output", "std"))

    @property
    def parameters(self) -> pd.DataFrame:
        """One row per studied parameter: path, nominal, lower, upper, unit (the schema's)."""
        rows = [{"path": p["path"], "nominal": p.get("nominal"),
                 "lower": (p.get("bounds") or [None, None])[0], "upper": (p.get("bounds") or [None, None])[1],
                 "unit": parameter_unit(p["path"])} for p in self.summary.get("parameters") or []]
        return _frame(rows, ["path", "nominal", "lower", "upper", "unit"])

    @property
    def nominal(self) -> pd.DataFrame:
        """The nominal design's statistics: one row per speed and pantograph (summary ``nominal``);
        with several realisations each statistic's 95 % half-width in ``<statistic>_ci95``."""
        rows = []
        intervals = self.summary.get("nominal_intervals") or {}
        for v, key, pans in _speeds(self.summary.get("nominal") or {}):
            pans = [pans] if isinstance(pans, dict) else pans or []
            for j, st in enumerate(pans):
                ivs = intervals.get(key) or []
                ci = (ivs[j] or {}) if j < len(ivs) else {}
                rows.append({"speed_kmh": v, "pantograph": j, **st,
                             **{f"{k}_ci95": c.get("ci95") for k, c in ci.items() if isinstance(c, dict)}})
        return _frame(rows, ["speed_kmh", "pantograph"])

    def report(self, path: str | Path | None = None) -> Path:
        """Write the HTML report (default: <reports>/<study>.html) and return its path."""
        from .report import write_report

        out = Path(path) if path is not None else (self.reports or self.folder.parent.parent / "reports") / \
            f"{self.summary['study']}.html"
        return write_report(self.folder, out)

    def figures(self) -> list:
        """Every figure of this kind's report section (plotly Figures, in the reports' theme)."""
        from .report import kind_sections, load_results as _load
        from .report.html import Plot, Section
        from .report.style import themed

        res = _load(self.folder)
        out: list = []

        def walk(part):
            if isinstance(part, Plot):
                out.append(themed(part.fig))
            elif isinstance(part, Section):
                for p in part.parts:
                    walk(p)
        from .study_kinds import find

        if find(self.kind) is not None:   # a kind not registered here has no figures
            for sec in kind_sections(res):
                walk(sec)
        return out

    def plot(self, index: int = 0):
        """The kind's main figure (the first of ``figures()``): OAT the tornado at the first speed,
        local the Δ bars, Morris the μ*–σ plane, Sobol' the S1/ST bars, optimise the search's
        progress, recommend the cost per speed, pareto the front."""
        figs = self.figures()
        if not figs:
            raise ConfigError(f"{self.folder}: this {self.kind} study has no figure (its report section is empty)")
        if not -len(figs) <= index < len(figs):
            raise ConfigError(f"plot: index {index}: this study has {len(figs)} figures (0..{len(figs) - 1})")
        return figs[index]


# --------------------------------------------------------------------------- sensitivity kinds
class OATResult(StudyResult):
    """One-at-a-time: ``changes`` (every step of every parameter at every speed, each output) and
    ``ranking`` (per speed, parameters by the largest |change| of the objective)."""

    @property
    def changes(self) -> pd.DataFrame:
        """speed_kmh, parameter, step (relative), value (the parameter's), output, nominal,
        result, change, change_pct, unit; with realisations ``change_ci95`` (paired 95 %
        half-width) and ``change_ci95_unpaired``."""
        rows = []
        for v, key, node in _speeds(self.result.get("speeds")):
            nom = node.get("nominal") or {}
            for par, steps in (node.get("parameters") or {}).items():
                for step, cell in steps.items():
                    for o, y in (cell.get("outputs") or {}).items():
                        row = {"speed_kmh": v, "parameter": par, "step": float(step), "value": cell.get("value"),
                               "output": o, "nominal": nom.get(o), "result": y,
                               "change": (cell.get("change") or {}).get(o),
                               "change_pct": (cell.get("change_pct") or {}).get(o), "unit": output_unit(o)}
                        for k in ("change_ci95", "change_ci95_unpaired"):
                            if k in cell:
                                row[k] = (cell[k] or {}).get(o)
                        rows.append(row)
        return _frame(rows, ["speed_kmh", "parameter", "step", "value", "output", "nominal", "result", "change",
                             "change_pct", "change_ci95", "unit"])

    @property
    def ranking(self) -> pd.DataFrame:
        """speed_kmh, rank (1 = largest), parameter, max_abs_change (objective's unit),
        change_pct_at_max, step_at_max, failed_steps."""
        rows = [{"speed_kmh": v, "rank": i + 1, "parameter": e.get("path"), **{k: x for k, x in e.items() if k != "path"}}
                for v, _, node in _speeds(self.result.get("speeds"))
                for i, e in enumerate(node.get("ranking") or [])]
        return _frame(rows, ["speed_kmh", "rank", "parameter", "max_abs_change", "change_pct_at_max", "step_at_max"])


def _path_ranking(res: StudyResult) -> pd.DataFrame:
    """speed_kmh, rank, parameter: a study's ranking of the objective (local, Morris, Sobol')."""
    rows = [{"speed_kmh": v, "rank": i + 1, "parameter": e if isinstance(e, str) else e.get("path")}
            for v, _, node in _speeds(res.result.get("speeds")) for i, e in enumerate(node.get("ranking") or [])]
    return _frame(rows, ["speed_kmh", "rank", "parameter"])


class LocalResult(StudyResult):
    """Local (±step) sensitivities: ``sensitivities`` and ``ranking`` (by |elasticity|)."""

    @property
    def sensitivities(self) -> pd.DataFrame:
        """speed_kmh, parameter, output, sensitivity (output unit per parameter unit), elasticity
        (dimensionless), delta_minus, delta_plus (output unit), unit; with realisations the
        ``*_ci95`` half-widths."""
        rows = [{"speed_kmh": v, "parameter": par, "output": o, **cell, "unit": output_unit(o),
                 "parameter_unit": parameter_unit(par)}
                for v, _, node in _speeds(self.result.get("speeds"))
                for par, outs in (node.get("parameters") or {}).items()
                for o, cell in outs.items()]
        return _frame(rows, ["speed_kmh", "parameter", "output", "sensitivity", "elasticity", "delta_minus",
                             "delta_plus", "unit", "parameter_unit"])

    ranking = property(lambda self: _path_ranking(self))


class _IndexResult(StudyResult):
    """Morris and Sobol': per speed and output, lists of indices in the parameters' order."""

    KEYS: tuple[str, ...] = ()

    @property
    def indices(self) -> pd.DataFrame:
        paths = [p["path"] for p in self.summary.get("parameters") or []]
        rows = []
        for v, _, node in _speeds(self.result.get("speeds")):
            for o, block in node.items():
                if not isinstance(block, dict) or not all(k in block for k in self.KEYS):
                    continue          # not an output's indices (the convergence series, the ranking)
                for i, par in enumerate(paths):
                    row = {"speed_kmh": v, "output": o, "parameter": par}
                    for k in self.KEYS:
                        vals = block.get(k)
                        row[k] = vals[i] if isinstance(vals, list) and i < len(vals) else None
                    rows.append(self._extra(row, o))
        return _frame(rows, ["speed_kmh", "output", "parameter", *self.KEYS])

    def _extra(self, row: dict, output: str) -> dict:
        return row

    ranking = property(lambda self: _path_ranking(self))


class MorrisResult(_IndexResult):
    """Morris screening: ``indices`` (μ, μ*, its 95 % half-width, σ; the output's unit) and
    ``ranking`` (by μ*)."""

    KEYS = ("mu_star", "mu_star_conf", "mu", "sigma")

    def _extra(self, row: dict, output: str) -> dict:
        return {**row, "unit": output_unit(output)}


class SobolResult(_IndexResult):
    """Sobol' indices (dimensionless): ``indices`` with S1 and ST, their 95 % half-widths
    (``*_conf``) and intervals (``*_low``, ``*_high``), ``convergence`` (the indices against the
    sample size n) and ``ranking`` (by ST)."""

    KEYS = ("S1", "S1_conf", "ST", "ST_conf")

    def _extra(self, row: dict, output: str) -> dict:
        for k in ("S1", "ST"):
            x, c = row.get(k), row.get(f"{k}_conf")
            ok = isinstance(x, (int, float)) and isinstance(c, (int, float))
            row[f"{k}_low"], row[f"{k}_high"] = (x - c, x + c) if ok else (None, None)
        return row

    @property
    def convergence(self) -> pd.DataFrame:
        """speed_kmh, output, n (base samples), parameter, S1, ST."""
        paths = [p["path"] for p in self.summary.get("parameters") or []]
        rows = []
        for v, _, node in _speeds(self.result.get("speeds")):
            conv = node.get("convergence") or {}
            out = next((o for o, b in node.items() if isinstance(b, dict) and "ST_conf" in b), self.objective)
            for k, n in enumerate(conv.get("n") or []):
                for i, par in enumerate(paths):
                    rows.append({"speed_kmh": v, "output": out, "n": n, "parameter": par,
                                 "S1": conv["S1"][k][i], "ST": conv["ST"][k][i]})
        return _frame(rows, ["speed_kmh", "output", "n", "parameter", "S1", "ST"])


# --------------------------------------------------------------------------- design kinds
def _optimum_rows(targets: dict) -> list[dict]:
    rows = []
    for v, key, t in _speeds(targets):
        opt = t.get("optimum") or {}
        rows.append({"target": key, "speed_kmh": v, "objective": opt.get("objective"),
                     "nominal_objective": (t.get("nominal") or {}).get("objective"),
                     "improvement_pct": t.get("improvement_pct"), "feasible": opt.get("feasible"),
                     "at_bound": sorted((opt.get("at_bound") or {}).items()), **(opt.get("values") or {})})
    return rows


class _DesignResult(StudyResult):
    def _targets(self) -> dict:
        raise NotImplementedError

    @property
    def optima(self) -> pd.DataFrame:
        """One row per optimisation target ("<kmh>", or "all" for a worst/mean/weighted study):
        target, speed_kmh, objective (the objective's unit), nominal_objective, improvement_pct,
        feasible, at_bound ([(path, side)]), then one column per parameter (the schema's unit)."""
        return _frame(_optimum_rows(self._targets()), ["target", "speed_kmh", "objective", "nominal_objective",
                                                       "improvement_pct", "feasible", "at_bound"]).set_index("target")

    @property
    def optimum_outputs(self) -> pd.DataFrame:
        """Every output of each target's optimum: target, speed_kmh, output, value, unit."""
        rows = [{"target": key, "speed_kmh": float(s), "output": o, "value": y, "unit": output_unit(o)}
                for _, key, t in _speeds(self._targets())
                for s, outs in ((t.get("optimum") or {}).get("outputs") or {}).items() for o, y in outs.items()]
        return _frame(rows, ["target", "speed_kmh", "output", "value", "unit"])

    @property
    def history(self) -> pd.DataFrame:
        """The genetic algorithm's progress per target: target, generation, best_objective, ..."""
        rows = [{"target": key, **h} for _, key, t in _speeds(self._targets())
                for h in ((t.get("ga") or {}).get("history") or [])]
        return _frame(rows, ["target", "generation", "best_objective"])


class OptimiseResult(_DesignResult):
    """Optimisation: ``optima`` (one row per target), ``optimum_outputs``, ``history``,
    ``optimum`` (the only target's optimum block) and ``best_params`` ({path: value}; with one
    target per speed, {target: {path: value}})."""

    def _targets(self) -> dict:
        return self.result.get("targets") or {}

    @property
    def optimum(self) -> dict:
        """The optimum block of summary.json (values, objective, feasible, violations, outputs,
        at_bound, beyond_bound); with several targets a mapping target -> block."""
        t = self._targets()
        blocks = {k: v.get("optimum") or {} for k, v in t.items()}
        return next(iter(blocks.values())) if len(blocks) == 1 else blocks

    @property
    def best_params(self) -> dict:
        t = self._targets()
        values = {k: dict((v.get("optimum") or {}).get("values") or {}) for k, v in t.items()}
        return next(iter(values.values())) if len(values) == 1 else values


class RecommendResult(_DesignResult):
    """Recommendation: ``best_params`` (the recommended setting), ``costs`` (per speed: the
    objective at nominal, optimum and recommended, and the cost of the recommendation), ``optima``
    (each speed's own optimum) and ``sensitivity`` (cost of each candidate value)."""

    def _targets(self) -> dict:
        return self.result.get("optima") or {}

    @property
    def best_params(self) -> dict:
        return dict(self.result.get("recommended") or {})

    optimum = best_params

    @property
    def costs(self) -> pd.DataFrame:
        """speed_kmh, nominal, optimum, recommended (the objective's unit), cost (same unit), cost_pct,
        change_vs_nominal_pct, feasible."""
        rows = [{"speed_kmh": v, **{k: x for k, x in node.items() if k != "violations"}}
                for v, _, node in _speeds(self.result.get("speeds"))]
        return _frame(rows, ["speed_kmh", "nominal", "optimum", "recommended", "cost", "cost_pct"])

    @property
    def sensitivity(self) -> pd.DataFrame:
        """parameter, candidate, speed_kmh, cost_pct (the recommendation's cost with that value), chosen."""
        rows = [{"parameter": par, "candidate": c, "speed_kmh": float(v), "cost_pct": pct[i],
                 "chosen": c == node.get("chosen")}
                for par, node in (self.result.get("sensitivity") or {}).items()
                for v, pct in (node.get("cost_pct") or {}).items() for i, c in enumerate(node.get("candidates") or [])]
        return _frame(rows, ["parameter", "candidate", "speed_kmh", "cost_pct", "chosen"])


class ParetoResult(StudyResult):
    """Pareto front: ``front`` (one row per non-dominated design: parameters then objectives, named
    by their labels), ``objectives``, ``knee`` (the balanced design's block) and ``knee_params``."""

    @property
    def objectives(self) -> pd.DataFrame:
        return _frame(list(self.result.get("objectives") or []), ["label", "output", "speed", "goal", "pantograph"])

    @property
    def front(self) -> pd.DataFrame:
        labels = [o.get("label") or o.get("output") for o in self.result.get("objectives") or []]
        rows = [{**p.get("parameters", {}), **dict(zip(labels, p.get("objectives") or []))}
                for p in self.result.get("front") or []]
        return _frame(rows, [q["path"] for q in self.summary.get("parameters") or []] + labels)

    @property
    def knee(self) -> dict:
        return dict(self.result.get("knee") or {})

    @property
    def knee_params(self) -> dict:
        return dict(self.knee.get("parameters") or {})


def result_for(summary: dict, folder: Path, reports: Path | None = None) -> StudyResult:
    """The result object of the summary's kind (its registry entry's class; the base class for a
    kind not registered in this process)."""
    from .study_kinds import find

    kind = find(summary.get("kind"))
    return (kind.result_class() if kind is not None else StudyResult)(summary, Path(folder), reports)


def load_results(folder: str | Path, reports: str | Path | None = None) -> StudyResult:
    """The result object of a study's results folder (results/<study>/), as ``run_study`` returns."""
    from .report.load import load_results as _load

    res = _load(folder)   # checks the folder (ConfigError naming it) without simulating
    return result_for(res.summary, Path(folder), Path(reports) if reports is not None else None)
