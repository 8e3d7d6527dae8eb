"""Functions compiled by numba at their first call and cached on disk.

The cache is ``__pycache__`` beside the compiled function's module, or numba's user cache
directory, or ``NUMBA_CACHE_DIR``, when the package is not writable. Compiling lazily, not
at import, keeps commands that never fly the F-16 from paying for it.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba

_F = TypeVar("_F", bound=Callable[..., Any])


def compiled(function: _F) -> _F:
    """``function`` compiled by numba at its first call and cached on disk.

    Where numba finds no writable cache directory at all it refuses ``cache=True`` at
    decoration, which would make this module fail to import; then the function is compiled
    in memory, in every process, with a warning that says how to cache it.
    """
    try:
        dispatcher = numba.njit(cache=True)(function)
    except RuntimeError as error:
        if "no locator available" not in str(error):
            raise
        warnings.warn(
            "numba has no writable cache directory (beside the package or in the user's "
            "cache): the F-16 model compiles in every process; set NUMBA_CACHE_DIR to cache it",
            RuntimeWarning,
            stacklevel=1,  # one text from one place: Python shows it once, not per function
        )
        dispatcher = numba.njit(function)
    return cast(_F, dispatcher)
