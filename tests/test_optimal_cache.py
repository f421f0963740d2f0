"""The disk cache of optimal solutions and solve_optimal's use of it."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from uavoid.errors import InputError, NoSolutionError
from uavoid.io.scenario_file import load_scenario_text
from uavoid.optimal import api
from uavoid.optimal.api import OptimalResult, solve_optimal
from uavoid.optimal.cache import CACHE_ENV, SolutionCache, cache_key, default_cache_dir
from uavoid.optimal.numerical import NumericalSettings

TEMPLATE = """
name = "cache-test"
[simulation]
dt = "0.1 s"
max_time = "{max_time} s"
[ownship]
position = [0, 0]
course = "0 deg"
speed = "100 m/s"
max_turn_rate = "0.1 rad/s"
goal = [0, "5000 m"]
goal_tolerance = "1 m"
[separation]
radius = "500 m"
{intruders}
"""

STATIC = """
[[intruders]]
name = "obstacle"
motion = "static"
position = ["{east} m", "2500 m"]
"""


def make(east=None, max_time=100):
    intruders = "" if east is None else STATIC.format(east=east)
    return load_scenario_text(TEMPLATE.format(max_time=max_time, intruders=intruders))


@pytest.fixture(autouse=True)
def cache_env(tmp_path, monkeypatch):
    """Every test gets its own cache directory through the environment."""
    path = tmp_path / "env-cache"
    monkeypatch.setenv(CACHE_ENV, str(path))
    return path


def entries(path):
    return sorted(p.name for p in path.glob("*")) if path.exists() else []


# --------------------------------------------------------------------------- the store


def test_store_and_load_round_trip(tmp_path):
    c = SolutionCache(tmp_path)
    arrays = {"t": np.linspace(0, 1, 5), "u": np.array([0.1, -0.1])}
    c.store("k1", {"a": 1, "b": [1, 2], "c": None}, arrays)
    meta, back = c.load("k1")
    assert meta == {"a": 1, "b": [1, 2], "c": None}
    assert np.array_equal(back["t"], arrays["t"]) and np.array_equal(back["u"], arrays["u"])
    assert entries(tmp_path) == ["k1.json", "k1.npz"]  # no temporary files left behind
    assert c.load("other") is None


def test_unreadable_or_foreign_entries_are_misses(tmp_path):
    c = SolutionCache(tmp_path)
    c.store("k", {"a": 1}, {"x": np.zeros(2)})
    json_path, npz_path = c.paths("k")
    json_path.write_text("{not json")
    assert c.load("k") is None
    json_path.write_text(json.dumps({"a": 1, "_key": "another"}))
    assert c.load("k") is None  # an entry renamed from another key
    c.store("k", {"a": 1}, {"x": np.zeros(2)})
    npz_path.write_bytes(b"garbage")
    assert c.load("k") is None
    assert c.clear() == 2 and entries(tmp_path) == []


def test_location(tmp_path, monkeypatch, cache_env):
    assert default_cache_dir() == cache_env
    assert SolutionCache().root == cache_env
    assert SolutionCache(tmp_path / "x").root == tmp_path / "x"  # explicit wins
    monkeypatch.delenv(CACHE_ENV)
    assert default_cache_dir() == default_cache_dir().home() / ".cache" / "uavoid" / "optimal"


def test_key_depends_on_everything():
    base = cache_key("h", "numerical", {"settings": {"nodes": 10}, "formulation": "1"})
    assert base == cache_key("h", "numerical", {"formulation": "1", "settings": {"nodes": 10}})
    assert base != cache_key("g", "numerical", {"settings": {"nodes": 10}, "formulation": "1"})
    assert base != cache_key("h", "exact-static", {"settings": {"nodes": 10}, "formulation": "1"})
    assert base != cache_key("h", "numerical", {"settings": {"nodes": 11}, "formulation": "1"})
    assert base != cache_key("h", "numerical", {"settings": {"nodes": 10}, "formulation": "2"})


# --------------------------------------------------------------------------- solve_optimal


def test_rerun_reads_the_cache_and_a_changed_scenario_does_not(cache_env, monkeypatch):
    pytest.importorskip("uavoid.optimal.exact_static")
    first = solve_optimal(make(east=100))
    assert first.verified and not first.from_cache
    assert first.method == "exact-static"
    assert len(entries(cache_env)) == 2

    calls = []
    real = api._solve_exact
    monkeypatch.setattr(api, "_solve_exact", lambda *a: calls.append(a) or real(*a))
    again = solve_optimal(make(east=100))
    assert again.from_cache and calls == []  # not solved again
    assert again.optimal_time_s == first.optimal_time_s
    assert np.array_equal(again.x, first.x) and again.starts == first.starts

    moved = solve_optimal(make(east=150))  # another scenario: never the stale entry
    assert not moved.from_cache and len(calls) == 1
    assert moved.optimal_time_s != first.optimal_time_s
    assert len(entries(cache_env)) == 4


def test_cache_false_and_cache_dir(tmp_path, cache_env):
    pytest.importorskip("uavoid.optimal.exact_static")
    solve_optimal(make(east=100), cache=False)
    assert entries(cache_env) == []
    r = solve_optimal(make(east=100), cache_dir=tmp_path / "explicit")
    assert not r.from_cache
    assert len(entries(tmp_path / "explicit")) == 2 and entries(cache_env) == []
    assert solve_optimal(make(east=100), cache_dir=tmp_path / "explicit").from_cache


@pytest.mark.optimal
def test_numerical_result_round_trips(cache_env, monkeypatch):
    pytest.importorskip("casadi")
    s = make(east=None)  # no intruders: the numerical method, solved in a blink
    first = solve_optimal(s, nodes=30)
    assert first.method == "numerical" and first.verified and not first.from_cache
    assert first.optimal_time_s == pytest.approx(50.0, rel=1e-9)
    assert first.min_separation_m is None  # no intruders

    def boom(*args, **kwargs):
        raise AssertionError("solved again")

    monkeypatch.setattr(api, "run_multistart", boom)
    again = solve_optimal(s, nodes=30)
    assert again.from_cache and again.summary() == first.summary()
    assert again.nodes == 30 and np.array_equal(again.u, first.u)
    _, pos = again.sample(0.5, s.speed)
    assert pos[-1] == pytest.approx(s.goal, abs=0.01)
    with pytest.raises(AssertionError, match="solved again"):
        solve_optimal(s, nodes=31)  # other settings: another entry


def test_no_solution_is_a_result_without_a_number(cache_env):
    s = make(east=100, max_time=40)  # 5000 m at 100 m/s takes 50 s
    r = solve_optimal(s, method="numerical")
    assert not r.verified and r.optimal_time_s is None and "max_time" in r.message
    assert r.summary()["optimal_time_s"] is None
    with pytest.raises(NoSolutionError, match="max_time"):
        r.require()
    assert solve_optimal(s, method="numerical").from_cache  # cached too


def test_exact_optimum_slower_than_max_time_is_no_solution():
    pytest.importorskip("uavoid.optimal.exact_static")
    r = solve_optimal(make(east=0, max_time=50.5))  # straight 50 s, round the obstacle more
    assert r.method == "exact-static" and not r.verified and r.optimal_time_s is None
    assert "max_time" in r.message and r.starts_tried == 1


def test_method_is_checked():
    with pytest.raises(InputError, match="method"):
        solve_optimal(make(east=100), method="magic")
    with pytest.raises(InputError, match="method"):
        solve_optimal(make(east=None), method="exact-static")
    with pytest.raises(InputError, match="expected a Scenario"):  # (an AttributeError before)
        solve_optimal("paper-head-on")


def test_result_fields_are_json_summary():
    pytest.importorskip("uavoid.optimal.exact_static")
    r = solve_optimal(make(east=100), cache=False)
    assert isinstance(r, OptimalResult)
    assert list(r.summary()) == [
        "scenario",
        "method",
        "optimal_time_s",
        "min_separation_m",
        "solve_time_s",
        "starts_tried",
        "starts_converged",
    ]
    json.dumps(r.summary(), allow_nan=False)
    assert r.min_separation_m == pytest.approx(500.0, abs=1e-3)
    assert r.require() == r.optimal_time_s
    assert math.isclose(r.t[-1], r.optimal_time_s)
    assert r.settings == NumericalSettings().as_dict()


def test_cached_optimal_reads_without_solving(cache_env, tmp_path):
    pytest.importorskip("uavoid.optimal.exact_static")
    s = make(east=100)
    assert api.cached_optimal(s) is None  # nothing solved yet, and nothing is solved now
    first = solve_optimal(s)
    hit = api.cached_optimal(s)
    assert hit is not None and hit.from_cache and hit.optimal_time_s == first.optimal_time_s
    # the same entry through the settings' mapping form; other settings or formulation miss
    assert api.cached_optimal(s, settings=NumericalSettings().as_dict()) is not None
    assert api.cached_optimal(s, settings=NumericalSettings(max_iter=7)) is None
    assert api.cached_optimal(s, formulation="0") is None
    assert api.cached_optimal(s, cache_dir=tmp_path / "elsewhere") is None
    with pytest.raises(InputError, match="method"):
        api.cached_optimal(s, method="magic")


def test_outcomes_of_older_entries_still_load():
    """Entries written before StartOutcome had ``stage`` and ``nodes`` read as full-mesh."""
    from uavoid.optimal.numerical import StartOutcome

    old = {
        "label": "straight",
        "converged": True,
        "verified": True,
        "time_s": 1.0,
        "min_separation_m": None,
        "goal_error_m": 0.0,
        "iterations": 3,
        "solve_time_s": 0.1,
        "status": "Solve_Succeeded",
        "subpoints": 4,
    }
    out = StartOutcome(**old)
    assert out.stage == "full" and out.nodes is None
