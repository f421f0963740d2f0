"""One entry point for the minimum-time optimum of a scenario, cached on disk.

:func:`solve_optimal` picks the method ("auto"): the exact closed-form optimum
(:func:`uavoid.optimal.exact_static.exact_static_optimum`) when the scenario has
exactly one intruder and it is static, the numerical multiple-shooting optimum
(:mod:`uavoid.optimal.numerical`, needs CasADi) otherwise.

No solution is reported, not raised: when no start gives a verified solution (or
the scenario is plainly infeasible) :func:`solve_optimal` returns an
:class:`OptimalResult` with ``verified=False``, ``optimal_time_s=None`` and a
``message``; it never carries a number for an unsolved problem.
:meth:`OptimalResult.require` turns that into :class:`uavoid.errors.NoSolutionError`
for callers that need the number.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from uavoid import __version__
from uavoid.errors import InputError, NoSolutionError
from uavoid.motion.base import Static
from uavoid.optimal.cache import SolutionCache, cache_key
from uavoid.optimal.numerical import (
    FORMULATION_VERSION,
    NumericalPath,
    NumericalSettings,
    ProgressCallback,
    StartOutcome,
    WarmStart,
    check_feasible_start,
    run_multistart,
    sample_path,
)

if TYPE_CHECKING:
    from uavoid.scenario import Scenario

__all__ = ["METHODS", "OptimalResult", "cached_optimal", "solve_optimal"]

FloatArray = NDArray[np.float64]

METHODS = ("auto", "exact-static", "numerical")
"""Accepted values of ``method``."""

_EXACT_STORE_DT = 0.1
"""Sampling step (s) of a stored exact path (it is verified at ``verify_dt_s``)."""


@dataclass(frozen=True, eq=False)
class OptimalResult:
    """The minimum-time optimum of one scenario.

    Attributes
    ----------
    scenario : str
        Scenario name.
    scenario_hash : str
        Its content hash (part of the cache key).
    method : str
        "exact-static" or "numerical".
    verified : bool
        The path was re-simulated and keeps ``Rp - separation_tolerance_m`` and
        reaches the goal point. False means no solution: ``optimal_time_s`` is None.
    optimal_time_s : float or None
        Minimum arrival time at the goal point, s (None when not verified).
    min_separation_m : float or None
        Smallest distance to any intruder along the path, m (None without a
        solution or without intruders).
    goal_error_m : float or None
        Distance of the path's end from the goal point, m.
    solve_time_s : float
        Wall time of the solve, s (of the original solve for a cached result).
    nodes : int or None
        Number of intervals N (numerical method).
    best_start : str or None
        Label of the start that gave the optimum.
    starts : tuple of StartOutcome
        Every start's outcome (one "exact-static" entry for the exact method).
    t, x, y, psi : (K,) ndarray
        The path: times (s), positions (m), headings (rad). Nodes of the
        numerical method, samples every 0.1 s of the exact one; empty without a
        solution.
    u : (K - 1,) ndarray
        Turn rate on each interval, rad/s.
    settings : dict
        The solver settings used.
    message : str
        Why there is no solution (empty when verified).
    from_cache : bool
        The result was read from the disk cache.
    """

    scenario: str
    scenario_hash: str
    method: str
    verified: bool
    optimal_time_s: float | None
    min_separation_m: float | None
    goal_error_m: float | None
    solve_time_s: float
    nodes: int | None
    best_start: str | None
    starts: tuple[StartOutcome, ...]
    t: FloatArray
    x: FloatArray
    y: FloatArray
    psi: FloatArray
    u: FloatArray
    settings: dict[str, Any] = field(default_factory=dict)
    message: str = ""
    from_cache: bool = False

    @property
    def starts_tried(self) -> int:
        """Number of starts solved."""
        return len(self.starts)

    @property
    def starts_converged(self) -> int:
        """Number of starts the solver reported converged."""
        return sum(s.converged for s in self.starts)

    def require(self) -> float:
        """The optimal time in s, or raise if there is none.

        Raises
        ------
        NoSolutionError
            When the result is not verified.
        """
        if not self.verified or self.optimal_time_s is None:
            raise NoSolutionError(
                f"{self.scenario}: no verified minimum-time solution: {self.message}"
            )
        return self.optimal_time_s

    def summary(self) -> dict[str, Any]:
        """The short JSON summary (keys: scenario, method, optimal_time_s,
        min_separation_m, solve_time_s, starts_tried, starts_converged)."""
        return {
            "scenario": self.scenario,
            "method": self.method,
            "optimal_time_s": self.optimal_time_s,
            "min_separation_m": self.min_separation_m,
            "solve_time_s": self.solve_time_s,
            "starts_tried": self.starts_tried,
            "starts_converged": self.starts_converged,
        }

    def positions(self) -> FloatArray:
        """The stored path points, shape (K, 2), m."""
        return np.stack([self.x, self.y], axis=-1)

    def sample(self, dt: float, speed: float) -> tuple[FloatArray, FloatArray]:
        """The path every ``dt`` seconds (end included): times (K,) and positions (K, 2).

        Numerical paths are re-drawn with exact arcs between the nodes; exact
        paths are interpolated between their 0.1 s samples.

        Raises
        ------
        InputError
            If ``dt`` is not positive or there is no path.
        """
        if not (math.isfinite(dt) and dt > 0):
            raise InputError("must be positive", field="dt", value=dt)
        if self.t.size < 2:
            raise InputError("the result has no path", field="result", value=self.scenario)
        if self.method == "numerical":
            path = NumericalPath(self.t, self.x, self.y, self.psi, self.u)
            return sample_path(path, speed, dt)
        total = float(self.t[-1])
        ts: FloatArray = np.arange(math.floor(total / dt) + 1, dtype=np.float64) * dt
        ts = np.concatenate([ts[ts < total - 1e-9], [total]]).astype(float)
        pos: FloatArray = np.stack(
            [np.interp(ts, self.t, self.x), np.interp(ts, self.t, self.y)], axis=-1
        )
        return ts, pos

    # ------------------------------------------------------------------ cache form

    def _to_entry(self) -> tuple[dict[str, Any], dict[str, FloatArray]]:
        meta: dict[str, Any] = {}
        for f in fields(self):
            if f.name in ("t", "x", "y", "psi", "u", "from_cache"):
                continue
            value = getattr(self, f.name)
            meta[f.name] = [s.as_dict() for s in value] if f.name == "starts" else value
        arrays = {"t": self.t, "x": self.x, "y": self.y, "psi": self.psi, "u": self.u}
        return meta, arrays

    @classmethod
    def _from_entry(cls, meta: dict[str, Any], arrays: dict[str, Any]) -> OptimalResult:
        data = dict(meta)
        data["starts"] = tuple(StartOutcome(**s) for s in data["starts"])
        for name in ("t", "x", "y", "psi", "u"):
            data[name] = np.asarray(arrays[name], dtype=float)
        data["from_cache"] = True
        return cls(**data)


# --------------------------------------------------------------------------- progress


class _Reporter:
    """Progress over the starts: a tqdm bar if tqdm is installed, else a line per start."""

    def __init__(self, label: str) -> None:
        self.label = label
        self.bar: Any = None
        try:
            import tqdm

            self._tqdm: Any = tqdm.tqdm
        except ImportError:
            self._tqdm = None

    def __call__(self, index: int, total: int, outcome: StartOutcome | None) -> None:
        if outcome is None:
            if self._tqdm is not None and self.bar is None:
                self.bar = self._tqdm(
                    total=total, desc=f"{self.label}: starts", unit="start", file=sys.stderr
                )
            elif self._tqdm is None:
                sys.stderr.write(f"{self.label}: solving from {total} starts\n")
            return
        state = "verified" if outcome.verified else "converged" if outcome.converged else "failed"
        when = f"{outcome.time_s:.3f} s" if outcome.time_s is not None else "-"
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix_str(f"{outcome.label} {state} {when}")
        else:
            sys.stderr.write(
                f"{self.label}: start {index}/{total} {outcome.label}: {state}, {when}, "
                f"{outcome.solve_time_s:.2f} s\n"
            )

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


# --------------------------------------------------------------------------- solving


def _single_static(scenario: Scenario) -> Static | None:
    """The one static obstacle of a scenario with exactly one intruder, if it is static."""
    if len(scenario.intruders) != 1:
        return None
    motion = scenario.intruders[0].motion
    return motion if type(motion) is Static else None


def _exact(scenario: Scenario, settings: NumericalSettings) -> tuple[Any, float]:
    """The exact static optimum sampled every ``verify_dt_s`` and its wall time."""
    from uavoid.optimal.exact_static import exact_static_optimum

    obstacle = _single_static(scenario)
    if obstacle is None:  # pragma: no cover - guarded by the callers
        raise InputError("needs exactly one static intruder", field="method", value="exact-static")
    t0 = time.perf_counter()
    path = exact_static_optimum(
        scenario.position,
        scenario.heading,
        scenario.speed,
        scenario.max_turn_rate,
        scenario.goal,
        obstacle.position0[0],
        scenario.safety_radius,
        sample_dt=settings.verify_dt_s,
    )
    return path, time.perf_counter() - t0


def _empty() -> FloatArray:
    return np.zeros(0)


def _unsolved(
    scenario: Scenario,
    method: str,
    settings: dict[str, Any],
    message: str,
    *,
    starts: tuple[StartOutcome, ...] = (),
    nodes: int | None = None,
    solve_time_s: float = 0.0,
) -> OptimalResult:
    return OptimalResult(
        scenario=scenario.name,
        scenario_hash=scenario.content_hash(),
        method=method,
        verified=False,
        optimal_time_s=None,
        min_separation_m=None,
        goal_error_m=None,
        solve_time_s=solve_time_s,
        nodes=nodes,
        best_start=None,
        starts=starts,
        t=_empty(),
        x=_empty(),
        y=_empty(),
        psi=_empty(),
        u=_empty(),
        settings=settings,
        message=message,
    )


def _solve_exact(scenario: Scenario, settings: NumericalSettings) -> OptimalResult:
    meta = settings.as_dict()
    try:
        path, elapsed = _exact(scenario, settings)
    except NoSolutionError as err:
        return _unsolved(scenario, "exact-static", meta, str(err))
    obstacle = _single_static(scenario)
    assert obstacle is not None
    c = obstacle.position0[0]
    sep = np.hypot(path.x - c[0], path.y - c[1])
    min_sep = float(sep.min())
    goal_err = float(np.hypot(path.x[-1] - scenario.goal[0], path.y[-1] - scenario.goal[1]))
    ok = (
        min_sep >= scenario.safety_radius - settings.separation_tolerance_m
        and goal_err <= settings.goal_tolerance_m
        and path.time_s <= scenario.max_time
    )
    outcome = StartOutcome(
        label="exact-static",
        converged=True,
        verified=bool(ok),
        time_s=float(path.time_s),
        min_separation_m=min_sep,
        goal_error_m=goal_err,
        iterations=0,
        solve_time_s=elapsed,
        status=f"closed form, side {path.side}",
        subpoints=0,
    )
    if not ok:
        why = (
            f"the exact optimum takes {path.time_s:.3f} s > max_time = {scenario.max_time:g} s"
            if path.time_s > scenario.max_time
            else f"the exact path failed verification (min separation {min_sep:.3f} m, "
            f"goal error {goal_err:.3g} m)"
        )
        return _unsolved(
            scenario, "exact-static", meta, why, starts=(outcome,), solve_time_s=elapsed
        )
    step = max(round(_EXACT_STORE_DT / settings.verify_dt_s), 1)
    keep = np.unique(np.concatenate([np.arange(0, path.t.size, step), [path.t.size - 1]]))
    return OptimalResult(
        scenario=scenario.name,
        scenario_hash=scenario.content_hash(),
        method="exact-static",
        verified=True,
        optimal_time_s=float(path.time_s),
        min_separation_m=min_sep,
        goal_error_m=goal_err,
        solve_time_s=elapsed,
        nodes=None,
        best_start="exact-static",
        starts=(outcome,),
        t=np.asarray(path.t[keep], dtype=float),
        x=np.asarray(path.x[keep], dtype=float),
        y=np.asarray(path.y[keep], dtype=float),
        psi=np.asarray(path.psi[keep], dtype=float),
        u=np.asarray(path.u[keep][:-1], dtype=float),
        settings=meta,
    )


def _solve_numerical(
    scenario: Scenario, settings: NumericalSettings, progress: ProgressCallback | None
) -> OptimalResult:
    meta = settings.as_dict()
    warm: list[WarmStart] = []
    if _single_static(scenario) is not None:
        try:
            path, _ = _exact(scenario, settings)
        except (NoSolutionError, InputError):
            pass
        else:
            warm.append(WarmStart("exact-static", path.t, path.x, path.y, path.psi))
    report = run_multistart(scenario, settings, warm_starts=warm, progress=progress)
    if report.best is None or report.path is None or report.verification is None:
        return _unsolved(
            scenario,
            "numerical",
            meta,
            f"no verified solution: {report.describe()}",
            starts=report.outcomes,
            nodes=report.nodes,
            solve_time_s=report.solve_time_s,
        )
    p, ver = report.path, report.verification
    return OptimalResult(
        scenario=scenario.name,
        scenario_hash=scenario.content_hash(),
        method="numerical",
        verified=True,
        optimal_time_s=p.time_s,
        min_separation_m=ver.min_separation_m if scenario.intruders else None,
        goal_error_m=ver.goal_error_m,
        solve_time_s=report.solve_time_s,
        nodes=report.nodes,
        best_start=report.outcomes[report.best].label,
        starts=report.outcomes,
        t=p.t,
        x=p.x,
        y=p.y,
        psi=p.psi,
        u=p.u,
        settings=meta,
    )


def _result_key(
    scenario: Scenario, method: str, settings: Mapping[str, Any], formulation: str
) -> str:
    return cache_key(
        scenario.content_hash(),
        method,
        {"settings": dict(settings), "formulation": formulation, "uavoid": __version__},
    )


def _load(store: SolutionCache, key: str) -> OptimalResult | None:
    entry = store.load(key)
    if entry is None:
        return None
    try:
        return OptimalResult._from_entry(*entry)
    except (TypeError, KeyError, ValueError):
        return None  # an entry of another layout: a miss


def cached_optimal(
    scenario: Scenario,
    *,
    method: str = "auto",
    settings: NumericalSettings | Mapping[str, Any] | None = None,
    formulation: str = FORMULATION_VERSION,
    cache_dir: str | os.PathLike[str] | None = None,
) -> OptimalResult | None:
    """The cached result of a solve, or None; never solves.

    Parameters
    ----------
    scenario : Scenario
    method : {"auto", "exact-static", "numerical"}
    settings : NumericalSettings or mapping, optional
        The settings the entry was solved with (defaults otherwise). A mapping is
        taken as :meth:`NumericalSettings.as_dict` of some (possibly older)
        version of the settings, so entries of earlier defaults can be read.
    formulation : str
        The formulation version the entry was solved with.
    cache_dir : str or Path, optional
        As for :func:`solve_optimal`.

    Returns
    -------
    OptimalResult or None
    """
    if method not in METHODS:
        raise InputError(f"must be one of {', '.join(METHODS)}", field="method", value=method)
    if method == "auto":
        method = "exact-static" if _single_static(scenario) is not None else "numerical"
    if settings is None or isinstance(settings, NumericalSettings):
        meta = (settings or NumericalSettings()).as_dict()
    else:
        meta = dict(settings)
    return _load(SolutionCache(cache_dir), _result_key(scenario, method, meta, formulation))


def solve_optimal(
    scenario: Scenario,
    *,
    method: str = "auto",
    settings: NumericalSettings | None = None,
    nodes: int | None = None,
    cache: bool = True,
    cache_dir: str | os.PathLike[str] | None = None,
    progress: bool | ProgressCallback = False,
) -> OptimalResult:
    """The minimum-time optimum of a scenario (exact or numerical), cached on disk.

    Parameters
    ----------
    scenario : Scenario
    method : {"auto", "exact-static", "numerical"}
        "auto" uses "exact-static" for exactly one static intruder and
        "numerical" otherwise.
    settings : NumericalSettings, optional
        Solver settings (defaults otherwise); the exact method uses its
        tolerances and ``verify_dt_s``.
    nodes : int, optional
        Number of intervals N of the numerical method (overrides ``settings.nodes``).
    cache : bool
        Read and write the disk cache (default True).
    cache_dir : str or Path, optional
        Cache directory (else ``$UAVOID_CACHE_DIR``, else ``~/.cache/uavoid/optimal``).
    progress : bool or callable
        True shows progress over the starts on stderr (tqdm if installed); a
        callable is called as ``progress(0, n_starts, None)`` first, then
        ``progress(i, n_starts, outcome)`` after each start.

    Returns
    -------
    OptimalResult
        ``verified=False`` and ``optimal_time_s=None`` when there is no solution
        (see ``message``).

    Raises
    ------
    InputError
        For an unknown ``method``, or "exact-static" on a scenario it does not fit.
    UavoidError
        When the numerical method is needed and CasADi is not installed
        ("install uavoid[optimal]").

    Examples
    --------
    >>> from uavoid.scenario import Scenario, Intruder
    >>> s = Scenario(name="demo", description="", display_units="m", dt=0.1, max_time=100.0,
    ...     position=np.zeros(2), heading=np.pi / 2, speed=100.0, max_turn_rate=0.1,
    ...     goal=np.array([0.0, 5000.0]), goal_tolerance=1.0, safety_radius=500.0,
    ...     intruders=(Intruder("o", Static([[100.0, 2500.0]])),), content={"demo": 1})
    >>> r = solve_optimal(s, cache=False)
    >>> r.method, r.verified, round(r.optimal_time_s, 3)
    ('exact-static', True, 50.658)
    """
    from uavoid.scenario import Scenario  # (not at the top: a cycle of imports)

    if not isinstance(scenario, Scenario):
        raise InputError("expected a Scenario", field="scenario", value=type(scenario).__name__)
    if method not in METHODS:
        raise InputError(f"must be one of {', '.join(METHODS)}", field="method", value=method)
    settings = settings or NumericalSettings()
    if nodes is not None:
        settings = replace(settings, nodes=nodes)
    if method == "auto":
        method = "exact-static" if _single_static(scenario) is not None else "numerical"
    elif method == "exact-static" and _single_static(scenario) is None:
        raise InputError(
            "needs a scenario with exactly one intruder, a static one",
            field="method",
            value=method,
        )
    store = SolutionCache(cache_dir) if cache else None
    key = _result_key(scenario, method, settings.as_dict(), FORMULATION_VERSION)
    if store is not None:
        cached = _load(store, key)
        if cached is not None:
            return cached
    try:
        check_feasible_start(scenario)
    except NoSolutionError as err:
        result = _unsolved(scenario, method, settings.as_dict(), str(err))
    else:
        if method == "exact-static":
            result = _solve_exact(scenario, settings)
        else:
            reporter: _Reporter | None = None
            callback: ProgressCallback | None
            if progress is True:
                reporter = _Reporter(scenario.name)
                callback = reporter
            elif callable(progress):
                callback = progress
            else:
                callback = None
            try:
                result = _solve_numerical(scenario, settings, callback)
            finally:
                if reporter is not None:
                    reporter.close()
    if store is not None:
        store.store(key, *result._to_entry())
    return result
