"""DO-365 horizontal well clear along a flown encounter (``uavoid run FILE.daa``).

A law keeps the protected circle Rp; DO-365's horizontal well clear asks more: no
traffic within DTHR, nor closing with ``0 <= TAUMOD <= TTHR`` and a projected
closest approach (DCPA) within DTHR (:func:`uavoid.conflict.do365.horizontal_wcv`).
:func:`horizontal_wcv_time` judges a recorded flight by it, each step from the
ownship's and each intruder's state then (their straight projections, as
DAIDALUS projects them), with DTHR = Rp by default. :func:`horizontal_alert_levels`
gives the DAIDALUS alert levels the flight would raise, from the same projections.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from uavoid.conflict.do365 import (
    DO_365B_NO_SUM,
    TTHR_PHASE_I,
    DaidalusConfig,
    horizontal_metrics,
    horizontal_wcv,
    volume_alerts,
)
from uavoid.errors import InputError
from uavoid.scenario import Scenario
from uavoid.sim.result import SimulationResult

__all__ = ["horizontal_alert_levels", "horizontal_wcv_time", "update_steps"]


def horizontal_wcv_time(
    result: SimulationResult,
    scenario: Scenario,
    *,
    dthr: float | None = None,
    tthr: float = TTHR_PHASE_I,
) -> tuple[float, NDArray[np.bool_]]:
    """Time a flown encounter spends in DO-365 horizontal well-clear violation.

    Parameters
    ----------
    result : SimulationResult
        One recorded flight of ``scenario`` (``simulate(..., record=True)[e]``).
    scenario : Scenario
        The scenario flown (its intruders' motions give their velocities).
    dthr : float, optional
        Distance threshold, m (default the scenario's Rp).
    tthr : float
        Modified-tau threshold, s (35 s, DO-365 Phase I).

    Returns
    -------
    float
        Seconds in violation of any intruder, each recorded step counted for
        the step that follows it.
    ndarray of bool, shape (T,)
        Whether each recorded time is in violation.

    Raises
    ------
    InputError
        Naming ``result`` for a flight that was not recorded.

    Examples
    --------
    >>> from uavoid.io.scenario_file import load_scenario
    >>> from uavoid.sim import simulate
    >>> s = load_scenario("paper-crossing")
    >>> seconds, _ = horizontal_wcv_time(simulate(s, "near-optimal")[0], s)
    >>> seconds
    0.0
    """
    t = _recorded_times(result)
    d = scenario.safety_radius if dthr is None else float(dthr)
    wcv = np.zeros(t.size, dtype=bool)
    for rel_pos, rel_vel in _relative(result, scenario, np.arange(t.size)):
        m = horizontal_metrics(rel_pos, rel_vel, dmod=d)
        wcv |= horizontal_wcv(m, dthr=d, tthr=tthr)
    step = np.diff(t, append=t[-1])
    return float(np.sum(step[wcv])), wcv


def horizontal_alert_levels(
    result: SimulationResult,
    scenario: Scenario,
    config: DaidalusConfig = DO_365B_NO_SUM,
    *,
    dthr: float | None = None,
    period: float = 1.0,
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The DAIDALUS alert levels a flown encounter raises, intruder by intruder.

    Every ``period`` seconds (DAIDALUS's update, 1 s in its files), from the
    first recorded step at or after that time: the time to each volume of alert
    of ``config``'s first alerter (DWC_Phase_I's by default, DTHR = Rp by default)
    along the straight projections, then its alerting times and the
    configuration's filter (:func:`uavoid.conflict.do365.volume_alerts`). The
    flight is horizontal, so
    the vertical thresholds are not applied (co-altitude traffic): for traffic
    at another altitude the levels overstate DAIDALUS's.

    Parameters
    ----------
    result : SimulationResult
        One recorded flight of ``scenario``.
    scenario : Scenario
        The scenario flown.
    config : DaidalusConfig
        Its alerter 1, lookahead and alerting logic (default DAIDALUS's
        ``DO_365B_no_SUM``).
    dthr : float, optional
        Distance threshold of every level, m (default the scenario's Rp).
    period : float
        s between updates, > 0.

    Returns
    -------
    times : ndarray, shape (T,)
        The updates, s.
    levels : ndarray of int64, shape (T, intruders)
        0 (none) to 3 (warning).

    Examples
    --------
    The paper's crossing starts within the alerting time of the volume, so both
    laws raise a corrective alert (2) at the first update (an intruder's first
    update counts M times in the M of N). ``near-optimal``'s turn clears it
    within seconds; the faithful law's chattering heading goes on to a warning (3).

    >>> from uavoid.io.scenario_file import load_scenario
    >>> from uavoid.sim import simulate
    >>> s = load_scenario("paper-crossing")
    >>> for law in ("near-optimal", "paper"):
    ...     times, levels = horizontal_alert_levels(simulate(s, law)[0], s)
    ...     alerted = times[levels[:, 0] > 0]
    ...     print(law, int(levels.max()), round(alerted[0]), round(alerted[-1]))
    near-optimal 2 0 4
    paper 3 0 80
    """
    t = _recorded_times(result)
    step = update_steps(result, period)
    config = config.overridden(dthr=scenario.safety_radius if dthr is None else float(dthr))
    flat = np.zeros((step.size, 1))  # (co-altitude)
    columns = [
        volume_alerts(np.hstack([rel_pos, flat]), np.hstack([rel_vel, flat]), t[step], config)[1]
        for rel_pos, rel_vel in _relative(result, scenario, step)
    ]  # fmt: skip
    levels = np.stack(columns, axis=-1) if columns else np.zeros((step.size, 0), dtype=np.int64)
    return t[step], levels


def update_steps(result: SimulationResult, period: float = 1.0) -> NDArray[np.intp]:
    """The recorded steps of a flight at DAIDALUS's updates, every ``period`` seconds.

    From the first recorded time: at each update, the first recorded step at
    or after it (within 1e-9 s), the last step for updates past the end.

    Examples
    --------
    >>> from uavoid.io.scenario_file import load_scenario
    >>> from uavoid.sim import simulate
    >>> result = simulate(load_scenario("paper-crossing"), "goal")[0]
    >>> step = update_steps(result, 1.0)
    >>> np.asarray(result.t)[step[:3]].round(6).tolist()
    [0.0, 1.0, 2.0]
    """
    t = _recorded_times(result)
    if not (np.isfinite(period) and period > 0.0):
        raise InputError("must be finite and > 0", field="period", value=period)
    times = np.arange(t[0], t[-1] + 1e-9, period)
    return np.minimum(np.searchsorted(t, times - 1e-9), t.size - 1)


def _recorded_times(result: SimulationResult) -> NDArray[np.float64]:
    """The times of a recorded flight; an error naming ``result`` for one not recorded."""
    if not result.recorded:
        raise InputError("needs a recorded flight (simulate(..., record=True))", field="result")
    return np.asarray(result.t, dtype=float)


def _relative(
    result: SimulationResult, scenario: Scenario, step: NDArray[np.intp]
) -> list[tuple[NDArray, NDArray]]:
    """Each intruder's position and velocity relative to the ownship at the steps ``step``."""
    t = np.asarray(result.t, dtype=float)[step]
    psi = np.asarray(result.psi, dtype=float)[step]
    own = np.stack([np.asarray(result.x)[step], np.asarray(result.y)[step]], axis=-1)
    vel = scenario.speed * np.stack([np.cos(psi), np.sin(psi)], axis=-1)
    return [
        (intruder.motion.position(t) - own, intruder.motion.velocity(t) - vel)
        for intruder in scenario.intruders
    ]
