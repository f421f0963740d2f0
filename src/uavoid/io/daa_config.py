"""Read a DAIDALUS configuration (``.conf``): its alerters and alerting logic.

DAIDALUS v2 writes and reads its parameters as ``key = value [unit]`` lines,
``#`` comments between them (``DO_365B_no_SUM.conf`` and the others shipped with
it). :func:`read_daidalus_config` keeps what uavoid computes and checks that the
rest does not change it:

- ``lookahead_time``; ``alerting_m``, ``alerting_n``, ``hysteresis_time`` and
  ``persistence_time`` (:class:`uavoid.conflict.do365.AlertingLogic`);
  ``corrective_region`` and ``ownship_centric_alerting``;
- ``alerters``, and for each alerter ``A`` and level ``i`` from 1 while
  ``A_alert_i_region`` is given: ``A_alert_i_alerting_time``, the detector
  ``A_alert_i_detector = D``, which must be loaded as
  ``A_load_core_detection_D = gov.nasa.larcfm.ACCoRD.WCV_TAUMOD`` or
  ``WCV_TAUMOD_SUM`` (the volume widened by the sensor uncertainty,
  :mod:`uavoid.conflict.sum`), with its ``A_D_WCV_DTHR``, ``_ZTHR``, ``_TTHR``
  and ``_TCOA``, as ``gov.nasa.larcfm.ACCoRD.CDCylinder`` (DAIDALUS's CD3D,
  :class:`uavoid.conflict.do365.CylinderVolume`), with its ``A_D_D`` and
  ``A_D_H``, or as ``gov.nasa.larcfm.ACCoRD.TCAS3D`` (a TCAS II table,
  :class:`uavoid.conflict.tcas.TcasVolume`), with its ``A_D_TCAS_HMDFilter``,
  ``A_D_TCAS_level_i`` (i from 1 while given) and, for each sensitivity level,
  ``A_D_TCAS_TAU_i``, ``_TCOA_i``, ``_DMOD_i``, ``_ZTHR_i`` and ``_HMD_i``;
- SUM's z-scores, ``h_pos_z_score``, ``h_vel_z_score_min``, ``h_vel_z_score_max``,
  ``h_vel_z_distance``, ``v_pos_z_score`` and ``v_vel_z_score``
  (:class:`uavoid.conflict.sum.SumParameters`).

Refused, one error naming the key: another detector, DAIDALUS's
terminal-area logic (``dta_logic`` other than 0), a missing key, a value or unit
that does not parse. Each alert level's ``_region`` is kept, and the parameters
of the horizontal direction bands (:class:`uavoid.conflict.do365.BandsParameters`,
:mod:`uavoid.conflict.bands`): ``turn_rate``, ``bank_angle``, ``step_hdir``,
``left_hdir``, ``right_hdir``, ``recovery_hdir``, ``min_horizontal_recovery``,
``min_vertical_recovery``, ``recovery_stability_time``, ``ca_bands``,
``ca_factor``, ``horizontal_nmac`` and ``vertical_nmac``, DO_365B_no_SUM's
where absent. The other bands (speed, vertical speed, altitude), their
hysteresis and early alerting are not read.
"""

from __future__ import annotations

import re
from pathlib import Path

from uavoid.conflict.do365 import (
    REGIONS,
    Alerter,
    AlertingLogic,
    BandsParameters,
    CylinderVolume,
    DaidalusConfig,
    Volume,
    WcvVolume,
)
from uavoid.conflict.sum import SumParameters
from uavoid.conflict.tcas import TcasVolume
from uavoid.errors import InputError, UnitError
from uavoid.units import parse_quantity

__all__ = ["REGIONS", "read_daidalus_config"]


_LINE = re.compile(r"^\s*([^=\s#][^=]*?)\s*=\s*(.*?)\s*$")
_VALUE = re.compile(r"^(.*?)\s*(?:\[([^\]]*)\])?$")
_WCV = {
    "gov.nasa.larcfm.ACCoRD.WCV_TAUMOD": False,
    "gov.nasa.larcfm.ACCoRD.WCV_TAUMOD_SUM": True,
}
"""The well-clear detectors read, and whether each is SUM's."""
_CYLINDER = "gov.nasa.larcfm.ACCoRD.CDCylinder"
_TCAS = "gov.nasa.larcfm.ACCoRD.TCAS3D"
_BANDS = {
    "turn_rate": ("turn_rate", "angular_rate"),
    "bank_angle": ("bank_angle", "angle"),
    "step": ("step_hdir", "angle"),
    "left": ("left_hdir", "angle"),
    "right": ("right_hdir", "angle"),
    "recovery": ("recovery_hdir", "boolean"),
    "min_horizontal_recovery": ("min_horizontal_recovery", "length"),
    "min_vertical_recovery": ("min_vertical_recovery", "length"),
    "recovery_stability_time": ("recovery_stability_time", "time"),
    "ca_bands": ("ca_bands", "boolean"),
    "ca_factor": ("ca_factor", "dimensionless"),
    "horizontal_nmac": ("horizontal_nmac", "length"),
    "vertical_nmac": ("vertical_nmac", "length"),
}
"""BandsParameters' fields: the key of each and its kind."""
_TCAS_THRESHOLDS = (("TAU", "time"), ("TCOA", "time"), ("DMOD", "length"), ("ZTHR", "length"),
                    ("HMD", "length"))  # fmt: skip
"""A TCAS table's keys (``_TCAS_TAU_i``, ...) and their kinds, in TcasVolume's order."""


def read_daidalus_config(path: str | Path) -> DaidalusConfig:
    """The alerters and alerting logic of a DAIDALUS ``.conf`` file.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    DaidalusConfig
        Named after the file's stem.

    Raises
    ------
    InputError
        Naming the file, the line and the key, for what the module docstring
        lists.

    Notes
    -----
    ``read_daidalus_config("DO_365B_no_SUM.conf")`` equals
    :data:`uavoid.conflict.do365.DO_365B_NO_SUM`, alerters ``DWC_Phase_I``,
    ``DWC_Phase_II`` and ``DWC_Non_Coop``; ``tests/test_daa_config.py`` reads
    every configuration in ``../shared/daidalus/Configurations``.
    """
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read: {exc}", source=source) from None
    entries: dict[str, tuple[str, str | None, int]] = {}
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        match = _LINE.match(line)
        if match is None:
            raise InputError("expected key = value [unit]", source=source, line=lineno)
        key, rest = match.groups()
        if key in entries:
            raise InputError("given twice", field=key, source=source, line=lineno)
        value, unit = _VALUE.match(rest).groups()  # type: ignore[union-attr]  # (always matches)
        entries[key] = (value, unit, lineno)
    return _Reader(entries, source, path.stem).config()


class _Reader:
    """Typed look-ups in a configuration's entries, each error naming key and line."""

    def __init__(self, entries: dict[str, tuple[str, str | None, int]], source: str, name: str):
        self.entries, self.source, self.name = entries, source, name

    def _entry(self, key: str) -> tuple[str, str | None, int | None]:
        if key not in self.entries:
            raise InputError("missing", field=key, source=self.source)
        return self.entries[key]

    def _error(self, message: str, key: str) -> InputError:
        value, _, line = self._entry(key)
        return InputError(message, field=key, value=value, source=self.source, line=line)

    def text(self, key: str) -> str:
        return self._entry(key)[0]

    def quantity(self, key: str, kind: str) -> float:
        value, unit, line = self._entry(key)
        try:
            number = parse_quantity(value if unit is None else f"{value} {unit}", kind, field=key)
        except (InputError, UnitError) as exc:
            raise InputError(
                exc.message, field=key, value=value, source=self.source, line=line
            ) from None
        if number < 0.0:
            raise self._error("must be >= 0", key)
        return number

    def integer(self, key: str) -> int:
        value = self.text(key)
        if not re.fullmatch(r"[+-]?\d+", value):
            raise self._error("expected an integer", key)
        return int(value)

    def boolean(self, key: str) -> bool:
        value = self.text(key).lower()
        if value not in ("true", "false"):
            raise self._error("expected true or false", key)
        return value == "true"

    def region(self, key: str) -> int:
        value = self.text(key).upper()
        if value not in REGIONS:
            raise self._error(f"expected one of {', '.join(REGIONS)}", key)
        return REGIONS.index(value)

    def sum_parameters(self) -> SumParameters:
        """The z-scores of SUM's errors (DO_365B_SUM's where the file gives none)."""
        default = SumParameters()
        values = {}
        for name in SumParameters.__dataclass_fields__:
            if name in self.entries:
                kind = "length" if name == "h_vel_z_distance" else "dimensionless"
                values[name] = self.quantity(name, kind)
            else:
                values[name] = getattr(default, name)
        return SumParameters(**values)

    def alerter(self, name: str, corrective: int) -> tuple[Alerter, int]:
        """The alerter and its corrective level (0 if none)."""
        volumes, times, regions = [], [], []
        level = 1
        while f"{name}_alert_{level}_region" in self.entries:
            prefix = f"{name}_alert_{level}"
            regions.append(self.region(f"{prefix}_region"))
            times.append(self.quantity(f"{prefix}_alerting_time", "time"))
            volumes.append(self.volume(name, self.text(f"{prefix}_detector")))
            level += 1
        if not volumes:
            raise InputError("no alert level (no _alert_1_region)", field=name, source=self.source)
        levels = [i for i, r in enumerate(regions, start=1) if r >= corrective]
        names = tuple(REGIONS[r] for r in regions)
        return Alerter(name, tuple(volumes), tuple(times), names), (levels[0] if levels else 0)

    def volume(self, alerter: str, detector: str) -> Volume:
        """The volume of an alerter's detector, from its class and thresholds."""
        load = f"{alerter}_load_core_detection_{detector}"
        kind = self.text(load)
        if kind == _CYLINDER:
            det = f"{alerter}_{detector}"
            return CylinderVolume(
                d=self.quantity(f"{det}_D", "length"), h=self.quantity(f"{det}_H", "length")
            )
        if kind == _TCAS:
            return self.tcas(f"{alerter}_{detector}_TCAS")
        if kind not in _WCV:
            raise self._error(
                "only WCV_TAUMOD, WCV_TAUMOD_SUM, CDCylinder and TCAS3D volumes are computed",
                load,
            )
        det = f"{alerter}_{detector}_WCV"
        return WcvVolume(
            dthr=self.quantity(f"{det}_DTHR", "length"),
            zthr=self.quantity(f"{det}_ZTHR", "length"),
            tthr=self.quantity(f"{det}_TTHR", "time"),
            tcoa=self.quantity(f"{det}_TCOA", "time"),
            sum=_WCV[kind],
        )

    def tcas(self, prefix: str) -> TcasVolume:
        """A TCAS3D detector's table: its levels, then each sensitivity level's thresholds."""
        levels: list[float] = []
        while f"{prefix}_level_{len(levels) + 1}" in self.entries:
            levels.append(self.quantity(f"{prefix}_level_{len(levels) + 1}", "length"))
        tau, tcoa, dmod, zthr, hmd = (
            tuple(self.quantity(f"{prefix}_{key}_{i}", kind) for i in range(1, len(levels) + 2))
            for key, kind in _TCAS_THRESHOLDS
        )
        hmd_filter = self.boolean(f"{prefix}_HMDFilter")
        try:
            return TcasVolume(tuple(levels), tau, tcoa, dmod, zthr, hmd, hmd_filter)
        except InputError as exc:  # (levels not increasing)
            raise self._error(exc.message, f"{prefix}_level_1") from None

    def bands(self) -> BandsParameters:
        """The direction bands' parameters (DO_365B_no_SUM's where the file gives none)."""
        default = BandsParameters()
        values: dict[str, float | bool] = {}
        for name, (key, kind) in _BANDS.items():
            if key not in self.entries:
                values[name] = getattr(default, name)
            elif kind == "boolean":
                values[name] = self.boolean(key)
            elif kind == "dimensionless":
                values[name] = float(self.quantity(key, kind))
            else:
                values[name] = self.quantity(key, kind)
        try:
            return BandsParameters(**values)  # type: ignore[arg-type]
        except InputError as exc:
            raise self._error(exc.message, _BANDS[exc.field or "step"][0]) from None

    def config(self) -> DaidalusConfig:
        if self.integer("dta_logic") != 0:
            raise self._error("DAIDALUS's terminal-area logic is not modelled", "dta_logic")
        corrective = self.region("corrective_region")
        names = [n.strip() for n in self.text("alerters").split(",")]
        if not all(names):
            raise self._error("expected names separated by commas", "alerters")
        alerters = [self.alerter(n, corrective) for n in names]
        if alerters[0][1] == 0:
            raise self._error(f"no level of {names[0]} is this region or more", "corrective_region")
        m, n = self.integer("alerting_m"), self.integer("alerting_n")
        try:
            logic = AlertingLogic(
                m_of_n=(m, n),
                hysteresis_time=self.quantity("hysteresis_time", "time"),
                persistence_time=self.quantity("persistence_time", "time"),
            )
        except InputError as exc:
            key = "alerting_m" if exc.field == "m_of_n" else exc.field
            raise self._error(exc.message, key or "alerting_m") from None
        return DaidalusConfig(
            name=self.name,
            alerters=tuple(a for a, _ in alerters),
            lookahead=self.quantity("lookahead_time", "time"),
            logic=logic,
            corrective_level=alerters[0][1],
            ownship_centric=self.boolean("ownship_centric_alerting"),
            sum_parameters=self.sum_parameters(),
            bands=self.bands(),
        )
