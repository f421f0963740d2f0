"""Exact conflict prediction against any intruder motion model.

The ownship flies straight (``p_I + v_I tau``); intruder ``i`` follows its
motion model, ``p_i(t0 + tau)``, for ``tau`` in ``[0, H_i]``. With the relative
position ``q = p_i - p_I`` and velocity ``v = dq/dtau`` the distance is
``d = |q|``; ``g = d^2 / 2`` has ``g' = q . v`` and ``g'' = |v|^2 + q . a`` (``a``
the intruder's acceleration; the ownship has none). Found, for every intruder
at once:

- ``t_first_min, d_first_min``: the earliest local minimum of ``d`` on
  ``[0, H]``, counting the ends (``tau = 0`` when the pair is not closing now,
  ``tau = H`` when it still closes at the horizon);
- ``t_min, d_min``: the global minimum on ``[0, H]``;
- ``t_in``: the first entry into the open protected disc ``d < Rp`` (0 when
  already inside, ``+inf`` if it does not happen by ``H``);
- ``t_conflict, d_conflict``: the first local minimum with ``d < Rp`` (the
  deepest point of the first intrusion), else the global minimum.

Method
------
1. *Bracket* on a uniform grid of ``k`` cells per intruder, evaluated in one
   ``(k + 1, n)`` call of the model: every cell where ``g'`` changes sign from
   negative to non-negative holds a local minimum.
2. *Refine* every such cell, all intruders at once, by Newton's method on
   ``g' = 0`` with ``g''`` from the velocity and lateral acceleration,
   safeguarded by bisection inside the bracket (quadratic convergence, a
   few iterations). The first entry is the root of ``d^2 - Rp^2`` on the first
   bracketing cell (ending at the first refined minimum below ``Rp`` when that
   comes first), found the same way with ``(d^2)' = 2 q . v``.
3. *Verify*: a cell could still hide a minimum between its nodes (a minimum
   and a maximum in one cell leave the signs of ``g'`` at the nodes alone).
   Every cell whose nodes are within ``e`` (below) of the best minimum found,
   or of ``Rp`` before the first entry, has ``g''`` evaluated at its nodes; a
   Taylor bound with ``|g'''| <= 3 |v| A + |q| A |w|`` then either proves that
   the node signs tell the whole story or the cell is searched again, the
   same way, on 8 sub-cells (at most 4 levels deep). So the global minimum
   and the first entry are not missed; ``t_first_min`` is resolved to the
   grid (a ripple of depth below ``~2e`` may not count as the first minimum).

Grid step (why a minimum cannot slip between nodes): over a time ``s`` from a
node the relative motion deviates from the straight line ``q_j + v_j s`` by at
most ``A s^2 / 2`` (``A`` bounds ``|a|``; the ownship flies straight), and the
distance to a point along a straight line is convex, with one minimum. From
the nearer node of a cell of length ``h``, ``d`` is thus within
``e = A h^2 / 8`` of a function with at most one minimum per half-cell: a
minimum the nodes do not bracket is a ripple of depth at most ``~2e``
(possible only where ``|q| > |v|^2 / A``, the intruder curling round the
ownship). The step is chosen so that ``e <= resolution * Rp``:
``h = sqrt(8 * resolution * Rp / A)`` (``resolution = 0.05``: 91 m for
Rp = 6000 ft), and so that the intruder turns by at most 90 degrees per cell;
8 to ``max_cells`` cells. The relative speed does not enter: straight relative
motion (``A = 0``) has one minimum, which any grid brackets; what a coarse
grid can skip is curvature, and ``A h^2`` measures it (a bound from the
relative speed ``W`` instead, ``W h <= Rp``, would only say that an intrusion
deeper than ``W h / 2`` contains a node). ``A`` is ``|a|`` exactly for
:class:`~uavoid.motion.Turn` (and ``Straight``); for other models it is the
largest ``|lateral_acceleration|`` on a 33-node pre-grid unless
``max_acceleration`` is given, and the jerk in the bound of step 3 is
estimated on the same pre-grid (so for them the guarantee is as good as the
sampling of their acceleration). Intruders are grouped by the number of cells
they need (8, 12, 16, 24, 32, ...).

:class:`~uavoid.motion.Turn` models (including ``Straight``) take a fast path
that evaluates the closed form directly (two sines per node); any other
:class:`~uavoid.motion.MotionModel` is evaluated through its methods.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.conflict.turning import _num, _turn_rate, _vec
from uavoid.errors import InputError
from uavoid.motion.base import MotionModel, Turn

__all__ = [
    "DEFAULT_RESOLUTION",
    "MAX_CELLS",
    "ExactConflict",
    "exact_conflict",
    "exact_turning",
    "natural_span",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

DEFAULT_RESOLUTION = 0.05
"""Default bound on the grid's curvature error, as a fraction of Rp."""
MIN_CELLS = 8
MAX_CELLS = 2048
"""Default cap on the number of grid cells per intruder."""
_PRE_NODES = 33
_MAX_ITER = 80
_TOL = 1e-10  # relative time tolerance of the refinements
_BLOCK = 16384  # grid elements per block of intruders (fast path)
_TURN_PER_CELL = np.pi / 2  # largest heading change of an intruder over one cell, rad
_SUB_CELLS = 8  # cells of the finer grid a risky cell is searched again with
_MAX_DEPTH = 4  # levels of refinement: cells down to 8**-4 of the first grid


@dataclass(frozen=True, eq=False)
class ExactConflict:
    """Exact closest approach and first entry, arrays of shape ``(n,)`` (or the input shape).

    Attributes
    ----------
    t_first_min, d_first_min : ndarray
        Earliest local minimum of the distance on ``[0, horizon]`` (ends
        included), s from now and m.
    t_min, d_min : ndarray
        Global minimum on ``[0, horizon]`` (earliest if tied), s and m.
    t_in : ndarray
        First time with ``d < Rp``, s: 0 when inside now, ``+inf`` if never
        within the horizon.
    t_conflict, d_conflict : ndarray
        First local minimum with ``d < Rp``, else the global minimum, s and m.
    horizon : ndarray
        The span searched, s.
    """

    t_first_min: FloatArray
    d_first_min: FloatArray
    t_min: FloatArray
    d_min: FloatArray
    t_in: FloatArray
    t_conflict: FloatArray
    d_conflict: FloatArray
    horizon: FloatArray

    @property
    def conflict(self) -> NDArray[np.bool_]:
        """Separation lost within the horizon: ``t_in < inf``."""
        return np.isfinite(self.t_in)

    def reshape(self, shape: tuple[int, ...]) -> ExactConflict:
        """The same result with every array reshaped to ``shape``."""
        return ExactConflict(
            **{k: np.reshape(getattr(self, k), shape) for k in self.__dataclass_fields__}
        )


class _Evaluator(Protocol):
    """Relative state of ``n`` intruders w.r.t. the straight-flying ownship."""

    def grid(self, tau: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(g', d^2) = (q . v, |q|^2)`` at ``tau`` of shape ``(k, n)``."""
        ...

    def at(
        self, idx: IntArray, tau: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(qx, qy, vx, vy, ax, ay)`` of intruders ``idx`` at ``tau``, both ``(m,)``."""
        ...

    def take(self, idx: IntArray, t_off: FloatArray) -> _Evaluator:
        """Rows ``idx`` (repeats allowed) with their clocks started at ``t_off``."""
        ...


class _TurnEvaluator:
    """Closed-form constant turn, re-based at ``t0``: two sines per evaluation."""

    def __init__(self, model: Turn, own_p: FloatArray, own_v: FloatArray, t0: float) -> None:
        p0 = model.position(t0)
        v0 = model.velocity(t0)
        w = model.turn_rate
        straight = np.abs(w) < 1e-150  # 2 / w would overflow; the arc is a line anyway
        self.w = np.where(straight, 0.0, w)
        self.hw = 0.5 * self.w
        with np.errstate(divide="ignore"):
            self.k2 = np.where(straight, 0.0, 2.0 / np.where(straight, 1.0, w))
        self.lin = straight.astype(float)
        self.dx = p0[:, 0] - own_p[:, 0]
        self.dy = p0[:, 1] - own_p[:, 1]
        self.vx = v0[:, 0]
        self.vy = v0[:, 1]
        self.ox = own_v[:, 0]
        self.oy = own_v[:, 1]

    _FIELDS = ("w", "hw", "k2", "lin", "dx", "dy", "vx", "vy", "ox", "oy")

    def take(self, idx: IntArray, t_off: FloatArray | None = None) -> _TurnEvaluator:
        """Intruders ``idx`` only, re-based at ``t_off`` (the closed form is time-invariant)."""
        sub = copy.copy(self)
        for name in self._FIELDS:
            setattr(sub, name, getattr(self, name)[idx])
        if t_off is not None:
            sub.dx, sub.dy, sub.vx, sub.vy = sub._eval(
                t_off, sub.dx, sub.dy, sub.vx, sub.vy, sub.ox, sub.oy, sub.hw, sub.k2, sub.lin
            )
        return sub

    @staticmethod
    def _eval(
        tau: FloatArray,
        dx: FloatArray,
        dy: FloatArray,
        vx: FloatArray,
        vy: FloatArray,
        ox: FloatArray,
        oy: FloatArray,
        hw: FloatArray,
        k2: FloatArray,
        lin: FloatArray,
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        # few temporaries: this is the hot loop of the grid
        ch = np.multiply(tau, hw)
        sh = np.sin(ch)
        np.cos(ch, out=ch)
        tmp = np.empty_like(ch)
        c = np.multiply(sh, k2)  # chord length / V: t sinc(w t / 2)
        if lin.any():
            np.multiply(tau, lin, out=tmp)
            c += tmp
        ux = np.multiply(ch, vx)  # R(h) v0
        np.multiply(sh, vy, out=tmp)
        ux -= tmp
        uy = np.multiply(sh, vx)
        np.multiply(ch, vy, out=tmp)
        uy += tmp
        qx = np.multiply(c, ux)
        qx += dx
        np.multiply(ox, tau, out=tmp)
        qx -= tmp
        qy = np.multiply(c, uy, out=c)
        qy += dy
        np.multiply(oy, tau, out=tmp)
        qy -= tmp
        wx = np.multiply(ch, ux)  # intruder velocity R(2h) v0
        np.multiply(sh, uy, out=tmp)
        wx -= tmp
        wy = np.multiply(sh, ux, out=ux)
        np.multiply(ch, uy, out=uy)
        wy += uy
        return qx, qy, wx, wy

    def grid(self, tau: FloatArray) -> tuple[FloatArray, FloatArray]:
        # blocks of intruders small enough for the temporaries to stay in cache
        k, n = tau.shape
        s = np.empty((k, n))
        d2 = np.empty((k, n))
        step = max(1, _BLOCK // k)
        for a in range(0, n, step):
            b = slice(a, a + step)
            qx, qy, wx, wy = self._eval(
                tau[:, b],
                self.dx[b],
                self.dy[b],
                self.vx[b],
                self.vy[b],
                self.ox[b],
                self.oy[b],
                self.hw[b],
                self.k2[b],
                self.lin[b],
            )
            wx -= self.ox[b]
            wy -= self.oy[b]
            np.multiply(qx, wx, out=s[:, b])
            np.multiply(qy, wy, out=wx)
            s[:, b] += wx
            np.multiply(qx, qx, out=d2[:, b])
            np.multiply(qy, qy, out=wx)
            d2[:, b] += wx
        return s, d2

    def at(
        self, idx: IntArray, tau: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        ox, oy, w = self.ox[idx], self.oy[idx], self.w[idx]
        qx, qy, wx, wy = self._eval(
            tau,
            self.dx[idx],
            self.dy[idx],
            self.vx[idx],
            self.vy[idx],
            ox,
            oy,
            self.hw[idx],
            self.k2[idx],
            self.lin[idx],
        )
        ax, ay = -w * wy, w * wx
        return qx, qy, wx - ox, wy - oy, ax, ay


class _ModelEvaluator:
    """Any :class:`MotionModel`, through its methods (times as ``(c, n)`` arrays)."""

    def __init__(self, model: MotionModel, own_p: FloatArray, own_v: FloatArray, t0: float) -> None:
        self.model = model
        self.n = model.n
        self.t0 = t0
        self.px, self.py = own_p[:, 0], own_p[:, 1]
        self.ox, self.oy = own_v[:, 0], own_v[:, 1]

    def grid(self, tau: FloatArray) -> tuple[FloatArray, FloatArray]:
        t = self.t0 + tau
        p = self.model.position(t)
        v = self.model.velocity(t)
        qx = p[..., 0] - (self.px + self.ox * tau)
        qy = p[..., 1] - (self.py + self.oy * tau)
        s = qx * (v[..., 0] - self.ox) + qy * (v[..., 1] - self.oy)
        return s, qx * qx + qy * qy

    def bounds(self, horizon: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Largest sampled ``|a_lat|``, ``|turn rate|`` and ``|d a_lat / dt|`` on a pre-grid."""
        frac = np.linspace(0.0, 1.0, _PRE_NODES)
        t = self.t0 + frac[:, None] * horizon
        a_lat = self.model.lateral_acceleration(t)
        a = np.abs(a_lat)
        v = self.model.velocity(t)
        speed = np.hypot(v[..., 0], v[..., 1])
        rate = np.where(speed > 0.0, a / np.where(speed > 0.0, speed, 1.0), 0.0)
        step = np.where(horizon > 0.0, horizon * frac[1], 1.0)
        jerk = np.abs(np.diff(a_lat, axis=0)).max(axis=0) / step
        return (
            np.asarray(a.max(axis=0), dtype=float),
            np.asarray(rate.max(axis=0), dtype=float),
            np.asarray(jerk, dtype=float),
        )

    def take(self, idx: IntArray, t_off: FloatArray) -> _Evaluator:
        return _RowsEvaluator(self, idx, t_off)

    def at(
        self, idx: IntArray, tau: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        # the k-th item of an intruder goes into row k of a (c, n) time array
        order = np.argsort(idx, kind="stable")
        sidx = idx[order]
        rank = np.empty_like(idx)
        rank[order] = np.arange(idx.size) - np.searchsorted(sidx, sidx, side="left")
        rows = int(rank.max()) + 1 if idx.size else 1
        t = np.full((rows, self.n), self.t0)
        t[rank, idx] = self.t0 + tau
        p = self.model.position(t)[rank, idx]
        v = self.model.velocity(t)[rank, idx]
        a = self.model.lateral_acceleration(t)[rank, idx]
        speed = np.hypot(v[:, 0], v[:, 1])
        k = np.where(speed > 0.0, a / np.where(speed > 0.0, speed, 1.0), 0.0)
        ox, oy = self.ox[idx], self.oy[idx]
        qx = p[:, 0] - (self.px[idx] + ox * tau)
        qy = p[:, 1] - (self.py[idx] + oy * tau)
        return qx, qy, v[:, 0] - ox, v[:, 1] - oy, -k * v[:, 1], k * v[:, 0]


class _RowsEvaluator:
    """Rows of a :class:`_ModelEvaluator`: intruder ``idx[r]`` from time ``t_off[r]``."""

    def __init__(self, parent: _ModelEvaluator, idx: IntArray, t_off: FloatArray) -> None:
        self.parent, self.idx, self.t_off = parent, idx, t_off

    def grid(self, tau: FloatArray) -> tuple[FloatArray, FloatArray]:
        rows = np.broadcast_to(self.idx, tau.shape).ravel()
        qx, qy, vx, vy, _, _ = self.parent.at(rows, (tau + self.t_off).ravel())
        return (qx * vx + qy * vy).reshape(tau.shape), (qx * qx + qy * qy).reshape(tau.shape)

    def at(
        self, idx: IntArray, tau: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        return self.parent.at(self.idx[idx], tau + self.t_off[idx])

    def take(self, idx: IntArray, t_off: FloatArray) -> _Evaluator:
        return _RowsEvaluator(self.parent, self.idx[idx], self.t_off[idx] + t_off)


def _refine_min(
    ev: _Evaluator, idx: IntArray, lo: FloatArray, hi: FloatArray, t: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Zero of ``g' = q . v`` in brackets ``g'(lo) < 0 <= g'(hi)`` from ``t``: (time, d^2)."""
    lo, hi, t = lo.copy(), hi.copy(), t.copy()
    t_out = t.copy()
    d2_out = np.full(idx.size, np.inf)
    active = np.arange(idx.size)
    for _ in range(_MAX_ITER):
        if active.size == 0:
            break
        ta = t[active]
        qx, qy, vx, vy, ax, ay = ev.at(idx[active], ta)
        g1 = qx * vx + qy * vy
        g2 = vx * vx + vy * vy + qx * ax + qy * ay
        d2 = qx * qx + qy * qy
        better = d2 <= d2_out[active]  # keep the best point evaluated
        t_out[active] = np.where(better, ta, t_out[active])
        d2_out[active] = np.where(better, d2, d2_out[active])
        neg = g1 < 0.0
        lo_a = np.where(neg, ta, lo[active])
        hi_a = np.where(neg, hi[active], ta)
        lo[active] = lo_a
        hi[active] = hi_a
        curved = g2 > 0.0
        step = g1 / np.where(curved, g2, 1.0)
        tn = ta - step
        newton = curved & (tn > lo_a) & (tn < hi_a)
        tn = np.where(newton, tn, 0.5 * (lo_a + hi_a))
        tol = _TOL * (1.0 + np.abs(ta))
        done = (g1 == 0.0) | (hi_a - lo_a <= tol) | (curved & (np.abs(step) <= tol))
        t[active] = tn
        active = active[~done]
    return t_out, d2_out


def _refine_root(
    ev: _Evaluator,
    idx: IntArray,
    lo: FloatArray,
    hi: FloatArray,
    d2_lo: FloatArray,
    d2_hi: FloatArray,
    r2: FloatArray,
) -> FloatArray:
    """First root of ``d^2 - Rp^2`` in brackets with ``f(lo) >= 0 > f(hi)``."""
    lo, hi = lo.copy(), hi.copy()
    d_lo, d_hi, r = np.sqrt(d2_lo), np.sqrt(d2_hi), np.sqrt(r2)
    t = lo + (hi - lo) * ((d_lo - r) / (d_lo - d_hi))  # regula falsi in d
    active = np.arange(idx.size)
    for _ in range(_MAX_ITER):
        if active.size == 0:
            break
        ta = t[active]
        qx, qy, vx, vy, _, _ = ev.at(idx[active], ta)
        f = qx * qx + qy * qy - r2[active]
        fp = 2.0 * (qx * vx + qy * vy)
        out = f >= 0.0
        lo_a = np.where(out, ta, lo[active])
        hi_a = np.where(out, hi[active], ta)
        lo[active] = lo_a
        hi[active] = hi_a
        sloped = fp < 0.0
        step = f / np.where(sloped, fp, -1.0)
        tn = ta - step
        newton = sloped & (tn >= lo_a) & (tn <= hi_a)
        tn = np.where(newton, tn, 0.5 * (lo_a + hi_a))
        tol = _TOL * (1.0 + np.abs(ta))
        done = (f == 0.0) | (hi_a - lo_a <= tol) | (sloped & (np.abs(step) <= tol))
        t[active] = np.where(done, ta, tn)
        active = active[~done]
    return t


def _first_per_group(groups: IntArray, n: int) -> tuple[IntArray, IntArray]:
    """For a sorted group array: (group ids present, index of each one's first item)."""
    if groups.size == 0:
        return groups, groups
    starts = np.flatnonzero(np.r_[True, groups[1:] != groups[:-1]])
    return groups[starts], starts


def _cells(
    horizon: FloatArray,
    rp: FloatArray,
    accel: FloatArray,
    rate: FloatArray,
    resolution: float,
    max_cells: int,
) -> IntArray:
    """Grid cells each intruder needs: a power of two in ``[MIN_CELLS, max_cells]``."""
    e_tol = resolution * np.maximum(rp, 1.0)
    by_curvature = horizon * np.sqrt(accel / (8.0 * e_tol))
    by_turn = horizon * rate / _TURN_PER_CELL
    need = np.minimum(np.maximum(by_curvature, by_turn), max_cells)
    # round up on a ladder 8, 12, 16, 24, 32, ... so that few groups form
    octave = 2.0 ** np.floor(np.log2(np.maximum(need, 1.0)))
    cells = np.where(
        need <= octave, octave, np.where(need <= 1.5 * octave, 1.5 * octave, 2 * octave)
    )
    return np.clip(cells, MIN_CELLS, max_cells).astype(np.intp)


def _risky_cells(
    ev: _Evaluator,
    tau: FloatArray,
    s: FloatArray,
    d2: FloatArray,
    d2_min: FloatArray,
    r2: FloatArray,
    entry_cell: IntArray,
    h: FloatArray,
    bounds: tuple[FloatArray, FloatArray, FloatArray],
) -> tuple[IntArray, IntArray]:
    """``(intruder, cell)`` of the cells to search again.

    A cell is a *candidate* if its nodes do not keep the distance above the
    best minimum found (or above ``Rp`` up to the first entry): from the nearer
    node the relative motion deviates from straight by at most ``e = A h^2 / 8``,
    so ``d >= min(d_j, d_j+1) - e``. A candidate is *risky* unless a Taylor
    bound on ``g'`` (from ``g'`` and ``g''`` at its nodes and the bound
    ``3 |v| A + |q| (A |w| + J)`` on the third derivative of ``g``) proves that
    the signs of ``g'`` at the nodes tell the whole story: no minimum between
    the nodes that the brackets miss. Straight relative motion (``A = 0``) has
    none.
    """
    accel, rate, jerk = bounds
    k = s.shape[0] - 1
    e = accel * h * h / 8.0
    curved = accel > 0.0
    low = np.minimum(d2[:-1], d2[1:])
    cand = low < np.where(curved, (np.sqrt(d2_min) + e) ** 2, -1.0)
    # up to the entry cell, also cells that could dip below Rp (where Rp > the minimum)
    cols = np.flatnonzero(curved & (d2_min < r2))
    if cols.size:
        upto = np.arange(k)[:, None] <= entry_cell[cols]
        cand[:, cols] |= upto & (low[:, cols] < (np.sqrt(r2[cols]) + e[cols]) ** 2)
    cj, ci = np.nonzero(cand)
    if ci.size == 0:
        return ci, cj
    m = ci.size
    qx, qy, vx, vy, ax, ay = ev.at(np.r_[ci, ci], np.r_[tau[cj, ci], tau[cj + 1, ci]])
    vv = vx * vx + vy * vy
    g2 = vv + qx * ax + qy * ay
    g2a, g2b = g2[:m], g2[m:]
    a, om, jk, hc = accel[ci], rate[ci], jerk[ci], h[ci]
    w_max = np.sqrt(np.maximum(vv[:m], vv[m:])) + a * hc
    q_max = np.sqrt(np.maximum(d2[cj, ci], d2[cj + 1, ci])) + w_max * hc
    g3 = 3.0 * w_max * a + q_max * (a * om + jk)
    hh = 0.5 * hc
    rem = 0.5 * g3 * hh * hh
    sa, sb = s[cj, ci], s[cj + 1, ci]
    na, nb = sa < 0.0, sb < 0.0
    safe = (~na & ~nb) & (sa + g2a * hh - rem > 0.0) & (sb - g2b * hh - rem > 0.0)
    safe |= (na & nb) & (sa + g2a * hh + rem < 0.0) & (sb - g2b * hh + rem < 0.0)
    safe |= (na & ~nb) & (g2a - g3 * hh > 0.0) & (g2b - g3 * hh > 0.0)
    safe |= (~na & nb) & (g2a + g3 * hh < 0.0) & (g2b + g3 * hh < 0.0)
    return ci[~safe], cj[~safe]


def _solve(
    ev: _Evaluator,
    n: int,
    horizon: FloatArray,
    rp: FloatArray,
    k: int,
    bounds: tuple[FloatArray, FloatArray, FloatArray],
    depth: int = 0,
) -> ExactConflict:
    ar = np.arange(n)
    tau = np.linspace(0.0, 1.0, k + 1)[:, None] * horizon
    s, d2 = ev.grid(tau)
    r2 = rp * rp
    # g'(0) = 0 exactly (e.g. parallel flight): closing just after 0 if g''(0) < 0
    iz = np.flatnonzero(s[0] == 0.0)
    if iz.size:
        qx, qy, vx, vy, ax, ay = ev.at(iz, np.zeros(iz.size))
        concave = vx * vx + vy * vy + qx * ax + qy * ay < 0.0
        s[0, iz[concave]] = -np.finfo(float).tiny

    # 1. bracket: g' from < 0 to >= 0 across a cell; items sorted by (intruder, cell)
    neg = s < 0.0
    ii, jj = np.nonzero((neg[:-1] & ~neg[1:]).T)
    lo = tau[jj, ii]
    hi = tau[jj + 1, ii]
    s_lo, s_hi = s[jj, ii], s[jj + 1, ii]
    start = np.maximum(lo + (hi - lo) * (s_lo / (s_lo - s_hi)), lo + 1e-3 * (hi - lo))
    t_star, d2_star = _refine_min(ev, ii, lo, hi, start)

    # global minimum: nodes and refined minima
    jmin = np.argmin(d2, axis=0)
    d2_min = d2[jmin, ar]
    t_min = tau[jmin, ar]
    if ii.size:
        best = np.full(n, np.inf)
        np.minimum.at(best, ii, d2_star)
        is_best = d2_star == best[ii]
        t_best = np.full(n, np.inf)
        np.minimum.at(t_best, ii[is_best], t_star[is_best])
        use = (best < d2_min) | ((best == d2_min) & (t_best < t_min))
        d2_min = np.where(use, best, d2_min)
        t_min = np.where(use, t_best, t_min)

    # earliest local minimum: t = 0 if not closing, else the first refined one, else H
    closing0 = neg[0]
    t_first = np.where(closing0, horizon, 0.0)
    d2_first = np.where(closing0, d2[k], d2[0])
    grp, first = _first_per_group(ii, n)
    pick = closing0[grp]
    t_first[grp[pick]] = t_star[first[pick]]
    d2_first[grp[pick]] = d2_star[first[pick]]

    # first local minimum below Rp: t = 0 (not closing, inside), a refined one, or H
    t_conf = t_min.copy()
    d2_conf = d2_min.copy()
    end_in = neg[k] & (d2[k] < r2)
    t_conf = np.where(end_in, horizon, t_conf)
    d2_conf = np.where(end_in, d2[k], d2_conf)
    below_item = d2_star < r2[ii]
    grp_b, first_b = _first_per_group(ii[below_item], n)
    sel_b = np.flatnonzero(below_item)[first_b]
    t_conf[grp_b] = t_star[sel_b]
    d2_conf[grp_b] = d2_star[sel_b]
    start_in = ~closing0 & (d2[0] < r2)
    t_conf = np.where(start_in, 0.0, t_conf)
    d2_conf = np.where(start_in, d2[0], d2_conf)

    # first entry: node bracket [j - 1, j] at the first node inside, unless a refined
    # minimum below Rp comes in an earlier (or the same) cell: bracket [cell start, t*]
    below = d2 < r2
    any_below = below.any(axis=0)
    jn = np.argmax(below, axis=0)
    inside0 = below[0]
    t_in = np.where(inside0, 0.0, np.inf)
    b_lo = np.zeros(n)
    b_hi = np.zeros(n)
    b_d2lo = np.ones(n)
    b_d2hi = np.zeros(n)
    node = any_below & ~inside0
    jprev = np.maximum(jn - 1, 0)
    b_lo = np.where(node, tau[jprev, ar], b_lo)
    b_hi = np.where(node, tau[jn, ar], b_hi)
    b_d2lo = np.where(node, d2[jprev, ar], b_d2lo)
    b_d2hi = np.where(node, d2[jn, ar], b_d2hi)
    use_item = np.zeros(n, dtype=bool)
    use_item[grp_b] = jj[sel_b] < np.where(any_below, jn, k + 1)[grp_b]
    use_item &= ~inside0
    g = grp_b[use_item[grp_b]]
    it = sel_b[use_item[grp_b]]
    b_lo[g] = lo[it]
    b_hi[g] = t_star[it]
    b_d2lo[g] = d2[jj[it], g]
    b_d2hi[g] = d2_star[it]
    todo = np.flatnonzero(node | use_item)
    if todo.size:
        t_in[todo] = _refine_root(
            ev, todo, b_lo[todo], b_hi[todo], b_d2lo[todo], b_d2hi[todo], r2[todo]
        )

    # 3. cells that could hide a minimum below the best one, or an earlier entry, and
    #    whose nodes do not rule it out: searched again on a finer grid
    if depth < _MAX_DEPTH:
        entry_cell = np.where(inside0, -1, np.where(node, jn - 1, k))
        entry_cell[g] = jj[it]
        ci, cj = _risky_cells(ev, tau, s, d2, d2_min, r2, entry_cell, horizon / k, bounds)
        if ci.size:
            t_off = tau[cj, ci]
            part = _solve(
                ev.take(ci, t_off),
                ci.size,
                horizon[ci] / k,
                rp[ci],
                _SUB_CELLS,
                (bounds[0][ci], bounds[1][ci], bounds[2][ci]),
                depth + 1,
            )
            # a lower minimum
            sub2 = part.d_min**2
            best = np.full(n, np.inf)
            np.minimum.at(best, ci, sub2)
            at_best = sub2 == best[ci]
            t_best = np.full(n, np.inf)
            np.minimum.at(t_best, ci[at_best], t_off[at_best] + part.t_min[at_best])
            lower = best < d2_min
            d2_min = np.where(lower, best, d2_min)
            t_min = np.where(lower, t_best, t_min)
            # an earlier entry, and the first minimum of that intrusion
            t_entry = t_off + part.t_in
            first_in = np.full(n, np.inf)
            np.minimum.at(first_in, ci, t_entry)
            earlier = first_in < t_in
            t_in = np.where(earlier, first_in, t_in)
            src = np.flatnonzero(earlier[ci] & (t_entry == first_in[ci]))
            src = src[part.d_conflict[src] ** 2 < r2[ci[src]]]
            t_conf[ci[src]] = t_off[src] + part.t_conflict[src]
            d2_conf[ci[src]] = part.d_conflict[src] ** 2
            # no conflict: the conflict minimum is the global one
            none = ~np.isfinite(t_in)
            t_conf = np.where(none, t_min, t_conf)
            d2_conf = np.where(none, d2_min, d2_conf)
            # an earlier interior local minimum
            inner = (part.t_first_min > 0.0) & (part.t_first_min < part.horizon)
            t_loc = np.where(inner, t_off + part.t_first_min, np.inf)
            first_loc = np.full(n, np.inf)
            np.minimum.at(first_loc, ci, t_loc)
            sooner = first_loc < t_first
            src = np.flatnonzero(sooner[ci] & (t_loc == first_loc[ci]))
            t_first[ci[src]] = t_loc[src]
            d2_first[ci[src]] = part.d_first_min[src] ** 2

    return ExactConflict(
        t_first_min=t_first,
        d_first_min=np.sqrt(d2_first),
        t_min=t_min,
        d_min=np.sqrt(d2_min),
        t_in=t_in,
        t_conflict=t_conf,
        d_conflict=np.sqrt(d2_conf),
        horizon=horizon,
    )


def _per_intruder(value: ArrayLike, n: int, field: str, *, unit: str) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    try:
        arr = np.broadcast_to(arr, (n,))
    except ValueError:
        raise InputError(
            f"expected a scalar or {n} values, got shape {arr.shape}", field=field
        ) from None
    if not np.all(np.isfinite(arr) & (arr >= 0.0)):
        raise InputError(f"must be finite and >= 0 ({unit})", field=field, value=value)
    return np.array(arr)


def _own(value: ArrayLike, n: int, field: str) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise InputError(f"expected shape (n, 2) or (2,), got {arr.shape}", field=field)
    try:
        arr = np.broadcast_to(arr, (n, 2))
    except ValueError:
        raise InputError(f"expected shape ({n}, 2) or (2,), got {arr.shape}", field=field) from None
    if not np.isfinite(arr).all():
        raise InputError("must be finite", field=field, value=float(arr[~np.isfinite(arr)][0]))
    return arr


def exact_conflict(
    own_position: ArrayLike,
    own_velocity: ArrayLike,
    motion: MotionModel,
    radius: ArrayLike,
    *,
    horizon: ArrayLike,
    t0: float = 0.0,
    resolution: float = DEFAULT_RESOLUTION,
    max_acceleration: ArrayLike | None = None,
    max_cells: int = MAX_CELLS,
) -> ExactConflict:
    """Exact minima of distance and first entry, ownship straight against any motion model.

    Parameters
    ----------
    own_position, own_velocity : array_like, shape (n, 2) or (2,)
        Ownship position, m, and velocity, m/s, at ``t0``; it flies straight.
    motion : MotionModel
        ``n`` intruders, evaluated at absolute times ``t0 + tau``.
    radius : float or array_like, shape (n,)
        Protected radius ``Rp``, m, >= 0.
    horizon : float or array_like, shape (n,)
        Span searched, s: ``tau`` in ``[0, horizon]``; finite, >= 0.
    t0 : float, optional
        Absolute time of "now" in the model's clock, s.
    resolution : float, optional
        Curvature error allowed on the grid, as a fraction of ``Rp`` (see the
        module docstring); smaller is finer and slower.
    max_acceleration : float or array_like, shape (n,), optional
        Bound on the intruders' acceleration, m/s^2, for the grid step. By
        default the model's own (:class:`~uavoid.motion.Turn`) or the largest
        sampled lateral acceleration.
    max_cells : int, optional
        Cap on grid cells per intruder.

    Returns
    -------
    ExactConflict
        Arrays of shape ``(n,)``.

    Raises
    ------
    InputError
        For bad shapes or non-finite, negative values.

    Examples
    --------
    An intruder circles ``O_c = (5000, 0)`` m at radius 1 km and 100 m/s,
    phased to be at (6000, 0) when the ownship gets there at t = 60 s. The
    earliest minimum (about 900 m, on the near side) is not the conflict:

    >>> from uavoid.motion import Turn
    >>> th = -6.0  # the intruder's bearing from O_c at t = 0, rad
    >>> m = Turn([[5000 + 1000 * np.cos(th), 1000 * np.sin(th)]], heading=th + np.pi / 2,
    ...          speed=100.0, lateral_acceleration=10.0)
    >>> r = exact_conflict([0.0, 0.0], [100.0, 0.0], m, 300.0, horizon=120.0)
    >>> round(float(r.t_first_min[0]), 2), round(float(r.d_first_min[0]), 1)
    (33.43, 901.8)
    >>> round(float(r.t_in[0]), 2), round(float(r.t_min[0]), 6), round(float(r.d_min[0]), 6)
    (57.75, 60.0, 0.0)
    """
    n = int(motion.n)
    own_p = _own(own_position, n, "own_position")
    own_v = _own(own_velocity, n, "own_velocity")
    rp = _per_intruder(radius, n, "radius", unit="m")
    span = _per_intruder(horizon, n, "horizon", unit="s")
    if not np.isfinite(t0):
        raise InputError("must be finite (s)", field="t0", value=t0)
    if not resolution > 0.0:
        raise InputError("must be > 0", field="resolution", value=resolution)
    if int(max_cells) < MIN_CELLS:
        raise InputError(f"must be >= {MIN_CELLS}", field="max_cells", value=max_cells)
    bound = (
        None
        if max_acceleration is None
        else _per_intruder(max_acceleration, n, "max_acceleration", unit="m/s^2")
    )
    fields = ExactConflict.__dataclass_fields__
    if isinstance(motion, Turn):
        # closed form; intruders grouped by the number of cells they need
        tev = _TurnEvaluator(motion, own_p, own_v, float(t0))
        accel = np.abs(motion.accel) if bound is None else bound
        rate = np.abs(tev.w)
        jerk = np.zeros(n)
        cells = _cells(span, rp, accel, rate, float(resolution), int(max_cells))
        groups = np.unique(cells)
        if groups.size == 1:
            return _solve(tev, n, span, rp, int(groups[0]), (accel, rate, jerk))
        out = {name: np.empty(n) for name in fields}
        for k in groups:
            idx = np.flatnonzero(cells == k)
            sub = (accel[idx], rate[idx], jerk[idx])
            part = _solve(tev.take(idx), idx.size, span[idx], rp[idx], int(k), sub)
            for name in fields:
                out[name][idx] = getattr(part, name)
        return ExactConflict(**out)
    mev = _ModelEvaluator(motion, own_p, own_v, float(t0))
    accel, rate, jerk = mev.bounds(span)
    if bound is not None:
        accel = bound
    cells = _cells(span, rp, accel, rate, float(resolution), int(max_cells))
    return _solve(mev, n, span, rp, int(cells.max(initial=MIN_CELLS)), (accel, rate, jerk))


def natural_span(
    own_position: ArrayLike,
    own_velocity: ArrayLike,
    intruder_position: ArrayLike,
    intruder_velocity: ArrayLike,
    intruder_acceleration: ArrayLike,
) -> FloatArray:
    """A span, s, beyond which a constant-turn (or straight) intruder gets no closer.

    Arrays of shape ``(n, 2)`` / ``(n,)``. With ``U = |p_T - p_I|`` (the current
    range, an upper bound on the minimum) the distance exceeds ``U`` once the
    ownship is farther than ``R_T + U`` from the turn centre, i.e. after
    ``t_m + sqrt((R_T + U)^2 - R_m^2) / V_I``; so every minimum not above the
    current range, the first entry and the first conflict lie before it. A
    straight pair has its single minimum at ``t_cpa``: span ``2 t_cpa`` (0 when
    diverging). An ownship at rest sees the turning intruder periodically:
    one turn, ``2 pi / |w|``.
    """
    p = np.asarray(own_position, dtype=float)
    v = np.asarray(own_velocity, dtype=float)
    intruder_position = np.asarray(intruder_position, dtype=float)
    intruder_velocity = np.asarray(intruder_velocity, dtype=float)
    w, speed_t = _turn_rate(intruder_velocity, np.asarray(intruder_acceleration, dtype=float))
    turning = w != 0.0
    inv = np.where(turning, 1.0 / np.where(turning, w, 1.0), 0.0)
    rx = intruder_position[:, 0] - inv * intruder_velocity[:, 1] - p[:, 0]
    ry = intruder_position[:, 1] + inv * intruder_velocity[:, 0] - p[:, 1]
    vi2 = v[:, 0] ** 2 + v[:, 1] ** 2
    moving = vi2 > 0.0
    t_m = np.where(moving, (rx * v[:, 0] + ry * v[:, 1]) / np.where(moving, vi2, 1.0), 0.0)
    r_m = np.hypot(rx - v[:, 0] * t_m, ry - v[:, 1] * t_m)
    u = np.hypot(intruder_position[:, 0] - p[:, 0], intruder_position[:, 1] - p[:, 1])
    r_t = speed_t * np.abs(inv)
    half = np.sqrt(np.maximum((r_t + u - r_m) * (r_t + u + r_m), 0.0))
    turn_span = np.where(
        moving,
        t_m + half / np.where(moving, np.sqrt(vi2), 1.0),
        2.0 * np.pi * np.abs(inv) * np.where(turning, 1.0, 0.0),
    )
    sx, sy = intruder_position[:, 0] - p[:, 0], intruder_position[:, 1] - p[:, 1]
    dvx, dvy = intruder_velocity[:, 0] - v[:, 0], intruder_velocity[:, 1] - v[:, 1]
    dv2 = dvx * dvx + dvy * dvy
    t_cpa = np.where(dv2 > 0.0, -(sx * dvx + sy * dvy) / np.where(dv2 > 0.0, dv2, 1.0), 0.0)
    straight_span = 2.0 * np.maximum(t_cpa, 0.0)
    return np.maximum(np.where(turning, turn_span, straight_span), 0.0)


def exact_turning(
    own_position: ArrayLike,
    own_velocity: ArrayLike,
    intruder_position: ArrayLike,
    intruder_velocity: ArrayLike,
    intruder_acceleration: ArrayLike,
    radius: ArrayLike,
    *,
    horizon: float = np.inf,
    resolution: float = DEFAULT_RESOLUTION,
    max_cells: int = MAX_CELLS,
) -> ExactConflict:
    """Exact conflict against the constant-turn prediction from a sensed state.

    The intruder keeps its speed and lateral acceleration
    (:meth:`uavoid.motion.Turn.from_state`); static and straight intruders are
    the ``a = 0`` case. With ``horizon = inf`` each pair is searched over its
    :func:`natural_span`, which holds every minimum not above the current
    range, the first entry and the first conflict (so ``t_min, d_min`` are the
    global minimum over all future time whenever it is below the current
    range); a finite horizon caps that span.

    Parameters
    ----------
    own_position, own_velocity : array_like, shape (..., 2)
        Ownship position, m, and velocity, m/s; it flies straight.
    intruder_position, intruder_velocity : array_like, shape (..., 2)
        Intruder position, m, and velocity, m/s.
    intruder_acceleration : array_like, shape (...)
        Lateral acceleration, m/s^2, positive LEFT.
    radius : float or array_like, shape (...)
        Protected radius, m, >= 0.
    horizon : float, optional
        Look-ahead cap, s, > 0.
    resolution, max_cells
        As for :func:`exact_conflict`.

    Returns
    -------
    ExactConflict
        Arrays of the broadcast shape ``(...)`` of the inputs.

    Examples
    --------
    >>> r = exact_turning([0.0, 0.0], [100.0, 0.0], [10_000.0, 30.0], [-100.0, 0.0], 0.0, 50.0)
    >>> [round(float(x), 9) for x in (r.t_min, r.d_min, r.t_in)]
    [50.0, 30.0, 49.8]
    """
    p_i = _vec(own_position, "own_position")
    v_i = _vec(own_velocity, "own_velocity")
    p_t = _vec(intruder_position, "intruder_position")
    v_t = _vec(intruder_velocity, "intruder_velocity")
    a_t = _num(intruder_acceleration, "intruder_acceleration")
    rp = np.asarray(radius, dtype=float)
    horizon = float(horizon)
    if not horizon > 0.0:
        raise InputError("must be > 0 (s)", field="horizon", value=horizon)
    try:
        shape = np.broadcast_shapes(
            p_i.shape[:-1], v_i.shape[:-1], p_t.shape[:-1], v_t.shape[:-1], a_t.shape, rp.shape
        )
    except ValueError:
        raise InputError("input shapes do not broadcast", field="intruder_position") from None

    def flat(a: FloatArray, tail: tuple[int, ...] = ()) -> FloatArray:
        return np.broadcast_to(a, shape + tail).reshape((-1, *tail))

    p_i, v_i, p_t, v_t = (flat(a, (2,)) for a in (p_i, v_i, p_t, v_t))
    a_t = flat(a_t)
    w, _ = _turn_rate(v_t, a_t)
    a_eff = np.where(w != 0.0, a_t, 0.0)  # what the paper's side treats as straight, too
    span = np.minimum(natural_span(p_i, v_i, p_t, v_t, a_eff), horizon)
    model = Turn.from_state(p_t, v_t, a_eff) if p_t.shape[0] else None
    if model is None:
        empty = np.zeros(shape)
        return ExactConflict(empty, empty, empty, empty, empty, empty, empty, empty)
    res = exact_conflict(
        p_i,
        v_i,
        model,
        flat(rp),
        horizon=span,
        resolution=resolution,
        max_cells=max_cells,
    )
    return res.reshape(shape)
