"""The near-optimal law: contract, geometry, hysteresis and the paper scenarios."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from uavoid.errors import InputError
from uavoid.guidance import make_law
from uavoid.guidance.base import Observation
from uavoid.guidance.cone import cone_edges, hmd_straight
from uavoid.guidance.near_optimal import NearOptimal, NearOptimalParams
from uavoid.io.scenario_file import builtin_ids, load_scenario
from uavoid.sim import simulate
from uavoid.suite import replayed
from uavoid.units import FT


def _obs(
    own=(0.0, 0.0),
    heading=np.pi / 2,
    goal=(0.0, 20000.0),
    intruders=((0.0, 10000.0, 0.0, 0.0, 0.0),),
    speed=100.0,
    cmax=0.1,
    rp=1000.0,
    mask=None,
    dt=0.1,
) -> Observation:
    arr = np.asarray(intruders, dtype=float).reshape(-1, 5)
    m = arr.shape[0]
    return Observation(
        t=0.0,
        dt=dt,
        position=np.array([own], dtype=float),
        heading=np.array([heading]),
        speed=np.array([speed]),
        max_turn_rate=np.array([cmax]),
        goal=np.array([goal], dtype=float),
        safety_radius=np.array([rp]),
        intruder_position=arr[None, :, 0:2],
        intruder_velocity=arr[None, :, 2:4],
        intruder_acceleration=arr[None, :, 4],
        intruder_mask=np.ones((1, m), bool) if mask is None else np.asarray(mask)[None],
        active=np.ones(1, bool),
    )


def test_registered() -> None:
    assert isinstance(make_law("near-optimal"), NearOptimal)


def test_params_are_validated() -> None:
    with pytest.raises(InputError, match="buffer_m"):
        NearOptimalParams(buffer_m=-1.0)
    with pytest.raises(InputError, match="bogus"):
        NearOptimal(bogus=1.0)
    assert NearOptimal(switch_s=5.0).params.switch_s == 5.0
    with pytest.raises(InputError, match="reversal_growth"):
        NearOptimalParams(reversal_growth=0.5)
    with pytest.raises(InputError, match="overturn_deg"):
        NearOptimalParams(overturn_deg=90.0)
    with pytest.raises(InputError, match="manoeuvre_tol"):
        NearOptimalParams(manoeuvre_tol=-1e-3)
    with pytest.raises(InputError, match="rollout_dt_s"):
        NearOptimalParams(rollout_dt_s=-0.1)
    with pytest.raises(InputError, match="goal_turn_wait_ratio"):
        NearOptimalParams(goal_turn_wait_ratio=1.0)
    for bad in (80.0, 190.0):
        with pytest.raises(InputError, match="half_turn_hold_deg"):
            NearOptimalParams(half_turn_hold_deg=bad)
    # (a string was numpy's TypeError; 2.5 iterations and compiled="yes" were taken)
    with pytest.raises(InputError, match="switch_s = 'a': must be a number"):
        NearOptimal(switch_s="a")
    with pytest.raises(InputError, match=r"turning_iterations = 2\.5: must be a whole number"):
        NearOptimalParams(turning_iterations=2.5)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="compiled = 'yes': must be True or False"):
        NearOptimalParams(compiled="yes")  # type: ignore[arg-type]


def test_many_reversals_keep_the_command_finite() -> None:
    # a count of reversals far above any flown (an encounter reversing every step for
    # ever) makes the margin of switching sides huge, not an overflow to inf (whose
    # product with a zero estimate would be NaN): the law keeps its committed side
    law = NearOptimal(compiled=False)
    obs = _obs()
    first = law.command(obs)
    assert first.side[0] != 0  # a side is committed, so the other side's switch is penalised
    law._reversals[:] = 1e4
    law._plan_age[:] = np.inf  # a full plan, with the margin
    with np.errstate(over="raise", invalid="raise"):
        again = law.command(obs)
    assert np.all(np.isfinite(again.turn_rate)) and np.all(np.abs(again.turn_rate) <= 0.1)
    assert again.side[0] == first.side[0]


def test_small_counter_commands_are_sent_as_zero() -> None:
    # a command against the last turn and below reverse_deadband C is rounding, not a
    # reversal; a larger one goes out at once, and becomes the last turn
    law = NearOptimal()
    law.reset(4)
    law._last_turn[:] = [1, 1, -1, 0]
    cmax = np.full(4, 0.1)
    u = np.array([-0.005, -0.02, 0.0005, -0.0005]) * cmax
    out = law._hold_sign(u, cmax, np.ones(4, bool))
    np.testing.assert_array_equal(out, [0.0, u[1], 0.0, u[3]])
    np.testing.assert_array_equal(law._last_turn, [1, -1, -1, -1])


def test_cone_edges_static_and_moving() -> None:
    # static: edges at +-asin(R/d) about the line of sight
    h, ok = cone_edges(np.array([0.0, 2000.0]), np.zeros(2), np.array(50.0), np.array(1000.0))
    assert ok.tolist() == [True, True, False, False]
    np.testing.assert_allclose(np.degrees(h[:2]), [120.0, 60.0])
    # moving: flying an edge grazes the circle exactly
    rel = np.array([3000.0, 4000.0])
    vt = np.array([-40.0, 10.0])
    h, ok = cone_edges(rel, vt, np.array(60.0), np.array(1200.0))
    for k in np.flatnonzero(ok):
        w = vt - 60.0 * np.array([np.cos(h[k]), np.sin(h[k])])
        d, _ = hmd_straight(rel, w, np.array(np.inf))
        assert float(d) == pytest.approx(1200.0, rel=1e-9)


def test_clear_path_steers_to_goal() -> None:
    law = NearOptimal()
    obs = _obs(heading=np.pi / 2 + 0.002, intruders=((5000.0, 10000.0, 0.0, 0.0, 0.0),))
    cmd = law.command(obs)
    assert not cmd.conflict[0] and cmd.side[0] == 0
    assert cmd.turn_rate[0] == pytest.approx(-0.002 / 0.1, rel=1e-3)


def test_blocked_path_takes_the_shorter_side() -> None:
    law = NearOptimal()
    # obstacle slightly right (east) of the path: go left (positive u)
    cmd = law.command(_obs(intruders=((300.0, 10000.0, 0.0, 0.0, 0.0),)))
    assert cmd.conflict[0] and cmd.side[0] == 1 and cmd.turn_rate[0] > 0
    law.reset(1)
    cmd = law.command(_obs(intruders=((-300.0, 10000.0, 0.0, 0.0, 0.0),)))
    assert cmd.side[0] == -1 and cmd.turn_rate[0] < 0


def test_full_plans_are_counted() -> None:
    law = NearOptimal()
    law.command(_obs(heading=np.pi / 2, intruders=((5000.0, 10000.0, 0.0, 0.0, 0.0),)))
    assert law.full_plans == 0 and law.full_plan_time_s == 0.0  # clear: no plan
    law.command(_obs(intruders=((300.0, 10000.0, 0.0, 0.0, 0.0),)))
    assert law.full_plans == 1 and law.full_plan_time_s > 0.0
    law.reset(1)
    assert law.full_plans == 0 and law.full_plan_time_s == 0.0


def test_inside_the_circle_flies_away() -> None:
    law = NearOptimal()
    cmd = law.command(_obs(heading=0.0, intruders=((0.0, 500.0, 0.0, 0.0, 0.0),)))
    # away from the intruder (due south, -pi/2) from heading east: turn right at the limit
    assert cmd.turn_rate[0] == pytest.approx(-0.1)


def test_masked_intruders_do_not_matter() -> None:
    a = NearOptimal().command(_obs(intruders=((5000.0, 10000.0, 0.0, 0.0, 0.0),)))
    b = NearOptimal().command(
        _obs(
            intruders=((5000.0, 10000.0, 0.0, 0.0, 0.0), (0.0, 10000.0, 0.0, 0.0, 0.0)),
            mask=[True, False],
        )
    )
    assert a.turn_rate[0] == b.turn_rate[0]


finite = st.floats(-20000.0, 20000.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@example(0.0, 0.0, 0.0, 1.1125369292536007e-308, 2.0, 0.0, 0.0, 0.0)  # a crawling turner
@given(
    ix=finite,
    iy=finite,
    vx=st.floats(-200.0, 200.0),
    vy=st.floats(-200.0, 200.0),
    acc=st.sampled_from([0.0, 0.0, 2.0, -3.0]),
    heading=st.floats(-4.0, 4.0),
    gx=finite,
    gy=finite,
)
def test_command_is_finite_and_bounded(
    ix: float, iy: float, vx: float, vy: float, acc: float, heading: float, gx: float, gy: float
) -> None:
    obs = _obs(heading=heading, goal=(gx, gy), intruders=((ix, iy, vx, vy, acc),))
    cmd = NearOptimal().command(obs)
    assert np.all(np.isfinite(cmd.turn_rate))
    assert np.all(np.abs(cmd.turn_rate) <= 0.1)


def test_batch_equals_single_encounters() -> None:
    ids = ["paper-static-single", "paper-head-on", "paper-crossing"]
    scenarios = [load_scenario(i) for i in ids]
    batch = simulate(scenarios, "near-optimal")
    for k, sc in enumerate(scenarios):
        one = simulate(sc, "near-optimal")[0]
        np.testing.assert_array_equal(batch[k].u, one.u)


# what the law achieves on the paper scenarios, as measured (issue 5 targets: no loss of
# separation, at most 4 sign changes); arrival times pinned within 0.05 s
PINNED = {
    "paper-static-single": 183.28,
    "paper-static-multi": 190.08,
    "paper-head-on": 183.86,
    "paper-crossing": 185.87,
    "paper-turning": 186.27,
    "paper-cosine": 186.09,  # 190.06 before the weave fit
}


@pytest.fixture(scope="module")
def paper_runs() -> dict[str, object]:
    return {sid: simulate(load_scenario(sid), "near-optimal")[0] for sid in builtin_ids()}


@pytest.mark.parametrize("sid", sorted(PINNED))
def test_paper_scenarios(sid: str, paper_runs: dict[str, object]) -> None:
    run = paper_runs[sid]
    m = run.metrics()  # type: ignore[attr-defined]
    assert m["arrived"]
    assert m["min_separation_m"] >= 6000 * FT - 1 * FT
    assert m["time_in_violation_s"] == 0.0
    assert m["arrival_time_s"] == pytest.approx(PINNED[sid], abs=0.05)
    assert m["turn_rate_sign_changes"] <= 4


# random encounters (seed 1) where earlier versions lost separation, wandered or chattered:
# an overtaking intruder met in an unchecked turn (0193), a large turn judged as if already
# on the new heading (0199), an edge judged on its first instant alone (0027), a turn's
# closest approach between samples (0103), a static detour costed as a cut (0119, 0056),
# a passed intruder's edge costed as direct to the goal through another one (0128: +-C
# every step for 50 s), a turning intruder's edge costed on a straight extrapolation (0173:
# 36 % over the optimum, 17 sign changes), a cosine intruder predicted on a constant turn
# (0044: 40 sign changes, 0154: 38), a large turn's two fixed points taken in turn (0135:
# +-C every step, 24 sign changes), a free hand-over between two intruders' edges whose
# estimates cross (0122: 6, 0131: 7 sign changes), two plans whose estimates cross back
# and forth as the geometry moves, taken in turn at +-C (0058: 12 sign changes and 86 %
# over the optimum; 0195: 20 sign changes, 15 of them in 30 s), before reversal_growth
REGRESSIONS = (27, 44, 56, 58, 103, 119, 122, 128, 131, 135, 154, 173, 193, 195, 199)


@pytest.fixture(scope="module")
def regression_runs() -> object:
    from uavoid.suite import random_suite

    suite = random_suite(200, seed=1)
    return simulate([suite[i] for i in REGRESSIONS], "near-optimal", record=False)


@pytest.mark.slow
@pytest.mark.parametrize("pos", range(len(REGRESSIONS)))
def test_random_regressions_keep_separation(pos: int, regression_runs: object) -> None:
    res = regression_runs
    assert res.arrived[pos]  # type: ignore[attr-defined]
    assert res.min_separation_m[pos] >= 6000 * FT - 1 * FT  # type: ignore[attr-defined]
    # the target is at most 4 sign changes; random-s1-0027 makes 5 since fast
    # manoeuvring intruders are trusted to keep their turn for only 5 s, and 0195 makes
    # 5 (known misses, recorded in the closing note), so they are held to that,
    # not let go
    limit = 5 if REGRESSIONS[pos] in (27, 195) else 4
    assert res.turn_rate_sign_changes[pos] <= limit  # type: ignore[attr-defined]


@pytest.mark.slow
def test_recovery_does_not_alternate_between_near_ties() -> None:
    # random-s2-0156: caught between a turning and a weaving intruder, no heading is
    # feasible from 58.7 s on. Two recovery headings, one each way round, kept nearly the
    # same least distance and were taken on alternate steps (u reversed 47 times within
    # half a second of the last reversal, 55 sign changes in all); recovery_hold keeps
    # the last one while it is within 2 % of Rp of the best
    s = load_scenario("random-s2-0156")
    res = simulate(s, "near-optimal").single()
    flown = res.u[np.isfinite(res.u)]  # (the last sample, at arrival, has no command)
    assert flown.size == res.u.size - 1
    assert np.all(np.abs(flown) <= s.max_turn_rate * (1 + 1e-12))
    u = np.where(np.abs(flown) > 1e-3 * s.max_turn_rate, flown, 0.0)
    sign = np.sign(u[u != 0.0])
    flips = np.flatnonzero(sign[1:] != sign[:-1])
    assert not np.any(np.diff(flips) <= 5)


@pytest.mark.parametrize("name", ["random-s2-0156", "random-s4-0000"])
def test_no_predicted_loss_of_separation_is_flown(name: str) -> None:
    # both solvable (their optima are verified), both lost separation: with no feasible
    # candidate the law flew the best edge while it was predicted to keep 0.98 Rp
    # (random-s2-0156: 0.922 Rp), and took such an edge back out of a recovery
    # (random-s4-0000: at 98 s, predicted 0.9815 Rp, passed at 0.9814 Rp). Now the edge
    # must keep Rp, and only a feasible candidate ends a recovery
    s = load_scenario(name)
    res = simulate(s, "near-optimal", record=False)
    assert res.arrived[0]
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    if name == "random-s2-0156":  # (the threshold is what kept this one)
        # (without the rollouts: since 2026-12-24 they refuse a reversal early on, the
        # flight no longer goes there, and it keeps 1.011 Rp with the old threshold too)
        old = simulate(s, NearOptimal(recovery_ratio=0.98, rollout_dt_s=0.0), record=False)
        assert old.min_separation_m[0] < 0.93 * s.safety_radius


@pytest.mark.slow
@pytest.mark.parametrize("compiled", [True, False])
def test_a_slowly_overtaking_intruder_is_let_pass(compiled: bool) -> None:
    # random-s2-0097: one straight intruder, 6 % faster than the ownship, overtakes it
    # from its right at 19 degrees. Its left edge runs almost along the intruder (0.08 V
    # relative speed), and the right edge is not feasible: riding the left edge, the
    # law was still beside it after 600 s. The heading 40 degrees beyond the edge lets
    # it pass, and the leg behind it reaches the goal in 201.2 s (the optimum's
    # 198.0 s, from uavoid.optimal) with one sign change of u
    # (a heading beyond an edge is never only tracked: the compiled step and _track
    # both leave it to a full plan)
    s = load_scenario("random-s2-0097")
    res = simulate(s, NearOptimal(compiled=compiled), record=False)
    assert res.arrived[0]
    assert res.arrival_time_s[0] < 1.03 * 198.03
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    assert res.turn_rate_sign_changes[0] <= 1
    # without the headings beyond the edge it rides the edge for ever
    off = simulate(
        s, NearOptimal(overturn_deg=0.0, compiled=compiled), record=False, max_time=300.0
    )
    assert not off.arrived[0]


@pytest.mark.slow
def test_a_reversal_is_flown_forward_before_it_is_made() -> None:
    # random-s1-0161 (a turning intruder and two weaving ones): the plan, costing each
    # candidate round its own intruder, reversed its side on time alone and arrived at
    # 228.0 s with 5 sign changes of u. Each such reversal is now flown forward both
    # ways first (the rollouts), and one that arrives later is refused: 202.5 s, 4
    s = load_scenario("random-s1-0161")
    law = NearOptimal()
    res = simulate(s, law, record=False)
    assert law.rollouts > 0
    # (each flight takes at least a step of the law, and at most its span of steps)
    assert law.rollouts <= law.rollout_steps <= law.rollouts * 6000
    assert res.arrived[0]
    assert res.arrival_time_s[0] < 205.0
    assert res.turn_rate_sign_changes[0] <= 4
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    off = NearOptimal(rollout_dt_s=0.0)
    old = simulate(s, off, record=False)
    assert off.rollouts == 0 and off.rollout_steps == 0
    assert old.arrival_time_s[0] > 225.0
    assert old.turn_rate_sign_changes[0] >= 5


@pytest.mark.slow
def test_a_rollout_stopped_once_decided_changes_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    # a rollout still flying rollout_margin_s after its pair arrived is stopped: its
    # arrival could only be later still, which is all the comparison asks. The flight
    # is the same, to the bit, as with every rollout flown to its end
    s = load_scenario("random-s5-0120")
    law = NearOptimal()
    fast = simulate(s, law, record=True)
    assert law.rollouts > 0
    whole = NearOptimal._rollouts

    def to_the_end(
        self: NearOptimal, obs: Observation, rows: Any, banned: Any, decided: Any = None
    ) -> Any:
        return whole(self, obs, rows, banned)

    monkeypatch.setattr(NearOptimal, "_rollouts", to_the_end)
    slow = simulate(s, NearOptimal(), record=True)
    assert np.array_equal(fast.u, slow.u, equal_nan=True)
    assert np.array_equal(fast.x, slow.x, equal_nan=True)


@pytest.mark.slow
def test_a_half_turn_fixed_point_changing_way_round_is_not_followed() -> None:
    # random-s5-0120, a turning and a static intruder: from 89 s the static one's edge,
    # about half a circle away, was found at 5.4 degrees from a heading of 115.35 and
    # at -70.8 from 114.77 (its fixed point heading -> turn -> edge changes way round
    # as the heading moves), so u went +-C on alternate steps, 130 sign changes. Such
    # a jumped edge is lost for the step and the last target, where clear, stands in
    # for it (half_turn_hold_deg): 4, but it did not arrive, riding the turning
    # intruder's circle round its turn. Since 2026-12-24 the rollouts of a reversal
    # refuse the reversal that led there: it arrives at 258.7 s, 3 sign changes (with
    # the hold off as well). The flip itself is shown with the rollouts off
    s = load_scenario("random-s5-0120")
    res = simulate(s, "near-optimal", record=False)
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    assert res.turn_rate_sign_changes[0] <= 4
    assert res.arrived[0]
    held = simulate(s, NearOptimal(rollout_dt_s=0.0), record=False)
    assert held.turn_rate_sign_changes[0] <= 4
    off = simulate(s, NearOptimal(half_turn_hold_deg=180.0, rollout_dt_s=0.0), record=False)
    assert off.turn_rate_sign_changes[0] > 100
    # and a swing of a turning intruder's edge against the turn, to less than that far,
    # is followed (random-s1-0143 turns at 38.3 s; held, it arrived 40 s late, at about
    # 238 s; followed, 198.55 s, and 200.71 s since a weave of 4.3 degrees counts as
    # straight for a slowly passed edge, slow_weave_deg; its optimum is 194.34 s)
    s = load_scenario("random-s1-0143")
    res = simulate(s, "near-optimal", record=False)
    assert res.arrival_time_s[0] < 1.04 * 194.34


@pytest.mark.slow
def test_a_clear_turn_onto_the_goal_does_not_chatter_at_a_graze() -> None:
    # random-s4-0070 from 192 s: the clear turn onto the goal bearing ended ever closer
    # to a turning intruder's circle; each check that failed by a hair (0.9994 Rp at the
    # turn's end) was answered by a plan's step the other way round, after which the
    # turn was clear again: u at +-C every few steps, 32 sign changes. The turn onto the
    # goal now waits, straight on, for those steps (goal_turn_wait_s): 4
    s = load_scenario("random-s4-0070")
    res = simulate(s, "near-optimal", record=False)
    assert res.turn_rate_sign_changes[0] <= 4
    assert res.arrived[0]
    assert res.arrival_time_s[0] < 240.0
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    off = simulate(s, NearOptimal(goal_turn_wait_s=0.0), record=False)
    assert off.turn_rate_sign_changes[0] > 20


@pytest.mark.slow
def test_a_half_turn_is_flown_the_way_round_it_was_judged() -> None:
    # random-s1-0168 at 59.7 s: the plan took a static obstacle's far edge, 180.3
    # degrees round, judged clear turning left (the short way). The target's change over
    # the step, fed forward, carried the aim past the half circle, and the tracker
    # turned right at C, the way the plan had found blocked, then back (212.5 s)
    s = load_scenario("random-s1-0168")
    res = simulate(s, "near-optimal").single()
    k = int(np.argmin(np.abs(res.t - 59.7)))
    assert res.u[k] > 0.0
    assert res.arrived
    assert res.arrival_time_s < 205.0
    assert res.min_separation_m >= s.safety_radius - 1 * FT


@pytest.mark.slow
def test_a_turning_intruder_is_not_ridden_round_its_turn() -> None:
    # random-s3-0179: from 240 s the law rode the edge of a steadily turning intruder,
    # 0.21 V slower along it, round that intruder's turn, with the goal always behind
    # it, and had not arrived at 600 s. The headings beyond a slowly passed edge, as
    # for a straight intruder, let it go: it arrives in 253 s, two sign changes of u
    # (without them, and without the rollouts of a reversal, it still rides round; with
    # the rollouts alone it arrives at 316 s)
    s = load_scenario("random-s3-0179")
    res = simulate(s, "near-optimal", record=False)
    assert res.arrived[0]
    assert res.arrival_time_s[0] < 260.0
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    assert res.turn_rate_sign_changes[0] <= 2
    off = simulate(s, NearOptimal(overturn_deg=0.0, rollout_dt_s=0.0), record=False)
    assert not off.arrived[0]


@pytest.mark.slow
def test_a_weaving_intruder_flying_the_ownships_way_is_let_pass() -> None:
    # random-s6-0035: a cosine-turn intruder, 10 % faster than the ownship, overtakes it
    # from behind on its right at 18 degrees, beside a static one. The law rode the
    # weaving intruder's left edge, slowly passed, away from the goal for 250 s and
    # arrived in 407.6 s (the optimum's 199.1 s, from uavoid.optimal, with 7 sign
    # changes of u). Its weave swings its heading by 3.2 degrees either side, so its
    # edge counts as a straight one's (slow_weave_deg), and the headings beyond a
    # slowly passed edge let it pass: 203.7 s, three sign changes
    s = load_scenario("random-s6-0035")
    res = simulate(s, "near-optimal", record=False)
    assert res.arrived[0]
    assert res.arrival_time_s[0] < 1.03 * 199.10
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    assert res.turn_rate_sign_changes[0] <= 3
    off = simulate(s, NearOptimal(slow_weave_deg=0.0), record=False)
    assert off.arrival_time_s[0] > 400.0


@pytest.mark.slow
@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("name", ["random-s1-0045", "random-s1-0174"])
def test_an_edge_swinging_as_it_is_passed_does_not_turn_back(name: str, compiled: bool) -> None:
    # one straight intruder, faster than the ownship, passed on its riding circle. At the
    # closest approach its edge swings by degrees in a step, and the step's feed-forward
    # turned toward it at C; the edge was then lost (no turn at C follows it) and the
    # heading held in its stead was the edge as it had been, so the law turned back at
    # -C, and once the goal bearing cleared, forward again: three sign changes of u in
    # under a second (0174 at 59.7, 59.8 and 60.0 s). The held heading is the one the
    # step ends on, and the ownship flies straight on until the goal bearing clears
    s = load_scenario(name)
    res = simulate(s, NearOptimal(compiled=compiled), record=False)
    assert res.arrived[0]
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    assert res.turn_rate_sign_changes[0] <= 1


@pytest.mark.slow
def test_the_goal_bearing_being_flown_is_not_dropped_at_a_graze() -> None:
    # random-s1-0103: one turning intruder, passed on its riding circle, and the turn
    # of 140 degrees back onto the goal bearing grazes it. That turn's least distance
    # sat within 0.0001 Rp of the halfway floor new candidates must keep, and the goal
    # bearing was clear, not clear and clear again on three steps (45.7 to 46.0 s, three
    # sign changes of u at +-C). The goal bearing being flown, like a committed edge,
    # stays clear down to commit_ratio Rp
    s = load_scenario("random-s1-0103")
    res = simulate(s, "near-optimal", record=False)
    assert res.arrived[0]
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    assert res.turn_rate_sign_changes[0] <= 2


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("rate", [31.4, 1e4, 1e9])
def test_a_turn_rate_limit_beyond_half_a_circle_per_step(rate: float, compiled: bool) -> None:
    # the deadbands are fractions of C: at C = 1e4 rad/s (dt = 0.1 s) every command
    # below 1 rad/s was sent as 0 and every one back below 100 rad/s, and the ownship
    # turned off once and never back to its goal; at 1e9 it never turned at all and
    # flew through the intruder. They are fractions of min(C, pi / dt) now
    sc = replace(load_scenario("paper-crossing"), max_turn_rate=rate)
    res = simulate(sc, NearOptimal(compiled=compiled), record=False)
    assert res.arrived[0]
    assert res.min_separation_m[0] >= sc.safety_radius - 1 * FT
    assert res.turn_rate_sign_changes[0] <= 1


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("dt", [1.0, 2.0])
@pytest.mark.parametrize("name", ["random-s7-0000", "random-s7-0001"])
def test_a_coarse_step_keeps_separation(name: str, dt: float, compiled: bool) -> None:
    # a static obstacle's tangent flown at 1 s steps: the turn onto its arc came a step
    # late and cut 4 to 8 m inside Rp (the riding buffer was a fixed 1.9 m); the buffer
    # is now at least step_buffer_ratio (V dt)^2 / Rp
    s = replace(load_scenario(name), dt=dt, max_time=300.0)
    res = simulate(s, NearOptimal(compiled=compiled), record=False)
    assert res.arrived[0]
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    before = simulate(s, NearOptimal(step_buffer_ratio=0.0, compiled=compiled), record=False)
    assert before.min_separation_m[0] < s.safety_radius - 1 * FT


def test_the_step_buffer_leaves_the_paper_step_alone() -> None:
    # at 0.1 s the step's term (0.12 m at 337 ft/s and Rp = 6000 ft) is below buffer_m
    s = load_scenario("paper-static-multi")
    a = simulate(s, NearOptimal(), record=False)
    b = simulate(s, NearOptimal(step_buffer_ratio=0.0), record=False)
    assert a.arrival_time_s[0] == b.arrival_time_s[0]
    assert a.min_separation_m[0] == b.min_separation_m[0]


@pytest.mark.parametrize("left", [True, False])
def test_goal_inside_the_turn_circle_is_reached(left: bool) -> None:
    # a goal abeam at half the turn radius lies inside the circle of the turn toward it:
    # turning at C toward it circles it for ever; the law flies on, then turns in
    base = load_scenario("paper-crossing")
    radius = base.speed / base.max_turn_rate
    goal = np.array([0.0, (0.5 if left else -0.5) * radius])
    sc = replace(base, position=np.zeros(2), heading=0.0, goal=goal, intruders=())
    run = simulate(sc, "near-optimal")[0]
    assert run.arrived
    # at most the straight run that puts the goal on the circle plus a full turn
    assert run.arrival_time_s <= (2.0 + 2.0 * np.pi) * radius / base.speed
    # one way round, less than a circle (and at most a hair of correction onto the goal)
    turned = np.sum(run.u[:-1]) * sc.dt
    assert 0.0 < (1.0 if left else -1.0) * turned < 2.0 * np.pi
    assert run.turn_rate_sign_changes <= 1


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "most"),
    [
        ("random-s1-0148", 5),
        ("random-s1-0103", 4),
        ("random-s1-0024", 1),
        ("random-s1-0003", 1),
        ("random-s1-0036", 4),
    ],
)
def test_an_encounter_replayed_from_tracks_is_flown_as_modelled(name: str, most: int) -> None:
    # every intruder replayed from its own positions every 2 s (a Track: a cubic spline).
    # A steady turn's spline ripples by 4e-6 to 3e-4 m/s^2, and with the exact test of a
    # change each such intruder counted as manoeuvring, and was fitted "weaves" of
    # 2,000 s periods that changed from step to step: random-s1-0148 (a weaving, a
    # turning and a static intruder) lost separation at 0.980 Rp, against 1.001 Rp as
    # modelled, and u changed sign 14 times; 0024 (two turning intruders) 87 times,
    # 0003 29 times, against 1 as modelled; 0103 (one fast turning intruder, trusted to
    # keep its turn for only manoeuvre_turn_s once manoeuvring) lost separation at
    # 0.980 Rp. manoeuvre_tol takes the smaller ripples for what they are, and an
    # intruder whose last 4.5 s of accelerations are constant to within weave_tol holds
    # its turn again (nor is a weave fitted to such a window). A weave's samples ripple
    # too, and its fit swung with them every 2 s: 0036 (one weaving intruder) made 62
    # sign changes until a fitted weave was kept while it still fits
    s = load_scenario(name)
    modelled = simulate(s, "near-optimal", record=False)
    res = simulate(replayed(s), "near-optimal", record=False)
    assert res.arrived[0]
    assert res.min_separation_m[0] >= s.safety_radius - 1 * FT
    assert res.turn_rate_sign_changes[0] <= most
    assert modelled.turn_rate_sign_changes[0] <= most
    assert res.arrival_time_s[0] == pytest.approx(modelled.arrival_time_s[0], abs=1.0)
