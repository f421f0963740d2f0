"""Minimum-time references: the exact static optimum and the numerical optimum.

:func:`solve_optimal` is the entry point: the exact closed form
(:func:`exact_static_optimum`) for one static obstacle, direct multiple shooting
with CasADi + IPOPT (:mod:`uavoid.optimal.numerical`, the ``optimal`` extra)
otherwise, every solution verified by re-simulation and cached on disk
(:mod:`uavoid.optimal.cache`).
"""

from uavoid.optimal.api import METHODS, OptimalResult, solve_optimal
from uavoid.optimal.cache import SolutionCache, cache_key, default_cache_dir
from uavoid.optimal.exact_static import ExactPath, PathSegment, exact_static_optimum
from uavoid.optimal.numerical import (
    MultiStartReport,
    NumericalPath,
    NumericalSettings,
    StartOutcome,
    Verification,
    WarmStart,
    run_multistart,
    solve_numerical,
    verify_path,
)

__all__ = [
    "METHODS",
    "ExactPath",
    "MultiStartReport",
    "NumericalPath",
    "NumericalSettings",
    "OptimalResult",
    "PathSegment",
    "SolutionCache",
    "StartOutcome",
    "Verification",
    "WarmStart",
    "cache_key",
    "default_cache_dir",
    "exact_static_optimum",
    "run_multistart",
    "solve_numerical",
    "solve_optimal",
    "verify_path",
]
