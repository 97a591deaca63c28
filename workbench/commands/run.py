"""``python -m workbench run STUDY.yaml``: run a study through the store and write
``results/<study>/`` (docs/RESULTS_FORMAT.md); print the headline answer.

Exit status: 0 done; 2 bad input (nothing computed); 3 a sensitivity study (oat, local, morris,
sobol) some of whose runs failed: its results are written with those runs marked and left out,
and ``results/<study>/failed_runs.json`` lists them (optimise, recommend and pareto treat a failed design
as infeasible and exit 0, saying how many there were); 4 a fault of the environment while running
(the store or results folder cannot be written: permissions, a read-only or full disk), one line
naming the path, the runs finished before it kept in the store.

Damaged store records (docs/STUDIES.md, "Store and execution") count as missing: they are moved to
``quarantine/`` in the store, recomputed, and counted in the headline ("N damaged records
recomputed") and in summary.json's ``provenance.damaged_records``."""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ..cli import check_file, check_folder, schema_number
from ..studies.spec import Execution


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("run", help="run a study file (oat, local, morris, sobol, optimise, recommend, pareto)",
                              description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", help="study YAML file (docs/STUDIES.md)")
    p.add_argument("--jobs", "-j", type=schema_number("jobs", Execution, "execution.jobs"), default=None,
                   help="local worker processes (default: the study's, 1); at most one per core and one per "
                        "task unless --oversubscribe")
    p.add_argument("--oversubscribe", action="store_true", default=None,
                   help="allow --jobs above the number of cores (execution.oversubscribe)")
    p.add_argument("--scheduler", default=None, help="dask.distributed scheduler, tcp://HOST:PORT")
    p.add_argument("--dry-run", action="store_true", help="validate and show the plan; run nothing")
    p.add_argument("--store", default=None, help="run store folder (default results/store or $WORKBENCH_STORE)")
    p.add_argument("--results", default="results", help="parent folder of results/<study>/")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    p.add_argument("--reports", default=None,
                   help="folder of the HTML report (default: 'reports' beside the --results folder, so "
                        "results/ and reports/ for the defaults)")
    p.add_argument("--no-report", action="store_true", help="do not write the HTML report")
    p.set_defaults(func=main)


def main(args) -> int:
    from ..studies.pipeline import describe, prepare, run_study
    from ..study_kinds import get as study_kind

    if args.reports is None:
        args.reports = str(Path(args.results).parent / "reports")
    ctx = prepare(args.study, jobs=args.jobs, scheduler=args.scheduler, store=args.store,
                  progress=not args.quiet, oversubscribe=args.oversubscribe)
    # every folder the run writes, checked before anything is computed (a dry run only reads the store)
    store_label = ("--store" if args.store else f"{args.study}: execution.store" if ctx.study.execution.store
                   else "$WORKBENCH_STORE" if os.environ.get("WORKBENCH_STORE") else "store")
    check_folder(ctx.store.root, store_label, probe=not args.dry_run)
    if not args.dry_run:
        check_folder(Path(args.results) / ctx.name, "--results")
        if not args.no_report:
            check_file(Path(args.reports) / f"{ctx.name}.html", "--reports")
    if args.dry_run:
        ctx.store.repair = False   # a damaged record counts as missing; nothing is moved
        print(describe(ctx))
        return 0
    summary = run_study(ctx, args.results)
    prov = summary["provenance"]
    print(summary["headline"])
    n = summary["realisations"]["count"]
    each = f" design points x {n} realisations, {prov['computed']} runs computed" if n > 1 else " runs"
    print(f"{prov['runs']}{each} ({prov['store_hits']} from the store) in {prov['wall_s']:.1f} s; "
          f"results in {args.results}/{summary['study']}/")
    if not args.no_report:
        from ..report import write_report

        out = write_report(Path(args.results) / summary["study"], Path(args.reports) / f"{summary['study']}.html")
        print(f"report: {out}")
    failed = summary["failed_runs"]
    status = study_kind(summary["kind"]).failed_exit_status(failed["count"])
    if status:
        print(f"error: {failed['count']} of {prov['runs']} runs failed; the indices leave them out; listed in "
              f"{Path(args.results) / summary['study'] / failed['file']}", file=sys.stderr)
    return status
