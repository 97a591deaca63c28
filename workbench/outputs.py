"""The one catalogue of run outputs, a registry: name -> short label, long label, unit,
description, and how it is computed.

Shared by the study kinds' headlines (``workbench/studies/``), the reports
(``workbench/report/style.py``), the result dicts of ``simulate`` and the studies' outputs
(``workbench.studies.spec.OUTPUTS``), so a number reads the same everywhere: "σ 27.95 N".
Outputs not listed here (an analytic test function's ``y``) have no label and no unit.
Parameter units come from the schema's field descriptions ("... [N/m]").

An output either comes with the solver's statistics (``compute`` None: the EN 50317 window
statistics of ``solvers.step.results``, the rigid solver's Hertz figures) or is computed from a
run by ``compute(run, i) -> float`` (``run``: a ``Run`` of the run's histories, as the store
keeps them, and its case; ``i``: the pantograph). ``applies(case)`` says which runs have it
(the Hertz figures: a rigid catenary's). ``register(Output(...))`` adds one from any file
(``tests/extending/test_output.py``).

Store keys.  An output is not part of a run's key (the key is the case and the code version),
so registering one changes no key and every stored run stays a hit. A stored run that lacks a
registered output gets it computed from its stored histories when they are there
(``complete_stored``, in memory: the record is served as stored, never rewritten); without
histories it is served without it, and a study that names it (objective, outputs) recomputes the
run once, which stores the record again, with it (``workbench.engine.execute``: ``needs``).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Callable, NamedTuple

import numpy as np


class Output(NamedTuple):
    short: str
    long: str
    unit: str   # "-" for a count, "" for unknown / none
    description: str = ""
    compute: Callable[["Run", int], float] | None = None   # None: the solver's statistics hold it
    applies: Callable[[Any], bool] | None = None           # None: every simulation run


@dataclass(frozen=True)
class Run:
    """What an output is computed from: the run's histories (``t`` [s], per pantograph ``x`` [m],
    ``force``, ``force_filtered`` [N], ``uplift`` [m]; ``support_x`` [m], ``window_x`` the
    analysis section [m]) and its case (a ``Case`` or its dict; None when not known)."""

    histories: dict
    case: Any = None

    def window(self, i: int) -> np.ndarray:
        """The samples of pantograph ``i`` inside the analysis section (a boolean mask)."""
        a, b = np.asarray(self.histories["window_x"], float).ravel()[:2]
        x = np.asarray(self.histories["x"])[i]
        return (x >= a) & (x <= b)


OUTPUTS: dict[str, Output] = {}


def register(name: str, output: Output) -> Output:
    """Add an output to the catalogue (its name must be new, a plain identifier)."""
    if not re.fullmatch(r"[a-z][a-z0-9_]*", name):
        raise ValueError(f"output name '{name}': lower-case letters, digits and underscores")
    old = OUTPUTS.get(name)
    if old is not None and not (old.compute is not None and output.compute is not None and
                                (old.compute.__module__, old.compute.__qualname__)
                                == (output.compute.__module__, output.compute.__qualname__)):
        raise ValueError(f"output '{name}' is registered already")
    OUTPUTS[name] = output
    return output


def unregister(name: str) -> None:
    """Remove a registered output (a test's clean-up)."""
    OUTPUTS.pop(name, None)


def _rigid(case) -> bool:
    cat = case["catenary"] if isinstance(case, dict) else case.catenary
    return (cat.get("kind", "overhead") if isinstance(cat, dict) else cat.kind) == "rigid"


for _name, _o in {
    "mean": Output("Fm", "Mean contact force Fm", "N", "mean of the 0-20 Hz contact force (EN 50317)"),
    "std": Output("σ", "Standard deviation σ", "N", "standard deviation of the filtered contact force"),
    "stat_max": Output("Fm+3σ", "Statistical maximum Fm+3σ", "N", "Fm + 3 σ"),
    "stat_min": Output("Fm−3σ", "Statistical minimum Fm−3σ", "N", "Fm - 3 σ"),
    "max": Output("max", "Actual maximum", "N", "largest filtered contact force"),
    "min": Output("min", "Actual minimum", "N", "smallest filtered contact force"),
    "contact_loss_pct": Output("loss", "Contact loss", "%", "share of the section without contact (raw force)"),
    "contact_loss_count": Output("loss events", "Contact-loss events", "-", "contact losses in the section"),
    "uplift_max_mm": Output("uplift", "Maximum uplift at supports", "mm",
                            "largest uplift of the supports in the section, pantograph within a span"),
    "rvpcp_mm": Output("RVPCP", "Range of vertical position of the contact point", "mm",
                       "range of the contact point's height (wire position + irregularity)"),
    # the rigid solver's Hertz line contact (solvers.rigid.add_hertz), at the mean and the
    # maximum of the filtered contact force
    "hertz_half_width_mean_mm": Output("a(Fm)", "Hertz half-width at Fm", "mm",
                                       "Hertz contact half-width at the mean force", applies=_rigid),
    "hertz_half_width_max_mm": Output("a(max)", "Hertz half-width at max", "mm",
                                      "Hertz contact half-width at the maximum force", applies=_rigid),
    "hertz_p0_mean_mpa": Output("p0(Fm)", "Hertz peak pressure at Fm", "MPa",
                                "Hertz peak contact pressure at the mean force", applies=_rigid),
    "hertz_p0_max_mpa": Output("p0(max)", "Hertz peak pressure at max", "MPa",
                               "Hertz peak contact pressure at the maximum force", applies=_rigid),
}.items():
    register(_name, _o)


def names_for(case) -> tuple[str, ...]:
    """The outputs a run of ``case`` has (its dict or ``Case``; None: those of every run)."""
    return tuple(n for n, o in OUTPUTS.items() if o.applies is None or (case is not None and o.applies(case)))


def computed(case) -> list[str]:
    """The registered outputs computed from a run of ``case`` (not by the solver)."""
    return [n for n in names_for(case) if OUTPUTS[n].compute is not None]


def complete(stats: list[dict], histories: dict, case) -> list[dict]:
    """The solver's statistics per pantograph with the registered outputs computed from the run."""
    names = computed(case)
    if not names:
        return stats
    run = Run(histories, case)
    return [{**s, **{n: float(OUTPUTS[n].compute(run, i)) for n in names if n not in s}}
            for i, s in enumerate(stats)]


def complete_stored(result: dict, histories: dict | None, case) -> dict:
    """A stored run's result with the registered outputs it lacks computed from its stored
    histories (none: as stored)."""
    names = [n for n in computed(case) if any(n not in s for s in result.get("pantographs", []))]
    if not names or histories is None:
        return result
    run = Run(histories, case)
    pans = [{**s, **{n: float(OUTPUTS[n].compute(run, i)) for n in names if n not in s}}
            for i, s in enumerate(result["pantographs"])]
    return {**result, "pantographs": pans}


def short(name: str) -> str:
    """The short label ("σ"); the name itself for an output not in the catalogue ("y")."""
    o = OUTPUTS.get(name)
    return o.short if o else name


def unit(name: str) -> str:
    """The unit to print after a value ("N", "%", "mm"); "" for counts and unknown outputs."""
    o = OUTPUTS.get(name)
    return o.unit if o and o.unit != "-" else ""


def number(x, digits: int = 4) -> str:
    """A headline number with ``digits`` significant digits; 'failed' for NaN / None."""
    if x is None:
        return "failed"
    try:
        f = float(x)
    except (TypeError, ValueError):
        return str(x)
    return f"{f:.{digits}g}" if math.isfinite(f) else "failed"


def with_unit(x, u: str, digits: int = 4, sign: bool = False) -> str:
    """``x`` then its unit: "27.95 N", "+3.1 %", "12" (no unit)."""
    if x is not None and sign:
        try:
            f = float(x)
            text = f"{f:+.{digits}g}" if math.isfinite(f) else "failed"
        except (TypeError, ValueError):
            text = str(x)
    else:
        text = number(x, digits)
    if text == "failed" or not u:
        return text
    return f"{text} %" if u == "%" else f"{text} {u}"


def value(name: str, x, digits: int = 4, sign: bool = False) -> str:
    """An output's value with its unit: value("std", 27.95) == "27.95 N"."""
    return with_unit(x, unit(name), digits, sign)


def quantity(name: str, x, digits: int = 4, sign: bool = False) -> str:
    """Label, value and unit: quantity("std", 27.95) == "σ 27.95 N"; "y 0.5" for a test function."""
    return f"{short(name)} {value(name, x, digits, sign)}"


_UNIT = re.compile(r"\[([^\]]+)\]")


def parameter_unit(path: str) -> str:
    """Unit of a dotted schema path, from the field description ('... [N/m]'); '' if unknown
    (e.g. a test function's input)."""
    from .config.load import field_info

    info = field_info(path)
    m = _UNIT.findall((info.description or "") if info is not None else "")
    return m[-1] if m else ""


def parameter_value(path: str, x, digits: int = 4) -> str:
    """A parameter's value with its unit: "7.94 kg"; no unit for '-' or unknown."""
    u = parameter_unit(path)
    return with_unit(x, "" if u == "-" else u, digits)


# --------------------------------------------------------------------------- units of --json keys
# The unit of a number in a command's ``--json`` object, from its key: a study output by the
# catalogue above, else the key's unit suffix (the house style: ``wall_s``, ``wave_speed_kmh``,
# ``elasticity_mm_per_N``), else one of the named dimensionless figures and counts ("-").
SUFFIX_UNITS = (("_Ns_per_m", "N s/m"), ("_N_per_m", "N/m"), ("_mm_per_N", "mm/N"), ("_kmh", "km/h"),
                ("_mm", "mm"), ("_mpa", "MPa"), ("_pct", "%"), ("_hz", "Hz"), ("_m", "m"), ("_s", "s"),
                ("_N", "N"), ("_bytes", "B"))
DIMENSIONLESS = {"speed_ratio", "doppler_factor", "reflection_coefficient", "amplification_coefficient",
                 "uniformity", "factor", "ratio", "rms_error", "max_error", "seed000_rms_error",
                 "seed000_max_error", "unconverged_steps", "max_active_set_iterations", "evaluations",
                 "contact_loss_count", "runs", "failed", "histories", "claims", "claims_live", "claims_stale"}
EXTRA_UNITS = {"speed": "km/h", "bytes": "B", "value": "", "x": "m"}


def key_unit(key: str) -> str | None:
    """The unit of the numbers under ``key`` ("-" dimensionless; None: not known from the key)."""
    if key in OUTPUTS:
        return OUTPUTS[key].unit
    if key in DIMENSIONLESS:
        return "-"
    for suffix, u in SUFFIX_UNITS:
        if key.endswith(suffix):
            return u
    return EXTRA_UNITS.get(key) or None


def units_map(obj, extra: dict[str, str] | None = None) -> dict[str, str]:
    """``{key: unit}`` of every key in ``obj`` (nested mappings and lists) holding a number or a
    list of numbers whose unit its name tells; ``extra`` adds the units of keys it cannot tell
    (e.g. a validation table's quantities). The ``units`` map of every ``--json`` object."""
    out: dict[str, str] = {}
    stack = [obj]
    while stack:
        node = stack.pop()
        if isinstance(node, dict):
            for k, v in node.items():
                leaf = isinstance(v, (int, float)) and not isinstance(v, bool) or (
                    isinstance(v, list) and v and all(isinstance(x, (int, float)) for x in v))
                u = key_unit(str(k)) if leaf or v is None else None
                if u is not None:
                    out.setdefault(str(k), u)
                stack.append(v)
        elif isinstance(node, list):
            stack.extend(node)
    out.update(extra or {})
    return dict(sorted(out.items()))
