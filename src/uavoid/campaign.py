"""Monte Carlo campaigns: guidance laws side by side over a suite of encounters.

:func:`run_campaign` flies every law over the whole suite as one batch of the
simulator (``simulate(scenarios, law, record=False)``) and, on request, solves
each encounter's minimum-time optimum (:func:`uavoid.optimal.api.solve_optimal`,
one encounter at a time, cached on disk by that module, so an interrupted
campaign resumes where it stopped). With ``jobs`` above 1 it does both on that
many worker processes (each law's suite as interleaved batches, the optima in
parallel), with the same table to the bit. The result is a
:class:`CampaignResult`: a struct-of-arrays table with one row per encounter
and law (the simulator's
metrics, what the suite put in the encounter, and the optimum), its per-law
:meth:`~CampaignResult.summary`, CSV and pandas forms.

Definitions
-----------
solvable
    The optimum found a verified safe path to the goal
    (``OptimalResult.verified``). Unknown (False, with ``optimal`` False on the
    result) when the optimum was not requested.
time_over_optimal_pct
    ``100 (arrival_time_s - optimal_time_s) / optimal_time_s`` for an arrived
    run of a solvable encounter, else NaN. The optimum reaches the goal point
    and a run ends at its closest approach within the goal tolerance (100 ft in
    the random suite, about 0.3 s of flight), so a run that follows the optimum
    closely can come out slightly negative.
loss_of_separation
    ``min_separation_m < safety_radius_m - 1 ft``: the foot absorbs the
    tolerance of the exact separation computations. The summary counts losses
    among solvable encounters (an encounter without a safe solution cannot be
    held against the law), or among all encounters without the optimum.
turning
    The encounter has at least one intruder whose motion is neither
    ``static`` nor ``straight`` (``turn``, ``cosine-turn``, a table or a
    track): the summary's split of the time over the optimum.
"""

from __future__ import annotations

import csv
import importlib.util
import math
import multiprocessing
import os
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uavoid.errors import InputError, UavoidError, is_whole
from uavoid.guidance.base import GuidanceLaw
from uavoid.scenario import Scenario
from uavoid.sim.result import encounter_step_median_us
from uavoid.units import FT

__all__ = [
    "COLUMNS",
    "LOS_MARGIN_M",
    "CampaignEvent",
    "CampaignResult",
    "check_laws",
    "format_summary_table",
    "run_campaign",
    "summary_markdown",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.int64]
StrArray = NDArray[np.str_]

LOS_MARGIN_M = 1.0 * FT
"""A loss of separation is a minimum separation below ``Rp - LOS_MARGIN_M`` (1 ft), m."""

_STRAIGHT_KINDS = frozenset({"static", "straight"})

COLUMNS: tuple[tuple[str, str], ...] = (
    ("scenario", "none"),
    ("law", "none"),
    ("encounter", "none"),
    ("n_intruders", "none"),
    ("intruder_kinds", "none"),
    ("turning", "none"),
    ("safety_radius_m", "m"),
    ("arrived", "none"),
    ("arrival_time_s", "s"),
    ("time_over_straight_s", "s"),
    ("path_length_m", "m"),
    ("min_separation_m", "m"),
    ("min_separation_ratio", "none"),
    ("loss_of_separation", "none"),
    ("time_in_violation_s", "s"),
    ("turn_rate_sign_changes", "none"),
    ("turn_rate_total_variation", "rad/s"),
    ("decision_time_median_us", "us"),
    ("solvable", "none"),
    ("optimal_method", "none"),
    ("optimal_time_s", "s"),
    ("time_over_optimal_pct", "%"),
)
"""The table's columns (attributes of :class:`CampaignResult`) and their units, in order."""

_OPTIMAL_COLUMNS = frozenset({"solvable", "optimal_method", "optimal_time_s"})


@dataclass(frozen=True)
class CampaignEvent:
    """One progress report of :func:`run_campaign`.

    Attributes
    ----------
    stage : {"simulate", "optimal"}
        Flying the laws (one unit per law) or solving the optima (one per encounter).
    done, total : int
        Units finished so far and in the stage; an event with ``done < total``
        announces unit ``done + 1`` (``label``), one with the unit finished
        follows it.
    label : str
        The law or the scenario of the unit.
    message : str
        ``""`` when the unit starts; its outcome once finished ("12.3 s",
        "482.1 s (cached)", "no verified solution").
    """

    stage: str
    done: int
    total: int
    label: str
    message: str = ""


Progress = Callable[[CampaignEvent], None]


@dataclass(frozen=True, eq=False)
class CampaignResult:
    """Every law over every encounter: one row per encounter and law (law-major order).

    All row attributes are ``(R,)`` arrays, ``R = len(laws) * n_encounters``;
    rows ``k * E`` to ``(k + 1) * E - 1`` are law ``laws[k]`` over the ``E``
    encounters in suite order. See :data:`COLUMNS` for the units and the module
    docstring for the definitions.

    Attributes
    ----------
    laws : tuple of str
    n_encounters : int
        ``E``.
    optimal : bool
        Whether the optimum was solved (else ``solvable`` is all False,
        ``optimal_method`` empty and the optimum columns NaN).
    scenario, law, intruder_kinds, optimal_method : (R,) str
        ``intruder_kinds`` is the intruders' motion kinds joined by ``+``
        (``"static+turn"``); ``optimal_method`` "exact-static", "numerical" or
        "" (not solved, or the solver failed).
    encounter, n_intruders, turn_rate_sign_changes : (R,) int64
        ``encounter`` is the index into the suite.
    turning, arrived, loss_of_separation, solvable : (R,) bool
    safety_radius_m, arrival_time_s, time_over_straight_s, path_length_m, \
min_separation_m, min_separation_ratio, time_in_violation_s, \
turn_rate_total_variation, decision_time_median_us, optimal_time_s, \
time_over_optimal_pct : (R,) float
        NaN where not defined (the arrival time of a run that did not arrive).
    optimal_notes : tuple of str
        Per encounter (``E``): why it has no verified optimum ("" when it has).
    batch_decision_time_us : dict of str to float
        Per law: the median over the batch's steps of the law's time per
        active encounter, microseconds.
    elapsed_s : dict of str to float
        Wall time of each law's batch (by law name) and of the optima ("optimal").
    meta : dict
        What the caller says about the suite (name, n, seed...), JSON-able.
    """

    laws: tuple[str, ...]
    n_encounters: int
    optimal: bool
    scenario: StrArray
    law: StrArray
    encounter: IntArray
    n_intruders: IntArray
    intruder_kinds: StrArray
    turning: BoolArray
    safety_radius_m: FloatArray
    arrived: BoolArray
    arrival_time_s: FloatArray
    time_over_straight_s: FloatArray
    path_length_m: FloatArray
    min_separation_m: FloatArray
    min_separation_ratio: FloatArray
    loss_of_separation: BoolArray
    time_in_violation_s: FloatArray
    turn_rate_sign_changes: IntArray
    turn_rate_total_variation: FloatArray
    decision_time_median_us: FloatArray
    solvable: BoolArray
    optimal_method: StrArray
    optimal_time_s: FloatArray
    time_over_optimal_pct: FloatArray
    optimal_notes: tuple[str, ...] = ()
    batch_decision_time_us: dict[str, float] = field(default_factory=dict)
    elapsed_s: dict[str, float] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.scenario.size)

    def rows_of(self, law: str) -> slice:
        """The rows of one law.

        Raises
        ------
        InputError
            If the law is not in the campaign.
        """
        if law not in self.laws:
            raise InputError(
                f"not in the campaign (laws: {', '.join(self.laws)})", field="law", value=law
            )
        k = self.laws.index(law)
        return slice(k * self.n_encounters, (k + 1) * self.n_encounters)

    def column(self, name: str) -> NDArray[Any]:
        """The ``(R,)`` array of a column of :data:`COLUMNS`.

        Raises
        ------
        InputError
            For an unknown column.
        """
        if name not in _COLUMN_NAMES:
            raise InputError("unknown column", field="column", value=name)
        values: NDArray[Any] = getattr(self, name)
        return values

    def records(self) -> list[dict[str, Any]]:
        """The rows as JSON-able dicts (keys :data:`COLUMNS`; None for NaN and, without
        the optimum, for the optimum's columns)."""
        cols = [(name, self._cells(name)) for name, _ in COLUMNS]
        return [{name: cells[r] for name, cells in cols} for r in range(len(self))]

    def _cells(self, name: str) -> list[Any]:
        """A column as Python values: floats with None for NaN, bools, ints, strings."""
        if not self.optimal and name in _OPTIMAL_COLUMNS:
            return [None] * len(self)
        values = self.column(name)
        if values.dtype.kind == "f":
            return [v if math.isfinite(v) else None for v in values.tolist()]
        return list(values.tolist())

    def to_pandas(self) -> Any:
        """The table as a pandas DataFrame (columns :data:`COLUMNS`, units in ``attrs["units"]``).

        Without the optimum its columns hold missing values (None / NaN).

        Raises
        ------
        InputError
            If pandas is not installed.
        """
        try:
            import pandas as pd
        except ImportError:
            raise InputError(
                "to_pandas needs pandas: pip install 'uavoid[pandas]'", field="pandas"
            ) from None
        data: dict[str, Any] = {}
        for name, _ in COLUMNS:
            values = self.column(name)
            if not self.optimal and name in _OPTIMAL_COLUMNS:
                data[name] = pd.Series([None] * len(self), dtype=object)
            elif values.dtype.kind == "U":
                data[name] = values.astype(object)
            else:
                data[name] = values
        frame = pd.DataFrame(data)
        frame.attrs["units"] = dict(COLUMNS)
        frame.attrs["laws"] = list(self.laws)
        return frame

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write the table as CSV: a names row, a units row (``[s]``, ``[m]``, ``[none]``...),
        then one row per encounter and law.

        Booleans are written 1/0; an empty cell is a value that is not defined
        (NaN, or the optimum's columns when it was not solved).
        """
        cols = [self._cells(name) for name, _ in COLUMNS]
        with open(path, "w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow([name for name, _ in COLUMNS])
            writer.writerow([f"[{unit}]" for _, unit in COLUMNS])
            for row in zip(*cols, strict=True):
                writer.writerow(
                    ["" if v is None else int(v) if isinstance(v, bool) else v for v in row]
                )

    def summary(self) -> dict[str, dict[str, Any]]:
        """Per law (in order), the campaign's figures as a JSON-able dict.

        Keys of each law's dict:

        ``encounters``, ``arrived``
            Counts.
        ``solvable``
            Count of solvable encounters (None without the optimum).
        ``loss_of_separation``
            ``{"count", "among" ("solvable" or "all"), "of", "scenarios"}``:
            runs with ``min_separation_m < Rp - 1 ft``.
        ``min_separation_ratio``
            ``{"min", "median"}`` over the encounters with intruders.
        ``time_over_optimal_pct``
            ``{"all", "static_straight", "turning"}``, each ``{"solvable",
            "arrived", "median", "worst"}``: over the arrived runs of solvable
            encounters (None without any); ``solvable - arrived`` runs of
            solvable encounters did not arrive. None without the optimum.
        ``time_over_straight_s``
            ``{"median", "worst"}`` over the arrived runs: time lost against
            the straight line to the goal (a lower bound of the optimum's).
        ``sign_changes``
            ``{"median", "max"}`` of the sign changes of u per encounter.
        ``decision_time_us``
            ``{"median", "batch_encounter_step"}``: the median of the
            encounters' median time per step, and the batch's median time per
            active encounter and step.
        """
        return {law: self._law_summary(law) for law in self.laws}

    def _law_summary(self, law: str) -> dict[str, Any]:
        rows = self.rows_of(law)
        arrived = self.arrived[rows]
        los = self.loss_of_separation[rows]
        scope = self.solvable[rows] if self.optimal else np.ones(self.n_encounters, dtype=bool)
        ratio = self.min_separation_ratio[rows]
        ratio = ratio[np.isfinite(ratio)]
        straight = self.time_over_straight_s[rows][arrived]
        sign = self.turn_rate_sign_changes[rows]
        out: dict[str, Any] = {
            "encounters": self.n_encounters,
            "arrived": int(arrived.sum()),
            "solvable": int(scope.sum()) if self.optimal else None,
            "loss_of_separation": {
                "count": int((los & scope).sum()),
                "among": "solvable" if self.optimal else "all",
                "of": int(scope.sum()),
                "scenarios": [str(s) for s in self.scenario[rows][los & scope]],
            },
            "min_separation_ratio": {
                "min": _stat(ratio, np.min),
                "median": _stat(ratio, np.median),
            },
            "time_over_optimal_pct": None,
            "time_over_straight_s": {
                "median": _stat(straight, np.median),
                "worst": _stat(straight, np.max),
            },
            "sign_changes": {"median": _stat(sign, np.median), "max": _stat(sign, np.max)},
            "decision_time_us": {
                "median": _stat(self.decision_time_median_us[rows], np.median),
                "batch_encounter_step": _number(self.batch_decision_time_us.get(law, math.nan)),
            },
        }
        if self.optimal:
            turning = self.turning[rows]
            groups = {
                "all": np.ones_like(turning),
                "static_straight": ~turning,
                "turning": turning,
            }
            pct = self.time_over_optimal_pct[rows]
            out["time_over_optimal_pct"] = {
                name: {
                    "solvable": int((scope & mask).sum()),
                    "arrived": int((scope & mask & arrived).sum()),
                    "median": _stat(pct[scope & mask & arrived], np.median),
                    "worst": _stat(pct[scope & mask & arrived], np.max),
                }
                for name, mask in groups.items()
            }
        return out

    def document(self) -> dict[str, Any]:
        """summary.json's content: meta data, the per-law summary, the unsolved encounters."""
        unsolved = {
            str(self.scenario[e]): note
            for e, note in enumerate(self.optimal_notes)
            if self.optimal and note
        }
        return {
            "meta": dict(self.meta),
            "encounters": self.n_encounters,
            "laws": list(self.laws),
            "optimal": self.optimal,
            "loss_of_separation_margin_m": LOS_MARGIN_M,
            "elapsed_s": {k: round(v, 3) for k, v in self.elapsed_s.items()},
            "summary": self.summary(),
            "unsolved": unsolved,
        }


_COLUMN_NAMES = frozenset(name for name, _ in COLUMNS)


def _number(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _stat(values: NDArray[Any], how: Callable[[NDArray[Any]], Any]) -> float | None:
    """``how(values)`` as a float, or None for no values."""
    if values.size == 0:
        return None
    return _number(float(how(values)))


# --------------------------------------------------------------------------- running


def check_laws(laws: Sequence[str | GuidanceLaw]) -> list[str]:
    """The names of the laws, after checking each is known.

    Raises
    ------
    InputError
        For no law, an unknown name, a law listed twice or an object that is
        not a guidance law.

    Examples
    --------
    >>> check_laws(["goal", "near-optimal"])
    ['goal', 'near-optimal']
    """
    from uavoid.guidance import make_law

    if isinstance(laws, str) or isinstance(laws, GuidanceLaw):
        # (a string is a sequence: "goal" was taken as the laws "g", "o", ...)
        raise InputError("expected a list of laws: [law]", field="laws", value=laws)
    names = []
    for k, law in enumerate(laws):
        if isinstance(law, str):
            make_law(law)  # an unknown name fails here, before any work
            names.append(law)
        elif isinstance(law, GuidanceLaw):
            names.append(str(getattr(law, "name", type(law).__name__)))
        else:
            raise InputError("expected a law name or a guidance law", field=f"laws[{k}]", value=law)
    if not names:
        raise InputError("no guidance law to run", field="laws", value=list(laws))
    if len(set(names)) != len(names):
        raise InputError("a law is listed twice", field="laws", value=",".join(names))
    return names


def _single_static(scenario: Scenario) -> bool:
    """One intruder, a static one: the optimum is the exact closed form (no CasADi)."""
    return len(scenario.intruders) == 1 and scenario.intruders[0].motion.name == "static"


def _check_optimal(scenarios: Sequence[Scenario], kwargs: Mapping[str, Any]) -> None:
    """Fail before any work when the optima need CasADi and it is missing."""
    if importlib.util.find_spec("casadi") is not None:
        return
    if kwargs.get("method", "auto") == "exact-static":
        return
    needing = [s.name for s in scenarios if not _single_static(s)]
    if needing:
        raise UavoidError(
            f"the optimum of {len(needing)} encounter(s) (first: {needing[0]}) needs CasADi: "
            "pip install 'uavoid[optimal]'"
        )


def _solve(scenario: Scenario, kwargs: Mapping[str, Any]) -> tuple[float, str, str, bool]:
    """Optimal time (NaN if none), method, note, from cache."""
    from uavoid.optimal.api import solve_optimal

    try:
        res = solve_optimal(scenario, **kwargs)
    except InputError:
        raise  # bad optimal_kwargs: the caller's error, not the encounter's
    except UavoidError as err:
        return math.nan, "", f"error: {err}", False
    if not res.verified or res.optimal_time_s is None:
        return math.nan, res.method, res.message or "no verified solution", res.from_cache
    return float(res.optimal_time_s), res.method, "", res.from_cache


def _solve_timed(scenario: Scenario, kwargs: Mapping[str, Any]) -> tuple[Any, float]:
    """:func:`_solve` and its wall time (a worker process's unit of work)."""
    t0 = time.perf_counter()
    out = _solve(scenario, kwargs)
    return out, time.perf_counter() - t0


def _kinds(scenario: Scenario) -> list[str]:
    return [str(i.motion.name) for i in scenario.intruders]


# what a campaign keeps of a law's batch: per encounter, then per step of the batch
_PER_ENCOUNTER = (
    "arrival_time_s", "arrived", "min_separation_m", "time_over_straight_s", "path_length_m",
    "min_separation_ratio", "time_in_violation_s", "turn_rate_sign_changes",
    "turn_rate_total_variation", "decision_time_median_us",
)  # fmt: skip
_PER_STEP = ("step_law_time_ns", "step_active")


def _fly(scenarios: Sequence[Scenario], law: str | GuidanceLaw) -> dict[str, NDArray[Any]]:
    """One batch of the simulator, the arrays a campaign keeps (a worker's unit of work)."""
    from uavoid.sim import simulate

    batch = simulate(scenarios, law, record=False)
    return {name: np.asarray(getattr(batch, name)) for name in _PER_ENCOUNTER + _PER_STEP}


def _fly_all(
    items: list[Scenario], law: str | GuidanceLaw, pool: Executor | None, chunks: int
) -> dict[str, NDArray[Any]]:
    """:func:`_fly` over the whole suite: one batch, or ``chunks`` interleaved ones in ``pool``.

    Encounter ``e`` goes to chunk ``e % chunks`` (a random suite's encounters are
    alike, so the chunks take about as long); the per-encounter arrays come back
    in the suite's order, the per-step ones chunk after chunk.
    """
    if pool is None:
        return _fly(items, law)
    parts = list(pool.map(_fly, [items[j::chunks] for j in range(chunks)], [law] * chunks))
    out: dict[str, NDArray[Any]] = {}
    for name in _PER_ENCOUNTER:
        arr = np.empty(len(items), dtype=parts[0][name].dtype)
        for j, part in enumerate(parts):
            arr[j::chunks] = part[name]
        out[name] = arr
    for name in _PER_STEP:
        out[name] = np.concatenate([part[name] for part in parts])
    return out


def _workers(jobs: Any) -> int:
    """Worker processes for ``jobs`` (0: one per CPU); raises InputError naming ``jobs``."""
    if not is_whole(jobs, 0):
        raise InputError(
            "must be a whole number of worker processes (0: one per CPU)", field="jobs", value=jobs
        )
    return int(jobs) if jobs > 0 else (os.cpu_count() or 1)


def _campaign_work(
    items: list[Scenario],
    names: list[str],
    laws: Sequence[str | GuidanceLaw],
    optimal: bool,
    kwargs: dict[str, Any],
    say: Progress,
    pool: Executor | None,
    chunks: int,
) -> tuple[list[dict[str, NDArray[Any]]], dict[str, float], dict[str, float], Any]:
    """The laws' batches and the optima of :func:`run_campaign` (in ``pool`` if given)."""
    n_enc = len(items)
    flown = []
    elapsed: dict[str, float] = {}
    batch_time: dict[str, float] = {}
    for k, (name, law) in enumerate(zip(names, laws, strict=True)):
        say(CampaignEvent("simulate", k, len(names), name))
        t0 = time.perf_counter()
        batch = _fly_all(items, law, pool, chunks)
        elapsed[name] = time.perf_counter() - t0
        batch_time[name] = encounter_step_median_us(batch["step_law_time_ns"], batch["step_active"])
        flown.append(batch)
        say(CampaignEvent("simulate", k + 1, len(names), name, f"{elapsed[name]:.1f} s"))

    opt_time = np.full(n_enc, math.nan)
    methods = [""] * n_enc
    notes = [""] * n_enc
    if not optimal:
        return flown, elapsed, batch_time, (opt_time, methods, ["not requested"] * n_enc)

    def finished(done: int, e: int, solved: tuple[float, str, str, bool], took_s: float) -> None:
        opt_time[e], methods[e], notes[e], cached = solved
        took = "cached" if cached else f"{took_s:.1f} s"
        outcome = f"{opt_time[e]:.2f} s" if math.isfinite(opt_time[e]) else "no solution"
        say(CampaignEvent("optimal", done, n_enc, items[e].name, f"{outcome} ({took})"))

    t0 = time.perf_counter()
    if pool is None:
        kwargs.setdefault("progress", False)
        for e, sc in enumerate(items):
            say(CampaignEvent("optimal", e, n_enc, sc.name))
            t1 = time.perf_counter()
            solved = _solve(sc, kwargs)
            finished(e + 1, e, solved, time.perf_counter() - t1)
    else:
        kwargs["progress"] = False  # (the workers' solves report through say, as they end)
        say(CampaignEvent("optimal", 0, n_enc, items[0].name))
        todo = {pool.submit(_solve_timed, sc, kwargs): e for e, sc in enumerate(items)}
        for done, future in enumerate(as_completed(todo), start=1):
            solved, took_s = future.result()
            finished(done, todo[future], solved, took_s)
    elapsed["optimal"] = time.perf_counter() - t0
    return flown, elapsed, batch_time, (opt_time, methods, notes)


def run_campaign(
    scenarios: Sequence[Scenario],
    laws: Sequence[str | GuidanceLaw],
    *,
    optimal: bool = False,
    progress: Progress | None = None,
    optimal_kwargs: Mapping[str, Any] | None = None,
    meta: Mapping[str, Any] | None = None,
    jobs: int = 1,
) -> CampaignResult:
    """Fly each law over the whole suite (one batch per law) and, optionally, solve the optima.

    Parameters
    ----------
    scenarios : sequence of Scenario
        The ``E`` encounters (one ``dt`` for all, as :func:`uavoid.sim.simulate` needs).
    laws : sequence of str or GuidanceLaw
        Registered law names (``"paper"``, ``"near-optimal"``...) or law objects.
    optimal : bool
        Also solve each encounter's minimum-time optimum (one by one, read from
        or written to the optimal module's disk cache).
    progress : callable, optional
        Called with a :class:`CampaignEvent` when each unit of work (a law's
        batch, an encounter's optimum) starts and when it ends.
    optimal_kwargs : mapping, optional
        Keywords for :func:`uavoid.optimal.api.solve_optimal` (``cache_dir``,
        ``settings``, ``nodes``, ``method``...).
    meta : mapping, optional
        Kept as :attr:`CampaignResult.meta` (the suite's name, size, seed).
    jobs : int
        Worker processes (0: one per CPU). With more than one, each law's suite
        is flown as that many interleaved batches, one per process, and the
        optima are solved that many at a time. The table is the one batch's,
        to the bit (an encounter is flown the same alone and in any batch), but
        the decision times are those of the smaller batches, on cores that
        share the machine, so take timing figures with ``jobs=1``. The workers
        are started with ``spawn``: a script that calls this must guard its
        top level with ``if __name__ == "__main__":``, and
        law objects and ``optimal_kwargs`` must pickle (a ``progress`` callback
        in ``optimal_kwargs`` is dropped: the solves report through
        ``progress``).

    Returns
    -------
    CampaignResult

    Raises
    ------
    InputError
        For no scenario, no law, an unknown or repeated law, scenarios the
        simulator rejects (different ``dt``), ``jobs`` that is not a whole
        number at least 0, or ``optimal_kwargs`` that
        :func:`~uavoid.optimal.api.solve_optimal` rejects.
    UavoidError
        When ``optimal`` is set, CasADi is missing and an encounter needs the
        numerical optimum (raised before any simulation). Any other failure of
        one encounter's solve does not stop the campaign: it counts as
        unsolvable and its note says why.

    Examples
    --------
    >>> from uavoid.suite import random_suite
    >>> res = run_campaign(random_suite(2, seed=3), ["goal"])
    >>> len(res), res.summary()["goal"]["arrived"]
    (2, 2)
    """
    items = list(scenarios)
    if not items:
        raise InputError("no scenario to run", field="scenarios", value=0)
    for k, item in enumerate(items):
        if not isinstance(item, Scenario):
            raise InputError(
                "expected a Scenario", field=f"scenarios[{k}]", value=type(item).__name__
            )
    names = check_laws(laws)
    kwargs = dict(optimal_kwargs or {})
    if optimal:
        _check_optimal(items, kwargs)
    say = progress or (lambda event: None)
    n_enc = len(items)
    chunks = min(_workers(jobs), n_enc)
    if chunks > 1:
        from uavoid.sim.simulator import _common_dt

        _common_dt(items, None)  # (one dt for all: checked here, not in each chunk)
    pool = (
        ProcessPoolExecutor(max_workers=chunks, mp_context=multiprocessing.get_context("spawn"))
        if chunks > 1
        else None
    )
    try:
        work = _campaign_work(items, names, laws, optimal, kwargs, say, pool, chunks)
    except BaseException:
        if pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)
        raise
    if pool is not None:
        pool.shutdown()
    flown, elapsed, batch_time, (opt_time, methods, notes) = work

    kinds = [_kinds(s) for s in items]
    per_enc = {
        "scenario": np.array([s.name for s in items], dtype=str),
        "encounter": np.arange(n_enc, dtype=np.int64),
        "n_intruders": np.array([len(k) for k in kinds], dtype=np.int64),
        "intruder_kinds": np.array(["+".join(k) for k in kinds], dtype=str),
        "turning": np.array([bool(set(k) - _STRAIGHT_KINDS) for k in kinds], dtype=bool),
        "safety_radius_m": np.array([s.safety_radius for s in items], dtype=float),
    }

    solvable = np.isfinite(opt_time)

    def stack(name: str) -> NDArray[Any]:
        return np.concatenate([b[name] for b in flown])

    def tile(values: NDArray[Any]) -> NDArray[Any]:
        return np.tile(values, len(names))

    arrival = stack("arrival_time_s")
    arrived = stack("arrived")
    min_sep = stack("min_separation_m")
    optimum = tile(opt_time)
    with np.errstate(invalid="ignore", divide="ignore"):
        pct = np.where(arrived & (optimum > 0), 100.0 * (arrival - optimum) / optimum, math.nan)
    return CampaignResult(
        laws=tuple(names),
        n_encounters=n_enc,
        optimal=optimal,
        scenario=tile(per_enc["scenario"]),
        law=np.repeat(np.array(names, dtype=str), n_enc),
        encounter=tile(per_enc["encounter"]),
        n_intruders=tile(per_enc["n_intruders"]),
        intruder_kinds=tile(per_enc["intruder_kinds"]),
        turning=tile(per_enc["turning"]),
        safety_radius_m=tile(per_enc["safety_radius_m"]),
        arrived=arrived.astype(bool),
        arrival_time_s=np.where(arrived, arrival, math.nan),
        time_over_straight_s=stack("time_over_straight_s"),
        path_length_m=stack("path_length_m"),
        min_separation_m=min_sep,
        min_separation_ratio=stack("min_separation_ratio"),
        loss_of_separation=min_sep < tile(per_enc["safety_radius_m"]) - LOS_MARGIN_M,
        time_in_violation_s=stack("time_in_violation_s"),
        turn_rate_sign_changes=stack("turn_rate_sign_changes").astype(np.int64),
        turn_rate_total_variation=stack("turn_rate_total_variation"),
        decision_time_median_us=stack("decision_time_median_us"),
        solvable=tile(solvable),
        optimal_method=tile(np.array(methods, dtype=str)),
        optimal_time_s=optimum,
        time_over_optimal_pct=pct,
        optimal_notes=tuple(notes),
        batch_decision_time_us=batch_time,
        elapsed_s=elapsed,
        meta=dict(meta or {}),
    )


# --------------------------------------------------------------------------- reports


def _fmt(value: Any, spec: str, suffix: str = "") -> str:
    return "-" if value is None else f"{format(value, spec)}{suffix}"


def _summary_rows(result: CampaignResult) -> tuple[list[str], list[list[str]]]:
    """Header and cells of the per-law table (plain strings)."""
    head = ["law", "arrived"]
    if result.optimal:
        head += ["over opt. static/straight med/worst", "over opt. turning med/worst"]
    else:
        head += ["over straight line med/worst"]
    head += ["LoS", "min sep/Rp", "sign changes med/max", "decision med [us]"]
    rows = []
    for law, s in result.summary().items():
        cells = [law, f"{s['arrived']}/{s['encounters']}"]
        if result.optimal:
            for group in ("static_straight", "turning"):
                g = s["time_over_optimal_pct"][group]
                cells.append(
                    f"{_fmt(g['median'], '.2f', '%')} / {_fmt(g['worst'], '.2f', '%')}"
                    + (f" (n={g['arrived']})" if g["arrived"] == g["solvable"] else
                       f" (n={g['arrived']}, {g['solvable'] - g['arrived']} not arrived)")
                )  # fmt: skip
        else:
            st = s["time_over_straight_s"]
            cells.append(f"{_fmt(st['median'], '.1f', ' s')} / {_fmt(st['worst'], '.1f', ' s')}")
        los = s["loss_of_separation"]
        sc = s["sign_changes"]
        cells += [
            f"{los['count']}/{los['of']} {los['among']}",
            _fmt(s["min_separation_ratio"]["min"], ".4f"),
            f"{_fmt(sc['median'], '.0f')} / {_fmt(sc['max'], '.0f')}",
            _fmt(s["decision_time_us"]["median"], ".1f"),
        ]
        rows.append(cells)
    return head, rows


def format_summary_table(result: CampaignResult) -> str:
    """The per-law table as aligned plain text (what ``uavoid compare`` prints)."""
    head, rows = _summary_rows(result)
    widths = [max(len(r[c]) for r in [head, *rows]) for c in range(len(head))]
    lines = [
        "  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True)) for r in [head, *rows]
    ]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(line.rstrip() for line in lines)


def summary_markdown(result: CampaignResult, *, command: str = "") -> str:
    """summary.md: how the campaign was run, the per-law table, the losses and the unsolved."""
    head, rows = _summary_rows(result)
    meta = ", ".join(f"{k} = {v}" for k, v in result.meta.items())
    out = ["# Campaign summary", ""]
    if command:
        out += [f"Command: `{command}`", ""]
    out += [
        f"{result.n_encounters} encounters{' (' + meta + ')' if meta else ''}; laws: "
        + ", ".join(f"`{law}`" for law in result.laws)
        + "; optimum: "
        + ("solved" if result.optimal else "not requested")
        + ".",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "|".join("---" for _ in head) + "|",
    ]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    out += [
        "",
        "Time over the optimum: over the arrived runs of solvable encounters (the optimum found "
        "a verified safe path); *turning* encounters have at least one intruder that is neither "
        "static nor straight. LoS: minimum separation below Rp - 1 ft, counted among "
        + ("solvable" if result.optimal else "all")
        + " encounters. Decision time: the median over the encounters of their median law time "
        "per step, in a batch of all encounters.",
    ]
    for law, s in result.summary().items():
        names = s["loss_of_separation"]["scenarios"]
        if names:
            out += ["", f"Losses of separation of `{law}`: " + ", ".join(names)]
    unsolved = result.document()["unsolved"]
    if unsolved:
        out += ["", f"Encounters without a verified optimum ({len(unsolved)}):", ""]
        out += [f"- {name}: {note}" for name, note in unsolved.items()]
    return "\n".join(out) + "\n"
