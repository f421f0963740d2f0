"""An animated GIF of an encounter: aircraft moving with their safety circles and trails."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from numpy.typing import ArrayLike
from PIL import Image

from uavoid.errors import InputError
from uavoid.plot._common import INTRUDER_COLOR, OPTIMAL_COLOR, check_unit, law_color, length
from uavoid.plot.encounter import _figure_size, _intruder_names, _legend, _ticks, _view
from uavoid.plot.trace import Trace

__all__ = ["animate_encounter", "frame_times"]


def frame_times(t_end: float, dt: float, max_frames: int = 150) -> np.ndarray:
    """Times of the frames: every step if that is few enough, else ``max_frames`` evenly.

    Examples
    --------
    >>> frame_times(10.0, 1.0).tolist()[:3], len(frame_times(10.0, 1.0))
    ([0.0, 1.0, 2.0], 11)
    >>> len(frame_times(180.0, 0.05))
    150
    """
    if max_frames < 2:
        raise InputError("must be at least 2", field="max_frames", value=max_frames)
    steps = int(np.floor(t_end / dt + 1e-9)) + 1 if dt > 0 else 1
    n = int(np.clip(steps, 2, max_frames))
    return np.linspace(0.0, t_end, n)


def animate_encounter(
    traces: Sequence[Trace] | Trace,
    file: str | Path,
    *,
    safety_radius: float,
    start: ArrayLike | None = None,
    goal: ArrayLike | None = None,
    unit: str = "m",
    intruder_names: Sequence[str] | None = None,
    optimal: ArrayLike | None = None,
    max_frames: int = 150,
    fps: int = 15,
    dpi: int = 72,
    title: str | None = None,
) -> Path:
    """Write an animated GIF of the encounter.

    Each ownship (one per trace) and each intruder moves with its trail; the
    intruders carry their safety circle (radius Rp). The run is subsampled to
    at most ``max_frames`` frames, evenly in time.

    Parameters
    ----------
    traces : Trace or sequence of Trace
    file : str or Path
        Output file, ``.gif``.
    safety_radius : float
        Rp, m.
    start, goal : array_like, shape (2,), optional
    unit : {"m", "ft", "nmi"}
    intruder_names : sequence of str, optional
    optimal : array_like, shape (K, 2), optional
        A static reference path to draw (m).
    max_frames : int
        Frame budget (default 150).
    fps : int
        Frames per second of the GIF.
    dpi : int
        Resolution; the default keeps a GIF at a few hundred kB.
    title : str, optional

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    InputError
        For no traces, a file name not ending in ``.gif``, or a file that
        cannot be written.
    """
    check_unit(unit)
    items = [traces] if isinstance(traces, Trace) else list(traces)
    if not items:
        raise InputError("nothing to animate", field="traces")
    path = Path(file)
    if path.suffix.lower() != ".gif":
        raise InputError(
            "the animation is written as a GIF: use a .gif name", field="animate", value=str(path)
        )
    if not path.parent.is_dir():
        raise InputError("no such directory", field="animate", value=str(path))

    longest = max(items, key=lambda tr: tr.t[-1])
    dt = float(np.median(np.diff(longest.t))) if longest.t.size > 1 else 1.0
    times = frame_times(float(longest.t[-1]), dt, max_frames)
    rp = float(length(safety_radius, unit))
    m = longest.n_intruders
    names = _intruder_names(intruder_names, m)

    pts = [length(tr.position, unit) for tr in items]
    pts.append(length(longest.intruder_position.reshape(-1, 2), unit))
    if optimal is not None:
        pts.append(length(np.asarray(optimal, dtype=float).reshape(-1, 2), unit))
    allp = np.concatenate(pts, axis=0)
    lo, hi = _view(allp.min(axis=0) - rp, allp.max(axis=0) + rp)

    from uavoid.plot._common import length_label, new_figure

    fig = new_figure(*_figure_size(hi - lo))
    ax = fig.add_subplot()
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")
    _ticks(ax, hi - lo)
    ax.set_xlabel(f"east [{length_label(unit)}]")
    ax.set_ylabel(f"north [{length_label(unit)}]")
    ax.grid(True, lw=0.4, alpha=0.5)
    if title:
        ax.set_title(title)
    if optimal is not None:
        r = length(np.asarray(optimal, dtype=float).reshape(-1, 2), unit)
        ax.plot(
            r[:, 0], r[:, 1], color=OPTIMAL_COLOR, ls="--", lw=1.0, label="minimum-time reference"
        )
    if start is not None:
        s = length(np.asarray(start, dtype=float), unit)
        ax.plot(s[0], s[1], marker="s", color="black", ms=6, ls="none", label="start")
    if goal is not None:
        g = length(np.asarray(goal, dtype=float), unit)
        ax.plot(g[0], g[1], marker="*", color="gold", mec="black", ms=12, ls="none", label="goal")

    own_xy = [length(tr.position, unit) for tr in items]
    int_xy = length(longest.intruder_position, unit)
    own_trails = [
        ax.plot([], [], color=law_color(j), lw=1.5, label=tr.label)[0] for j, tr in enumerate(items)
    ]
    own_dots = [
        ax.plot([], [], marker="o", color=law_color(j), ms=6, ls="none")[0]
        for j in range(len(items))
    ]
    int_trails = [
        ax.plot([], [], color=INTRUDER_COLOR, lw=1.0, ls="--", label=names[k])[0] for k in range(m)
    ]
    int_dots = [
        ax.plot([], [], marker="o", color=INTRUDER_COLOR, ms=5, ls="none")[0] for _ in range(m)
    ]
    circles = []
    for k in range(m):
        c = Circle(
            (float(int_xy[0, k, 0]), float(int_xy[0, k, 1])),
            rp,
            fill=True,
            facecolor=INTRUDER_COLOR,
            alpha=0.15,
            edgecolor=INTRUDER_COLOR,
            lw=1.0,
        )
        ax.add_patch(c)
        circles.append(c)
    clock = ax.text(
        0.02,
        0.98,
        "",
        transform=ax.transAxes,
        va="top",
        fontsize=9,
        bbox={"facecolor": "white", "alpha": 0.8, "lw": 0},
    )
    _legend(ax, [tr.label for tr in items])

    own_idx = [
        np.clip(np.searchsorted(tr.t, times, side="right") - 1, 0, tr.t.size - 1) for tr in items
    ]
    int_idx = own_idx[items.index(longest)]
    moving: list[Artist] = [*own_trails, *own_dots, *int_trails, *int_dots, *circles, clock]

    def draw(f: int) -> None:
        for j in range(len(items)):
            i = int(own_idx[j][f])
            own_trails[j].set_data(own_xy[j][: i + 1, 0], own_xy[j][: i + 1, 1])
            own_dots[j].set_data([own_xy[j][i, 0]], [own_xy[j][i, 1]])
        i = int(int_idx[f])
        for k in range(m):
            int_trails[k].set_data(int_xy[: i + 1, k, 0], int_xy[: i + 1, k, 1])
            int_dots[k].set_data([int_xy[i, k, 0]], [int_xy[i, k, 1]])
            circles[k].set_center((float(int_xy[i, k, 0]), float(int_xy[i, k, 1])))
        clock.set_text(f"t = {times[f]:.1f} s")

    frames = _render(fig, moving, draw, len(times), dpi)
    try:
        frames[0].save(
            path,
            format="GIF",
            save_all=True,
            append_images=frames[1:],
            duration=round(1000 / fps),
            loop=0,
        )
    except OSError as err:
        raise InputError(
            f"cannot write the animation: {err.strerror}", field="animate", value=str(path)
        ) from None
    return path


def _render(
    fig: Figure, moving: list[Artist], draw: Callable[[int], None], n: int, dpi: int
) -> list[Image.Image]:
    """Render ``n`` frames by blitting: the static background is drawn once.

    This is what :class:`matplotlib.animation.FuncAnimation` with blitting
    does on screen; saving through it would redraw the whole figure (ticks,
    legend) two or three times per frame, some ten times slower.
    """
    fig.set_dpi(dpi)
    for a in moving:
        a.set_animated(True)
    canvas = fig.canvas
    if not isinstance(canvas, FigureCanvasAgg):  # pragma: no cover - new_figure gives Agg
        canvas = FigureCanvasAgg(fig)
    canvas.draw()
    fig.set_layout_engine("none")  # lay out once, not at every frame
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)

    def grab(f: int) -> Image.Image:
        draw(f)
        canvas.restore_region(background)
        for a in moving:
            fig.draw_artist(a)
        return Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy(), mode="RGB")

    # one palette for every frame, from the last one (it holds every trail)
    palette = grab(n - 1).quantize(colors=64)
    return [grab(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in range(n)]
