"""Guidance laws behind one Protocol, registered by name (``paper``, ``near-optimal``, ...)."""

from uavoid.guidance import near_optimal  # noqa: F401  (registers "near-optimal")
from uavoid.guidance.base import (
    LAWS,
    Command,
    GuidanceLaw,
    Observation,
    make_law,
    register_law,
)

__all__ = ["LAWS", "Command", "GuidanceLaw", "Observation", "make_law", "register_law"]
