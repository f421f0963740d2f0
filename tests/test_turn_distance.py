"""least_distance_turn: the certified least distance against constant-turn intruders."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from uavoid.conflict import _turn_distance_kernel as kernel
from uavoid.conflict import turn_distance
from uavoid.conflict.exact import exact_conflict
from uavoid.conflict.turn_distance import TOLERANCE, least_distance_turn
from uavoid.errors import InputError
from uavoid.guidance.cone import hmd_straight
from uavoid.motion.base import Turn

TOL = TOLERANCE + 1e-9  # the certified accuracy, plus rounding
NEEDS_NUMBA = pytest.mark.skipif(not kernel.AVAILABLE, reason="numba is not installed")


def _encounters(n: int, seed: int) -> tuple[np.ndarray, ...]:
    """Random pairs as the near-optimal law sees them; half of them aimed at a near miss."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(-15_000.0, 15_000.0, (n, 2))
    speed = rng.uniform(50.0, 150.0, n)
    head = rng.uniform(-np.pi, np.pi, n)
    v = np.stack([speed * np.cos(head), speed * np.sin(head)], -1)
    a = rng.uniform(-3.0, 3.0, n)
    own_head = rng.uniform(-np.pi, np.pi, n)
    o = 100.0 * np.stack([np.cos(own_head), np.sin(own_head)], -1)
    aim = rng.random(n) < 0.5
    miss = rng.normal(0.0, 300.0, (int(aim.sum()), 2))
    r[aim] = (o[aim] - v[aim]) * rng.uniform(20.0, 100.0, (int(aim.sum()), 1)) + miss
    return r, v, a, o


def _true_distance(r, v, a, o, t):  # type: ignore[no-untyped-def]
    """|q(t)| through the motion model (a different closed form than the kernel's)."""
    p = Turn.from_state(r, v, a).position(t) - o * t[:, None]
    return np.hypot(p[:, 0], p[:, 1])


def _check_against_exact(r, v, a, o, horizon):  # type: ignore[no-untyped-def]
    n = r.shape[0]
    span = np.broadcast_to(np.asarray(horizon, dtype=float), (n,))
    d, t = least_distance_turn(r, v, a, o, span)
    ref = exact_conflict(np.zeros((n, 2)), o, Turn.from_state(r, v, a), 1.0, horizon=span)
    # never a missed (deeper) minimum, never below the exact one
    assert np.all(d <= ref.d_min + TOL)
    assert np.all(d >= ref.d_min - TOL)
    # d_min is a distance actually reached at t_min, within [0, H]
    assert np.all((t >= 0.0) & (t <= span))
    np.testing.assert_allclose(d, _true_distance(r, v, a, o, t), rtol=1e-10, atol=1e-6)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_encounters_match_exact_conflict(seed: int) -> None:
    _check_against_exact(*_encounters(1500, seed), 120.0)


def test_random_horizons_accelerations_and_speeds() -> None:
    rng = np.random.default_rng(7)
    n = 1500
    r, v, a, o = _encounters(n, 7)
    v *= rng.uniform(0.0, 2.0, (n, 1))
    a = rng.normal(0.0, 5.0, n)
    o *= rng.uniform(0.0, 2.0, (n, 1))
    _check_against_exact(r, v, a, o, rng.uniform(0.0, 600.0, n))


def test_circling_intruder_with_nearly_equal_minima() -> None:
    # an intruder circling a point the ownship flies slowly past: several minima of
    # almost the same depth, the case the finer grids are for
    n = 400
    rng = np.random.default_rng(3)
    th = rng.uniform(-np.pi, np.pi, n)
    radius = rng.uniform(300.0, 3000.0, n)
    speed = rng.uniform(50.0, 150.0, n)
    centre = np.stack([rng.uniform(500.0, 3000.0, n), rng.normal(0.0, 500.0, n)], -1)
    r = centre + radius[:, None] * np.stack([np.cos(th), np.sin(th)], -1)
    v = speed[:, None] * np.stack([-np.sin(th), np.cos(th)], -1)
    a = speed**2 / radius
    o = np.stack([rng.uniform(0.0, 30.0, n), np.zeros(n)], -1)
    _check_against_exact(r, v, a, o, 300.0)


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(-20_000, 20_000),
    y=st.floats(-20_000, 20_000),
    psi=st.floats(-np.pi, np.pi),
    speed=st.one_of(st.just(0.0), st.floats(1e-3, 200.0)),  # (Turn overflows on subnormals)
    accel=st.floats(-5.0, 5.0),
    own=st.floats(-np.pi, np.pi),
    horizon=st.floats(0.0, 300.0),
)
# (found by hypothesis in CI: k cells of horizon / k ended 7e-15 s past the horizon,
# and so did t_min)
@example(x=3300.0, y=0.0, psi=0.0, speed=1.0, accel=2.5, own=0.0, horizon=33.0)
def test_property_against_exact_and_rotation(
    x: float, y: float, psi: float, speed: float, accel: float, own: float, horizon: float
) -> None:
    r = np.array([[x, y]])
    v = speed * np.array([[np.cos(psi), np.sin(psi)]])
    o = 100.0 * np.array([[np.cos(own), np.sin(own)]])
    a = np.array([accel])
    _check_against_exact(r, v, a, o, horizon)
    # the frame does not matter: rotate everything by 1 rad
    c, s = np.cos(1.0), np.sin(1.0)
    rot = np.array([[c, s], [-s, c]])
    d, _ = least_distance_turn(r, v, a, o, horizon)
    d_rot, _ = least_distance_turn(r @ rot, v @ rot, a, o @ rot, horizon)
    assert abs(float(d_rot[0]) - float(d[0])) <= 2.0 * TOL


def test_straight_limit_is_hmd_straight() -> None:
    r, v, _, o = _encounters(500, 11)
    horizon = np.random.default_rng(11).uniform(0.0, 200.0, 500)
    horizon[:50] = np.inf
    d, t = least_distance_turn(r, v, 0.0, o, horizon)
    d_ref, t_ref = hmd_straight(r, v - o, horizon)
    np.testing.assert_allclose(d, d_ref, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(t, t_ref, rtol=1e-12, atol=1e-9)
    # a batch with a turning pair in it gives the straight pairs the same answer
    a = np.zeros(500)
    a[0] = 1.0
    d_mix, _ = least_distance_turn(r[1:51], v[1:51], a[:50] * 0.0 + 1e-300, o[1:51], 120.0)
    d_ref, _ = hmd_straight(r[1:51], v[1:51] - o[1:51], np.full(50, 120.0))
    np.testing.assert_allclose(d_mix, d_ref, rtol=1e-9, atol=TOL)


def test_leading_candidate_axis_broadcasts() -> None:
    r, v, a, _ = _encounters(6, 5)
    heads = np.linspace(-1.0, 1.0, 7)
    own = 100.0 * np.stack([np.cos(heads), np.sin(heads)], -1)[:, None, :]  # (K, 1, 2)
    d, t = least_distance_turn(r, v, a, own, 120.0)
    assert d.shape == t.shape == (7, 6)
    for kk in range(7):
        d_k, t_k = least_distance_turn(r, v, a, np.broadcast_to(own[kk], (6, 2)), 120.0)
        np.testing.assert_array_equal(d[kk], d_k)
        np.testing.assert_array_equal(t[kk], t_k)


COMPILED = [False, pytest.param(True, marks=NEEDS_NUMBA)]


@pytest.mark.parametrize("compiled", COMPILED)
def test_a_pair_answers_the_same_alone_and_in_any_batch(compiled: bool) -> None:
    # (each pair's grid is its own: a guidance law flies an encounter the same way
    # alone and in a campaign)
    r, v, a, o = _encounters(60, 17)
    a[::5] = 0.0  # straight pairs among turning ones
    horizon = np.random.default_rng(17).uniform(0.0, 300.0, 60)
    horizon[::7] = np.inf
    d, t = least_distance_turn(r, v, a, o, horizon, compiled=compiled)
    for e in range(60):
        d_e, t_e = least_distance_turn(r[e], v[e], a[e], o[e], horizon[e], compiled=compiled)
        assert (d_e, t_e) == (d[e], t[e])
    half = slice(0, 60, 2)
    d_h, t_h = least_distance_turn(
        r[half], v[half], a[half], o[half], horizon[half], compiled=compiled
    )
    np.testing.assert_array_equal(d_h, d[half])
    np.testing.assert_array_equal(t_h, t[half])


def test_scalar_in_scalar_out() -> None:
    d, t = least_distance_turn([1000.0, 0.0], [0.0, 100.0], 2.0, [100.0, 0.0], 60.0)
    assert np.ndim(d) == 0 and np.ndim(t) == 0
    d0, t0 = least_distance_turn(np.zeros((0, 2)), np.zeros((0, 2)), 1.0, [100.0, 0.0], 60.0)
    assert d0.shape == t0.shape == (0,)


@pytest.mark.parametrize(
    ("r", "v", "a", "o", "h"),
    [
        ([1000.0, 200.0], [50.0, 0.0], 3.0, [100.0, 0.0], 0.0),  # horizon 0
        ([1000.0, 200.0], [0.0, 0.0], 3.0, [100.0, 0.0], 120.0),  # static, with an accel
        ([1000.0, 200.0], [1e-300, 0.0], 3.0, [100.0, 0.0], 120.0),  # almost static
        ([1000.0, 200.0], [50.0, 0.0], 1e4, [100.0, 0.0], 120.0),  # huge accel
        ([1000.0, 200.0], [50.0, 0.0], -1e12, [100.0, 0.0], 1e5),  # absurd accel
        ([300.0, 0.0], [0.0, 100.0], 20.0, [0.0, 0.0], 120.0),  # ownship inside the circle
        ([100.0, 0.0], [0.0, 100.0], 100.0, [0.0, 0.0], 120.0),  # ownship at its centre
        ([3000.0, 500.0], [-60.0, 20.0], 2.0, [100.0, 0.0], np.inf),  # infinite horizon
        ([3000.0, 500.0], [-60.0, 20.0], 2.0, [0.0, 0.0], np.inf),  # ... ownship at rest
        ([3000.0, 500.0], [100.0, 0.0], 1e-9, [100.0, 0.0], np.inf),  # ... same velocity
        ([0.0, 0.0], [0.0, 0.0], 0.0, [0.0, 0.0], np.inf),  # nothing moves
        ([5.0, 0.0], [100.0, 0.0], 1.0, [100.0, 0.0], 120.0),  # formation flight
    ],
)
def test_degenerate_cases_are_finite_without_warnings(r, v, a, o, h) -> None:  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d, t = least_distance_turn(r, v, a, o, h)
    assert np.isfinite(d) and np.isfinite(t)
    assert 0.0 <= d <= np.hypot(*r) + TOL
    assert t >= 0.0 and (t <= h)


def test_degenerate_values() -> None:
    d, t = least_distance_turn([1000.0, 200.0], [50.0, 0.0], 3.0, [100.0, 0.0], 0.0)
    assert (float(d), float(t)) == (pytest.approx(np.hypot(1000.0, 200.0)), 0.0)
    # a static intruder with a (meaningless) acceleration is a static point
    d, t = least_distance_turn([1000.0, 200.0], [0.0, 0.0], 3.0, [100.0, 0.0], 120.0)
    assert (float(d), float(t)) == (pytest.approx(200.0), pytest.approx(10.0))
    # the ownship at the centre of the turn: the distance is the radius throughout
    d, _ = least_distance_turn([100.0, 0.0], [0.0, 100.0], 100.0, [0.0, 0.0], 120.0)
    assert float(d) == pytest.approx(100.0, abs=TOL)
    # an infinite horizon finds the minimum a long finite one finds
    r, v, a, o = [3000.0, 500.0], [-60.0, 20.0], 2.0, [100.0, 0.0]
    d_inf, _ = least_distance_turn(r, v, a, o, np.inf)
    d_long, _ = least_distance_turn(r, v, a, o, 2000.0)
    assert float(d_inf) == pytest.approx(float(d_long), abs=TOL)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"horizon": -1.0}, "horizon"),
        ({"horizon": np.nan}, "horizon"),
        ({"rel_pos": [1.0, 2.0, 3.0]}, "rel_pos"),
        ({"own_vel": np.zeros((3, 2))}, "rel_pos"),  # (3, 2) against (2, 2): no broadcast
        ({"rel_int_vel": [np.nan, 0.0]}, "rel_int_vel"),
        ({"accel": np.inf}, "accel"),
    ],
)
def test_bad_input_names_the_field(kwargs: dict, field: str) -> None:
    args = {
        "rel_pos": np.ones((2, 2)),
        "rel_int_vel": [50.0, 0.0],
        "accel": 1.0,
        "own_vel": [100.0, 0.0],
        "horizon": 60.0,
    }
    args.update(kwargs)
    with pytest.raises(InputError, match=field):
        least_distance_turn(**args)


def _same_bits(r, v, a, o, h) -> None:  # type: ignore[no-untyped-def]
    d0, t0 = least_distance_turn(r, v, a, o, h, compiled=False)
    d1, t1 = least_distance_turn(r, v, a, o, h, compiled=True)
    np.testing.assert_array_equal(d1, d0)
    np.testing.assert_array_equal(t1, t0)


@NEEDS_NUMBA
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_compiled_solver_gives_the_numpy_bits(seed: int) -> None:
    r, v, a, o = _encounters(2000, seed)
    rng = np.random.default_rng(seed)
    horizon = rng.uniform(0.0, 300.0, 2000)
    horizon[::11] = np.inf
    horizon[::13] = 0.0
    a[::17] = rng.uniform(-1e3, 1e3, a[::17].shape)  # uncertified first grids: refined
    a[::19] = rng.uniform(-1e-6, 1e-6, a[::19].shape)  # all but straight
    a[::23] = 0.0  # straight pairs among them
    _same_bits(r, v, a, o, horizon)


@NEEDS_NUMBA
@settings(max_examples=200, deadline=None)
@given(
    r=st.tuples(st.floats(-3e4, 3e4), st.floats(-3e4, 3e4)),
    v=st.tuples(st.floats(-300.0, 300.0), st.floats(-300.0, 300.0)),
    a=st.floats(-50.0, 50.0),
    o=st.tuples(st.floats(-200.0, 200.0), st.floats(-200.0, 200.0)),
    h=st.one_of(st.floats(0.0, 1000.0), st.just(np.inf)),
)
def test_the_compiled_solver_gives_the_numpy_bits_for_any_pair(r, v, a, o, h) -> None:  # type: ignore[no-untyped-def]
    _same_bits(np.array(r), np.array(v), a, np.array(o), h)


def test_the_compiled_solver_keeps_the_numpy_constants() -> None:
    assert kernel._MAX_CELLS == turn_distance.MAX_CELLS
    assert kernel._FIRST_CELLS == turn_distance._FIRST_CELLS
    assert kernel._REFINE == turn_distance._REFINE
    assert kernel._PER_TURN == 1.0 / turn_distance._TURN_PER_CELL
    assert kernel._PER_SAG == 1.0 / (8.0 * turn_distance._SAG)


def test_compiled_without_numba_is_an_input_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(kernel, "AVAILABLE", False)
    monkeypatch.setattr(kernel, "_compiled", None)
    with pytest.raises(InputError, match="numba") as err:
        least_distance_turn([1000.0, 0.0], [0.0, 100.0], 2.0, [100.0, 0.0], 60.0, compiled=True)
    assert err.value.field == "compiled"
    # the default falls back to the numpy code
    d, _ = least_distance_turn([1000.0, 0.0], [0.0, 100.0], 2.0, [100.0, 0.0], 60.0)
    assert np.isfinite(d)
