"""The batch simulator: ``E`` encounters stepped together under one guidance law.

Model
-----
Fixed step ``dt``; at ``t_k = k dt`` the law sees an
:class:`~uavoid.guidance.base.Observation` of every encounter (the current
intruder positions, velocities and lateral accelerations from their motion
models) and returns a turn rate, held over the step. The ownship is advanced
exactly: for a constant ``u`` it flies a circular arc,
``p += V h sinc(u h / 2) (cos, sin)(psi + u h / 2)``, ``psi += u h``.
Intruders are evaluated from their exact models at absolute time ``t``: all
encounters' intruders are flattened into few models (static; straight;
turning; and, for a model class with a ``concatenate`` class method, one per
``merge_key``), evaluated once per step, and scattered into ``(E, M)`` arrays
padded to the largest intruder count ``M`` with a mask.

An encounter is flown the same way, to the last bit, alone and in any batch:
intruders are only merged where merging changes no value, and the laws'
per-encounter arithmetic does not depend on the other encounters (the turning
least distance and the weave prediction size their grids per pair). So a
campaign's row is what the encounter gives on its own, and any encounter of a
campaign can be flown again alone, plotted and diagnosed.

Each encounter ends on its own and is then frozen, the loop running while any
is active:

- Arrival: in every step the closest approach to the goal along the exact arc
  is solved in closed form, ``tan(u tau) = u w_f / (V - u w_l)`` with ``w``
  the goal relative to the ownship in its forward/left axes. The encounter
  arrives when that distance is within ``goal_tolerance`` and the closest
  approach is reached inside the step (not at its end, where the ownship is
  still closing: then the next step decides). The arrival time is the instant
  of closest approach, so neither the tolerance nor ``dt`` biases it, and a
  step cannot jump over the tolerance disc.
- Time limit: whole steps are run; an encounter that has not arrived stops at
  the end of the first step at or after its ``max_time`` (arrived False),
  unless that last step ends within the tolerance still closing, which counts
  as arriving at the step end.

One ``dt`` per batch: scenarios with different ``dt`` raise an error unless
``dt=`` overrides them (simulate them in separate batches otherwise);
``max_time`` may differ per encounter.

The law's contract is checked at every step: for each active encounter the
turn rate must be finite and ``|u| <= C + 1e-12``; otherwise a
:class:`~uavoid.errors.UavoidError` names the law, the encounter and the time.
The law's wall time per call is measured with :func:`time.perf_counter_ns`.

See :mod:`uavoid.sim.result` for the metrics and how they are computed.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

import uavoid.guidance.baselines  # noqa: F401  (registers the "goal" law)
from uavoid.angles import wrap_pi
from uavoid.errors import InputError, UavoidError
from uavoid.guidance.base import (
    ZERO_RATE,
    Command,
    GuidanceLaw,
    Observation,
    make_law,
    sign_change_step,
)
from uavoid.motion.base import MotionModel, Static, Straight, Turn
from uavoid.scenario import Scenario, step_problem
from uavoid.sim.result import BatchResult

__all__ = ["simulate"]

FloatArray = NDArray[np.float64]

_GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0
_REFINE_ITERATIONS = 60


def simulate(
    scenarios: Scenario | Sequence[Scenario],
    law: GuidanceLaw | str = "paper",
    *,
    dt: float | None = None,
    max_time: float | None = None,
    record: bool = True,
) -> BatchResult:
    """Fly one or many encounters under a guidance law.

    Parameters
    ----------
    scenarios : Scenario or sequence of Scenario
        ``E`` encounters; a single scenario is the batch of one.
    law : GuidanceLaw or str
        A law object, or the name of a registered law (``"goal"``,
        ``"paper"``...) built with its default parameters. A law object is
        ``reset(E)`` first, so one object gives the same run every time.
    dt : float, optional
        Step in s, overriding the scenarios' (which must otherwise agree).
    max_time : float, optional
        Time limit in s for every encounter, overriding the scenarios'.
    record : bool
        Keep the time histories (True) or only the metrics (for large
        batches: the histories take ``~(12 + 3 M) * 8`` bytes per
        encounter-step).

    Returns
    -------
    BatchResult
        Always a batch; ``result[0]`` or ``result.single()`` for one encounter.

    Raises
    ------
    InputError
        For no scenarios, scenarios with different ``dt`` and no override, a
        ``dt`` or ``max_time`` that is not finite and positive, a ``dt`` longer
        than a ``max_time`` or more than ``MAX_STEPS`` steps of it, or an unknown
        law name.
    UavoidError
        If the law returns a command of the wrong shape, a non-finite turn
        rate or one beyond the turn-rate limit.

    Examples
    --------
    >>> from uavoid.io.scenario_file import load_scenario
    >>> run = simulate(load_scenario("paper-static-single"), "goal").single()
    >>> run.arrived, round(run.arrival_time_s, 6)  # straight at 337 ft/s: 60760 ft / V
    (True, 180.296736)
    >>> round(run.min_separation_m / 0.3048, 6)  # the obstacle is 500 ft off the path
    500.0
    """
    items: tuple[Scenario, ...] = (
        (scenarios,) if isinstance(scenarios, Scenario) else tuple(scenarios)
    )
    if not items:
        raise InputError("need at least one scenario", field="scenarios", value=0)
    for k, item in enumerate(items):
        if not isinstance(item, Scenario):
            raise InputError(
                "expected a Scenario", field=f"scenarios[{k}]", value=type(item).__name__
            )
    law_obj: GuidanceLaw = make_law(law) if isinstance(law, str) else law
    if not isinstance(law_obj, GuidanceLaw):
        raise InputError(
            "expected a guidance law (reset, command) or a law name",
            field="law",
            value=type(law).__name__,
        )
    if not isinstance(record, bool | np.bool_):
        raise InputError("must be True or False", field="record", value=record)
    step = _common_dt(items, dt)
    if max_time is None:
        limits = np.array([s.max_time for s in items])
    else:
        limits = np.full(len(items), _positive(max_time, "max_time"))
    for limit in (float(limits.min()), float(limits.max())):
        problem = step_problem(step, limit)
        if problem is not None:
            raise InputError(problem, field="dt", value=step)
    return _Run(items, law_obj, step, limits, record).run()


def _positive(value: Any, name: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError("must be a number", field=name, value=value) from None
    if not (np.isfinite(number) and number > 0.0):
        raise InputError("must be finite and positive", field=name, value=value)
    return number


def _common_dt(items: Sequence[Scenario], dt: float | None) -> float:
    if dt is not None:
        return _positive(dt, "dt")
    steps = {s.dt for s in items}
    if len(steps) > 1:
        first = items[0]
        other = next(s for s in items if s.dt != first.dt)
        raise InputError(
            f"the scenarios have different steps ({first.dt!r} s in {first.name!r}, "
            f"{other.dt!r} s in {other.name!r}): pass dt= or simulate them separately",
            field="dt",
            value=sorted(steps),
        )
    return items[0].dt


# --------------------------------------------------------------------------- kinematics


def _arc(p: FloatArray, psi: FloatArray, v: FloatArray, u: FloatArray, h: Any) -> FloatArray:
    """Position after ``h`` s of a constant turn: the exact chord form, shape ``(..., 2)``.

    ``p + V h sinc(u h / 2) (cos, sin)(psi + u h / 2)``, exact and without
    cancellation as ``u -> 0``.
    """
    half = 0.5 * u * h
    nonzero = half != 0.0
    if nonzero.all():
        ratio = np.sin(half) / half
    else:
        ratio = np.ones(np.shape(half))
        if nonzero.any():
            ratio[nonzero] = np.sin(half[nonzero]) / half[nonzero]
    chord = v * h * ratio
    mid = psi + half
    out = np.empty((*chord.shape, 2))
    np.multiply(chord, np.cos(mid), out=out[..., 0])
    np.multiply(chord, np.sin(mid), out=out[..., 1])
    out += p
    return out


def _closest_to_goal(
    p: FloatArray, psi: FloatArray, v: FloatArray, u: FloatArray, h: float, goal: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Time in ``[0, h]`` of the closest approach to ``goal`` on the arc, and the distance.

    With ``w`` the goal in the ownship's forward/left axes, the distance is
    stationary where ``tan(u tau) = u w_f / (V - u w_l)``; its first root
    after 0 is the minimum of the circle, so the minimum over the step is at
    that root when it lies in the step, else at an end.
    """
    w = goal - p
    c, s = np.cos(psi), np.sin(psi)
    wf = w[:, 0] * c + w[:, 1] * s
    wl = -w[:, 0] * s + w[:, 1] * c
    den = v - u * wl
    pos = den > 0.0
    ratio = wf / np.where(pos, den, 1.0)
    z = u * ratio
    small = np.abs(z) < 1e-4
    atanc = np.where(small, 1.0 - z * z / 3.0, np.arctan(z) / np.where(small, 1.0, z))
    tau = ratio * atanc
    if not pos.all():  # the goal beyond the turn centre: |u w_l| >= V, so u is not small
        far = ~pos
        tau[far] = np.arctan2(u[far] * wf[far], den[far]) / u[far]
    # before the start: the next pass is a full turn later, within the step only if u h > 2 pi
    whole = np.abs(u) * h > np.pi
    if whole.any():
        back = whole & (tau < 0.0)
        tau[back] += 2.0 * np.pi / np.abs(u[back])
    tau = np.clip(tau, 0.0, h)
    d_tau = np.hypot(*(_arc(p, psi, v, u, tau) - goal).T)
    d_end = np.hypot(*(_arc(p, psi, v, u, h) - goal).T)
    d_start = np.hypot(w[:, 0], w[:, 1])
    best_tau, best_d = tau, d_tau
    start = d_start < best_d
    best_tau, best_d = np.where(start, 0.0, best_tau), np.where(start, d_start, best_d)
    end = d_end < best_d
    best_tau, best_d = np.where(end, h, best_tau), np.where(end, d_end, best_d)
    return best_tau, best_d


def _inside_fraction(
    r0: FloatArray, r1: FloatArray, radius: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Part ``[lo, hi]`` of ``[0, 1]`` where ``|r0 + s (r1 - r0)| < radius`` (lo == hi if none)."""
    d = r1 - r0
    a = d[..., 0] ** 2 + d[..., 1] ** 2
    b = 2.0 * (r0[..., 0] * d[..., 0] + r0[..., 1] * d[..., 1])
    c = r0[..., 0] ** 2 + r0[..., 1] ** 2 - radius**2
    disc = b * b - 4.0 * a * c
    moving = a > 0.0
    real = moving & (disc > 0.0)
    root = np.sqrt(np.where(real, disc, 0.0))
    q = -0.5 * (b + np.where(b >= 0.0, root, -root))
    ok = real & (q != 0.0)
    s1 = q / np.where(ok, a, 1.0)
    s2 = c / np.where(ok, q, 1.0)
    lo = np.clip(np.minimum(s1, s2), 0.0, 1.0)
    hi = np.clip(np.maximum(s1, s2), 0.0, 1.0)
    still = ~moving & (c < 0.0)
    lo = np.where(ok, lo, 0.0)
    hi = np.where(ok, np.maximum(hi, lo), np.where(still, 1.0, 0.0))
    return lo, hi


def _union_length(lo: FloatArray, hi: FloatArray) -> FloatArray:
    """Length of the union of the intervals ``[lo, hi]`` along the last axis."""
    if lo.shape[-1] == 1:
        return np.asarray((hi - lo)[..., 0])
    order = np.argsort(lo, axis=-1)
    lo = np.take_along_axis(lo, order, axis=-1)
    hi = np.take_along_axis(hi, order, axis=-1)
    reach = np.maximum.accumulate(hi, axis=-1)
    before = np.concatenate([np.zeros_like(reach[..., :1]), reach[..., :-1]], axis=-1)
    return np.asarray(np.sum(np.maximum(hi - np.maximum(lo, before), 0.0), axis=-1))


# --------------------------------------------------------------------------- traffic


@dataclass(frozen=True, eq=False)
class _StaticGroup:
    """Static intruders: constant arrays, nothing computed per step."""

    p0: FloatArray  # (n, 2)

    def position(self, t: Any) -> FloatArray:
        shape = np.broadcast_shapes(np.shape(t), self.p0.shape[:1])
        return np.broadcast_to(self.p0, (*shape, 2))

    def velocity(self, t: Any) -> FloatArray:
        shape = np.broadcast_shapes(np.shape(t), self.p0.shape[:1])
        return np.broadcast_to(np.zeros(2), (*shape, 2))

    def lateral_acceleration(self, t: Any) -> FloatArray:
        shape = np.broadcast_shapes(np.shape(t), self.p0.shape[:1])
        return np.broadcast_to(np.zeros(()), shape)


@dataclass(frozen=True, eq=False)
class _StraightGroup:
    """Constant-velocity intruders: ``p0 + v t``."""

    p0: FloatArray  # (n, 2)
    v: FloatArray  # (n, 2)

    def position(self, t: Any) -> FloatArray:
        return np.asarray(self.p0 + self.v * np.asarray(t, dtype=float)[..., None])

    def velocity(self, t: Any) -> FloatArray:
        shape = np.broadcast_shapes(np.shape(t), self.p0.shape[:1])
        return np.broadcast_to(self.v, (*shape, 2))

    def lateral_acceleration(self, t: Any) -> FloatArray:
        shape = np.broadcast_shapes(np.shape(t), self.p0.shape[:1])
        return np.broadcast_to(np.zeros(()), shape)


@dataclass(frozen=True, eq=False)
class _TurnGroup:
    """Constant-turn intruders, the closed form of :class:`~uavoid.motion.base.Turn`."""

    p0: FloatArray  # (n, 2)
    heading0: FloatArray
    speed: FloatArray
    rate: FloatArray  # a / V, rad/s
    accel: FloatArray

    def position(self, t: Any) -> FloatArray:
        return _arc(self.p0, self.heading0, self.speed, self.rate, np.asarray(t, dtype=float))

    def velocity(self, t: Any) -> FloatArray:
        psi = self.heading0 + self.rate * np.asarray(t, dtype=float)
        return np.stack([self.speed * np.cos(psi), self.speed * np.sin(psi)], axis=-1)

    def lateral_acceleration(self, t: Any) -> FloatArray:
        shape = np.broadcast_shapes(np.shape(t), self.accel.shape)
        return np.broadcast_to(self.accel, shape)


def _group(kind: Any, members: list[Any]) -> Any:
    """One evaluator for several one-intruder models of the same kind."""
    if kind == "static":
        return _StaticGroup(_freeze(np.concatenate([m.position0 for m in members])))
    if kind in ("straight", "turn"):
        p0 = np.concatenate([m.position0 for m in members])
        heading = np.concatenate([m.heading0 for m in members])
        speed = np.concatenate([m.speed for m in members])
        if kind == "straight":  # (every member's acceleration is 0: see _kind)
            v = speed[:, None] * np.stack([np.cos(heading), np.sin(heading)], axis=-1)
            return _StraightGroup(_freeze(p0), _freeze(v))
        accel = np.concatenate([m.accel for m in members])
        rate = np.concatenate([m.turn_rate for m in members])
        return _TurnGroup(p0, heading, speed, rate, _freeze(accel))
    if kind[0] == "merge":
        return kind[1].concatenate(members)
    return members[0]


def _kind(part: MotionModel, j: int) -> Any:
    """The key of the evaluator ``part`` joins.

    Only models that give every intruder the same values alone and merged share
    one: straight and turning intruders apart (the chord form of a turn is not
    ``p0 + v t`` to the last bit), and a model with a ``concatenate`` only with
    others of the same ``merge_key`` (a table-integrated model: the same step and
    breakpoints; a track: the same sample times). So an encounter is flown the same
    way alone and in any batch.
    """
    if type(part) is Static:
        return "static"
    if isinstance(part, Turn) and type(part) in (Turn, Straight):
        return "straight" if not np.any(part.accel) else "turn"
    if callable(getattr(type(part), "concatenate", None)):
        return ("merge", type(part), getattr(part, "merge_key", None))
    return ("single", j)


@dataclass(frozen=True, eq=False)
class _Traffic:
    """Every intruder of the batch, flattened into few evaluators, and their ``(E, M)`` slots.

    Intruders of the same kind (static; straight and turn; any class with a
    ``concatenate`` class method) are merged into one evaluator of many
    intruders; any other model is evaluated on its own.
    """

    groups: tuple[tuple[Any, int, int], ...]  # (evaluator, start, stop) in the flat order
    encounter: NDArray[np.intp]  # (N,) encounter of flat intruder j
    slot: NDArray[np.intp]  # (N,) flat index e * M + m into the padded arrays
    n_encounters: int
    width: int  # M
    dense: bool  # the flat order is exactly the padded order (no padding)

    @classmethod
    def build(cls, items: Sequence[Scenario]) -> _Traffic:
        width = max(len(s.intruders) for s in items)
        kinds: dict[Any, list[int]] = {}
        parts: list[MotionModel] = []
        enc: list[int] = []
        slot: list[int] = []
        for e, s in enumerate(items):
            for m, intruder in enumerate(s.intruders):
                j = len(parts)
                parts.append(intruder.motion)
                enc.append(e)
                slot.append(e * width + m)
                kinds.setdefault(_kind(intruder.motion, j), []).append(j)
        groups = []
        order: list[int] = []
        for kind, idx in kinds.items():
            groups.append(
                (_group(kind, [parts[j] for j in idx]), len(order), len(order) + len(idx))
            )
            order += idx
        encounter = np.array(enc, dtype=np.intp)[order] if order else np.zeros(0, np.intp)
        slots = np.array(slot, dtype=np.intp)[order] if order else np.zeros(0, np.intp)
        dense = len(slots) == len(items) * width and bool(np.all(slots == np.arange(len(slots))))
        return cls(tuple(groups), encounter, slots, len(items), width, dense)

    @property
    def n(self) -> int:
        return int(self.slot.size)

    def flat(self, method: str, t: Any, vector: bool) -> FloatArray:
        """``method`` of every intruder at ``t`` (scalar, ``(N,)`` or ``(k, N)``)."""
        tt = np.asarray(t, dtype=float)
        if len(self.groups) == 1:
            return np.asarray(getattr(self.groups[0][0], method)(tt))
        shape = np.broadcast_shapes(tt.shape, (self.n,))
        out = np.empty((*shape, 2) if vector else shape)
        for model, start, stop in self.groups:
            part = tt[..., start:stop] if tt.ndim else tt
            if vector:
                out[..., start:stop, :] = getattr(model, method)(part)
            else:
                out[..., start:stop] = getattr(model, method)(part)
        return out

    def pad(self, values: FloatArray, vector: bool) -> FloatArray:
        """Flat ``(N,)`` / ``(N, 2)`` values into ``(E, M)`` / ``(E, M, 2)``, padding zero."""
        shape = (self.n_encounters, self.width, 2) if vector else (self.n_encounters, self.width)
        if self.dense:
            out = values.reshape(shape)
            if out.flags.writeable:
                out.flags.writeable = False
            return out
        out = np.zeros(shape)
        out.reshape((-1, 2) if vector else (-1,))[self.slot] = values
        return _freeze(out)

    def state(self, t: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Padded positions, velocities, lateral accelerations at ``t`` (scalar or (N,))."""
        if self.n == 0:
            e, m = self.n_encounters, self.width
            z = _freeze(np.zeros((e, m, 2)))
            return z, z, _freeze(np.zeros((e, m)))
        pos = self.flat("position", t, True)
        vel = self.flat("velocity", t, True)
        acc = self.flat("lateral_acceleration", t, False)
        return self.pad(pos, True), self.pad(vel, True), self.pad(acc, False)


# --------------------------------------------------------------------------- the run


_Step = tuple[FloatArray, FloatArray, FloatArray, float, FloatArray]  # p, psi, u, t, h


class _Events:
    """Local minima of pairs' sampled distances, with the two steps around each to refine."""

    def __init__(self) -> None:
        self.chunks: list[dict[str, NDArray[Any]]] = []

    def add(
        self, which: NDArray[np.bool_], bound: FloatArray, before: _Step, after: _Step, width: int
    ) -> None:
        """Pairs ``which`` (E, M) have a local minimum between the steps ``before`` and ``after``.

        ``bound`` (E, M) is a lower bound of the distance over both steps (the
        sampled minimum less the relative motion in them).
        """
        e, m = np.nonzero(which)
        chunk: dict[str, NDArray[Any]] = {"pair": e * width + m, "bound": bound[e, m]}
        for seg, (p, psi, u, t, h) in enumerate((before, after)):
            chunk[f"p{seg}"] = p[e]
            chunk[f"psi{seg}"] = psi[e]
            chunk[f"u{seg}"] = u[e]
            chunk[f"t{seg}"] = np.full(e.size, t)
            chunk[f"h{seg}"] = h[e]
        self.chunks.append(chunk)

    def collect(self) -> dict[str, NDArray[Any]] | None:
        if not self.chunks:
            return None
        return {key: np.concatenate([c[key] for c in self.chunks]) for key in self.chunks[0]}


def _readonly(a: Any) -> Any:
    """A read-only copy (the arrays a law sees cannot be changed by it)."""
    return _freeze(np.array(a))


def _freeze(arr: Any) -> Any:
    """Mark a fresh array read-only, without a copy."""
    arr.flags.writeable = False
    return arr


class _Run:
    """One call of :func:`simulate`: the state arrays and the stepping loop."""

    def __init__(
        self,
        items: tuple[Scenario, ...],
        law: GuidanceLaw,
        dt: float,
        limits: FloatArray,
        record: bool,
    ) -> None:
        self.items = items
        self.law = law
        self.law_name = str(getattr(law, "name", type(law).__name__))
        self.dt = dt
        self.record = record
        n = len(items)
        self.E = n
        self.speed = _readonly([s.speed for s in items])
        self.limit_rate = _readonly([s.max_turn_rate for s in items])
        self.limit_check = self.limit_rate + 1e-12
        self.goal = _readonly(np.stack([s.goal for s in items]))
        self.tolerance = _readonly([s.goal_tolerance for s in items])
        self.radius = _readonly([s.safety_radius for s in items])
        self.start = np.stack([s.position for s in items])
        self.heading0 = np.array([s.heading for s in items])
        self.n_steps = np.maximum(np.ceil(limits / dt - 1e-9), 1).astype(np.int64)
        self.traffic = _Traffic.build(items)
        m = self.traffic.width
        mask = np.zeros(n * m, dtype=bool)
        mask[self.traffic.slot] = True
        self.mask = _readonly(mask.reshape(n, m))

    # ------------------------------------------------------------------ law call

    def _check(
        self, cmd: Command, t: float, active: NDArray[np.bool_], all_active: bool
    ) -> tuple[FloatArray, NDArray[np.bool_], NDArray[np.int8]]:
        """The command's arrays, after checking the law's contract for the active encounters."""
        name = self.law_name
        try:
            u = np.asarray(cmd.turn_rate, dtype=float)
            conflict = np.asarray(cmd.conflict, dtype=bool)
            side = np.asarray(cmd.side).astype(np.int8, copy=False)
        except (AttributeError, TypeError, ValueError) as err:
            raise UavoidError(f"guidance law {name!r} returned a bad command: {err}") from None
        for label, arr in (("turn_rate", u), ("conflict", conflict), ("side", side)):
            if arr.shape != (self.E,):
                raise UavoidError(
                    f"guidance law {name!r} returned {label} of shape {arr.shape} at t = {t!r} s "
                    f"for a batch of {self.E} encounters"
                )
        ok = np.abs(u) <= self.limit_check
        if not ok.all():
            bad = np.flatnonzero(~ok & active)
            if bad.size:
                e = int(bad[0])
                raise UavoidError(
                    f"guidance law {name!r} broke its contract at t = {t!r} s in encounter {e} "
                    f"({self.items[e].name!r}): turn rate {float(u[e])!r} rad/s is not finite "
                    f"or exceeds max_turn_rate = {float(self.limit_rate[e])!r} rad/s"
                )
        if not all_active:
            u = np.where(active, u, 0.0)
        return _freeze(u.copy() if u is cmd.turn_rate else u), conflict, side

    # ------------------------------------------------------------------ loop

    def run(self) -> BatchResult:
        E, dt, traffic = self.E, self.dt, self.traffic
        M = traffic.width
        V, C, goal, tol, Rp = self.speed, self.limit_rate, self.goal, self.tolerance, self.radius
        mask = self.mask
        reach2 = (V * dt + tol) ** 2  # the goal can be reached in a step only within this
        zero_rate = ZERO_RATE * C
        self.law.reset(E)

        p = _readonly(self.start)
        psi = _readonly(self.heading0)
        active = np.ones(E, dtype=bool)
        all_active = True
        arrived = np.zeros(E, dtype=bool)
        end_time = np.zeros(E)
        n_samples = np.ones(E, dtype=np.int64)
        violation = np.zeros(E)
        sign_changes = np.zeros(E, dtype=np.int64)
        last_sign = np.zeros(E, dtype=np.int8)
        variation = np.zeros(E)
        u_prev = np.zeros(E)

        ip, iv, ia = traffic.state(0.0)
        r = ip - p[:, None, :]
        d = np.sqrt(r[..., 0] ** 2 + r[..., 1] ** 2)
        best = np.where(mask, d, np.inf)  # sampled minimum per pair
        d_before = np.full_like(d, np.inf)  # the sample before d
        events = _Events()
        # the step before the current one (none before the start: zero length)
        prev: _Step = (p, psi, np.zeros(E), 0.0, np.zeros(E))
        chord_before = np.zeros_like(d)

        law_ns: list[int] = []
        n_active: list[int] = []
        hist: dict[str, list[Any]] = {k: [] for k in ("t", "p", "psi", "ip", "d")}
        cmds: dict[str, list[Any]] = {k: [] for k in ("u", "conflict", "side")}
        if self.record:
            for key, value in zip(hist, (np.zeros(E), p, psi, ip, d), strict=True):
                hist[key].append(value)

        k = 0
        while True:
            t = k * dt
            obs = Observation(
                t=t,
                dt=dt,
                position=p,
                heading=psi,
                speed=V,
                max_turn_rate=C,
                goal=goal,
                safety_radius=Rp,
                intruder_position=ip,
                intruder_velocity=iv,
                intruder_acceleration=ia,
                intruder_mask=mask,
                active=_freeze(active.copy()),
            )
            t0 = time.perf_counter_ns()
            cmd = self.law.command(obs)
            elapsed = time.perf_counter_ns() - t0
            u, conflict, side = self._check(cmd, t, active, all_active)
            law_ns.append(elapsed)
            n_active.append(E if all_active else int(np.count_nonzero(active)))

            # the exact arc over the step, then arrival within it
            h = np.full(E, dt)
            p_new = _arc(p, psi, V, u, dt)
            psi_new = psi + u * dt
            last = (k + 1) >= self.n_steps
            gx, gy = goal[:, 0] - p[:, 0], goal[:, 1] - p[:, 1]
            near = (gx * gx + gy * gy) <= reach2
            if not all_active:
                near &= active
            arriving = np.zeros(E, dtype=bool)
            if near.any():
                idx = np.flatnonzero(near)
                tau, dmin = _closest_to_goal(p[idx], psi[idx], V[idx], u[idx], dt, goal[idx])
                ok = (dmin <= tol[idx]) & ((tau < dt) | last[idx])
                idx, tau = idx[ok], tau[ok]
                if idx.size:
                    arriving[idx] = True
                    h[idx] = tau
                    p_new[idx] = _arc(p[idx], psi[idx], V[idx], u[idx], tau)
                    psi_new[idx] = psi[idx] + u[idx] * tau
            done = arriving | (last & active)
            any_arriving = bool(arriving.any())
            t_end = t + h
            ip, iv, ia = traffic.state(t_end[traffic.encounter] if any_arriving else (k + 1) * dt)
            p_old, psi_old = p, psi
            # (only the headings that left (-pi, pi]: wrapping is not exact, and one
            # encounter's wrap must not move another's heading by a rounding)
            over = np.abs(psi_new) > np.pi
            if over.any():
                psi_new = np.where(over, wrap_pi(psi_new), psi_new)
            if all_active:
                p, psi = _freeze(p_new), _freeze(psi_new)
            else:
                p = _freeze(np.where(active[:, None], p_new, p))
                psi = _freeze(np.where(active, psi_new, psi))

            # separation: sampled minimum, local minima to refine, time in violation
            r_old, d_old = r, d
            r = ip - p[:, None, :]
            d = np.sqrt(r[..., 0] ** 2 + r[..., 1] ** 2)
            live = mask if all_active else mask & active[:, None]
            np.minimum(best, d, out=best, where=live)
            step_move = r - r_old
            chord = np.sqrt(step_move[..., 0] ** 2 + step_move[..., 1] ** 2)
            turning_point = live & (d_old < d_before) & (d >= d_old)
            current: _Step = (p_old, psi_old, u, t, h)
            if turning_point.any():
                events.add(turning_point, d_old - chord_before - chord, prev, current, M)
            if done.any():
                ending = live & done[:, None] & (d < d_old)
                if ending.any():
                    events.add(ending, d - chord, current, current, M)
            d_before, chord_before, prev = d_old, chord, current
            close = live & (d + d_old - chord < 2.0 * Rp[:, None])
            if close.any():
                rows = np.flatnonzero(close.any(axis=1))
                lo, hi = _inside_fraction(r_old[rows], r[rows], Rp[rows, None])
                keep = close[rows]
                frac = _union_length(np.where(keep, lo, 0.0), np.where(keep, hi, 0.0))
                violation[rows] += frac * h[rows]

            # turn-rate metrics
            changed, last_sign = sign_change_step(
                u, zero_rate, last_sign, None if all_active else active
            )
            sign_changes += changed
            if k > 0:
                change = np.abs(u - u_prev)
                variation += change if all_active else np.where(active, change, 0.0)
            u_prev = u if all_active else np.where(active, u, u_prev)

            if self.record:
                cmds["u"].append(u)
                cmds["conflict"].append(conflict.copy())  # the law may reuse its buffers
                cmds["side"].append(side.copy())
                for key, value in zip(hist, (t_end, p, psi, ip, d), strict=True):
                    hist[key].append(value)

            n_samples += active
            k += 1
            if done.any():
                end_time = np.where(done, t_end, end_time)
                arrived |= arriving
                active = active & ~done
                all_active = False
                if not active.any():
                    break

        pair_min = self._refine(best, events)
        return self._result(
            arrived=arrived,
            end_time=end_time,
            n_samples=n_samples,
            pair_min=pair_min,
            violation=violation,
            sign_changes=sign_changes,
            variation=variation,
            law_ns=np.array(law_ns, dtype=np.int64),
            n_active=np.array(n_active, dtype=np.int64),
            hist=hist,
            cmds=cmds,
        )

    # ------------------------------------------------------------------ minimum separation

    def _refine(self, best: FloatArray, events: _Events) -> FloatArray:
        """The continuous minimum of each pair: its sampled minimum and its refined local minima.

        Every local minimum of a pair's sampled distance (and a final sample
        still closing) is refined over the two steps around it by a
        golden-section search of the squared distance, the ownship on its
        exact arc and the intruder on its exact model; the distance is taken
        unimodal within a step (steps short against the encounter). Local
        minima that cannot beat the pair's sampled minimum (their sample less
        the relative motion of both steps is above it) are skipped.
        Returns ``(E, M)``, inf for padding.
        """
        out = best.copy()
        traffic = self.traffic
        ev = events.collect()
        if ev is None or traffic.n == 0:
            return out
        flat_best = out.reshape(-1)
        useful = ev["bound"] < flat_best[ev["pair"]]
        if not useful.any():
            return out
        ev = {key: value[useful] for key, value in ev.items()}
        # flat intruder index of each pair, and a rank so that one intruder's events do not
        # collide: rows (2 * rank + segment, intruder)
        where = np.full(self.E * traffic.width, -1, dtype=np.intp)
        where[traffic.slot] = np.arange(traffic.n)
        j = where[ev["pair"]]
        order = np.argsort(j, kind="stable")
        j_sorted = j[order]
        first = np.searchsorted(j_sorted, j_sorted, side="left")
        rank = np.empty_like(j)
        rank[order] = np.arange(j.size) - first
        rows = 2 * int(rank.max() + 1)
        n = traffic.n
        v = np.broadcast_to(self.speed[traffic.encounter], (rows, n))
        p0 = np.zeros((rows, n, 2))
        psi0, u0, t0, length = (np.zeros((rows, n)) for _ in range(4))
        for seg in (0, 1):
            row = 2 * rank + seg
            p0[row, j] = ev[f"p{seg}"]
            psi0[row, j] = ev[f"psi{seg}"]
            u0[row, j] = ev[f"u{seg}"]
            t0[row, j] = ev[f"t{seg}"]
            length[row, j] = ev[f"h{seg}"]

        def f(tau: FloatArray) -> FloatArray:
            own = _arc(p0, psi0, v, u0, tau)
            rel = traffic.flat("position", t0 + tau, True) - own
            return np.asarray(rel[..., 0] ** 2 + rel[..., 1] ** 2)

        a = np.zeros_like(length)
        b = length.copy()
        c = b - _GOLDEN * (b - a)
        e = a + _GOLDEN * (b - a)
        fc, fe = f(c), f(e)
        lowest = np.minimum(fc, fe)
        for _ in range(_REFINE_ITERATIONS):
            left = fc < fe
            b = np.where(left, e, b)
            a = np.where(left, a, c)
            x = np.where(left, b - _GOLDEN * (b - a), a + _GOLDEN * (b - a))
            fx = f(x)
            lowest = np.minimum(lowest, fx)
            # left: the interval is now [a, e], c its upper point; else [c, b], e its lower
            e, fe, c, fc = (
                np.where(left, c, x),
                np.where(left, fc, fx),
                np.where(left, x, e),
                np.where(left, fx, fe),
            )
        found = np.sqrt(np.minimum(lowest[2 * rank, j], lowest[2 * rank + 1, j]))
        np.minimum.at(flat_best, ev["pair"], found)
        return out

    # ------------------------------------------------------------------ result

    def _result(self, **r: Any) -> BatchResult:
        items, E = self.items, self.E
        M = self.traffic.width
        arrived = r["arrived"]
        end_time = r["end_time"]
        pair_min = r["pair_min"]
        pair_min = np.where(self.mask, pair_min, np.inf)
        min_sep = pair_min.min(axis=1) if M else np.full(E, np.inf)
        straight = np.hypot(*(self.goal - self.start).T) / self.speed
        arrival = np.where(arrived, end_time, np.nan)
        law_ns, n_active = r["law_ns"], r["n_active"]
        per = law_ns / np.maximum(n_active, 1) / 1e3  # us per encounter-step
        steps = r["n_samples"] - 1
        medians = {int(n): float(np.median(per[:n])) if n else np.nan for n in np.unique(steps)}
        decision = np.array([medians[int(n)] for n in steps])

        hist, cmds = r["hist"], r["cmds"]
        K = int(r["n_samples"].max())
        if self.record:
            t_h = np.stack(hist["t"])
            p_h = np.stack(hist["p"])
            psi_h = np.stack(hist["psi"])
            ip_h = np.stack(hist["ip"])
            d_h = np.stack(hist["d"])
            nan_row = np.full((1, E), np.nan)
            u_h = np.concatenate([np.stack(cmds["u"]), nan_row])
            c_h = np.concatenate([np.stack(cmds["conflict"]), np.zeros((1, E), bool)])
            s_h = np.concatenate([np.stack(cmds["side"]), np.zeros((1, E), np.int8)])
            dec_h = np.concatenate([np.broadcast_to(per[:, None], (K - 1, E)), nan_row])
            # each encounter: rows past its end repeat its final sample; its last row has
            # no command
            rows = np.arange(K)[:, None]
            last_row = (r["n_samples"] - 1)[None, :]
            after = rows > last_row
            if after.any():
                final = np.take_along_axis
                idx = np.minimum(rows, last_row)
                t_h = final(t_h, idx, axis=0)
                p_h = final(p_h, idx[..., None], axis=0)
                psi_h = final(psi_h, idx, axis=0)
                ip_h = final(ip_h, idx[..., None, None], axis=0)
                d_h = final(d_h, idx[..., None], axis=0)
            stop = rows >= last_row
            u_h = np.where(stop, np.nan, u_h)
            c_h = np.where(stop, False, c_h)
            s_h = np.where(stop, 0, s_h).astype(np.int8)
            dec_h = np.where(stop, np.nan, dec_h)
            x_h, y_h = p_h[..., 0], p_h[..., 1]
            ix_h, iy_h = ip_h[..., 0], ip_h[..., 1]
        else:
            empty = np.zeros((0, E))
            t_h = x_h = y_h = psi_h = u_h = dec_h = empty
            c_h = np.zeros((0, E), bool)
            s_h = np.zeros((0, E), np.int8)
            ix_h = iy_h = d_h = np.zeros((0, E, M))
        return BatchResult(
            scenarios=tuple(s.name for s in items),
            law=self.law_name,
            dt=self.dt,
            safety_radius=np.array(self.radius),
            display_units=tuple(s.display_units for s in items),
            intruder_names=tuple(tuple(i.name for i in s.intruders) for s in items),
            intruder_mask=np.array(self.mask),
            arrived=arrived,
            arrival_time_s=arrival,
            end_time_s=end_time,
            path_length_m=self.speed * end_time,
            min_separation_m=min_sep,
            intruder_min_separation_m=pair_min,
            min_separation_ratio=min_sep / self.radius,
            time_in_violation_s=r["violation"],
            time_over_straight_s=arrival - straight,
            turn_rate_sign_changes=r["sign_changes"],
            turn_rate_total_variation=r["variation"],
            decision_time_median_us=decision,
            step_law_time_ns=law_ns,
            step_active=n_active,
            recorded=self.record,
            n_samples=r["n_samples"],
            t=t_h,
            x=np.ascontiguousarray(x_h),
            y=np.ascontiguousarray(y_h),
            psi=psi_h,
            u=u_h,
            conflict=c_h,
            side=s_h,
            decision_time_us=dec_h,
            intruder_x=np.ascontiguousarray(ix_h),
            intruder_y=np.ascontiguousarray(iy_h),
            intruder_distance=d_h,
        )
