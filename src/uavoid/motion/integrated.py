"""Constant-speed intruders whose heading is known in closed form; positions by quadrature.

A model of this kind flies at a constant speed ``V`` with a heading
``psi(t)`` given exactly by its subclass (:class:`~uavoid.motion.cosine.CosineTurn`,
:class:`~uavoid.motion.table.TableTurn`). The velocity ``V (cos psi, sin psi)``
is then exact too, and the position is its integral

``p(t) = p(0) + int_0^t V (cos psi(s), sin psi(s)) ds``,

which has no closed form. It is computed with 8-point Gauss-Legendre
quadrature: a table holds ``p`` at nodes ``t_k`` (a uniform grid of step
:attr:`HeadingIntegrated.step` plus every time where ``psi`` is not smooth),
accumulated panel by panel, and ``p(t) = p(t_k) + int_{t_k}^t`` with ``t_k``
the node at or before ``t``. The step keeps the heading change (and the phase
of any periodic forcing) within 0.5 rad per panel, where the truncation error
of the rule is negligible and what remains is rounding: against adaptive
quadrature (scipy ``quad``) the cosine turn at 103 m/s is within 1e-11 m
after 600 s and 2e-10 m after an hour. The table is extended on demand, in
both directions of time (negative times are supported); a time so far away
that the table would exceed :data:`MAX_TABLE` entries is an
:class:`~uavoid.errors.InputError`. Extending the table mutates the model, so
share a model between threads only after a first call that covers the times
the threads will use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.errors import InputError
from uavoid.motion.base import _time

__all__ = ["HeadingIntegrated"]

FloatArray = NDArray[np.float64]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
"""Gauss-Legendre nodes on [-1, 1] and weights (exact for degree <= 15)."""

PANEL_ANGLE = 0.5
"""Largest heading change (and forcing phase) across one quadrature panel, rad."""

MAX_STEP = 30.0
"""Largest panel length, s (for straight or nearly straight flight)."""

MAX_TABLE = 10_000_000
"""Largest table size (nodes x intruders) before a time is refused as too far."""


def checked_time(t: ArrayLike, n: int) -> FloatArray:
    """Times broadcast against ``(n,)`` (base.py's rule), refused unless finite.

    Raises
    ------
    InputError
        Naming ``t`` if a time is NaN or infinite.
    """
    tt = _time(t, n)
    bad = ~np.isfinite(tt)
    if bad.any():
        raise InputError("times must be finite", field="t", value=float(tt[bad][0]))
    return tt


@dataclass(eq=False)
class _Table:
    """Positions ``cum[k]`` (shape (n, 2)) at sorted ``nodes[k]``; one node is 0."""

    nodes: FloatArray
    cum: FloatArray


@dataclass(frozen=True, eq=False)
class HeadingIntegrated:
    """Base class: constant speed, closed-form heading, positions by quadrature.

    Subclasses call :meth:`_setup` from their ``__init__`` and implement
    :meth:`_heading` (psi at times shaped ``(..., n)``) and
    :meth:`lateral_acceleration`. They may override :meth:`position` to fold
    times into the tabulated range (periodicity, closed-form ends) and then
    call :meth:`_table_position`.

    Attributes
    ----------
    position0 : (n, 2) ndarray
        Positions at t = 0, m.
    heading0 : (n,) ndarray
        Headings psi at t = 0, rad (ccw from east).
    speed : (n,) ndarray
        Ground speeds, m/s.
    step : float
        Largest quadrature panel, s (common to all intruders): :data:`MAX_STEP`
        halved until the fastest turns by at most :data:`PANEL_ANGLE` across it.
    """

    name: ClassVar[str]
    position0: FloatArray
    heading0: FloatArray
    speed: FloatArray
    step: float
    _breaks: FloatArray = field(repr=False)
    _table: _Table = field(repr=False)

    @property
    def merge_key(self) -> tuple[float, bytes]:
        """Models with equal keys merge (``concatenate``) without changing a value.

        They share the table's nodes: the same step and breakpoints.
        """
        return self.step, self._breaks.tobytes()

    def _setup(
        self,
        position0: FloatArray,
        heading0: FloatArray,
        speed: FloatArray,
        max_rate: float,
        breakpoints: FloatArray,
        span: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        """Set the state and build the table over ``span`` (which must hold 0).

        ``max_rate`` (rad/s) bounds how fast the integrand turns: the largest
        ``|psidot|`` plus the angular frequency of any forcing. ``breakpoints``
        are the times where ``psi`` is not smooth; they become table nodes.
        """
        # (MAX_STEP halved until it is short enough: models of nearby rates share a step,
        # and so a table, see merge_key)
        halvings = math.ceil(math.log2(MAX_STEP * max_rate / PANEL_ANGLE)) if max_rate > 0.0 else 0
        step = MAX_STEP / 2.0 ** max(halvings, 0)
        object.__setattr__(self, "position0", position0)
        object.__setattr__(self, "heading0", heading0)
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "step", float(step))
        object.__setattr__(self, "_breaks", np.unique(np.asarray(breakpoints, dtype=float)))
        object.__setattr__(self, "_table", _Table(np.zeros(1), position0[None].copy()))
        self._extend(span[0], span[1], grow=False)

    # --- what subclasses provide ---------------------------------------------------------

    def _heading(self, tt: FloatArray) -> FloatArray:
        """Heading psi in rad at times ``tt`` of shape ``(..., n)`` (exact)."""
        raise NotImplementedError

    def lateral_acceleration(self, t: ArrayLike) -> FloatArray:
        """Lateral acceleration in m/s^2, positive left."""
        raise NotImplementedError

    # --- the MotionModel interface -------------------------------------------------------

    @property
    def n(self) -> int:
        """Number of intruders."""
        return int(self.position0.shape[0])

    def heading(self, t: ArrayLike) -> FloatArray:
        """Heading psi(t) in rad (not wrapped), shape ``broadcast(t, (n,))``."""
        return self._heading(checked_time(t, self.n))

    def velocity(self, t: ArrayLike) -> FloatArray:
        """Velocities ``V (cos psi, sin psi)`` in m/s, shape ``broadcast(t, (n,)) + (2,)``."""
        return self._velocity(checked_time(t, self.n))

    def position(self, t: ArrayLike) -> FloatArray:
        """Positions in m, shape ``broadcast(t, (n,)) + (2,)``."""
        return self._table_position(checked_time(t, self.n))

    # --- quadrature ----------------------------------------------------------------------

    def _velocity(self, tt: FloatArray) -> FloatArray:
        psi = self._heading(tt)
        return np.stack([self.speed * np.cos(psi), self.speed * np.sin(psi)], axis=-1)

    def _integral(self, a: FloatArray, b: FloatArray) -> FloatArray:
        """``int_a^b`` of the velocity, m: ``a``, ``b`` broadcast to ``(..., n)``; gives ``+ (2,)``.

        One 8-point Gauss-Legendre panel: ``b - a`` must be at most about
        :attr:`step` and ``psi`` smooth on ``[a, b]``.
        """
        half = 0.5 * (b - a)
        mid = 0.5 * (b + a)
        shape = (-1,) + (1,) * np.ndim(half)
        s = mid + half * _GL_X.reshape(shape)
        v = self._velocity(s)
        # (the weighted sum term by term, not a BLAS dot, whose order of summation, and
        # so whose last bit, depends on how many intruders are evaluated together)
        total = _GL_W[0] * v[0]
        for w, vi in zip(_GL_W[1:], v[1:], strict=True):
            total += w * vi
        out: FloatArray = total * half[..., None]
        return out

    def _new_nodes(self, a: float, b: float) -> FloatArray:
        """Sorted nodes strictly inside ``(a, b)`` plus ``b``: grid points and breakpoints."""
        h = self.step
        grid = h * np.arange(np.floor(a / h) + 1.0, np.ceil(b / h))
        breaks = self._breaks
        inside = np.concatenate([grid, breaks[(breaks > a) & (breaks < b)]])
        nodes = np.unique(inside[(inside > a) & (inside < b)])
        return np.append(nodes, b)

    def _panels(self, nodes: FloatArray) -> FloatArray:
        """Integrals over consecutive panels ``[nodes[i], nodes[i+1]]``, shape ``(K-1, n, 2)``."""
        chunk = max(1, 2**18 // (len(_GL_X) * self.n))
        out = np.empty((len(nodes) - 1, self.n, 2))
        for i in range(0, len(nodes) - 1, chunk):
            stop = min(i + chunk, len(nodes) - 1)
            out[i:stop] = self._integral(nodes[i:stop, None], nodes[i + 1 : stop + 1, None])
        return out

    def _extend(self, lo: float, hi: float, *, grow: bool = True) -> None:
        """Extend the table to cover ``[lo, hi]`` (by at least half its span when ``grow``)."""
        tab = self._table
        h = self.step
        if hi > tab.nodes[-1]:
            top = float(tab.nodes[-1])
            if grow:
                hi = max(hi, top + 0.5 * (top - tab.nodes[0]), top + 16.0 * h)
            self._check_size(len(tab.nodes) + (hi - top) / h + len(self._breaks), hi)
            new = self._new_nodes(top, max(hi, h * np.ceil(hi / h)))
            inc = self._panels(np.concatenate([[top], new]))
            # (summed on from the last node, one panel at a time: the same bits however
            # the table has been extended, so a model alone and merged agree)
            more = np.cumsum(np.concatenate([tab.cum[-1:], inc]), axis=0)[1:]
            tab.cum = np.concatenate([tab.cum, more])
            tab.nodes = np.concatenate([tab.nodes, new])
        if lo < tab.nodes[0]:
            bottom = float(tab.nodes[0])
            if grow:
                lo = min(lo, bottom - 0.5 * (tab.nodes[-1] - bottom), bottom - 16.0 * h)
            self._check_size(len(tab.nodes) + (bottom - lo) / h + len(self._breaks), lo)
            start = min(lo, h * np.floor(lo / h))
            new = np.concatenate([[start], self._new_nodes(start, bottom)[:-1]])
            inc = self._panels(np.concatenate([new, [bottom]]))
            before = np.cumsum(np.concatenate([tab.cum[:1], -inc[::-1]]), axis=0)[1:][::-1]
            tab.cum = np.concatenate([before, tab.cum])
            tab.nodes = np.concatenate([new, tab.nodes])

    def _check_size(self, nodes: float, t: float) -> None:
        if nodes * self.n > MAX_TABLE:
            raise InputError(
                f"time too far from 0 for the quadrature table (step {self.step:.3g} s, "
                f"{self.n} intruders)",
                field="t",
                value=t,
            )

    def _table_position(self, tt: FloatArray) -> FloatArray:
        """Positions at finite times ``tt`` of shape ``(..., n)`` from the table."""
        if tt.size == 0:
            return np.empty((*tt.shape, 2))
        self._extend(float(tt.min()), float(tt.max()))
        nodes, cum = self._table.nodes, self._table.cum
        k = np.clip(np.searchsorted(nodes, tt, side="right") - 1, 0, len(nodes) - 1)
        base = cum[k, np.arange(self.n)]
        return base + self._integral(nodes[k], tt)
