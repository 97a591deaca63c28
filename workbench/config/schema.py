"""The one validated schema of a simulation case.

Every quantity is in SI units (m, kg, s, N) unless the field name says otherwise
(``speed_kmh``).  Field descriptions state the unit.  Unknown keys are rejected and
every bound is explicit, so a bad value is reported with its dotted path and range.

A *case* is fully resolved: catenary, pantograph, contact law, operation, analysis
window and solver settings.  ``solvers/`` never sees these objects; ``workbench.config
.convert`` turns them into the solvers' small dataclasses.
"""
from __future__ import annotations

import hashlib
from typing import ClassVar, Literal, Optional

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_serializer, model_validator

from ..solver_kinds import kinds as solver_kinds   # the solver registry (workbench/solver_kinds.py)
from .errors import ConfigError, format_validation_error, range_text
from .renames import read_old_names
from .shared_inputs import InputChanged, read_columns  # noqa: F401 (file inputs pinned by content)
from .shared_inputs import columns as shared_columns   # read_columns, a large file parsed once


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=False, validate_assignment=True)

    def __setattr__(self, name, value):
        """A bad value assigned in Python (``p.head.mass = -1``) is a ``ConfigError`` naming the
        field and its allowed range, as the same value in a YAML file is."""
        try:
            super().__setattr__(name, value)
        except ValidationError as exc:
            where = f"{type(self).__name__}.{name} = {value!r}"
            raise ConfigError(format_validation_error(exc, where, type(self)).replace(f"{where}: {name}: ", f"{where}: ", 1)) from None


class _OmitEmpty(_Strict):
    """A section whose listed fields leave its dump while empty (a list) or null (an optional
    value): a case without the real-line inputs or the optional checks dumps (so its run key
    reads) exactly as before they existed."""

    _omit_empty: ClassVar[tuple[str, ...]] = ()

    @model_serializer(mode="wrap")
    def _drop_empty(self, handler):
        d = handler(self)
        for k in self._omit_empty:
            if k in d and not d[k]:
                del d[k]
        return d


# --------------------------------------------------------------------------- real-line inputs
def file_digest(path: str) -> str:
    try:
        with open(path, "rb") as fh:
            return hashlib.sha256(fh.read()).hexdigest()
    except OSError as exc:
        raise ValueError(f"file: cannot read '{path}' ({exc.strerror})") from None


class _OmitUnset(_Strict):
    """A section whose null (unset) fields leave its dump: a field added later keeps the dump
    (so the run key) of a case that does not set it."""

    @model_serializer(mode="wrap")
    def _drop_unset(self, handler):
        return {k: v for k, v in handler(self).items() if v is not None}


class _Component(_OmitUnset):
    """One component of a list of real-line inputs: ``kind`` and that kind's fields only."""

    _fields: ClassVar[dict[str, tuple[tuple[str, ...], tuple[str, ...]]]] = {}   # kind -> (required, optional)
    _columns: ClassVar[tuple[str, str]] = ("", "")

    @model_validator(mode="before")
    @classmethod
    def _read_file(cls, data):
        # the file's content enters the case (its sha256, so the run key follows the data); a
        # case that already holds one (a worker validating the study's case) keeps it, and
        # ``read_columns`` checks the file against it
        if isinstance(data, dict) and isinstance(data.get("file"), str) and data["file"].strip():
            data = dict(data)
            if not isinstance(data.get("digest"), str) or not data["digest"]:
                data["digest"] = file_digest(data["file"])
            try:
                shared_columns(data["file"], data["digest"], cls._columns)
            except ValueError as exc:
                raise ValueError(f"file: {exc}") from None
        return data

    @model_validator(mode="after")
    def _kind_fields(self):
        required, optional = self._fields[self.kind]
        for f in required:
            if getattr(self, f) is None:
                raise ValueError(f"{f}: required for kind {self.kind} (its fields: {', '.join(required + optional)})")
        for f in self.model_fields_set:
            if f not in required + optional + ("kind", "digest"):
                raise ValueError(f"{f}: not a field of kind {self.kind} (its fields: {', '.join(required + optional)})")
        return self

    def columns(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        return shared_columns(self.file, self.digest, self._columns)


PROFILE_DZ_MAX = 0.2   # [m]: a profile's dz within the range of a component's amplitude (field below)


class IrregularityComponent(_Component):
    """One component of the contact wire's height irregularity dz(x) (positive: wire higher)."""

    _fields: ClassVar = {
        "harmonic": (("amplitude", "wavelength"), ("phase",)),
        "random": (("rms", "wavelength_min", "wavelength_max"), ("seed",)),
        "local": (("position", "length", "amplitude"), ()),
        "profile": (("file",), ()),
    }
    _columns: ClassVar = ("x", "dz")

    kind: Literal["harmonic", "random", "local", "profile"] = Field(
        description="harmonic a cos(2 pi x / wavelength + phase); random: band-limited Gaussian, spatial PSD "
                    "~ n^-2 between 1/wavelength_max and 1/wavelength_min (docs/PHYSICS.md); local: a raised-"
                    "cosine bump (or dip) of the given length centred at position; profile: a measured "
                    "geometry from a CSV file (columns x [m], dz [m], interpolated)")
    amplitude: Optional[float] = Field(
        None, ge=-0.2, le=0.2,
        description="harmonic: amplitude [m] (>= 0; phase gives the sign); local: height of the bump [m], "
                    "negative = a dip")
    wavelength: Optional[float] = Field(None, gt=0.1, le=10000, description="harmonic: wavelength [m]")
    phase: Optional[float] = Field(None, ge=-100, le=100, description="harmonic: phase at x = 0 [rad]; null = 0")
    rms: Optional[float] = Field(None, ge=0, le=0.1, description="random: rms of dz over the line [m]")
    wavelength_min: Optional[float] = Field(None, gt=0.1, le=10000, description="random: shortest wavelength [m]")
    wavelength_max: Optional[float] = Field(None, gt=0.1, le=10000, description="random: longest wavelength [m]")
    seed: Optional[int] = Field(None, ge=0, le=2**32 - 1, description="random: seed of the realisation; null = 0")
    position: Optional[float] = Field(None, ge=0, le=1e5, description="local: centre of the bump along the line [m]")
    length: Optional[float] = Field(None, gt=0, le=1000, description="local: length of the bump [m]")
    file: Optional[str] = Field(
        None, description="profile: CSV file with columns x [m], dz [m] covering the whole line (a relative "
                          "path is relative to the YAML file naming it)")
    digest: Optional[str] = Field(None, description="sha256 of the file, set when the case is read; given, the "
                                                     "file must still have it (docs/STUDIES.md)")

    @model_validator(mode="after")
    def _ranges(self):
        if self.kind == "harmonic" and self.amplitude is not None and self.amplitude < 0:
            raise ValueError(f"amplitude: {self.amplitude} m is negative; a harmonic's amplitude is >= 0 "
                             "(phase = pi gives the opposite sign)")
        if self.kind == "random" and None not in (self.wavelength_min, self.wavelength_max) \
                and not self.wavelength_min < self.wavelength_max:
            raise ValueError("wavelength_min: must be below wavelength_max")
        return self


class BaseMotionComponent(_Component):
    """One component of the car body's vertical motion z_b(t) under the pantograph."""

    _fields: ClassVar = {
        "harmonic": (("amplitude", "frequency"), ("phase",)),
        "random": (("rms", "frequency_min", "frequency_max"), ("seed",)),
        "history": (("file",), ()),
    }
    _columns: ClassVar = ("t", "z")

    kind: Literal["harmonic", "random", "history"] = Field(
        description="harmonic a cos(2 pi f t + phase); random: band-limited Gaussian, flat displacement PSD "
                    "between frequency_min and frequency_max; history: a CSV file (columns t [s], z [m], "
                    "interpolated; it must cover the whole run, to within one time step)")
    amplitude: Optional[float] = Field(None, ge=0, le=0.5, description="harmonic: amplitude [m]")
    frequency: Optional[float] = Field(None, gt=0, le=200, description="harmonic: frequency [Hz]")
    phase: Optional[float] = Field(None, ge=-100, le=100, description="harmonic: phase at t = 0 [rad]; null = 0")
    rms: Optional[float] = Field(None, ge=0, le=0.5, description="random: rms of z_b [m]")
    frequency_min: Optional[float] = Field(None, gt=0, le=200, description="random: lowest frequency [Hz]")
    frequency_max: Optional[float] = Field(None, gt=0, le=200, description="random: highest frequency [Hz]")
    seed: Optional[int] = Field(None, ge=0, le=2**32 - 1, description="random: seed of the realisation; null = 0")
    file: Optional[str] = Field(
        None, description="history: CSV file with columns t [s], z [m] (a relative path is relative to the "
                          "YAML file naming it)")
    digest: Optional[str] = Field(None, description="sha256 of the file, set when the case is read; given, the "
                                                     "file must still have it (docs/STUDIES.md)")

    @model_validator(mode="after")
    def _ranges(self):
        if self.kind == "random" and None not in (self.frequency_min, self.frequency_max) \
                and not self.frequency_min < self.frequency_max:
            raise ValueError("frequency_min: must be below frequency_max")
        return self


class HeadMode(_OmitUnset):
    """An elastic mode of the collector head with the head body held, its shape phi normalised
    to 1 at the contact point (docs/PHYSICS.md, "Pantograph")."""

    frequency: float = Field(gt=0, le=10000, description="natural frequency with the head body held [Hz]")
    modal_mass: float = Field(gt=0, le=100, description="modal mass int rho phi^2 (a part of head.mass) [kg]")
    damping_ratio: float = Field(ge=0, le=1, description="modal damping ratio [-]")
    participation: Optional[float] = Field(
        None, ge=-10, le=10,
        description="participation factor Gamma = int rho phi / modal_mass [-]: the mode's coupling to the head "
                    "body's rigid motion (mass matrix entry Gamma x modal_mass; effective mass Gamma^2 x "
                    "modal_mass); a strip pinned at its ends with the contact at mid-span: 4/pi for its first "
                    "mode; null = 1, the modal mass lumped at the contact point (a strip mass on a spring)")


# --------------------------------------------------------------------------- catenary
class Wire(_Strict):
    """A pre-tensioned wire modelled as an Euler-Bernoulli beam."""

    tension: float = Field(gt=0, le=1e6, description="axial pre-tension [N]")
    linear_mass: float = Field(gt=0, le=100, description="mass per unit length [kg/m]")
    bending_stiffness: float = Field(ge=0, le=1e6, description="flexural rigidity EI [N m^2]")


class ContactWire(Wire):
    presag: float = Field(
        0.0, ge=0, le=0.5,
        description="design pre-sag of the contact wire at mid-span (parabolic) [m]; 0 = level",
    )


class StitchWire(Wire):
    """Stitch wire centred on each support, clamped to the messenger at both ends."""

    length: float = Field(gt=0, le=40, description="stitch-wire length, centred on the support [m]")


class Droppers(_Strict):
    positions: list[float] = Field(
        min_length=1, description="dropper positions measured from the span's first support [m]"
    )
    stiffness: Optional[float] = Field(
        1e5, gt=0, le=1e9,
        description="tensile stiffness of a dropper [N/m]; null = axial_rigidity / length",
    )
    axial_rigidity: Optional[float] = Field(
        None, gt=0, le=1e9, description="EA of the dropper wire [N]; used when stiffness is null"
    )
    compression_stiffness: float = Field(
        0.0, ge=0, le=1e9, description="stiffness of a slack dropper in compression [N/m]; 0 = slack"
    )
    linear_mass: float = Field(
        0.0, ge=0, le=10, description="dropper wire mass per length [kg/m]; split to its two clamps"
    )

    @model_validator(mode="after")
    def _stiffness_given(self):
        if self.stiffness is None and self.axial_rigidity is None:
            raise ValueError("give droppers.stiffness or droppers.axial_rigidity")
        return self


class Clamps(_Strict):
    messenger_mass: float = Field(0.195, ge=0, le=10, description="dropper clamp mass on the messenger [kg]")
    contact_mass: float = Field(0.165, ge=0, le=10, description="dropper clamp mass on the contact wire [kg]")


class SteadyArm(_OmitEmpty):
    _omit_empty: ClassVar = ("permitted_uplift",)

    mass: float = Field(1.0, ge=0, le=50, description="lumped steady-arm mass on the contact wire at a support [kg]")
    stiffness: float = Field(0.0, ge=0, le=1e7, description="vertical spring of the steady arm to ground [N/m]")
    holds_design_height: bool = Field(
        True, description="static state: the steady arm holds the contact wire at its design height at the "
                          "support (registration point; its vertical reaction is a static unknown like the "
                          "dropper forces); false = the wire hangs there under gravity between the nearest droppers")
    permitted_uplift: Optional[float] = Field(
        None, gt=0, le=1,
        description="room the line allows for the steady arm's uplift at a support [m]; a run warns when twice its "
                    "simulated uplift there exceeds it (EN 50119 5.10.2); null = not known, not judged")


class MessengerSupport(_Strict):
    stiffness: Optional[float] = Field(
        None, gt=0, le=1e10, description="vertical spring of the messenger support [N/m]; null = rigid"
    )


class RayleighDamping(_Strict):
    alpha: float = Field(0.0125, ge=0, le=100, description="mass-proportional coefficient [1/s]")
    beta: float = Field(1e-4, ge=0, le=0.1, description="stiffness-proportional coefficient [s]")


class StitchSimplification(_Strict):
    """Seed 000's model of the stitch wire (FE and modal solvers): the stitch wire is folded
    into the messenger, which is held by two spring-dampers a distance ``spacing`` apart."""

    spacing: float = Field(19.0, gt=0, le=40, description="distance d_S between the two springs [m]")
    stiffness: float = Field(7e5, gt=0, le=1e10, description="spring stiffness K'_s [N/m]")
    damping: float = Field(0.0, ge=0, le=1e6, description="spring damping [N s/m]")


class Spans(_Strict):
    count: int = Field(ge=2, le=200, description="number of spans [-]")
    length: float = Field(gt=5, le=150, description="span length [m]")


class RigidMaterialSection(_Strict):
    """A prismatic member of the conductor rail: material and section properties."""

    youngs_modulus: float = Field(gt=1e9, le=1e12, description="Young's modulus E [Pa]")
    density: float = Field(gt=100, le=30000, description="density [kg/m^3]")
    poisson: float = Field(ge=0, lt=0.5, description="Poisson's ratio [-]")
    area: float = Field(gt=0, le=0.1, description="cross-section area [m^2]")
    second_moment: float = Field(gt=0, le=1e-2, description="second moment of area for vertical bending [m^4]")


class RigidContactWire(RigidMaterialSection):
    radius: float = Field(gt=1e-3, le=0.05, description="radius of the wire where it touches the strip (Hertz) [m]")


class Hangers(_Strict):
    stiffness: Optional[float] = Field(
        None, gt=0, le=1e10, description="vertical stiffness of each interior hanging point [N/m]; null = rigid")
    mass: float = Field(0.0, ge=0, le=100, description="clamp/arm point mass at each interior hanging point [kg]")


class Strip(_Strict):
    """Pantograph contact strip, for the Hertz line contact with the wire."""

    youngs_modulus: float = Field(gt=1e8, le=1e12, description="strip Young's modulus [Pa]")
    poisson: float = Field(ge=0, lt=0.5, description="strip Poisson's ratio [-]")
    contact_length: float = Field(gt=1e-3, le=1.0, description="length of the wire-strip line contact [m]")


class Rigid(_Strict):
    """Conductor-rail catenary (seed 001): profile + contact wire bend together as one
    Euler-Bernoulli beam on hanging points ``spans.length`` apart, ends pinned."""

    profile: RigidMaterialSection
    contact_wire: RigidContactWire
    hangers: Hangers = Hangers()
    strip: Strip


class Catenary(_OmitEmpty):
    """An overhead (wire) catenary, or with ``kind: rigid`` a conductor rail (section ``rigid``;
    the wire sections are then absent)."""

    _omit_empty: ClassVar = ("irregularity",)

    name: str = Field("custom", description="label used in reports")
    kind: Literal["overhead", "rigid"] = Field("overhead", description="overhead wires, or rigid conductor rail")
    spans: Spans
    encumbrance: Optional[float] = Field(
        None, gt=0.1, le=5, description="messenger-contact wire distance at the supports [m] (overhead)")
    contact_wire: Optional[ContactWire] = None
    messenger_wire: Optional[Wire] = None
    stitch_wire: Optional[StitchWire] = None
    droppers: Optional[Droppers] = None
    rigid: Optional[Rigid] = Field(None, description="conductor-rail model (kind: rigid)")
    clamps: Clamps = Clamps()
    steady_arm: SteadyArm = SteadyArm()
    messenger_support: MessengerSupport = MessengerSupport()
    damping: RayleighDamping = RayleighDamping()
    stitch_simplification: Optional[StitchSimplification] = Field(
        None, description="seed-000 stitch model (FE and modal solvers); null = model the stitch wire directly"
    )
    irregularity: list[IrregularityComponent] = Field(
        default_factory=list,
        description="contact-wire height irregularity: components summed into the contact gap (positive = "
                    "wire higher than its design height) [m]; empty = the design geometry")

    @model_validator(mode="after")
    def _profile_covers_line(self):
        L = self.spans.count * self.spans.length
        for i, c in enumerate(self.irregularity):
            if c.kind == "profile":
                x, _ = c.columns()
                if x[0] > 1e-9 or x[-1] < L - 1e-9:
                    raise ValueError(f"irregularity.{i}.file: '{c.file}' covers x = {x[0]:g} .. {x[-1]:g} m; "
                                     f"the line runs 0 .. {L:g} m")
                _, dz = c.columns()
                j = int(np.argmax(np.abs(dz)))
                if abs(dz[j]) > PROFILE_DZ_MAX:   # the same range as a component's amplitude
                    raise ValueError(f"irregularity.{i}.file: '{c.file}' has dz = {dz[j]:g} m at x = {x[j]:g} m; "
                                     f"allowed range [-{PROFILE_DZ_MAX:g}, {PROFILE_DZ_MAX:g}] m (as a harmonic's "
                                     "or local defect's amplitude; dz is in metres)")
        return self

    @model_validator(mode="after")
    def _droppers_inside_span(self):
        wires = ("encumbrance", "contact_wire", "messenger_wire", "droppers")
        if self.kind == "rigid":
            extra = [k for k in wires + ("stitch_wire", "stitch_simplification") if getattr(self, k) is not None]
            if self.rigid is None or extra:
                raise ValueError("a rigid catenary needs the 'rigid' section and none of: " + ", ".join(extra or wires))
            return self
        missing = [k for k in wires if getattr(self, k) is None]
        if missing or self.rigid is not None:
            raise ValueError(f"an overhead catenary needs {', '.join(wires)} and no 'rigid' section"
                             + (f" (missing: {', '.join(missing)})" if missing else ""))
        L = self.spans.length
        for p in self.droppers.positions:
            if not 0.0 < p < L:
                raise ValueError(f"droppers.positions: {p} m is outside the span (0, {L}) m")
        if sorted(self.droppers.positions) != list(self.droppers.positions):
            raise ValueError("droppers.positions must be increasing")
        if self.stitch_wire is not None and self.stitch_wire.length / 2 >= L / 2:
            raise ValueError("stitch_wire.length must be shorter than a span")
        return self


# --------------------------------------------------------------------------- pantograph
class Stage(_Strict):
    """One lumped mass of the pantograph with the suspension element *below* it."""

    mass: float = Field(gt=0, le=500, description="equivalent mass [kg]")
    stiffness: float = Field(ge=0, le=1e7, description="stiffness to the stage below (car body for the lowest) [N/m]")
    damping: float = Field(ge=0, le=1e5, description="damping to the stage below [N s/m]")


class Head(Stage, _OmitEmpty):
    """The collector head: a stage, optionally with elastic modes (``modes``)."""

    _omit_empty: ClassVar = ("modes",)

    modes: list[HeadMode] = Field(
        default_factory=list,
        description="elastic modes of the head, each a coordinate with shape 1 at the contact point (contact "
                    "height = head body + modal coordinates); the modes' effective masses are parts of mass, "
                    "whose rest (the rigid part) must stay positive; empty = a rigid head")

    @model_validator(mode="after")
    def _rigid_part(self):
        mm = sum((1.0 if m.participation is None else m.participation) ** 2 * m.modal_mass for m in self.modes)
        if self.modes and not mm < self.mass:
            raise ValueError(f"modes: the modes' effective masses (participation^2 x modal_mass) add up to {mm:g} kg, "
                             f"leaving no positive rigid part of the head's mass {self.mass:g} kg")
        return self


class AeroLaw(_Strict):
    """Aerodynamic lift force a v^2 + b v + c with v in km/h."""

    a: float = Field(0.0, ge=-1, le=1, description="coefficient of v^2 [N/(km/h)^2]")
    b: float = Field(0.0, ge=-100, le=100, description="coefficient of v [N/(km/h)]")
    c: float = Field(0.0, ge=-1000, le=1000, description="constant term [N]")


StageName = Literal["head", "upper_frame", "lower_frame"]


class LiftForce(_Strict):
    """The lift force law on the pantograph, static + aerodynamic (``pantograph.lift_force``; its
    old name ``uplift`` is still read: "uplift" is the rise of the contact wire, as in the outputs)."""

    static: float = Field(gt=0, le=1000, description="static lift force [N]")
    applied_to: StageName = Field("lower_frame", description="stage the lift force acts on")
    aero: AeroLaw = AeroLaw()


# registered pantograph models (``workbench.config.convert.register_pantograph_model``): name ->
# the schema of the model's own ``parameters``; the lumped chain is the default (``model`` unset)
PANTOGRAPH_MODELS: dict[str, type[BaseModel]] = {}
LUMPED_MODEL = "lumped"


class Pantograph(_OmitEmpty):
    """Lumped-mass chain: head on top, then upper_frame, then lower_frame (to the car body).

    A 1-mass model has only ``head``; a 2-mass model has ``head`` and ``lower_frame``;
    a 3-mass model has all three.  Seed 004 numbers these m3 (head), m2, m1 (lower);
    seed 001 calls the head m1; seeds 002/003 number bodies 1 (car body) to 4 (head).
    Another registered ``model`` builds its linear form from these stages and its own
    ``parameters`` (docs/EXTENDING.md); unset, neither field is in the dump (nor the run key).
    """

    _omit_empty: ClassVar = ("base_motion", "model", "parameters")

    name: str = Field("custom", description="label used in reports")
    head: Head
    upper_frame: Optional[Stage] = None
    lower_frame: Optional[Stage] = None
    lift_force: LiftForce
    base_motion: list[BaseMotionComponent] = Field(
        default_factory=list,
        description="vertical motion of the car body under the lowest stage's spring and damper [m]: "
                    "components summed; empty = the car body at rest")
    model: Optional[str] = Field(None, description="registered pantograph model that builds the linear form "
                                                   "(null = lumped: the chain of stages with the head's modes)")
    parameters: dict = Field(default_factory=dict, description="the model's own parameters (its registered "
                                                               "schema); empty for the lumped chain")

    @model_validator(mode="before")
    @classmethod
    def _default_model(cls, data):
        if isinstance(data, dict) and data.get("model") == LUMPED_MODEL:   # one case dict for one model
            data = {k: v for k, v in data.items() if k != "model"}
        return data

    @model_validator(mode="before")
    @classmethod
    def _old_names(cls, data):
        """``uplift``, the lift force's name before 2026-12-21, read as ``lift_force`` (renames.py)."""
        return read_old_names("pantograph", data)

    @model_validator(mode="after")
    def _model_parameters(self):
        if self.model is None:
            if self.parameters:
                raise ValueError("parameters: only a registered model (pantograph.model) takes parameters")
            return self
        schema = PANTOGRAPH_MODELS.get(self.model)
        if schema is None:
            raise ValueError(f"model: {self.model!r} is not a registered pantograph model (registered: "
                             f"{', '.join([LUMPED_MODEL] + sorted(PANTOGRAPH_MODELS))})")
        try:
            full = schema.model_validate(self.parameters).model_dump()
        except ValidationError as exc:
            e = exc.errors()[0]
            where = ".".join(str(x) for x in e["loc"])
            info = schema.model_fields.get(str(e["loc"][0])) if e["loc"] else None
            bound = range_text(info) if info is not None else ""
            about = f"; allowed range {bound}" if bound else ""
            about += f" ({info.description})" if info is not None and info.description else ""
            raise ValueError(f"parameters.{where}: {e['msg']}{about}") from None
        self.__dict__["parameters"] = full    # defaults filled in: one case dict (run key) for one model
        return self

    def model_parameters(self) -> BaseModel | None:
        """The registered model's parameters, validated (None: the lumped chain)."""
        return None if self.model is None else PANTOGRAPH_MODELS[self.model].model_validate(self.parameters)

    @model_validator(mode="after")
    def _chain(self):
        if self.upper_frame is not None and self.lower_frame is None:
            raise ValueError("upper_frame needs a lower_frame below it (2-mass models use head + lower_frame)")
        if getattr(self, self.lift_force.applied_to) is None:
            raise ValueError(f"lift_force.applied_to: stage '{self.lift_force.applied_to}' is not in this pantograph")
        return self

    def stages(self) -> list[tuple[str, Stage]]:
        """Stages from the head down."""
        out = [("head", self.head)]
        for n in ("upper_frame", "lower_frame"):
            s = getattr(self, n)
            if s is not None:
                out.append((n, s))
        return out


# --------------------------------------------------------------------------- contact
class Contact(_Strict):
    law: Literal["penalty", "hunt_crossley"] = Field("penalty", description="contact law")
    stiffness: float = Field(5e4, gt=0, le=1e9, description="penalty stiffness k, or Hunt-Crossley K [N/m^n]")
    exponent: float = Field(1.0, ge=1.0, le=2.0, description="Hunt-Crossley exponent n [-] (1.5 = Hertz)")
    restitution: float = Field(0.8, gt=0, le=1.0, description="Hunt-Crossley coefficient of restitution e [-]")
    min_impact_velocity: float = Field(
        1.0, gt=0, le=10,
        description="floor on the impact (approach) velocity v in the Hunt-Crossley damping factor "
                    "3 (1 - e^2) / (4 v) [m/s]; a run starts in static contact (no impact), so in persistent "
                    "contact v is this floor, and the law clips the force to zero whenever the contact opens "
                    "faster than 4 v / (3 (1 - e^2)): a small floor makes that clipping, a contact loss of the "
                    "law rather than of the line, likelier (see docs/FINDINGS.md, seed 003)",
    )


# --------------------------------------------------------------------------- operation
class Operation(_Strict):
    speed_kmh: float = Field(gt=0, le=600, description="running speed [km/h]")
    realisations: int = Field(
        1, ge=1, le=1000,
        description="realisations of the random inputs (random irregularity and car-body motion) to run; "
                    "statistics are reported as the mean and its 95 % interval over them "
                    "(workbench/realisations.py) [-]")
    pantograph_count: int = Field(1, ge=1, le=4, description="number of pantographs on the train [-]")
    spacing: float = Field(200.0, gt=0, le=1000, description="distance between consecutive pantographs [m]")
    allow_supercritical: bool = Field(
        False, description="run at or above the contact wire's wave speed sqrt(T/rho) (refused otherwise: the "
                           "model gives no meaningful current collection there; workbench/plausibility.py)")

    @model_serializer(mode="wrap")
    def _drop_single(self, handler):
        # one realisation (the default) leaves the dump: a case's run key reads as before the field
        d = handler(self)
        if d.get("realisations") == 1:
            del d["realisations"]
        return d


class Analysis(_Strict):
    spans: Optional[tuple[int, int]] = Field(
        None,
        description="analysis section as (first support, last support), 0-based; "
                    "null = the middle two spans (one middle span for an odd count below 4)",
    )
    filter_cutoff_hz: float = Field(20.0, gt=0, le=500, description="low-pass cut-off of the contact force [Hz]")
    filter_order: int = Field(4, ge=1, le=12, description="Butterworth order, applied forward and backward [-]")


class Solver(_Strict):
    kind: str = Field("fe", description="catenary solver: a registered solver kind (workbench.engine.solvers; "
                                         "built in: fe, modal)")
    _auto: ClassVar[bool] = False      # a study's solver also takes auto (studies/spec.py)

    @field_validator("kind")
    @classmethod
    def _registered(cls, v: str) -> str:
        allowed = (("auto",) if cls._auto else ()) + solver_kinds()
        if v not in allowed:
            raise ValueError(f"'{v}' is not a registered solver; allowed: {', '.join(allowed)}")
        return v
    time_step: float = Field(1e-3, gt=1e-6, le=1e-2, description="constant integration step [s]")
    element_length: float = Field(0.5, gt=0.01, le=5.0, description="maximum wire element length [m]")
    modes: Optional[int] = Field(None, ge=1, le=20000, description="modal solver: number of modes")
    cutoff_hz: Optional[float] = Field(
        None, gt=0, le=2000,
        description="modal solver: highest modal frequency [Hz]; modes and cutoff_hz both null = the "
                    "validated default (80 Hz overhead, 200 Hz rigid)")
    static_correction: bool = Field(True, description="modal solver: add the truncated modes back statically")
    dropper_modes: bool = Field(
        True, description="modal solver: add one residual (Ritz) mode per dropper, so the basis holds the "
                          "static response to every dropper force and its inertia")
    stop_after_window: bool = Field(
        False,
        description="end the run one span after the last pantograph leaves the analysis section "
                    "(statistics unchanged, since they are causal; saves the rest of the line)",
    )


class Case(_Strict):
    """One fully resolved simulation: the unit of work of the store and the executors."""

    catenary: Catenary
    pantograph: Pantograph
    contact: Contact = Contact()
    operation: Operation
    analysis: Analysis = Analysis()
    solver: Solver = Solver()

    @model_validator(mode="after")
    def _window(self):
        n = self.catenary.spans.count
        if self.analysis.spans is not None:
            a, b = self.analysis.spans
            if not 0 <= a < b <= n:
                raise ValueError(f"analysis.spans: need 0 <= first < last <= {n}, got ({a}, {b})")
        return self

    def _line_text(self) -> str:
        s = self.catenary.spans
        return f"the line runs 0 .. {s.count * s.length:g} m (catenary.spans: {s.count} x {s.length:g} m)"

    @model_validator(mode="after")
    def _defects_on_the_line(self):
        """A local defect is centred on the line (elsewhere no pantograph meets it)."""
        L = self.catenary.spans.count * self.catenary.spans.length
        for i, c in enumerate(self.catenary.irregularity):
            if c.kind == "local" and not 0.0 <= c.position <= L:
                raise ValueError(f"catenary.irregularity.{i}.position: {c.position:g} m is off the line: "
                                 f"{self._line_text()}")
        return self

    def duration(self) -> float:
        """The simulated time of this case's run [s] (``solvers.step.results.end_time``)."""
        from types import SimpleNamespace

        from solvers.step.results import end_time

        s, op = self.catenary.spans, self.operation
        a, b = self.analysis_spans()
        line = SimpleNamespace(length=s.count * s.length, span_length=s.length)
        run = SimpleNamespace(n_pantographs=op.pantograph_count, spacing=op.spacing, speed=op.speed_kmh / 3.6,
                              stop_after_window=self.solver.stop_after_window, window=(a * s.length, b * s.length))
        return end_time(line, run)

    @model_validator(mode="after")
    def _history_covers_run(self):
        """A base-motion history covers the whole run, to within one time step (a history held at
        its end value for longer would silently stand in for a motion nobody gave)."""
        hist = [(i, c) for i, c in enumerate(self.pantograph.base_motion) if c.kind == "history"]
        if not hist:
            return self
        T, dt = self.duration(), self.solver.time_step
        for i, c in hist:
            t, _ = c.columns()
            if t[0] > dt or t[-1] < T - dt:
                raise ValueError(f"pantograph.base_motion.{i}.file: '{c.file}' covers t = {t[0]:g} .. {t[-1]:g} s; "
                                 f"the run lasts 0 .. {T:.4g} s (operation.speed_kmh {self.operation.speed_kmh:g}; "
                                 f"{self._line_text()}); give the motion over the whole run")
        return self

    def analysis_spans(self) -> tuple[int, int]:
        if self.analysis.spans is not None:
            return tuple(self.analysis.spans)
        n = self.catenary.spans.count
        if n >= 4:
            return (n // 2 - 1, n // 2 + 1)
        return (n // 2, n // 2 + 1)
