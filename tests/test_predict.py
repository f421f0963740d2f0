"""Tests of uavoid.conflict.predict: the entry point the guidance laws call."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavoid.conflict.exact import exact_turning
from uavoid.conflict.predict import (
    PREDICTORS,
    ConflictPrediction,
    ConflictPredictor,
    ExactPredictor,
    PairStates,
    PaperPredictor,
    make_predictor,
    predict_conflicts,
    register_predictor,
)
from uavoid.conflict.turning import arc_state, predict_turning
from uavoid.errors import InputError
from uavoid.motion import Turn

V = 100.0
RP = 300.0
OWN_V = np.array([V, 0.0])
METHODS = ("paper", "exact")


def circler(bearing: float = -6.0) -> tuple[np.ndarray, np.ndarray, float]:
    """Sensed state of an intruder circling (5000, 0) at R = 1 km; at (6000, 0) at t = 60 s."""
    p = np.array([5000.0 + 1000.0 * math.cos(bearing), 1000.0 * math.sin(bearing)])
    v = V * np.array([-math.sin(bearing), math.cos(bearing)])
    return p, v, V**2 / 1000.0


def batch(e: int = 3, m: int = 4, seed: int = 0) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    own_p = rng.uniform(-1000.0, 1000.0, (e, 2))
    psi = rng.uniform(-math.pi, math.pi, e)
    own_v = V * np.stack([np.cos(psi), np.sin(psi)], axis=-1)
    ip = own_p[:, None] + rng.uniform(-8000.0, 8000.0, (e, m, 2))
    iv = rng.uniform(-120.0, 120.0, (e, m, 2))
    ia = rng.choice([0.0, 2.0, -4.0], (e, m))
    return own_p, own_v, ip, iv, ia


def test_registry() -> None:
    assert set(METHODS) <= set(PREDICTORS)
    for name in METHODS:
        p = make_predictor(name)
        assert isinstance(p, ConflictPredictor) and p.name == name
    assert isinstance(make_predictor("exact", resolution=0.05), ExactPredictor)
    with pytest.raises(InputError, match="method"):
        make_predictor("nope")
    with pytest.raises(ValueError, match="twice"):
        register_predictor("paper")(PaperPredictor)


@pytest.mark.parametrize("method", METHODS)
def test_contract_shapes_and_dtypes(method: str) -> None:
    own_p, own_v, ip, iv, ia = batch()
    p = predict_conflicts(own_p, own_v, ip, iv, ia, RP * 10, method=method, horizon=200.0)
    assert isinstance(p, ConflictPrediction)
    assert p.time.shape == p.distance.shape == p.conflict.shape == (3, 4)
    assert p.obstacle.shape == (3, 4, 2) and p.conflict.dtype == bool
    assert np.all(p.time >= 0.0) and not np.isnan(p.time).any()
    assert np.all(np.isfinite(p.obstacle))
    np.testing.assert_array_equal(p.conflict, (p.distance < RP * 10) & (p.time <= 200.0))
    # unbatched: one ownship (2,), M intruders (M, 2)
    one = predict_conflicts(
        own_p[1], own_v[1], ip[1], iv[1], ia[1], RP * 10, method=method, horizon=200.0
    )
    assert one.time.shape == (4,) and one.obstacle.shape == (4, 2)
    np.testing.assert_allclose(one.time, p.time[1], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(one.distance, p.distance[1], rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("method", METHODS)
def test_alternative_ownship_velocities(method: str) -> None:
    own_p, own_v, ip, iv, ia = batch()
    rot = np.array([[0.0, -1.0], [1.0, 0.0]])
    alt = np.stack([own_v, own_v @ rot.T])  # (2, E, 2): e.g. left and right headings
    p = predict_conflicts(own_p, alt, ip, iv, ia, RP * 10, method=method, horizon=200.0)
    assert p.time.shape == (2, 3, 4)
    for k in range(2):
        q = predict_conflicts(own_p, alt[k], ip, iv, ia, RP * 10, method=method, horizon=200.0)
        np.testing.assert_allclose(p.time[k], q.time, atol=1e-9)
        np.testing.assert_allclose(p.obstacle[k], q.obstacle, atol=1e-6)


@pytest.mark.parametrize("method", METHODS)
def test_mask(method: str) -> None:
    own_p, own_v, ip, iv, ia = batch()
    mask = np.ones((3, 4), dtype=bool)
    mask[0, 2:] = False
    ip = ip.copy()
    ip[0, 3] = np.nan  # padding may hold anything
    p = predict_conflicts(own_p, own_v, ip, iv, ia, 1e5, mask=mask, method=method, horizon=100.0)
    assert np.all(np.isinf(p.time[~mask])) and not p.conflict[~mask].any()
    assert np.all(p.conflict[mask])  # a 100 km radius: everyone real is in conflict
    assert np.all(np.isfinite(p.obstacle))
    ip[1, 0] = np.nan
    with pytest.raises(InputError, match="intruder_position"):
        predict_conflicts(own_p, own_v, ip, iv, ia, RP, mask=mask, method=method, horizon=100.0)


def test_paper_straight_is_eq17_and_obstacle_is_position_then() -> None:
    p = predict_conflicts(
        [0.0, 0.0],
        OWN_V,
        [[5000.0, 0.0], [8000.0, 300.0], [-2000.0, 0.0]],
        [[0.0, 0.0], [-V, 0.0], [-V, 0.0]],
        [0.0, 0.0, 0.0],
        500.0,
    )
    np.testing.assert_allclose(p.time, [50.0, 40.0, 0.0])
    np.testing.assert_allclose(p.distance, [0.0, 300.0, 2000.0])
    np.testing.assert_array_equal(p.conflict, [True, True, False])
    np.testing.assert_allclose(p.obstacle, [[5000.0, 0.0], [4000.0, 300.0], [-2000.0, 0.0]])


def test_paper_turning_uses_eqs_18_27_and_the_arc_position() -> None:
    ip, iv, ia = circler()
    p = predict_conflicts([0.0, 0.0], OWN_V, ip[None], iv[None], [ia], RP)
    c = predict_turning([0.0, 0.0], OWN_V, ip, iv, ia, RP)
    assert p.time[0] == c.time and p.distance[0] == c.distance and p.conflict[0]
    on_arc, _ = arc_state(ip, iv, ia, c.time)
    np.testing.assert_allclose(p.obstacle[0], on_arc)
    assert math.hypot(*(on_arc - [5000.0, 0.0])) == pytest.approx(1000.0)


def test_exact_without_motion_is_the_constant_turn() -> None:
    ip, iv, ia = circler()
    p = predict_conflicts([0.0, 0.0], OWN_V, ip[None], iv[None], [ia], RP, method="exact")
    r = exact_turning([0.0, 0.0], OWN_V, ip, iv, ia, RP)
    assert p.time[0] == pytest.approx(60.0, abs=1e-6)
    assert p.time[0] == float(r.t_conflict) and p.distance[0] == float(r.d_conflict)
    np.testing.assert_allclose(p.obstacle[0], [6000.0, 0.0], atol=1e-3)


def test_exact_with_motion_model() -> None:
    # the true motion is not what the sensed state says: the model wins
    own_p, own_v, ip, iv, ia = batch(e=2, m=3)
    rng = np.random.default_rng(5)
    model = Turn(ip.reshape(-1, 2) + 50.0, rng.uniform(-3, 3, 6), 90.0, rng.uniform(-3, 3, 6))
    model_t0 = Turn(
        model.position(10.0), model.heading(10.0), model.speed, model.accel
    )  # the same motion, re-based at t = 10 s
    p = predict_conflicts(
        own_p, own_v, ip, iv, ia, 2000.0, method="exact", horizon=150.0, motion=model, t0=10.0
    )
    q = predict_conflicts(
        own_p, own_v, ip, iv, ia, 2000.0, method="exact", horizon=150.0, motion=model_t0
    )
    np.testing.assert_allclose(p.time, q.time, atol=1e-6)
    np.testing.assert_allclose(p.obstacle, q.obstacle, atol=1e-4)
    np.testing.assert_allclose(
        p.obstacle.reshape(-1, 2), model.position(10.0 + p.time.reshape(-1)), atol=1e-9
    )
    with pytest.raises(InputError, match="horizon"):
        predict_conflicts(own_p, own_v, ip, iv, ia, RP, method="exact", motion=model)
    with pytest.raises(InputError, match="motion"):
        predict_conflicts(
            own_p,
            own_v,
            ip[:, :2],
            iv[:, :2],
            ia[:, :2],
            RP,
            method="exact",
            horizon=9.0,
            motion=model,
        )


def test_horizon_and_radius_per_encounter() -> None:
    ip = np.array([[[9000.0, 0.0]], [[9000.0, 0.0]]])
    iv = np.array([[[-V, 0.0]], [[-V, 0.0]]])
    p = predict_conflicts(np.zeros((2, 2)), OWN_V, ip, iv, 0.0, [RP, 1.0], horizon=60.0)
    np.testing.assert_array_equal(p.conflict, [[True], [True]])
    p = predict_conflicts(np.zeros((2, 2)), OWN_V, ip, iv, 0.0, [RP, 1.0], horizon=30.0)
    assert not p.conflict.any() and np.all(p.time == 30.0)  # clipped at the horizon
    q = predict_conflicts(np.zeros((2, 2)), OWN_V, ip, iv, 0.0, RP, method="exact", horizon=30.0)
    assert not q.conflict.any()


def test_custom_predictor_instance() -> None:
    @dataclass(frozen=True)
    class Never:
        name: ClassVar[str] = "never"

        def predict(self, pairs: PairStates, *, horizon, motion, t0):  # type: ignore[no-untyped-def]
            inf = np.full(pairs.shape, np.inf)
            return inf, inf, np.array(pairs.intruder_position)

    own_p, own_v, ip, iv, ia = batch()
    p = predict_conflicts(own_p, own_v, ip, iv, ia, RP, method=Never())
    assert not p.conflict.any()
    with pytest.raises(InputError, match="method"):
        predict_conflicts(own_p, own_v, ip, iv, ia, RP, method=3)  # type: ignore[arg-type]


def test_bad_input() -> None:
    own_p, own_v, ip, iv, ia = batch()
    with pytest.raises(InputError, match="safety_radius"):
        predict_conflicts(own_p, own_v, ip, iv, ia, -1.0)
    with pytest.raises(InputError, match="safety_radius"):
        predict_conflicts(own_p, own_v, ip, iv, ia, np.ones(5))
    with pytest.raises(InputError, match="horizon"):
        predict_conflicts(own_p, own_v, ip, iv, ia, RP, horizon=0.0)
    with pytest.raises(InputError, match="own_velocity"):
        predict_conflicts(own_p, own_v[:, :1], ip, iv, ia, RP)
    with pytest.raises(InputError, match="broadcast"):
        predict_conflicts(own_p, own_v, ip, iv, np.zeros((3, 5)), RP)
    bad = own_v.copy()
    bad[0, 0] = np.inf
    with pytest.raises(InputError, match="own_velocity"):
        predict_conflicts(own_p, bad, ip, iv, ia, RP)


# --- properties -------------------------------------------------------------------------

coord = st.floats(-10_000.0, 10_000.0)
vel = st.floats(-150.0, 150.0)
acc = st.sampled_from([0.0, 0.0, 1.5, -3.0, 8.0])


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.tuples(coord, coord, vel, vel, acc), min_size=1, max_size=5),
    st.sampled_from(METHODS),
    st.floats(200.0, 3000.0),
)
def test_batch_equals_loop(intruders: list, method: str, rp: float) -> None:
    arr = np.array(intruders)
    ip, iv, ia = arr[:, :2], arr[:, 2:4], arr[:, 4]
    own_v = np.array([80.0, 30.0])
    p = predict_conflicts([0.0, 0.0], own_v, ip, iv, ia, rp, method=method, horizon=300.0)
    for k in range(len(intruders)):
        q = predict_conflicts(
            [0.0, 0.0],
            own_v,
            ip[k : k + 1],
            iv[k : k + 1],
            ia[k : k + 1],
            rp,
            method=method,
            horizon=300.0,
        )
        assert q.time[0] == pytest.approx(p.time[k], abs=1e-6)
        assert q.distance[0] == pytest.approx(p.distance[k], abs=1e-6)
        assert q.conflict[0] == p.conflict[k]


@settings(max_examples=25, deadline=None)
@given(
    st.tuples(coord, coord, vel, vel, acc),
    st.sampled_from(METHODS),
    coord,
    coord,
    st.floats(-math.pi, math.pi),
)
def test_translation_rotation_invariance(
    intruder: tuple, method: str, dx: float, dy: float, rot: float
) -> None:
    ip, iv, ia = np.array(intruder[:2]), np.array(intruder[2:4]), intruder[4]
    own_v = np.array([80.0, 30.0])
    p0 = predict_conflicts(
        [0.0, 0.0], own_v, ip[None], iv[None], [ia], 1000.0, method=method, horizon=300.0
    )
    r = np.array([[math.cos(rot), -math.sin(rot)], [math.sin(rot), math.cos(rot)]])
    shift = np.array([dx, dy])
    p1 = predict_conflicts(
        shift,
        r @ own_v,
        (r @ ip + shift)[None],
        (r @ iv)[None],
        [ia],
        1000.0,
        method=method,
        horizon=300.0,
    )
    assert p1.distance[0] == pytest.approx(p0.distance[0], rel=1e-6, abs=1e-4)
    if abs(p0.distance[0] - 1000.0) > 1e-3:
        assert p1.conflict[0] == p0.conflict[0]
    if np.isfinite(p0.time[0]):
        np.testing.assert_allclose(p1.obstacle[0], r @ p0.obstacle[0] + shift, atol=1e-3)
