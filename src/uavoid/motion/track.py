"""The track intruder: a recorded track of time-stamped positions, interpolated."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Self

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline, PPoly, make_smoothing_spline
from scipy.optimize import brentq

from uavoid.errors import InputError
from uavoid.motion.base import register_motion, strictly_increasing_times
from uavoid.motion.config import config_errors, read_config, read_csv_columns
from uavoid.motion.integrated import FloatArray, checked_time

__all__ = ["Track"]


def _checked_records(
    times: ArrayLike, positions: ArrayLike, *, minimum: int
) -> tuple[FloatArray, FloatArray]:
    """Sample times (strictly increasing, at least ``minimum``) and positions ``(m, n, 2)``."""
    tk = strictly_increasing_times(times, "times", minimum=minimum)
    pos = np.asarray(positions, dtype=float)
    if pos.ndim == 2:
        pos = pos[:, None, :]
    if pos.ndim != 3 or pos.shape[0] != tk.size or pos.shape[2] != 2:
        raise InputError(
            f"expected shape ({tk.size}, 2) or ({tk.size}, n, 2), got {np.shape(positions)}",
            field="positions",
        )
    bad = ~np.isfinite(pos)
    if bad.any():
        raise InputError("must be finite", field="positions", value=float(pos[bad][0]))
    return tk, pos


def _discrepancy_spline(t: FloatArray, y: FloatArray, sigma: FloatArray) -> Any:
    """The smoothing spline whose weighted residuals ``sum ((y - f) / sigma)^2`` are ``len(y)``.

    The residual grows with ``lam``, from 0 (interpolation) to that of the
    least-squares line; where even the line leaves less than the noise, the
    line (the largest ``lam`` searched) is taken.
    """
    w = 1.0 / (sigma * sigma)
    n = float(t.size)

    def excess(log_lam: float) -> float:
        f = make_smoothing_spline(t, y, w=w, lam=10.0**log_lam)
        return float(np.sum(w * (f(t) - y) ** 2) - n)

    lo, hi = -8.0, 16.0  # (log10 s^3: interpolation, and a line over any flight)
    if excess(hi) <= 0.0:
        return make_smoothing_spline(t, y, w=w, lam=10.0**hi)
    if excess(lo) >= 0.0:
        return make_smoothing_spline(t, y, w=w, lam=10.0**lo)
    log_lam = brentq(excess, lo, hi, xtol=1e-3)
    return make_smoothing_spline(t, y, w=w, lam=10.0**log_lam)


@register_motion("track")
@dataclass(frozen=True, eq=False)
class Track:
    """Intruders replaying recorded tracks on a common time base.

    Positions are interpolated per coordinate by a cubic spline with
    not-a-knot ends (a straight line for 2 samples, a parabola for 3). The
    spline was chosen because it is twice continuously differentiable, so the
    velocity and the lateral acceleration a conflict predictor reads from it
    are continuous; it is fourth-order accurate on smooth flight and exact for
    straight flight at constant speed. PCHIP was rejected because it forces
    each coordinate flat at sampled extrema, which a turning aircraft passes
    every half turn, and its second derivative jumps at every sample; linear
    interpolation because its velocity jumps and it has no turn at all. The
    price is some overshoot next to abrupt manoeuvres in noisy data: smooth
    such tracks first.

    Velocity and lateral acceleration are the derivatives of that spline,
    ``heading = atan2(vy, vx)`` (wrapped to (-pi, pi], 0 when the velocity is
    0) and ``a = (vx ay - vy ax) / |v|`` (positive left). Before the first and
    after the last sample the intruder flies straight on at the end velocity
    (lateral acceleration 0).

    Parameters
    ----------
    times : array_like, shape (m,)
        Sample times, s, on the model's time axis (0 = set-up), finite and
        strictly increasing, m >= 2.
    positions : array_like, shape (m, 2) or (m, n, 2)
        Positions (east, north), m, of one intruder or of ``n``.

    Raises
    ------
    InputError
        Naming ``times`` or ``positions``.

    Examples
    --------
    >>> m = Track([0.0, 10.0, 20.0], [[0.0, 0.0], [100.0, 0.0], [200.0, 0.0]])
    >>> m.position(25.0).round(9) + 0.0, m.velocity(5.0).round(9) + 0.0
    (array([[250.,   0.]]), array([[10.,  0.]]))
    """

    name: ClassVar[str]
    times: FloatArray
    positions: FloatArray
    _coef: FloatArray = dataclasses.field(repr=False)  # (4, m-1, n, 2) cubic in t - t_j

    def __init__(self, times: ArrayLike, positions: ArrayLike) -> None:
        tk, pos = _checked_records(times, positions, minimum=2)
        spline = CubicSpline(tk, pos, axis=0, bc_type="not-a-knot")
        self._assign(tk, pos, spline.c)

    def _assign(self, times: FloatArray, positions: FloatArray, coef: FloatArray) -> None:
        """Set the fields (the class is frozen): every constructor ends here."""
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "_coef", np.ascontiguousarray(coef))

    @property
    def n(self) -> int:
        """Number of intruders."""
        return int(self.positions.shape[1])

    def _evaluate(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position, velocity and acceleration (shape ``broadcast(t, (n,)) + (2,)``)."""
        tt = checked_time(t, self.n)
        inside = np.clip(tt, self.times[0], self.times[-1])
        j = np.clip(np.searchsorted(self.times, inside, side="right") - 1, 0, self.times.size - 2)
        rows = np.arange(self.n)
        dt = (inside - self.times[j])[..., None]
        c3, c2, c1, c0 = (self._coef[i, j, rows] for i in range(4))
        p = ((c3 * dt + c2) * dt + c1) * dt + c0
        v = (3.0 * c3 * dt + 2.0 * c2) * dt + c1
        a = 6.0 * c3 * dt + 2.0 * c2
        out = (tt != inside)[..., None]
        p = p + v * (tt - inside)[..., None]
        return p, v, np.where(out, 0.0, a)

    def position(self, t: ArrayLike) -> FloatArray:
        """Positions in m, shape ``broadcast(t, (n,)) + (2,)``."""
        return self._evaluate(t)[0]

    def velocity(self, t: ArrayLike) -> FloatArray:
        """Velocities in m/s (the spline's derivative), same shape as :meth:`position`."""
        return self._evaluate(t)[1]

    def heading(self, t: ArrayLike) -> FloatArray:
        """Heading ``atan2(vy, vx)`` in rad, wrapped to (-pi, pi], shape ``broadcast(t, (n,))``."""
        v = self._evaluate(t)[1]
        return np.arctan2(v[..., 1], v[..., 0])

    def lateral_acceleration(self, t: ArrayLike) -> FloatArray:
        """``(v x a) / |v|`` in m/s^2, positive left (0 where the velocity is 0)."""
        _, v, a = self._evaluate(t)
        speed = np.hypot(v[..., 0], v[..., 1])
        cross = v[..., 0] * a[..., 1] - v[..., 1] * a[..., 0]
        return np.where(speed > 0.0, cross / np.where(speed > 0.0, speed, 1.0), 0.0)

    @classmethod
    def smoothed(
        cls,
        times: ArrayLike,
        positions: ArrayLike,
        lam: float | None = None,
        *,
        noise: ArrayLike | None = None,
    ) -> Track:
        """A track through noisy records: a smoothing cubic spline instead of the interpolating one.

        Each coordinate of each intruder is fitted by
        :func:`scipy.interpolate.make_smoothing_spline` (natural ends), which
        minimises ``sum w_i (p_i - f(t_i))^2 + lam * integral f''(t)^2 dt``. With
        ``lam`` None each coordinate's ``lam`` is chosen by generalised
        cross-validation (``w_i = 1``), or, where the records' ``noise`` is known,
        so that the residuals are that noise: ``w_i = 1 / sigma_i^2`` and ``sum w_i
        r_i^2`` equal to the number of records (the discrepancy principle of
        Reinsch, 1967; found by Brent's method on ``log10 lam``). Cross-validation
        keeps more of noisy records' noise: on records of a turn at 0.5 deg/s with
        20 m of noise, stated as 25 m, it left lateral accelerations up to 1.0 to
        2.7 m/s^2 where the turn's is 0.52, and the stated noise 0.56 to 0.58 (four
        seeds). The price of the stronger smoothing is at the ends: the spline's
        natural ends straighten the last and first 15 s or so of such records (a 0.5
        m/s^2 turn reads 0.03 m/s^2 5 s from the end, about 0.23 at 15 s). Recorded
        positions are rounded or noisy (a DAIDALUS ``.daa`` file prints latitude to
        1e-6 deg, 0.1 m; a sensor-uncertainty file adds metres of noise), and the
        interpolating spline turns that into lateral accelerations of tenths of
        m/s^2 and more, which a guidance law takes for manoeuvres. The smoother is
        not causal: the state at ``t`` depends on records after ``t``, as a replay's
        smoother, not a real-time tracker, would give it. :attr:`positions` holds
        the fitted positions.

        Parameters
        ----------
        times : array_like, shape (m,)
            Sample times, s, strictly increasing, m >= 5.
        positions : array_like, shape (m, 2) or (m, n, 2)
            Recorded positions (east, north), m.
        lam : float, optional
            Smoothing parameter, s^3 (>= 0; 0 interpolates with natural ends).
        noise : array_like, optional
            Standard deviation of each recorded coordinate, m (positive, finite),
            broadcast to ``positions``; not with ``lam``.

        Raises
        ------
        InputError
            Naming ``times``, ``positions`` or ``lam``.

        Examples
        --------
        Straight flight at 10 m/s east and 0.4 m/s north, its records rounded to the
        metre:

        >>> t = np.arange(0.0, 30.0)
        >>> p = np.stack([10.0 * t, np.round(0.4 * t + 0.2)], axis=-1)
        >>> ts = np.arange(5.0, 25.0, 0.1)
        >>> round(float(np.abs(Track(t, p).lateral_acceleration(ts)).max()), 2)
        2.73
        >>> round(float(np.abs(Track.smoothed(t, p).lateral_acceleration(ts)).max()), 2)
        0.01
        """
        tk, pos = _checked_records(times, positions, minimum=5)
        if lam is not None:
            lam = float(lam)
            if not (np.isfinite(lam) and lam >= 0.0):
                raise InputError("must be finite and >= 0", field="lam", value=lam)
        sigma = None
        if noise is not None:
            if lam is not None:
                raise InputError("give lam or noise, not both", field="noise")
            given = np.asarray(noise, dtype=float)
            if given.ndim == 2 and given.shape[0] == tk.size:  # ((m, 2), as the positions may be)
                given = given[:, None, :]
            try:
                sigma = np.broadcast_to(given, pos.shape)
            except ValueError:
                raise InputError(
                    f"cannot be broadcast to the positions' shape {pos.shape}", field="noise"
                ) from None
            if not (np.all(np.isfinite(sigma)) and np.all(sigma > 0.0)):
                raise InputError("must be finite and positive", field="noise")
        coef = np.empty((4, tk.size - 1, *pos.shape[1:]))
        fitted = np.empty_like(pos)
        for i in range(pos.shape[1]):
            for k in range(2):
                if sigma is None:
                    spline = make_smoothing_spline(tk, pos[:, i, k], lam=lam)
                else:
                    spline = _discrepancy_spline(tk, pos[:, i, k], sigma[:, i, k])
                pieces = PPoly.from_spline(spline)
                coef[:, :, i, k] = pieces.c[:, np.diff(pieces.x) > 0.0]
                fitted[:, i, k] = spline(tk)
        out = object.__new__(cls)
        out._assign(tk, fitted, coef)
        return out

    @classmethod
    def sampled(cls, model: Any, times: ArrayLike) -> Track:
        """The track a record of ``model`` at ``times`` gives: its positions, interpolated.

        For replaying modelled intruders the way recorded ones are flown (as a
        surveillance track of them would be), and for measuring what the
        interpolation costs a guidance law.

        Parameters
        ----------
        model : motion model
            Anything with ``position(t)`` and ``n`` (:mod:`uavoid.motion`).
        times : array_like, shape (m,)
            Sample times, s, finite and strictly increasing, m >= 2.

        Raises
        ------
        InputError
            Naming ``times``, or ``positions`` where the model gives non-finite ones.

        Examples
        --------
        >>> from uavoid.motion import Straight
        >>> m = Track.sampled(Straight([0.0, 0.0], 0.0, 10.0), [0.0, 2.0, 4.0])
        >>> m.position(3.0).round(9) + 0.0, m.lateral_acceleration(3.0).round(9) + 0.0
        (array([[30.,  0.]]), array([0.]))
        """
        tk = strictly_increasing_times(times, "times", minimum=2)
        return cls(tk, np.asarray(model.position(tk[:, None]), dtype=float))

    @property
    def merge_key(self) -> bytes:
        """Tracks with equal keys merge (``concatenate``) without changing a value.

        They are on the same sample times, so no cubic is re-expanded.
        """
        return self.times.tobytes()

    @classmethod
    def concatenate(cls, models: Sequence[Track]) -> Track:
        """One model of all the intruders of ``models``, in order (the simulator batches with it).

        Tracks on different times are merged on the union of their sample
        times. Each intruder's piecewise cubic is the same polynomial on the
        finer intervals (re-expanded about their starts), and a straight line
        (its end velocity, no acceleration) on the intervals outside its own
        track, so the merged model gives the same positions, velocities,
        headings and lateral accelerations everywhere (to rounding), but for
        one instant: at the last sample of a track that ends before the
        others, where its lateral acceleration jumps to 0, the merged model
        gives the value after the jump (the track alone the one before).
        :attr:`positions` then holds every intruder at every time of the union.

        Raises
        ------
        InputError
            Naming ``models`` if there is none.

        Examples
        --------
        >>> a = Track([0.0, 10.0, 20.0], [[0.0, 0.0], [100.0, 10.0], [200.0, 40.0]])
        >>> b = Track([5.0, 25.0], [[0.0, 0.0], [0.0, 200.0]])
        >>> both = Track.concatenate([a, b])
        >>> both.n, both.times.tolist()
        (2, [0.0, 5.0, 10.0, 20.0, 25.0])
        >>> bool(np.allclose(both.position([3.0, 3.0]), [a.position(3.0)[0], b.position(3.0)[0]]))
        True
        """
        if not models:
            raise InputError("needs at least one model", field="models")
        times = models[0].times
        if all(np.array_equal(m.times, times) for m in models):
            positions = np.concatenate([m.positions for m in models], axis=1)
            coef = np.concatenate([m._coef for m in models], axis=2)
        else:
            times = np.unique(np.concatenate([m.times for m in models]))
            positions = np.concatenate([m.position(times[:, None]) for m in models], axis=1)
            coef = np.concatenate([m._cubics_on(times) for m in models], axis=2)
        out = object.__new__(cls)
        out._assign(times, positions, coef)
        return out

    def _cubics_on(self, times: FloatArray) -> FloatArray:
        """Coefficients ``(4, k - 1, n, 2)`` of this model on the finer sorted ``times`` (k)."""
        left = times[:-1, None]
        p, v, a = self._evaluate(left)  # a is the spline's; 0 before the track
        j = np.searchsorted(self.times, times[:-1], side="right") - 1
        own = ((j >= 0) & (times[:-1] < self.times[-1]))[:, None, None]
        c3 = self._coef[0, np.clip(j, 0, self.times.size - 2)]
        return np.stack([np.where(own, c3, 0.0), np.where(own, 0.5 * a, 0.0), v, p])

    config_keys: ClassVar[dict[str, str]] = {"file": "path"}
    required_keys: ClassVar[frozenset[str]] = frozenset({"file"})

    @classmethod
    def from_config(cls, cfg: Mapping[str, Any], *, field: str, base_dir: Path | None) -> Self:
        """One recorded intruder from a scenario table: key ``file``.

        ``file`` is a CSV file (relative to ``base_dir``) with the columns
        ``time``, ``east`` and ``north`` and a units row, for example::

            time,east,north
            [s],[ft],[ft]
            0,500,30380
            10,2590,33030
        """
        v = read_config(cfg, cls.config_keys, cls.required_keys, field=field, base_dir=base_dir)
        table = read_csv_columns(
            v["file"], {"time": "time", "east": "length", "north": "length"}, field=f"{field}.file"
        )
        with config_errors(cfg, field=field, rename={"times": "file", "positions": "file"}):
            return cls(table["time"], np.stack([table["east"], table["north"]], axis=-1))
