"""The encounter scenario: one ownship, its goal, a safety radius and its intruders.

A :class:`Scenario` is all SI and in the library's frame. Files speak units and
aviation conventions; :mod:`uavoid.io.scenario_file` converts them at the edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uavoid.errors import ScenarioError
from uavoid.motion.base import Composite, MotionModel

__all__ = [
    "MAX_LENGTH",
    "MAX_SPEED",
    "MAX_STEPS",
    "MIN_SAFETY_RADIUS",
    "MIN_TURN_RATE",
    "Intruder",
    "Scenario",
]

MAX_STEPS = 10_000_000
"""Most steps of one encounter (``max_time / dt``): 11.6 days at 0.1 s."""
MAX_LENGTH = 1e8
"""m: the largest coordinate, radius or tolerance of a scenario (2.5 times round the
Earth; far beyond any encounter, and far below where a square overflows)."""
MAX_SPEED = 1e4
"""m/s: the largest speed of the ownship or an intruder at the start (Mach 30)."""
MIN_TURN_RATE = 1e-4
"""rad/s: the smallest turn-rate limit C, a full turn in 17 h (0.0057 deg/s). Slower,
the law's predictions at the end of a turn reach days ahead and a run takes hours."""
MIN_SAFETY_RADIUS = 1e-3
"""m: the smallest protected radius Rp, a millimetre. The laws allow micrometres for
rounding (``near-optimal`` keeps ``Rp - 1e-6 m`` when it must): at Rp = 1e-6 m
it flew straight through the paper's crossing intruder, and the numerical
optimum squares Rp (1e-300 ft underflowed and no start verified)."""


@dataclass(frozen=True, eq=False)
class Intruder:
    """One intruder: a name, its motion model (``n == 1``) and the spec it came from.

    ``spec`` is the intruder's table as written in the scenario file (or an
    equivalent mapping), kept for reports, hashing and round trips.
    """

    name: str
    motion: MotionModel
    spec: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.motion.n != 1:
            raise ScenarioError(
                "an intruder's motion model must describe exactly one aircraft",
                field=f"intruders.{self.name}.motion",
                value=self.motion.n,
            )


@dataclass(frozen=True, eq=False)
class Scenario:
    """One encounter, SI units, library frame (x east, y north, psi ccw from east).

    Attributes
    ----------
    name, description : str
    display_units : str
        "m", "ft" or "nmi": the length unit of plots and reports.
    dt : float
        Guidance and simulation step, s.
    max_time : float
        Time limit of a run, s.
    position : (2,) ndarray
        Ownship start, m.
    heading : float
        Ownship start heading psi, rad.
    speed : float
        Ownship speed V, m/s.
    max_turn_rate : float
        Turn-rate limit C, rad/s.
    goal : (2,) ndarray
        Goal point, m.
    goal_tolerance : float
        Radius around the goal that counts as arrived, m.
    safety_radius : float
        Protected radius Rp, m.
    intruders : tuple of Intruder
    source : str or None
        The file the scenario was read from, if any.
    content : dict
        The scenario as a plain mapping (the parsed TOML for a file); its
        canonical JSON is what :meth:`content_hash` hashes.

    Raises
    ------
    ScenarioError
        On construction, naming the attribute (``speed``,
        ``intruders[0].position``...) and the value, for: an empty name;
        ``display_units`` not one of m, ft, nmi; a ``dt``, ``max_time``,
        ``speed``, ``max_turn_rate``, ``goal_tolerance`` or ``safety_radius``
        that is not finite and positive; ``max_turn_rate`` below
        :data:`MIN_TURN_RATE`; ``safety_radius`` below :data:`MIN_SAFETY_RADIUS`;
        ``dt > max_time``; a position, goal or
        heading that is not finite; a goal within ``goal_tolerance`` of the
        start (the run would end at once); two intruders of the same name; an
        ownship that starts inside an intruder's protected circle (distance
        < ``safety_radius`` at t = 0); a goal inside the protected circle of a
        static intruder (it cannot be reached without a violation).
        Allowed: no intruders; a moving intruder that starts on the goal.
    """

    name: str
    description: str
    display_units: str
    dt: float
    max_time: float
    position: NDArray[np.float64]
    heading: float
    speed: float
    max_turn_rate: float
    goal: NDArray[np.float64]
    goal_tolerance: float
    safety_radius: float
    intruders: tuple[Intruder, ...]
    source: str | None = None
    content: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        _validate(self)

    @property
    def traffic(self) -> Composite:
        """All intruders as one motion model (``n = len(intruders)``)."""
        return Composite([i.motion for i in self.intruders])

    @property
    def turn_radius(self) -> float:
        """Ownship minimum turn radius V / C, m."""
        return self.speed / self.max_turn_rate

    def content_hash(self) -> str:
        """SHA-256 of the canonical JSON of :attr:`content` (the cache key of solutions)."""
        import hashlib
        import json

        text = json.dumps(self.content, sort_keys=True, separators=(",", ":"), default=str)
        return hashlib.sha256(text.encode()).hexdigest()


DISPLAY_UNITS = ("m", "ft", "nmi")
"""Allowed values of :attr:`Scenario.display_units`."""


def _point(value: Any, name: str) -> NDArray[np.float64]:
    arr = np.array(value, dtype=float)
    if arr.shape != (2,):
        raise ScenarioError("expected a point (east, north) in m", field=name, value=value)
    if not np.isfinite(arr).all():
        raise ScenarioError("must be finite", field=name, value=arr.tolist())
    if np.abs(arr).max() > MAX_LENGTH:
        raise ScenarioError(f"must be within {MAX_LENGTH:.0e} m", field=name, value=arr.tolist())
    arr.flags.writeable = False
    return arr


def step_problem(dt: float, max_time: float) -> str | None:
    """What is wrong with a step ``dt`` over ``max_time`` (longer, or over ``MAX_STEPS`` steps).

    None where nothing is. (The scenario's check, and :func:`uavoid.sim.simulate`'s of
    an override.)
    """
    if dt > max_time:
        return f"must not exceed max_time = {max_time:.6g} s"
    if max_time / dt > MAX_STEPS:
        return f"max_time / dt = {max_time / dt:.3g} steps, more than {MAX_STEPS:,}"
    return None


def _validate(s: Scenario) -> None:
    """Check a scenario and normalise its attributes (floats, read-only (2,) arrays, tuple)."""
    put = object.__setattr__
    if not isinstance(s.name, str) or not s.name.strip():
        raise ScenarioError("must be a non-empty string", field="name", value=s.name)
    if s.display_units not in DISPLAY_UNITS:
        raise ScenarioError(
            f"must be one of {', '.join(DISPLAY_UNITS)}",
            field="display_units",
            value=s.display_units,
        )
    for name in ("dt", "max_time", "speed", "max_turn_rate", "goal_tolerance", "safety_radius"):
        value = getattr(s, name)
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ScenarioError("must be a number", field=name, value=value) from None
        if not (math.isfinite(number) and number > 0.0):
            raise ScenarioError("must be finite and positive", field=name, value=value)
        put(s, name, number)
    if s.max_turn_rate < MIN_TURN_RATE:
        raise ScenarioError(
            f"must be at least {MIN_TURN_RATE:g} rad/s (a full turn in 17 h)",
            field="max_turn_rate",
            value=s.max_turn_rate,
        )
    if s.safety_radius < MIN_SAFETY_RADIUS:
        raise ScenarioError(
            f"must be at least {MIN_SAFETY_RADIUS:g} m (a millimetre)",
            field="safety_radius",
            value=s.safety_radius,
        )
    for name, top, unit in (
        ("speed", MAX_SPEED, "m/s"),
        ("goal_tolerance", MAX_LENGTH, "m"),
        ("safety_radius", MAX_LENGTH, "m"),
    ):
        if getattr(s, name) > top:
            raise ScenarioError(
                f"must be at most {top:.0e} {unit}", field=name, value=getattr(s, name)
            )
    problem = step_problem(s.dt, s.max_time)
    if problem is not None:
        raise ScenarioError(problem, field="dt", value=s.dt)
    heading = float(s.heading)
    if not math.isfinite(heading):
        raise ScenarioError("must be finite", field="heading", value=s.heading)
    put(s, "heading", heading)
    put(s, "position", _point(s.position, "position"))
    put(s, "goal", _point(s.goal, "goal"))
    put(s, "intruders", tuple(s.intruders))
    distance = float(np.hypot(*(s.goal - s.position)))
    if distance <= s.goal_tolerance:
        raise ScenarioError(
            f"the goal is {distance:.6g} m from the start, within goal_tolerance "
            f"= {s.goal_tolerance:.6g} m",
            field="goal",
            value=s.goal.tolist(),
        )
    seen: set[str] = set()
    for k, intruder in enumerate(s.intruders):
        if not isinstance(intruder, Intruder):
            raise ScenarioError(
                "expected an Intruder", field=f"intruders[{k}]", value=type(intruder).__name__
            )
        if intruder.name in seen:
            raise ScenarioError(
                "two intruders have this name", field=f"intruders[{k}].name", value=intruder.name
            )
        seen.add(intruder.name)
        # (finite and within MAX_LENGTH, as the ownship's points)
        start = _point(np.reshape(intruder.motion.position(0.0), 2), f"intruders[{k}].position")
        velocity = np.asarray(intruder.motion.velocity(0.0), dtype=float).reshape(2)
        start_speed = float(np.hypot(*velocity))
        if not start_speed <= MAX_SPEED:
            raise ScenarioError(
                f"must be at most {MAX_SPEED:.0e} m/s", field=f"intruders[{k}].speed",
                value=start_speed,
            )  # fmt: skip
        gap = float(np.hypot(*(start - s.position)))
        if not gap >= s.safety_radius:
            raise ScenarioError(
                f"the ownship starts inside this intruder's protected circle (distance {gap:.6g} m "
                f"< safety_radius = {s.safety_radius:.6g} m)",
                field=f"intruders[{k}].position",
                value=start.tolist(),
            )
        if getattr(intruder.motion, "name", None) == "static":
            gap = float(np.hypot(*(start - s.goal)))
            if gap < s.safety_radius:
                raise ScenarioError(
                    f"the goal is inside this static intruder's protected circle (distance "
                    f"{gap:.6g} m < safety_radius = {s.safety_radius:.6g} m)",
                    field=f"intruders[{k}].position",
                    value=start.tolist(),
                )
