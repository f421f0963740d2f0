"""Tests of the ``daa-bands`` law: DAIDALUS's direction bands followed to the goal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from law_checks import check_commands
from uavoid.errors import InputError
from uavoid.guidance import make_law
from uavoid.guidance.base import Observation
from uavoid.guidance.daa_bands import DaaBandsLaw, DaaBandsParams
from uavoid.io.scenario_file import load_scenario
from uavoid.sim import simulate
from uavoid.units import FT


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 3), st.integers(0, 3))
def test_commands_are_finite_and_within_the_limit(seed: int, e: int, m: int) -> None:
    check_commands(DaaBandsLaw(), seed, e, m)


@pytest.mark.parametrize("name", ["paper-static-multi", "paper-crossing", "paper-turning"])
def test_paper_scenarios_arrive_and_keep_separation(name: str) -> None:
    s = load_scenario(name)
    m = simulate(s, "daa-bands")[0].metrics()
    assert m["arrived"] and m["min_separation_m"] >= s.safety_radius - FT
    assert m["turn_rate_sign_changes"] <= 4


def test_no_conflict_flies_to_the_goal() -> None:
    # an intruder far behind and flying away: the goal's bearing is clear
    obs = Observation(
        t=0.0, dt=0.1, position=np.zeros((1, 2)), heading=np.array([0.0]),
        speed=np.array([100.0]), max_turn_rate=np.array([0.05]),
        goal=np.array([[0.0, 20_000.0]]), safety_radius=np.array([1000.0]),
        intruder_position=np.array([[[0.0, -30_000.0]]]),
        intruder_velocity=np.array([[[0.0, -100.0]]]), intruder_acceleration=np.zeros((1, 1)),
        intruder_mask=np.ones((1, 1), bool), active=np.ones(1, bool),
    )  # fmt: skip
    law = DaaBandsLaw()
    law.reset(1)
    cmd = law.command(obs)
    assert not cmd.conflict[0] and cmd.side[0] == 0
    assert cmd.turn_rate[0] == pytest.approx(0.05)  # (left, onto the goal's bearing north)


def test_parameters() -> None:
    assert isinstance(make_law("daa-bands"), DaaBandsLaw)
    assert DaaBandsLaw(margin=1.2).params == DaaBandsParams(margin=1.2)
    for bad, field in (
        ({"margin": 0.9}, "margin"), ({"lookahead_s": 0.0}, "lookahead_s"),
        ({"update_s": math.nan}, "update_s"), ({"edge_deg": -1.0}, "edge_deg"),
        ({"step_deg": 20.0}, "step_deg"),
    ):  # fmt: skip
        with pytest.raises(InputError) as err:
            DaaBandsParams(**bad)
        assert err.value.field == field
    with pytest.raises(InputError):
        DaaBandsLaw(width=3.0)
    with pytest.raises(InputError):
        DaaBandsLaw().reset(-1)
