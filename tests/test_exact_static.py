"""Tests of the exact minimum-time path around one static circle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy.optimize import brentq

from uavoid.errors import InputError, NoSolutionError
from uavoid.optimal.exact_static import ExactPath, exact_static_optimum
from uavoid.units import FT

# The paper's static case, in SI.
V_P = 337 * FT
R_P = 6000 * FT
C_P = 0.1
GOAL_P = (0.0, 60760 * FT)
CENTER_P = (500 * FT, 30380 * FT)


def paper(**kw: float) -> ExactPath:
    args = {"max_turn_rate": C_P, "sample_dt": 0.1} | kw
    return exact_static_optimum(
        (0.0, 0.0), math.pi / 2, V_P, args["max_turn_rate"], GOAL_P, CENTER_P, R_P,
        sample_dt=args["sample_dt"],
    )  # fmt: skip


def clearance(p: ExactPath, center: tuple[float, float]) -> float:
    return float(np.min(np.hypot(p.x - center[0], p.y - center[1])))


def check_path(p: ExactPath, start, heading, speed, cmax, goal, center, radius) -> None:
    """The sampled path starts and ends right, obeys the dynamics and is feasible."""
    assert p.t[0] == 0.0 and p.t[-1] == pytest.approx(p.time_s, abs=1e-12)
    assert p.length_m == pytest.approx(speed * p.time_s, rel=1e-12)
    assert sum(s.duration_s for s in p.segments) == pytest.approx(p.time_s, rel=1e-12)
    np.testing.assert_allclose([p.x[0], p.y[0], p.psi[0]], [*start, heading], atol=1e-9)
    scale = max(radius, speed / cmax, float(np.hypot(*np.subtract(goal, start))))
    np.testing.assert_allclose([p.x[-1], p.y[-1]], goal, atol=1e-6 * scale)
    assert np.all(np.abs(p.u) <= cmax * (1 + 1e-12))
    assert clearance(p, center) >= radius - 1e-6 * scale
    # Consecutive samples: propagate sample k with u[k] for dt in closed form.
    dt = np.diff(p.t)
    u = p.u[:-1]
    psi1 = p.psi[:-1] + u * dt
    chord = speed * dt * np.sinc(u * dt / 2 / np.pi)
    mid = p.psi[:-1] + u * dt / 2
    same = np.diff(p.u) == 0  # both samples on one constant-rate stretch
    np.testing.assert_allclose(p.psi[1:][same], psi1[same], atol=1e-9)
    np.testing.assert_allclose(p.x[1:][same], (p.x[:-1] + chord * np.cos(mid))[same], atol=1e-6)
    np.testing.assert_allclose(p.y[1:][same], (p.y[:-1] + chord * np.sin(mid))[same], atol=1e-6)
    # The pieces chain: each ends where the next begins.
    for a, b in zip(p.segments, p.segments[1:], strict=False):
        u_, d_ = a.turn_rate, a.duration_s
        c_ = speed * d_ * np.sinc(u_ * d_ / 2 / np.pi)
        m_ = a.psi0_rad + u_ * d_ / 2
        assert b.x0_m == pytest.approx(a.x0_m + c_ * math.cos(m_), abs=1e-6)
        assert b.y0_m == pytest.approx(a.y0_m + c_ * math.sin(m_), abs=1e-6)
        assert b.psi0_rad == pytest.approx(a.psi0_rad + u_ * d_, abs=1e-9)


def euclid_bound(start, goal, center, radius) -> float:
    """Shortest path round the disc ignoring the heading and turn limit (a lower bound)."""
    p, g, c = (np.asarray(v, float) for v in (start, goal, center))
    d = g - p
    tau = np.clip(np.dot(c - p, d) / np.dot(d, d), 0, 1)
    if np.hypot(*(p + tau * d - c)) >= radius:
        return float(np.hypot(*d))
    dp, dg = np.hypot(*(p - c)), np.hypot(*(g - c))
    ang = math.acos(np.clip(np.dot(p - c, g - c) / (dp * dg), -1, 1))
    arc = ang - math.acos(radius / dp) - math.acos(radius / dg)
    return math.sqrt(dp**2 - radius**2) + math.sqrt(dg**2 - radius**2) + radius * arc


def dubins_to_point_cs(start, heading, r, goal) -> float:
    """Shortest turn-then-straight length, by root finding (independent of the module)."""
    best = math.inf
    for s in (1, -1):

        def end(a: float, s: int = s) -> tuple[float, float, float]:
            psi = heading + s * a
            x = start[0] + s * r * (math.sin(psi) - math.sin(heading))
            y = start[1] - s * r * (math.cos(psi) - math.cos(heading))
            return x, y, psi

        def miss(a: float) -> float:
            x, y, psi = end(a)
            return math.sin(math.atan2(goal[1] - y, goal[0] - x) - psi)

        grid = np.linspace(0, 2 * np.pi, 721)
        vals = [miss(a) for a in grid]
        for a0, a1, m0, m1 in zip(grid, grid[1:], vals, vals[1:], strict=False):
            if m0 * m1 <= 0:
                a = brentq(miss, a0, a1, xtol=1e-14) if m0 != m1 else a0
                x, y, psi = end(a)
                if math.cos(math.atan2(goal[1] - y, goal[0] - x) - psi) > 0:
                    best = min(best, r * a + math.hypot(goal[0] - x, goal[1] - y))
    return best


# --------------------------------------------------------------------------- brute force


def _arc_states(x, y, psi, k, length):
    """End state after a piece of signed curvature k (1/m) and length (m), vectorised."""
    chord = length * np.sinc(k * length / 2 / np.pi)
    mid = psi + k * length / 2
    return x + chord * np.cos(mid), y + chord * np.sin(mid), psi + k * length


def _piece_clearance(x, y, psi, k, length, cx, cy):
    """Exact minimum distance to (cx, cy) along a piece (line if k == 0), vectorised."""
    ex, ey = np.cos(psi), np.sin(psi)
    tau = np.clip((cx - x) * ex + (cy - y) * ey, 0, length)
    d_line = np.hypot(x + tau * ex - cx, y + tau * ey - cy)
    ks = np.where(k == 0, 1.0, k)
    ox, oy = x - np.sin(psi) / ks, y + np.cos(psi) / ks
    rho = 1 / np.abs(ks)
    x1, y1, _ = _arc_states(x, y, psi, k, length)
    d_end = np.minimum(np.hypot(x - cx, y - cy), np.hypot(x1 - cx, y1 - cy))
    gamma = np.arctan2(cy - oy, cx - ox)
    beta0 = np.arctan2(y - oy, x - ox)
    inside = np.mod(np.sign(ks) * (gamma - beta0), 2 * np.pi) <= np.abs(k) * length
    d_arc = np.where(inside, np.abs(rho - np.hypot(cx - ox, cy - oy)), d_end)
    return np.where(k == 0, d_line, d_arc)


def brute_force(start, heading, speed, cmax, goal, center, radius, n=2000, seed=0, rounds=60):
    """Random shooting over turn / straight / any-rate turn, then the best turn-straight,
    refined by a vectorised local random search.

    Returns the shortest length found whose exact clearance is at least ``radius``.
    """
    r = speed / cmax
    gx, gy = goal
    cx, cy = center
    span = float(np.hypot(*np.subtract(goal, start))) + 2 * radius

    def evaluate(q: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        k1, l1, l2, k3, l3 = (np.atleast_1d(v) for v in q.T)
        k1, k3 = np.clip(k1, -1, 1) / r, np.clip(k3, -1, 1) / r
        l1, l2, l3 = np.abs(l1), np.abs(l2), np.abs(l3)
        zero = np.zeros_like(k1)
        x, y, psi = (
            np.full_like(k1, start[0]),
            np.full_like(k1, start[1]),
            np.full_like(k1, heading),
        )
        clear = np.full_like(k1, np.inf)
        for k, ell in ((k1, l1), (zero, l2), (k3, l3)):
            clear = np.minimum(clear, _piece_clearance(x, y, psi, k, ell, cx, cy))
            x, y, psi = _arc_states(x, y, psi, k, ell)
        best_len, best_clear = np.full_like(k1, np.inf), np.full_like(k1, -np.inf)
        for s in (1, -1):
            ox, oy = x - s * r * np.sin(psi), y + s * r * np.cos(psi)
            dx, dy = gx - ox, gy - oy
            h2 = dx**2 + dy**2 - r**2
            ell = np.sqrt(np.maximum(h2, 0))
            th = np.arctan2(dy, dx) - np.arctan2(-s * r, ell)
            a = np.mod(s * (th - psi), 2 * np.pi)
            c1 = _piece_clearance(x, y, psi, s * np.ones_like(a) / r, r * a, cx, cy)
            xa, ya, pa = _arc_states(x, y, psi, s * np.ones_like(a) / r, r * a)
            c2 = _piece_clearance(xa, ya, pa, zero, ell, cx, cy)
            tot = np.where(h2 >= 0, r * a + ell, np.inf)
            cl = np.minimum(np.minimum(c1, c2), clear)
            better = (cl >= radius) & (tot < best_len)
            best_len = np.where(better, tot, best_len)
            best_clear = np.where(better, cl, best_clear)
        return np.where(best_clear >= radius, l1 + l2 + l3 + best_len, np.inf), best_clear

    rng = np.random.default_rng(seed)
    q = np.column_stack(
        [
            rng.choice([-1.0, 1.0], n),
            rng.uniform(0, 2 * np.pi * r, n),
            rng.uniform(0, span, n),
            rng.uniform(-1, 1, n),
            rng.uniform(0, np.pi * r, n),
        ]
    )
    lengths, _ = evaluate(q)
    # Then a vectorised cross-entropy-like local search round the best shots.
    sigma = np.array([0.2, 0.05 * 2 * np.pi * r, 0.05 * span, 0.2, 0.05 * np.pi * r])
    for _ in range(rounds):
        elite = q[np.argsort(lengths)[:40]]
        trial = elite[rng.integers(0, len(elite), n)] + rng.normal(size=(n, 5)) * sigma
        ell, _ = evaluate(trial)
        q, lengths = np.vstack([elite, trial]), np.concatenate([np.sort(lengths)[:40], ell])
        sigma *= 0.8
    return float(np.min(lengths))


# --------------------------------------------------------------------------- tests


def test_paper_static_case_is_feasible_and_left() -> None:
    p = paper()
    check_path(p, (0, 0), math.pi / 2, V_P, C_P, GOAL_P, CENTER_P, R_P)
    assert p.side == "left"  # obstacle slightly east: pass west of it, clockwise round it
    assert p.method == "exact-static"
    assert [s.kind for s in p.segments] == ["arc", "line", "arc", "line"]
    turn, _, wrap, _ = p.segments
    assert turn.turn_rate == pytest.approx(C_P)  # left turn first
    assert wrap.turn_rate == pytest.approx(-V_P / R_P)  # round the safety circle clockwise
    assert p.time_s == pytest.approx(183.2728, abs=1e-3)
    assert p.time_s >= 60760 / 337
    assert p.length_m >= euclid_bound((0, 0), GOAL_P, CENTER_P, R_P)
    assert clearance(paper(sample_dt=0.01), CENTER_P) == pytest.approx(R_P, abs=1e-3)


def test_paper_mirror_swaps_side_keeps_time() -> None:
    p = paper()
    q = exact_static_optimum(
        (0.0, 0.0), math.pi / 2, V_P, C_P, GOAL_P, (-CENTER_P[0], CENTER_P[1]), R_P
    )
    assert q.side == "right"
    assert q.time_s == pytest.approx(p.time_s, rel=1e-12)
    np.testing.assert_allclose(q.x, -p.x, atol=1e-6)
    np.testing.assert_allclose(q.u, -p.u, atol=1e-12)


def test_obstacle_not_in_the_way_is_dubins_quarter_turn() -> None:
    r = 500.0
    p = exact_static_optimum((0, 0), 0.0, 50.0, 50.0 / r, (r, r + 2000.0), (0, -5000), 300)
    assert p.side == "direct"
    assert p.length_m == pytest.approx(r * math.pi / 2 + 2000.0, rel=1e-12)
    assert [s.kind for s in p.segments] == ["arc", "line"]
    assert p.segments[0].turn_rate == pytest.approx(0.1)


@pytest.mark.parametrize("seed", range(4))
def test_obstacle_not_in_the_way_matches_closed_form(seed: int) -> None:
    rng = np.random.default_rng(seed)
    start = rng.uniform(-2000, 2000, 2)
    goal = rng.uniform(-2000, 2000, 2)
    heading = rng.uniform(-np.pi, np.pi)
    speed, cmax = 60.0, 60.0 / rng.uniform(200, 600)
    center, radius = (2e5, 2e5), 1000.0
    p = exact_static_optimum(start, heading, speed, cmax, goal, center, radius)
    assert p.side == "direct"
    expected = dubins_to_point_cs(start, heading, speed / cmax, goal)
    if math.isfinite(expected) and [s.kind for s in p.segments][-1:] == ["line"]:
        assert p.length_m == pytest.approx(expected, rel=1e-9)
    else:  # goal inside a turning circle: the CC path beats any CS
        assert p.length_m <= expected * (1 + 1e-12)
    check_path(p, start, heading, speed, cmax, goal, center, radius)


def test_goal_inside_turning_circle_uses_two_turns() -> None:
    # Heading east, goal just left of ahead and inside the left turning circle.
    p = exact_static_optimum((0, 0), 0.0, 50.0, 0.1, (100.0, 50.0), (0, -3000), 500)
    assert [s.kind for s in p.segments] == ["arc", "arc"]
    assert p.segments[0].turn_rate == pytest.approx(-0.1)  # away first, then back
    assert p.segments[1].turn_rate == pytest.approx(0.1)
    check_path(p, (0, 0), 0.0, 50.0, 0.1, (100.0, 50.0), (0, -3000), 500)


def test_enclosing_arc_when_turn_rate_below_circle_rate() -> None:
    cmax = 0.03  # < V/R = 0.0562: the safety circle cannot be followed
    p = paper(max_turn_rate=cmax, sample_dt=0.01)
    assert V_P / cmax > R_P
    check_path(p, (0, 0), math.pi / 2, V_P, cmax, GOAL_P, CENTER_P, R_P)
    assert p.side == "left"
    assert set(np.round(np.abs(p.u), 12)) <= {0.0, cmax}
    assert clearance(p, CENTER_P) == pytest.approx(R_P, abs=1e-3)  # touches the circle
    assert p.time_s > paper().time_s  # a weaker turn costs time


@pytest.mark.parametrize(
    ("cmax", "heading", "seed"),
    [(0.1, math.pi / 2, 0), (0.03, math.pi / 2, 1), (0.1, -2.5, 2), (0.02, 0.3, 3)],
)
def test_no_brute_force_path_is_shorter(cmax: float, heading: float, seed: int) -> None:
    speed, radius = 100.0, 1500.0
    start, goal, center = (0.0, 0.0), (600.0, 9000.0), (300.0, 4500.0)
    p = exact_static_optimum(start, heading, speed, cmax, goal, center, radius)
    best = brute_force(start, heading, speed, cmax, goal, center, radius, seed=seed)
    assert p.length_m <= best * (1 + 1e-9)
    assert p.length_m >= euclid_bound(start, goal, center, radius)


def test_start_on_boundary_heading_tangent() -> None:
    # On the east point of the circle, heading north: round it counter-clockwise at once.
    radius = 1000.0
    p = exact_static_optimum((radius, 0), math.pi / 2, 50.0, 0.1, (-500, 3000), (0, 0), radius)
    assert p.side == "right"
    assert p.segments[0].kind == "arc"
    assert p.segments[0].turn_rate == pytest.approx(50.0 / radius)
    check_path(p, (radius, 0), math.pi / 2, 50.0, 0.1, (-500, 3000), (0, 0), radius)


def test_start_on_boundary_heading_inward_has_no_solution() -> None:
    with pytest.raises(NoSolutionError):
        exact_static_optimum((1000.0, 0.0), math.pi, 50.0, 0.1, (-5000, 0), (0, 0), 1000.0)


def test_goal_behind_obstacle_on_the_line_is_symmetric() -> None:
    args = ((0, 0), math.pi / 2, 50.0, 0.1, (0, 8000), (0, 4000), 1000.0)
    p = exact_static_optimum(*args)
    assert p.side in {"left", "right"}  # a tie: both sides are equally long
    check_path(p, *args)
    lower = euclid_bound((0, 0), (0, 8000), (0, 4000), 1000.0)
    assert lower <= p.length_m < lower + 100.0  # only the 500 m turn at the start costs
    # Nudging the obstacle either way picks the far side, with nearly the same time.
    east = exact_static_optimum(*args[:5], (1e-3, 4000), 1000.0)
    west = exact_static_optimum(*args[:5], (-1e-3, 4000), 1000.0)
    assert (east.side, west.side) == ("left", "right")
    assert east.time_s == pytest.approx(p.time_s, abs=1e-4)
    assert west.time_s == pytest.approx(east.time_s, rel=1e-12)


def test_heading_away_from_goal_turns_round() -> None:
    p = exact_static_optimum((0, 0), -math.pi / 2, 50.0, 0.1, (0, 8000), (300, 4000), 1000.0)
    assert p.segments[0].kind == "arc"
    assert p.segments[0].duration_s > math.pi / 2 / 0.1
    check_path(p, (0, 0), -math.pi / 2, 50.0, 0.1, (0, 8000), (300, 4000), 1000.0)


def test_goal_on_boundary_with_enclosing_arc() -> None:
    goal = (0.0, 3000.0)  # on the circle, seen from the south
    p = exact_static_optimum((0, -3000), math.pi / 2, 50.0, 0.02, goal, (0, 2000), 1000.0)
    check_path(p, (0, -3000), math.pi / 2, 50.0, 0.02, goal, (0, 2000), 1000.0)


_ON = 1000.0  # the safety radius of the next test


@pytest.mark.parametrize(
    ("start", "heading", "goal_angle", "brute_best"),
    [
        # Start and goal on the circle, 51 m apart, turn radius 330 m: the simple wrap
        # goes almost all the way round (6274 m); the optimum loops back instead.
        (
            (_ON * math.cos(2.4355624373344904), _ON * math.sin(2.4355624373344904)),
            3.461001710724932,
            2.3841306099504678,
            2024.31,  # a dense grid over turn / straight / turn-then-straight
        ),
        # Start just off the circle heading out, goal on the circle close by.
        ((867.31458225, -618.30265467), 5.563071440012311, -0.5897753426932433, 2057.70),
    ],
)
def test_start_and_goal_next_to_the_circle(
    start: tuple[float, float], heading: float, goal_angle: float, brute_best: float
) -> None:
    cmax = 100.0 / 330.0
    goal = (_ON * math.cos(goal_angle), _ON * math.sin(goal_angle))
    p = exact_static_optimum(start, heading, 100.0, cmax, goal, (0, 0), _ON, sample_dt=0.01)
    check_path(p, start, heading, 100.0, cmax, goal, (0, 0), _ON)
    assert p.length_m <= brute_best
    best = brute_force(start, heading, 100.0, cmax, goal, (0, 0), _ON, seed=1)
    assert p.length_m <= best * (1 + 1e-9)


def test_start_equals_goal_is_zero_time() -> None:
    p = exact_static_optimum((5, 5), 1.0, 50.0, 0.1, (5, 5), (0, 2000), 1000.0)
    assert p.time_s == 0.0 and p.segments == () and p.t.tolist() == [0.0]


def test_sampling_step_and_result_is_frozen() -> None:
    p = paper(sample_dt=0.5)
    np.testing.assert_allclose(np.diff(p.t[:-1]), 0.5)
    assert 0 < p.t[-1] - p.t[-2] <= 0.5
    with pytest.raises(AttributeError):
        p.time_s = 0.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"speed": 0.0}, "speed"),
        ({"speed": -1.0}, "speed"),
        ({"speed": math.nan}, "speed"),
        ({"max_turn_rate": 0.0}, "max_turn_rate"),
        ({"max_turn_rate": math.inf}, "max_turn_rate"),
        ({"radius": -5.0}, "radius"),
        ({"radius": math.inf}, "radius"),
        ({"sample_dt": 0.0}, "sample_dt"),
        ({"heading": math.nan}, "heading"),
        ({"start": (0.0, math.nan)}, "start"),
        ({"start": (0.0, 1.0, 2.0)}, "start"),
        ({"goal": "here"}, "goal"),
        ({"center": (math.inf, 0.0)}, "center"),
        ({"start": (0.0, 30380 * FT)}, "start"),  # inside the circle
        ({"goal": (500 * FT, 30380 * FT + 100.0)}, "goal"),  # inside the circle
    ],
)
def test_bad_input_names_the_field(kwargs: dict[str, object], field: str) -> None:
    args: dict[str, object] = {
        "start": (0.0, 0.0),
        "heading": math.pi / 2,
        "speed": V_P,
        "max_turn_rate": C_P,
        "goal": GOAL_P,
        "center": CENTER_P,
        "radius": R_P,
    } | kwargs
    with pytest.raises(InputError) as err:
        exact_static_optimum(**args)  # type: ignore[arg-type]
    assert err.value.field == field


# --------------------------------------------------------------------------- properties

_BASE = [
    # start, heading, speed, C, goal, center, radius  (r < R and r > R)
    ((0.0, 0.0), 1.2, 60.0, 0.1, (900.0, 7000.0), (400.0, 3500.0), 1200.0),
    ((0.0, 0.0), -0.4, 60.0, 0.02, (-800.0, 9000.0), (-300.0, 4000.0), 1200.0),
]


@settings(max_examples=8, deadline=None)
@given(
    case=st.sampled_from(_BASE),
    angle=st.floats(-math.pi, math.pi),
    shift=st.tuples(st.floats(-1e5, 1e5), st.floats(-1e5, 1e5)),
)
def test_rotation_and_translation_leave_time_unchanged(case, angle, shift) -> None:
    start, heading, speed, cmax, goal, center, radius = case
    base = exact_static_optimum(start, heading, speed, cmax, goal, center, radius)
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])

    def move(p):
        return rot @ np.asarray(p) + np.asarray(shift)

    q = exact_static_optimum(
        move(start), heading + angle, speed, cmax, move(goal), move(center), radius
    )
    assert q.time_s == pytest.approx(base.time_s, rel=1e-8)
    assert q.side == base.side


@settings(max_examples=6, deadline=None)
@given(case=st.sampled_from(_BASE), axis=st.floats(-math.pi, math.pi))
def test_mirror_swaps_side_keeps_time(case, axis) -> None:
    start, heading, speed, cmax, goal, center, radius = case
    base = exact_static_optimum(start, heading, speed, cmax, goal, center, radius)
    # Reflection across the line through the origin at angle `axis`.
    m = np.array(
        [[math.cos(2 * axis), math.sin(2 * axis)], [math.sin(2 * axis), -math.cos(2 * axis)]]
    )
    q = exact_static_optimum(
        m @ np.asarray(start), 2 * axis - heading, speed, cmax, m @ np.asarray(goal),
        m @ np.asarray(center), radius,
    )  # fmt: skip
    assert q.time_s == pytest.approx(base.time_s, rel=1e-8)
    swap = {"left": "right", "right": "left", "direct": "direct"}
    assert q.side == swap[base.side]
