"""numba for uavoid's compiled kernels (the ``fast`` extra), imported only when asked for.

numba takes about half a second to import, so a kernel module imports it (and
compiles its functions, or loads them from numba's cache on disk) only when a law
or function first asks for its compiled code, through :func:`jit`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable, MutableMapping
from typing import Any

__all__ = ["jit", "jit_globals"]


def jit(runs_numpy: str) -> Callable[[Any], Any] | None:
    """numba's ``njit`` as the kernels use it, or None where numba cannot be imported.

    Nopython mode, cached on disk, and numpy's error model (a division by zero
    gives an infinity or NaN, as in the numpy code it mirrors, not an exception).
    Where numba is installed but cannot be imported (one built for another numpy,
    say), warns that ``runs_numpy`` (what then runs in numpy) runs its numpy code.
    """
    try:
        import numba
    except ImportError as err:
        warnings.warn(
            f"numba cannot be imported ({err}); {runs_numpy} runs its numpy code", stacklevel=3
        )
        return None
    decorate: Callable[[Any], Any] = numba.njit(cache=True, error_model="numpy")
    return decorate


def jit_globals(
    space: MutableMapping[str, Any], names: Iterable[str], decorate: Callable[[Any], Any]
) -> None:
    """Replace the functions ``names`` of a module's namespace by their compiled versions.

    The kernels call their helpers by their global names, which numba resolves when
    it compiles the caller.
    """
    for name in names:
        space[name] = decorate(space[name])
