"""'What to do next' at the top of an optimise, recommend or pareto report: the parameters of the
answer that sit on a bound (widen it), the searches stopped by a cap while still improving (raise
it), and the warnings and failed checks that touch the answer (look at them before trusting it).
Read from summary.json and runs.parquet only."""
from __future__ import annotations

from .. import study_kinds
from .buildable import bound_notes
from .data import runs_for
from .html import Note, Section
from .load import Results, speed_label
from .optimise import Target, bound_side, capped_searches, objective_column, rows_at, targets_of


def _bounds(res: Results, targets: list[Target], col: str) -> list[Note]:
    """The answer's parameters on a bound, with the study's probe past it (``buildable.bound_notes``)."""
    r = res.result
    if res.kind == "recommend":
        return bound_notes(res, "recommended", r.get("recommended") or {}, r.get("recommended_at_bound"),
                           r.get("recommended_beyond_bound") or {}, col)
    if res.kind == "pareto":
        knee = (r.get("knee") or {}).get("parameters") or {}
        sides = {p: bound_side(res, p, x) for p, x in knee.items()}
        return bound_notes(res, "the knee of the front", knee, {p: s for p, s in sides.items() if s}, None, col)
    out = []
    for t in targets:
        opt = t.block.get("optimum") if isinstance(t.block.get("optimum"), dict) else {}
        out += bound_notes(res, f"optimum {t.label}", opt.get("values") or {}, opt.get("at_bound"),
                           opt.get("beyond_bound") or {}, col)
    return out


def _ga_still_improving(res: Results, targets: list[Target]) -> list[str]:
    """The GA's best changed in its last generation (optimise, recommend), or the front grew in
    it (pareto): more generations may do better."""
    out = []
    if res.kind == "pareto":
        h = res.result.get("history") or []
        sur = isinstance(res.result.get("surrogate"), dict)   # a GP search: batches, not generations
        if len(h) >= 2 and h[-1].get("front_size") != h[-2].get("front_size"):
            out.append(f"the front changed size in the last {'batch' if sur else 'generation'} "
                       f"({h[-2].get('front_size')} → {h[-1].get('front_size')} designs): more "
                       f"{'runs (options.surrogate.runs)' if sur else 'generations (options.ga.generations)'} "
                       "may fill it in.")
        return out
    for t in targets:
        h = (t.block.get("ga") or {}).get("history") if isinstance(t.block.get("ga"), dict) else None
        if isinstance(h, list) and len(h) >= 2 and h[-1].get("best_objective") != h[-2].get("best_objective"):
            out.append(f"{t.label}: the GA's best still improved in its last generation ({len(h)} generations): "
                       "more generations (options.ga.generations) may give the descent a better start.")
    return out


def _designs(res: Results, targets: list[Target]) -> list[tuple[str, dict, float]]:
    """(label, design, speed) of the answer: each optimum, the recommended setting, the knee."""
    r = res.result
    if res.kind == "recommend" and r.get("recommended"):
        return [("recommended setting", r["recommended"], v) for v in res.speeds]
    if res.kind == "pareto" and (r.get("knee") or {}).get("parameters"):
        return [("knee", r["knee"]["parameters"], v) for v in res.speeds]
    return [(f"optimum {t.label}", (t.block.get("optimum") or {}).get("values") or {}, v)
            for t in targets for v in t.speeds if (t.block.get("optimum") or {}).get("values")]


def _warnings(res: Results, targets: list[Target]) -> list[str]:
    out = []
    for label, design, v in _designs(res, targets):
        rows = rows_at(res, design, v)
        codes = sorted({c for w in rows.get("warnings", []) for c in str(w or "").split(",") if c.strip()})
        if codes:
            out.append(f"{label} at {speed_label(v)}: its run carries the warning(s) {', '.join(codes)} "
                       "(runs.parquet, column warnings; workbench/plausibility.py): check them before building it.")
    for t in targets:
        opt = t.block.get("optimum") if isinstance(t.block.get("optimum"), dict) else {}
        if opt and opt.get("feasible") is False:
            bad = [n for n, g in (opt.get("violations") or {}).items() if g is not None and g > 0]
            out.append(f"optimum {t.label} violates {', '.join(bad) or 'a constraint'}: no feasible design was "
                       "found; loosen the constraint or widen the bounds.")
    for key, node in sorted((res.summary.get("nominal_checks") or {}).items()):
        ws = (node or {}).get("warnings") or []
        if ws:
            out.append(f"the nominal design at {speed_label(float(key))} carries "
                       f"{', '.join(sorted({w.get('code', '?') for w in ws}))}: the comparison with it inherits them.")
    n = (res.summary.get("provenance") or {}).get("calibration_unconverged")
    if n:
        out.append(f"{n} design points did not reach the calibration's tolerance (provenance.calibration_unconverged): "
                   "raise calibration.max_iterations.")
    return out


def section(res: Results) -> Section | None:
    kind = study_kinds.find(res.kind)
    if kind is None or not kind.next_steps:
        return None
    s = Section("next", "What to do next",
                intro="Read from the answer before using it: parameters on a bound, searches stopped by a cap, "
                      "warnings at the answer.")
    df = runs_for(res)
    col = objective_column(res, df) if df is not None else res.objective["output"]
    if res.kind == "pareto":
        col = ", ".join(o.get("output", "") for o in res.result.get("objectives") or []) or col
    # recommend: each speed's own optimum (result.optima), whose caps matter for the recommendation
    targets = targets_of(res, df) if res.kind != "pareto" else []
    notes = _bounds(res, targets, col)
    notes += [Note(text, "bad") for t in targets for text in capped_searches(res, t)]
    notes += [Note(text, "next") for text in [*_ga_still_improving(res, targets), *_warnings(res, targets)]]
    if not notes:
        s.add(Note("Nothing to do first: no parameter of the answer on a bound, no search stopped by a cap, "
                   "no warning at the answer.", "good"))
        return s
    for n in notes:
        n.text = n.text[0].upper() + n.text[1:]
    s.add(*notes)
    return s
