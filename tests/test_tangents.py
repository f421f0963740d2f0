"""Tests of uavoid.guidance.tangents: tangent cones and the maneuvering times of Eqs. 28-32."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from uavoid.angles import wrap_pi
from uavoid.errors import InputError
from uavoid.guidance.tangents import (
    maneuver_paths,
    maneuver_times,
    tangent_cone,
    tangent_half_angle,
    travel_arc,
)

coord = st.floats(-1e4, 1e4, allow_nan=False)
point = st.tuples(coord, coord)
radius = st.floats(1.0, 3e3, allow_nan=False)


def test_half_angle_hand_values() -> None:
    th = tangent_half_angle([2.0, math.sqrt(2.0), 1.0, 0.5, 0.0], 1.0)
    np.testing.assert_allclose(
        th, [math.pi / 6, math.pi / 4, math.pi / 2, math.pi / 2, math.pi / 2]
    )
    assert tangent_half_angle(5.0, 0.0) == 0.0


def test_cone_hand_case() -> None:
    # unit circle 2 m north of the origin: bearing 90 deg, tangents at 120 and 60 deg
    c = tangent_cone([0.0, 0.0], [0.0, 2.0], 1.0)
    assert c.bearing == pytest.approx(math.pi / 2)
    assert c.left_heading == pytest.approx(math.radians(120.0))
    assert c.right_heading == pytest.approx(math.radians(60.0))
    assert c.length == pytest.approx(math.sqrt(3.0))
    np.testing.assert_allclose(c.left_point, [-math.sqrt(3.0) / 2, 1.5])
    np.testing.assert_allclose(c.right_point, [math.sqrt(3.0) / 2, 1.5])


@settings(max_examples=150, deadline=None)
@given(point, point, radius)
def test_tangent_points_touch_the_circle(x: tuple, o: tuple, r: float) -> None:
    c = tangent_cone(x, o, r)
    assume(float(c.distance) > 1.01 * r)
    xa, oa = np.asarray(x), np.asarray(o)
    for w, angle, heading in (
        (c.left_point, c.left_contact_angle, c.left_heading),
        (c.right_point, c.right_contact_angle, c.right_heading),
    ):
        radial = w - oa
        assert np.hypot(*radial) == pytest.approx(r, rel=1e-7, abs=1e-6)
        # the tangent segment is square to the radius at the tangent point
        seg = w - xa
        assert abs(np.dot(seg, radial)) <= 1e-6 * (np.hypot(*seg) + 1.0) * r
        # contact angle is the polar angle of the point, heading the direction of the segment
        assert abs(wrap_pi(math.atan2(radial[1], radial[0]) - angle)) < 1e-6
        assert abs(wrap_pi(math.atan2(seg[1], seg[0]) - heading)) < 1e-6
    # the left tangent is counter-clockwise of the bearing
    assert c.left_heading - c.bearing == pytest.approx(c.bearing - c.right_heading)


def test_inside_and_coincident_are_finite() -> None:
    c = tangent_cone([[0.5, 0.0], [0.0, 0.0]], [[0.0, 0.0], [0.0, 0.0]], 1.0)
    np.testing.assert_array_equal(c.half_angle, np.pi / 2)
    np.testing.assert_array_equal(c.length, 0.0)
    np.testing.assert_array_equal(c.left_point, [[0.5, 0.0], [0.0, 0.0]])
    p = maneuver_paths([[0.5, 0.0], [0.0, 0.0]], [10.0, 0.0], [0.0, 0.0], 1.0)
    for a in (p.left_length, p.right_length, p.left_heading, p.right_heading):
        assert np.all(np.isfinite(a))
    # a goal inside the circle too
    p = maneuver_paths([-5.0, 0.0], [0.2, 0.0], [0.0, 0.0], 1.0)
    assert np.isfinite(p.left_length) and np.isfinite(p.right_length)


def test_bad_shapes() -> None:
    with pytest.raises(InputError, match="point"):
        tangent_cone([1.0, 2.0, 3.0], [0.0, 0.0], 1.0)
    with pytest.raises(InputError, match="center"):
        tangent_cone([1.0, 2.0], 0.0, 1.0)


def test_travel_arc() -> None:
    q = math.pi / 2
    np.testing.assert_allclose(travel_arc(0.0, q, [False, True]), [q, 3 * q])
    np.testing.assert_allclose(travel_arc(3 * math.pi, -math.pi, [False, True]), [0.0, 0.0])
    # a zero arc just below 0 by rounding is 0, not a full turn
    assert travel_arc(1.0, 1.0 + 1e-13, True) == 0.0
    assert travel_arc(1.0, 1.0 - 1e-13, False) == 0.0


def test_symmetric_placement_gives_equal_times() -> None:
    # aircraft and goal 2 Rp either side of the obstacle: tangent sqrt(3) Rp, arc 60 deg, tangent
    rp, v = 1000.0, 100.0
    tl, tr = maneuver_times([0.0, -2 * rp], [0.0, 2 * rp], [0.0, 0.0], rp, v)
    expected = (2 * math.sqrt(3.0) * rp + rp * math.pi / 3) / v
    assert tl == pytest.approx(expected) and tr == pytest.approx(expected)
    # unequal distances, still symmetric about the line: still equal
    tl, tr = maneuver_times([0.0, -7 * rp], [0.0, 3 * rp], [0.0, 0.0], rp, v)
    assert tl == pytest.approx(tr, rel=1e-12)


def test_offset_obstacle_hand_case() -> None:
    # heading north, obstacle 0.5 Rp east of the line: left is shorter, by a computed amount
    rp = 1.0
    x, g, o = np.array([0.0, -4.0]), np.array([0.0, 4.0]), np.array([0.5, 0.0])
    p = maneuver_paths(x, g, o, rp)
    assert p.left_length < p.right_length
    # independent: the shortest path round the disc = both tangents + Rp (gamma - a_X - a_G)
    dx, dg = np.hypot(*(x - o)), np.hypot(*(g - o))
    gamma = math.acos(np.dot(x - o, g - o) / (dx * dg))
    short = (
        math.sqrt(dx**2 - 1) + math.sqrt(dg**2 - 1) + gamma - math.acos(1 / dx) - math.acos(1 / dg)
    )
    long_arc = 2 * math.pi - gamma - math.acos(1 / dx) - math.acos(1 / dg)
    assert p.left_length == pytest.approx(short)
    assert p.right_length == pytest.approx(math.sqrt(dx**2 - 1) + math.sqrt(dg**2 - 1) + long_arc)
    np.testing.assert_allclose(maneuver_times(x, g, o, rp, 2.0), (short / 2.0, p.right_length / 2))


def test_goal_on_the_tangent_line() -> None:
    # goal straight along the left tangent, beyond the tangent point: arc 0, path = straight line
    c = tangent_cone([0.0, 0.0], [0.0, 2.0], 1.0)
    g = c.left_point * 3.0
    p = maneuver_paths([0.0, 0.0], g, [0.0, 2.0], 1.0)
    assert p.left_arc == pytest.approx(0.0, abs=1e-7)
    assert p.left_length == pytest.approx(np.hypot(*g))


def test_zero_speed_gives_inf() -> None:
    tl, tr = maneuver_times([0.0, -4.0], [0.0, 4.0], [0.0, 0.0], 1.0, [0.0, 1.0])
    assert tl.tolist()[0] == math.inf and tr.tolist()[0] == math.inf
    assert np.isfinite(tl[1]) and np.isfinite(tr[1])


@settings(max_examples=150, deadline=None)
@given(point, point, point, radius, st.floats(-math.pi, math.pi), point)
def test_invariance_and_mirror(
    x: tuple, g: tuple, o: tuple, r: float, phi: float, shift: tuple
) -> None:
    x_, g_, o_ = (np.asarray(a) for a in (x, g, o))
    assume(np.hypot(*(x_ - o_)) > 1.01 * r and np.hypot(*(g_ - o_)) > 1.01 * r)
    # not on one ray from the centre, where the clockwise sweep jumps between 0 and 2 pi
    ox, og = x_ - o_, g_ - o_
    assume(abs(math.atan2(ox[0] * og[1] - ox[1] * og[0], np.dot(ox, og))) > 1e-6)
    p = maneuver_paths(x_, g_, o_, r)
    # rigid motion leaves lengths unchanged
    rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    s = np.asarray(shift)
    q = maneuver_paths(rot @ x_ + s, rot @ g_ + s, rot @ o_ + s, r)
    tol = 1e-6 * (float(p.left_length + p.right_length) + r)
    assert abs(q.left_length - p.left_length) < tol
    assert abs(q.right_length - p.right_length) < tol
    assert abs(wrap_pi(q.left_heading - p.left_heading - phi)) < 1e-6
    # a reflection swaps left and right
    flip = np.array([1.0, -1.0])
    m = maneuver_paths(x_ * flip, g_ * flip, o_ * flip, r)
    assert abs(m.left_length - p.right_length) < tol
    assert abs(m.right_length - p.left_length) < tol
    # the arcs add up to a full turn less both cones; a path that goes round (arc >= 0) is
    # no shorter than the straight line
    cones = math.acos(r / np.hypot(*ox)) + math.acos(r / np.hypot(*og))
    assert p.left_arc + p.right_arc == pytest.approx(2 * math.pi - 2 * cones)
    for arc, length in ((p.left_arc, p.left_length), (p.right_arc, p.right_length)):
        if arc >= 0.0:
            assert length >= np.hypot(*(g_ - x_)) - tol


@settings(max_examples=150, deadline=None)
@given(point, point, radius, st.floats(0.0, 1.0), st.floats(-0.99, 0.99))
def test_faster_side_is_the_geodesic_round_a_blocking_disc(
    x: tuple, g: tuple, r: float, along: float, across: float
) -> None:
    x_, g_ = np.asarray(x), np.asarray(g)
    seg = g_ - x_
    n = np.hypot(*seg)
    assume(n > 1e-3)
    # an obstacle blocking the straight line: near a point of it, less than r off it
    o_ = x_ + along * seg + across * r * np.array([-seg[1], seg[0]]) / n
    dx, dg = np.hypot(*(x_ - o_)), np.hypot(*(g_ - o_))
    assume(dx > 1.01 * r and dg > 1.01 * r)
    gamma = math.acos(np.clip(np.dot(x_ - o_, g_ - o_) / (dx * dg), -1.0, 1.0))
    geodesic = (
        math.sqrt(dx**2 - r**2)
        + math.sqrt(dg**2 - r**2)
        + r * (gamma - math.acos(r / dx) - math.acos(r / dg))
    )
    p = maneuver_paths(x_, g_, o_, r)
    assert min(p.left_length, p.right_length) == pytest.approx(geodesic, rel=1e-7, abs=1e-6)
    # the other side goes the long way round: the two arcs add up to a full turn less both cones
    both = p.left_arc + p.right_arc
    assert both == pytest.approx(2 * math.pi - 2 * math.acos(r / dx) - 2 * math.acos(r / dg))


def test_aircraft_past_the_exit_point_gets_a_negative_arc() -> None:
    # unit circle, goal 20 north; the aircraft east of the circle and already north of the goal's
    # east tangent point: the straight line to the goal passes east of the circle
    x = 1.2 * np.array([math.cos(math.radians(10.0)), math.sin(math.radians(10.0))])
    g = np.array([0.0, 20.0])
    p = maneuver_paths(x, g, [0.0, 0.0], 1.0)
    cones = math.acos(1 / 1.2) + math.acos(1 / 20.0)
    assert p.right_arc == pytest.approx(2 * math.pi - math.radians(280.0) - cones)
    assert p.right_arc < 0.0  # not wrapped to nearly a full turn
    assert p.left_arc == pytest.approx(math.radians(280.0) - cones)
    direct = np.hypot(*(g - x))
    assert p.right_length == pytest.approx(direct, rel=0.01)
    assert p.right_length < p.left_length
