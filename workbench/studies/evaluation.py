"""A study's runs and their bookkeeping: ``Evaluation.evaluate(points)`` runs design points
through the store and the executors (with the optional lift-force calibration) and records one
``runs.parquet`` row per run and pantograph (and with realisations one ``realisations.parquet``
row per realisation), the failed runs, the runs with warnings, and the run counts that
``summary.json``'s provenance gives."""
from __future__ import annotations

from ..engine.execute import execute
from .points import Eval, Point


class Evaluation:
    """The runs of one study (``Context.evaluation``); it reads the resolved study, the store
    and the execution settings from the context at each call."""

    def __init__(self, ctx):
        self.ctx = ctx
        self.rows: list[dict] = []     # one per (run asked for, pantograph); point = n-th run asked
        self.realisation_rows: list[dict] = []   # realisations > 1: one per (point, realisation, pantograph)
        self.runs = self.hits = 0
        self.session_keys: set[str] = set()   # computed during this study: not "from the store"
        self.calibration_unconverged = 0
        self.failures: dict[str, dict] = {}   # run key -> {speed_kmh, values, error}: failed runs
        self.warned: dict[str, dict] = {}     # run key -> {speed_kmh, values, codes}: runs with warnings

    def execute(self, jobs: list, desc: str, histories: bool = False) -> list:
        """The outcomes of ``jobs`` run with the study's store and execution settings; the runs
        computed (not served from the store) count as this study's."""
        ctx = self.ctx
        outs = execute(jobs, ctx.runner, ctx.store, jobs=ctx.jobs, scheduler=ctx.scheduler, histories=histories,
                       progress=ctx.progress, desc=desc, oversubscribe=ctx.oversubscribe)
        self.session_keys.update(o.key for o in outs if not o.from_store)
        return outs

    def evaluate(self, points: list[Point], desc: str = "runs", record: bool = True) -> list[Eval]:
        """Run the points (through the store); ``record=False`` keeps them out of runs.parquet."""
        if self.ctx.calibration is not None:
            return self._calibrated(points, desc, record)
        return self._evaluate(points, desc, record)

    def _evaluate(self, points: list[Point], desc: str, record: bool) -> list[Eval]:
        ctx = self.ctx
        # the jobs of each design point (one per realisation), built once, here on the client
        groups = [ctx.model_for(p.scenario).point_jobs(p.values, p.speed, ctx.runner.version) for p in points]
        flat = self.execute([j for g in groups for j in g], desc)
        it = iter(flat)
        per_point = [[next(it) for _ in g] for g in groups]
        evals = []
        cal_path = ctx.calibration.path if ctx.calibration else None
        for p, outs, case in zip(points, per_point, groups):
            for o in outs:
                o.from_store = o.from_store and o.key not in self.session_keys
            values = {q.path: p.values.get(q.path, ctx.model.base.get(q.path, q.nominal)) for q in ctx.params}
            if cal_path:
                values[cal_path] = p.values.get(cal_path, ctx.model.nominal(cal_path))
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

    def _failed_outputs(self) -> list[dict]:
        ctx = self.ctx
        count = ctx.study.pantographs.count if ctx.model.is_simulation else 1
        return [dict.fromkeys(ctx.model.outputs, float("nan")) for _ in range(count)]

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
        ctx = self.ctx
        ctx.solver_plan.count(p.scenario, p.values)
        self.runs += 1
        self.hits += all(o.from_store for o in outs)
        n = len(outs)
        scenario = {"scenario": p.scenario} if ctx.study.scenarios else {}
        for j, raw in enumerate(ev.outputs):
            # columns in the model's order whether the run is fresh or from the (sorted) store
            row_outs = {k: raw[k] for k in [*ctx.model.outputs, *sorted(raw)] if k in raw}
            ci = {f"{k}_ci95": ev.intervals[j][k]["ci95"] for k in row_outs
                  if ev.intervals is not None and k in ev.intervals[j]}
            self.rows.append({"run_key": ev.key, "point": self.runs - 1, "speed_kmh": float(p.speed),
                              "pantograph": j, **values, **row_outs, **ci,
                              **({"realisations": n} if ctx.realisations > 1 else {}),
                              "from_store": all(o.from_store for o in outs),
                              "wall_s": float(sum(o.result.get("wall_s", 0.0) for o in outs)),
                              "status": "failed" if ev.error else "ok", "error": ev.error,
                              **({"solver": case["solver"]["kind"]} if "solver" in case else {}),
                              "warnings": ",".join(sorted({w["code"] for w in ev.warnings
                                                           if w.get("pantograph", j) == j})),
                              **scenario, **p.tags})
            if n > 1 and ev.samples is not None:
                for r, (o, s) in enumerate(zip(outs, ev.samples)):
                    self.realisation_rows.append({"run_key": o.key, "point": self.runs - 1, "realisation": r,
                                                  "speed_kmh": float(p.speed), "pantograph": j, **values,
                                                  **{k: s[j][k] for k in row_outs if k in s[j]},
                                                  **scenario, **p.tags})

    def _calibrated(self, points: list[Point], desc: str, record: bool) -> list[Eval]:
        """Secant iteration on the lift force until |mean - target| <= tolerance (seed 004)."""
        ctx = self.ctx
        cal = ctx.calibration
        force = [float(p.values.get(cal.path, ctx.model.nominal(cal.path))) for p in points]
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
                mean = ctx.value(ev, "mean")
                err = mean - cal.target(points[i].speed)
                if abs(err) <= cal.tolerance:
                    continue
                slope = 1.0  # mean force ~ lift force + constant: unit slope as a first guess
                if prev[i] is not None and abs(force[i] - prev[i][0]) > 1e-12:
                    s = (mean - prev[i][1]) / (force[i] - prev[i][0])
                    slope = s if 0.05 < s < 20 else 1.0
                prev[i] = (force[i], mean)
                force[i] = min(max(force[i] - err / slope, 0.01), 1000.0)  # schema range of lift forces
                still.append(i)
            active = still
            if not active:
                break
        self.calibration_unconverged += len(active)
        return final  # type: ignore[return-value]
