"""Load a study, run it (or describe it: dry run) and write ``results/<study>/``
following docs/RESULTS_FORMAT.md."""
from __future__ import annotations

import hashlib
import json
import math
import platform
import time
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

import pandas as pd
import yaml

from ..config import ConfigError
from .. import study_kinds
from ..engine.store import FileStore, atomic_write, canonical_json
from .context import Context
from .points import Point
from .spec import Study, checked, read_study
from .steps import speed_label

PACKAGES = ("numpy", "scipy", "pandas", "pydantic", "SALib", "pymoo", "scikit-learn", "joblib", "dask", "distributed",
            "numba")


def _source(study) -> tuple[Study, str, str, Path, str]:
    """(study, text, source, base folder, default name) of a study file, a mapping or a Study."""
    if isinstance(study, (str, Path)):
        path = Path(study)
        spec, text = read_study(path)
        return spec, text, str(path), path.parent, path.stem
    source = "<study>"
    if isinstance(study, Study):
        data = study.model_dump(mode="json", by_alias=True, exclude_defaults=True)
        data["schema"] = 1
    elif isinstance(study, dict):
        data = study
        if "schema" not in data:
            raise ConfigError(f"{source}: schema: missing; give 'schema': 1 (the study file version)")
    else:
        raise ConfigError(f"{source}: a study is a YAML file path, a mapping or a workbench.Study, "
                          f"not {type(study).__name__}")
    spec = checked(Study, data, source)
    return spec, yaml.safe_dump(data, sort_keys=False), source, Path.cwd(), spec.name or content_name(spec)


def content_name(spec: Study) -> str:
    """The results folder of a study given without ``name`` (a mapping or a ``Study``): its kind and
    the first 10 hex digits of the sha256 of its validated content, e.g. ``oat_3f9a1c2b7e``; the same
    study gets the same folder, a different one never overwrites it."""
    digest = hashlib.sha256(canonical_json(spec.model_dump(mode="json", by_alias=True)).encode()).hexdigest()
    return f"{spec.kind}_{digest[:10]}"


def prepare(study, *, jobs: int | None = None, scheduler: str | None = None,
            store: str | Path | None = None, progress: bool = True, oversubscribe: bool | None = None) -> Context:
    """The study's context, everything checked before any run: ``study`` is a YAML file path, a
    mapping as the file would hold it, or a ``Study`` (relative model files then resolve against
    the working directory)."""
    study, text, path, base, stem = _source(study)
    if study.name is not None and (not study.name or "/" in study.name or study.name.startswith(".")):
        raise ConfigError(f"{path}: name: '{study.name}' must be a plain folder name")
    ctx = Context(study, path, base, study_kinds.get(study.kind).study,
                  store=FileStore(store or study.execution.store), jobs=jobs or study.execution.jobs,
                  scheduler=scheduler or study.execution.scheduler, progress=progress)
    ctx.text = text
    ctx.name = study.name or stem
    ctx.oversubscribe = study.execution.oversubscribe if oversubscribe is None else oversubscribe
    if hasattr(ctx.kind, "check"):
        ctx.kind.check(ctx)
    if ctx.model.is_simulation:   # the nominal design at every speed must be a meaningful run
        from ..plausibility import check_speed

        for v in ctx.speeds:
            for sc, _ in ctx.scenarios:
                model = ctx.model_for(sc)
                try:   # any solver: the wave speed is the wire's (so auto's plan is not needed yet)
                    check_speed(model.build(model.base, v, solver_kind="fe"))
                except ConfigError as exc:
                    where = f", scenario {sc}" if sc else ""
                    raise ConfigError(f"{path}: speeds_kmh: {v:g} km/h{where}, nominal design: {exc}") from None
    return ctx


def _clean(obj):
    """JSON-safe: non-finite floats -> null, tuples -> lists, keys -> str."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def resolved(ctx: Context) -> dict:
    return _clean({
        "study": ctx.study.model_dump(mode="json", by_alias=True),
        "model": "simulation" if ctx.model.is_simulation else f"function:{ctx.model.fn.name}",
        "speeds_kmh": ctx.speeds,
        "objective": {"output": ctx.output, "pantograph": ctx.pantograph},
        "outputs": ctx.outputs,
        "parameters": [{"path": p.path, "nominal": p.nominal, "bounds": p.bounds, "segments": p.segments}
                       for p in ctx.params],
        "options": ctx.options.model_dump(mode="json"),
        "nominal_case": {speed_label(v): ctx.model.point_case({}, v) for v in ctx.speeds},
    })


DRY_RUN_LOOKUP_MAX = 5000   # planned runs a dry run builds, keys and looks up in the store (~2 ms each)


def describe(ctx: Context) -> str:
    """The dry run: what would run, and how much of it the store already has.  A plan of more
    than ``DRY_RUN_LOOKUP_MAX`` runs is counted (the kind's ``count``) but not built: neither its
    store look-up nor the auto solver's costing (which the run does) is done."""
    lines = [f"study '{ctx.name}' ({ctx.study.kind}) on "
             f"{'simulation' if ctx.model.is_simulation else 'function ' + ctx.model.fn.name}, "
             f"speeds {', '.join(map(speed_label, ctx.speeds))} km/h, objective {ctx.output} of pantograph {ctx.pantograph}"]
    for p in ctx.params:
        lines.append(f"  {p.path}: nominal {p.nominal}, bounds {list(p.bounds) if p.bounds else '-'}"
                     + (f", {p.segments} segments ({p.bits} bits)" if study_kinds.get(ctx.study.kind).design else ""))
    big = False
    if hasattr(ctx.kind, "plan"):
        each = f" x {ctx.realisations} realisations" if ctx.realisations > 1 else ""
        calib = "; calibration iterates each" if ctx.calibration else ""
        n = ctx.kind.count(ctx) if hasattr(ctx.kind, "count") else None
        big = n is not None and n * ctx.realisations > DRY_RUN_LOOKUP_MAX
        if big:
            lines.append(f"{n} runs planned{each}; not looked up in the store {ctx.store.root} (a dry run looks "
                         f"up at most {DRY_RUN_LOOKUP_MAX} runs; the study looks up each as it goes){calib}")
        else:
            pts = ctx.kind.plan(ctx)
            keys = {j.key for p in pts for j in ctx.model.point_jobs(p.values, p.speed, ctx.runner.version)}
            have = sum(ctx.store.get_valid(k) is not None for k in keys)   # failed runs are recomputed
            lines.append(f"{len(pts)} runs planned{each} ({len(keys)} distinct), {have} already in the store "
                         f"{ctx.store.root}{calib}")
    else:
        ps = getattr(ctx.options, "pattern_search", None)
        after = (", then descent" + (" and pattern search" if ps.enabled else "")) if ps is not None else ""
        each = f" (each of {ctx.realisations} realisations)" if ctx.realisations > 1 else ""
        phase = "surrogate search" if getattr(ctx.options, "surrogate", None) is not None else "GA phase"
        lines.append(f"{phase}: up to {ctx.kind.budget(ctx)} runs{each}{after}; store {ctx.store.root}")
    if ctx.model.is_simulation:   # one solver for the whole study, and why
        if big and ctx.solver_plan.auto:
            lines.append(f"solver auto: chosen when the study runs (a dry run costs plans of at most "
                         f"{DRY_RUN_LOOKUP_MAX} runs)")
        else:
            lines += ctx.solver_plan.describe()
    return "\n".join(lines)


def _provenance(ctx: Context, res: dict, wall: float) -> dict:
    def version(name):
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            return None

    return {"workbench_version": version("pantograph-workbench"), "solver_version": ctx.runner.version,
            "config_hash": hashlib.sha256(canonical_json(res).encode()).hexdigest()[:16],
            "runs": ctx.evaluation.runs, "store_hits": ctx.evaluation.hits,
            "computed": len(ctx.evaluation.session_keys),
            "damaged_records": ctx.store.damage_summary(),
            "calibration_unconverged": ctx.evaluation.calibration_unconverged, "wall_s": round(wall, 3),
            "python": platform.python_version(), "packages": {p: version(p) for p in PACKAGES},
            "created": datetime.now(timezone.utc).isoformat(timespec="seconds")}


FAILED_RUNS_FILE = "failed_runs.json"
REALISATIONS_FILE = "realisations.parquet"


def realisations_summary(ctx: Context) -> dict:
    """summary.json's ``realisations``: how many, of which random inputs, and what the kind does
    with them (docs/STUDIES.md, "Random inputs")."""
    from ..realisations import CONFIDENCE, random_paths

    n = ctx.realisations
    out = {"count": n}
    if ctx.model.is_simulation:
        out["random_inputs"] = random_paths(ctx.model.point_case({}, ctx.speeds[0]))
    if n > 1:
        out["confidence"] = CONFIDENCE
        out["file"] = REALISATIONS_FILE
        out["use"] = study_kinds.get(ctx.study.kind).realisations
    return out


def nominal_checks(ctx: Context, nominal: list) -> tuple[dict, list[str]]:
    """The nominal design's EN 50367 verdict and warnings per speed, and the headline lines that
    say when it fails, its run failed, or its run carries warnings."""
    from ..standards import en50367_verdict

    out, lines = {}, []
    for v, ev in zip(ctx.speeds, nominal):
        node = {"warnings": ev.warnings, "failed": ev.error}
        if ev.failed:
            lines.append(f"nominal design at {speed_label(v)} km/h: the run failed ({ev.error})")
        elif ctx.model.is_simulation:
            verdicts = [en50367_verdict(s, v) for s in ev.outputs]
            node["en50367"] = [{"pass": ok, "failures": why} for ok, why in verdicts]
            bad = [f"pantograph {j}: {'; '.join(why)}" for j, (ok, why) in enumerate(verdicts) if not ok]
            if bad:
                lines.append(f"nominal design FAILS EN 50367 at {speed_label(v)} km/h ({'; '.join(bad)})")
        for w in ev.warnings:
            lines.append(f"nominal design at {speed_label(v)} km/h: warning: {w['message']}")
        out[speed_label(v)] = node
    return out, lines


def _wave_figures(ctx: Context) -> dict | None:
    """The nominal catenary's wave figures at the study's speeds (plausibility.wave_figures; null
    for a rigid catenary or a test function), for the report, which imports no solver."""
    from ..plausibility import wave_figures

    if not ctx.model.is_simulation or not ctx.speeds:
        return None
    return wave_figures(ctx.model.point_case({}, ctx.speeds[0])["catenary"], ctx.speeds)


def _trust(ctx: Context, folder: Path) -> tuple[dict, dict, list[str]]:
    """(failed_runs, warnings) of summary.json and the headline lines about them."""
    evaluation = ctx.evaluation
    failed = {"count": len(evaluation.failures), "file": FAILED_RUNS_FILE if evaluation.failures else None}
    by_code: dict[str, int] = {}
    for w in evaluation.warned.values():
        for c in w["codes"]:
            by_code[c] = by_code.get(c, 0) + 1
    warnings = {"runs": len(evaluation.warned), "by_code": by_code}
    lines = []
    if evaluation.failures:
        how = ("left out of the indices" if study_kinds.get(ctx.study.kind).sensitivity
               else "treated as infeasible designs")
        lines.append(f"{len(evaluation.failures)} runs failed ({how}); listed in {folder / FAILED_RUNS_FILE}")
    if by_code:
        lines.append(f"{len(evaluation.warned)} runs carry warnings: "
                     + ", ".join(f"{c} {n}" for c, n in sorted(by_code.items())) + " (runs.parquet, column warnings)")
    return failed, warnings, lines


def damage_lines(store) -> list[str]:
    """The headline line of the damaged store records this study found (and recomputed)."""
    d = store.damage_summary()
    if not d["count"]:
        return []
    kinds = ", ".join(f"{k} {n}" for k, n in sorted(d["by_kind"].items()))
    return [f"{d['count']} damaged records recomputed ({kinds}); moved to {d['quarantine']}"]


def planned_runs(ctx: Context) -> int:
    """The study's run count as planned (distinct runs; the GA's budget for iterative kinds):
    the length of its progress bar, which store hits shorten and extra runs lengthen."""
    if hasattr(ctx.kind, "plan"):   # distinct design points: no case is built just to size a bar
        return ctx.realisations * len({(p.speed, tuple(sorted(p.values.items()))) for p in ctx.kind.plan(ctx)})
    return ctx.realisations * ctx.kind.budget(ctx)


def run_study(ctx: Context, results_root: str | Path = "results") -> dict:
    """Run the study and write ``results/<study>/``; however it ends, the stale claims and
    marks that killed studies left in the store are removed (``RunStore.sweep``)."""
    try:
        return _run_study(ctx, results_root)
    finally:
        try:
            ctx.store.sweep()
        except OSError:
            pass   # a read-only store: the next study sweeps


def _run_study(ctx: Context, results_root: str | Path) -> dict:
    t0 = time.perf_counter()
    from .warm_up import warm_up_study

    warm_up_study(ctx)         # a first run's compilation, said and done before the bar's clock starts
    if ctx.progress is True:   # one bar (or plain lines off a terminal) over the whole study
        from ..progress import Progress

        ctx.progress = Progress(planned_runs(ctx), ctx.name)
    try:
        _nominal_with_histories(ctx)
        result, headline = ctx.kind.run(ctx)
    finally:
        if hasattr(ctx.progress, "close"):
            ctx.progress.close()
            ctx.progress = False   # the histories of the nominal and optimum are quick
    nominal = ctx.evaluate([Point({}, v, {"phase": "nominal"}) for v in ctx.speeds], "nominal", record=False)
    folder = Path(results_root) / ctx.name
    checks, check_lines = nominal_checks(ctx, nominal)
    failed, warnings, trust_lines = _trust(ctx, folder)
    solver_line = ctx.solver_plan.headline()
    real = realisations_summary(ctx)
    if ctx.realisations > 1:
        trust_lines.append(f"every design point: {ctx.realisations} realisations of the random inputs "
                           f"({', '.join(real['random_inputs'])}); {real['use']}; 95 % intervals in summary.json")
    headline = "\n".join([headline, *check_lines, *trust_lines, *([solver_line] if solver_line else [])])
    res = resolved(ctx)
    summary = _clean({
        "schema": 1, "study": ctx.name, "kind": ctx.study.kind,
        "objective": {"output": ctx.output, "pantograph": ctx.pantograph},
        "speeds_kmh": ctx.speeds,
        "parameters": [{"path": p.path, "nominal": p.nominal, "bounds": p.bounds} for p in ctx.params],
        "provenance": _provenance(ctx, res, time.perf_counter() - t0),
        "nominal": {speed_label(v): ev.outputs for v, ev in zip(ctx.speeds, nominal)},
        **({"nominal_intervals": {speed_label(v): ev.intervals for v, ev in zip(ctx.speeds, nominal)}}
           if ctx.realisations > 1 else {}),
        "realisations": real,
        "nominal_checks": checks, "failed_runs": failed, "warnings": warnings,
        "catenary_figures": _wave_figures(ctx),
        "solver": ctx.solver_plan.summary(),
        "result": result, "headline": headline})
    _write(folder, ctx, res, summary, nominal)
    # damaged records found in any phase, the histories' included
    summary["provenance"]["damaged_records"] = ctx.store.damage_summary()
    summary["headline"] = "\n".join([summary["headline"], *damage_lines(ctx.store)])
    summary["provenance"]["wall_s"] = round(time.perf_counter() - t0, 3)
    atomic_write(folder / "summary.json", lambda fh: fh.write(json.dumps(summary, indent=1).encode()))
    return summary


def _nominal_with_histories(ctx: Context) -> None:
    """The nominal runs (realisation 0 at each speed) computed once, with their histories, before
    the kind runs: the kind's own nominal runs, the final nominal evaluation and the nominal
    histories written with the results are then store hits, not the same runs again.  Not with a
    calibration (the nominal's calibrated lift force is only known once it has been calibrated)."""
    if not ctx.model.is_simulation or ctx.calibration is not None:
        return
    cases = [ctx.model.point_jobs({}, v, ctx.runner.version)[0] for v in ctx.speeds]
    ctx.evaluation.execute(cases, "nominal", histories=True)


def _write(folder: Path, ctx: Context, res: dict, summary: dict, nominal) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    failed = folder / FAILED_RUNS_FILE
    evaluation = ctx.evaluation
    if evaluation.failures:
        atomic_write(failed, lambda fh: fh.write(json.dumps(_clean(list(evaluation.failures.values())), indent=1).encode()))
    else:
        failed.unlink(missing_ok=True)
    atomic_write(folder / "study.yaml", lambda fh: fh.write(ctx.text.encode()))
    atomic_write(folder / "resolved.json", lambda fh: fh.write(json.dumps(res, indent=1).encode()))
    table = pd.DataFrame(evaluation.rows)
    atomic_write(folder / "runs.parquet", lambda fh: table.to_parquet(fh, index=False))
    per = folder / REALISATIONS_FILE
    if evaluation.realisation_rows:
        samples = pd.DataFrame(evaluation.realisation_rows)
        atomic_write(per, lambda fh: samples.to_parquet(fh, index=False))
    else:
        per.unlink(missing_ok=True)
    if ctx.model.is_simulation:
        import numpy as np

        # the histories of realisation 0 (the run the model names)
        cases = [ctx.model.point_jobs(ev.values, v, ctx.runner.version)[0] for v, ev in zip(ctx.speeds, nominal)]
        outs = ctx.evaluation.execute(cases, "nominal histories", histories=True)
        for v, o in zip(ctx.speeds, outs):
            if o.error:   # a failed run has no histories (failed_runs.json says why)
                continue
            arrays = ctx.store.histories(o.key)
            atomic_write(folder / "nominal" / f"speed_{speed_label(v)}.npz",
                          lambda fh, a=arrays: np.savez_compressed(fh, **a))
        _write_optimum_histories(folder, ctx, summary["result"])
        _write_elasticity(folder, ctx)


ELASTICITY_FILE = "elasticity.json"


def _write_elasticity(folder: Path, ctx: Context) -> None:
    """``elasticity.json``: the nominal catenary's static elasticity along a middle span (one statics
    solve, ``workbench.statics.elasticity``, on the study's element length), for the report, which never
    computes; none for a rigid conductor rail (it has no contact-wire elasticity)."""
    from ..statics import elasticity

    path = folder / ELASTICITY_FILE
    case = ctx.model.point_case({}, ctx.speeds[0])
    if case["catenary"].get("kind") == "rigid":
        path.unlink(missing_ok=True)
        return
    try:
        data = elasticity(case["catenary"], points=25, element_length=case["solver"]["element_length"],
                          speeds_kmh=ctx.speeds)
    except ValueError:   # a line the statics cannot set up (ConfigError too): the report says it has none
        path.unlink(missing_ok=True)
        return
    atomic_write(path, lambda fh: fh.write(json.dumps(_clean(data), indent=1).encode()))


def optimum_designs(ctx: Context, result: dict) -> dict[float, dict[str, float]]:
    """speed -> values of the optimum found for that speed (calibrated lift force included), from an
    optimise result ({"targets": ...}) or a recommend result ({"optima": ...})."""
    targets = (result or {}).get("targets") or (result or {}).get("optima") or {}
    if not isinstance(targets, dict):   # pareto: optima is a list of front points, no per-speed optimum
        return {}
    out = {}
    for t in targets.values():
        opt = (t or {}).get("optimum") or {}
        if not opt.get("values"):
            continue
        for v in t.get("speeds", []):
            values = dict(opt["values"])
            cal = opt.get("calibrated") or {}
            if ctx.calibration is not None and speed_label(v) in cal:
                values[ctx.calibration.path] = cal[speed_label(v)]
            out[v] = values
    return out


def _write_optimum_histories(folder: Path, ctx: Context, result: dict) -> None:
    """``optimum/speed_<kmh>.npz``: time histories of each speed's optimum (same format as nominal/)."""
    import numpy as np

    designs = optimum_designs(ctx, result)
    if not designs:
        return
    speeds = sorted(designs)
    cases = [ctx.model.point_jobs(designs[v], v, ctx.runner.version)[0] for v in speeds]
    outs = ctx.evaluation.execute(cases, "optimum histories", histories=True)
    for v, o in zip(speeds, outs):
        if o.error:
            continue
        arrays = ctx.store.histories(o.key)
        atomic_write(folder / "optimum" / f"speed_{speed_label(v)}.npz",
                      lambda fh, a=arrays: np.savez_compressed(fh, **a))
