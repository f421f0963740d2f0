"""Intruder motion models: static, straight, turn, cosine-turn, table-turn, track.

Every model satisfies :class:`MotionModel` and is registered by name in
:data:`MOTION_MODELS`.
"""

from uavoid.motion.base import (
    MOTION_MODELS,
    Composite,
    MotionModel,
    Static,
    Straight,
    Turn,
    register_motion,
)

__all__ = [
    "MOTION_MODELS",
    "Composite",
    "MotionModel",
    "Static",
    "Straight",
    "Turn",
    "register_motion",
]
