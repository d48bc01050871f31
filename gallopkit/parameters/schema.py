"""Study parameters: one YAML file per study, validated into frozen objects.

The key names are the contract shared by the command line, the notebooks and the
tests (see ``params/paper.yaml``). Every invalid input raises
:class:`ParameterError` with one line that names the key (dotted, list items by index),
the value (shortened to 80 characters) and what is allowed; nothing is clipped or ignored.

Reading YAML
------------
Files and ``--set`` values are read as YAML 1.2 (core schema): ``true``/``false`` are the
only booleans (``yes``, ``no``, ``on``, ``off`` are text), ``~``/``null`` and an empty value
are null, numbers are decimal (``3.69e6`` is a float). Forms that YAML 1.1 readers take as
numbers, but that are not plain decimals here -- leading zeros (``010``, octal 8 in YAML
1.1), ``0o17``, ``0x1F``, ``0b101``, digit separators (``215_11``) and base 60 (``1:30``,
90 in YAML 1.1) -- are text, so a numeric key given one of them is an error that says so.
A key given twice in one mapping is an error naming both lines. Explicit tags other than
the core ones (``!!binary``, ``!!set``, ...) and merge keys (``<<``) are refused.

Limits (module constants): a parameter file is at most :data:`MAX_FILE_BYTES`, nests at
most :data:`MAX_NESTING` levels and holds at most :data:`MAX_YAML_VALUES` values counted
after alias expansion (aliases ``*name`` are allowed, each expansion counts, so an alias
"bomb" is refused in microseconds); the wind-speed grid has at most
:data:`MAX_WIND_SPEEDS` points and the eigenvalue grid (wind speeds x cases x 2 n_modes)
at most :data:`MAX_EIGENVALUE_GRID` values; ``aerodynamics.along_cable`` at most
:data:`MAX_TABLE_ROWS` rows. :data:`MAX_FE_ELEMENTS` and :data:`MAX_SWEEP_POINTS` bound
the command line's ``--elements`` and ``--vary``. Every physical value has a range (the
field descriptions; :func:`allowed`) wide enough for any real cable, narrow enough that no
derived quantity overflows.
"""
from __future__ import annotations

import copy
import difflib
import math
import unicodedata
import os
import re
import reprlib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, Literal, Optional, Union

import numpy as np
import yaml

from .dampers import static_stiffness
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticUndefined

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
    "ReferenceParams",
    "ReferenceStatements",
    "CouplingStatement",
    "CASES",
    "MAX_FILE_BYTES",
    "MAX_NESTING",
    "MAX_YAML_VALUES",
    "MAX_WIND_SPEEDS",
    "MAX_EIGENVALUE_GRID",
    "MAX_TABLE_ROWS",
    "MAX_FE_ELEMENTS",
    "MIN_FE_ELEMENTS",
    "MAX_BENDING_STIFFNESS",
    "MAX_AXIAL_STIFFNESS",
    "check_modal_method",
    "MAX_SWEEP_POINTS",
    "MAX_OVERRIDES",
    "MAX_DAMPER_COEFFICIENT",
    "MAX_WIND_SPEED",
    "allowed",
    "check_sweep_points",
    "load_params",
    "parse_params",
    "apply_overrides",
    "params_to_yaml",
    "with_overrides",
]

#: Every analysis case of docs/theory.md, the cases table (paper's Case 1 and Case 2) and ``full``.
CASES = ("1.i", "1.ii", "1.i.r", "1.ii.r", "2.i", "2.ii", "2.iii", "full")

#: Largest parameter file read [bytes] (the paper's is 2 kB).
MAX_FILE_BYTES = 1_000_000
#: Deepest nesting of mappings and lists in a parameter file or a ``--set`` value.
MAX_NESTING = 20
#: Most values (scalars, mappings, lists) in one YAML document, counted after alias expansion.
MAX_YAML_VALUES = 100_000
#: Most points of the wind-speed grid ``analysis.wind_speed`` (e.g. 0 to 100 m/s in 0.01 m/s).
MAX_WIND_SPEEDS = 10_001
#: Most values of the eigenvalue dataset: wind speeds x cases x 2 n_modes (about 64 bytes each).
MAX_EIGENVALUE_GRID = 10_000_000
#: Most rows of ``aerodynamics.along_cable``.
MAX_TABLE_ROWS = 1000
#: Most finite elements of one mesh (``gallopkit critical --solver fe --elements``; 20000 take ~1 min).
MAX_FE_ELEMENTS = 50_000
#: Largest bending stiffness EI [N m2].
MAX_BENDING_STIFFNESS = 1e12
#: Largest axial stiffness EA [N].
MAX_AXIAL_STIFFNESS = 1e13
#: Most points of a sweep grid (``gallopkit sweep --vary``, the product of the counts).
MAX_SWEEP_POINTS = 1_000_000
#: Most overrides in one call.
MAX_OVERRIDES = 10_000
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


def _clip(text: str, n: int = MAX_ECHO) -> str:
    text = _printable(str(text))
    return text if len(text) <= n else text[: n - 3] + "..."


_REPR = reprlib.Repr()
_REPR.maxlevel = 3
_REPR.maxstring = _REPR.maxother = _REPR.maxlong = MAX_ECHO
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = _REPR.maxfrozenset = _REPR.maxarray = 8


def _short(value: Any, n: int = MAX_ECHO) -> str:
    """repr(value), bounded: at most `n` characters, never recursing deeply."""
    try:
        text = _REPR.repr(value)
    except Exception:  # a value whose repr fails still gets a message
        text = f"<{type(value).__name__}>"
    return _clip(text, n)


def _file_name(path: Any) -> str:
    text = str(path)
    if len(text) > 120:  # keep the file name's end
        text = text[:40] + "..." + text[-77:]
    return _printable(repr(text))


def one_line(message: object, n: int = MAX_MESSAGE) -> str:
    """`message` as one printable line of at most `n` characters."""
    return _clip(" ".join(str(message).splitlines()), n)


class ParameterError(ValueError):
    """An invalid study parameter; the message names the key, the value and what is allowed.

    The message is always one line of at most :data:`MAX_MESSAGE` characters.
    """

    def __init__(self, message: object = ""):
        super().__init__(one_line(message))


# ----------------------------------------------------------------------------------------
# Numbers with a documented range
def _g(x: float) -> str:
    return f"{x:g}"


def _range(lo, hi, *, gt=False, lt=False, unit="", default=PydanticUndefined, description="", integer=False):
    """A Field for a real (or integer) in [lo, hi] (open ends with gt/lt), its range in the
    description and in ``json_schema_extra['allowed']`` (a template with ``{name}``)."""
    text = f"{_g(lo)} {'<' if gt else '<='} {{name}} {'<' if lt else '<='} {_g(hi)}" + (f" [{unit}]" if unit else "")
    kw = {"gt" if gt else "ge": lo, "lt" if lt else "le": hi}
    if not integer:
        kw["allow_inf_nan"] = False
    desc = (f"{description}; " if description else "") + "allowed " + text.replace("{name}", "x")
    return Field(default, description=desc, strict=True, json_schema_extra={"allowed": text}, **kw)


def _allowed_text(field, name: str) -> str | None:
    extra = getattr(field, "json_schema_extra", None)
    if isinstance(extra, dict) and "allowed" in extra:
        return str(extra["allowed"]).replace("{name}", name)
    return None


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    @field_validator("*", mode="after")
    @classmethod
    def _printable_text(cls, v):
        # text is echoed in headers, messages and file attributes: no control characters
        # (a YAML escape such as "\x1b[31m" would reach the terminal)
        if isinstance(v, str) and any(unicodedata.category(ch) == "Cc" for ch in v):
            raise ValueError("must be printable text (no control characters such as newlines or escapes)")
        return v


class CableParams(_Model):
    """The taut cable (docs/theory.md (1)-(4), nomenclature and conventions)."""

    length: float = _range(1e-3, 1e5, unit="m", description="Cable length L")
    tension: float = _range(1.0, 1e10, unit="N", description="Tension T")
    mass_per_length: float = _range(1e-3, 1e5, unit="kg/m", description="Mass per unit length m")
    width: float = _range(1e-3, 10.0, unit="m", description="Reference width b of the cross-section")
    inclination: float = _range(0.0, 90.0, unit="deg", description="Inclination from the horizontal")
    anchorage_height: float = _range(0.0, 1e4, unit="m",
                                     description="Height of the lower anchorage (z = 0) above ground")
    structural_damping_ratio: float = _range(
        0.0, 1.0, lt=True, default=0.0,
        description="Inherent damping ratio, classical, every mode and both planes [-]")
    bending_stiffness: float = _range(
        0.0, MAX_BENDING_STIFFNESS, unit="N m2", default=0.0,
        description="Bending stiffness EI (docs/theory.md (B1)); 0 = taut string")
    end_conditions: Literal["pinned", "clamped"] = Field(
        "pinned", description="Ends of a cable with bending stiffness: pinned (q = q'' = 0) or clamped "
                              "(q = q' = 0), docs/theory.md (B1); no effect when bending_stiffness = 0")
    axial_stiffness: float | None = _range(
        1.0, MAX_AXIAL_STIFFNESS, unit="N", default=None,
        description="Axial stiffness EA; given, Irvine's sag stiffness acts in the y-plane (docs/theory.md (B7))")
    gravity: float = _range(0.0, 100.0, unit="m s-2", default=9.81,
                            description="Acceleration of gravity g, for the sag (with axial_stiffness)")

    @property
    def taut_string(self) -> bool:
        """No bending stiffness and no sag stiffness: the taut string of Eqs. (1)-(4)."""
        return self.bending_stiffness == 0.0 and self.sag_stiffness == 0.0

    @property
    def sag_load(self) -> float:
        """mg cos(theta)/T [1/m], the curvature of the static profile (docs/theory.md (B7))."""
        return self.mass_per_length * self.gravity * math.cos(math.radians(self.inclination)) / self.tension

    @property
    def effective_length(self) -> float:
        """L_e = L (1 + 8 (f_s/L)^2), f_s = mg cos(theta) L^2 / (8 T) the mid-span sag [m] (docs/theory.md (B7))."""
        fs = self.sag_load * self.length ** 2 / 8.0
        return self.length * (1.0 + 8.0 * (fs / self.length) ** 2)

    @property
    def sag_stiffness(self) -> float:
        """(EA/L_e)(mg cos(theta)/T)^2 [N/m^3], the factor of the rank-one term b b^T of
        docs/theory.md (B7); 0 without axial_stiffness."""
        if self.axial_stiffness is None:
            return 0.0
        return self.axial_stiffness / self.effective_length * self.sag_load ** 2

    @property
    def irvine_parameter(self) -> float:
        """Irvine's lambda^2 = (mg L cos(theta)/T)^2 L/(T L_e/EA) [-] (docs/theory.md (B8)); 0 without axial_stiffness."""
        return self.sag_stiffness * self.length ** 3 / self.tension

    @property
    def bending_parameter(self) -> float:
        """epsilon = L sqrt(T/EI) [-] (docs/theory.md (B1)); inf for a taut string."""
        return math.inf if self.bending_stiffness == 0.0 else self.length * math.sqrt(
            self.tension / self.bending_stiffness)

    @property
    def wave_speed(self) -> float:
        """c_s = sqrt(T/m) [m/s]."""
        return math.sqrt(self.tension / self.mass_per_length)

    @property
    def impedance(self) -> float:
        """sqrt(T m) [N s/m], the scale of the damper coefficient (eta = c / sqrt(T m))."""
        return math.sqrt(self.tension * self.mass_per_length)


#: Largest damper coefficient [N s/m] (the eta = c / sqrt(T m) of any cable stays finite).
MAX_DAMPER_COEFFICIENT = 1e12
#: Largest magnitude of a device stiffness or support stiffness [N/m].
MAX_DAMPER_STIFFNESS = 1e13
#: Largest device inertance [kg].
MAX_DAMPER_INERTANCE = 1e9
_COEFFICIENT_ALLOWED = (f"'optimal', 'maximise' or 0 <= {{name}} <= {_g(MAX_DAMPER_COEFFICIENT)} [N s/m]")


class DamperParams(_Model):
    """A damping device at z = d (docs: theory, dampers as point impedances).

    A dashpot ``coefficient`` in parallel with a spring ``stiffness`` and an inerter
    ``inertance`` (or, with ``loss_factor``, a high-damping rubber spring), the whole in
    series with a bracket of ``support_stiffness``; it acts along ``plane`` ('x' or 'y') or
    along ``direction`` (degrees from the y axis toward x, an inclined device).
    """

    position: float = _range(0.0, 1.0, gt=True, lt=True, unit="d/L", description="Damper position d/L")
    plane: Optional[Literal["x", "y"]] = Field(
        None, description="Plane the device acts in ('x' or 'y'); or give direction")
    direction: Optional[float] = _range(
        -90.0, 90.0, unit="deg", default=None,
        description="Direction of an inclined device, degrees from the y axis toward x (0 = y, 90 = x)")
    coefficient: Union[Literal["optimal", "maximise"], float] = Field(
        description="Damper coefficient c [N s/m]; 'optimal' (Krenk optimum, Eq. 42, for tuned_mode) or "
                    "'maximise' (the c that maximises the damping of tuned_mode); allowed "
                    + _COEFFICIENT_ALLOWED.replace("{name}", "c"),
        json_schema_extra={"allowed": _COEFFICIENT_ALLOWED})
    stiffness: float = _range(-MAX_DAMPER_STIFFNESS, MAX_DAMPER_STIFFNESS, unit="N/m", default=0.0,
                              description="Spring k in parallel with the dashpot (negative allowed)")
    inertance: float = _range(0.0, MAX_DAMPER_INERTANCE, unit="kg", default=0.0,
                              description="Damper mass or inerter b")
    support_stiffness: Optional[float] = _range(
        0.0, MAX_DAMPER_STIFFNESS, gt=True, unit="N/m", default=None,
        description="Bracket spring k_s in series with the device; null = rigid")
    loss_factor: Optional[float] = _range(
        0.0, 10.0, gt=True, default=None,
        description="Loss factor phi of a high-damping rubber spring k(1 + i phi) (needs stiffness > 0)")
    tuned_mode: int = _range(1, 1000, default=1, integer=True, description="Mode the coefficient tunes")

    @field_validator("coefficient", mode="before")
    @classmethod
    def _coefficient(cls, v):
        ok = v in ("optimal", "maximise") if isinstance(v, str) else (
            isinstance(v, (int, float)) and not isinstance(v, bool)
            and math.isfinite(v) and 0 <= v <= MAX_DAMPER_COEFFICIENT)
        if not ok:
            raise ValueError("allowed is " + _COEFFICIENT_ALLOWED.replace("{name}", "coefficient"))
        return v

    @field_validator("direction", mode="after")
    @classmethod
    def _one_of_plane_direction(cls, v, info):
        if v is not None and info.data.get("plane") is not None:
            raise ValueError(f"give plane or direction, not both (plane = {info.data['plane']!r})")
        return v

    @field_validator("support_stiffness", mode="after")
    @classmethod
    def _bracket_node_stable(cls, v, info):
        k = info.data.get("stiffness", 0.0)
        if v is not None and k < 0.0 and v + k <= 0.0:
            raise ValueError(f"with stiffness = {_g(k)} the bracket node is statically unstable: "
                             "allowed is support_stiffness > -stiffness")
        return v

    @field_validator("loss_factor", mode="after")
    @classmethod
    def _rubber_needs_stiffness(cls, v, info):
        k = info.data.get("stiffness", 0.0)
        if v is not None and not k > 0.0:
            raise ValueError(f"a loss factor needs stiffness > 0 (a rubber spring k(1 + i phi)), "
                             f"but stiffness = {_g(k)}")
        return v

    @model_validator(mode="after")
    def _plane_or_direction(self):
        if self.plane is None and self.direction is None:
            raise ValueError("give the plane ('x' or 'y') or the direction (deg from y toward x) of the device")
        return self

    @property
    def angle(self) -> float:
        """Direction of action [deg from the y axis toward x]: 0 for plane y, 90 for plane x."""
        if self.direction is not None:
            return float(self.direction)
        return 90.0 if self.plane == "x" else 0.0

    @property
    def principal_plane(self) -> str | None:
        """'x' or 'y' when the device acts in a principal plane (also for direction 0 or
        +-90), else None (an inclined device couples the planes)."""
        a = self.angle
        if a == 0.0:
            return "y"
        if abs(a) == 90.0:
            return "x"
        return None

    @property
    def is_viscous(self) -> bool:
        """A plain dashpot (the paper's device): no spring, mass, rubber or bracket."""
        return (self.stiffness == 0.0 and self.inertance == 0.0 and self.support_stiffness is None
                and self.loss_factor is None)


class WindParams(_Model):
    """Mean wind profile and direction (Eqs. 31, 41)."""

    profile: Literal["log", "power", "uniform"]
    roughness_length: float | None = _range(1e-6, 10.0, unit="m", default=None,
                                            description="z0 for the log profile")
    exponent: float | None = _range(1e-3, 1.0, default=None, description="alpha for the power profile [-]")
    reference_height: float = _range(1e-3, 1e4, unit="m", description="Reference height z_e")
    air_density: float = _range(0.1, 10.0, unit="kg/m3", description="Air density rho")
    angle: float = _range(-360.0, 360.0, unit="deg", default=0.0, description="Wind direction from the x axis")
    yaw: float | None = _range(
        -360.0, 360.0, unit="deg", default=None,
        description="Horizontal wind direction from the cable's vertical plane (90 = normal to it, the paper); "
                    "null = the flow along `angle` in the cross-section (docs/theory.md (W1)-(W3))")
    kinematic_viscosity: float = _range(1e-7, 1e-3, unit="m2/s", default=1.5e-5,
                                        description="Kinematic viscosity of air, for Reynolds numbers")

    @model_validator(mode="after")
    def _profile_needs(self):
        if self.yaw is not None and self.angle != 0.0:
            raise ValueError(f"wind.yaw = {_g(self.yaw)} and wind.angle = {_g(self.angle)}: give yaw (a horizontal "
                             "wind on the inclined cable) or angle (the flow direction in the cross-section), "
                             "not both")
        if self.profile == "log" and self.roughness_length is None:
            raise ValueError("wind.roughness_length is required for profile 'log' (a length > 0 in m)")
        if self.profile == "power" and self.exponent is None:
            raise ValueError("wind.exponent is required for profile 'power' (a number > 0)")
        if self.profile == "log" and self.reference_height <= self.roughness_length:
            raise ValueError(
                f"wind.reference_height = {self.reference_height} must exceed "
                f"wind.roughness_length = {self.roughness_length} for a log profile")
        return self


_COEF = dict(unit="-", description="Force coefficient")
_SLOPE = dict(unit="1/rad", description="Slope of the force coefficient")


class AeroRow(_Model):
    """One row of aerodynamic coefficients at a station z/L along the cable."""

    z_over_L: float = _range(0.0, 1.0, unit="-", description="Station z/L")
    drag: float = _range(-100.0, 100.0, **_COEF)
    lift: float = _range(-100.0, 100.0, **_COEF)
    drag_slope: float = _range(-1000.0, 1000.0, **_SLOPE)
    lift_slope: float = _range(-1000.0, 1000.0, **_SLOPE)
    width: float | None = _range(1e-3, 10.0, unit="m", default=None, description="Reference width b here")


def _bounded_rows(v, name: str):
    """A list of table rows as a tuple, refusing more than MAX_TABLE_ROWS."""
    if isinstance(v, (list, tuple)) and len(v) > MAX_TABLE_ROWS:
        raise ValueError(f"{name} has {len(v)} rows; at most {MAX_TABLE_ROWS} are allowed")
    return tuple(v) if isinstance(v, list) else v


class AeroTableRow(_Model):
    """One row of a measured coefficient table: at an angle of attack and/or a Reynolds number."""

    angle_of_attack: float | None = _range(-360.0, 360.0, unit="deg", default=None,
                                           description="Angle of attack alpha of the section")
    reynolds: float | None = _range(1.0, 1e9, unit="-", default=None, description="Reynolds number U_N b / nu")
    drag: float = _range(-100.0, 100.0, **_COEF)
    lift: float = _range(-100.0, 100.0, **_COEF)
    width: float | None = _range(1e-3, 10.0, unit="m", default=None, description="Reference width b (all rows)")


#: Fewest distinct values of alpha (or of Re) in a coefficient table (a cubic smoothing spline needs 5).
MIN_TABLE_POINTS = 5


class AeroParams(_Model):
    """Quasi-steady aerodynamic coefficients (Eq. 23); slopes per radian. Constants (or an
    along-cable table of constants), or a measured table over the angle of attack and/or the
    Reynolds number (docs/theory.md (W4)-(W6))."""

    source: str = ""
    drag: float | None = _range(-100.0, 100.0, default=None, **_COEF)
    lift: float | None = _range(-100.0, 100.0, default=None, **_COEF)
    drag_slope: float | None = _range(-1000.0, 1000.0, default=None, **_SLOPE)
    lift_slope: float | None = _range(-1000.0, 1000.0, default=None, **_SLOPE)
    along_cable: tuple[AeroRow, ...] | None = Field(
        None, description=f"Table over z/L, linearly interpolated; replaces the constants; 2 to {MAX_TABLE_ROWS} rows")
    table: tuple[AeroTableRow, ...] | None = Field(
        None, description="Measured coefficients over angle_of_attack [deg] and/or reynolds (a CSV file, read "
                          "relative to the parameter file, or rows); slopes by smoothing splines (docs/theory.md "
                          "(W6)); replaces the constants")
    table_file: str = Field("", description="The CSV file the table was read from (informational)")
    section_angle: float = _range(-360.0, 360.0, unit="deg", default=0.0,
                                  description="Angle of attack of the section when the normal flow is along x")
    reynolds_dependence: bool = Field(
        False, description="Include the Reynolds-number derivative terms of docs/theory.md (W5) (needs reynolds "
                           "in the table)")

    @field_validator("table", mode="before")
    @classmethod
    def _table_rows(cls, v):
        return _bounded_rows(v, "aerodynamics.table")

    @model_validator(mode="after")
    def _constants_or_table(self):
        consts = {k: getattr(self, k) for k in ("drag", "lift", "drag_slope", "lift_slope")}
        given = [k for k, v in consts.items() if v is not None]
        rows = self.table
        if rows is None:
            if len(given) != 4:
                missing = [k for k in consts if consts[k] is None]
                raise ValueError(f"aerodynamics: {', '.join(missing)} missing; give the four constants drag, lift, "
                                 "drag_slope, lift_slope, or a table")
            if self.reynolds_dependence:
                raise ValueError("aerodynamics.reynolds_dependence = true needs a table with a reynolds column")
            return self
        if given:
            raise ValueError(f"aerodynamics: both constants ({', '.join(given)}) and a table are given; give one")
        if self.along_cable is not None:
            raise ValueError("aerodynamics: both along_cable and table are given; give one")
        for col in ("angle_of_attack", "reynolds", "width"):
            has = [getattr(r, col) is not None for r in rows]
            if any(has) and not all(has):
                raise ValueError(f"aerodynamics.table: {col} must be given on every row or on none")
        alpha = rows[0].angle_of_attack is not None
        re = rows[0].reynolds is not None
        if not (alpha or re):
            raise ValueError("aerodynamics.table needs an angle_of_attack or a reynolds column (or both)")
        if self.reynolds_dependence and not re:
            raise ValueError("aerodynamics.reynolds_dependence = true needs a reynolds column in the table")
        keys = [(r.angle_of_attack, r.reynolds) for r in rows]
        if len(set(keys)) != len(keys):
            raise ValueError("aerodynamics.table: a point (angle_of_attack, reynolds) is given twice")
        a_vals = sorted({r.angle_of_attack for r in rows}) if alpha else [None]
        r_vals = sorted({r.reynolds for r in rows}) if re else [None]
        if len(keys) != len(a_vals) * len(r_vals):
            raise ValueError(f"aerodynamics.table: {len(keys)} rows do not fill the grid of {len(a_vals)} angles x "
                             f"{len(r_vals)} Reynolds numbers (every angle at every Reynolds number)")
        for name, vals in (("angle_of_attack", a_vals), ("reynolds", r_vals)):
            if vals != [None] and len(vals) < MIN_TABLE_POINTS:
                raise ValueError(f"aerodynamics.table has {len(vals)} distinct {name} values; at least "
                                 f"{MIN_TABLE_POINTS} are needed (a cubic smoothing spline)")
        if rows[0].width is not None and len({r.width for r in rows}) != 1:
            raise ValueError("aerodynamics.table: width must be the same on every row (the section's reference width)")
        return self

    @field_validator("along_cable", mode="before")
    @classmethod
    def _rows_as_tuple(cls, v):
        return _bounded_rows(v, "aerodynamics.along_cable")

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
                    f"aerodynamics.along_cable z_over_L = {_short(z)} must increase strictly")
            if z[0] != 0.0 or z[-1] != 1.0:
                raise ValueError(
                    f"aerodynamics.along_cable z_over_L = {_short(z)} must run from 0 to 1 "
                    "(the table is interpolated, never extrapolated)")
            has_w = [r.width is not None for r in rows]
            if any(has_w) and not all(has_w):
                raise ValueError("aerodynamics.along_cable width must be given on every row or on none")
        return self


#: Highest reference wind speed searched or tabulated [m/s].
MAX_WIND_SPEED = 1000.0


class WindSpeedRange(_Model):
    """Reference wind speeds U(z_e) [m/s]: start, stop (inclusive) and step."""

    start: float = _range(0.0, MAX_WIND_SPEED, unit="m/s", description="First wind speed")
    stop: float = _range(0.0, MAX_WIND_SPEED, gt=True, unit="m/s",
                         description="Last wind speed, the end of the critical-speed search")
    step: float = _range(0.0, MAX_WIND_SPEED, gt=True, unit="m/s",
                         description=f"Step; at most {MAX_WIND_SPEEDS} points in the grid")

    @model_validator(mode="after")
    def _non_empty(self):
        if self.stop <= self.start:
            raise ValueError(
                f"analysis.wind_speed: stop = {self.stop} must exceed start = {self.start} "
                "(the range would be empty)")
        n = (self.stop - self.start) / self.step
        if n + 1 > MAX_WIND_SPEEDS + 1e-6:
            raise ValueError(
                f"analysis.wind_speed.step = {self.step} gives {n + 1:.4g} wind speeds from {self.start} to "
                f"{self.stop} m/s; at most {MAX_WIND_SPEEDS} are allowed (a step >= "
                f"{_g((self.stop - self.start) / (MAX_WIND_SPEEDS - 1))} m/s)")
        if abs(n - round(n)) > 1e-9 * max(1.0, n):
            raise ValueError(
                f"analysis.wind_speed.step = {self.step} must divide stop - start = "
                f"{self.stop - self.start} into whole steps")
        return self

    @property
    def size(self) -> int:
        """Points of the grid."""
        return int(round((self.stop - self.start) / self.step)) + 1

    def values(self) -> np.ndarray:
        """The grid of reference wind speeds [m/s], stop included."""
        return self.start + self.step * np.arange(self.size)


#: Fewest elements of a given FE mesh.
MIN_FE_ELEMENTS = 4
_ELEMENTS_ALLOWED = f"'auto' or an integer {MIN_FE_ELEMENTS} <= {{name}} <= {MAX_FE_ELEMENTS}"


class AnalysisParams(_Model):
    n_modes: int = _range(1, 400, integer=True, description="Modes retained per plane")
    modal_method: Literal["asymptotic", "exact", "fe"] = Field(
        "asymptotic", description="Complex modes: 'asymptotic' (Eq. 13 / D7), 'exact' (roots of the taut string "
                                  "with its devices) or 'fe' (the finite-element modes of any cable, "
                                  "docs/theory.md (F1)-(F6))")
    elements: Union[Literal["auto"], int] = Field(
        "auto", description="Elements of the FE modal basis along the cable: 'auto' (a graded mesh from the band "
                            "and the boundary layers, docs/theory.md (F5)) or a number; allowed "
                            + _ELEMENTS_ALLOWED.replace("{name}", "elements"),
        json_schema_extra={"allowed": _ELEMENTS_ALLOWED})

    @field_validator("elements", mode="before")
    @classmethod
    def _elements(cls, v):
        ok = v == "auto" if isinstance(v, str) else (
            isinstance(v, int) and not isinstance(v, bool) and MIN_FE_ELEMENTS <= v <= MAX_FE_ELEMENTS)
        if not ok:
            raise ValueError("allowed is " + _ELEMENTS_ALLOWED.replace("{name}", "elements"))
        return v
    cases: tuple[Literal[CASES], ...] = Field(default=("1.i", "1.ii", "1.i.r", "1.ii.r"))
    wind_speed: WindSpeedRange
    reduced_velocity_threshold: float = _range(
        0.0, 1e6, gt=True, default=20.0, description="Below this U/(f b) at onset the quasi-steady result is flagged")

    @field_validator("cases", mode="before")
    @classmethod
    def _cases_as_tuple(cls, v):
        if isinstance(v, list):
            v = tuple(v)
        if isinstance(v, tuple):
            if len(v) == 0:
                raise ValueError("analysis.cases is empty; give at least one of " + ", ".join(CASES))
            if all(isinstance(c, str) for c in v) and len(set(v)) != len(v):
                raise ValueError(f"analysis.cases = {_short(list(v))} names a case twice")
        return v

    @model_validator(mode="after")
    def _grid_size(self):
        n = self.wind_speed.size * len(self.cases) * 2 * self.n_modes
        if n > MAX_EIGENVALUE_GRID:
            raise ValueError(
                f"analysis: {self.wind_speed.size} wind speeds x {len(self.cases)} cases x {2 * self.n_modes} modes "
                f"(2 n_modes) = {n:.3g} eigenvalues; at most {MAX_EIGENVALUE_GRID:.0e} are allowed "
                "(a larger analysis.wind_speed.step, fewer cases or modes)")
        return self


class CouplingStatement(_Model):
    """What a reference says about plane coupling for one set of aerodynamic coefficients
    (matched to a coefficient set by its four coefficients, to 1e-6)."""

    drag: float = _range(-100.0, 100.0, **_COEF)
    lift: float = _range(-100.0, 100.0, **_COEF)
    drag_slope: float = _range(-1000.0, 1000.0, **_SLOPE)
    lift_slope: float = _range(-1000.0, 1000.0, **_SLOPE)
    verdict: str = Field(min_length=1, description="The reference's words on plane coupling for this set")


class ReferenceStatements(_Model):
    """The reference's words that the findings set beside the computed numbers."""

    system_modes: dict[Literal[CASES], str] = Field(
        default_factory=dict, description="Per case: what the reference says of the system modes (the paper's Fig. 3)")
    cases: dict[Literal[CASES], str] = Field(
        default_factory=dict, description="Per case: what the reference reads from its figure (the paper's Fig. 4)")
    coupling_without_damper: Literal["hurts", "helps"] | None = Field(
        default=None, description="Whether plane coupling makes the undamped cable more (hurts) or less (helps) "
                                  "unstable, 2.ii against 2.iii")
    plane_coupling: tuple[CouplingStatement, ...] = ()


class ReferenceParams(_Model):
    """Published values for exactly this study (optional): the findings and tables compare
    against them only when they are given. They describe the file as written; a study of
    another cable gives none (or its own)."""

    source: str = Field(min_length=1, description="Where the values come from (citation)")
    label: str = Field(default="the reference", min_length=1,
                       description="How the sentences name the source, e.g. 'the paper'")
    critical_wind_speed: dict[Literal[CASES], float] = Field(
        default_factory=dict, description="Critical U(z_e) [m/s] per case, as published")
    statements: ReferenceStatements = Field(default_factory=ReferenceStatements)

    @field_validator("critical_wind_speed")
    @classmethod
    def _positive_speeds(cls, v):
        for case, u in v.items():
            if not (0.0 < u <= MAX_WIND_SPEED):
                raise ValueError(f"critical_wind_speed of case {case} = {_g(u)}: must be a wind speed in "
                                 f"(0, {_g(MAX_WIND_SPEED)}] m/s")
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
    reference: ReferenceParams | None = None

    @field_validator("dampers", mode="before")
    @classmethod
    def _dampers_as_tuple(cls, v):
        if v is None:
            return ()
        return tuple(v) if isinstance(v, list) else v

    @model_validator(mode="after")
    def _layout(self):
        seen = {}
        for i, d in enumerate(self.dampers):
            key = (d.position, d.angle % 180.0)
            if key in seen:
                raise ValueError(
                    f"dampers.{i} and dampers.{seen[key]}: two devices at position {_g(d.position)} acting in the "
                    f"same direction ({_g(d.angle)} deg from y); combine them into one device")
            seen[key] = i
        tuned = [i for i, d in enumerate(self.dampers) if d.coefficient == "maximise"]
        if len(tuned) > 1:
            raise ValueError(f"dampers.{tuned[1]}.coefficient = 'maximise': at most one device is maximised at a "
                             f"time (dampers.{tuned[0]} is too); give the others a number")
        _check_static_stability(self)
        check_log_profile(self)
        check_modal_method(self, self.analysis.modal_method)
        return self

    def damper(self, plane: str) -> DamperParams | None:
        """The one device acting in principal plane `plane` ('x' or 'y'), or None.

        Raises ParameterError when that plane has several devices or an inclined device acts
        on the cable (use :attr:`dampers` and the general modal basis then)."""
        ds = [d for d in self.dampers if d.principal_plane == plane]
        if len(ds) > 1 or any(d.principal_plane is None for d in self.dampers):
            raise ParameterError(f"dampers: the layout has {len(self.dampers)} devices "
                                 f"({', '.join(_g(d.angle) + ' deg' for d in self.dampers)}); "
                                 f"there is no single damper of plane {plane!r}")
        return ds[0] if ds else None


def check_modal_method(p: "Params", method: str) -> None:
    """Refuse a taut-string modal method ('exact', 'asymptotic') for a cable with bending
    stiffness or sag, which only the FE modes ('fe', docs/theory.md (F1)-(F6)) describe."""
    c = p.cable
    if method in ("exact", "asymptotic") and not c.taut_string:
        what = (f"cable.bending_stiffness = {_g(c.bending_stiffness)} N m2" if c.bending_stiffness > 0.0
                else f"cable.axial_stiffness = {_g(c.axial_stiffness)} N (Irvine's sag stiffness)")
        raise ParameterError(
            f"analysis.modal_method = {method!r} is for the taut string, but {what}; "
            "use modal_method: fe")


def check_log_profile(p: "Params") -> None:
    """Refuse a log profile (Eq. 41) that the cable reaches at or below the roughness length."""
    w, c = p.wind, p.cable
    if w.profile == "log":
        h_min = min(c.anchorage_height, c.anchorage_height + c.length * math.sin(math.radians(c.inclination)))
        if h_min <= w.roughness_length:
            raise ParameterError(
                f"cable.anchorage_height = {c.anchorage_height}: the cable reaches a height of {h_min} m, "
                f"at or below wind.roughness_length = {w.roughness_length} m, where the log profile "
                "(Eq. 41) is undefined; raise the anchorage or lower the roughness length")


def _check_static_stability(p: "Params") -> None:
    """Refuse devices whose static stiffness (negative springs) makes the cable unstable.

    The static stiffness at the device points is the inverse of the string's flexibility
    :math:`G(z_i, z_j) = z_<(L - z_>)/(T L)` in each plane plus each device's static stiffness
    :math:`K(0)` along its direction (docs: theory, dampers as point impedances); the cable is
    statically stable when that matrix is positive definite.
    """
    import numpy as np

    ds = p.dampers
    if not ds or all(d.stiffness >= 0.0 for d in ds):
        return
    T, L = p.cable.tension, p.cable.length
    # one node per distinct position (several devices at one point act on the same node)
    nodes = sorted({d.position for d in ds})
    z = np.array([a * L for a in nodes])
    lo, hi = np.minimum.outer(z, z), np.maximum.outer(z, z)
    flex = lo * (L - hi) / (T * L)
    K = np.kron(np.linalg.inv(flex), np.eye(2))
    for d in ds:
        i = nodes.index(d.position)
        k0 = static_stiffness(d.stiffness, d.support_stiffness)
        a = math.radians(d.angle)
        e = np.array([math.sin(a), math.cos(a)])
        K[2 * i:2 * i + 2, 2 * i:2 * i + 2] += k0 * np.outer(e, e)
    if np.linalg.eigvalsh(K).min() <= 0.0:
        k0s = [static_stiffness(d.stiffness, d.support_stiffness) for d in ds]
        i = int(np.argmin(k0s))
        d = ds[i]
        limit = -T * L / (d.position * L * (L - d.position * L))
        bracket = "" if d.support_stiffness is None else \
            f", in series with support_stiffness = {_g(d.support_stiffness)} a static stiffness K(0) = {k0s[i]:.6g} N/m"
        raise ParameterError(
            f"dampers.{i}.stiffness = {_g(d.stiffness)}: the negative stiffness makes the cable statically "
            f"unstable{bracket} (a device alone at d/L = {_g(d.position)} needs K(0) > {limit:.6g} N/m, i.e. "
            "K(0) d/T > -L/(L - d); devices together, a positive definite static stiffness)")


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


class _InputError(Exception):
    """A problem in a YAML document: (path of keys, message)."""

    def __init__(self, path: tuple, message: str):
        super().__init__(message)
        self.path, self.message = path, message


def _dotted(path: tuple) -> str:
    return _clip(".".join(str(p) for p in path), 70)


def _input_text(exc: _InputError, prefix: tuple = ()) -> str:
    """'key.sub = value ...' or 'key.sub: problem' or 'problem' (no key)."""
    where = _dotted((*prefix, *exc.path))
    if not where:
        return exc.message
    return f"{where} {exc.message}" if exc.message.startswith("=") else f"{where}: {exc.message}"


def _tag(tag: str) -> str:
    return _clip(tag.replace("tag:yaml.org,2002:", "!!"), 40)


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
            raise _InputError(path, f"= {_clip(value)}: an integer of {len(value)} digits is beyond any allowed value")
        return int(value)
    if tag == _FLOAT and _FLOAT_RE.match(value):
        low = value.lower()
        if low.endswith(".inf"):
            return -math.inf if low.startswith("-") else math.inf
        if low == ".nan":
            return math.nan
        x = float(value)
        if math.isinf(x):
            raise _InputError(path, f"= {_clip(value)} is beyond the range of a float (about 1.8e308)")
        return x
    if explicit and tag in (_NULL, _BOOL, _INT, _FLOAT):
        kind = tag.rsplit(":", 1)[-1]
        raise _InputError(path, f"= {_short(value)} is not a YAML 1.2 {kind} (explicit tag !!{kind})")
    raise _InputError(path, f"= {_short(value)}: the tag {_tag(tag)} is not supported "
                            "(only the YAML 1.2 core tags: str, int, float, bool, null, map, seq)")


def _parse_yaml(text: str, *, mark: str = "line") -> Any:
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
                    raise _InputError((*f["path"], key), f"duplicate key {_clip(key, 30)!r}, {where}; give each key once")
                f["seen"][key] = ev.start_mark
                budget(1, (*f["path"], key), ev.start_mark)
                f["key"] = key
                continue
            path = child_path()
            if isinstance(ev, yaml.AliasEvent):
                if ev.anchor not in anchors:
                    raise _InputError(path, f"at {at(ev.start_mark)}: alias *{_clip(ev.anchor)} is not defined "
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


def _yaml_error_text(exc: yaml.YAMLError, mark: str = "line") -> str:
    if isinstance(exc, yaml.reader.ReaderError):
        return (f"not YAML text: character #x{exc.character:04x} at position {exc.position} is not allowed"
                + (" (a binary file?)" if mark == "line" else ""))
    m = getattr(exc, "problem_mark", None)
    where = "" if m is None else (f" at line {m.line + 1}, column {m.column + 1}" if mark == "line"
                                  else f" at column {m.column + 1}")
    problem = getattr(exc, "problem", None) or str(exc)
    return f"not valid YAML{where}: {_clip(problem, 120)}"


def _yaml_load(text: str) -> Any:
    """A YAML 1.2 document's value; ParameterError for anything invalid."""
    try:
        return _parse_yaml(text)
    except _InputError as exc:
        raise ParameterError(_input_text(exc)) from None
    except yaml.YAMLError as exc:
        raise ParameterError(_yaml_error_text(exc)) from None


# ----------------------------------------------------------------------------------------
# Validation messages
def _model_at(loc: tuple, root: type[BaseModel] | None = None) -> type[BaseModel] | None:
    """The pydantic model class that holds the location `loc` (for unknown-key messages),
    from `root` (default :class:`Params`)."""
    model: Any = Params if root is None else root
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


def allowed(key: str) -> str | None:
    """What is allowed for the dotted `key` (e.g. ``'cable.length'``), or None if unknown."""
    loc = tuple(int(p) if p.isdigit() else p for p in key.split("."))
    model = _model_at(loc)
    field = model.model_fields.get(loc[-1]) if model is not None else None
    return None if field is None else _allowed_text(field, str(loc[-1]))


def _suggest(word: Any, choices: Iterable[str]) -> str | None:
    if not isinstance(word, str):
        return None
    m = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    if not m:
        m = [c for c in choices if c.lower() == word.lower().strip()]
    return m[0] if m else None


def _clean_loc(loc: tuple) -> tuple:
    return tuple(p for p in loc if not (isinstance(p, str) and ("[" in p or p in {"literal", "float", "int", "str"})))


def _rank(err: dict) -> int:
    if err["type"] == "extra_forbidden":
        model = _model_at(_clean_loc(err["loc"]))
        return 0 if model is not None and _suggest(_clean_loc(err["loc"])[-1], model.model_fields) else 1
    return 2


_KIND_TEXT = {
    "float_type": "must be a number",
    "float_parsing": "must be a number",
    "int_type": "must be an integer",
    "int_from_float": "must be an integer",
    "int_parsing": "must be an integer",
    "finite_number": "must be a finite number, not NaN or infinity",
    "string_type": "must be text",
    "model_type": "must be a mapping of keys",
    "model_attributes_type": "must be a mapping of keys",
    "dict_type": "must be a mapping of keys",
    "tuple_type": "must be a list",
    "invalid_key": "keys must be text",
    "list_type": "must be a list",
}


def _format_error(exc: ValidationError, root: type[BaseModel] | None = None, prefix: str = "") -> str:
    """One line for the first (ranked) error of `exc`: the dotted key (after `prefix`), the
    value and what is allowed; `root` is the model validated (default :class:`Params`)."""
    errors = exc.errors(include_url=False)
    err = min(errors, key=_rank)  # an unknown key (a typo) before the required key it misses
    loc = _clean_loc(err["loc"])
    key = prefix + (_dotted(loc) or "") or "<top level>"
    kind = err["type"]
    value = err.get("input")
    model = _model_at(loc, root) if loc else None
    field = model.model_fields.get(loc[-1]) if model is not None and isinstance(loc[-1], str) else None
    if kind == "missing":
        return f"{key}: required key is missing"
    if kind == "extra_forbidden":
        name = loc[-1] if loc else ""
        fields = list(model.model_fields) if model else []
        guess = _suggest(name, fields)
        hint = f", did you mean {guess!r}?" if guess else ""
        allowed_keys = f" (allowed keys: {', '.join(fields)})" if fields else ""
        return f"{key}: unknown key {_clip(name, 30)!r}{hint}{allowed_keys}"
    if kind == "value_error":
        msg = str(err.get("ctx", {}).get("error", err["msg"]))
        if key == "<top level>" or msg.startswith(key.split(".")[0]):
            return msg  # a model-level check that names its keys itself
        return f"{key} = {_short(value)}: {msg}"
    msg = _KIND_TEXT.get(kind, err["msg"])
    if kind in ("model_type", "model_attributes_type", "dict_type") and field is not None:
        sub = _model_at((*loc, "x"), root)
        if sub is not None:
            msg += f" ({', '.join(sub.model_fields)})"
    if kind == "literal_error" and isinstance(value, str):
        choices = re.findall(r"'([^']*)'", str(err.get("ctx", {}).get("expected", "")))
        guess = _suggest(value, choices)
        if guess and guess != value:
            msg += f"; did you mean {guess!r}?"
    if field is not None and kind not in ("missing", "literal_error"):
        text = _allowed_text(field, str(loc[-1]))
        if text:
            msg = ("allowed is " + text) if kind.startswith(("greater", "less")) else f"{msg}; allowed is {text}"
    if isinstance(value, str) and _NOT_DECIMAL_RE.match(value.strip()):
        msg += f" ({_clip(value, 20)!r} {_NOT_DECIMAL_HINT})"
    elif isinstance(value, str) and value.strip().lower() in {"yes", "no", "on", "off", "y", "n"}:
        msg += " (YAML 1.2: only true and false are booleans)"
    elif isinstance(value, int) and not isinstance(value, bool) and kind == "float_type" and abs(value) > 1e308:
        msg += " (beyond the range of a float)"
    return f"{key} = {_short(value)}: {msg}"


def check_sweep_points(counts: Mapping[str, int]) -> None:
    """ParameterError if a sweep grid with these counts of values per key (the last one
    the newest) has more than :data:`MAX_SWEEP_POINTS` points."""
    n = math.prod(int(c) for c in counts.values())
    if n > MAX_SWEEP_POINTS:
        key, count = list(counts.items())[-1]
        grid = " x ".join(str(c) for c in counts.values())
        raise ParameterError(f"vary {_clip(key)}: COUNT = {count} makes a grid of {grid} = {n:.3g} points; "
                             f"at most {MAX_SWEEP_POINTS} are allowed")


def parse_params(data: Mapping[str, Any]) -> Params:
    """Validate a mapping (as read from YAML) into :class:`Params`."""
    if not isinstance(data, Mapping):
        raise ParameterError(f"parameters must be a mapping of keys to values, got {type(data).__name__}")
    try:
        return Params.model_validate(dict(data))
    except ValidationError as exc:
        err = ParameterError(_format_error(exc))
        err.key = ".".join(str(p) for p in _clean_loc(min(exc.errors(include_url=False), key=_rank)["loc"]))
        raise err from None
    except RecursionError:
        raise ParameterError(f"parameters nest too deeply (at most {MAX_NESTING} levels)") from None


# ----------------------------------------------------------------------------------------
# Overrides
_OVERRIDES_ALLOWED = ("a mapping {'dampers.0.position': 0.05} of dotted keys to values or a list of "
                      "'KEY=VALUE' strings ['dampers.0.position=0.05']")


def _parse_override(item: str) -> tuple[str, Any]:
    if "=" not in item:
        raise ParameterError(f"override {_short(item)}: expected KEY=VALUE, e.g. dampers.0.position=0.05")
    key, _, text = item.partition("=")
    key = key.strip()
    if not key:
        raise ParameterError(f"override {_short(item)}: the key is empty")
    try:
        value = _parse_yaml(text, mark="column") if text.strip() else ""
    except _InputError as exc:
        raise ParameterError(f"override {_input_text(exc, (key,))}") from None
    except yaml.YAMLError as exc:
        raise ParameterError(f"override {_clip(key)}={_short(text)}: {_yaml_error_text(exc, 'column')}") from None
    return key, value


def _override_items(overrides: Any) -> list[tuple[str, Any]]:
    """(dotted key, value) pairs of `overrides`; ParameterError for anything else."""
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        items = []
        for i, (k, v) in enumerate(overrides.items()):
            if i >= MAX_OVERRIDES:
                raise ParameterError(f"overrides: more than {MAX_OVERRIDES} are not allowed")
            if not isinstance(k, str):
                raise ParameterError(f"overrides key {_short(k)} ({type(k).__name__}): allowed is "
                                     + _OVERRIDES_ALLOWED)
            if not k.strip():
                raise ParameterError(f"overrides key {_short(k)}: the key is empty")
            items.append((k.strip(), v))
        return items
    if isinstance(overrides, (str, bytes, bytearray)):
        raise ParameterError(f"overrides = {_short(overrides)} (a single {type(overrides).__name__}): allowed is "
                             + _OVERRIDES_ALLOWED)
    try:
        it = iter(overrides)
    except TypeError:
        raise ParameterError(f"overrides = {_short(overrides)} ({type(overrides).__name__}): allowed is "
                             + _OVERRIDES_ALLOWED) from None
    items = []
    for i, item in enumerate(it):
        if i >= MAX_OVERRIDES:
            raise ParameterError(f"overrides: more than {MAX_OVERRIDES} are not allowed")
        if not isinstance(item, str):
            raise ParameterError(f"overrides[{i}] = {_short(item)} ({type(item).__name__}): allowed is "
                                 + _OVERRIDES_ALLOWED)
        items.append(_parse_override(item))
    return items


def apply_overrides(data: dict, overrides: Mapping[str, Any] | Iterable[str] | None) -> dict:
    """Return a copy of `data` with dotted-key overrides applied.

    `overrides` is a mapping ``{"dampers.0.position": 0.05}`` or an iterable of
    ``"KEY=VALUE"`` strings (VALUE read as YAML 1.2). List items are addressed by index.
    """
    return _apply_items(data, _override_items(overrides))


def _apply_items(data: dict, items: list[tuple[str, Any]]) -> dict:
    seen = set()
    for key, _ in items:  # one value per key: the later one would silently win
        if key in seen:
            raise ParameterError(f"override {_clip(key)}: the key is given twice; give it once")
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
            where = _clip(".".join(parts[: i + 1]))
            if not part.strip():
                raise ParameterError(f"override {_clip(key)}: an empty key part in {where!r}")
            if isinstance(node, list):
                if not re.fullmatch(r"[0-9]+", part):
                    raise ParameterError(
                        f"override {_clip(key)}: {where} must be a list index "
                        + (f"(0 to {len(node) - 1})" if node else "but the list is empty"))
                idx = int(part)
                if idx >= len(node):
                    raise ParameterError(
                        f"override {_clip(key)}: index {_clip(part, 20)} is out of range; "
                        f"{_clip('.'.join(parts[:i])) or 'list'} has {len(node)} item(s)")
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
                    f"override {_clip(key)}: {_clip('.'.join(parts[:i]))} is a value, not a mapping or list")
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


# ----------------------------------------------------------------------------------------
# Files
def _read_text(path: Path) -> str:
    name = _file_name(path)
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


_TOP_KEYS = ", ".join(Params.model_fields)


def read_yaml(path: Path, what: str = "parameter file") -> Any:
    """The YAML 1.2 document of the file `path` (a study or a bridge file, `what` in the
    messages); ParameterError for an unreadable file or document."""
    name = _file_name(path)
    text = _read_text(path)
    try:
        return _parse_yaml(text)
    except _InputError as exc:
        raise ParameterError(f"{what} {name}: {_input_text(exc)}") from None
    except yaml.YAMLError as exc:
        raise ParameterError(f"{what} {name} is {_yaml_error_text(exc)}") from None


def load_params(path: str | Path, overrides: Mapping[str, Any] | Iterable[str] | None = None) -> Params:
    """Load a study's YAML file into validated, frozen :class:`Params`.

    Parameters
    ----------
    path : str or Path
        The YAML file (see ``params/paper.yaml``), read as YAML 1.2 (module docstring).
    overrides : mapping or iterable of str, optional
        Dotted-key overrides, ``{"dampers.0.position": 0.05}`` or ``["dampers.0.position=0.05"]``.

    Raises
    ------
    ParameterError
        For a missing, unreadable, oversized or non-text file, unreadable YAML or any invalid
        value; the one-line message names the file or the key, the value and what is allowed.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ParameterError(f"parameter file = {_short(path)}: must be a file name (str or Path), "
                             f"not {type(path).__name__}")
    path = Path(path)
    name = _file_name(path)
    data = read_yaml(path)
    if data is None:
        raise ParameterError(f"parameter file {name} is empty; it must hold a mapping of the keys {_TOP_KEYS} "
                             "(see params/paper.yaml)")
    if not isinstance(data, dict):
        raise ParameterError(f"parameter file {name} must hold a mapping of the keys {_TOP_KEYS}, "
                             f"not a {'list' if isinstance(data, list) else 'single value'} ({_short(data, 40)})")
    items = _override_items(overrides)
    try:
        return parse_params(_resolve_table(_apply_items(data, items), path.parent))
    except ParameterError as exc:
        # name the file unless the offending key is one that an override set
        key = getattr(exc, "key", None)
        if key is None or any(key == k or key.startswith(k + ".") or k.startswith(key + ".") for k, _ in items):
            raise
        raise ParameterError(f"parameter file {name}: {exc}") from None


#: Columns of a coefficient table file.
TABLE_COLUMNS = ("angle_of_attack", "reynolds", "drag", "lift", "width")


def read_coefficient_table(path: str | Path) -> tuple[list[dict], str]:
    """Rows and source of a coefficient table CSV (``aerodynamics.table``).

    The file: comment lines starting with ``#``, of which one must begin ``# source:`` (the
    published origin of the numbers: a table without one is refused); a header naming
    columns of :data:`TABLE_COLUMNS` (drag and lift required, angle_of_attack [deg] and/or
    reynolds, optional width [m]); then one row of numbers each.
    """
    path = Path(path)
    name = _file_name(path)
    text = _read_text(path)
    source, header, rows = "", None, []
    for no, line in enumerate(text.splitlines(), 1):
        t = line.strip()
        if not t:
            continue
        if t.startswith("#"):
            body = t.lstrip("#").strip()
            if body.lower().startswith("source:") and not source:
                source = body.split(":", 1)[1].strip()
            continue
        cells = [c.strip() for c in t.split(",")]
        if header is None:
            unknown = [c for c in cells if c not in TABLE_COLUMNS]
            if unknown or "drag" not in cells or "lift" not in cells or len(set(cells)) != len(cells):
                raise ParameterError(
                    f"coefficient table {name}, line {no}: header {_short(t, 80)}: allowed columns are "
                    f"{', '.join(TABLE_COLUMNS)} (drag and lift required, each once)")
            header = cells
            continue
        if len(cells) != len(header):
            raise ParameterError(f"coefficient table {name}, line {no}: {len(cells)} values for the "
                                 f"{len(header)} columns {', '.join(header)}")
        try:
            vals = [float(c) for c in cells]
        except ValueError:
            raise ParameterError(f"coefficient table {name}, line {no}: {_short(t, 80)}: every value must be a "
                                 "number") from None
        if not all(math.isfinite(v) for v in vals):
            raise ParameterError(f"coefficient table {name}, line {no}: values must be finite")
        rows.append(dict(zip(header, vals)))
        if len(rows) > MAX_TABLE_ROWS:
            raise ParameterError(f"coefficient table {name}: more than {MAX_TABLE_ROWS} rows")
    if not source:
        raise ParameterError(f"coefficient table {name}: no '# source: ...' line; every coefficient table names "
                             "its source")
    if not rows:
        raise ParameterError(f"coefficient table {name}: no rows")
    return rows, source


def _resolve_table(data: dict, base: Path) -> dict:
    """Replace ``aerodynamics.table: FILE.csv`` by its rows (the file relative to `base`)."""
    aero = data.get("aerodynamics") if isinstance(data, dict) else None
    if not isinstance(aero, dict) or not isinstance(aero.get("table"), str):
        return data
    f = Path(aero["table"])
    rows, source = read_coefficient_table(f if f.is_absolute() else base / f)
    aero = {**aero, "table": rows, "table_file": f.name}
    if not aero.get("source"):
        aero["source"] = source
    elif source not in aero["source"]:
        aero["source"] = f"{aero['source']} (table: {source})"
    return {**data, "aerodynamics": aero}


def with_overrides(params: Params, overrides: Mapping[str, Any] | Iterable[str] | None) -> Params:
    """`params` with dotted-key overrides (as :func:`load_params` takes them), validated."""
    if not isinstance(params, Params):
        raise ParameterError(f"params = {_short(params, 40)} ({type(params).__name__}): must be gallopkit.Params, "
                             "e.g. from load_params")
    return parse_params(apply_overrides(params.model_dump(mode="json"), overrides))


class _Dumper(yaml.SafeDumper):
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


_RESOLVER_12 = yaml.resolver.BaseResolver()
_RESOLVER_12.yaml_implicit_resolvers = _Loader.yaml_implicit_resolvers


def params_to_yaml(params: Params) -> str:
    """The parameters as YAML text (recorded in every artefact); read back as the same values
    by this module (YAML 1.2) and by YAML 1.1 readers."""
    return yaml.dump(params.model_dump(mode="json"), Dumper=_Dumper, sort_keys=False)
