"""Results of :func:`uavoid.sim.simulate`: metrics and time histories, as arrays.

:class:`BatchResult` holds ``E`` encounters: every metric as an ``(E,)``
array and, when recorded, the time histories as ``(K, E)`` / ``(K, E, M)``
arrays of which encounter ``e`` uses the first ``n_samples[e]`` rows (the
rest repeat its final state). ``result[e]`` (or ``result.single()`` for a
batch of one) is that encounter's :class:`SimulationResult`, with 1-d
histories trimmed to its own length.

Metrics (SI, per encounter)
---------------------------
arrived
    The closest approach to the goal within some step came within the goal
    tolerance before the time limit.
arrival_time_s
    The instant of that closest approach, on the exact arc of the step (NaN if
    not arrived). Neither the tolerance nor ``dt`` biases it.
end_time_s
    Arrival time, or the end of the last step (the first multiple of ``dt``
    at or after the time limit).
path_length_m
    ``V * end_time_s`` (the speed is constant).
min_separation_m, min_separation_ratio
    Smallest ownship-intruder distance over the continuous trajectory, and
    that over ``Rp`` (inf without intruders). Every local minimum of the
    sampled distance that could beat the smallest sample is refined by a
    golden-section search on the exact motions over the two steps around it
    (the distance is taken unimodal within one step).
time_in_violation_s
    Time during which at least one intruder is closer than ``Rp``. Each step
    is integrated with the relative position moving linearly between its
    exact end points (the chord): exact for pairs that fly straight, else an
    error of order ``a dt^2 / v_radial`` per entry or exit of the circle.
time_over_straight_s
    ``arrival_time_s - |goal - start| / V``: the time lost against the
    straight line (not against the unobstructed Dubins path; NaN if not
    arrived).
turn_rate_sign_changes
    Number of changes between strictly positive and strictly negative
    commands, skipping zeros (``+, 0, -`` is one change). A command with
    ``|u| <= 1e-9 C`` counts as zero, so that rounding noise around a
    straight flight (``u = +-1e-17``) is not counted as chattering.
turn_rate_total_variation
    ``sum |u[k+1] - u[k]|`` over the commands, rad/s.
decision_time_median_us
    Median over the encounter's steps of the law's wall time per
    encounter-step: the time of the ``command`` call divided by the number of
    active encounters of the batch (for a batch of one, the time per call).
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uavoid.errors import InputError
from uavoid.units import to_unit

__all__ = ["METRIC_KEYS", "BatchResult", "SimulationResult", "encounter_step_median_us"]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

METRIC_KEYS = (
    "scenario",
    "law",
    "arrived",
    "arrival_time_s",
    "path_length_m",
    "min_separation_m",
    "min_separation_ratio",
    "time_in_violation_s",
    "turn_rate_sign_changes",
    "turn_rate_total_variation",
    "decision_time_median_us",
)
"""The keys of :meth:`SimulationResult.metrics`, in order."""


def _number(value: float) -> float | None:
    """A finite float, or None (JSON has no NaN or inf)."""
    value = float(value)
    return value if math.isfinite(value) else None


def _require_pandas() -> Any:
    try:
        import pandas as pd
    except ImportError:
        raise InputError(
            "to_pandas needs pandas: pip install 'uavoid[pandas]'", field="pandas"
        ) from None
    return pd


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One encounter's run: its metrics and (if recorded) its time histories.

    Histories have ``K`` samples (the start, every step end, and the arrival
    instant as the last one). Row ``k`` of ``u``, ``conflict``, ``side`` and
    ``decision_time_us`` is the command given at ``t[k]`` and held until
    ``t[k+1]``; the last row has none (NaN, False, 0, NaN). When not recorded
    (``recorded`` False) the histories are empty.

    Attributes
    ----------
    scenario, law : str
        Names of the scenario and of the guidance law.
    dt : float
        Step, s.
    safety_radius : float
        Rp, m.
    display_units : str
        The scenario's length unit for plots and reports.
    intruder_names : tuple of str
        ``M`` names.
    recorded : bool
    t, x, y, psi, u, decision_time_us : (K,) float
        s, m, m, rad (ccw from east), rad/s (positive left), microseconds.
    conflict : (K,) bool
    side : (K,) int8
        +1 left, -1 right, 0 none.
    intruder_x, intruder_y, intruder_distance : (K, M) float
        m.
    arrived, arrival_time_s, end_time_s, path_length_m, min_separation_m, \
min_separation_ratio, time_in_violation_s, time_over_straight_s, \
turn_rate_sign_changes, turn_rate_total_variation, decision_time_median_us
        The metrics (module docstring).
    intruder_min_separation_m : (M,) float
        Per intruder, m.
    """

    scenario: str
    law: str
    dt: float
    safety_radius: float
    display_units: str
    intruder_names: tuple[str, ...]
    recorded: bool
    t: FloatArray
    x: FloatArray
    y: FloatArray
    psi: FloatArray
    u: FloatArray
    conflict: BoolArray
    side: NDArray[np.int8]
    decision_time_us: FloatArray
    intruder_x: FloatArray
    intruder_y: FloatArray
    intruder_distance: FloatArray
    arrived: bool
    arrival_time_s: float
    end_time_s: float
    path_length_m: float
    min_separation_m: float
    intruder_min_separation_m: FloatArray
    min_separation_ratio: float
    time_in_violation_s: float
    time_over_straight_s: float
    turn_rate_sign_changes: int
    turn_rate_total_variation: float
    decision_time_median_us: float

    def metrics(self) -> dict[str, Any]:
        """The metrics as a JSON-able dict with exactly the keys :data:`METRIC_KEYS`.

        Values that are not finite (the arrival time of a run that did not
        arrive, the separation without intruders) are None.
        """
        return {
            "scenario": self.scenario,
            "law": self.law,
            "arrived": bool(self.arrived),
            "arrival_time_s": _number(self.arrival_time_s),
            "path_length_m": _number(self.path_length_m),
            "min_separation_m": _number(self.min_separation_m),
            "min_separation_ratio": _number(self.min_separation_ratio),
            "time_in_violation_s": _number(self.time_in_violation_s),
            "turn_rate_sign_changes": int(self.turn_rate_sign_changes),
            "turn_rate_total_variation": _number(self.turn_rate_total_variation),
            "decision_time_median_us": _number(self.decision_time_median_us),
        }

    def _columns(self, length_unit: str) -> list[tuple[str, str, NDArray[Any]]]:
        if not self.recorded:
            raise InputError(
                "the run kept no time histories (simulate(..., record=False))", field="record"
            )
        scale = float(to_unit(1.0, length_unit, "length"))
        cols: list[tuple[str, str, NDArray[Any]]] = [
            ("t", "s", self.t),
            ("x", length_unit, self.x * scale),
            ("y", length_unit, self.y * scale),
            ("psi", "rad", self.psi),
            ("u", "rad/s", self.u),
            ("conflict", "none", self.conflict.astype(int)),
            ("side", "none", self.side.astype(int)),
            ("decision_time", "s", self.decision_time_us * 1e-6),
        ]
        for m, name in enumerate(self.intruder_names):
            cols += [
                (f"{name}_x", length_unit, self.intruder_x[:, m] * scale),
                (f"{name}_y", length_unit, self.intruder_y[:, m] * scale),
                (f"{name}_distance", length_unit, self.intruder_distance[:, m] * scale),
            ]
        return cols

    def to_pandas(self, *, length_unit: str = "m") -> Any:
        """The time histories as a pandas DataFrame, one row per sample.

        Columns ``t, x, y, psi, u, conflict, side, decision_time`` and
        ``<intruder>_x, <intruder>_y, <intruder>_distance``; the unit of each
        column is in ``DataFrame.attrs["units"]``.

        Raises
        ------
        InputError
            If pandas is not installed or the run was not recorded.
        """
        pd = _require_pandas()
        cols = self._columns(length_unit)
        frame = pd.DataFrame({name: values for name, _, values in cols})
        frame.attrs["units"] = {name: unit for name, unit, _ in cols}
        frame.attrs["scenario"] = self.scenario
        frame.attrs["law"] = self.law
        return frame

    def to_csv(self, path: str | os.PathLike[str], *, length_unit: str = "m") -> None:
        """Write the time histories as CSV: a header row, a units row (``[s],[m],...``), data.

        Lengths are written in ``length_unit`` (m by default; ``"ft"``...).
        """
        cols = self._columns(length_unit)
        with open(path, "w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow([name for name, _, _ in cols])
            writer.writerow([f"[{unit}]" for _, unit, _ in cols])
            for row in zip(*(values.tolist() for _, _, values in cols), strict=True):
                writer.writerow(row)


def encounter_step_median_us(
    step_law_time_ns: NDArray[np.int64], step_active: NDArray[np.int64]
) -> float:
    """Median over steps of the law's time per active encounter, us (NaN: no step).

    :attr:`BatchResult.decision_time_encounter_step_median_us` of the steps given
    (a campaign flown as several batches passes all their steps).
    """
    if step_law_time_ns.size == 0:
        return math.nan
    return float(np.median(step_law_time_ns / step_active)) / 1e3


@dataclass(frozen=True, eq=False)
class BatchResult:
    """The result of :func:`uavoid.sim.simulate` for ``E`` encounters.

    Attributes
    ----------
    scenarios : tuple of str
        Scenario names, ``E``.
    law : str
    dt : float
    safety_radius : (E,) float
    display_units : tuple of str
    intruder_names : tuple of tuple of str
        Each encounter's intruders; padded to ``M`` in the arrays.
    intruder_mask : (E, M) bool
        True for a real intruder.
    arrived, arrival_time_s, end_time_s, path_length_m, min_separation_m, \
min_separation_ratio, time_in_violation_s, time_over_straight_s, \
turn_rate_sign_changes, turn_rate_total_variation, decision_time_median_us : (E,)
        The metrics (module docstring).
    intruder_min_separation_m : (E, M) float
        inf for padding.
    step_law_time_ns : (S,) int64
        Wall time of the law's ``command`` call at each of the ``S`` steps.
    step_active : (S,) int64
        Number of active encounters at each step.
    recorded : bool
        Whether the histories were kept (``record=True``).
    n_samples : (E,) int64
        Samples of each encounter (``steps + 1``).
    t, x, y, psi, u, decision_time_us : (K, E) float
    conflict : (K, E) bool
    side : (K, E) int8
    intruder_x, intruder_y, intruder_distance : (K, E, M) float
        Histories, ``K = max(n_samples)`` (0 when not recorded); see
        :class:`SimulationResult` for their meaning.
    """

    scenarios: tuple[str, ...]
    law: str
    dt: float
    safety_radius: FloatArray
    display_units: tuple[str, ...]
    intruder_names: tuple[tuple[str, ...], ...]
    intruder_mask: BoolArray
    arrived: BoolArray
    arrival_time_s: FloatArray
    end_time_s: FloatArray
    path_length_m: FloatArray
    min_separation_m: FloatArray
    intruder_min_separation_m: FloatArray
    min_separation_ratio: FloatArray
    time_in_violation_s: FloatArray
    time_over_straight_s: FloatArray
    turn_rate_sign_changes: NDArray[np.int64]
    turn_rate_total_variation: FloatArray
    decision_time_median_us: FloatArray
    step_law_time_ns: NDArray[np.int64]
    step_active: NDArray[np.int64]
    recorded: bool
    n_samples: NDArray[np.int64]
    t: FloatArray
    x: FloatArray
    y: FloatArray
    psi: FloatArray
    u: FloatArray
    conflict: BoolArray
    side: NDArray[np.int8]
    decision_time_us: FloatArray
    intruder_x: FloatArray
    intruder_y: FloatArray
    intruder_distance: FloatArray

    def __len__(self) -> int:
        return len(self.scenarios)

    def __getitem__(self, index: int) -> SimulationResult:
        """Encounter ``index`` as a :class:`SimulationResult` (negative indices count back)."""
        n = len(self)
        if not isinstance(index, int | np.integer) or not -n <= index < n:
            raise InputError(f"no encounter {index!r} in a batch of {n}", field="index")
        e = int(index) % n
        m = len(self.intruder_names[e])
        k = int(self.n_samples[e]) if self.recorded else 0
        return SimulationResult(
            scenario=self.scenarios[e],
            law=self.law,
            dt=self.dt,
            safety_radius=float(self.safety_radius[e]),
            display_units=self.display_units[e],
            intruder_names=self.intruder_names[e],
            recorded=self.recorded,
            t=self.t[:k, e],
            x=self.x[:k, e],
            y=self.y[:k, e],
            psi=self.psi[:k, e],
            u=self.u[:k, e],
            conflict=self.conflict[:k, e],
            side=self.side[:k, e],
            decision_time_us=self.decision_time_us[:k, e],
            intruder_x=self.intruder_x[:k, e, :m],
            intruder_y=self.intruder_y[:k, e, :m],
            intruder_distance=self.intruder_distance[:k, e, :m],
            arrived=bool(self.arrived[e]),
            arrival_time_s=float(self.arrival_time_s[e]),
            end_time_s=float(self.end_time_s[e]),
            path_length_m=float(self.path_length_m[e]),
            min_separation_m=float(self.min_separation_m[e]),
            intruder_min_separation_m=self.intruder_min_separation_m[e, :m],
            min_separation_ratio=float(self.min_separation_ratio[e]),
            time_in_violation_s=float(self.time_in_violation_s[e]),
            time_over_straight_s=float(self.time_over_straight_s[e]),
            turn_rate_sign_changes=int(self.turn_rate_sign_changes[e]),
            turn_rate_total_variation=float(self.turn_rate_total_variation[e]),
            decision_time_median_us=float(self.decision_time_median_us[e]),
        )

    def __iter__(self) -> Iterator[SimulationResult]:
        for e in range(len(self)):
            yield self[e]

    def single(self) -> SimulationResult:
        """The only encounter of a batch of one.

        Raises
        ------
        InputError
            If the batch holds more than one encounter.
        """
        if len(self) != 1:
            raise InputError("the batch holds more than one encounter", field="single",
                             value=len(self))  # fmt: skip
        return self[0]

    @property
    def decision_time_step_median_us(self) -> float:
        """Median wall time of one ``command`` call for the whole batch, microseconds."""
        if self.step_law_time_ns.size == 0:
            return math.nan
        return float(np.median(self.step_law_time_ns)) / 1e3

    @property
    def decision_time_encounter_step_median_us(self) -> float:
        """Median over the steps of the law's time per active encounter, microseconds."""
        return encounter_step_median_us(self.step_law_time_ns, self.step_active)

    def metrics(self) -> list[dict[str, Any]]:
        """:meth:`SimulationResult.metrics` of every encounter, in order."""
        return [self[e].metrics() for e in range(len(self))]

    def to_pandas(self) -> Any:
        """The metrics as a pandas DataFrame, one row per encounter (columns :data:`METRIC_KEYS`).

        Raises
        ------
        InputError
            If pandas is not installed.
        """
        pd = _require_pandas()
        return pd.DataFrame(self.metrics(), columns=list(METRIC_KEYS))

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write the metrics as CSV, one row per encounter, columns :data:`METRIC_KEYS`.

        The units are in the column names (``_s``, ``_m``, ``_us``); empty
        cells are values that are not defined (None in :meth:`metrics`).
        Each encounter's time histories are written by ``result[e].to_csv``.
        """
        with open(path, "w", newline="", encoding="utf-8") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(METRIC_KEYS))
            writer.writeheader()
            for row in self.metrics():
                writer.writerow(row)
