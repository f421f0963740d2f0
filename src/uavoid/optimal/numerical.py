"""The numerical minimum-time optimum by direct multiple shooting (CasADi + IPOPT).

The problem is the guidance laws' own model: constant speed ``V``, ``psidot = u``,
``|u| <= C``, the distance to every intruder at least ``Rp`` at every instant, the
goal point reached, final heading free, the intruders on their true motion models.

Formulation
-----------
Free final time ``T`` and ``N`` intervals of ``h = T / N``. The states
``(x, y, psi)`` at the ``N + 1`` nodes and one constant turn rate per interval
are the decision variables. Over an interval with constant ``u`` the ownship flies
an exact circular arc, written in chord form

    p+ = p + V h sinc(u h / 2) (cos, sin)(psi + u h / 2),    psi+ = psi + u h,

so there is no integration error (``sinc`` switches to its Taylor series near 0,
where ``sin z / z`` cannot be evaluated). The intruders enter through their
positions at the times ``t = (k + j / M) h``, which depend on ``T``:

* ``static``, ``straight`` and ``turn`` models are written in closed form;
* a cosine turn as its drift plus a short Fourier series in ``t`` (its heading is
  periodic), used when that matches the model within 1e-6 m over
  ``[0, max_time]``;
* every other model (table turn, recorded track, ...) is sampled from its own
  ``position`` method every ``sample_dt_s`` seconds over ``[0, max_time]`` and
  enters as a cubic B-spline interpolant of ``t``.

The squared distance to every intruder is kept above ``(Rp + margin)^2`` at every
node and at ``M - 1`` points inside every interval (on the exact arc). Lengths are
scaled by the start-goal distance and times by that over ``V`` before IPOPT sees
them.

Verification
------------
Whatever IPOPT says, a solution counts only once it is verified: the controls
alone are re-simulated from the start pose with exact arcs, sampled every
``verify_dt_s`` (0.01 s) and compared with the intruders' own motion models. It
must keep ``min separation >= Rp - separation_tolerance_m`` (0.1 m, far inside the
1 ft the guidance laws are allowed) and end within ``goal_tolerance_m`` (0.01 m)
of the goal point. A converged start that fails only the separation check is
solved again, warm, with twice as many sub-points (``refine_rounds`` times).

Multi-start, coarse to fine
---------------------------
The problem is not convex (each intruder can be passed on either side), so
several initial guesses are solved and the best verified one wins: a pursuit of
the goal ("straight"), passes left and right of each intruder that comes near the
straight path at several lateral offsets, every left/right combination for several
intruders (up to ``max_starts``), and any warm start the caller passes (the exact
static optimum, for one static obstacle).

The generated guesses are first solved on a coarse mesh (``coarse_node_spacing_s``,
``coarse_subpoints``, at most ``coarse_max_iter`` iterations); the fastest
``refine_best`` distinct converged coarse solutions (and any within
``refine_window`` of the fastest) are then solved on the full mesh, warm-started
from the coarse ones. Only full-mesh solutions are verified and can win; if none
verifies, every guess is solved on the full mesh. Every solve's outcome (its
``stage``) is reported.

Node count
----------
``N = ceil(T_est / node_spacing_s)`` clipped to ``[min_nodes, max_nodes]``, where
``T_est`` is 1.25 times the straight-line time (start to goal at ``V``); ``nodes``
fixes ``N``. With the default 1 s spacing the paper's scenarios get N = 226, and
the arrival time is within 0.01 % of the exact optimum (see
``benchmarks/refinement_study.py``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import NDArray

from uavoid.angles import wrap_pi
from uavoid.errors import InputError, NoSolutionError, UavoidError, is_whole
from uavoid.motion.base import Composite, MotionModel, Static, Straight, Turn

if TYPE_CHECKING:
    from uavoid.scenario import Scenario

__all__ = [
    "FORMULATION_VERSION",
    "MAX_NODES",
    "MultiStartReport",
    "NumericalPath",
    "NumericalSettings",
    "StartOutcome",
    "Verification",
    "WarmStart",
    "check_feasible_start",
    "coarse_nodes",
    "resolve_nodes",
    "resolve_subpoints",
    "run_multistart",
    "sample_path",
    "simulate_controls",
    "solve_numerical",
    "verify_path",
]

FloatArray = NDArray[np.float64]

FORMULATION_VERSION = "3"
"""Changes whenever the formulation changes what a solve returns (part of the cache key)."""

MAX_NODES = 10_000
"""Most intervals ``N`` the settings accept: 25 times the automatic ``max_nodes``,
finer than a 0.1 s step over a 1,000 s flight (paper-crossing at N = 2,000 solves
in 31 s on two cores; a mistyped 1e8 built its NLP for ever)."""

_SINC_SERIES = 1e-6
"""Below this ``z**2`` the symbolic ``sinc`` uses its series ``1 - z^2/6 + z^4/120``."""


def _casadi() -> Any:
    """Import CasADi or say how to get it."""
    try:
        import casadi
    except ImportError:
        raise UavoidError(
            "the numerical optimum needs CasADi: install uavoid[optimal] "
            "(pip install 'uavoid[optimal]')"
        ) from None
    return casadi


# --------------------------------------------------------------------------- settings


@dataclass(frozen=True)
class NumericalSettings:
    """Settings of the numerical optimum (all part of the cache key).

    Attributes
    ----------
    nodes : int or None
        Number of intervals ``N``; ``None`` chooses it from the flight time.
    node_spacing_s : float
        Target flight time per interval when ``nodes`` is None, s.
    min_nodes, max_nodes : int
        Bounds of the automatic ``N`` (``nodes`` and ``max_nodes`` at most
        :data:`MAX_NODES`).
    subpoints : int
        Separation is constrained at least at this many points per interval (the
        end node and ``subpoints - 1`` points inside), >= 1; more when the
        relative speed asks for it (:func:`resolve_subpoints`).
    separation_margin_m : float
        The constraint keeps the distance >= ``Rp + separation_margin_m``, m.
    separation_tolerance_m : float
        Verification accepts a minimum separation >= ``Rp - separation_tolerance_m``, m.
    goal_tolerance_m : float
        Verification accepts a final position this close to the goal point, m.
    verify_dt_s : float
        Re-simulation step of the verification, s.
    sample_dt_s : float
        Sampling step of the interpolant of intruders without a closed form, s.
    max_starts : int
        Cap on the number of generated initial guesses (warm starts come on top).
    lateral_offsets : tuple of float
        Lateral offsets of the left/right guesses, in units of ``Rp``.
    max_iter : int
        IPOPT iteration limit per solve.
    tol : float
        IPOPT tolerance (scaled problem; also its constraint-violation tolerance).
    refine_rounds : int
        How many times a converged start that fails the separation check is
        solved again with twice the sub-points.
    coarse_node_spacing_s : float or None
        Flight time per interval of the coarse mesh on which every generated start
        is solved first, s; ``None`` solves every start on the full mesh (one
        stage). The coarse stage is skipped when its mesh would not have at most
        half the full mesh's intervals (e.g. a small fixed ``nodes``).
    coarse_subpoints : int
        Separation points per interval on the coarse mesh (fixed, >= 1).
    coarse_max_iter : int
        IPOPT iteration limit per coarse solve (a start that does not converge
        by then is abandoned).
    coarse_tol : float
        IPOPT tolerance of the coarse solves.
    refine_best : int
        How many distinct coarse solutions (fastest first) are solved again on
        the full mesh, warm-started from the coarse one. The coarse solutions are
        the converged ones and the iterates stopped by ``coarse_max_iter`` within
        1 % of the start-goal distance of the goal and 0.9 Rp of every intruder
        (those are refined from IPOPT's defaults, not warm). More are refined
        while none of them verifies; if none verifies at all, every start is
        solved on the full mesh.
    refine_window : float
        Every distinct coarse solution within this fraction of the fastest coarse
        time, or of the best verified full-mesh time so far, is refined too, on
        top of ``refine_best``.
    refine_mu_init : float or None
        IPOPT's initial barrier parameter for the full-mesh solves warm-started
        from a coarse solution (None: IPOPT's default 0.1).
    refine_max_iter : int
        IPOPT iteration limit of those warm solves; one that does not converge
        is solved again from the same guess with IPOPT's defaults and ``max_iter``.
    """

    nodes: int | None = None
    node_spacing_s: float = 1.0
    min_nodes: int = 40
    max_nodes: int = 400
    subpoints: int = 4
    separation_margin_m: float = 0.05
    separation_tolerance_m: float = 0.1
    goal_tolerance_m: float = 0.01
    verify_dt_s: float = 0.01
    sample_dt_s: float = 0.25
    max_starts: int = 16
    lateral_offsets: tuple[float, ...] = (1.25, 2.0, 3.0)
    max_iter: int = 1500
    tol: float = 1e-9
    refine_rounds: int = 2
    coarse_node_spacing_s: float | None = 3.0
    coarse_subpoints: int = 4
    coarse_max_iter: int = 300
    coarse_tol: float = 1e-6
    refine_best: int = 3
    refine_window: float = 0.002
    refine_mu_init: float | None = 1e-5
    refine_max_iter: int = 300

    def __post_init__(self) -> None:
        for name in (
            "nodes",
            "min_nodes",
            "max_nodes",
            "subpoints",
            "max_starts",
            "coarse_subpoints",
            "refine_best",
            "coarse_max_iter",
            "refine_max_iter",
        ):
            value = getattr(self, name)
            if value is None and name == "nodes":
                continue
            if not is_whole(value, 1):
                raise InputError("must be a positive integer", field=name, value=value)
        for name in ("nodes", "max_nodes"):
            value = getattr(self, name)
            if value is not None and value > MAX_NODES:
                raise InputError(
                    f"must be at most {MAX_NODES:,} (intervals of the numerical method)",
                    field=name,
                    value=value,
                )
        if self.min_nodes > self.max_nodes:
            raise InputError(
                f"must not exceed max_nodes = {self.max_nodes}",
                field="min_nodes",
                value=self.min_nodes,
            )
        for name in (
            "node_spacing_s",
            "separation_tolerance_m",
            "goal_tolerance_m",
            "verify_dt_s",
            "sample_dt_s",
            "tol",
            "coarse_node_spacing_s",
            "coarse_tol",
            "refine_mu_init",
        ):
            value = getattr(self, name)
            if value is None and name in ("coarse_node_spacing_s", "refine_mu_init"):
                continue
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise InputError("must be a positive finite number", field=name, value=value)
        if not (math.isfinite(self.separation_margin_m) and self.separation_margin_m >= 0):
            raise InputError(
                "must be a finite number >= 0",
                field="separation_margin_m",
                value=self.separation_margin_m,
            )
        if not (math.isfinite(self.refine_window) and self.refine_window >= 0):
            raise InputError(
                "must be a finite number >= 0", field="refine_window", value=self.refine_window
            )
        if not self.lateral_offsets or any(
            not (math.isfinite(k) and k > 0) for k in self.lateral_offsets
        ):
            raise InputError(
                "must be one or more positive numbers",
                field="lateral_offsets",
                value=self.lateral_offsets,
            )
        for name in ("max_iter", "refine_rounds"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 0:
                raise InputError("must be an integer >= 0", field=name, value=value)

    def as_dict(self) -> dict[str, Any]:
        """The settings as a JSON-able mapping."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            out[f.name] = list(value) if isinstance(value, tuple) else value
        return out


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class NumericalPath:
    """A piecewise-constant-control path at its nodes, SI units.

    Attributes
    ----------
    t : (N + 1,) ndarray
        Node times, s, ``t[0] = 0``, ``t[-1] = T``.
    x, y : (N + 1,) ndarray
        Positions at the nodes, m.
    psi : (N + 1,) ndarray
        Headings at the nodes, rad (unwrapped).
    u : (N,) ndarray
        Turn rate on each interval, rad/s, positive left.
    """

    t: FloatArray
    x: FloatArray
    y: FloatArray
    psi: FloatArray
    u: FloatArray

    @property
    def time_s(self) -> float:
        """Arrival time T, s."""
        return float(self.t[-1])


@dataclass(frozen=True)
class Verification:
    """The result of re-simulating a path against the intruders' true motion.

    Attributes
    ----------
    min_separation_m : float
        Smallest distance to any intruder over the path, m (inf without intruders).
    time_of_min_s : float
        When it happens, s.
    intruder : int
        Index of that intruder (-1 without intruders).
    goal_error_m : float
        Distance of the re-simulated end point from the goal point, m.
    ok : bool
        Both within tolerance.
    """

    min_separation_m: float
    time_of_min_s: float
    intruder: int
    goal_error_m: float
    ok: bool


@dataclass(frozen=True)
class StartOutcome:
    """What one initial guess gave.

    Attributes
    ----------
    label : str
        The guess ("straight", "L1.25", "RL1.5", "exact-static", ...).
    converged : bool
        IPOPT reported success (or an acceptable level).
    verified : bool
        The re-simulated path passed :func:`verify_path`.
    time_s : float or None
        Arrival time of the final iterate, s (None if IPOPT failed outright).
    min_separation_m : float or None
        Minimum separation of the re-simulated final iterate, m.
    goal_error_m : float or None
        Its distance from the goal at the end, m.
    iterations : int
        IPOPT iterations (all rounds).
    solve_time_s : float
        Wall time of this start, s.
    status : str
        IPOPT's return status of the last round.
    subpoints : int
        Sub-points per interval of the last round.
    stage : str
        "full" (solved on the full mesh from the start itself), "coarse" (on the
        coarse mesh: never verified, only a guess for the full mesh) or "refined"
        (on the full mesh, warm-started from the coarse solution of the same label).
    nodes : int or None
        Intervals of the mesh it was solved on (None in entries older than the field).
    """

    label: str
    converged: bool
    verified: bool
    time_s: float | None
    min_separation_m: float | None
    goal_error_m: float | None
    iterations: int
    solve_time_s: float
    status: str
    subpoints: int
    stage: str = "full"
    nodes: int | None = None

    def as_dict(self) -> dict[str, Any]:
        """JSON-able mapping of the outcome."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class MultiStartReport:
    """Every start's outcome and the best verified path.

    Attributes
    ----------
    nodes : int
        Number of intervals N used.
    outcomes : tuple of StartOutcome
    best : int or None
        Index into ``outcomes`` of the fastest verified start, None if none verified.
    path : NumericalPath or None
        The best verified path (re-simulated from its controls), None if none.
    verification : Verification or None
        Its verification.
    solve_time_s : float
        Wall time of all starts, s.
    """

    nodes: int
    outcomes: tuple[StartOutcome, ...]
    best: int | None
    path: NumericalPath | None
    verification: Verification | None
    solve_time_s: float

    @property
    def starts_converged(self) -> int:
        """How many starts IPOPT solved."""
        return sum(o.converged for o in self.outcomes)

    def describe(self) -> str:
        """One line on the starts (used in :class:`NoSolutionError` messages)."""
        seps = [o.min_separation_m for o in self.outcomes if o.min_separation_m is not None]
        best = f", best min separation {max(seps):.3f} m" if seps else ""
        return (
            f"{len(self.outcomes)} starts tried, {self.starts_converged} converged, "
            f"none verified{best}"
        )


@dataclass(frozen=True)
class WarmStart:
    """A caller's initial guess: a sampled path (e.g. the exact static optimum).

    Attributes
    ----------
    label : str
    t, x, y, psi : (K,) ndarray
        Times (s, from 0 to the guess's arrival time), positions (m), headings (rad).
    """

    label: str
    t: FloatArray
    x: FloatArray
    y: FloatArray
    psi: FloatArray


ProgressCallback = Callable[[int, int, StartOutcome | None], None]
"""Called as ``(0, n_starts, None)`` before the first start, then after each start with
``(index from 1, n_starts, outcome)``."""


# --------------------------------------------------------------------------- geometry (numpy)


def _sinc_np(z: FloatArray) -> FloatArray:
    """sin(z)/z, exact at 0."""
    return np.sinc(np.asarray(z) / np.pi)


def simulate_controls(
    start: Sequence[float] | FloatArray,
    heading: float,
    speed: float,
    t: FloatArray,
    u: FloatArray,
) -> NumericalPath:
    """Re-simulate piecewise-constant turn rates from a start pose with exact arcs.

    Parameters
    ----------
    start : (2,) array_like
        Start position, m.
    heading : float
        Start heading, rad.
    speed : float
        Speed, m/s.
    t : (N + 1,) ndarray
        Node times, s, increasing from 0.
    u : (N,) ndarray
        Turn rate on each interval, rad/s.

    Returns
    -------
    NumericalPath

    Examples
    --------
    A half circle at 0.1 rad/s and 10 m/s (radius 100 m):

    >>> p = simulate_controls([0.0, 0.0], 0.0, 10.0, np.linspace(0, 10 * np.pi, 5), np.full(4, 0.1))
    >>> np.round([p.x[-1], p.y[-1]], 9) + 0.0
    array([  0., 200.])
    """
    tt = np.asarray(t, dtype=float)
    uu = np.asarray(u, dtype=float)
    h = np.diff(tt)
    psi = heading + np.concatenate([[0.0], np.cumsum(uu * h)])
    half = 0.5 * uu * h
    chord = speed * h * _sinc_np(half)
    mid = psi[:-1] + half
    x = start[0] + np.concatenate([[0.0], np.cumsum(chord * np.cos(mid))])
    y = start[1] + np.concatenate([[0.0], np.cumsum(chord * np.sin(mid))])
    return NumericalPath(tt, x, y, psi, uu)


def sample_path(path: NumericalPath, speed: float, dt: float) -> tuple[FloatArray, FloatArray]:
    """Times (K,) and positions (K, 2) every ``dt`` s along a path (exact arcs), end included.

    Examples
    --------
    >>> p = simulate_controls([0.0, 0.0], 0.0, 10.0, np.array([0.0, 1.0, 2.0]), np.zeros(2))
    >>> t, pos = sample_path(p, 10.0, 0.75)
    >>> t.tolist(), pos[:, 0].tolist()
    ([0.0, 0.75, 1.5, 2.0], [0.0, 7.5, 15.0, 20.0])
    """
    total = path.time_s
    n = max(math.floor(total / dt), 0) + 1
    ts: FloatArray = np.arange(n, dtype=np.float64) * dt
    ts = np.concatenate([ts[ts < total - 1e-9], [total]]).astype(float)
    pos, _ = _pose_at(path, speed, ts)
    return ts, pos


def _pose_at(path: NumericalPath, speed: float, ts: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Positions (K, 2) and headings (K,) on a path's exact arcs at times ``ts`` (K,)."""
    k = np.clip(np.searchsorted(path.t, ts, side="right") - 1, 0, path.u.size - 1)
    s = ts - path.t[k]
    uk = path.u[k]
    half = 0.5 * uk * s
    chord = speed * s * _sinc_np(half)
    mid = path.psi[k] + half
    pos = np.stack([path.x[k] + chord * np.cos(mid), path.y[k] + chord * np.sin(mid)], axis=-1)
    return pos, path.psi[k] + uk * s


def verify_path(
    scenario: Scenario,
    path: NumericalPath,
    *,
    dt: float = 0.01,
    separation_tolerance_m: float = 0.1,
    goal_tolerance_m: float = 0.01,
) -> Verification:
    """Re-simulate a path's controls and check separation and arrival.

    The ownship is re-flown from the scenario's start pose with exact arcs (only
    ``path.t`` and ``path.u`` are used), sampled every ``dt`` seconds, and compared
    with every intruder's own motion model at the same instants.

    Parameters
    ----------
    scenario : Scenario
    path : NumericalPath
    dt : float
        Sampling step, s.
    separation_tolerance_m, goal_tolerance_m : float
        Acceptance tolerances, m.

    Returns
    -------
    Verification
    """
    flown = simulate_controls(scenario.position, scenario.heading, scenario.speed, path.t, path.u)
    goal_error = float(np.hypot(flown.x[-1] - scenario.goal[0], flown.y[-1] - scenario.goal[1]))
    if not scenario.intruders:
        return Verification(math.inf, 0.0, -1, goal_error, goal_error <= goal_tolerance_m)
    ts, pos = sample_path(flown, scenario.speed, dt)
    sep = _separations(scenario, ts, pos)
    flat = int(np.argmin(sep))
    i, j = divmod(flat, sep.shape[1])
    min_sep = float(sep[i, j])
    ok = min_sep >= scenario.safety_radius - separation_tolerance_m and goal_error <= (
        goal_tolerance_m
    )
    return Verification(min_sep, float(ts[i]), int(j), goal_error, bool(ok))


def _separations(scenario: Scenario, ts: FloatArray, pos: FloatArray) -> FloatArray:
    """Distances (K, n) from ownship positions (K, 2) at times (K,) to every intruder."""
    out = np.empty((ts.size, len(scenario.intruders)))
    chunk = 20_000
    traffic = scenario.traffic
    for a in range(0, ts.size, chunk):
        b = min(a + chunk, ts.size)
        q = traffic.position(ts[a:b, None])  # (k, n, 2)
        d = q - pos[a:b, None, :]
        out[a:b] = np.hypot(d[..., 0], d[..., 1])
    return out


# --------------------------------------------------------------------------- node count


def resolve_nodes(scenario: Scenario, settings: NumericalSettings) -> int:
    """The number of intervals N for a scenario (``settings.nodes`` if set).

    ``ceil(1.25 * straight-line time / node_spacing_s)`` clipped to
    ``[min_nodes, max_nodes]``.
    """
    if settings.nodes is not None:
        return int(settings.nodes)
    dist = float(np.hypot(*(scenario.goal - scenario.position)))
    t_est = 1.25 * dist / scenario.speed
    n = math.ceil(t_est / settings.node_spacing_s)
    return int(min(max(n, settings.min_nodes), settings.max_nodes))


# --------------------------------------------------------------------------- initial guesses


@dataclass(frozen=True)
class _Guess:
    label: str
    t_final: float
    x: FloatArray  # (N + 1,)
    y: FloatArray
    psi: FloatArray
    u: FloatArray  # (N,)


def _pursuit(scenario: Scenario, waypoints: Sequence[FloatArray], dt: float = 0.1) -> WarmStart:
    """Fly a turn-rate-limited pursuit through waypoints to the goal; samples of it."""
    v, c = scenario.speed, scenario.max_turn_rate
    turn_r = v / c
    targets = [*(np.asarray(w, dtype=float) for w in waypoints), scenario.goal]
    p = scenario.position.astype(float).copy()
    psi = float(scenario.heading)
    ts, xs, ys, ps = [0.0], [p[0]], [p[1]], [psi]
    k, aligned, t = 0, False, 0.0
    t_max = scenario.max_time
    switch_r = max(0.25 * scenario.safety_radius, 2.0 * v * dt)
    best_goal = (math.inf, 0)
    while t < t_max:
        target = targets[k]
        d = target - p
        dist = float(np.hypot(*d))
        last = k == len(targets) - 1
        if last:
            if dist < best_goal[0]:
                best_goal = (dist, len(ts) - 1)
            if dist <= v * dt:
                break
        err = float(wrap_pi(math.atan2(d[1], d[0]) - psi))
        ahead = d[0] * math.cos(psi) + d[1] * math.sin(psi)
        if abs(err) < math.radians(30.0):
            aligned = True
        passed = aligned and ahead < 0.0 and dist < 2.0 * turn_r + switch_r
        if not last and (dist < switch_r or passed):
            k, aligned = k + 1, False
            continue
        if last and passed:
            break
        u = float(np.clip(err / 1.0, -c, c))
        half = 0.5 * u * dt
        chord = v * dt * float(_sinc_np(np.asarray(half)))
        p = p + chord * np.array([math.cos(psi + half), math.sin(psi + half)])
        psi += u * dt
        t += dt
        ts.append(t)
        xs.append(p[0])
        ys.append(p[1])
        ps.append(psi)
    end = best_goal[1] + 1 if best_goal[0] < math.inf else len(ts)
    return WarmStart(
        "pursuit",
        np.asarray(ts[:end]),
        np.asarray(xs[:end]),
        np.asarray(ys[:end]),
        np.asarray(ps[:end]),
    )


def _resample(ws: WarmStart, label: str, n: int, c: float, t_cap: float) -> _Guess:
    """A warm start's samples at the N + 1 nodes of its own duration."""
    total = float(min(max(ws.t[-1], 1e-6), t_cap))
    tn = np.linspace(0.0, total, n + 1)
    psi_u = np.unwrap(ws.psi)
    x = np.interp(tn, ws.t, ws.x)
    y = np.interp(tn, ws.t, ws.y)
    psi = np.interp(tn, ws.t, psi_u)
    u = np.clip(np.diff(psi) / (total / n), -c, c)
    return _Guess(label, total, x, y, psi, u)


def _generated_guesses(scenario: Scenario, n: int, settings: NumericalSettings) -> list[_Guess]:
    """Straight, left/right and side-combination guesses (capped at ``max_starts``)."""
    c = scenario.max_turn_rate
    straight = _pursuit(scenario, [])
    guesses = [_resample(straight, "straight", n, c, scenario.max_time)]
    if not scenario.intruders:
        return guesses
    rp = scenario.safety_radius
    ts, pos = straight.t, np.stack([straight.x, straight.y], axis=-1)
    sep = _separations(scenario, ts, pos)  # (K, n)
    near = np.flatnonzero(sep.min(axis=0) < (max(settings.lateral_offsets) + 1.0) * rp)
    if near.size == 0:
        return guesses
    k_min = sep.argmin(axis=0)[near]
    order = np.argsort(ts[k_min], kind="stable")
    near, k_min = near[order], k_min[order]
    t_star = ts[k_min]
    q = scenario.traffic.position(t_star[:, None])[np.arange(near.size), near]  # (m, 2)
    psi_star = straight.psi[k_min]
    normal = np.stack([-np.sin(psi_star), np.cos(psi_star)], axis=-1)  # left of the course

    def fly(sides: Sequence[int], offset: float) -> WarmStart:
        wps = [q[i] + sides[i] * offset * rp * normal[i] for i in range(near.size)]
        return _pursuit(scenario, wps)

    specs: list[tuple[str, tuple[int, ...], float]] = []
    m = near.size
    for offset in settings.lateral_offsets:
        for side, tag in ((1, "L"), (-1, "R")):
            specs.append((f"{tag * m}{offset:g}", (side,) * m, offset))
    if m > 1:
        mid = float(np.median(settings.lateral_offsets))
        for combo in range(1, 2**m - 1):
            sides = tuple(1 if (combo >> (m - 1 - i)) & 1 else -1 for i in range(m))
            tag = "".join("L" if s > 0 else "R" for s in sides)
            specs.append((f"{tag}{mid:g}", sides, mid))
    room = max(settings.max_starts - 1, 0)
    if len(specs) > room:
        # keep the uniform ones at every offset first, then the mixed combinations
        specs = specs[:room]
    for label, sides, offset in specs:
        guesses.append(_resample(fly(sides, offset), label, n, c, scenario.max_time))
    return guesses


# --------------------------------------------------------------------------- the NLP


def _sinc(ca: Any, z: Any) -> Any:
    """Smooth sin(z)/z for CasADi: its series near 0, where sin(z)/z is 0/0."""
    z2 = z * z
    small = z2 < _SINC_SERIES
    zs = ca.if_else(small, 1.0, z)
    return ca.if_else(small, 1.0 - z2 / 6.0 + z2 * z2 / 120.0, ca.sin(zs) / zs)


def _flatten(model: MotionModel) -> list[MotionModel]:
    if isinstance(model, Composite):
        out: list[MotionModel] = []
        for part in model.parts:
            out.extend(_flatten(part))
        return out
    return [model]


@dataclass
class _Scaling:
    length: float  # m per scaled unit
    time: float  # s per scaled unit (length / V)


class _IntruderTerm:
    """Symbolic position of one intruder as a function of scaled time (scaled units)."""

    def __init__(
        self, ca: Any, model: MotionModel, sc: _Scaling, t_max: float, sample_dt: float
    ) -> None:
        self.kind: str
        if type(model) is Static:
            self.kind = "static"
            self.p0 = np.asarray(model.position0[0]) / sc.length
        elif type(model) in (Turn, Straight):
            m = cast(Turn, model)
            self.kind = "turn"
            self.p0 = np.asarray(m.position0[0]) / sc.length
            self.psi0 = float(m.heading0[0])
            self.v = float(m.speed[0]) * sc.time / sc.length
            self.w = float(m.turn_rate[0]) * sc.time
        elif (series := _fourier_series(model, t_max, sc)) is not None:
            self.kind = "periodic"
            self.p0, self.drift, self.omega, self.cos_k, self.sin_k = series
        else:
            self.kind = "sampled"
            n = max(math.ceil(t_max / sample_dt), 3)
            grid = np.linspace(0.0, t_max, n + 1)
            q = np.asarray(model.position(grid[:, None]), dtype=float)[:, 0, :] / sc.length
            tg = (grid / sc.time).tolist()
            self.fx = ca.interpolant("qx", "bspline", [tg], q[:, 0].tolist())
            self.fy = ca.interpolant("qy", "bspline", [tg], q[:, 1].tolist())

    def position(self, ca: Any, t: Any, count: int) -> tuple[Any, Any]:
        """Scaled (x, y) at scaled times ``t`` (a 1 x count row)."""
        if self.kind == "static":
            return self.p0[0], self.p0[1]
        if self.kind == "turn":
            if self.v == 0.0:
                return self.p0[0], self.p0[1]
            half = 0.5 * self.w * t
            chord = self.v * t * (_sinc(ca, half) if self.w != 0.0 else 1.0)
            mid = self.psi0 + half
            return self.p0[0] + chord * ca.cos(mid), self.p0[1] + chord * ca.sin(mid)
        if self.kind == "periodic":
            qx, qy = self.p0[0] + self.drift[0] * t, self.p0[1] + self.drift[1] * t
            for k in range(self.cos_k.shape[0]):
                ck, sk = ca.cos((k + 1) * self.omega * t), ca.sin((k + 1) * self.omega * t)
                qx = qx + self.cos_k[k, 0] * ck + self.sin_k[k, 0] * sk
                qy = qy + self.cos_k[k, 1] * ck + self.sin_k[k, 1] * sk
            return qx, qy
        fx = self.fx.map(count)
        fy = self.fy.map(count)
        return fx(t), fy(t)


_FOURIER_SAMPLES = 1024
_FOURIER_MAX_TERMS = 48
_FOURIER_TOLERANCE_M = 1e-6


def _fourier_series(
    model: MotionModel, t_max: float, sc: _Scaling
) -> tuple[FloatArray, FloatArray, float, FloatArray, FloatArray] | None:
    """A periodic-heading model (cosine turn) as drift plus a short Fourier series.

    The heading of a :class:`~uavoid.motion.cosine.CosineTurn` has period ``P``,
    so its position is ``p(0) + D t / P`` plus a smooth periodic part whose
    Fourier coefficients fall off exponentially; a few terms of ``cos k w t``
    and ``sin k w t`` are a closed form that is much cheaper for IPOPT than a
    B-spline. Used only when it matches the model within 1e-6 m over
    ``[0, t_max]`` (checked on a 0.05 s grid); None otherwise (the caller then
    samples a B-spline).

    Returns scaled ``(p0, drift per scaled time, omega per scaled time,
    cos coefficients (K, 2), sin coefficients (K, 2))``.
    """
    from uavoid.motion.cosine import CosineTurn

    if type(model) is not CosineTurn or model.n != 1:
        return None
    period = float(model.period[0])
    if not (math.isfinite(period) and 0.0 < period <= 1e6):
        return None
    tau = np.arange(_FOURIER_SAMPLES) * (period / _FOURIER_SAMPLES)
    p0 = np.asarray(model.position0[0], dtype=float)
    drift = (np.asarray(model.position([[period]]), dtype=float)[0, 0] - p0) / period
    rest = (
        np.asarray(model.position(tau[:, None]), dtype=float)[:, 0, :] - p0 - tau[:, None] * drift
    )
    c = np.fft.rfft(rest, axis=0) / _FOURIER_SAMPLES  # (S/2 + 1, 2)
    mag = np.abs(c[1:]).max(axis=1)
    tail = np.cumsum(mag[::-1])[::-1]  # tail[k]: sum of |c| from term k + 1 on
    small = np.flatnonzero(2.0 * tail < 0.1 * _FOURIER_TOLERANCE_M)
    terms = int(small[0]) if small.size else mag.size
    if terms > _FOURIER_MAX_TERMS:
        return None
    a = 2.0 * c[1 : terms + 1].real  # cos coefficients
    b = -2.0 * c[1 : terms + 1].imag  # sin coefficients
    offset = c[0].real  # the mean of the periodic part
    omega = 2.0 * math.pi / period
    grid = np.arange(0.0, t_max + 0.05, 0.05)
    k = np.arange(1, terms + 1)
    arg = omega * grid[:, None] * k[None, :]
    approx = p0 + offset + grid[:, None] * drift + np.cos(arg) @ a + np.sin(arg) @ b
    truth = np.asarray(model.position(grid[:, None]), dtype=float)[:, 0, :]
    if not np.all(np.abs(approx - truth) <= _FOURIER_TOLERANCE_M):
        return None
    return (
        (p0 + offset) / sc.length,
        drift * sc.time / sc.length,
        omega * sc.time,
        a / sc.length,
        b / sc.length,
    )


class _Problem:
    """The multiple-shooting NLP for one scenario, N and M; solved from many guesses."""

    def __init__(
        self, scenario: Scenario, n: int, m: int, settings: NumericalSettings, sc: _Scaling
    ) -> None:
        ca = _casadi()
        self.ca, self.n, self.m, self.sc = ca, n, m, sc
        self.scenario = scenario
        terms = [
            _IntruderTerm(ca, model, sc, scenario.max_time, settings.sample_dt_s)
            for intr in scenario.intruders
            for model in _flatten(intr.motion)
        ]
        # MX graphs throughout: an SX graph of the full mesh takes seconds to build
        # (its exact Hessian) and is not faster to evaluate at these sizes
        sym = ca.MX
        tf = sym.sym("T")
        xs = sym.sym("X", 3, n + 1)
        us = sym.sym("U", 1, n)
        h = tf / n
        x, y, psi = xs[0, :n], xs[1, :n], xs[2, :n]

        def arc(s: Any) -> tuple[Any, Any, Any]:
            half = 0.5 * us * s
            chord = s * _sinc(ca, half)
            mid = psi + half
            return x + chord * ca.cos(mid), y + chord * ca.sin(mid), psi + us * s

        ex, ey, epsi = arc(h)
        cont = ca.vertcat(xs[0, 1:] - ex, xs[1, 1:] - ey, xs[2, 1:] - epsi)
        goal = (scenario.goal - scenario.position) / sc.length
        g = [ca.vec(cont), xs[0, n] - goal[0], xs[1, n] - goal[1]]
        n_sep = 0
        if terms:
            radius = (scenario.safety_radius + settings.separation_margin_m) / sc.length
            k = ca.DM(np.arange(n, dtype=float)).T
            for j in range(1, m + 1):
                if j < m:
                    px, py, _ = arc(h * (j / m))
                else:
                    px, py = xs[0, 1:], xs[1, 1:]
                tj = (k + j / m) * h
                for term in terms:
                    qx, qy = term.position(ca, tj, n)
                    # intruder positions are relative to the ownship's start
                    qx = qx - scenario.position[0] / sc.length
                    qy = qy - scenario.position[1] / sc.length
                    d2 = (px - qx) ** 2 + (py - qy) ** 2
                    g.append(ca.vec(d2 / radius**2 - 1.0))
                    n_sep += n
        w = ca.vertcat(tf, ca.vec(xs), ca.vec(us))
        nlp = {"x": w, "f": tf, "g": ca.vertcat(*g)}
        opts = {
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "print_time": False,
            "ipopt.max_iter": settings.max_iter,
            "ipopt.tol": settings.tol,
            "ipopt.constr_viol_tol": settings.tol,
            "ipopt.acceptable_tol": 1e-6,
            "ipopt.acceptable_constr_viol_tol": 1e-7,
            "ipopt.acceptable_iter": 10,
            "error_on_fail": False,
        }
        self._nlp, self._opts = nlp, opts
        self._solvers: dict[bool, Any] = {}  # built on first use (seconds for a large SX graph)
        self.warm_mu_init = settings.refine_mu_init
        self.warm_max_iter = settings.refine_max_iter
        n_eq = 3 * n + 2
        self.lbg = np.concatenate([np.zeros(n_eq), np.zeros(n_sep)])
        self.ubg = np.concatenate([np.zeros(n_eq), np.full(n_sep, np.inf)])
        dist = float(np.hypot(*(scenario.goal - scenario.position)))
        t_lo = 0.999 * dist / scenario.speed / sc.time
        t_hi = scenario.max_time / sc.time
        c = scenario.max_turn_rate * sc.time
        nx = 1 + 3 * (n + 1) + n
        lbx = np.full(nx, -np.inf)
        ubx = np.full(nx, np.inf)
        lbx[0], ubx[0] = t_lo, t_hi
        lbx[1:4] = ubx[1:4] = [0.0, 0.0, scenario.heading]
        lbx[1 + 3 * (n + 1) :] = -c
        ubx[1 + 3 * (n + 1) :] = c
        self.lbx, self.ubx = lbx, ubx

    def pack(self, guess: _Guess) -> FloatArray:
        """Scaled decision vector of a guess (T clipped to its bounds)."""
        sc = self.sc
        tf = float(np.clip(guess.t_final / sc.time, self.lbx[0], self.ubx[0]))
        xs = np.stack(
            [
                (guess.x - self.scenario.position[0]) / sc.length,
                (guess.y - self.scenario.position[1]) / sc.length,
                guess.psi,
            ]
        )
        xs[:, 0] = [0.0, 0.0, self.scenario.heading]
        u = np.clip(guess.u * sc.time, self.lbx[-1], self.ubx[-1])
        return np.concatenate([[tf], xs.T.ravel(), u])

    def unpack(self, w: FloatArray) -> _Guess:
        """A guess (SI) from a scaled decision vector."""
        sc, n = self.sc, self.n
        xs = w[1 : 1 + 3 * (n + 1)].reshape(n + 1, 3).T
        return _Guess(
            "",
            float(w[0]) * sc.time,
            xs[0] * sc.length + self.scenario.position[0],
            xs[1] * sc.length + self.scenario.position[1],
            xs[2].copy(),
            w[1 + 3 * (n + 1) :] / sc.time,
        )

    def solve(self, w0: FloatArray, *, warm: bool = False) -> tuple[FloatArray, bool, str, int]:
        """Solve from ``w0``: (solution, converged, status, iterations).

        ``warm`` (a guess that is already close to a solution) starts IPOPT's
        barrier parameter at ``refine_mu_init`` instead of its default 0.1.
        """
        warm = warm and self.warm_mu_init is not None
        if warm not in self._solvers:
            opts = dict(self._opts)
            if warm:
                opts["ipopt.mu_init"] = self.warm_mu_init
                opts["ipopt.max_iter"] = self.warm_max_iter
            self._solvers[warm] = self.ca.nlpsol("uavoid_optimal", "ipopt", self._nlp, opts)
        solver = self._solvers[warm]
        sol = solver(x0=w0, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        stats = solver.stats()
        status = str(stats.get("return_status", "unknown"))
        ok = bool(stats.get("success", False)) or status == "Solved_To_Acceptable_Level"
        return np.asarray(sol["x"]).ravel(), ok, status, int(stats.get("iter_count", 0))


# --------------------------------------------------------------------------- driver


def _path_of(scenario: Scenario, g: _Guess) -> NumericalPath:
    """Re-simulated path of a solution's controls."""
    t = np.linspace(0.0, g.t_final, g.u.size + 1)
    return simulate_controls(scenario.position, scenario.heading, scenario.speed, t, g.u)


def _evaluate(
    scenario: Scenario, prob: _Problem, w: FloatArray, settings: NumericalSettings
) -> tuple[_Guess, NumericalPath, Verification | None]:
    """Unpack, re-simulate and verify a solver's answer (no verification if not finite)."""
    sol = prob.unpack(w)
    if not np.all(np.isfinite(w)):
        empty = np.zeros(0)
        return sol, NumericalPath(empty, empty, empty, empty, empty), None
    path = _path_of(scenario, sol)
    ver = verify_path(
        scenario,
        path,
        dt=settings.verify_dt_s,
        separation_tolerance_m=settings.separation_tolerance_m,
        goal_tolerance_m=settings.goal_tolerance_m,
    )
    return sol, path, ver


def check_feasible_start(scenario: Scenario) -> None:
    """Raise NoSolutionError for a scenario that plainly has no solution.

    That is: the start inside an intruder's protected circle at ``t = 0``, the
    goal inside a static intruder's circle, or the goal farther than
    ``V * max_time`` in a straight line.

    Raises
    ------
    NoSolutionError
        Naming the intruder or the distance.
    """
    rp = scenario.safety_radius
    dist = float(np.hypot(*(scenario.goal - scenario.position)))
    if dist > scenario.speed * scenario.max_time:
        raise NoSolutionError(
            f"the goal is {dist:.3f} m away: unreachable within max_time = "
            f"{scenario.max_time:g} s at {scenario.speed:g} m/s"
        )
    if not scenario.intruders:
        return
    q0 = scenario.traffic.position(0.0)
    d0 = np.hypot(*(q0 - scenario.position).T)
    if np.any(d0 < rp):
        i = int(np.argmin(d0))
        raise NoSolutionError(
            f"the start is inside the protected circle of intruder "
            f"{scenario.intruders[i].name!r} (distance {d0[i]:.3f} m < Rp = {rp:.3f} m)"
        )
    for intr in scenario.intruders:
        if type(intr.motion) is Static:
            dg = float(np.hypot(*(intr.motion.position0[0] - scenario.goal)))
            if dg < rp:
                raise NoSolutionError(
                    f"the goal is inside the protected circle of static intruder "
                    f"{intr.name!r} (distance {dg:.3f} m < Rp = {rp:.3f} m)"
                )


def resolve_subpoints(scenario: Scenario, settings: NumericalSettings, nodes: int) -> int:
    """Constraint points per interval M (at least ``settings.subpoints``).

    Between two constrained points the distance can dip below them by about
    ``(v_rel d)^2 / (8 Rp)`` for a relative chord ``v_rel d``; M is chosen so
    that this stays below ``separation_margin_m`` (or the verification
    tolerance if the margin is 0), with ``v_rel = V + max intruder speed`` and
    ``d = 1.25 T_straight / (N M)``, capped at 64.
    """
    if not scenario.intruders:
        return settings.subpoints
    grid = np.linspace(0.0, scenario.max_time, 201)
    vel = scenario.traffic.velocity(grid[:, None])
    v_rel = scenario.speed + float(np.hypot(vel[..., 0], vel[..., 1]).max())
    budget = settings.separation_margin_m or settings.separation_tolerance_m
    chord = math.sqrt(8.0 * scenario.safety_radius * budget)
    dist = float(np.hypot(*(scenario.goal - scenario.position)))
    h = 1.25 * dist / scenario.speed / nodes
    m = math.ceil(h * v_rel / chord)
    return int(min(max(m, settings.subpoints), 64))


def coarse_nodes(scenario: Scenario, settings: NumericalSettings, nodes: int) -> int | None:
    """Intervals of the coarse mesh, or None when the solve has one stage.

    ``ceil(1.25 * straight-line time / coarse_node_spacing_s)``, at least 10;
    None when ``coarse_node_spacing_s`` is None or that is more than half of
    ``nodes`` (the full mesh).
    """
    if settings.coarse_node_spacing_s is None:
        return None
    dist = float(np.hypot(*(scenario.goal - scenario.position)))
    n = max(math.ceil(1.25 * dist / scenario.speed / settings.coarse_node_spacing_s), 10)
    return n if 2 * n <= nodes else None


def _sides(scenario: Scenario, path: NumericalPath) -> tuple[int, ...]:
    """Which side each intruder is passed on: +1 left, -1 right, 0 not near (> 3 Rp)."""
    if not scenario.intruders or path.t.size < 2:
        return ()
    ts = np.linspace(0.0, path.time_s, 4 * path.u.size + 1)
    pos, psi = _pose_at(path, scenario.speed, ts)
    q = scenario.traffic.position(ts[:, None])  # (K, n, 2)
    d = q - pos[:, None, :]
    dist = np.hypot(d[..., 0], d[..., 1])
    k = dist.argmin(axis=0)
    j = np.arange(dist.shape[1])
    cross = np.cos(psi[k]) * d[k, j, 1] - np.sin(psi[k]) * d[k, j, 0]
    # the intruder on the right of the ownship at the closest approach: passed left of it
    side = np.where(cross < 0.0, 1, -1)
    near = dist[k, j] < 3.0 * scenario.safety_radius
    return tuple(int(v) for v in np.where(near, side, 0))


def _regrid(path: NumericalPath, speed: float, label: str, n: int, c: float) -> _Guess:
    """A solved path (any mesh) as a guess on ``n`` intervals: its exact arcs at the new nodes."""
    tn = np.linspace(0.0, path.time_s, n + 1)
    pos, psi = _pose_at(path, speed, tn)
    u = np.clip(np.diff(psi) / (path.time_s / n), -c, c)
    return _Guess(label, path.time_s, pos[:, 0], pos[:, 1], psi, u)


@dataclass(frozen=True)
class _Candidate:
    """A coarse solution, as a guess for the full mesh.

    ``converged`` False: an iterate stopped by ``coarse_max_iter`` (not one IPOPT
    found locally infeasible) that is already close to feasible.
    """

    label: str
    time_s: float
    sides: tuple[int, ...]
    path: NumericalPath
    converged: bool = True


_UNFINISHED_GOAL = 0.01
"""An unconverged coarse iterate is a candidate within this fraction of the start-goal
distance of the goal ..."""

_UNFINISHED_SEPARATION = 0.9
"""... and at least this fraction of Rp from every intruder."""


def _distinct(cands: Sequence[_Candidate]) -> list[_Candidate]:
    """Fastest first, without repeats of one local optimum.

    Two coarse solutions are taken for the same optimum when their times agree
    within 1e-6 (relative), or within 1e-4 and they pass every intruder on the
    same side. Equal sides alone are not enough: one side pattern can hold
    optima seconds apart (e.g. before or after a moving intruder).
    """
    out: list[_Candidate] = []
    for cand in sorted(cands, key=lambda c: c.time_s):
        if any(
            abs(o.time_s - cand.time_s) <= (1e-4 if o.sides == cand.sides else 1e-6) * o.time_s
            for o in out
        ):
            continue
        out.append(cand)
    return out


class _Runner:
    """Solves guesses on one mesh size or another and keeps every outcome and the best."""

    def __init__(
        self,
        scenario: Scenario,
        settings: NumericalSettings,
        sc: _Scaling,
        n: int,
        total: int,
        progress: ProgressCallback | None,
    ) -> None:
        self.scenario, self.settings, self.sc, self.n = scenario, settings, sc, n
        self.total, self.progress = total, progress
        self.problems: dict[tuple[int, int], _Problem] = {}
        self.outcomes: list[StartOutcome] = []
        self.best: tuple[float, int, NumericalPath, Verification] | None = None
        self.m_auto = resolve_subpoints(scenario, settings, n)
        self.coarse_settings = replace(
            settings, max_iter=settings.coarse_max_iter, tol=settings.coarse_tol
        )

    def problem(self, n: int, m: int, settings: NumericalSettings) -> _Problem:
        if (n, m) not in self.problems:
            self.problems[n, m] = _Problem(self.scenario, n, m, settings, self.sc)
        return self.problems[n, m]

    def _record(
        self,
        guess: _Guess,
        *,
        converged: bool,
        verified: bool,
        sol: _Guess,
        ver: Verification | None,
        iterations: int,
        started: float,
        status: str,
        subpoints: int,
        stage: str,
        nodes: int,
    ) -> None:
        """Keep (and report) one solve's outcome; ``started`` is its perf_counter start."""
        with_intruders = bool(self.scenario.intruders)
        outcome = StartOutcome(
            label=guess.label,
            converged=converged,
            verified=verified,
            time_s=sol.t_final if ver is not None else None,
            min_separation_m=ver.min_separation_m if ver and with_intruders else None,
            goal_error_m=ver.goal_error_m if ver is not None else None,
            iterations=iterations,
            solve_time_s=time.perf_counter() - started,
            status=status,
            subpoints=subpoints,
            stage=stage,
            nodes=nodes,
        )
        self.outcomes.append(outcome)
        if self.progress is not None:
            self.total = max(self.total, len(self.outcomes))
            self.progress(len(self.outcomes), self.total, outcome)

    def full(self, guess: _Guess, stage: str = "full", *, warm: bool = True) -> bool:
        """Solve on the full mesh (refining the sub-points as needed); True if verified.

        A "refined" stage starts warm (``refine_mu_init``) unless ``warm`` is False.
        """
        scenario, settings = self.scenario, self.settings
        ts = time.perf_counter()
        m = self.m_auto
        prob = self.problem(self.n, m, settings)
        warm = warm and stage == "refined"
        w, ok, status, iters = prob.solve(prob.pack(guess), warm=warm)
        if not ok and warm and settings.refine_mu_init is not None:
            w, ok, status, more = prob.solve(prob.pack(guess))  # cold, IPOPT's defaults
            iters += more
        sol, path, ver = _evaluate(scenario, prob, w, settings)
        rounds = 0
        while ok and ver is not None and not ver.ok and rounds < settings.refine_rounds:
            if ver.goal_error_m > settings.goal_tolerance_m:
                break  # not a separation problem: more sub-points would not help
            rounds += 1
            m *= 2
            prob = self.problem(self.n, m, settings)
            w, ok, status, more = prob.solve(prob.pack(sol))
            iters += more
            sol, path, ver = _evaluate(scenario, prob, w, settings)
        verified = ok and ver is not None and ver.ok
        index = len(self.outcomes)
        self._record(
            guess,
            converged=ok,
            verified=verified,
            sol=sol,
            ver=ver,
            iterations=iters,
            started=ts,
            status=status,
            subpoints=m,
            stage=stage,
            nodes=self.n,
        )
        if verified and ver is not None and (self.best is None or sol.t_final < self.best[0]):
            self.best = (sol.t_final, index, path, ver)
        return verified

    def coarse(self, guess: _Guess, n: int) -> _Candidate | None:
        """Solve on the coarse mesh; the candidate if IPOPT converged."""
        scenario, cs = self.scenario, self.coarse_settings
        ts = time.perf_counter()
        m = self.settings.coarse_subpoints
        prob = self.problem(n, m, cs)
        w, ok, status, iters = prob.solve(prob.pack(guess))
        sol, path, ver = _evaluate(scenario, prob, w, cs)
        self._record(
            guess,
            converged=ok,
            verified=False,
            sol=sol,
            ver=ver,
            iterations=iters,
            started=ts,
            status=status,
            subpoints=m,
            stage="coarse",
            nodes=n,
        )
        if ver is None:
            return None
        if not ok:
            # stopped by the iteration limit, not infeasible, and nearly there: still a lead
            dist = float(np.hypot(*(scenario.goal - scenario.position)))
            near = ver.goal_error_m <= _UNFINISHED_GOAL * dist and (
                not scenario.intruders
                or ver.min_separation_m >= _UNFINISHED_SEPARATION * scenario.safety_radius
            )
            if status != "Maximum_Iterations_Exceeded" or not near:
                return None
        return _Candidate(guess.label, sol.t_final, _sides(scenario, path), path, ok)


def run_multistart(
    scenario: Scenario,
    settings: NumericalSettings | None = None,
    *,
    warm_starts: Sequence[WarmStart] = (),
    progress: ProgressCallback | None = None,
) -> MultiStartReport:
    """Solve from every initial guess and keep the fastest verified solution.

    Warm starts are solved on the full mesh. The generated guesses are solved on
    the coarse mesh (:func:`coarse_nodes`) with a short iteration limit; the
    fastest ``refine_best`` distinct converged coarse solutions (and any within
    ``refine_window`` of the fastest) are then solved on the full mesh from
    there. More distinct ones are refined while none verifies, and every guess
    is solved on the full mesh if still none does. Without a coarse stage every
    guess is solved on the full mesh. Only full-mesh solutions are verified and
    can win.

    Never raises for an unsolved problem: ``best`` is None when no start verified
    (see :func:`solve_numerical` for the raising form).

    Parameters
    ----------
    scenario : Scenario
    settings : NumericalSettings, optional
    warm_starts : sequence of WarmStart
        Extra initial guesses, solved first (e.g. the exact static optimum).
    progress : callable, optional
        ``progress(0, n_starts, None)`` before the first start, then
        ``progress(i, n_starts, outcome)`` after each solve (i from 1; ``n_starts``
        is the planned count and grows if more solves are needed).

    Returns
    -------
    MultiStartReport

    Raises
    ------
    UavoidError
        If CasADi is not installed ("install uavoid[optimal]").
    NoSolutionError
        For a plainly infeasible scenario (:func:`check_feasible_start`).
    """
    settings = settings or NumericalSettings()
    _casadi()
    check_feasible_start(scenario)
    t0 = time.perf_counter()
    n = resolve_nodes(scenario, settings)
    n_coarse = coarse_nodes(scenario, settings, n)
    dist = float(np.hypot(*(scenario.goal - scenario.position)))
    length = max(dist, scenario.safety_radius, scenario.speed)
    sc = _Scaling(length, length / scenario.speed)
    c = scenario.max_turn_rate
    warm = [_resample(ws, ws.label, n, c, scenario.max_time) for ws in warm_starts]
    generated = _generated_guesses(scenario, n if n_coarse is None else n_coarse, settings)
    total = len(warm) + len(generated)
    if n_coarse is not None:
        total += min(settings.refine_best, len(generated))
    if progress is not None:
        progress(0, total, None)
    run = _Runner(scenario, settings, sc, n, total, progress)
    for guess in warm:
        run.full(guess)
    if n_coarse is None:
        for guess in generated:
            run.full(guess)
    else:
        found = [run.coarse(guess, n_coarse) for guess in generated]
        cands = _distinct([f for f in found if f is not None])
        verified = run.best is not None
        grow = 1.0 + settings.refine_window
        for rank, cand in enumerate(cands):
            best_full = run.best[0] if run.best is not None else math.inf
            wanted = (
                rank < settings.refine_best
                or cand.time_s <= cands[0].time_s * grow
                or cand.time_s <= best_full * grow  # might still beat the best so far
            )
            if not wanted and verified:
                break
            guess = _regrid(cand.path, scenario.speed, cand.label, n, c)
            verified = run.full(guess, stage="refined", warm=cand.converged) or verified
        if not verified:
            # the coarse stage found nothing that holds on the full mesh: every guess there
            for guess in _generated_guesses(scenario, n, settings):
                run.full(guess)
    elapsed = time.perf_counter() - t0
    outcomes = tuple(run.outcomes)
    if run.best is None:
        return MultiStartReport(n, outcomes, None, None, None, elapsed)
    return MultiStartReport(n, outcomes, run.best[1], run.best[2], run.best[3], elapsed)


def solve_numerical(
    scenario: Scenario,
    settings: NumericalSettings | None = None,
    *,
    warm_starts: Sequence[WarmStart] = (),
    progress: ProgressCallback | None = None,
) -> MultiStartReport:
    """Like :func:`run_multistart`, but raise when no start gives a verified solution.

    Returns
    -------
    MultiStartReport
        With ``best``, ``path`` and ``verification`` set.

    Raises
    ------
    NoSolutionError
        No start verified (the message counts the starts), or the start is inside a
        protected circle.
    UavoidError
        If CasADi is not installed.
    """
    report = run_multistart(scenario, settings, warm_starts=warm_starts, progress=progress)
    if report.best is None:
        raise NoSolutionError(f"no verified minimum-time solution: {report.describe()}")
    return report
