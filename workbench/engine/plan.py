"""``solver: {kind: auto}`` (the studies' default): one solver for the whole study, chosen from
the cost of running all its runs on each.

The runs of a study are compared with each other (an OAT's variants with its nominal, a
sample's points, a GA's generations and its descent, a recommendation's candidates, the
scenarios of a robust study), and the FE and the modal solver differ by a few tenths of a
newton in sigma (docs/VALIDATION_MODAL.md): a difference taken across solvers would measure the
solvers, not the parameter. So auto never chooses per run or per catenary: it plans the study's
runs, groups them by catenary, and runs everything on the modal solver when

    sum_c A_c + sum_i R_modal,i  <  sum_i R_fe,i

(A_c the modal analysis of each distinct catenary c the study needs, i over all its runs), on
FE otherwise; a rigid catenary anywhere in the study makes it modal (FE does not model the
conductor rail). The costs are estimated from the model before anything runs (``estimate``):

- an FE run, ``FE_S_PER_DOF_BAND_STEP x DOFs x width x steps``: each step is the mass matrix's
  band product and the two-chain substitution of K_eff (``solvers.fe.newmark``,
  ``solvers.fe.twisted``), on the band of the time loop's DOF order (``fe.narrower_order``), its
  sweeps padded to the next of ``twisted.REGISTER_WIDTHS`` (5, 8, 10: the width counted), the
  slower loop copy beyond (``FE_S_PER_DOF_BAND_STEP_GENERAL`` x the band);
- the modal analysis, ``ANALYSIS_S_PER_DOF_MODE x DOFs x modes``: sliced shift-invert Lanczos,
  ~20 modes a slice, each slice a few band factorisations and ~50 band solves
  (``solvers.modal.eigen``), then the residual flexibility;
- a modal run, ``MODAL_S_PER_MODE_STEP x modes x steps`` (batched, ``solvers.modal.batch``).

DOFs and the band come from assembling the catenary (~0.05 s, no statics; once per mesh
geometry, since tensions, masses and stiffnesses leave them as they are); the mode count
below the cut-off from Weyl's law for each wire as a tensioned Euler-Bernoulli beam,
rho w^2 = T k^2 + EI k^4, so N = L k(w_cut) / pi, plus one residual mode per dropper.
The three constants are measured by ``python -m bench.solver_plan``, which also prints the
predicted and the measured break-even (docs/PERFORMANCE.md).

What counts as a catenary of its own (``structural``): a distinct modal basis, i.e. distinct
values of the ``catenary.*`` parameters except ``catenary.irregularity.*`` (the irregularity
enters the contact gap, not K or M) and ``catenary.name``, and of ``solver.element_length``,
``solver.cutoff_hz``, ``solver.modes`` and ``solver.dropper_modes``; ``catenary.damping.*``
counts (the basis carries the modal damping and the mode cache keys on it). Pantograph, base
motion (``pantograph.base_motion.*``), contact, speed, time step and analysis window leave the
basis as it is. Scenarios on one catenary share it. Runs counted: the distinct design points a
planned kind (oat, local, morris, sobol) will run, or, for the iterative kinds (optimise,
recommend, pareto), the GA budget, each design a catenary of its own (with its speeds' runs)
when a structural parameter varies; each planned run counts once per realisation
(``operation.realisations``: same catenary, another line or car-body motion). A catenary whose
basis (or prepared run) is already in the mode cache costs no analysis (``engine.mode_cache.modes_cached``).

The plan costs the cases the study hands it: each planned run's case is built once, by the
context (``Context.planned_case``), and the plan never builds a design itself. The candidates
are the registered solvers with ``auto`` (workbench/engine/solvers.py: FE and modal); a solver
registered with ``auto`` beyond them is costed by its ``estimate(case, runs)``.
Not seen by the plan: which designs of an iterative kind that varies the catenary are cached
(each design a catenary not known in advance) and the calibration's extra runs on a design
(counted once). A run's store key is that of the solver chosen, so an auto study shares runs
with a study that names the same solver.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from .. import solver_kinds
from .mode_cache import modes_cached
from .store import canonical_json

# Cost constants [s], measured by ``python -m bench.solver_plan`` on the 2-core development
# machine (2026-12-16, idle): EN 50318:2002 (h 0.5 m, band 5) and the Datong-Xi'an-like line
# (h 0.5 m, band 8, two pantographs; h 1.0 m, band 9) give 1.50 and 1.79 ns (padded, band
# counted as 8), 3.07 ns (general), 348-374 ns and 8.9-13.5 ns.
FE_S_PER_DOF_BAND_STEP = 1.65e-9
FE_S_PER_DOF_BAND_STEP_GENERAL = 3.1e-9
ANALYSIS_S_PER_DOF_MODE = 3.6e-7
MODAL_S_PER_MODE_STEP = 1.2e-8

SHOWN_GROUPS = 50     # summary.json lists the catenaries one by one up to this many
RIGID_REASON = "a rigid catenary (conductor rail) is solved by modal superposition only"

# catenary.* paths that leave the modal basis as it is; solver.* paths that change it
NOT_STRUCTURAL = ("catenary.irregularity", "catenary.name")
STRUCTURAL_SOLVER = ("solver.element_length", "solver.cutoff_hz", "solver.modes", "solver.dropper_modes")


def structural(path: str) -> bool:
    """Whether a parameter changes the catenary's modal basis (then each value is a catenary
    of its own, with its own modal analysis)."""
    if path.startswith("catenary."):
        return not any(path == p or path.startswith(p + ".") for p in NOT_STRUCTURAL)
    return path in STRUCTURAL_SOLVER


@dataclass(frozen=True)
class Estimate:
    """The model sizes behind the cost estimate of one catenary (per run: ``steps`` of each)."""

    dofs: int
    band: int
    modes: int
    steps: tuple[int, ...]
    modes_cached: bool = False        # its basis (or prepared run) is in the mode cache: no analysis

    @property
    def fe_s(self) -> float:
        from solvers.fe import twisted

        w = twisted.width(self.band)
        per = (FE_S_PER_DOF_BAND_STEP * w if w in twisted.REGISTER_WIDTHS
               else FE_S_PER_DOF_BAND_STEP_GENERAL * self.band)
        return per * self.dofs * sum(self.steps)

    @property
    def analysis_s(self) -> float:
        return 0.0 if self.modes_cached else ANALYSIS_S_PER_DOF_MODE * self.dofs * self.modes

    @property
    def modal_runs_s(self) -> float:
        return MODAL_S_PER_MODE_STEP * self.modes * sum(self.steps)

    @property
    def modal_s(self) -> float:
        return self.analysis_s + self.modal_runs_s

    @property
    def break_even(self) -> float:
        """Runs (of the mean step count) from which the modal solver is the cheaper."""
        per_run = (self.fe_s - self.modal_runs_s) / max(len(self.steps), 1)
        return math.inf if per_run <= 0 else self.analysis_s / per_run


def weyl_modes(cat, cutoff_hz: float) -> float:
    """Modes of the wires below ``cutoff_hz``: Weyl's law L k / pi per tensioned beam."""
    w = 2 * math.pi * cutoff_hz
    wires = [(cat.contact, cat.length), (cat.messenger, cat.length)]
    if cat.stitch is not None:
        wires.append((cat.stitch.wire, cat.stitch.length * (cat.n_spans - 1)))
    n = 0.0
    for wire, length in wires:
        T, rho, EI = wire.tension, wire.linear_mass, wire.bending_stiffness
        k2 = rho * w * w / T if EI <= 0 else (-T + math.sqrt(T * T + 4 * EI * rho * w * w)) / (2 * EI)
        n += length * math.sqrt(k2) / math.pi
    return n


def steps_of(case) -> int:
    """Time steps of ``case``'s run."""
    from solvers.step.results import end_time

    from ..config import convert

    cat = convert.catenary_params(case.catenary)
    return int(round(end_time(cat, convert.run_params(case)) / case.solver.time_step))


def estimate(case, steps: list[int] | None = None) -> Estimate:
    """Cost model inputs of ``case``'s catenary (``steps``: each run's step count; default the
    case's own run)."""
    from ..config import convert

    cat = convert.catenary_params(case.catenary)
    modal = convert.modal_params(case)
    built = dataclasses.replace(cat, stitch=None) if modal.stitch is not None else cat
    dofs, band, nd = _mesh(built, case.solver.element_length)
    if modal.modes is not None:
        modes = modal.modes
    else:
        modes = int(round(weyl_modes(built, modal.cutoff_hz)))
    modes = min(modes + (nd if modal.dropper_modes else 0), dofs)
    return Estimate(dofs, band, modes, tuple(steps if steps is not None else [steps_of(case)]))


_MESHES: dict = {}


def _mesh(cat, h: float) -> tuple[int, int, int]:
    """(DOFs, band, droppers) of the catenary's FE mesh, assembled once per geometry; the band
    of the DOF order the FE time loop runs on (``fe.narrower_order``)."""
    from solvers import fe
    from solvers.fe import banded, assembly as catenary_fe

    key = (cat.n_spans, cat.span_length, cat.dropper_positions, cat.messenger_support_stiffness is None,
           None if cat.stitch is None else cat.stitch.length, h)
    if key not in _MESHES:
        m = catenary_fe.assemble(cat, h)
        A = (m.K + m.M).tocsr()            # K_eff's pattern
        order = fe.narrower_order(A)
        band = banded.bandwidth(A if order is None else A[order][:, order])
        _MESHES[key] = (int(m.n), max(band, 1), int(m.dropper_cw.size))
    return _MESHES[key]


@dataclass
class Group:
    """The planned runs of one catenary (or, ``count`` > 1, of each of that many catenaries of
    the same size: an iterative kind's designs) and their share of the study's cost."""

    scenario: str | None
    values: dict[str, float]          # the structural parameters that set it apart
    planned: list[tuple] = field(default_factory=list)   # (scenario, speed, values) per planned run
    count: int = 1                    # catenaries it stands for
    rigid: bool = False
    estimate: Estimate | None = None
    runs: int = 0                     # runs asked for on it (store hits included)
    extra: dict = field(default_factory=dict)   # cost [s] on each extra auto candidate (by name)

    @property
    def speeds(self) -> list[float]:
        return [v for _, v, _ in self.planned]

    @property
    def share(self) -> str:
        """Its part of the study's cost, in words."""
        e, n = self.estimate, len(self.planned)
        each = f" each of {self.count} catenaries" if self.count > 1 else ""
        if e is None:
            return f"{n} run{'s' * (n != 1)}{each}: {RIGID_REASON}"
        be = "never" if math.isinf(e.break_even) else f"from {e.break_even:.1f} runs"
        return (f"{n} run{'s' * (n != 1)}{each}: FE ~{e.fe_s:.1f} s, modal analysis ~{e.analysis_s:.1f} s + "
                f"runs ~{e.modal_runs_s:.1f} s (alone, modal would pay {be})")

    def as_json(self, solver: str | None) -> dict:
        e = self.estimate
        out: dict[str, Any] = {"scenario": self.scenario, "values": self.values, "planned_runs": len(self.planned),
                               "runs": self.runs, "solver": solver, "reason": self.share}
        if self.count > 1:
            out["catenaries"] = self.count
        if e is not None:
            out["estimate"] = {"dofs": e.dofs, "band": e.band, "modes": e.modes,
                               "fe_s": round(e.fe_s, 2), "modal_s": round(e.modal_s, 2),
                               "modal_analysis_s": round(e.analysis_s, 2),
                               "break_even_runs": None if math.isinf(e.break_even) else round(e.break_even, 1)}
        return out


@dataclass
class Choice:
    """The study's solver and the totals behind it (over all its catenaries and planned runs)."""

    solver: str
    why: str                          # the costs compared, or why it is given
    catenaries: int = 0
    planned_runs: int = 0
    fe_s: float = 0.0
    analysis_s: float = 0.0
    modal_runs_s: float = 0.0

    @property
    def runs_text(self) -> str:
        return (f"{_plural(self.planned_runs, 'planned run', 'planned runs')} on "
                f"{_plural(self.catenaries, 'catenary', 'catenaries')}")

    @property
    def reason(self) -> str:
        return f"{self.runs_text}: {self.why}" if self.catenaries else self.why

    def as_json(self) -> dict:
        return {"catenaries": self.catenaries, "planned_runs": self.planned_runs, "fe_s": round(self.fe_s, 2),
                "modal_s": round(self.analysis_s + self.modal_runs_s, 2),
                "modal_analysis_s": round(self.analysis_s, 2), "modal_runs_s": round(self.modal_runs_s, 2)}


def _extra_candidates() -> list:
    """The registered ``auto`` solvers beyond FE and modal (whose costs the Estimate holds)."""
    return [s for s in solver_kinds.solvers() if s.auto and s.kind not in ("fe", "modal")]


def _shown(key: tuple) -> dict[str, float]:
    """The parameters of a group key as a reader wants them (6 significant digits)."""
    return {k: float(f"{v:.6g}") for k, v in key[1]}


def _label(kind: str) -> str:
    return "FE" if kind == "fe" else kind


def _plural(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


class SolverPlan:
    """The solver of every run of a study: ``kind(model, scenario, values)`` (the same for all
    of them); ``count`` the runs asked for, ``summary``, ``headline`` and ``describe`` what was
    chosen and why."""

    def __init__(self, ctx):
        self.ctx = ctx
        solver = ctx.study.solver
        self.requested = solver.kind if solver is not None else "auto"
        self.auto = self.requested == "auto" and ctx.model.is_simulation
        self._groups: dict | None = None
        self._choice: Choice | None = None
        self._bases: dict = {}
        self._seen: dict = {}     # catenary key -> runs asked for on it

    # -------------------------------------------------------------- planning
    def _base(self, scenario: str | None) -> str:
        """What of the scenario's model sets its modal basis (its catenary without name and
        irregularity, the solver fields that change the basis): scenarios on one catenary
        share it."""
        if scenario not in self._bases:
            case = self.ctx.planned_case(scenario, {}, self.ctx.speeds[0]).model_dump(mode="json")
            cat = {k: v for k, v in case["catenary"].items() if f"catenary.{k}" not in NOT_STRUCTURAL}
            sol = {k: v for k, v in case["solver"].items() if f"solver.{k}" in STRUCTURAL_SOLVER}
            self._bases[scenario] = canonical_json({"catenary": cat, "solver": sol})
        return self._bases[scenario]

    def _key(self, scenario, values: dict) -> tuple:
        values = {**self.ctx.model_for(scenario).base, **values}
        return (self._base(scenario), tuple(sorted((k, float(v)) for k, v in values.items() if structural(k))))

    def _plan(self) -> dict:
        ctx = self.ctx
        groups: dict[tuple, Group] = {}

        def add(scenario, values, speed, runs=1, count=1):
            key = self._key(scenario, values)
            g = groups.get(key)
            if g is None:
                g = groups[key] = Group(scenario, _shown(key), count=count)
            g.planned += [(scenario, speed, values)] * (runs * ctx.realisations)   # each realisation a run

        if hasattr(ctx.kind, "plan"):
            seen = set()
            for p in ctx.kind.plan(ctx):
                tag = (p.scenario, p.speed, tuple(sorted(p.values.items())))
                if tag not in seen:
                    seen.add(tag)
                    add(p.scenario, p.values, p.speed)
            for v in ctx.speeds:   # the nominal runs every study ends with
                if (None, v, ()) not in seen:
                    add(None, {}, v)
        else:
            designs = max(ctx.kind.budget(ctx) // max(len(ctx.speeds) * len(ctx.scenarios), 1), 1)
            each = any(structural(p.path) for p in ctx.params)   # each design a catenary of its own
            for sc, _ in ctx.scenarios:
                for v in ctx.speeds:
                    if ctx.runs_at(sc, v):
                        add(sc, {}, v, 1 if each else designs, designs if each else 1)
        return groups

    @property
    def groups(self) -> dict:
        if self._groups is None:
            self._groups = self._plan() if self.auto else {}
        return self._groups

    def _estimate(self, g: Group) -> None:
        """The group's cost from the cases of its planned runs (built once by the context)."""
        steps, memo, first = [], {}, None
        for sc, v, values in g.planned:
            timing = tuple(sorted((k, x) for k, x in values.items() if not structural(k)
                                  and k.split(".")[0] in ("solver", "analysis")))
            tag = (sc, v, timing)
            if tag not in memo:
                case = self.ctx.planned_case(sc, values, v)
                if case.catenary.kind == "rigid":
                    g.rigid = True
                    return
                first = first or case
                memo[tag] = steps_of(case)
            steps.append(memo[tag])
        g.estimate = estimate(first, steps)
        # one named catenary: its modes may be in the mode cache already (the cache's keys hold
        # no solver.kind: the planned case tells as the modal one would)
        if g.count == 1 and modes_cached(first):
            g.estimate = dataclasses.replace(g.estimate, modes_cached=True)
        for s in _extra_candidates():
            g.extra[s.name] = s.estimate(first, steps)

    @property
    def choice(self) -> Choice:
        """The study's solver (auto: decided once, over all its planned runs)."""
        if self._choice is not None:
            return self._choice
        if not self.auto:
            self._choice = Choice(self.requested, "given by the study (solver.kind)")
            return self._choice
        gs = list(self.groups.values())
        for g in gs:
            self._estimate(g)
        c = Choice("fe", "", sum(g.count for g in gs), sum(g.count * len(g.planned) for g in gs))
        for g in gs:
            if g.estimate is not None:
                c.fe_s += g.count * g.estimate.fe_s
                c.analysis_s += g.count * g.estimate.analysis_s
                c.modal_runs_s += g.count * g.estimate.modal_runs_s
        modal = f"modal analys{'i' if c.catenaries == 1 else 'e'}s ~{c.analysis_s:.1f} s + runs ~{c.modal_runs_s:.1f} s"
        if any(g.rigid for g in gs):
            c.solver, c.why = "modal", RIGID_REASON
        elif c.analysis_s + c.modal_runs_s < c.fe_s:
            c.solver, c.why = "modal", f"{modal} < FE ~{c.fe_s:.1f} s"
        else:
            c.solver, c.why = "fe", f"FE ~{c.fe_s:.1f} s <= {modal}"
        if not any(g.rigid for g in gs):
            best = c.fe_s if c.solver == "fe" else c.analysis_s + c.modal_runs_s
            for s in _extra_candidates():
                total = sum(g.count * g.extra[s.name] for g in gs if g.estimate is not None)
                if total < best:
                    best, c.solver = total, s.kind
                    c.why = f"{s.name} ~{total:.1f} s < FE ~{c.fe_s:.1f} s and {modal}"
        self._choice = c
        return c

    # -------------------------------------------------------------- use
    def kind(self, model, scenario: str | None, values: dict) -> str:
        """The solver of the run of ``model`` (of ``scenario``) at these values: the study's."""
        return self.choice.solver

    def count(self, scenario: str | None, values: dict) -> None:
        """One more run asked for at these values (store hits included)."""
        if self.auto:
            key = self._key(scenario, values)
            self._seen[key] = self._seen.get(key, 0) + 1
            g = self.groups.get(key)
            if g is not None:
                g.runs += 1

    def summary(self) -> dict:
        """summary.json's ``solver``: what was asked, what ran, and why."""
        if not self.ctx.model.is_simulation:
            return {"requested": None}
        c = self.choice
        out: dict[str, Any] = {"requested": self.requested, "chosen": c.solver, "unit": "study",
                               "runs": {c.solver: self.ctx.evaluation.runs}, "reason": c.reason}
        if not self.auto:
            return out
        gs = list(self.groups.values())
        out["estimate"] = c.as_json()
        out["catenaries"] = {c.solver: len(self._seen)}
        out["groups"] = [g.as_json(c.solver) for g in gs[:SHOWN_GROUPS]]
        out["groups_total"] = len(gs)
        return out

    def headline(self) -> str | None:
        """One line under auto: the solver of the whole study and why."""
        if not self.auto:
            return None
        c = self.choice
        return f"solver auto: {_label(c.solver)} for {c.runs_text}, one solver for the whole study ({c.why})"

    def describe(self, shown: int = 10) -> list[str]:
        """The dry run's lines: the study's solver, then each catenary's share of the cost."""
        if not self.auto:
            return [f"solver {self.requested} (given by the study)"]
        lines = [self.headline()]
        gs = list(self.groups.values())
        for g in gs[:shown]:
            lines.append(f"  {g.values or 'nominal catenary'}{f' [{g.scenario}]' if g.scenario else ''}: {g.share}")
        if len(gs) > shown:
            lines.append(f"  ... and {len(gs) - shown} more catenaries (summary.json solver.groups)")
        return lines
