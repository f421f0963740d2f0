"""The table-turn intruder: lateral acceleration given as samples, linearly interpolated."""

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
from uavoid.motion.base import (
    _arc,
    as_positions,
    as_values,
    register_motion,
    strictly_increasing_times,
)
from uavoid.motion.config import config_errors, read_config, read_csv_columns
from uavoid.motion.integrated import FloatArray, HeadingIntegrated, checked_time

__all__ = ["TableTurn"]


@register_motion("table-turn")
@dataclass(frozen=True, eq=False)
class TableTurn(HeadingIntegrated):
    """Intruders at constant speed following a tabulated lateral acceleration.

    ``a(t)`` is linear between the samples ``(t_i, a_i)`` and held at the
    first (last) sample's value before (after) the table. The heading is its
    exact integral, ``psi(t) = psi0 + (1 / V) int_0^t a``, a quadratic in each
    interval. Positions: Gauss-Legendre quadrature of ``V (cos psi, sin psi)``
    with every sample time a table node (:mod:`uavoid.motion.integrated`)
    between ``min(0, t_0)`` and ``max(0, t_last)``, and the closed-form
    circular arc of :class:`~uavoid.motion.base.Turn` beyond, where ``a`` is
    constant. Any finite time, negative too, is accepted.

    Parameters
    ----------
    position : array_like, shape (n, 2) or (2,)
        Positions at t = 0, m.
    heading : array_like, shape (n,)
        Headings psi at t = 0, rad, counter-clockwise from east.
    speed : array_like, shape (n,)
        Ground speeds, m/s, >= 0.
    times : array_like, shape (m,)
        Sample times, s, strictly increasing, common to all intruders (m >= 1).
    accelerations : array_like, shape (m,) or (n, m)
        Lateral accelerations at ``times``, m/s^2, positive = LEFT turn; a
        1-d table is used by every intruder. Must be 0 where the speed is 0.

    Raises
    ------
    InputError
        Naming the argument, for a negative speed, times that are not
        increasing, a value that is not finite or a shape that does not match.

    Examples
    --------
    A constant table is a constant turn: half a circle of radius 100 m.

    >>> m = TableTurn([0.0, 0.0], 0.0, 10.0, times=[0.0, 5.0], accelerations=[1.0, 1.0])
    >>> m.position(np.pi * 10.0).round(9) + 0.0
    array([[  0., 200.]])
    """

    times: FloatArray
    accelerations: FloatArray
    _slope: FloatArray = dataclasses.field(repr=False)  # (n, m) m/s^3, 0 in the last column
    _integral_at: FloatArray = dataclasses.field(repr=False)  # (n, m) int_{t_0}^{t_i} a, m/s
    _span: tuple[float, float] = dataclasses.field(repr=False)
    _i0: FloatArray = dataclasses.field(repr=False)  # (n,) int_{t_0}^0 a, m/s

    def __init__(
        self,
        position: ArrayLike,
        heading: ArrayLike,
        speed: ArrayLike,
        times: ArrayLike,
        accelerations: ArrayLike,
    ) -> None:
        p = as_positions(position, "position")
        n = p.shape[0]
        v = as_values(speed, "speed", n=n, minimum=0.0)
        tk = strictly_increasing_times(times, "times")
        m = tk.size
        acc = np.asarray(accelerations, dtype=float)
        if acc.shape == (m,):
            acc = np.broadcast_to(acc, (n, m))
        elif acc.shape != (n, m):
            raise InputError(
                f"expected shape ({m},) or ({n}, {m}), got {acc.shape}", field="accelerations"
            )
        acc = np.array(acc)
        bad = ~np.isfinite(acc)
        if bad.any():
            raise InputError("must be finite", field="accelerations", value=float(acc[bad][0]))
        if np.any((v == 0.0) & np.any(acc != 0.0, axis=1)):
            raise InputError("a lateral acceleration needs a positive speed", field="accelerations")
        dt = np.diff(tk)
        slope = np.zeros((n, m))
        slope[:, :-1] = np.diff(acc, axis=1) / dt
        integral = np.zeros((n, m))
        integral[:, 1:] = np.cumsum(0.5 * (acc[:, 1:] + acc[:, :-1]) * dt, axis=1)
        object.__setattr__(self, "times", tk)
        object.__setattr__(self, "accelerations", acc)
        object.__setattr__(self, "_slope", slope)
        object.__setattr__(self, "_integral_at", integral)
        span = (min(0.0, float(tk[0])), max(0.0, float(tk[-1])))
        object.__setattr__(self, "_span", span)
        object.__setattr__(self, "_i0", self._accel(np.zeros(n))[1])
        rate = np.max(np.abs(acc), axis=1) / np.where(v > 0.0, v, 1.0)
        psi0 = as_values(heading, "heading", n=n)
        self._setup(p, psi0, v, float(np.max(rate)), breakpoints=tk, span=span)

    def _accel(self, tt: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``a(t)`` in m/s^2 and ``int_{t_0}^t a`` in m/s at times shaped ``(..., n)``."""
        j = np.searchsorted(self.times, tt, side="right") - 1
        jc = np.clip(j, 0, self.times.size - 1)
        rows = np.arange(self.accelerations.shape[0])
        dt = tt - self.times[jc]
        a0 = self.accelerations[rows, jc]
        slope = np.where(j >= 0, self._slope[rows, jc], 0.0)
        return a0 + slope * dt, self._integral_at[rows, jc] + (a0 + 0.5 * slope * dt) * dt

    def _heading(self, tt: FloatArray) -> FloatArray:
        speed = np.where(self.speed > 0.0, self.speed, 1.0)
        return self.heading0 + (self._accel(tt)[1] - self._i0) / speed

    def lateral_acceleration(self, t: ArrayLike) -> FloatArray:
        """The interpolated ``a(t)`` in m/s^2, positive left, shape ``broadcast(t, (n,))``."""
        return self._accel(checked_time(t, self.n))[0]

    def position(self, t: ArrayLike) -> FloatArray:
        """Positions in m, shape ``broadcast(t, (n,)) + (2,)``."""
        tt = checked_time(t, self.n)
        inside = np.clip(tt, *self._span)
        accel, _ = self._accel(inside)
        rate = accel / np.where(self.speed > 0.0, self.speed, 1.0)
        arc = _arc(self._heading(inside), self.speed, rate, tt - inside)
        return self._table_position(inside) + arc

    @classmethod
    def concatenate(cls, models: Sequence[TableTurn]) -> TableTurn:
        """One model of all the intruders of ``models``, in order (the simulator batches with it).

        Tables on different times are merged on the union of their sample
        times, each intruder's own interpolant sampled there. Its ``a(t)`` is
        linear between its own samples, all of them in the union, and held
        outside its table, so the merged table gives the same ``a(t)`` and
        heading exactly (positions to the quadrature's rounding); the merged
        table has ``len(union)`` columns for every intruder.

        Raises
        ------
        InputError
            Naming ``models`` if there is none.

        Examples
        --------
        >>> a = TableTurn([0.0, 0.0], 0.0, 100.0, times=[0.0, 10.0], accelerations=[0.0, 2.0])
        >>> b = TableTurn([5.0, 0.0], 1.0, 80.0, times=[5.0, 20.0, 30.0],
        ...               accelerations=[1.0, -1.0, 0.0])
        >>> both = TableTurn.concatenate([a, b])
        >>> both.n, both.times.tolist()
        (2, [0.0, 5.0, 10.0, 20.0, 30.0])
        >>> bool(np.allclose(both.position(42.0)[1], b.position(42.0)[0], rtol=0, atol=1e-9))
        True
        """
        if not models:
            raise InputError("needs at least one model", field="models")
        times = models[0].times
        if all(np.array_equal(m.times, times) for m in models):
            acc = np.concatenate([m.accelerations for m in models])
        else:
            times = np.unique(np.concatenate([m.times for m in models]))
            acc = np.concatenate([m.lateral_acceleration(times[:, None]).T for m in models])
        return cls(
            np.concatenate([m.position0 for m in models]),
            np.concatenate([m.heading0 for m in models]),
            np.concatenate([m.speed for m in models]),
            times=times,
            accelerations=acc,
        )

    config_keys: ClassVar[dict[str, str]] = {
        "position": "position",
        "course": "angle",
        "speed": "speed",
        "file": "path",
    }
    required_keys: ClassVar[frozenset[str]] = frozenset(config_keys)

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any], *, field: str, base_dir: Path | None) -> Self:
        """One table-turn intruder from a scenario table (aviation conventions).

        Keys ``position`` (east, north), ``course`` (clockwise from north),
        ``speed`` and ``file``: a CSV file (relative to ``base_dir``) with the
        columns ``time`` and ``lateral_acceleration`` (positive = RIGHT turn)
        and a units row, for example::

            time,lateral_acceleration
            [s],[ft/s^2]
            0,0
            30,3.37
        """
        v = read_config(cfg, cls.config_keys, cls.required_keys, field=field, base_dir=base_dir)
        table = read_csv_columns(
            v["file"],
            {"time": "time", "lateral_acceleration": "acceleration"},
            field=f"{field}.file",
        )
        rename = {"heading": "course", "times": "file", "accelerations": "file"}
        with config_errors(cfg, field=field, rename=rename):
            return cls(
                v["position"],
                course_to_heading(v["course"]),
                v["speed"],
                times=table["time"],
                accelerations=-table["lateral_acceleration"],
            )
