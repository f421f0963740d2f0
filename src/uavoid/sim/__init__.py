"""The batch simulator and its results.

:func:`simulate` flies ``E`` encounters (scenarios) together under one guidance
law and returns a :class:`BatchResult` (metrics as ``(E,)`` arrays, time
histories if recorded); ``result[e]`` is one encounter's
:class:`SimulationResult`.
"""

from uavoid.sim.result import METRIC_KEYS, BatchResult, SimulationResult
from uavoid.sim.simulator import simulate

__all__ = ["METRIC_KEYS", "BatchResult", "SimulationResult", "simulate"]
