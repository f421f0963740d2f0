"""The ``near-optimal`` guidance law: the paper's idea, with hysteresis against its chattering.

The paper's idea is kept: fly straight to the goal while that is clear;
otherwise compare the time of going round on the left and on the right and take
the faster tangent. What changes (see ``docs/near-optimal.md``):

* Candidate headings are the goal bearing and the edges of every intruder's
  collision cone at the ownship's constant speed (:func:`~uavoid.guidance.cone.cone_edges`;
  exact for static and straight intruders, refined against the constant-turn
  prediction for turning ones, or the weave fitted to a weaving one's sensed
  accelerations, :mod:`uavoid.guidance.weave`). A candidate is feasible when its
  straight continuation keeps every intruder at least the riding radius away up
  to the candidate's horizon.
* Each candidate's time to goal is estimated with the turn-rate limit (the turn
  onto the heading counts): tangent + arc + tangent round a static obstacle,
  fly-the-edge-then-direct round a moving one.
* Hysteresis: a side (left or right of the goal bearing) once taken is kept
  until the goal is clear, unless the other side becomes clearly faster
  (``switch_ratio``, ``switch_s``) or the committed side has no feasible heading;
  the same margin holds between the edges of the committed edge's own intruder.
  The committed edge stays feasible down to ``commit_ratio`` Rp, and the last
  target is a candidate that stands in for it while it is lost for a step.
  Each reversal (a change of plan that turns the other way) makes the margin for
  the next switch ``reversal_growth`` times larger, forgotten over
  ``reversal_decay_s``. A reversal on time alone is first flown forward both
  ways (the law itself, against its own predictions: a rollout) and refused
  where keeping the side arrives ``rollout_margin_s`` sooner.
* Heading tracking is dead-beat with feed-forward of the target's rate of turn,
  ``u = wrap(c - psi) / dt + dc/dt``, saturated at ``C``: it reaches a tangent
  without overshoot and then rides it (a static circle at ``V / R``); a command
  against the last turn and below ``reverse_deadband C`` is sent as 0.
* Recovery: inside a protected circle, fly straight away from the nearest
  intruder (the heading that makes the range grow fastest); with no feasible
  heading outside, the heading that keeps the largest least distance.
* Back to the goal: a goal inside the circle of the turn toward it (which that
  turn would circle for ever) is first put on that circle by flying straight on.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import Any, ClassVar, NamedTuple

import numpy as np
from numpy.typing import NDArray

from uavoid.conflict.turn_distance import least_distance_turn
from uavoid.conflict.turning import turn_circle
from uavoid.errors import InputError
from uavoid.guidance import _near_optimal_kernel as _kernel
from uavoid.guidance import _predict_kernel, _weave_kernel
from uavoid.guidance.base import (
    ZERO_RATE,
    Command,
    Observation,
    register_law,
    saturate,
    sign_change_step,
)
from uavoid.guidance.cone import cone_edges, hmd_straight
from uavoid.guidance.tangents import maneuver_paths
from uavoid.guidance.weave import (
    fit_weave,
    held_turn,
    least_distance_weave,
    parabola_vertex,
    weave_state,
)
from uavoid.motion.base import Turn

__all__ = ["NearOptimal", "NearOptimalParams"]

FloatArray = NDArray[np.float64]

_TWO_PI = 2.0 * np.pi
_FAN = 24  # headings tried by the recovery
_MIN_SPEED = _kernel.MIN_SPEED  # m/s: slower intruders are taken as static
_ARC_SAMPLES = 12  # intervals of a turn checked against the intruders
_EDGE_TOL_M = 0.05  # a turning intruder's refined edge clears the riding radius by at most this
_BIG_TURN_PASSES = 4  # passes of the fixed point onto an edge more than 90 degrees away
_JUMP = math.radians(45.0)  # a committed edge's target moving more in a step has jumped
# s after a moving intruder's closest approach at which leaving its edge for the goal is tried
_LEAVE_GRID = np.array([0.0, 1, 2, 4, 7, 10, 15, 20, 30, 45, 60, 90, 120, 180, 240, 360])


class _Wave(NamedTuple):
    """Fitted weaves ``a(tau) = amp cos(omega tau + phase)`` from now, (E', M) each.

    ``omega`` is 0 where there is none (the intruder's acceleration is taken as
    constant).
    """

    omega: FloatArray
    amp: FloatArray
    phase: FloatArray

    def take(self, rows: NDArray[np.int64]) -> _Wave:
        return _Wave(self.omega[rows], self.amp[rows], self.phase[rows])


class _Scratch(NamedTuple):
    """Work arrays of the compiled step, (E,) each but ``floor`` (M,)."""

    u: FloatArray
    tracked: NDArray[np.bool_]
    side: NDArray[np.int8]
    target: FloatArray
    floor: FloatArray


def _no_wave(shape: tuple[int, ...]) -> _Wave:
    return _Wave(np.zeros(shape), np.zeros(shape), np.zeros(shape))


def _owned(a: NDArray[Any]) -> NDArray[Any]:
    """``a``, or a C-contiguous writeable copy of it: the one array type the kernels take.

    (numba compiles once per array type; a read-only or strided view would be
    another, compiled in the first step that passes one.)
    """
    if a.flags.c_contiguous and a.flags.writeable:
        return a
    return np.array(a, order="C")


def _wrap(a: FloatArray) -> FloatArray:
    return np.pi - np.mod(np.pi - a, _TWO_PI)


def _floor(keep: FloatArray, dist: FloatArray) -> FloatArray:
    """Least distance a heading must keep: ``keep``, or the distance now if already
    closer (so leaving, or riding, a circle stays feasible), less a rounding hair."""
    out: FloatArray = np.minimum(keep, dist) * (1.0 - 1e-9) - 1e-6
    return out


def _turn_onto(
    p: FloatArray,
    psi: FloatArray,
    speed: FloatArray,
    cmax: FloatArray,
    heading: FloatArray,
    limit: FloatArray | None = None,
    direction: int = 0,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Turn at the rate limit from ``(p, psi)`` onto each ``heading`` (E, K).

    Returns the turn's duration (E, K), where it ends (E, K, 2) and the velocity
    on the new heading (E, K, 2). With ``limit`` (E, K), the position after
    ``limit`` seconds of the turn instead. The turn is the shorter way round, or
    with ``direction`` +1 (-1) always to the left (right).
    """
    delta = _wrap(heading - psi[:, None])
    if direction:
        delta = np.mod(direction * (heading - psi[:, None]), _TWO_PI) * direction
    t_turn = np.abs(delta) / cmax[:, None]
    tau = t_turn if limit is None else np.minimum(limit, t_turn)
    half = 0.5 * np.sign(delta) * cmax[:, None] * tau
    chord = speed[:, None] * tau * np.sinc(half / np.pi)
    mid = psi[:, None] + half
    end = p[:, None, :] + np.stack([chord * np.cos(mid), chord * np.sin(mid)], axis=-1)
    vel = speed[:, None, None] * np.stack([np.cos(heading), np.sin(heading)], axis=-1)
    return t_turn, end, vel


def _least_turn_then_straight(
    r: FloatArray,
    v: FloatArray,
    acc: FloatArray,
    vel: FloatArray,
    horizon: FloatArray,
    trust: FloatArray,
    straight: NDArray[np.bool_],
    compiled: bool | None,
) -> tuple[FloatArray, FloatArray]:
    """Least distance and its time over ``[0, horizon]`` to a turn-then-straight intruder.

    ``r``, ``v``, ``vel`` (N, 2): intruder relative position and velocity, ownship
    velocity (flown straight); ``acc``, ``horizon``, ``trust`` (N,). The intruder
    keeps its constant turn for ``trust`` s; after that, where ``straight``, it
    flies straight on (elsewhere the search stops at ``trust``). ``compiled`` is
    passed to :func:`~uavoid.conflict.turn_distance.least_distance_turn`.
    """
    d, t = least_distance_turn(r, v, acc, vel, np.minimum(horizon, trust), compiled=compiled)
    d, t = np.array(d, dtype=float), np.array(t, dtype=float)
    more = straight & (horizon > trust)
    if more.any():
        model = Turn.from_state(r[more], v[more], acc[more])
        tt = trust[more]
        r_t = model.position(tt) - vel[more] * tt[:, None]
        d2, t2 = hmd_straight(r_t, model.velocity(tt) - vel[more], horizon[more] - tt)
        closer = d2 < d[more]
        d[more] = np.where(closer, d2, d[more])
        t[more] = np.where(closer, tt + t2, t[more])
    return d, t


def _least_weave_then_straight(
    r: FloatArray,
    v: FloatArray,
    wave: _Wave,
    vel: FloatArray,
    horizon: FloatArray,
    trust: float,
    compiled: bool | None,
) -> tuple[FloatArray, FloatArray]:
    """Least distance and its time over ``[0, horizon]`` to a weave-then-straight intruder.

    ``r``, ``v``, ``vel`` (N, 2) as for :func:`_least_turn_then_straight`; ``wave``
    (N,) each, from the time ``r`` holds. The intruder weaves for ``trust`` s and
    then flies straight on. ``compiled`` is passed to the weave functions.
    """
    d, t = least_distance_weave(
        r, v, wave.amp, wave.omega, wave.phase, vel, np.minimum(horizon, trust),
        compiled=compiled,
    )  # fmt: skip
    more = horizon > trust
    if more.any():
        tt = np.full(int(more.sum()), trust)
        q, vq = weave_state(
            r[more], v[more], wave.amp[more], wave.omega[more], wave.phase[more], tt,
            compiled=compiled,
        )  # fmt: skip
        d2, t2 = hmd_straight(q - vel[more] * tt[:, None], vq - vel[more], horizon[more] - tt)
        closer = d2 < d[more]
        d[more] = np.where(closer, d2, d[more])
        t[more] = np.where(closer, tt + t2, t[more])
    return d, t


@dataclass(frozen=True)
class NearOptimalParams:
    """Named margins and hysteresis of the ``near-optimal`` law (all SI).

    Attributes
    ----------
    buffer_ratio, buffer_m : float
        The law rides the circle of radius ``Rp * (1 + buffer_ratio) + buffer_m``
        (defaults 0.05 % and 1 m: about 1.9 m for Rp = 6000 ft), which absorbs
        the discretisation of the step so the true separation stays >= Rp.
    step_buffer_ratio : float
        ``buffer_m`` is raised to ``step_buffer_ratio (V dt)^2 / Rp`` where that is
        larger (2; 0 turns it off): at a coarse step the turn onto an arc comes a
        step late and cuts inside (at dt = 1 s, 8 m without it). Below ``buffer_m``
        at the paper's step (0.12 m at 0.1 s), so that step flies as before. The
        value is measured (``benchmarks/step_size.py``), not derived.
    switch_ratio, switch_s : float
        The other side must be faster by ``switch_ratio`` of the time to goal
        plus ``switch_s`` seconds before the law switches sides (1 %, 2 s).
    horizon_s : float
        Longest look-ahead of any candidate, s (600).
    manoeuvre_buffer_ratio : float
        An intruder whose sensed lateral acceleration has changed (by more than
        ``manoeuvre_tol``: one that manoeuvres, like a cosine-turn intruder) is ridden
        this fraction of Rp further out (1 %, 18 m for Rp = 6000 ft), because its
        constant-turn prediction drifts from what it will do.
    manoeuvre_tol : float
        An intruder is manoeuvring once its sensed lateral acceleration differs from
        a reference, the one first sensed, by more than this, m/s^2 (2e-5), and until
        its last ``3 weave_lag_s`` of accelerations are constant to within
        ``weave_tol`` of the largest (plus 1e-6 m/s^2): it then holds its turn, and
        that acceleration is the new reference. Below it a change is
        taken as the ripple of an estimate, not a manoeuvre: held over
        ``turn_horizon_s`` (120 s) it moves the intruder 0.14 m, a tenth of the riding
        buffer. A gentle steady turn replayed from a recorded track
        (:class:`~uavoid.motion.Track`, a cubic spline through samples 2 s apart)
        ripples by a few 1e-6 to 1e-5 m/s^2; with the exact test each such intruder
        was manoeuvring. The default recognises every weaving intruder of the random
        suites at the step it did before (a larger value recognises some later, near
        the top of their weave, and changed their flights); a tighter or faster turn
        replayed the same way ripples more and is still taken as manoeuvring.
    min_horizon_s : float
        Shortest span over which a candidate's straight continuation must stay clear,
        s (30; or up to the goal if that is nearer): an edge whose own intruder is
        already passed is still judged against the others over this span.
    turn_horizon_s : float
        How far ahead a turning intruder is trusted to keep its sensed lateral
        acceleration, s (120): its constant-turn prediction is searched over at
        most this span, so a manoeuvring intruder does not sweep out a whole
        circle of blocked headings. A conflict further ahead is seen as it
        comes within the span.
    manoeuvre_turn_s : float
        How far ahead a fast manoeuvring intruder (see ``manoeuvre_buffer_ratio`` and
        ``manoeuvre_fast_ratio``) is trusted to keep its sensed lateral acceleration,
        s (5); beyond that it is predicted to fly straight on along its velocity at
        that time, up to the candidate's horizon, so a weaving intruder neither
        blocks a long arc of headings with a turn it will not keep nor drops out of
        the check after ``turn_horizon_s``.
    manoeuvre_fast_ratio : float
        Only a manoeuvring intruder faster than this multiple of the ownship's speed
        gets the short trust of ``manoeuvre_turn_s`` (1.02): one alongside that the
        ownship cannot outrun would otherwise keep it from crossing behind for as
        long as the constant-turn guess blocks that side; a slower one (or one of
        equal speed, like the paper's cosine intruder) keeps the constant-turn
        prediction over ``turn_horizon_s``.
    recovery_horizon_s : float
        Span over which a recovery heading's least distance is judged, s (60).
    recovery_ratio : float
        With no feasible heading, the edge keeping the largest least distance is
        still flown while that distance is at least this fraction of Rp (1: a
        predicted loss of separation is never flown on purpose); below it, or
        inside Rp, the fan recovery takes over, and once in recovery only a
        feasible candidate ends it (an edge that grazes Rp does not, so the two
        are not taken in turn). It was 0.98 until 2026-12-18: the law then flew
        edges it predicted to come up to 2 % of Rp inside it, and so lost
        separation on held-out seeds (``docs/near-optimal.md``, "The recovery
        threshold").
    recovery_hold : float
        The recovery keeps the heading it (or the plan) last aimed at while that
        heading's least distance is within this fraction of Rp of the best one's, or at
        least ``recovery_ratio`` Rp (0.02): two headings that keep nearly the same
        distance, one each way round, are otherwise taken on alternate steps, and the
        turn between them goes nowhere.
    leg_ratio : float
        The leg to the goal from where a candidate is left is clear when it keeps at
        least this fraction of Rp from every intruder (0.9); a leg that comes closer
        adds to the candidate's time estimate in proportion to the depth, up to the
        estimate again for a leg through an intruder's centre. It is a look-ahead, not
        the safety check (each step re-checks the heading flown).
    replan_s : float
        A full plan (every candidate, both sides) at least this often, s (1); in
        between, the committed edge of a straight, static or steadily turning
        intruder is only re-derived (a turning one's refined from where it was last
        found) and checked, and a full plan is made at once if it is no longer
        clear. 0 plans fully every step.
    deadband : float
        Commands smaller than this fraction of ``C`` are sent as 0, so numerical
        noise on a straight tangent is not a turn (1e-4). (Here and for
        ``reverse_deadband``, ``C`` is at most ``pi / dt``, half a circle per step: a
        larger limit turns no further in a step.)
    turning_iterations : int
        Regula-falsi iterations refining a turning intruder's cone edges (8).
    commit_ratio : float
        The committed edge, the last target held in its place, and the goal bearing
        being flown stay feasible while they keep this fraction of Rp from every
        intruder (1.0; the other candidates need halfway to the riding radius), so a
        plan being flown is not dropped for a graze of a prediction that changes from
        step to step.
    formation_ratio : float
        Within this fraction of Rp of a turning intruder whose edge is committed (riding
        it), the last target stands in for the edge while it keeps the other candidates'
        margin and is no slower (1.01): that edge turns with its intruder, so taking it
        afresh every step keeps formation with the intruder (past the goal, never
        breaking away) instead of flying the straight plan its estimate is for.
    weave_lag_s : float
        A manoeuvring intruder whose last ``3 weave_lag_s`` seconds of sensed
        accelerations fit a cosine weave (:func:`~uavoid.guidance.weave.fit_weave`,
        which recognises it from the recurrence over this lag, 1.5 s) is predicted on
        that weave, over ``turn_horizon_s`` and straight on after it, instead of on a
        constant turn (and without the short trust of ``manoeuvre_turn_s``). 0 turns
        the fit off.
    weave_tol : float
        The weave is accepted when every sample fits within this fraction of the
        largest acceleration sensed (1e-3), and the samples are not constant to
        within that (their spread exceeds it): a noisy or non-sinusoidal manoeuvre,
        or one that holds its turn, keeps the constant-turn prediction.
    half_turn_hold_deg : float
        A committed edge whose target jumps in one step (by more than 45 degrees) to
        a heading more than this many degrees away and the other way round from the
        turn being made is lost for that step, where the last target is clear of
        every intruder: the last target (the held heading) then stands in for it
        among the candidates, as for any lost edge (150). Such a jump is the fixed
        point heading -> turn -> edge of a turn of about half a circle changing way
        round as the heading moves, and followed, it turned u at +-C on alternate
        steps (random-s5-0120: 130 sign changes from 89 s). 180 turns it off.
    deep_margin : float
        A candidate whose leg to the goal cuts deeper than half of ``leg_ratio`` Rp into
        another intruder is dropped while some feasible one's does not; the committed
        plan (and its held heading) only when it cuts this much deeper still (0.02, as a
        fraction of ``leg_ratio`` Rp), so a depth that moves with the heading flown does
        not drop and re-take the plan on alternate steps.
    reversal_growth : float
        Each reversal (a change of plan that turns the other way from the last turn
        of at least a tenth of ``C``) multiplies both switching margins
        (``switch_ratio``, ``switch_s``) by this factor for the next switch made on
        time alone (3), as TCAS II limits its sense reversals: two plans whose
        estimates cross back and forth as the geometry moves (random-s1-0195: u at
        +-C, reversed 15 times in 30 s) are not taken in turn. A committed plan that
        stops being feasible is still dropped at once. 1 turns it off.
    reversal_decay_s : float
        Time constant with which the count of reversals is forgotten, s (60): the
        margins are back to within 10 % of their base about 3 minutes after the last
        reversal, so a later conflict starts afresh. 0 forgets at once.
    reverse_deadband : float
        A command opposite in sign to the last non-zero one and smaller than this
        fraction of ``C`` is sent as 0 (0.01): the rounding of a tracked edge or of the
        goal bearing is not a reversal of the turn. A larger correction that way still
        goes out at once, so the heading lags by at most this fraction of ``C dt``.
    slow_pass_ratio : float
        An edge of a straight intruder (or of a steadily turning one, neither
        manoeuvring nor weaving, or of one weaving within ``slow_weave_deg``) along
        which the relative speed is below this fraction of V (0.25) is passed only
        slowly: an intruder flying about the ownship's way at about its speed,
        followed nearly in formation for minutes (random-s2-0097, overtaken at
        0.08 V, rode such an edge until the run ended; random-s3-0179 rode a turning
        one's round its turn, random-s6-0035 a weaving one's away from the goal).
        Where the best candidate is such an edge (or a heading beyond one is being
        flown) the plan is made again with two more candidates per slow edge, the
        headings ``overturn_deg`` either side of it that are within 90 degrees of the
        goal bearing; the one that leaves the collision cone lets the intruder pass
        sooner, and the leg from there goes behind it. They are judged and estimated
        like every candidate, and planned afresh every step (never only tracked).
        0 turns this off.
    overturn_deg : float
        How far beyond a slowly passed edge those headings are, degrees, in [0, 90)
        (40). 0 turns them off.
    slow_weave_deg : float
        A weaving intruder whose weave is known counts, for ``slow_pass_ratio``, as
        flying straight where its heading swings at most this far either side of
        its mean (``amp / (v omega)``), degrees (5). A larger weave is left out: an
        edge slow at one point of the weave is not followed for minutes. 0 leaves
        every weaving intruder out.
    goal_turn_wait_s : float
        A clear turn onto the goal bearing whose next check fails by a hair (the
        turn's end grazing an intruder's circle) was answered by the plan with a
        step of the other way round, after which the turn was clear again: u at
        +-C every few steps, riding the circle by chattering (random-s4-0070: 30
        sign changes in 10 s). Where the last step flew a clear goal bearing, the
        goal bearing is still more than a step's turn away the way the last turn
        went, the plan's command turns the other way, and the heading flown
        straight on is clear of every intruder for ``min_horizon_s`` (against the
        halfway floor), the law goes on flying the goal bearing at
        ``goal_turn_wait_ratio`` C that step instead. At most this many seconds of
        such steps in a run (each within ``replan_s`` of the last; 10 s), after
        which the plan's turn is flown. 0 turns it off.
    goal_turn_wait_ratio : float
        The turn rate of those steps, as a fraction of ``C`` in [0, 1) (0: straight
        on, which waits for the turn onto the goal to clear).
    rollout_dt_s : float
        A full plan that would reverse the side committed for the conflict on time
        alone (the committed side still has a feasible candidate) first flies both
        choices forward: the law itself, from where the ownship is, with the other
        side banned for the current conflict, against its own predictions of every
        intruder (its turn or weave kept for the whole rollout, a fast manoeuvring
        one's short trust), in steps of this many seconds or of the guidance step,
        whichever is longer (0.1 s: at the guidance step, a rollout against steady
        intruders is the flight itself). The reversal is refused where keeping the
        side arrives at least ``rollout_margin_s`` sooner. 0 turns this off.
    rollout_margin_s : float
        How much sooner (s) the rollout keeping the committed side must arrive for
        the reversal to be refused (1 s). Within that of each other (both
        arriving), the one that makes fewer sign changes of u is flown, and the
        plan's own choice where they make as many.
    rollout_hold_s : float
        A refused reversal stays refused, without new rollouts, this long (20 s),
        unless the committed side loses its last feasible candidate.
    rollout_horizon_s : float
        Longest rollout, s (600): each is flown to the goal or to three times the
        straight-line time to it plus 60 s, whichever is shorter. One that does not
        arrive, or that comes within 0.999 Rp of a predicted intruder (at its steps'
        ends), counts as never arriving.
    compiled : bool
        Take the steps on which every encounter's goal bearing is clear, or its
        committed edge is only tracked, in compiled code, where numba is installed
        (the ``fast`` extra; True), and the weave fit and the predictions of the
        other steps (least distances, intruder states, the refinement of a turning
        intruder's edges) too. The
        commands are those of the numpy code; False keeps the numpy code for every
        step.
    """

    buffer_ratio: float = 5e-4
    buffer_m: float = 1.0
    switch_ratio: float = 0.01
    switch_s: float = 2.0
    horizon_s: float = 600.0
    manoeuvre_buffer_ratio: float = 0.01
    manoeuvre_tol: float = 2e-5
    min_horizon_s: float = 30.0
    turn_horizon_s: float = 120.0
    manoeuvre_turn_s: float = 5.0
    manoeuvre_fast_ratio: float = 1.02
    recovery_horizon_s: float = 60.0
    recovery_ratio: float = 1.0
    recovery_hold: float = 0.02
    leg_ratio: float = 0.9
    replan_s: float = 1.0
    deadband: float = 1e-4
    turning_iterations: int = 8
    commit_ratio: float = 1.0
    formation_ratio: float = 1.01
    deep_margin: float = 0.02
    half_turn_hold_deg: float = 150.0
    weave_lag_s: float = 1.5
    weave_tol: float = 1e-3
    compiled: bool = True
    reversal_growth: float = 3.0
    reversal_decay_s: float = 60.0
    reverse_deadband: float = 0.01
    slow_pass_ratio: float = 0.25
    overturn_deg: float = 40.0
    slow_weave_deg: float = 5.0
    step_buffer_ratio: float = 2.0
    goal_turn_wait_s: float = 10.0
    goal_turn_wait_ratio: float = 0.0
    rollout_dt_s: float = 0.1
    rollout_margin_s: float = 1.0
    rollout_hold_s: float = 20.0
    rollout_horizon_s: float = 600.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type in ("bool", bool):
                if not isinstance(value, bool | np.bool_):
                    raise InputError("must be True or False", field=f.name, value=value)
                continue
            if isinstance(value, bool) or not isinstance(value, int | float | np.number):
                raise InputError("must be a number", field=f.name, value=value)
            if not np.isfinite(value) or value < 0:
                raise InputError("must be finite and >= 0", field=f.name, value=value)
            if f.type in ("int", int) and value != int(value):
                raise InputError("must be a whole number", field=f.name, value=value)
        if self.horizon_s <= 0:
            raise InputError("must be positive", field="horizon_s", value=self.horizon_s)
        if self.reversal_growth < 1:
            raise InputError("must be >= 1", field="reversal_growth", value=self.reversal_growth)
        if not 90 <= self.half_turn_hold_deg <= 180:
            raise InputError(
                "must be in [90, 180] (deg)", field="half_turn_hold_deg",
                value=self.half_turn_hold_deg,
            )  # fmt: skip
        if self.overturn_deg >= 90:
            raise InputError("must be < 90 (deg)", field="overturn_deg", value=self.overturn_deg)
        if self.goal_turn_wait_ratio >= 1:
            raise InputError(
                "must be < 1", field="goal_turn_wait_ratio", value=self.goal_turn_wait_ratio
            )


@register_law("near-optimal")
class NearOptimal:
    """Separation-keeping law with hysteresis for several moving and turning intruders.

    Parameters
    ----------
    params : NearOptimalParams, optional
    **overrides
        Fields of :class:`NearOptimalParams` to change.

    Attributes
    ----------
    full_plans : int
        Encounter-steps since the last ``reset`` that needed a full plan (the
        candidates' costing and checks); the others were clear or only tracked.
    full_plan_time_s : float
        Wall time spent in those plans (included in the law's step times), the
        rollouts they flew included.
    rollouts : int
        Rollouts flown since the last ``reset`` (two for each reversal put to
        the test; see ``rollout_dt_s``).
    rollout_steps : int
        Steps of the law those rollouts flew, summed over their flights (a
        rollout's law-steps are what its cost is counted in).
    """

    name: ClassVar[str]

    def __init__(self, params: NearOptimalParams | None = None, **overrides: Any) -> None:
        base = params or NearOptimalParams()
        if overrides:
            known = {f.name for f in fields(base)}
            for key in overrides:
                if key not in known:
                    raise InputError("unknown parameter of near-optimal", field=key)
            base = NearOptimalParams(**{**base.__dict__, **overrides})
        self.params = base
        # (imports numba and loads the compiled step now, not inside a timed step)
        self._step = _kernel.compiled_clear_step() if base.compiled else None
        self._compiled = self._step is not None
        # the compiled least distances and weave (None: where numba is installed)
        self._fast: bool | None = None if self._compiled else False
        kernels = _predict_kernel.compiled() if self._compiled else None
        self._least: Callable[..., bool] | None = None
        self._ahead: Callable[..., None] | None = None
        self._refine: Callable[..., bool] | None = None
        self._track_k: Callable[..., bool] | None = None
        self._fit: Callable[..., bool] | None = None
        self._step_k: Callable[..., bool] | None = None
        if kernels is not None:
            self._least, self._ahead, self._refine, self._track_k, self._step_k = kernels
            weave_kernels = _weave_kernel.compiled()
            self._fit = None if weave_kernels is None else weave_kernels[2]
        self._in_rollout = False  # a law flown inside another's rollout rolls out nothing
        self.reset(0)

    def reset(self, n_encounters: int) -> None:
        """Forget the committed sides and the previous targets."""
        self._side = np.zeros(n_encounters, dtype=np.int8)
        self._edges: FloatArray | None = None  # last refined turning edges (E, M, 4)
        self._target = np.full(n_encounters, np.nan)  # last manoeuvre target
        self._acc = np.zeros((n_encounters, 0))  # this step's trusted accelerations
        self._acc_seen = np.zeros((n_encounters, 0))  # first sensed: changes are from it
        self._manoeuvring = np.zeros((n_encounters, 0), dtype=bool)  # acceleration changed
        self._man_fast = np.zeros((n_encounters, 0), dtype=bool)  # ... and fast: short trust
        self._plan_k = np.zeros(n_encounters, dtype=np.int64)  # candidate being flown
        self._plan_age = np.full(n_encounters, np.inf)  # s since the last full plan
        self._history = np.zeros((n_encounters, 0, 0))  # sensed accelerations, oldest first
        self._wave = _no_wave((n_encounters, 0))  # fitted weaves of manoeuvring intruders
        self._scratch: _Scratch | None = None  # the compiled step's work arrays
        self._last_sign = np.zeros(n_encounters, dtype=np.int8)  # of the last |u| >= C / 10
        self._reversals = np.zeros(n_encounters)  # reversals, forgotten over reversal_decay_s
        self._last_turn = np.zeros(n_encounters, dtype=np.int8)  # sign of the last u != 0
        self.full_plans = 0
        self.rollouts = 0
        self.rollout_steps = 0
        self._refused_until = np.full(n_encounters, -np.inf)  # a refused reversal holds
        self._wait_from = np.full(n_encounters, np.nan)  # a run of goal_turn_wait's steps
        self._wait_last = np.full(n_encounters, -np.inf)  # ... and its last step's time
        self._banned = np.zeros(n_encounters, dtype=np.int8)  # (a rollout's law) side barred
        self.full_plan_time_s = 0.0

    def command(self, obs: Observation) -> Command:
        """Turn-rate command for every encounter (see the module docstring)."""
        prm = self.params
        e = obs.n_encounters
        if self._side.shape[0] != e:
            self.reset(e)
        p = obs.position
        psi = obs.heading
        speed = obs.speed
        cmax = obs.max_turn_rate
        mask = obs.intruder_mask
        if self._compiled:
            done = self._clear_step(obs)
            if done is not None:  # every encounter clear or tracked: the compiled step did it
                return done
        else:
            self._update_state(obs)
        self._fit_weaves(obs.dt)
        r = obs.intruder_position - p[:, None, :]  # (E, M, 2)
        vt = obs.intruder_velocity
        # a fast one (see manoeuvre_fast_ratio) is trusted to keep its turn only briefly
        # (unless its weave is known)
        fast = vt[..., 0] ** 2 + vt[..., 1] ** 2 > (prm.manoeuvre_fast_ratio * speed[:, None]) ** 2
        self._man_fast = self._manoeuvring & fast & (self._wave.omega == 0.0)
        if self._step_k is not None:  # every encounter clear or tracked: compiled
            done = self._track_step(obs, r)
            if done is not None:
                return done
        # (the fixed buffer, or the lag of a step's turn onto an arc if larger: a coarse
        # step cut inside, 7.9 m at dt = 1 s, benchmarks/step_size.py)
        step_m = speed * obs.dt
        buffer = np.maximum(
            prm.buffer_m, prm.step_buffer_ratio * step_m * step_m / obs.safety_radius
        )
        ride = (obs.safety_radius * (1.0 + prm.buffer_ratio) + buffer)[:, None] + np.where(
            self._manoeuvring, prm.manoeuvre_buffer_ratio * obs.safety_radius[:, None], 0.0
        )  # (E, M)
        dist = np.sqrt(np.einsum("emi,emi->em", r, r))
        # a heading is clear when it keeps at least halfway between Rp and the riding
        # radius (edges are found at the riding radius, so an edge judged from a slightly
        # different point, or after a turn, is not lost to rounding), or than now if
        # already inside that (so riding the circle, or leaving it, stays feasible)
        hold = 0.5 * (obs.safety_radius[:, None] + ride)
        floor = _floor(hold, dist)
        to_goal = obs.goal - p
        dist_goal = np.sqrt(np.einsum("ei,ei->e", to_goal, to_goal))
        chi_g = np.arctan2(to_goal[:, 1], to_goal[:, 0])

        # the goal bearing first: where it is clear, fly it (the paper's first branch)
        # (this branch, _track for straight and static intruders, the tracker and the
        # bookkeeping below are mirrored in _near_optimal_kernel.clear_step: change both)
        vel_g = speed[:, None] * np.stack([np.cos(chi_g), np.sin(chi_g)], axis=-1)
        horizon_g = np.minimum(dist_goal / np.maximum(speed, 1e-9), prm.horizon_s)
        d_g, _ = self._least_distance(
            r,
            obs.intruder_velocity,
            self._acc,
            mask,
            vel_g[:, None, :],
            horizon_g[:, None],
            self._man_fast,
            self._wave,
        )
        # the goal bearing being flown stays clear down to commit_ratio Rp, as a committed
        # edge does (its turn, checked against the halfway floor, flickered at a graze)
        g_floor = np.where(
            (self._plan_k == 0)[:, None],
            _floor(prm.commit_ratio * obs.safety_radius[:, None], dist),
            floor,
        )
        clear = np.asarray(((d_g[:, 0, :] >= g_floor) | ~mask).all(axis=1), dtype=bool)
        # the turn onto the goal bearing counts: where that turn is more than a step's
        # worth, the turn and the leg to the goal from where it ends must be clear too
        # (else an overtaking or crossing intruder is met in the turn)
        big = clear & obs.active & (np.abs(_wrap(chi_g - psi)) > cmax * obs.dt)
        if big.any():
            rows = np.flatnonzero(big)
            clear[rows] = self._goal_turn_clear(obs, rows, r[rows], g_floor[rows], chi_g[rows])

        target = chi_g.copy()
        nxt_shift = np.zeros(e)
        best = np.zeros(e, dtype=np.int64)
        side = np.zeros(e, dtype=np.int8)
        todo = np.flatnonzero(~clear & obs.active)
        if self._edges is None or self._edges.shape[:2] != (e, obs.n_intruders):
            self._edges = np.full((e, obs.n_intruders, 4), np.nan)
        self._edges[clear] = np.nan
        # between full plans (every replan_s), a committed edge of a straight, static or
        # steadily turning intruder is only tracked, and re-planned at once if it stops
        # being clear
        if todo.size and prm.replan_s > 0.0:
            fresh = self._track(obs, todo, r[todo], floor[todo], ride[todo], chi_g[todo])
            ok_t, tgt_t, nxt_t = fresh
            kept = todo[ok_t]
            target[kept], nxt_shift[kept] = tgt_t[ok_t], nxt_t[ok_t]
            best[kept], side[kept] = self._plan_k[kept], self._side[kept]
            todo = todo[~ok_t]
        if todo.size:
            t_plan = time.perf_counter()
            sub = self._manoeuvre(
                obs, todo, r[todo], dist[todo], floor[todo], ride[todo], chi_g[todo]
            )
            target[todo], nxt_shift[todo], best[todo], side[todo], slow = sub
            # where the best is an edge passed only slowly (or a heading beyond one is being
            # flown), plan again with the headings beyond such edges among the candidates
            again = todo[slow | (self._plan_k[todo] > 4 * obs.n_intruders)]
            if again.size:
                sub = self._manoeuvre(
                    obs, again, r[again], dist[again], floor[again], ride[again], chi_g[again],
                    beyond=True,
                )  # fmt: skip
                target[again], nxt_shift[again], best[again], side[again], _ = sub
            self._plan_age[todo] = 0.0
            self.full_plans += int(todo.size)
            self.full_plan_time_s += time.perf_counter() - t_plan

        # dead-beat tracking with feed-forward: aim the heading at the end of the step at
        # the target seen from where the step ends, so a tangent is reached without
        # overshoot and a circle is ridden at V / R
        u0 = saturate(_wrap(target - psi) / obs.dt, cmax)
        half = 0.5 * u0 * obs.dt
        step = speed * obs.dt * np.sinc(half / np.pi)
        p2 = p + np.stack([step * np.cos(psi + half), step * np.sin(psi + half)], axis=-1)
        g2 = obs.goal - p2
        target2 = np.where(best == 0, np.arctan2(g2[:, 1], g2[:, 0]), target + nxt_shift)
        # the last few steps onto the goal point: the bearing swings as the point is
        # passed, so hold a heading that is already nearly on it
        final = (best == 0) & (dist_goal < 5.0 * speed * obs.dt)
        final &= np.abs(_wrap(chi_g - psi)) < 0.05
        target2 = np.where(final, psi, target2)
        # a goal inside the circle the ownship turns on toward it cannot be reached by
        # that turn, which would circle it for ever (random-s2-0120): fly straight on
        # (where that is clear) until the goal is on or outside that circle, then turn
        # (only a goal nearer than the turn circle's diameter can be inside it)
        near = (best == 0) & obs.active & (dist_goal <= 2.0 * speed / np.maximum(cmax, 1e-12))
        extend = near & self._goal_inside_turn(obs, chi_g) if near.any() else near
        if extend.any():
            rows = np.flatnonzero(extend)
            ok = self._straight_clear(obs, rows, r, floor)
            target2[rows[ok]] = psi[rows[ok]]
        u = _wrap(target2 - psi) / obs.dt
        # the turn goes the way round the plan judged it: about half a circle away, the
        # target's change over the step (fed forward) can carry it past the half circle,
        # and the tracker then turned the other way, the way the plan had found blocked
        # (random-s1-0168 at 59.7 s, toward a static obstacle's far edge 180.3 degrees
        # round: judged clear turning left, flown turning right, into the obstacle's path)
        ahead = _wrap(target - psi)
        flip = (best != 0) & (np.abs(ahead) > 0.5 * np.pi) & (u * ahead < 0.0)
        u = np.where(flip, (ahead + nxt_shift) / obs.dt, u)
        # (the bands are fractions of C, but of no more than half a circle per step: a
        # larger C turns no further in a step, and a band of a fraction of it zeroed every
        # command, so that at C = 1e4 rad/s the ownship never turned back to its goal)
        c_band = np.minimum(cmax, np.pi / obs.dt)
        u = np.where(np.abs(u) < prm.deadband * c_band, 0.0, u)
        u = saturate(u, cmax)
        if prm.goal_turn_wait_s > 0.0:
            u, waits = self._wait(obs, u, best, chi_g, r, floor, c_band)
            best[waits], side[waits], target[waits] = 0, 0, chi_g[waits]
        u = self._hold_sign(u, c_band, obs.active)

        keep = obs.active
        switched = (best != self._plan_k) & (best != 0) & (self._plan_k != 0)
        self._plan_k = np.where(keep, best, self._plan_k)
        self._plan_age = np.where(keep, self._plan_age + obs.dt, self._plan_age)
        self._side = np.where(keep, side, self._side).astype(np.int8)
        # the heading held when the plan's edge is lost for a step: once the edge is
        # reached, the heading this step ends on (the edge's rate of turn included, so an
        # edge that swings as its intruder is passed does not turn the ownship back to
        # where it was, random-s1-0174); during the turn onto it, the edge
        reached = np.abs(_wrap(target - psi)) <= cmax * obs.dt
        flown = np.where(reached, _wrap(psi + u * obs.dt), target)
        self._target = np.where(keep & (best != 0), flown, np.nan)
        conflict = (best != 0) & keep
        self._count_reversals(u, c_band, switched, keep, obs.dt)
        return Command(turn_rate=u, conflict=conflict, side=side)

    def _wait(
        self,
        obs: Observation,
        u: FloatArray,
        best: NDArray[np.int64],
        chi_g: FloatArray,
        r: FloatArray,
        floor: FloatArray,
        c_band: FloatArray,
    ) -> tuple[FloatArray, NDArray[np.int64]]:
        """``u`` slowed where a plan would turn back against a clear turn onto the goal.

        Where the last step flew a clear goal bearing, the goal bearing is still
        more than a step's turn away the way the last turn went, this step's plan
        turns the other way, and the heading flown straight on is clear of every
        intruder over ``min_horizon_s`` (against the halfway floor): the turn onto
        the goal goes on at ``goal_turn_wait_ratio`` C instead, still flying the goal
        bearing, for up to ``goal_turn_wait_s`` of such steps (each within
        ``replan_s`` of the last). Returns the command and those rows.
        """
        prm = self.params
        ahead_g = _wrap(chi_g - obs.heading)
        recent = obs.t - self._wait_last <= prm.replan_s + 1e-9
        start = np.where(recent, self._wait_from, obs.t)
        wait = obs.active & (best > 0) & (self._plan_k == 0) & (self._last_turn != 0)
        wait &= obs.t - start < prm.goal_turn_wait_s
        wait &= np.abs(u) >= prm.reverse_deadband * c_band
        wait &= (np.sign(u) == -self._last_turn) & (np.sign(ahead_g) == self._last_turn)
        wait &= np.abs(ahead_g) > obs.max_turn_rate * obs.dt
        if not wait.any():
            return u, np.zeros(0, dtype=np.int64)
        rows = np.flatnonzero(wait)
        held = rows[self._straight_clear(obs, rows, r, floor)]
        self._wait_from[held] = start[held]
        self._wait_last[held] = obs.t
        out = u.copy()
        out[held] = prm.goal_turn_wait_ratio * self._last_turn[held] * obs.max_turn_rate[held]
        return out, held

    def _straight_clear(
        self, obs: Observation, rows: NDArray[np.int64], r: FloatArray, floor: FloatArray
    ) -> NDArray[np.bool_]:
        """Whether the heading flown, straight on, keeps ``floor`` of every intruder.

        Over ``min_horizon_s``, for the encounters ``rows`` (``r``, ``floor``: every
        encounter's intruder offsets and floors).
        """
        psi = obs.heading[rows]
        mask = obs.intruder_mask[rows]
        vel = obs.speed[rows, None] * np.stack([np.cos(psi), np.sin(psi)], -1)
        d_s, _ = self._least_distance(
            r[rows],
            obs.intruder_velocity[rows],
            self._acc[rows],
            mask,
            vel[:, None, :],
            np.full((rows.size, 1), self.params.min_horizon_s),
            self._man_fast[rows],
            self._wave.take(rows),
        )
        return np.asarray(((d_s[:, 0, :] >= floor[rows]) | ~mask).all(axis=1), dtype=bool)

    def _hold_sign(self, u: FloatArray, cmax: FloatArray, keep: NDArray[np.bool_]) -> FloatArray:
        """``u`` with commands against the last turn and below ``reverse_deadband cmax`` as 0.

        Also records the sign of the last non-zero command of the encounters ``keep``.
        Mirrored, with :meth:`_count_reversals` on a step without a change of plan, in
        :func:`uavoid.guidance._near_optimal_kernel.clear_step`.
        """
        sign = np.sign(u).astype(np.int8)
        small = (sign == -self._last_turn) & (np.abs(u) < self.params.reverse_deadband * cmax)
        u = np.where(small, 0.0, u)
        sent = keep & ~small & (sign != 0)
        self._last_turn = np.where(sent, sign, self._last_turn).astype(np.int8)
        return u

    def _count_reversals(
        self,
        u: FloatArray,
        cmax: FloatArray,
        switched: NDArray[np.bool_],
        keep: NDArray[np.bool_],
        dt: float,
    ) -> None:
        """Count this step's reversals, and forget the older ones (``reversal_decay_s``).

        A reversal is a change of plan (``switched``) whose command turns, by at least
        ``REVERSAL_TURN`` of ``C``, the other way from the last such turn.
        """
        sign = np.where(np.abs(u) >= _kernel.REVERSAL_TURN * cmax, np.sign(u), 0).astype(np.int8)
        flip = (sign != 0) & (self._last_sign != 0) & (sign != self._last_sign)
        flip &= switched & keep
        decayed = self._reversals * self._decay(dt)
        self._reversals = np.where(keep, np.where(flip, decayed + 1.0, decayed), self._reversals)
        self._last_sign = np.where(keep & (sign != 0), sign, self._last_sign).astype(np.int8)

    def _decay(self, dt: float) -> float:
        """The factor by which the count of reversals is forgotten over a step."""
        tau = self.params.reversal_decay_s
        return math.exp(-dt / tau) if tau > 0.0 else 0.0

    # -- pieces ---------------------------------------------------------------------------

    @staticmethod
    def _goal_inside_turn(obs: Observation, chi_g: FloatArray) -> NDArray[np.bool_]:
        """Where the goal lies inside the circle of a turn at ``C`` toward its bearing.

        That circle (radius ``V / C``) is what the turn flies, so a goal strictly
        inside it is never reached by it. False where the goal bearing is the heading.
        """
        toward = np.sign(_wrap(chi_g - obs.heading))
        vel = obs.speed[:, None] * np.stack([np.cos(obs.heading), np.sin(obs.heading)], -1)
        centre, radius = turn_circle(obs.position, vel, toward * obs.speed * obs.max_turn_rate)
        off = obs.goal - centre  # (inf where toward is 0: never inside)
        inside = np.einsum("ei,ei->e", off, off) < (radius * (1.0 - 1e-9)) ** 2
        return np.asarray(inside, dtype=bool)

    def _lag(self, dt: float) -> int:
        """Steps between the samples of the weave fit's recurrence (< 1: no fit)."""
        return round(self.params.weave_lag_s / dt) if dt > 0.0 else 0

    def _history_length(self, dt: float) -> int:
        """Samples of sensed acceleration the weave fit needs (0: no fit at this step)."""
        lag = self._lag(dt)
        return 3 * lag + 1 if lag >= 1 else 0

    def _update_state(self, obs: Observation) -> None:
        """This step's trusted accelerations, manoeuvring flags and acceleration history.

        Mirrored in :func:`uavoid.guidance._near_optimal_kernel.clear_step`.
        """
        # a turn is only predicted for an intruder that moves (a / V is its turn rate)
        vt = obs.intruder_velocity
        moving = vt[..., 0] ** 2 + vt[..., 1] ** 2 >= _MIN_SPEED**2
        self._acc = np.where(moving & obs.intruder_mask, obs.intruder_acceleration, 0.0)
        # an intruder whose sensed acceleration has changed (beyond manoeuvre_tol, from
        # the one first sensed) is manoeuvring: its constant-turn prediction will be
        # off, so it is given a wider riding radius
        prm = self.params
        active = obs.active[:, None]
        if self._acc_seen.shape == self._acc.shape:
            changed = np.abs(self._acc - self._acc_seen) > prm.manoeuvre_tol
            self._manoeuvring = self._manoeuvring | (changed & active)
        else:
            self._manoeuvring = np.zeros(self._acc.shape, dtype=bool)
            self._acc_seen = self._acc.copy()
        length = self._history_length(obs.dt)
        if length:
            shape = self._acc.shape
            if self._history.shape != (*shape, length):
                self._history = np.full((*shape, length), np.nan)
            self._history = np.concatenate([self._history[..., 1:], self._acc[..., None]], -1)
            # ... until its last 3 weave_lag_s of accelerations are constant to within
            # weave_tol (as the weave fit judges a fit): it holds its turn again, which is
            # the new reference (a steady turn replayed from a track ripples, random-s1-0103)
            held = self._manoeuvring & active
            if held.any():
                held &= held_turn(self._history, prm.weave_tol)
            if held.any():
                self._manoeuvring = self._manoeuvring & ~held
                self._acc_seen = np.where(held, self._acc, self._acc_seen)

    def _clear_step(self, obs: Observation) -> Command | None:
        """The state update, and the whole step where every encounter is clear (compiled).

        Runs :func:`uavoid.guidance._near_optimal_kernel.clear_step`; returns the
        command where it finished every encounter, else None (the state is updated
        and the numpy code takes the step on).
        """
        e, m = obs.n_encounters, obs.n_intruders
        fresh = self._acc_seen.shape != (e, m)
        if fresh:
            self._acc_seen = np.zeros((e, m))
            self._manoeuvring = np.zeros((e, m), dtype=bool)
        if self._acc.shape != (e, m):
            self._acc = np.zeros((e, m))
        length = self._history_length(obs.dt)
        if self._history.shape != (e, m, length):
            self._history = np.full((e, m, length), np.nan)
        if self._edges is None or self._edges.shape != (e, m, 4):
            self._edges = np.full((e, m, 4), np.nan)
        if self._scratch is None or self._scratch.u.shape != (e,) or self._scratch.floor.size < m:
            self._scratch = _Scratch(
                np.zeros(e), np.zeros(e, dtype=bool), np.zeros(e, dtype=np.int8),
                np.zeros(e), np.zeros(max(m, 1)),
            )  # fmt: skip
        w = self._scratch
        prm = self.params
        assert self._step is not None
        done = self._step(
            obs.position, obs.heading, obs.speed, obs.max_turn_rate, obs.goal,
            obs.safety_radius, obs.intruder_position, obs.intruder_velocity,
            obs.intruder_acceleration, obs.intruder_mask, obs.active, float(obs.dt), fresh,
            prm.manoeuvre_tol, prm.weave_tol, self._acc, self._acc_seen, self._manoeuvring,
            self._history,
            prm.buffer_ratio, prm.buffer_m, prm.step_buffer_ratio, prm.horizon_s,
            prm.min_horizon_s, prm.deadband,
            prm.replan_s, w.u, w.tracked, w.side, w.target, w.floor,
            self._plan_k, self._plan_age, self._side, self._target, self._edges,
            prm.reverse_deadband, prm.commit_ratio, self._decay(obs.dt), self._last_turn,
            self._last_sign,
            self._reversals,
        )  # fmt: skip
        if not done:
            return None
        self._wave = _no_wave((e, m))
        self._man_fast = np.zeros((e, m), dtype=bool)
        return Command(turn_rate=w.u.copy(), conflict=w.tracked.copy(), side=w.side.copy())

    def _fit_weaves(self, dt: float) -> None:
        """Fit the manoeuvring intruders' weaves to the accelerations sensed lately.

        A weave fitted at the last step is kept (moved on by ``dt``) while it still
        fits (``fit_weave``'s ``previous``).
        """
        lag = self._lag(dt)
        shape = self._acc.shape
        last = self._wave if self._wave.omega.shape == shape else _no_wave(shape)
        self._wave = _no_wave(shape)
        if lag < 1:
            return
        if self._fit is not None and self._manoeuvring.any():  # compiled, the same bits
            history, manoeuvring = _owned(self._history), _owned(self._manoeuvring)
            tol = self.params.weave_tol
            if self._fit(history, manoeuvring, dt, lag, tol, *last, *self._wave):
                return
        ee, mm = np.nonzero(self._manoeuvring)
        if ee.size == 0:
            return
        previous = (last.omega[ee, mm], last.amp[ee, mm], last.phase[ee, mm])
        omega, amp, phase, _ = fit_weave(
            self._history[ee, mm], dt, lag, self.params.weave_tol, previous
        )
        self._wave.omega[ee, mm] = omega
        self._wave.amp[ee, mm] = amp
        self._wave.phase[ee, mm] = phase

    def _least_distance(
        self,
        r: FloatArray,
        v: FloatArray,
        acc: FloatArray,
        mask: NDArray[np.bool_],
        vel: FloatArray,
        horizon: FloatArray,
        man: NDArray[np.bool_],
        wave: _Wave | None = None,
        t0: FloatArray | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """Least distance to every intruder over ``[0, horizon]`` flying ``vel`` straight.

        ``r``, ``v``: intruder relative positions and velocities, (E', M, 2) or per
        candidate (E', K, M, 2); ``acc``, ``mask``: (E', M); ``vel`` (E', K, 2),
        ``horizon`` (E', K). Returns (E', K, M) distance and time. Straight and
        static intruders in closed form; turning ones (a sensed lateral
        acceleration) exactly against their constant-turn prediction, over at most
        ``turn_horizon_s``; a fast manoeuvring one (``man``, (E', M)) turns for
        ``manoeuvre_turn_s`` and then flies straight on up to the horizon. One with
        a fitted weave (``wave``, (E', M), of now; ``r`` and ``v`` hold ``t0`` (E', K)
        seconds from now, 0 by default) weaves over ``turn_horizon_s`` and then
        flies straight on.
        """
        k = vel.shape[1]
        r4 = r if r.ndim == 4 else np.broadcast_to(r[:, None], (r.shape[0], k, *r.shape[1:]))
        v4 = v if v.ndim == 4 else np.broadcast_to(v[:, None], (v.shape[0], k, *v.shape[1:]))
        if self._least is not None:  # compiled, the same bits (unless it declines)
            n_e, n_m = acc.shape
            d = np.empty((n_e, k, n_m))
            t = np.empty((n_e, k, n_m))
            if wave is None:
                wave = _no_wave((n_e, n_m))
            args = [r4, v4, acc, mask, vel, horizon, man, wave.omega, wave.amp, wave.phase]
            args.append(horizon if t0 is None else t0)
            fresh = [_owned(a) for a in args]
            brief = min(self.params.manoeuvre_turn_s, self.params.turn_horizon_s)
            done = self._least(
                *fresh, t0 is not None, brief, self.params.turn_horizon_s, d, t
            )  # fmt: skip
            if done:
                return d, t
        d, t = hmd_straight(r4, v4 - vel[:, :, None, :], horizon[:, :, None])
        weaves = np.zeros(acc.shape, dtype=bool) if wave is None else wave.omega > 0.0
        turning = ((acc != 0.0) | weaves) & mask
        if turning.any():
            ee, mm = np.nonzero(turning)
            ee = np.repeat(ee, k)
            mm = np.repeat(mm, k)
            kk = np.tile(np.arange(k), ee.size // k)
            w = weaves[ee, mm]
            ec, kc, mc = ee[~w], kk[~w], mm[~w]
            if ec.size:
                straight = man[ec, mc]
                trust = np.where(
                    straight,
                    min(self.params.manoeuvre_turn_s, self.params.turn_horizon_s),
                    self.params.turn_horizon_s,
                )
                d_t, t_t = _least_turn_then_straight(
                    r4[ec, kc, mc],
                    v4[ec, kc, mc],
                    acc[ec, mc],
                    vel[ec, kc],
                    horizon[ec, kc],
                    trust,
                    straight,
                    self._fast,
                )
                d[ec, kc, mc] = d_t
                t[ec, kc, mc] = t_t
            if w.any() and wave is not None:
                ew, kw, mw = ee[w], kk[w], mm[w]
                omega = wave.omega[ew, mw]
                shift = 0.0 if t0 is None else t0[ew, kw] * omega
                d_w, t_w = _least_weave_then_straight(
                    r4[ew, kw, mw],
                    v4[ew, kw, mw],
                    _Wave(omega, wave.amp[ew, mw], wave.phase[ew, mw] + shift),
                    vel[ew, kw],
                    horizon[ew, kw],
                    self.params.turn_horizon_s,
                    self._fast,
                )
                d[ew, kw, mw] = d_w
                t[ew, kw, mw] = t_w
        return d, t

    def _goal_turn_clear(
        self,
        obs: Observation,
        rows: NDArray[np.int64],
        r: FloatArray,
        floor: FloatArray,
        chi_g: FloatArray,
    ) -> NDArray[np.bool_]:
        """Whether turning at the limit onto the goal bearing, then flying to the goal, is clear.

        The turn is sampled (``_ARC_SAMPLES`` points) against every intruder's
        prediction; the leg from where the turn ends to the goal is checked like
        any straight candidate.
        """
        prm = self.params
        p = obs.position[rows]
        psi = obs.heading[rows]
        speed = obs.speed[rows]
        cmax = obs.max_turn_rate[rows]
        mask = obs.intruder_mask[rows]
        v = obs.intruder_velocity[rows]
        acc = self._acc[rows]
        man = self._man_fast[rows]
        wave = self._wave.take(rows)
        heads = chi_g[:, None]
        t_turn, p1, _ = _turn_onto(p, psi, speed, cmax, heads)
        least = self._arc_least(p, psi, speed, cmax, r, v, acc, man, heads, t_turn, wave)[:, 0, :]
        r1, v1 = self._predict(r, v, acc, man, t_turn, wave)
        r1 = r1 - (p1 - p[:, None, :])[:, :, None, :]
        leg = obs.goal[rows][:, None, :] - p1
        leg_len = np.sqrt(np.sum(leg * leg, axis=-1))
        vel = speed[:, None, None] * leg / np.maximum(leg_len, 1e-9)[..., None]
        span = np.minimum(leg_len / np.maximum(speed, 1e-9)[:, None], prm.horizon_s)
        d_leg, _ = self._least_distance(r1, v1, acc, mask, vel, span, man, wave, t_turn)
        least = np.minimum(least, d_leg[:, 0, :])
        ok = np.asarray(((least >= floor) | ~mask).all(axis=1), dtype=bool)
        return ok

    def _arc_least(
        self,
        p: FloatArray,
        psi: FloatArray,
        speed: FloatArray,
        cmax: FloatArray,
        r: FloatArray,
        v: FloatArray,
        acc: FloatArray,
        man: NDArray[np.bool_],
        heads: FloatArray,
        t_turn: FloatArray,
        wave: _Wave,
        start: bool = True,
    ) -> FloatArray:
        """Least distance (E', K, M) to each intruder along the turn onto ``heads``.

        The squared distance is sampled at ``_ARC_SAMPLES + 1`` points evenly spaced
        in time along the turn at the rate limit (both ends included), against the
        intruders' constant-turn predictions, and its minimum is refined by a
        parabola through the least sample and its neighbours (the lower of the two
        is kept), so a closest approach between samples is not missed. With
        ``start=False`` the turn's first instant (where every heading is alike) is
        left out, so headings are told apart by where they lead.
        """
        n, k = heads.shape
        frac = np.arange(0 if start else 1, _ARC_SAMPLES + 1) / _ARC_SAMPLES  # (S,)
        s = frac.size
        # every sample of every heading in one call: (E', K * S)
        heads_s = np.repeat(heads, s, axis=1)
        tau = (t_turn[:, :, None] * frac).reshape(n, k * s)
        _, pa, _ = _turn_onto(p, psi, speed, cmax, heads_s, limit=tau)
        ra, _ = self._predict(r, v, acc, man, tau, wave)
        ra = ra - (pa - p[:, None, :])[:, :, None, :]
        sq = np.moveaxis(np.sum(ra * ra, axis=-1).reshape(n, k, s, -1), 2, 0)  # (S, E', K, M)
        mid = np.clip(np.argmin(sq, axis=0), 1, sq.shape[0] - 2)[None]
        g0 = np.take_along_axis(sq, mid - 1, 0)[0]
        g1 = np.take_along_axis(sq, mid, 0)[0]
        g2 = np.take_along_axis(sq, mid + 1, 0)[0]
        vertex, _, _ = parabola_vertex(g0, g1, g2)
        least: FloatArray = np.sqrt(np.maximum(np.minimum(vertex, sq.min(axis=0)), 0.0))
        return least

    def _predict(
        self,
        r: FloatArray,
        v: FloatArray,
        acc: FloatArray,
        man: NDArray[np.bool_],
        tau: FloatArray,
        wave: _Wave | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """Intruders' relative position and velocity after ``tau`` (E', K) seconds.

        ``r``, ``v`` (E', M, 2), ``acc``, ``man`` (E', M); returns (E', K, M, 2) each,
        on the constant-turn prediction (straight where ``acc == 0``; a fast
        manoeuvring intruder flies straight on after ``manoeuvre_turn_s``), or on the
        fitted weave (``wave``, (E', M)) over ``turn_horizon_s`` and straight on after
        it; positions relative to where the ownship is *now*.
        """
        n, m = acc.shape
        k = tau.shape[1]
        if self._ahead is not None:  # compiled, the same bits
            if wave is None:
                wave = _no_wave((n, m))
            args = (r, v, acc, man, tau, wave.omega, wave.amp, wave.phase)
            pos_c, vel_c = np.empty((n, k, m, 2)), np.empty((n, k, m, 2))
            self._ahead(
                *[_owned(a) for a in args],
                min(self.params.manoeuvre_turn_s, self.params.turn_horizon_s),
                self.params.turn_horizon_s, pos_c, vel_c,
            )  # fmt: skip
            return pos_c, vel_c
        weaves = np.zeros(acc.shape, dtype=bool) if wave is None else wave.omega > 0.0
        # straight and static intruders straight on (in every batch: an encounter's
        # prediction does not depend on the others flown with it)
        line = r[:, None, :, :] + v[:, None, :, :] * tau[:, :, None, None]
        if not acc.any() and not weaves.any():  # all straight or static: no turn model
            return line, np.broadcast_to(v[:, None, :, :], line.shape)
        model = Turn.from_state(
            np.broadcast_to(r[:, None], (n, k, m, 2)).reshape(-1, 2),
            np.broadcast_to(v[:, None], (n, k, m, 2)).reshape(-1, 2),
            np.broadcast_to(acc[:, None], (n, k, m)).reshape(-1),
        )
        t = np.broadcast_to(tau[:, :, None], (n, k, m)).reshape(-1)
        trust = min(self.params.manoeuvre_turn_s, self.params.turn_horizon_s)
        t_c = np.where(
            np.broadcast_to(man[:, None], (n, k, m)).reshape(-1), np.minimum(t, trust), t
        )
        vel = model.velocity(t_c)
        pos = model.position(t_c) + vel * (t - t_c)[:, None]
        pos, vel = pos.reshape(n, k, m, 2), vel.reshape(n, k, m, 2)
        straight = ((acc == 0.0) & ~weaves)[:, None, :, None]
        pos = np.where(straight, line, pos)
        vel = np.where(straight, v[:, None, :, :], vel)
        if weaves.any() and wave is not None:
            ew, mw = np.nonzero(weaves)
            ew, mw = np.repeat(ew, k), np.repeat(mw, k)
            kw = np.tile(np.arange(k), ew.size // k)
            tw = tau[ew, kw]
            t_w = np.minimum(tw, self.params.turn_horizon_s)
            p_w, v_w = weave_state(
                r[ew, mw], v[ew, mw], wave.amp[ew, mw], wave.omega[ew, mw], wave.phase[ew, mw], t_w,
                compiled=self._fast,
            )  # fmt: skip
            pos[ew, kw, mw] = p_w + v_w * (tw - t_w)[:, None]
            vel[ew, kw, mw] = v_w
        return pos, vel

    def _track(
        self,
        obs: Observation,
        rows: NDArray[np.int64],
        r: FloatArray,
        floor: FloatArray,
        ride: FloatArray,
        chi_g: FloatArray,
    ) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
        """Re-derive the committed edge for ``rows`` without a full plan.

        Only for an edge of a straight, static or steadily turning (not
        manoeuvring) intruder, within ``replan_s`` of the last full plan; a turning
        one's edge is refined again from where it was last found. The edge must
        still exist and be clear of every intruder until its own is passed on a
        straight extrapolation (a turning one's over at least ``min_horizon_s``).
        Returns which rows were tracked, their target heading and its change over
        the next step.
        """
        n = rows.size
        if self._track_k is not None:  # compiled, the same bits (unless it declines)
            done = self._track_compiled(obs, rows, r, floor, ride)
            if done is not None:
                return done
        k = self._plan_k[rows]
        # (an edge only: a heading turned beyond a slowly passed edge is planned afresh)
        young = (k > 0) & (k <= 4 * obs.n_intruders) & (self._plan_age[rows] < self.params.replan_s)
        k = np.where(young, k, 0)
        j = np.maximum(k - 1, 0) // 4
        which = np.maximum(k - 1, 0) % 4
        idx = np.arange(n)
        acc = self._acc[rows]
        turns = acc[idx, j] != 0.0
        assert self._edges is not None
        warm = self._edges[rows, j, which]
        # a turning intruder's edge is refined again from where it was last found (not a
        # manoeuvring one's: its edge moves with every new sensed acceleration, and which
        # candidate is best with it)
        young &= ~turns | (np.isfinite(warm) & ~self._manoeuvring[rows, j])
        if not young.any():
            return young, np.zeros(n), np.zeros(n)
        v = obs.intruder_velocity[rows]
        speed = obs.speed[rows]
        r_j = r[idx, j]
        v_j = v[idx, j]
        ride_j = ride[idx, j]
        e, ok = cone_edges(r_j, v_j, speed, ride_j)  # (n, 4)
        target = e[idx, which]
        young &= ok[idx, which] | turns
        sel = np.flatnonzero(young & turns)
        if sel.size:
            good, found, _ = self._refine_edges(
                obs, rows, r, ride, sel, j[sel], which[sel], warm[sel]
            )
            target[sel] = good
            young[sel] &= found
            self._edges[rows[sel], j[sel], which[sel]] = np.where(found, good, np.nan)
        # only an edge already (nearly) reached: during a turn onto it the edge is the one
        # seen from where the turn ends, which only a full plan works out
        young &= np.abs(_wrap(target - obs.heading[rows])) <= 2.0 * obs.max_turn_rate[rows] * obs.dt
        vel = speed[:, None] * np.stack([np.cos(target), np.sin(target)], axis=-1)
        _, t_star = hmd_straight(r_j, v_j - vel, np.full(n, np.inf))
        # (a turning intruder's edge, like every candidate, over at least min_horizon_s)
        to_goal_s = np.sqrt(np.sum((obs.goal[rows] - obs.position[rows]) ** 2, -1)) / speed
        t_star = np.where(
            turns, np.maximum(t_star, np.minimum(self.params.min_horizon_s, to_goal_s)), t_star
        )
        horizon = np.minimum(t_star, self.params.horizon_s)[:, None]
        mask = obs.intruder_mask[rows]
        man = self._man_fast[rows]
        wave = self._wave.take(rows)
        dmin, _ = self._least_distance(r, v, acc, mask, vel[:, None, :], horizon, man, wave)
        young &= ((dmin[:, 0, :] >= floor) | ~mask).all(axis=1)
        # the edge's rate of turn: where it will be seen from after one step (a turning
        # intruder's edge: none, like in the full plan)
        ahead = r_j + (v_j - vel) * obs.dt
        e2, _ = cone_edges(ahead, v_j, speed, ride_j)
        return young, target, np.where(turns, 0.0, _wrap(e2[idx, which] - target))

    def _track_step(self, obs: Observation, r: FloatArray) -> Command | None:
        """The rest of the step in compiled code (``_predict_kernel.track_step``), or None.

        None (and the law's state untouched) where an encounter needs a full plan or
        the numpy check of a turn onto the goal bearing.
        """
        assert self._step_k is not None
        prm = self.params
        e, m = obs.n_encounters, obs.n_intruders
        if self._edges is None or self._edges.shape[:2] != (e, m):
            self._edges = np.full((e, m, 4), np.nan)
        knobs = np.array([
            obs.dt, prm.buffer_ratio, prm.buffer_m, prm.manoeuvre_buffer_ratio, prm.commit_ratio,
            prm.horizon_s, prm.min_horizon_s, prm.replan_s, prm.deadband, prm.reverse_deadband,
            self._decay(obs.dt), min(prm.manoeuvre_turn_s, prm.turn_horizon_s),
            prm.turn_horizon_s, _EDGE_TOL_M, prm.step_buffer_ratio,
        ])  # fmt: skip
        state = (
            self._acc, self._manoeuvring, self._man_fast, *self._wave, self._plan_k,
            self._plan_age, self._side, self._target, self._edges, self._last_turn,
            self._last_sign, self._reversals,
        )  # fmt: skip
        if not all(a.flags.c_contiguous and a.flags.writeable for a in state):
            return None  # (the kernel writes into the law's own arrays)
        u = np.empty(e)
        side = np.empty(e, dtype=np.int8)
        conflict = np.empty(e, dtype=bool)
        own = (obs.position, obs.heading, obs.speed, obs.max_turn_rate, obs.goal)
        seen = (obs.safety_radius, r, obs.intruder_velocity, obs.intruder_mask, obs.active)
        done = self._step_k(
            *[_owned(a) for a in (*own, *seen)], *state, knobs, prm.turning_iterations,
            np.empty((e, m)), np.empty((e, m)), u, side, conflict,
        )  # fmt: skip
        if not done:
            return None
        return Command(turn_rate=u, conflict=conflict, side=side)

    def _track_compiled(
        self,
        obs: Observation,
        rows: NDArray[np.int64],
        r: FloatArray,
        floor: FloatArray,
        ride: FloatArray,
    ) -> tuple[NDArray[np.bool_], FloatArray, FloatArray] | None:
        """:meth:`_track` in compiled code (``_predict_kernel.track_rows``), or None."""
        assert self._track_k is not None and self._edges is not None
        prm = self.params
        n = rows.size
        wave = self._wave.take(rows)
        young, target, shift = np.empty(n, dtype=bool), np.empty(n), np.empty(n)
        new_edge, set_edge = np.empty(n), np.empty(n, dtype=bool)
        args = (
            rows, self._plan_k[rows], self._plan_age[rows], self._acc[rows], self._edges,
            self._manoeuvring[rows], r, obs.intruder_velocity[rows], obs.speed[rows], ride,
            obs.heading[rows], obs.max_turn_rate[rows], obs.goal[rows] - obs.position[rows],
            obs.intruder_mask[rows], floor, self._man_fast[rows], wave.omega, wave.amp,
            wave.phase,
        )  # fmt: skip
        done = self._track_k(
            *[_owned(a) for a in args], obs.dt, prm.replan_s, prm.min_horizon_s, prm.horizon_s,
            min(prm.manoeuvre_turn_s, prm.turn_horizon_s), prm.turn_horizon_s,
            prm.turning_iterations, _EDGE_TOL_M, young, target, shift, new_edge, set_edge,
        )  # fmt: skip
        if not done:
            return None
        if set_edge.any():
            sel = np.flatnonzero(set_edge)
            k = self._plan_k[rows[sel]]
            slot = np.maximum(k - 1, 0)
            self._edges[rows[sel], slot // 4, slot % 4] = new_edge[sel]
        return young, target, shift

    def _manoeuvre(
        self,
        obs: Observation,
        rows: NDArray[np.int64],
        r: FloatArray,
        dist: FloatArray,
        floor: FloatArray,
        ride: FloatArray,
        chi_g: FloatArray,
        beyond: bool = False,
    ) -> tuple[FloatArray, FloatArray, NDArray[np.int64], NDArray[np.int8], NDArray[np.bool_]]:
        """Best feasible candidate heading for the encounters ``rows`` that need one.

        Returns the target heading, its predicted change over the next step, the
        chosen candidate (0 goal, 1 + 4 j + edge for intruder j, -1 recovery,
        2 + 4 M + 2 (4 j + edge) + {0, 1} the heading ``overturn_deg`` left or right
        beyond that edge), the side (+1 left, -1 right of the goal bearing, 0 none)
        and where the chosen candidate is an edge passed only slowly
        (``slow_pass_ratio``). With ``beyond``, the headings beyond such edges are
        candidates too.
        """
        prm = self.params
        n = rows.size
        m = obs.n_intruders
        p = obs.position[rows]
        psi = obs.heading[rows]
        speed = obs.speed[rows]
        cmax = obs.max_turn_rate[rows]
        goal = obs.goal[rows]
        mask = obs.intruder_mask[rows]
        q = obs.intruder_position[rows]
        v = obs.intruder_velocity[rows]
        dt = obs.dt

        edges, edge_ok = cone_edges(r, v, speed[:, None], ride)  # (n, M, 4)
        edge_ok &= mask[:, :, None]
        # where the step ends if flown along each edge: the edges' rate of turn
        # where each edge is seen from after one step flown along it: its rate of turn
        own_vel = speed[:, None, None, None] * np.stack([np.cos(edges), np.sin(edges)], -1)
        ahead = r[:, :, None, :] + (v[:, :, None, :] - own_vel) * dt  # (n, M, 4, 2)
        edges2, _ = cone_edges(
            ahead,
            np.broadcast_to(v[:, :, None, :], ahead.shape),
            speed[:, None, None],
            ride[:, :, None],
        )  # (n, M, 4, 4): edge e of the step ahead is [..., e, e]
        shift = _wrap(np.diagonal(edges2, axis1=-2, axis2=-1) - edges)
        turning = (self._acc[rows] != 0.0) & mask
        if turning.any():
            # the straight-line rate of turn says nothing of a turning intruder's edge
            shift = np.where(turning[:, :, None], 0.0, shift)
            edges, edge_ok = self._refine_turning(obs, rows, r, edges, edge_ok, turning, ride)
        # the last candidate is the committed plan's last target heading, held as flown
        # (owner and side of the committed edge): it stands in for the committed edge
        # while that edge is lost for a step (a turning intruder's edge that loses its
        # bracket, a fixed point that jumps as a turn of about half a circle changes
        # direction), so a flicker of the edge is not a change of plan
        k_hold = 1 + 4 * m
        k = k_hold + 1
        plan_k = self._plan_k[rows]
        held = self._target[rows]
        hold_ok = (plan_k > 0) & np.isfinite(held)
        plan_e = np.maximum(plan_k, 1)
        cand = np.concatenate(
            [chi_g[:, None], edges.reshape(n, 4 * m), np.where(hold_ok, held, 0.0)[:, None]],
            axis=1,
        )  # (n, K)
        valid = np.concatenate(
            [np.ones((n, 1), dtype=bool), edge_ok.reshape(n, 4 * m), hold_ok[:, None]], axis=1
        )
        shift = np.concatenate([np.zeros((n, 1)), shift.reshape(n, 4 * m), np.zeros((n, 1))], 1)
        owner1 = np.concatenate([[0], np.repeat(np.arange(m), 4)])
        which1 = np.concatenate([[0], np.tile(np.arange(4), m)])
        left1 = np.concatenate([[False], np.tile([True, False, True, False], m)])
        # (and, past the held heading's index, the headings turned beyond each edge: below)
        base = np.arange(1, k_hold)
        both = np.repeat(base, 2)  # (each way: which one leaves the cone depends on the roots)
        owner1, which1, left1 = (
            np.concatenate([a, a[:1], a[both]]) for a in (owner1, which1, left1)
        )
        # (per row: the candidates', then the held heading's, that of the plan being flown)
        owner, which, left_edge = (
            np.concatenate([np.broadcast_to(a[:k_hold], (n, k_hold)), a[plan_e][:, None]], 1)
            for a in (owner1, which1, left1)
        )
        is_edge = np.arange(k) > 0
        is_hold = np.arange(k) == k_hold
        idx = np.arange(n)
        acc = self._acc[rows]
        wave = self._wave.take(rows)
        q_own = q[idx[:, None], owner, :]  # (n, K, 2)
        ride_own = ride[idx[:, None], owner]  # (n, K)
        v_own = v[idx[:, None], owner, :]
        # an edge is the heading to fly once the turn onto it is over: seen from where
        # that turn ends, with its (straight or static) intruder moved on meanwhile; two
        # passes of the fixed point heading -> turn -> edge (not the held heading)
        straight_edge = is_edge[None, :] & ~is_hold[None, :] & (acc[idx[:, None], owner] == 0.0)
        cand0, valid0 = cand, valid  # the edges as seen now

        def settle(
            e: NDArray[np.int64], direction: int, passes: int = 2
        ) -> tuple[FloatArray, NDArray[np.bool_]]:
            # (the rows e only, each pass from the edges as seen now)
            c, ok, st = cand0[e], valid0[e], straight_edge[e]
            for _ in range(passes):
                t_turn, p1, _ = _turn_onto(p[e], psi[e], speed[e], cmax[e], c, direction=direction)
                r1 = q_own[e] + v_own[e] * t_turn[..., None] - p1
                e1, ok1 = cone_edges(r1, v_own[e], speed[e, None], ride_own[e])  # (n, K, 4)
                e1 = np.take_along_axis(e1, which[e, :, None], 2)
                ok1 = np.take_along_axis(ok1, which[e, :, None], 2)
                c = np.where(st, e1[..., 0], c)
                ok = np.where(st, ok & ok1[..., 0], ok)
            return c, ok

        if straight_edge.any():
            cand, valid = settle(idx, 0)
            # a large turn onto the edge can have a fixed point each way round (the edge
            # seen after turning left, and after turning right), and which one the
            # passes find flips with the heading, at +-C every step (random-s1-0135):
            # take the smaller turn of those found each way round, consistently. Each
            # way round is iterated _BIG_TURN_PASSES times: the edge moves on with the
            # longer turn, and two passes can leave it a degree short of its fixed
            # point (random-s2-0027, a left turn of 194 degrees: the third pass moved
            # it 1.0 degree, the fourth not at all; eight flew 30 encounters as four)
            big = straight_edge & (np.abs(_wrap(cand - psi[:, None])) > 0.5 * np.pi)
            e_b = np.flatnonzero(big.any(axis=1))
            if e_b.size:
                c_l, ok_l = settle(e_b, 1, _BIG_TURN_PASSES)
                c_r, ok_r = settle(e_b, -1, _BIG_TURN_PASSES)
                d_l = _wrap(c_l - psi[e_b, None])
                d_r = _wrap(c_r - psi[e_b, None])
                ok_l &= d_l > 0.0  # (turned onto the short way round, as it is flown)
                ok_r &= d_r < 0.0
                left = big[e_b] & ok_l & (~ok_r | (d_l <= -d_r))
                right = big[e_b] & ok_r & ~left
                cand[e_b] = np.where(left, c_l, np.where(right, c_r, cand[e_b]))
                valid[e_b] = np.where(left, ok_l, np.where(right, ok_r, valid[e_b]))

        # an edge of a straight intruder that is passed only slowly along it (one flying
        # about the ownship's way at about its speed: the relative speed along the edge is
        # below slow_pass_ratio V) is followed for minutes, nearly in formation; headings
        # turned further away from that intruder (by overturn_deg) let it pass sooner,
        # then the leg behind it to the goal (random-s2-0097 rode such an edge for ever);
        # offered only on the second plan (beyond) of a row whose best was a slow edge:
        # offered always, they were taken where their estimate was too hopeful
        if prm.overturn_deg > 0.0 and prm.slow_pass_ratio > 0.0:
            c_b, v_b = cand[:, base], v_own[:, base]
            rel = v_b - speed[:, None, None] * np.stack([np.cos(c_b), np.sin(c_b)], -1)
            slow = np.sum(rel * rel, axis=-1) < (prm.slow_pass_ratio * speed[:, None]) ** 2
            # (and of a steadily turning one, neither manoeuvring nor weaving: ridden round
            # its turn, random-s3-0179 circled with it from 240 s to 600 s; an edge that
            # is not a straight one's is a turning one's; and of one whose known weave
            # swings its heading by at most slow_weave_deg, nearly straight:
            # random-s6-0035 rode such an edge (3.2 degrees) away from the goal for 250 s,
            # 407.6 s against an optimum of 199.1 s; weaves of 9 to 19 degrees, offered
            # too, were taken where their estimate was too hopeful, up to 6.7 points
            # later, random-s3-0089)
            m_b = self._manoeuvring[rows][idx[:, None], owner[:, base]]
            w_b = wave.omega[idx[:, None], owner[:, base]]
            amp_b = wave.amp[idx[:, None], owner[:, base]]
            speed2_b = np.sum(v_b * v_b, axis=-1)
            swing = math.radians(prm.slow_weave_deg) * w_b * np.sqrt(speed2_b)
            steady_b = (~m_b & (w_b == 0.0)) | ((w_b > 0.0) & (np.abs(amp_b) <= swing))
            slow &= valid[:, base] & (straight_edge[:, base] | steady_b)
            slow &= speed2_b > _MIN_SPEED**2
        else:
            slow = np.zeros((n, base.size), dtype=bool)
        if beyond and slow.any():
            away = np.tile([1.0, -1.0], base.size) * math.radians(prm.overturn_deg)
            ok_b = np.repeat(slow, 2, axis=1)
            c_b = _wrap(cand[:, both] + away)
            # (toward the goal: one that turns away from it is a loop, which the estimate,
            # leaving for the goal at the closest approach, does not model)
            ok_b &= np.abs(_wrap(c_b - chi_g[:, None])) <= 0.5 * np.pi
            c_b = np.where(ok_b, c_b, 0.0)
            cand = np.concatenate([cand, c_b], 1)
            valid = np.concatenate([valid, ok_b], axis=1)

            def extend(a: Any) -> Any:  # (the base edge's, for the headings turned beyond it)
                return np.concatenate([a, a[:, both]], axis=1)

            shift, owner, which, left_edge = (extend(a) for a in (shift, owner, which, left_edge))
            q_own, ride_own, v_own = (extend(a) for a in (q_own, ride_own, v_own))
            k = k_hold + 1 + both.size
            is_edge = np.arange(k) > 0
            is_hold = np.arange(k) == k_hold

        # time to goal: turn at C onto the candidate, then fly it
        t_turn, p1, vel_c = _turn_onto(p, psi, speed, cmax, cand)
        q1 = q_own + v_own * t_turn[..., None]
        _, t_star = hmd_straight(q1 - p1, v_own - vel_c, np.full((n, k), np.inf))
        # a turning intruder's edge: its closest approach along the candidate on its own
        # (constant-turn) prediction, not on a straight extrapolation
        acc_own = acc[idx[:, None], owner]  # (n, K)
        # (and so is a weaving one's whose weave is known)
        w_own = wave.omega[idx[:, None], owner]
        steady = ~self._manoeuvring[rows][idx[:, None], owner] | (w_own > 0.0)
        e_t, k_t = np.nonzero(is_edge[None, :] & ((acc_own != 0.0) | (w_own > 0.0)) & steady)
        if e_t.size:
            # (steady, so not manoeuvring: its turn is trusted over turn_horizon_s, never
            # the short trust of manoeuvre_turn_s)
            man_t = np.zeros((e_t.size, 1), dtype=bool)
            r_t0 = (q_own - p[:, None, :])[e_t, k_t][:, None, :]
            v_t0 = v_own[e_t, k_t][:, None, :]
            a_t0 = acc_own[e_t, k_t][:, None]
            own_t = owner[e_t, k_t]
            wave_t = _Wave(
                wave.omega[e_t, own_t][:, None],
                wave.amp[e_t, own_t][:, None],
                wave.phase[e_t, own_t][:, None],
            )
            tt = t_turn[e_t, k_t]
            rq, vq = self._predict(r_t0, v_t0, a_t0, man_t, tt[:, None], wave_t)
            q1[e_t, k_t] = rq[:, 0, 0] + p[e_t]
            t_turning = np.empty(e_t.size)
            c = np.flatnonzero(wave_t.omega[:, 0] == 0.0)
            ec, kc = e_t[c], k_t[c]
            _, t_ca = least_distance_turn(
                q1[ec, kc] - p1[ec, kc],
                vq[c, 0, 0],
                a_t0[c, 0],
                vel_c[ec, kc],
                np.full(c.size, prm.turn_horizon_s),
                compiled=self._fast,
            )
            t_turning[c] = t_ca
            w = np.flatnonzero(wave_t.omega[:, 0] > 0.0)
            if w.size:
                ew, kw = e_t[w], k_t[w]
                om = wave_t.omega[w, 0]
                _, t_turning[w] = least_distance_weave(
                    q1[ew, kw] - p1[ew, kw],
                    vq[w, 0, 0],
                    wave_t.amp[w, 0],
                    om,
                    wave_t.phase[w, 0] + om * tt[w],
                    vel_c[ew, kw],
                    np.full(w.size, prm.turn_horizon_s),
                    compiled=self._fast,
                )
            # only a closest approach inside the span searched: one at its end is no
            # approach at all (the search stopped), and the straight one stands
            inner = t_turning < prm.turn_horizon_s * (1.0 - 1e-9)
            t_star[e_t, k_t] = np.where(inner, t_turning, t_star[e_t, k_t])
        g1 = goal[:, None, :]
        moving = np.sum(v_own * v_own, axis=-1) > _MIN_SPEED**2
        # a moving intruder's edge is flown until the direct leg to the goal clears that
        # intruder (not merely until it is passed: the goal may lie behind it), found on a
        # grid of times from its closest approach on
        t_close = t_star.copy()
        taus = t_star[..., None] + _LEAVE_GRID  # (n, K, G)
        p_t = p1[..., None, :] + vel_c[..., None, :] * taus[..., None]
        q_t = q1[..., None, :] + v_own[..., None, :] * taus[..., None]
        vq_t = np.broadcast_to(v_own[..., None, :], q_t.shape)
        if e_t.size:
            # (a turning one where its prediction puts it, flying on along its velocity then;
            # its turn trusted over turn_horizon_s, as everywhere, and straight after it)
            tau_g = t_turn[e_t, k_t][:, None] + taus[e_t, k_t]  # (N, G)
            tau_c = np.minimum(tau_g, prm.turn_horizon_s)
            rg, vg = self._predict(r_t0, v_t0, a_t0, man_t, tau_c, wave_t)
            rg = rg + vg * (tau_g - tau_c)[:, :, None, None]
            q_t[e_t, k_t] = rg[:, :, 0] + p[e_t][:, None, :]
            vq_t = vq_t.copy()
            vq_t[e_t, k_t] = vg[:, :, 0]
        leg_t = g1[..., None, :] - p_t
        len_t = np.sqrt(np.sum(leg_t * leg_t, axis=-1))
        vleg_t = speed[:, None, None, None] * leg_t / np.maximum(len_t, 1e-9)[..., None]
        d_t, _ = hmd_straight(q_t - p_t, vq_t - vleg_t, len_t / speed[:, None, None])
        ok_t = d_t >= ride_own[..., None]
        first = np.argmax(ok_t, axis=-1)[..., None]
        before = np.maximum(first - 1, 0)
        # between the grid times, where the leg's clearance crosses the riding radius
        # (linear), so the estimate moves smoothly from step to step
        t_b = np.take_along_axis(taus, first, -1)[..., 0]
        t_a = np.take_along_axis(taus, before, -1)[..., 0]
        f_b = np.take_along_axis(d_t, first, -1)[..., 0] - ride_own
        f_a = np.take_along_axis(d_t, before, -1)[..., 0] - ride_own
        frac = np.where(f_b > f_a, -f_a / np.where(f_b > f_a, f_b - f_a, 1.0), 1.0)
        t_leave = np.where(first[..., 0] > 0, t_a + np.clip(frac, 0.0, 1.0) * (t_b - t_a), t_b)
        t_leave = np.where(ok_t.any(axis=-1), t_leave, taus[..., -1])
        t_star = np.where(moving, t_leave, t_star)
        p_star = p1 + vel_c * t_star[..., None]
        direct = t_star + np.sqrt(np.sum((g1 - p_star) ** 2, axis=-1)) / speed[:, None]
        paths = maneuver_paths(p1, g1, q1, ride_own)
        around = np.where(left_edge, paths.left_length, paths.right_length) / speed[:, None]
        travel = np.where(moving, direct, around)
        travel[:, 0] = np.sqrt(np.sum((g1[:, 0] - p1[:, 0]) ** 2, axis=-1)) / speed
        est = t_turn + travel

        # feasibility against every intruder: the turn onto the candidate (sampled), then
        # the candidate flown from where the turn ends, up to its horizon: an edge is
        # followed until its own intruder is passed
        # ... and at least min_horizon_s (or to the goal), so an edge whose intruder is
        # already passed is not judged on its first instant alone
        to_goal_s = np.sqrt(np.sum((g1 - p1) ** 2, axis=-1)) / speed[:, None]
        floor_s = np.minimum(prm.min_horizon_s, to_goal_s)
        # (a steady turning intruder's edge: up to its closest approach only; where it is
        # left for the goal is judged by the leg from there, below)
        t_fly = t_star.copy()
        if e_t.size:
            t_fly[e_t, k_t] = t_close[e_t, k_t]
        horizon = np.where(is_edge, np.minimum(np.maximum(t_fly, floor_s), prm.horizon_s), 0.0)
        # the held heading is flown on as it is, not to a tangent point: judged over at
        # least the recovery span (it may already be past its intruder's closest approach)
        horizon[:, k_hold] = np.minimum(
            np.maximum(horizon[:, k_hold], prm.recovery_horizon_s), prm.horizon_s
        )
        man = self._man_fast[rows]
        r1, v1 = self._predict(r, v, acc, man, t_turn, wave)
        r1 = r1 - (p1 - p[:, None, :])[:, :, None, :]
        dmin, _ = self._least_distance(r1, v1, acc, mask, vel_c, horizon, man, wave, t_turn)
        arc = self._arc_least(p, psi, speed, cmax, r, v, acc, man, cand, t_turn, wave)
        dmin = np.minimum(dmin, arc)
        # the committed edge, and the heading held for it, stay clear down to
        # commit_ratio Rp (or the distance now, if already inside): a plan being flown is
        # not dropped for a graze that the margin of the others is there to avoid
        kk = np.arange(k)[None, :]
        mine = (kk == plan_k[:, None]) | (is_hold[None, :] & hold_ok[:, None])
        rp = obs.safety_radius[rows]
        relaxed = _floor(prm.commit_ratio * rp[:, None], dist)
        floor_k = np.where(mine[..., None], relaxed[:, None, :], floor[:, None, :])
        clear = (dmin >= floor_k) | ~mask[:, None, :]
        feasible = valid & clear.all(axis=2)
        feasible[:, 0] = False  # the caller found the goal bearing blocked
        # the committed edge's target jumping to about half a circle away, against the
        # turn being made: the fixed point of a turn of about half a circle changing way
        # round as the heading moves (see half_turn_hold_deg). That edge is lost for the
        # step, and the held heading (where it is clear) stands in for it, as for any
        # other lost edge, among the other candidates
        far = math.radians(prm.half_turn_hold_deg)
        if far < np.pi:
            jumped = hold_ok & (plan_k < k) & feasible[:, k_hold]
            c_plan = cand[idx, np.minimum(plan_k, k - 1)]
            to_plan = _wrap(c_plan - psi)
            jumped &= np.abs(_wrap(c_plan - held)) > _JUMP
            jumped &= np.abs(to_plan) > far
            jumped &= np.sign(to_plan) * self._last_turn[rows] < 0
            feasible[idx[jumped], plan_k[jumped]] = False
        # then the leg to the goal from where the edge is left, against every intruder
        # but the edge's own (whose rounding the time estimate already counts): a
        # heading that leads into a second intruder's path is taken only if none is clear.
        # An edge of a straight intruder that is left before the horizon (at t_star, where
        # the leg clears that intruder: exactly, for a straight one) is two plans, each
        # estimated as it is judged: leave it at t_star, the leg from there checked against
        # the others; or fly it over the whole horizon, the leg from there checked against
        # all. The faster is its estimate: an edge whose intruder is already passed is not
        # "direct to the goal" (t_star) when that leg cuts another intruder, yet is judged
        # only on the leg from min_horizon_s on.
        is_own = owner[:, :, None] == np.arange(m)[None, None, :]  # (n, K, M)
        early = moving & is_edge[None, :] & (acc[idx[:, None], owner] == 0.0) & (t_star < horizon)
        p_h = p1 + vel_c * horizon[..., None]
        late = t_turn + horizon + np.sqrt(np.sum((g1 - p_h) ** 2, axis=-1)) / speed[:, None]
        plans = [(np.where(early, t_star, horizon), est, early)]
        if early.any():
            plans.append((horizon, np.where(early, late, est), np.zeros_like(early)))
        scored = []
        for t_lv, est_p, own_out in plans:
            r2, v2 = self._predict(r, v, acc, man, t_turn + t_lv, wave)
            p_leave = p1 + vel_c * t_lv[..., None]
            r2 = r2 - (p_leave - p[:, None, :])[:, :, None, :]
            leg = goal[:, None, :] - p_leave
            leg_len = np.sqrt(np.sum(leg * leg, axis=-1))
            vel_leg = speed[:, None, None] * leg / np.maximum(leg_len, 1e-9)[..., None]
            span_leg = np.minimum(leg_len / speed[:, None], prm.horizon_s)
            d_leg, _ = self._least_distance(
                r2, v2, acc, mask, vel_leg, span_leg, man, wave, t_turn + t_lv
            )
            # (a static intruder's own rounding is in the time estimate: its leg is from the
            # tangent point; a moving one's edge is left only where the leg clears it)
            own_static = is_own & (~moving | own_out)[..., None]
            # a leg that cuts into an intruder costs more the deeper it cuts (up to twice the
            # estimate through its centre): graded, so the choice does not flip on a graze
            enough = prm.leg_ratio * obs.safety_radius[rows]
            depth_j = np.clip(1.0 - d_leg / enough[:, None, None], 0.0, 1.0)
            depth_j = np.where(mask[:, None, :] & ~own_static, depth_j, 0.0)
            depth = depth_j.max(axis=2)
            # except a leg whose only deep trouble is one other static intruder: it goes round
            # that one, and the shorter tangent + arc + tangent from where the edge is left to
            # the goal is added to the estimate instead (exact for that intruder, zero at a
            # graze, so the choice does not flip); that cut is then not "deep" below. (Two or
            # more cut statics keep the penalty: their roundings interact, and adding each
            # one's separately underestimates a weave the turn rate may not allow.)
            still = mask & (np.sum(v * v, axis=-1) <= _MIN_SPEED**2)  # (n, M)
            cut_static = still[:, None, :] & ~own_static & (d_leg < ride[:, None, :])
            depth_mov = np.where(still[:, None, :], 0.0, depth_j).max(axis=2)
            cut_static &= ((cut_static.sum(axis=2) == 1) & (depth_mov <= 0.5))[..., None]
            # only among static and straight intruders: beside a turning one (whose prediction
            # is poor) committing to the exact rounding was seen to let it close in
            cut_static &= ~(acc != 0.0).any(axis=1)[:, None, None]
            if cut_static.any():
                round_j = maneuver_paths(
                    p_leave[:, :, None, :],
                    goal[:, None, None, :],
                    q[:, None, :, :],
                    ride[:, None, :],
                )
                extra = np.minimum(round_j.left_length, round_j.right_length) - leg_len[..., None]
                extra = np.where(cut_static, np.maximum(extra, 0.0), 0.0).sum(axis=2)
                rounded = cut_static.any(axis=2)
                est_p = np.where(rounded, est_p + extra / speed[:, None], est_p)
                depth = np.where(rounded, depth_mov, depth)
            scored.append((est_p * (1.0 + depth), depth))
        est, depth = scored[0]
        if len(scored) > 1:
            use_late = scored[1][0] < est
            est = np.where(use_late, scored[1][0], est)
            depth = np.where(use_late, scored[1][1], depth)
        # and a leg that runs deep into another intruder (below half of leg_ratio Rp) is
        # taken only when every feasible candidate's does (far from a graze: no flip-flop);
        # the committed plan's only once deep_margin deeper still, for its depth moves with
        # the heading flown, and a plan that sits on the threshold would be dropped and
        # re-taken on alternate steps
        deep = depth > np.where(mine, 0.5 + prm.deep_margin, 0.5)
        strict = feasible & ~deep
        feasible = np.where(strict.any(axis=1)[:, None], strict, feasible)

        # the held heading only stands in for a committed edge that is not feasible
        # (or, riding a turning intruder's edge, while it keeps the others' margin and is
        # no slower: that edge turns with its intruder, and re-taking it every step keeps
        # formation with the intruder instead of flying the plan the estimate is for)
        own_j = owner1[plan_e]
        own_turns = (acc[idx, own_j] != 0.0) & (dist[idx, own_j] <= prm.formation_ratio * rp)
        hold_free = own_turns & ((dmin[:, k_hold] >= floor) | ~mask).all(axis=1)
        est_mine = np.where(mine & ~is_hold[None, :], est, np.inf).min(1)
        hold_free &= est[:, k_hold] <= est_mine * (1.0 + prm.switch_ratio) + prm.switch_s
        feasible[:, k_hold] &= ~(feasible & mine & ~is_hold[None, :]).any(axis=1) | hold_free
        # (it then replaces the edge, whose estimate it ties)
        feasible &= ~(hold_free[:, None] & feasible[:, k_hold, None] & mine & ~is_hold[None, :])

        # hysteresis on the side of the goal bearing, and on the candidate within a side
        side_k = np.where(is_edge, np.sign(_wrap(cand - chi_g[:, None])), 0).astype(np.int8)
        committed = self._side[rows][:, None]
        penalty = (committed != 0) & (side_k == -committed)
        # (and between edges on the same side, another intruder's too: a hand-over from a
        # feasible committed edge is taken once it is clearly faster, not when two
        # estimates cross, for a leg's depth moves them with the heading and the two were
        # taken in turn, every few steps, random-s2-0131)
        penalty |= (plan_k[:, None] > 0) & is_edge[None, :] & ~mine
        # (the count capped, so the margin stays finite: 0 * inf would be NaN)
        grow = prm.reversal_growth ** np.minimum(self._reversals[rows], 50.0)[:, None]
        cost = np.where(penalty, est * (1.0 + prm.switch_ratio * grow) + prm.switch_s * grow, est)
        cost = np.where(feasible, cost, np.inf)
        if self._in_rollout:
            # (a rollout's law: the banned side's candidates only where no other is feasible)
            ban = self._banned[rows][:, None]
            barred = np.where((ban != 0) & (side_k == ban), np.inf, cost)
            open_k = np.asarray(np.isfinite(barred).any(axis=1), dtype=bool)
            cost = np.where(open_k[:, None], barred, cost)
        best = np.argmin(cost, axis=1)
        idx = np.arange(n)
        found = np.isfinite(cost[idx, best])
        if not self._in_rollout and prm.rollout_dt_s > 0.0:
            best = self._arbitrate(obs, rows, best, cost, side_k, found)

        # recovery: inside a protected circle, or no feasible heading: of a fan of
        # headings (and the candidates), the one whose manoeuvre keeps the largest least
        # distance to every intruder over the recovery horizon (which, inside, makes the
        # separation grow fastest); ties go to the heading nearest the goal bearing
        ratio = np.where(mask, dist / obs.safety_radius[rows][:, None], np.inf)
        inside = ratio.min(axis=1) < 1.0
        # no feasible candidate, but an edge still keeps about Rp (riding the circle a
        # hair inside the riding radius, say): fly that edge
        least = np.where(mask[:, None, :], dmin, np.inf).min(axis=2)
        least = np.where(valid & is_edge, least, -np.inf)
        fallback = np.argmax(least, axis=1)
        near = ~found & (least[idx, fallback] >= prm.recovery_ratio * obs.safety_radius[rows])
        # (not out of a recovery: an edge that grazes Rp, taken back the step it clears
        # and dropped the next, turned u both ways within half a second, random-s2-0156)
        near &= plan_k != -1
        best = np.where(near, fallback, best)
        lost = inside | (~found & ~near)
        target = cand[idx, best]
        nxt = shift[idx, best]
        if lost.any():
            sel = np.flatnonzero(lost)
            fan = psi[sel, None] + np.linspace(-np.pi, np.pi, _FAN, endpoint=False)[None, :]
            prev = self._target[rows[sel]][:, None]
            heads = np.concatenate([fan, cand[sel], prev], axis=1)
            ok_h = np.concatenate(
                [np.ones((sel.size, _FAN), bool), valid[sel], np.isfinite(prev)], axis=1
            )
            heads = np.where(np.isfinite(heads), heads, 0.0)
            keep = self._least_bad(
                p[sel],
                psi[sel],
                speed[sel],
                cmax[sel],
                r[sel],
                v[sel],
                acc[sel],
                man[sel],
                wave.take(sel),
                mask[sel],
                heads,
                ok_h,
                chi_g[sel],
                obs.safety_radius[rows][sel] * prm.recovery_ratio,
                obs.safety_radius[rows][sel] * prm.recovery_hold,
            )
            target[sel] = heads[np.arange(sel.size), keep]
            nxt[sel] = 0.0
            best[sel] = -1
        side = np.where(best > 0, side_k[idx, np.maximum(best, 0)], 0).astype(np.int8)
        # (the held heading stands in for the committed edge, and is as slowly passed)
        b_e = np.where(best == k_hold, plan_e, best)
        on_slow = (best >= 1) & (best <= k_hold) & (b_e < k_hold)
        on_slow &= slow[idx, np.clip(b_e - 1, 0, base.size - 1)] if base.size else False
        best = np.where(best == k_hold, plan_k, best)
        return target, nxt, best, side, on_slow

    def _arbitrate(
        self,
        obs: Observation,
        rows: NDArray[np.int64],
        best: NDArray[np.int64],
        cost: FloatArray,
        side_k: NDArray[np.int8],
        found: NDArray[np.bool_],
    ) -> NDArray[np.int64]:
        """The plan's choice, unless it reverses the committed side and a rollout refuses.

        A reversal on time alone (the committed side still has a feasible
        candidate) is flown forward both ways (:meth:`_rollouts`); where keeping the
        side arrives ``rollout_margin_s`` sooner, or within that of the reversal
        with fewer sign changes of u, the committed side's best candidate is taken
        instead, and the reversal stays refused for ``rollout_hold_s``.
        """
        prm = self.params
        idx = np.arange(rows.size)
        committed = self._side[rows].astype(np.int64)
        reverse = found & (committed != 0) & (side_k[idx, best] == -committed)
        kept = np.where(side_k == committed[:, None], cost, np.inf)
        keep_best = np.argmin(kept, axis=1)
        reverse &= np.isfinite(kept[idx, keep_best])
        held = reverse & (self._refused_until[rows] > obs.t)
        best = np.where(held, keep_best, best)
        ask = np.flatnonzero(reverse & ~held)
        margin = prm.rollout_margin_s
        if ask.size:
            g = rows[ask]
            side = committed[ask]
            times, flips = self._rollouts(
                obs, np.concatenate([g, g]), np.concatenate([-side, side]).astype(np.int8),
                decided=margin,
            )  # fmt: skip
            t_keep, t_reverse = times[: ask.size], times[ask.size :]
            n_keep, n_reverse = flips[: ask.size], flips[ask.size :]
            keep = t_keep < t_reverse - margin
            # (a near tie, both arriving: the flight that turns u round fewer times; the
            # plan's own choice where they make as many)
            tie = ~keep & ~(t_reverse < t_keep - margin) & np.isfinite(t_keep + t_reverse)
            keep |= tie & (n_keep < n_reverse)
            best[ask[keep]] = keep_best[ask[keep]]
            self._refused_until[g[keep]] = obs.t + prm.rollout_hold_s
        return best

    def _rollouts(
        self,
        obs: Observation,
        rows: NDArray[np.int64],
        banned: NDArray[np.int8],
        decided: float | None = None,
    ) -> tuple[FloatArray, NDArray[np.int64]]:
        """Time to the goal from now of this law flown from ``rows`` with a side banned.

        A law with these parameters (rolling out nothing itself) is flown, one
        row per rollout, in steps of ``rollout_dt_s`` against this law's
        predictions of every intruder (:meth:`_predict` from now, the lateral
        acceleration from the predicted velocity's rate of turn), with the side
        ``banned`` (+1 left, -1 right of the goal bearing) barred until the
        rollout's law first has no side again (the current conflict is past).
        inf where it does not reach the goal within its span or comes within
        0.999 Rp of a predicted intruder; and the sign changes of u each makes,
        counted as the simulator counts them (from this law's last turn).

        With ``decided`` (s), the rows are pairs (row i and row i + half), and a
        flight still flying more than ``decided`` after its pair arrived is stopped
        and counted as never arriving: it would arrive later than that, which is
        all :meth:`_arbitrate` asks of it (the same choice, sooner).
        """
        prm = self.params
        g = rows.size
        self.rollouts += g
        dt = max(obs.dt, prm.rollout_dt_s)
        p = obs.position[rows].copy()
        psi = obs.heading[rows].copy()
        speed, cmax = obs.speed[rows], obs.max_turn_rate[rows]
        goal, rp = obs.goal[rows], obs.safety_radius[rows]
        mask = obs.intruder_mask[rows]
        dist_goal = np.sqrt(np.sum((goal - p) ** 2, axis=-1))
        span = np.minimum(prm.rollout_horizon_s, 3.0 * dist_goal / speed + 60.0)
        # the predictions, relative to where the ownship is now
        p0 = obs.position[rows]
        r0 = obs.intruder_position[rows] - p0[:, None, :]
        v0 = obs.intruder_velocity[rows]
        acc0, man0, wave0 = self._acc[rows], self._man_fast[rows], self._wave.take(rows)
        # (the world flown against: each intruder keeps its turn or weave for the whole
        # rollout, as it does in fact, not only over the plan's turn_horizon_s: an
        # intruder predicted straight after 120 s left a side free that its turn, in
        # fact kept, made slow, random-s3-0179)
        world = NearOptimal(
            replace(prm, turn_horizon_s=max(prm.turn_horizon_s, float(span.max()) + dt))
        )
        law = NearOptimal(prm)
        law._in_rollout = True
        law.reset(g)
        law._banned[:] = banned
        had_side = np.zeros(g, dtype=bool)
        active = np.ones(g, dtype=bool)
        arrival = np.full(g, np.inf)
        # (and the sign changes of u it makes, counted as the simulator counts them, from
        # the last turn made)
        last = self._last_turn[rows].astype(np.int8)
        flips = np.zeros(g, dtype=np.int64)
        h = 1e-3  # (s: the predicted velocity's rate of turn, by a forward difference)
        lag = np.array([0.0, h, dt])
        for k in range(math.ceil(float(span.max()) / dt)):
            tk = k * dt
            pos, vel = world._predict(
                r0, v0, acc0, man0, np.broadcast_to(tk + lag, (g, 3)), wave0
            )  # (g, 3, M, 2)
            turn = _wrap(
                np.arctan2(vel[:, 1, :, 1], vel[:, 1, :, 0])
                - np.arctan2(vel[:, 0, :, 1], vel[:, 0, :, 0])
            )
            v_now = np.sqrt(np.sum(vel[:, 0] ** 2, axis=-1))
            ob = Observation(
                t=float(obs.t + tk), dt=dt, position=p, heading=psi, speed=speed,
                max_turn_rate=cmax, goal=goal, safety_radius=rp,
                intruder_position=pos[:, 0] + p0[:, None, :],
                intruder_velocity=np.ascontiguousarray(vel[:, 0]),
                intruder_acceleration=np.where(v_now > _MIN_SPEED, turn / h * v_now, 0.0),
                intruder_mask=mask, active=active.copy(),
            )  # fmt: skip
            u = np.where(active, law.command(ob).turn_rate, 0.0)
            self.rollout_steps += int(np.count_nonzero(active))
            changed, last = sign_change_step(u, ZERO_RATE * cmax, last)
            flips += changed
            has_side = law._side != 0
            law._banned[had_side & ~has_side] = 0  # (the conflict is past)
            had_side |= has_side
            half = 0.5 * u * dt
            chord = speed * dt * np.sinc(half / np.pi)
            step = chord[:, None] * np.stack([np.cos(psi + half), np.sin(psi + half)], -1)
            p_end = p + step
            psi = psi + u * dt
            gap = pos[:, 2] + p0[:, None, :] - p_end[:, None, :]
            near = np.sqrt(np.sum(gap * gap, axis=-1))
            # (0.999 Rp: at the steps' ends only, and a step coarser than the guidance step
            # cuts a little inside the circles it rides)
            active &= ~(np.where(mask, near, np.inf).min(axis=1) < 0.999 * rp)
            # (the goal reached within the step: passed within half the step, or 30 m)
            to_goal = goal - p
            length = np.maximum(chord, 1e-9)
            along = np.sum(to_goal * step, axis=-1) / length
            off = np.sqrt(np.maximum(np.sum(to_goal * to_goal, axis=-1) - along**2, 0.0))
            there = active & (along >= 0.0) & (along <= length)
            there &= off < np.maximum(30.0, 0.5 * length)
            arrival[there] = tk + along[there] / speed[there]
            active &= ~there & (tk + dt < span)
            if decided is not None:  # (a flight whose pair arrived long enough ago)
                pair = np.roll(arrival, g // 2)
                active &= ~(tk + dt > pair + decided)
            p = np.where(active[:, None], p_end, p)
            if not active.any():
                break
        return arrival, flips

    def _least_bad(
        self,
        p: FloatArray,
        psi: FloatArray,
        speed: FloatArray,
        cmax: FloatArray,
        r: FloatArray,
        v: FloatArray,
        acc: FloatArray,
        man: NDArray[np.bool_],
        wave: _Wave,
        mask: NDArray[np.bool_],
        heads: FloatArray,
        ok: NDArray[np.bool_],
        chi_g: FloatArray,
        enough: FloatArray,
        hold: FloatArray,
    ) -> NDArray[np.int64]:
        """Index of the heading whose turn-then-straight keeps the largest least distance.

        The last heading of ``heads`` is the previous step's target: it is kept while
        its least distance is at least ``enough``, so a one-step loss of every
        feasible candidate does not throw the aircraft round, or within ``hold`` of
        the best, so two near-ties are not taken in turn.
        """
        t_turn, p1, vel = _turn_onto(p, psi, speed, cmax, heads)
        rel1, v1 = self._predict(r, v, acc, man, t_turn, wave)
        rel1 = rel1 - (p1 - p[:, None, :])[:, :, None, :]
        span = np.full(heads.shape, self.params.recovery_horizon_s)
        least, _ = self._least_distance(rel1, v1, acc, mask, vel, span, man, wave, t_turn)
        arc = self._arc_least(p, psi, speed, cmax, r, v, acc, man, heads, t_turn, wave, start=False)
        least = np.minimum(least, arc)
        score = np.where(mask[:, None, :], least, np.inf).min(axis=2)
        score = np.where(ok, score, -np.inf)
        # prefer the heading nearest the goal among those within 1 m of the best
        best = score.max(axis=1)
        top = score >= best[:, None] - 1.0
        off = np.where(top, np.abs(_wrap(heads - chi_g[:, None])), np.inf)
        pick = np.argmin(off, axis=1)
        last = heads.shape[1] - 1
        keep = score[:, last] >= np.minimum(enough, best - hold)
        return np.where(keep, last, pick)

    def _refine_turning(
        self,
        obs: Observation,
        rows: NDArray[np.int64],
        r: FloatArray,
        edges: FloatArray,
        edge_ok: NDArray[np.bool_],
        turning: NDArray[np.bool_],
        ride: FloatArray,
    ) -> tuple[FloatArray, NDArray[np.bool_]]:
        """Move a turning intruder's cone edges to where the exact least distance is ``ride``.

        Each edge is searched from the last step's (or the straight-line edge) by
        :meth:`_refine_edges`; one that cannot be bracketed within a quarter turn is
        dropped.
        """
        ee, mm, kk = np.nonzero(turning[:, :, None] & edge_ok)
        if ee.size == 0:
            return edges, edge_ok
        assert self._edges is not None
        warm = self._edges[rows][ee, mm, kk]
        start = np.where(np.isfinite(warm), warm, edges[ee, mm, kk])
        good, ok, clear_start = self._refine_edges(obs, rows, r, ride, ee, mm, kk, start)
        # started clear with nothing blocked nearby: the start is a clear heading, but no
        # edge to warm-start from next time (so it is searched afresh, not kept stale)
        keep_start = ~ok & clear_start
        edges = edges.copy()
        edge_ok = edge_ok.copy()
        edges[ee, mm, kk] = good
        edge_ok[ee, mm, kk] = ok | keep_start
        self._edges[rows[ee], mm, kk] = np.where(ok, good, np.nan)
        return edges, edge_ok

    def _refine_edges(
        self,
        obs: Observation,
        rows: NDArray[np.int64],
        r: FloatArray,
        ride: FloatArray,
        ee: NDArray[np.int64],
        mm: NDArray[np.int64],
        kk: NDArray[np.int64],
        start: FloatArray,
    ) -> tuple[FloatArray, NDArray[np.bool_], NDArray[np.bool_]]:
        """Edge ``kk`` of turning intruder ``mm`` of ``rows[ee]``, searched from ``start``.

        Steps outwards or inwards from ``start`` with doubling steps until the least
        distance (the heading flown from where the turn onto it ends, against the
        intruder's constant-turn prediction) brackets ``ride``, then Illinois regula
        falsi; the edge is the outer (clear) end of the bracket. Returns the edge
        (``start`` where not bracketed), whether it was bracketed, and whether
        ``start`` itself was clear.
        """
        speed = obs.speed[rows][ee]
        r0 = r[ee, mm]
        v0 = obs.intruder_velocity[rows][ee, mm]
        a0 = self._acc[rows][ee, mm]
        to_goal = obs.goal[rows][ee] - obs.position[rows][ee]
        straight = self._man_fast[rows][ee, mm]
        trust_s = min(self.params.manoeuvre_turn_s, self.params.turn_horizon_s)
        trust = np.where(straight, trust_s, self.params.turn_horizon_s)
        wave = self._wave.take(rows)
        wave = _Wave(wave.omega[ee, mm], wave.amp[ee, mm], wave.phase[ee, mm])
        weaves = wave.omega > 0.0
        span = np.sqrt(np.sum(to_goal**2, -1)) / speed
        span = np.minimum(span, np.where(straight | weaves, self.params.horizon_s, trust))
        need = ride[ee, mm]
        # left edges open to the left. (Known flaw, kept for now: that holds for the first
        # root of cone_edges; the second, which exists for an intruder faster than the
        # ownship, opens the other way, so its search goes the wrong way and the edge is
        # usually dropped. Searching it the right way, kk 0 and 3 to the left, found
        # those edges but made the 200-encounter suite worse (turning median 0.66 ->
        # 0.92 %): the plans along a faster turning intruder's edge are not yet costed
        # well enough to be offered.)
        out_dir = np.where(kk % 2 == 0, 1.0, -1.0)

        psi = obs.heading[rows][ee]
        cmax = obs.max_turn_rate[rows][ee]
        if self._refine is not None:  # compiled, the same bits (unless it declines)
            args = (speed, r0, v0, a0, straight, wave.omega, wave.amp, wave.phase, span, need)
            good = np.empty(ee.size)
            found = np.empty(ee.size, dtype=bool)
            clear_at = np.empty(ee.size, dtype=bool)
            done = self._refine(
                *[_owned(a) for a in (*args, out_dir, psi, cmax, start)],
                trust_s, self.params.turn_horizon_s, self.params.turning_iterations,
                _EDGE_TOL_M, good, found, clear_at,
            )  # fmt: skip
            if done:
                return good, found, clear_at
        p0 = np.zeros((ee.size, 2))

        def gap(heading: FloatArray, sel: NDArray[np.int64]) -> FloatArray:
            # the edges ``sel`` flown on ``heading`` from where the turn onto it ends, like
            # every candidate is judged (only the edges still being searched are evaluated)
            t_turn, p1, vel = _turn_onto(p0[sel], psi[sel], speed[sel], cmax[sel], heading[:, None])
            t1 = t_turn[:, 0]
            st = straight[sel]
            d_t = np.empty(sel.size)
            c = np.flatnonzero(~weaves[sel])
            if c.size:
                t_c = np.where(st[c], np.minimum(t1[c], trust_s), t1[c])
                model = Turn.from_state(r0[sel[c]], v0[sel[c]], a0[sel[c]])
                v1 = model.velocity(t_c)
                r1 = model.position(t_c) + v1 * (t1[c] - t_c)[:, None] - p1[c, 0]
                d_t[c], _ = _least_turn_then_straight(
                    r1, v1, model.accel, vel[c, 0], span[sel[c]], trust[sel[c]], st[c], self._fast
                )
            w = np.flatnonzero(weaves[sel])
            if w.size:
                ws = sel[w]
                tw = t1[w]
                r1, v1 = weave_state(
                    r0[ws], v0[ws], wave.amp[ws], wave.omega[ws], wave.phase[ws], tw,
                    compiled=self._fast,
                )  # fmt: skip
                d_t[w], _ = _least_weave_then_straight(
                    r1 - p1[w, 0],
                    v1,
                    _Wave(wave.omega[ws], wave.amp[ws], wave.phase[ws] + wave.omega[ws] * tw),
                    vel[w, 0],
                    span[ws],
                    self.params.turn_horizon_s,
                    self._fast,
                )
            return np.asarray(d_t - need[sel])

        every = np.arange(ee.size)
        f_start = gap(start, every)
        clear_start = f_start >= 0.0
        # bracket [blocked, clear], searched away from the start with doubling steps
        blocked = np.where(clear_start, np.nan, start)
        f_blocked = np.where(clear_start, np.nan, f_start)
        clear = np.where(clear_start, start, np.nan)
        f_clear = np.where(clear_start, f_start, np.nan)
        step = np.full(ee.size, 0.004)
        for _ in range(9):  # steps up to ~2 rad away
            sel = np.flatnonzero(~np.isfinite(blocked) | ~np.isfinite(clear))
            if sel.size == 0:
                break
            probe = start[sel] + np.where(clear_start[sel], -out_dir[sel], out_dir[sel]) * step[sel]
            f = gap(probe, sel)
            to_blocked = f < 0.0
            blocked[sel] = np.where(to_blocked, probe, blocked[sel])
            f_blocked[sel] = np.where(to_blocked, f, f_blocked[sel])
            clear[sel] = np.where(to_blocked, clear[sel], probe)
            f_clear[sel] = np.where(to_blocked, f_clear[sel], f)
            step[sel] *= 2.0
        ok = np.isfinite(blocked) & np.isfinite(clear)
        # Illinois regula falsi inside the bracket (superlinear, never leaves it), each
        # edge until its clear end is within _EDGE_TOL_M of the riding radius
        lo = np.where(ok, blocked, 0.0)
        f_lo = np.where(ok, f_blocked, -1.0)
        hi = np.where(ok, clear, 0.0)
        f_hi = np.where(ok, f_clear, 1.0)
        side_kept = np.zeros(ee.size, dtype=np.int8)
        for _ in range(self.params.turning_iterations):
            sel = np.flatnonzero(ok & (f_hi > _EDGE_TOL_M))
            if sel.size == 0:
                break
            den = f_hi[sel] - f_lo[sel]
            h_s, l_s = hi[sel], lo[sel]
            mid = np.where(
                den > 0.0, h_s - f_hi[sel] * (h_s - l_s) / np.where(den > 0, den, 1.0), h_s
            )
            fm = gap(mid, sel)
            up = fm >= 0.0
            kept = side_kept[sel]
            # halve the stale end's value when the same end is kept twice (Illinois)
            f_lo[sel] = np.where(up, np.where(kept == 1, 0.5 * f_lo[sel], f_lo[sel]), fm)
            f_hi[sel] = np.where(up, fm, np.where(kept == -1, 0.5 * f_hi[sel], f_hi[sel]))
            hi[sel] = np.where(up, mid, h_s)
            lo[sel] = np.where(up, l_s, mid)
            side_kept[sel] = np.where(up, 1, -1).astype(np.int8)
        return np.where(ok, hi, start), ok, clear_start
