"""A study's load-time checks against its kind and its model, before any run: each function
resolves one part of the study (``Context`` calls them in this order) or raises ``ConfigError``
naming the study file and the field."""
from __future__ import annotations

from ..config import ConfigError
from .points import Param
from .spec import Study


def check_kind(study: Study, source: str) -> None:
    """``objectives`` and ``scenarios`` as the study's kind takes them (its registry entry)."""
    from ..study_kinds import get, joined, kinds

    kind, spec = study.kind, get(study.kind)
    multi = joined(f"'{k.name}'" for k in kinds() if k.multi_objective)
    if study.objectives is not None and not spec.multi_objective:
        raise ConfigError(f"{source}: objectives: only for kind {multi}; kind '{kind}' has one objective")
    if spec.multi_objective and not study.objectives:
        raise ConfigError(f"{source}: objectives: kind '{kind}' needs a list of objectives "
                          "(each {output, pantograph, goal, speed})")
    if study.scenarios and not spec.design:
        raise ConfigError(f"{source}: scenarios: only for kinds {_design_kinds()}")


def _design_kinds() -> str:
    from ..study_kinds import joined, kinds

    return joined(k.name for k in kinds() if k.design)


def outputs(study: Study, model, source: str) -> tuple[str, list[str]]:
    """(the objective's output, the outputs the study records), each an output of the model,
    as are the ``objectives``' outputs."""
    output = study.objective.output or ("std" if model.is_simulation else model.outputs[0])
    recorded = list(study.outputs or [output])
    named = [(o.output, f"objectives.{i}.output") for i, o in enumerate(study.objectives or []) if o.output]
    for name, where in [(output, "objective.output")] + [(o, "outputs") for o in recorded] + named:
        if name not in model.outputs:
            raise ConfigError(f"{source}: {where}: '{name}' is not an output; outputs: {', '.join(model.outputs)}")
    return output, recorded


def pantograph(study: Study, source: str) -> int:
    """The objective's pantograph (0 = leading), one of the train's."""
    index = study.pantograph_index()
    if not 0 <= index < study.pantographs.count:
        raise ConfigError(f"{source}: objective.pantograph: {study.objective.pantograph} outside "
                          f"0..{study.pantographs.count - 1} (pantographs.count = {study.pantographs.count})")
    return index


def params(study: Study, model, source: str) -> list[Param]:
    """The study's parameters with the model's nominal value and their bounds (a test function's
    default domain where the study gives none); the nominal must lie inside bounds the study gives."""
    out = []
    for i, p in enumerate(study.parameters):
        bounds = p.bounds
        if bounds is None and not model.is_simulation:
            bounds = model.default_bounds(p.path)
        try:
            nominal = model.nominal(p.path)
        except ConfigError as exc:
            raise ConfigError(f"{source}: parameters.{i}.path: {exc}") from None
        # bounds the study gives (a test function's default domain is not a claim of the user's)
        if p.bounds is not None and nominal is not None and not bounds[0] <= nominal <= bounds[1]:
            raise ConfigError(f"{source}: parameters.{i} ({p.path}): the model's value {nominal:g} lies outside "
                              f"bounds [{bounds[0]:g}, {bounds[1]:g}]; widen the bounds, or give "
                              "parameters.nominal inside them")
        out.append(Param(i, p.path, nominal, bounds, p.segments, p.bits))
    return out


def calibration(study: Study, model, speeds: list[float], source: str):
    """The study's lift-force calibration (or None): on a simulation model, a path of the model, a
    target mean at every speed."""
    cal = study.calibration
    if cal is None:
        return None
    if not model.is_simulation:
        raise ConfigError(f"{source}: calibration: only for simulation models (mean contact force)")
    try:
        model.check_path(cal.path)
    except ConfigError as exc:
        raise ConfigError(f"{source}: calibration.path: {exc}") from None
    for v in speeds:
        try:
            cal.target(v)
        except ConfigError as exc:
            raise ConfigError(f"{source}: {exc}") from None
    return cal


def realisations(model, speeds: list[float], source: str) -> int:
    """``operation.realisations`` of the study's model (1 for a test function); refused where
    the model has no random input, since every realisation would be the same run."""
    if not model.is_simulation:
        return 1
    from .. import realisations as real

    nominal = model.point_case({}, speeds[0])
    n = real.count(nominal)
    if n > 1 and not real.random_paths(nominal):
        raise ConfigError(f"{source}: operation.realisations: {n}, but the model has no random input "
                          "(a catenary.irregularity or pantograph.base_motion component of kind random): "
                          "every realisation would be the same run; leave it at 1")
    return n


def check_objective_realisations(study: Study, source: str) -> None:
    """``objective.realisations`` other than the mean only for design kinds."""
    from ..study_kinds import get

    if study.objective.realisations != "mean" and not get(study.kind).design:
        raise ConfigError(f"{source}: objective.realisations: '{study.objective.realisations}' is for kinds "
                          f"{_design_kinds()}; a sensitivity study analyses the mean")


def require_bounds(params: list[Param], source: str, kind: str) -> None:
    for p in params:
        if p.bounds is None:
            raise ConfigError(f"{source}: parameters.{p.index}.bounds: required by kind "
                              f"'{kind}' ([lower, upper] in the field's unit)")


def require_nominal(params: list[Param], source: str) -> None:
    for p in params:
        if p.nominal is None:
            raise ConfigError(f"{source}: parameters.{p.index}: the model's value of '{p.path}' is "
                              "null; give parameters.nominal for relative steps")
