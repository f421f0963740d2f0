"""Run the paper study: scenarios x laws, plus the minimum-time reference.

The numbers come from :mod:`uavoid.sim` (one batched run per law over all the
scenarios) and, unless skipped, from :func:`uavoid.optimal.api.solve_optimal`
(cached on disk by that module). Nothing here formats or writes files; see
:mod:`uavoid.study.report`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uavoid.errors import InputError, UavoidError
from uavoid.plot.trace import Trace
from uavoid.scenario import Scenario
from uavoid.sim.result import METRIC_KEYS

__all__ = [
    "BASELINE_LAWS",
    "METRIC_KEYS",
    "CaseResult",
    "OptimalReference",
    "StudyResult",
    "default_laws",
    "load_builtin_laws",
    "run_study",
]

BASELINE_LAWS = frozenset({"goal"})
"""Registered laws that are references, not avoidance laws: left out by default."""

OPTIMAL_KEYS = ("optimal_time_s", "time_over_optimal_pct")
"""Columns added to the summary when the minimum-time reference was computed."""

_LAW_ORDER = ("paper", "near-optimal")
_BUILTIN_LAW_MODULES = (
    "uavoid.guidance.paper",
    "uavoid.guidance.near_optimal",
    "uavoid.guidance.baselines",
)

Progress = Callable[[str], None]


def _no_progress(message: str) -> None:
    """Default progress sink: say nothing."""


def default_laws() -> tuple[str, ...]:
    """Every registered law except the baselines, ``paper`` first.

    Examples
    --------
    >>> "paper" in default_laws() and "goal" not in default_laws()
    True
    """
    from uavoid.guidance import LAWS

    load_builtin_laws()
    names = [n for n in LAWS if n not in BASELINE_LAWS]
    return tuple(sorted(names, key=lambda n: (_rank(n), n)))


def load_builtin_laws() -> None:
    """Import the built-in law modules (registering them), in case the package does not."""
    import importlib

    import uavoid.guidance  # noqa: F401

    for module in _BUILTIN_LAW_MODULES:
        try:
            importlib.import_module(module)
        except ModuleNotFoundError as err:
            if err.name != module:
                raise


def _rank(name: str) -> int:
    return _LAW_ORDER.index(name) if name in _LAW_ORDER else len(_LAW_ORDER)


@dataclass(frozen=True, eq=False)
class OptimalReference:
    """The minimum-time reference of one scenario, or why there is none.

    Attributes
    ----------
    time_s : float or None
        Minimum arrival time, s; None when not computed or not found.
    path : (K, 2) ndarray or None
        The optimal path, m.
    method : str
        "exact-static", "numerical", or "" when not computed.
    note : str
        Why there is no reference (empty when there is one).
    from_cache : bool
        It was read from the optimal module's disk cache.
    """

    time_s: float | None
    path: NDArray[np.float64] | None = None
    method: str = ""
    note: str = ""
    from_cache: bool = False

    @property
    def available(self) -> bool:
        """True when there is a verified minimum time."""
        return self.time_s is not None


@dataclass(frozen=True, eq=False)
class CaseResult:
    """One scenario of the study: each law's run, its metrics and the optimum.

    Attributes
    ----------
    scenario_id : str
        The id (or path) the scenario was loaded from.
    scenario : Scenario
    traces : dict of str to Trace
        The run of each law, by law name.
    metrics : dict of str to dict
        The simulator's metrics of each law's run (keys :data:`METRIC_KEYS`).
    optimal : OptimalReference
    """

    scenario_id: str
    scenario: Scenario
    traces: dict[str, Trace]
    metrics: dict[str, dict[str, Any]]
    optimal: OptimalReference

    def intruder_acceleration(self) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
        """``(t, a)`` of the intruders' lateral acceleration (positive left, m/s^2) when
        it varies along the run (the paper's Fig. 10), else None."""
        if not self.scenario.intruders:
            return None
        t = max(self.traces.values(), key=lambda tr: tr.t[-1]).t
        a = np.asarray(self.scenario.traffic.lateral_acceleration(t[:, None]), dtype=float)
        if np.ptp(a, axis=0).max() <= 1e-9:
            return None
        return t, a


@dataclass(frozen=True, eq=False)
class StudyResult:
    """The whole study.

    Attributes
    ----------
    cases : tuple of CaseResult
        One per scenario, in the order run.
    laws : tuple of str
        The laws, in the order of the tables.
    dt_s : float or None
        The step used for every scenario, s; None when each scenario's own.
    optimal_requested : bool
        False with ``--no-optimal``.
    optimal_note : str
        Why no optimum was computed at all (module or CasADi missing), else "".
    elapsed_s : dict of str to float
        Wall time of the simulations ("simulation") and of the optimum ("optimal").
    """

    cases: tuple[CaseResult, ...]
    laws: tuple[str, ...]
    dt_s: float | None
    optimal_requested: bool
    optimal_note: str = ""
    elapsed_s: dict[str, float] = field(default_factory=dict)

    @property
    def has_optimal(self) -> bool:
        """True when at least one scenario has a minimum-time reference."""
        return any(c.optimal.available for c in self.cases)

    def rows(self) -> list[dict[str, Any]]:
        """One summary row per scenario and law: the metrics, then (when any optimum is
        available) ``optimal_time_s`` and ``time_over_optimal_pct`` (None where missing).

        ``time_over_optimal_pct`` is ``100 (arrival - optimal) / optimal``.
        """
        out = []
        for case in self.cases:
            for law in self.laws:
                row = {k: case.metrics[law].get(k) for k in METRIC_KEYS}
                if self.has_optimal:
                    opt = case.optimal.time_s
                    row["optimal_time_s"] = opt
                    row["time_over_optimal_pct"] = time_over_optimal_pct(
                        row["arrival_time_s"], opt, bool(row["arrived"])
                    )
                out.append(row)
        return out


def time_over_optimal_pct(arrival_s: Any, optimal_s: float | None, arrived: bool) -> float | None:
    """``100 (arrival - optimal) / optimal``, or None without both numbers.

    Examples
    --------
    >>> time_over_optimal_pct(110.0, 100.0, True)
    10.0
    >>> time_over_optimal_pct(110.0, None, True) is None
    True
    """
    if not arrived or optimal_s is None or arrival_s is None:
        return None
    a = float(arrival_s)
    if not (math.isfinite(a) and optimal_s > 0):
        return None
    return 100.0 * (a - optimal_s) / optimal_s


def _optimal_module_note() -> str:
    """Why the optimum cannot be computed at all, or "" when it can be tried."""
    import importlib.util

    try:
        import uavoid.optimal.api  # noqa: F401
    except ImportError as err:
        return f"the optimal module could not be imported ({err})"
    if importlib.util.find_spec("casadi") is None:
        return (
            "CasADi is not installed (pip install 'uavoid[optimal]'), so only a scenario with "
            "one static obstacle has its exact optimum"
        )
    return ""


def _optimal(scenario: Scenario, cache_dir: str | None) -> OptimalReference:
    from uavoid.optimal.api import solve_optimal

    try:
        res = solve_optimal(scenario, cache_dir=cache_dir)
    except UavoidError as err:
        return OptimalReference(None, note=str(err))
    if not res.verified or res.optimal_time_s is None:
        return OptimalReference(None, method=res.method, note=res.message or "no verified solution")
    path = np.stack([np.asarray(res.x, dtype=float), np.asarray(res.y, dtype=float)], axis=1)
    return OptimalReference(
        float(res.optimal_time_s), path, res.method, from_cache=bool(res.from_cache)
    )


def run_study(
    scenarios: Sequence[str] | None = None,
    laws: Sequence[str] | None = None,
    *,
    dt: float | None = None,
    optimal: bool = True,
    cache_dir: str | None = None,
    progress: Progress | None = None,
) -> StudyResult:
    """Simulate every scenario with every law; fetch the minimum-time references.

    Parameters
    ----------
    scenarios : sequence of str, optional
        Scenario ids or files (default: the built-in paper scenarios,
        :data:`uavoid.scenarios.PAPER_SCENARIOS`).
    laws : sequence of str, optional
        Law names (default :func:`default_laws`).
    dt : float, optional
        Step for every scenario, s (default: each scenario's own).
    optimal : bool
        Compute (or read from the cache) the minimum-time reference.
    cache_dir : str, optional
        Cache directory of the optimal module (default: its own).
    progress : callable, optional
        Called with one line of text per step of the work.

    Returns
    -------
    StudyResult

    Raises
    ------
    InputError
        For an unknown scenario or law, an empty list, or a bad ``dt``.
    """
    from uavoid.guidance import make_law
    from uavoid.io.scenario_file import load_scenario
    from uavoid.scenarios import PAPER_SCENARIOS
    from uavoid.study.simulate import simulate_traces

    say = progress or _no_progress
    ids = list(PAPER_SCENARIOS if scenarios is None else scenarios)
    names = list(default_laws() if laws is None else laws)
    if not ids:
        raise InputError("no scenario to run", field="scenarios", value=ids)
    if not names:
        raise InputError("no guidance law to run", field="laws", value=names)
    if len(set(names)) != len(names):
        raise InputError("a law is listed twice", field="laws", value=",".join(names))
    load_builtin_laws()
    for name in names:
        make_law(name)  # unknown names fail here, before any work
    if dt is not None and not (math.isfinite(dt) and dt > 0):
        raise InputError("must be positive", field="dt", value=dt)
    loaded = [load_scenario(i) for i in ids]

    runs: dict[str, tuple[list[Trace], list[dict[str, Any]]]] = {}
    t0 = time.perf_counter()
    for name in names:
        say(f"simulating {len(loaded)} scenario(s) with law {name!r}")
        t1 = time.perf_counter()
        runs[name] = simulate_traces(loaded, name, dt=dt)
        say(f"  done in {time.perf_counter() - t1:.1f} s")
    elapsed = {"simulation": time.perf_counter() - t0}

    note = "" if optimal else "skipped (--no-optimal)"
    if optimal:
        note = _optimal_module_note()
    refs: list[OptimalReference] = []
    t0 = time.perf_counter()
    for sid, sc in zip(ids, loaded, strict=True):
        if not optimal:
            refs.append(OptimalReference(None, note="not requested (--no-optimal)"))
            continue
        if note.startswith("the optimal module"):
            refs.append(OptimalReference(None, note=note))
            continue
        say(f"minimum-time reference of {sid} ...")
        t1 = time.perf_counter()
        ref = _optimal(sc, cache_dir)
        how = "from the cache" if ref.from_cache else f"in {time.perf_counter() - t1:.1f} s"
        got = f"{ref.time_s:.2f} s ({ref.method}, {how})" if ref.available else ref.note
        say(f"  {got}")
        refs.append(ref)
    elapsed["optimal"] = time.perf_counter() - t0
    if optimal and not note and not any(r.available for r in refs):
        note = "no scenario has a verified minimum-time solution"

    cases = []
    for k, (sid, sc) in enumerate(zip(ids, loaded, strict=True)):
        traces = {name: runs[name][0][k] for name in names}
        metrics = {name: runs[name][1][k] for name in names}
        cases.append(CaseResult(sid, sc, traces, metrics, refs[k]))
    return StudyResult(tuple(cases), tuple(names), dt, optimal, note, elapsed)
