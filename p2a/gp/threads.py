"""One BLAS thread for the small factorisations and solves of a GP.

A demonstration's GP holds a few hundred training windows. At that size BLAS's second thread
saves nothing (on this project's 2-core machines a 190 × 190 Cholesky factor and inverse
take 0.85 ms with one thread or two), but it must wait for a free core: while another
process keeps one busy — a sweep's other job, a test run, the GUI's physics — each
multi-threaded call waits about 100 ms for it. Fitting 3 renditions of 200 samples then
took 1.45 s instead of 0.23 s, and a 30-skill classify + complete of K = 3 91 ms instead
of 59 ms. So the GP code runs its linear algebra below :data:`SERIAL_BELOW` rows with one
BLAS thread (threadpoolctl, scoped to the call: the process's setting comes back after
it), and leaves larger problems, where the second thread pays (1000 rows: 28 ms against
43 ms), to BLAS.

>>> with serial_blas(190):
...     pass
"""

from __future__ import annotations

import contextlib
import functools

__all__ = ["SERIAL_BELOW", "serial_blas"]

#: problems of fewer rows than this run on one BLAS thread
SERIAL_BELOW = 512


@functools.lru_cache(maxsize=1)
def _controller():
    """The process's BLAS libraries, found once (a lookup costs about 1.4 ms, a limit 0.04 ms)."""
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def serial_blas(rows: int):
    """A context in which BLAS uses one thread if ``rows`` < :data:`SERIAL_BELOW`, else
    changes nothing."""
    if rows >= SERIAL_BELOW:
        return contextlib.nullcontext()
    return _controller().limit(limits=1, user_api="blas")
