"""Tests of uavoid.conflict.turning: the paper's windows and linearization (Eqs. 17-27)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from uavoid.conflict.cpa import closest_approach
from uavoid.conflict.turning import TurningConflict, arc_state, predict_turning, turn_circle
from uavoid.errors import InputError
from uavoid.motion import Turn

V = 100.0
RP = 300.0
OWN_P = np.array([0.0, 0.0])
OWN_V = np.array([V, 0.0])


def circling(center: tuple[float, float], radius: float, bearing: float, *, left: bool = True):
    """State of an intruder on a circle (speed V) at ``bearing`` from its centre."""
    cx, cy = center
    p = np.array([cx + radius * math.cos(bearing), cy + radius * math.sin(bearing)])
    sign = 1.0 if left else -1.0
    v = sign * V * np.array([-math.sin(bearing), math.cos(bearing)])
    return p, v, sign * V**2 / radius


def test_turn_circle_signs() -> None:
    # heading north, turning right (negative): centre to the east
    c, r = turn_circle([0.0, 0.0], [0.0, 10.0], -2.0)
    np.testing.assert_allclose(c, [50.0, 0.0])
    assert r == 50.0
    c, r = turn_circle([[1.0, 2.0], [0.0, 0.0]], [[3.0, 0.0], [0.0, 0.0]], [0.0, 1.0])
    assert np.all(np.isinf(c)) and np.all(np.isinf(r))
    # agrees with the motion model's centre
    m = Turn([[10.0, -5.0]], heading=0.7, speed=40.0, lateral_acceleration=-3.0)
    c, _ = turn_circle(m.position(0.0)[0], m.velocity(0.0)[0], -3.0)
    np.testing.assert_allclose(c, m.turn_center[0], rtol=1e-12)


def test_arc_state_matches_turn_model() -> None:
    m = Turn([[100.0, 50.0]], heading=2.0, speed=80.0, lateral_acceleration=4.0)
    t = np.array([0.0, 3.0, 40.0, 250.0])
    p, v = arc_state(m.position(0.0)[0], m.velocity(0.0)[0], 4.0, t)
    np.testing.assert_allclose(p, m.position(t[:, None])[:, 0], atol=1e-8)
    np.testing.assert_allclose(v, m.velocity(t[:, None])[:, 0], atol=1e-10)


def test_head_on_straight_is_eq17() -> None:
    c = predict_turning(OWN_P, OWN_V, [10_000.0, 30.0], [-V, 0.0], 0.0, RP)
    assert isinstance(c, TurningConflict)
    assert not c.turning and c.window == 0
    assert c.time == 50.0 and math.isclose(c.distance, 30.0)
    assert c.conflict
    np.testing.assert_array_equal(c.valid, [True, False])
    np.testing.assert_array_equal(c.windows[0], [0.0, np.inf])


def test_crossing_straight() -> None:
    # intruder from the south, crossing 6 km ahead, passes 1 s behind the ownship
    c = predict_turning(OWN_P, OWN_V, [6000.0, -6100.0], [0.0, V], 0.0, RP)
    t, d = closest_approach([6000.0, -6100.0], [-V, V])
    assert math.isclose(c.time, t) and math.isclose(c.distance, d)
    assert math.isclose(d, 100.0 / math.sqrt(2.0))


def test_static_intruder_and_acceleration_without_speed() -> None:
    c = predict_turning(OWN_P, OWN_V, [4000.0, 250.0], [0.0, 0.0], 5.0, RP)  # a ignored
    assert not c.turning
    assert math.isclose(c.time, 40.0) and math.isclose(c.distance, 250.0)


def test_diverging_straight_is_current_range() -> None:
    c = predict_turning(OWN_P, OWN_V, [-3000.0, 400.0], [-50.0, 0.0], 0.0, RP)
    assert c.time == 0.0 and math.isclose(c.distance, math.hypot(3000.0, 400.0))
    assert not c.conflict


def test_arc_through_the_path_at_a_known_time() -> None:
    # circle centre (5000, 0), R_T = 1 km; the intruder is at (6000, 0) at t = 60 s,
    # when the ownship gets there; the near side (t = 40 s) is clear
    p, v, a = circling((5000.0, 0.0), 1000.0, -6.0)
    c = predict_turning(OWN_P, OWN_V, p, v, a, RP)
    assert c.turning
    np.testing.assert_allclose(c.center, [5000.0, 0.0], atol=1e-9)
    assert math.isclose(c.turn_radius, 1000.0)
    assert math.isclose(c.t_m, 50.0) and c.r_m == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(c.windows, [[37.0, 43.0], [57.0, 63.0]])
    assert c.d_c[0] > RP and c.d_c[1] < RP
    assert c.window == 1 and c.conflict
    assert 57.0 <= c.time <= 63.0 and abs(c.time - 60.0) < 1.0


def test_linearization_is_the_tangent_line_cpa() -> None:
    # Eq. 26-27 by hand for window 0 of a two-window geometry
    p, v, a = circling((5000.0, 200.0), 1500.0, 2.0, left=False)
    c = predict_turning(OWN_P, OWN_V, p, v, a, RP)
    t_a = c.windows[0, 0]
    ps, vs = arc_state(p, v, a, t_a)
    alpha_gamma = ps - vs * t_a  # (alpha, gamma); (beta, delta) = vs
    t_c, _ = closest_approach(alpha_gamma - OWN_P, vs - OWN_V)
    t_c = np.clip(t_c, *c.windows[0])
    d_c = np.hypot(*(alpha_gamma + vs * t_c - OWN_V * t_c))
    assert math.isclose(c.t_c[0], t_c, rel_tol=1e-12)
    assert math.isclose(c.d_c[0], d_c, rel_tol=1e-9)


def test_single_window_case() -> None:
    # R_m = R_T: the line touches the circle, the inner circle is not crossed
    p, v, a = circling((5000.0, 1000.0), 1000.0, 0.3)
    c = predict_turning(OWN_P, OWN_V, p, v, a, RP)
    half = math.sqrt(1300.0**2 - 1000.0**2) / V
    np.testing.assert_array_equal(c.valid, [True, False])
    np.testing.assert_allclose(c.windows[0], [50.0 - half, 50.0 + half])
    assert np.isinf(c.t_c[1]) and np.isinf(c.d_c[1])


def test_no_conflict_case_2() -> None:
    p, v, a = circling((5000.0, 1400.0), 1000.0, 0.3)  # R_m = 1400 >= R_T + Rp
    c = predict_turning(OWN_P, OWN_V, p, v, a, RP)
    assert not c.valid.any() and c.window == -1
    assert np.isinf(c.time) and np.isinf(c.distance) and not c.conflict
    assert np.all(np.isinf(c.windows))


def test_whole_disc_case() -> None:
    # R_T = 200 m <= Rp: the window is the chord of the outer circle (R_T + Rp)
    p, v, a = circling((5000.0, 100.0), 200.0, 5.0)
    c = predict_turning(OWN_P, OWN_V, p, v, a, RP)
    half = math.sqrt(500.0**2 - 100.0**2) / V
    np.testing.assert_array_equal(c.valid, [True, False])
    np.testing.assert_allclose(c.windows[0], [50.0 - half, 50.0 + half])
    assert c.conflict and c.window == 0


def test_windows_are_clipped_at_zero() -> None:
    # centre 1 km ahead: the first window started 3 s ago, the second is ahead
    p, v, a = circling((1000.0, 0.0), 1000.0, 2.0)
    c = predict_turning(OWN_P, OWN_V, p, v, a, RP)
    np.testing.assert_allclose(c.windows, [[0.0, 3.0], [17.0, 23.0]], atol=1e-12)
    # centre 200 m behind-left: window 0 wholly in the past
    p, v, a = circling((-200.0, 0.0), 1000.0, 2.0)
    c = predict_turning(OWN_P, OWN_V, p, v, a, RP)
    np.testing.assert_array_equal(c.valid, [False, True])
    np.testing.assert_allclose(c.windows[1], [5.0, 11.0])
    assert np.all(c.time >= 0.0)


def test_horizon_clips_windows() -> None:
    p, v, a = circling((5000.0, 0.0), 1000.0, -6.0)
    c = predict_turning(OWN_P, OWN_V, p, v, a, RP, horizon=45.0)
    np.testing.assert_array_equal(c.valid, [True, False])
    c = predict_turning(OWN_P, OWN_V, p, v, a, RP, horizon=20.0)
    assert not c.valid.any() and np.isinf(c.time)
    c = predict_turning(OWN_P, OWN_V, [9000.0, 0.0], [-V, 0.0], 0.0, RP, horizon=30.0)
    assert c.time == 30.0 and math.isclose(c.distance, 3000.0)


def test_ownship_at_rest() -> None:
    # inside the annulus: the whole future is one window
    p, v, a = circling((0.0, 1000.0), 1000.0, 0.5)
    c = predict_turning(OWN_P, [0.0, 0.0], p, v, a, RP)
    np.testing.assert_array_equal(c.windows, [[0.0, np.inf], [np.inf, np.inf]])
    # inside the inner circle: never
    p, v, a = circling((0.0, 100.0), 1000.0, 0.5)
    c = predict_turning(OWN_P, [0.0, 0.0], p, v, a, RP)
    assert not c.valid.any()


def test_batch_shapes() -> None:
    p, v, a = circling((5000.0, 0.0), 1000.0, -6.0)
    ip = np.broadcast_to(p, (3, 4, 2))
    c = predict_turning(np.zeros((3, 1, 2)), OWN_V, ip, v, a, RP)
    assert c.time.shape == (3, 4) and c.windows.shape == (3, 4, 2, 2)
    assert c.center.shape == (3, 4, 2) and c.window.dtype.kind == "i"


def test_bad_input() -> None:
    with pytest.raises(InputError, match="own_position"):
        predict_turning([0.0], OWN_V, [1.0, 0.0], [0.0, 0.0], 0.0, RP)
    with pytest.raises(InputError, match="radius"):
        predict_turning(OWN_P, OWN_V, [1.0, 0.0], [0.0, 0.0], 0.0, -1.0)
    with pytest.raises(InputError, match="horizon"):
        predict_turning(OWN_P, OWN_V, [1.0, 0.0], [0.0, 0.0], 0.0, RP, horizon=0.0)
    with pytest.raises(InputError, match="intruder_acceleration"):
        predict_turning(OWN_P, OWN_V, [1.0, 0.0], [0.0, 0.0], np.nan, RP)
    with pytest.raises(InputError, match="broadcast"):
        predict_turning(np.zeros((3, 2)), OWN_V, np.zeros((4, 2)), [0.0, 0.0], 0.0, RP)


# --- properties -------------------------------------------------------------------------

coord = st.floats(-20_000.0, 20_000.0)
speed = st.floats(20.0, 300.0)
angle = st.floats(-math.pi, math.pi)
accel = st.floats(0.3, 15.0)
side = st.sampled_from([-1.0, 1.0])


@st.composite
def pairs(draw: st.DrawFn) -> tuple[np.ndarray, ...]:
    ip = np.array([draw(coord), draw(coord)])
    psi_i, psi_t = draw(angle), draw(angle)
    vi = draw(speed) * np.array([math.cos(psi_i), math.sin(psi_i)])
    vt = draw(speed) * np.array([math.cos(psi_t), math.sin(psi_t)])
    return ip, vi, vt, draw(side) * draw(accel)


@settings(max_examples=60, deadline=None)
@given(pairs(), st.floats(500.0, 3000.0))
def test_small_acceleration_converges_to_straight(pair: tuple, rp: float) -> None:
    ip, vi, vt, a = pair
    horizon = 600.0
    straight = predict_turning(OWN_P, vi, ip, vt, 0.0, rp, horizon=horizon)
    a = a * 1e-6  # turn radius 3e4 km .. 3e8 km
    tiny = predict_turning(OWN_P, vi, ip, vt, a, rp, horizon=horizon)
    assert tiny.turning
    # the arc leaves the straight line by |a| t^2 / 2 by t; its velocity turns by |a| t / V
    t = float(straight.time)
    sag = abs(a) * t * t
    closure = float(np.hypot(*(vt - vi)))
    if straight.distance < rp - sag - 1.0:  # a conflict: its CPA lies in the strip's window
        assert tiny.conflict
        assert tiny.distance == pytest.approx(straight.distance, abs=sag + 1e-3)
        if closure > 1.0:  # else the time of a constant range is arbitrary
            assert tiny.time == pytest.approx(straight.time, abs=(3 * sag + 1e-3) / closure)
    elif straight.distance > rp + abs(a) * horizon**2 + 1.0:
        assert not tiny.conflict


@settings(max_examples=40, deadline=None)
@given(st.lists(pairs(), min_size=1, max_size=6), st.floats(200.0, 3000.0))
def test_batch_equals_loop(batch: list, rp: float) -> None:
    ip, vi, vt, a = (np.array(x) for x in zip(*batch, strict=True))
    c = predict_turning(OWN_P, vi, ip, vt, a, rp)
    for k in range(len(batch)):
        one = predict_turning(OWN_P, vi[k], ip[k], vt[k], a[k], rp)
        for name in ("time", "distance", "t_c", "d_c", "windows", "window"):
            np.testing.assert_array_equal(getattr(c, name)[k], getattr(one, name))


def _window_bounds(c: TurningConflict, vi: np.ndarray, rp: float) -> list[float]:
    """The unclipped window bounds ``t_m -+ half-chord`` of the outer and inner circles, s."""
    speed = float(np.hypot(*vi))
    if not np.isfinite(c.turn_radius) or speed == 0.0:
        return []
    out = []
    for radius in (c.turn_radius + rp, c.turn_radius - rp):
        if radius > c.r_m:
            half = math.sqrt((radius - c.r_m) * (radius + c.r_m)) / speed
            out += [float(c.t_m) - half, float(c.t_m) + half]
    return out


@settings(max_examples=40, deadline=None)
@given(pairs(), st.floats(200.0, 3000.0), coord, coord, angle)
# a window that ends at the present instant (the ownship starts on the inner circle):
# rounding decides whether it is kept, so it is one of the knife edges left out below
@example(
    (
        np.array([-168.2941969615793, 108.06046117362796]),
        np.array([10.806046120805892, -16.82941969724824]),
        np.array([10.806046117362795, 16.82941969615793]),
        -0.5,
    ),
    200.0,
    0.0,
    0.0,
    -2.6,
)
def test_translation_rotation_invariance(
    pair: tuple, rp: float, dx: float, dy: float, rot: float
) -> None:
    ip, vi, vt, a = pair
    c0 = predict_turning(OWN_P, vi, ip, vt, a, rp)
    # away from the knife edges where a window or the choice of window flips
    scale = 1e-6 * (c0.turn_radius + rp + float(np.hypot(*ip)))
    assume(abs(c0.r_m - (c0.turn_radius - rp)) > scale)
    assume(abs(c0.r_m - (c0.turn_radius + rp)) > scale)
    assume(np.all(np.abs(c0.d_c[c0.valid] - rp) > scale))
    assume(not c0.valid.all() or abs(c0.d_c[0] - c0.d_c[1]) > scale)
    assume(np.all(np.abs(c0.windows[c0.valid]) > 1e-6) and abs(c0.t_m) > 1e-6)
    assume(all(abs(t) > 1e-6 for t in _window_bounds(c0, vi, rp)))
    cr, sr = math.cos(rot), math.sin(rot)
    r = np.array([[cr, -sr], [sr, cr]])
    shift = np.array([dx, dy])
    c1 = predict_turning(shift, r @ vi, r @ ip + shift, r @ vt, a, rp)
    np.testing.assert_array_equal(c0.valid, c1.valid)
    np.testing.assert_allclose(c1.windows, c0.windows, rtol=1e-6, atol=1e-6)
    assert c1.time == pytest.approx(c0.time, rel=1e-6, abs=1e-6)
    assert c1.distance == pytest.approx(c0.distance, rel=1e-6, abs=1e-4)
