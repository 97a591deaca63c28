"""The resolved study that kinds work with (docs/EXTENDING.md): its parameters, speeds,
outputs, objective, options, model(s), store and execution settings, checked at load
(``studies/resolve.py``); ``evaluate(points)`` runs design points and records them
(``studies/evaluation.py``)."""
from __future__ import annotations

from pathlib import Path

from ..engine.store import RunStore
from . import resolve
from .evaluation import Evaluation
from .model import load_model
from .points import Eval, Point
from .spec import Study, checked


class Context:
    def __init__(self, study: Study, source: str, base_dir: Path, kind_module, *,
                 store: RunStore, jobs: int = 1, scheduler: str | None = None, progress: bool = True):
        self.study, self.source, self.kind, self.base_dir = study, source, kind_module, base_dir
        self.model = load_model(study, source, base_dir)
        resolve.check_kind(study, source)
        from .scenarios import scenario_models
        self.scenario_models = scenario_models(self)
        self.options = checked(kind_module.Options, study.options, source, "options.")
        self.store, self.jobs, self.scheduler, self.progress = store, jobs, scheduler, progress
        self.oversubscribe = False   # prepare() sets it from the study or the command line
        self.speeds = list(study.speeds_kmh) or [0.0]
        self.output, self.outputs = resolve.outputs(study, self.model, source)
        self.pantograph = resolve.pantograph(study, source)
        self.params = resolve.params(study, self.model, source)
        self.calibration = resolve.calibration(study, self.model, self.speeds, source)
        # before the plan: it counts each point's realisations
        self.realisations = resolve.realisations(self.model, self.speeds, source)
        self._plan_solvers()
        resolve.check_objective_realisations(study, source)
        self._runner = None
        self.evaluation = Evaluation(self)   # the study's runs, rows and run counts

    def _plan_solvers(self) -> None:
        """The solver plan (``workbench.engine.plan``), which every simulation model of the study
        asks for the solver of a run; it costs the cases ``planned_case`` builds."""
        from ..engine.plan import SolverPlan

        self._planned: dict = {}   # (scenario, speed, values) -> the Case the plan costs
        self.solver_plan = SolverPlan(self)
        for name, model in [(None, self.model), *self.scenario_models.items()]:
            if model.is_simulation:
                model.solver_kind = (lambda values, m=model, sc=name: self.solver_plan.kind(m, sc, values))

    # ------------------------------------------------------------------ the kinds' helpers
    def require_bounds(self) -> None:
        resolve.require_bounds(self.params, self.source, self.study.kind)

    def require_nominal(self) -> None:
        resolve.require_nominal(self.params, self.source)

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

    def evaluate(self, points: list[Point], desc: str = "runs", record: bool = True) -> list[Eval]:
        """Run the points (through the store); ``record=False`` keeps them out of runs.parquet."""
        return self.evaluation.evaluate(points, desc, record)

    @property
    def runner(self):
        if self._runner is None:
            self._runner = self.model.runner()
            if self.model.is_simulation:   # a stored run lacking one of these is computed again
                self._runner.needs = frozenset([self.output, *self.outputs,
                                                *(o.output for o in self.study.objectives or [] if o.output)])
        return self._runner

    # ------------------------------------------------------------------ the model(s)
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

    def planned_case(self, scenario: str | None, values: dict, speed: float):
        """The case (validated once) of a planned run that the solver plan costs: the FE case
        of these values (others at nominal) at ``speed``; the plan itself builds none."""
        tag = (scenario, float(speed), tuple(sorted(values.items())))
        if tag not in self._planned:
            model = self.model_for(scenario)
            self._planned[tag] = model.build({**model.base, **values}, speed, solver_kind="fe")
        return self._planned[tag]
