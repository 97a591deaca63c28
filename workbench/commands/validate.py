"""``python -m workbench validate en50318-2002``: statistics beside the acceptance ranges.

Exit status 0 only when every quantity is in range at every speed.
"""
from __future__ import annotations

import argparse
import json

from ..api import validate
from ..cli import schema_number
from ..engine import solvers
from ..outputs import OUTPUTS
from ..validation import CASES


def add_parser(sub) -> None:
    p = sub.add_parser("validate", help="run a reference case against its acceptance ranges")
    p.add_argument("case", help=f"reference case: {', '.join(CASES)}")
    p.add_argument("--solver", choices=solvers.kinds(), default=None,
                   help="catenary solver: fe (finite elements, default) or modal (modal superposition)")
    p.add_argument("--modes", type=schema_number("solver.modes"), default=None, help="modal solver: number of modes")
    p.add_argument("--cutoff-hz", type=schema_number("solver.cutoff_hz"), default=None,
                   help="modal solver: highest modal frequency [Hz]")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                   help="override a model field (to study an uncertain reference value)")
    p.add_argument("--json", action="store_true", help="print one JSON object (with a 'units' map)")
    p.set_defaults(func=main)


def run_validation(name: str, args: argparse.Namespace) -> dict:
    from .simulate import set_overrides

    overrides = set_overrides(args.set, {"solver.kind": ("--solver", args.solver),
                                         "solver.modes": ("--modes", args.modes),
                                         "solver.cutoff_hz": ("--cutoff-hz", args.cutoff_hz)})
    return validate(name, solver=overrides.pop("solver.kind", None) or "fe",
                    modes=overrides.pop("solver.modes", None), cutoff_hz=overrides.pop("solver.cutoff_hz", None),
                    overrides=overrides).as_json()


def main(args) -> int:
    out = run_validation(args.case, args)
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{out['case']} (solver {out['solver']})")
        for speed, block in out["speeds"].items():
            print(f"\n{speed} km/h{'':16}{'value':>10}{'range':>18}")
            for k, r in block["quantities"].items():
                rng = f"{r['range'][0]:g} .. {r['range'][1]:g}"
                label = f"{k} [{OUTPUTS[k].unit}]" if k in OUTPUTS else k
                print(f"  {label:25}{r['value']:10.2f}{rng:>18}   {'ok' if r['ok'] else 'OUT OF RANGE'}")
        print(f"\n{'PASS' if out['passed'] else 'FAIL'}: "
              f"{sum(r['ok'] for b in out['speeds'].values() for r in b['quantities'].values())} of "
              f"{sum(len(b['quantities']) for b in out['speeds'].values())} quantities in range")
    return 0 if out["passed"] else 1
