"""The motion-model Protocol, its registry, and the closed-form models.

A motion model describes ``n`` intruders of one kind and gives their state at
any future time. Times broadcast against the intruder axis: ``t`` of shape
``()`` gives arrays of shape ``(n,)`` / ``(n, 2)``; ``t`` of shape ``(k, 1)``
gives ``(k, n)`` / ``(k, n, 2)``; ``t`` of shape ``(n,)`` or ``(k, n)`` gives
each intruder its own time. Time ``0`` is the instant the model was set up.

Signs are the library's: heading ``psi`` counter-clockwise from east, a
positive lateral acceleration turns left (``psidot = a / V``). The aviation
convention (positive = right turn) is converted at the edges only.

Scenario files: the ``from_config`` contract
--------------------------------------------
Every registered class has

``from_config(cfg, *, field, base_dir) -> model``
    builds a ONE-intruder model from the intruder's table of a scenario file,
    after the loader has removed the keys ``name`` and ``motion``. ``field``
    says where the table is ("intruders[2]") and prefixes every key in error
    messages; ``base_dir`` is the folder relative file names are read from
    (the scenario file's; the current directory if None).
``config_keys : dict[str, str]``
    every allowed key and its kind: a dimension of :mod:`uavoid.units`,
    ``"position"`` (``[east, north]`` lengths) or ``"path"`` (a CSV file).
``required_keys : frozenset[str]``
    the keys that must be present (the others have documented defaults).

The table speaks aviation: ``position = ["500 ft", "30380 ft"]`` (east,
north), ``course`` clockwise from north, ``speed``, and a positive
``lateral_acceleration`` (or ``amplitude``) is a RIGHT turn. Quantities are
read with :func:`uavoid.units.parse_quantity` (a bare number is SI). An
unknown or missing key, or a value the model rejects, raises
:class:`~uavoid.errors.ScenarioError` naming ``{field}.{key}`` and the value as
written; a bad unit raises :class:`~uavoid.errors.UnitError` naming it.
:func:`motion_from_config` looks the class up by its ``motion`` name.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Protocol, Self, cast, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.angles import course_to_heading
from uavoid.errors import InputError, ScenarioError
from uavoid.motion.config import config_errors, read_config
from uavoid.registry import registrar

__all__ = [
    "MOTION_MODELS",
    "Composite",
    "ConfigurableModel",
    "MotionModel",
    "Static",
    "Straight",
    "Turn",
    "as_positions",
    "as_values",
    "motion_from_config",
    "register_motion",
    "strictly_increasing_times",
]

FloatArray = NDArray[np.float64]


@runtime_checkable
class MotionModel(Protocol):
    """What every intruder motion model provides (``n`` intruders, SI units)."""

    name: ClassVar[str]

    @property
    def n(self) -> int:
        """Number of intruders described."""
        ...

    def position(self, t: ArrayLike) -> FloatArray:
        """Positions (east, north) in m, shape ``broadcast(t, (n,)).shape + (2,)``."""
        ...

    def velocity(self, t: ArrayLike) -> FloatArray:
        """Velocities (east, north) in m/s, same shape as :meth:`position`."""
        ...

    def heading(self, t: ArrayLike) -> FloatArray:
        """Heading psi in rad (ccw from east), shape ``broadcast(t, (n,)).shape``."""
        ...

    def lateral_acceleration(self, t: ArrayLike) -> FloatArray:
        """Lateral acceleration in m/s^2, positive left, shape as :meth:`heading`."""
        ...


class ConfigurableModel(Protocol):
    """The class side of a registered motion model: what a scenario loader uses."""

    name: str
    config_keys: dict[str, str]
    required_keys: frozenset[str]

    def from_config(
        self, cfg: Mapping[str, Any], *, field: str, base_dir: Path | None
    ) -> MotionModel:
        """Build a one-intruder model from a scenario file's intruder table."""
        ...


MOTION_MODELS: dict[str, type] = {}
"""Registry of motion-model classes by name (static, straight, turn, ...)."""


register_motion = registrar(MOTION_MODELS, "motion model")
"""Class decorator registering a motion model under ``name``."""


def as_values(
    value: ArrayLike,
    field: str,
    *,
    n: int | None = None,
    minimum: float | None = None,
    strictly: bool = False,
) -> FloatArray:
    """Validate a per-intruder value into a finite float array of shape ``(n,)``.

    Raises
    ------
    InputError
        Naming ``field`` if the value is not a number, not finite, of the wrong
        shape, or below ``minimum`` (``<=`` it when ``strictly``).
    """
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise InputError("must be a number", field=field, value=value) from None
    if arr.ndim != 1:
        raise InputError(f"expected a scalar or a 1-d array, got shape {arr.shape}", field=field)
    if n is not None:
        if arr.shape[0] == 1 and n != 1:
            arr = np.repeat(arr, n)
        elif arr.shape[0] != n:
            raise InputError(f"expected {n} values, got {arr.shape[0]}", field=field)
    bad = ~np.isfinite(arr)
    if bad.any():
        raise InputError("must be finite", field=field, value=float(arr[bad][0]))
    if minimum is not None:
        low = arr <= minimum if strictly else arr < minimum
        if low.any():
            rel = "greater than" if strictly else "at least"
            raise InputError(f"must be {rel} {minimum}", field=field, value=float(arr[low][0]))
    return arr


def as_positions(value: ArrayLike, field: str) -> FloatArray:
    """Validate positions into a finite float array of shape ``(n, 2)``."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise InputError(f"expected shape (n, 2), got {arr.shape}", field=field)
    bad = ~np.isfinite(arr)
    if bad.any():
        raise InputError("must be finite", field=field, value=float(arr[bad][0]))
    return arr


def strictly_increasing_times(times: ArrayLike, field: str, *, minimum: int = 1) -> FloatArray:
    """Validate sample times: finite, 1-d, strictly increasing, at least ``minimum`` of them.

    Raises
    ------
    InputError
        Naming ``field`` and the first offending value.
    """
    tk = as_values(times, field)
    if tk.size < minimum:
        raise InputError(f"needs at least {minimum} samples, got {tk.size}", field=field)
    bad = np.flatnonzero(np.diff(tk) <= 0.0)
    if bad.size:
        raise InputError(
            f"must be strictly increasing (sample {bad[0] + 1} is not after sample {bad[0]})",
            field=field,
            value=float(tk[bad[0] + 1]),
        )
    return tk


def motion_from_config(
    motion: str, cfg: Mapping[str, Any], *, field: str, base_dir: Path | None = None
) -> MotionModel:
    """Build a one-intruder model by its registered name from a scenario table.

    Parameters
    ----------
    motion : str
        A key of :data:`MOTION_MODELS` (the table's ``motion`` value).
    cfg : mapping
        The intruder's table without ``name`` and ``motion``.
    field : str
        Where the table is ("intruders[2]"), for error messages.
    base_dir : Path, optional
        Folder of relative file names.

    Raises
    ------
    ScenarioError
        For an unknown motion name (naming ``{field}.motion``) or a bad table.

    Examples
    --------
    >>> m = motion_from_config("straight", {"position": ["0 ft", "0 ft"], "course": "90 deg",
    ...                        "speed": "10 m/s"}, field="intruders[0]")
    >>> m.position(2.0).round(9) + 0.0
    array([[20.,  0.]])
    """
    if motion not in MOTION_MODELS:
        known = ", ".join(sorted(MOTION_MODELS))
        raise ScenarioError(
            f"unknown motion model (known: {known})", field=f"{field}.motion", value=motion
        )
    factory = cast("ConfigurableModel", MOTION_MODELS[motion])
    return factory.from_config(cfg, field=field, base_dir=base_dir)


def _time(t: ArrayLike, n: int) -> FloatArray:
    """Times broadcast against the intruder axis: shape ``broadcast(t, (n,))``."""
    tt = np.asarray(t, dtype=float)
    return np.broadcast_to(tt, np.broadcast_shapes(tt.shape, (n,)))


def _arc(heading: FloatArray, speed: FloatArray, rate: FloatArray, dt: FloatArray) -> FloatArray:
    """Displacement in m after ``dt`` s of a constant turn, shape ``broadcast + (2,)``.

    The chord form ``V dt sinc(w dt / 2) (cos, sin)(psi + w dt / 2)``: exact,
    valid for ``dt < 0``, and without cancellation as ``w -> 0``.
    """
    half = 0.5 * rate * dt
    chord = speed * dt * np.sinc(half / np.pi)
    mid = heading + half
    return np.stack([chord * np.cos(mid), chord * np.sin(mid)], axis=-1)


@register_motion("static")
@dataclass(frozen=True, eq=False)
class Static:
    """Intruders that do not move.

    Parameters
    ----------
    position : array_like, shape (n, 2) or (2,)
        Positions in m.

    Examples
    --------
    >>> Static([[0.0, 1.0]]).position(5.0)
    array([[0., 1.]])
    """

    name: ClassVar[str]
    position0: FloatArray

    def __init__(self, position: ArrayLike) -> None:
        object.__setattr__(self, "position0", as_positions(position, "position"))

    @property
    def n(self) -> int:
        """Number of intruders."""
        return int(self.position0.shape[0])

    def position(self, t: ArrayLike) -> FloatArray:
        """Positions in m: the same at every time."""
        shape = _time(t, self.n).shape
        return np.broadcast_to(self.position0, (*shape, 2)).copy()

    def velocity(self, t: ArrayLike) -> FloatArray:
        """Zero velocity."""
        return np.zeros((*_time(t, self.n).shape, 2))

    def heading(self, t: ArrayLike) -> FloatArray:
        """Heading is undefined for a static obstacle; reported as 0."""
        return np.zeros(_time(t, self.n).shape)

    def lateral_acceleration(self, t: ArrayLike) -> FloatArray:
        """Zero."""
        return np.zeros(_time(t, self.n).shape)

    @property
    def speed(self) -> FloatArray:
        """Ground speed in m/s: zero."""
        return np.zeros(self.n)

    config_keys: ClassVar[dict[str, str]] = {"position": "position"}
    required_keys: ClassVar[frozenset[str]] = frozenset({"position"})

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any], *, field: str, base_dir: Path | None) -> Self:
        """One static intruder from a scenario table: key ``position`` (east, north).

        Examples
        --------
        >>> Static.from_config({"position": ["1 ft", "0 ft"]}, field="i", base_dir=None).position0
        array([[0.3048, 0.    ]])
        """
        v = read_config(cfg, cls.config_keys, cls.required_keys, field=field, base_dir=base_dir)
        with config_errors(cfg, field=field):
            return cls(v["position"])


@register_motion("turn")
@dataclass(frozen=True, eq=False)
class Turn:
    """Intruders at constant speed and constant lateral acceleration (circular arcs).

    Closed form (paper Eq. 18 with NOTES.md's signs): with ``w = a / V``,
    ``psi(t) = psi0 + w t`` and the chord form
    ``p(t) = p0 + V t sinc(w t / 2) (cos, sin)(psi0 + w t / 2)``, which is exact
    and has no cancellation as ``a -> 0``.

    Parameters
    ----------
    position : array_like, shape (n, 2)
        Initial positions in m.
    heading : array_like, shape (n,)
        Initial heading psi in rad, counter-clockwise from east.
    speed : array_like, shape (n,)
        Ground speed in m/s, >= 0.
    lateral_acceleration : array_like, shape (n,)
        m/s^2, positive = LEFT (counter-clockwise) turn. Must be 0 where speed is 0.

    Examples
    --------
    >>> m = Turn([0.0, 0.0], heading=0.0, speed=10.0, lateral_acceleration=1.0)
    >>> p = m.position(np.pi * 10.0)  # half a circle of radius 100 m
    >>> np.round(p, 9) + 0.0
    array([[  0., 200.]])
    """

    name: ClassVar[str]
    position0: FloatArray
    heading0: FloatArray
    speed: FloatArray
    accel: FloatArray

    def __init__(
        self,
        position: ArrayLike,
        heading: ArrayLike,
        speed: ArrayLike,
        lateral_acceleration: ArrayLike = 0.0,
    ) -> None:
        p = as_positions(position, "position")
        n = p.shape[0]
        v = as_values(speed, "speed", n=n, minimum=0.0)
        a = as_values(lateral_acceleration, "lateral_acceleration", n=n)
        if np.any((v == 0.0) & (a != 0.0)):
            raise InputError(
                "a lateral acceleration needs a positive speed",
                field="lateral_acceleration",
                value=float(a[(v == 0.0)][0]),
            )
        object.__setattr__(self, "position0", p)
        object.__setattr__(self, "heading0", as_values(heading, "heading", n=n))
        object.__setattr__(self, "speed", v)
        object.__setattr__(self, "accel", a)

    @property
    def n(self) -> int:
        """Number of intruders."""
        return int(self.position0.shape[0])

    @property
    def turn_rate(self) -> FloatArray:
        """psidot = a / V in rad/s (0 where the speed is 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(
                self.speed > 0.0, self.accel / np.where(self.speed > 0, self.speed, 1.0), 0.0
            )

    @property
    def turn_radius(self) -> FloatArray:
        """V^2 / |a| in m (inf for straight flight)."""
        with np.errstate(divide="ignore"):
            return np.where(self.accel != 0.0, self.speed**2 / np.abs(self.accel), np.inf)

    @property
    def turn_center(self) -> FloatArray:
        """Centre of the turn circle, shape (n, 2) (inf where straight).

        ``p0 + R_signed (-sin psi0, cos psi0)`` with ``R_signed = V^2 / a`` (a > 0 left).
        """
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(
                self.accel != 0.0,
                self.speed**2 / np.where(self.accel != 0, self.accel, 1.0),
                np.inf,
            )
            c = np.stack([-np.sin(self.heading0), np.cos(self.heading0)], axis=-1)
            out = self.position0 + r[:, None] * c
        out[~np.isfinite(r)] = np.inf
        return out

    def heading(self, t: ArrayLike) -> FloatArray:
        """Heading psi(t) in rad (not wrapped)."""
        tt = _time(t, self.n)
        return self.heading0 + self.turn_rate * tt

    def position(self, t: ArrayLike) -> FloatArray:
        """Positions in m, closed form."""
        tt = _time(t, self.n)
        return self.position0 + _arc(self.heading0, self.speed, self.turn_rate, tt)

    def velocity(self, t: ArrayLike) -> FloatArray:
        """Velocities in m/s."""
        psi = self.heading(t)
        return np.stack([self.speed * np.cos(psi), self.speed * np.sin(psi)], axis=-1)

    def lateral_acceleration(self, t: ArrayLike) -> FloatArray:
        """Constant lateral acceleration in m/s^2 (positive left)."""
        return np.broadcast_to(self.accel, _time(t, self.n).shape).copy()

    @classmethod
    def from_state(
        cls, position: ArrayLike, velocity: ArrayLike, lateral_acceleration: ArrayLike = 0.0
    ) -> Turn:
        """The constant-turn prediction from a sensed state (position, velocity, acceleration).

        Where the speed is zero the acceleration is ignored (a static obstacle).
        """
        vel = as_positions(velocity, "velocity")
        speed = np.hypot(vel[:, 0], vel[:, 1])
        a = as_values(lateral_acceleration, "lateral_acceleration", n=vel.shape[0])
        return cls(position, np.arctan2(vel[:, 1], vel[:, 0]), speed, np.where(speed > 0, a, 0.0))

    config_keys: ClassVar[dict[str, str]] = {
        "position": "position",
        "course": "angle",
        "speed": "speed",
        "lateral_acceleration": "acceleration",
    }
    required_keys: ClassVar[frozenset[str]] = frozenset(config_keys)

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any], *, field: str, base_dir: Path | None) -> Self:
        """One turning intruder from a scenario table (aviation conventions).

        Keys ``position`` (east, north), ``course`` (clockwise from north),
        ``speed`` and ``lateral_acceleration`` (positive = RIGHT turn), all
        required.

        Examples
        --------
        >>> m = Turn.from_config({"position": [0, 0], "course": "0 deg", "speed": "10 m/s",
        ...                       "lateral_acceleration": "1 m/s^2"}, field="i", base_dir=None)
        >>> m.turn_center.round(9) + 0.0  # a right turn from north: centre to the east
        array([[100.,   0.]])
        """
        v = read_config(cfg, cls.config_keys, cls.required_keys, field=field, base_dir=base_dir)
        with config_errors(cfg, field=field, rename={"heading": "course"}):
            return cls(
                v["position"],
                course_to_heading(v["course"]),
                v["speed"],
                -v["lateral_acceleration"],
            )


@register_motion("straight")
@dataclass(frozen=True, eq=False)
class Straight(Turn):
    """Intruders flying straight at constant velocity (a :class:`Turn` with ``a = 0``).

    Examples
    --------
    >>> Straight([0.0, 0.0], heading=np.pi / 2, speed=10.0).position(2.0).round(12) + 0.0
    array([[ 0., 20.]])
    """

    def __init__(self, position: ArrayLike, heading: ArrayLike, speed: ArrayLike) -> None:
        super().__init__(position, heading, speed, 0.0)

    config_keys: ClassVar[dict[str, str]] = {
        "position": "position",
        "course": "angle",
        "speed": "speed",
    }
    required_keys: ClassVar[frozenset[str]] = frozenset(config_keys)

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any], *, field: str, base_dir: Path | None) -> Self:
        """One straight-flying intruder: keys ``position``, ``course``, ``speed`` (required)."""
        v = read_config(cfg, cls.config_keys, cls.required_keys, field=field, base_dir=base_dir)
        with config_errors(cfg, field=field, rename={"heading": "course"}):
            return cls(v["position"], course_to_heading(v["course"]), v["speed"])


@dataclass(frozen=True, eq=False)
class Composite:
    """Several motion models side by side: intruder ``k`` of the whole is one of a part.

    Parameters
    ----------
    parts : sequence of MotionModel
        Concatenated along the intruder axis in the given order.

    Examples
    --------
    >>> c = Composite([Static([[0.0, 0.0]]), Straight([[1.0, 0.0]], 0.0, 2.0)])
    >>> c.n, c.position(1.0).tolist()
    (2, [[0.0, 0.0], [3.0, 0.0]])
    """

    name: ClassVar[str] = "composite"
    parts: tuple[MotionModel, ...]

    def __init__(self, parts: Sequence[MotionModel]) -> None:
        object.__setattr__(self, "parts", tuple(parts))

    @property
    def n(self) -> int:
        """Total number of intruders."""
        return sum(p.n for p in self.parts)

    def _gather(self, t: ArrayLike, method: str, vector: bool) -> FloatArray:
        n = self.n
        tt = _time(t, n)
        out = np.empty((*tt.shape, 2) if vector else tt.shape)
        start = 0
        for part in self.parts:
            stop = start + part.n
            value = getattr(part, method)(tt[..., start:stop])
            if vector:
                out[..., start:stop, :] = value
            else:
                out[..., start:stop] = value
            start = stop
        return out

    def position(self, t: ArrayLike) -> FloatArray:
        """Positions in m, shape ``broadcast(t, (n,)).shape + (2,)``."""
        return self._gather(t, "position", True)

    def velocity(self, t: ArrayLike) -> FloatArray:
        """Velocities in m/s."""
        return self._gather(t, "velocity", True)

    def heading(self, t: ArrayLike) -> FloatArray:
        """Headings in rad."""
        return self._gather(t, "heading", False)

    def lateral_acceleration(self, t: ArrayLike) -> FloatArray:
        """Lateral accelerations in m/s^2, positive left."""
        return self._gather(t, "lateral_acceleration", False)


def describe(model: MotionModel) -> Mapping[str, Any]:
    """A small JSON-able description of a model (its name and size)."""
    return {"name": model.name, "n": model.n}
