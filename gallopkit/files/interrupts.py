"""Interrupts: SIGINT and SIGTERM turned into KeyboardInterrupt where a run may stop, and held
back while a file is being published."""
from __future__ import annotations

import signal
import sys
import threading
from contextlib import contextmanager


# --- interrupts --------------------------------------------------------------------------
class _Interrupts:
    installed = False
    critical = 0
    pending: int | None = None
    interrupted = False


_INTERRUPTS = _Interrupts()


def _raise_for(signum: int):
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    print(f"gallopkit: terminated ({signal.Signals(signum).name})", file=sys.stderr, flush=True)
    raise SystemExit(128 + signum)


def _on_signal(signum, frame):
    _INTERRUPTS.interrupted = True
    if _INTERRUPTS.critical:
        _INTERRUPTS.pending = _INTERRUPTS.pending or signum
        return
    _raise_for(signum)


def interrupted() -> bool:
    """Whether SIGINT or SIGTERM arrived inside :func:`interruptible`."""
    return _INTERRUPTS.interrupted


@contextmanager
def interruptible():
    """Within it SIGINT raises KeyboardInterrupt and SIGTERM ``SystemExit(143)`` (instead of
    ending the process at once), so that ``finally`` blocks remove temporary files, and both
    wait for the end of an :func:`uninterrupted` section. Only in the main thread, and only
    for signals that still have their default handlers."""
    if threading.current_thread() is not threading.main_thread() or _INTERRUPTS.installed:
        yield
        return
    previous = {}
    for sig, default in ((signal.SIGINT, signal.default_int_handler), (signal.SIGTERM, signal.SIG_DFL)):
        if signal.getsignal(sig) is default:
            previous[sig] = signal.signal(sig, _on_signal)
    _INTERRUPTS.installed, _INTERRUPTS.interrupted, _INTERRUPTS.pending = True, False, None
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        _INTERRUPTS.installed = False


@contextmanager
def uninterrupted():
    """A section (a pair of renames) that SIGINT and SIGTERM do not cut in two: inside
    :func:`interruptible` they take effect when it ends."""
    _INTERRUPTS.critical += 1
    try:
        yield
    finally:
        _INTERRUPTS.critical -= 1
        if not _INTERRUPTS.critical and _INTERRUPTS.pending is not None:
            signum, _INTERRUPTS.pending = _INTERRUPTS.pending, None
            _raise_for(signum)
