"""How far the paper's linearized conflict estimate is from the exact one, turning intruders.

Geometry (all SI inside, printed in s, ft and % of Rp): the ownship flies east
from the origin at V = 337 ft/s; Rp = 6000 ft. The intruder, also at
337 ft/s, is placed by its state at a *nominal crossing time* ``T_c``: it is
then at the ownship's position ``(V T_c, 0)`` shifted north by a *lateral
offset* (0, 0.5 or 1 Rp), heading at the *crossing angle* (0, 45, 90, 135,
180 deg counter-clockwise from the ownship's heading), turning left or right
at constant lateral acceleration ``a = V^2 / R_T`` with ``R_T / Rp`` in
(0.5, 1, 2, 5, 10, 20); its state now is that state flown back by ``T_c``
(30, 60 or 90 s) on its circle. 540 geometries.

For each, the paper's estimate (:func:`uavoid.conflict.turning.predict_turning`)
and the exact one (:func:`uavoid.conflict.exact.exact_turning`: the first
local minimum of the true distance below Rp, else the global minimum) over a
300 s look-ahead; ``dt`` and ``dd`` are their differences in conflict time and
distance where the paper finds a window, *missed* counts the conflicts the
exact method finds and the paper does not, *false* the conflicts the paper
flags that are not there (both leaving out *grazing* geometries, whose exact
least distance is within 0.1 % of Rp), *no window* the geometries where the
paper finds no search window at all.

Run: ``.venv/bin/python benchmarks/linearization_table.py``.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from uavoid.conflict.exact import exact_turning
from uavoid.conflict.turning import predict_turning
from uavoid.motion import Turn
from uavoid.units import FT

RP = 6000.0 * FT
V = 337.0 * FT
HORIZON = 300.0
RATIOS = (0.5, 1.0, 2.0, 5.0, 10.0, 20.0)
ANGLES = (0.0, 45.0, 90.0, 135.0, 180.0)
OFFSETS = (0.0, 0.5, 1.0)
SIDES = (1.0, -1.0)  # left, right
T_CROSS = (30.0, 60.0, 90.0)
GRAZE = 1e-3


def geometries() -> dict[str, np.ndarray]:
    """All cases as arrays: parameters and the intruder's state now."""
    rows = list(itertools.product(RATIOS, ANGLES, OFFSETS, SIDES, T_CROSS))
    ratio, angle, offset, side, t_c = (np.array(c, dtype=float) for c in zip(*rows, strict=True))
    at_cross = np.stack([V * t_c, offset * RP], axis=-1)
    accel = side * V**2 / (ratio * RP)
    model = Turn(at_cross, np.radians(angle), V, accel)
    back = -t_c
    return {
        "ratio": ratio,
        "angle": angle,
        "offset": offset,
        "side": side,
        "t_cross": t_c,
        "accel": accel,
        "position": model.position(back),
        "velocity": model.velocity(back),
    }


def compare(g: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    n = g["ratio"].size
    own_p = np.zeros((n, 2))
    own_v = np.broadcast_to([V, 0.0], (n, 2))
    paper = predict_turning(
        own_p, own_v, g["position"], g["velocity"], g["accel"], RP, horizon=HORIZON
    )
    exact = exact_turning(
        own_p, own_v, g["position"], g["velocity"], g["accel"], RP, horizon=HORIZON
    )
    window = np.isfinite(paper.time)
    exact_conflict = exact.d_conflict < RP
    # grazing: the exact least distance within 0.1 % of Rp, a tie either way
    clear = np.abs(exact.d_conflict - RP) > GRAZE * RP
    return {
        "window": window,
        "dt": np.where(window, np.abs(paper.time - exact.t_conflict), np.nan),
        "dd": np.where(window, np.abs(paper.distance - exact.d_conflict), np.nan),
        "missed": clear & exact_conflict & ~paper.conflict,
        "false": clear & paper.conflict & ~exact_conflict,
        "grazing": ~clear,
        "exact_conflict": exact_conflict,
    }


def table(key: str, values: Sequence[float], label: str, g: dict, r: dict) -> list[str]:
    head = (
        f"| {label:>6s} | cases | exact conflicts | no window | median dt s | worst dt s "
        "| median dd ft (%Rp) | worst dd ft (%Rp) | missed | false | grazing |"
    )
    lines = [head, "|" + "|".join("-" * (len(c)) for c in head.split("|")[1:-1]) + "|"]
    for value in [*values, None]:
        sel = np.ones_like(g[key], dtype=bool) if value is None else g[key] == value
        w = sel & r["window"]
        dt, dd = r["dt"][w], r["dd"][w]
        med, worst = np.median(dd), dd.max()
        name = "all" if value is None else f"{value:g}"
        lines.append(
            f"| {name:>6s} | {int(sel.sum()):5d} | {int(r['exact_conflict'][sel].sum()):15d} "
            f"| {int((sel & ~r['window']).sum()):9d} "
            f"| {np.median(dt):11.2f} | {dt.max():10.2f} "
            f"| {med / FT:11.0f} ({100 * med / RP:3.0f}) "
            f"| {worst / FT:10.0f} ({100 * worst / RP:3.0f}) "
            f"| {int(r['missed'][sel].sum()):6d} | {int(r['false'][sel].sum()):5d} "
            f"| {int(r['grazing'][sel].sum()):7d} |"
        )
    return lines


def main() -> None:
    g = geometries()
    r = compare(g)
    print(
        f"V = 337 ft/s (both), Rp = 6000 ft, look-ahead {HORIZON:.0f} s; "
        f"{g['ratio'].size} geometries: R_T/Rp x crossing angle x offset x side x T_c"
    )
    print()
    for key, values, label in (
        ("ratio", RATIOS, "R_T/Rp"),
        ("angle", ANGLES, "angle"),
        ("offset", OFFSETS, "off/Rp"),
    ):
        print("\n".join(table(key, values, label, g, r)))
        print()


if __name__ == "__main__":
    main()
