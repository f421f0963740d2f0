"""The paper's collision avoidance law (Table 1 with Eqs. 28-35), registered as ``paper``.

Every step, for every encounter of the batch:

1. Predict the expected conflict time and distance against every intruder with
   the paper's predictor (:func:`uavoid.conflict.predict.predict_conflicts`,
   ``method="paper"``: Eq. 17 for static and straight intruders, the windowed
   linearization of Eqs. 18-27 for turning ones), from the sensed state only.
2. If no conflict distance is within the safety radius ``Rp`` (Table 1: "if the
   conflict distance is greater than the safety distance"), steer to the goal:
   ``u = wrap(bearing to goal - psi) / dt``.
3. Otherwise take the **static-equivalent obstacle** ``A``, the intruder's
   position at the conflict time. For a moving obstacle re-predict twice, with
   the ownship flying the left tangent to ``A`` (heading ``theta_c + theta``)
   and the right one (``theta_c - theta``): ``B`` and ``C`` are where the
   obstacle is at those conflict times (Fig. 5, Eqs. 33-35; a static obstacle
   gives ``B = C = A``). The left maneuver is the tangent-arc-tangent path
   round the circle ``(B, Rp)``, the right one round ``(C, Rp)``; their times
   (Eqs. 32, 34) are computed by :mod:`uavoid.guidance.tangents`. If the right
   time is greater than the left, fly left, else right (Table 1's test, so a
   tie goes right): ``u = wrap(tangent heading - psi) / dt``.
4. Every command is saturated at ``C`` (:func:`uavoid.guidance.base.saturate`).

Choices where the paper is silent (documented in ``docs/paper-law.md``):

- **Several obstacles** (Fig. 7): Table 1 speaks of one conflict. The law
  avoids the intruder in conflict with the *earliest* expected conflict time
  (ties: the smaller conflict distance, then the lower index) and ignores the
  others for this step; the next step decides afresh.
- **Re-prediction without a conflict time**: if the prediction along a
  tangent heading has no conflict time at all (``inf``: e.g. a turning
  intruder whose circle the new line no longer crosses, or beyond the
  horizon), that side uses ``A``. Otherwise ``B`` (``C``) is the obstacle
  position at the predicted time of closest approach on that line, whether or
  not it is within ``Rp``: it is where the obstacle is when the aircraft passes
  it.
- **Half-angle about B and C**: Eq. 33 writes the same ``theta`` as Eq. 28;
  the law recomputes ``theta = asin(Rp / |B - X|)`` (resp. ``C``) so that the
  heading is a tangent of the circle whose tangent points Eq. 34 uses.
- **Arcs**: Eq. 31's sums with ``atan2`` quadrants and a modulo 2 pi
  (:mod:`uavoid.guidance.tangents`); the side the straight line to the goal
  passes clear of the circle gets a negative arc, not a wrap to nearly a
  full turn (which turns the aircraft back into a circle it is riding past
  the goal's tangent point).
- **Inside the circle** (``d <= Rp``): ``theta = pi / 2`` (the limit of
  ``asin``), so the tangent headings are square to the bearing, and the
  tangent length is 0. Coincident positions give the bearing ``atan2(0, 0) = 0``.
- Faithful, including the known weakness: once the aircraft rides a tangent
  the predicted distance sits at ``Rp`` and the conflict test flips from step
  to step, so the command chatters. This is the baseline; it is not smoothed.

Inactive encounters get ``u = 0``, no conflict, side 0; masked (padding)
intruders are ignored. The law is stateless.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np
from numpy.typing import NDArray

from uavoid.angles import wrap_pi
from uavoid.conflict.predict import predict_conflicts
from uavoid.errors import InputError
from uavoid.guidance.base import (
    SIDE_LEFT,
    SIDE_NONE,
    SIDE_RIGHT,
    Command,
    Observation,
    law_params,
    register_law,
    saturate,
)
from uavoid.guidance.tangents import maneuver_paths, tangent_cone

__all__ = ["PaperDecision", "PaperLaw", "PaperParams"]

FloatArray = NDArray[np.float64]

_METHODS = ("paper", "exact")
_NON_NEGATIVE = ("speed", "max_turn_rate", "safety_radius")


@dataclass(frozen=True)
class PaperParams:
    """Parameters of the ``paper`` law.

    Attributes
    ----------
    horizon : float
        Look-ahead of the conflict prediction, s, > 0 (``inf``, the paper's, by
        default): a conflict later than this is ignored.
    method : {"paper", "exact"}
        Conflict predictor for turning intruders: the paper's windowed
        linearization (default, faithful) or the exact one (an ablation).
    """

    horizon: float = math.inf
    method: Literal["paper", "exact"] = "paper"

    def __post_init__(self) -> None:
        h = self.horizon
        if not isinstance(h, int | float) or math.isnan(h) or h <= 0.0:
            raise InputError("must be a number > 0 (s)", field="horizon", value=h)
        if self.method not in _METHODS:
            raise InputError(f"must be one of {_METHODS}", field="method", value=self.method)


@dataclass(frozen=True, eq=False)
class PaperDecision:
    """Everything the law decided at one step, for ``E`` encounters.

    Position arrays are NaN and times ``inf`` where there is no conflict (these
    are diagnostics; the command itself is always finite).

    Attributes
    ----------
    command : Command
        The turn-rate command (what :meth:`PaperLaw.command` returns).
    target : (E,) int
        Index of the intruder avoided, -1 for none.
    conflict_time, conflict_distance : (E,)
        Predicted conflict time (s from now) and distance (m) of that intruder.
    obstacle : (E, 2)
        ``A``: the static-equivalent obstacle, m.
    obstacle_left, obstacle_right : (E, 2)
        ``B`` and ``C``: the obstacle when flying the left / right tangent, m.
    time_left, time_right : (E,)
        Left and right maneuvering times (Eq. 34), s.
    heading_left, heading_right : (E,)
        Left and right tangent headings (Eq. 33), rad in ``(-pi, pi]``.
    heading_goal : (E,)
        Bearing to the goal, rad.
    """

    command: Command
    target: NDArray[np.intp]
    conflict_time: FloatArray
    conflict_distance: FloatArray
    obstacle: FloatArray
    obstacle_left: FloatArray
    obstacle_right: FloatArray
    time_left: FloatArray
    time_right: FloatArray
    heading_left: FloatArray
    heading_right: FloatArray
    heading_goal: FloatArray


@dataclass(frozen=True, eq=False)
class _Clean:
    """The observation with inactive encounters and padding intruders zeroed."""

    position: FloatArray
    heading: FloatArray
    speed: FloatArray
    limit: FloatArray
    velocity: FloatArray
    goal: FloatArray
    radius: FloatArray
    intruder_position: FloatArray
    intruder_velocity: FloatArray
    intruder_acceleration: FloatArray
    mask: NDArray[np.bool_]
    active: NDArray[np.bool_]


def _clean(obs: Observation) -> _Clean:
    """Validate what matters and zero what must not (inactive encounters, padding)."""
    dt = obs.dt
    if not (isinstance(dt, int | float | np.floating) and math.isfinite(dt) and dt > 0.0):
        raise InputError("the guidance step must be finite and > 0 (s)", field="dt", value=dt)
    active = np.asarray(obs.active, dtype=bool)
    mask = np.asarray(obs.intruder_mask, dtype=bool) & active[:, None]
    all_active = bool(active.all())

    def keep_of(arr: FloatArray, keep: NDArray[np.bool_]) -> NDArray[np.bool_]:
        return keep.reshape(keep.shape + (1,) * (arr.ndim - keep.ndim))

    def check(name: str, value: Any, keep: NDArray[np.bool_], minimum: bool = False) -> FloatArray:
        arr = np.asarray(value, dtype=float)
        fin = np.isfinite(arr)
        if not fin.all():
            bad = ~fin & keep_of(arr, keep)
            if bad.any():
                raise InputError("must be finite", field=name, value=float(arr[bad][0]))
        if minimum:
            low = (arr < 0.0) & keep_of(arr, keep)
            if low.any():
                raise InputError("must be >= 0", field=name, value=float(arr[low][0]))
        return arr

    def zero(arr: FloatArray, keep: NDArray[np.bool_], everywhere: bool) -> FloatArray:
        if everywhere:
            return arr
        out: FloatArray = np.where(keep_of(arr, keep), arr, 0.0)
        return out

    own = {
        name: zero(
            check(name, getattr(obs, name), active, name in _NON_NEGATIVE), active, all_active
        )
        for name in (
            "position",
            "heading",
            "speed",
            "max_turn_rate",
            "goal",
            "safety_radius",
        )
    }
    all_real = bool(mask.all())
    other = {
        name: zero(check(name, getattr(obs, name), mask), mask, all_real)
        for name in ("intruder_position", "intruder_velocity", "intruder_acceleration")
    }
    heading, speed = own["heading"], own["speed"]
    return _Clean(
        position=own["position"],
        heading=heading,
        speed=speed,
        limit=own["max_turn_rate"],
        velocity=speed[:, None] * np.stack([np.cos(heading), np.sin(heading)], axis=-1),
        goal=own["goal"],
        radius=own["safety_radius"],
        intruder_position=other["intruder_position"],
        intruder_velocity=other["intruder_velocity"],
        intruder_acceleration=other["intruder_acceleration"],
        mask=mask,
        active=active,
    )


@register_law("paper")
class PaperLaw:
    """The paper's law: Table 1 with the maneuvering times of Eqs. 28-35.

    Steers to the goal while no intruder's predicted conflict distance is
    within ``Rp``; otherwise flies the left or right tangent of the
    static-equivalent obstacle, whichever maneuver to the goal is faster. With
    several intruders in conflict it avoids the one with the earliest expected
    conflict time. See the module docstring and ``docs/paper-law.md`` for the
    choices made where the paper is silent.

    Parameters
    ----------
    params : PaperParams, optional
        The parameter set; or give its fields as keywords.
    **overrides
        Fields of :class:`PaperParams` (``horizon``, ``method``).

    Raises
    ------
    InputError
        For an unknown or bad parameter.

    Examples
    --------
    One encounter heading north to a goal 10 km ahead, a static obstacle 100 m
    right of the path halfway: the paper's rule turns left (u > 0), at the limit.

    >>> from uavoid.guidance.base import Observation
    >>> obs = Observation(
    ...     t=0.0, dt=1.0, position=np.zeros((1, 2)), heading=np.array([np.pi / 2]),
    ...     speed=np.array([100.0]), max_turn_rate=np.array([0.05]),
    ...     goal=np.array([[0.0, 10_000.0]]), safety_radius=np.array([1000.0]),
    ...     intruder_position=np.array([[[100.0, 5000.0]]]),
    ...     intruder_velocity=np.zeros((1, 1, 2)), intruder_acceleration=np.zeros((1, 1)),
    ...     intruder_mask=np.ones((1, 1), bool), active=np.ones(1, bool))
    >>> cmd = PaperLaw().command(obs)
    >>> cmd.turn_rate.tolist(), cmd.conflict.tolist(), cmd.side.tolist()
    ([0.05], [True], [1])
    """

    name: ClassVar[str]
    params: PaperParams

    def __init__(self, params: PaperParams | None = None, **overrides: Any) -> None:
        self.params = law_params(PaperParams, params, overrides)

    def __repr__(self) -> str:
        return f"PaperLaw({self.params!r})"

    def reset(self, n_encounters: int) -> None:
        """Nothing to forget: the law is stateless."""
        if n_encounters < 0:
            raise InputError("must be >= 0", field="n_encounters", value=n_encounters)

    def command(self, obs: Observation) -> Command:
        """The turn-rate command for every encounter at ``obs.t``."""
        return self.decide(obs).command

    def _predict(
        self,
        position: FloatArray,
        velocity: FloatArray,
        intruder_position: FloatArray,
        intruder_velocity: FloatArray,
        intruder_acceleration: FloatArray,
        radius: FloatArray,
        mask: NDArray[np.bool_],
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(time, distance, obstacle) from the paper's predictor; time inf where none."""
        p = predict_conflicts(
            position,
            velocity,
            intruder_position,
            intruder_velocity,
            intruder_acceleration,
            radius,
            mask=mask,
            method=self.params.method,
            horizon=self.params.horizon,
        )
        time = np.where(mask, np.asarray(p.time, dtype=float), np.inf)
        return time, np.asarray(p.distance, dtype=float), np.asarray(p.obstacle, dtype=float)

    def decide(self, obs: Observation) -> PaperDecision:
        """The command and the whole decision behind it (see :class:`PaperDecision`)."""
        c = _clean(obs)
        n_enc, n_int = c.intruder_position.shape[:2]
        psi, speed, limit = c.heading, c.speed, c.limit
        dt = float(obs.dt)

        # Table 1, step 1: expected conflict time and distance against every intruder
        if n_int:
            time, dist, obst = self._predict(
                c.position,
                c.velocity,
                c.intruder_position,
                c.intruder_velocity,
                c.intruder_acceleration,
                c.radius,
                c.mask,
            )
        else:
            time = np.full((n_enc, 0), np.inf)
            dist = np.full((n_enc, 0), np.inf)
            obst = np.zeros((n_enc, 0, 2))
        # Table 1: a conflict unless the conflict distance is greater than Rp
        in_conflict = (
            c.mask & np.isfinite(time) & (time <= self.params.horizon) & (dist <= c.radius[:, None])
        )

        # several obstacles: the earliest conflict time, then the smaller distance
        key = np.where(in_conflict, time, np.inf)
        first = key.min(axis=1, initial=np.inf)
        tied = in_conflict & (key == first[:, None])
        target = np.argmin(np.where(tied, dist, np.inf), axis=1) if n_int else np.zeros(n_enc, int)
        conflict = in_conflict.any(axis=1)
        target = np.where(conflict, target, -1)

        # step 2: steer to the goal
        to_goal = c.goal - c.position
        heading_goal = np.arctan2(to_goal[:, 1], to_goal[:, 0])
        u = wrap_pi(heading_goal - psi) / dt
        side = np.full(n_enc, SIDE_NONE, dtype=np.int8)

        nan2 = np.full((n_enc, 2), np.nan)
        obstacle, obstacle_left, obstacle_right = nan2, nan2.copy(), nan2.copy()
        time_left = np.full(n_enc, np.inf)
        time_right = np.full(n_enc, np.inf)
        heading_left = np.full(n_enc, np.nan)
        heading_right = np.full(n_enc, np.nan)
        conflict_time = np.full(n_enc, np.inf)
        conflict_distance = np.full(n_enc, np.inf)

        idx = np.flatnonzero(conflict)
        if idx.size:
            k = target[idx]
            x = c.position[idx]
            goal = c.goal[idx]
            rp = c.radius[idx]
            a = obst[idx, k]
            conflict_time[idx] = time[idx, k]
            conflict_distance[idx] = dist[idx, k]
            obstacle = nan2.copy()
            obstacle[idx] = a

            # step 3, Eqs. 33-35: re-predict along both tangents of A, as a (2, n) batch
            cone = tangent_cone(x, a, rp)
            headings = np.stack([cone.left_heading, cone.right_heading])  # (2, n)
            v = speed[idx]
            own_vel = v[:, None] * np.stack([np.cos(headings), np.sin(headings)], axis=-1)
            t2, _, o2 = self._predict(
                np.broadcast_to(x, own_vel.shape),
                own_vel,
                c.intruder_position[idx, k][:, None],
                c.intruder_velocity[idx, k][:, None],
                c.intruder_acceleration[idx, k][:, None],
                np.broadcast_to(rp, headings.shape),
                np.ones((idx.size, 1), dtype=bool),
            )
            # B (left) and C (right); A where the re-prediction has no conflict time
            centres = np.where(np.isfinite(t2[..., 0])[..., None], o2[..., 0, :], a)
            b, cc = centres[0], centres[1]

            # left maneuver round B, right maneuver round C (Eq. 34)
            paths = maneuver_paths(x, goal, centres, rp)
            t_left, t_right = paths.times(v)
            tl, tr = t_left[0], t_right[1]
            hl, hr = paths.left_heading[0], paths.right_heading[1]
            go_left = tr > tl  # Table 1: right time greater than left -> left
            target_heading = np.where(go_left, hl, hr)
            u[idx] = wrap_pi(target_heading - psi[idx]) / dt
            side[idx] = np.where(go_left, SIDE_LEFT, SIDE_RIGHT)

            obstacle_left[idx] = b
            obstacle_right[idx] = cc
            time_left[idx] = tl
            time_right[idx] = tr
            heading_left[idx] = wrap_pi(hl)
            heading_right[idx] = wrap_pi(hr)

        active = c.active
        turn_rate = np.where(active, saturate(u, limit), 0.0)
        cmd = Command(
            turn_rate=turn_rate,
            conflict=conflict & active,
            side=np.where(active, side, SIDE_NONE).astype(np.int8),
        )
        return PaperDecision(
            command=cmd,
            target=target,
            conflict_time=conflict_time,
            conflict_distance=conflict_distance,
            obstacle=obstacle,
            obstacle_left=obstacle_left,
            obstacle_right=obstacle_right,
            time_left=time_left,
            time_right=time_right,
            heading_left=heading_left,
            heading_right=heading_right,
            heading_goal=heading_goal,
        )
