"""Tests of uavoid.io.daa_config: DAIDALUS's own configuration files, read."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from uavoid.conflict.do365 import (
    DO_365B_NO_SUM,
    DWC_PHASE_I,
    DWC_PHASE_II,
    Alerter,
    AlertingLogic,
    CylinderVolume,
    WcvVolume,
)
from uavoid.conflict.sum import SumParameters
from uavoid.conflict.tcas import TCAS_II_RA, TCAS_II_TA, TcasVolume
from uavoid.errors import InputError
from uavoid.io.daa_config import read_daidalus_config
from uavoid.units import FT, NMI

CONFIGURATIONS = Path(__file__).resolve().parents[2] / "shared" / "daidalus" / "Configurations"


def test_do365b_no_sum_is_the_built_in_configuration() -> None:
    config = read_daidalus_config(CONFIGURATIONS / "DO_365B_no_SUM.conf")
    assert config == DO_365B_NO_SUM  # (every threshold to the bit)
    assert config.dmod == 0.66 * NMI and config.corrective_volume.tthr == 35.0


def test_do365a_no_sum_has_phase_i_and_ii() -> None:
    config = read_daidalus_config(CONFIGURATIONS / "DO_365A_no_SUM.conf")
    assert config.name == "DO_365A_no_SUM"
    assert config.alerters == (DWC_PHASE_I, DWC_PHASE_II)
    assert config.logic == AlertingLogic() and not config.ownship_centric


@pytest.mark.parametrize("name", ["Buffered_DWC_SC_228_nom_a", "Buffered_DWC_SC_228_nom_b"])
def test_buffered_configurations(name: str) -> None:
    config = read_daidalus_config(CONFIGURATIONS / f"{name}.conf")
    (alerter,) = config.alerters
    assert alerter.name == "Buffered_DWC_Phase_I"
    assert alerter.volumes[0] == WcvVolume(dthr=NMI, zthr=750.0 * FT, tthr=35.0, tcoa=20.0)
    assert alerter.alerting_times == (60.0, 60.0, 30.0)
    assert config.logic == AlertingLogic(m_of_n=(0, 0), hysteresis_time=0.0, persistence_time=0.0)
    assert config.ownship_centric and config.corrective_level == 2


@pytest.mark.parametrize(("name", "alerters"), [("DO_365A_SUM", 2), ("DO_365B_SUM", 3)])
def test_sum_configurations(name: str, alerters: int) -> None:
    config = read_daidalus_config(CONFIGURATIONS / f"{name}.conf")
    assert len(config.alerters) == alerters
    assert all(v.sum for a in config.alerters for v in a.volumes)
    assert config.alerters[0].name == "DWC_Phase_I_SUM"
    assert config.alerters[0].alerting_times == (50.0, 50.0, 25.0)
    # (the volumes are DWC_Phase_I's, but for SUM's widening)
    plain = tuple(replace(v, sum=False) for v in config.alerters[0].volumes)
    assert plain == DWC_PHASE_I.volumes
    assert config.sum_parameters == SumParameters()  # (DO_365B_SUM's z-scores)
    assert config.sum_parameters.h_vel_z_distance == 5.0 * NMI


def test_cd3d_is_a_cylinder() -> None:
    config = read_daidalus_config(CONFIGURATIONS / "CD3D.conf")
    cylinder = CylinderVolume(5.0 * NMI, 1000.0 * FT)
    assert config.alerters == (Alerter("CD3D", (cylinder,), (180.0,), ("NEAR",)),)
    # instantaneous bands (no turn rate, no bank angle), recovery out of 5 nmi, 1000 ft
    assert config.bands.turn_rate == 0.0 and config.bands.bank_angle == 0.0
    assert config.bands.min_horizontal_recovery == 5.0 * NMI
    assert config.logic == AlertingLogic(m_of_n=(0, 0), hysteresis_time=0.0, persistence_time=0.0)
    assert config.corrective_level == 1 and config.ownship_centric and not config.has_taumod


def test_tcas3d_is_tcas_ii_ta_and_ra() -> None:
    config = read_daidalus_config(CONFIGURATIONS / "TCAS3D.conf")
    (alerter,) = config.alerters
    assert alerter.name == "TCASII" and alerter.alerting_times == (0.0, 0.0)
    assert config.lookahead == 60.0 and config.corrective_level == 2 and not config.has_taumod
    for got, want in zip(alerter.volumes, (TCAS_II_TA, TCAS_II_RA), strict=True):
        assert isinstance(got, TcasVolume) and got.hmd_filter == want.hmd_filter
        for name in ("levels", "tau", "tcoa", "dmod", "zthr", "hmd"):
            # (the file's TA HMDs are 0.3 nmi and so on written in ft, to 10 digits)
            assert getattr(got, name) == pytest.approx(getattr(want, name), rel=1e-12, abs=1e-9)


def test_other_detectors_are_refused_naming_the_key(tmp_path: Path) -> None:
    key = "DWC_Phase_I_load_core_detection_det_1"
    path = _edited(tmp_path, **{key: "gov.nasa.larcfm.ACCoRD.WCV_TEP"})
    with pytest.raises(InputError) as err:
        read_daidalus_config(path)
    assert err.value.field == key and err.value.source == str(path)
    lines = path.read_text().splitlines()
    assert lines[err.value.line - 1].startswith(f"{key} = ")
    assert "only WCV_TAUMOD, WCV_TAUMOD_SUM, CDCylinder and TCAS3D volumes" in str(err.value)


def _edited(tmp_path: Path, base: str = "DO_365B_no_SUM", **changes: str | None) -> Path:
    """A configuration (``base``.conf) with keys set (or removed, None), written to tmp_path."""
    lines = []
    for line in (CONFIGURATIONS / f"{base}.conf").read_text().splitlines():
        key = line.split(" = ")[0]
        if key in changes:
            if changes[key] is not None:
                lines.append(f"{key} = {changes[key]}")
        else:
            lines.append(line)
    path = tmp_path / "edited.conf"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"lookahead_time": None}, "lookahead_time"),
        ({"lookahead_time": "3 [ft]"}, "lookahead_time"),
        ({"lookahead_time": "soon [s]"}, "lookahead_time"),
        ({"hysteresis_time": "-5.0 [s]"}, "hysteresis_time"),
        ({"alerting_m": "two"}, "alerting_m"),
        ({"alerting_m": "5"}, "alerting_m"),
        ({"dta_logic": "1"}, "dta_logic"),
        ({"corrective_region": "SOON"}, "corrective_region"),
        ({"ownship_centric_alerting": "maybe"}, "ownship_centric_alerting"),
        ({"DWC_Phase_II_det_2_WCV_ZTHR": None}, "DWC_Phase_II_det_2_WCV_ZTHR"),
        ({"DWC_Phase_I_det_3_WCV_DTHR": "0.66 [s]"}, "DWC_Phase_I_det_3_WCV_DTHR"),
        ({"DWC_Phase_I_alert_1_alerting_time": "nan [s]"}, "DWC_Phase_I_alert_1_alerting_time"),
        ({"alerters": "DWC_Phase_I,,DWC_Non_Coop"}, "alerters"),
        ({"alerters": "DWC_Phase_III"}, "DWC_Phase_III"),
        ({"h_pos_z_score": "-1.5"}, "h_pos_z_score"),
        ({"h_vel_z_distance": "5.0 [s]"}, "h_vel_z_distance"),
    ],
)
def test_bad_entries_name_their_key(tmp_path: Path, changes, field: str) -> None:
    with pytest.raises(InputError) as err:
        read_daidalus_config(_edited(tmp_path, **changes))
    assert err.value.field == field


@pytest.mark.parametrize(
    ("base", "changes", "field"),
    [
        ("CD3D", {"CD3D_det_1_H": None}, "CD3D_det_1_H"),
        ("CD3D", {"CD3D_det_1_D": "5.0 [s]"}, "CD3D_det_1_D"),
        ("CD3D", {"CD3D_det_1_D": "-5.0 [nmi]"}, "CD3D_det_1_D"),
        ("TCAS3D", {"TCASII_det_2_TCAS_HMD_8": None}, "TCASII_det_2_TCAS_HMD_8"),
        ("TCAS3D", {"TCASII_det_1_TCAS_TAU_3": "25 [ft]"}, "TCASII_det_1_TCAS_TAU_3"),
        ("TCAS3D", {"TCASII_det_1_TCAS_HMDFilter": "yes"}, "TCASII_det_1_TCAS_HMDFilter"),
        ("TCAS3D", {"TCASII_det_1_TCAS_level_3": "500 [ft]"}, "TCASII_det_1_TCAS_level_1"),
    ],
)
def test_bad_cylinders_and_tcas_tables_name_their_key(
    tmp_path: Path, base: str, changes, field: str
) -> None:
    with pytest.raises(InputError) as err:
        read_daidalus_config(_edited(tmp_path, base, **changes))
    assert err.value.field == field


def test_malformed_files(tmp_path: Path) -> None:
    path = tmp_path / "x.conf"
    path.write_text("# a comment\nlookahead_time 180\n")
    with pytest.raises(InputError, match="expected key = value") as err:
        read_daidalus_config(path)
    assert err.value.line == 2
    path.write_text("alerting_m = 2\nalerting_m = 3\n")
    with pytest.raises(InputError, match="given twice"):
        read_daidalus_config(path)
    with pytest.raises(InputError, match="cannot read"):
        read_daidalus_config(tmp_path / "missing.conf")
