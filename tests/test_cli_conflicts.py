"""Tests of ``uavoid conflicts``: replay of DAIDALUS's H1 encounter and error handling."""

from __future__ import annotations

from pathlib import Path

import pytest

from uavoid.cli import main

DAIDALUS = Path(__file__).resolve().parents[2] / "shared" / "daidalus"
H1 = DAIDALUS / "Scenarios" / "H1.daa"
GOLD = DAIDALUS / "gold" / "DaidalusqAlerting-no_sum.csv"
CONFIGURATIONS = DAIDALUS / "Configurations"


def _split(text: str) -> list[list[str]]:
    return [[cell.strip() for cell in line.split(",")] for line in text.splitlines()]


def test_replays_daidalus_h1(tmp_path: Path, capsys) -> None:
    """The whole of DAIDALUS's output for H1.daa: every column, every row, every byte."""
    out = tmp_path / "h1.csv"
    assert main(["conflicts", str(H1), "--csv", str(out)]) == 0
    assert "wrote 230 rows" in capsys.readouterr().out
    ours = out.read_text().splitlines()
    assert ours[0].startswith(" Time, Ownship, Traffic, Alerter, Alert Level, Time to Volume")
    assert ours[1] == (
        "[s],,,,, [s], [s], [s], [nmi], [ft], [knot], [fpm], [nmi], [ft], [s], [nmi], [s], [s]"
    )
    levels = [row[4] for row in _split("\n".join(ours[2:]))]
    # 2 from 112 s, 3 from 142 s to 205 s
    assert [levels.count(x) for x in "0123"] == [136, 0, 30, 64]
    assert out.read_bytes() == GOLD.read_bytes()


def test_replays_daidalus_h1_sum_with_its_sum_configuration(tmp_path: Path) -> None:
    """H1_SUM.daa under DO_365B_SUM.conf: DAIDALUS's gold output, every byte.

    Its volumes are widened by the sensor uncertainty the file states
    (uavoid.conflict.sum): the times to them are 0.5 to 1 s earlier than the
    plain volumes', and the corrective alert comes at 116 s.
    """
    out = tmp_path / "h1_sum.csv"
    conf = CONFIGURATIONS / "DO_365B_SUM.conf"
    path = DAIDALUS / "Scenarios" / "H1_SUM.daa"
    assert main(["conflicts", str(path), "--config", str(conf), "--csv", str(out)]) == 0
    assert out.read_bytes() == (DAIDALUS / "gold" / "DaidalusAlerting-sum.csv").read_bytes()


def test_a_negative_standard_deviation_is_refused(tmp_path: Path, capsys) -> None:
    lines = (DAIDALUS / "Scenarios" / "H1_SUM.daa").read_text().splitlines()
    row = next(i for i, line in enumerate(lines) if line.startswith("Intruder_1"))
    cells = lines[row].split(",")
    cells[9] = "-0.04"  # s_EW_std
    lines[row] = ",".join(cells)
    bad = tmp_path / "bad.daa"
    bad.write_text("\n".join(lines) + "\n")
    conf = CONFIGURATIONS / "DO_365B_SUM.conf"
    assert main(["conflicts", str(bad), "--config", str(conf)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{bad}:{row + 1}: s_EW_std = " in err
    assert "must be >= 0" in err
    # (a negative s_EN_std is no error: it is the signed root of a covariance)
    cells[9], cells[11] = "0.04", "-0.01"
    lines[row] = ",".join(cells)
    bad.write_text("\n".join(lines) + "\n")
    assert main(["conflicts", str(bad), "--config", str(conf), "--csv", "-"]) == 0
    capsys.readouterr()
    # (and one of 1e200 nmi: its square overflowed, with numpy's warnings)
    cells[9] = "1e200"
    lines[row] = ",".join(cells)
    bad.write_text("\n".join(lines) + "\n")
    assert main(["conflicts", str(bad), "--config", str(conf)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{bad}:{row + 1}: s_EW_std = " in err


def test_replays_daidalus_h1_sum_vertical_quantities_too(capsys) -> None:
    # (its intruder climbs at up to 25 fpm: VMD 33, 14.25 or 0 ft; TCOA 316.8 s and less)
    assert main(["conflicts", str(DAIDALUS / "Scenarios" / "H1_SUM.daa"), "--csv", "-"]) == 0
    ours = capsys.readouterr().out.splitlines()
    gold = (DAIDALUS / "gold" / "DaidalusAlerting-sum.csv").read_text().splitlines()
    assert len(ours) == len(gold) == 2 + 203
    # (but for the alert level and the times to the volumes of alert: DAIDALUS's, from its
    # SUM configuration, widen the volumes by the stated uncertainty; uavoid's are
    # DO_365B_no_SUM's)
    columns = (0, 1, 2, 3, *range(8, 18))
    assert [",".join(row.split(",")[k] for k in columns) for row in ours] == [
        ",".join(line.split(",")[k] for k in columns) for line in gold
    ]
    assert {"", "316.8", "158.4"} <= {row.split(",")[16].strip() for row in ours[2:]}


def test_table_to_stdout(capsys) -> None:
    assert main(["conflicts", str(H1)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 232
    assert lines[0].split()[:6] == ["Time", "Ownship", "Traffic", "Alerter", "Alert", "Level"]
    # (TCOA, undefined for level traffic, is blank)
    assert lines[2].split() == [
        "0.0", "Ownship", "Intruder", "1", "0", "165.268871", "165.268871", "165.268871",
        "44.554796", "0.0", "799.951467", "0.0", "4.55919", "0.0", "200.507739", "0.141336",
        "200.465758",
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
    assert changed[2][12] != first[12]  # HMD over 60 s
    assert float(changed[2][17]) < float(first[17])  # a larger DMOD is reached sooner
    assert changed[2][5] == "infty" != first[5]  # the volume is not entered within 60 s


def test_alerting_options(capsys) -> None:
    def levels(*options: str) -> list[int]:
        assert main(["conflicts", str(H1), "--csv", "-", *options]) == 0
        return [int(row[4]) for row in _split(capsys.readouterr().out)[2:]]

    times = [float(row[0]) for row in _split(GOLD.read_text())[2:]]
    default = levels()
    assert levels("--alerting-times", "55 s, 0.9167 min ,25", "--m-of-n", " 2, 4") == default
    first = {level: times[default.index(level)] for level in (2, 3)}
    assert first == {2: 112.0, 3: 142.0}
    # 1 of 1: each record's own level, a record sooner (54.07 s to the volume at 111 s)
    raw = levels("--m-of-n", "1,1")
    assert {level: times[raw.index(level)] for level in (2, 3)} == {2: 111.0, 3: 141.0}
    assert times[len(raw) - raw[::-1].index(3)] == 204.0  # dropped at once, not at 206 s
    # DAIDALUS's CD3D-style logic, no filter at all: the same raw levels
    assert levels("--m-of-n", "0,0", "--hysteresis-time", "0", "--persistence-time", "0") == raw
    # a long persistence holds the warning, raised at 142 s, to the end (229 s)
    held = levels("--persistence-time", "100s")
    assert held[: default.index(3)] == default[: default.index(3)]
    assert set(held[default.index(3) :]) == {3}
    later = levels("--alerting-times", "55s,30s,10s")  # level 1 alone from 112 s
    assert later[default.index(2)] == 1 and times[later.index(2)] > 112.0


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
        (["conflicts", str(H1), "--alerting-times", "55s,55s"], "expected 3 times"),
        (["conflicts", str(H1), "--alerting-times", "55s,55s,25ft"], "is not a time"),
        (["conflicts", str(H1), "--alerting-times", "55,55,-1"], "'-1': must be >= 0"),
        (["conflicts", str(H1), "--m-of-n", "2"], "--m-of-n = '2': expected two integers"),
        (["conflicts", str(H1), "--m-of-n", "2.5,4"], "expected two integers"),
        (["conflicts", str(H1), "--m-of-n", "5,4"], "expected 0 <= M <= N"),
        (["conflicts", str(H1), "--m-of-n", "2,1001"], "expected 0 <= M <= N <= 1000"),
        (["conflicts", str(H1), "--hysteresis-time", "5ft"], "--hysteresis-time"),
        (["conflicts", str(H1), "--persistence-time=-4s"], "--persistence-time"),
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


def _with_alerter(tmp_path: Path, alerter: str) -> tuple[Path, int]:
    """H0_0_120.xyz with its first intruder row's alerter set; (path, line number)."""
    text = (DAIDALUS / "Scenarios" / "H0_0_120.xyz").read_text().splitlines()
    header = next(i for i, line in enumerate(text) if line.startswith("NAME"))
    row = header + 3  # the first intruder row, alerter column 11
    cells = text[row].split(", ")
    assert cells[0] == "Intruder" and cells[10] == "1"
    cells[10] = alerter
    text[row] = ", ".join(cells)
    path = tmp_path / f"alerter{alerter}.xyz"
    path.write_text("\n".join(text) + "\n")
    return path, row + 1


def test_other_alerters_use_their_volumes(tmp_path: Path, capsys) -> None:
    """Traffic of alerter 2 (Phase II) and 3 (non-cooperative): DTHR 1500 and 2200 ft, TTHR 0."""
    assert main(["conflicts", str(DAIDALUS / "Scenarios" / "H0_0_120.xyz"), "--csv", "-"]) == 0
    plain = _split(capsys.readouterr().out)[2]
    for alerter, dthr in (("2", 1500.0), ("3", 2200.0)):
        path, _ = _with_alerter(tmp_path, alerter)
        assert main(["conflicts", str(path), "--csv", "-"]) == 0
        first = _split(capsys.readouterr().out)[2]
        assert first[3] == alerter and first[8:] == plain[8:]  # (the same geometry)
        # TTHR 0: the volume is the cylinder of DTHR, which a miss distance of 0.5 nmi
        # never enters, while Phase I's 0.66 nmi volume is entered in 64.25 s
        assert float(first[12]) * 1852.0 > dthr * 0.3048
        assert first[5:8] == ["infty"] * 3 and plain[5] == "64.252355"
    # an alerter the configuration does not have: one line naming the file's line
    path, line = _with_alerter(tmp_path, "4")
    assert main(["conflicts", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert f"{path}:{line}: alerter = 4.0: expected an alerter of DO_365B_no_SUM, 1 to 3" in err
    path, _ = _with_alerter(tmp_path, "3")
    assert main(["conflicts", str(path), "--config", str(CONFIGURATIONS / "DO_365A_no_SUM.conf")])
    assert "expected an alerter of DO_365A_no_SUM, 1 to 2" in capsys.readouterr().err


def test_daidalus_configuration_files(tmp_path: Path, capsys) -> None:
    # DO_365B_no_SUM.conf read: DAIDALUS's gold output again, byte for byte
    out = tmp_path / "h1.csv"
    conf = CONFIGURATIONS / "DO_365B_no_SUM.conf"
    assert main(["conflicts", str(H1), "--config", str(conf), "--csv", str(out)]) == 0
    assert out.read_bytes() == GOLD.read_bytes()
    capsys.readouterr()
    # the buffered well clear (1 nmi, TCOA 20 s; 60, 60, 30 s; no filter) alerts sooner
    buffered = CONFIGURATIONS / "Buffered_DWC_SC_228_nom_a.conf"
    assert main(["conflicts", str(H1), "--config", str(buffered), "--csv", "-"]) == 0
    rows = _split(capsys.readouterr().out)[2:]
    gold = _split(GOLD.read_text())[2:]
    first = [next(float(r[0]) for r in rr if r[4] == "2") for rr in (rows, gold)]
    assert first[0] < first[1] == 112.0
    assert float(rows[0][13]) == float(gold[0][13])  # (VMD: the same geometry)
    # an option replaces the configuration's value
    assert main(["conflicts", str(H1), "--config", str(conf), "--m-of-n", "1,1", "--csv", "-"]) == 0
    raw = [r[4] for r in _split(capsys.readouterr().out)[2:]]
    assert raw.index("2") == [r[4] for r in gold].index("2") - 1  # (a record sooner)
    assert main(["conflicts", str(H1), "--config", str(tmp_path / "none.conf")]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_cd3d_configuration(capsys) -> None:
    """DAIDALUS's CD3D.conf: one level (a 5 nmi, 1000 ft cylinder within 180 s), no TAUMOD."""
    cd3d = str(CONFIGURATIONS / "CD3D.conf")
    assert main(["conflicts", str(H1), "--config", cd3d, "--csv", "-"]) == 0
    lines = capsys.readouterr().out.splitlines()
    header = [cell.strip() for cell in lines[0].split(",")]
    assert header[4:7] == ["Alert Level", "Time to Volume of Alert(1)", "Horizontal Separation"]
    assert header[-1] == "Projected TCOA" and len(header) == 15
    assert lines[1] == "[s],,,,, [s], [nmi], [ft], [knot], [fpm], [nmi], [ft], [s], [nmi], [s]"
    # as DAIDALUS's, each row ends with ", " (its empty TAUMOD cell, without a header)
    assert all(line.endswith(", ") for line in lines[2:])
    rows = _split("\n".join(lines[2:]))
    gold = _split(GOLD.read_text())[2:]
    assert [r[6:15] for r in rows] == [g[8:17] for g in gold]  # (the same geometry)
    for row in rows:
        separation, level = float(row[6]), int(row[4])
        to_volume = float(row[5].replace("infty", "inf"))
        assert (to_volume == 0.0) == (separation < 5.0)  # (co-altitude: inside within 5 nmi)
        assert level == (to_volume <= 180.0)  # (one level, no M of N)
    assert rows[0][5] == "178.015365" and rows[-1][5] == "infty"  # (entered at 178 s; passed)
    # the table leaves the empty cell out; the options apply to the cylinder
    assert main(["conflicts", str(H1), "--config", cd3d]) == 0
    table = capsys.readouterr().out.splitlines()
    assert table[0].split()[-2:] == ["Projected", "TCOA"] and len(table) == len(lines)
    assert main(["conflicts", str(H1), "--config", cd3d, "--dmod", "6nmi", "--csv", "-"]) == 0
    wider = _split(capsys.readouterr().out)[2:]
    assert float(wider[0][5]) < float(rows[0][5])
    argv = ["conflicts", str(H1), "--config", cd3d, "--alerting-times", "100s", "--csv", "-"]
    assert main(argv) == 0
    assert int(_split(capsys.readouterr().out)[2][4]) == 0  # (178 s > 100 s)
    assert main(["conflicts", str(H1), "--config", cd3d, "--alerting-times", "55s,55s,25s"]) == 2
    assert "expected 1 time separated by commas" in capsys.readouterr().err


def test_tcas3d_configuration(tmp_path: Path, capsys) -> None:
    """DAIDALUS's TCAS3D.conf: TCAS II's TA (1) and RA (2) at 17000 ft (SL 6), now or not."""
    tcas = str(CONFIGURATIONS / "TCAS3D.conf")
    assert main(["conflicts", str(H1), "--config", tcas, "--csv", "-"]) == 0
    lines = capsys.readouterr().out.splitlines()
    header = [cell.strip() for cell in lines[0].split(",")]
    assert header[5:8] == [
        "Time to Volume of Alert(1)", "Time to Volume of Alert(2)", "Horizontal Separation",
    ]  # fmt: skip
    assert header[-1] == "Projected TCOA" and all(line.endswith(", ") for line in lines[2:])
    rows = _split("\n".join(lines[2:]))
    levels = [int(r[4]) for r in rows]
    # alerting times 0: the level is the highest whose thresholds are met now
    for row, level in zip(rows, levels, strict=True):
        now = [float(cell.replace("infty", "inf")) == 0.0 for cell in row[5:7]]
        assert level == (2 if now[1] else 1 if now[0] else 0)
    times = [float(r[0]) for r in rows]
    # a TA once the modified tau is 45 s (DMOD 1 nmi), an RA at 30 s (0.8 nmi; HMD 0.8 nmi,
    # the encounter passes at 0.14 nmi), both until the range leaves DMOD after 200 s
    assert [times[levels.index(x)] for x in (1, 2)] == [155.0, 170.0]
    assert times[len(levels) - levels[::-1].index(2) - 1] == 203.0
    assert times[len(levels) - levels[::-1].index(1) - 1] == 204.0
    assert float(rows[times.index(155.0)][6]) == pytest.approx(14.818, abs=1e-3)  # RA at 169.8 s
    figure = tmp_path / "tcas.png"  # (its levels named "level 1", "level 2")
    assert main(["conflicts", str(H1), "--config", tcas, "--plot", str(figure)]) == 0
    assert figure.stat().st_size > 10_000
    capsys.readouterr()
    # TCAS's thresholds are tables: --dmod and --tthr cannot replace them
    for option in ("--dmod", "--tthr"):
        assert main(["conflicts", str(H1), "--config", tcas, option, "1"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"{option} = '1'" in err


def test_summary_of_several_files(capsys) -> None:
    """--summary: one row per file and pair, H1.daa's figures read off DAIDALUS's gold file."""
    files = [str(H1), str(DAIDALUS / "Scenarios" / "C0_0_120.daa")]
    assert main(["conflicts", *files, "--summary", "--csv", "-"]) == 0
    lines = capsys.readouterr().out.splitlines()
    header = [cell.strip() for cell in lines[0].split(",")]
    rows = {r[0]: dict(zip(header, r, strict=True)) for r in _split("\n".join(lines[2:]))}
    assert set(rows) == {"H1.daa", "C0_0_120.daa"}
    h1 = rows["H1.daa"]
    gold = _split(GOLD.read_text())[2:]
    times = [float(r[0]) for r in gold]
    level = [int(r[4]) for r in gold]
    corrective = [float(r[6].replace("infty", "inf")) == 0.0 for r in gold]  # (alert 2's)
    first_violation = times[corrective.index(True)]
    assert h1["Records"] == "230" and h1["Highest Alert Level"] == str(max(level))
    assert float(h1["First Alert(2)"]) == times[next(i for i, x in enumerate(level) if x >= 2)]
    assert float(h1["First Alert(3)"]) == times[level.index(3)] == 142.0
    assert float(h1["First Violation"]) == first_violation == 165.0
    assert h1["Records in Violation"] == str(sum(corrective))
    assert float(h1["Alert Lead Time"]) == first_violation - 112.0
    separations = [float(r[8]) for r in gold]
    assert float(h1["Least Horizontal Separation"]) == min(separations)
    assert float(h1["Time of Least Separation"]) == times[separations.index(min(separations))]
    # the table, and the errors: several files without --summary, --plot with it
    assert main(["conflicts", *files, "--summary"]) == 0
    table = capsys.readouterr().out.splitlines()
    assert table[2].startswith("H1.daa        Ownship") and table[3].startswith("C0_0_120.daa")
    assert table[-1] == (
        "2 pairs, 2 in violation: alerted before 2 (lead median 54 s, least 53 s), late 0, missed 0"
    )
    # alerting times of 0: each level raised only once inside its volume, the corrective
    # one at 166 s, a second after the violation began (2 of 4): a late alert
    assert main(["conflicts", str(H1), "--summary", "--alerting-times", "0,0,0"]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == (
        "1 pair, 1 in violation: alerted before 0, late 1, missed 0"
    )
    assert main(["conflicts", *files]) == 2
    assert "add --summary" in capsys.readouterr().err
    assert main(["conflicts", str(H1), "--summary", "--plot", "x.png"]) == 2
    assert "--plot" in capsys.readouterr().err
