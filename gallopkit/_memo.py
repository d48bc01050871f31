"""Bounded memos: a dictionary that keeps its newest entries, the oldest dropped beyond a limit.

The module-level memos of the onset search and the assembly (the pairing of a basis, its
projection, its numbering) are shared by the threads of an in-process cluster, so dropping
the oldest entry must not fail when another thread dropped it first. The per-task carries of
the exact roots keep theirs the same way.
"""
from __future__ import annotations

from collections.abc import Callable

__all__ = ["remember", "recall"]

_MISSING = object()


def remember(store: dict, key, value, limit: int):
    """Keep `value` under `key` in `store`, the oldest entry dropped first when `store` already
    holds `limit` others (safe if another thread dropped it first); returns `value`."""
    if key not in store and len(store) >= limit:
        store.pop(next(iter(store), None), None)
    store[key] = value
    return value


def recall(store: dict, key, compute: Callable[[], object], limit: int):
    """``store[key]``, computed by `compute()` and kept (:func:`remember`) the first time; a
    value of None is kept too."""
    hit = store.get(key, _MISSING)
    return remember(store, key, compute(), limit) if hit is _MISSING else hit
