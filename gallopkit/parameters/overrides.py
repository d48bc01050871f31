"""Overrides of a study's values by dotted keys (``--set``, sweeps, bridges): the one validated
way to derive a variant of a study (:func:`with_overrides`)."""
from __future__ import annotations

import copy
import re
from collections.abc import Iterable, Mapping
from typing import Any

import yaml

from gallopkit.parameters.messages import ParameterError, clip, short
from gallopkit.parameters.schema import Params
from gallopkit.parameters.validate import parse_params
from gallopkit.parameters.yaml12 import MAX_NESTING, _InputError, _input_text, parse_yaml, yaml_error_text

__all__ = ["MAX_OVERRIDES", "apply_overrides", "with_overrides", "with_yaw"]

#: Most overrides in one call.
MAX_OVERRIDES = 10_000


# ----------------------------------------------------------------------------------------
# Overrides
_OVERRIDES_ALLOWED = ("a mapping {'dampers.0.position': 0.05} of dotted keys to values or a list of "
                      "'KEY=VALUE' strings ['dampers.0.position=0.05']")


def _parse_override(item: str) -> tuple[str, Any]:
    if "=" not in item:
        raise ParameterError(f"override {short(item)}: expected KEY=VALUE, e.g. dampers.0.position=0.05")
    key, _, text = item.partition("=")
    key = key.strip()
    if not key:
        raise ParameterError(f"override {short(item)}: the key is empty")
    try:
        value = parse_yaml(text, mark="column") if text.strip() else ""
    except _InputError as exc:
        raise ParameterError(f"override {_input_text(exc, (key,))}") from None
    except yaml.YAMLError as exc:
        raise ParameterError(f"override {clip(key)}={short(text)}: {yaml_error_text(exc, 'column')}") from None
    return key, value


def override_items(overrides: Any) -> list[tuple[str, Any]]:
    """(dotted key, value) pairs of `overrides`; ParameterError for anything else."""
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        items = []
        for i, (k, v) in enumerate(overrides.items()):
            if i >= MAX_OVERRIDES:
                raise ParameterError(f"overrides: more than {MAX_OVERRIDES} are not allowed")
            if not isinstance(k, str):
                raise ParameterError(f"overrides key {short(k)} ({type(k).__name__}): allowed is "
                                     + _OVERRIDES_ALLOWED)
            if not k.strip():
                raise ParameterError(f"overrides key {short(k)}: the key is empty")
            items.append((k.strip(), v))
        return items
    if isinstance(overrides, (str, bytes, bytearray)):
        raise ParameterError(f"overrides = {short(overrides)} (a single {type(overrides).__name__}): allowed is "
                             + _OVERRIDES_ALLOWED)
    try:
        it = iter(overrides)
    except TypeError:
        raise ParameterError(f"overrides = {short(overrides)} ({type(overrides).__name__}): allowed is "
                             + _OVERRIDES_ALLOWED) from None
    items = []
    for i, item in enumerate(it):
        if i >= MAX_OVERRIDES:
            raise ParameterError(f"overrides: more than {MAX_OVERRIDES} are not allowed")
        if not isinstance(item, str):
            raise ParameterError(f"overrides[{i}] = {short(item)} ({type(item).__name__}): allowed is "
                                 + _OVERRIDES_ALLOWED)
        items.append(_parse_override(item))
    return items


def apply_overrides(data: dict, overrides: Mapping[str, Any] | Iterable[str] | None) -> dict:
    """Return a copy of `data` with dotted-key overrides applied.

    `overrides` is a mapping ``{"dampers.0.position": 0.05}`` or an iterable of
    ``"KEY=VALUE"`` strings (VALUE read as YAML 1.2). List items are addressed by index.
    """
    return apply_items(data, override_items(overrides))


def apply_items(data: dict, items: list[tuple[str, Any]]) -> dict:
    seen = set()
    for key, _ in items:  # one value per key: the later one would silently win
        if key in seen:
            raise ParameterError(f"override {clip(key)}: the key is given twice; give it once")
        seen.add(key)
    try:
        data = copy.deepcopy(data)
    except RecursionError:
        raise ParameterError(f"parameters nest too deeply (at most {MAX_NESTING} levels)") from None
    for key, value in items:
        parts = key.split(".")
        node: Any = data
        for i, part in enumerate(parts):
            last = i == len(parts) - 1
            where = clip(".".join(parts[: i + 1]))
            if not part.strip():
                raise ParameterError(f"override {clip(key)}: an empty key part in {where!r}")
            if isinstance(node, list):
                if not re.fullmatch(r"[0-9]+", part):
                    raise ParameterError(
                        f"override {clip(key)}: {where} must be a list index "
                        + (f"(0 to {len(node) - 1})" if node else "but the list is empty"))
                idx = int(part)
                if idx >= len(node):
                    raise ParameterError(
                        f"override {clip(key)}: index {clip(part, 20)} is out of range; "
                        f"{clip('.'.join(parts[:i])) or 'list'} has {len(node)} item(s)")
                if last:
                    node[idx] = value
                else:
                    node = node[idx]
            elif isinstance(node, dict):
                if last:
                    node[part] = value
                else:
                    if part not in node or node[part] is None:
                        node[part] = {}
                    node = node[part]
            else:
                raise ParameterError(
                    f"override {clip(key)}: {clip('.'.join(parts[:i]))} is a value, not a mapping or list")
    return _reference_for(data, [k for k, _ in items])


#: Sections whose values a ``reference:`` block was published for: overriding one of them
#: makes a different cable, and the block no longer applies.
_REFERENCE_INPUTS = ("cable", "dampers", "wind")


def _reference_for(data: dict, keys: list[str]) -> dict:
    """Drop what a ``reference:`` block cannot say once its inputs are overridden.

    The published values belong to the file's cable, dampers and wind: an override of any of
    them drops the block. An override of the aerodynamics keeps only the plane-coupling
    statements, which name their own coefficient set; the speeds and other statements were
    published for the file's coefficients. Overrides of ``analysis`` (method, modes, grids)
    keep it: the published values are the reference the method is compared against.
    """
    ref = data.get("reference") if isinstance(data, dict) else None
    if not isinstance(ref, dict) or any(k.split(".")[0] == "reference" for k in keys):
        return data
    tops = {k.split(".")[0] for k in keys}
    if tops & set(_REFERENCE_INPUTS):
        data["reference"] = None
    elif "aerodynamics" in tops:
        statements = ref.get("statements") or {}
        kept = {"plane_coupling": statements["plane_coupling"]} if statements.get("plane_coupling") else {}
        data["reference"] = {k: v for k, v in ref.items() if k not in ("critical_wind_speed", "statements")}
        if kept:
            data["reference"]["statements"] = kept
    return data


def with_overrides(params: Params, overrides: Mapping[str, Any] | Iterable[str] | None) -> Params:
    """`params` with dotted-key overrides (as :func:`load_params` takes them), validated."""
    if not isinstance(params, Params):
        raise ParameterError(f"params = {short(params, 40)} ({type(params).__name__}): must be gallopkit.Params, "
                             "e.g. from load_params")
    return parse_params(apply_overrides(params.model_dump(mode="json"), overrides))


def with_yaw(params: Params, yaw: float) -> Params:
    """``with_overrides(params, {"wind.yaw": yaw})`` (the same study, the same refusal) without
    dumping and revalidating the whole study: the wind record alone is validated again (its
    field bounds and its own checks, yaw against angle) and replaces the old one, and the
    ``reference`` block is dropped as an override of ``wind`` drops it. The study-level checks
    (:class:`~gallopkit.parameters.schema.Params`: the device layout, static stability, the log
    profile's height against the roughness length, the modal method, the uncertainty ranges)
    read no yaw, so they hold as they did. A refused yaw is refused by :func:`with_overrides`,
    in its words."""
    from pydantic import ValidationError

    from gallopkit.parameters.flow import WindParams

    if isinstance(params, Params) and isinstance(yaw, (int, float)) and not isinstance(yaw, bool):
        try:
            wind = WindParams.model_validate({**dict(params.wind), "yaw": float(yaw)})
        except ValidationError:
            pass
        else:
            return params.model_copy(update={"wind": wind, "reference": None})
    return with_overrides(params, {"wind.yaw": yaw})
