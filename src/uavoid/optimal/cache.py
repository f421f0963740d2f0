"""A disk cache of minimum-time solutions.

An entry is keyed on the scenario's content hash, the method, the solver
settings, the formulation version and the uavoid version, so a rerun does not
solve again and a changed scenario (or solver) never reuses a stale entry.

Each entry is two files named by the key: ``KEY.npz`` (the path arrays) and
``KEY.json`` (everything else). Both are written to a temporary file in the same
directory and renamed into place, the JSON last, so a reader sees either a whole
entry or none. An unreadable entry counts as a miss.

Location: ``cache_dir`` when given, else ``$UAVOID_CACHE_DIR``, else
``~/.cache/uavoid/optimal/``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["CACHE_ENV", "SolutionCache", "cache_key", "default_cache_dir"]

CACHE_ENV = "UAVOID_CACHE_DIR"
"""Environment variable naming the cache directory."""

_SCHEMA = 1
"""Version of the entry layout itself."""


def default_cache_dir() -> Path:
    """``$UAVOID_CACHE_DIR`` if set (and not empty), else ``~/.cache/uavoid/optimal``.

    Examples
    --------
    >>> isinstance(default_cache_dir(), Path)
    True
    """
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env).expanduser()
    return Path.home() / ".cache" / "uavoid" / "optimal"


def cache_key(scenario_hash: str, method: str, settings: Mapping[str, Any]) -> str:
    """The cache key (hex SHA-256) of one solve.

    Parameters
    ----------
    scenario_hash : str
        :meth:`uavoid.scenario.Scenario.content_hash`.
    method : str
        "exact-static" or "numerical".
    settings : mapping
        Everything else that changes the answer (solver settings, formulation and
        package versions); JSON-able.

    Examples
    --------
    >>> a = cache_key("abc", "numerical", {"nodes": 100})
    >>> a == cache_key("abc", "numerical", {"nodes": 100})
    True
    >>> a == cache_key("abd", "numerical", {"nodes": 100})
    False
    """
    payload = {"schema": _SCHEMA, "scenario": scenario_hash, "method": method, **settings}
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


class SolutionCache:
    """Entries of (metadata, arrays) on disk, one pair of files per key.

    Parameters
    ----------
    directory : str or Path, optional
        Where the entries live; :func:`default_cache_dir` if omitted. Created on
        the first store.

    Examples
    --------
    >>> import tempfile
    >>> c = SolutionCache(tempfile.mkdtemp())
    >>> c.load("k") is None
    True
    >>> c.store("k", {"time": 1.5}, {"x": np.arange(3.0)})
    >>> meta, arrays = c.load("k")
    >>> meta["time"], arrays["x"].tolist()
    (1.5, [0.0, 1.0, 2.0])
    """

    def __init__(self, directory: str | os.PathLike[str] | None = None) -> None:
        self.directory = Path(directory).expanduser() if directory is not None else None

    @property
    def root(self) -> Path:
        """The directory in use."""
        return self.directory if self.directory is not None else default_cache_dir()

    def paths(self, key: str) -> tuple[Path, Path]:
        """The (json, npz) file paths of a key."""
        return self.root / f"{key}.json", self.root / f"{key}.npz"

    def load(self, key: str) -> tuple[dict[str, Any], dict[str, NDArray[Any]]] | None:
        """The entry of ``key``, or None if absent or unreadable."""
        meta_path, npz_path = self.paths(key)
        try:
            with meta_path.open(encoding="utf-8") as fh:
                meta = json.load(fh)
            if not isinstance(meta, dict) or meta.get("_key") != key:
                return None
            with np.load(npz_path, allow_pickle=False) as data:
                arrays = {name: np.array(data[name]) for name in data.files}
        except (OSError, ValueError, KeyError, EOFError):
            return None
        meta.pop("_key", None)
        return meta, arrays

    def store(self, key: str, meta: Mapping[str, Any], arrays: Mapping[str, NDArray[Any]]) -> None:
        """Write an entry atomically (arrays first, metadata last)."""
        root = self.root
        root.mkdir(parents=True, exist_ok=True)
        meta_path, npz_path = self.paths(key)
        body = dict(meta)
        body["_key"] = key
        text = json.dumps(body, indent=1, sort_keys=True, allow_nan=True)
        payload: dict[str, Any] = {k: np.asarray(v) for k, v in arrays.items()}
        self._atomic(npz_path, lambda fh: np.savez(fh, **payload))
        self._atomic(meta_path, lambda fh: fh.write(text.encode("utf-8")))

    def clear(self) -> int:
        """Delete every entry; returns how many files were removed."""
        root = self.root
        count = 0
        if not root.is_dir():
            return 0
        for p in list(root.glob("*.json")) + list(root.glob("*.npz")):
            with contextlib.suppress(OSError):
                p.unlink()
                count += 1
        return count

    @staticmethod
    def _atomic(target: Path, write: Any) -> None:
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                write(fh)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, target)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise
