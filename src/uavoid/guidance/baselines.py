"""Baseline guidance laws: references for tests and comparisons, not avoidance laws.

``goal``
    Steer straight to the goal and ignore every intruder: the command that
    turns the heading onto the bearing of the goal within one step,
    ``u = wrap(bearing - psi) / dt``, saturated at ``C`` (the paper's Eq. 29
    with the goal as the target). It gives the unobstructed path, so the
    simulator and the metrics can be tested without an avoidance law.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from uavoid.angles import wrap_pi
from uavoid.errors import InputError
from uavoid.guidance.base import (
    SIDE_NONE,
    Command,
    Observation,
    goal_bearing,
    register_law,
    saturate,
)

__all__ = ["GoalLaw"]


@register_law("goal")
class GoalLaw:
    """Fly to the goal, ignoring intruders (a baseline).

    Examples
    --------
    >>> obs = Observation(
    ...     t=0.0, dt=0.5, position=np.zeros((2, 2)), heading=np.array([0.0, np.pi / 2]),
    ...     speed=np.full(2, 100.0), max_turn_rate=np.full(2, 0.1),
    ...     goal=np.array([[1000.0, 10.0], [0.0, -1000.0]]), safety_radius=np.full(2, 500.0),
    ...     intruder_position=np.zeros((2, 0, 2)), intruder_velocity=np.zeros((2, 0, 2)),
    ...     intruder_acceleration=np.zeros((2, 0)), intruder_mask=np.zeros((2, 0), bool),
    ...     active=np.ones(2, bool))
    >>> cmd = GoalLaw().command(obs)
    >>> np.round(cmd.turn_rate, 6).tolist(), cmd.conflict.tolist(), cmd.side.tolist()
    ([0.019999, 0.1], [False, False], [0, 0])
    """

    name: ClassVar[str]

    def __repr__(self) -> str:
        return "GoalLaw()"

    def reset(self, n_encounters: int) -> None:
        """Nothing to forget: the law is stateless."""
        if n_encounters < 0:
            raise InputError("must be >= 0", field="n_encounters", value=n_encounters)

    def command(self, obs: Observation) -> Command:
        """``u = wrap(bearing to goal - psi) / dt`` saturated at ``C``, for every encounter.

        An encounter at its goal point (bearing undefined) gets ``u = 0``.
        """
        u = saturate(wrap_pi(goal_bearing(obs) - obs.heading) / obs.dt, obs.max_turn_rate)
        n = obs.n_encounters
        return Command(
            turn_rate=u,
            conflict=np.zeros(n, dtype=bool),
            side=np.full(n, SIDE_NONE, dtype=np.int8),
        )
