"""The version of gallopkit (one place, read by the package, the files it writes and the citation)."""

__version__ = "0.1.0"
