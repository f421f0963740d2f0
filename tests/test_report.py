"""The study's tables and report, from a synthetic study (no simulation)."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from uavoid.io.scenario_file import load_scenario
from uavoid.plot import Trace
from uavoid.study import CaseResult, OptimalReference, StudyResult, render_report, write_study
from uavoid.study.paper import METRIC_KEYS, time_over_optimal_pct
from uavoid.study.report import assessment, results_table, summary_document
from uavoid.units import DEG, FT


def _metrics(sid: str, law: str, **kw: Any) -> dict[str, Any]:
    m: dict[str, Any] = {
        "scenario": sid,
        "law": law,
        "arrived": True,
        "arrival_time_s": 185.0,
        "path_length_m": 185.0 * 337 * FT,
        "min_separation_m": 6100 * FT,
        "min_separation_ratio": 6100 / 6000,
        "time_in_violation_s": 0.0,
        "turn_rate_sign_changes": 2,
        "turn_rate_total_variation": 0.3,
        "decision_time_median_us": 40.0,
    }
    m.update(kw)
    return m


def _trace(law: str, sc: Any) -> Trace:
    t = np.linspace(0.0, 180.0, 50)
    pos = np.stack([np.zeros_like(t), 337 * FT * t], axis=1)
    intr = np.stack([sc.traffic.position(tt) for tt in t])  # (T, M, 2)
    return Trace(law, t, pos, intr, np.zeros_like(t))


@pytest.fixture(scope="module")
def study() -> StudyResult:
    head = load_scenario("paper-head-on")
    cos = load_scenario("paper-cosine")
    cases = (
        CaseResult(
            "paper-head-on",
            head,
            {"paper": _trace("paper", head), "near-optimal": _trace("near-optimal", head)},
            {
                "paper": _metrics(
                    "paper-head-on", "paper", turn_rate_sign_changes=412,
                    turn_rate_total_variation=80.0 * DEG * 100, arrival_time_s=190.0,
                ),
                "near-optimal": _metrics("paper-head-on", "near-optimal", arrival_time_s=186.0),
            },
            OptimalReference(184.0, np.array([[0.0, 0.0], [0.0, 18519.6]]), "numerical"),
        ),
        CaseResult(
            "paper-cosine",
            cos,
            {"paper": _trace("paper", cos), "near-optimal": _trace("near-optimal", cos)},
            {
                "paper": _metrics(
                    "paper-cosine", "paper", min_separation_m=5580 * FT,
                    min_separation_ratio=0.93, time_in_violation_s=2.5,
                    turn_rate_sign_changes=233,
                ),
                "near-optimal": _metrics("paper-cosine", "near-optimal"),
            },
            OptimalReference(None, note="no verified solution"),
        ),
    )  # fmt: skip
    return StudyResult(cases, ("paper", "near-optimal"), None, True)


def test_rows_add_the_optimum(study: StudyResult) -> None:
    rows = study.rows()
    assert len(rows) == 4
    assert list(rows[0]) == [*METRIC_KEYS, "optimal_time_s", "time_over_optimal_pct"]
    assert rows[0]["time_over_optimal_pct"] == pytest.approx(100 * 6 / 184)
    assert rows[2]["optimal_time_s"] is None and rows[2]["time_over_optimal_pct"] is None


def test_time_over_optimal() -> None:
    assert time_over_optimal_pct(200.0, 100.0, True) == pytest.approx(100.0)
    assert time_over_optimal_pct(200.0, 100.0, False) is None
    assert time_over_optimal_pct(None, 100.0, True) is None


def test_table(study: StudyResult) -> None:
    table = results_table(study)
    lines = table.splitlines()
    assert lines[0].startswith("| scenario | law | arrived |")
    assert "[ft]" in lines[0] and "over optimum" in lines[0]
    assert len(lines) == 2 + 4
    assert "+3.26 %" in table  # 100 * 6 / 184
    assert "**0.930**" in table  # a loss of separation is bold


def test_assessment_quotes_the_numbers(study: StudyResult) -> None:
    text = assessment(study, "paper")
    assert "233 to 412" in text  # sign changes, measured
    assert "0.930 Rp" in text and "paper-cosine" in text  # the loss of separation
    assert "+3.26 % over it" in text  # the time over the optimum
    assert "chatter" in text and "badly" in text
    assert "`near-optimal`" in text  # the comparison
    assert assessment(study, "no-such-law") == ""


def test_assessment_follows_the_numbers(study: StudyResult) -> None:
    """Another set of numbers gives another verdict, not a canned one."""
    smooth = StudyResult(
        tuple(
            CaseResult(c.scenario_id, c.scenario, c.traces,
                       {k: {**v, "turn_rate_sign_changes": 1, "min_separation_ratio": 1.01,
                            "time_in_violation_s": 0.0} for k, v in c.metrics.items()},
                       c.optimal)
            for c in study.cases
        ),
        study.laws, None, True,
    )  # fmt: skip
    text = assessment(smooth, "paper")
    assert "kept the safety radius" in text and "smooth" in text
    assert "chatter" not in text


def test_summary_json_is_strict(study: StudyResult) -> None:
    doc = summary_document(study)
    text = json.dumps(doc, allow_nan=False)
    assert json.loads(text)["optimal"]["scenarios"]["paper-cosine"]["optimal_time_s"] is None


def test_write_study(tmp_path: Path, study: StudyResult) -> None:
    files = write_study(study, tmp_path / "out")
    assert files.report.exists() and files.summary_csv.exists() and files.summary_json.exists()
    text = files.report.read_text()
    links = re.findall(r"\]\((figures/[^)]+\.png)\)", text)
    assert "figures/paper-cosine-intruder-acceleration.png" in links
    for link in links:
        assert (files.out_dir / link).stat().st_size > 1000
    assert "no verified solution" in text  # why the optimum is missing
    assert render_report(study).count("| paper-head-on | `paper` |") == 1


def test_grazes_are_told_apart_and_never_read_1000(study: StudyResult) -> None:
    graze = StudyResult(
        tuple(
            CaseResult(c.scenario_id, c.scenario, c.traces,
                       {k: {**v, "min_separation_ratio": 0.99962,
                            "min_separation_m": 0.99962 * 6000 * FT, "time_in_violation_s": 0.4}
                        for k, v in c.metrics.items()},
                       c.optimal)
            for c in study.cases
        ),
        study.laws, None, True,
    )  # fmt: skip
    text = assessment(graze, "paper")
    assert "only grazed" in text and "cut deep" not in text and "2.3 ft" in text
    table = results_table(graze)
    assert "**0.9996**" in table and "1.000" not in table
