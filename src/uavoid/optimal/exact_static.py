"""Exact minimum-time path around one static circular obstacle.

Model: a point mass at constant speed ``V`` with heading ``psi`` (counter-clockwise
from east), ``psidot = u``, ``|u| <= C``, so the tightest turn has radius
``r = V / C``. It flies from a start pose to a goal point (final heading free)
and must keep its distance to the obstacle centre ``c`` at least ``R`` at every
instant. Minimum time is minimum length, since the speed is constant.

How the optimum is found (closed-form geometry plus 1-D searches, no solver):

* ``direct``: the obstacle-free Dubins path to a point, a maximum-rate turn then a
  straight line (CS), or two opposite maximum-rate turns (CC) when the goal lies
  inside a turning circle. If the shortest of these clears the circle it is the
  optimum and nothing else is tried.
* wrap, ``r <= R`` (``C >= V/R``): a maximum-rate turn, a tangent line, an arc of
  the safety circle itself at ``|u| = V/R``, then the tangent to the goal; closed
  form, for both initial turns and both sides.
* touching paths, the general case: a contact pose Q(phi) is a point of the safety
  circle with the tangent heading. The path is a Dubins path (CSC or CCC) from the
  start to Q(a), then, if ``r <= R``, the arc of the safety circle from a to b,
  then a Dubins path to a point (CS or CC) from Q(b) to the goal. When ``r > R``
  the circle cannot be followed and a = b: the contact is a single touch by a
  maximum-rate arc whose circle encloses the safety circle (or, near the circle,
  one that touches it from outside while turning away). The contact angles are
  found by a grid over phi refined by bracket shrinking; for ``r <= R`` the
  two-angle search is separable, so it stays 1-D. This family contains the
  wrap paths above and covers starts and goals close to the circle, where the
  initial turn or the final tangent of the simple wrap would cut into it.
* goal exactly on the circle: the path may also end along the tangent there (a
  Dubins path to a pose on that tangent, then straight to the goal; 1-D search
  over the length of the straight).

Every candidate is checked against the obstacle with the exact minimum distance of
each arc and line (not sampled, so nothing can slip between samples), and the
shortest feasible one is returned. Paths with two separate contacts are not
searched; random-shooting checks found none shorter, even for starts and goals on
the circle.

Side convention: ``side="left"`` means the aircraft passes to the LEFT of the
obstacle (the obstacle is on the aircraft's right; it goes round it clockwise, the
contact arc has ``u < 0``), as the paper's left tangent heading
``theta_c + theta``; ``side="right"`` is the mirror image (counter-clockwise round
the obstacle, ``u > 0`` on the contact arc).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.errors import InputError, NoSolutionError

__all__ = ["ExactPath", "PathSegment", "exact_static_optimum"]

_TWO_PI = 2.0 * math.pi
_ANGLE_EPS = 1e-10
"""Arc sweeps within this of 0 or 2 pi (rad) are taken as no turn at all."""
_REL_TOL = 1e-11
"""Length tolerance relative to the problem's size (feasibility, degenerate tangents)."""
_MAX_SAMPLES = 5_000_000
_PHI_GRID = 720
_ZOOM_POINTS = 101


@dataclass(frozen=True)
class PathSegment:
    """One piece of an :class:`ExactPath`: a constant-rate arc or a straight line.

    Attributes
    ----------
    kind : str
        ``"arc"`` or ``"line"``.
    turn_rate : float
        Turn rate ``u`` on the piece (rad/s, positive left); 0 for a line.
    duration_s : float
        Time spent on the piece (s).
    length_m : float
        Length of the piece (m).
    start_time_s : float
        Time at which the piece begins (s).
    x0_m, y0_m : float
        Position at the start of the piece (m).
    psi0_rad : float
        Heading at the start of the piece (rad, counter-clockwise from east).
    radius_m : float
        Radius of the arc (m); ``inf`` for a line.
    """

    kind: str
    turn_rate: float
    duration_s: float
    length_m: float
    start_time_s: float
    x0_m: float
    y0_m: float
    psi0_rad: float
    radius_m: float


@dataclass(frozen=True)
class ExactPath:
    """The minimum-time path around one static circular obstacle.

    Attributes
    ----------
    time_s : float
        Minimum arrival time (s).
    length_m : float
        Path length (m), ``speed * time_s``.
    side : str
        ``"left"`` (the aircraft passes to the left of the obstacle, going round it
        clockwise), ``"right"`` (counter-clockwise) or ``"direct"`` (the obstacle is
        not in the way).
    segments : tuple of PathSegment
        The pieces in order; zero-length pieces are left out.
    t, x, y, psi, u : ndarray, shape (n,)
        The path sampled every ``sample_dt`` seconds from 0, plus the arrival time as
        the last sample: time (s), position (m), heading (rad, unwrapped, continuous)
        and turn rate (rad/s, piecewise constant, the value of the piece that starts
        at or contains each sample).
    method : str
        ``"exact-static"``.
    """

    time_s: float
    length_m: float
    side: str
    segments: tuple[PathSegment, ...]
    t: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    psi: NDArray[np.float64]
    u: NDArray[np.float64]
    method: str = "exact-static"


class _Piece(NamedTuple):
    """A piece before integration: ``turn`` is +1 (left), -1 (right) or 0 (line)."""

    turn: int
    radius: float  # inf for a line
    length: float


class _Candidate(NamedTuple):
    length: float
    side: str
    pieces: tuple[_Piece, ...]


# --------------------------------------------------------------------------- validation


def _positive(value: float, field: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError("must be a positive finite number", field=field, value=value) from None
    if not (math.isfinite(v) and v > 0.0):
        raise InputError("must be a positive finite number", field=field, value=value)
    return v


def _point(value: ArrayLike, field: str) -> NDArray[np.float64]:
    try:
        p = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(
            "must be a finite (x, y) pair in metres", field=field, value=value
        ) from None
    if p.shape != (2,) or not np.all(np.isfinite(p)):
        raise InputError("must be a finite (x, y) pair in metres", field=field, value=value)
    return p


def _finite(value: float, field: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError("must be a finite number", field=field, value=value) from None
    if not math.isfinite(v):
        raise InputError("must be a finite number", field=field, value=value)
    return v


# --------------------------------------------------------------------------- geometry
#
# Everything below is vectorised: poses are arrays of shape (n, 2) and (n,), and a
# family of paths ("word") is a _Batch of n paths with the same piece kinds.


class _Batch(NamedTuple):
    """n paths of one word: ``length`` (n,) is inf where the word does not exist."""

    length: NDArray[np.float64]
    pieces: tuple[tuple[int, float, NDArray[np.float64]], ...]  # (turn, radius, lengths)


def _normal(psi: NDArray[np.float64] | float) -> NDArray[np.float64]:
    """Left unit normal(s) of heading(s) ``psi``, shape (..., 2)."""
    psi = np.asarray(psi, dtype=float)
    return np.stack([-np.sin(psi), np.cos(psi)], axis=-1)


def _unit(psi: NDArray[np.float64] | float) -> NDArray[np.float64]:
    psi = np.asarray(psi, dtype=float)
    return np.stack([np.cos(psi), np.sin(psi)], axis=-1)


def _angle(v: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(np.arctan2(v[..., 1], v[..., 0]), dtype=np.float64)


def _sweep(delta: NDArray[np.float64] | float, turn: int) -> NDArray[np.float64]:
    """Angle (rad, in [0, 2 pi)) turned through in direction ``turn`` to change by ``delta``."""
    a = np.mod(turn * np.asarray(delta, dtype=float), _TWO_PI)
    return np.where(a > _TWO_PI - _ANGLE_EPS, 0.0, a)


def _tangent(
    o1: NDArray[np.float64],
    r1: float,
    s1: int,
    o2: NDArray[np.float64],
    r2: float,
    s2: int,
    tol: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Directed common tangent from circle 1 to circle 2.

    Circle ``i`` has centre ``oi`` (shape (..., 2)), radius ``ri`` (0 for a point) and
    is travelled in direction ``si`` (+1 counter-clockwise). The line leaves circle 1
    and reaches circle 2 tangentially, both travelled in their own direction: with
    heading ``theta``, ``o2 - o1 = L e(theta) + (s2 r2 - s1 r1) n(theta)``.

    Returns the line's heading (rad), its length (m) and whether it exists.
    """
    d = np.asarray(o2, dtype=float) - np.asarray(o1, dtype=float)
    k = s2 * r2 - s1 * r1
    d2 = np.einsum("...i,...i->...", d, d)
    h2 = d2 - k * k
    ok = (h2 >= -2.0 * (abs(k) + tol) * tol) & ~((d2 <= tol * tol) & (abs(k) <= tol))
    length = np.sqrt(np.maximum(h2, 0.0))
    heading = np.arctan2(d[..., 1], d[..., 0]) - np.arctan2(k, length)
    return heading, length, ok


def _advance(
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    turn: int,
    radius: float,
    length: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Pose after a piece (arc of ``radius`` in direction ``turn``, or a line if 0)."""
    if turn == 0:
        return p + length[..., None] * _unit(psi), psi
    psi1 = psi + turn * length / radius
    sr = turn * radius
    step = np.stack([np.sin(psi1) - np.sin(psi), np.cos(psi) - np.cos(psi1)], axis=-1)
    return p + sr * step, psi1


def _piece_clearance(
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    turn: int,
    radius: float,
    length: NDArray[np.float64],
    c: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Exact minimum distance from ``c`` along a piece starting at pose (p, psi)."""
    if turn == 0:
        e = _unit(psi)
        tau = np.clip(np.einsum("...i,...i->...", c - p, e), 0.0, length)
        q = p + tau[..., None] * e - c
        return np.asarray(np.hypot(q[..., 0], q[..., 1]), dtype=np.float64)
    o = p + turn * radius * _normal(psi)
    oc = c - o
    doc = np.hypot(oc[..., 0], oc[..., 1])
    beta0 = psi - turn * math.pi / 2.0
    inside = np.mod(turn * (_angle(oc) - beta0), _TWO_PI) <= length / radius
    p1, _ = _advance(p, psi, turn, radius, length)
    d_ends = np.minimum(
        np.hypot(p[..., 0] - c[0], p[..., 1] - c[1]), np.hypot(p1[..., 0] - c[0], p1[..., 1] - c[1])
    )
    return np.asarray(np.where(inside, np.abs(radius - doc), d_ends), dtype=np.float64)


def _feasible(
    batch: _Batch,
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    c: NDArray[np.float64],
    big_r: float,
    tol: float,
) -> _Batch:
    """The same batch with ``length`` set to inf wherever a piece enters the circle."""
    ok = np.isfinite(batch.length)
    for turn, radius, length in batch.pieces:
        ell = np.where(ok, length, 0.0)
        ok &= _piece_clearance(p, psi, turn, radius, ell, c) >= big_r - tol
        p, psi = _advance(p, psi, turn, radius, ell)
    return _Batch(np.where(ok, batch.length, math.inf), batch.pieces)


def _words_to_point(
    p: NDArray[np.float64], psi: NDArray[np.float64], g: NDArray[np.float64], r: float, tol: float
) -> list[_Batch]:
    """Dubins paths from poses (p, psi) to the point g: CS and CC, each turn first."""
    out: list[_Batch] = []
    inf = math.inf
    for s in (1, -1):
        o1 = p + s * r * _normal(psi)
        th, length, ok = _tangent(o1, r, s, g, 0.0, 0, tol)
        a = _sweep(th - psi, s)
        out.append(_Batch(np.where(ok, r * a + length, inf), ((s, r, r * a), (0, inf, length))))
        # CC: o2 at 2r from o1 and at r from g (turn s, then -s).
        dv = g - o1
        d = np.hypot(dv[..., 0], dv[..., 1])
        ok = (d >= r - tol) & (d <= 3.0 * r + tol) & (d > 0.0)
        ds = np.where(d > 0.0, d, 1.0)
        ex = dv / ds[..., None]
        ey = np.stack([-ex[..., 1], ex[..., 0]], axis=-1)
        along = (ds * ds + 3.0 * r * r) / (2.0 * ds)
        h = np.sqrt(np.maximum(4.0 * r * r - along * along, 0.0))
        for sign in (1.0, -1.0):
            o2 = o1 + along[..., None] * ex + sign * h[..., None] * ey
            j = 0.5 * (o1 + o2)
            a = _sweep(_angle(j - o1) + s * math.pi / 2.0 - psi, s)
            b = _sweep(_angle(g - o2) - _angle(j - o2), -s)
            out.append(_Batch(np.where(ok, r * (a + b), inf), ((s, r, r * a), (-s, r, r * b))))
    return out


def _words_to_pose(
    p: NDArray[np.float64],
    psi: NDArray[np.float64],
    q: NDArray[np.float64],
    psiq: NDArray[np.float64],
    r: float,
    tol: float,
) -> list[_Batch]:
    """Dubins paths between poses: the four CSC words and the two CCC words (x2)."""
    out: list[_Batch] = []
    inf = math.inf
    for s1 in (1, -1):
        o1 = p + s1 * r * _normal(psi)
        for s3 in (1, -1):
            o3 = q + s3 * r * _normal(psiq)
            th, length, ok = _tangent(o1, r, s1, o3, r, s3, tol)
            a1, a3 = _sweep(th - psi, s1), _sweep(psiq - th, s3)
            if s1 == s3:  # both on one circle: a single arc
                dv = o3 - o1
                same = np.hypot(dv[..., 0], dv[..., 1]) <= tol
                a1 = np.where(same, _sweep(psiq - psi, s1), a1)
                a3 = np.where(same, 0.0, a3)
                length = np.where(same, 0.0, length)
                ok = ok | same
            total = np.where(ok, r * (a1 + a3) + length, inf)
            out.append(_Batch(total, ((s1, r, r * a1), (0, inf, length), (s3, r, r * a3))))
        o3 = q + s1 * r * _normal(psiq)
        dv = o3 - o1
        d = np.hypot(dv[..., 0], dv[..., 1])
        ok = (d > tol) & (d <= 4.0 * r + tol)
        ds = np.where(d > 0.0, d, 1.0)
        ey = np.stack([-dv[..., 1], dv[..., 0]], axis=-1) / ds[..., None]
        h = np.sqrt(np.maximum(4.0 * r * r - 0.25 * d * d, 0.0))
        for sign in (1.0, -1.0):
            o2 = 0.5 * (o1 + o3) + sign * h[..., None] * ey
            psi1 = _angle(0.5 * (o2 - o1)) + s1 * math.pi / 2.0
            psi2 = _angle(0.5 * (o2 - o3)) + s1 * math.pi / 2.0
            a1 = _sweep(psi1 - psi, s1)
            a2 = _sweep(psi2 - psi1, -s1)
            a3 = _sweep(psiq - psi2, s1)
            total = np.where(ok, r * (a1 + a2 + a3), inf)
            out.append(_Batch(total, ((s1, r, r * a1), (-s1, r, r * a2), (s1, r, r * a3))))
    return out


def _best(batches: list[_Batch]) -> tuple[NDArray[np.float64], NDArray[np.intp]]:
    """Shortest length over the words, per path, and which word gives it."""
    lengths = np.stack([b.length for b in batches])
    idx = np.argmin(lengths, axis=0)
    return np.take_along_axis(lengths, idx[None], axis=0)[0], idx


def _pieces_of(batches: list[_Batch], i: int, k: int = 0) -> tuple[_Piece, ...]:
    """Piece list of path ``k`` of word ``i``."""
    return tuple(
        _Piece(turn, radius, float(np.asarray(length).reshape(-1)[k]))
        for turn, radius, length in batches[i].pieces
    )


# --------------------------------------------------------------------------- 1-D search


def _minimise(
    func: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    grid: NDArray[np.float64],
    *,
    cyclic: bool,
    keep: int = 4,
) -> list[float]:
    """Global minimisation of a vectorised function of one variable (inf = infeasible).

    Evaluates ``grid`` (sorted), then shrinks a bracket round each of the ``keep``
    best local minima. Copes with jumps and infeasible stretches, which a
    derivative-based search would not.
    """
    f = func(grid)
    finite = np.isfinite(f)
    if not np.any(finite):
        return []
    if cyclic:
        left, right = np.roll(f, 1), np.roll(f, -1)
        lo_all = np.roll(grid, 1) - np.where(np.arange(grid.size) == 0, _TWO_PI, 0.0)
        hi_all = np.roll(grid, -1) + np.where(np.arange(grid.size) == grid.size - 1, _TWO_PI, 0.0)
    else:
        left = np.concatenate([[math.inf], f[:-1]])
        right = np.concatenate([f[1:], [math.inf]])
        lo_all = np.concatenate([grid[:1], grid[:-1]])
        hi_all = np.concatenate([grid[1:], grid[-1:]])
    starts = np.flatnonzero(finite & (f <= left) & (f <= right))
    starts = starts[np.argsort(f[starts], kind="stable")][:keep]
    x = _zoom(lambda t, _: func(t), grid[starts], f[starts], lo_all[starts], hi_all[starts])
    return [float(v) for v in x]


def _zoom(
    func: Callable[[NDArray[np.float64], NDArray[np.intp]], NDArray[np.float64]],
    best_x: NDArray[np.float64],
    best_f: NDArray[np.float64],
    lo: NDArray[np.float64],
    hi: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Shrink the brackets [lo, hi] (k of them at once) round minima of ``func``.

    ``func(t, rows)`` gets trial points ``t`` of shape (k, m) and the bracket index of
    each row, shape (k, 1), so that it can use per-bracket parameters.
    """
    best_x, best_f = np.array(best_x, dtype=float), np.array(best_f, dtype=float)
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    rows = np.arange(best_x.size)[:, None]
    u = np.linspace(0.0, 1.0, _ZOOM_POINTS, dtype=np.float64)
    while best_x.size and np.any(hi - lo > 1e-13 * np.maximum(1.0, np.abs(best_x))):
        trial = lo[:, None] + (hi - lo)[:, None] * u
        ft = func(trial, rows)
        j = np.argmin(ft, axis=1)
        fj = ft[rows[:, 0], j]
        better = fj < best_f
        best_x = np.where(better, trial[rows[:, 0], j], best_x)
        best_f = np.where(better, fj, best_f)
        lo = trial[rows[:, 0], np.maximum(j - 1, 0)]
        hi = trial[rows[:, 0], np.minimum(j + 1, _ZOOM_POINTS - 1)]
    return best_x


def _angle_grid(special: tuple[float, ...]) -> NDArray[np.float64]:
    """Uniform angles, refined geometrically round ``special`` (where a window may be thin)."""
    step = _TWO_PI / _PHI_GRID
    parts = [np.arange(_PHI_GRID, dtype=np.float64) * step]
    offsets = step * 10.0 ** -np.arange(0.0, 13.0, 0.5)
    for a in special:
        parts.append(np.mod(a + np.concatenate([[0.0], offsets, -offsets]), _TWO_PI))
    return np.unique(np.concatenate(parts))


# --------------------------------------------------------------------------- candidates


def _side(w: int) -> str:
    # Clockwise round the obstacle (w = -1) passes it on the aircraft's left.
    return "left" if w < 0 else "right"


def _direct_candidates(
    p0: NDArray[np.float64],
    psi0: float,
    r: float,
    g: NDArray[np.float64],
    c: NDArray[np.float64],
    big_r: float,
    tol: float,
) -> list[_Candidate]:
    """Obstacle-free Dubins paths to a point that happen to clear the circle."""
    p, psi = p0[None, :], np.array([psi0])
    words = [_feasible(b, p, psi, c, big_r, tol) for b in _words_to_point(p, psi, g, r, tol)]
    return [
        _Candidate(float(b.length[0]), "direct", _pieces_of(words, i))
        for i, b in enumerate(words)
        if math.isfinite(float(b.length[0]))
    ]


def _wrap_closed_form(
    p0: NDArray[np.float64],
    psi0: float,
    r: float,
    g: NDArray[np.float64],
    c: NDArray[np.float64],
    big_r: float,
    tol: float,
) -> list[_Candidate]:
    """r <= R: turn, tangent, arc of the safety circle, tangent to the goal (no search)."""
    out: list[_Candidate] = []
    p, psi = p0[None, :], np.array([psi0])
    for w in (1, -1):
        for s1 in (1, -1):
            o1 = p + s1 * r * _normal(psi)
            th1, l1, ok1 = _tangent(o1, r, s1, c, big_r, w, tol)
            th2, l2, ok2 = _tangent(c, big_r, w, g, 0.0, 0, tol)
            a1, a2 = _sweep(th1 - psi, s1), _sweep(th2 - th1, w)
            total = np.where(ok1 & ok2, r * a1 + l1 + big_r * a2 + l2, math.inf)
            pieces = ((s1, r, r * a1), (0, math.inf, l1), (w, big_r, big_r * a2), (0, math.inf, l2))
            batch = _feasible(_Batch(total, pieces), p, psi, c, big_r, tol)
            if math.isfinite(float(batch.length[0])):
                out.append(_Candidate(float(batch.length[0]), _side(w), _pieces_of([batch], 0)))
    return out


def _contact_candidates(
    p0: NDArray[np.float64],
    psi0: float,
    r: float,
    g: NDArray[np.float64],
    c: NDArray[np.float64],
    big_r: float,
    tol: float,
) -> list[_Candidate]:
    """Paths that touch the circle, going round it either way (see `_contact_one_way`)."""
    grid = _angle_grid((float(_angle(g - c)), float(_angle(p0 - c))))
    out: list[_Candidate] = []
    for w in (1, -1):
        out += _contact_one_way(p0, psi0, r, g, c, big_r, tol, w, grid)
        if abs(math.hypot(*(g - c)) - big_r) <= 1e5 * tol:  # goal on (or next to) the circle
            psig = float(_angle(g - c)) + w * math.pi / 2.0
            out += _arrival_on_tangent(p0, psi0, r, g, psig, c, big_r, tol, w)
    return out


def _contact_one_way(
    p0: NDArray[np.float64],
    psi0: float,
    r: float,
    g: NDArray[np.float64],
    c: NDArray[np.float64],
    big_r: float,
    tol: float,
    w: int,
    grid: NDArray[np.float64],
) -> list[_Candidate]:
    """Paths that touch the circle while going round it in direction w.

    A contact pose Q(phi) is the point at polar angle phi on the safety circle with the
    tangent heading of direction w. The path is a Dubins path from the start to Q(a),
    then (only when r <= R) the arc of the safety circle from a to b, then a Dubins
    path from Q(b) to the goal; a = b is a single touch, and for r > R the only kind.
    The Dubins words include the max-rate arcs that enclose the circle (r > R) or
    touch it from outside.
    """

    def contact(phi: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return c + big_r * _unit(phi), phi + w * math.pi / 2.0

    def words_in(phi: NDArray[np.float64]) -> list[_Batch]:
        q, psiq = contact(phi)
        sp, spsi = np.broadcast_to(p0[None, :], q.shape), np.full(phi.shape, psi0)
        return [
            _feasible(b, sp, spsi, c, big_r, tol) for b in _words_to_pose(sp, spsi, q, psiq, r, tol)
        ]

    def words_out(phi: NDArray[np.float64]) -> list[_Batch]:
        q, psiq = contact(phi)
        return [_feasible(b, q, psiq, c, big_r, tol) for b in _words_to_point(q, psiq, g, r, tol)]

    def arc(a: NDArray[np.float64] | float, b: NDArray[np.float64] | float) -> NDArray[np.float64]:
        return big_r * _sweep(np.asarray(b) - np.asarray(a), w)

    pairs: list[tuple[float, float]] = []
    if r <= big_r:
        # Join the circle at a, leave it at b: a grid over (a, b), then refine each.
        f_in = _best(words_in(grid))[0]
        f_out = _best(words_out(grid))[0]
        h = 2.0 * _TWO_PI / _PHI_GRID
        ij = _best_pairs(f_in, f_out, grid, big_r, w)
        if ij:
            a0 = np.array([grid[i] for i, _ in ij])
            b0 = np.array([grid[j] for _, j in ij])
            inf = np.full(a0.shape, math.inf)
            span = _sweep(b0 - a0, w)  # angle flown on the circle, fixed while shifting

            def shift(x: NDArray[np.float64], rows: NDArray[np.intp]) -> NDArray[np.float64]:
                return (
                    _best(words_in(x))[0]
                    + big_r * span[rows]
                    + _best(words_out(x + w * span[rows]))[0]
                )

            def join(x: NDArray[np.float64], rows: NDArray[np.intp]) -> NDArray[np.float64]:
                return _best(words_in(x))[0] + arc(x, b1[rows])

            def leave(x: NDArray[np.float64], rows: NDArray[np.intp]) -> NDArray[np.float64]:
                return arc(a1[rows], x) + _best(words_out(x))[0]

            # Coordinate zooms: move both ends together, then each end alone.
            a1 = _zoom(shift, a0, inf, a0 - h, a0 + h)
            b1 = a1 + w * span
            a1 = _zoom(join, a1, inf, a1 - h, a1 + h)
            b1 = _zoom(leave, b1, inf, b1 - h, b1 + h)
            # Joining at the start or leaving at the goal exactly, when either is on the
            # circle, ties to first order with paths that creep along it on tiny arcs:
            # list those clean ends first so that they win the tie.
            phi_s, phi_g = float(_angle(p0 - c)), float(_angle(g - c))
            for x, y in zip(a1, b1, strict=True):
                pairs += [(phi_s, phi_g), (phi_s, float(y)), (float(x), phi_g)]
            pairs += [(float(x), float(y)) for x, y in zip(a1, b1, strict=True)]
    else:

        def touch(x: NDArray[np.float64]) -> NDArray[np.float64]:
            return _best(words_in(x))[0] + _best(words_out(x))[0]

        pairs = [(phi, phi) for phi in _minimise(touch, grid, cyclic=True)]

    out: list[_Candidate] = []
    for a, b in pairs:
        win, wout = words_in(np.array([a])), words_out(np.array([b]))
        (f1,), (i1,) = _best(win)
        (f2,), (i2,) = _best(wout)
        length_arc = float(arc(a, b)) if r <= big_r else 0.0
        if math.isfinite(f1 + f2):
            pieces = (
                *_pieces_of(win, int(i1)),
                *((_Piece(w, big_r, length_arc),) if length_arc > 0.0 else ()),
                *_pieces_of(wout, int(i2)),
            )
            out.append(_Candidate(float(f1) + length_arc + float(f2), _side(w), pieces))
    return out


def _best_pairs(
    f_in: NDArray[np.float64],
    f_out: NDArray[np.float64],
    grid: NDArray[np.float64],
    big_r: float,
    w: int,
    keep: int = 3,
) -> list[tuple[int, int]]:
    """Best (i, j) of f_in[i] + R * sweep(grid[j] - grid[i], w) + f_out[j] in O(n).

    The arc term is linear in the two angles except for one jump of 2 pi R, so for
    each j the best i is a prefix or suffix minimum of f_in -/+ R * angle.
    """
    g1 = f_in - w * big_r * grid
    g2 = f_out + w * big_r * grid
    jump = _TWO_PI * big_r
    inf = np.array([math.inf])
    pre = np.minimum.accumulate(g1)  # min over i <= j
    suf = np.concatenate([np.minimum.accumulate(g1[::-1])[::-1][1:], inf])  # i > j
    if w > 0:  # sweep = b - a when a <= b, else + 2 pi
        per_j = np.minimum(pre, suf + jump) + g2
    else:  # sweep = a - b when a >= b, else + 2 pi
        suf_incl = np.minimum.accumulate(g1[::-1])[::-1]
        pre_excl = np.concatenate([inf, pre[:-1]])
        per_j = np.minimum(suf_incl, pre_excl + jump) + g2
    out: list[tuple[int, int]] = []
    local = np.isfinite(per_j) & (per_j <= np.roll(per_j, 1)) & (per_j <= np.roll(per_j, -1))
    js = np.flatnonzero(local)
    for j in (int(k) for k in js[np.argsort(per_j[js], kind="stable")][:keep]):
        arcs = big_r * _sweep(grid[j] - grid, w)
        out.append((int(np.argmin(f_in + arcs)), j))
    return out


def _arrival_on_tangent(
    p0: NDArray[np.float64],
    psi0: float,
    r: float,
    g: NDArray[np.float64],
    psig: float,
    c: NDArray[np.float64],
    big_r: float,
    tol: float,
    w: int,
) -> list[_Candidate]:
    """Goal on the circle: a Dubins path to (g - s e, psig), then s straight to g."""
    e = _unit(psig)
    span = math.hypot(*(g - p0)) + _TWO_PI * (r + big_r)

    def words(s: NDArray[np.float64]) -> list[_Batch]:
        q = g - s[..., None] * e
        sp, spsi = np.broadcast_to(p0[None, :], q.shape), np.full(s.shape, psi0)
        psiq = np.full(s.shape, psig)
        return [
            _feasible(b, sp, spsi, c, big_r, tol) for b in _words_to_pose(sp, spsi, q, psiq, r, tol)
        ]

    grid = span * np.linspace(0.0, 1.0, _PHI_GRID, dtype=np.float64) ** 2
    out: list[_Candidate] = []
    for s in _minimise(lambda x: _best(words(x))[0] + x, grid, cyclic=False):
        ws = words(np.array([s]))
        f, i = _best(ws)
        if math.isfinite(float(f[0])):
            pieces = (*_pieces_of(ws, int(i[0])), _Piece(0, math.inf, s))
            out.append(_Candidate(float(f[0]) + s, _side(w), pieces))
    return out


def _integrate(
    p0: NDArray[np.float64], psi0: float, pieces: tuple[_Piece, ...]
) -> list[tuple[float, float, float]]:
    """Start state (x, y, psi) of every piece followed by the end state, in closed form."""
    x, y, psi = float(p0[0]), float(p0[1]), psi0
    states = [(x, y, psi)]
    for pc in pieces:
        if pc.turn == 0:
            x += pc.length * math.cos(psi)
            y += pc.length * math.sin(psi)
        else:
            psi1 = psi + pc.turn * pc.length / pc.radius
            sr = pc.turn * pc.radius
            x += sr * (math.sin(psi1) - math.sin(psi))
            y -= sr * (math.cos(psi1) - math.cos(psi))
            psi = psi1
        states.append((x, y, psi))
    return states


def _min_distance(
    p0: NDArray[np.float64], psi0: float, pieces: tuple[_Piece, ...], c: NDArray[np.float64]
) -> float:
    """Exact minimum distance from ``c`` over a chain of pieces."""
    best = float(np.hypot(*(p0 - c)))
    for pc, (x, y, psi) in zip(pieces, _integrate(p0, psi0, pieces)[:-1], strict=True):
        d = _piece_clearance(
            np.array([[x, y]]), np.array([psi]), pc.turn, pc.radius, np.array([pc.length]), c
        )
        best = min(best, float(d[0]))
    return best


# --------------------------------------------------------------------------- sampling


def _build(
    p0: NDArray[np.float64],
    psi0: float,
    speed: float,
    pieces: tuple[_Piece, ...],
    side: str,
    sample_dt: float,
    drop_m: float = 0.0,
) -> ExactPath:
    """Sample a chain of pieces; pieces no longer than ``drop_m`` (m) are left out."""
    merged: list[_Piece] = []
    for pc in pieces:  # drop empty pieces, join neighbours on the same circle or line
        if pc.length <= drop_m:
            continue
        if merged and (merged[-1].turn, merged[-1].radius) == (pc.turn, pc.radius):
            merged[-1] = merged[-1]._replace(length=merged[-1].length + pc.length)
        else:
            merged.append(pc)
    kept = tuple(merged)
    states = _integrate(p0, psi0, kept)
    segments: list[PathSegment] = []
    t0 = 0.0
    for pc, (x, y, psi) in zip(kept, states[:-1], strict=True):
        rate = 0.0 if pc.turn == 0 else pc.turn * speed / pc.radius
        dur = pc.length / speed
        segments.append(
            PathSegment(
                kind="line" if pc.turn == 0 else "arc",
                turn_rate=rate,
                duration_s=dur,
                length_m=pc.length,
                start_time_s=t0,
                x0_m=x,
                y0_m=y,
                psi0_rad=psi,
                radius_m=pc.radius,
            )
        )
        t0 += dur
    length = float(sum(pc.length for pc in kept))
    total = length / speed
    n = math.floor(total / sample_dt) + 1
    if n > _MAX_SAMPLES:
        raise InputError(
            f"would give {n} samples for an arrival time of {total:.6g} s (limit {_MAX_SAMPLES})",
            field="sample_dt",
            value=sample_dt,
        )
    grid = np.arange(n, dtype=np.float64) * sample_dt
    t: NDArray[np.float64] = np.concatenate([grid[grid < total - 1e-9 * sample_dt], [total]])
    if not segments:
        return ExactPath(
            0.0,
            0.0,
            side,
            (),
            t,
            np.array([p0[0]]),
            np.array([p0[1]]),
            np.array([psi0]),
            np.array([0.0]),
        )
    t_start = np.array([s.start_time_s for s in segments])
    idx = np.clip(np.searchsorted(t_start, t, side="right") - 1, 0, len(segments) - 1)
    tau = t - t_start[idx]
    x0 = np.array([s.x0_m for s in segments])[idx]
    y0 = np.array([s.y0_m for s in segments])[idx]
    ps0 = np.array([s.psi0_rad for s in segments])[idx]
    u = np.array([s.turn_rate for s in segments])[idx]
    signed_r = np.array([0.0 if s.kind == "line" else s.radius_m for s in segments])[idx]
    signed_r = np.sign(u) * signed_r
    psi = ps0 + u * tau
    arc = u != 0.0
    x = np.where(arc, x0 + signed_r * (np.sin(psi) - np.sin(ps0)), x0 + speed * tau * np.cos(ps0))
    y = np.where(arc, y0 - signed_r * (np.cos(psi) - np.cos(ps0)), y0 + speed * tau * np.sin(ps0))
    return ExactPath(total, length, side, tuple(segments), t, x, y, psi, u)


# --------------------------------------------------------------------------- public


def exact_static_optimum(
    start: ArrayLike,
    heading: float,
    speed: float,
    max_turn_rate: float,
    goal: ArrayLike,
    center: ArrayLike,
    radius: float,
    *,
    sample_dt: float = 0.1,
) -> ExactPath:
    """Minimum-time path from a start pose to a goal point around one static circle.

    Parameters
    ----------
    start : array_like, shape (2,)
        Start position (m).
    heading : float
        Start heading (rad, counter-clockwise from east).
    speed : float
        Constant speed ``V`` (m/s), positive.
    max_turn_rate : float
        Turn-rate limit ``C`` (rad/s), positive; the tightest turn radius is ``V/C``.
    goal : array_like, shape (2,)
        Goal position (m); the final heading is free.
    center : array_like, shape (2,)
        Obstacle centre (m).
    radius : float
        Safety radius ``R`` (m), positive.
    sample_dt : float, optional
        Sampling step of the returned path (s), positive. Default 0.1.

    Returns
    -------
    ExactPath
        The shortest feasible path, its pieces and its samples.

    Raises
    ------
    InputError
        A non-positive or non-finite speed, turn rate, radius or step, a position that
        is not a finite pair, or a start or goal strictly inside the safety circle.
    NoSolutionError
        No candidate path clears the circle: the aircraft is so close to it, heading
        into it, that a maximum-rate turn either way enters it.

    Examples
    --------
    The paper's static case (337 ft/s, 6000 ft safety radius, C = 0.1 rad/s):

    >>> from uavoid.units import FT
    >>> p = exact_static_optimum((0.0, 0.0), np.pi / 2, 337 * FT, 0.1,
    ...                          (0.0, 60760 * FT), (500 * FT, 30380 * FT), 6000 * FT)
    >>> p.side, round(p.time_s, 2)
    ('left', 183.27)
    >>> [s.kind for s in p.segments]
    ['arc', 'line', 'arc', 'line']
    """
    v = _positive(speed, "speed")
    cmax = _positive(max_turn_rate, "max_turn_rate")
    big_r = _positive(radius, "radius")
    dt = _positive(sample_dt, "sample_dt")
    psi0 = _finite(heading, "heading")
    p0 = _point(start, "start")
    g = _point(goal, "goal")
    c = _point(center, "center")
    r = v / cmax
    if not math.isfinite(r):
        raise InputError(
            "speed / max_turn_rate must be finite", field="max_turn_rate", value=max_turn_rate
        )
    d0 = math.hypot(*(p0 - c))
    dg = math.hypot(*(g - c))
    scale = max(big_r, r, d0, dg)
    tol = _REL_TOL * scale
    if d0 < big_r - tol:
        raise InputError(
            f"is inside the safety circle (distance {d0:.6g} m < radius {big_r:.6g} m)",
            field="start",
            value=tuple(p0.tolist()),
        )
    if dg < big_r - tol:
        raise InputError(
            f"is inside the safety circle (distance {dg:.6g} m < radius {big_r:.6g} m)",
            field="goal",
            value=tuple(g.tolist()),
        )
    if math.hypot(*(g - p0)) <= tol:
        return _build(p0, psi0, v, (), "direct", dt)

    p, psi = p0[None, :], np.array([psi0])
    free = min(float(b.length[0]) for b in _words_to_point(p, psi, g, r, tol))
    candidates = _direct_candidates(p0, psi0, r, g, c, big_r, tol)
    if not (candidates and min(cd.length for cd in candidates) <= free + tol):
        # The obstacle-free optimum enters the circle: search the paths that touch it.
        if r <= big_r:
            candidates += _wrap_closed_form(p0, psi0, r, g, c, big_r, tol)
        candidates += _contact_candidates(p0, psi0, r, g, c, big_r, tol)
    best: _Candidate | None = None
    for cand in candidates:  # in order: on a tie the simpler (earlier) one wins
        if best is not None and cand.length >= best.length - tol:
            continue
        end = _integrate(p0, psi0, cand.pieces)[-1]
        if math.hypot(end[0] - g[0], end[1] - g[1]) > 1e3 * tol:
            continue  # a degenerate construction; another candidate covers it
        if _min_distance(p0, psi0, cand.pieces, c) < big_r - tol:
            continue
        best = cand
    if best is None:
        raise NoSolutionError(
            "no path avoids the safety circle: every maximum-rate turn from the start enters it"
        )
    return _build(p0, psi0, v, best.pieces, best.side, dt, drop_m=tol)
