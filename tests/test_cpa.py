"""Tests of uavoid.conflict.cpa: straight-flight closest approach and protected-circle times."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavoid.conflict.cpa import StraightConflict, closest_approach, predict_straight
from uavoid.errors import InputError

coord = st.floats(-1e5, 1e5, allow_nan=False)
# zero or a sensible speed: t_cpa of a 1e-70 m/s closure is ill-conditioned by nature
speed = st.floats(-500.0, 500.0, allow_nan=False).filter(lambda x: x == 0.0 or abs(x) > 1e-3)
vec = st.tuples(coord, coord)
vel = st.tuples(speed, speed)


def test_head_on_offset() -> None:
    t, d = closest_approach([1000.0, 30.0], [-100.0, 0.0])
    assert isinstance(t, float | np.floating) and np.ndim(t) == 0
    assert t == 10.0 and d == 30.0


def test_batch_shapes_and_broadcasting() -> None:
    rel_pos = np.broadcast_to([1000.0, 0.0], (4, 3, 2))
    t, d = closest_approach(rel_pos, [-10.0, 0.0])  # one velocity for every pair
    assert t.shape == (4, 3) and d.shape == (4, 3)
    np.testing.assert_array_equal(t, 100.0)
    np.testing.assert_array_equal(d, 0.0)


def test_zero_relative_velocity() -> None:
    t, d = closest_approach([[3.0, 4.0], [0.0, 0.0]], [[0.0, 0.0], [0.0, 0.0]])
    np.testing.assert_array_equal(t, [0.0, 0.0])
    np.testing.assert_array_equal(d, [5.0, 0.0])
    assert not np.signbit(t).any()


def test_diverging_gives_negative_tcpa() -> None:
    t, d = closest_approach([1000.0, 0.0], [50.0, 0.0])
    assert t == -20.0 and d == 0.0


def test_bad_shapes() -> None:
    with pytest.raises(InputError, match="rel_pos"):
        closest_approach([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
    with pytest.raises(InputError, match="rel_vel"):
        closest_approach(np.zeros((3, 2)), np.zeros((4, 2)))
    with pytest.raises(InputError, match="rel_pos"):
        closest_approach(1.0, [1.0, 2.0])


@settings(max_examples=200, deadline=None)
@given(vec, vel)
def test_cpa_is_the_minimum_over_time(p: tuple[float, float], v: tuple[float, float]) -> None:
    t, d = closest_approach(p, v)
    s, w = np.array(p), np.array(v)
    assert math.isfinite(t) and d >= 0.0
    assert d <= np.linalg.norm(s) + 1e-9 * (1 + np.linalg.norm(s))
    dt = np.linspace(-50.0, 50.0, 101)
    dist = np.linalg.norm(s + w * (t + dt)[:, None], axis=1)
    assert d <= dist.min() * (1 + 1e-9) + 1e-6


@settings(max_examples=100, deadline=None)
@given(vec, vel, st.floats(-math.pi, math.pi), vec)
def test_rotation_symmetry_invariance(
    p: tuple[float, float], v: tuple[float, float], angle: float, shift: tuple[float, float]
) -> None:
    c, s_ = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s_], [s_, c]])
    t0, d0 = closest_approach(p, v)
    t1, d1 = closest_approach(rot @ np.array(p), rot @ np.array(v))
    t2, d2 = closest_approach(-np.array(p), -np.array(v))  # swap ownship and intruder
    # positions given as absolute points: translation does not matter
    own = np.array(shift)
    t3, _ = closest_approach((own + p) - own, np.array(v))
    scale = 1e-7 * (1 + math.hypot(*p))
    assert t1 == pytest.approx(t0, rel=1e-7, abs=1e-7)
    assert d1 == pytest.approx(d0, rel=1e-7, abs=scale)
    assert (t2, d2) == (t0, d0)
    assert t3 == pytest.approx(t0, rel=1e-6, abs=1e-6)


def test_predict_basic_conflict() -> None:
    c = predict_straight([1000.0, 30.0], [-100.0, 0.0], radius=50.0, lookahead=60.0)
    assert isinstance(c, StraightConflict)
    assert c.t_in == pytest.approx(9.6) and c.t_out == pytest.approx(10.4)
    assert bool(c.conflict) and not bool(c.inside)
    assert c.closure_rate == pytest.approx(100.0 * 1000.0 / math.hypot(1000.0, 30.0))
    assert c.time_to_conflict == pytest.approx(9.6)


def test_predict_lookahead_horizon() -> None:
    c = predict_straight([1000.0, 30.0], [-100.0, 0.0], radius=50.0, lookahead=9.0)
    assert not bool(c.conflict)
    assert c.t_min == 9.0 and c.d_min == pytest.approx(math.hypot(100.0, 30.0))
    assert c.time_to_conflict == np.inf


def test_predict_special_cases() -> None:
    rel_pos = [[10.0, 0.0], [100.0, 0.0], [0.0, 0.0], [0.0, 0.0], [30.0, 0.0], [-30.0, 0.0]]
    rel_vel = [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [-1.0, 0.0], [-1.0, 0.0]]
    c = predict_straight(rel_pos, rel_vel, radius=50.0, lookahead=100.0)
    # at rest inside / at rest outside / coincident at rest / coincident moving /
    # inside and closing / inside and diverging
    np.testing.assert_array_equal(c.t_in, [-np.inf, np.inf, -np.inf, -50.0, -20.0, -80.0])
    np.testing.assert_array_equal(c.t_out, [np.inf, np.inf, np.inf, 50.0, 80.0, 20.0])
    np.testing.assert_array_equal(c.inside, [True, False, True, True, True, True])
    np.testing.assert_array_equal(c.conflict, [True, False, True, True, True, True])
    np.testing.assert_array_equal(c.closure_rate, [0.0, 0.0, 0.0, -1.0, 1.0, -1.0])
    np.testing.assert_array_equal(c.d_min, [10.0, 100.0, 0.0, 0.0, 0.0, 30.0])
    np.testing.assert_array_equal(c.time_to_conflict, [0.0, np.inf, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(c.t_cpa, [0.0, 0.0, 0.0, 0.0, 30.0, -30.0])
    assert not np.signbit(c.t_cpa[:4]).any() and not np.signbit(c.closure_rate[:3]).any()


def test_predict_passed_and_missed() -> None:
    # diverging after a past crossing: entry and exit both in the past, no conflict
    c = predict_straight([200.0, 0.0], [10.0, 0.0], radius=50.0)
    assert c.t_in == pytest.approx(-25.0) and c.t_out == pytest.approx(-15.0)
    assert not bool(c.conflict)
    # a miss and a graze (tangent: never strictly inside) are "never" = +inf
    c = predict_straight([[1000.0, 60.0], [1000.0, 50.0]], [-100.0, 0.0], radius=50.0)
    np.testing.assert_array_equal(c.t_in, np.inf)
    np.testing.assert_array_equal(c.t_out, np.inf)
    assert not c.conflict.any()


def test_predict_on_boundary() -> None:
    closing = predict_straight([50.0, 0.0], [-1.0, 0.0], radius=50.0)
    leaving = predict_straight([50.0, 0.0], [1.0, 0.0], radius=50.0)
    assert closing.t_in == 0.0 and bool(closing.conflict) and not bool(closing.inside)
    assert leaving.t_out == 0.0 and not bool(leaving.conflict)


def test_predict_broadcasts_radius_and_lookahead() -> None:
    c = predict_straight([1000.0, 0.0], [-100.0, 0.0], radius=[10.0, 100.0, 2000.0], lookahead=5.0)
    assert c.t_cpa.shape == (3,) and c.conflict.shape == (3,)
    np.testing.assert_array_equal(c.conflict, [False, False, True])


@settings(max_examples=200, deadline=None)
@given(vec, vel, st.floats(1.0, 5e4))
def test_entry_exit_lie_on_circle(p: tuple[float, float], v: tuple[float, float], r: float) -> None:
    c = predict_straight(p, v, r)
    s, w = np.array(p), np.array(v)
    if math.isfinite(c.t_in) and math.isfinite(c.t_out):
        assert c.t_in < c.t_out
        for t in (c.t_in, c.t_out):
            dist = np.linalg.norm(s + w * t)
            assert dist == pytest.approx(r, rel=1e-6, abs=1e-6 * (1 + np.linalg.norm(s)))
        mid = np.linalg.norm(s + w * c.t_cpa)
        assert mid < r
    else:
        assert c.t_out == np.inf
    assert bool(c.inside) == (np.linalg.norm(s) < r)
    assert not (np.isnan(c.t_in) or np.isnan(c.t_out) or np.isnan(c.d_min))


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"radius": -1.0}, "radius"),
        ({"radius": np.inf}, "radius"),
        ({"radius": np.nan}, "radius"),
        ({"radius": 1.0, "lookahead": -1.0}, "lookahead"),
        ({"radius": 1.0, "lookahead": np.nan}, "lookahead"),
    ],
)
def test_predict_rejects_bad_parameters(kwargs: dict[str, float], field: str) -> None:
    with pytest.raises(InputError, match=field):
        predict_straight([1.0, 0.0], [0.0, 1.0], **kwargs)
