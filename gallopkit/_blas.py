"""Deterministic linear algebra: the small dense eigenvalue solves run on one BLAS thread.

The system matrices are at most a few hundred wide, where threads buy nothing, and a
multithreaded LAPACK changes the last bits of the eigenvalues with the thread count. One
thread everywhere makes every result the same on a laptop, a CI machine and a dask worker.
"""
from __future__ import annotations

import functools
import threading

__all__ = ["single_blas_thread"]

_controller = None
_held = threading.local()  # how deep this thread is inside single_blas_thread


def _limit():
    global _controller
    if _controller is None:
        from threadpoolctl import ThreadpoolController

        _controller = ThreadpoolController()
    return _controller.limit(limits=1, user_api="blas")


def single_blas_thread(func):
    """Run `func` with the BLAS thread pools limited to one thread (a call made inside another
    such call of the same thread runs as it is: the limit is already held)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        depth = getattr(_held, "depth", 0)
        if depth:
            return func(*args, **kwargs)
        _held.depth = 1
        try:
            with _limit():
                return func(*args, **kwargs)
        finally:
            _held.depth = 0

    return wrapper
