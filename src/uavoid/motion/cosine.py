"""The cosine-turn intruder: lateral acceleration ``A cos(2 pi t / P + phase)``."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Self

import numpy as np
from numpy.typing import ArrayLike

from uavoid.angles import course_to_heading
from uavoid.errors import InputError
from uavoid.motion.base import as_positions, as_values, register_motion
from uavoid.motion.config import config_errors, read_config
from uavoid.motion.integrated import FloatArray, HeadingIntegrated, checked_time

__all__ = ["CosineTurn"]


@register_motion("cosine-turn")
@dataclass(frozen=True, eq=False)
class CosineTurn(HeadingIntegrated):
    """Intruders at constant speed weaving with a cosine lateral acceleration.

    ``a(t) = A cos(w t + phase)`` with ``w = 2 pi / P``, so the heading is, in
    closed form,

    ``psi(t) = psi0 + (A / (w V)) (sin(w t + phase) - sin(phase))``
    ``       = psi0 + (2 A / (w V)) sin(w t / 2) cos(w t / 2 + phase)``

    (the second form, used here, has no cancellation as ``P -> inf``, where it
    tends to the constant turn ``a = A cos(phase)``). Positions are the
    integral of ``V (cos psi, sin psi)`` by Gauss-Legendre quadrature
    (:mod:`uavoid.motion.integrated`), tabulated over at most one period:
    ``psi`` has period ``P``, so ``p(t + P) = p(t) + D`` with the drift ``D``
    of one period, and any time (negative, or hours ahead) is folded into
    ``[0, P)``. Measured error at 337 ft/s, 3.37 ft/s^2, P = 120 s: 1e-11 m
    after 600 s and 2e-10 m after an hour (against adaptive quadrature), far
    inside the 1 ft required over 600 s.

    Parameters
    ----------
    position : array_like, shape (n, 2) or (2,)
        Positions at t = 0, m.
    heading : array_like, shape (n,)
        Headings psi at t = 0, rad, counter-clockwise from east.
    speed : array_like, shape (n,)
        Ground speeds, m/s, >= 0.
    amplitude : array_like, shape (n,)
        ``A``, m/s^2, positive = LEFT turn at ``w t + phase = 0``. Must be 0
        where the speed is 0.
    period : array_like, shape (n,)
        ``P``, s, > 0.
    phase : array_like, shape (n,)
        rad; 0 by default.

    Raises
    ------
    InputError
        Naming the argument, for a negative speed, a period <= 0, a value
        that is not finite, a shape that does not match, or an amplitude
        without speed.

    Examples
    --------
    >>> m = CosineTurn([0.0, 0.0], heading=0.0, speed=100.0, amplitude=2.0, period=60.0)
    >>> m.position([[0.0], [30.0], [60.0]]).shape  # k = 3 times for the n = 1 intruder
    (3, 1, 2)
    >>> round(float(m.heading(60.0)[0]), 12) + 0.0  # back to psi0 after one period
    0.0
    """

    amplitude: FloatArray
    period: FloatArray
    phase: FloatArray
    _gain: FloatArray = dataclasses.field(repr=False)  # 2 A / (w V), rad

    def __init__(
        self,
        position: ArrayLike,
        heading: ArrayLike,
        speed: ArrayLike,
        amplitude: ArrayLike,
        period: ArrayLike,
        phase: ArrayLike = 0.0,
    ) -> None:
        p = as_positions(position, "position")
        n = p.shape[0]
        v = as_values(speed, "speed", n=n, minimum=0.0)
        amp = as_values(amplitude, "amplitude", n=n)
        per = as_values(period, "period", n=n, minimum=0.0, strictly=True)
        phi = as_values(phase, "phase", n=n)
        if np.any((v == 0.0) & (amp != 0.0)):
            raise InputError(
                "a lateral acceleration needs a positive speed",
                field="amplitude",
                value=float(amp[v == 0.0][0]),
            )
        object.__setattr__(self, "amplitude", amp)
        object.__setattr__(self, "period", per)
        object.__setattr__(self, "phase", phi)
        rate = np.where(v > 0.0, amp / np.where(v > 0.0, v, 1.0), 0.0)
        omega = 2.0 * np.pi / per
        object.__setattr__(self, "_gain", 2.0 * rate / omega)
        self._setup(
            p,
            as_values(heading, "heading", n=n),
            v,
            max_rate=float(np.max(np.abs(rate) + omega)),
            breakpoints=np.empty(0),
        )

    def _heading(self, tt: FloatArray) -> FloatArray:
        half = np.pi / self.period * tt
        return self.heading0 + self._gain * np.sin(half) * np.cos(half + self.phase)

    def lateral_acceleration(self, t: ArrayLike) -> FloatArray:
        """``A cos(2 pi t / P + phase)`` in m/s^2, positive left."""
        tt = checked_time(t, self.n)
        return self.amplitude * np.cos(2.0 * np.pi / self.period * tt + self.phase)

    def position(self, t: ArrayLike) -> FloatArray:
        """Positions in m, shape ``broadcast(t, (n,)) + (2,)``.

        Times are folded into one period: ``t = j P + tau`` with ``0 <= tau < P``
        and ``p(t) = p(tau) + j (p(P) - p(0))``.
        """
        tt = checked_time(t, self.n)
        j = np.floor(tt / self.period)
        tau = np.clip(tt - j * self.period, 0.0, self.period)
        p = self._table_position(tau)
        folded = j != 0.0
        if folded.any():
            need = folded.reshape(-1, self.n).any(axis=0)
            drift = self._table_position(np.where(need, self.period, 0.0)) - self.position0
            p = p + j[..., None] * drift
        return p

    config_keys: ClassVar[dict[str, str]] = {
        "position": "position",
        "course": "angle",
        "speed": "speed",
        "amplitude": "acceleration",
        "period": "time",
        "phase": "angle",
    }
    required_keys: ClassVar[frozenset[str]] = frozenset(
        {"position", "course", "speed", "amplitude", "period"}
    )

    @classmethod
    def concatenate(cls, models: Sequence[CosineTurn]) -> CosineTurn:
        """One model of all the intruders of ``models``, in order (the simulator batches with it).

        Examples
        --------
        >>> a = CosineTurn([0.0, 0.0], 0.0, 100.0, 2.0, 60.0)
        >>> b = CosineTurn([5.0, 0.0], 1.0, 80.0, -1.0, 90.0, 0.5)
        >>> both = CosineTurn.concatenate([a, b])
        >>> both.n, bool(np.allclose(both.position(42.0)[1], b.position(42.0)[0]))
        (2, True)
        """
        return cls(
            np.concatenate([m.position0 for m in models]),
            np.concatenate([m.heading0 for m in models]),
            np.concatenate([m.speed for m in models]),
            np.concatenate([m.amplitude for m in models]),
            np.concatenate([m.period for m in models]),
            np.concatenate([m.phase for m in models]),
        )

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any], *, field: str, base_dir: Path | None) -> Self:
        """One cosine-turn intruder from a scenario table (aviation conventions).

        Keys ``position`` (east, north), ``course`` (clockwise from north),
        ``speed``, ``amplitude`` (positive = RIGHT turn at phase 0),
        ``period``, and ``phase`` (optional, "0 deg"): the lateral
        acceleration to the right is ``amplitude cos(360 deg t / period + phase)``.

        Examples
        --------
        >>> m = CosineTurn.from_config({"position": ["0 ft", "0 ft"], "course": "90 deg",
        ...     "speed": "337 ft/s", "amplitude": "3.37 ft/s^2", "period": "120 s"},
        ...     field="intruders[0]", base_dir=None)
        >>> round(float(m.lateral_acceleration(0.0)[0]), 9)  # right = negative inside
        -1.027176
        """
        v = read_config(
            cfg,
            cls.config_keys,
            cls.required_keys,
            field=field,
            base_dir=base_dir,
            defaults={"phase": "0 deg"},
        )
        with config_errors(cfg, field=field, rename={"heading": "course"}):
            return cls(
                v["position"],
                course_to_heading(v["course"]),
                v["speed"],
                amplitude=-v["amplitude"],
                period=v["period"],
                phase=v["phase"],
            )
