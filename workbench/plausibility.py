"""Is a run's answer one a railway engineer can use?  Physical guards on a case and on its result.

``check_speed(case)`` refuses a speed at or above the contact wire's wave speed (unless the case
asks for it with ``operation.allow_supercritical``); ``run_warnings(case, summary)`` lists what
makes a finished run's statistics doubtful.  Each warning is ``{"code", "message"}`` (and
``"pantograph"`` where it concerns one); the codes are stable, the messages are for people:

- ``near_wave_speed``: speed above 0.7 of the contact wire's wave speed sqrt(T / rho), EN 50119's
  design rule (the running speed should not exceed 70 % of the wave propagation speed): the
  Doppler factor (c - v) / (c + v) of the wave the pantograph meets falls towards 0 and the
  wire's amplification of the contact-force fluctuation grows as the speed approaches c;
- ``supercritical``: at or above the wave speed (only when explicitly allowed);
- ``contact_loss``: the raw contact force is zero for part of the analysis window;
- ``unconverged_steps``: time steps whose nonlinear iteration stopped at its cap;
- ``steady_arm_uplift``: twice the contact wire's simulated uplift at a support exceeds the room
  the line allows the steady arm there (``catenary.steady_arm.permitted_uplift``): EN 50119:2009
  5.10.2 (TSI ENE 4.2.12) asks room for at least ``STEADY_ARM_FACTOR`` x the simulated uplift.
  Without that field the room needed is reported (``steady_arm_uplift``, the function) but not
  judged;
- ``head_mode_unresolved``: a collector-head mode has fewer than ``1 / HEAD_MODE_STEP_FRACTION``
  time steps per period.  Newmark's average-acceleration rule is stable for any step but
  integrates a mode of angular frequency w at the numerical frequency 2 arctan(w dt / 2) / dt:
  its period grows by (w dt)^2 / 12 for small w dt (3.2 % at ten steps per period, Bathe's rule
  of thumb for an accurately integrated mode) and without bound beyond, so the mode acts as a
  (nearly) static compliance, not at its own frequency;
- ``mean_force``: the mean contact force is far from the lift force.  With the car body at
  rest the pantograph returns to its static state, so over the analysis window the mean contact
  force equals the total lift force (static + aerodynamic, ``pantograph.lift_force``) up to the change of the frame's
  momentum and damping force across the window; ``MEAN_FORCE_TOLERANCE`` bounds that;
- ``local_defect_unresolved``: a ``local`` irregularity component (``catenary.irregularity``) is
  shorter than ``DEFECT_STEPS`` time steps of travel or ``DEFECT_ELEMENTS`` wire elements
  (``local_defect_warnings``; the two numbers and why at their definitions).

``wave_figures`` gives the catenary's wave figures of merit (``solvers/wave.py``: wave speed,
Doppler factor, reflection and amplification coefficients) for the outputs.  EN 50119's 70 % rule
is the only cited limit on them (a Doppler factor of at least 0.3/1.7 = 0.18), and
``near_wave_speed`` applies it; no amplification limit is judged (docs/PHYSICS.md says why).
"""
from __future__ import annotations

import math

from solvers import wave

from .config import ConfigError
from .config.convert import lift_force
from .config.schema import Case, Catenary

NEAR_WAVE_SPEED = 0.7          # EN 50119:2009 5.2.4: running speed <= 70 % of the wave propagation speed
MEAN_FORCE_TOLERANCE = 0.10    # relative; the validated EN 50318 runs sit within 3 % (docs/VALIDATION.md)
# A raised-cosine bump of length L passes in T = L / v: one cosine period of the contact gap.
# Sampled every dt, the sample nearest its crest is up to dt / 2 from it, so the bump's height is
# seen short by up to 1 - cos(pi dt / T) ~ (pi dt / T)^2 / 2, and Newmark's average acceleration
# shifts a period T by (2 pi dt / T)^2 / 12: at T = 10 dt, 4.9 % and 3.3 % (at the Nyquist
# limit T = 2 dt the crest can be missed entirely). Below 10 steps the bump's force is off by
# more than ~5 % (measured on tests/workbench/test_local_defect.py's stiff line: 3.4 % at 10
# steps, 10.8 % at 5).
DEFECT_STEPS = 10
# The wire's response to the bump has the bump's length scale; cubic Hermite elements of length
# h interpolate it within h^4 max|f^(4)| / 384, for a raised cosine (a/2)(2 pi h / L)^4 / 384 of
# its height a: 0.8 % at L = 4 h, 12.7 % at L = 2 h.
DEFECT_ELEMENTS = 4
STEADY_ARM_FACTOR = 2.0        # EN 50119:2009 5.10.2, TSI ENE 4.2.12: room for >= 2 x the simulated uplift [L]
HEAD_MODE_STEP_FRACTION = 0.1  # f dt above it: under 10 steps per period, period error above 3.2 %


def wave_speed_kmh(case: Case) -> float | None:
    """Transverse wave speed of the contact wire sqrt(T / rho) [km/h]; None for a rigid catenary."""
    cw = case.catenary.contact_wire
    if case.catenary.kind == "rigid" or cw is None:
        return None
    return 3.6 * float(wave.wave_speed(cw.tension, cw.linear_mass))


def wave_figures(catenary: Catenary | dict, speeds_kmh) -> dict | None:
    """The catenary's wave figures of merit (solvers/wave.py): contact-wire wave speed [km/h], wave
    impedances [N s/m], reflection coefficient [-] and, per running speed [km/h], v/c, the Doppler
    factor and the amplification coefficient [-] (null at or above the wave speed); None for a
    rigid catenary.  A stitched line uses the messenger's impedance: the stitch wire is local, a
    few metres at each support, and the droppers between hang from the messenger.  ``catenary``:
    the schema object or its dump (a report's resolved case)."""
    cat = catenary.model_dump() if isinstance(catenary, Catenary) else catenary
    cw, mw = cat.get("contact_wire") or {}, cat.get("messenger_wire") or {}
    if cat.get("kind") == "rigid" or not cw or not mw:
        return None
    v = [float(s) for s in speeds_kmh]
    f = wave.catenary_figures(cw["tension"], cw["linear_mass"], mw["tension"], mw["linear_mass"], [s / 3.6 for s in v])
    return {"wave_speed_kmh": 3.6 * float(f.wave_speed), "contact_wire_impedance_Ns_per_m": float(f.impedance_contact),
            "messenger_wire_impedance_Ns_per_m": float(f.impedance_messenger),
            "reflection_coefficient": float(f.reflection),
            "by_speed": [{"speed_kmh": s, "speed_ratio": float(q), "doppler_factor": float(a),
                          "amplification_coefficient": float(g) if math.isfinite(g) else None}
                         for s, q, a, g in zip(v, f.speed_ratio, f.doppler, f.amplification)]}


def steady_arm_uplift(case: Case, summary: dict) -> dict | None:
    """The room the steady arm needs, from a run's largest contact-wire uplift at the supports S0
    (``uplift_max_mm`` of any pantograph): {"uplift_max_mm": S0, "factor", "required_mm": factor x S0,
    "permitted_mm" (null = not known), "ratio": required / permitted (null = not judged)}; None for a
    rigid catenary (no steady arms).  EN 50119 asks S0 at the upper limit of the mean contact force
    and the line's highest speed: this is the check of this run's lift force and speed."""
    if case.catenary.kind == "rigid":
        return None
    s0 = max((float(p.get("uplift_max_mm", 0.0)) for p in summary["pantographs"]), default=0.0)
    perm = case.catenary.steady_arm.permitted_uplift
    need = STEADY_ARM_FACTOR * s0
    return {"uplift_max_mm": s0, "factor": STEADY_ARM_FACTOR, "required_mm": need,
            "permitted_mm": None if perm is None else 1e3 * perm,
            "ratio": None if perm is None else need / (1e3 * perm)}


def _speed_text(case: Case, c: float) -> str:
    v = case.operation.speed_kmh
    return (f"speed {v:g} km/h is {100 * v / c:.0f} % of the contact wire's wave speed {c:.0f} km/h "
            f"(sqrt(T/rho), T = {case.catenary.contact_wire.tension:g} N, "
            f"rho = {case.catenary.contact_wire.linear_mass:g} kg/m)")


def check_speed(case: Case) -> None:
    """ConfigError for a speed at or above the contact wire's wave speed, unless allowed."""
    c = wave_speed_kmh(case)
    if c is None or case.operation.speed_kmh < c or case.operation.allow_supercritical:
        return
    raise ConfigError(f"operation.speed_kmh: {_speed_text(case, c)}: at or above the wave speed the "
                      "model gives no meaningful current collection; set operation.allow_supercritical: "
                      "true to run it anyway")


def speed_warnings(case: Case) -> list[dict]:
    c = wave_speed_kmh(case)
    v = case.operation.speed_kmh
    if c is None or v <= NEAR_WAVE_SPEED * c:
        return []
    if v >= c:
        return [{"code": "supercritical", "message": f"{_speed_text(case, c)}: at or above the wave speed"}]
    a, a_min = float(wave.doppler_factor(v, c)), float(wave.doppler_factor(NEAR_WAVE_SPEED, 1.0))
    return [{"code": "near_wave_speed",
             "message": f"{_speed_text(case, c)}, above the {100 * NEAR_WAVE_SPEED:.0f} % of EN 50119 "
                        f"(Doppler factor {a:.2f}, below the {a_min:.2f} that 70 % gives)"}]


def local_defect_warnings(case: Case) -> list[dict]:
    """A local defect (``catenary.irregularity`` kind ``local``) that the time step or the wire
    elements do not resolve: shorter than ``DEFECT_STEPS`` steps of travel (v dt each) or than
    ``DEFECT_ELEMENTS`` elements of ``solver.element_length``."""
    step = case.operation.speed_kmh / 3.6 * case.solver.time_step
    h = case.solver.element_length
    out = []
    for i, c in enumerate(case.catenary.irregularity):
        if c.kind != "local" or c.length >= max(DEFECT_STEPS * step, DEFECT_ELEMENTS * h):
            continue
        out.append({"code": "local_defect_unresolved",
                    "message": f"catenary.irregularity.{i}: local defect {c.length:g} m long at x = {c.position:g} m "
                               f"spans {c.length / step:.1f} time steps of travel (v dt = {step:.3g} m) and "
                               f"{c.length / h:.1f} wire elements ({h:g} m); resolving it needs {DEFECT_STEPS} "
                               f"steps ({DEFECT_STEPS * step:.3g} m) and {DEFECT_ELEMENTS} elements "
                               f"({DEFECT_ELEMENTS * h:.3g} m): refine solver.time_step / solver.element_length"})
    return out


def head_mode_warnings(case: Case) -> list[dict]:
    """``head_mode_unresolved``: the head modes the time step does not resolve (one warning)."""
    dt = case.solver.time_step
    bad = [(i, m.frequency) for i, m in enumerate(case.pantograph.head.modes)
           if m.frequency * dt > HEAD_MODE_STEP_FRACTION]
    if not bad:
        return []

    def error(f):   # the average-acceleration rule's period elongation, exactly
        h = math.pi * f * dt
        return h / math.atan(h) - 1.0

    modes = ", ".join(f"{i} ({f:g} Hz, {1 / (f * dt):.2g} steps per period, period {100 * error(f):.0f} % long)"
                      for i, f in bad)
    return [{"code": "head_mode_unresolved",
             "message": f"pantograph.head.modes {modes}: solver.time_step {dt:g} s resolves a mode only up to "
                        f"{HEAD_MODE_STEP_FRACTION / dt:g} Hz (10 steps per period); above, it acts as a nearly "
                        "static compliance; a smaller time step resolves it"}]


def run_warnings(case: Case, summary: dict) -> list[dict]:
    """Warnings of one finished run, from its case and its summary (``simulate.summarise``)."""
    out = speed_warnings(case) + head_mode_warnings(case)
    out += local_defect_warnings(case)
    info = summary.get("info") or {}
    n_bad = int(info.get("unconverged_steps", 0) or 0)
    if n_bad:
        out.append({"code": "unconverged_steps",
                    "message": f"{n_bad} of {info.get('steps', '?')} time steps stopped at the iteration cap "
                               f"({info.get('max_active_set_iterations', '?')} iterations) without converging"})
    f_lift = lift_force(case.pantograph, case.operation.speed_kmh)
    room = case.catenary.steady_arm.permitted_uplift if case.catenary.kind != "rigid" else None
    for i, s in enumerate(summary["pantographs"]):
        if s.get("contact_loss_pct", 0.0) > 0.0:
            out.append({"code": "contact_loss", "pantograph": i,
                        "message": f"pantograph {i}: contact lost {s['contact_loss_pct']:.2f} % of the time "
                                   f"({s.get('contact_loss_count', '?')} losses)"})
        if room is not None and STEADY_ARM_FACTOR * s.get("uplift_max_mm", 0.0) > 1e3 * room:
            out.append({"code": "steady_arm_uplift", "pantograph": i,
                        "message": f"pantograph {i}: uplift at a support {s['uplift_max_mm']:.0f} mm needs "
                                   f"{STEADY_ARM_FACTOR * s['uplift_max_mm']:.0f} mm of room for the steady arm "
                                   f"({STEADY_ARM_FACTOR:g} x, EN 50119 5.10.2); the line allows {1e3 * room:.0f} mm "
                                   "(catenary.steady_arm.permitted_uplift)"})
        if f_lift > 0 and abs(s["mean"] - f_lift) > MEAN_FORCE_TOLERANCE * f_lift:
            out.append({"code": "mean_force", "pantograph": i,
                        "message": f"pantograph {i}: mean contact force {s['mean']:.4g} N is "
                                   f"{100 * (s['mean'] - f_lift) / f_lift:+.0f} % from the lift force {f_lift:.4g} N "
                                   f"(plausible within {100 * MEAN_FORCE_TOLERANCE:.0f} %)"})
    return out
