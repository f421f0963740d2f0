"""Guidance laws behind one Protocol, registered by name (``paper``, ``near-optimal``, ``mvp``,
``daa-bands``)."""

from uavoid.guidance import (  # noqa: F401  (register the laws)
    baselines,
    daa_bands,
    mvp,
    near_optimal,
    paper,
)
from uavoid.guidance.base import (
    LAWS,
    Command,
    GuidanceLaw,
    Observation,
    make_law,
    register_law,
)

__all__ = ["LAWS", "Command", "GuidanceLaw", "Observation", "make_law", "register_law"]
