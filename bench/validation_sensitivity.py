"""``python -m bench.validation_sensitivity``: how each uncertain EN 50318:2002 reference value
moves the validation statistics (the table in docs/VALIDATION.md). One validate run per
variant through the same code path as ``python -m workbench validate en50318-2002 --set ...``.
``--bands``: rms of the filtered force in 0-5, 5-10 and 10-20 Hz over the analysis section
(Welch estimate), with the contact wire held at, or hanging free at, the steady arms."""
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
    ("uplift 110.5 N", ["pantograph.lift_force.static=110.5"]),
    ("2nd-order filter", ["analysis.filter_order=2"]),
    ("dt 5e-4 s, h 0.25 m", ["solver.time_step=0.0005", "solver.element_length=0.25"]),
    ("dt 2e-4 s, h 0.25 m", ["solver.time_step=0.0002", "solver.element_length=0.25"]),
]
KEYS = ["mean", "std", "stat_max", "stat_min", "max", "min", "uplift_max_mm"]


def bands() -> None:
    import numpy as np
    from scipy.signal import welch

    from workbench.engine import solvers
    from workbench.config import build_case

    print("| speed | steady arm | std | rms 0-5 Hz | 5-10 Hz | 10-20 Hz |\n|---|---|---|---|---|---|")
    for v in (250, 300):
        for hold in (True, False):
            case = build_case("en50318-2002", "en50318-2002", float(v),
                              overrides={"catenary.steady_arm.holds_design_height": hold})
            res = solvers.solve(case)
            a, b = res.window
            sel = (res.x[0] >= a) & (res.x[0] <= b)
            y = res.force_filtered[0, sel] - res.force_filtered[0, sel].mean()
            fr, P = welch(y, fs=1.0 / (res.t[1] - res.t[0]), nperseg=min(y.size, 1024), detrend=False)
            rms = [np.sqrt(np.sum(P[(fr >= lo) & (fr < hi)]) * (fr[1] - fr[0])) for lo, hi in ((0, 5), (5, 10), (10, 20))]
            print(f"| {v} | {'holds the wire' if hold else 'wire hangs free'} | {y.std():.2f} | "
                  + " | ".join(f"{r:.2f}" for r in rms) + " |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--solver", default="fe")
    ap.add_argument("--bands", action="store_true", help="band rms of the filtered force, both static readings")
    args = ap.parse_args(argv)
    if args.bands:
        bands()
        return 0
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
