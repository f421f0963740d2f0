"""The paper study: every built-in paper scenario under each guidance law.

:func:`run_study` simulates the scenarios (and fetches the minimum-time
reference when it can); :func:`write_study` writes the figures, the summary
tables and ``report.md``. ``uavoid paper`` is a thin layer over the two.
"""

from uavoid.study.paper import (
    BASELINE_LAWS,
    CaseResult,
    OptimalReference,
    StudyResult,
    default_laws,
    run_study,
)
from uavoid.study.report import StudyFiles, render_report, write_study

__all__ = [
    "BASELINE_LAWS",
    "CaseResult",
    "OptimalReference",
    "StudyFiles",
    "StudyResult",
    "default_laws",
    "render_report",
    "run_study",
    "write_study",
]
