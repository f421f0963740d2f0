"""Tests of the ``daa-bands`` law: DAIDALUS's direction bands followed to the goal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavoid.errors import InputError
from uavoid.guidance import make_law
from uavoid.guidance.base import Observation
from uavoid.guidance.daa_bands import DaaBandsLaw, DaaBandsParams
from uavoid.io.scenario_file import load_scenario
from uavoid.sim import simulate
from uavoid.units import FT


def _observation(rng: np.random.Generator, e: int, m: int, t: float = 0.0) -> Observation:
    return Observation(
        t=t, dt=float(rng.choice([0.05, 0.1, 1.0])), position=rng.normal(0, 5000, (e, 2)),
        heading=rng.uniform(-np.pi, np.pi, e), speed=rng.uniform(10, 300, e),
        max_turn_rate=rng.uniform(0.01, 0.3, e), goal=rng.normal(0, 20000, (e, 2)),
        safety_radius=rng.uniform(10, 3000, e),
        intruder_position=rng.normal(0, 5000, (e, m, 2)),
        intruder_velocity=rng.normal(0, 150, (e, m, 2)),
        intruder_acceleration=np.zeros((e, m)), intruder_mask=rng.random((e, m)) < 0.8,
        active=np.ones(e, bool),
    )  # fmt: skip


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 3), st.integers(0, 3))
def test_commands_are_finite_and_within_the_limit(seed: int, e: int, m: int) -> None:
    rng = np.random.default_rng(seed)
    law = DaaBandsLaw()
    law.reset(e)
    for step in range(4):  # (through updates and between them)
        obs = _observation(rng, e, m, t=0.5 * step)
        if step == 3:  # degenerate: an intruder on the ownship, at rest relative to it
            obs.intruder_position[:, :1] = obs.position[:, None, :]
            obs.intruder_velocity[:, :1] = obs.velocity[:, None, :]
            obs.goal[0] = obs.position[0]
        cmd = law.command(obs)
        assert np.all(np.isfinite(cmd.turn_rate))
        assert np.all(np.abs(cmd.turn_rate) <= obs.max_turn_rate)
        assert cmd.conflict.dtype == bool and cmd.side.dtype == np.int8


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
