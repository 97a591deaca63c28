"""Names, units and colours shared by every section, so a speed has one colour per page."""
from __future__ import annotations

import typing

from .. import outputs as _outputs
from ..outputs import parameter_unit  # noqa: F401 (the reports' import of it)

# output column -> (short label, long label, unit): read from the one catalogue, workbench/outputs.py
OUTPUTS: dict[str, tuple[str, str, str]] = {k: tuple(o[:3]) for k, o in _outputs.OUTPUTS.items()}
FORCE_OUTPUTS = ["max", "stat_max", "mean", "std", "stat_min", "min"]

# one colour per speed, in order of increasing speed (colour-blind safe, Okabe-Ito)
SPEED_PALETTE = ["#0072B2", "#E69F00", "#009E73", "#CC79A7", "#D55E00", "#56B4E9", "#F0E442", "#000000"]
# steps / series that are not speeds
SERIES_PALETTE = ["#4C72B0", "#8C8C8C", "#C44E52", "#55A868", "#8172B2", "#937860", "#DA8BC3", "#CCB974"]
NOMINAL_COLOUR = "#555555"
# the reports' plotly template (the page draws every figure with it; ``themed`` gives a figure
# shown outside a report, e.g. ``SimulationResult.plot()`` in a notebook, the same look)
PLOT_TEMPLATE = "plotly_white"
# a horizontal legend at the very bottom of the figure, clear of subplot titles and the modebar
TOP_LEGEND = dict(orientation="h", x=0.5, xanchor="center", y=0, yanchor="bottom", yref="container")


def themed(fig):
    """``fig`` in the reports' theme (their template; colours and legends are the figure's own)."""
    import plotly.io as pio

    fig.update_layout(template=pio.templates[PLOT_TEMPLATE])
    return fig


def output_label(name: str, unit: bool = True) -> str:
    short, long, u = OUTPUTS.get(name, (name, name, ""))
    return f"{long} ({u})" if unit and u and u != "-" else long


def output_unit(name: str) -> str:
    return OUTPUTS.get(name, ("", "", ""))[2]


class SpeedColours:
    def __init__(self, speeds: typing.Iterable[float]):
        self.speeds = sorted({float(s) for s in speeds})

    def __call__(self, speed: float) -> str:
        s = float(speed)
        if s not in self.speeds:
            self.speeds = sorted(self.speeds + [s])
        return SPEED_PALETTE[self.speeds.index(s) % len(SPEED_PALETTE)]


def parameter_label(path: str) -> str:
    u = parameter_unit(path)
    return f"{path} ({u})" if u and u != "-" else path


def fmt(v, digits: int = 4) -> str:
    """A number for a table: significant digits, no trailing noise; '—' for missing."""
    if v is None:
        return "—"
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    if f != f:
        return "—"
    if f == int(f) and abs(f) < 1e9:
        return str(int(f))
    if abs(f) >= 10 ** digits or abs(f) < 1e-3:
        return f"{f:.{digits - 1}e}"
    return f"{f:.{digits}g}" if abs(f) >= 1 else f"{f:.{digits - 1}g}"
