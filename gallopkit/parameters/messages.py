"""Error messages of the parameter layer: :class:`ParameterError` and the helpers that keep
every message one printable line (:func:`one_line`, :func:`clip`, :func:`short`)."""
from __future__ import annotations

import reprlib
from typing import Any

__all__ = ["ParameterError"]

#: Longest value echoed in a message [characters]; longer ones end in '...'.
MAX_ECHO = 80
#: Longest message [characters] (with the command line's "gallopkit: error: ", under 300).
MAX_MESSAGE = 280


# ----------------------------------------------------------------------------------------
# Messages: one line, bounded.
def _printable(text: str) -> str:
    """`text` with every non-printable character escaped (so a message stays on one line)."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in text)


def clip(text: str, n: int = MAX_ECHO) -> str:
    text = _printable(str(text))
    return text if len(text) <= n else text[: n - 3] + "..."


_REPR = reprlib.Repr()
_REPR.maxlevel = 3
_REPR.maxstring = _REPR.maxother = _REPR.maxlong = MAX_ECHO
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = _REPR.maxfrozenset = _REPR.maxarray = 8


def short(value: Any, n: int = MAX_ECHO) -> str:
    """repr(value), bounded: at most `n` characters, never recursing deeply."""
    try:
        text = _REPR.repr(value)
    except Exception:  # a value whose repr fails still gets a message
        text = f"<{type(value).__name__}>"
    return clip(text, n)


def file_name(path: Any) -> str:
    text = str(path)
    if len(text) > 120:  # keep the file name's end
        text = text[:40] + "..." + text[-77:]
    return _printable(repr(text))


def one_line(message: object, n: int = MAX_MESSAGE) -> str:
    """`message` as one printable line of at most `n` characters."""
    return clip(" ".join(str(message).splitlines()), n)


class ParameterError(ValueError):
    """An invalid study parameter; the message names the key, the value and what is allowed.

    The message is always one line of at most :data:`MAX_MESSAGE` characters.
    """

    def __init__(self, message: object = ""):
        super().__init__(one_line(message))


# ----------------------------------------------------------------------------------------
# Numbers with a documented range
def number(x: float) -> str:
    return f"{x:g}"
