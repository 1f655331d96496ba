"""Single-threaded BLAS for the small dense problems of identification.

The least-squares and likelihood problems here are tiny (a few thousand rows,
tens of columns); OpenBLAS's thread pool only adds synchronisation, and on a
loaded 2-core machine it made them 10-80x slower (measured: a 2200 x 80
``lstsq`` took 435 ms with the pool, a likelihood fit 13x longer). Finding the
BLAS libraries costs ~3 ms, so the controller is built once per process.
"""

from __future__ import annotations

from contextlib import AbstractContextManager
from functools import lru_cache
from typing import Any


@lru_cache(maxsize=1)
def _controller() -> Any:
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def single_thread_blas() -> AbstractContextManager[Any]:
    """Context manager limiting BLAS to one thread (a no-op if none is loaded)."""
    return _controller().limit(limits=1, user_api="blas")
