"""The compiled steps and predictions of ``near-optimal`` give its numpy code's bits."""

from __future__ import annotations

import inspect
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavoid.conflict import turn_distance
from uavoid.guidance import _near_optimal_kernel as kernel
from uavoid.guidance import _predict_kernel as pk
from uavoid.guidance import near_optimal, weave
from uavoid.guidance.base import Observation
from uavoid.guidance.near_optimal import NearOptimal, _Wave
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
        assert np.array_equal(a.arrival_time_s, b.arrival_time_s, equal_nan=True), a.scenario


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


@pytest.mark.slow
def test_turning_and_weaving_random_encounters_fly_the_same_commands() -> None:
    # the compiled least distances (turning, weaving, straight on after them) of the
    # numpy steps: three-intruder encounters with a weaving one (the plans that change
    # most), a turning pair, a lone weave; their first 100 s, as one batch
    suite = random_suite(200, seed=1)
    batch = [suite[i] for i in (9, 79, 168, 195)]
    fast = simulate(batch, NearOptimal(compiled=True), max_time=100.0)
    slow = simulate(batch, NearOptimal(compiled=False), max_time=100.0)
    _assert_same(fast, slow)


@pytest.mark.slow
def test_encounters_replayed_from_tracks_fly_the_same_commands() -> None:
    # recorded tracks ripple: intruders that are taken as manoeuvring, then as holding
    # their turn again (the reference acceleration moved), in the compiled state update
    # as in numpy's; a fast turning intruder (0103) and a weaving one beside a turning
    # one (0148), their first 80 s
    from uavoid.suite import replayed

    suite = random_suite(200, seed=1)
    batch = [replayed(suite[i]) for i in (103, 148)]
    fast = simulate(batch, NearOptimal(compiled=True), max_time=80.0)
    slow = simulate(batch, NearOptimal(compiled=False), max_time=80.0)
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


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_compiled_least_distances_are_the_numpy_bits(
    seed: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    # straight, static, turning, fast manoeuvring and weaving intruders, masked or not,
    # one position per encounter or per candidate, with and without a time shift
    rng = np.random.default_rng(seed)
    e, k, m = 6, 5, 4
    r = rng.uniform(-15_000.0, 15_000.0, (e, m, 2))
    v = rng.uniform(-150.0, 150.0, (e, m, 2))
    v[0, 0] = 0.0  # static
    acc = np.where(rng.random((e, m)) < 0.6, rng.uniform(-3.0, 3.0, (e, m)), 0.0)
    acc[0, 0] = 0.0
    mask = rng.random((e, m)) < 0.9
    heads = rng.uniform(-np.pi, np.pi, (e, k))
    vel = 100.0 * np.stack([np.cos(heads), np.sin(heads)], axis=-1)
    horizon = rng.uniform(0.0, 300.0, (e, k))
    horizon[0, 0] = 0.0
    man = rng.random((e, m)) < 0.4
    omega = np.where(rng.random((e, m)) < 0.4, rng.uniform(0.01, 0.3, (e, m)), 0.0)
    wave = _Wave(omega, rng.uniform(0.1, 2.0, (e, m)), rng.uniform(-np.pi, np.pi, (e, m)))
    t0 = rng.uniform(0.0, 30.0, (e, k))
    r_k = r[:, None] + rng.normal(0.0, 500.0, (e, k, m, 2))  # per candidate
    fast, slow = NearOptimal(), NearOptimal(compiled=False)
    assert fast._least is not None and slow._least is None
    for args in (
        (r, v, acc, mask, vel, horizon, man),
        (r, v, acc, mask, vel, horizon, man, wave),
        (r_k, np.broadcast_to(v[:, None], r_k.shape), acc, mask, vel, horizon, man, wave, t0),
    ):
        d_s, t_s = slow._least_distance(*args)  # type: ignore[arg-type]
        with monkeypatch.context() as patch:  # (the numpy code is not run: it would call this)
            patch.setattr(near_optimal, "hmd_straight", None)
            d_f, t_f = fast._least_distance(*args)  # type: ignore[arg-type]
        np.testing.assert_array_equal(d_f, d_s)
        np.testing.assert_array_equal(t_f, t_s)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_compiled_predictions_are_the_numpy_bits(seed: int) -> None:
    rng = np.random.default_rng(seed)
    e, k, m = 6, 7, 4
    r = rng.uniform(-15_000.0, 15_000.0, (e, m, 2))
    v = rng.uniform(-150.0, 150.0, (e, m, 2))
    v[0, 0] = 0.0
    acc = np.where(rng.random((e, m)) < 0.6, rng.uniform(-3.0, 3.0, (e, m)), 0.0)
    man = rng.random((e, m)) < 0.4
    omega = np.where(rng.random((e, m)) < 0.4, rng.uniform(0.01, 0.3, (e, m)), 0.0)
    wave = _Wave(omega, rng.uniform(0.1, 2.0, (e, m)), rng.uniform(-np.pi, np.pi, (e, m)))
    tau = rng.uniform(0.0, 300.0, (e, k))
    tau[:, 0] = 0.0
    fast, slow = NearOptimal(), NearOptimal(compiled=False)
    assert fast._ahead is not None and slow._ahead is None
    for args in ((r, v, acc, man, tau), (r, v, acc, man, tau, wave), (r, v, 0 * acc, man, tau)):
        for x, y in zip(fast._predict(*args), slow._predict(*args), strict=True):  # type: ignore[arg-type]
            np.testing.assert_array_equal(x, y)


def test_the_prediction_kernel_keeps_the_numpy_constants() -> None:
    assert pk._MAX_TURN_RATE == turn_distance.MAX_TURN_RATE
    assert pk._TINY_RATE == turn_distance._TINY_RATE
    assert (
        pk._TOLERANCE
        == inspect.signature(turn_distance.least_distance_turn).parameters["tol"].default
    )
    assert (
        pk._SAMPLE_S == inspect.signature(weave.least_distance_weave).parameters["sample_s"].default
    )
