"""Intruder motion models: static, straight, turn, cosine-turn, table-turn, track.

Every model satisfies :class:`MotionModel` and is registered by name in
:data:`MOTION_MODELS`; each class builds a one-intruder model from a scenario
file's table with ``from_config`` (see :mod:`uavoid.motion.base`).
"""

from uavoid.motion.base import (
    MOTION_MODELS,
    Composite,
    ConfigurableModel,
    MotionModel,
    Static,
    Straight,
    Turn,
    as_positions,
    as_values,
    motion_from_config,
    register_motion,
)
from uavoid.motion.cosine import CosineTurn
from uavoid.motion.integrated import HeadingIntegrated
from uavoid.motion.table import TableTurn
from uavoid.motion.track import Track

__all__ = [
    "MOTION_MODELS",
    "Composite",
    "ConfigurableModel",
    "CosineTurn",
    "HeadingIntegrated",
    "MotionModel",
    "Static",
    "Straight",
    "TableTurn",
    "Track",
    "Turn",
    "as_positions",
    "as_values",
    "motion_from_config",
    "register_motion",
]
