"""Registries of strategies by name: one small mechanism for laws, motion models and predictors."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from uavoid.errors import InputError

__all__ = ["build", "registrar"]

T = TypeVar("T", bound=type)


def registrar(registry: dict[str, type], kind: str) -> Callable[[str], Callable[[T], T]]:
    """A class decorator factory that files classes in ``registry`` under a name.

    The decorated class gets that name as its ``name`` attribute; a name filed
    twice is a programming error (``ValueError``).

    Examples
    --------
    >>> things: dict[str, type] = {}
    >>> register_thing = registrar(things, "thing")
    >>> @register_thing("a")
    ... class A:
    ...     pass
    >>> A.name, things["a"] is A
    ('a', True)
    """

    def register(name: str) -> Callable[[T], T]:
        def deco(cls: T) -> T:
            if name in registry:
                raise ValueError(f"{kind} {name!r} registered twice")
            registry[name] = cls
            cls.name = name  # type: ignore[attr-defined]
            return cls

        return deco

    return register


def build(registry: dict[str, type], name: str, *, kind: str, field: str, **params: Any) -> Any:
    """An instance of the class filed under ``name``, built with ``params``.

    Raises
    ------
    InputError
        Naming ``field`` and listing the known names when ``name`` is not filed.
    """
    if name not in registry:
        known = ", ".join(sorted(registry))
        raise InputError(f"unknown {kind} (known: {known})", field=field, value=name)
    return registry[name](**params)
