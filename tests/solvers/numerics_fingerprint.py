"""Fingerprint of the numerics: the statistics of a few cheap canonical cases, committed with
the ``NUMERICS_VERSION`` they belong to (``numerics_fingerprint.json`` beside this file).

``tests/solvers/test_numerics_version.py`` recomputes them and fails when they moved beyond
round-off while ``solvers.version.NUMERICS_VERSION`` was not bumped.  After bumping the
version (outputs changed on purpose), regenerate the file from the repository root:

    python -m tests.solvers.numerics_fingerprint --update            # refuses if the version is unchanged
    python -m tests.solvers.numerics_fingerprint --update --force    # overwrite anyway (same version)
    python -m tests.solvers.numerics_fingerprint                     # check only, exit 1 on a problem
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

FILE = Path(__file__).with_name("numerics_fingerprint.json")

# Round-off tolerance. Every case is deterministic (serial numba kernels, one thread), so on
# one machine the statistics repeat bit for bit; a refactor that reorders floating-point
# operations (a sum split differently, a product regrouped, another BLAS) changes each step
# by a few ulps of double precision (~1e-16 relative), which a few thousand implicit steps
# and the filter amplify to well below 1e-9 (measured: the head mass perturbed by 1e-15 or
# 1e-13 moves these statistics by at most 1.6e-12), while a physical change as small as the
# head mass changed by 1e-6 moves them by 1e-7 (measured), 100x over the tolerance; model or
# method changes move them by far more.  So: relative 1e-9, against the
# larger of the value and the case's force scale (values near zero, e.g. a minimum force or
# an uplift difference, are judged against the force level, not their own size).
RTOL = 1e-9

_LINE = {"name": "fingerprint-3-span", "spans": {"count": 3, "length": 30.0}, "encumbrance": 1.2,
         "contact_wire": {"tension": 20000.0, "linear_mass": 1.35, "bending_stiffness": 195.0},
         "messenger_wire": {"tension": 16000.0, "linear_mass": 1.07, "bending_stiffness": 131.7},
         "droppers": {"positions": [3.0, 9.0, 15.0, 21.0, 27.0]}}
_COARSE = {"solver.time_step": 2e-3, "solver.element_length": 1.0}

# name -> (catenary, pantograph, speed [km/h], overrides): the four numerics paths, and the
# contact-wire irregularity (in the gap and in RVPCP)
CASES = {
    "fe_penalty": (_LINE, "en50318-2002", 250.0, {**_COARSE}),
    "fe_hunt_crossley": (_LINE, "dsa380", 300.0, {**_COARSE, "contact.law": "hunt_crossley",
                                                   "contact.stiffness": 5e6, "contact.exponent": 1.5}),
    "modal": (_LINE, "en50318-2002", 300.0, {**_COARSE, "solver.kind": "modal"}),
    "rigid": ("metro-rigid", "metro-3mass", 60.0, {"solver.kind": "modal", "catenary.spans.count": 8}),
    "fe_irregular": (_LINE, "en50318-2002", 250.0, {**_COARSE, "catenary.irregularity": [
        {"kind": "harmonic", "amplitude": 0.003, "wavelength": 12.0}]}),
}


def compute() -> dict[str, list[dict]]:
    """Per case: the numeric statistics of each pantograph (what the run store keeps). The
    modes are computed, never loaded from another version's mode cache: the cache is off while
    it runs, and set back after (a test process goes on with the mode cache it had)."""
    from workbench.engine import solvers
    from workbench.config import build_case

    before = os.environ.get("WORKBENCH_MODE_CACHE")
    os.environ["WORKBENCH_MODE_CACHE"] = ""
    try:
        out = {}
        for name, (cat, pan, speed, over) in CASES.items():
            res = solvers.run_case(build_case(cat, pan, speed, overrides=over))
            out[name] = [{k: v for k, v in sorted(p.items()) if isinstance(v, (int, float))}
                         for p in res["pantographs"]]
    finally:
        if before is None:
            del os.environ["WORKBENCH_MODE_CACHE"]
        else:
            os.environ["WORKBENCH_MODE_CACHE"] = before
    return out


def check(fingerprint: dict, current: dict[str, list[dict]], version: str, rtol: float = RTOL) -> list[str]:
    """Problems (empty: fine) of ``current`` statistics at ``version`` against a ``fingerprint``
    {"version", "cases"}: outputs moved beyond round-off with the version unchanged, or the
    fingerprint belongs to another version (bumped without regenerating)."""
    regen = "python -m tests.solvers.numerics_fingerprint --update"
    if fingerprint.get("version") != version:
        return [f"the fingerprint is for NUMERICS_VERSION {fingerprint.get('version')!r}, the code is {version!r}: "
                f"after bumping the version on purpose, regenerate it ({regen}) and commit it"]
    moved = []
    ref_cases = fingerprint.get("cases", {})
    for name in sorted(set(ref_cases) | set(current)):
        ref, cur = ref_cases.get(name), current.get(name)
        if ref is None or cur is None or len(ref) != len(cur):
            moved.append(f"{name}: case or pantograph count differs")
            continue
        for i, (a, b) in enumerate(zip(ref, cur)):
            scale = max((abs(a[k]) for k in ("mean", "max") if k in a), default=0.0)
            for k in sorted(set(a) | set(b)):
                if k not in a or k not in b:
                    moved.append(f"{name}[{i}].{k}: present in only one of fingerprint and code")
                    continue
                x, y = float(a[k]), float(b[k])
                if x == y or (math.isnan(x) and math.isnan(y)):
                    continue
                if not abs(x - y) <= rtol * max(abs(x), abs(y), scale):
                    moved.append(f"{name}[{i}].{k}: {x!r} -> {y!r}")
    if not moved:
        return []
    return [f"outputs moved beyond round-off (relative {rtol:g}) but NUMERICS_VERSION is still {version!r}: "
            "stored runs would be served for different numerics.  If the change is intended, bump "
            f"solvers/version.py NUMERICS_VERSION and run {regen}; otherwise it is a regression.",
            *moved]


def load() -> dict:
    return json.loads(FILE.read_text())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--update", action="store_true", help="rewrite the fingerprint for the current version")
    ap.add_argument("--force", action="store_true", help="with --update: overwrite even if the version is unchanged")
    args = ap.parse_args(argv)
    from solvers.version import NUMERICS_VERSION

    current = compute()
    old = load() if FILE.exists() else {}
    if args.update:
        if old.get("version") == NUMERICS_VERSION and not args.force:
            problems = check(old, current, NUMERICS_VERSION)
            print(f"refusing: the fingerprint already belongs to NUMERICS_VERSION {NUMERICS_VERSION!r} "
                  f"({'outputs unchanged' if not problems else 'outputs moved: bump the version first'}); "
                  "bump solvers/version.py, or pass --force", file=sys.stderr)
            return 1
        FILE.write_text(json.dumps({"version": NUMERICS_VERSION, "cases": current}, indent=1, sort_keys=True) + "\n")
        print(f"wrote {FILE} for NUMERICS_VERSION {NUMERICS_VERSION!r}")
        return 0
    problems = check(old, current, NUMERICS_VERSION)
    print("\n".join(problems) or f"fingerprint matches NUMERICS_VERSION {NUMERICS_VERSION!r}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
