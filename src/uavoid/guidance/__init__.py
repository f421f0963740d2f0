"""Guidance laws behind one Protocol, registered by name (``paper``, ``near-optimal``, ``mvp``)."""

from uavoid.guidance import baselines, mvp, near_optimal, paper  # noqa: F401  (register the laws)
from uavoid.guidance.base import (
    LAWS,
    Command,
    GuidanceLaw,
    Observation,
    make_law,
    register_law,
)

__all__ = ["LAWS", "Command", "GuidanceLaw", "Observation", "make_law", "register_law"]
