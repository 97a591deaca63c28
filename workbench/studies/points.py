"""What a study kind plans and gets back: its parameters (``Param``), the design points it asks
for (``Point``) and their evaluations (``Eval``)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class Param:
    """A study parameter as resolved against the model: ``parameters.<index>`` of the study."""

    index: int
    path: str
    nominal: float | None          # the model's value (None where the model has none)
    bounds: tuple[float, float] | None
    segments: int
    bits: int


@dataclass
class Point:
    """A design point: parameter values (others at nominal) at one speed, with row tags."""

    values: dict[str, float]
    speed: float
    tags: dict[str, Any] = field(default_factory=dict)
    scenario: str | None = None   # a name of the study's scenarios; None = the study's model


@dataclass
class Eval:
    values: dict[str, float]      # values used (calibrated force included)
    outputs: list[dict]           # one dict of outputs per pantograph, 0 = leading (NaN if failed)
    key: str
    error: str | None = None      # why the run failed (workbench/engine/execute.py); None = a valid run
    warnings: list[dict] = field(default_factory=list)   # workbench/plausibility.py
    # operation.realisations > 1 (workbench/realisations.py): ``outputs`` are the means over the
    # realisations, ``samples[r]`` realisation r's outputs (per pantograph), ``intervals`` each
    # output's 95 % interval per pantograph, ``keys`` the realisations' run keys (``key`` = the first)
    samples: list[list[dict]] | None = None
    intervals: list[dict] | None = None
    keys: list[str] = field(default_factory=list)

    @property
    def failed(self) -> bool:
        return self.error is not None

    def sample(self, pantograph: int, output: str) -> list[float] | None:
        """The realisations' values of one output (None for a single realisation)."""
        return None if self.samples is None else [float(s[pantograph][output]) for s in self.samples]
