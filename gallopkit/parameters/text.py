"""Reading a user's text file: a size limit, UTF-8, and one-line errors naming the file."""
from __future__ import annotations

from pathlib import Path

from gallopkit.parameters.messages import ParameterError, file_name

__all__ = ["MAX_FILE_BYTES"]

#: Largest parameter file read [bytes] (the paper's is 2 kB).
MAX_FILE_BYTES = 1_000_000


# ----------------------------------------------------------------------------------------
# Files
def read_text(path: Path) -> str:
    name = file_name(path)
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise ParameterError(f"parameter file {name} does not exist") from None
    except IsADirectoryError:
        raise ParameterError(f"parameter file {name} is a directory, not a YAML file") from None
    except PermissionError:
        raise ParameterError(f"parameter file {name} cannot be read: permission denied") from None
    except OSError as exc:
        raise ParameterError(f"parameter file {name} cannot be read: {exc.strerror or exc}") from None
    except ValueError as exc:  # e.g. an embedded NUL in the name
        raise ParameterError(f"parameter file {name} is not a valid file name ({exc})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ParameterError(f"parameter file {name} is larger than {MAX_FILE_BYTES} bytes, the limit for a "
                             "parameter file (the paper's is 2 kB)")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(f"parameter file {name} is not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset "
                             f"{exc.start}); a parameter file is YAML text, see params/paper.yaml") from None
    return text[1:] if text.startswith("\ufeff") else text
