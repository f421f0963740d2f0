"""Write the paper study: figures, summary.csv, summary.json and report.md.

The report's assessment of the faithful ``paper`` law is generated from the
measured numbers (it quotes them); nothing in it is a canned claim.
"""

from __future__ import annotations

import csv
import json
import math
import re
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from uavoid import __version__
from uavoid.errors import InputError
from uavoid.study.paper import METRIC_KEYS, OPTIMAL_KEYS, CaseResult, StudyResult
from uavoid.units import DEG, to_unit

__all__ = [
    "StudyFiles",
    "assessment",
    "prepare_out_dir",
    "ratio_text",
    "render_report",
    "results_table",
    "write_study",
]

_UNIT_LABEL = {"m": "m", "ft": "ft", "nmi": "NM"}
_CHATTER = 10
"""More sign changes of u than this per encounter is called chattering."""
_NEAR = 5.0
"""More than this many percent over the minimum time is called slow."""
_CLOSE = 1.0
"""Within this many percent of the minimum time is called close to it."""
_GRAZE = 0.99
"""A loss of separation with a closest approach at or above this fraction of Rp is a graze."""


@dataclass(frozen=True)
class StudyFiles:
    """What :func:`write_study` wrote (absolute paths)."""

    out_dir: Path
    report: Path
    summary_csv: Path
    summary_json: Path
    figures: dict[str, list[Path]] = field(default_factory=dict)


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-") or "scenario"


def _clean(value: Any) -> Any:
    """JSON-safe value: non-finite floats become None, numpy scalars Python ones."""
    if hasattr(value, "item") and not isinstance(value, str | bytes):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _unit(study: StudyResult) -> str:
    units = {c.scenario.display_units for c in study.cases}
    return units.pop() if len(units) == 1 else "m"


# -------------------------------------------------------------------- figures


def _case_figures(case: CaseResult, fig_dir: Path) -> list[Path]:
    from uavoid.plot import (
        plot_encounter,
        plot_intruder_acceleration,
        plot_separation,
        plot_turn_rate,
        save_figure,
    )

    sc = case.scenario
    unit = sc.display_units
    names = [i.name for i in sc.intruders]
    traces = list(case.traces.values())
    stem = _slug(sc.name)
    out = []
    fig = plot_encounter(
        traces,
        safety_radius=sc.safety_radius,
        start=sc.position,
        goal=sc.goal,
        unit=unit,
        intruder_names=names,
        optimal=case.optimal.path,
        title=sc.name,
    )
    out.append(save_figure(fig, fig_dir / f"{stem}-plane.png"))
    fig = plot_separation(
        traces, safety_radius=sc.safety_radius, unit=unit, intruder_names=names, title=sc.name
    )
    out.append(save_figure(fig, fig_dir / f"{stem}-separation.png"))
    fig = plot_turn_rate(traces, max_turn_rate=sc.max_turn_rate, title=sc.name)
    out.append(save_figure(fig, fig_dir / f"{stem}-turn-rate.png"))
    accel = case.intruder_acceleration()
    if accel is not None:
        fig = plot_intruder_acceleration(
            *accel, unit=unit, intruder_names=names, title=f"{sc.name}: intruder (Fig. 10)"
        )
        out.append(save_figure(fig, fig_dir / f"{stem}-intruder-acceleration.png"))
    return out


# -------------------------------------------------------------------- tables


def write_summary_csv(study: StudyResult, path: Path) -> Path:
    """The summary rows as CSV: one header row of keys, empty cells for None."""
    rows = study.rows()
    keys = list(METRIC_KEYS) + (list(OPTIMAL_KEYS) if study.has_optimal else [])
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for row in rows:
            w.writerow(["" if _clean(row[k]) is None else _clean(row[k]) for k in keys])
    return path


def summary_document(study: StudyResult) -> dict[str, Any]:
    """The content of summary.json."""
    return {
        "generator": f"uavoid {__version__} paper",
        "dt_s": study.dt_s,
        "laws": list(study.laws),
        "optimal": {
            "requested": study.optimal_requested,
            "note": study.optimal_note,
            "scenarios": {
                c.scenario.name: {
                    "optimal_time_s": _clean(c.optimal.time_s),
                    "method": c.optimal.method,
                    "note": c.optimal.note,
                }
                for c in study.cases
            },
        },
        "results": [{k: _clean(v) for k, v in row.items()} for row in study.rows()],
    }


def _num(value: Any, fmt: str) -> str:
    v = _clean(value)
    if v is None:
        return "–"
    return format(v, fmt)


def results_table(study: StudyResult) -> str:
    """The metrics table in Markdown (lengths in the scenarios' display unit)."""
    unit = _unit(study)
    ul = _UNIT_LABEL[unit]
    opt = study.has_optimal
    head = ["scenario", "law", "arrived", "arrival [s]"]
    if opt:
        head += ["optimum [s]", "over optimum"]
    head += [
        f"path [{ul}]",
        f"min sep. [{ul}]",
        "min sep. / Rp",
        "in violation [s]",
        "sign changes of u",
        "total variation of u [deg/s]",
        "decision median [µs]",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for row in study.rows():
        cells = [
            str(row["scenario"]),
            f"`{row['law']}`",
            "yes" if row["arrived"] else "**no**",
            _num(row["arrival_time_s"], ".1f") if row["arrived"] else "–",
        ]
        if opt:
            pct = _clean(row["time_over_optimal_pct"])
            cells += [
                _num(row["optimal_time_s"], ".1f"),
                "–" if pct is None else f"{pct:+.2f} %",
            ]
        ratio = _clean(row["min_separation_ratio"])
        sep_ratio = "–" if ratio is None else ratio_text(float(ratio))
        if ratio is not None and ratio < 1.0:
            sep_ratio = f"**{sep_ratio}**"
        tv = _clean(row["turn_rate_total_variation"])
        cells += [
            _num(_to(row["path_length_m"], unit), ".0f"),
            _num(_to(row["min_separation_m"], unit), ".0f"),
            sep_ratio,
            _num(row["time_in_violation_s"], ".1f"),
            _num(row["turn_rate_sign_changes"], "d"),
            "–" if tv is None else f"{tv / DEG:.1f}",
            _num(row["decision_time_median_us"], ".0f"),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _to(value: Any, unit: str) -> float | None:
    v = _clean(value)
    return None if v is None else float(to_unit(float(v), unit))


# -------------------------------------------------------------------- prose


def _fmt_len(value_m: float, unit: str, decimals: int = 0) -> str:
    v = float(to_unit(value_m, unit))
    if unit == "nmi":
        return f"{v:.3g} {_UNIT_LABEL[unit]}"
    return f"{v:.{decimals}f} {_UNIT_LABEL[unit]}"


def _names(items: Sequence[str]) -> str:
    items = list(items)
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]


def ratio_text(ratio: float) -> str:
    """A separation ratio for display, rounded DOWN below 1 so a loss never reads 1.000.

    Examples
    --------
    >>> ratio_text(0.99962), ratio_text(0.9321), ratio_text(1.0006)
    ('0.9996', '0.932', '1.001')
    """
    if ratio >= 1.0:
        return f"{ratio:.3f}"
    digits = 4 if ratio >= _GRAZE else 3
    scale = 10**digits
    return f"{math.floor(ratio * scale + 1e-9) / scale:.{digits}f}"


def _plural(n: int, word: str, count: bool = False) -> str:
    """``word`` in the plural unless ``n == 1``, preceded by ``n`` when ``count``."""
    text = word if n == 1 else word + "s"
    return f"{n} {text}" if count else text


def _law_rows(study: StudyResult, law: str) -> list[dict[str, Any]]:
    return [r for r in study.rows() if r["law"] == law]


def assessment(study: StudyResult, law: str = "paper") -> str:
    """What the law does well and badly, in sentences that quote the measured numbers.

    Returns an empty string when the law is not in the study.
    """
    if law not in study.laws:
        return ""
    rows = _law_rows(study, law)
    unit = _unit(study)
    n = len(rows)
    good: list[str] = []
    bad: list[str] = []
    out: list[str] = []

    arrived = [r for r in rows if r["arrived"]]
    missed = [str(r["scenario"]) for r in rows if not r["arrived"]]
    if not missed:
        every = "both" if n == 2 else ("the one" if n == 1 else f"all {n}")
        out.append(f"The `{law}` law reached the goal in {every} {_plural(n, 'scenario')}.")
        good.append("it always reached the goal")
    else:
        out.append(
            f"The `{law}` law reached the goal in {len(arrived)} of {n} scenarios; "
            f"it did not arrive in {_names(missed)}."
        )
        bad.append(f"it failed to arrive in {_plural(len(missed), 'scenario', True)}")

    sep = [r for r in rows if _clean(r["min_separation_ratio"]) is not None]
    ratio = {str(r["scenario"]): float(r["min_separation_ratio"]) for r in sep}
    lost = sorted((r for r in sep if ratio[str(r["scenario"])] < 1.0),
                  key=lambda r: ratio[str(r["scenario"])])  # fmt: skip
    if sep and not lost:
        worst = min(sep, key=lambda r: ratio[str(r["scenario"])])
        out.append(
            f"It kept the safety radius Rp everywhere: its closest approach was "
            f"{ratio_text(ratio[str(worst['scenario'])])} Rp at worst ({worst['scenario']})."
        )
        good.append("it never entered a safety circle")
    elif lost:
        deep = [r for r in lost if ratio[str(r["scenario"])] < _GRAZE]
        graze = [r for r in lost if ratio[str(r["scenario"])] >= _GRAZE]
        of = f"all {len(sep)}" if len(lost) == len(sep) > 1 else f"{len(lost)} of {len(sep)}"
        out.append(f"It lost separation in {of} {_plural(len(sep), 'scenario')}.")
        if deep:
            parts = [
                f"{r['scenario']} ({ratio_text(ratio[str(r['scenario'])])} Rp = "
                f"{_fmt_len(float(r['min_separation_m']), unit)}, "
                f"{float(r['time_in_violation_s'] or 0.0):.1f} s inside)"
                for r in deep
            ]
            out.append(f"It cut deep into the circle in {', '.join(parts)}.")
            bad.append(
                f"it cut deep into a safety circle in {_plural(len(deep), 'scenario', True)} "
                f"(down to {ratio_text(ratio[str(deep[0]['scenario'])])} Rp)"
            )
        if graze:
            # depth inside the circle: Rp - d = d (1 / ratio - 1)
            depths = [
                float(r["min_separation_m"]) * (1.0 / ratio[str(r["scenario"])] - 1.0)
                for r in graze
            ]
            t_in = max(float(r["time_in_violation_s"] or 0.0) for r in graze)
            out.append(
                f"In {_names([str(r['scenario']) for r in graze])} it only grazed the circle, "
                f"{_fmt_len(min(depths), unit, 1)} to {_fmt_len(max(depths), unit, 1)} inside "
                f"for at most {t_in:.1f} s, as it rides the tangent with the command held "
                "over each step."
            )
            more = " more" if deep else ""
            bad.append(
                f"it grazed the circle in {len(graze)}{more} {_plural(len(graze), 'scenario')}"
            )
        kept = [str(r["scenario"]) for r in sep if ratio[str(r["scenario"])] >= 1.0]
        if kept:
            out.append(f"It kept Rp in {_names(kept)}.")

    pcts = [
        (str(r["scenario"]), float(r["time_over_optimal_pct"]))
        for r in rows
        if _clean(r.get("time_over_optimal_pct")) is not None
    ]
    if pcts:
        lo, hi = min(pcts, key=lambda p: p[1]), max(pcts, key=lambda p: p[1])
        mean = statistics.fmean(p for _, p in pcts)
        if len(pcts) == 1:
            out.append(
                f"Where the minimum time is known (only {lo[0]}) its arrival was "
                f"{lo[1]:+.2f} % over it."
            )
        else:
            out.append(
                f"Where the minimum time is known ({len(pcts)} scenarios) its arrival was "
                f"{lo[1]:+.2f} % ({lo[0]}) to {hi[1]:+.2f} % ({hi[0]}) over it, "
                f"{mean:+.2f} % on average."
            )
        for s_name, p in pcts:
            if p >= -0.01:
                continue
            why = (
                f"by cutting into the circle ({ratio_text(ratio[s_name])} Rp there), "
                "which the reference may not"
                if ratio.get(s_name, 1.0) < 1.0
                else "because the goal tolerance let it stop short of the goal point"
            )
            out.append(f"In {s_name} it arrived {-p:.2f} % before the reference, {why}.")
        near = [s_name for s_name, p in pcts if p <= _CLOSE]
        if near:
            good.append(
                f"its arrival was within {_CLOSE:g} % of the minimum time in {len(near)} of "
                f"{len(pcts)} scenarios ({_names(near)})"
            )
        slow = [s_name for s_name, p in pcts if p > _NEAR]
        if slow:
            bad.append(f"it was more than {_NEAR:g} % slower than the optimum in {_names(slow)}")
    elif study.optimal_requested:
        out.append("The minimum time is not known for any scenario, so no excess is given.")

    changes = [int(r["turn_rate_sign_changes"]) for r in rows]
    tvs = [float(r["turn_rate_total_variation"]) / DEG for r in rows]
    med = statistics.median(changes)
    out.append(
        f"Its command changed sign {min(changes)} to {max(changes)} times per encounter "
        f"(median {med:g}), a total variation of u of {min(tvs):.0f} to {max(tvs):.0f} deg/s."
    )
    if med > _CHATTER:
        worst = max(rows, key=lambda r: int(r["turn_rate_sign_changes"]))
        out.append(
            f"That is chattering, as the paper itself concedes: the most was "
            f"{int(worst['turn_rate_sign_changes'])} sign changes in {worst['scenario']}."
        )
        bad.append(f"its command chatters (median {med:g} sign changes per encounter)")
    else:
        good.append(f"its command is smooth (median {med:g} sign changes per encounter)")

    dts = [
        float(r["decision_time_median_us"]) for r in rows if _clean(r["decision_time_median_us"])
    ]
    if dts:
        out.append(
            f"A decision took {statistics.median(dts):.0f} µs (median over the scenarios of "
            "the per-step medians, on the machine that ran the study)."
        )

    for other in study.laws:
        if other == law:
            continue
        orow = {str(r["scenario"]): r for r in _law_rows(study, other)}
        oc = [int(orow[str(r["scenario"])]["turn_rate_sign_changes"]) for r in rows]
        olost = [
            s
            for s, r in orow.items()
            if _clean(r["min_separation_ratio"]) is not None
            and float(r["min_separation_ratio"]) < 1.0
        ]
        sentence = (
            f"For comparison, `{other}` changed sign {min(oc)} to {max(oc)} times "
            f"(median {statistics.median(oc):g}) and lost separation in "
            f"{_plural(len(olost), 'scenario', True)}"
        )
        opcts = [
            float(r["time_over_optimal_pct"])
            for r in orow.values()
            if _clean(r.get("time_over_optimal_pct")) is not None
        ]
        if opcts:
            sentence += f", {statistics.fmean(opcts):+.2f} % over the optimum on average"
        odts = [
            float(r["decision_time_median_us"])
            for r in orow.values()
            if _clean(r["decision_time_median_us"]) is not None
        ]
        if odts:
            sentence += f", {statistics.median(odts):.0f} µs per decision"
        out.append(sentence + ".")

    verdict = []
    if good:
        verdict.append(f"it does well in that {_names(good)}")
    if bad:
        verdict.append(f"it does badly in that {_names(bad)}")
    return " ".join(out) + "\n\n" + "In short, " + "; ".join(verdict) + "."


def _parameters(study: StudyResult) -> str:
    lines = [
        "| scenario | V | Rp | C | V/Rp | dt | goal | goal tolerance | time limit |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in study.cases:
        sc = c.scenario
        u = sc.display_units
        ul = _UNIT_LABEL[u]
        speed_txt = (
            f"{float(to_unit(sc.speed, 'kt')):.0f} kt"
            if u == "nmi"
            else f"{float(to_unit(sc.speed, f'{u}/s')):.0f} {ul}/s"
        )
        dt = study.dt_s if study.dt_s is not None else sc.dt
        goal = ", ".join(f"{float(to_unit(v, u)):.0f}" for v in sc.goal)
        lines.append(
            f"| {sc.name} | {speed_txt} | {_fmt_len(sc.safety_radius, u)} | "
            f"{sc.max_turn_rate:.3g} rad/s = {sc.max_turn_rate / DEG:.2f} deg/s | "
            f"{sc.speed / sc.safety_radius / DEG:.2f} deg/s | {dt:g} s | ({goal}) {ul} | "
            f"{_fmt_len(sc.goal_tolerance, u)} | {sc.max_time:g} s |"
        )
    lines += ["", "| scenario | intruder | motion | placement (as the scenario file writes it) |"]
    lines.append("|---|---|---|---|")
    for c in study.cases:
        for intr in c.scenario.intruders:
            spec = {k: v for k, v in intr.spec.items() if k not in ("name", "motion")}
            text = "; ".join(
                f"{k.replace('_', ' ')} "
                + (f"({', '.join(map(str, v))})" if isinstance(v, list | tuple) else str(v))
                for k, v in spec.items()
            )
            motion = intr.spec.get("motion", intr.motion.name)
            lines.append(f"| {c.scenario.name} | {intr.name} | {motion} | {text} |")
    return "\n".join(lines)


def render_report(
    study: StudyResult,
    figures: dict[str, list[Path]] | None = None,
    *,
    base: Path | None = None,
    command: str = "uavoid paper",
) -> str:
    """The text of report.md.

    Parameters
    ----------
    study : StudyResult
    figures : dict of scenario name to list of Path, optional
        The figures to show inline, linked relative to ``base``.
    base : Path, optional
        Directory of report.md (default: links as given).
    command : str
        The command line that produced the study, quoted in the report.
    """
    laws = ", ".join(f"`{x}`" for x in study.laws)
    parts = [
        "# The paper study",
        "",
        f"Generated by `{command}` (uavoid {__version__}). Each of the paper's simulation "
        f"cases is flown by {laws} in uavoid's simulator: a point mass at constant speed V "
        "with turn rate |u| <= C, the command held over each step dt, intruders that do not "
        "react. Lengths are in the scenarios' display unit.",
        "",
        "## Parameters",
        "",
        "The paper fixes the ownship's speed (337 ft/s, also the intruders'), the safety "
        "radius Rp = 6000 ft, the start (0, 0) and the goal (0, 60760 ft). **It does not give "
        "the turn-rate limit C, the time step, the goal tolerance, or the intruders' "
        "positions, headings, accelerations and the cosine wave's amplitude and period** (its "
        "figures are lost): those values are ours, chosen for this project and listed here.",
        "",
        _parameters(study),
        "",
        "## Results",
        "",
        results_table(study),
        "",
        "Columns: *over optimum* is 100 (arrival - optimum) / optimum; *min sep.* is the "
        "smallest distance to any intruder (centre to centre), bold when below Rp; *in "
        "violation* the time spent closer than Rp; *sign changes* and *total variation* "
        "(the sum of |u(k+1) - u(k)|) measure chattering; *decision median* is the median "
        "wall time of one guidance decision.",
        "",
    ]
    if not study.optimal_requested:
        parts += ["The minimum-time reference was not computed (`--no-optimal`).", ""]
    else:
        missing = [c for c in study.cases if not c.optimal.available]
        if study.optimal_note:
            parts += [f"Minimum-time reference: {study.optimal_note}.", ""]
        if missing:
            parts += ["The minimum time is missing for:", ""]
            parts += [f"- {c.scenario.name}: {c.optimal.note or 'not computed'}" for c in missing]
            parts += [""]
        have = [c for c in study.cases if c.optimal.available]
        if have:
            methods = _names(sorted({c.optimal.method for c in have}))
            parts += [
                f"The minimum-time reference ({methods}) is drawn black dashed in the "
                "encounter planes; it knows the intruders' whole future, which no law does.",
                "",
            ]
    text = assessment(study, "paper")
    if text:
        parts += ["## The faithful `paper` law: what it does well and badly", "", text, ""]
    if figures:
        parts += ["## Figures", ""]
        for c in study.cases:
            paths = figures.get(c.scenario.name, [])
            if not paths:
                continue
            parts += [f"### {c.scenario.name}", "", c.scenario.description, ""]
            for p in paths:
                rel = p.relative_to(base) if base is not None else p
                caption = p.stem.removeprefix(_slug(c.scenario.name) + "-").replace("-", " ")
                parts += [f"![{c.scenario.name}: {caption}]({rel.as_posix()})", ""]
    return "\n".join(parts).rstrip() + "\n"


def prepare_out_dir(out_dir: str | Path) -> Path:
    """Create ``out_dir`` and its ``figures/`` (as needed) and return it.

    Call it before a long study so that a bad directory fails at once.

    Raises
    ------
    InputError
        If the directory cannot be created (a file is in the way, permissions).
    """
    out = Path(out_dir)
    try:
        (out / "figures").mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(
            f"cannot create the directory: {err.strerror}", field="--out", value=str(out)
        ) from None
    return out


def write_study(
    study: StudyResult,
    out_dir: str | Path,
    *,
    command: str = "uavoid paper",
    progress: Callable[[str], None] | None = None,
) -> StudyFiles:
    """Write every artefact of the study into ``out_dir`` (created if missing).

    ``out_dir/figures/*.png``, ``summary.csv``, ``summary.json`` and ``report.md``.

    Raises
    ------
    InputError
        If the directory cannot be created.
    """
    out = prepare_out_dir(out_dir)
    fig_dir = out / "figures"
    figures = {}
    for case in study.cases:
        if progress:
            progress(f"figures of {case.scenario.name}")
        figures[case.scenario.name] = _case_figures(case, fig_dir)
    csv_path = write_summary_csv(study, out / "summary.csv")
    json_path = out / "summary.json"
    json_path.write_text(json.dumps(summary_document(study), indent=2) + "\n")
    report = out / "report.md"
    report.write_text(render_report(study, figures, base=out, command=command))
    return StudyFiles(
        out.resolve(),
        report.resolve(),
        csv_path.resolve(),
        json_path.resolve(),
        {k: [p.resolve() for p in v] for k, v in figures.items()},
    )
