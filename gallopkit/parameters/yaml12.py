"""A YAML 1.2 core-schema reader and a dumper (PyYAML alone is YAML 1.1: it reads 3.69e6 as a
string, 1:30 as 90, 010 as 8, 215_11 as 21511 and yes/no/on/off as booleans). The reader
refuses duplicate keys, anchors and aliases, and documents that nest deeper than
:data:`MAX_NESTING` levels or hold more than :data:`MAX_YAML_VALUES` values."""
from __future__ import annotations

import copy
import math
import re
from typing import Any

import yaml

from gallopkit.parameters.messages import ParameterError, clip, short

__all__ = ["MAX_NESTING", "MAX_YAML_VALUES"]

#: Deepest nesting of mappings and lists in a parameter file or a ``--set`` value.
MAX_NESTING = 20
#: Most values (scalars, mappings, lists) in one YAML document, counted after alias expansion.
MAX_YAML_VALUES = 100_000


# ----------------------------------------------------------------------------------------
# YAML reading, YAML 1.2 core schema (PyYAML alone is YAML 1.1: it reads 3.69e6 as a string,
# 1:30 as 90, 010 as 8, 215_11 as 21511 and yes/no/on/off as booleans).
_STR = "tag:yaml.org,2002:str"
_INT = "tag:yaml.org,2002:int"
_FLOAT = "tag:yaml.org,2002:float"
_BOOL = "tag:yaml.org,2002:bool"
_NULL = "tag:yaml.org,2002:null"
_MAP = "tag:yaml.org,2002:map"
_SEQ = "tag:yaml.org,2002:seq"
#: Plain scalars that look like numbers but are not YAML 1.2 decimals (text, flagged in messages).
_NOT_DECIMAL = "tag:gallopkit,2024:not-decimal"

_INT_RE = re.compile(r"[-+]?(?:0|[1-9][0-9]*)\Z")
_FLOAT_RE = re.compile(
    r"""(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))\Z""",
    re.X,
)
_NOT_DECIMAL_RE = re.compile(
    r"""[-+]?(?:0[0-9]+                                  # leading zero: octal in YAML 1.1
    |0[oOxXbB][0-9a-fA-F_]*                                # 0o17, 0x1F, 0b101
    |[0-9][0-9_]*_[0-9_]*(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)?  # digit separators 215_11
    |[0-9_]*\.[0-9_]*_[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?)\Z         # base 60: 1:30
    """,
    re.X,
)
_BOOL_RE = re.compile(r"(?:true|True|TRUE|false|False|FALSE)\Z")
_NULL_RE = re.compile(r"(?:~|null|Null|NULL|)\Z")
_NOT_DECIMAL_HINT = "is text in YAML 1.2: no leading zeros, 0x/0o/0b, '_' separators or base-60 1:30 numbers"


class _Loader(yaml.SafeLoader):
    """SafeLoader with the YAML 1.2 core schema's implicit resolvers only (no 1.1 forms)."""

    yaml_implicit_resolvers: dict = {}


_DIGITS = list("-+0123456789")
_Loader.add_implicit_resolver(_NOT_DECIMAL, _NOT_DECIMAL_RE, _DIGITS)  # first: before int and float
_Loader.add_implicit_resolver(_BOOL, _BOOL_RE, list("tTfF"))
_Loader.add_implicit_resolver(_INT, _INT_RE, _DIGITS)
_Loader.add_implicit_resolver(_FLOAT, _FLOAT_RE, [*_DIGITS, "."])
_Loader.add_implicit_resolver(_NULL, _NULL_RE, ["~", "n", "N", ""])
_Loader.add_constructor(_NOT_DECIMAL, yaml.SafeLoader.construct_yaml_str)


# the resolver of the dumper: YAML 1.2's implicit types
_RESOLVER_12 = yaml.resolver.BaseResolver()
_RESOLVER_12.yaml_implicit_resolvers = _Loader.yaml_implicit_resolvers


class _InputError(Exception):
    """A problem in a YAML document: (path of keys, message)."""

    def __init__(self, path: tuple, message: str):
        super().__init__(message)
        self.path, self.message = path, message


def _dotted(path: tuple) -> str:
    return clip(".".join(str(p) for p in path), 70)


def _input_text(exc: _InputError, prefix: tuple = ()) -> str:
    """'key.sub = value ...' or 'key.sub: problem' or 'problem' (no key)."""
    where = _dotted((*prefix, *exc.path))
    if not where:
        return exc.message
    return f"{where} {exc.message}" if exc.message.startswith("=") else f"{where}: {exc.message}"


def _tag(tag: str) -> str:
    return clip(tag.replace("tag:yaml.org,2002:", "!!"), 40)


def _scalar(tag: str, value: str, path: tuple, explicit: bool) -> Any:
    """The Python value of a scalar of resolved `tag` (strict YAML 1.2 forms)."""
    if tag in (_STR, _NOT_DECIMAL):
        return value
    if tag == _NULL and _NULL_RE.match(value):
        return None
    if tag == _BOOL and _BOOL_RE.match(value):
        return value.lower() == "true"
    if tag == _INT and _INT_RE.match(value):
        if len(value) > 400:
            raise _InputError(path, f"= {clip(value)}: an integer of {len(value)} digits is beyond any allowed value")
        return int(value)
    if tag == _FLOAT and _FLOAT_RE.match(value):
        low = value.lower()
        if low.endswith(".inf"):
            return -math.inf if low.startswith("-") else math.inf
        if low == ".nan":
            return math.nan
        x = float(value)
        if math.isinf(x):
            raise _InputError(path, f"= {clip(value)} is beyond the range of a float (about 1.8e308)")
        return x
    if explicit and tag in (_NULL, _BOOL, _INT, _FLOAT):
        kind = tag.rsplit(":", 1)[-1]
        raise _InputError(path, f"= {short(value)} is not a YAML 1.2 {kind} (explicit tag !!{kind})")
    raise _InputError(path, f"= {short(value)}: the tag {_tag(tag)} is not supported "
                            "(only the YAML 1.2 core tags: str, int, float, bool, null, map, seq)")


def parse_yaml(text: str, *, mark: str = "line") -> Any:
    """The Python value of a YAML 1.2 document, built from the parser's events (no recursion).

    Raises _InputError (with the key path) for duplicate keys, too deep nesting, too many
    values after alias expansion, unsupported tags; yaml.YAMLError for syntax errors.
    """
    def at(m) -> str:
        return f"line {m.line + 1}" if mark == "line" else f"column {m.column + 1}"

    loader = _Loader(text)
    try:
        stack: list[dict] = []  # frames: obj, path, key (pending), seen (key -> mark)
        anchors: dict[str, tuple[Any, int]] = {}
        count = 0
        root: Any = None
        documents = 0

        def child_path() -> tuple:
            if not stack:
                return ()
            f = stack[-1]
            return (*f["path"], f["key"] if isinstance(f["obj"], dict) else len(f["obj"]))

        def expecting_key() -> bool:
            return bool(stack) and isinstance(stack[-1]["obj"], dict) and stack[-1]["key"] is None

        def put(value: Any) -> None:
            nonlocal root
            if not stack:
                root = value
                return
            f = stack[-1]
            if isinstance(f["obj"], list):
                f["obj"].append(value)
            else:
                f["obj"][f["key"]] = value
                f["key"] = None

        def budget(n: int, path: tuple, m) -> None:
            nonlocal count
            count += n
            if count > MAX_YAML_VALUES:
                raise _InputError(path, f"at {at(m)}: the document holds more than {MAX_YAML_VALUES} values "
                                        "(aliases counted as expanded); a parameter file needs far fewer")

        while True:
            ev = loader.get_event()
            if isinstance(ev, yaml.StreamEndEvent):
                break
            if isinstance(ev, yaml.DocumentStartEvent):
                documents += 1
                if documents > 1:
                    raise _InputError((), f"at {at(ev.start_mark)}: a second YAML document (---); "
                                          "a parameter file holds one mapping")
                continue
            if isinstance(ev, (yaml.StreamStartEvent, yaml.DocumentEndEvent)):
                continue
            if isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                f = stack.pop()
                if f["anchor"] is not None:
                    anchors[f["anchor"]] = (f["obj"], count - f["count"])
                put(f["obj"])
                continue
            if expecting_key():
                f = stack[-1]
                if not isinstance(ev, yaml.ScalarEvent):
                    raise _InputError(f["path"], f"at {at(ev.start_mark)}: a mapping key must be a plain name, "
                                                 "not a list, mapping or alias")
                key = ev.value
                if key == "<<" and ev.implicit[0]:
                    raise _InputError(f["path"], f"at {at(ev.start_mark)}: merge keys (<<) are YAML 1.1 and "
                                                 "not supported; write the keys out")
                if key in f["seen"]:
                    first, again = f["seen"][key], ev.start_mark
                    where = (f"at {at(first)} and again at {at(again)}" if mark != "line" or first.line != again.line
                             else f"at line {first.line + 1}, columns {first.column + 1} and {again.column + 1}")
                    raise _InputError((*f["path"], key), f"duplicate key {clip(key, 30)!r}, {where}; give each key once")
                f["seen"][key] = ev.start_mark
                budget(1, (*f["path"], key), ev.start_mark)
                f["key"] = key
                continue
            path = child_path()
            if isinstance(ev, yaml.AliasEvent):
                if ev.anchor not in anchors:
                    raise _InputError(path, f"at {at(ev.start_mark)}: alias *{clip(ev.anchor)} is not defined "
                                            "before it is used (or is used inside its own anchor)")
                obj, n = anchors[ev.anchor]
                budget(n, path, ev.start_mark)
                put(copy.deepcopy(obj))  # independent copies: an override of one never changes another
                continue
            if isinstance(ev, yaml.ScalarEvent):
                budget(1, path, ev.start_mark)
                explicit = ev.tag not in (None, "!")
                tag = ev.tag if explicit else loader.resolve(yaml.ScalarNode, ev.value, ev.implicit)
                value = _scalar(tag, ev.value, path, explicit)
                if ev.anchor is not None:
                    anchors[ev.anchor] = (value, 1)
                put(value)
                continue
            # a mapping or a list starts
            is_map = isinstance(ev, yaml.MappingStartEvent)
            if ev.tag not in (None, "!", _MAP if is_map else _SEQ):
                raise _InputError(path, f"at {at(ev.start_mark)}: the tag {_tag(ev.tag)} is not supported "
                                        "(only the YAML 1.2 core tags: str, int, float, bool, null, map, seq)")
            if len(stack) >= MAX_NESTING:
                raise _InputError(path, f"at {at(ev.start_mark)}: nested deeper than {MAX_NESTING} levels")
            budget(1, path, ev.start_mark)
            stack.append({"obj": {} if is_map else [], "path": path, "key": None, "seen": {},
                          "anchor": ev.anchor, "count": count})
        return root
    finally:
        loader.dispose()


def yaml_error_text(exc: yaml.YAMLError, mark: str = "line") -> str:
    if isinstance(exc, yaml.reader.ReaderError):
        return (f"not YAML text: character #x{exc.character:04x} at position {exc.position} is not allowed"
                + (" (a binary file?)" if mark == "line" else ""))
    m = getattr(exc, "problem_mark", None)
    where = "" if m is None else (f" at line {m.line + 1}, column {m.column + 1}" if mark == "line"
                                  else f" at column {m.column + 1}")
    problem = getattr(exc, "problem", None) or str(exc)
    return f"not valid YAML{where}: {clip(problem, 120)}"


def load_yaml(text: str) -> Any:
    """A YAML 1.2 document's value; ParameterError for anything invalid."""
    try:
        return parse_yaml(text)
    except _InputError as exc:
        raise ParameterError(_input_text(exc)) from None
    except yaml.YAMLError as exc:
        raise ParameterError(yaml_error_text(exc)) from None


class Dumper(yaml.SafeDumper):
    """Quotes every string that a YAML 1.1 or a YAML 1.2 reader would take as something else."""

    def resolve(self, kind, value, implicit):
        tag = super().resolve(kind, value, implicit)
        if kind is yaml.ScalarNode and implicit[0] and tag == _STR:
            tag12 = _RESOLVER_12.resolve(kind, value, implicit)
            if tag12 != _STR:
                return tag12
        return tag

    def ignore_aliases(self, data):
        return True
