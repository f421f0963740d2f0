"""DO-365 horizontal well clear along a flown encounter (``uavoid run FILE.daa``).

A law keeps the protected circle Rp; DO-365's horizontal well clear asks more: no
traffic within DTHR, nor closing with ``0 <= TAUMOD <= TTHR`` and a projected
closest approach (DCPA) within DTHR (:func:`uavoid.conflict.do365.horizontal_wcv`).
:func:`horizontal_wcv_time` judges a recorded flight by it, each step from the
ownship's and each intruder's state then (their straight projections, as
DAIDALUS projects them), with DTHR = Rp by default.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from uavoid.conflict.do365 import TTHR_PHASE_I, horizontal_metrics, horizontal_wcv
from uavoid.errors import InputError
from uavoid.scenario import Scenario
from uavoid.sim.result import SimulationResult

__all__ = ["horizontal_wcv_time"]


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
