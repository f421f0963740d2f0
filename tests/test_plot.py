"""Every figure function writes a non-empty image; inputs are checked."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from uavoid.errors import InputError
from uavoid.plot import (
    Trace,
    animate_encounter,
    plot_encounter,
    plot_intruder_acceleration,
    plot_separation,
    plot_turn_rate,
    save_figure,
)
from uavoid.plot.animate import frame_times
from uavoid.units import FT

RP = 6000 * FT
GOAL = np.array([0.0, 60760 * FT])


def _trace(label: str, offset: float, n_intruders: int = 1) -> Trace:
    t = np.arange(0.0, 180.0, 0.5)
    y = 337 * FT * t
    x = offset * np.exp(-(((y - 30000 * FT) / (8000 * FT)) ** 2))
    moving = np.stack([np.full_like(t, -300.0), GOAL[1] - 337 * FT * t], axis=1)
    intr = [moving] + [
        np.tile([2000.0 * k, 12000.0 * k], (t.size, 1)) for k in range(1, n_intruders)
    ]
    u = 0.05 * np.sign(np.sin(3 * t)) * (t < 100)
    return Trace(label, t, np.stack([x, y], axis=1), np.stack(intr, axis=1), u)


@pytest.fixture(scope="module")
def traces() -> list[Trace]:
    return [_trace("paper", 1000.0, 2), _trace("near-optimal", 1400.0, 2)]


def _png_ok(path: Path) -> None:
    assert path.stat().st_size > 1000
    with Image.open(path) as im:
        assert im.format == "PNG"
        assert im.size[0] > 200 and im.size[1] > 200


@pytest.mark.parametrize("unit", ["m", "ft", "nmi"])
def test_encounter_png(tmp_path: Path, traces: list[Trace], unit: str) -> None:
    fig = plot_encounter(
        traces,
        safety_radius=RP,
        start=[0, 0],
        goal=GOAL,
        unit=unit,
        intruder_names=["T1", "S1"],
        optimal=traces[0].position * [0.7, 1.0],
        title="demo",
    )
    label = {"m": "m", "ft": "ft", "nmi": "NM"}[unit]
    assert fig.axes[0].get_xlabel() == f"east [{label}]"
    assert fig.axes[0].get_aspect() == 1.0
    _png_ok(save_figure(fig, tmp_path / "enc.png"))


def test_time_series_pngs(tmp_path: Path, traces: list[Trace]) -> None:
    _png_ok(save_figure(plot_separation(traces, safety_radius=RP, unit="ft"), tmp_path / "s.png"))
    fig = plot_turn_rate(traces, max_turn_rate=0.1)
    assert len(fig.axes) == 2 and "deg/s" in fig.axes[0].get_ylabel()
    _png_ok(save_figure(fig, tmp_path / "u.png"))
    t = traces[0].t
    fig = plot_intruder_acceleration(t, 3 * FT * np.cos(t / 10), unit="ft")
    line = fig.axes[0].get_lines()[0]
    # the library's positive-left value is drawn with the aviation sign (positive right)
    np.testing.assert_allclose(line.get_ydata(), -3 * np.cos(t / 10))
    _png_ok(save_figure(fig, tmp_path / "a.png"))


def test_many_intruders_separation_uses_closest(tmp_path: Path) -> None:
    tr = _trace("paper", 1000.0, 6)
    fig = plot_separation(tr, safety_radius=RP)
    assert "closest" in fig.axes[0].get_ylabel()
    _png_ok(save_figure(fig, tmp_path / "s.png"))


def test_animation_gif(tmp_path: Path, traces: list[Trace]) -> None:
    out = animate_encounter(
        traces,
        tmp_path / "a.gif",
        safety_radius=RP,
        start=[0, 0],
        goal=GOAL,
        unit="ft",
        max_frames=12,
    )
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == 12


def test_frame_budget() -> None:
    assert len(frame_times(180.0, 0.05)) == 150
    assert len(frame_times(3.0, 1.0)) == 4
    with pytest.raises(InputError):
        frame_times(3.0, 1.0, max_frames=1)


def test_bad_inputs(tmp_path: Path, traces: list[Trace]) -> None:
    with pytest.raises(InputError, match="unit"):
        plot_encounter(traces, safety_radius=RP, unit="furlong")
    with pytest.raises(InputError, match="safety_radius"):
        plot_encounter(traces, safety_radius=-1.0)
    with pytest.raises(InputError, match="traces"):
        plot_separation([], safety_radius=RP)
    with pytest.raises(InputError, match="position"):
        Trace("x", [0.0, 1.0], [[0.0, 0.0]], np.zeros((2, 0, 2)))
    with pytest.raises(InputError, match="turn_rate"):
        plot_turn_rate(
            Trace("x", [0.0, 1.0], [[0, 0], [1, 0]], np.zeros((2, 0, 2))), max_turn_rate=0.1
        )
    with pytest.raises(InputError, match="gif"):
        animate_encounter(traces, tmp_path / "a.mp4", safety_radius=RP)
    with pytest.raises(InputError, match="directory"):
        animate_encounter(traces, tmp_path / "nope" / "a.gif", safety_radius=RP)
    with pytest.raises(InputError, match="file"):
        save_figure(plot_separation(traces, safety_radius=RP), tmp_path / "nope" / "s.png")


def test_plot_conflicts_draws_and_checks_its_rows() -> None:
    from uavoid.conflict.do365 import horizontal_metrics
    from uavoid.plot import plot_conflicts

    t = np.arange(0.0, 60.0)
    rel = np.stack([9000.0 - 200.0 * t, np.full(t.size, 500.0)], axis=-1)
    m = horizontal_metrics(rel, np.tile([-200.0, 0.0], (t.size, 1)))
    who = np.ones(t.size, dtype=int)
    fig = plot_conflicts(t, who, rel, m, names=["own", "T"], dthr=1222.0, title="x")
    assert len(fig.axes) == 3
    for args, field in (((t[:-1], who, rel), "traffic"), ((t, who, rel[:-1]), "rel_pos"),
                        ((t[:0], who[:0], rel[:0]), "times")):  # fmt: skip
        with pytest.raises(InputError) as err:
            plot_conflicts(*args, m, names=["own", "T"], dthr=1222.0)
        assert err.value.field == field
    levels = np.minimum(t // 15, 3).astype(int)
    fig = plot_conflicts(t, who, rel, m, names=["own", "T"], dthr=1222.0, alert_levels=levels)
    assert len(fig.axes) == 4
    assert [x.get_text() for x in fig.axes[3].get_yticklabels()][::3] == ["none", "warning"]
    for bad in (levels[:-1], levels + 1):
        with pytest.raises(InputError) as err:
            plot_conflicts(t, who, rel, m, names=["own", "T"], dthr=1222.0, alert_levels=bad)
        assert err.value.field == "alert_levels"
