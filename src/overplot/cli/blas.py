"""The ``overplot`` command's BLAS on one thread, unless the user says otherwise.

The command's linear algebra is small (the modes' second-order fits, a card's matrices), where
OpenBLAS's thread pool costs far more than it gives: on a loaded 2-core machine a fit's
``lstsq`` calls took 10x the CPU with its threads (docs/benchmarks.md), and its threads spin
against the live loop's. Dask's workers already run so (``distributed.nanny.pre-spawn-environ``).
OpenBLAS (and MKL) read their variable once, when numpy or scipy loads them: so this module is
the first the command imports, and every process the command starts (the printer, a local
Dask cluster, ``sim``'s children) inherits the setting. A user's own choice is kept:
``OPENBLAS_NUM_THREADS``, ``MKL_NUM_THREADS`` or ``OMP_NUM_THREADS`` (both libraries' fallback)
set in the environment wins. Python code that imports overplot as a library is left alone.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping

ONE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
USERS_OWN = "OMP_NUM_THREADS"  # the fallback both read: a user who set it chose for both


def one_blas_thread(environ: MutableMapping[str, str]) -> None:
    """Each BLAS's thread variable set to one in ``environ``, where the user set none."""
    if USERS_OWN in environ:
        return
    for name, value in ONE_THREAD.items():
        environ.setdefault(name, value)


one_blas_thread(os.environ)  # on import: before numpy loads (see above)
