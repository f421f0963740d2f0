"""Campaigns: the table, the gap to the optimum, the summary's split, CSV/JSON, determinism."""

from __future__ import annotations

import csv
import importlib.util
import json
import math
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

import uavoid.optimal.api
import uavoid.sim
from uavoid.campaign import COLUMNS, LOS_MARGIN_M, CampaignResult, run_campaign
from uavoid.errors import InputError, UavoidError
from uavoid.suite import random_suite

# seed 2: encounters 0 and 3 have static/straight intruders only, 1 and 2 turning ones
SEED = 2
STRAIGHT_ONLY = [0, 3]


@pytest.fixture(scope="module")
def suite() -> list[Any]:
    return random_suite(4, seed=SEED)


@pytest.fixture(scope="module")
def goal_run(suite: list[Any]) -> CampaignResult:
    return run_campaign(suite, ["goal"], meta={"suite": "random", "n": 4, "seed": SEED})


def _fake_optimum(times: dict[int, float | None]) -> Any:
    """A stand-in for solve_optimal: encounter index -> optimal time (None: no solution)."""
    calls: list[str] = []

    def solve(scenario: Any, **kwargs: Any) -> Any:
        calls.append(scenario.name)
        t = times[int(scenario.name.rsplit("-", 1)[1])]
        return SimpleNamespace(
            verified=t is not None,
            optimal_time_s=t,
            method="numerical",
            message="" if t is not None else "no verified solution: test",
            from_cache=False,
        )

    solve.calls = calls  # type: ignore[attr-defined]
    return solve


def test_table_rows_and_suite_info(goal_run: CampaignResult, suite: list[Any]) -> None:
    r = goal_run
    assert len(r) == 4 and r.laws == ("goal",) and r.n_encounters == 4
    assert list(r.scenario) == [s.name for s in suite]
    assert list(r.n_intruders) == [len(s.intruders) for s in suite]
    assert r.intruder_kinds[0] == "+".join(i.motion.name for i in suite[0].intruders)
    assert [e for e in range(4) if not r.turning[e]] == STRAIGHT_ONLY
    for name, _ in COLUMNS:
        assert r.column(name).shape == (4,)
    # the goal law flies straight through every conflict of the suite
    assert r.arrived.all() and r.loss_of_separation.all()
    np.testing.assert_array_equal(
        r.loss_of_separation, r.min_separation_m < r.safety_radius_m - LOS_MARGIN_M
    )
    assert not r.optimal and not r.solvable.any() and np.isnan(r.time_over_optimal_pct).all()
    s = r.summary()["goal"]
    assert s["arrived"] == 4 and s["solvable"] is None
    assert s["loss_of_separation"]["among"] == "all" and s["loss_of_separation"]["count"] == 4
    assert s["time_over_optimal_pct"] is None
    assert s["sign_changes"] == {"median": 0.0, "max": 0.0}


def test_one_batch_per_law(suite: list[Any], monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[tuple[int, Any, bool]] = []
    real = uavoid.sim.simulate

    def spy(scenarios: Any, law: Any, **kwargs: Any) -> Any:
        calls.append((len(scenarios), law, kwargs.get("record", True)))
        return real(scenarios, law, **kwargs)

    monkeypatch.setattr(uavoid.sim, "simulate", spy)
    r = run_campaign(suite[:2], ["goal"])
    assert calls == [(2, "goal", False)]
    assert len(r) == 2


def test_gap_to_the_optimum_and_solvable(
    goal_run: CampaignResult, suite: list[Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    arrival = goal_run.arrival_time_s
    # encounter 1 (turning) has no solution; the others' optimum is the arrival / 1.1
    times = {e: (None if e == 1 else float(arrival[e]) / 1.1) for e in range(4)}
    fake = _fake_optimum(times)
    monkeypatch.setattr(uavoid.optimal.api, "solve_optimal", fake)
    events: list[Any] = []
    r = run_campaign(suite, ["goal"], optimal=True, progress=events.append)
    assert fake.calls == [s.name for s in suite]  # one by one, in order
    assert r.optimal
    np.testing.assert_array_equal(r.solvable, [True, False, True, True])
    np.testing.assert_allclose(r.time_over_optimal_pct[[0, 2, 3]], 10.0, rtol=1e-12)
    assert math.isnan(r.time_over_optimal_pct[1]) and math.isnan(r.optimal_time_s[1])
    assert r.optimal_notes[1].startswith("no verified solution") and r.optimal_notes[0] == ""
    s = r.summary()["goal"]
    assert s["solvable"] == 3
    # losses are counted among the solvable encounters only
    assert s["loss_of_separation"] == {
        "count": 3,
        "among": "solvable",
        "of": 3,
        "scenarios": [suite[e].name for e in (0, 2, 3)],
    }
    split = s["time_over_optimal_pct"]
    assert split["static_straight"]["solvable"] == 2 and split["turning"]["solvable"] == 1
    assert split["all"]["arrived"] == 3
    for group in ("all", "static_straight", "turning"):
        assert split[group]["median"] == pytest.approx(10.0)
        assert split[group]["worst"] == pytest.approx(10.0)
    stages = [(e.stage, e.done, e.total) for e in events if e.message]
    assert stages == [("simulate", 1, 1)] + [("optimal", k, 4) for k in range(1, 5)]
    assert r.document()["unsolved"] == {suite[1].name: "no verified solution: test"}


def test_summary_split_by_intruder_kinds(
    goal_run: CampaignResult, suite: list[Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    # different gaps in the two groups: 5 % static/straight, 20 % and 40 % turning
    gap = {0: 5.0, 3: 5.0, 1: 20.0, 2: 40.0}
    times = {e: float(goal_run.arrival_time_s[e]) / (1 + gap[e] / 100) for e in range(4)}
    monkeypatch.setattr(uavoid.optimal.api, "solve_optimal", _fake_optimum(times))
    split = run_campaign(suite, ["goal"], optimal=True).summary()["goal"]["time_over_optimal_pct"]
    assert split["static_straight"]["median"] == pytest.approx(5.0)
    assert split["static_straight"]["worst"] == pytest.approx(5.0)
    assert split["turning"]["median"] == pytest.approx(30.0)
    assert split["turning"]["worst"] == pytest.approx(40.0)
    assert split["all"]["median"] == pytest.approx(12.5)


def test_solver_failure_is_unsolvable(suite: list[Any], monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(scenario: Any, **kwargs: Any) -> Any:
        raise UavoidError("solver exploded")

    monkeypatch.setattr(uavoid.optimal.api, "solve_optimal", broken)
    r = run_campaign(suite[:1], ["goal"], optimal=True)
    assert not r.solvable.any() and r.optimal_notes == ("error: solver exploded",)


def test_csv_and_json(goal_run: CampaignResult, tmp_path: Any) -> None:
    path = tmp_path / "campaign.csv"
    goal_run.to_csv(path)
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == [name for name, _ in COLUMNS]
    assert rows[1] == [f"[{unit}]" for _, unit in COLUMNS]
    assert len(rows) == 2 + 4
    first = dict(zip(rows[0], rows[2], strict=True))
    assert first["law"] == "goal" and first["arrived"] == "1" and first["turning"] == "0"
    assert first["optimal_time_s"] == "" and first["solvable"] == ""  # not requested
    assert float(first["arrival_time_s"]) == pytest.approx(goal_run.arrival_time_s[0])
    text = json.dumps(goal_run.document(), allow_nan=False)
    doc = json.loads(text)
    assert doc["meta"] == {"suite": "random", "n": 4, "seed": SEED}
    assert doc["summary"]["goal"]["arrived"] == 4
    assert goal_run.records()[0]["optimal_time_s"] is None


def test_to_pandas(goal_run: CampaignResult) -> None:
    pytest.importorskip("pandas")
    frame = goal_run.to_pandas()
    assert list(frame.columns) == [name for name, _ in COLUMNS]
    assert len(frame) == 4 and frame.attrs["units"]["arrival_time_s"] == "s"


def test_same_seed_same_table(goal_run: CampaignResult) -> None:
    again = run_campaign(random_suite(4, seed=SEED), ["goal"])
    for name, _ in COLUMNS:
        if name == "decision_time_median_us":  # wall time
            continue
        np.testing.assert_array_equal(again.column(name), goal_run.column(name), err_msg=name)


def test_bad_input(suite: list[Any]) -> None:
    with pytest.raises(InputError, match="unknown guidance law"):
        run_campaign(suite, ["no-such-law"])
    with pytest.raises(InputError, match="twice"):
        run_campaign(suite, ["goal", "goal"])
    with pytest.raises(InputError, match="no scenario"):
        run_campaign([], ["goal"])
    with pytest.raises(InputError, match="no guidance law"):
        run_campaign(suite, [])
    with pytest.raises(InputError, match="expected a list of laws"):  # (not "g", "o"...)
        run_campaign(suite, "goal")  # type: ignore[arg-type]


@pytest.mark.parametrize("seed", [-1, 1.5, True, "1", None])
def test_random_suite_bad_seed(seed: Any) -> None:
    # (numpy's own ValueError or TypeError escaped before, a traceback on the command line)
    with pytest.raises(InputError, match="seed") as err:
        random_suite(2, seed=seed)
    assert err.value.field == "seed"


def test_optimal_without_casadi_fails_first(
    suite: list[Any], monkeypatch: pytest.MonkeyPatch
) -> None:
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "casadi" else real(name, *a)
    )
    with pytest.raises(UavoidError, match="needs CasADi"):
        run_campaign(suite, ["goal"], optimal=True)


@pytest.mark.slow
def test_goal_and_near_optimal(suite: list[Any]) -> None:
    r = run_campaign(suite, ["goal", "near-optimal"])
    assert r.laws == ("goal", "near-optimal") and len(r) == 8
    near = r.rows_of("near-optimal")
    assert list(r.law[near]) == ["near-optimal"] * 4
    assert list(r.scenario[near]) == list(r.scenario[r.rows_of("goal")])
    s = r.summary()
    assert s["near-optimal"]["arrived"] == int(r.arrived[near].sum())
    # avoiding costs time against the straight line, which the goal law flies
    assert s["near-optimal"]["time_over_straight_s"]["median"] > 1.0
    assert s["goal"]["time_over_straight_s"]["worst"] == pytest.approx(0.0, abs=1e-6)
    assert r.batch_decision_time_us["near-optimal"] > 0


def test_a_replayed_suite_flies_the_same_intruders(suite: list[Any]) -> None:
    from uavoid.motion import Track
    from uavoid.suite import replayed

    s = suite[0]
    again = replayed(s, 2.0)
    t = np.array([0.0, 31.0, 77.7])[:, None]
    for a, b in zip(s.intruders, again.intruders, strict=True):
        assert isinstance(b.motion, Track) and b.name == a.name
        np.testing.assert_allclose(b.motion.position(t), a.motion.position(t), atol=0.05)
    assert (again.dt, again.goal.tolist(), again.max_time) == (s.dt, s.goal.tolist(), s.max_time)
    noisy = replayed(s, 2.0, noise_m=5.0, rng=np.random.default_rng(0))
    gap = noisy.intruders[0].motion.positions - again.intruders[0].motion.positions
    assert 3.0 < float(np.std(gap)) < 7.0
    for kwargs, name in (
        ({"every_s": 0.0}, "every_s"),
        ({"every_s": math.nan}, "every_s"),
        ({"every_s": "two"}, "every_s"),
        ({"every_s": None}, "every_s"),
        ({"noise_m": -1.0}, "noise_m"),
        ({"noise_m": "x"}, "noise_m"),
        ({"noise_m": 1.0}, "rng"),
    ):
        with pytest.raises(InputError) as err:
            replayed(s, **kwargs)
        assert err.value.field == name


@pytest.mark.parametrize("jobs", [-1, 1.5, True, "2"])
def test_bad_jobs(suite: list[Any], jobs: Any) -> None:
    with pytest.raises(InputError) as err:
        run_campaign(suite, ["goal"], jobs=jobs)
    assert err.value.field == "jobs"


def test_an_input_error_pickles_whole() -> None:
    # (what a worker process raises reaches the caller with its field and value)
    import pickle

    from uavoid.errors import UnitError

    for err in (
        InputError("must be positive", field="speed", value=-3.0),
        UnitError("unknown unit", field="speed"),
        InputError("unknown key", field="foo", source="s.toml", line=4),
    ):
        back = pickle.loads(pickle.dumps(err))
        assert type(back) is type(err) and str(back) == str(err)
        assert (back.field, back.has_value, back.value, back.source, back.line) == (
            err.field, err.has_value, err.value, err.source, err.line
        )  # fmt: skip


@pytest.mark.slow
def test_jobs_give_the_same_table(suite: list[Any]) -> None:
    one = run_campaign(suite, ["goal", "near-optimal"])
    two = run_campaign(suite, ["goal", "near-optimal"], jobs=2)
    assert two.laws == one.laws and len(two) == len(one)
    for name, _ in COLUMNS:
        if name == "decision_time_median_us":  # wall time
            continue
        # (an encounter flies the same bits alone and in any batch)
        np.testing.assert_array_equal(two.column(name), one.column(name), err_msg=name)
    assert set(two.batch_decision_time_us) == {"goal", "near-optimal"}
    assert all(t > 0 for t in two.batch_decision_time_us.values())


def test_jobs_solve_the_optima_in_parallel(tmp_path: Any) -> None:
    from uavoid.io.scenario_file import load_scenario

    scenarios = [load_scenario("paper-static-single"), load_scenario("paper-static-single")]
    kwargs = {"cache_dir": tmp_path / "cache"}
    events: list[Any] = []
    two = run_campaign(
        scenarios, ["goal"], optimal=True, optimal_kwargs=kwargs, jobs=2, progress=events.append
    )
    one = run_campaign(scenarios, ["goal"], optimal=True, optimal_kwargs=kwargs)
    assert two.solvable.all() and list(two.optimal_method) == ["exact-static"] * 2
    np.testing.assert_array_equal(two.optimal_time_s, one.optimal_time_s)
    np.testing.assert_array_equal(two.arrival_time_s, one.arrival_time_s)
    done = [e.done for e in events if e.stage == "optimal" and e.message]
    assert done == [1, 2]
