"""Case (validated schema) -> the solvers' frozen dataclasses. The only bridge between them."""
from __future__ import annotations

from solvers.step import excitation
from solvers.params import (BaseMotion, CatenaryParams, ContactParams, HertzParams, Irregularity, ModalParams, PantographParams, RigidParams, RunParams, StitchParams, StitchSimplificationParams, WireParams)

from pydantic import BaseModel

from solvers.step import pantograph

from .schema import LUMPED_MODEL, PANTOGRAPH_MODELS, Case, Catenary, Pantograph


def _wire(w) -> WireParams:
    return WireParams(w.tension, w.linear_mass, w.bending_stiffness)


def catenary_params(c: Catenary) -> CatenaryParams:
    stitch = None
    if c.stitch_wire is not None:
        stitch = StitchParams(_wire(c.stitch_wire), c.stitch_wire.length)
    return CatenaryParams(
        n_spans=c.spans.count, span_length=c.spans.length, encumbrance=c.encumbrance,
        contact=_wire(c.contact_wire), messenger=_wire(c.messenger_wire),
        dropper_positions=tuple(c.droppers.positions), presag=c.contact_wire.presag, stitch=stitch,
        dropper_stiffness=c.droppers.stiffness, dropper_axial_rigidity=c.droppers.axial_rigidity,
        dropper_compression_stiffness=c.droppers.compression_stiffness,
        dropper_linear_mass=c.droppers.linear_mass,
        clamp_mass_messenger=c.clamps.messenger_mass, clamp_mass_contact=c.clamps.contact_mass,
        steady_arm_mass=c.steady_arm.mass, steady_arm_stiffness=c.steady_arm.stiffness,
        steady_arm_holds_height=c.steady_arm.holds_design_height,
        messenger_support_stiffness=c.messenger_support.stiffness,
        rayleigh_alpha=c.damping.alpha, rayleigh_beta=c.damping.beta,
    )


def lift_force(p: Pantograph, speed_kmh: float) -> float:
    """Total constant lift force on the pantograph [N]: ``pantograph.lift_force`` static + a v^2 + b v + c
    (v in km/h)."""
    a = p.lift_force.aero
    return p.lift_force.static + a.a * speed_kmh**2 + a.b * speed_kmh + a.c


# random components: PSD exponents of solvers.step.excitation.random_harmonics (docs/PHYSICS.md, "Real lines")
IRREGULARITY_PSD_EXPONENT = 2.0     # spatial PSD ~ n^-2 (ISO 8608 waviness w = 2)
BASE_MOTION_PSD_EXPONENT = 0.0      # flat displacement PSD


def irregularity(c: Catenary) -> Irregularity | None:
    """The contact wire's irregularity as the solvers' sums (None: none given)."""
    if not c.irregularity:
        return None
    harm, local, px, pdz = [], [], None, None
    for comp in c.irregularity:
        if comp.kind == "harmonic":
            harm.append((comp.amplitude, comp.wavelength, comp.phase or 0.0))
        elif comp.kind == "random":
            harm += [(a, 1.0 / n, ph) for a, n, ph in excitation.random_harmonics(
                comp.rms, 1.0 / comp.wavelength_max, 1.0 / comp.wavelength_min, comp.seed or 0,
                IRREGULARITY_PSD_EXPONENT)]
        elif comp.kind == "local":
            local.append((comp.position, comp.length, comp.amplitude))
        else:
            x, dz = comp.columns()
            if px is None:
                px, pdz = x, dz
            else:      # two profiles: their sum on the union of their abscissae
                import numpy as np

                xs = np.union1d(px, x)
                pdz = tuple(np.interp(xs, px, pdz) + np.interp(xs, x, dz))
                px = tuple(xs)
    return Irregularity(tuple(harm), tuple(local), tuple(px or ()), tuple(pdz or ()))


def base_motion(p: Pantograph) -> BaseMotion | None:
    """The car body's motion under the pantograph as the solvers' sums (None: at rest)."""
    if not p.base_motion:
        return None
    harm, ht, hz = [], None, None
    for comp in p.base_motion:
        if comp.kind == "harmonic":
            harm.append((comp.amplitude, comp.frequency, comp.phase or 0.0))
        elif comp.kind == "random":
            harm += list(excitation.random_harmonics(comp.rms, comp.frequency_min, comp.frequency_max, comp.seed or 0,
                                                BASE_MOTION_PSD_EXPONENT))
        else:
            t, z = comp.columns()
            if ht is None:
                ht, hz = t, z
            else:
                import numpy as np

                ts = np.union1d(ht, t)
                hz = tuple(np.interp(ts, ht, hz) + np.interp(ts, t, z))
                ht = tuple(ts)
    return BaseMotion(tuple(harm), tuple(ht or ()), tuple(hz or ()))


def register_pantograph_model(name: str, build, parameters: type[BaseModel], static_stiffness=None) -> None:
    """Register pantograph model ``name``: ``build(PantographParams) -> LinearForm`` (the solvers'
    builder, ``solvers.step.pantograph.register``), the pydantic schema of its ``parameters`` in
    the YAML / case (``pantograph.parameters``, validated with the case) and optionally its
    closed-form static stiffness. A case then picks it with ``pantograph.model: name``; the
    builder reads its parameters as ``dict(p.parameters)``."""
    if name == LUMPED_MODEL:
        raise ValueError(f"{LUMPED_MODEL!r} is the built-in lumped chain")
    pantograph.register(name, build, static_stiffness)
    PANTOGRAPH_MODELS[name] = parameters


def _frozen(v):
    """A parameter value as the frozen dataclasses hold it (lists as tuples)."""
    if isinstance(v, (list, tuple)):
        return tuple(_frozen(x) for x in v)
    if isinstance(v, dict):
        return tuple((k, _frozen(x)) for k, x in v.items())
    return v


def pantograph_params(p: Pantograph, speed_kmh: float) -> PantographParams:
    stages = p.stages()
    names = [n for n, _ in stages]
    extra = {}
    if p.model is not None:
        extra = {"model": p.model, "parameters": _frozen(p.model_parameters().model_dump())}
    return PantographParams(
        masses=tuple(s.mass for _, s in stages),
        stiffness=tuple(s.stiffness for _, s in stages),
        damping=tuple(s.damping for _, s in stages),
        lift_force=lift_force(p, speed_kmh),
        lift_stage=names.index(p.lift_force.applied_to),
        head_modes=tuple((m.frequency, m.modal_mass, m.damping_ratio)
                         + (() if m.participation is None else (m.participation,)) for m in p.head.modes),
        base_motion=base_motion(p),
        **extra,
    )


def contact_params(case: Case) -> ContactParams:
    c = case.contact
    return ContactParams(c.law, c.stiffness, c.exponent, c.restitution, c.min_impact_velocity)


def run_params(case: Case) -> RunParams:
    a, b = case.analysis_spans()
    L = case.catenary.spans.length
    return RunParams(
        speed=case.operation.speed_kmh / 3.6, time_step=case.solver.time_step,
        element_length=case.solver.element_length, n_pantographs=case.operation.pantograph_count,
        spacing=case.operation.spacing, window=(a * L, b * L),
        filter_cutoff_hz=case.analysis.filter_cutoff_hz, filter_order=case.analysis.filter_order,
        stop_after_window=case.solver.stop_after_window,
        irregularity=irregularity(case.catenary),
    )


# Modal cut-off when neither solver.modes nor solver.cutoff_hz is given [Hz]: see
# docs/VALIDATION_MODAL.md for the convergence study behind each value.
DEFAULT_CUTOFF_HZ = {"overhead": 80.0, "rigid": 200.0}


def stitch_params(case: Case) -> StitchSimplificationParams | None:
    """Seed 000's simplified stitch of an overhead catenary (None: the stitch wire, if any, is
    modelled directly); the FE and the modal solver take the same."""
    c = case.catenary
    if c.kind != "overhead" or c.stitch_simplification is None:
        return None
    ss = c.stitch_simplification
    return StitchSimplificationParams(ss.spacing, ss.stiffness, ss.damping)


def modal_params(case: Case) -> ModalParams:
    s, c = case.solver, case.catenary
    cutoff = s.cutoff_hz
    if cutoff is None and s.modes is None:
        cutoff = DEFAULT_CUTOFF_HZ[c.kind]
    return ModalParams(modes=s.modes, cutoff_hz=cutoff, static_correction=s.static_correction,
                       dropper_modes=s.dropper_modes, stitch=stitch_params(case))


def rigid_params(c: Catenary) -> tuple[RigidParams, HertzParams]:
    """Conductor rail: profile and wire bend together (EI and mass per length add)."""
    r = c.rigid
    p, w = r.profile, r.contact_wire
    rp = RigidParams(
        n_spans=c.spans.count, span_length=c.spans.length,
        bending_stiffness=p.youngs_modulus * p.second_moment + w.youngs_modulus * w.second_moment,
        linear_mass=p.density * p.area + w.density * w.area,
        hanger_stiffness=r.hangers.stiffness, hanger_mass=r.hangers.mass,
        rayleigh_alpha=c.damping.alpha, rayleigh_beta=c.damping.beta)
    hz = HertzParams(wire_radius=w.radius, wire_modulus=w.youngs_modulus, wire_poisson=w.poisson,
                     strip_modulus=r.strip.youngs_modulus, strip_poisson=r.strip.poisson,
                     contact_length=r.strip.contact_length)
    return rp, hz
