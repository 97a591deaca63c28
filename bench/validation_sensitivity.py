"""``python -m bench.validation_sensitivity``: how each uncertain EN 50318:2002 reference value
moves the validation statistics (the table in docs/VALIDATION.md). One validate run per
variant through the same code path as ``python -m workbench validate en50318-2002 --set ...``."""
from __future__ import annotations

import argparse
import sys

from workbench.commands.validate import run_validation

VARIANTS = [
    ("documented defaults", []),
    ("CW hangs free at the steady arms", ["catenary.steady_arm.holds_design_height=false"]),
    ("steady arm mass 0 kg", ["catenary.steady_arm.mass=0.0"]),
    ("steady arm mass 2 kg", ["catenary.steady_arm.mass=2.0"]),
    ("messenger support spring 5e4 N/m", ["catenary.messenger_support.stiffness=50000"]),
    ("messenger support spring 1e6 N/m", ["catenary.messenger_support.stiffness=1000000"]),
    ("clamp masses 0", ["catenary.clamps.messenger_mass=0.0", "catenary.clamps.contact_mass=0.0"]),
    ("Rayleigh alpha 0, beta 0", ["catenary.damping.alpha=0.0", "catenary.damping.beta=0.0"]),
    ("Rayleigh beta 3e-4 s", ["catenary.damping.beta=0.0003"]),
    ("contact wire pre-sag 55 mm", ["catenary.contact_wire.presag=0.055"]),
    ("uplift 110.5 N", ["pantograph.uplift.static=110.5"]),
    ("2nd-order filter", ["analysis.filter_order=2"]),
    ("dt 5e-4 s, h 0.25 m", ["solver.time_step=0.0005", "solver.element_length=0.25"]),
    ("dt 2e-4 s, h 0.25 m", ["solver.time_step=0.0002", "solver.element_length=0.25"]),
]
KEYS = ["mean", "std", "stat_max", "stat_min", "max", "min", "uplift_max_mm"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--solver", default="fe")
    args = ap.parse_args(argv)
    from solvers.fe import warm_up

    warm_up()
    print("| variant | speed | " + " | ".join(KEYS) + " | in range |")
    print("|---|---|" + "---|" * (len(KEYS) + 1))
    for name, sets in VARIANTS:
        ns = argparse.Namespace(solver=args.solver, modes=None, cutoff_hz=None, set=sets)
        out = run_validation("en50318-2002", ns)
        for speed, block in out["speeds"].items():
            q = block["quantities"]
            cells = [f"{q[k]['value']:.1f}{'' if q[k]['ok'] else ' ✗'}" for k in KEYS]
            n_ok = sum(r["ok"] for r in q.values())
            print(f"| {name} | {speed} | " + " | ".join(cells) + f" | {n_ok}/{len(q)} |")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
