"""The study file schema (``schema: 1``) and its loading.

A study names a model (a catenary + pantograph simulation, or a registered analytic test
function), the speeds, the parameters (dotted paths, as ``--set``), the objective, and the
kind with its options.  Every error names the file, the field and the allowed values.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, ClassVar, Literal, Optional, Union

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from ..config import ConfigError
from ..config.load import current_path, read_yaml, validate
from ..config.schema import Analysis, Contact, Solver
from ..outputs import OUTPUTS as CATALOGUE

OUTPUTS = list(CATALOGUE)   # the outputs a simulation study may use (workbench/outputs.py)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)


class ModelSpec(_Strict):
    """Either a simulation (catenary + pantograph) or an analytic test function."""

    catenary: Union[str, dict, None] = Field(None, description="preset name, YAML file or inline mapping")
    pantograph: Union[str, dict, None] = Field(None, description="preset name, YAML file or inline mapping")
    function: Optional[str] = Field(None, description="registered analytic test function (see docs/STUDIES.md)")
    options: dict[str, Any] = Field(default_factory=dict, description="options of the test function")
    overrides: dict[str, Any] = Field(default_factory=dict, description="dotted path -> value, as --set")

    @model_validator(mode="after")
    def _one_model(self):
        if self.function is None and (self.catenary is None or self.pantograph is None):
            raise ValueError("give model.catenary and model.pantograph, or model.function")
        if self.function is not None and (self.catenary is not None or self.pantograph is not None):
            raise ValueError("model.function excludes model.catenary / model.pantograph")
        return self


class Pantographs(_Strict):
    count: int = Field(1, ge=1, le=4, description="number of pantographs [-]")
    spacing: Optional[float] = Field(None, gt=0, le=1000, description="distance between pantographs [m]")


class Objective(_Strict):
    output: Optional[str] = Field(None, description="output to study/minimise; default std (first output of a function)")
    pantograph: Union[int, Literal["leading", "trailing"]] = Field(
        "leading", description="which pantograph's output: leading, trailing or an index (0 = leading)")
    goal: Literal["minimise", "maximise"] = Field(
        "minimise", description="optimise/recommend: minimise (std) or maximise (e.g. stat_min)")
    realisations: Literal["mean", "mean_plus_k_std"] = Field(
        "mean", description="optimise/recommend/pareto with operation.realisations > 1: the objective of a design "
                            "is the mean over its realisations, or the mean plus realisations_k standard "
                            "deviations of the realisations (minus, when maximised)")
    realisations_k: float = Field(1.0, ge=0, le=10, description="mean_plus_k_std over realisations: k [-]")


class ObjectiveItem(Objective):
    """One objective of a ``pareto`` study: an ``objective`` plus the speed it is taken at."""

    speed: Optional[float] = Field(None, gt=0, le=600, description=(
        "km/h, one of speeds_kmh: the objective at this speed; default: aggregated over speeds_kmh "
        "(and scenarios) with options.aggregate"))
    label: Optional[str] = Field(None, description="name in tables and plots; default e.g. 'std @ 250 km/h'")


class Scenario(_Strict):
    """A model variant for robust studies: its runs use the study's model with these changes."""

    name: str = Field(description="scenario name (tables, plots, runs.parquet column scenario)")
    weight: float = Field(1.0, gt=0, le=1e6, description="weight in mean and mean_plus_k_std aggregates [-]")
    catenary: Union[str, dict, None] = Field(None, description="another catenary (preset, file, inline); default the study's")
    pantograph: Union[str, dict, None] = Field(None, description="another pantograph; default the study's")
    overrides: dict[str, Any] = Field(default_factory=dict, description="dotted path -> value on top of model.overrides")
    options: dict[str, Any] = Field(default_factory=dict, description="test functions: options on top of model.options")
    speeds_kmh: Optional[list[float]] = Field(
        None, description="the speeds (of the study's speeds_kmh) run in this scenario; default all")


def _power_of_two(n: int) -> bool:
    return n >= 1 and n & (n - 1) == 0


class Parameter(_Strict):
    path: str = Field(description="dotted path of the parameter, as --set (or a test-function input)")
    bounds: Optional[tuple[float, float]] = Field(None, description="[lower, upper] in the field's unit")
    nominal: Optional[float] = Field(None, description="value at the nominal design; default: the model's")
    segments: int = Field(15, ge=1, le=1023, description="optimise: grid segments, 2^bits - 1 (seed 004: 15 or 7)")

    @field_validator("path")
    @classmethod
    def _current(cls, v: str) -> str:
        return current_path(v)     # a renamed field's old path reads as today's (config/load.py)

    @model_validator(mode="after")
    def _check(self):
        if self.bounds is not None:
            lo, hi = self.bounds
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise ValueError(f"bounds {list(self.bounds)} must be finite")
            if not lo < hi:
                raise ValueError(f"bounds {list(self.bounds)} reversed or empty: need lower < upper")
        if self.nominal is not None and not math.isfinite(self.nominal):
            raise ValueError(f"nominal: {self.nominal} is not finite")
        b = self.bounds
        if self.nominal is not None and b is not None and not b[0] <= self.nominal <= b[1]:
            raise ValueError(f"nominal: {self.nominal:g} lies outside bounds [{self.bounds[0]:g}, {self.bounds[1]:g}]; "
                             "give a nominal inside the bounds, or bounds around it")
        if not _power_of_two(self.segments + 1):
            raise ValueError(f"segments {self.segments}: must be 2^bits - 1 (1, 3, 7, 15, 31, ...) "
                             "so that every Gray code maps to a grid value")
        return self

    @property
    def bits(self) -> int:
        return (self.segments + 1).bit_length() - 1


class Calibration(_Strict):
    """Iterate the static lift force until the mean contact force hits a target (seed 004)."""

    path: str = Field("pantograph.lift_force.static", description="force adjusted [N]")

    @field_validator("path")
    @classmethod
    def _current(cls, v: str) -> str:
        return current_path(v)
    target_mean: Union[float, dict[float, float]] = Field(
        description="target mean contact force [N], one value or speed_kmh -> value")
    tolerance: float = Field(0.5, gt=0, le=50, description="accepted |mean - target| [N]")
    max_iterations: int = Field(8, ge=1, le=50, description="secant iterations at most [-]")

    @model_validator(mode="after")
    def _finite(self):
        targets = self.target_mean.values() if isinstance(self.target_mean, dict) else [self.target_mean]
        for t in targets:
            if not (math.isfinite(t) and 0 < t <= 1000):
                raise ValueError(f"target_mean: {t} is not a mean contact force in (0, 1000] N")
        return self

    def target(self, speed: float) -> float:
        if isinstance(self.target_mean, dict):
            for v, t in self.target_mean.items():
                if abs(float(v) - speed) < 1e-9:
                    return float(t)
            raise ConfigError(f"calibration.target_mean: no target for {speed:g} km/h")
        return float(self.target_mean)


class StudySolver(Solver):
    """A study's solver: as a case's, plus ``auto`` (the default), which picks FE or modal for
    the whole study from the cost of all its runs (workbench/engine/plan.py)."""

    _auto: ClassVar[bool] = True       # auto, or a registered solver kind (workbench/config/schema.py)
    kind: str = Field(
        "auto", description="catenary solver; auto = one for the whole study: modal where its catenaries' runs pay "
                            "for their modal analyses, FE elsewhere (docs/PERFORMANCE.md)")


class Execution(_Strict):
    jobs: int = Field(1, ge=1, le=1024, description="local worker processes, at most one per core and one per "
                                                "task unless oversubscribe [-]")
    oversubscribe: bool = Field(False, description="allow more local worker processes than cores (jobs > cores)")
    scheduler: Optional[str] = Field(None, description="dask.distributed scheduler address, tcp://HOST:PORT")
    store: Optional[str] = Field(None, description="run store folder; default results/store")


class Study(_Strict):
    schema_version: Literal[1] = Field(alias="schema", description="study file schema version")
    name: Optional[str] = Field(None, description="results folder name; default: the file name (a study given in "
                                "Python: <kind>_<hash of its content>)")
    description: str = ""
    kind: str = Field(description="registered study kind, docs/STUDIES.md")
    model: ModelSpec
    speeds_kmh: list[float] = Field(default_factory=list, description="running speeds [km/h]")
    pantographs: Pantographs = Pantographs()
    solver: Optional[StudySolver] = None
    analysis: Optional[Analysis] = None
    contact: Optional[Contact] = None
    objective: Objective = Objective()
    objectives: Optional[list[ObjectiveItem]] = Field(
        None, min_length=1, description="pareto: the objectives (each as objective, plus speed)")
    scenarios: list[Scenario] = Field(
        default_factory=list, description="optimise/recommend/pareto: model variants aggregated with the speeds; "
                                          "leave the key out for none (an empty list is refused)")
    outputs: Optional[list[str]] = Field(None, description="outputs analysed by local/morris/sobol; default the objective")
    parameters: list[Parameter] = Field(min_length=1)
    calibration: Optional[Calibration] = None
    options: dict[str, Any] = Field(default_factory=dict, description="kind-specific options")

    @field_validator("kind")
    @classmethod
    def _registered(cls, v):
        from ..study_kinds import get

        get(v)   # ValueError naming the registered kinds
        return v

    @field_validator("scenarios")
    @classmethod
    def _scenarios_given(cls, v):
        if not v:   # given but empty: most likely a list whose entries were lost, not "no scenarios"
            raise ValueError("an empty list; give at least one scenario, or leave 'scenarios' out for none")
        return v
    execution: Execution = Execution()

    @model_validator(mode="after")
    def _speeds(self):
        for v in self.speeds_kmh:
            if not 0 < v <= 600:
                raise ValueError(f"speeds_kmh: {v} outside (0, 600] km/h")
        if len(set(self.speeds_kmh)) != len(self.speeds_kmh):
            raise ValueError("speeds_kmh: repeated speed")
        paths = [p.path for p in self.parameters]
        for j, path in enumerate(paths):
            if path in paths[:j]:
                raise ValueError(f"parameters: '{path}' is listed twice (parameters.{paths.index(path)} and "
                                 f"parameters.{j}); list each path once")
        names = [sc.name for sc in self.scenarios]
        if len(set(names)) != len(names):
            raise ValueError("scenarios: a name is used twice")
        for i, sc in enumerate(self.scenarios):
            for v in sc.speeds_kmh or []:
                if not any(abs(v - w) < 1e-9 for w in self.speeds_kmh):
                    raise ValueError(f"scenarios.{i}.speeds_kmh: {v:g} km/h is not one of speeds_kmh")
        if self.scenarios:
            for v in self.speeds_kmh:
                if not any(sc.speeds_kmh is None or any(abs(v - w) < 1e-9 for w in sc.speeds_kmh)
                           for sc in self.scenarios):
                    raise ValueError(f"scenarios: no scenario runs at {v:g} km/h")
        for i, o in enumerate(self.objectives or []):
            if o.speed is not None and not any(abs(o.speed - v) < 1e-9 for v in self.speeds_kmh):
                raise ValueError(f"objectives.{i}.speed: {o.speed:g} km/h is not one of speeds_kmh")
        return self

    def pantograph_index(self) -> int:
        p = self.objective.pantograph
        if p == "leading":
            return 0
        if p == "trailing":
            return self.pantographs.count - 1
        return int(p)


def read_study(path: str | Path) -> tuple[Study, str]:
    """Parse and validate a study file; return (study, raw text)."""
    from ..config.kinds import data_kind, folder_kind, wrong_kind

    path = Path(path)
    if path.is_dir() and folder_kind(path):
        raise ConfigError(wrong_kind(path, folder_kind(path), "a study file"))
    data = read_yaml(path, str(path), "study file")
    text = path.read_text(encoding="utf-8")
    found = data_kind(data)
    if found not in (None, "study"):
        raise ConfigError(wrong_kind(path.parent if found == "results" else path, found, "a study file"))
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: a study file is a mapping with schema, kind, model, parameters, ...")
    if "schema" not in data:
        raise ConfigError(f"{path}: schema: missing; write `schema: 1` (the study file version)")
    return checked(Study, data, str(path)), text


# the YAML form of the study sections newcomers most often write in another shape ({v}: what
# they wrote, where it fits the form)
FORMS = {
    "objective": "objective: {{output: {v}}}",
    "parameters": "parameters: [{{path: {v}}}, ...] (each a mapping: path, optional bounds, nominal)",
    "scenarios": "scenarios: [{{name: other-line, catenary: {v}}}, ...] (each a mapping: name and the catenary, "
                 "pantograph or overrides that differ)",
    "objectives": "objectives: [{{output: {v}, speed: 300}}, ...]",
    "model": "model: {{catenary: en50318-2002, pantograph: en50318-2002}}",
    "pantographs": "pantographs: {{count: 2, spacing: 200}}",
    "execution": "execution: {{jobs: 2}}",
    "calibration": "calibration: {{path: pantograph.lift_force.static, target_mean: 150}}",
}
_EXAMPLE = {"objective": "std", "parameters": "pantograph.head.mass", "scenarios": "benchmark-2015-like",
            "objectives": "std"}
_SHAPE_ERRORS = {"model_type", "model_attributes_type", "dict_type", "list_type", "tuple_type"}


def _shape_hint(model, err: dict) -> str | None:
    """'objective: std is not the expected form; write `objective: {output: std}`' for a section
    written in another shape (a word for a mapping, a list of words for a list of mappings)."""
    loc = err["loc"]
    if model is not Study or not loc or loc[0] not in FORMS or err["type"] not in _SHAPE_ERRORS:
        return None
    if len(loc) > 2 or (len(loc) == 2 and not isinstance(loc[1], int)):
        return None
    got = err.get("input")
    plain = isinstance(got, (str, int, float)) and not isinstance(got, bool)
    form = FORMS[loc[0]].format(v=got if plain else _EXAMPLE.get(loc[0], "..."))
    where = ".".join(str(p) for p in loc)
    return f"{where}: {got!r} is not the expected form; write `{form}`" if plain else \
        f"{where}: expected the form `{form}`"


def _schema_hint(model, err: dict) -> str | None:
    if model is Study and err["loc"] == ("schema",) and err["type"] == "literal_error":
        return (f"schema: {err.get('input')!r}: this workbench reads study files of schema 1, the only version "
                "there is (docs/STUDIES.md); write `schema: 1`")
    return None


def checked(model, data, source: str, prefix: str = ""):
    """``validate`` with pydantic's 'Value error, ' noise removed from the message, and the
    expected YAML form where a section was written in another shape (``FORMS``)."""
    from pydantic import ValidationError

    try:
        return model.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        hint = _schema_hint(model, first) or _shape_hint(model, first)
        if hint is not None:
            raise ConfigError(f"{source}: {prefix}{hint}") from None
    try:
        return validate(model, data, source, prefix)
    except ConfigError as exc:
        raise ConfigError(str(exc).replace("Value error, ", "")) from None
