"""Analytic test functions with known answers, usable as a study's model.

``model: {function: ishigami}`` runs a study through the same planner, runner, store and
executors as a simulation, so the pipelines are checked against exact results: Sobol'
indices of Ishigami, exact elementary effects of a linear function, a known grid optimum.

Each function takes ``inputs`` (name -> value), the speed and its ``options`` and returns
one dict of outputs (one "pantograph").  Every function accepts ``sleep_s`` (seconds of
wall time per run, to emulate an expensive model in execution tests and demos) and
``fail_above`` (input -> threshold above which a run raises, to emulate a model that fails in
part of the design space: failed-run handling is tested with it).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Optional

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..config import ConfigError


# --------------------------------------------------------------------------- options
# What each function's ``model.options`` may hold, checked when the study is loaded so a wrong
# type is a one-line error naming the option, not a crash in a worker.  Coefficients may be any
# float, .nan and .inf included: those are legal input whose runs have non-finite outputs.
class _Options(BaseModel):
    model_config = ConfigDict(extra="forbid")
    sleep_s: float = Field(0.0, ge=0, le=3600, description="wall time added to each run [s]")
    fail_above: dict[str, float] = Field(
        default_factory=dict, description="input name -> threshold: a run with the input above it raises, to "
                                          "emulate a model that fails in part of the design space")


class IshigamiOptions(_Options):
    a: float = Field(7.0, description="coefficient of sin^2 x2")
    b: float = Field(0.1, description="coefficient of x3^4 sin x1")


class GFunctionOptions(_Options):
    a: list[float] = Field(default_factory=lambda: [0.0, 1.0, 4.5, 9.0, 99.0, 99.0], min_length=1, max_length=50,
                           description="a_i >= 0, one per input x1..xn: the larger, the less x_i matters")

    @model_validator(mode="after")
    def _a(self):
        for i, x in enumerate(self.a):
            if not (math.isfinite(x) and x >= 0):
                raise ValueError(f"a.{i}: {x} must be finite and >= 0")
        return self


class LinearOptions(_Options):
    coefficients: Optional[dict[str, float]] = Field(
        None, description="input name -> coefficient; default {x1: 1, x2: 2, x3: 3}")
    offset: float = Field(0.0, description="constant term")


class _Centred(_Options):
    centre: Optional[dict[str, float]] = Field(None, description="input name -> centre; default {x1: 0.3, x2: 0.6}")

    def _names(self) -> list[str]:
        return list(self.centre or {"x1": 0.3, "x2": 0.6})


class QuadraticOptions(_Centred):
    weights: dict[str, float] = Field(default_factory=dict, description="input name -> weight (default 1)")
    drift: dict[str, float] = Field(default_factory=dict, description="input name -> drift of the centre per 100 km/h")
    v_ref: float = Field(300.0, description="speed of the undrifted centre [km/h]")
    offset: float = Field(1.0, description="constant term")

    @model_validator(mode="after")
    def _known_inputs(self):
        for opt in ("weights", "drift"):
            for k in getattr(self, opt):
                if k not in self._names():
                    raise ValueError(f"{opt}.{k}: not an input (centre names the inputs: {', '.join(self._names())})")
        return self


class ZDT1Options(_Options):
    n: int = Field(5, ge=2, le=100, description="number of inputs x1..xn (Zitzler, Deb & Thiele 2000: 30)")


class RastriginOptions(_Centred):
    amplitude: float = Field(10.0, description="amplitude A of the cosine term")


@dataclass(frozen=True)
class TestFunction:
    name: str
    doc: str
    inputs: Callable[[dict], dict[str, tuple[float, float, float]]]  # options -> name: (lo, hi, nominal)
    outputs: tuple[str, ...]
    fn: Callable[[dict, float, dict], dict[str, float]]
    options: type[BaseModel] = _Options
    version: str = "1"

    def check_options(self, options: dict, source: str, prefix: str = "model.options.") -> None:
        """Raise ConfigError naming the option unless ``options`` fit this function."""
        from .spec import checked

        checked(self.options, options, source, prefix)


# --------------------------------------------------------------------------- Ishigami
def ishigami_indices(a: float = 7.0, b: float = 0.1) -> dict:
    """Exact first-order and total Sobol' indices of Ishigami on [-pi, pi]^3."""
    pi4, pi8 = math.pi ** 4, math.pi ** 8
    v1 = 0.5 * (1 + b * pi4 / 5) ** 2
    v2 = a * a / 8
    v13 = b * b * pi8 * (1 / 18 - 1 / 50)
    var = v1 + v2 + v13
    return {"S1": [v1 / var, v2 / var, 0.0], "ST": [(v1 + v13) / var, v2 / var, v13 / var],
            "S13": v13 / var, "variance": var}


def _ishigami(x, v, o):
    a, b = o.get("a", 7.0), o.get("b", 0.1)
    return {"y": math.sin(x["x1"]) + a * math.sin(x["x2"]) ** 2 + b * x["x3"] ** 4 * math.sin(x["x1"])}


def _ishigami_inputs(o):
    return {n: (-math.pi, math.pi, 0.0) for n in ("x1", "x2", "x3")}


# --------------------------------------------------------------------------- Sobol' G-function
G_A = (0.0, 1.0, 4.5, 9.0, 99.0, 99.0)   # Saltelli et al. (2008) Global Sensitivity Analysis, section 3.6


def _gfunction(x, v, o):
    """prod_i (|4 x_i - 2| + a_i) / (1 + a_i) on [0, 1]^n: x_i with a large a_i hardly matters."""
    y = 1.0
    for i, a in enumerate(o.get("a") or G_A):
        y *= (abs(4 * x[f"x{i + 1}"] - 2) + a) / (1 + a)
    return {"y": y}


def _gfunction_inputs(o):
    return {f"x{i + 1}": (0.0, 1.0, 0.5) for i in range(len(o.get("a") or G_A))}


def g_function_indices(a=G_A) -> dict:
    """Exact S1 and ST of the G-function: V_i = 1 / (3 (1 + a_i)^2), V = prod (1 + V_i) - 1,
    S1_i = V_i / V, ST_i = V_i prod_{j != i} (1 + V_j) / V (Saltelli et al. 2010, CPC 181, 259)."""
    vi = [1 / (3 * (1 + x) ** 2) for x in a]
    var = math.prod(1 + w for w in vi) - 1
    return {"S1": [w / var for w in vi],
            "ST": [w * math.prod(1 + u for j, u in enumerate(vi) if j != i) / var for i, w in enumerate(vi)]}


# --------------------------------------------------------------------------- linear
def _coefficients(o) -> dict[str, float]:
    return {str(k): float(c) for k, c in (o.get("coefficients") or {"x1": 1.0, "x2": 2.0, "x3": 3.0}).items()}


def _linear(x, v, o):
    return {"y": float(o.get("offset", 0.0)) + sum(c * x[k] for k, c in _coefficients(o).items())}


def _linear_inputs(o):
    return {k: (0.0, 1.0, 1.0) for k in _coefficients(o)}


# --------------------------------------------------------------------------- quadratic
def _centre(o) -> dict[str, float]:
    return {str(k): float(c) for k, c in (o.get("centre") or {"x1": 0.3, "x2": 0.6}).items()}


def _quadratic(x, v, o):
    """offset + sum w_i (x_i - c_i - d_i (v - v_ref)/100)^2; g = sum x_i (for limits)."""
    w, d, vref = o.get("weights", {}), o.get("drift", {}), float(o.get("v_ref", 300.0))
    y = float(o.get("offset", 1.0))
    for k, c in _centre(o).items():
        y += float(w.get(k, 1.0)) * (x[k] - c - float(d.get(k, 0.0)) * (v - vref) / 100) ** 2
    return {"y": y, "g": sum(x[k] for k in _centre(o))}


def _quadratic_inputs(o):
    return {k: (0.0, 1.0, 0.5) for k in _centre(o)}


# --------------------------------------------------------------------------- Rastrigin
def _rastrigin(x, v, o):
    """Shifted Rastrigin: many local minima, global minimum 0 at the centre."""
    amp = float(o.get("amplitude", 10.0))
    y = 0.0
    for k, c in _centre(o).items():
        z = x[k] - c
        y += z * z + amp * (1 - math.cos(2 * math.pi * z))
    return {"y": y, "g": sum(x[k] for k in _centre(o))}


def _rastrigin_inputs(o):
    return {k: (-5.12, 5.12, 0.0) for k in _centre(o)}


# --------------------------------------------------------------------------- multi-objective
# Two-objective test problems with analytic Pareto fronts, for ``kind: pareto``.
def _zdt1(x, v, o):
    """ZDT1 (Zitzler, Deb & Thiele 2000): f1 = x1, f2 = g (1 - sqrt(f1/g)), g = 1 + 9 mean(x2..xn);
    the front is g = 1 (x2..xn = 0): f2 = 1 - sqrt(f1), f1 in [0, 1], convex."""
    n = int(o.get("n", 5))
    g = 1.0 + 9.0 * sum(x[f"x{i}"] for i in range(2, n + 1)) / (n - 1)
    f1 = x["x1"]
    return {"f1": f1, "f2": g * (1.0 - math.sqrt(max(f1, 0.0) / g))}


def _zdt1_inputs(o):
    return {f"x{i}": (0.0, 1.0, 0.5) for i in range(1, int(o.get("n", 5)) + 1)}


def _srn(x, v, o):
    """SRN (Srinivas & Deb 1994), constrained: f1 = 2 + (x1-2)^2 + (x2-1)^2, f2 = 9 x1 - (x2-1)^2,
    g1 = x1^2 + x2^2 - 225 <= 0, g2 = x1 - 3 x2 + 10 <= 0, x in [-20, 20]^2.  As f1 + f2 =
    (x1 + 2.5)^2 - 0.25, the front's middle is the line x1 = -2.5 (f1 + f2 = -0.25, 2.5 <= x2 <=
    14.79, as usually quoted); both its ends continue along the constraint boundaries, g2 = 0
    down to f1 = 10.1 and the circle g1 = 0 beyond f1 = 212.5: ``srn_front`` gives all of it."""
    x1, x2 = x["x1"], x["x2"]
    return {"f1": 2 + (x1 - 2) ** 2 + (x2 - 1) ** 2, "f2": 9 * x1 - (x2 - 1) ** 2,
            "g1": x1 * x1 + x2 * x2 - 225, "g2": x1 - 3 * x2 + 10}


def _srn_inputs(o):
    return {"x1": (-20.0, 20.0, 0.0), "x2": (-20.0, 20.0, 0.0)}


def nondominated(points):
    """The non-dominated rows of an (n, 2) array (both minimised), sorted by the first column."""
    import numpy as np

    pts = np.asarray(points, dtype=float)
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]
    keep = pts[:, 1] < np.concatenate([[np.inf], np.minimum.accumulate(pts[:-1, 1])])
    return pts[keep]


def srn_front(n: int = 4001):
    """SRN's Pareto front as (m, 2) points: the feasible region's boundary pieces (line x1 = -2.5,
    the g2 = 0 line and the g1 = 0 circle) sampled ``n`` times each, non-dominated filtered."""
    import numpy as np

    t = np.linspace(-20, 20, n)
    th = np.linspace(-np.pi, np.pi, n)
    xs = np.concatenate([np.c_[np.full(n, -2.5), t], np.c_[3 * t - 10, t], np.c_[15 * np.cos(th), 15 * np.sin(th)]])
    out = [_srn({"x1": a, "x2": b}, 0, {}) for a, b in xs]
    ok = [o["g1"] <= 1e-9 and o["g2"] <= 1e-9 for o in out]
    return nondominated([(o["f1"], o["f2"]) for o, k in zip(out, ok) if k])


FUNCTIONS: dict[str, TestFunction] = {f.name: f for f in [
    TestFunction("ishigami", "sin x1 + a sin^2 x2 + b x3^4 sin x1, x in [-pi, pi]^3 (a=7, b=0.1)",
                 _ishigami_inputs, ("y",), _ishigami, IshigamiOptions),
    TestFunction("gfunction", "Sobol' G-function prod (|4 x_i - 2| + a_i) / (1 + a_i), x in [0, 1]^n",
                 _gfunction_inputs, ("y",), _gfunction, GFunctionOptions),
    TestFunction("linear", "offset + sum coefficients[k] * x_k, x in [0, 1]", _linear_inputs, ("y",), _linear,
                 LinearOptions),
    TestFunction("quadratic", "offset + sum weights[k] (x_k - centre[k] - drift[k] (v - v_ref)/100)^2",
                 _quadratic_inputs, ("y", "g"), _quadratic, QuadraticOptions),
    TestFunction("rastrigin", "sum z^2 + A (1 - cos 2 pi z), z = x - centre", _rastrigin_inputs, ("y", "g"),
                 _rastrigin, RastriginOptions),
    TestFunction("zdt1", "two objectives f1 = x1, f2 = g (1 - sqrt(x1/g)); front f2 = 1 - sqrt(f1)",
                 _zdt1_inputs, ("f1", "f2"), _zdt1, ZDT1Options),
    TestFunction("srn", "constrained two objectives (Srinivas & Deb); front f1 + f2 = -0.25, x1 = -2.5",
                 _srn_inputs, ("f1", "f2", "g1", "g2"), _srn),
]}


def get(name: str) -> TestFunction:
    if name not in FUNCTIONS:
        raise ConfigError(f"function '{name}': unknown; registered: {', '.join(FUNCTIONS)}")
    return FUNCTIONS[name]


def evaluate(name: str, inputs: dict, speed: float, options: dict) -> dict:
    """One run: {'pantographs': [outputs], 'wall_s', 'simulated_s'} like the simulator."""
    t0 = time.perf_counter()
    for k, limit in (options.get("fail_above") or {}).items():
        if inputs.get(k, -math.inf) > limit:
            raise RuntimeError(f"{k} = {inputs[k]:.4g} above fail_above {limit:g} (emulated model failure)")
    out = FUNCTIONS[name].fn(inputs, speed, options)
    if options.get("sleep_s"):
        time.sleep(float(options["sleep_s"]))
    return {"pantographs": [out], "wall_s": time.perf_counter() - t0, "simulated_s": 0.0}
