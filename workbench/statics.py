"""Static analyses of a catenary: the contact wire's elasticity along a span (with the line's wave
figures) and seed 000's stitch calibration. Used by ``python -m workbench elasticity`` and
``stitch-calibrate`` (through ``workbench.api``) and by a study's ``elasticity.json``
(``workbench/studies/pipeline.py``); one statics solve each, no time stepping."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import numpy as np
from pydantic import BaseModel

from .config import ConfigError

ComponentRef = str | Path | Mapping | BaseModel


def component(ref: ComponentRef) -> str | Mapping:
    """A catenary or pantograph given as a preset name, a file, a mapping or a schema object, as
    ``config.load`` reads it."""
    if isinstance(ref, BaseModel):
        return ref.model_dump(mode="json")
    return str(ref) if isinstance(ref, Path) else ref


def _overhead(catenary: ComponentRef, overrides, what: str, need: str):
    from .config.load import build_catenary

    cat = build_catenary(component(catenary), overrides, source="command line" if overrides else str(catenary))
    if cat.kind == "rigid":
        raise ConfigError(f"--catenary {catenary}: a rigid conductor rail (catenary.kind: rigid) has no {what}; "
                          f"give {need}")
    return cat


ELASTICITY_SPEEDS_KMH = (200.0, 250.0, 300.0, 350.0)   # the wave figures' default speeds [km/h]


def elasticity(catenary: ComponentRef, *, span: int | None = None, points: int = 13, force: float = 1.0,
               overrides: Mapping[str, Any] | None = None, element_length: float | None = None,
               speeds_kmh=ELASTICITY_SPEEDS_KMH) -> dict:
    """Static elasticity of the contact wire along one span (default a middle one) under ``force``
    [N]: {"catenary", "span", "x_m", "elasticity_mm_per_N", "uniformity", "catenary_figures"}, the
    last the line's wave figures at ``speeds_kmh`` (``plausibility.wave_figures``)."""
    from solvers.fe.statics import built
    from solvers.fe.statics import elasticity as static_elasticity

    from .config.convert import catenary_params
    from .config.schema import Solver
    from .plausibility import wave_figures

    c = _overhead(catenary, overrides, "contact-wire elasticity to compute", "an overhead catenary")
    cat = catenary_params(c)
    if span is not None and not 0 <= span < cat.n_spans:
        raise ConfigError(f"--span {span}: outside the line's spans 0..{cat.n_spans - 1} "
                          f"(catenary.spans.count = {cat.n_spans})")
    span = cat.n_spans // 2 if span is None else span
    x = span * cat.span_length + np.linspace(0, cat.span_length, points)
    m, st = built(cat, element_length or Solver.model_fields["element_length"].default)
    e = static_elasticity(m, st, x, force)
    return {"catenary": c.name, "span": span, "force_N": force, "x_m": x.tolist(),
            "elasticity_mm_per_N": (1e3 * e).tolist(), "uniformity": float((e.max() - e.min()) / (e.max() + e.min())),
            "catenary_figures": wave_figures(c, speeds_kmh)}


def stitch_calibrate(catenary: ComponentRef, *, spans: int = 6, overrides: Mapping[str, Any] | None = None,
                     element_length: float | None = None) -> dict:
    """Seed 000's pre-analysis: the d_S and K'_s of the simplified stitch model that make the line
    as stiff along the contact wire as the stitch wire modelled directly, and the errors of the fit
    and of seed 000's values."""
    from solvers.fe import stitch_calibration as sc
    from solvers.modal.structure import overhead
    from solvers.params import StitchSimplificationParams

    from .config.convert import catenary_params
    from .config.schema import Solver

    c = _overhead(catenary, overrides, "stitch wire", "a stitched overhead catenary")
    cat = catenary_params(c)
    if cat.stitch is None:
        raise ConfigError(f"catenary '{c.name}': catenary.stitch_wire is not set; the stitch calibration needs a "
                          "stitched catenary")
    h = element_length or Solver.model_fields["element_length"].default
    cal = sc.calibrate(cat, h, spans)
    seed_p = StitchSimplificationParams()
    fit_rms, fit_max = cal.errors(cal.simplified)
    seed_rms, seed_max = cal.errors(sc.elasticity(overhead(cal.line, h, seed_p), cal.x))
    p = cal.params
    return {"catenary": c.name, "stitch_length_m": cat.stitch.length, "stitch_tension_N": cat.stitch.wire.tension,
            "spacing_m": p.spacing, "stiffness_N_per_m": p.stiffness, "rms_error": fit_rms, "max_error": fit_max,
            "seed000_spacing_m": seed_p.spacing, "seed000_stiffness_N_per_m": seed_p.stiffness,
            "seed000_rms_error": seed_rms, "seed000_max_error": seed_max, "evaluations": cal.evaluations,
            "x_m": cal.x.tolist(), "direct_mm_per_N": (1e3 * cal.direct).tolist(),
            "simplified_mm_per_N": (1e3 * cal.simplified).tolist()}
