"""Tests of uavoid.conflict.tcas: TCAS II's thresholds as DAIDALUS's TCAS3D applies them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uavoid.conflict.tcas import TCAS_II_RA, TCAS_II_TA, TcasVolume, tcas_violation, time_to_tcas
from uavoid.errors import InputError
from uavoid.units import FT, KT, NMI


def _pairs(seed: int, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Random closing pairs near TCAS's scales, the ownship climbing or descending through SLs."""
    rng = np.random.default_rng(seed)
    s = np.concatenate([rng.uniform(-8, 8, (n, 2)) * NMI, rng.uniform(-2000, 2000, (n, 1)) * FT], 1)
    v_h = -s[:, :2] * rng.uniform(0.005, 0.05, (n, 1)) + rng.normal(0.0, 60.0, (n, 2))
    v_z = -s[:, 2:] * rng.uniform(0.0, 0.05, (n, 1)) + rng.normal(0.0, 3.0, (n, 1))
    v = np.concatenate([v_h, v_z], 1)
    alt = rng.uniform(500.0, 45000.0, n) * FT
    climb = rng.choice([0.0, 1.0], n) * rng.normal(
        0.0, 30.0, n
    )  # (half level, half up to 6000 fpm)
    return s, v, alt, climb


@pytest.mark.parametrize("table", [TCAS_II_RA, TCAS_II_TA], ids=["RA", "TA"])
def test_time_to_tcas_is_the_first_violation_along_the_projection(table: TcasVolume) -> None:
    # on a 0.05 s grid, the states projected to each time (the ownship's altitude too)
    # first meet tcas_violation within a grid step after time_to_tcas, and never where
    # it finds none
    s, v, alt, climb = _pairs(3, 300)
    lookahead, grid = 90.0, np.arange(0.0, 90.0 + 1e-9, 0.05)
    t_in = time_to_tcas(s, v, alt, climb, table, lookahead=lookahead)
    p = s[:, None, :] + v[:, None, :] * grid[None, :, None]
    at = tcas_violation(p, v[:, None, :], alt[:, None] + climb[:, None] * grid[None, :], table)
    first = np.where(at.any(axis=1), grid[np.argmax(at, axis=1)], np.inf)
    finite = np.isfinite(t_in)
    assert 40 < finite.sum() < 260 and np.sum(t_in == 0.0) > 5  # (some now, some later, some not)
    np.testing.assert_array_equal(np.isfinite(first), finite)
    assert np.all(first[finite] >= t_in[finite] - 1e-9)
    assert np.all(first[finite] <= t_in[finite] + 0.05 + 1e-9)
    np.testing.assert_array_equal(t_in == 0.0, tcas_violation(s, v, alt, table))
    # (a level change during the lookahead: the projection crosses SLs in some of them)
    crossing = table.sensitivity_level(alt) != table.sensitivity_level(alt + climb * lookahead)
    assert np.sum(crossing & finite) > 5


def _random_table(seed: int) -> TcasVolume:
    """A table of 4 levels with unrelated thresholds (HMD above or below DMOD, TCOA != TAU)."""
    rng = np.random.default_rng(seed)
    levels = tuple(np.sort(rng.uniform(0.0, 40000.0, 3)) * FT)
    return TcasVolume(
        levels=levels,
        tau=tuple(rng.uniform(0.0, 50.0, 4)),
        tcoa=tuple(rng.uniform(0.0, 50.0, 4)),
        dmod=tuple(rng.uniform(0.0, 1.5, 4) * NMI),
        zthr=tuple(rng.uniform(0.0, 1200.0, 4) * FT),
        hmd=tuple(rng.uniform(0.0, 1.5, 4) * NMI),
        hmd_filter=bool(rng.integers(2)),
    )


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_time_to_tcas_on_random_tables(seed: int) -> None:
    # the same property as above, for tables unlike TCAS II's
    table = _random_table(seed)
    s, v, alt, climb = _pairs(10 + seed, 200)
    grid = np.arange(0.0, 60.0 + 1e-9, 0.05)
    t_in = time_to_tcas(s, v, alt, climb, table, lookahead=60.0)
    p = s[:, None, :] + v[:, None, :] * grid[None, :, None]
    at = tcas_violation(p, v[:, None, :], alt[:, None] + climb[:, None] * grid[None, :], table)
    first = np.where(at.any(axis=1), grid[np.argmax(at, axis=1)], np.inf)
    finite = np.isfinite(t_in)
    assert finite.sum() > 10
    # (a level held for less than a grid step may hide between its points: allowed
    # only where the grid finds nothing at all or later, never earlier)
    assert np.all(first[finite] >= t_in[finite] - 1e-9)
    missed = np.isfinite(t_in) & ~np.isfinite(first)
    assert missed.sum() <= 2
    both = finite & np.isfinite(first)
    assert np.all(first[both] <= t_in[both] + 0.05 + 1e-9)
    assert not np.any(np.isfinite(first) & ~finite)


def test_the_conditions_one_by_one() -> None:
    # at 6000 ft (SL 5): RA TAU 25 s, DMOD 0.55 nmi, ZTHR 600 ft, HMD 3342 ft
    alt, closing = 6000.0 * FT, [400.0 * KT, 0.0, 0.0]

    def ra(s, v=closing, table=TCAS_II_RA) -> bool:
        return bool(tcas_violation(s, v, alt, table))

    assert ra([-0.5 * NMI, 0.0, 0.0], [0.0, 0.0, 0.0])  # within DMOD, at rest
    assert not ra([-0.6 * NMI, 0.0, 0.0], [0.0, 0.0, 0.0])
    assert ra([-2.8 * NMI, 0.0, 0.0]) and not ra([2.8 * NMI, 0.0, 0.0])  # closing, not opening
    assert not ra([-2.8 * NMI, 0.0, 601.0 * FT])  # above ZTHR, level
    # closing vertically to co-altitude within TCOA (25 s): 1000 ft at 50 ft/s is 20 s
    assert ra([-2.8 * NMI, 0.0, 1000.0 * FT], [400.0 * KT, 0.0, -50.0 * FT])
    assert not ra([-2.8 * NMI, 0.0, 1000.0 * FT], [400.0 * KT, 0.0, -30.0 * FT])  # 33 s
    # the HMD filter: a projection passing 3400 ft abeam (> HMD) gives no RA, but a TA
    # (from 2.7 nmi ahead: modified tau 24.3 s)
    abeam = [-2.7 * NMI, 3400.0 * FT, 0.0]
    assert not ra(abeam) and ra(abeam, table=TCAS_II_TA)
    assert ra([-2.7 * NMI, 3300.0 * FT, 0.0])
    # in SL 2 (below 1000 ft) TCAS II gives no RA, only TAs
    low = 800.0 * FT
    assert not bool(tcas_violation([-0.1 * NMI, 0.0, 0.0], closing, low, TCAS_II_RA))
    assert bool(tcas_violation([-0.1 * NMI, 0.0, 0.0], closing, low, TCAS_II_TA))


def test_a_climb_into_a_more_sensitive_level() -> None:
    # level at 4900 ft (SL 4: RA TAU 20 s, DMOD 0.35 nmi) or climbing at 2000 fpm into SL 5
    # (TAU 25 s, 0.55 nmi) 3 s from now: the RA comes sooner; the intruder climbs too
    s, v = [-6.0 * NMI, 0.0, 0.0], [400.0 * KT, 0.0, 0.0]
    level = float(time_to_tcas(s, v, 4900.0 * FT, 0.0, TCAS_II_RA))
    climbing = float(time_to_tcas(s, v, 4900.0 * FT, 2000.0 * FT / 60.0, TCAS_II_RA))
    assert level == pytest.approx(33.5, abs=0.1)
    assert climbing == pytest.approx(28.1, abs=0.1) and climbing < level
    assert float(time_to_tcas(s, v, 4900.0 * FT, 0.0, TCAS_II_RA, lookahead=30.0)) == math.inf


def test_bad_tables_and_inputs() -> None:
    good = {name: getattr(TCAS_II_RA, name) for name in TcasVolume.__dataclass_fields__}
    for change, field in (
        ({"levels": (1000.0, 500.0)}, "levels"),
        ({"levels": (math.inf,)}, "levels"),
        ({"tau": (1.0, 2.0)}, "tau"),
        ({"dmod": (-1.0,) * 8}, "dmod"),
        ({"hmd_filter": 1}, "hmd_filter"),
    ):
        with pytest.raises(InputError) as err:
            TcasVolume(**{**good, **change})
        assert err.value.field == field
    with pytest.raises(InputError) as err:
        time_to_tcas([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], math.nan, 0.0, TCAS_II_RA)
    assert err.value.field == "own_altitude"
    with pytest.raises(InputError) as err:
        time_to_tcas([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0, 0.0, TCAS_II_RA, lookahead=-1.0)
    assert err.value.field == "lookahead"
    with pytest.raises(InputError) as err:
        tcas_violation([0.0, 0.0], [0.0, 0.0], 0.0, TCAS_II_RA)
    assert err.value.field == "rel_pos"
    with pytest.raises(InputError):
        tcas_violation([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], 0.0, "TCAS")  # type: ignore[arg-type]
