"""A DAIDALUS encounter file flown as a scenario (``uavoid run FILE.daa``).

:func:`daa_scenario` turns a recorded encounter (:func:`uavoid.io.daa.read_daa`)
into a :class:`~uavoid.scenario.Scenario` that a guidance law can fly. What a
file does not say is chosen as a detect-and-avoid engineer would, and each
choice is a parameter:

- **Frame.** One fixed plane for the whole encounter, with the ownship's first
  position at the origin: for a ``.daa`` file every latitude and longitude is
  projected orthographically onto the plane tangent to DAIDALUS's sphere at
  the ownship's first position (:func:`~uavoid.io.daa.project_orthographic`;
  the reader's own projection moves with the ownship, which a flight cannot
  use); a ``.xyz`` file's sx, sy are shifted by the ownship's first position.
  Model time 0 is the file's first time.
- **Horizontal laws, vertical filter.** The guidance laws are horizontal: the
  ownship steers in the plane and is taken to keep its recorded altitude
  profile (after its last record, its last vertical speed). A traffic
  aircraft whose altitude stays more than ``vertical_threshold`` from the
  ownship's over the whole flight (450 ft, DO-365's well-clear ZTHR; from the
  first record to the goal's time, the ownship's last record plus
  ``goal_after``, each aircraft between its records linearly and beyond them
  at its nearest record's vertical speed) never loses well clear whatever the
  horizontal path, as DAIDALUS judges it, and is left out, named in the
  scenario's description. Any other is an intruder for the whole flight,
  even while it is vertically clear (a horizontal law cannot use a vertical
  window). ``vertical_threshold=None`` keeps every aircraft.
- **The ownship** starts on its first recorded state: position, course and
  ground speed, flown at that constant speed (what the law assumes). Its later
  recorded states are its unmitigated flight, which the law replaces.
- **The goal** is where that unmitigated flight leads: the ownship's last
  recorded position, moved ``goal_after`` (180 s, the look-ahead of DAIDALUS's
  DO-365 configurations) further along its last course at its last ground
  speed (on the great circle, for a ``.daa`` file). It arrives within
  ``goal_tolerance`` (100 ft, as the random suite).
- **Intruders.** An aircraft whose records (three or more) a straight line at
  constant speed fits to within 1 m root-mean-square (``straight_tol``; the
  rounding of a ``.daa`` file is 0.1 m) flies that line, a
  :class:`~uavoid.motion.Straight` intruder, as DAIDALUS projects its traffic.
  So does one whose records the file states to be noisy (DAIDALUS's
  sensor-uncertainty columns ``s_EW_std``, ``s_NS_std``, ``s_EN_std``) where
  the line's residuals are that noise: their whitened sum of squares within the
  chi-square quantile of 2n - 4 degrees of freedom at ``noise_significance``
  (1e-3).
  Any other aircraft recorded at two or more times replays its
  positions as a :class:`~uavoid.motion.Track` (before its first and after its
  last record it flies straight on): with five records or more, by default
  (``smoothing``), a smoothing spline whose smoothness generalised
  cross-validation chooses (:meth:`~uavoid.motion.Track.smoothed`; or, where
  the file states the records' noise, whose residuals are that noise), because
  recorded positions are rounded (a ``.daa`` file's 1e-6 deg is 0.1 m) or noisy
  and the interpolating spline through them has lateral accelerations a law
  takes for manoeuvres; otherwise the cubic spline through them. One
  recorded once flies straight from that state (its velocity as written,
  projected by DAIDALUS's 10 s great-circle difference for a ``.daa`` file). A
  guidance law reads an intruder's state at the current time only, but the
  fits use every record, later ones too: a replay's smoother, not a real-time
  tracker.
- **Limits.** The protected radius is DAIDALUS's DO-365 well-clear distance
  threshold, DTHR = 0.66 nmi (``safety_radius``), the turn-rate limit its
  3 deg/s (``max_turn_rate``), the step 0.1 s and the time limit three times
  the straight flight to the goal.
"""

from __future__ import annotations

import hashlib
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import stats

from uavoid.errors import DaaFormatError, ScenarioError
from uavoid.io.daa import (
    UNCERTAINTY_COLUMNS,
    VELOCITY_STEP,
    DaaEncounter,
    advance_projected,
    project_orthographic,
    read_daa,
    uncertainty,
)
from uavoid.motion import Straight, Track
from uavoid.scenario import Intruder, Scenario
from uavoid.sim.result import SimulationResult
from uavoid.units import DEG, FT, NMI

__all__ = [
    "DAA_GOAL_AFTER",
    "DAA_NOISE_SIGNIFICANCE",
    "DAA_SAFETY_RADIUS",
    "DAA_TURN_RATE",
    "DAA_VERTICAL_THRESHOLD",
    "daa_scenario",
    "flown_states",
    "load_daa",
]

DAA_SAFETY_RADIUS = 0.66 * NMI
"""m: DO-365's horizontal well-clear threshold DTHR (DAIDALUS's DO_365A/B configurations)."""
DAA_TURN_RATE = 3.0 * DEG
"""rad/s: the turn rate of DAIDALUS's DO-365 configurations (a standard-rate turn)."""
DAA_GOAL_AFTER = 180.0
"""s: the goal's flight time past the ownship's last record (DAIDALUS's look-ahead)."""
DAA_VERTICAL_THRESHOLD = 450.0 * FT
"""m: DO-365's vertical well-clear threshold ZTHR (the warning alerts of DO_365A/B)."""
DAA_NOISE_SIGNIFICANCE = 1e-3
"""The chi-square test's significance: a line is refused for an aircraft flying it
once in a thousand files (see ``noise_significance`` of :func:`daa_scenario`)."""


def _fixed_frame(enc: DaaEncounter, own0: int) -> tuple[NDArray, NDArray]:
    """Every row's position and velocity (east, north) in the encounter's fixed plane."""
    if enc.geodetic:
        assert enc.latitude is not None and enc.longitude is not None
        lat, lon = enc.latitude, enc.longitude
        lat0, lon0 = lat[own0], lon[own0]
        east, north = project_orthographic(lat, lon, lat0, lon0)
        ve, vn = enc.local_velocity[:, 0], enc.local_velocity[:, 1]
        course, step = np.arctan2(ve, vn), np.hypot(ve, vn) * VELOCITY_STEP
        east2, north2 = advance_projected(lat, lon, course, step, lat0, lon0)
        pos = np.stack([east, north], axis=-1)
        vel = np.stack([east2 - east, north2 - north], axis=-1) / VELOCITY_STEP
        return pos, vel
    return enc.position[:, :2] - enc.position[own0, :2], enc.velocity[:, :2].copy()


def _altitude(t_rec: NDArray, z_rec: NDArray, vz_rec: NDArray, t: NDArray) -> NDArray:
    """Altitude at the times ``t``: linear between records, beyond them at the end's rate."""
    z = np.interp(t, t_rec, z_rec)
    z = np.where(t < t_rec[0], z_rec[0] + vz_rec[0] * (t - t_rec[0]), z)
    return np.where(t > t_rec[-1], z_rec[-1] + vz_rec[-1] * (t - t_rec[-1]), z)


def _stated_noise(enc: DaaEncounter) -> NDArray | None:
    """Every row's east-north position covariance (n, 2, 2), m^2, from the SUM columns.

    DAIDALUS's sensor-uncertainty columns ``s_EW_std``, ``s_NS_std`` (standard
    deviations) and ``s_EN_std`` (the signed square root of the covariance, 0 if
    absent), as DAIDALUS's ``SUMData`` reads them. None where the file has
    neither of the first two.
    """
    std = uncertainty(enc)  # (checked: a bad value is an error of its column and line)
    if std is None or not {"s_ew_std", "s_ns_std"} <= {key.lower() for key in enc.extras}:
        return None
    ew, ns, en = std[:, 0], std[:, 1], std[:, 2]
    c = np.sign(en) * en * en
    return np.stack([np.stack([ew * ew, c], -1), np.stack([c, ns * ns], -1)], -2)


def _straight_fit(
    t: NDArray, p: NDArray, tol: float | None, cov: NDArray | None, alpha: float | None
) -> tuple[NDArray, NDArray, dict[str, Any]] | None:
    """The least-squares line ``p0 + v t`` through >= 3 records, if it fits.

    It fits within ``tol`` (RMS, m), or, with the records' stated covariance
    ``cov`` (n, 2, 2; every one positive definite) and a significance ``alpha``,
    its residuals are that noise by a chi-square test (2n - 4 degrees of
    freedom). Returns the start, the velocity and what the spec records.
    """
    if t.size < 3 or (tol is None and (cov is None or alpha is None)):
        return None
    design = np.stack([np.ones_like(t), t], axis=-1)
    coef, *_ = np.linalg.lstsq(design, p, rcond=None)
    res = design @ coef - p
    rms = float(np.sqrt(np.mean(np.sum(res * res, axis=-1))))
    fit: dict[str, Any] = {"fit_rms_m": rms}
    if tol is not None and rms <= tol:
        return coef[0], coef[1], fit
    if cov is None or alpha is None:
        return None
    det = cov[:, 0, 0] * cov[:, 1, 1] - cov[:, 0, 1] * cov[:, 1, 0]
    if not ((cov[:, 0, 0] > 0.0) & (det > 0.0)).all():  # (no noise stated for some record)
        return None
    chi2 = float(np.einsum("ni,nij,nj->", res, np.linalg.inv(cov), res))
    dof = 2 * t.size - 4
    fit |= {"fit_chi2": chi2, "fit_dof": dof}
    if chi2 > float(stats.chi2.isf(alpha, dof)):
        return None
    fit["straight_by"] = "stated noise"
    return coef[0], coef[1], fit


def daa_scenario(
    enc: DaaEncounter,
    *,
    safety_radius: float = DAA_SAFETY_RADIUS,
    max_turn_rate: float = DAA_TURN_RATE,
    goal_after: float = DAA_GOAL_AFTER,
    dt: float = 0.1,
    goal_tolerance: float = 100 * FT,
    smoothing: bool = True,
    straight_tol: float | None = 1.0,
    vertical_threshold: float | None = DAA_VERTICAL_THRESHOLD,
    noise_significance: float | None = DAA_NOISE_SIGNIFICANCE,
    stated_noise: bool = True,
    name: str | None = None,
) -> Scenario:
    """The scenario of a recorded DAIDALUS encounter (see the module docstring).

    Parameters
    ----------
    enc : DaaEncounter
        The encounter, as :func:`uavoid.io.daa.read_daa` reads it.
    safety_radius : float
        Protected radius Rp, m (default DTHR, 0.66 nmi).
    max_turn_rate : float
        Turn-rate limit C, rad/s (default 3 deg/s).
    goal_after : float
        Flight time, s, from the ownship's last record to the goal (>= 0).
    dt : float
        Step, s.
    goal_tolerance : float
        Radius around the goal that counts as arrived, m.
    smoothing : bool
        Fit a track of five records or more by a smoothing spline (True) or
        interpolate it (False).
    straight_tol : float or None
        An aircraft recorded at three times or more whose records a straight
        line at constant speed fits to within this root-mean-square distance, m
        (1 m), flies that line (None: never by this test; see ``noise_significance``).
    vertical_threshold : float or None
        Traffic whose altitude stays more than this from the ownship's over the
        whole flight is left out, m (450 ft, ZTHR; None: keep every aircraft).
    noise_significance : float or None
        Where the file states each record's position uncertainty (DAIDALUS's
        sensor-uncertainty columns ``s_EW_std``, ``s_NS_std``, ``s_EN_std``), an
        aircraft that the straight line does not fit to ``straight_tol`` still
        flies it when its residuals are that noise: a chi-square test at this
        significance, in (0, 1) (1e-3; None: no line by the stated noise).
    stated_noise : bool
        Use the position uncertainty the file states (True): for the test above,
        and, for a smoothed track, to set its smoothness so that its residuals
        are that noise (:meth:`~uavoid.motion.Track.smoothed` with ``noise``)
        instead of by cross-validation. False ignores it.
    name : str, optional
        The scenario's name (default: the file's stem, or ``"daa"``).

    Returns
    -------
    Scenario
        ``display_units`` nmi; ``content`` holds a SHA-256 of the records (in the
        scenario's plane) and these parameters.

    Raises
    ------
    DaaFormatError
        Naming the file, line and column, when the ownship does not move at its
        first record or the file has no traffic.
    ScenarioError
        Naming the parameter, when a parameter is not valid.

    Examples
    --------
    >>> from uavoid.io.daa import parse_daa
    >>> enc = parse_daa('''NAME sx sy sz trk gs vs time
    ... [none] [nmi] [nmi] [ft] [deg] [knot] [fpm] [s]
    ... Ownship 0.0 0.0 5000 90 120 0 0
    ... Intruder 4.0 0.0 5000 270 120 0 0''')
    >>> s = daa_scenario(enc)
    >>> s.goal.round(3).tolist(), s.intruders[0].motion.name
    ([11112.0, 0.0], 'straight')
    """
    try:
        goal_after = float(goal_after)
    except (TypeError, ValueError):
        raise ScenarioError("must be a number of seconds", field="goal_after",
                            value=goal_after) from None  # fmt: skip
    if not math.isfinite(goal_after):
        raise ScenarioError("must be finite", field="goal_after", value=goal_after)
    if goal_after < 0.0:
        raise ScenarioError("must be >= 0", field="goal_after", value=goal_after)
    for key, tol in (("straight_tol", straight_tol), ("vertical_threshold", vertical_threshold)):
        if tol is not None and not (math.isfinite(tol) and tol >= 0.0):
            raise ScenarioError("must be finite and >= 0", field=key, value=tol)
    if noise_significance is not None and not 0.0 < noise_significance < 1.0:
        raise ScenarioError(
            "must be between 0 and 1, exclusive", field="noise_significance",
            value=noise_significance,
        )  # fmt: skip
    source = enc.source

    def error(message: str, row: int, column: str | None) -> DaaFormatError:
        return DaaFormatError(message, field=column, source=source, line=int(enc.line[row]))

    own0 = int(enc.ownship[0])
    own_id = int(enc.aircraft[own0])
    pos, vel = _fixed_frame(enc, own0)
    speed = float(np.hypot(*enc.local_velocity[own0, :2]))
    if not speed > 0.0:
        raise error("the ownship must move at its first record to be flown", own0, "gs")
    heading = math.atan2(float(vel[own0, 1]), float(vel[own0, 0]))

    # the goal: the last record, flown on for goal_after along the last course
    own_rows = np.flatnonzero(enc.aircraft == own_id)
    last = int(own_rows[-1])
    if enc.geodetic:
        assert enc.latitude is not None and enc.longitude is not None
        ve, vn = enc.local_velocity[last, 0], enc.local_velocity[last, 1]
        goal = np.array(
            advance_projected(
                enc.latitude[last], enc.longitude[last], np.arctan2(ve, vn),
                np.hypot(ve, vn) * goal_after, enc.latitude[own0], enc.longitude[own0],
            ),
            dtype=float,
        )  # fmt: skip
    else:
        goal = pos[last] + vel[last] * goal_after

    t0 = float(enc.time[0])
    row_time = enc.time[enc.step]
    # the vertical filter, from the first record to the goal's time: every altitude is
    # linear between its aircraft's records and beyond them, so the difference of two is
    # linear between the records of either and its least magnitude is at one of them or
    # 0 where it changes sign (exact; a dense grid would grow with the file's time span)
    t_goal = float(row_time[last]) + goal_after
    z, vz = enc.position[:, 2], enc.local_velocity[:, 2]
    stated = _stated_noise(enc)  # (checked even where not used)
    noise = stated if stated_noise else None
    intruders, separated = [], []
    for k, aircraft_name in enumerate(enc.names):
        if k == own_id:
            continue
        rows = np.flatnonzero(enc.aircraft == k)
        knots = np.union1d(row_time[np.concatenate([own_rows, rows])], [t0, t_goal])
        knots = knots[(knots >= t0) & (knots <= t_goal)]
        gap = _altitude(row_time[rows], z[rows], vz[rows], knots) - _altitude(
            row_time[own_rows], z[own_rows], vz[own_rows], knots
        )
        crosses = bool(np.any(np.sign(gap[1:]) * np.sign(gap[:-1]) < 0.0))
        dz = 0.0 if crosses else float(np.abs(gap).min())
        if vertical_threshold is not None and dz > vertical_threshold:
            separated.append(aircraft_name)
            continue
        cov = None if noise is None else noise[rows]
        line = _straight_fit(row_time[rows] - t0, pos[rows], straight_tol, cov, noise_significance)
        spec: dict[str, Any] = {"model": "straight", "records": int(rows.size)}
        if line is None and rows.size == 1:  # its state as written
            r = int(rows[0])
            line = (pos[r] - vel[r] * (row_time[r] - t0), vel[r], {})
        motion: Track | Straight
        if line is not None:
            start, velocity, fit = line
            heading_k = math.atan2(float(velocity[1]), float(velocity[0]))
            motion = Straight(start, heading_k, float(np.hypot(*velocity)))
            spec |= fit
        else:
            smooth = smoothing and rows.size >= 5
            spec = {"model": "track", "records": int(rows.size), "smoothed": smooth}
            sigma = None if cov is None else np.sqrt(np.stack([cov[:, 0, 0], cov[:, 1, 1]], -1))
            if smooth and sigma is not None and bool(np.all(sigma > 0.0)):
                motion = Track.smoothed(row_time[rows] - t0, pos[rows], noise=sigma)
                spec["smoothed_by"] = "stated noise"
            elif smooth:
                motion = Track.smoothed(row_time[rows] - t0, pos[rows])
                spec["smoothed_by"] = "cross-validation"
            else:
                motion = Track(row_time[rows] - t0, pos[rows])
        spec["line"] = int(enc.line[rows[0]])
        spec["least_vertical_separation_m"] = float(dz)
        intruders.append(Intruder(aircraft_name, motion, spec))
    if not intruders and not separated:
        raise error("no traffic: the file lists only the ownship", own0, None)
    left_out = ""
    if separated:
        assert vertical_threshold is not None
        left_out = (
            f"; left out, more than {vertical_threshold / FT:g} ft above or below all flight "
            f"long: {', '.join(repr(n) for n in separated)}"
        )

    distance = float(np.hypot(*goal))
    # what the scenario is made of, for content_hash (a file's text or none)
    digest = hashlib.sha256()
    told = () if stated is None else (stated,)  # (a file's stated noise, where it has one)
    for part in (pos, vel, z, vz, row_time, enc.aircraft.astype(np.int64), *told):
        digest.update(np.ascontiguousarray(part).tobytes())
    digest.update("\n".join(enc.names).encode())
    stem = Path(source).stem if source else "daa"
    return Scenario(
        name=name or stem,
        description=(
            f"DAIDALUS encounter {source or '<text>'}: ownship {enc.names[own_id]!r} and "
            f"{len(intruders)} traffic aircraft, flown horizontally{left_out}"
        ),
        display_units="nmi",
        dt=dt,
        max_time=max(3.0 * distance / speed, 10.0 * dt, 60.0),
        position=np.zeros(2),
        heading=heading,
        speed=speed,
        max_turn_rate=max_turn_rate,
        goal=goal,
        goal_tolerance=goal_tolerance,
        safety_radius=safety_radius,
        intruders=tuple(intruders),
        source=source,
        content={
            "daa": {"records": digest.hexdigest(), "ownship": enc.names[own_id]},
            "safety_radius": safety_radius,
            "max_turn_rate": max_turn_rate,
            "goal_after": goal_after,
            "dt": dt,
            "goal_tolerance": goal_tolerance,
            "smoothing": smoothing,
            "straight_tol": straight_tol,
            "vertical_threshold": vertical_threshold,
            # (only where the file states its noise: elsewhere they change nothing)
            **(
                {}
                if stated is None
                else {"noise_significance": noise_significance, "stated_noise": stated_noise}
            ),
        },
    )


def load_daa(path: str | Path, **parameters: Any) -> Scenario:
    """:func:`daa_scenario` of the file ``path`` (:func:`~uavoid.io.daa.read_daa`).

    Raises
    ------
    DaaFormatError, ScenarioError
        As :func:`~uavoid.io.daa.read_daa` and :func:`daa_scenario`.
    """
    return daa_scenario(read_daa(path), **parameters)


def flown_states(
    result: SimulationResult,
    scenario: Scenario,
    enc: DaaEncounter | None = None,
    *,
    period: float = 1.0,
) -> tuple[list[str], NDArray, NDArray, NDArray, dict[str, tuple[NDArray, str]]]:
    """A flight and its traffic as DAIDALUS records: for :func:`uavoid.io.daa.format_xyz`.

    At the recorded steps of DAIDALUS's updates, every ``period`` seconds
    (:func:`uavoid.sim.well_clear.update_steps`), the ownship's flown position
    and velocity (its speed along its heading), then each intruder's (its
    motion's), in the scenario's plane. Vertically: for a scenario made of a
    DAIDALUS file (``enc``, the encounter it was made of), each aircraft's
    recorded altitude profile (linear between its records, at its end records'
    vertical speeds beyond them; the vertical speed its records', held), which
    the horizontal flight keeps, the file's clock, and the file's ``alerter``
    and sensor-uncertainty columns (:data:`uavoid.io.daa.UNCERTAINTY_COLUMNS`,
    SI), each aircraft's at its record nearest in time; otherwise every
    altitude 0, the co-altitude flight uavoid judges, and no more columns.

    So DAIDALUS's own alerting (``DaidalusAlerting``) or ``uavoid conflicts`` can
    judge a mitigated flight: written by ``uavoid run FILE --xyz OUT``.

    Parameters
    ----------
    result : SimulationResult
        One recorded flight of ``scenario``.
    scenario : Scenario
    enc : DaaEncounter, optional
        The DAIDALUS encounter ``scenario`` was made of (:func:`daa_scenario`).
    period : float
        s between updates, > 0.

    Returns
    -------
    names : list of str
        The ownship's, then the intruders' (white space and commas made ``_``).
    times : ndarray, shape (m,)
        s (the file's clock for ``enc``).
    position, velocity : ndarray, shape (m, 1 + intruders, 3)
        East, north, up, m and m/s.
    extras : dict of str to (ndarray of shape (m, 1 + intruders), str)
        The file's ``alerter`` and uncertainty columns, with their units.

    Examples
    --------
    >>> from uavoid.io.scenario_file import load_scenario
    >>> from uavoid.sim import simulate
    >>> s = load_scenario("paper-crossing")
    >>> names, times, position, velocity, extras = flown_states(simulate(s, "near-optimal")[0], s)
    >>> names, position.shape, float(np.abs(position[..., 2]).max()), extras
    (['ownship', 'intruder'], (186, 2, 3), 0.0, {})
    """
    from uavoid.sim.well_clear import update_steps

    step = update_steps(result, period)
    t = np.asarray(result.t, dtype=float)[step]
    psi = np.asarray(result.psi, dtype=float)[step]
    own_xy = np.stack([np.asarray(result.x)[step], np.asarray(result.y)[step]], axis=-1)
    own_v = scenario.speed * np.stack([np.cos(psi), np.sin(psi)], axis=-1)
    xy = [own_xy] + [np.asarray(i.motion.position(t), dtype=float) for i in scenario.intruders]
    vxy = [own_v] + [np.asarray(i.motion.velocity(t), dtype=float) for i in scenario.intruders]
    own_name = "ownship"
    z = [np.zeros(t.size) for _ in xy]
    vz = [np.zeros(t.size) for _ in xy]
    clock = t
    extras: dict[str, tuple[NDArray, str]] = {}
    if enc is not None:
        clock = t + float(enc.time[0])
        own_id = int(enc.aircraft[enc.ownship[0]])
        own_name = enc.names[own_id]
        ids = [own_id] + [enc.names.index(i.name) for i in scenario.intruders]
        row_time = enc.time[enc.step]
        for k, aircraft in enumerate(ids):
            rows = np.flatnonzero(enc.aircraft == aircraft)
            z_rec, vz_rec = enc.position[rows, 2], enc.velocity[rows, 2]
            z[k] = _altitude(row_time[rows], z_rec, vz_rec, clock)
            vz[k] = np.interp(clock, row_time[rows], vz_rec)
        extras = _record_columns(enc, ids, clock)
    names = [own_name] + [i.name for i in scenario.intruders]
    names = [
        "_".join(re.split(r'[\s,"]+', n.strip())) or f"aircraft{k}" for k, n in enumerate(names)
    ]
    position = np.stack([np.column_stack([p, h]) for p, h in zip(xy, z, strict=True)], axis=1)
    velocity = np.stack([np.column_stack([v, h]) for v, h in zip(vxy, vz, strict=True)], axis=1)
    return names, clock, position, velocity, extras


def _record_columns(
    enc: DaaEncounter, ids: list[int], clock: NDArray
) -> dict[str, tuple[NDArray, str]]:
    """The file's alerter and uncertainty columns, each aircraft's at its nearest record."""
    std = uncertainty(enc)
    sources: list[tuple[str, NDArray, str]] = []
    if "alerter" in enc.extras:
        sources.append(("alerter", enc.extras["alerter"], "none"))
    if std is not None:
        for j, name in enumerate(UNCERTAINTY_COLUMNS):
            sources.append((name, std[:, j], "m/s" if name.startswith("v") else "m"))
    row_time = enc.time[enc.step]
    nearest = []
    for aircraft in ids:
        rows = np.flatnonzero(enc.aircraft == aircraft)
        after = np.minimum(np.searchsorted(row_time[rows], clock), rows.size - 1)
        before = np.maximum(after - 1, 0)
        closer = np.abs(row_time[rows[before]] - clock) <= np.abs(row_time[rows[after]] - clock)
        nearest.append(rows[np.where(closer, before, after)])
    return {name: (np.stack([values[r] for r in nearest], axis=1), unit)
            for name, values, unit in sources}  # fmt: skip
