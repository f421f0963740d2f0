"""The one entry point a guidance law calls: expected conflicts with every intruder.

:func:`predict_conflicts` takes the ownship's straight-line state and the
intruders' sensed states for a batch of encounters and returns, per pair, the
expected conflict time and distance and the *static-equivalent obstacle*: the
paper regards the moving intruder "as non-moving obstacle, where its position
is equivalent to the position at the expected conflict time". How the time is
found is a :class:`ConflictPredictor` picked by name from :data:`PREDICTORS`:

``"paper"`` (:class:`PaperPredictor`)
    Eq. 17 for static and straight intruders; for turning ones (sensed lateral
    acceleration != 0) the search windows and the linearization of Eqs. 18-27
    (:func:`uavoid.conflict.turning.predict_turning`). The obstacle is the
    intruder's position *on its arc* at the expected time (the paper's model
    of the intruder; the tangent line is only the means of finding the time).
``"exact"`` (:class:`ExactPredictor`)
    The first local minimum of the true distance below the radius, else the
    global minimum (:mod:`uavoid.conflict.exact`), against ``motion`` if given
    (a :class:`~uavoid.motion.MotionModel`), else against the constant-turn
    prediction from the sensed state. The obstacle is the intruder's position
    at that time in the same motion.

Shapes (ufunc-style): the ownship arrays have shape ``(..., 2)`` (a batch
``B``), the intruder arrays ``(..., M, 2)`` and ``(..., M)``; ``B + (1,)`` and
the intruder batch broadcast to the pair shape ``S`` of the result, e.g.
``(E, M)`` for ``E`` encounters, or ``(M,)`` for one ownship of shape ``(2,)``.
An ownship batch with extra leading axes (``(K, E, 2)`` for ``K`` alternative
velocities, the guidance laws' left and right tangent headings) gives
``(K, E, M)``. ``safety_radius`` is a scalar or of the ownship batch shape.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uavoid.conflict.exact import DEFAULT_RESOLUTION, MAX_CELLS, exact_conflict, exact_turning
from uavoid.conflict.turning import _arc, _turn_rate, predict_turning
from uavoid.errors import InputError
from uavoid.motion.base import MotionModel
from uavoid.registry import build, registrar

__all__ = [
    "PREDICTORS",
    "ConflictPrediction",
    "ConflictPredictor",
    "ExactPredictor",
    "PairStates",
    "PaperPredictor",
    "make_predictor",
    "predict_conflicts",
    "register_predictor",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class ConflictPrediction:
    """Expected conflicts of a batch of pairs, arrays of the pair shape ``S`` (e.g. ``(E, M)``).

    Attributes
    ----------
    time : ndarray
        Expected conflict time from now, s, >= 0; ``+inf`` where there is none
        (masked pairs; the paper's method when no search window exists).
    distance : ndarray
        Expected conflict distance, m (``+inf`` where ``time`` is).
    obstacle : ndarray, shape S + (2,)
        Static-equivalent obstacle: the intruder's predicted position at
        ``time``, m; its current position where ``time`` is ``inf``.
    conflict : ndarray of bool
        ``distance < safety_radius`` and ``time <= horizon``, and the mask.
    """

    time: FloatArray
    distance: FloatArray
    obstacle: FloatArray
    conflict: NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class PairStates:
    """Validated pair states, broadcast (read-only views) to the pair shape ``S``.

    ``own_position``, ``own_velocity``, ``intruder_position``,
    ``intruder_velocity`` have shape ``S + (2,)``; ``intruder_acceleration``
    (m/s^2, positive left), ``radius`` (m) and ``mask`` have shape ``S``.
    ``intruder_shape`` is the shape of the intruder batch (the last
    ``len(intruder_shape)`` axes of ``S``), the order of a motion model's
    intruders.
    """

    own_position: FloatArray
    own_velocity: FloatArray
    intruder_position: FloatArray
    intruder_velocity: FloatArray
    intruder_acceleration: FloatArray
    radius: FloatArray
    mask: NDArray[np.bool_]
    intruder_shape: tuple[int, ...]

    @property
    def shape(self) -> tuple[int, ...]:
        """The pair shape ``S``."""
        return tuple(self.mask.shape)


@runtime_checkable
class ConflictPredictor(Protocol):
    """A way of finding the expected conflict of each pair."""

    name: ClassVar[str]

    def predict(
        self, pairs: PairStates, *, horizon: float, motion: MotionModel | None, t0: float
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(time, distance, obstacle)`` of shapes ``S``, ``S``, ``S + (2,)``.

        Entries where ``pairs.mask`` is False may hold anything finite or inf.
        """
        ...


PREDICTORS: dict[str, type] = {}
"""Registry of conflict-predictor classes by name ("paper", "exact")."""


register_predictor = registrar(PREDICTORS, "conflict predictor")
"""Class decorator registering a conflict predictor under ``name``."""


def make_predictor(name: str, **params: Any) -> ConflictPredictor:
    """Build a registered predictor by name with its parameters.

    Raises
    ------
    InputError
        If no predictor of that name is registered.
    """
    predictor: ConflictPredictor = build(PREDICTORS, name, kind="method", field="method", **params)
    return predictor


def _arc_obstacle(pairs: PairStates, time: FloatArray) -> FloatArray:
    """The intruder's position on its constant-turn arc at ``time`` (now where inf)."""
    p, v = pairs.intruder_position, pairs.intruder_velocity
    w, _ = _turn_rate(v, pairs.intruder_acceleration)
    t = np.where(np.isfinite(time), time, 0.0)
    x, y, _, _ = _arc(p[..., 0], p[..., 1], v[..., 0], v[..., 1], w, t)
    return np.stack([x, y], axis=-1)


@register_predictor("paper")
@dataclass(frozen=True)
class PaperPredictor:
    """The paper's prediction: Eq. 17, or Eqs. 18-27 for turning intruders.

    ``motion`` is not used: the paper predicts from the sensed state.
    """

    name: ClassVar[str]

    def predict(
        self, pairs: PairStates, *, horizon: float, motion: MotionModel | None, t0: float
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """See :class:`ConflictPredictor`."""
        c = predict_turning(
            pairs.own_position,
            pairs.own_velocity,
            pairs.intruder_position,
            pairs.intruder_velocity,
            pairs.intruder_acceleration,
            pairs.radius,
            horizon=horizon,
        )
        time = np.asarray(c.time)
        return time, np.asarray(c.distance), _arc_obstacle(pairs, time)


@register_predictor("exact")
@dataclass(frozen=True)
class ExactPredictor:
    """Exact prediction (:mod:`uavoid.conflict.exact`).

    Without ``motion`` the intruders keep their sensed speed and lateral
    acceleration, and an infinite horizon searches each pair's natural span
    (:func:`uavoid.conflict.exact.natural_span`). With ``motion`` (``n`` equal
    to the number of intruders, in row-major order of the intruder batch)
    the horizon must be finite.

    Parameters
    ----------
    resolution : float
        Grid curvature tolerance as a fraction of the radius.
    max_cells : int
        Cap on grid cells per intruder.
    """

    name: ClassVar[str]
    resolution: float = DEFAULT_RESOLUTION
    max_cells: int = MAX_CELLS

    def predict(
        self, pairs: PairStates, *, horizon: float, motion: MotionModel | None, t0: float
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """See :class:`ConflictPredictor`."""
        shape = pairs.shape
        time = np.full(shape, np.inf)
        dist = np.full(shape, np.inf)
        obstacle = np.array(pairs.intruder_position)
        if motion is None:
            sel = np.nonzero(pairs.mask)
            if sel[0].size:
                r = exact_turning(
                    pairs.own_position[sel],
                    pairs.own_velocity[sel],
                    pairs.intruder_position[sel],
                    pairs.intruder_velocity[sel],
                    pairs.intruder_acceleration[sel],
                    pairs.radius[sel],
                    horizon=horizon,
                    resolution=self.resolution,
                    max_cells=self.max_cells,
                )
                time[sel] = r.t_conflict
                dist[sel] = r.d_conflict
                obstacle[sel] = _arc_obstacle(pairs, time)[sel]
            return time, dist, obstacle
        if not np.isfinite(horizon):
            raise InputError(
                "the exact method against a motion model needs a finite horizon (s)",
                field="horizon",
                value=horizon,
            )
        n_int = int(np.prod(pairs.intruder_shape))
        if motion.n != n_int:
            raise InputError(
                f"the motion model describes {motion.n} intruders, the intruder arrays "
                f"{n_int} (shape {pairs.intruder_shape})",
                field="motion",
                value=motion.n,
            )
        lead = shape[: len(shape) - len(pairs.intruder_shape)]
        for k in np.ndindex(*lead):  # alternative ownship states: one search each
            r = exact_conflict(
                pairs.own_position[k].reshape(-1, 2),
                pairs.own_velocity[k].reshape(-1, 2),
                motion,
                pairs.radius[k].reshape(-1),
                horizon=horizon,
                t0=t0,
                resolution=self.resolution,
                max_cells=self.max_cells,
            )
            t_k = r.t_conflict.reshape(pairs.intruder_shape)
            time[k] = t_k
            dist[k] = r.d_conflict.reshape(pairs.intruder_shape)
            obstacle[k] = motion.position(t0 + r.t_conflict).reshape((*pairs.intruder_shape, 2))
        return time, dist, obstacle


def _array(value: ArrayLike, field: str, *, vector: bool) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if vector and (arr.ndim == 0 or arr.shape[-1] != 2):
        raise InputError(f"expected shape (..., 2) (east, north), got {arr.shape}", field=field)
    return arr


def _check_finite(
    arr: FloatArray, field: str, mask: NDArray[np.bool_] | None, *, vector: bool
) -> FloatArray:
    """Raise on a non-finite entry of a real pair; zero those of masked-out ones."""
    ok = np.isfinite(arr)
    if ok.all():
        return arr
    bad = ~ok.all(axis=-1) if vector else ~ok
    if mask is not None:
        bad = bad & mask
    if bad.any():
        first = arr[~ok].flat[0]
        raise InputError("must be finite where mask is True", field=field, value=float(first))
    return np.where(ok, arr, 0.0)


_DEFAULTS: dict[str, ConflictPredictor] = {}


def predict_conflicts(
    own_position: ArrayLike,
    own_velocity: ArrayLike,
    intruder_position: ArrayLike,
    intruder_velocity: ArrayLike,
    intruder_acceleration: ArrayLike,
    safety_radius: ArrayLike,
    *,
    mask: ArrayLike | None = None,
    method: str | ConflictPredictor = "paper",
    horizon: float = np.inf,
    motion: MotionModel | None = None,
    t0: float = 0.0,
) -> ConflictPrediction:
    """Expected conflict time, distance and static-equivalent obstacle of every pair.

    The ownship is predicted to fly straight at ``own_velocity``.

    Parameters
    ----------
    own_position, own_velocity : array_like, shape (..., 2)
        Ownship position, m, and velocity, m/s, e.g. ``(E, 2)`` or ``(2,)``.
    intruder_position, intruder_velocity : array_like, shape (..., M, 2)
        Sensed intruder positions, m, and velocities, m/s, e.g. ``(E, M, 2)``.
    intruder_acceleration : array_like, shape (..., M)
        Sensed lateral acceleration, m/s^2, positive LEFT (0: straight).
    safety_radius : float or array_like, shape (...)
        Protected radius ``Rp``, m, >= 0: a scalar or one per ownship (``(E,)``);
        with 0 nothing is a conflict.
    mask : array_like of bool, shape (..., M), optional
        False for padding entries: no conflict, ``time = inf``. Their states
        may be anything (even NaN).
    method : {"paper", "exact"} or ConflictPredictor, optional
        How the expected conflict is found (see the module docstring).
    horizon : float, optional
        Look-ahead, s, > 0: a conflict counts only if its time is within it;
        the paper's windows and closest approaches are clipped to it and the
        exact method searches ``[0, horizon]``. ``inf`` by default (the
        paper's; the exact method then needs no ``motion``).
    motion : MotionModel, optional
        For ``method="exact"``: the intruders' true motion, ``E * M`` of them
        in row-major order, evaluated at absolute times ``t0 + tau``.
    t0 : float, optional
        Absolute time of now in ``motion``'s clock, s.

    Returns
    -------
    ConflictPrediction
        Arrays of the pair shape, e.g. ``(E, M)`` (``(M,)`` unbatched).

    Raises
    ------
    InputError
        For bad shapes, non-finite states of real pairs, a negative radius, a
        horizon <= 0, an unknown method, or a motion model of the wrong size.

    Examples
    --------
    One ownship flying east at 100 m/s; a static obstacle on its path and a
    head-on intruder 300 m to the side:

    >>> p = predict_conflicts([0.0, 0.0], [100.0, 0.0],
    ...                       [[5000.0, 0.0], [8000.0, 300.0]],
    ...                       [[0.0, 0.0], [-100.0, 0.0]], [0.0, 0.0], 500.0)
    >>> p.time.tolist(), p.distance.tolist(), p.conflict.tolist()
    ([50.0, 40.0], [0.0, 300.0], [True, True])
    >>> p.obstacle.tolist()
    [[5000.0, 0.0], [4000.0, 300.0]]
    """
    if isinstance(method, str):
        predictor = _DEFAULTS.get(method)
        if predictor is None:
            predictor = _DEFAULTS.setdefault(method, make_predictor(method))
    elif isinstance(method, ConflictPredictor):
        predictor = method
    else:
        raise InputError(
            "must be a method name or a ConflictPredictor", field="method", value=method
        )
    horizon = float(horizon)
    if not horizon > 0.0:  # also rejects NaN
        raise InputError("must be > 0 (s)", field="horizon", value=horizon)
    if not np.isfinite(t0):
        raise InputError("must be finite (s)", field="t0", value=t0)

    op = _array(own_position, "own_position", vector=True)
    ov = _array(own_velocity, "own_velocity", vector=True)
    ip = _array(intruder_position, "intruder_position", vector=True)
    iv = _array(intruder_velocity, "intruder_velocity", vector=True)
    ia = _array(intruder_acceleration, "intruder_acceleration", vector=False)
    rp = _array(safety_radius, "safety_radius", vector=False)
    if not np.all(np.isfinite(rp) & (rp >= 0.0)):
        raise InputError("must be finite and >= 0 (m)", field="safety_radius", value=safety_radius)
    own_batch = np.broadcast_shapes(op.shape[:-1], ov.shape[:-1])
    try:
        np.broadcast_shapes(rp.shape, own_batch)
    except ValueError:
        raise InputError(
            f"expected a scalar or the ownship batch shape {own_batch}, got {rp.shape}",
            field="safety_radius",
        ) from None
    m_arr = None if mask is None else np.asarray(mask, dtype=bool)
    try:
        shapes = [ip.shape[:-1], iv.shape[:-1], ia.shape]
        if m_arr is not None:
            shapes.append(m_arr.shape)
        intruder_shape = np.broadcast_shapes(*shapes)
        shape = np.broadcast_shapes((*own_batch, 1), (*np.shape(rp), 1), intruder_shape)
    except ValueError:
        raise InputError(
            "ownship and intruder shapes do not broadcast: expected (..., 2) and (..., M, 2)",
            field="intruder_position",
        ) from None
    m_b = np.ones(shape, dtype=bool) if m_arr is None else np.broadcast_to(m_arr, shape)
    # validation: every state of a real pair finite
    op = _check_finite(op, "own_position", None, vector=True)
    ov = _check_finite(ov, "own_velocity", None, vector=True)
    ip = _check_finite(ip, "intruder_position", m_arr, vector=True)
    iv = _check_finite(iv, "intruder_velocity", m_arr, vector=True)
    ia = _check_finite(ia, "intruder_acceleration", m_arr, vector=False)

    pairs = PairStates(
        own_position=np.broadcast_to(op[..., None, :], (*shape, 2)),
        own_velocity=np.broadcast_to(ov[..., None, :], (*shape, 2)),
        intruder_position=np.broadcast_to(ip, (*shape, 2)),
        intruder_velocity=np.broadcast_to(iv, (*shape, 2)),
        intruder_acceleration=np.broadcast_to(ia, shape),
        radius=np.broadcast_to(rp[..., None], shape),
        mask=m_b,
        intruder_shape=tuple(intruder_shape),
    )
    time, dist, obstacle = predictor.predict(pairs, horizon=horizon, motion=motion, t0=float(t0))
    time = np.where(m_b, time, np.inf)
    dist = np.where(m_b, dist, np.inf)
    obstacle = np.where(m_b[..., None], obstacle, pairs.intruder_position)
    conflict = m_b & (dist < pairs.radius) & (time <= horizon)
    return ConflictPrediction(time=time, distance=dist, obstacle=obstacle, conflict=conflict)
