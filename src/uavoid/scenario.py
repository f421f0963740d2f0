"""The encounter scenario: one ownship, its goal, a safety radius and its intruders.

A :class:`Scenario` is all SI and in the library's frame. Files speak units and
aviation conventions; :mod:`uavoid.io.scenario_file` converts them at the edge.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uavoid.errors import ScenarioError
from uavoid.motion.base import Composite, MotionModel

__all__ = ["Intruder", "Scenario"]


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
