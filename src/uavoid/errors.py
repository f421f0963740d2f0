"""One exception hierarchy for uavoid.

Every error a user can cause subclasses :class:`UavoidError` and also
:class:`ValueError`, so callers may catch either. Messages name where the bad
value came from (file and line when there is one), the field, and the value.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "DaaFormatError",
    "InputError",
    "NoSolutionError",
    "ScenarioError",
    "UavoidError",
    "UnitError",
    "is_whole",
]


def is_whole(value: Any, minimum: int) -> bool:
    """Whether ``value`` is an integer (Python or numpy, not a bool) of at least ``minimum``.

    The test the validators of counts, seeds and sizes share; each raises its own
    :class:`InputError`.

    >>> is_whole(3, 1), is_whole(True, 0), is_whole(2.0, 0), is_whole(-1, 0)
    (True, False, False, False)
    """
    import numpy as np

    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        return False
    return bool(value >= minimum)


class UavoidError(Exception):
    """Base class of every error raised by uavoid."""


class InputError(UavoidError, ValueError):
    """Bad input: a value, a field, a file.

    Parameters
    ----------
    message : str
        What is wrong.
    field : str, optional
        The name of the field (argument, key, column) holding the bad value.
    value : object, optional
        The bad value itself, shown with ``repr``.
    source : str, optional
        The file (or other source) the value came from.
    line : int, optional
        The 1-based line number in ``source``.

    Examples
    --------
    >>> str(InputError("must be positive", field="speed", value=-3.0))
    'speed = -3.0: must be positive'
    >>> str(InputError("unknown key", field="foo", source="s.toml", line=4))
    's.toml:4: foo: unknown key'
    """

    _MISSING: Any = object()

    def __init__(
        self,
        message: str,
        *,
        field: str | None = None,
        value: Any = _MISSING,
        source: str | None = None,
        line: int | None = None,
    ) -> None:
        self.message = message
        self.field = field
        self.value = None if value is InputError._MISSING else value
        self.has_value = value is not InputError._MISSING
        self.source = source
        self.line = line
        super().__init__(self._format())

    def _format(self) -> str:
        where = ""
        if self.source is not None:
            where = f"{self.source}:{self.line}: " if self.line is not None else f"{self.source}: "
        what = ""
        if self.field is not None:
            what = f"{self.field} = {self.value!r}: " if self.has_value else f"{self.field}: "
        elif self.has_value:
            what = f"{self.value!r}: "
        return f"{where}{what}{self.message}"

    def __reduce__(self) -> tuple[Any, ...]:
        # pickled whole (a worker process's error reaches the caller with its field)
        value = self.value if self.has_value else None
        state = (self.message, self.field, self.has_value, value, self.source, self.line)
        return (_rebuilt, (type(self), *state))

    def located(self, source: str | None = None, line: int | None = None) -> InputError:
        """Return a copy of this error of the same class with a source and line filled in."""
        return _rebuilt(
            type(self),
            self.message,
            self.field,
            self.has_value,
            self.value,
            source if source is not None else self.source,
            line if line is not None else self.line,
        )


def _rebuilt(
    cls: type[InputError],
    message: str,
    field: str | None,
    has_value: bool,
    value: Any,
    source: str | None,
    line: int | None,
) -> InputError:
    """An :class:`InputError` (of class ``cls``) from what ``__reduce__`` pickled."""
    err = cls.__new__(cls)
    InputError.__init__(
        err,
        message,
        field=field,
        value=value if has_value else InputError._MISSING,
        source=source,
        line=line,
    )
    return err


class UnitError(InputError):
    """A quantity whose unit is unknown or of the wrong dimension."""


class ScenarioError(InputError):
    """A scenario file or scenario object that is not valid."""


class DaaFormatError(InputError):
    """A DAIDALUS .daa / .xyz encounter file that cannot be read."""


class NoSolutionError(UavoidError, RuntimeError):
    """A solver found no verified solution (it never returns a number for one)."""
