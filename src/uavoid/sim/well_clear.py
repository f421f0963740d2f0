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

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from uavoid.conflict.do365 import (
    ALERTING_M_OF_N,
    ALERTING_TIMES_PHASE_I,
    LOOKAHEAD,
    TTHR_PHASE_I,
    ZTHR_ALERTS,
    alert_levels,
    horizontal_metrics,
    horizontal_wcv,
    time_to_wcv,
)
from uavoid.errors import InputError
from uavoid.scenario import Scenario
from uavoid.sim.result import SimulationResult

__all__ = ["horizontal_alert_levels", "horizontal_wcv_time"]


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
    if not result.recorded:
        raise InputError("needs a recorded flight (simulate(..., record=True))", field="result")
    t = np.asarray(result.t, dtype=float)
    d = scenario.safety_radius if dthr is None else float(dthr)
    own = np.stack([result.x, result.y], axis=-1)
    vel = scenario.speed * np.stack([np.cos(result.psi), np.sin(result.psi)], axis=-1)
    wcv = np.zeros(t.size, dtype=bool)
    for intruder in scenario.intruders:
        rel_pos = intruder.motion.position(t) - own
        rel_vel = intruder.motion.velocity(t) - vel
        m = horizontal_metrics(rel_pos, rel_vel, dmod=d)
        wcv |= horizontal_wcv(m, dthr=d, tthr=tthr)
    step = np.diff(t, append=t[-1])
    return float(np.sum(step[wcv])), wcv


def horizontal_alert_levels(
    result: SimulationResult,
    scenario: Scenario,
    *,
    dthr: float | None = None,
    tthr: float = TTHR_PHASE_I,
    alerting_times: Sequence[float] = ALERTING_TIMES_PHASE_I,
    m_of_n: tuple[int, int] = ALERTING_M_OF_N,
    period: float = 1.0,
    lookahead: float = LOOKAHEAD,
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The DAIDALUS alert levels a flown encounter raises, intruder by intruder.

    Every ``period`` seconds (DAIDALUS's update, 1 s in its files), from the
    first recorded step at or after that time: the time to each of the three
    volumes of alert of the straight projections
    (:func:`uavoid.conflict.do365.time_to_wcv`, DTHR = Rp by default, TTHR
    ``tthr``), then the alerting times and the M-of-N filter
    (:func:`uavoid.conflict.do365.alert_levels`). The flight is horizontal, so
    the vertical thresholds are not applied (co-altitude traffic): for traffic
    at another altitude the levels overstate DAIDALUS's.

    Parameters
    ----------
    result : SimulationResult
        One recorded flight of ``scenario``.
    scenario : Scenario
        The scenario flown.
    dthr : float, optional
        Distance threshold, m (default the scenario's Rp).
    tthr : float
        Modified-tau threshold, s.
    alerting_times : sequence of 3 float
        s, of levels 1 to 3.
    m_of_n : (int, int)
        The filter's M and N.
    period : float
        s between updates, > 0.
    lookahead : float
        s.

    Returns
    -------
    times : ndarray, shape (T,)
        The updates, s.
    levels : ndarray of int64, shape (T, intruders)
        0 (none) to 3 (warning).

    Examples
    --------
    The paper's crossing starts within the alerting time of the volume, so both
    laws raise a corrective alert (2) at once, on the second update (2 of 4).
    ``near-optimal``'s turn clears it within seconds; the faithful law's
    chattering heading goes on to a warning (3).

    >>> from uavoid.io.scenario_file import load_scenario
    >>> from uavoid.sim import simulate
    >>> s = load_scenario("paper-crossing")
    >>> for law in ("near-optimal", "paper"):
    ...     times, levels = horizontal_alert_levels(simulate(s, law)[0], s)
    ...     alerted = times[levels[:, 0] > 0]
    ...     print(law, int(levels.max()), round(alerted[0]), round(alerted[-1]))
    near-optimal 2 1 4
    paper 3 1 80
    """
    if not result.recorded:
        raise InputError("needs a recorded flight (simulate(..., record=True))", field="result")
    if not (np.isfinite(period) and period > 0.0):
        raise InputError("must be finite and > 0", field="period", value=period)
    t = np.asarray(result.t, dtype=float)
    times = np.arange(t[0], t[-1] + 1e-9, period)
    step = np.minimum(np.searchsorted(t, times - 1e-9), t.size - 1)
    times = t[step]
    d = scenario.safety_radius if dthr is None else float(dthr)
    psi = np.asarray(result.psi, dtype=float)[step]
    own = np.stack([np.asarray(result.x)[step], np.asarray(result.y)[step]], axis=-1)
    vel = scenario.speed * np.stack([np.cos(psi), np.sin(psi)], axis=-1)
    level = np.zeros(times.shape, dtype=float)[:, None]  # (co-altitude)
    columns = []
    for intruder in scenario.intruders:
        rel_pos = np.hstack([intruder.motion.position(times) - own, level])
        rel_vel = np.hstack([intruder.motion.velocity(times) - vel, level])
        to_volume = [
            time_to_wcv(rel_pos, rel_vel, dthr=d, zthr=z, tthr=tthr, lookahead=lookahead)
            for z in ZTHR_ALERTS
        ]
        columns.append(
            alert_levels(np.stack(to_volume, axis=-1), alerting_times=alerting_times, m_of_n=m_of_n)
        )
    levels = np.stack(columns, axis=-1) if columns else np.zeros((times.size, 0), dtype=np.int64)
    return times, levels
