"""``python -m workbench simulate``: one run, statistics per pantograph; ``--save`` its time
history (CSV or parquet), ``--plot`` it (an HTML page that opens offline)."""
from __future__ import annotations

import json
from pathlib import Path

from ..api import SimulationResult, simulate_case, simulation_case
from ..cli import check_file, schema_number
from ..config import ConfigError
from ..engine import solvers
from ..config.load import parse_assignment
from ..config.schema import Case
from ..outputs import OUTPUTS, names_for, units_map
from ..standards import en50367_mean_window



def add_model_arguments(p) -> None:
    p.add_argument("--catenary", required=True, help="preset name or YAML file")
    p.add_argument("--pantograph", required=True, help="preset name or YAML file")
    p.add_argument("--pantographs", type=schema_number("operation.pantograph_count"), default=None,
                   help="number of pantographs (default 1)")
    p.add_argument("--spacing", type=schema_number("operation.spacing"), default=None,
                   help="pantograph spacing [m] (default 200)")
    p.add_argument("--solver", choices=solvers.kinds(), default=None,
                   help="fe (default) or modal; a rigid catenary is always solved by modes")
    p.add_argument("--modes", type=schema_number("solver.modes"), default=None, help="modal solver: number of modes")
    p.add_argument("--cutoff-hz", type=schema_number("solver.cutoff_hz"), default=None,
                   help="modal solver: highest modal frequency [Hz]")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                   help="override any model field, e.g. --set pantograph.head.mass=7.0 (repeatable)")


def _same(a, b) -> bool:
    try:
        return float(a) == float(b)
    except (TypeError, ValueError):
        return str(a) == str(b)


def set_overrides(sets: list[str], flags: dict[str, tuple[str, object]]) -> dict:
    """The ``--set`` assignments as overrides, with the flags' values (``{path: (flag, value)}``,
    value None: not given) added; a ``--set`` of a flag's field to another value is a ConfigError
    (which one was meant cannot be known), the same value is accepted."""
    overrides = dict(parse_assignment(s) for s in sets)
    for path, (flag, value) in flags.items():
        if value is None:
            continue
        if path in overrides and not _same(overrides[path], value):
            raise ConfigError(f"--set {path}={overrides[path]} contradicts {flag} {value:g}"
                              if isinstance(value, (int, float)) else
                              f"--set {path}={overrides[path]} contradicts {flag} {value}")
        overrides[path] = value
    return overrides


def case_from_args(args, speed_kmh: float) -> Case:
    """The case of the model arguments, built as ``workbench.simulate`` builds it."""
    overrides = set_overrides(args.set, {"operation.speed_kmh": ("--speed", speed_kmh),
                                         "operation.pantograph_count": ("--pantographs", args.pantographs),
                                         "operation.spacing": ("--spacing", args.spacing),
                                         "solver.kind": ("--solver", args.solver),
                                         "solver.modes": ("--modes", args.modes),
                                         "solver.cutoff_hz": ("--cutoff-hz", args.cutoff_hz)})
    return simulation_case(args.catenary, args.pantograph, overrides.pop("operation.speed_kmh"),
                           pantographs=overrides.pop("operation.pantograph_count", 1),
                           spacing=overrides.pop("operation.spacing", None), solver=overrides.pop("solver.kind", None),
                           overrides=overrides, source="command line")


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="simulate one pantograph-catenary run")
    add_model_arguments(p)
    p.add_argument("--speed", type=schema_number("operation.speed_kmh"), required=True, help="running speed [km/h]")
    p.add_argument("--json", action="store_true", help="print one JSON object (with a 'units' map)")
    p.add_argument("--save", default=None, metavar="FILE",
                   help="write the time history to FILE: .csv or .parquet, one row per (pantograph, time step): "
                        "pantograph, t [s], x [m], force [N], force_filtered [N] (0-20 Hz), uplift [m]")
    p.add_argument("--plot", default=None, metavar="FILE.html",
                   help="write the contact force and uplift plot as an HTML page (plotly.js inside: opens offline)")
    p.set_defaults(func=main)


HISTORY_FORMATS = (".csv", ".parquet")


def check_outputs(args) -> None:
    """``--save`` / ``--plot`` files: a known extension and a writable folder, before any run."""
    if args.save is not None:
        if Path(args.save).suffix.lower() not in HISTORY_FORMATS:
            raise ConfigError(f"--save {args.save}: the time history is written as .csv or .parquet; "
                              "give a file name ending in one of them")
        check_file(args.save, "--save")
    if args.plot is not None:
        if Path(args.plot).suffix.lower() not in (".html", ".htm"):
            raise ConfigError(f"--plot {args.plot}: the plot is an HTML page; give a file name ending in .html")
        check_file(args.plot, "--plot")


def save_history(r: SimulationResult, path: str) -> None:
    """The long-form time history (``SimulationResult.history``) as CSV or parquet; parquet
    carries the columns' units in its schema metadata."""
    h = r.history
    if Path(path).suffix.lower() == ".csv":
        h.to_csv(path, index=False)
        return
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(h, preserve_index=False)
    units = json.dumps(HISTORY_UNITS).encode()
    pq.write_table(table.replace_schema_metadata({**(table.schema.metadata or {}), b"units": units}), path)


HISTORY_UNITS = {"pantograph": "-", "t": "s", "x": "m", "force": "N", "force_filtered": "N", "uplift": "m"}


def window_text(case: Case) -> str:
    """'240.0-360.0 m along the line (supports 4-6, analysis.spans [4, 6])': the analysis window
    in metres and as the schema gives it."""
    from ..config.convert import run_params

    (a, b), (x0, x1) = case.analysis_spans(), run_params(case).window
    return f"{x0:.1f}-{x1:.1f} m along the line (supports {a}-{b}, analysis.spans [{a}, {b}])"


def print_table(r: SimulationResult, res: dict) -> None:
    case, v = r.case, r.case.operation.speed_kmh
    print(f"{case.catenary.name} + {case.pantograph.name} at {v:g} km/h, solver {case.solver.kind}, "
          f"analysis window {window_text(case)}")
    cis = r.intervals
    if cis is not None:
        print(f"mean over {res['realisations']['count']} realisations of the random inputs "
              f"± half-width of its {100 * res['realisations']['confidence']:.0f} % interval")
    width = 16 if cis is None else 22
    head = "".join(f"{'pantograph ' + str(i):>{width}}" for i in range(len(res["pantographs"])))
    print(f"{'':28}{head}")
    # the table's rows: every output of the catalogue the run has but the loss count (shown
    # with the loss %): the rigid solver's Hertz figures and registered outputs included
    fields = [(k, OUTPUTS[k].unit) for k in names_for(case) if k != "contact_loss_count" and k in res["pantographs"][0]]

    def cell(j, s, k):
        if cis is None:
            return f"{s[k]:16.2f}"
        half = cis[j].get(k, {}).get("ci95")
        return f"{s[k]:13.2f} ± {half:6.2f}" if half is not None else f"{s[k]:22.2f}"

    for k, unit in fields:
        vals = "".join(cell(j, s, k) for j, s in enumerate(res["pantographs"]))
        label = f"{k.rsplit('_', 1)[0]} [{unit}]" if k.startswith("hertz_") else f"{k} [{unit}]"
        print(f"{label:28}{vals}")
    for i, (s, verdict) in enumerate(zip(res["pantographs"], res["en50367"])):
        win = en50367_mean_window(v)
        limits = ("" if win is None else f"{win[0]:.1f} <= Fm <= {win[1]:.1f} N, ") + \
            "sigma <= 0.3 Fm, Fm - 3 sigma > 0, no contact loss"
        print(f"EN 50367, pantograph {i}: {'PASSES' if verdict['pass'] else 'FAILS'} ({limits})"
              + ("" if verdict["pass"] else f": {'; '.join(verdict['failures'])}"))
    print_figures(res)
    for w in res.get("warnings", []):
        print(f"warning: {w['message']}")
    print_times(res)


def run_times(r: SimulationResult, compile_s: float) -> dict:
    """The run's wall time split: kernel compilation (first run on a machine only), the modal
    analysis where this run computed its modes (once per catenary, then in the mode cache) and
    the run itself."""
    analysis = (float(r.info.get("modal_analysis_s", 0.0))
                if r.case.solver.kind == "modal" and not r.info.get("modes_from_cache", True) else 0.0)
    return {"compile_s": compile_s, "modal_analysis_s": analysis, "run_s": max(r.wall_s - analysis, 0.0)}


def print_times(res: dict) -> None:
    sim, run = res["simulated_s"], res.get("run_s", res["wall_s"])
    once = [f"{label} {res[k]:.1f} s" for k, label in (("compile_s", "compiling the kernels"),
                                                       ("modal_analysis_s", "modal analysis")) if res.get(k)]
    print(f"wall {run:.2f} s for {sim:.2f} s simulated ({sim / run:.1f}x real time)"
          + (f"; once only, before it: {', '.join(once)}" if once else ""))


def figures_text(f: dict) -> str:
    """One line of a catenary's wave figures at one speed (``plausibility.wave_figures``)."""
    g = f["amplification_coefficient"]
    return (f"v/c {f['speed_ratio']:.3f}, Doppler factor {f['doppler_factor']:.3f}, "
            f"amplification coefficient {'unbounded (v >= c)' if g is None else format(g, '.3f')}")


def print_figures(res: dict) -> None:
    f, arm = res.get("catenary_figures"), res.get("steady_arm")
    if f is not None:
        print(f"catenary: wave speed {f['wave_speed_kmh']:.1f} km/h, reflection coefficient "
              f"{f['reflection_coefficient']:.3f} (Z_cw {f['contact_wire_impedance_Ns_per_m']:.1f}, "
              f"Z_mw {f['messenger_wire_impedance_Ns_per_m']:.1f} N s/m); {figures_text(f)} [-]")
    if arm is not None:
        room = ("not given (catenary.steady_arm.permitted_uplift), not judged" if arm["permitted_mm"] is None
                else f"{arm['permitted_mm']:.0f} mm allowed, {100 * arm['ratio']:.0f} % of it")
        print(f"steady arm: room for {arm['factor']:g} x the uplift at the supports = {arm['required_mm']:.1f} mm "
              f"(EN 50119 5.10.2); {room}")


def as_json(r: SimulationResult, compile_s: float) -> dict:
    """``SimulationResult.as_json`` with the times split (``run_times``), the analysis window
    in metres and the ``units`` map of its numbers."""
    from ..config.convert import run_params

    out = {**r.as_json(), **run_times(r, compile_s), "analysis_spans": list(r.case.analysis_spans()),
           "analysis_window_m": [float(x) for x in run_params(r.case).window]}
    out["units"] = units_map(out)
    return out


def main(args) -> int:

    check_outputs(args)
    case = case_from_args(args, args.speed)
    compile_s = solvers.warm_up(case)
    history = args.save is not None or args.plot is not None
    result = simulate_case(case, history=history)
    res = as_json(result, compile_s)
    if args.json:
        print(json.dumps(res))
    else:
        print_table(result, res)
    if args.save is not None:
        save_history(result, args.save)
        if not args.json:
            print(f"time history: {args.save} ({len(result.history)} rows: "
                  + ", ".join(f"{k} [{u}]" for k, u in HISTORY_UNITS.items()) + ")")
    if args.plot is not None:
        result.plot().write_html(args.plot, include_plotlyjs=True)
        if not args.json:
            print(f"plot: {args.plot}")
    return 0
