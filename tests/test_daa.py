"""Tests of uavoid.io.daa: the DAIDALUS .daa / .xyz reader."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from uavoid.conflict.do365 import horizontal_metrics
from uavoid.errors import DaaFormatError, InputError
from uavoid.io.daa import EARTH_RADIUS, parse_daa, read_daa, uncertainty
from uavoid.units import DEG, FPM, FT, KT, NMI

SCENARIOS = Path(__file__).resolve().parents[2] / "shared" / "daidalus" / "Scenarios"


def test_h1_structure() -> None:
    enc = read_daa(SCENARIOS / "H1.daa")
    assert enc.geodetic and enc.names == ("Ownship", "Intruder")
    assert (enc.n_rows, enc.n_steps) == (460, 230)
    np.testing.assert_array_equal(enc.time, np.arange(230.0))
    np.testing.assert_array_equal(enc.ownship, np.arange(0, 460, 2))
    np.testing.assert_array_equal(enc.aircraft, np.tile([0, 1], 230))
    np.testing.assert_array_equal(enc.step, np.repeat(np.arange(230), 2))
    assert enc.line[0] == 3 and enc.units["lat"] == "[deg]" and enc.units["NAME"] == "unitless"
    # the ownship is the origin of its own tangent plane
    np.testing.assert_array_equal(enc.position[enc.ownship, :2], 0.0)
    np.testing.assert_allclose(enc.position[:, 2], 17000.0 * FT)
    # its projected velocity is its own (200 kt north) to (1 km / R)^2 / 6 = 4.4e-9
    want = np.broadcast_to([0.0, 200.0 * KT, 0.0], (230, 3))
    np.testing.assert_allclose(enc.velocity[enc.ownship], want, rtol=5e-9)
    np.testing.assert_allclose(enc.local_velocity[1], [0.0, -600.0 * KT, 0.0], atol=1e-12)
    assert enc.latitude is not None and enc.latitude[0] == pytest.approx(33.8149396 * DEG)
    own, traffic = enc.traffic_rows()
    np.testing.assert_array_equal(own, np.arange(0, 460, 2))
    np.testing.assert_array_equal(traffic, np.arange(1, 460, 2))


def test_h1_projection_of_the_intruder() -> None:
    """The projected velocity is a 10 s forward difference along the great circle."""
    enc = read_daa(SCENARIOS / "H1.daa")
    # 44.55 nmi north at t = 0, flying south along its meridian at 600 kt
    north = enc.position[1, 1]
    assert north / NMI == pytest.approx(44.554, abs=1e-3)
    arc = math.asin(north / EARTH_RADIUS)
    step = 600.0 * KT * 10.0 / EARTH_RADIUS
    expected = EARTH_RADIUS * (math.sin(arc - step) - math.sin(arc)) / 10.0
    assert enc.velocity[1, 1] == pytest.approx(expected, rel=1e-7)
    assert enc.velocity[1, 1] != pytest.approx(-600.0 * KT * math.cos(arc), rel=1e-6)


def test_xyz_is_read_directly() -> None:
    enc = read_daa(SCENARIOS / "H0_0_120.xyz")
    assert not enc.geodetic and enc.latitude is None and enc.longitude is None
    assert (enc.n_rows, enc.n_steps) == (242, 121)
    np.testing.assert_allclose(enc.position[0], [-3.333333 * NMI, 0.0, 15000.0 * FT])
    np.testing.assert_allclose(enc.velocity[0], [120.0 * KT, 0.0, 0.0], atol=1e-12)  # trk 90
    np.testing.assert_allclose(enc.velocity[1], [-180.0 * KT, 0.0, 0.0], atol=1e-12)  # trk 270
    assert enc.extras["heading"][0] == pytest.approx(90.0 * DEG)
    assert enc.extras["alerter"][0] == 1.0 and enc.units["alerter"] == "[none]"


def test_xyz_agrees_with_daa_of_the_same_encounter() -> None:
    """H0_0_120.daa is H0_0_120.xyz placed on the globe around (40.67 N, 74.04 W)."""
    xyz = read_daa(SCENARIOS / "H0_0_120.xyz")
    daa = read_daa(SCENARIOS / "H0_0_120.daa")
    np.testing.assert_array_equal(xyz.time, daa.time)
    mx = horizontal_metrics(*(a[:, :2] for a in xyz.relative()[2:]))
    md = horizontal_metrics(*(a[:, :2] for a in daa.relative()[2:]))
    # the .daa was rounded to 1e-6 deg (0.1 m) and projected about another point
    np.testing.assert_allclose(md.separation, mx.separation, rtol=1e-4, atol=1.0)
    np.testing.assert_allclose(md.relative_speed, mx.relative_speed, rtol=1e-4)
    np.testing.assert_allclose(md.tcpa, mx.tcpa, rtol=1e-3, atol=0.05)
    np.testing.assert_allclose(md.dcpa, mx.dcpa, rtol=1e-3, atol=2.0)


def test_sum_file_extra_columns() -> None:
    enc = read_daa(SCENARIOS / "H1_SUM.daa")
    assert enc.names == ("Ownship", "Intruder_1")
    assert (enc.n_rows, enc.n_steps) == (433, 230)
    assert enc.traffic_rows()[1].size == 203  # the intruder appears at t = 27 s
    assert set(enc.extras) >= {"alerter", "s_EW_std", "v_EW_std", "vz_std"}
    assert enc.extras["s_EW_std"][0] == pytest.approx(0.02024838012959 * NMI)  # [nmi] -> m
    assert enc.extras["v_EW_std"][0] == pytest.approx(0.00067494600432 * NMI)  # [nmi/s] -> m/s
    assert enc.units["v_EW_std"] == "[nmi/s]"


def test_uncertainty_columns() -> None:
    std = uncertainty(read_daa(SCENARIOS / "H1_SUM.daa"))
    assert std is not None and std.shape == (433, 8)
    assert std[0, 0] == pytest.approx(0.02024838012959 * NMI)
    assert uncertainty(read_daa(SCENARIOS / "H1.daa")) is None
    head = "NAME sx sy sz vx vy vz time S_EW_STD s_EN_std\n"
    # (any case; a missing column is 0; the east-north one is a signed root)
    enc = parse_daa(head + "own 0 0 0 1 0 0 0 10 -3\nx 9 9 0 0 1 0 0 20 -4\n")
    std = uncertainty(enc)
    assert std is not None
    np.testing.assert_array_equal(std[:, :3], [[10.0, 0.0, -3.0], [20.0, 0.0, -4.0]])
    for row, field, needle in (
        ("x 9 9 0 0 1 0 0 -20 0", "S_EW_STD", "must be >= 0"),
        ("x 9 9 0 0 1 0 0 nan 0", "S_EW_STD", "must be finite"),
        ("x 9 9 0 0 1 0 0 20 -1e9", "s_EN_std", r"at most 1e\+08"),
    ):
        with pytest.raises(DaaFormatError, match=needle) as err:
            uncertainty(parse_daa(head + "own 0 0 0 1 0 0 0 10 0\n" + row + "\n", source="u.xyz"))
        assert (err.value.field, err.value.line) == (field, 3)


def test_wind_file_velocities_are_ground_referenced() -> None:
    """C1_0_120_W.daa: wind only in a comment; trk/gs are ground, heading/airspeed air."""
    enc = read_daa(SCENARIOS / "C1_0_120_W.daa")
    assert enc.parameters == {}
    own = enc.ownship
    air = enc.extras["airspeed"][own, None] * np.stack(
        [np.sin(enc.extras["heading"][own]), np.cos(enc.extras["heading"][own])], axis=-1
    )
    wind = 40.0 * KT * np.array([math.sin(350.0 * DEG), math.cos(350.0 * DEG)])  # TO 350 deg
    np.testing.assert_allclose(air + wind, enc.local_velocity[own, :2], atol=1e-5 * KT)


def test_parameters_separators_aliases_and_repeats() -> None:
    text = """# a comment
    lookahead_time = 180.0 [s]
    wind_norm = 40 [kn]

    Aircraft,LATITUDE   Longitude,Altitude  Track GroundSpeed hdot CLOCK
    own, 0.0, 0.0, 1000, 0, 100, 0, 0
    intruder  0.1  0.0  1000  180  100  0  0
    intruder  0.1  0.0  1000  180  100  0  5.0,
    own       0.0  0.0  1000  0  100  0  5.0
    """
    enc = parse_daa(text, source="mem.daa")
    assert enc.parameters == {"lookahead_time": "180.0 [s]", "wind_norm": "40 [kn]"}
    assert enc.names == ("own", "intruder") and enc.units == {}
    np.testing.assert_array_equal(enc.aircraft, [0, 1, 1, 0])
    np.testing.assert_array_equal(enc.ownship, [0, 2])  # the first listed at each time
    np.testing.assert_array_equal(enc.time, [0.0, 5.0])
    np.testing.assert_allclose(enc.position[:, 2], 1000 * FT)  # default [ft]
    assert enc.position[1, 1] == pytest.approx(EARTH_RADIUS * math.sin(0.1 * DEG))  # deg
    np.testing.assert_allclose(enc.local_velocity[1], [0.0, -100 * KT, 0.0], atol=1e-9)


def test_rows_listed_per_aircraft_with_repeated_names() -> None:
    """Times increase per aircraft; a file may list one aircraft after the other."""
    text = """name sx sy sz vx vy vz time
    own 0 0 0 100 0 0 0
    "   1 0 0 100 0 0 1
    "   2 0 0 100 0 0 2
    intruder 10 1 0 -100 0 0 1
    "        9  1 0 -100 0 0 2
    """
    enc = parse_daa(text)
    np.testing.assert_array_equal(enc.time, [0.0, 1.0, 2.0])
    np.testing.assert_array_equal(enc.aircraft, [0, 0, 1, 0, 1])
    np.testing.assert_array_equal(enc.step, [0, 1, 1, 2, 2])
    np.testing.assert_array_equal(enc.ownship, [0, 1, 3])
    np.testing.assert_array_equal(enc.line, [2, 3, 5, 4, 6])
    np.testing.assert_allclose(enc.position[:, 0] / NMI, [0, 1, 10, 2, 9])


def test_units_row_with_spaces_inside_brackets() -> None:
    enc = parse_daa(
        "name, sx, sy, sz, vx, vy, vz\n[none], [m], [km], [m], [m / s], [ft/s], [m/s]\n"
        "a, 1, 2, 3, 4, 5, 6\n"
    )
    np.testing.assert_allclose(enc.position[0], [1.0, 2000.0, 3.0])
    np.testing.assert_allclose(enc.velocity[0], [4.0, 5.0 * FT, 6.0])


def test_default_units_and_no_time_column() -> None:
    enc = parse_daa("name sx sy sz vx vy vz\na 1 2 100 10 0 60\nb 0 0 0 0 0 0\n")
    assert enc.n_steps == 1 and enc.time.tolist() == [0.0]
    np.testing.assert_allclose(enc.position[0], [NMI, 2 * NMI, 100 * FT])
    np.testing.assert_allclose(enc.velocity[0], [10 * KT, 0.0, 60 * FPM])


HEADER = "NAME sx sy sz vx vy vz time\n[none] [nmi] [nmi] [ft] [knot] [knot] [fpm] [s]\n"
GOOD = "own 0 0 0 100 0 0 0\n"


@pytest.mark.parametrize(
    ("text", "message", "field", "line"),
    [
        (HEADER + GOOD + "intruder 1 0 0 100 0\n", "expected 8 values, got 6", None, 4),
        ("NAME sx sy sz vx vy time\n" + "own 0 0 0 1 0 0\n", "missing", "vs", 1),
        ("NAME sz vx vy vz time\nown 0 1 0 0 0\n", "missing", "sx", 1),
        ("name sx sy sz trk vs\na 0 0 0 0 0\n", "missing", "gs", 1),
        (HEADER.replace("[knot] [knot]", "[knot] [parsec]") + GOOD, "unknown unit", "vy", 2),
        (HEADER.replace("[ft]", "[s]") + GOOD, "not a length", "sz", 2),
        (
            HEADER.replace("[s]", "[s] [furlong]").replace("time", "time x")
            + "o 0 0 0 0 0 0 0 1\n",
            "unknown unit",
            "x",
            2,
        ),
        (HEADER + "own 0 0 nan 100 0 0 0\n", "finite", "sz", 3),
        (HEADER + "own 0 0 inf 100 0 0 0\n", "finite", "sz", 3),
        (HEADER + "own 0 0 1..2 100 0 0 0\n", "not a number", "sz", 3),
        ("name sx sy sz trk gs vs\na 0 0 0 0 -5 0\n", "ground speed", "gs", 2),
        (
            HEADER + GOOD + "own 0 0 0 100 0 0 1\n" + "own 0 0 0 100 0 0 0.5\n",
            "backwards",
            "time",
            5,
        ),
        (
            HEADER + GOOD + "b 0 0 0 100 0 0 1\n" + "own 0 0 0 100 0 0 1\n" + '" 0 0 0 1 0 0 0.5\n',
            "backwards",
            "time",
            6,
        ),
        (HEADER + GOOD + "own 0 0 0 100 0 0 0\n", "twice", "NAME", 4),
        (HEADER + '" 0 0 0 100 0 0 0\n', "repeat", "NAME", 3),
        ("# only a comment\n", "no header", None, None),
        (HEADER, "no aircraft", None, 1),
        ("= 3\n" + HEADER + GOOD, "parameter", None, 1),
        ("name lat lon alt sx sy sz vx vy vz\n", "both", None, 1),
        ("NAME sx sy sz vx vy vz time\n[none] [nmi]\n" + GOOD, "units row", None, 2),
        (
            "NAME sx sy sz vx vy vz time\n[none] nmi [nmi] [ft] [kt] [kt] [fpm] [s]\n" + GOOD,
            "brackets",
            "sx",
            2,
        ),
        ("name lat lon alt vx vy vz\na 91 0 0 0 0 0\n", "latitude", "lat", 2),
        # (absurd values: squares overflowed and a number came out)
        ("name sx sy sz trk gs vs\na 0 0 0 0 1e300 0\n", "beyond 1e\\+04 m/s", "gs", 2),
        ("name lat lon alt vx vy vz\na 0 0 1e300 0 0 0\n", "beyond 1e\\+08 m", "alt", 2),
        ("name sx SX sy sz vx vy vz\n", "twice", "SX", 1),
    ],
)
def test_errors(text: str, message: str, field: str | None, line: int | None) -> None:
    with pytest.raises(DaaFormatError, match=message) as info:
        parse_daa(text, source="bad.daa")
    err = info.value
    assert isinstance(err, InputError) and isinstance(err, ValueError)
    assert err.source == "bad.daa" and err.line == line and err.field == field
    assert str(err).startswith("bad.daa")


def test_error_carries_the_value() -> None:
    with pytest.raises(DaaFormatError) as info:
        parse_daa(HEADER + "own 0 0 abc 100 0 0 0\n", source="x.daa")
    assert info.value.value == "abc"
    assert str(info.value) == "x.daa:3: sz = 'abc': not a number"


def test_missing_file(tmp_path: Path) -> None:
    missing = tmp_path / "nope.daa"
    with pytest.raises(DaaFormatError, match="cannot read") as info:
        read_daa(missing)
    assert info.value.source == str(missing)
