"""Units: SI inside, units only at the edges.

Named constants give the size of each unit in SI (``6000 * FT`` is metres).
:func:`parse_quantity` reads quantities as files and the command line write
them ("6000 ft", "337 ft/s", "3 deg/s", "0.66nmi", "3.37 ft/s^2"); a bare
number is SI. :func:`to_unit` converts an SI value for display.

Angles are a dimension of their own here, so that "3 deg/s" is a turn rate
and not a frequency; radians are the SI unit of angle.
"""

from __future__ import annotations

import math
import re
from typing import Final

import numpy as np

from uavoid.errors import UnitError

__all__ = [
    "DEG",
    "DIMENSIONS",
    "FPM",
    "FT",
    "G0",
    "HOUR",
    "KT",
    "MINUTE",
    "NMI",
    "parse_quantity",
    "to_unit",
    "unit_factor",
]

FT: Final = 0.3048
"""One international foot in metres."""
NMI: Final = 1852.0
"""One nautical mile in metres."""
MINUTE: Final = 60.0
HOUR: Final = 3600.0
KT: Final = NMI / HOUR
"""One knot in metres per second."""
FPM: Final = FT / MINUTE
"""One foot per minute in metres per second."""
DEG: Final = math.pi / 180.0
"""One degree in radians."""
G0: Final = 9.80665
"""Standard gravity in metres per second squared."""

# dimension vectors: (length, time, angle) exponents
_Dim = tuple[int, int, int]
DIMENSIONS: Final[dict[str, _Dim]] = {
    "dimensionless": (0, 0, 0),
    "length": (1, 0, 0),
    "time": (0, 1, 0),
    "speed": (1, -1, 0),
    "acceleration": (1, -2, 0),
    "angle": (0, 0, 1),
    "angular_rate": (0, -1, 1),
    "vertical_speed": (1, -1, 0),
}

_SI_NAME: Final[dict[str, str]] = {
    "dimensionless": "",
    "length": "m",
    "time": "s",
    "speed": "m/s",
    "acceleration": "m/s^2",
    "angle": "rad",
    "angular_rate": "rad/s",
    "vertical_speed": "m/s",
}

# base units: name -> (factor to SI, dimension)
_BASE: Final[dict[str, tuple[float, _Dim]]] = {
    "m": (1.0, (1, 0, 0)),
    "meter": (1.0, (1, 0, 0)),
    "meters": (1.0, (1, 0, 0)),
    "metre": (1.0, (1, 0, 0)),
    "metres": (1.0, (1, 0, 0)),
    "km": (1000.0, (1, 0, 0)),
    "cm": (0.01, (1, 0, 0)),
    "mm": (0.001, (1, 0, 0)),
    "ft": (FT, (1, 0, 0)),
    "feet": (FT, (1, 0, 0)),
    "foot": (FT, (1, 0, 0)),
    "nmi": (NMI, (1, 0, 0)),
    "nm": (NMI, (1, 0, 0)),
    "s": (1.0, (0, 1, 0)),
    "sec": (1.0, (0, 1, 0)),
    "second": (1.0, (0, 1, 0)),
    "seconds": (1.0, (0, 1, 0)),
    "ms": (0.001, (0, 1, 0)),
    "min": (MINUTE, (0, 1, 0)),
    "h": (HOUR, (0, 1, 0)),
    "hr": (HOUR, (0, 1, 0)),
    "kt": (KT, (1, -1, 0)),
    "kts": (KT, (1, -1, 0)),
    "kn": (KT, (1, -1, 0)),
    "knot": (KT, (1, -1, 0)),
    "knots": (KT, (1, -1, 0)),
    "fpm": (FPM, (1, -1, 0)),
    "mps": (1.0, (1, -1, 0)),
    "g": (G0, (1, -2, 0)),
    "rad": (1.0, (0, 0, 1)),
    "deg": (DEG, (0, 0, 1)),
    "degree": (DEG, (0, 0, 1)),
    "degrees": (DEG, (0, 0, 1)),
}

_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_QUANTITY_RE: Final = re.compile(rf"^\s*({_NUMBER})\s*(.*?)\s*$")
_TOKEN_RE: Final = re.compile(r"^([A-Za-z]+)(?:\^([+-]?\d+)|(\d))?$")


def _parse_unit(expr: str) -> tuple[float, _Dim]:
    """Factor to SI and dimension of a unit expression such as ``ft/s^2``."""
    text = expr.strip().strip("[]").strip()
    if text in ("", "unitless", "none", "1"):
        return 1.0, (0, 0, 0)
    factor = 1.0
    dim = [0, 0, 0]
    # split into numerator and denominators: "a*b/c/d" or "a.b/c"
    parts = re.split(r"\s*(/)\s*", text)
    sign = 1
    for part in parts:
        if part == "/":
            sign = -1
            continue
        for token in re.split(r"\s*[*·.]\s*|\s+", part):
            if not token:
                continue
            match = _TOKEN_RE.match(token)
            if match is None or match.group(1).lower() not in _BASE:
                raise UnitError(f"unknown unit {token!r} in {expr!r}")
            base_factor, base_dim = _BASE[match.group(1).lower()]
            power = int(match.group(2) or match.group(3) or 1) * sign
            factor *= base_factor**power
            for k in range(3):
                dim[k] += base_dim[k] * power
        sign = 1
    return factor, (dim[0], dim[1], dim[2])


def _wrong_kind(unit: str, kind: str) -> str:
    what = "dimensionless" if kind == "dimensionless" else f"a {kind.replace('_', ' ')}"
    return f"unit {unit!r} is not {what}"


def unit_factor(unit: str, kind: str) -> float:
    """Size of ``unit`` in SI, checked against the dimension ``kind``.

    Parameters
    ----------
    unit : str
        A unit expression ("ft", "kt", "ft/s^2", "deg/s", "[nmi]").
    kind : str
        One of :data:`DIMENSIONS`.

    Returns
    -------
    float
        The value in SI of one ``unit``.

    Raises
    ------
    UnitError
        If the unit is unknown or not of dimension ``kind``.

    Examples
    --------
    >>> unit_factor("kt", "speed")
    0.5144444444444445
    """
    if kind not in DIMENSIONS:
        raise UnitError(f"unknown dimension {kind!r}", field="kind", value=kind)
    factor, dim = _parse_unit(unit)
    if dim != DIMENSIONS[kind]:
        raise UnitError(_wrong_kind(unit, kind))
    return factor


def parse_quantity(value: object, kind: str, *, field: str = "value") -> float:
    """Read one quantity, with or without a unit, and return it in SI.

    Parameters
    ----------
    value : str or float or int
        "6000 ft", "337 ft/s", "3 deg/s", "0.66nmi", "180s", or a bare number
        (taken as SI: metres, seconds, radians...).
    kind : str
        The expected dimension, one of :data:`DIMENSIONS`.
    field : str
        Name of the field, used in error messages.

    Returns
    -------
    float
        The value in SI units. Always finite.

    Raises
    ------
    UnitError
        For an unknown unit, a unit of the wrong dimension, text that is not a
        number, or a value that is NaN or infinite.

    Examples
    --------
    >>> round(parse_quantity("6000 ft", "length"), 9)
    1828.8
    >>> round(parse_quantity("3 deg/s", "angular_rate"), 6)
    0.05236
    >>> parse_quantity(12.5, "speed")
    12.5
    >>> parse_quantity("3 s", "length", field="radius")
    Traceback (most recent call last):
    ...
    uavoid.errors.UnitError: radius = '3 s': unit 's' is not a length
    """
    if isinstance(value, bool):
        raise UnitError("expected a quantity, got a boolean", field=field, value=value)
    if isinstance(value, int | float | np.floating | np.integer):
        number = float(value)
        factor = 1.0
        if kind not in DIMENSIONS:
            raise UnitError(f"unknown dimension {kind!r}", field="kind", value=kind)
    elif isinstance(value, str):
        match = _QUANTITY_RE.match(value)
        if match is None:
            raise UnitError("not a number with an optional unit", field=field, value=value)
        number = float(match.group(1))
        if kind not in DIMENSIONS:
            raise UnitError(f"unknown dimension {kind!r}", field="kind", value=kind)
        try:
            factor = unit_factor(match.group(2), kind) if match.group(2) else 1.0
        except UnitError as err:
            raise UnitError(err.message, field=field, value=value) from None
    else:
        raise UnitError(
            f"expected a number or a string with a unit, got {type(value).__name__}",
            field=field,
            value=value,
        )
    result = number * factor
    if not math.isfinite(result):
        raise UnitError("must be finite", field=field, value=value)
    return result


def to_unit(value_si: float | np.ndarray, unit: str, kind: str | None = None) -> np.ndarray | float:
    """Convert an SI value (or array) to ``unit`` for display.

    Examples
    --------
    >>> round(to_unit(1852.0, "nmi"), 9)
    1.0
    """
    factor, dim = _parse_unit(unit)
    if kind is not None and dim != DIMENSIONS[kind]:
        raise UnitError(_wrong_kind(unit, kind))
    return value_si / factor


def si_unit_name(kind: str) -> str:
    """The name of the SI unit of a dimension ("m/s" for "speed")."""
    return _SI_NAME[kind]
