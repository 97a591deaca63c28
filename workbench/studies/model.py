"""A study's model: turns design points (parameter values at a speed) into canonical cases,
and the picklable runners that evaluate those cases in workers.

Two models share one interface: ``SimulationModel`` (catenary + pantograph on the registered
solvers, ``workbench.engine.solvers``) and ``FunctionModel`` (an analytic test function). Each
turns a design point into its ``jobs`` (``workbench.engine.job.Job``: one per realisation of the
random inputs), the case validated once, here, on the client.
"""
from __future__ import annotations

from collections import OrderedDict
from pathlib import Path
from typing import Any

import numpy as np

from .. import outputs, realisations
from ..config import ConfigError, build_case, check_path, get_path, load_component, preset_names
from ..config.load import COMPONENTS, FILE_LISTS, field_info, resolve_files, resolve_override_files, validate, value_kind
from ..config.schema import Case, file_digest
from ..engine import solvers
from ..engine.job import Job
from ..engine.store import canonical_json
from . import functions
from .spec import Study


def _plain(obj: Any) -> Any:
    """numpy scalars/arrays -> JSON-able Python values (histories stay arrays)."""
    if isinstance(obj, dict):
        return {k: (v if k == "histories" else _plain(v)) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


BUILT_KEPT = 2048     # cases a model keeps built (a few kB each): a GA's recent generations


# --------------------------------------------------------------------------- runners
class SimulationRunner:
    """Runs simulation jobs (``workbench.engine.job.Job``: the validated case, as the client built
    it) on the registered solvers (``workbench.engine.solvers``)."""

    batch_size = 8
    chunk_size = 1
    batched = True
    version = f"simulate:{solvers.SOLVER_VERSION}"

    def __init__(self):
        from ..engine import plugins

        self.plugins = plugins.registered_modules()   # imported again in a worker process

    def __setstate__(self, state: dict) -> None:
        from ..engine import plugins

        self.__dict__.update(state)
        plugins.ensure(self.plugins)

    def run(self, job, histories: bool) -> dict:
        return _plain(solvers.run_case(job, histories=histories))

    def iter_batch(self, jobs: list, histories: bool, threads: int | None = None):
        """(index, result) of each job as it is solved, so the executor stores it at once."""
        if histories:
            for i, j in enumerate(jobs):
                yield i, self.run(j, True)
            return
        for i, r in solvers.iter_jobs(jobs, workers=threads):
            yield i, _plain(r)

    @staticmethod
    def group(job) -> str:
        return canonical_json(job.data["catenary"])

    needs: frozenset = frozenset()   # the outputs the study uses (objective, outputs): set by its context

    def complete(self, job, result: dict, store) -> dict | None:
        """A stored result with the registered outputs it lacks (``workbench.outputs``): computed
        from its stored histories; without them, None (computed again) when the study needs one,
        else the result as stored."""
        missing = {n for n in outputs.computed(job.case) for s in result.get("pantographs", []) if n not in s}
        if not missing:
            return result
        if store.has_histories(job.key):
            return outputs.complete_stored(result, store.histories(job.key), job.case)
        return None if missing & self.needs else result


class FunctionRunner:
    chunk_size = 64

    def __init__(self, name: str):
        self.name = name
        self.version = f"function:{name}:{functions.get(name).version}"

    def run(self, job, histories: bool) -> dict:
        case = job.case
        return functions.evaluate(case["function"], case["inputs"], case["speed_kmh"], case["options"])


# --------------------------------------------------------------------------- models
class _Model:
    """Common part: parameters, base values, the case of a design point."""

    is_simulation: bool
    outputs: tuple[str, ...]

    def __init__(self, study: Study, source: str):
        self.study, self.source = study, source
        for i, p in enumerate(study.parameters):
            try:
                self.check_path(p.path)
            except ConfigError as exc:
                raise ConfigError(f"{source}: parameters.{i}.path: {exc}") from None
        self.base = {p.path: p.nominal for p in study.parameters if p.nominal is not None}

    def point_case(self, values: dict[str, float], speed: float) -> dict:
        return self.case({**self.base, **values}, speed)

    def point_jobs(self, values: dict[str, float], speed: float, version: str) -> list[Job]:
        """The jobs of a design point (one per realisation), each case validated once."""
        return self.jobs({**self.base, **values}, speed, version)

    def nominal(self, path: str) -> float | None:
        raise NotImplementedError


class SimulationModel(_Model):
    is_simulation = True

    def __init__(self, study: Study, source: str, base_dir: Path):
        self.study, self.source = study, source
        self.components = {}
        # the cases built, by (values, speed): a design point is built and validated once (the
        # plan's FE case and the run's are one; the nominal, asked for by many, once)
        self._built: OrderedDict = OrderedDict()
        self._digests: dict[str, str] = {}   # file -> the sha256 the study first read it with
        for kind in ("catenary", "pantograph"):
            ref = getattr(study.model, kind)
            if isinstance(ref, str) and ref not in preset_names(kind) and (base_dir / ref).exists():
                ref = str(base_dir / ref)
            try:
                self.components[kind], src = load_component(kind, ref)
            except ConfigError as exc:
                raise ConfigError(f"{source}: model.{kind}: {exc}") from None
            if isinstance(ref, dict):     # inline: its errors name the study file and model.<kind>.<field>
                resolve_files(kind, self.components[kind], base_dir)   # its files: beside the study file
            self._pin_items(self.components[kind].get(FILE_LISTS[kind][0]))
            if isinstance(ref, dict):
                validate(COMPONENTS[kind], self.components[kind], source, f"model.{kind}.")
            elif not src.startswith("preset"):
                validate(COMPONENTS[kind], self.components[kind], f"{source}: model.{kind}: {src}", f"{kind}.")
        self.extra = {k: getattr(study, k).model_dump(mode="json")
                      for k in ("solver", "analysis", "contact") if getattr(study, k) is not None}
        self.extra.setdefault("solver", {"kind": "auto"})   # the studies' default (engine/plan.py)
        # the solver of a design point under solver.kind auto: set by the study's SolverPlan
        # (values -> "fe" | "modal"); until then (the checks below) FE
        self.solver_kind = None
        for path in study.model.overrides:
            try:
                check_path(path)
            except ConfigError as exc:
                raise ConfigError(f"{source}: model.overrides: {exc}") from None
        self.overrides = self._pin_overrides(resolve_override_files(study.model.overrides, base_dir))
        if not study.speeds_kmh:
            raise ConfigError(f"{source}: speeds_kmh: give at least one speed for a simulation study")
        # the model as given (overrides, no parameter nominal): which sections it has
        self._given = self.case({}, study.speeds_kmh[0],
                                source=f"{source}: model.overrides" if study.model.overrides else source)
        self.outputs = outputs.names_for(self._given)   # the registered outputs its runs have
        super().__init__(study, source)
        self._nominal = self.point_case({}, study.speeds_kmh[0])
        for i, p in enumerate(study.parameters):   # bounds inside the schema's ranges
            for b in p.bounds or ():
                self.case({**self.base, p.path: b}, study.speeds_kmh[0],
                          source=f"{source}: parameters.{i}.bounds")

    def check_path(self, path: str) -> None:
        """A parameter (or calibration) path: a real-valued schema field that this model has."""
        check_path(path)
        kind = value_kind(field_info(path))
        if kind != "number":
            what = {"section": "a section", "integer": "an integer field", "list": "a list",
                    "mapping": "a mapping", "text": "a text field", "true/false": "a true/false field"}.get(kind, kind)
            raise ConfigError(f"'{path}' is {what}; a parameter must be a real-valued (number) field, "
                              "e.g. pantograph.head.mass")
        node: Any = self._given
        parts = path.split(".")
        for i, part in enumerate(parts[:-1]):
            if isinstance(node, list):      # a list item by index ('catenary.irregularity.0.rms')
                k = int(part)
                if k >= len(node):
                    raise ConfigError(f"'{path}': this model's {'.'.join(parts[:i])} has {len(node)} item"
                                      f"{'s' * (len(node) != 1)}, no item {k}; give the list in model.overrides")
                node = node[k]
                continue
            node = node.get(part) if isinstance(node, dict) else None
            if node is None:
                have = "; give the section in model.overrides"
                if parts[0] == "pantograph" and i == 1:
                    stages = [n for n in ("head", "upper_frame", "lower_frame") if self._given["pantograph"].get(n)]
                    have = f"; its stages: {', '.join(stages)}"
                raise ConfigError(f"'{path}': this model has no {'.'.join(parts[:i + 1])} "
                                  f"({self._given[parts[0]].get('name', parts[0])} leaves it null{have})")
        if isinstance(node, dict) and "kind" in node and parts[-1] not in node and parts[-1] != "kind":
            # a list item of one kind (an irregularity, a car-body motion): only that kind's fields
            from ..config.schema import BaseMotionComponent, IrregularityComponent

            comp = {"irregularity": IrregularityComponent, "base_motion": BaseMotionComponent}.get(parts[-3])
            required, optional = comp._fields.get(node["kind"], ((), ())) if comp is not None else ((), ())
            if comp is not None and parts[-1] not in required + optional:
                raise ConfigError(f"'{path}': item {parts[-2]} of {'.'.join(parts[:-2])} is kind {node['kind']}, "
                                  f"which has no {parts[-1]} (its fields: {', '.join(required + optional)})")

    def runner(self) -> SimulationRunner:
        return SimulationRunner()

    def build(self, values: dict[str, float], speed: float, source: str | None = None,
              solver_kind: str | None = None):
        """The validated ``Case`` of these values at ``speed``; ``solver_kind`` in place of the
        plan's choice under solver.kind auto."""
        st, extra = self.study, self.extra
        if extra["solver"].get("kind") == "auto":
            kind = solver_kind or (self.solver_kind(values) if self.solver_kind is not None else "fe")
            extra = {**extra, "solver": {**extra["solver"], "kind": kind}}
        tag = (tuple(sorted(values.items())), float(speed))
        case = self._built.get(tag)
        if case is not None:          # built (and validated) before: the same case, or its twin on
            self._built.move_to_end(tag)   # another solver (no validator reads solver.kind)
            kind = extra["solver"]["kind"]
            return case if case.solver.kind == kind else \
                case.model_copy(update={"solver": case.solver.model_copy(update={"kind": kind})})
        case = build_case(self.components["catenary"], self.components["pantograph"], speed,
                          pantograph_count=st.pantographs.count, spacing=st.pantographs.spacing,
                          overrides={**self.overrides, **values}, extra=extra,
                          source=source or f"{self.source} (design point {values})", components_checked=True)
        self._built[tag] = case
        if len(self._built) > BUILT_KEPT:
            self._built.popitem(last=False)
        return case

    def case(self, values: dict[str, float], speed: float, source: str | None = None,
             solver_kind: str | None = None) -> dict:
        return self.build(values, speed, source, solver_kind).model_dump(mode="json")

    def jobs(self, values: dict[str, float], speed: float, version: str) -> list[Job]:
        """The jobs of these values at ``speed``: the case built and validated once, dumped once
        (its store key's dict), one job per realisation of its random inputs."""
        case = self.build(values, speed)
        data = case.model_dump(mode="json")
        cases = realisations.expand(data)
        if len(cases) == 1:       # the case itself (``operation.realisations`` 1 leaves the dump)
            return [Job.of(case, version, cases[0])]
        # each realisation is a case of its own (its seeds): validated once, here
        return [Job.of(Case.model_validate(c), version, c) for c in cases]

    # Every file input (a profile, a base-motion history) of every case is keyed on the content
    # the study read first: its sha256 is taken once, here, and given with the file to every
    # case built (``read_columns`` checks it where the file is read): a file edited mid-study
    # makes the runs that read it fail (``InputChanged``), instead of later design points being
    # computed from other data (docs/STUDIES.md, "File inputs pinned by content").
    def _digest(self, path: str) -> str | None:
        if path not in self._digests:
            try:
                self._digests[path] = file_digest(path)
            except ValueError:
                return None       # unreadable: the validation names the field and the file
        return self._digests[path]

    def _pin_items(self, items) -> None:
        for item in items if isinstance(items, list) else ():
            if isinstance(item, dict) and isinstance(item.get("file"), str) and item["file"].strip() \
                    and not item.get("digest"):
                d = self._digest(item["file"])
                if d is not None:
                    item["digest"] = d

    def _pin_overrides(self, overrides: dict) -> dict:
        out = {}
        for path, value in overrides.items():
            kind, _, rest = path.partition(".")
            if rest in FILE_LISTS.get(kind, ()) and isinstance(value, list):
                self._pin_items(value)
            out[path] = value
            if path.endswith(".file") and isinstance(value, str) and value.strip() \
                    and path[:-len("file")] + "digest" not in overrides:
                d = self._digest(value)
                if d is not None:
                    out[path[:-len("file")] + "digest"] = d
        return out

    def nominal(self, path: str) -> float | None:
        try:
            return get_path(self._nominal, path)
        except KeyError:   # an optional field of a list item left unset (a harmonic's phase)
            raise ConfigError(f"'{path}': the model leaves it unset; give it in model.overrides or as the "
                              "parameter's nominal") from None


class FunctionModel(_Model):
    is_simulation = False

    def __init__(self, study: Study, source: str):
        try:
            self.fn = functions.get(study.model.function)
        except ConfigError as exc:
            raise ConfigError(f"{source}: model.function: {exc}") from None
        self.fn.check_options(study.model.options, source)
        self.options = dict(study.model.options)
        self.domain = self.fn.inputs(self.options)
        self.outputs = self.fn.outputs
        if study.model.overrides:
            raise ConfigError(f"{source}: model.overrides: not used by a test function; set parameters' nominal")
        super().__init__(study, source)

    def check_path(self, path: str) -> None:
        if path not in self.domain:
            raise ConfigError(f"'{path}': not an input of function '{self.fn.name}'; inputs: {', '.join(self.domain)}")

    def runner(self) -> FunctionRunner:
        return FunctionRunner(self.fn.name)

    def case(self, values: dict[str, float], speed: float, source: str | None = None) -> dict:
        inputs = {k: float(v[2]) for k, v in self.domain.items()}
        inputs.update({k: float(v) for k, v in values.items()})
        return {"function": self.fn.name, "options": self.options, "inputs": inputs, "speed_kmh": float(speed)}

    def jobs(self, values: dict[str, float], speed: float, version: str) -> list[Job]:
        return [Job.of(self.case(values, speed), version)]

    def nominal(self, path: str) -> float | None:
        return self.base.get(path, self.domain[path][2])

    def default_bounds(self, path: str) -> tuple[float, float]:
        return self.domain[path][0], self.domain[path][1]


def load_model(study: Study, source: str, base_dir: Path) -> _Model:
    if study.model.function is not None:
        return FunctionModel(study, source)
    return SimulationModel(study, source, base_dir)
