"""The batch simulator: exact propagation, unbiased arrival, batch == singles, metrics."""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavoid.errors import InputError, UavoidError
from uavoid.guidance.base import SIDE_LEFT, Command, Observation
from uavoid.io.scenario_file import builtin_ids, load_scenario
from uavoid.motion import CosineTurn, Static, Straight, Turn
from uavoid.scenario import MAX_STEPS, Intruder, Scenario
from uavoid.sim import METRIC_KEYS, BatchResult, simulate
from uavoid.sim.simulator import _arc, _closest_to_goal, _inside_fraction, _Traffic
from uavoid.units import FT


class ConstantLaw:
    """A test law: the same turn rate at every step (optionally a sequence)."""

    name: ClassVar[str] = "constant"

    def __init__(self, u: float | list[float]) -> None:
        self.values = [u] if isinstance(u, float | int) else list(u)
        self.k = 0
        self.seen: list[Observation] = []

    def reset(self, n_encounters: int) -> None:
        self.k = 0
        self.seen = []

    def command(self, obs: Observation) -> Command:
        self.seen.append(obs)
        u = self.values[min(self.k, len(self.values) - 1)]
        self.k += 1
        n = obs.n_encounters
        return Command(
            turn_rate=np.full(n, float(u)),
            conflict=np.full(n, u != 0.0),
            side=np.full(n, SIDE_LEFT if u > 0 else 0, dtype=np.int8),
        )


def make(
    *,
    goal: tuple[float, float] = (0.0, 10_000.0),
    heading: float = np.pi / 2,
    speed: float = 100.0,
    dt: float = 0.1,
    max_time: float = 600.0,
    tolerance: float = 1.0,
    radius: float = 500.0,
    max_turn_rate: float = 0.1,
    intruders: tuple[Intruder, ...] = (),
    name: str = "test",
) -> Scenario:
    return Scenario(
        name=name,
        description="",
        display_units="m",
        dt=dt,
        max_time=max_time,
        position=np.zeros(2),
        heading=heading,
        speed=speed,
        max_turn_rate=max_turn_rate,
        goal=np.array(goal),
        goal_tolerance=tolerance,
        safety_radius=radius,
        intruders=intruders,
    )


def test_constant_turn_is_an_exact_circle() -> None:
    v, c = 100.0, 0.05
    s = make(goal=(1e6, 1e6), speed=v, max_turn_rate=c, dt=0.37, max_time=200.0)
    run = simulate(s, ConstantLaw(c)).single()
    assert not run.arrived
    t = run.t
    psi = np.pi / 2 + c * t
    r = v / c
    centre = np.array([-r, 0.0])  # left turn from north: centre to the west
    expected = centre + r * np.stack([np.sin(psi), -np.cos(psi)], axis=-1)
    got = np.stack([run.x, run.y], axis=-1)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * r)
    np.testing.assert_allclose(np.hypot(*(got - centre).T), r, rtol=1e-12)
    np.testing.assert_allclose(np.cos(run.psi), np.cos(psi), atol=1e-12)


@pytest.mark.parametrize("dt", [0.1, 0.37, 1.0])
@pytest.mark.parametrize("tolerance", [1.0, 100 * FT, 500 * FT])
@pytest.mark.parametrize("course_deg", [0.0, 33.0])
def test_straight_arrival_is_unbiased_by_tolerance_and_dt(
    dt: float, tolerance: float, course_deg: float
) -> None:
    v, distance = 337 * FT, 60760 * FT
    heading = np.pi / 2 - np.radians(course_deg)
    goal = distance * np.array([np.cos(heading), np.sin(heading)])
    s = make(goal=tuple(goal), heading=heading, speed=v, dt=dt, tolerance=tolerance)
    run = simulate(s, "goal").single()
    assert run.arrived
    assert run.arrival_time_s == pytest.approx(distance / v, rel=1e-9)
    assert run.path_length_m == pytest.approx(distance, rel=1e-9)
    assert run.t[-1] == run.arrival_time_s
    assert np.hypot(run.x[-1] - goal[0], run.y[-1] - goal[1]) < 1e-6
    assert abs(run.time_over_straight_s) < 1e-9 * distance / v


def test_a_long_step_cannot_jump_over_the_tolerance_disc() -> None:
    s = make(goal=(0.0, 10_000.0), dt=7.0, tolerance=1.0, max_time=300.0)
    run = simulate(s, "goal").single()
    assert run.arrived and run.arrival_time_s == pytest.approx(100.0, rel=1e-12)


@pytest.mark.parametrize("angle", [0.3, 1.0, 2.5])
def test_arrival_on_an_arc_is_the_closest_approach_on_the_arc(angle: float) -> None:
    v, c = 100.0, 0.05
    r = v / c
    centre = np.array([-r, 0.0])
    psi = np.pi / 2 + angle
    goal = centre + r * np.array([np.sin(psi), -np.cos(psi)])
    for dt, tolerance in ((0.1, 1.0), (1.3, 40.0), (3.0, 150.0)):
        s = make(goal=tuple(goal), speed=v, max_turn_rate=c, dt=dt, tolerance=tolerance)
        run = simulate(s, ConstantLaw(c)).single()
        assert run.arrived
        assert run.arrival_time_s == pytest.approx(angle / c, rel=1e-9)


def test_time_limit() -> None:
    s = make(goal=(0.0, 10_000.0), max_time=10.0)
    run = simulate(s, "goal").single()
    assert not run.arrived
    assert np.isnan(run.arrival_time_s) and np.isnan(run.time_over_straight_s)
    assert run.end_time_s == pytest.approx(10.0)
    assert run.path_length_m == pytest.approx(1000.0)
    assert run.metrics()["arrival_time_s"] is None
    assert len(run.t) == 101
    # overriding the limit
    longer = simulate(s, "goal", max_time=200.0).single()
    assert longer.arrived


def test_metrics_keys_and_json() -> None:
    run = simulate(load_scenario("paper-static-single"), "goal").single()
    metrics = run.metrics()
    assert tuple(metrics) == METRIC_KEYS
    assert set(metrics) == {
        "scenario", "law", "arrived", "arrival_time_s", "path_length_m", "min_separation_m",
        "min_separation_ratio", "time_in_violation_s", "turn_rate_sign_changes",
        "turn_rate_total_variation", "decision_time_median_us",
    }  # fmt: skip
    assert metrics["scenario"] == "paper-static-single" and metrics["law"] == "goal"
    json.dumps(metrics, allow_nan=False)
    assert metrics["turn_rate_sign_changes"] == 0
    assert metrics["decision_time_median_us"] > 0


def test_minimum_separation_is_continuous_and_violation_time_exact() -> None:
    v, rp, b = 100.0, 500.0, 120.0
    # static obstacle b right of the path, passed between samples (dt = 1.3 s)
    obstacle = Intruder("o", Static([b, 4321.0]))
    s = make(speed=v, radius=rp, dt=1.3, intruders=(obstacle,))
    run = simulate(s, "goal").single()
    assert run.intruder_distance.min() > b + 1.0  # the samples miss the closest point
    assert run.min_separation_m == pytest.approx(b, rel=1e-9)
    assert run.min_separation_ratio == pytest.approx(b / rp, rel=1e-9)
    assert run.time_in_violation_s == pytest.approx(2 * np.sqrt(rp**2 - b**2) / v, rel=1e-9)
    # an intruder head-on with a lateral offset: closing at 2 V, CPA between samples
    head_on = Intruder("h", Straight([[b, 10_000.0 + 123.0]], -np.pi / 2, v))
    s = make(speed=v, radius=rp, dt=1.0, intruders=(head_on,), goal=(0.0, 20_000.0))
    run = simulate(s, "goal").single()
    assert run.min_separation_m == pytest.approx(b, rel=1e-9)
    assert run.time_in_violation_s == pytest.approx(2 * np.sqrt(rp**2 - b**2) / (2 * v), rel=1e-9)


def test_min_separation_of_a_turning_pair_matches_a_fine_scan() -> None:
    s = load_scenario("paper-turning")
    run = simulate(s, ConstantLaw(0.02), max_time=150.0, dt=0.9).single()
    # brute force on the exact motions
    t = np.linspace(0.0, run.end_time_s, 400_001)
    psi = s.heading + 0.02 * t
    r = s.speed / 0.02
    own = s.position + r * np.stack(
        [np.sin(psi) - np.sin(s.heading), np.cos(s.heading) - np.cos(psi)], axis=-1
    )
    other = s.traffic.position(t[:, None])[:, 0]
    scan = np.hypot(*(other - own).T).min()
    assert run.min_separation_m <= scan + 1e-9
    assert run.min_separation_m == pytest.approx(scan, abs=1e-3)


def _strip(result: BatchResult, e: int) -> dict[str, object]:
    m = result[e].metrics()
    m.pop("decision_time_median_us")
    return m


def _same_metrics(a: dict[str, object], b: dict[str, object]) -> None:
    # numpy's SIMD and scalar loops may round differently in the last bit
    assert a.keys() == b.keys()
    for key, value in a.items():
        if isinstance(value, float):
            assert b[key] == pytest.approx(value, rel=1e-12, abs=1e-9), key
        else:
            assert b[key] == value, key


def test_batch_equals_a_loop_of_singles() -> None:
    scenarios = [load_scenario(i) for i in builtin_ids()]
    scenarios.append(make(goal=(300.0, 900.0), name="short"))  # no intruders, padded
    scenarios.append(dataclasses.replace(scenarios[2], max_time=30.0, name="cut"))
    batch = simulate(scenarios, "goal", dt=0.3)
    assert len(batch) == len(scenarios)
    assert batch.intruder_mask.sum(axis=1).tolist() == [len(s.intruders) for s in scenarios]
    for e, s in enumerate(scenarios):
        single = simulate(s, "goal", dt=0.3)
        _same_metrics(_strip(batch, e), _strip(single, 0))
        one, many = single.single(), batch[e]
        assert many.t.shape == one.t.shape
        for name in ("t", "x", "y", "psi", "u", "intruder_x", "intruder_y", "intruder_distance"):
            np.testing.assert_allclose(
                getattr(many, name), getattr(one, name), rtol=1e-12, atol=1e-9, err_msg=name
            )
        np.testing.assert_array_equal(many.conflict, one.conflict)
    assert batch.step_active[0] == len(scenarios) and batch.step_active[-1] >= 1
    assert not batch[-1].arrived and batch[-2].arrived
    # a finished encounter is frozen: rows past its end repeat its final sample
    short = int(batch.n_samples[-2])
    assert short < batch.x.shape[0]
    assert (batch.x[short - 1 :, -2] == batch.x[short - 1, -2]).all()


def test_an_encounter_flies_the_same_bits_alone_and_in_a_batch() -> None:
    # (the random suite's static, straight, turning and weaving intruders, under the
    # near-optimal law with its turning least distances and weave fits: a campaign's
    # row is what the encounter gives when it is flown on its own)
    from uavoid.guidance.near_optimal import NearOptimal
    from uavoid.suite import random_suite

    kinds = set()
    suite = [dataclasses.replace(s, max_time=25.0) for s in random_suite(10, seed=1)]
    for s in suite:
        kinds |= {type(i.motion).__name__ for i in s.intruders}
    assert {"CosineTurn", "Turn", "Static"} <= kinds
    batch = simulate(suite, NearOptimal())
    for e, s in enumerate(suite):
        one, many = simulate(s, NearOptimal()).single(), batch[e]
        for name in ("x", "y", "psi", "u", "intruder_x", "intruder_y"):
            np.testing.assert_array_equal(getattr(many, name), getattr(one, name), name)


def test_one_encounter_heading_wrap_leaves_the_others_bits() -> None:
    # one ownship turns across +-pi, where its heading is wrapped; wrapping is not
    # exact, so the others' headings (in (-pi, pi] already) must not be wrapped with it
    # (random-s1-0179 moved random-s1-0188's heading by a rounding at 37 s)
    across = make(heading=3.1, goal=(-10_000.0, -1_000.0), max_time=5.0, name="across")
    others = [
        make(heading=h, goal=(10_000.0 * np.cos(h + 0.4), 10_000.0 * np.sin(h + 0.4)),
             max_time=5.0, name=f"other{k}")
        for k, h in enumerate(np.linspace(-3.0, 3.0, 13))
    ]  # fmt: skip
    batch = simulate([across, *others], "goal")
    assert np.abs(batch[0].psi).max() <= np.pi and batch[0].psi[-1] < 0.0  # it wrapped
    for e, s in enumerate(others, start=1):
        np.testing.assert_array_equal(batch[e].psi, simulate(s, "goal").single().psi)


def test_merged_weaving_intruders_keep_their_own_bits() -> None:
    rng = np.random.default_rng(5)
    models = [
        CosineTurn(rng.uniform(-5e3, 5e3, 2), rng.uniform(-3, 3), rng.uniform(50, 200),
                   rng.uniform(-2, 2), rng.uniform(30, 300), rng.uniform(-3, 3))
        for _ in range(9)
    ]  # fmt: skip
    scenarios = [
        make(intruders=(Intruder("w", m),), name=f"e{k}", goal=(0.0, 1e5))
        for k, m in enumerate(models)
    ]
    traffic = _Traffic.build(scenarios)
    alone = [_Traffic.build([s]) for s in scenarios]
    for t in (0.0, 3.1, 77.7, 250.0, 1234.5, 41.0):
        pos, vel, _ = traffic.state(t)
        for e, single in enumerate(alone):
            p1, v1, _ = single.state(t)
            np.testing.assert_array_equal(pos[e, 0], p1[0, 0])
            np.testing.assert_array_equal(vel[e, 0], v1[0, 0])


def test_determinism() -> None:
    scenarios = [load_scenario(i) for i in builtin_ids()]
    a, b = simulate(scenarios, "goal", dt=0.3), simulate(scenarios, "goal", dt=0.3)
    for e in range(len(scenarios)):
        assert _strip(a, e) == _strip(b, e)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.intruder_distance, b.intruder_distance)


def test_record_false_keeps_the_same_metrics() -> None:
    scenarios = [load_scenario(i) for i in builtin_ids()]
    full = simulate(scenarios, "goal", dt=0.3)
    lean = simulate(scenarios, "goal", dt=0.3, record=False)
    assert not lean.recorded and lean.x.shape == (0, len(scenarios))
    for e in range(len(scenarios)):
        assert _strip(full, e) == _strip(lean, e)
    with pytest.raises(InputError, match="record"):
        lean[0].to_csv("never.csv")
    with pytest.raises(InputError, match="record = 'no': must be True or False"):
        simulate(scenarios[0], "goal", record="no")  # type: ignore[arg-type]


def test_observation_carries_the_intruders_state() -> None:
    s = load_scenario("paper-turning")
    law = ConstantLaw(0.0)
    simulate(s, law, max_time=2.0)
    model = s.intruders[0].motion
    for obs in law.seen:
        assert obs.t == pytest.approx(round(obs.t / 0.1) * 0.1)
        np.testing.assert_allclose(obs.intruder_position[0], model.position(obs.t), rtol=1e-13)
        np.testing.assert_allclose(obs.intruder_velocity[0], model.velocity(obs.t), rtol=1e-13)
        np.testing.assert_allclose(obs.intruder_acceleration[0], -3.37 * FT, rtol=1e-13)
        assert obs.intruder_mask.tolist() == [[True]] and obs.active.tolist() == [True]
        with pytest.raises(ValueError, match="read-only"):
            obs.position[0, 0] = 1.0


def test_sign_changes_and_total_variation() -> None:
    s = make(goal=(1e5, 1e5), max_time=0.7)
    run = simulate(s, ConstantLaw([0.1, 0.0, -0.1, -0.1, 0.05, 0.0, 0.0])).single()
    assert run.turn_rate_sign_changes == 2
    assert run.turn_rate_total_variation == pytest.approx(0.1 + 0.1 + 0.0 + 0.15 + 0.05)
    assert run.side[:3].tolist() == [1, 0, 0] and run.conflict[:3].tolist() == [True, False, True]
    assert np.isnan(run.u[-1])


def test_contract_violations_name_the_law() -> None:
    s = make()
    with pytest.raises(UavoidError, match=r"'constant'.*exceeds max_turn_rate"):
        simulate(s, ConstantLaw(0.2))
    with pytest.raises(UavoidError, match=r"'constant'.*not finite"):
        simulate(s, ConstantLaw([0.0, float("nan")]))


def test_one_dt_per_batch() -> None:
    a, b = make(dt=0.1, name="a"), make(dt=0.2, name="b")
    with pytest.raises(InputError, match="different steps") as info:
        simulate([a, b], "goal")
    assert info.value.field == "dt"
    both = simulate([a, b], "goal", dt=0.5)
    assert both.dt == 0.5 and both.arrived.all()
    with pytest.raises(InputError):
        simulate([], "goal")
    with pytest.raises(InputError, match="unknown guidance law"):
        simulate(a, "no-such-law")


def test_dt_override_is_checked_against_max_time() -> None:
    a = make(dt=0.1, name="a")
    # (a step past the time limit flew one step and judged the encounter on it)
    with pytest.raises(InputError, match="must not exceed max_time") as info:
        simulate(a, "goal", dt=2.0 * a.max_time)
    assert info.value.field == "dt"
    with pytest.raises(InputError, match="must not exceed max_time"):
        simulate(a, "goal", dt=0.5, max_time=0.25)
    # (numpy's MemoryError for the histories before)
    with pytest.raises(InputError, match="steps, more than") as info:
        simulate(a, "goal", dt=a.max_time / (MAX_STEPS + 1.0))
    assert info.value.field == "dt"


def test_to_csv_and_to_pandas(tmp_path: Path) -> None:
    run = simulate(load_scenario("paper-static-multi"), "goal", max_time=5.0).single()
    path = tmp_path / "run.csv"
    run.to_csv(path, length_unit="ft")
    rows = list(csv.reader(path.read_text().splitlines()))
    assert rows[0][:5] == ["t", "x", "y", "psi", "u"]
    assert rows[0][8:11] == ["obstacle-1_x", "obstacle-1_y", "obstacle-1_distance"]
    assert rows[1][:3] == ["[s]", "[ft]", "[ft]"]
    assert len(rows) == 2 + len(run.t)
    assert float(rows[2][9]) == pytest.approx(17000.0)
    batch_csv = tmp_path / "metrics.csv"
    simulate(load_scenario("paper-head-on"), "goal", record=False).to_csv(batch_csv)
    assert batch_csv.read_text().splitlines()[0].split(",") == list(METRIC_KEYS)
    pd = pytest.importorskip("pandas")
    frame = run.to_pandas()
    assert isinstance(frame, pd.DataFrame) and len(frame) == len(run.t)
    assert frame.attrs["units"]["x"] == "m"


def test_merged_traffic_matches_the_motion_models() -> None:
    rng = np.random.default_rng(3)
    models = []
    for k in range(12):
        p = rng.uniform(-5e3, 5e3, 2) + np.array([0.0, 2e4])
        if k % 3 == 0:
            models.append(Static(p))
        elif k % 3 == 1:
            models.append(Straight(p, rng.uniform(-3, 3), rng.uniform(0, 200)))
        else:
            models.append(Turn(p, rng.uniform(-3, 3), rng.uniform(50, 200), rng.uniform(-5, 5)))
    # encounters with 0 to 3 intruders, in a mixed order
    sizes = [3, 0, 2, 1, 3, 3]
    scenarios, start = [], 0
    for e, n in enumerate(sizes):
        own = tuple(Intruder(f"i{j}", models[start + j]) for j in range(n))
        scenarios.append(make(intruders=own, name=f"e{e}", goal=(0.0, 1e5)))
        start += n
    traffic = _Traffic.build(scenarios)
    assert not traffic.dense and traffic.n == sum(sizes)
    for t in (0.0, 17.3, 301.0):
        pos, vel, acc = traffic.state(t)
        for e, s in enumerate(scenarios):
            for m, intruder in enumerate(s.intruders):
                model = intruder.motion
                np.testing.assert_allclose(pos[e, m], model.position(t)[0], rtol=1e-13, atol=1e-9)
                np.testing.assert_allclose(vel[e, m], model.velocity(t)[0], rtol=1e-13, atol=1e-12)
                assert acc[e, m] == pytest.approx(model.lateral_acceleration(t)[0], abs=1e-15)
            assert not pos[e, len(s.intruders) :].any()
    times = rng.uniform(0, 100, (2, traffic.n))
    flat = traffic.flat("position", times, True)
    for j in range(traffic.n):
        e = traffic.encounter[j]
        m = traffic.slot[j] - e * traffic.width
        model = scenarios[e].intruders[m].motion
        for row in range(2):
            np.testing.assert_allclose(flat[row, j], model.position(times[row, j])[0], rtol=1e-13)


def test_violation_time_is_the_union_over_intruders() -> None:
    v, rp, b = 100.0, 500.0, 120.0
    one = (Intruder("a", Static([b, 4321.0])),)
    two = (*one, Intruder("b", Static([b, 4321.0 + 300.0])))  # overlapping circles
    single = simulate(make(speed=v, radius=rp, dt=0.7, intruders=one), "goal").single()
    double = simulate(make(speed=v, radius=rp, dt=0.7, intruders=two), "goal").single()
    chord = 2 * np.sqrt(rp**2 - b**2)
    assert single.time_in_violation_s == pytest.approx(chord / v, rel=1e-9)
    assert double.time_in_violation_s == pytest.approx((chord + 300.0) / v, rel=1e-9)
    assert double.intruder_min_separation_m == pytest.approx([b, b], rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(
    gx=st.floats(-300.0, 300.0),
    gy=st.floats(-300.0, 300.0),
    psi=st.floats(-np.pi, np.pi),
    u=st.one_of(st.just(0.0), st.floats(-0.5, 0.5)),
    h=st.floats(0.05, 5.0),
)
def test_closest_approach_to_the_goal_matches_a_scan(
    gx: float, gy: float, psi: float, u: float, h: float
) -> None:
    p, v = np.zeros((1, 2)), np.array([60.0])
    goal = np.array([[gx, gy]])
    tau, dmin = _closest_to_goal(p, np.array([psi]), v, np.array([u]), h, goal)
    scan_t = np.linspace(0.0, h, 20_001)
    pts = _arc(p, np.array([psi]), v, np.array([u]), scan_t[:, None])[:, 0]
    scan = np.hypot(*(pts - goal[0]).T)
    assert 0.0 <= tau[0] <= h
    assert dmin[0] <= scan.min() + 1e-9
    assert dmin[0] == pytest.approx(scan.min(), abs=60.0 * h / 20_000)  # the scan's spacing
    here = _arc(p, np.array([psi]), v, np.array([u]), tau)[0]
    assert np.hypot(*(here - goal[0])) == pytest.approx(dmin[0], abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(
    r0=st.tuples(st.floats(-900.0, 900.0), st.floats(-900.0, 900.0)),
    r1=st.tuples(st.floats(-900.0, 900.0), st.floats(-900.0, 900.0)),
)
def test_inside_fraction_matches_a_scan(r0: tuple[float, float], r1: tuple[float, float]) -> None:
    a, b = np.array(r0), np.array(r1)
    lo, hi = _inside_fraction(a, b, np.array(500.0))
    s = np.linspace(0.0, 1.0, 100_001)
    inside = np.hypot(*(a + s[:, None] * (b - a)).T) < 500.0
    assert 0.0 <= lo <= hi <= 1.0
    assert hi - lo == pytest.approx(inside.mean(), abs=2e-5)
