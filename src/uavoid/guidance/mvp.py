"""``mvp``: BlueSky's conflict resolution, the Modified Voltage Potential, as a heading law.

A reference law from the air-traffic side, to compare the avoidance laws with:
the state-based conflict detection and the Modified Voltage Potential (MVP)
resolution of the BlueSky open air-traffic simulator (TU Delft; Hoekstra's
MVP), with its "past CPA" resumption, restricted to heading changes at the
ownship's constant speed (BlueSky's ``RMETHH HDG``). Written from the formulas
of BlueSky's ``statebased``, ``mvp`` and ``pastcpa`` modules, horizontally (the
flight is co-altitude). At each step, for every encounter:

- **Detection.** An intruder is in conflict when the straight projections of
  both (relative velocity ``vrel`` = intruder's minus ownship's, relative
  position ``d``) pass within Rp and enter that circle within the lookahead
  (``lookahead_s``, BlueSky's 300 s) and leave it after now.
- **Resolution.** For each intruder in conflict, with ``tcpa`` the time of
  closest approach and ``c = d + vrel tcpa`` the intruder's position at it
  relative to the ownship (``|c|`` the miss distance, at least 10 m; head-on,
  perpendicular to ``d``), the ownship's velocity changes by
  ``-(R' - |c|) c / (|tcpa| |c|)`` with ``R' = margin Rp`` (BlueSky's
  ``resofach``, 1.05); outside ``R'``, ``R'`` is first divided by
  ``cos(asin(R'/|d|) - asin(|c|/|d|))`` so that the new projection does not
  graze the circle. The changes of all intruders in conflict add up; the
  ownship turns onto the direction of its new velocity at its turn-rate limit
  (speed unchanged).
- **Resumption.** An intruder once in conflict keeps the law resolving until
  the pair is past its closest approach (``d . vrel > 0``), out of Rp and not
  "bouncing" (tracks within 30 degrees and within ``R'``). While resolving with
  no intruder in conflict the ownship holds its heading, as BlueSky's does;
  then it turns back to the goal (direct to its next waypoint).
- **Update.** Detection and resolution run every ``update_s`` (BlueSky's
  ``asas_dt``, 1 s), from the first step; in between the ownship turns onto the
  heading last set (or, not resolving, onto the goal's bearing every step).
  Run every step instead (``update_s`` at most the step), MVP chatters between
  conflicts that pull opposite ways: the resolution is an increment on the
  current velocity, so each step's turn changes the next one's.

It is not time-optimal and makes no promise of keeping Rp against turning
intruders (it projects everyone straight); it is the baseline a DAA researcher
knows. The intruders do not resolve here (in BlueSky each aircraft resolves its
own conflicts, so a pair shares the manoeuvre), and the speed is held (BlueSky's
default resolves with speed and heading), so the ownship alone turns the whole
velocity change into a heading: one overtaking from behind gets almost no turn.
``u`` is the turn onto the resolution heading within a step, saturated at
``C``; it is never NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np

from uavoid.angles import wrap_pi
from uavoid.errors import InputError
from uavoid.guidance.base import (
    Command,
    Observation,
    goal_bearing,
    law_params,
    register_law,
    saturate,
    turn_side,
    update_due,
)

__all__ = ["MvpLaw", "MvpParams"]


@dataclass(frozen=True)
class MvpParams:
    """Parameters of the ``mvp`` law (BlueSky's defaults).

    Attributes
    ----------
    lookahead_s : float
        Conflicts entered later than this are ignored, s, > 0 (BlueSky's
        ``asas_dtlookahead``, 300 s).
    margin : float
        The resolution aims at ``margin Rp``, >= 1 (``asas_marh``, 1.05).
    head_on_m : float
        Least miss distance the resolution works with, m, > 0 (10 m): nearer,
        the pair counts as head-on and the resolution turns perpendicular.
    bouncing_deg : float
        A pair within ``margin Rp`` whose tracks differ by less than this keeps
        the resolution on after its closest approach, deg (30).
    update_s : float
        Period of the detection and resolution, s (``asas_dt``, 1 s).
    """

    lookahead_s: float = 300.0
    margin: float = 1.05
    head_on_m: float = 10.0
    bouncing_deg: float = 30.0
    update_s: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0.0:
                raise InputError("must be a finite number > 0", field=f.name, value=value)
        if self.margin < 1.0:
            raise InputError("must be >= 1", field="margin", value=self.margin)


@register_law("mvp")
class MvpLaw:
    """BlueSky's MVP conflict resolution, heading only (see the module docstring).

    Parameters
    ----------
    params : MvpParams, optional
        The parameter set; or give its fields as keywords.
    **overrides
        Fields of :class:`MvpParams`.

    Examples
    --------
    Heading north to a goal 20 km ahead, an intruder 10 km ahead flying south,
    200 m right of the track: MVP turns left, away from the miss point, at the limit.

    >>> obs = Observation(
    ...     t=0.0, dt=1.0, position=np.zeros((1, 2)), heading=np.array([np.pi / 2]),
    ...     speed=np.array([100.0]), max_turn_rate=np.array([0.05]),
    ...     goal=np.array([[0.0, 20_000.0]]), safety_radius=np.array([1000.0]),
    ...     intruder_position=np.array([[[200.0, 10_000.0]]]),
    ...     intruder_velocity=np.array([[[0.0, -100.0]]]), intruder_acceleration=np.zeros((1, 1)),
    ...     intruder_mask=np.ones((1, 1), bool), active=np.ones(1, bool))
    >>> law = MvpLaw()
    >>> law.reset(1)
    >>> cmd = law.command(obs)
    >>> cmd.turn_rate.tolist(), cmd.conflict.tolist(), cmd.side.tolist()
    ([0.05], [True], [1])
    """

    name: ClassVar[str]
    params: MvpParams

    def __init__(self, params: MvpParams | None = None, **overrides: Any) -> None:
        self.params = law_params(MvpParams, params, overrides)
        self.reset(0)

    def __repr__(self) -> str:
        return f"MvpLaw({self.params!r})"

    def reset(self, n_encounters: int) -> None:
        """Forget the pairs being resolved; a new batch of ``n_encounters``."""
        if n_encounters < 0:
            raise InputError("must be >= 0", field="n_encounters", value=n_encounters)
        self._resolving = np.zeros((n_encounters, 0), dtype=bool)
        self._target = np.zeros(n_encounters)  # (the heading set at the last update)
        self._mode = np.zeros(n_encounters, dtype=np.int8)  # 0 goal, 1 resolve, 2 hold
        self._conflict = np.zeros(n_encounters, dtype=bool)
        self._last_update = -math.inf

    def command(self, obs: Observation) -> Command:
        """Resolve, hold or fly to the goal, for every encounter."""
        n = obs.n_encounters
        if self._resolving.shape[0] != n:
            self.reset(n)
        if update_due(obs.t, self._last_update, self.params.update_s):
            self._update(obs)
            self._last_update = obs.t
        target = np.where(self._mode == 0, goal_bearing(obs), self._target)
        u = saturate(wrap_pi(target - obs.heading) / obs.dt, obs.max_turn_rate)
        resolving = self._mode != 0
        return Command(turn_rate=u, conflict=resolving, side=turn_side(u, resolving))

    def _update(self, obs: Observation) -> None:
        """Detection, resolution and resumption at an update: the mode and target heading."""
        prm = self.params
        n, m = obs.n_encounters, obs.n_intruders
        if self._resolving.shape[1] != m:  # (a batch's padding may grow)
            grown = np.zeros((n, m), dtype=bool)
            k = min(m, self._resolving.shape[1])
            grown[:, :k] = self._resolving[:, :k]
            self._resolving = grown
        rp = obs.safety_radius[:, None]
        own_v = obs.velocity
        d = obs.intruder_position - obs.position[:, None, :]
        vrel = obs.intruder_velocity - own_v[:, None, :]
        dist2 = np.sum(d * d, axis=-1)
        dist = np.sqrt(dist2)
        vv = np.maximum(np.sum(vrel * vrel, axis=-1), 1e-6)  # (BlueSky's floor)
        dv_dot = np.sum(d * vrel, axis=-1)
        tcpa = -dv_dot / vv
        dcpa2 = np.abs(dist2 - tcpa * tcpa * vv)
        inside = np.sqrt(np.maximum(rp * rp - dcpa2, 0.0) / vv)
        conflict = (
            obs.intruder_mask
            & (dcpa2 < rp * rp)
            & (tcpa - inside < prm.lookahead_s)
            & (tcpa + inside > 0.0)
        )
        # the resolution of each intruder in conflict (BlueSky's MVP, horizontal)
        r_m = prm.margin * rp
        c = d + vrel * tcpa[..., None]
        c_abs = np.sqrt(np.sum(c * c, axis=-1))
        head_on = c_abs <= prm.head_on_m
        safe_dist = np.where(dist > 0.0, dist, 1.0)
        perpendicular = np.stack([d[..., 1], -d[..., 0]], axis=-1) / safe_dist[..., None]
        c = np.where(head_on[..., None], perpendicular * prm.head_on_m, c)
        c_abs = np.where(head_on, prm.head_on_m, c_abs)
        outside = (r_m < dist) & (c_abs < dist)
        with np.errstate(invalid="ignore", divide="ignore"):
            erratum = np.cos(
                np.arcsin(np.clip(r_m / safe_dist, -1.0, 1.0))
                - np.arcsin(np.clip(c_abs / safe_dist, -1.0, 1.0))
            )
            aim = np.where(outside, r_m / np.where(erratum > 0.0, erratum, 1.0), r_m)
        time = np.maximum(np.abs(tcpa), 1e-6)
        dv = ((aim - c_abs) / (time * c_abs))[..., None] * c
        dv = np.where(conflict[..., None] & np.isfinite(dv), dv, 0.0)
        new_v = own_v - dv.sum(axis=1)
        # resumption: past the closest approach, out of Rp, not bouncing
        track_gap = np.abs(
            wrap_pi(
                np.arctan2(obs.intruder_velocity[..., 1], obs.intruder_velocity[..., 0])
                - obs.heading[:, None]
            )
        )
        bouncing = (track_gap < math.radians(prm.bouncing_deg)) & (dist < r_m)
        keep = (dv_dot <= 0.0) | (dist < rp) | bouncing
        self._resolving = obs.intruder_mask & (conflict | (self._resolving & keep))
        resolving = self._resolving.any(axis=1)
        any_conflict = conflict.any(axis=1)
        speed = np.hypot(new_v[:, 0], new_v[:, 1])
        reso = np.where(speed > 0.0, np.arctan2(new_v[:, 1], new_v[:, 0]), obs.heading)
        self._mode = np.where(any_conflict, 1, np.where(resolving, 2, 0)).astype(np.int8)
        self._target = np.where(any_conflict, reso, obs.heading)
