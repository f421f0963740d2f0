"""Tests of ``uavoid conflicts``: replay of DAIDALUS's H1 encounter and error handling."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from uavoid.cli import main

DAIDALUS = Path(__file__).resolve().parents[2] / "shared" / "daidalus"
H1 = DAIDALUS / "Scenarios" / "H1.daa"
GOLD = DAIDALUS / "gold" / "DaidalusqAlerting-no_sum.csv"
# gold columns: Time, Ownship, Traffic, (not Alerter, Alert Level) the Times to Volume of
# Alert (1) to (3), Horizontal and Vertical Separation, Horizontal and Vertical Closure
# Rate, Projected HMD, VMD, TCPA, DCPA, TCOA and TAUMOD (WCV*)
GOLD_COLUMNS = (0, 1, 2, *range(5, 18))


def _split(text: str) -> list[list[str]]:
    return [[cell.strip() for cell in line.split(",")] for line in text.splitlines()]


@pytest.fixture(scope="module")
def gold_lines() -> list[str]:
    return GOLD.read_text().splitlines()


def test_replays_daidalus_h1(tmp_path: Path, gold_lines: list[str], capsys) -> None:
    out = tmp_path / "h1.csv"
    assert main(["conflicts", str(H1), "--csv", str(out)]) == 0
    assert "wrote 230 rows" in capsys.readouterr().out
    ours = out.read_text().splitlines()
    gold = [line.split(",") for line in gold_lines]
    # names row and units row exactly as DAIDALUS writes them
    assert ours[0] == ",".join(gold[0][k] for k in GOLD_COLUMNS)
    assert ours[1] == ",".join(gold[1][k] for k in GOLD_COLUMNS)
    assert ours[0].startswith(" Time, Ownship, Traffic, Time to Volume of Alert(1)")
    assert ours[1] == (
        "[s],,, [s], [s], [s], [nmi], [ft], [knot], [fpm], [nmi], [ft], [s], [nmi], [s], [s]"
    )
    mine, want = _split("\n".join(ours[2:])), _split("\n".join(gold_lines[2:]))
    assert len(mine) == len(want) == 230
    for row, ref in zip(mine, want, strict=True):
        ref = [ref[k] for k in GOLD_COLUMNS]
        assert row[:3] == ref[:3]
        assert [c == "" for c in row] == [c == "" for c in ref]  # TCOA, TAUMOD empty alike
        got = np.array([float(c.replace("infty", "inf")) for c in row[3:] if c])
        exp = np.array([float(c.replace("infty", "inf")) for c in ref[3:] if c])
        np.testing.assert_allclose(got, exp, rtol=1e-5, atol=5.1e-7, err_msg=f"t = {row[0]}")
    # in fact every printed digit agrees
    assert ours[2:] == [
        ",".join(line.split(",")[k] for k in GOLD_COLUMNS) for line in gold_lines[2:]
    ]


def test_replays_daidalus_h1_sum_vertical_quantities_too(capsys) -> None:
    # (its intruder climbs at up to 25 fpm: VMD 33, 14.25 or 0 ft; TCOA 316.8 s and less)
    assert main(["conflicts", str(DAIDALUS / "Scenarios" / "H1_SUM.daa"), "--csv", "-"]) == 0
    ours = capsys.readouterr().out.splitlines()
    gold = (DAIDALUS / "gold" / "DaidalusAlerting-sum.csv").read_text().splitlines()
    assert len(ours) == len(gold) == 2 + 203
    # (but for the times to the volumes of alert: DAIDALUS's, from its SUM configuration,
    # widen the volumes by the stated uncertainty; uavoid's are DO_365B_no_SUM's)
    geometry = [",".join(row.split(",")[:3] + row.split(",")[6:]) for row in ours]
    columns = (0, 1, 2, *range(8, 18))
    assert geometry == [",".join(line.split(",")[k] for k in columns) for line in gold]
    assert {"", "316.8", "158.4"} <= {row.split(",")[14].strip() for row in ours[2:]}


def test_table_to_stdout(capsys) -> None:
    assert main(["conflicts", str(H1)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 232
    assert lines[0].split()[:3] == ["Time", "Ownship", "Traffic"]
    # (TCOA, undefined for level traffic, is blank)
    assert lines[2].split() == [
        "0.0", "Ownship", "Intruder", "165.268871", "165.268871", "165.268871", "44.554796",
        "0.0", "799.951467", "0.0", "4.55919", "0.0", "200.507739", "0.141336", "200.465758",
    ]  # fmt: skip


def test_csv_to_stdout_and_units_on_options(capsys) -> None:
    assert main(["conflicts", str(H1), "--csv", "-"]) == 0
    default = capsys.readouterr().out
    argv = ["conflicts", str(H1), "--csv", "-", "--dmod", "0.66 nmi", "--lookahead", "3 min"]
    assert main(argv) == 0
    assert capsys.readouterr().out == default
    assert (
        main(["conflicts", str(H1), "--csv", "-", "--dmod", "1222.32", "--lookahead", "180"]) == 0
    )
    assert capsys.readouterr().out == default  # bare numbers are SI
    assert main(["conflicts", str(H1), "--csv", "-", "--dmod", "1nmi", "--lookahead", "60s"]) == 0
    changed = _split(capsys.readouterr().out)
    first = _split(default)[2]
    assert changed[2][10] != first[10]  # HMD over 60 s
    assert float(changed[2][15]) < float(first[15])  # a larger DMOD is reached sooner
    assert changed[2][3] == "infty" != first[3]  # the volume is not entered within 60 s


def test_plot(tmp_path: Path, capsys) -> None:
    from PIL import Image

    out = tmp_path / "c1.png"
    argv = ["conflicts", str(DAIDALUS / "Scenarios" / "C1_0_120.daa"), "--plot", str(out)]
    assert main([*argv, "--csv", str(tmp_path / "c1.csv")]) == 0
    assert "wrote 121 rows" in capsys.readouterr().out
    with Image.open(out) as img:
        assert img.size[0] > 1000 and img.size[1] > 500


def test_xyz_file(capsys) -> None:
    assert main(["conflicts", str(DAIDALUS / "Scenarios" / "H0_0_120.xyz"), "--csv", "-"]) == 0
    rows = _split(capsys.readouterr().out)
    assert len(rows) == 2 + 121 and rows[2][:3] == ["0.0", "Ownship", "Intruder"]


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["conflicts", "MISSING.daa"], "cannot read"),
        (["conflicts", str(H1), "--dmod", "3 s"], "--dmod = '3 s': unit 's' is not a length"),
        (["conflicts", str(H1), "--dmod", "1e300"], "--dmod = '1e300': must be at most"),
        (["conflicts", str(H1), "--lookahead=-1s"], "--lookahead"),
        (["conflicts", str(H1), "--lookahead", "soon"], "--lookahead"),
        (["conflicts", str(H1), "--csv", "/nonexistent-dir/x.csv"], "--csv"),
        (["conflicts", str(H1), "--plot", "x.xyz"], "--plot = 'x.xyz'"),
        (["conflicts", str(H1), "--plot", "/nonexistent-dir/x.png"], "no such directory"),
        (["conflicts", str(H1), "--plot", "x.png", "--tthr", "3 ft"], "--tthr"),
    ],
)
def test_errors_are_one_line_and_exit_2(argv: list[str], needle: str, capsys) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("uavoid conflicts: error:") and needle in err


def test_malformed_file(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.daa"
    bad.write_text("NAME lat lon alt vx vy vz time\nown 33.8 -117.0 17000 0 200 0 0\nx 1 2\n")
    assert main(["conflicts", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{bad}:3:" in err and "expected 8 values" in err
