"""Tests of the ``mvp`` law: BlueSky's MVP conflict resolution, heading only."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from law_checks import check_commands
from uavoid.errors import InputError
from uavoid.guidance import make_law
from uavoid.guidance.mvp import MvpLaw, MvpParams
from uavoid.io.scenario_file import builtin_ids, load_scenario
from uavoid.sim import simulate
from uavoid.units import FT

PAPER = [name for name in builtin_ids() if name.startswith("paper-")]


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 6), st.integers(0, 4))
def test_commands_are_finite_and_within_the_limit(seed: int, e: int, m: int) -> None:
    check_commands(MvpLaw(), seed, e, m)


@pytest.mark.parametrize("name", PAPER)
def test_the_paper_scenarios_arrive_and_keep_separation(name: str) -> None:
    s = load_scenario(name)
    m = simulate(s, "mvp")[0].metrics()
    assert m["arrived"] and m["min_separation_m"] >= s.safety_radius - FT
    assert m["turn_rate_sign_changes"] <= 5


def test_an_update_every_step_chatters() -> None:
    # BlueSky resolves every asas_dt (1 s); every step, between two obstacles that pull
    # opposite ways, the heading flips step by step
    s = load_scenario("paper-static-multi")
    default = simulate(s, "mvp")[0].metrics()["turn_rate_sign_changes"]
    every_step = simulate(s, MvpLaw(update_s=0.1))[0].metrics()["turn_rate_sign_changes"]
    assert default <= 5 < 100 < every_step


def test_resolution_then_back_to_the_goal() -> None:
    # the crossing: a right turn while in conflict, held, then the turn back to the goal
    s = load_scenario("paper-crossing")
    r = simulate(s, "mvp")[0]
    u, conflict = np.asarray(r.u), np.asarray(r.conflict)
    assert conflict[0] and not conflict[-1]
    first_off = int(np.argmax(~conflict))
    assert np.any(u[first_off:] != 0.0)  # (back toward the goal)
    assert r.metrics()["arrived"]


def test_parameters() -> None:
    assert isinstance(make_law("mvp"), MvpLaw)
    assert MvpLaw(margin=1.2).params == MvpParams(margin=1.2)
    for bad, field in (
        ({"margin": 0.9}, "margin"), ({"lookahead_s": 0.0}, "lookahead_s"),
        ({"update_s": math.nan}, "update_s"), ({"head_on_m": -1.0}, "head_on_m"),
    ):  # fmt: skip
        with pytest.raises(InputError) as err:
            MvpParams(**bad)
        assert err.value.field == field
    with pytest.raises(InputError):
        MvpLaw(bounce=3.0)
    with pytest.raises(InputError):
        MvpLaw(MvpParams(), margin=1.1)
    with pytest.raises(InputError):
        MvpLaw().reset(-1)
