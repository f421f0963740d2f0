"""Scenario files: one encounter per TOML file, with units on every quantity.

A scenario file looks like this (a bare number is SI: m, s, rad, m/s...)::

    name = "paper-static-single"
    description = "..."
    display_units = "ft"            # m | ft | nmi, for plots and reports (default m)
    [simulation]
    dt = "0.1 s"
    max_time = "600 s"
    [ownship]
    position = ["0 ft", "0 ft"]     # east, north
    course = "0 deg"                # clockwise from north
    speed = "337 ft/s"
    max_turn_rate = "0.1 rad/s"
    goal = ["0 ft", "60760 ft"]
    goal_tolerance = "100 ft"
    [separation]
    radius = "6000 ft"
    [[intruders]]
    name = "obstacle"               # optional, default "intruder-<k+1>"
    motion = "static"               # a name of uavoid.motion.MOTION_MODELS
    position = ["500 ft", "30380 ft"]

Each ``[[intruders]]`` table is, apart from ``name`` and ``motion``, read by
the motion model's own ``from_config`` (see :mod:`uavoid.motion.base`):
``static`` takes ``position``; ``straight`` ``position, course, speed``;
``turn`` also ``lateral_acceleration`` (positive = right turn); the other
models document their keys. A relative ``file`` is read from the scenario
file's folder.

Errors
------
Every problem raises :class:`~uavoid.errors.ScenarioError` naming the file,
the line where it can be found, the key as a dotted path (``ownship.speed``,
``intruders[1].course``: intruder tables are counted from 0, in file order,
like ``Scenario.intruders``) and the value as written. This covers TOML
syntax errors (with the parser's line), unknown keys, missing keys (every key
is required except ``description``, ``display_units``, ``intruders`` and an
intruder's ``name``), values of the wrong type or unit, and the checks of
:class:`~uavoid.scenario.Scenario` (non-positive ``dt``, ``max_time``,
``speed``, ``max_turn_rate``, ``goal_tolerance`` or ``radius``; ``dt >
max_time`` or more than ``MAX_STEPS`` (1e7) steps; a coordinate, ``radius`` or
``goal_tolerance`` beyond ``MAX_LENGTH`` (1e8 m), or a speed beyond
``MAX_SPEED`` (1e4 m/s); unknown ``display_units``; unknown ``motion``; a goal
within the goal tolerance of the start; an ownship starting inside an
intruder's protected circle; a goal inside a static intruder's protected
circle).

Content and hashing
-------------------
``Scenario.content`` is the parsed TOML, so comments and white space do not
change :meth:`~uavoid.scenario.Scenario.content_hash` and every value does.
Files an intruder refers to are hashed too: ``content["_file_sha256"]`` maps
the key (``"intruders[0].file"``) to the SHA-256 of the file's bytes, so
editing a track file changes the hash.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import re
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from uavoid.angles import course_to_heading, heading_to_course
from uavoid.errors import InputError, ScenarioError
from uavoid.io.daa import is_daa_file
from uavoid.motion.base import MOTION_MODELS, Static, Straight, Turn, motion_from_config
from uavoid.motion.config import read_config
from uavoid.motion.cosine import CosineTurn
from uavoid.scenario import Intruder, Scenario
from uavoid.units import DEG

__all__ = [
    "BUILTIN_VERSION",
    "builtin_ids",
    "builtin_path",
    "load_scenario",
    "load_scenario_text",
    "scenario_to_toml",
]

BUILTIN_VERSION = 1
"""Version of the built-in scenarios: ``"paper-head-on-v1"`` is ``"paper-head-on"``."""

FILE_HASH_KEY = "_file_sha256"
"""Key of :attr:`Scenario.content` that holds the hashes of the files intruders read."""

_TOP_KEYS = ("name", "description", "display_units", "simulation", "ownship", "separation",
             "intruders")  # fmt: skip
_SIMULATION_KEYS = {"dt": "time", "max_time": "time"}
_OWNSHIP_KEYS = {
    "position": "position",
    "course": "angle",
    "speed": "speed",
    "max_turn_rate": "angular_rate",
    "goal": "position",
    "goal_tolerance": "length",
}
_SEPARATION_KEYS = {"radius": "length"}

# Scenario attribute -> file key, to name the file's key in Scenario's own errors
_ATTRIBUTE_KEYS = {
    "name": "name",
    "display_units": "display_units",
    "dt": "simulation.dt",
    "max_time": "simulation.max_time",
    "position": "ownship.position",
    "heading": "ownship.course",
    "speed": "ownship.speed",
    "max_turn_rate": "ownship.max_turn_rate",
    "goal": "ownship.goal",
    "goal_tolerance": "ownship.goal_tolerance",
    "safety_radius": "separation.radius",
}


# --------------------------------------------------------------------------- built-ins


def _builtin_dir() -> Path:
    return Path(str(resources.files("uavoid.scenarios")))


def builtin_ids() -> list[str]:
    """Ids of the built-in scenarios: the paper's first, in the paper's order.

    Examples
    --------
    >>> builtin_ids()[:2]
    ['paper-static-single', 'paper-static-multi']
    """
    from uavoid.scenarios import PAPER_SCENARIOS

    found = sorted(p.stem for p in _builtin_dir().glob("*.toml"))
    return [i for i in PAPER_SCENARIOS if i in found] + [
        i for i in found if i not in PAPER_SCENARIOS
    ]


def _builtin_id(name: str) -> str | None:
    ids = builtin_ids()
    if name in ids:
        return name
    suffix = f"-v{BUILTIN_VERSION}"
    if name.endswith(suffix) and name[: -len(suffix)] in ids:
        return name[: -len(suffix)]
    return None


def builtin_path(scenario_id: str) -> Path:
    """The TOML file of a built-in scenario.

    Raises
    ------
    ScenarioError
        If ``scenario_id`` is not a built-in id (the message lists them).
    """
    found = _builtin_id(scenario_id)
    if found is None:
        raise ScenarioError(
            f"not a built-in scenario (built-ins: {', '.join(builtin_ids())})",
            field="scenario",
            value=scenario_id,
        )
    return _builtin_dir() / f"{found}.toml"


# --------------------------------------------------------------------------- loading


def load_scenario(path_or_id: str | os.PathLike[str]) -> Scenario:
    """Read a scenario from a built-in id or a TOML file.

    Parameters
    ----------
    path_or_id : str or path
        A built-in id (:func:`builtin_ids`, optionally with ``-v1``), an
        encounter of the random suite by the name ``uavoid compare`` prints
        (``random-s<seed>-<index>``, as :func:`uavoid.suite.random_suite` with its
        default parameters makes it, index at most 99,999; a file of that name is
        read instead), or the path of a scenario file: TOML, or a DAIDALUS
        ``.daa``/``.xyz`` encounter file by its suffix
        (:func:`uavoid.io.daa_scenario.load_daa`, its defaults). A string that is
        a built-in id is the built-in, even if a file of that name exists.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        If the file cannot be read or is not a valid scenario (see the module
        docstring).
    DaaFormatError
        If a ``.daa``/``.xyz`` file is not a valid encounter file.

    Examples
    --------
    >>> s = load_scenario("paper-head-on")
    >>> round(s.speed / 0.3048, 9), len(s.intruders), s.intruders[0].motion.name
    (337.0, 1, 'straight')
    """
    if not isinstance(path_or_id, str | os.PathLike):
        raise ScenarioError(
            "expected a scenario id or a file path", field="scenario", value=path_or_id
        )
    if isinstance(path_or_id, str) and _builtin_id(path_or_id) is not None:
        path = builtin_path(path_or_id)
    elif isinstance(path_or_id, str) and (suite_id := _SUITE_ID.fullmatch(path_or_id)):
        if not Path(path_or_id).exists():
            from uavoid.suite import random_suite  # (it builds on this module)

            seed, index = int(suite_id[1]), int(suite_id[2])
            if index > _MAX_SUITE_INDEX:
                # (encounter k is drawn after the k before it, about a millisecond each)
                raise ScenarioError(
                    f"a random-suite encounter's index is at most {_MAX_SUITE_INDEX:,}",
                    field="scenario",
                    value=path_or_id,
                )
            return random_suite(index + 1, seed=seed)[index]
        path = Path(path_or_id)
    else:
        path = Path(path_or_id)
    if is_daa_file(path):
        from uavoid.io.daa_scenario import load_daa  # (it builds on this module's package)

        return load_daa(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(
            f"no such file and not a built-in scenario (built-ins: {', '.join(builtin_ids())}; "
            "or a random-suite encounter, random-s<seed>-<index>)",
            field="scenario",
            value=str(path_or_id),
        ) from None
    except (OSError, UnicodeDecodeError) as err:
        raise ScenarioError(
            f"cannot read the file: {err}", field="scenario", value=str(path)
        ) from None
    return load_scenario_text(text, source=str(path), base_dir=path.parent)


def load_scenario_text(
    text: str, *, source: str = "<string>", base_dir: str | os.PathLike[str] | None = None
) -> Scenario:
    """Read a scenario from the text of a TOML file.

    Parameters
    ----------
    text : str
        The TOML text.
    source : str
        Where the text came from, for error messages and ``Scenario.source``.
    base_dir : path, optional
        Folder that relative file names of intruders are read from; the
        current directory if None.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioError
        Naming ``source``, the line, the key and the value (module docstring).

    Examples
    --------
    >>> text = '''
    ... name = "demo"
    ... [simulation]
    ... dt = "1 s"
    ... max_time = "100 s"
    ... [ownship]
    ... position = [0, 0]
    ... course = "90 deg"
    ... speed = "10 m/s"
    ... max_turn_rate = "3 deg/s"
    ... goal = ["500 m", 0]
    ... goal_tolerance = "1 m"
    ... [separation]
    ... radius = "50 m"
    ... '''
    >>> s = load_scenario_text(text)
    >>> s.heading, s.intruders
    (0.0, ())
    >>> load_scenario_text(text.replace('"10 m/s"', '"-10 m/s"'), source="demo.toml")
    Traceback (most recent call last):
    ...
    uavoid.errors.ScenarioError: demo.toml:9: ownship.speed = '-10 m/s': must be finite and positive
    """
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        message = str(err)
        match = re.search(r"\(at line (\d+), column \d+\)", message)
        line = int(match.group(1)) if match else None
        if line is None and "end of document" in message:
            line = max(1, text.count("\n") + 1)
        message = re.sub(r"\s*\(at (line \d+, column \d+|end of document)\)", "", message)
        raise ScenarioError(f"TOML syntax error: {message}", source=source, line=line) from None
    base = Path(base_dir) if base_dir is not None else None
    try:
        return _build(doc, source=source, base_dir=base)
    except InputError as err:
        raise _locate(err, doc, text, source) from err


def _build(doc: dict[str, Any], *, source: str, base_dir: Path | None) -> Scenario:
    for key in doc:
        if key not in _TOP_KEYS:
            raise ScenarioError(
                f"unknown key (allowed: {', '.join(_TOP_KEYS)})", field=key, value=doc[key]
            )
    for key in ("name", "simulation", "ownship", "separation"):
        if key not in doc:
            raise ScenarioError("missing required key", field=key)
    for key in ("name", "description", "display_units"):
        if key in doc and not isinstance(doc[key], str):
            raise ScenarioError("must be a string", field=key, value=doc[key])
    sim = read_config(
        doc["simulation"], _SIMULATION_KEYS, set(_SIMULATION_KEYS), field="simulation"
    )
    own = read_config(doc["ownship"], _OWNSHIP_KEYS, set(_OWNSHIP_KEYS), field="ownship")
    sep = read_config(doc["separation"], _SEPARATION_KEYS, set(_SEPARATION_KEYS),
                      field="separation")  # fmt: skip
    tables = doc.get("intruders", [])
    if not isinstance(tables, list):
        raise ScenarioError(
            "expected an array of tables, written [[intruders]]", field="intruders", value=tables
        )
    content = copy.deepcopy(doc)
    hashes: dict[str, str] = {}
    intruders = [
        _intruder(k, table, base_dir=base_dir, hashes=hashes) for k, table in enumerate(tables)
    ]
    if hashes:
        content[FILE_HASH_KEY] = hashes
    return Scenario(
        name=doc["name"],
        description=doc.get("description", ""),
        display_units=doc.get("display_units", "m"),
        dt=sim["dt"],
        max_time=sim["max_time"],
        position=own["position"],
        heading=float(course_to_heading(own["course"])),
        speed=own["speed"],
        max_turn_rate=own["max_turn_rate"],
        goal=own["goal"],
        goal_tolerance=own["goal_tolerance"],
        safety_radius=sep["radius"],
        intruders=tuple(intruders),
        source=source,
        content=content,
    )


def _intruder(k: int, table: Any, *, base_dir: Path | None, hashes: dict[str, str]) -> Intruder:
    field = f"intruders[{k}]"
    if not isinstance(table, dict):
        raise ScenarioError("expected a table", field=field, value=table)
    rest = dict(table)
    name = rest.pop("name", f"intruder-{k + 1}")
    if not isinstance(name, str) or not name.strip():
        raise ScenarioError("must be a non-empty string", field=f"{field}.name", value=name)
    if "motion" not in rest:
        known = ", ".join(sorted(MOTION_MODELS))
        raise ScenarioError(f"missing required key (one of: {known})", field=f"{field}.motion")
    motion = rest.pop("motion")
    if not isinstance(motion, str):
        raise ScenarioError("must be a string", field=f"{field}.motion", value=motion)
    model = motion_from_config(motion, rest, field=field, base_dir=base_dir)
    keys: Mapping[str, str] = getattr(MOTION_MODELS[motion], "config_keys", {})
    for key, kind in keys.items():
        if kind == "path" and key in rest:
            path = Path(str(rest[key]))
            if not path.is_absolute() and base_dir is not None:
                path = base_dir / path
            try:
                hashes[f"{field}.{key}"] = hashlib.sha256(path.read_bytes()).hexdigest()
            except OSError as err:
                raise ScenarioError(
                    f"cannot read the file: {err}", field=f"{field}.{key}", value=rest[key]
                ) from None
    return Intruder(name=name, motion=model, spec=copy.deepcopy(table))


# --------------------------------------------------------------------------- error location

_SUITE_ID = re.compile(r"random-s(\d+)-(\d+)")
_MAX_SUITE_INDEX = 99_999
_PATH_TOKEN = re.compile(r"([^.\[\]]+)(?:\[(\d+)\])?")


def _split(field: str) -> list[tuple[str, int | None]]:
    """``"intruders[1].course"`` -> ``[("intruders", 1), ("course", None)]``."""
    out: list[tuple[str, int | None]] = []
    for part in field.split("."):
        match = _PATH_TOKEN.fullmatch(part)
        if match is None:
            return []
        out.append((match.group(1), int(match.group(2)) if match.group(2) else None))
    return out


_MISSING = object()


def _lookup(doc: Any, parts: list[tuple[str, int | None]]) -> Any:
    """The value at a dotted path of the parsed TOML, or ``_MISSING``."""
    node = doc
    for name, index in parts:
        if not isinstance(node, dict) or name not in node:
            return _MISSING
        node = node[name]
        if index is not None:
            if not isinstance(node, list) or index >= len(node):
                return _MISSING
            node = node[index]
    return node


_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-\"' ]+?)\s*\]\]?")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-]+(?:\s*\.\s*[A-Za-z0-9_\-]+)*)\s*=")


def _find_line(text: str, parts: list[tuple[str, int | None]]) -> int | None:
    """The 1-based line of a dotted path in TOML text (best effort), or None.

    The line of the key if it is written, else of its table's header.
    """
    if not parts:
        return None
    table_names = {"simulation", "ownship", "separation", "intruders"}
    if parts[0][0] in table_names:
        table, index = parts[0]
        key = parts[1][0] if len(parts) > 1 else None
    else:
        table, index, key = None, None, parts[0][0]
    current: str | None = None
    counts: dict[str, int] = {}
    current_index: int | None = None
    header_line: int | None = None
    for number, line in enumerate(text.splitlines(), start=1):
        header = _HEADER.match(line)
        if header is not None:
            current = header.group(2).strip().strip("\"'")
            if header.group(1) == "[[":
                current_index = counts.get(current, 0)
                counts[current] = current_index + 1
            else:
                current_index = None
            if current == table and (index is None or index == current_index):
                header_line = number
            continue
        match = _KEY.match(line)
        if match is None or key is None:
            continue
        written = re.sub(r"\s+", "", match.group(1))
        if table is None and current is None and written == key:
            return number
        if (
            table is not None
            and current == table
            and (index is None or index == current_index)
            and written == key
        ):
            return number
        if table is not None and current is None and written == f"{table}.{key}":
            return number
    return header_line


def _locate(err: InputError, doc: dict[str, Any], text: str, source: str) -> ScenarioError:
    """A ScenarioError naming the file key, its value as written, the source and line."""
    field = err.field
    if field is not None and field in _ATTRIBUTE_KEYS:
        field = _ATTRIBUTE_KEYS[field]
    parts = _split(field) if field is not None else []
    extra: dict[str, Any] = {}
    written = _lookup(doc, parts) if parts else _MISSING
    # the value as written in the file where the field names one, else the error's own
    if written is not _MISSING and not isinstance(written, dict):
        extra["value"] = written
    elif err.has_value:
        extra["value"] = err.value
    if err.source is not None and err.source != source:
        # an error inside a file the scenario refers to (a track CSV): keep its place
        return ScenarioError(
            f"{err.message} (read for scenario {source})",
            field=field,
            source=err.source,
            line=err.line,
            **extra,
        )
    line = err.line if err.source == source else _find_line(text, parts)
    return ScenarioError(err.message, field=field, source=source, line=line, **extra)


# --------------------------------------------------------------------------- writing


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        number = float(value)
        if math.isnan(number):
            return "nan"
        if math.isinf(number):
            return "inf" if number > 0 else "-inf"
        return repr(number)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list | tuple | np.ndarray):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, Mapping):
        inner = ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items())
        return "{" + inner + "}"
    raise ScenarioError("cannot be written to TOML", field="content", value=type(value).__name__)


def _toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_\-]+", key) else json.dumps(key)


def _dump(doc: Mapping[str, Any]) -> str:
    lines: list[str] = []
    tables: list[tuple[str, Mapping[str, Any]]] = []
    arrays: list[tuple[str, list[Mapping[str, Any]]]] = []
    for key, value in doc.items():
        if key.startswith("_"):
            continue
        if isinstance(value, Mapping):
            tables.append((key, value))
        elif isinstance(value, list) and value and all(isinstance(v, Mapping) for v in value):
            arrays.append((key, value))
        else:
            lines.append(f"{_toml_key(key)} = {_toml_value(value)}")
    for key, table in tables:
        lines += ["", f"[{_toml_key(key)}]"]
        lines += [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in table.items()]
    for key, items in arrays:
        for table in items:
            lines += ["", f"[[{_toml_key(key)}]]"]
            lines += [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def _si_intruder(intruder: Intruder, k: int) -> dict[str, Any]:
    model = intruder.motion
    table: dict[str, Any] = {"name": intruder.name}
    if isinstance(model, Static):
        table["motion"] = "static"
        table["position"] = [float(v) for v in model.position0[0]]
        return table
    if isinstance(model, Turn):
        straight = isinstance(model, Straight) or float(model.accel[0]) == 0.0
        table["motion"] = "straight" if straight else "turn"
        table["position"] = [float(v) for v in model.position0[0]]
        table["course"] = f"{float(heading_to_course(model.heading0[0])) / DEG!r} deg"
        table["speed"] = float(model.speed[0])
        if not straight:
            table["lateral_acceleration"] = -float(model.accel[0])  # file: positive = right
        return table
    if isinstance(model, CosineTurn):
        table["motion"] = "cosine-turn"
        table["position"] = [float(v) for v in model.position0[0]]
        table["course"] = f"{float(heading_to_course(model.heading0[0])) / DEG!r} deg"
        table["speed"] = float(model.speed[0])
        table["amplitude"] = -float(model.amplitude[0])  # file: positive = right
        table["period"] = float(model.period[0])
        table["phase"] = float(model.phase[0])
        return table
    # (a file's table, kept as the intruder's spec: a table-turn or a track)
    spec = dict(intruder.spec)
    if spec.get("motion") in MOTION_MODELS:
        spec.setdefault("name", intruder.name)
        return spec
    raise ScenarioError(
        f"cannot write a {getattr(model, 'name', type(model).__name__)!r} intruder that was "
        "not read from a file",
        field=f"intruders[{k}]",
        value=intruder.name,
    )


def scenario_to_toml(scenario: Scenario) -> str:
    """The TOML text of a scenario, readable by :func:`load_scenario_text`.

    A scenario read from a file is written from its :attr:`~Scenario.content`
    (the same values, without comments); any other is written in SI from its
    attributes (intruders must be static, straight, turn or cosine-turn, or
    carry a file table as their ``spec``).

    Examples
    --------
    >>> s = load_scenario("paper-crossing")
    >>> load_scenario_text(scenario_to_toml(s)).content_hash() == s.content_hash()
    True
    """
    content = scenario.content
    if isinstance(content, Mapping) and {"simulation", "ownship", "separation"} <= set(content):
        return _dump(content)
    doc: dict[str, Any] = {
        "name": scenario.name,
        "description": scenario.description,
        "display_units": scenario.display_units,
        "simulation": {"dt": scenario.dt, "max_time": scenario.max_time},
        "ownship": {
            "position": [float(v) for v in scenario.position],
            "course": f"{float(heading_to_course(scenario.heading)) / DEG!r} deg",
            "speed": scenario.speed,
            "max_turn_rate": scenario.max_turn_rate,
            "goal": [float(v) for v in scenario.goal],
            "goal_tolerance": scenario.goal_tolerance,
        },
        "separation": {"radius": scenario.safety_radius},
    }
    if scenario.intruders:
        doc["intruders"] = [_si_intruder(i, k) for k, i in enumerate(scenario.intruders)]
    return _dump(doc)
