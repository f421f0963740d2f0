"""The compiled step of ``near-optimal`` gives the commands of its numpy code, bit for bit."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavoid.guidance import _near_optimal_kernel as kernel
from uavoid.guidance.base import Observation
from uavoid.guidance.near_optimal import NearOptimal
from uavoid.io.scenario_file import load_scenario
from uavoid.sim import simulate
from uavoid.suite import random_suite

pytestmark = pytest.mark.skipif(not kernel.AVAILABLE, reason="numba is not installed")


def _runs(scenarios: object) -> tuple[object, object]:
    fast = simulate(scenarios, NearOptimal(compiled=True))
    slow = simulate(scenarios, NearOptimal(compiled=False))
    return fast, slow


def _assert_same(fast: object, slow: object) -> None:
    for a, b in zip(fast, slow, strict=True):  # type: ignore[call-overload]
        assert np.array_equal(a.u, b.u, equal_nan=True), a.scenario
        assert np.array_equal(a.side, b.side), a.scenario
        assert np.array_equal(a.conflict, b.conflict), a.scenario
        assert a.arrival_time_s == b.arrival_time_s


def test_the_compiled_law_is_in_use() -> None:
    assert NearOptimal()._compiled
    assert not NearOptimal(compiled=False)._compiled


def test_a_numba_that_cannot_be_imported_leaves_the_numpy_law(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(kernel, "_compiled", None)
    monkeypatch.setattr(kernel, "AVAILABLE", True)
    monkeypatch.setitem(sys.modules, "numba", None)  # import numba raises ImportError
    with pytest.warns(UserWarning, match="numba cannot be imported"):
        law = NearOptimal()
    assert not law._compiled
    assert not kernel.AVAILABLE
    obs = _one_observation(0.0, (20_000.0, 0.0), [(5_000.0, 300.0, 0.0, 0.0, False)])
    assert np.isfinite(law.command(obs).turn_rate).all()


@pytest.mark.parametrize("name", ["paper-crossing", "paper-head-on", "paper-static-multi"])
def test_paper_scenarios_fly_the_same_commands(name: str) -> None:
    fast, slow = _runs(load_scenario(name))
    _assert_same(fast, slow)


def test_straight_and_static_random_encounters_fly_the_same_commands() -> None:
    suite = random_suite(30, seed=1)
    picked = [suite[i] for i in (1, 8, 14)]  # static + straight, 2 static, straight
    for sc in picked:
        _assert_same(*_runs(sc))


def test_a_mixed_batch_flies_the_same_commands() -> None:
    # turning and weaving intruders beside straight ones: the compiled step keeps the
    # state (accelerations, manoeuvring flags, their history) that the numpy code uses
    suite = random_suite(30, seed=1)
    batch = [suite[i] for i in (10, 12, 16)] + [load_scenario("paper-crossing")]
    fast, slow = _runs(batch)
    _assert_same(fast, slow)


_coord = st.floats(-20_000.0, 20_000.0, allow_nan=False)
_vel = st.floats(-150.0, 150.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    heading=st.floats(-np.pi, np.pi),
    goal=st.tuples(_coord, _coord),
    intruders=st.lists(
        st.tuples(_coord, _coord, _vel, _vel, st.booleans()), min_size=1, max_size=4
    ),
)
def test_one_step_of_straight_intruders_is_the_same(
    heading: float, goal: tuple[float, float], intruders: list[tuple[float, ...]]
) -> None:
    obs = _one_observation(heading, goal, intruders)
    a = NearOptimal(compiled=True).command(obs)
    b = NearOptimal(compiled=False).command(obs)
    assert np.array_equal(a.turn_rate, b.turn_rate)
    assert np.array_equal(a.side, b.side)
    assert np.array_equal(a.conflict, b.conflict)


def _one_observation(
    heading: float, goal: tuple[float, float], intruders: list[tuple[float, ...]]
) -> Observation:
    m = len(intruders)
    pos = np.array([[[x, y] for x, y, *_ in intruders]])
    vel = np.array([[[vx, vy] if moving else [0.0, 0.0] for *_, vx, vy, moving in intruders]])
    return Observation(
        t=0.0,
        dt=0.1,
        position=np.zeros((1, 2)),
        heading=np.array([heading]),
        speed=np.array([100.0]),
        max_turn_rate=np.array([0.05]),
        goal=np.array([goal]),
        safety_radius=np.array([1828.8]),
        intruder_position=pos,
        intruder_velocity=vel,
        intruder_acceleration=np.zeros((1, m)),
        intruder_mask=np.ones((1, m), dtype=bool),
        active=np.array([True]),
    )
