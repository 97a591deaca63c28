"""The study-kind registry: every list of study kinds is read from here.

A study kind is one registration (``register_kind``): its name, its study module (``Options``,
``run(ctx) -> (result, headline)``, ``plan(ctx) -> [Point]`` for a kind that plans its runs or
``budget(ctx)`` for an iterative one, optional ``count(ctx)`` and ``check(ctx)``: see
``workbench/studies/__init__.py``), its display name, its nature, its report sections and its
results class.  The study file's allowed kinds (``workbench/studies/spec.py``), the run
(which module runs, what a failed run means, what realisations are used for), the report's title,
sections and 'What to do next', the API's result object (``workbench/results.py``) and the
command's exit status all come from it.

The package's own kinds are registered at the end of this file.  Another kind registers itself
from its own file, without editing the package (the worked example: ``tests/extending/test_study_kind.py``)::

    from workbench.study_kinds import register_kind
    register_kind("grid", module=__name__, title="full-factorial grid", nature="sensitivity",
                  sections=[section], result=GridResult)

and an installed package may name such a file in the entry-point group ``workbench.study_kinds``
(loaded when the registry is first read).  References are objects or ``"module:attribute"``
strings resolved on first use, so reading the registry imports neither the study layer nor the
report (a report is built from a results folder without the study layer).
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType
from typing import Any, Callable, Literal

NATURES = ("sensitivity", "design")
ENTRY_POINTS = "workbench.study_kinds"

# what a kind does with operation.realisations > 1 (summary.json realisations.use), by nature
REALISATIONS_USE = {"sensitivity": "indices of the mean over the realisations",
                    "design": "objective and constraints on the mean over the realisations"}


def _resolve(ref: Any) -> Any:
    """An object, or the attribute a ``"module:attribute"`` string names (a module for ``"module"``)."""
    if not isinstance(ref, str):
        return ref
    mod, _, attr = ref.partition(":")
    module = importlib.import_module(mod)
    return getattr(module, attr) if attr else module


@dataclass(frozen=True)
class StudyKind:
    """One study kind.

    ``nature``: ``sensitivity`` (indices of the outputs over the parameters: a failed run spoils
    them, so the study exits 3 and leaves it out; a sensitivity study analyses the mean over
    realisations) or ``design`` (a search for designs: a failed run is an infeasible design; takes
    ``scenarios`` and ``objective.realisations: mean_plus_k_std``; the dry run shows each
    parameter's grid segments).  ``multi_objective``: the study gives ``objectives`` (a list)
    instead of one ``objective``.  ``optimum_histories``: the results hold ``optimum/`` histories
    the report draws with the nominal's.  ``next_steps``: the report leads with 'What to do next'
    (``workbench/report/next_steps.py``, which reads optimise's ``result.targets`` layout;
    recommend and pareto have their own branches).  ``sections``: the report sections,
    ``section(results, colours) -> Section`` each (``workbench/report/html.py``); ``result``: the
    ``workbench.results.StudyResult`` subclass the API returns (default: the base class)."""

    name: str
    module: str | ModuleType
    title: str
    nature: Literal["sensitivity", "design"]
    sections: tuple = ()
    result: Any = None
    multi_objective: bool = False
    optimum_histories: bool = False
    next_steps: bool = False
    realisations_use: str | None = None

    @property
    def study(self) -> ModuleType:
        """The study module (Options, run, plan or budget, check)."""
        return _resolve(self.module)

    @property
    def sensitivity(self) -> bool:
        return self.nature == "sensitivity"

    @property
    def design(self) -> bool:
        return self.nature == "design"

    @property
    def realisations(self) -> str:
        """What the kind does with several realisations of each design point (summary.json)."""
        return self.realisations_use or REALISATIONS_USE[self.nature]

    def report_sections(self) -> list[Callable]:
        return [_resolve(s) for s in self.sections]

    def result_class(self) -> type:
        """The API's result class (``workbench.results.StudyResult`` where the kind names none)."""
        return _resolve(self.result if self.result is not None else "workbench.results:StudyResult")

    def failed_exit_status(self, failed_runs: int) -> int:
        """The study's exit status: 3 for a sensitivity study with failed runs (its indices leave
        them out), else 0 (a design study treats them as infeasible designs)."""
        return 3 if failed_runs and self.sensitivity else 0


_KINDS: dict[str, StudyKind] = {}
_entry_points_loaded = False


def register_kind(name: str, *, module: str | ModuleType, title: str, nature: str,
                  sections=(), result: Any = None, multi_objective: bool = False,
                  optimum_histories: bool = False, next_steps: bool = False,
                  realisations_use: str | None = None, replace: bool = False) -> StudyKind:
    """Register a study kind (see ``StudyKind``) and return it; ``module`` is the study module or
    its dotted name (e.g. ``__name__`` from the kind's own file).  A name registered before is
    refused unless ``replace`` (a test re-registering its kind)."""
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"register_kind: name {name!r}: a study kind is a plain identifier (e.g. 'grid')")
    if nature not in NATURES:
        raise ValueError(f"register_kind('{name}'): nature {nature!r}: allowed: {', '.join(NATURES)}")
    if name in _KINDS and not replace:
        raise ValueError(f"register_kind('{name}'): a study kind '{name}' is registered already "
                         f"(its module: {_module_name(_KINDS[name].module)}); pass replace=True to replace it")
    kind = StudyKind(name, module, title, nature, tuple(sections), result, multi_objective,
                     optimum_histories, next_steps, realisations_use)
    _KINDS[name] = kind
    return kind


def unregister_kind(name: str) -> None:
    """Remove a registered kind (a test cleaning up after itself)."""
    _KINDS.pop(name, None)


def _module_name(module) -> str:
    return module if isinstance(module, str) else module.__name__


def _load_entry_points() -> None:
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    from importlib.metadata import entry_points

    from .plugins import load_env

    for ep in entry_points(group=ENTRY_POINTS):
        ep.load()   # the module calls register_kind on import
    load_env()      # and the environment's plugins (WORKBENCH_PLUGINS)


def names() -> tuple[str, ...]:
    """The registered kinds' names, in registration order (the package's own first)."""
    _load_entry_points()
    return tuple(_KINDS)


def kinds() -> tuple[StudyKind, ...]:
    _load_entry_points()
    return tuple(_KINDS.values())


def find(name: str) -> StudyKind | None:
    """The registered kind of that name, or None."""
    _load_entry_points()
    return _KINDS.get(name)


def unknown(name: str) -> str:
    """The message for a kind that is not registered (the spec's validation error), with the
    closest registered name where one is close ('optimize': did you mean 'optimise'?)."""
    from difflib import get_close_matches

    close = get_close_matches(str(name), names(), n=1, cutoff=0.75)
    hint = f" (did you mean '{close[0]}'?)" if close else ""
    return f"unknown kind '{name}'{hint}; allowed: {', '.join(names())}"


def get(name: str) -> StudyKind:
    """The registered kind of that name; ValueError naming the registered ones."""
    kind = find(name)
    if kind is None:
        raise ValueError(unknown(name))
    return kind


def joined(items) -> str:
    """'a', 'a and b', 'a, b and c': kind names in a sentence."""
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1] if items else ""


# --------------------------------------------------------------------------- the package's kinds
def _builtin(name: str, title: str, nature: str, result: str, **kw) -> None:
    register_kind(name, module=f"workbench.studies.{name}", title=title, nature=nature,
                  sections=(f"workbench.report.{name}:section",), result=f"workbench.results:{result}", **kw)


_PAIRED = "paired differences against the nominal on the same realisations"
_builtin("oat", "one-at-a-time sensitivity", "sensitivity", "OATResult", realisations_use=_PAIRED)
_builtin("local", "local sensitivity", "sensitivity", "LocalResult", realisations_use=_PAIRED)
_builtin("morris", "Morris screening", "sensitivity", "MorrisResult")
_builtin("sobol", "Sobol' sensitivity", "sensitivity", "SobolResult")
_builtin("optimise", "optimisation", "design", "OptimiseResult", optimum_histories=True, next_steps=True)
_builtin("recommend", "pantograph recommendation", "design", "RecommendResult", optimum_histories=True,
         next_steps=True)
_builtin("pareto", "Pareto front", "design", "ParetoResult", multi_objective=True, next_steps=True)
