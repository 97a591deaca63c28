"""The Python API: what the command line does, as functions a notebook calls (docs/API.md).

    import workbench
    r = workbench.simulate(catenary="en50318-2002", pantograph="cx", speed_kmh=300)
    r.statistics            # pandas DataFrame, one row per pantograph
    r.plot()                # plotly figure of the contact force and the uplift
    s = workbench.run_study({"schema": 1, "kind": "oat", ...}, store="results/store")
    s.runs, s.summary, s.report()

Models are given as preset names, YAML files, mappings or the schema objects themselves
(``workbench.load_preset``, ``workbench.Case``, ...); every one is validated as a YAML file is.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd

from .config import ConfigError, build_case, load_component, preset_names
from .config.convert import register_pantograph_model  # noqa: F401 (the API's names)
from .config.schema import Case, Catenary, Pantograph
from .engine import solvers
from .engine.job import Job
from .realisations import CONFIDENCE
from .results import StudyResult, load_results, result_for  # noqa: F401 (the API's names)
from .statics import ELASTICITY_SPEEDS_KMH, ComponentRef, component, elasticity, stitch_calibrate  # noqa: F401




def load_preset(kind: str, name: str) -> Catenary | Pantograph:
    """A shipped preset (``kind`` 'catenary' or 'pantograph') as a validated schema object, to
    change in Python and pass to ``simulate`` (``p.head.mass = 7.0`` is validated on assignment)."""
    models = {"catenary": Catenary, "pantograph": Pantograph}
    if kind not in models:
        raise ConfigError(f"load_preset: kind '{kind}': allowed: catenary, pantograph")
    if name not in preset_names(kind):
        raise ConfigError(f"load_preset: {kind} '{name}' is not a preset; presets: {', '.join(preset_names(kind))}")
    data, source = load_component(kind, name)
    from .config.load import validate

    return validate(models[kind], data, source, f"{kind}.")


@dataclass
class SimulationResult:
    """One run: ``statistics`` (one row per pantograph, 0 = leading), ``history`` (time series in
    long form: pantograph, t [s], x [m], force and force_filtered [N], uplift [m]), ``warnings``
    ({code, message}), ``info`` (solver health), ``case`` (the resolved model)."""

    case: Case
    statistics: pd.DataFrame
    history: pd.DataFrame
    warnings: list[dict]
    info: dict
    wall_s: float
    simulated_s: float
    support_x: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    window_x: tuple[float, float] = (0.0, 0.0)
    # operation.realisations > 1: every realisation's statistics (columns realisation, pantograph,
    # outputs) and, per pantograph, each statistic's interval ({mean, std, ci95, low, high, n});
    # ``statistics`` then holds the means and ``history`` realisation 0
    realisations: pd.DataFrame | None = None
    intervals: list[dict] | None = None

    def en50367(self) -> list[dict]:
        """EN 50367 verdict of each pantograph: {"pass", "failures"}."""
        from .standards import en50367_verdict

        v = self.case.operation.speed_kmh
        return [dict(zip(("pass", "failures"), en50367_verdict(row, v)))
                for row in self.statistics.to_dict("records")]

    def as_json(self) -> dict:
        """The ``simulate --json`` object: issue 2's pantographs, wall_s, simulated_s; issue 11's
        warnings, unconverged_steps, max_active_set_iterations and en50367 per pantograph; the
        catenary's wave figures at this speed and the steady arm's room (workbench/plausibility.py;
        null for a rigid catenary); with ``operation.realisations`` > 1, ``pantographs`` holds the
        means and ``realisations`` the count, each statistic's 95 % interval per pantograph and
        every realisation's statistics."""
        from .plausibility import steady_arm_uplift, wave_figures

        stats = self.statistics.to_dict("records")
        fig = wave_figures(self.case.catenary, [self.case.operation.speed_kmh])
        out = {"pantographs": stats, "wall_s": self.wall_s,
               "simulated_s": self.simulated_s, "warnings": list(self.warnings),
               "unconverged_steps": int(self.info.get("unconverged_steps", 0)),
               "max_active_set_iterations": int(self.info.get("max_active_set_iterations", 0)),
               "en50367": self.en50367(),
               "catenary_figures": None if fig is None else {**{k: v for k, v in fig.items() if k != "by_speed"},
                                                             **fig["by_speed"][0]},
               "steady_arm": steady_arm_uplift(self.case, {"pantographs": stats})}
        if self.realisations is not None:
            r = self.realisations
            out["realisations"] = {"count": int(r["realisation"].nunique()), "confidence": CONFIDENCE,
                                   "intervals": self.intervals,
                                   "samples": [g.drop(columns="realisation").to_dict("records")
                                               for _, g in r.groupby("realisation", sort=True)]}
        return out

    def plot(self):
        """plotly Figure: raw and 0-20 Hz contact force and contact-point uplift against position,
        supports dotted, the analysis section shaded (the report's figure, in the reports' theme)."""
        from .report.common import history_figure
        from .report.load import History

        if self.history.empty:
            raise ConfigError("plot: this result was run without its history (run_simulation(case, history=True))")

        P = int(self.history["pantograph"].max()) + 1
        arrays = {k: np.vstack([self.history.loc[self.history.pantograph == p, k].to_numpy() for p in range(P)])
                  for k in ("x", "force", "force_filtered", "uplift")}
        arrays["t"] = self.history.loc[self.history.pantograph == 0, "t"].to_numpy()
        arrays["support_x"] = np.asarray(self.support_x)
        arrays["window_x"] = np.asarray(self.window_x)
        v = self.case.operation.speed_kmh
        title = f"{self.case.catenary.name} + {self.case.pantograph.name} at {v:g} km/h"
        from .report.style import themed

        fig, _ = history_figure([(f"{v:g} km/h", History(v, Path("."), arrays), "#0072B2", "solid")], title)
        return themed(fig)


def simulate(catenary: ComponentRef = "en50318-2002", pantograph: ComponentRef = "en50318-2002",
             speed_kmh: float = 300.0, *, pantographs: int = 1, spacing: float | None = None,
             solver: str | None = None, overrides: Mapping[str, Any] | None = None) -> SimulationResult:
    """One run, as ``python -m workbench simulate`` (``overrides``: dotted path -> value, as
    ``--set``; ``solver``: a registered ``solver.kind``, ``workbench.engine.solvers.kinds()``: 'fe'
    (default; a rigid catenary always runs on modes), 'modal', or one a plugin registered)."""
    case = simulation_case(catenary, pantograph, speed_kmh, pantographs=pantographs, spacing=spacing,
                           solver=solver, overrides=overrides)
    return simulate_case(case)


def simulation_case(catenary: ComponentRef, pantograph: ComponentRef, speed_kmh: float, *, pantographs: int = 1,
                    spacing: float | None = None, solver: str | None = None,
                    overrides: Mapping[str, Any] | None = None, source: str = "workbench.simulate") -> Case:
    """The validated case of a ``simulate`` call (the command line builds its case here too)."""
    cat = component(catenary)
    ov = dict(overrides or {})
    if solver is not None:
        ov["solver.kind"] = solver
    elif load_component("catenary", cat)[0].get("kind") == "rigid":
        ov.setdefault("solver.kind", "modal")
    return build_case(cat, component(pantograph), speed_kmh, pantograph_count=pantographs, spacing=spacing,
                      overrides=ov, source=source)


def run_simulation(case: Case | Mapping, history: bool = True) -> SimulationResult:
    """Run a case (a ``Case`` a user built or changed, or its mapping: validated here, once);
    ``history=False`` skips the time series (the command line's table and JSON need none).
    ``operation.realisations: N`` runs N realisations of the random inputs
    (workbench/realisations.py): the statistics are their means, ``intervals`` the 95 % intervals."""
    from .config.load import validate as _validate

    # a Case changed in Python was checked field by field on assignment; its cross-field rules
    # (the analysis window on the line, ...) are checked here, with the mapping's, once
    case = _validate(Case, case.model_dump() if isinstance(case, Case) else case, "run_simulation")
    return simulate_case(case, history)


def simulate_case(case: Case, history: bool = True) -> SimulationResult:
    """``run_simulation`` of a case validated as a whole (``simulation_case``'s, the command
    line's): run as it is, not validated again."""
    jobs = _realisation_jobs(case)
    solvers.warm_up(jobs[0].case)
    res = solvers.run_case(jobs[0], histories=history)
    stats = pd.DataFrame(res["pantographs"])
    stats.index.name = "pantograph"
    out = SimulationResult(case, stats, pd.DataFrame(), list(res.get("warnings", [])), dict(res.get("info", {})),
                           float(res["wall_s"]), float(res["simulated_s"]))
    if len(jobs) > 1:
        _add_realisations(out, res, solvers.run_jobs(jobs[1:]))
    if history:
        h = res["histories"]
        P = np.asarray(h["force"]).shape[0]
        t = np.asarray(h["t"])
        out.history = pd.DataFrame({
            "pantograph": np.repeat(np.arange(P), t.size), "t": np.tile(t, P),
            **{k: np.asarray(h[k]).reshape(P, -1).ravel() for k in ("x", "force", "force_filtered", "uplift")}})
        out.support_x = np.asarray(h["support_x"])
        out.window_x = tuple(np.asarray(h["window_x"], float).ravel()[:2])
    return out


def _realisation_jobs(case: Case) -> list[Job]:
    """The jobs of a case's realisations: the case itself for one, else each realisation's case
    (its own seeds) validated once."""
    from .realisations import expand

    data = case.model_dump(mode="json")
    cases = expand(data)
    if case.operation.realisations > 1 and len(cases) == 1:
        raise ConfigError(f"operation.realisations: {case.operation.realisations}, but the case has no random "
                          "input (a catenary.irregularity or pantograph.base_motion component of kind random): "
                          "every realisation would be the same run; leave it at 1")
    version = f"simulate:{solvers.SOLVER_VERSION}"
    if len(cases) == 1:
        return [Job.of(case, version, cases[0])]
    return [Job.of(Case.model_validate(c), version, c) for c in cases]


def _add_realisations(out: SimulationResult, first: dict, rest: list[dict]) -> None:
    """Means, intervals and merged warnings of the realisations ``first`` + ``rest`` into ``out``."""
    from .realisations import merge_warnings, summarise

    results = [first, *rest]
    samples = [r["pantographs"] for r in results]
    means, out.intervals = summarise(samples, list(samples[0][0]))
    out.statistics = pd.DataFrame(means)
    out.statistics.index.name = "pantograph"
    out.realisations = pd.DataFrame([{"realisation": r, "pantograph": j, **s}
                                     for r, pans in enumerate(samples) for j, s in enumerate(pans)])
    out.wall_s = float(sum(r["wall_s"] for r in results))
    out.info = {**out.info, "unconverged_steps": int(sum(r.get("info", {}).get("unconverged_steps", 0) for r in results)),
                "max_active_set_iterations": int(max(r.get("info", {}).get("max_active_set_iterations", 0)
                                                     for r in results))}
    out.warnings = merge_warnings([r.get("warnings", []) for r in results])


def run_study(study, *, store: str | Path | None = None, results: str | Path = "results",
              jobs: int | None = None, scheduler: str | None = None, progress: bool = False,
              reports: str | Path | None = None, oversubscribe: bool | None = None) -> StudyResult:
    """Run a study given as a YAML path, a mapping (as the file would hold it) or a ``Study``
    object, through the run store, and write results/<study>/ (docs/RESULTS_FORMAT.md)."""
    from .studies.pipeline import prepare
    from .studies.pipeline import run_study as _run

    ctx = prepare(study, jobs=jobs, scheduler=scheduler, store=store, progress=progress,
                  oversubscribe=oversubscribe)
    summary = _run(ctx, results)
    return result_for(summary, Path(results) / summary["study"], Path(reports) if reports is not None else None)


def report(study: "StudyResult | str | Path", out: str | Path | None = None) -> Path:
    """``python -m workbench report``: write the HTML report of a results folder (or of a
    ``run_study`` result) without simulating; ``out`` defaults to reports/<study>.html."""
    from .report import write_report

    if isinstance(study, StudyResult):
        return study.report(out)
    return write_report(study, out)


# --------------------------------------------------------------------------- the other commands
@dataclass
class ValidationResult:
    """``python -m workbench validate``: ``passed``, ``table`` (speed_kmh, quantity, value, low,
    high, unit, ok: one row per quantity and speed) and ``as_json()`` (the ``--json`` object)."""

    data: dict

    @property
    def passed(self) -> bool:
        return bool(self.data["passed"])

    @property
    def table(self) -> pd.DataFrame:
        from .outputs import unit

        return pd.DataFrame([{"speed_kmh": float(v), "quantity": k, "value": r["value"], "low": r["range"][0],
                              "high": r["range"][1], "unit": unit(k), "ok": r["ok"]}
                             for v, b in self.data["speeds"].items() for k, r in b["quantities"].items()])

    def as_json(self) -> dict:
        return self.data


def validate(case: str = "en50318-2002", *, solver: str = "fe", modes: int | None = None,
             cutoff_hz: float | None = None, overrides: Mapping[str, Any] | None = None) -> ValidationResult:
    """A reference case (``workbench.validation.CASES``) run at each of its speeds and compared
    with its acceptance ranges, as ``python -m workbench validate``."""
    from .validation import CASES, compare

    if case not in CASES:
        raise ConfigError(f"validate: unknown case '{case}'; known: {', '.join(CASES)}")
    ref = CASES[case]
    ov = {**dict(overrides or {}), "solver.kind": solver}
    if modes is not None:
        ov["solver.modes"] = modes
    if cutoff_hz is not None:
        ov["solver.cutoff_hz"] = cutoff_hz
    out = {"case": case, "solver": solver, "overrides": dict(ov), "speeds": {}, "passed": True}
    for speed, ranges in ref["ranges"].items():
        res = simulate_case(simulation_case(ref["catenary"], ref["pantograph"], speed, overrides=ov,
                                            source="validate"), history=False)
        rows = compare(res.as_json()["pantographs"][0], ranges)
        ok = all(r["ok"] for r in rows.values())
        out["speeds"][str(speed)] = {"quantities": rows, "passed": ok, "wall_s": res.wall_s}
        out["passed"] &= ok
    from .outputs import OUTPUTS, units_map

    quantities = {k for block in out["speeds"].values() for k in block["quantities"]}
    # each quantity's value and range are in its output's unit (workbench/outputs.py)
    out["units"] = units_map(out, {k: OUTPUTS[k].unit for k in quantities if k in OUTPUTS})
    return ValidationResult(out)


def presets(kind: str | None = None) -> pd.DataFrame:
    """``python -m workbench presets``: kind, name, source and the values each file marks uncertain."""
    from dataclasses import asdict

    from .catalogue import presets as _presets

    if kind not in (None, "catenary", "pantograph"):
        raise ConfigError(f"presets: kind '{kind}': allowed: catenary, pantograph (or None for both)")
    return pd.DataFrame([asdict(p) for p in _presets() if kind in (None, p.kind)])


def param_rows(catenary: ComponentRef | None = None, pantograph: ComponentRef | None = None,
               sections: tuple[str, ...] | None = None) -> list:
    """The rows of ``params``: every dotted path (``catalogue.Param``), with the values of the named
    components (the rows of the other component left out)."""
    from .catalogue import params as _params

    case = None
    if catenary is not None or pantograph is not None:
        # the values a run of these components would use (any speed: only operation.speed_kmh depends on it)
        case = simulation_case(catenary or "en50318-2002", pantograph or "en50318-2002", 100.0,
                               source="params").model_dump(mode="json")
    rows = _params(case, tuple(sections)) if sections else _params(case)
    if case is not None:   # only the sections the user named come from their components
        named = {s for s, given in (("catenary", catenary), ("pantograph", pantograph)) if given is not None}
        rows = [r for r in rows if r.path.split(".")[0] not in {"catenary", "pantograph"} - named]
    return rows


def params(catenary: ComponentRef | None = None, pantograph: ComponentRef | None = None,
           sections: tuple[str, ...] | None = None) -> pd.DataFrame:
    """``python -m workbench params``: path, unit, range, kind, value, variable (a study may vary
    it), description of every parameter path, with the values of the named components."""
    from dataclasses import asdict

    return pd.DataFrame([asdict(r) for r in param_rows(catenary, pantograph, sections)])


def store_info(store: str | Path | None = None) -> dict:
    """``python -m workbench store info``: runs, failed, histories, bytes, versions and claims of the
    run store (default results/store or $WORKBENCH_STORE)."""
    from .engine.store import FileStore

    return FileStore(store).info()


# --------------------------------------------------------------------------- catenary statics
