"""The guidance-law Protocol, what a law observes, what it returns, and the registry.

A guidance law sees what a sensor would give it at the current instant and
nothing of the future: the ownship's state and goal, and for each intruder its
position, velocity and (where its motion model has one) its current lateral
acceleration. It works on a batch of ``E`` encounters with up to ``M``
intruders each (``intruder_mask`` marks the real ones), and returns a turn-rate
command for every encounter with ``|u| <= max_turn_rate``, never NaN.

Laws may keep state between steps (hysteresis); :meth:`GuidanceLaw.reset`
starts a new batch.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, TypeVar, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from uavoid.errors import InputError
from uavoid.registry import build, registrar

__all__ = [
    "LAWS",
    "Command",
    "GuidanceLaw",
    "Observation",
    "make_law",
    "register_law",
]

FloatArray = NDArray[np.float64]

SIDE_NONE = 0
SIDE_LEFT = 1
SIDE_RIGHT = -1


@dataclass(frozen=True, eq=False)
class Observation:
    """What every law sees at one instant, for ``E`` encounters and up to ``M`` intruders.

    All SI; headings counter-clockwise from east; lateral acceleration positive left.

    Attributes
    ----------
    t : float
        Current time, s.
    dt : float
        Guidance step, s (the command is held over it).
    position : (E, 2)
        Ownship position, m.
    heading : (E,)
        Ownship heading psi, rad.
    speed : (E,)
        Ownship speed V, m/s.
    max_turn_rate : (E,)
        Turn-rate limit C, rad/s.
    goal : (E, 2)
        Goal point, m.
    safety_radius : (E,)
        Protected radius Rp, m.
    intruder_position, intruder_velocity : (E, M, 2)
        m and m/s; padding entries are zero.
    intruder_acceleration : (E, M)
        Current lateral acceleration, m/s^2, positive left (0 for none / unknown).
    intruder_mask : (E, M) bool
        True for a real intruder.
    active : (E,) bool
        False for encounters that have already finished (their command is ignored).
    """

    t: float
    dt: float
    position: FloatArray
    heading: FloatArray
    speed: FloatArray
    max_turn_rate: FloatArray
    goal: FloatArray
    safety_radius: FloatArray
    intruder_position: FloatArray
    intruder_velocity: FloatArray
    intruder_acceleration: FloatArray
    intruder_mask: NDArray[np.bool_]
    active: NDArray[np.bool_]

    @property
    def n_encounters(self) -> int:
        """E."""
        return int(self.position.shape[0])

    @property
    def n_intruders(self) -> int:
        """M, the padded number of intruders per encounter."""
        return int(self.intruder_position.shape[1])

    @property
    def velocity(self) -> FloatArray:
        """Ownship velocity (E, 2), m/s."""
        return self.speed[:, None] * np.stack([np.cos(self.heading), np.sin(self.heading)], axis=-1)


@dataclass(frozen=True, eq=False)
class Command:
    """A law's output for ``E`` encounters.

    Attributes
    ----------
    turn_rate : (E,)
        Commanded u, rad/s, positive left, ``|u| <= C``, finite.
    conflict : (E,) bool
        True where the law is manoeuvring against a predicted conflict.
    side : (E,) int8
        +1 left, -1 right, 0 none (no conflict or recovery).
    """

    turn_rate: FloatArray
    conflict: NDArray[np.bool_]
    side: NDArray[np.int8]


@runtime_checkable
class GuidanceLaw(Protocol):
    """A guidance law: a turn-rate command from an observation."""

    name: ClassVar[str]

    def reset(self, n_encounters: int) -> None:
        """Forget any state; the next :meth:`command` starts a batch of ``n_encounters``."""
        ...

    def command(self, obs: Observation) -> Command:
        """The command for every encounter of the batch at ``obs.t``."""
        ...


LAWS: dict[str, type] = {}
"""Registry of guidance-law classes by name."""


register_law = registrar(LAWS, "guidance law")
"""Class decorator registering a guidance law under ``name``."""


def make_law(name: str, **params: Any) -> GuidanceLaw:
    """Build a registered law by name with its parameters.

    Raises
    ------
    InputError
        If no law of that name is registered.
    """
    import uavoid.guidance  # noqa: F401  (registers the built-in laws)

    law: GuidanceLaw = build(LAWS, name, kind="guidance law", field="law", **params)
    return law


ZERO_RATE = 1e-9
"""Turn rates with ``|u| <= ZERO_RATE * C`` count as zero in the sign-change metric."""


def sign_change_step(
    u: FloatArray,
    zero_rate: FloatArray,
    last: NDArray[np.int8],
    active: NDArray[np.bool_] | None = None,
) -> tuple[NDArray[np.bool_], NDArray[np.int8]]:
    """One step of the count of sign changes of u (the simulator's metric).

    A change is between strictly positive and strictly negative commands,
    skipping zeros; ``|u| <= zero_rate`` (``ZERO_RATE * C``) and inactive rows
    count as zero. Returns where this step changes sign against ``last`` (the
    sign of the last non-zero command, 0 for none) and the new ``last``.
    """
    sign = np.sign(u).astype(np.int8)
    sign[np.abs(u) <= zero_rate] = 0
    if active is not None:
        sign[~active] = 0
    nonzero = sign != 0
    return nonzero & (last != 0) & (sign != last), np.where(nonzero, sign, last)


def goal_bearing(obs: Observation) -> FloatArray:
    """The bearing of each goal from the ownship, rad; its heading where it is on the goal."""
    d = obs.goal - obs.position
    on_goal = (d[:, 0] == 0.0) & (d[:, 1] == 0.0)
    return np.where(on_goal, obs.heading, np.arctan2(d[:, 1], d[:, 0]))


P = TypeVar("P")


def law_params(kind: Callable[..., P], params: P | None, overrides: Mapping[str, Any]) -> P:
    """A law's parameter set: ``params``, or one built of ``overrides`` (not both).

    An error names ``params`` for an unknown keyword or for both given; the
    parameter set itself checks the values.
    """
    if params is None:
        try:
            return kind(**overrides)
        except TypeError as exc:
            raise InputError(str(exc), field="params", value=sorted(overrides)) from None
    if overrides:
        raise InputError(
            "give either params or keyword overrides", field="params", value=sorted(overrides)
        )
    return params


def update_due(t: float, last: float, period: float) -> bool:
    """Whether a law updating every ``period`` s, last at ``last``, updates at ``t``.

    A relative tolerance of 1e-9 keeps steps that add up to the period (ten of
    0.1 s) from missing it by a rounding.
    """
    return t >= last + period - 1e-9 * max(1.0, abs(t))


def turn_side(u: FloatArray, manoeuvring: NDArray[np.bool_]) -> NDArray[np.int8]:
    """:attr:`Command.side` of commands ``u``: the way each turns where manoeuvring, else 0."""
    turning = np.where(u > 0.0, SIDE_LEFT, np.where(u < 0.0, SIDE_RIGHT, SIDE_NONE))
    return np.where(manoeuvring, turning, SIDE_NONE).astype(np.int8)


def saturate(u: FloatArray, limit: FloatArray) -> FloatArray:
    """Clip a command to ``[-limit, limit]`` and replace non-finite values by 0.

    This is the last line of defence every law applies to its output.
    """
    u = np.where(np.isfinite(u), u, 0.0)
    return np.minimum(np.maximum(u, -limit), limit)
