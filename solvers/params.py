"""Small frozen dataclasses: the only inputs the solvers accept (SI units)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

GRAVITY = 9.81  # m/s^2


@dataclass(frozen=True)
class WireParams:
    tension: float            # N
    linear_mass: float        # kg/m
    bending_stiffness: float  # N m^2


@dataclass(frozen=True)
class StitchParams:
    wire: WireParams
    length: float             # m, centred on each interior support


@dataclass(frozen=True)
class CatenaryParams:
    n_spans: int
    span_length: float                  # m
    encumbrance: float                  # m
    contact: WireParams
    messenger: WireParams
    dropper_positions: tuple[float, ...]  # m from the span's first support
    presag: float = 0.0                 # m at mid-span
    stitch: Optional[StitchParams] = None
    dropper_stiffness: Optional[float] = 1e5    # N/m; None -> dropper_axial_rigidity / length
    dropper_axial_rigidity: Optional[float] = None  # N
    dropper_compression_stiffness: float = 0.0  # N/m
    dropper_linear_mass: float = 0.0    # kg/m
    clamp_mass_messenger: float = 0.195  # kg
    clamp_mass_contact: float = 0.165    # kg
    steady_arm_mass: float = 1.0         # kg
    steady_arm_stiffness: float = 0.0    # N/m
    steady_arm_holds_height: bool = True  # static CW at its design height at each steady arm
    messenger_support_stiffness: Optional[float] = None  # N/m; None = rigid
    rayleigh_alpha: float = 0.0125       # 1/s
    rayleigh_beta: float = 1e-4          # s

    @property
    def length(self) -> float:
        return self.n_spans * self.span_length


@dataclass(frozen=True)
class BaseMotion:
    """Prescribed vertical motion z_b(t) [m] of the pantograph's base (the car body under the
    lowest stage's spring and damper), the sum of harmonics z = a cos(2 pi f t + phase)
    (amplitude m, frequency Hz, phase rad) and of a sampled history (t [s], z [m]), linearly
    interpolated, zero outside it (``solvers.step.excitation``)."""

    harmonics: tuple[tuple[float, float, float], ...] = ()
    history_t: tuple[float, ...] = ()
    history_z: tuple[float, ...] = ()


@dataclass(frozen=True)
class Irregularity:
    """Contact-wire height offset dz(x) [m] along the line (positive: wire higher than its design
    height), the sum of harmonics dz = a cos(2 pi x / wavelength + phase) (amplitude m,
    wavelength m, phase rad), local raised-cosine bumps (position m, length m, amplitude m:
    a (1 + cos(2 pi (x - position) / length)) / 2 within length / 2 of position) and a sampled
    profile (x [m], dz [m]), linearly interpolated (``solvers.step.excitation``)."""

    harmonics: tuple[tuple[float, float, float], ...] = ()
    local: tuple[tuple[float, float, float], ...] = ()
    profile_x: tuple[float, ...] = ()
    profile_dz: tuple[float, ...] = ()


@dataclass(frozen=True)
class PantographParams:
    """Lumped-mass chain, head first; stiffness[i]/damping[i] link mass i to the one below
    (the last one to the car body). ``head_modes``: elastic modes of the collector head
    (frequency Hz, modal mass kg, damping ratio[, participation factor, 1 if left out]), each a
    coordinate whose shape is 1 at the contact point; masses[0] stays the head's total mass
    (``solvers.step.pantograph.linear_form``).
    ``base_motion``: the car body's prescribed motion under the lowest stage (None: at rest).
    ``model``: the registered model that builds the linear form (``solvers.step.pantograph.register``;
    "lumped": this chain with its head modes), ``parameters`` that model's own parameters as
    (name, value) pairs (values numbers or tuples of them)."""

    masses: tuple[float, ...]      # kg
    stiffness: tuple[float, ...]   # N/m
    damping: tuple[float, ...]     # N s/m
    lift_force: float              # N, total constant lift force (static + aerodynamic at this speed)
    lift_stage: int = -1           # index of the mass the lift force acts on (bookkeeping only)
    head_modes: tuple[tuple[float, ...], ...] = ()
    base_motion: Optional[BaseMotion] = None
    model: str = "lumped"
    parameters: tuple[tuple[str, Any], ...] = ()

    @property
    def n(self) -> int:
        return len(self.masses)


@dataclass(frozen=True)
class ContactParams:
    law: str = "penalty"           # "penalty" | "hunt_crossley"
    stiffness: float = 5e4         # N/m (or N/m^n)
    exponent: float = 1.0
    restitution: float = 0.8
    min_impact_velocity: float = 1.0   # m/s, floor on the approach velocity (static start: no impact)


@dataclass(frozen=True)
class RunParams:
    speed: float                   # m/s
    time_step: float = 1e-3        # s
    element_length: float = 0.5    # m
    n_pantographs: int = 1
    spacing: float = 200.0         # m
    window: tuple[float, float] = (0.0, 0.0)   # analysis section [m]
    filter_cutoff_hz: float = 20.0
    filter_order: int = 4
    stop_after_window: bool = False
    newmark_beta: float = 0.25
    newmark_gamma: float = 0.5
    irregularity: Optional[Irregularity] = None   # contact-wire height offset (None: design height)


@dataclass(frozen=True)
class StitchSimplificationParams:
    """Seed 000's stitch model (FE and modal solvers): the stitch wire is folded into the
    messenger, whose support is replaced by two spring-dampers ``spacing`` apart."""

    spacing: float = 19.0          # m, d_S
    stiffness: float = 7e5         # N/m, K'_s of each spring
    damping: float = 0.0           # N s/m, C'_s of each damper


@dataclass(frozen=True)
class ModalParams:
    """Modal-superposition settings (give ``modes`` or ``cutoff_hz``)."""

    modes: Optional[int] = None            # number of modes
    cutoff_hz: Optional[float] = 80.0      # highest modal frequency kept [Hz]
    static_correction: bool = True         # add the truncated modes back statically
    dropper_modes: bool = True             # add one residual (Ritz) mode per dropper to the basis
    stitch: Optional[StitchSimplificationParams] = None  # None: stitch wire modelled directly


@dataclass(frozen=True)
class RigidParams:
    """Conductor-rail (rigid) catenary: profile + contact wire as one Euler-Bernoulli beam on
    hanging points, ends pinned, hanging points elastic (or rigid) with point masses."""

    n_spans: int
    span_length: float                       # m, between hanging points
    bending_stiffness: float                 # N m^2, EI of profile + wire together
    linear_mass: float                       # kg/m, profile + wire
    hanger_stiffness: Optional[float] = None  # N/m at each interior hanging point; None = rigid
    hanger_mass: float = 0.0                 # kg, clamp/arm point mass at each interior hanging point
    rayleigh_alpha: float = 0.0              # 1/s
    rayleigh_beta: float = 0.0               # s

    @property
    def length(self) -> float:
        return self.n_spans * self.span_length


@dataclass(frozen=True)
class HertzParams:
    """Line contact of the contact wire (a cylinder) on the strip, for a and p0."""

    wire_radius: float        # m
    wire_modulus: float       # Pa
    wire_poisson: float       # -
    strip_modulus: float      # Pa
    strip_poisson: float      # -
    contact_length: float     # m, length of the line contact (strip width)
