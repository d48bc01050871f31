"""Study parameters: one YAML file per study, validated into frozen objects.

The key names are the contract shared by the command line, the notebooks and the
tests (see ``params/paper.yaml``). Every invalid input raises
:class:`ParameterError` with one message that names the key, the value and what is
allowed.
"""
from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

__all__ = [
    "ParameterError",
    "Params",
    "CableParams",
    "DamperParams",
    "WindParams",
    "AeroParams",
    "AeroRow",
    "AnalysisParams",
    "WindSpeedRange",
    "CASES",
    "load_params",
    "parse_params",
    "apply_overrides",
    "params_to_yaml",
    "with_overrides",
]

#: Every analysis case of theory.md section 5 (paper's Case 1 and Case 2) and ``full``.
CASES = ("1.i", "1.ii", "1.i.r", "1.ii.r", "2.i", "2.ii", "2.iii", "full")


class ParameterError(ValueError):
    """An invalid study parameter; the message names the key, the value and what is allowed."""


# Real numbers: ints and floats, never bools or strings, never NaN or infinity.
Real = Annotated[float, Field(strict=True, allow_inf_nan=False)]
PositiveReal = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0)]
NonNegativeReal = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0)]


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class CableParams(_Model):
    """The taut cable (theory.md section 1)."""

    length: PositiveReal = Field(description="Cable length L [m]")
    tension: PositiveReal = Field(description="Tension T [N]")
    mass_per_length: PositiveReal = Field(description="Mass per unit length m [kg/m]")
    width: PositiveReal = Field(description="Reference width b of the cross-section [m]")
    inclination: Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0, le=90)] = Field(
        description="Inclination from the horizontal [deg]")
    anchorage_height: NonNegativeReal = Field(
        description="Height of the lower anchorage (z = 0) above ground [m]")
    structural_damping_ratio: Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0, lt=1)] = Field(
        0.0, description="Inherent damping ratio, classical, every mode and both planes [-]")

    @property
    def wave_speed(self) -> float:
        """c_s = sqrt(T/m) [m/s]."""
        return math.sqrt(self.tension / self.mass_per_length)

    @property
    def impedance(self) -> float:
        """sqrt(T m) [N s/m], the scale of the damper coefficient (eta = c / sqrt(T m))."""
        return math.sqrt(self.tension * self.mass_per_length)


class DamperParams(_Model):
    """A viscous damper (dashpot) at z = d in one plane."""

    plane: Literal["x", "y"]
    position: Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0, lt=1)] = Field(
        description="d/L, strictly between 0 and 1 [-]")
    coefficient: Union[Literal["optimal"], NonNegativeReal] = Field(
        description="Damper coefficient c [N s/m] or 'optimal' (Krenk optimum for tuned_mode)")
    tuned_mode: Annotated[int, Field(strict=True, ge=1)] = 1

    @field_validator("coefficient", mode="before")
    @classmethod
    def _coefficient(cls, v):
        ok = v == "optimal" or (isinstance(v, (int, float)) and not isinstance(v, bool)
                                and math.isfinite(v) and v >= 0)
        if not ok:
            raise ValueError("must be a number >= 0 [N s/m] or 'optimal'")
        return v


class WindParams(_Model):
    """Mean wind profile and direction (Eqs. 31, 41)."""

    profile: Literal["log", "power", "uniform"]
    roughness_length: PositiveReal | None = Field(None, description="z0 for the log profile [m]")
    exponent: PositiveReal | None = Field(None, description="alpha for the power profile [-]")
    reference_height: PositiveReal = Field(description="Reference height z_e [m]")
    air_density: PositiveReal = Field(description="Air density rho [kg/m3]")
    angle: Real = Field(0.0, description="Wind direction from the x axis [deg]")

    @model_validator(mode="after")
    def _profile_needs(self):
        if self.profile == "log" and self.roughness_length is None:
            raise ValueError("wind.roughness_length is required for profile 'log' (a length > 0 in m)")
        if self.profile == "power" and self.exponent is None:
            raise ValueError("wind.exponent is required for profile 'power' (a number > 0)")
        if self.profile == "log" and self.reference_height <= self.roughness_length:
            raise ValueError(
                f"wind.reference_height = {self.reference_height} must exceed "
                f"wind.roughness_length = {self.roughness_length} for a log profile")
        return self


class AeroRow(_Model):
    """One row of aerodynamic coefficients at a station z/L along the cable."""

    z_over_L: Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0, le=1)]
    drag: Real
    lift: Real
    drag_slope: Real
    lift_slope: Real
    width: PositiveReal | None = None


class AeroParams(_Model):
    """Quasi-steady aerodynamic coefficients (Eq. 23); slopes per radian."""

    source: str = ""
    drag: Real
    lift: Real
    drag_slope: Real
    lift_slope: Real
    along_cable: tuple[AeroRow, ...] | None = Field(
        None, description="Table over z/L, linearly interpolated; replaces the constants")

    @field_validator("along_cable", mode="before")
    @classmethod
    def _rows_as_tuple(cls, v):
        return tuple(v) if isinstance(v, list) else v

    @model_validator(mode="after")
    def _table_sorted(self):
        rows = self.along_cable
        if rows is not None:
            if len(rows) < 2:
                raise ValueError(
                    f"aerodynamics.along_cable has {len(rows)} row(s); at least 2 are needed")
            z = [r.z_over_L for r in rows]
            if any(b <= a for a, b in zip(z, z[1:])):
                raise ValueError(
                    f"aerodynamics.along_cable z_over_L = {z} must increase strictly")
            if z[0] != 0.0 or z[-1] != 1.0:
                raise ValueError(
                    f"aerodynamics.along_cable z_over_L = {z} must run from 0 to 1 "
                    "(the table is interpolated, never extrapolated)")
            has_w = [r.width is not None for r in rows]
            if any(has_w) and not all(has_w):
                raise ValueError("aerodynamics.along_cable width must be given on every row or on none")
        return self


class WindSpeedRange(_Model):
    """Reference wind speeds U(z_e) [m/s]: start, stop (inclusive) and step."""

    start: NonNegativeReal
    stop: PositiveReal
    step: PositiveReal

    @model_validator(mode="after")
    def _non_empty(self):
        if self.stop <= self.start:
            raise ValueError(
                f"analysis.wind_speed: stop = {self.stop} must exceed start = {self.start} "
                "(the range would be empty)")
        n = (self.stop - self.start) / self.step
        if abs(n - round(n)) > 1e-9 * max(1.0, n):
            raise ValueError(
                f"analysis.wind_speed.step = {self.step} must divide stop - start = "
                f"{self.stop - self.start} into whole steps")
        return self

    def values(self) -> np.ndarray:
        """The grid of reference wind speeds [m/s], stop included."""
        n = int(round((self.stop - self.start) / self.step))
        return self.start + self.step * np.arange(n + 1)


class AnalysisParams(_Model):
    n_modes: Annotated[int, Field(strict=True, ge=1, le=400)] = Field(
        description="Modes retained per plane")
    modal_method: Literal["asymptotic", "exact"] = "asymptotic"
    cases: tuple[Literal[CASES], ...] = Field(default=("1.i", "1.ii", "1.i.r", "1.ii.r"))
    wind_speed: WindSpeedRange
    reduced_velocity_threshold: PositiveReal = Field(
        20.0, description="Below this U/(f b) at onset the quasi-steady result is flagged")

    @field_validator("cases", mode="before")
    @classmethod
    def _cases_as_tuple(cls, v):
        if isinstance(v, list):
            v = tuple(v)
        if isinstance(v, tuple):
            if len(v) == 0:
                raise ValueError("analysis.cases is empty; give at least one of " + ", ".join(CASES))
            if len(set(v)) != len(v):
                raise ValueError(f"analysis.cases = {list(v)} names a case twice")
        return v


class Params(_Model):
    """A whole study: cable, dampers, wind, aerodynamics and analysis settings."""

    name: str
    description: str = ""
    cable: CableParams
    dampers: tuple[DamperParams, ...] = ()
    wind: WindParams
    aerodynamics: AeroParams
    analysis: AnalysisParams

    @field_validator("dampers", mode="before")
    @classmethod
    def _dampers_as_tuple(cls, v):
        if v is None:
            return ()
        return tuple(v) if isinstance(v, list) else v

    @model_validator(mode="after")
    def _one_damper_per_plane(self):
        planes = [d.plane for d in self.dampers]
        for p in ("x", "y"):
            if planes.count(p) > 1:
                raise ValueError(
                    f"dampers: {planes.count(p)} dampers in plane {p!r}; at most one per plane is allowed")
        return self

    def damper(self, plane: str) -> DamperParams | None:
        """The damper of `plane` ('x' or 'y'), or None."""
        for d in self.dampers:
            if d.plane == plane:
                return d
        return None


# ----------------------------------------------------------------------------------------
# YAML reading: PyYAML (YAML 1.1) reads 3.69e6 as a string; YAML 1.2 reads it as a float.
_FLOAT_RE = re.compile(
    r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""",
    re.X,
)


class _Loader(yaml.SafeLoader):
    pass


_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_RE, list("-+0123456789."))


def _yaml_load(text: str) -> Any:
    return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass


def _describe_allowed(model: type[BaseModel]) -> str:
    return ", ".join(model.model_fields)


def _model_at(loc: tuple) -> type[BaseModel] | None:
    """The pydantic model class that holds the location `loc` (for unknown-key messages)."""
    model: Any = Params
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part) if isinstance(model, type) and issubclass(model, BaseModel) else None
        if field is None:
            return None
        ann = field.annotation
        candidates = [ann, *getattr(ann, "__args__", ())]
        nxt = None
        for c in candidates:
            for cc in [c, *getattr(c, "__args__", ())]:
                if isinstance(cc, type) and issubclass(cc, BaseModel):
                    nxt = cc
        if nxt is None:
            return None
        model = nxt
    return model


def _format_error(exc: ValidationError) -> str:
    err = exc.errors(include_url=False)[0]
    loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and ("[" in p or p in {"literal", "float", "str"})))
    key = ".".join(str(p) for p in loc) or "<top level>"
    kind = err["type"]
    value = err.get("input")
    if kind == "missing":
        return f"{key}: required key is missing"
    if kind == "extra_forbidden":
        model = _model_at(loc)
        allowed = f" (allowed keys: {_describe_allowed(model)})" if model else ""
        return f"{key}: unknown key{allowed}"
    if kind == "value_error":
        msg = str(err.get("ctx", {}).get("error", err["msg"]))
        if key == "<top level>" or msg.startswith(key.split(".")[0]):
            return msg  # a model-level check that names its keys itself
        return f"{key} = {value!r}: {msg}"
    msg = err["msg"]
    if kind == "finite_number":
        msg = "must be a finite number, not NaN or infinity"
    return f"{key} = {value!r}: {msg}"


def parse_params(data: Mapping[str, Any]) -> Params:
    """Validate a mapping (as read from YAML) into :class:`Params`."""
    if not isinstance(data, Mapping):
        raise ParameterError(f"parameters must be a mapping of keys to values, got {type(data).__name__}")
    try:
        return Params.model_validate(dict(data))
    except ValidationError as exc:
        raise ParameterError(_format_error(exc)) from None


def _parse_override(item: str) -> tuple[str, Any]:
    if "=" not in item:
        raise ParameterError(f"override {item!r}: expected KEY=VALUE, e.g. dampers.0.position=0.05")
    key, _, text = item.partition("=")
    key = key.strip()
    if not key:
        raise ParameterError(f"override {item!r}: the key is empty")
    try:
        value = _yaml_load(text) if text.strip() else ""
    except yaml.YAMLError as exc:
        raise ParameterError(f"override {key}={text!r}: not a YAML value ({exc.problem})") from None
    return key, value


def apply_overrides(data: dict, overrides: Mapping[str, Any] | Iterable[str] | None) -> dict:
    """Return a copy of `data` with dotted-key overrides applied.

    `overrides` is a mapping ``{"dampers.0.position": 0.05}`` or an iterable of
    ``"KEY=VALUE"`` strings (VALUE read as YAML). List items are addressed by index.
    """
    import copy

    data = copy.deepcopy(data)
    if overrides is None:
        return data
    items = overrides.items() if isinstance(overrides, Mapping) else map(_parse_override, overrides)
    for key, value in items:
        parts = key.split(".")
        node: Any = data
        for i, part in enumerate(parts):
            last = i == len(parts) - 1
            where = ".".join(parts[: i + 1])
            if isinstance(node, list):
                if not re.fullmatch(r"\d+", part):
                    raise ParameterError(f"override {key}: {where} must be a list index (0 to {len(node) - 1})")
                idx = int(part)
                if idx >= len(node):
                    raise ParameterError(
                        f"override {key}: index {idx} is out of range; {'.'.join(parts[:i]) or 'list'} "
                        f"has {len(node)} item(s)")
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
                raise ParameterError(f"override {key}: {'.'.join(parts[:i])} is a value, not a mapping or list")
    return data


def load_params(path: str | Path, overrides: Mapping[str, Any] | Iterable[str] | None = None) -> Params:
    """Load a study's YAML file into validated, frozen :class:`Params`.

    Parameters
    ----------
    path : str or Path
        The YAML file (see ``params/paper.yaml``).
    overrides : mapping or iterable of str, optional
        Dotted-key overrides, ``{"dampers.0.position": 0.05}`` or ``["dampers.0.position=0.05"]``.

    Raises
    ------
    ParameterError
        For a missing file, unreadable YAML or any invalid value; the message names
        the key, the value and what is allowed.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ParameterError(f"parameter file {str(path)!r} does not exist") from None
    except OSError as exc:
        raise ParameterError(f"parameter file {str(path)!r} cannot be read: {exc.strerror}") from None
    try:
        data = _yaml_load(text)
    except yaml.YAMLError as exc:
        raise ParameterError(f"parameter file {str(path)!r} is not valid YAML: {exc}") from None
    if not isinstance(data, dict):
        raise ParameterError(f"parameter file {str(path)!r} must hold a mapping of keys, not {type(data).__name__}")
    return parse_params(apply_overrides(data, overrides))


def with_overrides(params: Params, overrides: Mapping[str, Any] | Iterable[str]) -> Params:
    """`params` with dotted-key overrides (as :func:`load_params` takes them), validated."""
    return parse_params(apply_overrides(params.model_dump(mode="json"), overrides))


def params_to_yaml(params: Params) -> str:
    """The parameters as YAML text (recorded in every artefact)."""
    return yaml.safe_dump(params.model_dump(mode="json"), sort_keys=False)
