"""``daa-bands``: DAIDALUS's direction bands, followed to the goal, as a heading law.

A reference law from the detect-and-avoid side: the ownship steers by
DAIDALUS's horizontal direction bands (:func:`uavoid.conflict.bands.direction_bands`),
the guidance a DO-365 system shows its pilot, with a pilot who always takes it.
Every ``update_s`` (1 s, DAIDALUS's usual rate), for every encounter:

- **The bands.** Every track ``step_deg`` apart (1 degree), turned onto at the
  ownship's turn-rate limit and then flown straight, against every intruder
  flown straight at its current velocity, is red when it comes within
  ``margin Rp`` within ``lookahead_s`` (DAIDALUS's 180 s): one ``NEAR`` level
  whose volume is that circle (a CD3D cylinder) and whose alerting time is the
  lookahead. Where no track is clear, DAIDALUS's recovery bands (out of Rp
  from the earliest time possible, the recovery circle shrunk by 10 % while no
  track recovers, down to ``0.1 Rp``).
- **The track.** The goal's bearing if it is clear. Otherwise the clear (else
  recovery) track nearest to it, ``edge_deg`` (2 degrees) inside its band when
  the band is wider than twice that: on the side of the goal's bearing (left or
  right of it) taken last while that side's best track is within ``persistence_deg``
  (DAIDALUS's ``persistence_preferred_hdir``, 15 degrees) of the other's, so
  that two near-equal sides do not alternate; a track more than 90 degrees off
  turned to the other way than the last turn costs that much more too. With no
  clear and no recovery track, the track straight away from the nearest intruder.
- **The turn.** Onto that track at the turn-rate limit, as the bands assume,
  until the next update (the heading held if the track is within half a step
  of it: the bands' edges lie on a grid of tracks about the current one, so
  they move by a step as the heading moves by a fraction of one); out of
  conflict, onto the goal's bearing every step, except that a goal inside the
  circle of that turn (which would be circled for ever) is first flown past
  straight on, where the last bands had that track clear.

It is not time-optimal (the bands know nothing of the goal beyond the bearing
compared) and projects every intruder straight, so a turning intruder can
still close in; it is the baseline a DAA engineer knows. ``u`` is the turn onto
the track within a step, saturated at ``C``; it is never NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np

from uavoid.angles import wrap_pi
from uavoid.conflict.bands import BAND_REGIONS, DirectionBands, direction_bands
from uavoid.conflict.do365 import Alerter, BandsParameters, CylinderVolume, DaidalusConfig
from uavoid.conflict.turning import turn_circle
from uavoid.errors import InputError
from uavoid.guidance.base import (
    SIDE_LEFT,
    SIDE_NONE,
    SIDE_RIGHT,
    Command,
    Observation,
    goal_bearing,
    law_params,
    register_law,
    saturate,
    turn_side,
    update_due,
)

__all__ = ["DaaBandsLaw", "DaaBandsParams"]

_NONE = BAND_REGIONS.index("NONE")
_RECOVERY = BAND_REGIONS.index("RECOVERY")


@dataclass(frozen=True)
class DaaBandsParams:
    """Parameters of the ``daa-bands`` law.

    Attributes
    ----------
    lookahead_s : float
        The bands' lookahead, s, > 0 (DAIDALUS's DO-365 configurations: 180 s).
    margin : float
        The red volume is the circle of ``margin Rp``, >= 1 (1.1).
    step_deg : float
        Granularity of the tracks, deg, > 0 and at most 10 (DAIDALUS's 1).
    edge_deg : float
        How far inside a band the track is taken, deg, >= 0 (2).
    persistence_deg : float
        Keep the side taken last while its best track is within this of the
        other side's, deg, >= 0 (DAIDALUS's ``persistence_preferred_hdir``, 15).
    update_s : float
        Period of the bands, s, > 0 (1).
    """

    lookahead_s: float = 180.0
    margin: float = 1.1
    step_deg: float = 1.0
    edge_deg: float = 2.0
    persistence_deg: float = 15.0
    update_s: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            positive = f.name in ("lookahead_s", "step_deg", "update_s")
            if (
                not isinstance(value, int | float)
                or not math.isfinite(value)
                or value < 0.0
                or (positive and value == 0.0)
            ):
                bound = "> 0" if positive else ">= 0"
                raise InputError(f"must be a finite number {bound}", field=f.name, value=value)
        if self.margin < 1.0:
            raise InputError("must be >= 1", field="margin", value=self.margin)
        if self.step_deg > 10.0:
            raise InputError("must be at most 10", field="step_deg", value=self.step_deg)


@register_law("daa-bands")
class DaaBandsLaw:
    """DAIDALUS's direction bands followed to the goal (see the module docstring).

    Parameters
    ----------
    params : DaaBandsParams, optional
        The parameter set; or give its fields as keywords.
    **overrides
        Fields of :class:`DaaBandsParams`.

    Examples
    --------
    Heading north to a goal 20 km ahead, an intruder 10 km ahead flying south
    200 m right of the track: the goal's bearing is red, the nearest clear track
    is to the left, and the law turns left at the limit.

    >>> obs = Observation(
    ...     t=0.0, dt=1.0, position=np.zeros((1, 2)), heading=np.array([np.pi / 2]),
    ...     speed=np.array([100.0]), max_turn_rate=np.array([0.05]),
    ...     goal=np.array([[0.0, 20_000.0]]), safety_radius=np.array([1000.0]),
    ...     intruder_position=np.array([[[200.0, 10_000.0]]]),
    ...     intruder_velocity=np.array([[[0.0, -100.0]]]), intruder_acceleration=np.zeros((1, 1)),
    ...     intruder_mask=np.ones((1, 1), bool), active=np.ones(1, bool))
    >>> law = DaaBandsLaw()
    >>> law.reset(1)
    >>> cmd = law.command(obs)
    >>> cmd.turn_rate.tolist(), cmd.conflict.tolist(), cmd.side.tolist()
    ([0.05], [True], [1])
    """

    name: ClassVar[str]
    params: DaaBandsParams

    def __init__(self, params: DaaBandsParams | None = None, **overrides: Any) -> None:
        self.params = law_params(DaaBandsParams, params, overrides)
        self.reset(0)

    def __repr__(self) -> str:
        return f"DaaBandsLaw({self.params!r})"

    def reset(self, n_encounters: int) -> None:
        """Forget the sides taken; a new batch of ``n_encounters``."""
        if n_encounters < 0:
            raise InputError("must be >= 0", field="n_encounters", value=n_encounters)
        self._target = np.zeros(n_encounters)  # (the heading set at the last update)
        self._avoiding = np.zeros(n_encounters, dtype=bool)
        self._side = np.zeros(n_encounters, dtype=np.int8)  # the side taken last
        self._turn = np.zeros(n_encounters)  # the last turn's sense, +1 clockwise
        self._straight_clear = np.ones(n_encounters, dtype=bool)  # (the track flown)
        self._last_update = -math.inf

    def command(self, obs: Observation) -> Command:
        """Follow the bands, or fly to the goal, for every encounter."""
        n = obs.n_encounters
        if self._target.shape[0] != n:
            self.reset(n)
        if update_due(obs.t, self._last_update, self.params.update_s):
            self._update(obs)
            self._last_update = obs.t
        goal = goal_bearing(obs)
        target = np.where(self._avoiding, self._target, goal)
        err = wrap_pi(target - obs.heading)
        # a goal inside the circle of the turn toward it is never reached by that turn,
        # which would circle it for ever (random-s2-0054): fly straight on, where the
        # last bands had the track flown clear, until the goal is outside that circle
        toward = np.sign(err) * obs.speed * obs.max_turn_rate
        centre, radius = turn_circle(obs.position, obs.velocity, toward)
        off = obs.goal - centre  # (inf where the goal's bearing is the heading)
        inside = np.einsum("ei,ei->e", off, off) < (radius * (1.0 - 1e-9)) ** 2
        err = np.where(~self._avoiding & inside & self._straight_clear, 0.0, err)
        # a track more than 90 degrees off is turned to the way chosen (clockwise,
        # +1, is a negative u), not the shorter way, which flips about 180 degrees
        want = -self._turn
        flip = self._avoiding & (np.abs(err) > np.pi / 2.0) & (want * err < 0.0)
        err = np.where(flip, err - np.sign(err) * 2.0 * np.pi, err)
        u = saturate(err / obs.dt, obs.max_turn_rate)
        avoiding = self._avoiding.copy()
        return Command(turn_rate=u, conflict=avoiding, side=turn_side(u, avoiding))

    def _update(self, obs: Observation) -> None:
        """The bands of every active encounter with traffic, and the track to fly."""
        goal = goal_bearing(obs)
        prm_step = self.params.step_deg
        for e in range(obs.n_encounters):
            mask = obs.intruder_mask[e]
            if not (obs.active[e] and mask.any() and obs.speed[e] > 0.0):
                self._avoiding[e], self._side[e], self._turn[e] = False, SIDE_NONE, 0.0
                self._straight_clear[e] = True
                continue
            bands = self._bands(obs, e, mask)
            self._straight_clear[e] = _free_at(bands, bands.course, 0.0)
            goal_course = (math.pi / 2.0 - goal[e]) % (2.0 * math.pi)
            if _free_at(bands, goal_course, math.radians(self.params.edge_deg)):
                self._avoiding[e], self._side[e], self._turn[e] = False, SIDE_NONE, 0.0
                continue
            course = self._track(bands, goal_course, e)
            if course is None:  # (no clear or recovery track: away from the nearest)
                d = obs.intruder_position[e, mask] - obs.position[e]
                near = d[np.argmin(np.hypot(d[:, 0], d[:, 1]))]
                heading = math.atan2(-near[1], -near[0]) if np.any(near) else obs.heading[e]
            else:
                heading = math.pi / 2.0 - course
                # (within half a step of the heading flown: hold it, since the bands'
                # edges move by a step as the heading moves by a fraction of one)
                if abs(wrap_pi(heading - obs.heading[e])) < math.radians(prm_step) / 2.0:
                    heading = float(obs.heading[e])
            self._target[e] = wrap_pi(heading)
            self._avoiding[e] = True

    def _bands(self, obs: Observation, e: int, mask: np.ndarray) -> DirectionBands:
        prm = self.params
        rp = float(obs.safety_radius[e])
        volume = CylinderVolume(d=prm.margin * rp, h=1.0)
        alerter = Alerter("daa-bands", (volume,), (prm.lookahead_s,), ("NEAR",))
        bands = BandsParameters(
            turn_rate=float(obs.max_turn_rate[e]),
            step=math.radians(prm.step_deg),
            min_horizontal_recovery=rp,
            min_vertical_recovery=1.0,
            horizontal_nmac=0.1 * rp,
            vertical_nmac=1.0,
        )
        config = DaidalusConfig(
            name="daa-bands", alerters=(alerter,), lookahead=prm.lookahead_s,
            corrective_level=1, bands=bands,
        )  # fmt: skip
        flat = np.zeros(1)
        own_p = np.concatenate([obs.position[e], flat])
        own_v = np.concatenate([obs.velocity[e], flat])
        k = int(mask.sum())
        tp = np.concatenate([obs.intruder_position[e, mask], np.zeros((k, 1))], axis=1)
        tv = np.concatenate([obs.intruder_velocity[e, mask], np.zeros((k, 1))], axis=1)
        return direction_bands(own_p, own_v, tp, tv, config)

    def _track(self, bands: DirectionBands, goal_course: float, e: int) -> float | None:
        """The clear (else recovery) track to fly, with the side kept; None if none."""
        prm = self.params
        for region in (_NONE, _RECOVERY):
            ranges = np.flatnonzero(bands.region == region)
            if ranges.size:
                break
        else:
            return None
        edge = math.radians(prm.edge_deg)
        best: dict[int, tuple[float, float]] = {}  # side: (distance to the goal, course)
        for r in ranges.tolist():
            lo, hi = float(bands.low[r]), float(bands.high[r])
            inset = min(edge, (hi - lo) / 2.0)
            a, b = lo + inset, hi - inset
            # the point of [a, b] nearest to the goal's course (on the circle)
            offset = (goal_course - a) % (2.0 * math.pi)
            point = goal_course if offset <= b - a else (
                b if offset - (b - a) < 2.0 * math.pi - offset else a
            )  # fmt: skip
            # (the side of the goal's course it passes on: clockwise of it is right)
            offset_goal = float(wrap_pi(point - goal_course))
            distance = abs(offset_goal)
            # a large turn the other way than the last one costs the persistence too
            # (a track about behind would otherwise be turned to one way, then the other)
            turn = float(wrap_pi(point - bands.course))
            if abs(turn) > math.pi / 2.0 and self._turn[e] * turn < 0.0:
                distance += math.radians(prm.persistence_deg)
            side = SIDE_RIGHT if offset_goal > 0.0 else SIDE_LEFT
            if side not in best or distance < best[side][0]:
                best[side] = (distance, point)
        last = int(self._side[e])
        choice = min(best, key=lambda s: best[s][0])
        other = SIDE_LEFT if choice == SIDE_RIGHT else SIDE_RIGHT
        if last == other and last in best:
            if best[last][0] <= best[choice][0] + math.radians(prm.persistence_deg):
                choice = last
        self._side[e] = choice
        self._turn[e] = float(np.sign(wrap_pi(best[choice][1] - bands.course)))
        return best[choice][1] % (2.0 * math.pi)


def _free_at(bands: DirectionBands, course: float, room: float) -> bool:
    """Whether a conflict-free range holds the course with ``room`` (rad) either side."""
    free = bands.region == _NONE
    if np.all(free):
        return True
    two_pi = 2.0 * math.pi
    ranges = list(zip(bands.low[free].tolist(), bands.high[free].tolist(), strict=True))
    # (a clear range across north is written as two: [x, 2 pi] and [0, y])
    if len(ranges) > 1 and ranges[0][0] == 0.0 and ranges[-1][1] >= two_pi * (1.0 - 1e-12):
        ranges = [(ranges[-1][0] - two_pi, ranges[0][1]), *ranges[1:-1]]
    c = course % two_pi
    for lo, hi in ranges:
        for x in (c, c - two_pi):
            if lo + min(room, (hi - lo) / 2.0) <= x <= hi - min(room, (hi - lo) / 2.0):
                return True
    return False
