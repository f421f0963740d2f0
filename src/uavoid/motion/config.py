"""Building one intruder's motion model from a scenario-file table: the unit edge.

A scenario file describes each intruder by a table such as::

    [[intruders]]
    name = "T1"
    motion = "turn"
    position = ["500 ft", "30380 ft"]     # east, north
    course = "38.35 deg"                  # clockwise from north
    speed = "337 ft/s"
    lateral_acceleration = "3.37 ft/s^2"  # positive = RIGHT turn

The scenario loader removes ``name`` and ``motion`` and calls
``MOTION_MODELS[motion].from_config(rest, field="intruders[2]", base_dir=...)``
(or :func:`uavoid.motion.base.motion_from_config`). This module holds what the
``from_config`` class methods share: key checking, quantity parsing, CSV tables
with a units row, and the translation of constructor errors into errors naming
the scenario key.

Kinds of keys (the values of a model's ``config_keys``): a dimension of
:mod:`uavoid.units` ("length", "speed", "angle", ...), ``"position"`` (a pair
``[east, north]`` of lengths) or ``"path"`` (a file name, relative to the
scenario file's folder).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator, Mapping, Set
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uavoid.errors import InputError, ScenarioError, UnitError
from uavoid.units import parse_quantity, unit_factor

__all__ = ["config_errors", "read_config", "read_csv_columns"]


def read_config(
    cfg: Mapping[str, Any],
    keys: Mapping[str, str],
    required: Set[str],
    *,
    field: str,
    base_dir: Path | None = None,
    defaults: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Check the keys of an intruder table and parse its values to SI.

    Parameters
    ----------
    cfg : mapping
        The intruder's table without ``name`` and ``motion``.
    keys : mapping of str to str
        Every allowed key and its kind (see the module docstring).
    required : set of str
        The keys that must be present; the others take ``defaults``.
    field : str
        Where the table is in the scenario ("intruders[2]"), prefixed to the
        key in error messages.
    base_dir : Path, optional
        Folder that relative ``"path"`` values are relative to (the scenario
        file's folder); the current directory if None.
    defaults : mapping, optional
        Values (as they would be written in the file) of optional keys.

    Returns
    -------
    dict
        Every key of ``keys`` that is present or has a default, in SI: a float,
        a ``(2,)`` array for a position, a :class:`~pathlib.Path` for a path.

    Raises
    ------
    ScenarioError
        For an unknown or a missing key, naming it.
    UnitError
        For a value that is not a quantity of the key's kind, naming the key.

    Examples
    --------
    >>> read_config({"speed": "10 m/s"}, {"speed": "speed"}, {"speed"}, field="intruders[0]")
    {'speed': 10.0}
    >>> read_config({"sped": 1}, {"speed": "speed"}, {"speed"}, field="intruders[0]")
    Traceback (most recent call last):
    ...
    uavoid.errors.ScenarioError: intruders[0].sped: unknown key (allowed: speed)
    """
    if not isinstance(cfg, Mapping):
        raise ScenarioError(f"expected a table, got {type(cfg).__name__}", field=field, value=cfg)
    for key in cfg:
        if key not in keys:
            allowed = ", ".join(sorted(keys))
            raise ScenarioError(f"unknown key (allowed: {allowed})", field=f"{field}.{key}")
    for key in sorted(required):
        if key not in cfg:
            raise ScenarioError("missing required key", field=f"{field}.{key}")
    values = dict(defaults or {})
    values.update(cfg)
    out: dict[str, Any] = {}
    for key, kind in keys.items():
        if key in values:
            out[key] = _parse(values[key], kind, field=f"{field}.{key}", base_dir=base_dir)
    return out


def _parse(value: Any, kind: str, *, field: str, base_dir: Path | None) -> Any:
    if kind == "position":
        if isinstance(value, str | bytes) or not hasattr(value, "__len__") or len(value) != 2:
            raise ScenarioError(
                "expected a pair [east, north] of lengths", field=field, value=value
            )
        return np.array(
            [parse_quantity(v, "length", field=f"{field}[{i}]") for i, v in enumerate(value)]
        )
    if kind == "path":
        if not isinstance(value, str | Path) or not str(value):
            raise ScenarioError("expected a file name", field=field, value=value)
        path = Path(value)
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
        return path
    return parse_quantity(value, kind, field=field)


def read_csv_columns(
    path: Path, columns: Mapping[str, str], *, field: str
) -> dict[str, NDArray[np.float64]]:
    """Read a CSV table with a header row and a units row, in SI.

    The file holds a header row naming exactly ``columns`` (any order), then a
    row of units in brackets (``[s],[ft/s^2]``; required, so that a file in
    feet is never read as metres), then one row of numbers per sample. Blank
    lines and lines starting with ``#`` are skipped.

    Parameters
    ----------
    path : Path
        The file.
    columns : mapping of str to str
        Column name -> dimension (a kind of :mod:`uavoid.units`).
    field : str
        The scenario key naming the file ("intruders[2].file"), for errors.

    Returns
    -------
    dict of str to ndarray
        Each column in SI, shape ``(m,)``.

    Raises
    ------
    ScenarioError
        If the file cannot be read, or a column, the units row or a number is
        missing or bad (with the file and line).
    UnitError
        For a unit that is unknown or of the wrong dimension.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as err:
        raise ScenarioError(f"cannot read the file: {err}", field=field, value=source) from None
    rows = [
        (number, row)
        for number, row in enumerate(csv.reader(text.splitlines()), start=1)
        if row and any(c.strip() for c in row) and not row[0].lstrip().startswith("#")
    ]
    if not rows:
        raise ScenarioError("the file is empty", field=field, value=source)
    line, header = rows[0]
    names = [c.strip() for c in header]
    for name in names:
        if name not in columns:
            expected = ", ".join(columns)
            raise ScenarioError(
                f"unknown column {name!r} (expected: {expected})",
                field=field,
                source=source,
                line=line,
            )
    for name in columns:
        if name not in names:
            raise ScenarioError(f"missing column {name!r}", field=field, source=source, line=line)
    if len(set(names)) != len(names):
        raise ScenarioError("repeated column name", field=field, source=source, line=line)
    if len(rows) < 2:
        raise ScenarioError(
            "missing the units row, e.g. [s],[ft/s^2]", field=field, source=source, line=line
        )
    line, units = rows[1]
    cells = [c.strip() for c in units]
    if len(cells) != len(names) or not all(c.startswith("[") and c.endswith("]") for c in cells):
        raise ScenarioError(
            "the second row must give each column's unit in brackets, e.g. [s],[ft]",
            field=field,
            source=source,
            line=line,
        )
    factors = []
    for name, unit in zip(names, cells, strict=True):
        try:
            factors.append(unit_factor(unit, columns[name]))
        except UnitError as err:
            raise UnitError(err.message, field=name, value=unit, source=source, line=line) from None
    data = np.empty((len(rows) - 2, len(names)))
    for i, (line, row) in enumerate(rows[2:]):
        if len(row) != len(names):
            raise ScenarioError(
                f"expected {len(names)} values, got {len(row)}",
                field=field,
                source=source,
                line=line,
            )
        for j, (name, cell) in enumerate(zip(names, row, strict=True)):
            try:
                number = float(cell)
            except ValueError:
                raise ScenarioError(
                    "not a number", field=name, value=cell.strip(), source=source, line=line
                ) from None
            if not math.isfinite(number):
                raise ScenarioError(
                    "must be finite", field=name, value=cell.strip(), source=source, line=line
                )
            data[i, j] = number * factors[j]
    return {name: data[:, j].copy() for j, name in enumerate(names)}


@contextmanager
def config_errors(
    cfg: Mapping[str, Any], *, field: str, rename: Mapping[str, str] | None = None
) -> Iterator[None]:
    """Turn a constructor's :class:`InputError` into a :class:`ScenarioError` naming the key.

    A constructor names its own argument (``speed``, ``heading``); in a
    scenario the field is ``{field}.{key}`` (``heading`` is the key
    ``course``; ``rename`` maps such names) and the value is the one written
    in the file. Errors that already name a scenario field pass unchanged.
    """
    try:
        yield
    except ScenarioError:
        raise
    except UnitError:
        raise
    except InputError as err:
        key = (rename or {}).get(err.field or "", err.field)
        if key is None:
            raise ScenarioError(err.message, field=field) from None
        extra: dict[str, Any] = {}
        if key in cfg:
            extra["value"] = cfg[key]
        elif err.has_value:
            extra["value"] = err.value
        raise ScenarioError(
            err.message, field=f"{field}.{key}", source=err.source, line=err.line, **extra
        ) from None
