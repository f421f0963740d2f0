"""Tests of uavoid.conflict.exact: true minima of distance and first entry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from uavoid.conflict.cpa import closest_approach
from uavoid.conflict.exact import ExactConflict, exact_conflict, exact_turning, natural_span
from uavoid.errors import InputError
from uavoid.motion import Composite, CosineTurn, Static, Straight, Turn

V = 100.0
RP = 300.0
OWN_V = np.array([V, 0.0])


def dense(model, own_p, own_v, horizon: float, n: int = 40_001, t0: float = 0.0):
    """Times and distances sampled densely: shapes (n,) and (n, m)."""
    t = np.linspace(0.0, horizon, n)
    p = model.position(t0 + t[:, None])
    own = np.asarray(own_p) + np.asarray(own_v) * t[:, None, None]
    return t, np.hypot(*np.moveaxis(p - own, -1, 0))


def circler(bearing: float = -6.0) -> Turn:
    """Circles (5000, 0) at R = 1 km, at (6000, 0) at t = 60 s if bearing = -6."""
    p = [[5000.0 + 1000.0 * math.cos(bearing), 1000.0 * math.sin(bearing)]]
    return Turn(p, heading=bearing + math.pi / 2, speed=V, lateral_acceleration=V**2 / 1000.0)


def test_head_on_straight_closed_form() -> None:
    m = Straight([[10_000.0, 30.0]], heading=math.pi, speed=V)
    r = exact_conflict([0.0, 0.0], OWN_V, m, 50.0, horizon=300.0)
    assert isinstance(r, ExactConflict) and r.t_min.shape == (1,)
    assert r.t_min[0] == pytest.approx(50.0, abs=1e-9)
    assert r.d_min[0] == pytest.approx(30.0, abs=1e-9)
    assert r.t_first_min[0] == r.t_min[0] and r.t_conflict[0] == r.t_min[0]
    assert r.t_in[0] == pytest.approx(50.0 - 40.0 / 200.0, abs=1e-9)
    assert r.conflict[0]


def test_static_obstacle_and_miss() -> None:
    m = Static([[4000.0, 250.0], [4000.0, 400.0]])
    r = exact_conflict([0.0, 0.0], OWN_V, m, RP, horizon=100.0)
    np.testing.assert_allclose(r.t_min, [40.0, 40.0], atol=1e-9)
    np.testing.assert_allclose(r.d_min, [250.0, 400.0], atol=1e-9)
    assert np.isfinite(r.t_in[0]) and np.isinf(r.t_in[1])
    assert r.t_in[0] == pytest.approx(40.0 - math.sqrt(RP**2 - 250.0**2) / V, abs=1e-9)
    # the second one's conflict time is its (global) closest approach
    assert r.t_conflict[1] == pytest.approx(40.0) and r.d_conflict[1] == pytest.approx(400.0)


def test_diverging_pair_first_minimum_is_now() -> None:
    m = Straight([[-3000.0, 400.0]], heading=math.pi, speed=50.0)
    r = exact_conflict([0.0, 0.0], OWN_V, m, RP, horizon=200.0)
    assert r.t_first_min[0] == 0.0 and r.t_min[0] == 0.0
    assert r.d_min[0] == pytest.approx(math.hypot(3000.0, 400.0))
    assert np.isinf(r.t_in[0])


def test_inside_now() -> None:
    m = Straight([[100.0, 0.0], [-100.0, 0.0]], heading=0.0, speed=[50.0, 50.0])
    r = exact_conflict([0.0, 0.0], OWN_V, m, RP, horizon=60.0)
    np.testing.assert_array_equal(r.t_in, [0.0, 0.0])
    # the one ahead is closing: its conflict minimum lies ahead; the other one's is now
    assert r.t_conflict[0] == pytest.approx(2.0) and r.d_conflict[0] == pytest.approx(0.0, abs=1e-9)
    assert r.t_conflict[1] == 0.0 and r.d_conflict[1] == pytest.approx(100.0)


def test_arc_through_the_path_at_a_known_time() -> None:
    m = circler()
    r = exact_conflict([0.0, 0.0], OWN_V, m, RP, horizon=120.0)
    # the far side: a collision at t = 60 s; the near side (about t = 33 s) is 900 m off
    assert r.t_min[0] == pytest.approx(60.0, abs=1e-6)
    assert r.d_min[0] == pytest.approx(0.0, abs=1e-6)
    assert r.t_conflict[0] == r.t_min[0]
    assert 30.0 < r.t_first_min[0] < 40.0 and r.d_first_min[0] > 800.0

    def gap(t: float) -> float:
        q = m.position(t)[0] - OWN_V * t
        return math.hypot(*q) - RP

    assert r.t_in[0] == pytest.approx(brentq(gap, 50.0, 60.0, xtol=1e-12), abs=1e-8)


def test_several_minima_against_dense_sampling() -> None:
    # a slow, tight circler near the path: a local minimum every turn
    m = Turn([[3000.0, -100.0]], heading=0.0, speed=20.0, lateral_acceleration=2.0)
    r = exact_conflict([0.0, 0.0], OWN_V, m, RP, horizon=100.0)
    t, d = dense(m, [0.0, 0.0], OWN_V, 100.0)
    d = d[:, 0]
    assert r.d_min[0] <= d.min() + 1e-9
    assert r.t_min[0] == pytest.approx(t[np.argmin(d)], abs=0.01)
    local = np.flatnonzero((d[1:-1] < d[:-2]) & (d[1:-1] <= d[2:])) + 1
    assert r.t_first_min[0] == pytest.approx(t[local[0]], abs=0.01)
    inside = np.flatnonzero(d < RP)
    assert r.t_in[0] == pytest.approx(t[inside[0]], abs=0.01)


def test_generic_model_path_matches_turn_fast_path() -> None:
    rng = np.random.default_rng(3)
    n = 50
    m = Turn(
        rng.uniform(-15_000.0, 15_000.0, (n, 2)),
        heading=rng.uniform(-math.pi, math.pi, n),
        speed=rng.uniform(30.0, 200.0, n),
        lateral_acceleration=rng.uniform(-6.0, 6.0, n),
    )
    own_v = rng.uniform(-150.0, 150.0, (n, 2))
    fast = exact_conflict([0.0, 0.0], own_v, m, 1500.0, horizon=240.0, t0=7.0)
    slow = exact_conflict([0.0, 0.0], own_v, Composite([m]), 1500.0, horizon=240.0, t0=7.0)
    for name in ("d_first_min", "d_min", "d_conflict"):
        np.testing.assert_allclose(getattr(slow, name), getattr(fast, name), rtol=1e-9, atol=1e-6)
    for name in ("t_first_min", "t_min", "t_in", "t_conflict"):
        np.testing.assert_allclose(getattr(slow, name), getattr(fast, name), atol=1e-5)


def test_t0_rebases_the_model() -> None:
    m = circler(-6.0 - 0.1 * 20.0)  # 20 s earlier on the same circle
    own_p = -OWN_V * 20.0
    later = exact_conflict(own_p + OWN_V * 20.0, OWN_V, m, RP, horizon=120.0, t0=20.0)
    now = exact_conflict([0.0, 0.0], OWN_V, circler(), RP, horizon=120.0)
    np.testing.assert_allclose(later.t_min, now.t_min, atol=1e-7)
    np.testing.assert_allclose(later.t_in, now.t_in, atol=1e-7)


def test_coarse_grid_is_still_exact() -> None:
    # 8 cells over 300 s: the verification step (risky cells searched again) does the work
    rng = np.random.default_rng(11)
    n = 120
    speed = rng.uniform(0.0, 150.0, n)
    m = Turn(
        rng.uniform(-15_000.0, 15_000.0, (n, 2)),
        heading=rng.uniform(-math.pi, math.pi, n),
        speed=speed,
        lateral_acceleration=np.where(speed > 1.0, rng.uniform(-8.0, 8.0, n), 0.0),
    )
    r = exact_conflict([0.0, 0.0], OWN_V, m, 1829.0, horizon=300.0, resolution=1.0, max_cells=8)
    t, d = dense(m, [0.0, 0.0], OWN_V, 300.0, n=15_001)
    assert np.all(r.d_min <= d.min(axis=0) + 1e-9)
    entered = (d < 1829.0).any(axis=0)
    np.testing.assert_array_equal(np.isfinite(r.t_in), entered)
    first = t[np.argmax(d < 1829.0, axis=0)]
    assert np.all(r.t_in[entered] <= first[entered] + 1e-9)
    assert np.all(r.t_in[entered] >= first[entered] - 0.021)


def test_cosine_weaver_against_dense_sampling() -> None:
    m = CosineTurn(
        [[8000.0, -2000.0], [12_000.0, 1500.0], [5000.0, 0.0]],
        heading=[math.pi / 2, math.pi, 0.0],
        speed=[100.0, 80.0, 30.0],
        amplitude=[3.0, -4.0, 1.5],
        period=[40.0, 60.0, 25.0],
    )
    r = exact_conflict([0.0, 0.0], OWN_V, m, 1000.0, horizon=180.0)
    t, d = dense(m, [0.0, 0.0], OWN_V, 180.0, n=18_001)
    assert np.all(r.d_min <= d.min(axis=0) + 1e-9)
    entered = (d < 1000.0).any(axis=0)
    np.testing.assert_array_equal(np.isfinite(r.t_in), entered)
    first = t[np.argmax(d < 1000.0, axis=0)]
    np.testing.assert_allclose(r.t_in[entered], first[entered], atol=0.02)


def test_entry_beyond_horizon() -> None:
    m = Straight([[10_000.0, 0.0]], heading=math.pi, speed=V)
    r = exact_conflict([0.0, 0.0], OWN_V, m, RP, horizon=40.0)
    assert np.isinf(r.t_in[0])
    # still closing at the horizon: both minima are at its end
    assert r.t_first_min[0] == 40.0 and r.t_min[0] == 40.0
    assert r.d_min[0] == pytest.approx(2000.0)


def test_exact_turning_natural_span() -> None:
    m = circler()
    p, v = m.position(0.0), m.velocity(0.0)
    r = exact_turning([0.0, 0.0], OWN_V, p[0], v[0], V**2 / 1000.0, RP)
    assert r.t_min.shape == ()
    assert float(r.t_conflict) == pytest.approx(60.0, abs=1e-6)
    assert 63.0 <= float(r.horizon) < 200.0  # out of the outer circle: t_D = 63 s
    span = natural_span(np.zeros((1, 2)), OWN_V[None], p, v, np.array([V**2 / 1000.0]))
    assert float(r.horizon) == pytest.approx(span[0])
    # straight pairs: twice the CPA time, 0 when diverging
    span = natural_span(
        np.zeros((2, 2)),
        np.tile(OWN_V, (2, 1)),
        [[1000.0, 0.0], [-1000.0, 0.0]],
        np.zeros((2, 2)),
        np.zeros(2),
    )
    np.testing.assert_allclose(span, [20.0, 0.0])


def test_exact_turning_shapes() -> None:
    r = exact_turning(np.zeros((2, 1, 2)), OWN_V, np.ones((2, 3, 2)) * 4000.0, [0.0, 0.0], 0.0, RP)
    assert r.d_min.shape == (2, 3)
    e = exact_turning(np.zeros((0, 2)), OWN_V, np.zeros((0, 2)), [0.0, 0.0], 0.0, RP)
    assert e.d_min.shape == (0,)


def test_bad_input() -> None:
    m = Static([[1.0, 2.0]])
    with pytest.raises(InputError, match="horizon"):
        exact_conflict([0.0, 0.0], OWN_V, m, RP, horizon=np.inf)
    with pytest.raises(InputError, match="radius"):
        exact_conflict([0.0, 0.0], OWN_V, m, -1.0, horizon=10.0)
    with pytest.raises(InputError, match="own_velocity"):
        exact_conflict([0.0, 0.0], np.zeros((3, 2)), m, RP, horizon=10.0)
    with pytest.raises(InputError, match="resolution"):
        exact_conflict([0.0, 0.0], OWN_V, m, RP, horizon=10.0, resolution=0.0)
    with pytest.raises(InputError, match="horizon"):
        exact_turning([0.0, 0.0], OWN_V, [1.0, 2.0], [0.0, 0.0], 0.0, RP, horizon=-1.0)


# --- properties -------------------------------------------------------------------------

coord = st.floats(-15_000.0, 15_000.0)
angle = st.floats(-math.pi, math.pi)


@st.composite
def turners(draw: st.DrawFn, size: int = 1) -> tuple[Turn, np.ndarray]:
    """A Turn model of ``size`` intruders (speeds 5..250 m/s, |a| up to 1.5 g), ownship v."""
    pos = [[draw(coord), draw(coord)] for _ in range(size)]
    heading = [draw(angle) for _ in range(size)]
    speed = [draw(st.floats(5.0, 250.0)) for _ in range(size)]
    accel = [draw(st.floats(-15.0, 15.0)) for _ in range(size)]
    psi = draw(angle)
    own_v = draw(st.floats(20.0, 250.0)) * np.array([math.cos(psi), math.sin(psi)])
    return Turn(pos, heading, speed, accel), own_v


@settings(max_examples=40, deadline=None)
@given(turners(size=4), st.floats(150.0, 3000.0))
def test_exact_minimum_never_above_dense_minimum(case: tuple, rp: float) -> None:
    m, own_v = case
    r = exact_conflict([0.0, 0.0], own_v, m, rp, horizon=300.0)
    t, d = dense(m, [0.0, 0.0], own_v, 300.0, n=30_001)
    assert np.all(r.d_min <= d.min(axis=0) * (1.0 + 1e-12) + 1e-9)
    assert np.all(r.d_first_min >= r.d_min) and np.all(r.d_conflict >= r.d_min)
    # the first entry is not later than the first sampled point inside
    inside = (d < rp).any(axis=0)
    first = t[np.argmax(d < rp, axis=0)]
    assert np.all(np.isfinite(r.t_in[inside]))
    assert np.all(r.t_in[inside] <= first[inside] + 1e-9)


@settings(max_examples=40, deadline=None)
@given(turners(), st.floats(150.0, 3000.0))
def test_small_acceleration_converges_to_straight(case: tuple, rp: float) -> None:
    m, own_v = case
    p, v = m.position(0.0), m.velocity(0.0)
    a = m.accel * 1e-6
    tiny = exact_turning([0.0, 0.0], own_v, p[0], v[0], a[0], rp, horizon=300.0)
    t_cpa, _ = closest_approach(p[0], v[0] - own_v)
    t = float(np.clip(t_cpa, 0.0, 300.0))
    q = p[0] + (v[0] - own_v) * t
    sag = abs(float(a[0])) * 300.0**2
    assert float(tiny.d_min) == pytest.approx(math.hypot(*q), abs=sag + 1e-6)


@settings(max_examples=30, deadline=None)
@given(turners(size=5), st.floats(150.0, 3000.0))
def test_batch_equals_loop(case: tuple, rp: float) -> None:
    m, own_v = case
    r = exact_conflict([0.0, 0.0], own_v, m, rp, horizon=200.0)
    for k in range(m.n):
        one = Turn(m.position0[k], m.heading0[k], m.speed[k], m.accel[k])
        rk = exact_conflict([0.0, 0.0], own_v, one, rp, horizon=200.0)
        for name in ("d_min", "d_first_min", "d_conflict"):
            assert getattr(rk, name)[0] == pytest.approx(getattr(r, name)[k], rel=1e-9, abs=1e-7)
        assert rk.t_in[0] == pytest.approx(r.t_in[k], abs=1e-6)


@settings(max_examples=30, deadline=None)
@given(turners(), st.floats(150.0, 3000.0), coord, coord, angle)
def test_translation_rotation_invariance(
    case: tuple, rp: float, dx: float, dy: float, rot: float
) -> None:
    m, own_v = case
    r0 = exact_conflict([0.0, 0.0], own_v, m, rp, horizon=200.0)
    cr, sr = math.cos(rot), math.sin(rot)
    rmat = np.array([[cr, -sr], [sr, cr]])
    shift = np.array([dx, dy])
    m1 = Turn(m.position0 @ rmat.T + shift, m.heading0 + rot, m.speed, m.accel)
    r1 = exact_conflict(shift, rmat @ own_v, m1, rp, horizon=200.0)
    assert r1.d_min[0] == pytest.approx(r0.d_min[0], rel=1e-7, abs=1e-5)
    assert np.isfinite(r1.t_in[0]) == np.isfinite(r0.t_in[0]) or abs(r0.d_min[0] - rp) < 1e-3
