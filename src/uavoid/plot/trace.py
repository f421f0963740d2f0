"""What a figure draws of one run: a :class:`Trace` of plain arrays.

A trace holds the time histories of one ownship run against its intruders,
SI units and the library's frame. It is built from plain arrays.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.errors import InputError

__all__ = ["Trace"]

FloatArray = NDArray[np.float64]


def _array(value: ArrayLike, field: str, ndim: int) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != ndim:
        raise InputError(f"expected a {ndim}-d array, got shape {arr.shape}", field=field)
    return arr


@dataclass(frozen=True, eq=False)
class Trace:
    """Time histories of one run, SI units (x east, y north).

    Parameters
    ----------
    label : str
        Legend label (the guidance law's name, usually).
    t : array_like, shape (T,)
        Times, s, increasing.
    position : array_like, shape (T, 2)
        Ownship positions, m.
    intruder_position : array_like, shape (T, M, 2)
        Intruder positions at the same times, m (``M`` may be 0).
    turn_rate : array_like, shape (T,), optional
        Turn-rate command u, rad/s, positive left.

    Raises
    ------
    InputError
        If the shapes do not agree or a value is not finite.

    Examples
    --------
    >>> tr = Trace("demo", [0.0, 1.0], [[0.0, 0.0], [1.0, 0.0]], [[[3.0, 0.0]], [[2.0, 0.0]]])
    >>> tr.separation.tolist()
    [[3.0], [1.0]]
    >>> tr.closest_index.tolist()
    [1]
    """

    label: str
    t: FloatArray
    position: FloatArray
    intruder_position: FloatArray
    turn_rate: FloatArray | None = None

    def __init__(
        self,
        label: str,
        t: ArrayLike,
        position: ArrayLike,
        intruder_position: ArrayLike,
        turn_rate: ArrayLike | None = None,
    ) -> None:
        tt = _array(t, "t", 1)
        pos = _array(position, "position", 2)
        ipos = np.asarray(intruder_position, dtype=float)
        if ipos.size == 0:
            ipos = np.zeros((tt.shape[0], 0, 2))
        if ipos.ndim != 3:
            raise InputError(
                f"expected shape (T, M, 2), got {ipos.shape}", field="intruder_position"
            )
        n = tt.shape[0]
        if n == 0:
            raise InputError("a trace needs at least one sample", field="t")
        if pos.shape != (n, 2):
            raise InputError(f"expected shape ({n}, 2), got {pos.shape}", field="position")
        if ipos.shape[0] != n or ipos.shape[2] != 2:
            raise InputError(
                f"expected shape ({n}, M, 2), got {ipos.shape}", field="intruder_position"
            )
        u = None
        if turn_rate is not None:
            u = _array(turn_rate, "turn_rate", 1)
            if u.shape != (n,):
                raise InputError(f"expected shape ({n},), got {u.shape}", field="turn_rate")
        for name, arr in (("t", tt), ("position", pos), ("intruder_position", ipos)):
            if not np.all(np.isfinite(arr)):
                raise InputError("must be finite", field=name)
        object.__setattr__(self, "label", str(label))
        object.__setattr__(self, "t", tt)
        object.__setattr__(self, "position", pos)
        object.__setattr__(self, "intruder_position", ipos)
        object.__setattr__(self, "turn_rate", u)

    @property
    def n_intruders(self) -> int:
        """M."""
        return int(self.intruder_position.shape[1])

    @property
    def separation(self) -> FloatArray:
        """Distance from the ownship to each intruder, (T, M), m."""
        d = self.intruder_position - self.position[:, None, :]
        return np.asarray(np.hypot(d[..., 0], d[..., 1]))

    @property
    def closest_index(self) -> NDArray[np.intp]:
        """Sample index of the closest approach to each intruder, (M,)."""
        if self.n_intruders == 0:
            return np.zeros(0, dtype=np.intp)
        return np.asarray(np.argmin(self.separation, axis=0), dtype=np.intp)

    @classmethod
    def from_result(cls, result: Any, label: str | None = None) -> Trace:
        """The trace of one simulated encounter.

        Parameters
        ----------
        result : uavoid.sim.SimulationResult
            One encounter's run with its time histories (``result[e]`` of a
            batch): ``t``, ``x``, ``y``, ``u``, ``intruder_x``, ``intruder_y``.
        label : str, optional
            Legend label (default: the run's law).

        Raises
        ------
        InputError
            If the run kept no time histories.
        """
        if not getattr(result, "recorded", True) or len(result.t) == 0:
            raise InputError("the run kept no time histories", field="record")
        ix = np.asarray(result.intruder_x, dtype=float)
        iy = np.asarray(result.intruder_y, dtype=float)
        return cls(
            str(label if label is not None else result.law),
            result.t,
            np.stack([result.x, result.y], axis=-1),
            np.stack([ix, iy], axis=-1),
            result.u,
        )
