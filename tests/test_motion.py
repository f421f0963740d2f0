"""Tests of uavoid.motion: the analytic cases, accuracy, broadcasting and the registry."""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp

from uavoid.errors import InputError
from uavoid.motion import (
    MOTION_MODELS,
    Composite,
    CosineTurn,
    MotionModel,
    Static,
    Straight,
    TableTurn,
    Track,
    Turn,
)
from uavoid.units import FT

V_PAPER = 337.0 * FT  # m/s
A_PAPER = 3.37 * FT  # m/s^2


def _factories() -> dict[str, Callable[[], MotionModel]]:
    """One 3-intruder model of every registered kind."""
    p0 = [[0.0, 0.0], [1000.0, -500.0], [-300.0, 2000.0]]
    psi = [0.3, -2.0, 3.0]
    v = [100.0, 50.0, 0.0]
    tk = np.arange(0.0, 101.0, 10.0)
    return {
        "static": lambda: Static(p0),
        "straight": lambda: Straight(p0, psi, v),
        "turn": lambda: Turn(p0, psi, v, [1.0, -0.5, 0.0]),
        "cosine-turn": lambda: CosineTurn(p0, psi, v, [1.0, -0.5, 0.0], [60.0, 120.0, 30.0], 0.4),
        "table-turn": lambda: TableTurn(
            p0, psi, v, [0.0, 10.0, 30.0], [[0.0, 1.0, -1.0], [0.5, 0.5, 0.0], [0.0, 0.0, 0.0]]
        ),
        "track": lambda: Track(tk, Turn(p0, psi, v, [1.0, -0.5, 0.0]).position(tk[:, None])),
    }


FACTORIES = _factories()


def test_registry_contents() -> None:
    assert set(MOTION_MODELS) == {
        "static",
        "straight",
        "turn",
        "cosine-turn",
        "table-turn",
        "track",
    }
    assert set(FACTORIES) == set(MOTION_MODELS)
    for name, cls in MOTION_MODELS.items():
        assert cls.name == name
        assert isinstance(FACTORIES[name](), cls)


@pytest.mark.parametrize("name", sorted(FACTORIES))
def test_contract_shapes(name: str) -> None:
    m = FACTORIES[name]()
    assert isinstance(m, MotionModel) and m.n == 3
    tk = np.array([[0.0], [7.5], [42.0], [130.0]])
    own = np.array([[1.0, 2.0, 3.0], [-4.0, 55.0, 600.0]])
    for t, shape in (
        (5.0, (3,)),
        (tk, (4, 3)),
        (np.array([1.0, 2.0, 3.0]), (3,)),
        (own, (2, 3)),
        (np.zeros((2, 5, 1)), (2, 5, 3)),
    ):
        assert m.position(t).shape == (*shape, 2)
        assert m.velocity(t).shape == (*shape, 2)
        assert m.heading(t).shape == shape
        assert m.lateral_acceleration(t).shape == shape
        assert m.position(t).dtype == np.float64
    # each intruder's own time: the same as evaluating the common times one by one
    full = m.position(own.reshape(-1, 1))  # (6, 3, 2): every time for every intruder
    diag = full.reshape(2, 3, 3, 2)[:, np.arange(3), np.arange(3)]
    np.testing.assert_allclose(m.position(own), diag, rtol=0, atol=1e-9)
    # the model does not change with use (lazily extended tables give the same answers)
    before = m.position(tk)
    m.position(5000.0)
    np.testing.assert_allclose(m.position(tk), before, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", sorted(FACTORIES))
def test_velocity_is_derivative_and_position_starts_at_p0(name: str) -> None:
    m = FACTORIES[name]()
    t = np.array([[-20.0], [0.5], [33.3], [99.0], [400.0]])
    dt = 1e-3
    num = (m.position(t + dt) - m.position(t - dt)) / (2 * dt)
    np.testing.assert_allclose(m.velocity(t), num, rtol=0, atol=2e-5)
    if name != "track":
        speed = getattr(m, "speed", np.zeros(3))
        np.testing.assert_allclose(np.linalg.norm(m.velocity(t), axis=-1), speed + 0 * t, atol=1e-9)


def test_static_stays() -> None:
    m = Static([3.0, 4.0])
    np.testing.assert_array_equal(m.position([[0.0], [1e4]]), [[[3.0, 4.0]], [[3.0, 4.0]]])
    np.testing.assert_array_equal(m.velocity(2.0), [[0.0, 0.0]])


def test_straight_moves_vt() -> None:
    m = Straight([[1.0, 2.0], [0.0, 0.0]], [0.0, np.pi / 2], [10.0, 3.0])
    np.testing.assert_allclose(m.position(4.0), [[41.0, 2.0], [0.0, 12.0]], atol=1e-12)
    np.testing.assert_allclose(m.position(-1.0), [[-9.0, 2.0], [0.0, -3.0]], atol=1e-12)


def test_turn_circles_centre_and_limit() -> None:
    v, a = 10.0, 1.0  # R = 100 m, left
    m = Turn([0.0, 0.0], 0.0, v, a)
    quarter = np.pi / 2 * 100.0 / v
    np.testing.assert_allclose(m.position(quarter), [[100.0, 100.0]], atol=1e-9)
    np.testing.assert_allclose(m.position(2 * quarter), [[0.0, 200.0]], atol=1e-9)
    np.testing.assert_allclose(m.heading(2 * quarter), [np.pi])
    np.testing.assert_allclose(m.turn_center, [[0.0, 100.0]], atol=1e-12)
    t = np.linspace(0, 100, 7)[:, None]
    np.testing.assert_allclose(np.linalg.norm(m.position(t) - m.turn_center, axis=-1), 100.0)
    right = Turn([0.0, 0.0], 0.0, v, -a)
    np.testing.assert_allclose(right.position(2 * quarter), [[0.0, -200.0]], atol=1e-9)
    tiny = Turn([5.0, 6.0], 0.7, v, 1e-12)
    line = Straight([5.0, 6.0], 0.7, v)
    np.testing.assert_allclose(tiny.position(t), line.position(t), rtol=0, atol=1e-8)


# --- cosine-turn ----------------------------------------------------------------------------


def _cosine_ode(v: float, a: float, p: float, phase: float) -> Callable[..., list[float]]:
    def rhs(t: float, y: np.ndarray) -> list[float]:
        return [v * np.cos(y[2]), v * np.sin(y[2]), a * np.cos(2 * np.pi * t / p + phase) / v]

    return rhs


def test_cosine_turn_accuracy_600s_against_ode() -> None:
    """The issue's requirement: position error < 1 ft over 600 s at 337 ft/s (here << 1e-6 m)."""
    psi0, phase = 0.6693, 0.8
    m = CosineTurn([152.4, 9259.8], psi0, V_PAPER, A_PAPER, 120.0, phase)
    t = np.linspace(0.0, 600.0, 121)
    ref = solve_ivp(
        _cosine_ode(V_PAPER, A_PAPER, 120.0, phase),
        (0.0, 600.0),
        [152.4, 9259.8, psi0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-9,
        t_eval=t,
    )
    err = np.abs(m.position(t[:, None])[:, 0] - ref.y[:2].T).max()
    assert err < 1e-6  # m; 1 ft is 0.3048 m
    np.testing.assert_allclose(m.heading(t[:, None])[:, 0], ref.y[2], rtol=0, atol=1e-9)


def test_cosine_turn_accuracy_against_quadrature_long_and_negative_times() -> None:
    psi0, phase, period = 0.3, 0.7, 120.0
    m = CosineTurn([0.0, 0.0], psi0, V_PAPER, A_PAPER, period, phase)

    def psi(t: float) -> float:
        return psi0 + A_PAPER * period / (2 * np.pi * V_PAPER) * (
            np.sin(2 * np.pi * t / period + phase) - np.sin(phase)
        )

    for t in (17.3, 600.0, -250.0, 3600.0):
        lo, hi = sorted((0.0, t))
        ref = [
            np.sign(t)
            * quad(lambda s, f=f: V_PAPER * f(psi(s)), lo, hi, epsabs=1e-11, limit=400)[0]
            for f in (np.cos, np.sin)
        ]
        np.testing.assert_allclose(m.position(t)[0], ref, rtol=0, atol=1e-7)


def test_cosine_turn_heading_closed_form_and_acceleration() -> None:
    amp, period, phase, v = (
        np.array([1.0, -2.0]),
        np.array([60.0, 90.0]),
        np.array([0.0, 1.0]),
        80.0,
    )
    m = CosineTurn([[0.0, 0.0], [1.0, 1.0]], [0.2, -0.4], v, amp, period, phase)
    t = np.linspace(-100.0, 500.0, 37)[:, None]
    w = 2 * np.pi / period
    psi = np.array([0.2, -0.4]) + amp / (w * v) * (np.sin(w * t + phase) - np.sin(phase))
    np.testing.assert_allclose(m.heading(t), psi, rtol=0, atol=1e-12)
    np.testing.assert_allclose(m.lateral_acceleration(t), amp * np.cos(w * t + phase))
    # psidot = a / V
    dt = 1e-4
    rate = (m.heading(t + dt) - m.heading(t - dt)) / (2 * dt)
    np.testing.assert_allclose(rate, m.lateral_acceleration(t) / v, rtol=0, atol=1e-8)


def test_cosine_turn_limits() -> None:
    t = np.linspace(-300.0, 3000.0, 23)[:, None]
    flat = CosineTurn([1.0, 2.0], 0.5, 100.0, 0.0, 120.0, 0.3)
    np.testing.assert_allclose(
        flat.position(t), Straight([1.0, 2.0], 0.5, 100.0).position(t), rtol=0, atol=1e-8
    )
    # P -> inf: the constant turn a = A cos(phase)
    slow = CosineTurn([1.0, 2.0], 0.5, 100.0, 1.0, 1e13, 0.3)
    turn = Turn([1.0, 2.0], 0.5, 100.0, np.cos(0.3))
    t = t[t[:, 0] >= 0]
    np.testing.assert_allclose(slow.position(t), turn.position(t), rtol=0, atol=2e-3)
    np.testing.assert_allclose(slow.heading(t), turn.heading(t), rtol=0, atol=1e-7)


def test_cosine_turn_periodic_drift() -> None:
    m = CosineTurn([0.0, 0.0], 0.0, 100.0, 2.0, 50.0, 0.0)
    drift = m.position(50.0) - m.position(0.0)
    np.testing.assert_allclose(m.position(50.0 * 7 + 3.0), m.position(3.0) + 7 * drift, atol=1e-8)
    np.testing.assert_allclose(m.position(-50.0 + 3.0), m.position(3.0) - drift, atol=1e-8)


# --- table-turn ----------------------------------------------------------------------------


def test_table_turn_constant_table_is_turn() -> None:
    t = np.linspace(-200.0, 400.0, 31)[:, None]
    for times in ([0.0], [-5.0, 7.0, 100.0], [20.0, 30.0]):
        m = TableTurn([3.0, 4.0], 1.0, 60.0, times, np.full(len(times), -0.8))
        ref = Turn([3.0, 4.0], 1.0, 60.0, -0.8)
        np.testing.assert_allclose(m.position(t), ref.position(t), rtol=0, atol=1e-8)
        np.testing.assert_allclose(m.heading(t), ref.heading(t), rtol=0, atol=1e-12)
        np.testing.assert_allclose(m.lateral_acceleration(t), -0.8)


def test_table_turn_against_piecewise_ode() -> None:
    tk = np.array([-20.0, 5.0, 30.0, 31.0, 100.0])
    ak = np.array([0.5, -1.0, 2.0, 0.0, -0.3])
    v, psi0 = 100.0, 0.4
    m = TableTurn([10.0, 20.0], psi0, v, tk, ak)
    np.testing.assert_allclose(m.lateral_acceleration(tk[:, None])[:, 0], ak)
    np.testing.assert_allclose(m.lateral_acceleration([[-99.0], [999.0]])[:, 0], [0.5, -0.3])

    def rhs(t: float, y: np.ndarray) -> list[float]:
        a = np.interp(t, tk, ak)
        return [v * np.cos(y[2]), v * np.sin(y[2]), a / v]

    for end in (-60.0, 250.0):
        # integrate knot to knot, so that the solver never steps over a kink
        stops = [s for s in sorted({0.0, *tk, end}) if min(0.0, end) <= s <= max(0.0, end)]
        stops = stops if end > 0 else stops[::-1]
        y = np.array([10.0, 20.0, psi0])
        for a, b in itertools.pairwise(stops):
            y = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=1e-13, atol=1e-10).y[:, -1]
            np.testing.assert_allclose(m.position(b)[0], y[:2], rtol=0, atol=1e-6)
            np.testing.assert_allclose(m.heading(b)[0], y[2], rtol=0, atol=1e-10)


# --- track ---------------------------------------------------------------------------------


def test_track_reproduces_straight_and_extrapolates() -> None:
    tk = np.array([0.0, 3.0, 10.0, 11.0, 20.0])
    line = Straight([5.0, -5.0], 2.0, 40.0)
    m = Track(tk, line.position(tk[:, None])[:, 0])
    t = np.linspace(-50.0, 80.0, 27)[:, None]
    np.testing.assert_allclose(m.position(t), line.position(t), rtol=0, atol=1e-9)
    np.testing.assert_allclose(m.velocity(t), line.velocity(t), rtol=0, atol=1e-9)
    np.testing.assert_allclose(m.heading(t), 2.0, atol=1e-12)
    np.testing.assert_allclose(m.lateral_acceleration(t), 0.0, atol=1e-9)
    two = Track([0.0, 10.0], [[0.0, 0.0], [0.0, 100.0]])
    np.testing.assert_allclose(two.position([[-10.0], [5.0], [30.0]])[:, 0, 1], [-100, 50, 300])


def test_track_reproduces_circle() -> None:
    circle = Turn([[0.0, 0.0], [0.0, 0.0]], [0.3, 0.3], 100.0, [1.0, -1.0])  # R = 10 km
    tk = np.arange(0.0, 301.0, 5.0)
    m = Track(tk, circle.position(tk[:, None]))
    assert m.n == 2
    t = np.linspace(20.0, 280.0, 97)[:, None]
    np.testing.assert_allclose(m.position(t), circle.position(t), rtol=0, atol=5e-3)
    np.testing.assert_allclose(m.velocity(t), circle.velocity(t), rtol=0, atol=5e-3)
    np.testing.assert_allclose(m.lateral_acceleration(t) - [1.0, -1.0], 0.0, atol=1e-3)
    dpsi = np.angle(np.exp(1j * (m.heading(t) - circle.heading(t))))
    np.testing.assert_allclose(dpsi, 0.0, atol=1e-5)
    # beyond the record: straight at the end velocity, no turn
    end = m.position(300.0) + 10.0 * m.velocity(300.0)
    np.testing.assert_allclose(m.position(310.0), end, atol=1e-9)
    np.testing.assert_allclose(m.lateral_acceleration(310.0), 0.0)
    # the same track, sampled from the model
    sampled = Track.sampled(circle, tk)
    np.testing.assert_array_equal(sampled.positions, m.positions)
    np.testing.assert_array_equal(sampled.position(t), m.position(t))
    with pytest.raises(InputError, match="times"):
        Track.sampled(circle, [0.0, 0.0])


def test_smoothed_track_keeps_a_turn_and_drops_the_noise() -> None:
    # two intruders turning at +-1 m/s^2, recorded every second with 2 m of noise
    circle = Turn([[0.0, 0.0], [0.0, 0.0]], [0.3, 0.3], 100.0, [1.0, -1.0])
    tk = np.arange(0.0, 121.0)
    noisy = circle.position(tk[:, None]) + np.random.default_rng(7).normal(0.0, 2.0, (121, 2, 2))
    t = np.linspace(20.0, 100.0, 41)[:, None]
    rough, smooth = Track(tk, noisy), Track.smoothed(tk, noisy)
    assert smooth.n == 2 and smooth.positions.shape == noisy.shape
    err_rough = np.abs(rough.lateral_acceleration(t) - [1.0, -1.0]).max()
    err_smooth = np.abs(smooth.lateral_acceleration(t) - [1.0, -1.0]).max()
    # (30.6 and 0.29 m/s^2: the noise's accelerations are gone, the turn's kept)
    assert err_rough > 10.0 and err_smooth < 0.4
    np.testing.assert_allclose(smooth.position(t), circle.position(t), rtol=0, atol=2.0)
    # it batches like any track, and lam = 0 interpolates (natural ends)
    both = Track.concatenate([smooth, Track.smoothed(tk, noisy[:, :1])])
    np.testing.assert_array_equal(both.position(t)[:, :2], smooth.position(t))
    exact = Track.smoothed(tk, noisy, lam=0.0)
    np.testing.assert_allclose(exact.position(tk[:, None]), noisy, rtol=0, atol=1e-6)
    with pytest.raises(InputError, match="lam"):
        Track.smoothed(tk, noisy, lam=-1.0)
    with pytest.raises(InputError, match="times"):
        Track.smoothed(tk[:4], noisy[:4])


def test_smoothed_to_the_stated_noise_keeps_the_turn_not_the_noise() -> None:
    # a turn at 0.5 m/s^2 recorded every second with 20 m of noise, stated as 25 m: the
    # cross-validated spline keeps accelerations of the noise, the stated noise does not
    circle = Turn([[0.0, 0.0]], [0.3], 60.0, [0.5])
    tk = np.arange(0.0, 90.0)
    noisy = circle.position(tk[:, None]) + np.random.default_rng(3).normal(0.0, 20.0, (90, 1, 2))
    t = np.linspace(25.0, 65.0, 41)[:, None]
    cv, told = Track.smoothed(tk, noisy), Track.smoothed(tk, noisy, noise=25.0)
    err_cv = np.abs(cv.lateral_acceleration(t) - 0.5).max()
    err_told = np.abs(told.lateral_acceleration(t) - 0.5).max()
    assert err_told < 0.1 < 0.5 < err_cv  # (0.04 and 0.99 m/s^2)
    # (but the natural ends straighten it: within 5 s of its first and last records the
    # turn is mostly lost, 0.03 m/s^2 at 5 s)
    assert abs(float(told.lateral_acceleration(np.array([[5.0]]))[0, 0])) < 0.1
    # its weighted residuals are the noise (the discrepancy principle), per coordinate
    res = (told.positions - noisy) / 25.0
    np.testing.assert_allclose(np.sum(res * res, axis=0), 90.0, rtol=1e-2)
    # a noise per record and coordinate, (m, 2), as positions (m, 2) may be
    again = Track.smoothed(tk, noisy[:, 0], noise=np.full((90, 2), 25.0))
    np.testing.assert_allclose(again.positions, told.positions, rtol=0, atol=1e-9)
    # records that a line fits within the noise: the line
    line = Track.smoothed(tk, np.stack([50.0 * tk, 0.0 * tk], -1), noise=5.0)
    assert np.abs(line.lateral_acceleration(t)).max() < 1e-9
    for kwargs, match in (({"noise": 0.0}, "positive"), ({"noise": [1.0, 2.0, 3.0]}, "broadcast"),
                          ({"noise": 25.0, "lam": 1.0}, "not both")):  # fmt: skip
        with pytest.raises(InputError, match=match):
            Track.smoothed(tk, noisy, **kwargs)


# --- composite ----------------------------------------------------------------------------


def test_composite_of_every_kind() -> None:
    parts = [f() for f in FACTORIES.values()]
    c = Composite(parts)
    assert c.n == 3 * len(parts)
    t = np.array([[0.0], [12.5], [250.0]])
    expected = np.concatenate([p.position(t) for p in parts], axis=1)
    np.testing.assert_allclose(c.position(t), expected, rtol=0, atol=1e-12)
    own = np.linspace(0.0, 100.0, c.n)
    np.testing.assert_allclose(
        c.heading(own),
        np.concatenate([p.heading(own[3 * i : 3 * i + 3]) for i, p in enumerate(parts)]),
    )


# --- validation ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: CosineTurn([0, 0], 0, -1.0, 1.0, 60.0), "speed"),
        (lambda: CosineTurn([0, 0], 0, 1.0, 1.0, 0.0), "period"),
        (lambda: CosineTurn([0, 0], 0, 1.0, 1.0, -5.0), "period"),
        (lambda: CosineTurn([0, 0], 0, 1.0, np.nan, 60.0), "amplitude"),
        (lambda: CosineTurn([0, 0], 0, 1.0, 1.0, np.inf), "period"),
        (lambda: CosineTurn([0, 0], 0, 0.0, 1.0, 60.0), "amplitude"),
        (lambda: CosineTurn([[0, 0], [1, 1]], [0, 0, 0], 1.0, 1.0, 60.0), "heading"),
        (lambda: CosineTurn([0, np.inf], 0, 1.0, 1.0, 60.0), "position"),
        (lambda: TableTurn([0, 0], 0, 10.0, [0.0, 0.0], [1.0, 1.0]), "times"),
        (lambda: TableTurn([0, 0], 0, 10.0, [0.0, 1.0], [1.0]), "accelerations"),
        (lambda: TableTurn([[0, 0]] * 2, 0, 10.0, [0.0, 1.0], np.ones((3, 2))), "accelerations"),
        (lambda: TableTurn([0, 0], 0, 10.0, [], []), "times"),
        (lambda: TableTurn([0, 0], 0, 0.0, [0.0], [1.0]), "accelerations"),
        (lambda: Track([0.0], [[0.0, 0.0]]), "times"),
        (lambda: Track([0.0, 1.0, 0.5], np.zeros((3, 2))), "times"),
        (lambda: Track([0.0, np.nan], np.zeros((2, 2))), "times"),
        (lambda: Track([0.0, 1.0], np.zeros((3, 2))), "positions"),
        (lambda: Track([0.0, 1.0], [[0.0, 0.0], [np.nan, 0.0]]), "positions"),
    ],
)
def test_invalid_inputs_name_the_field(make: Callable[[], object], field: str) -> None:
    with pytest.raises(InputError) as info:
        make()
    assert info.value.field == field


@pytest.mark.parametrize("name", ["cosine-turn", "table-turn", "track"])
def test_non_finite_times_are_refused(name: str) -> None:
    m = FACTORIES[name]()
    for bad in (np.nan, np.inf):
        with pytest.raises(InputError, match="finite") as info:
            m.position([[0.0], [bad]])
        assert info.value.field == "t"


# --- properties ---------------------------------------------------------------------------

finite = st.floats(-1e4, 1e4, allow_nan=False)
speeds = st.floats(1.0, 300.0)
accels = st.floats(-20.0, 20.0)


@settings(max_examples=25, deadline=None)
@given(
    psi=st.floats(-4.0, 4.0),
    v=speeds,
    amp=accels,
    period=st.floats(5.0, 1000.0),
    phase=st.floats(-4.0, 4.0),
    t=st.floats(-2000.0, 5000.0),
)
def test_cosine_turn_velocity_is_derivative_with_constant_speed(
    psi: float, v: float, amp: float, period: float, phase: float, t: float
) -> None:
    m = CosineTurn([100.0, -50.0], psi, v, amp, period, phase)
    dt = 1e-3
    num = (m.position(t + dt) - m.position(t - dt)) / (2 * dt)
    np.testing.assert_allclose(m.velocity(t), num, rtol=0, atol=1e-4 * max(1.0, amp))
    np.testing.assert_allclose(np.linalg.norm(m.velocity(t), axis=-1), v, rtol=1e-12)


@settings(max_examples=25, deadline=None)
@given(
    v=speeds,
    acc=st.lists(accels, min_size=1, max_size=6),
    gaps=st.lists(st.floats(0.5, 60.0), min_size=6, max_size=6),
    start=st.floats(-100.0, 100.0),
    t=st.floats(-500.0, 1000.0),
)
def test_table_turn_velocity_is_derivative_with_constant_speed(
    v: float, acc: list[float], gaps: list[float], start: float, t: float
) -> None:
    times = start + np.concatenate([[0.0], np.cumsum(gaps[: len(acc) - 1])])
    m = TableTurn([0.0, 0.0], 0.2, v, times, acc)
    dt = 1e-3
    num = (m.position(t + dt) - m.position(t - dt)) / (2 * dt)
    np.testing.assert_allclose(m.velocity(t), num, rtol=0, atol=1e-4 * max(1.0, max(map(abs, acc))))
    np.testing.assert_allclose(np.linalg.norm(m.velocity(t), axis=-1), v, rtol=1e-12)


# --- concatenate: table-turn and track ---------------------------------------------------


def _compare_concatenated(parts: list, both, t: np.ndarray, atol: float, jumps=()) -> None:  # type: ignore[no-untyped-def]
    """Every quantity of the concatenated model equals that of its parts, at every time.

    ``jumps``: times where a part's lateral acceleration jumps to 0 (the end of a
    track before the others'), which the merged model reports after the jump.
    """
    tt = t[:, None]
    for method, tol in (
        ("position", atol),
        ("velocity", 1e-9),
        ("heading", 1e-12),
        ("lateral_acceleration", 1e-9),
    ):
        keep = ~np.isin(t, jumps) if method == "lateral_acceleration" else slice(None)
        got = getattr(both, method)(tt)[keep]
        want = np.concatenate([getattr(p, method)(tt) for p in parts], axis=1)[keep]
        np.testing.assert_allclose(got, want, rtol=0, atol=tol, err_msg=method)


def test_table_turn_concatenate_different_tables() -> None:
    a = TableTurn([0.0, 0.0], 0.3, 100.0, times=[0.0, 10.0], accelerations=[0.0, 2.5])
    b = TableTurn(
        [[500.0, 0.0], [0.0, -300.0]],
        [1.0, -2.0],
        [80.0, 60.0],
        times=[-20.0, 5.0, 7.5, 40.0, 90.0],
        accelerations=[[1.0, -1.0, 3.0, 0.0, 0.5], [0.0, 0.0, -2.0, 2.0, 1.0]],
    )
    c = TableTurn([9.0, 9.0], 0.0, 120.0, times=[33.0], accelerations=[1.5])
    both = TableTurn.concatenate([a, b, c])
    assert both.n == 4
    assert both.times.tolist() == [-20.0, 0.0, 5.0, 7.5, 10.0, 33.0, 40.0, 90.0]
    _compare_concatenated([a, b, c], both, np.linspace(-60.0, 400.0, 47), atol=1e-8)


def test_table_turn_concatenate_same_table_keeps_it() -> None:
    parts = [
        TableTurn([x, 0.0], x / 100.0, 50.0 + x, times=[0.0, 30.0], accelerations=[x / 100.0, -1.0])
        for x in (0.0, 100.0, 200.0)
    ]
    both = TableTurn.concatenate(parts)
    assert both.times.tolist() == [0.0, 30.0]
    assert both.accelerations.shape == (3, 2)
    _compare_concatenated(parts, both, np.linspace(-10.0, 200.0, 22), atol=1e-9)


def test_track_concatenate_different_time_bases() -> None:
    rng = np.random.default_rng(0)
    ta = np.array([0.0, 10.0, 20.0, 35.0])
    a = Track(ta, np.cumsum(rng.normal(0.0, 300.0, (4, 2)), axis=0))
    tb = np.array([-5.0, 4.0, 12.5, 20.0, 60.0, 61.0])
    b = Track(tb, np.cumsum(rng.normal(0.0, 300.0, (6, 3, 2)), axis=0))
    c = Track([30.0, 80.0], [[0.0, 0.0], [1000.0, 500.0]])
    both = Track.concatenate([a, b, c])
    assert both.n == 5
    assert both.times.tolist() == sorted({*ta, *tb, 30.0, 80.0})
    assert both.positions.shape == (both.times.size, 5, 2)
    ends = (35.0, 61.0)  # a's and b's last samples: there the merged model's a is 0
    _compare_concatenated([a, b, c], both, np.linspace(-30.0, 120.0, 61), atol=1e-8, jumps=ends)
    # the samples themselves, and the straight flight outside each track
    samples = np.unique(np.concatenate([ta, tb]))
    _compare_concatenated([a, b, c], both, samples, atol=1e-8, jumps=ends)
    np.testing.assert_array_equal(both.lateral_acceleration(np.array([[35.0]]))[0, 0], 0.0)


def test_track_concatenate_same_time_base() -> None:
    t = [0.0, 10.0, 20.0]
    a = Track(t, [[0.0, 0.0], [100.0, 10.0], [200.0, 40.0]])
    b = Track(
        t, [[[0.0, 0.0], [5.0, 5.0]], [[0.0, 100.0], [90.0, 5.0]], [[10.0, 220.0], [170.0, 0.0]]]
    )
    both = Track.concatenate([a, b])
    assert both.n == 3 and both.times.tolist() == t
    _compare_concatenated([a, b], both, np.linspace(-5.0, 30.0, 15), atol=1e-12)


@pytest.mark.parametrize("cls", [TableTurn, Track])
def test_concatenate_needs_a_model(cls) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InputError, match="models"):
        cls.concatenate([])
