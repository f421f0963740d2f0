"""Units parsing: SI inside, units at the edges."""

from __future__ import annotations

import math

import pytest

from uavoid.errors import InputError, UnitError
from uavoid.units import DEG, FT, KT, NMI, parse_quantity, to_unit, unit_factor


@pytest.mark.parametrize(
    ("text", "kind", "expected"),
    [
        ("6000 ft", "length", 6000 * FT),
        ("6000ft", "length", 6000 * FT),
        ("0.66 nmi", "length", 0.66 * NMI),
        ("0.66nmi", "length", 0.66 * NMI),
        ("337 ft/s", "speed", 337 * FT),
        ("200 kt", "speed", 200 * KT),
        ("200 knot", "speed", 200 * KT),
        ("3 deg/s", "angular_rate", 3 * DEG),
        ("0.1 rad/s", "angular_rate", 0.1),
        ("3.37 ft/s^2", "acceleration", 3.37 * FT),
        ("0.5 g", "acceleration", 0.5 * 9.80665),
        ("180s", "time", 180.0),
        ("2 min", "time", 120.0),
        ("-90 deg", "angle", -math.pi / 2),
        ("1e3 m", "length", 1000.0),
        ("1 mm", "length", 0.001),
        ("2.5 cm", "length", 0.025),
        ("50 ms", "time", 0.05),
        ("[ft]", "length", None),
    ],
)
def test_parse(text: str, kind: str, expected: float | None) -> None:
    if expected is None:
        assert unit_factor(text, kind) == FT
    else:
        assert parse_quantity(text, kind) == pytest.approx(expected, rel=1e-12)


def test_bare_number_is_si() -> None:
    assert parse_quantity("12.5", "speed") == 12.5
    assert parse_quantity(7, "length") == 7.0


@pytest.mark.parametrize(
    ("value", "kind", "message"),
    [
        ("3 s", "length", "not a length"),
        ("3 furlong", "length", "unknown unit"),
        ("fast", "speed", "not a number"),
        ("nan ft", "length", "not a number"),
        (float("inf"), "length", "finite"),
        (True, "length", "boolean"),
        ([1, 2], "length", "expected a number"),
    ],
)
def test_errors_name_the_field(value: object, kind: str, message: str) -> None:
    with pytest.raises(UnitError, match=message) as info:
        parse_quantity(value, kind, field="radius")
    assert "radius" in str(info.value)
    assert isinstance(info.value, ValueError)
    assert isinstance(info.value, InputError)


def test_to_unit_round_trip() -> None:
    assert to_unit(parse_quantity("6000 ft", "length"), "ft") == pytest.approx(6000.0)
    with pytest.raises(UnitError):
        to_unit(1.0, "s", "length")
