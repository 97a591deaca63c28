"""``solver: {kind: auto}`` (the studies' default): the study plans its runs, counts how many
share each catenary, and runs a catenary on the modal solver where its modal analysis pays for
itself over those runs, on FE elsewhere.

The choice for one catenary with runs i = 1..n (each with its own speed, hence step count):

    modal  if  A + sum_i R_modal,i  <  sum_i R_fe,i

with the costs estimated from the model before anything runs (``estimate``):

- an FE run, ``FE_S_PER_DOF_BAND_STEP x DOFs x band x steps``: each step is two band products
  and a band substitution of K_eff (``solvers.newmark``), the substitution on the factor padded
  to ``banded.PADDED`` bands where the band fits (so it counts as 8), on the general, slower one
  where it does not (``FE_S_PER_DOF_BAND_STEP_GENERAL``);
- the modal analysis, ``ANALYSIS_S_PER_DOF_MODE x DOFs x modes``: sliced shift-invert Lanczos,
  ~20 modes a slice, each slice a few band factorisations and ~50 band solves
  (``solvers.modal_eigen``), then the residual flexibility;
- a modal run, ``MODAL_S_PER_MODE_STEP x modes x steps`` (batched, ``solvers.batch``).

DOFs and the band come from assembling the catenary (~0.05 s, no statics; once per mesh
geometry, since tensions, masses and stiffnesses leave them as they are); the mode count
below the cut-off from Weyl's law for each wire as a tensioned Euler-Bernoulli beam,
rho w^2 = T k^2 + EI k^4, so N = L k(w_cut) / pi, plus one residual mode per dropper.
The three constants are measured by ``python -m bench.solver_plan``, which also prints the
predicted and the measured break-even (docs/PERFORMANCE.md). Near the break-even the two
solvers cost about the same by definition, so an error in the estimate there costs little;
away from it (one run per catenary, or hundreds of runs on one) the choice is clear-cut.

A run's store key is that of the solver chosen, so an auto study shares runs with a study that
names the same solver. Counted per catenary (its values of the ``catenary.*`` and ``solver.*``
parameters, and the scenario's model): the distinct design points a planned kind (oat, local,
morris, sobol) will run, or, for the iterative kinds (optimise, recommend, pareto), the GA
budget when no catenary parameter varies and the runs of one design (its speeds) when one does.
Not seen by the plan: a modal basis already in the mode cache (a rerun is served by the run
store anyway) and the calibration's extra runs on a design (counted once).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from ..store import canonical_json

# Cost constants [s], measured by ``python -m bench.solver_plan`` on the 2-core development
# machine (2026-12-16, idle): EN 50318:2002 (h 0.5 m, band 5) and the Datong-Xi'an-like line
# (h 0.5 m, band 8, two pantographs; h 1.0 m, band 9) give 1.50 and 1.79 ns (padded, band
# counted as 8), 3.07 ns (general), 348-374 ns and 8.9-13.5 ns.
FE_S_PER_DOF_BAND_STEP = 1.65e-9
FE_S_PER_DOF_BAND_STEP_GENERAL = 3.1e-9
ANALYSIS_S_PER_DOF_MODE = 3.6e-7
MODAL_S_PER_MODE_STEP = 1.2e-8

KINDS = ("auto", "fe", "modal")
SHOWN_GROUPS = 50     # summary.json lists the catenaries one by one up to this many


@dataclass(frozen=True)
class Estimate:
    """The model sizes behind the cost estimate of one catenary (per run: ``steps`` of each)."""

    dofs: int
    band: int
    modes: int
    steps: tuple[int, ...]

    @property
    def fe_s(self) -> float:
        from solvers.banded import PADDED

        per = (FE_S_PER_DOF_BAND_STEP * PADDED if self.band <= PADDED
               else FE_S_PER_DOF_BAND_STEP_GENERAL * self.band)
        return per * self.dofs * sum(self.steps)

    @property
    def analysis_s(self) -> float:
        return ANALYSIS_S_PER_DOF_MODE * self.dofs * self.modes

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


def estimate(case, steps: list[int] | None = None) -> Estimate:
    """Cost model inputs of ``case``'s catenary (``steps``: each run's step count; default the
    case's own run)."""
    from solvers.results import end_time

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
    if steps is None:
        steps = [int(round(end_time(cat, convert.run_params(case)) / case.solver.time_step))]
    return Estimate(dofs, band, modes, tuple(steps))


_MESHES: dict = {}


def _mesh(cat, h: float) -> tuple[int, int, int]:
    """(DOFs, band, droppers) of the catenary's FE mesh, assembled once per geometry."""
    from solvers import banded, catenary_fe

    key = (cat.n_spans, cat.span_length, cat.dropper_positions, cat.messenger_support_stiffness is None,
           None if cat.stitch is None else cat.stitch.length, h)
    if key not in _MESHES:
        m = catenary_fe.assemble(cat, h)
        _MESHES[key] = (int(m.n), max(banded.bandwidth(m.K), 1), int(m.dropper_cw.size))
    return _MESHES[key]


@dataclass
class Group:
    """The runs of one catenary and the solver chosen for them."""

    scenario: str | None
    values: dict[str, float]          # the catenary (and solver) parameters that set it apart
    speeds: list[float]               # one per planned run
    solver: str | None = None
    reason: str = ""
    estimate: Estimate | None = None
    runs: int = 0                     # runs asked for with this solver (store hits included)

    def as_json(self) -> dict:
        e = self.estimate
        out: dict[str, Any] = {"scenario": self.scenario, "values": self.values, "planned_runs": len(self.speeds),
                               "runs": self.runs, "solver": self.solver, "reason": self.reason}
        if e is not None:
            out["estimate"] = {"dofs": e.dofs, "band": e.band, "modes": e.modes,
                               "fe_s": round(e.fe_s, 2), "modal_s": round(e.modal_s, 2),
                               "modal_analysis_s": round(e.analysis_s, 2),
                               "break_even_runs": None if math.isinf(e.break_even) else round(e.break_even, 1)}
        return out


def _shown(key: tuple) -> dict[str, float]:
    """The parameters of a group key as a reader wants them (6 significant digits)."""
    return {k: float(f"{v:.6g}") for k, v in key[1]}


def _catenary_path(path: str) -> bool:
    return path.startswith("catenary.") or path.startswith("solver.")


class SolverPlan:
    """The solver of every run of a study: ``kind(model, scenario, values)``; ``count`` the runs
    asked for, ``summary`` and ``headline`` what was chosen and why."""

    def __init__(self, ctx):
        self.ctx = ctx
        solver = ctx.study.solver
        self.requested = solver.kind if solver is not None else "auto"
        self.auto = self.requested == "auto" and ctx.model.is_simulation
        self._groups: dict | None = None
        self._bases: dict = {}

    # -------------------------------------------------------------- planning
    def _base(self, scenario: str | None) -> str:
        """The scenario's catenary and solver section as given (nominal point, solver kind left
        out): scenarios on one catenary share its groups."""
        if scenario not in self._bases:
            model = self.ctx.model_for(scenario)
            case = model.case(model.base, self.ctx.speeds[0], solver_kind="fe")
            self._bases[scenario] = canonical_json({"catenary": case["catenary"],
                                                    "solver": {**case["solver"], "kind": None}})
        return self._bases[scenario]

    def _key(self, scenario, values: dict) -> tuple:
        values = {**self.ctx.model_for(scenario).base, **values}
        return (self._base(scenario), tuple(sorted((k, float(v)) for k, v in values.items() if _catenary_path(k))))

    def _plan(self) -> dict:
        ctx = self.ctx
        groups: dict[tuple, Group] = {}

        def add(scenario, values, speed, count=1):
            key = self._key(scenario, values)
            g = groups.get(key)
            if g is None:
                g = groups[key] = Group(scenario, _shown(key), [])
            g.speeds += [speed] * count

        if hasattr(ctx.kind, "plan"):
            seen = set()
            for p in ctx.kind.plan(ctx):
                tag = (p.scenario, p.speed, tuple(sorted(p.values.items())))
                if tag not in seen:
                    seen.add(tag)
                    add(p.scenario, p.values, p.speed)
            for v in ctx.speeds:   # the nominal runs every study ends with
                tag = (None, v, ())
                if tag not in seen:
                    seen.add(tag)
                    add(None, {}, v)
        else:
            varies = any(_catenary_path(p.path) for p in ctx.params)
            designs = 1 if varies else max(ctx.kind.budget(ctx) // max(len(ctx.speeds) * len(ctx.scenarios), 1), 1)
            for sc, _ in ctx.scenarios:
                for v in ctx.speeds:
                    if ctx.runs_at(sc, v):
                        add(sc, {}, v, designs)
        return groups

    @property
    def groups(self) -> dict:
        if self._groups is None:
            self._groups = self._plan() if self.auto else {}
        return self._groups

    def _decide(self, g: Group, model) -> None:
        case = model.build({**model.base, **g.values}, g.speeds[0] if g.speeds else self.ctx.speeds[0],
                           solver_kind="fe")
        if case.catenary.kind == "rigid":
            g.solver, g.reason = "modal", "the conductor rail is solved by modal superposition only"
            return
        from solvers.results import end_time

        from ..config import convert

        cat, steps = convert.catenary_params(case.catenary), []
        for v in g.speeds or [case.operation.speed_kmh]:
            run = dataclasses.replace(convert.run_params(case), speed=v / 3.6)
            steps.append(int(round(end_time(cat, run) / case.solver.time_step)))
        e = g.estimate = estimate(case, steps)
        n = len(steps)
        be = "never" if math.isinf(e.break_even) else f"from {e.break_even:.1f} runs"
        if e.modal_s < e.fe_s:
            g.solver = "modal"
            g.reason = (f"{n} runs on this catenary: modal analysis ~{e.analysis_s:.1f} s + runs ~{e.modal_runs_s:.1f} s "
                        f"< FE ~{e.fe_s:.1f} s (modal pays {be})")
        else:
            g.solver = "fe"
            g.reason = (f"{n} run{'s' * (n != 1)} on this catenary: FE ~{e.fe_s:.1f} s <= modal analysis "
                        f"~{e.analysis_s:.1f} s + runs ~{e.modal_runs_s:.1f} s (modal pays {be})")

    # -------------------------------------------------------------- use
    def kind(self, model, scenario: str | None, values: dict) -> str:
        """The solver of the run of ``model`` (of ``scenario``) at these parameter values."""
        if not self.auto:
            return self.requested
        key = self._key(scenario, values)
        g = self.groups.get(key)
        if g is None:   # a design the plan did not list (an iterative kind's): its own runs
            g = self.groups[key] = Group(scenario, _shown(key),
                                         [v for v in self.ctx.speeds if self.ctx.runs_at(scenario, v)])
        if g.solver is None:
            self._decide(g, model)
        return g.solver

    def count(self, scenario: str | None, values: dict) -> None:
        """One more run asked for at these values (store hits included)."""
        if self.auto:
            g = self.groups.get(self._key(scenario, values))
            if g is not None:
                g.runs += 1

    def summary(self) -> dict:
        """summary.json's ``solver``: what was asked, the runs per solver and why."""
        out: dict[str, Any] = {"requested": self.requested}
        if not self.ctx.model.is_simulation:
            return {"requested": None}
        if not self.auto:
            out["runs"] = {self.requested: self.ctx.runs}
            out["reason"] = "given by the study (solver.kind)"
            return out
        used = [g for g in self.groups.values() if g.solver is not None]
        runs: dict[str, int] = {}
        cats: dict[str, int] = {}
        for g in used:
            runs[g.solver] = runs.get(g.solver, 0) + g.runs
            cats[g.solver] = cats.get(g.solver, 0) + 1
        out["runs"] = runs
        out["catenaries"] = cats
        out["groups"] = [g.as_json() for g in used[:SHOWN_GROUPS]]
        out["groups_total"] = len(used)
        return out

    def headline(self) -> str | None:
        """One line: which solver ran how many runs on how many catenaries, and why."""
        if not self.auto:
            return None
        used = [g for g in self.groups.values() if g.solver is not None]
        parts = []
        for kind in ("modal", "fe"):
            gs = [g for g in used if g.solver == kind]
            if not gs:
                continue
            n = sum(len(g.speeds) for g in gs)
            ests = [g.estimate for g in gs if g.estimate is not None]
            why = ""
            if ests:
                per = sorted(len(e.steps) for e in ests)
                be = sorted(e.break_even for e in ests)
                mid = be[len(be) // 2]
                each = "" if len(gs) == 1 else (f"{per[0]}" if per[0] == per[-1] else f"{per[0]}-{per[-1]}") + " runs each; "
                why = (f" ({each}modal pays from ~{mid:.0f} runs on a catenary)" if not math.isinf(mid)
                       else f" ({each}modal never pays here)")
            elif gs[0].reason:
                why = f" ({gs[0].reason})"
            label = "FE" if kind == "fe" else "modal"
            parts.append(f"{label} for {n} planned runs on {len(gs)} catenar{'ies' if len(gs) != 1 else 'y'}{why}")
        return "solver auto: " + "; ".join(parts) if parts else None
