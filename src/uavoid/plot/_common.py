"""Shared plotting helpers: figures without pyplot, colours, unit labels, saving.

Figures are built with :class:`matplotlib.figure.Figure` directly (no pyplot,
no GUI backend), so they render with Agg on a machine without a screen and do
not change the backend of an interactive session.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from uavoid.errors import InputError
from uavoid.units import to_unit

__all__ = [
    "LENGTH_UNITS",
    "acceleration_unit",
    "figure_path",
    "law_color",
    "length_label",
    "new_figure",
    "save_figure",
]

LENGTH_UNITS = ("m", "ft", "nmi")
"""Display length units a figure accepts."""

_COLORS = (
    "tab:blue",
    "tab:orange",
    "tab:green",
    "tab:purple",
    "tab:brown",
    "tab:pink",
    "tab:olive",
    "tab:cyan",
)
INTRUDER_COLOR = "tab:red"
OPTIMAL_COLOR = "black"


def check_unit(unit: str) -> str:
    """Validate a display length unit ("m", "ft" or "nmi")."""
    if unit not in LENGTH_UNITS:
        raise InputError(
            f"unknown display unit (known: {', '.join(LENGTH_UNITS)})", field="unit", value=unit
        )
    return unit


def law_color(k: int) -> str:
    """Colour of the ``k``-th trace of a figure."""
    return _COLORS[k % len(_COLORS)]


def length_label(unit: str) -> str:
    """Axis-label form of a length unit."""
    return {"m": "m", "ft": "ft", "nmi": "NM"}[check_unit(unit)]


def acceleration_unit(unit: str) -> str:
    """The acceleration unit shown with a length unit (ft/s^2 for ft, else m/s^2)."""
    return "ft/s^2" if check_unit(unit) == "ft" else "m/s^2"


def length(value: float | np.ndarray, unit: str) -> np.ndarray:
    """SI length(s) in the display unit, as an array."""
    return np.asarray(to_unit(np.asarray(value, dtype=float), unit), dtype=float)


def fmt_length(value: float, unit: str) -> str:
    """A length for a legend: ``"6000 ft"``, ``"0.99 NM"``, ``"1829 m"``."""
    v = float(length(value, unit))
    return f"{v:.3g} {length_label(unit)}" if unit == "nmi" else f"{v:.0f} {length_label(unit)}"


def new_figure(width: float, height: float) -> Figure:
    """A figure of the given size in inches, rendered with Agg."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def figure_path(file: str | Path, field: str = "file") -> Path:
    """``file`` as a path whose suffix is a format matplotlib writes.

    Raises
    ------
    InputError
        Naming ``field``, for a suffix that is none of those formats (or none).

    Examples
    --------
    >>> figure_path("encounter.svg").name
    'encounter.svg'
    >>> figure_path("encounter.xyz", "--plot")
    Traceback (most recent call last):
    ...
    uavoid.errors.InputError: --plot = 'encounter.xyz': ...
    """
    path = Path(file)
    known = Figure().canvas.get_supported_filetypes()
    if path.suffix[1:].lower() not in known:
        raise InputError(
            "the figure's format is its suffix, one of "
            + ", ".join(f".{k}" for k in sorted(known)),
            field=field,
            value=str(file),
        )
    return path


def save_figure(fig: Figure, file: str | Path, *, dpi: int = 120) -> Path:
    """Write a figure to ``file`` (format from the suffix, PNG usually).

    Raises
    ------
    InputError
        If the suffix is not a format matplotlib writes (:func:`figure_path`), or
        the file cannot be written (missing directory, permissions).
    """
    path = figure_path(file)
    try:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
    except OSError as err:
        raise InputError(
            f"cannot write the figure: {err.strerror}", field="file", value=str(path)
        ) from None
    return path
