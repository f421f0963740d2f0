"""Tests of the ``paper`` guidance law (Table 1 with Eqs. 28-35)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavoid.angles import wrap_pi
from uavoid.conflict.cpa import closest_approach
from uavoid.conflict.predict import predict_conflicts
from uavoid.errors import InputError
from uavoid.guidance.base import (
    LAWS,
    SIDE_LEFT,
    SIDE_NONE,
    SIDE_RIGHT,
    Command,
    GuidanceLaw,
    Observation,
    make_law,
)
from uavoid.guidance.paper import PaperLaw, PaperParams
from uavoid.guidance.tangents import maneuver_paths, tangent_cone

RP = 1000.0
V = 100.0
C = 0.05


def observe(
    intruders: Any,
    velocities: Any = None,
    *,
    position: Any = (0.0, 0.0),
    heading: float = math.pi / 2,
    goal: Any = (0.0, 10_000.0),
    dt: float = 1.0,
    limit: float = C,
    speed: float = V,
    mask: Any = None,
    accel: Any = None,
) -> Observation:
    """One encounter (E = 1): ownship, goal and M intruders."""
    ipos = np.asarray(intruders, dtype=float).reshape(1, -1, 2)
    m = ipos.shape[1]
    ivel = np.zeros_like(ipos) if velocities is None else np.asarray(velocities, float)
    return Observation(
        t=0.0,
        dt=dt,
        position=np.asarray(position, dtype=float).reshape(1, 2),
        heading=np.array([heading]),
        speed=np.array([speed]),
        max_turn_rate=np.array([limit]),
        goal=np.asarray(goal, dtype=float).reshape(1, 2),
        safety_radius=np.array([RP]),
        intruder_position=ipos,
        intruder_velocity=ivel.reshape(1, m, 2),
        intruder_acceleration=np.zeros((1, m)) if accel is None else np.reshape(accel, (1, m)),
        intruder_mask=np.ones((1, m), bool) if mask is None else np.reshape(mask, (1, m)),
        active=np.ones(1, bool),
    )


def stack(observations: list[Observation]) -> Observation:
    """Concatenate single-encounter observations into one batch."""
    fields = (
        "position",
        "heading",
        "speed",
        "max_turn_rate",
        "goal",
        "safety_radius",
        "intruder_position",
        "intruder_velocity",
        "intruder_acceleration",
        "intruder_mask",
        "active",
    )
    first = observations[0]
    cat = {f: np.concatenate([getattr(o, f) for o in observations]) for f in fields}
    return Observation(t=first.t, dt=first.dt, **cat)


# --- registration and parameters -------------------------------------------------------


def test_registered_and_protocol() -> None:
    assert LAWS["paper"] is PaperLaw
    law = make_law("paper", horizon=120.0)
    assert isinstance(law, PaperLaw) and isinstance(law, GuidanceLaw)
    assert law.params == PaperParams(horizon=120.0)
    law.reset(3)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"horizon": 0.0}, "horizon"),
        ({"horizon": math.nan}, "horizon"),
        ({"horizon": "60"}, "horizon"),
        ({"method": "best"}, "method"),
        ({"lookahead": 3.0}, "params"),
    ],
)
def test_bad_parameters(kwargs: dict[str, Any], field: str) -> None:
    with pytest.raises(InputError, match=field):
        PaperLaw(**kwargs)


def test_bad_dt() -> None:
    for dt in (0.0, -1.0, math.nan):
        with pytest.raises(InputError, match="dt"):
            PaperLaw().command(observe([[5000.0, 0.0]], dt=dt))


def test_nonfinite_active_input_is_an_error() -> None:
    obs = observe([[math.nan, 5000.0]])
    with pytest.raises(InputError, match="intruder_position"):
        PaperLaw().command(obs)


# --- Table 1 on one-step observations --------------------------------------------------


def test_no_conflict_steers_to_goal() -> None:
    # obstacle far off the path: u = wrap(bearing - psi) / dt, below the limit here
    cmd = PaperLaw().command(observe([[5000.0, 5000.0]], heading=math.pi / 2 + 0.01, dt=1.0))
    assert cmd.turn_rate[0] == pytest.approx(-0.01)
    assert not cmd.conflict[0] and cmd.side[0] == SIDE_NONE
    # heading south-west-ish: the wrapped error to the goal (north) is negative, u saturates at -C
    cmd = PaperLaw().command(observe([[5000.0, 5000.0]], heading=-3.0))
    assert cmd.turn_rate[0] == -C
    # no intruders at all
    cmd = PaperLaw().command(observe(np.zeros((0, 2)), heading=math.pi / 2 + 0.01, dt=1.0))
    assert cmd.turn_rate[0] == pytest.approx(-0.01) and not cmd.conflict[0]


@pytest.mark.parametrize(("offset", "side"), [(100.0, SIDE_LEFT), (-100.0, SIDE_RIGHT)])
def test_static_obstacle_off_the_path(offset: float, side: int) -> None:
    # heading north, obstacle 100 m east (right) of the path halfway: the rule turns left
    obstacle = np.array([offset, 5000.0])
    dt = 10.0  # a long step keeps u below the limit, so its value can be checked
    d = PaperLaw().decide(observe([obstacle], dt=dt, limit=1.0))
    assert d.command.conflict[0] and d.command.side[0] == side
    theta_c = math.atan2(obstacle[1], obstacle[0])
    theta = math.asin(RP / math.hypot(*obstacle))
    expected = theta_c + theta if side == SIDE_LEFT else theta_c - theta
    assert d.command.turn_rate[0] == pytest.approx((expected - math.pi / 2) / dt)
    assert np.sign(d.command.turn_rate[0]) == side  # left is positive u here
    # the static-equivalent obstacle is the obstacle itself, on both sides
    for o in (d.obstacle, d.obstacle_left, d.obstacle_right):
        np.testing.assert_allclose(o[0], obstacle)
    faster = d.time_left[0] < d.time_right[0]
    assert faster == (side == SIDE_LEFT)
    # the maneuvering times are Eq. 32's
    ml = maneuver_paths([0.0, 0.0], [0.0, 10_000.0], obstacle, RP)
    assert d.time_left[0] == pytest.approx(ml.left_length / V)
    assert d.time_right[0] == pytest.approx(ml.right_length / V)


def test_symmetric_tie_goes_right() -> None:
    # dead ahead: equal times; Table 1 flies left only if the right time is greater
    d = PaperLaw().decide(observe([[0.0, 5000.0]]))
    assert d.time_left[0] == pytest.approx(d.time_right[0])
    assert d.command.side[0] == SIDE_RIGHT and d.command.turn_rate[0] == -C


def test_sign_follows_the_wrapped_error_not_the_side() -> None:
    # ownship inside the circle with the obstacle behind it: theta = pi/2, the tangent
    # headings are square to the bearing, and the chosen side's heading error decides the sign
    d = PaperLaw().decide(observe([[-100.0, -500.0]], dt=100.0, limit=1.0))
    assert d.command.conflict[0]
    side = int(d.command.side[0])
    heading = d.heading_left[0] if side == SIDE_LEFT else d.heading_right[0]
    error = float(wrap_pi(heading - math.pi / 2))
    assert d.command.turn_rate[0] == pytest.approx(error / 100.0)
    assert side * d.command.turn_rate[0] < 0.0  # not Table 1's fixed sign per side
    # inside: the tangent is square to the bearing
    bearing = math.atan2(-500.0, -100.0)
    assert abs(wrap_pi(heading - bearing)) == pytest.approx(math.pi / 2)


def test_coincident_and_zero_speed() -> None:
    cmd = PaperLaw().command(observe([[0.0, 0.0]]))
    assert cmd.conflict[0] and np.isfinite(cmd.turn_rate[0]) and abs(cmd.turn_rate[0]) <= C
    cmd = PaperLaw().command(observe([[0.0, 0.0]], speed=0.0, position=(0.0, 10_000.0)))
    assert np.isfinite(cmd.turn_rate[0])


# --- several obstacles -----------------------------------------------------------------


def test_several_obstacles_earliest_conflict_first() -> None:
    near = [-100.0, 3000.0]  # slightly left, earlier: avoided first -> right turn
    far = [200.0, 7000.0]  # slightly right, later
    off = [8000.0, 1000.0]  # no conflict
    d = PaperLaw().decide(observe([far, off, near]))
    assert d.target[0] == 2
    assert d.conflict_time[0] == pytest.approx(30.0)
    np.testing.assert_allclose(d.obstacle[0], near)
    assert d.command.side[0] == SIDE_RIGHT
    # alone, the far one would be avoided on the other side
    d = PaperLaw().decide(observe([far, off]))
    assert d.target[0] == 0 and d.command.side[0] == SIDE_LEFT


def test_several_obstacles_tie_in_time_smaller_distance() -> None:
    d = PaperLaw().decide(observe([[-600.0, 5000.0], [300.0, 5000.0]]))
    assert d.target[0] == 1


def test_masked_and_inactive_do_not_matter() -> None:
    base = PaperLaw().decide(observe([[100.0, 5000.0]]))
    # a masked intruder dead ahead, with garbage in it, changes nothing
    obs = observe([[100.0, 5000.0], [math.nan, math.inf]], mask=[True, False])
    d = PaperLaw().decide(obs)
    assert d.command.turn_rate[0] == base.command.turn_rate[0] and d.target[0] == 0
    # every intruder masked: steer to the goal
    obs = observe([[0.0, 5000.0]], mask=[False], heading=math.pi / 2 + 0.01)
    cmd = PaperLaw().command(obs)
    assert not cmd.conflict[0] and cmd.turn_rate[0] == pytest.approx(-0.01)
    # an inactive encounter with NaN state: u = 0, no conflict, no effect on the others
    dead = observe([[0.0, 5000.0]], position=(math.nan, 0.0))
    dead = Observation(**{**dead.__dict__, "active": np.zeros(1, bool)})
    both = PaperLaw().command(stack([observe([[100.0, 5000.0]]), dead]))
    assert both.turn_rate.tolist() == [base.command.turn_rate[0], 0.0]
    assert both.conflict.tolist() == [True, False] and both.side.tolist() == [SIDE_LEFT, 0]


# --- moving obstacles (Eqs. 33-35) -----------------------------------------------------


def test_moving_obstacle_uses_b_and_c() -> None:
    # an intruder crossing from the east: A on the current line, B and C re-predicted
    p, v = np.array([3000.0, 5000.0]), np.array([-60.0, 0.0])
    d = PaperLaw().decide(observe([p], [v]))
    assert d.command.conflict[0]
    a = d.obstacle[0]
    np.testing.assert_allclose(a, p + v * 50.0, atol=1e-6)  # conflict at t = 50 s on x = 0
    cone = tangent_cone([0.0, 0.0], a, RP)
    for heading, got in (
        (cone.left_heading, d.obstacle_left[0]),
        (cone.right_heading, d.obstacle_right[0]),
    ):
        own = V * np.array([math.cos(heading), math.sin(heading)])
        t, _ = closest_approach(p, v - own)
        np.testing.assert_allclose(got, p + v * max(float(t), 0.0), atol=1e-6)
    # flying left the obstacle is met further west, right further east
    assert d.obstacle_left[0][0] < a[0] < d.obstacle_right[0][0]
    # left maneuver round B, right round C, tangent headings about them
    bl = maneuver_paths([0.0, 0.0], [0.0, 10_000.0], d.obstacle_left[0], RP)
    cr = maneuver_paths([0.0, 0.0], [0.0, 10_000.0], d.obstacle_right[0], RP)
    assert d.time_left[0] == pytest.approx(bl.left_length / V)
    assert d.time_right[0] == pytest.approx(cr.right_length / V)
    assert d.heading_left[0] == pytest.approx(wrap_pi(bl.left_heading))
    assert d.heading_right[0] == pytest.approx(wrap_pi(cr.right_heading))
    expected = SIDE_LEFT if d.time_right[0] > d.time_left[0] else SIDE_RIGHT
    assert d.command.side[0] == expected


def test_turning_obstacle_is_on_its_arc() -> None:
    # an intruder turning left ahead: A is the paper predictor's obstacle, on the arc
    p, v, acc = np.array([2000.0, 6000.0]), np.array([-80.0, 0.0]), 2.0
    obs = observe([p], [v], accel=[acc])
    d = PaperLaw().decide(obs)
    pred = predict_conflicts(
        obs.position,
        obs.velocity,
        obs.intruder_position,
        obs.intruder_velocity,
        obs.intruder_acceleration,
        obs.safety_radius,
        method="paper",
    )
    assert d.command.conflict[0] == bool(pred.distance[0, 0] <= RP)
    assert d.command.conflict[0]
    np.testing.assert_allclose(d.obstacle[0], pred.obstacle[0, 0])
    # on the intruder's turn circle: radius V^2 / a about the centre to its left
    speed = float(np.hypot(*v))
    centre = p + speed**2 / acc * np.array([-v[1], v[0]]) / speed
    assert np.hypot(*(d.obstacle[0] - centre)) == pytest.approx(speed**2 / acc)
    for o in (d.obstacle_left[0], d.obstacle_right[0]):
        assert np.hypot(*(o - centre)) == pytest.approx(speed**2 / acc)


def test_no_conflict_time_on_a_tangent_falls_back_to_a(monkeypatch: pytest.MonkeyPatch) -> None:
    real = PaperLaw._predict
    calls: list[int] = []

    def no_time_on_tangents(self: PaperLaw, *args: Any) -> tuple[Any, Any, Any]:
        time, dist, obst = real(self, *args)
        calls.append(time.ndim)
        if len(calls) > 1:  # the re-prediction along the tangents
            time = np.full_like(time, np.inf)
            obst = obst + 1e6  # must not be used
        return time, dist, obst

    monkeypatch.setattr(PaperLaw, "_predict", no_time_on_tangents)
    d = PaperLaw().decide(observe([[3000.0, 5000.0]], [[-60.0, 0.0]]))
    assert len(calls) == 2 and d.command.conflict[0]
    np.testing.assert_array_equal(d.obstacle_left[0], d.obstacle[0])
    np.testing.assert_array_equal(d.obstacle_right[0], d.obstacle[0])


def test_exact_method_runs() -> None:
    obs = observe([[2000.0, 6000.0], [0.0, 3000.0]], [[-80.0, 0.0], [0.0, 0.0]], accel=[2.0, 0.0])
    cmd = PaperLaw(method="exact").command(obs)
    assert cmd.conflict[0] and abs(cmd.turn_rate[0]) <= C


# --- properties ------------------------------------------------------------------------

coord = st.floats(-3000.0, 3000.0, allow_nan=False)
vel = st.floats(-150.0, 150.0, allow_nan=False)


@st.composite
def observations(draw: st.DrawFn) -> Observation:
    e = draw(st.integers(1, 4))
    m = draw(st.integers(0, 3))
    arr = lambda shape, s: np.array(  # noqa: E731
        draw(st.lists(s, min_size=int(np.prod(shape)), max_size=int(np.prod(shape))))
    ).reshape(shape)
    pos = arr((e, 2), coord)
    ipos = arr((e, m, 2), coord)
    # some intruders exactly on the ownship, some at rest
    on_top = arr((e, m), st.booleans())
    ipos = np.where(on_top[..., None], pos[:, None], ipos)
    moving = arr((e, m), st.sampled_from([0.0, 1.0]))
    ivel = arr((e, m, 2), vel) * moving[..., None]
    # some of the moving ones turn (positive left)
    accel = arr((e, m), st.sampled_from([0.0, 0.0, 2.0, -5.0])) * moving
    return Observation(
        t=0.0,
        dt=draw(st.sampled_from([0.1, 1.0, 5.0])),
        position=pos,
        heading=arr((e,), st.floats(-10.0, 10.0)),
        speed=arr((e,), st.sampled_from([0.0, 50.0, 100.0, 300.0])),
        max_turn_rate=arr((e,), st.sampled_from([0.0, 0.02, 0.1, 1.0])),
        goal=np.where(arr((e,), st.booleans())[:, None], pos, arr((e, 2), coord)),
        safety_radius=arr((e,), st.sampled_from([0.0, 300.0, 1000.0])),
        intruder_position=ipos,
        intruder_velocity=ivel,
        intruder_acceleration=accel,
        intruder_mask=arr((e, m), st.booleans()),
        active=arr((e,), st.booleans()),
    )


@settings(max_examples=150, deadline=None)
@given(observations())
def test_command_is_finite_and_bounded(obs: Observation) -> None:
    cmd = PaperLaw().command(obs)
    assert isinstance(cmd, Command)
    e = obs.n_encounters
    assert cmd.turn_rate.shape == (e,) and cmd.conflict.shape == (e,) and cmd.side.shape == (e,)
    assert cmd.side.dtype == np.int8 and cmd.conflict.dtype == np.bool_
    assert np.all(np.isfinite(cmd.turn_rate))
    assert np.all(np.abs(cmd.turn_rate) <= obs.max_turn_rate)
    assert np.all(cmd.turn_rate[~obs.active] == 0.0) and not cmd.conflict[~obs.active].any()
    assert np.all((cmd.side != 0) == cmd.conflict)


@settings(max_examples=60, deadline=None)
@given(observations())
def test_batch_equals_loop(obs: Observation) -> None:
    law = PaperLaw()
    batch = law.decide(obs)
    for i in range(obs.n_encounters):
        one = Observation(
            t=obs.t,
            dt=obs.dt,
            **{
                f: getattr(obs, f)[i : i + 1]
                for f in (
                    "position",
                    "heading",
                    "speed",
                    "max_turn_rate",
                    "goal",
                    "safety_radius",
                    "intruder_position",
                    "intruder_velocity",
                    "intruder_acceleration",
                    "intruder_mask",
                    "active",
                )
            },
        )
        single = law.decide(one)
        assert single.command.turn_rate[0] == batch.command.turn_rate[i]
        assert single.command.side[0] == batch.command.side[i]
        assert single.target[0] == batch.target[i]


# --- closed loop -----------------------------------------------------------------------


@pytest.mark.parametrize("scenario", ["paper-static-single", "paper-static-multi"])
def test_flies_the_static_scenarios_to_the_goal_and_chatters(scenario: str) -> None:
    from uavoid.io.scenario_file import load_scenario
    from uavoid.sim import simulate

    # (the simulator itself checks |u| <= C and finiteness at every step)
    run = simulate(load_scenario(scenario), PaperLaw()).single()
    assert run.arrived
    # a discrete-time law dips a hair into the circle; with several obstacles, riding one
    # circle past the goal's tangent point must not turn it back the long way (negative arc)
    assert run.min_separation_ratio > 0.99
    # the known weakness: once on the tangent the command flips sign from step to step
    assert run.turn_rate_sign_changes > 50
