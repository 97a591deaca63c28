"""The resolved study that kinds work with: parameters, speeds, objective, and
``evaluate(points)`` which runs design points through the store and executors (with the
optional uplift calibration) and records one ``runs.parquet`` row per run and pantograph.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..config import ConfigError
from ..engine.execute import execute
from ..engine.store import RunStore
from .model import load_model
from .spec import Study, checked


@dataclass
class Param:
    index: int
    path: str
    nominal: float | None
    bounds: tuple[float, float] | None
    segments: int
    bits: int


@dataclass
class Point:
    """A design point: parameter values (others at nominal) at one speed, with row tags."""

    values: dict[str, float]
    speed: float
    tags: dict[str, Any] = field(default_factory=dict)
    scenario: str | None = None   # a name of the study's scenarios; None = the study's model


@dataclass
class Eval:
    values: dict[str, float]      # values used (calibrated force included)
    outputs: list[dict]           # one dict of outputs per pantograph, 0 = leading (NaN if failed)
    key: str
    error: str | None = None      # why the run failed (workbench/execute.py); None = a valid run
    warnings: list[dict] = field(default_factory=list)   # workbench/plausibility.py
    # operation.realisations > 1 (workbench/realisations.py): ``outputs`` are the means over the
    # realisations, ``samples[r]`` realisation r's outputs (per pantograph), ``intervals`` each
    # output's 95 % interval per pantograph, ``keys`` the realisations' run keys (``key`` = the first)
    samples: list[list[dict]] | None = None
    intervals: list[dict] | None = None
    keys: list[str] = field(default_factory=list)

    @property
    def failed(self) -> bool:
        return self.error is not None

    def sample(self, pantograph: int, output: str) -> list[float] | None:
        """The realisations' values of one output (None for a single realisation)."""
        return None if self.samples is None else [float(s[pantograph][output]) for s in self.samples]


class Context:
    def __init__(self, study: Study, source: str, base_dir: Path, kind_module, *,
                 store: RunStore, jobs: int = 1, scheduler: str | None = None, progress: bool = True):
        self.study, self.source, self.kind, self.base_dir = study, source, kind_module, base_dir
        self.model = load_model(study, source, base_dir)
        from ..study_kinds import get, joined, kinds

        kind, spec = study.kind, get(study.kind)   # the kind's registry entry
        multi = joined(f"'{k.name}'" for k in kinds() if k.multi_objective)
        design = joined(k.name for k in kinds() if k.design)
        if study.objectives is not None and not spec.multi_objective:
            raise ConfigError(f"{source}: objectives: only for kind {multi}; kind '{kind}' has one objective")
        if spec.multi_objective and not study.objectives:
            raise ConfigError(f"{source}: objectives: kind '{kind}' needs a list of objectives "
                              "(each {output, pantograph, goal, speed})")
        if study.scenarios and not spec.design:
            raise ConfigError(f"{source}: scenarios: only for kinds {design}")
        from .scenarios import scenario_models
        self.scenario_models = scenario_models(self)
        self.options = checked(kind_module.Options, study.options, source, "options.")
        self.store, self.jobs, self.scheduler, self.progress = store, jobs, scheduler, progress
        self.oversubscribe = False   # prepare() sets it from the study or the command line
        self.speeds = list(study.speeds_kmh) or [0.0]
        self.output = study.objective.output or ("std" if self.model.is_simulation else self.model.outputs[0])
        self.outputs = list(study.outputs or [self.output])
        named = [(o.output, f"objectives.{i}.output") for i, o in enumerate(study.objectives or []) if o.output]
        for name, where in [(self.output, "objective.output")] + [(o, "outputs") for o in self.outputs] + named:
            if name not in self.model.outputs:
                raise ConfigError(f"{source}: {where}: '{name}' is not an output; outputs: {', '.join(self.model.outputs)}")
        self.pantograph = study.pantograph_index()
        if not 0 <= self.pantograph < study.pantographs.count:
            raise ConfigError(f"{source}: objective.pantograph: {study.objective.pantograph} outside "
                              f"0..{study.pantographs.count - 1} (pantographs.count = {study.pantographs.count})")
        self.params = []
        for i, p in enumerate(study.parameters):
            bounds = p.bounds
            if bounds is None and not self.model.is_simulation:
                bounds = self.model.default_bounds(p.path)
            try:
                nominal = self.model.nominal(p.path)
            except ConfigError as exc:
                raise ConfigError(f"{source}: parameters.{i}.path: {exc}") from None
            # bounds the study gives (a test function's default domain is not a claim of the user's)
            if p.bounds is not None and nominal is not None and not bounds[0] <= nominal <= bounds[1]:
                raise ConfigError(f"{source}: parameters.{i} ({p.path}): the model's value {nominal:g} lies outside "
                                  f"bounds [{bounds[0]:g}, {bounds[1]:g}]; widen the bounds, or give "
                                  "parameters.nominal inside them")
            self.params.append(Param(i, p.path, nominal, bounds, p.segments, p.bits))
        self.calibration = study.calibration
        if self.calibration is not None:
            if not self.model.is_simulation:
                raise ConfigError(f"{source}: calibration: only for simulation models (mean contact force)")
            try:
                self.model.check_path(self.calibration.path)
            except ConfigError as exc:
                raise ConfigError(f"{source}: calibration.path: {exc}") from None
            for v in self.speeds:
                try:
                    self.calibration.target(v)
                except ConfigError as exc:
                    raise ConfigError(f"{source}: {exc}") from None
        self.realisations = self._realisations()   # before the plan: it counts each point's realisations
        from ..engine.plan import SolverPlan
        self._planned: dict = {}   # (scenario, speed, values) -> the Case the plan costs
        self.solver_plan = SolverPlan(self)
        for name, model in [(None, self.model), *self.scenario_models.items()]:
            if model.is_simulation:
                model.solver_kind = (lambda values, m=model, sc=name: self.solver_plan.kind(m, sc, values))
        if study.objective.realisations != "mean" and not spec.design:
            raise ConfigError(f"{source}: objective.realisations: '{study.objective.realisations}' is for kinds "
                              f"{design}; a sensitivity study analyses the mean")
        self._runner = None
        self.rows: list[dict] = []     # one per (run asked for, pantograph); point = n-th run asked
        self.realisation_rows: list[dict] = []   # realisations > 1: one per (point, realisation, pantograph)
        self.runs = self.hits = 0
        self.session_keys: set[str] = set()   # computed during this study: not "from the store"
        self.calibration_unconverged = 0
        self.failures: dict[str, dict] = {}   # run key -> {speed_kmh, values, error}: failed runs
        self.warned: dict[str, dict] = {}     # run key -> {speed_kmh, values, codes}: runs with warnings

    def _realisations(self) -> int:
        """``operation.realisations`` of the study's model (1 for a test function); refused where
        the model has no random input, since every realisation would be the same run."""
        if not self.model.is_simulation:
            return 1
        from .. import realisations

        nominal = self.model.point_case({}, self.speeds[0])
        n = realisations.count(nominal)
        if n > 1 and not realisations.random_paths(nominal):
            raise ConfigError(f"{self.source}: operation.realisations: {n}, but the model has no random input "
                              "(a catenary.irregularity or pantograph.base_motion component of kind random): "
                              "every realisation would be the same run; leave it at 1")
        return n

    # ------------------------------------------------------------------ helpers
    def require_bounds(self) -> None:
        for p in self.params:
            if p.bounds is None:
                raise ConfigError(f"{self.source}: parameters.{p.index}.bounds: required by kind "
                                  f"'{self.study.kind}' ([lower, upper] in the field's unit)")

    def require_nominal(self) -> None:
        for p in self.params:
            if p.nominal is None:
                raise ConfigError(f"{self.source}: parameters.{p.index}: the model's value of '{p.path}' is "
                                  "null; give parameters.nominal for relative steps")

    def value(self, ev: Eval, output: str | None = None) -> float:
        """The objective (or ``output``) of a design point: the mean over its realisations, or
        with ``objective.realisations: mean_plus_k_std`` that mean plus k standard deviations of the
        realisations (minus, when the goal is to maximise)."""
        name = output or self.output
        mean = float(ev.outputs[self.pantograph][name])
        obj = self.study.objective
        if obj.realisations == "mean" or ev.samples is None or ev.failed:
            return mean
        from ..realisations import interval

        sign = -1.0 if obj.goal == "maximise" else 1.0
        return mean + sign * obj.realisations_k * interval(ev.sample(self.pantograph, name)).std

    @property
    def pantograph_count(self) -> int:
        return self.study.pantographs.count if self.model.is_simulation else 1

    def _failed_outputs(self) -> list[dict]:
        return [dict.fromkeys(self.model.outputs, float("nan")) for _ in range(self.pantograph_count)]

    @property
    def runner(self):
        if self._runner is None:
            self._runner = self.model.runner()
            if self.model.is_simulation:   # a stored run lacking one of these is computed again
                self._runner.needs = frozenset([self.output, *self.outputs,
                                                *(o.output for o in self.study.objectives or [] if o.output)])
        return self._runner

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, points: list[Point], desc: str = "runs", record: bool = True) -> list[Eval]:
        """Run the points (through the store); ``record=False`` keeps them out of runs.parquet."""
        if self.calibration is not None:
            return self._calibrated(points, desc, record)
        return self._evaluate(points, desc, record)

    @property
    def scenarios(self) -> list[tuple[str | None, float]]:
        """[(name, weight)] of the study's scenarios; [(None, 1.0)] (the model alone) without."""
        return [(s.name, s.weight) for s in self.study.scenarios] or [(None, 1.0)]

    def runs_at(self, scenario: str | None, speed: float) -> bool:
        """Whether ``scenario`` is run at ``speed`` (its ``speeds_kmh``; every speed by default)."""
        if scenario is None:
            return True
        sc = next(s for s in self.study.scenarios if s.name == scenario)
        return sc.speeds_kmh is None or any(abs(speed - w) < 1e-9 for w in sc.speeds_kmh)

    def model_for(self, scenario: str | None):
        return self.model if scenario is None else self.scenario_models[scenario]

    def point_case(self, p: Point) -> dict:
        return self.model_for(p.scenario).point_case(p.values, p.speed)

    def point_jobs(self, p: Point) -> list:
        """The jobs of a design point (one per realisation), built once, here on the client."""
        return self.model_for(p.scenario).point_jobs(p.values, p.speed, self.runner.version)

    def planned_case(self, scenario: str | None, values: dict, speed: float):
        """The case (validated once) of a planned run that the solver plan costs: the FE case
        of these values (others at nominal) at ``speed``; the plan itself builds none."""
        tag = (scenario, float(speed), tuple(sorted(values.items())))
        if tag not in self._planned:
            model = self.model_for(scenario)
            self._planned[tag] = model.build({**model.base, **values}, speed, solver_kind="fe")
        return self._planned[tag]

    def _evaluate(self, points: list[Point], desc: str, record: bool) -> list[Eval]:
        groups = [self.point_jobs(p) for p in points]
        flat = execute([j for g in groups for j in g], self.runner, self.store, jobs=self.jobs,
                       scheduler=self.scheduler, progress=self.progress, desc=desc, oversubscribe=self.oversubscribe)
        self.session_keys.update(o.key for o in flat if not o.from_store)
        it = iter(flat)
        per_point = [[next(it) for _ in g] for g in groups]
        evals = []
        cal_path = self.calibration.path if self.calibration else None
        for p, outs, case in zip(points, per_point, groups):
            for o in outs:
                o.from_store = o.from_store and o.key not in self.session_keys
            values = {q.path: p.values.get(q.path, self.model.base.get(q.path, q.nominal)) for q in self.params}
            if cal_path:
                values[cal_path] = p.values.get(cal_path, self.model.nominal(cal_path))
            ev = self._eval(values, outs)
            evals.append(ev)
            where = {"speed_kmh": float(p.speed), "values": values,
                     **({"scenario": p.scenario} if p.scenario is not None else {})}
            for r, o in enumerate(outs):
                if o.error:
                    self.failures.setdefault(o.key, {"run_key": o.key, **where, "error": o.error,
                                                     **({"realisation": r} if len(outs) > 1 else {})})
                elif o.result.get("warnings"):
                    self.warned.setdefault(o.key, {"run_key": o.key, **where,
                                                   "codes": sorted({w["code"] for w in o.result["warnings"]})})
            if record:
                self._record(p, ev, outs, values, case[0].data)
        return evals

    def _eval(self, values: dict, outs: list) -> Eval:
        """One design point's Eval from its realisations' outcomes (one outcome: the run itself)."""
        from .. import realisations

        keys = [o.key for o in outs]
        bad = [(r, o.error) for r, o in enumerate(outs) if o.error]
        warns = (list(outs[0].result.get("warnings") or []) if len(outs) == 1 else
                 realisations.merge_warnings([o.result.get("warnings") or [] for o in outs]))
        if bad:
            r, error = bad[0]
            error = error if len(outs) == 1 else f"realisation {r} of {len(outs)}: {error}"
            return Eval(values, self._failed_outputs(), keys[0], error, warns, keys=keys)
        if len(outs) == 1:
            return Eval(values, outs[0].result["pantographs"], keys[0], None, warns, keys=keys)
        samples = [o.result["pantographs"] for o in outs]
        means, intervals = realisations.summarise(samples, list(samples[0][0]))
        return Eval(values, means, keys[0], None, warns, samples, intervals, keys)

    def _record(self, p: Point, ev: Eval, outs: list, values: dict, case: dict) -> None:
        """runs.parquet's rows of one design point (means over its realisations), and with several
        realisations realisations.parquet's rows (one per realisation and pantograph)."""
        self.solver_plan.count(p.scenario, p.values)
        self.runs += 1
        self.hits += all(o.from_store for o in outs)
        n = len(outs)
        for j, raw in enumerate(ev.outputs):
            # columns in the model's order whether the run is fresh or from the (sorted) store
            row_outs = {k: raw[k] for k in [*self.model.outputs, *sorted(raw)] if k in raw}
            ci = {f"{k}_ci95": ev.intervals[j][k]["ci95"] for k in row_outs
                  if ev.intervals is not None and k in ev.intervals[j]}
            self.rows.append({"run_key": ev.key, "point": self.runs - 1, "speed_kmh": float(p.speed),
                              "pantograph": j, **values, **row_outs, **ci,
                              **({"realisations": n} if self.realisations > 1 else {}),
                              "from_store": all(o.from_store for o in outs),
                              "wall_s": float(sum(o.result.get("wall_s", 0.0) for o in outs)),
                              "status": "failed" if ev.error else "ok", "error": ev.error,
                              **({"solver": case["solver"]["kind"]} if "solver" in case else {}),
                              "warnings": ",".join(sorted({w["code"] for w in ev.warnings
                                                           if w.get("pantograph", j) == j})),
                              **({"scenario": p.scenario} if self.study.scenarios else {}), **p.tags})
            if n > 1 and ev.samples is not None:
                for r, (o, s) in enumerate(zip(outs, ev.samples)):
                    self.realisation_rows.append({"run_key": o.key, "point": self.runs - 1, "realisation": r,
                                                  "speed_kmh": float(p.speed), "pantograph": j, **values,
                                                  **{k: s[j][k] for k in row_outs if k in s[j]},
                                                  **({"scenario": p.scenario} if self.study.scenarios else {}),
                                                  **p.tags})

    def _calibrated(self, points: list[Point], desc: str, record: bool) -> list[Eval]:
        """Secant iteration on the uplift force until |mean - target| <= tolerance (seed 004)."""
        cal = self.calibration
        force = [float(p.values.get(cal.path, self.model.nominal(cal.path))) for p in points]
        prev: list[tuple[float, float] | None] = [None] * len(points)
        final: list[Eval | None] = [None] * len(points)
        active = list(range(len(points)))
        for it in range(cal.max_iterations):
            pts = [Point({**points[i].values, cal.path: force[i]}, points[i].speed,
                         {**points[i].tags, "calibration_iteration": it}, points[i].scenario) for i in active]
            evals = self._evaluate(pts, f"{desc} (calibration {it})", record)
            still = []
            for i, ev in zip(active, evals):
                final[i] = ev
                if ev.failed:   # nothing to calibrate on: the point stays failed
                    continue
                mean = self.value(ev, "mean")
                err = mean - cal.target(points[i].speed)
                if abs(err) <= cal.tolerance:
                    continue
                slope = 1.0  # mean force ~ uplift + constant: unit slope as a first guess
                if prev[i] is not None and abs(force[i] - prev[i][0]) > 1e-12:
                    s = (mean - prev[i][1]) / (force[i] - prev[i][0])
                    slope = s if 0.05 < s < 20 else 1.0
                prev[i] = (force[i], mean)
                force[i] = min(max(force[i] - err / slope, 0.01), 1000.0)  # schema range of uplift forces
                still.append(i)
            active = still
            if not active:
                break
        self.calibration_unconverged += len(active)
        return final  # type: ignore[return-value]
