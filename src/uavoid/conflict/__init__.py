"""Conflict prediction: straight-flight CPA, DO-365 quantities and turning intruders.

Modules
-------
:mod:`~uavoid.conflict.cpa`
    Closest point of approach of straight, constant-velocity flight (Eq. 17)
    and the protected circle's entry and exit times.
:mod:`~uavoid.conflict.do365`
    DO-365 horizontal quantities as DAIDALUS prints them.
:mod:`~uavoid.conflict.bands`
    DAIDALUS's horizontal direction bands (:func:`direction_bands`).
:mod:`~uavoid.conflict.turning`
    The paper's prediction for an intruder at constant lateral acceleration:
    search windows and linearization (Eqs. 18-27).
:mod:`~uavoid.conflict.exact`
    The true first and global minima of distance and the first entry into the
    protected circle, against any intruder motion model.
:mod:`~uavoid.conflict.predict`
    :func:`predict_conflicts`, the entry point the guidance laws call, with a
    registry of predictors by name (``"paper"``, ``"exact"``).

All SI; headings counter-clockwise from east, lateral acceleration positive
left. Definitions and the accuracy of the paper's linearization are in
``docs/conflict-prediction.md``.
"""

from uavoid.conflict.bands import DirectionBands, direction_bands
from uavoid.conflict.cpa import StraightConflict, closest_approach, predict_straight
from uavoid.conflict.do365 import (
    DMOD_PHASE_I,
    LOOKAHEAD,
    HorizontalMetrics,
    horizontal_closure_rate,
    horizontal_metrics,
    horizontal_separation,
    projected_cpa,
    projected_hmd,
    relative_speed,
    taumod,
)
from uavoid.conflict.exact import ExactConflict, exact_conflict, exact_turning, natural_span
from uavoid.conflict.predict import (
    PREDICTORS,
    ConflictPrediction,
    ConflictPredictor,
    ExactPredictor,
    PairStates,
    PaperPredictor,
    make_predictor,
    predict_conflicts,
    register_predictor,
)
from uavoid.conflict.turn_distance import least_distance_turn
from uavoid.conflict.turning import (
    STRAIGHT_RADIUS,
    TurningConflict,
    arc_state,
    predict_turning,
    turn_circle,
)

__all__ = [
    "DMOD_PHASE_I",
    "LOOKAHEAD",
    "PREDICTORS",
    "STRAIGHT_RADIUS",
    "ConflictPrediction",
    "ConflictPredictor",
    "DirectionBands",
    "ExactConflict",
    "ExactPredictor",
    "HorizontalMetrics",
    "PairStates",
    "PaperPredictor",
    "StraightConflict",
    "TurningConflict",
    "arc_state",
    "closest_approach",
    "direction_bands",
    "exact_conflict",
    "exact_turning",
    "horizontal_closure_rate",
    "horizontal_metrics",
    "horizontal_separation",
    "least_distance_turn",
    "make_predictor",
    "natural_span",
    "predict_conflicts",
    "predict_straight",
    "predict_turning",
    "projected_cpa",
    "projected_hmd",
    "register_predictor",
    "relative_speed",
    "taumod",
    "turn_circle",
]
