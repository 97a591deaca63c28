"""``python -m workbench elasticity``: static uplift per newton along a span of a catenary."""
from __future__ import annotations

import json

from ..cli import number
from ..config.load import parse_assignment
from ..outputs import units_map


def add_parser(sub) -> None:
    p = sub.add_parser("elasticity", help="static elasticity of the contact wire along a span")
    p.add_argument("--catenary", required=True, help="preset name or YAML file")
    p.add_argument("--span", type=number(0, integer=True, what="span index, 0-based; below catenary.spans.count"),
                   default=None, help="span index, 0-based (default: a middle span)")
    p.add_argument("--points", type=number(2, 10001, integer=True, what="points along the span"), default=13,
                   help="points along the span (default 13)")
    p.add_argument("--force", type=number(0, 1000, lo_open=True, what="static upward force on the contact wire [N]"), default=1.0,
                   help="static force [N]; above ~100 N droppers slacken and the answer is nonlinear")
    p.add_argument("--speeds", type=number(0, 600, lo_open=True, what="running speed [km/h]"), nargs="+",
                   default=None, metavar="KMH",
                   help="running speeds of the wave-figure table [km/h] (default 200 250 300 350)")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                   help="override a catenary field, e.g. --set catenary.contact_wire.tension=27000 (repeatable)")
    p.add_argument("--json", action="store_true", help="print one JSON object (with a 'units' map)")
    p.set_defaults(func=main)


def main(args) -> int:
    from ..api import ELASTICITY_SPEEDS_KMH, elasticity
    from .simulate import figures_text

    r = elasticity(args.catenary, span=args.span, points=args.points, force=args.force,
                   overrides=dict(parse_assignment(s) for s in args.set),
                   speeds_kmh=args.speeds or ELASTICITY_SPEEDS_KMH)
    if args.json:
        out = {k: r[k] for k in ("x_m", "elasticity_mm_per_N", "uniformity", "catenary_figures")}
        print(json.dumps({**out, "units": units_map(out)}))
        return 0
    print(f"{r['catenary']}: static elasticity along span {r['span']} (force {args.force:g} N)")
    x0 = r["x_m"][0]
    for xi, ei in zip(r["x_m"], r["elasticity_mm_per_N"]):
        print(f"  x = {xi - x0:6.2f} m   {ei:6.3f} mm/N")
    print(f"uniformity (e_max - e_min)/(e_max + e_min) = {r['uniformity']:.3f}")
    f = r["catenary_figures"]
    print(f"wave figures: contact-wire wave speed {f['wave_speed_kmh']:.1f} km/h, reflection coefficient "
          f"{f['reflection_coefficient']:.3f} [-] (Z_cw {f['contact_wire_impedance_Ns_per_m']:.1f}, "
          f"Z_mw {f['messenger_wire_impedance_Ns_per_m']:.1f} N s/m)")
    for row in f["by_speed"]:
        print(f"  v = {row['speed_kmh']:5g} km/h   {figures_text(row)} [-]")
    return 0
