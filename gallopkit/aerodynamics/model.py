r"""The aerodynamic model of a study: the wind and the force coefficients along the cable as one
frozen record, built from the parameters once (:func:`aerodynamic_model`).

An :class:`AerodynamicModel` is the seam between a study and the galloping system: the system
(:func:`gallopkit.galloping.system.assemble_system`) and the FE model ask it for the flow at
their quadrature points (:meth:`AerodynamicModel.flow`, docs/theory.md (W1)-(W7) with the
paper's Eqs. (23), (30), (31)) and never read the parameters. A new aerodynamic model (another
profile, unsteady coefficients) is a new record with the same methods.

The functions of ``params`` below (:func:`flow_along`, :func:`coefficients_along`,
:func:`damping_density`, :func:`reynolds_range`, :func:`reynolds_search_start`,
:func:`is_linear`, :func:`coefficient_table`, :func:`check_flow_angles`) are the adapters
studies and tests call; each builds the model and asks it.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from gallopkit.aerodynamics import wind
from gallopkit.aerodynamics.aero import CoefficientTable, damping_coefficient_matrix, damping_matrix_with_reynolds
from gallopkit.aerodynamics.geometry import WindGeometry, cosd, geometry, sind, wind_geometry
from gallopkit.parameters.messages import ParameterError
from gallopkit.parameters.schema import Params

__all__ = ["Aerodynamics", "Profile", "AlongCable", "AerodynamicModel", "aerodynamic_model", "flow_along", "coefficients_along",
           "damping_density", "reynolds_range", "reynolds_search_start", "is_linear", "coefficient_table",
           "check_flow_angles"]

_COEFFICIENTS = ("drag", "lift", "drag_slope", "lift_slope")


@runtime_checkable
class Aerodynamics(Protocol):
    """What the galloping system and the FE model ask of an aerodynamic model (the seam;
    :class:`AerodynamicModel` is the quasi-steady one, docs/architecture.md has a second)."""

    air_density: float  #: rho [kg/m3]

    @property
    def stations(self) -> list[float]:
        """z/L where the coefficients kink (the quadrature is split there)."""

    @property
    def is_linear(self) -> bool:
        """The damping is proportional to the wind speed (else :meth:`flow` needs the speed)."""

    def flow(self, z, wind_speed: float | None = None) -> dict[str, np.ndarray]:
        """``profile``, ``width`` [m] and ``C`` (nz, 2, 2) at the points z [m] (:meth:`AerodynamicModel.flow`)."""

    def search_start(self, z, start: float, stop: float) -> float:
        """The lowest speed a search of a speed-dependent model starts from (or a ParameterError)."""


@dataclass(frozen=True)
class Profile:
    r"""The mean wind's profile along the inclined cable, :math:`\chi(z) = U(z)/U(z_e)`
    (docs/theory.md (19)-(22); the paper's Eqs. (31), (41))."""

    kind: str  #: 'log', 'power' or 'uniform'
    reference_height: float  #: z_e [m]
    roughness_length: float | None  #: z_0 [m] of the log profile
    exponent: float | None  #: alpha of the power profile
    anchorage_height: float  #: h_0 [m], the lower anchorage
    inclination: float  #: theta_c [deg]

    def shape(self, z) -> np.ndarray:
        r""":math:`\chi` at the points z [m] along the cable."""
        h = wind.height_along(z, self.anchorage_height, self.inclination)
        if self.kind == "log":
            return wind.log_profile(h, self.roughness_length, self.reference_height)
        if self.kind == "power":
            return wind.power_profile(h, self.exponent, self.reference_height)
        return np.ones_like(h)


@dataclass(frozen=True, eq=False)
class AlongCable:
    """Coefficients tabulated along the cable at z/L (``aerodynamics.along_cable``), linearly
    interpolated between the stations; ``width`` None keeps the cable's."""

    z_over_L: np.ndarray
    values: dict  #: drag, lift, drag_slope, lift_slope at the stations
    width: np.ndarray | None


@dataclass(frozen=True, eq=False)
class AerodynamicModel:
    r"""The wind and the coefficients of a study, as arrays and numbers.

    Attributes
    ----------
    air_density, kinematic_viscosity : float
        :math:`\rho` [kg/m3], :math:`\nu` [m2/s].
    length, width : float
        The cable's length L [m] and its width b [m] (where no table gives one).
    geometry : WindGeometry
        The wind's yaw, cable-wind angle, normal fraction and flow angle (docs/theory.md (W1)-(W3)).
    profile : Profile
    section_angle : float
        The section's angle added to the flow angle [deg].
    constants : dict
        drag, lift, drag_slope, lift_slope when the study gives constants.
    along : AlongCable or None
    table : CoefficientTable or None
        Coefficients over the angle of attack, Reynolds number and cable-wind angle.
    reynolds_dependence : bool
        Keep the Reynolds slopes of the table in the damping (docs/theory.md (W6)).
    """

    air_density: float
    kinematic_viscosity: float
    length: float
    width: float
    geometry: WindGeometry
    profile: Profile
    section_angle: float
    constants: dict
    along: AlongCable | None
    table: CoefficientTable | None
    reynolds_dependence: bool

    @property
    def is_linear(self) -> bool:
        """The aerodynamic damping is proportional to the wind speed: constants, an along-cable
        table, or a table over the angle of attack only (no Reynolds column)."""
        return self.table is None or not self.table.has_re

    @property
    def stations(self) -> list[float]:
        """z/L of an along-cable table: the interpolated coefficients kink there."""
        return [] if self.along is None else [float(s) for s in self.along.z_over_L]

    def normal_profile(self, z) -> np.ndarray:
        r""":math:`\chi_U(z)\sin\Phi`: the profile times the share of the wind normal to the axis."""
        return self.profile.shape(z) * self.geometry.normal_fraction

    def _table_width(self, z) -> np.ndarray:
        t = self.table
        return np.full(np.shape(z), self.width if t.width is None else t.width)

    def _reynolds(self, wind_speed, profile, width) -> np.ndarray:
        if wind_speed is None or not wind_speed > 0.0:
            raise ValueError(f"wind_speed = {wind_speed!r}: a Reynolds-dependent table needs a speed > 0 [m/s]")
        return float(wind_speed) * profile * width / self.kinematic_viscosity

    def coefficients(self, z) -> dict[str, np.ndarray]:
        """Coefficients and width at points z [m] for a speed-independent model: constants,
        the along-cable table linearly interpolated, or a table over the angle of attack (and
        the cable-wind angle) at the wind's flow angle. Returns ``drag, lift, drag_slope,
        lift_slope, width`` shaped like z."""
        z = np.asarray(z, dtype=float)
        t = self.table
        if t is not None:
            if t.has_re:
                raise ParameterError("aerodynamics.table depends on the Reynolds number, so the coefficients depend "
                                     "on the wind speed: use gallopkit.aerodynamics.model.flow_along(params, z, "
                                     "wind_speed)")
            g = self.geometry
            co = t.evaluate(self.section_angle + g.flow_angle, None, g.cable_wind_angle)
            out = {k: np.full(z.shape, float(co[k])) for k in _COEFFICIENTS}
            out["width"] = self._table_width(z)
            return out
        if self.along is None:
            out = {k: np.full(z.shape, float(self.constants[k])) for k in _COEFFICIENTS}
            out["width"] = np.full(z.shape, self.width)
            return out
        a = self.along
        zeta = z / self.length
        out = {k: np.interp(zeta, a.z_over_L, a.values[k]) for k in _COEFFICIENTS}
        out["width"] = np.full(z.shape, self.width) if a.width is None else np.interp(zeta, a.z_over_L, a.width)
        return out

    def flow(self, z, wind_speed: float | None = None) -> dict[str, np.ndarray]:
        r"""What the aerodynamic damping density of Eqs. (23), (30) is made of at z [m], with the
        wind's geometry (docs/theory.md (W1)-(W7)): ``profile`` :math:`\chi_U(z)\sin\Phi`
        (Eq. 31 times U_N/U), ``width`` b(z) [m] and ``C``
        :math:`\mathbf R(\chi)\mathbf C_{a0}(z)\mathbf R(\chi)^T` (nz, 2, 2). The density per unit
        reference speed is :math:`\tfrac12\rho\,\mathrm{profile}\,b\,\mathbf C`: the force per
        length is it times :math:`-U_e\dot{\mathbf q}` (:meth:`damping_density`). For a table
        with a Reynolds column C depends on `wind_speed` [m/s] (> 0, required), through
        Re = U_N b/ν (:attr:`is_linear`)."""
        g = self.geometry
        profile = self.normal_profile(z)
        t = self.table
        if t is not None and t.has_phi:
            # coefficients over the cable-wind angle: the Phi terms of (W7) join the first column
            width = self._table_width(z)
            re = self._reynolds(wind_speed, profile, width) if t.has_re else None
            co = t.evaluate(self.section_angle + g.flow_angle + 0.0 * np.asarray(z, float), re, g.cable_wind_angle)
            s_phi = sind(g.cable_wind_angle) * cosd(g.cable_wind_angle)
            re_terms = t.has_re and self.reynolds_dependence
            C = damping_matrix_with_reynolds(
                co["drag"], co["lift"], co["drag_slope"], co["lift_slope"],
                (co["drag_re_slope"] if re_terms else 0.0) + s_phi * co["drag_phi_slope"],
                (co["lift_re_slope"] if re_terms else 0.0) + s_phi * co["lift_phi_slope"], g.flow_angle)
            return {"profile": profile, "width": width, "C": C}
        if t is not None and t.has_re:
            width = self._table_width(z)
            co = t.evaluate(self.section_angle + g.flow_angle, self._reynolds(wind_speed, profile, width))
            if self.reynolds_dependence:
                C = damping_matrix_with_reynolds(co["drag"], co["lift"], co["drag_slope"], co["lift_slope"],
                                                 co["drag_re_slope"], co["lift_re_slope"], g.flow_angle)
            else:
                C = damping_coefficient_matrix(co["drag"], co["lift"], co["drag_slope"], co["lift_slope"],
                                               g.flow_angle)
            return {"profile": profile, "width": width, "C": C}
        if t is None and self.along is None:  # constants: C is one 2x2 matrix, the same at every z
            k = self.constants
            C = np.empty(np.shape(profile) + (2, 2))
            C[...] = damping_coefficient_matrix(k["drag"], k["lift"], k["drag_slope"], k["lift_slope"], g.flow_angle)
            return {"profile": profile, "width": np.full(np.shape(profile), self.width), "C": C}
        co = self.coefficients(z)
        C = damping_coefficient_matrix(co["drag"], co["lift"], co["drag_slope"], co["lift_slope"], g.flow_angle)
        return {"profile": profile, "width": co["width"], "C": C}

    def separable(self, z) -> tuple[np.ndarray, float, np.ndarray] | None:
        r"""For constant coefficients, :meth:`flow` apart: (:math:`\chi_U(z)\,b`, :math:`\sin\Phi`,
        the 2x2 C of every z), profile times width being their product, the first the same for
        every wind direction; None where C varies along the cable or with the speed (a table)."""
        if self.table is not None or self.along is not None:
            return None
        g, k = self.geometry, self.constants
        C = damping_coefficient_matrix(k["drag"], k["lift"], k["drag_slope"], k["lift_slope"], g.flow_angle)
        return self.profile.shape(z) * self.width, float(g.normal_fraction), C

    def damping_density(self, z, wind_speed: float | None = None) -> np.ndarray:
        r""":math:`\tfrac12\rho\chi_U\sin\Phi\,b\,\mathbf C` per unit reference wind speed at z [m],
        shape (nz, 2, 2) (:meth:`flow`; at `wind_speed` for a Reynolds-dependent table)."""
        f = self.flow(z, wind_speed)
        return 0.5 * self.air_density * (f["profile"] * f["width"])[..., None, None] * f["C"]

    def reynolds_range(self, z, speeds) -> tuple[float, float]:
        """The smallest and largest Reynolds number U_N(z) b(z)/nu over the points z [m] and the
        reference speeds `speeds` [m/s] (docs/theory.md (W4))."""
        t = self.table
        b = self.width if t is None or t.width is None else t.width
        un = self.normal_profile(z) * b / self.kinematic_viscosity
        sp = np.asarray(speeds, float)
        return float(un.min() * sp.min()), float(un.max() * sp.max())

    def search_start(self, z, start: float, stop: float) -> float:
        """The lowest reference speed the search of a Reynolds-dependent table starts from:
        `start` (``analysis.wind_speed.start``, > 0), with the table covering every Reynolds
        number over the points z from it to `stop` (docs/theory.md (W6)); else a
        ParameterError naming both."""
        if not start > 0.0:
            raise ParameterError(
                "analysis.wind_speed.start = 0: a Reynolds-dependent coefficient table needs a start > 0 (at rest "
                "the Reynolds number is 0, outside any table); the critical speed is searched from start to stop")
        lo, hi = self.reynolds_range(z, [start, stop])
        t = self.table
        if lo < t.re_range[0] * (1 - 1e-12) or hi > t.re_range[1] * (1 + 1e-12):
            raise ParameterError(
                f"aerodynamics.table covers reynolds {t.re_range[0]:.4g} to {t.re_range[1]:.4g}, but the wind speeds "
                f"{start:g} to {stop:g} m/s (analysis.wind_speed) give {lo:.4g} to {hi:.4g} over the cable; "
                "nothing is extrapolated: narrow analysis.wind_speed or extend the table")
        return float(start)


@functools.lru_cache(maxsize=32)
def _table(rows) -> CoefficientTable:
    # keyed by the validated rows (frozen, hashable): a bridge's yaws and a sweep's points
    # share one table's splines
    return CoefficientTable(rows)


def coefficient_table(params: Params) -> CoefficientTable | None:
    """The study's :class:`~gallopkit.aerodynamics.aero.CoefficientTable` (one per distinct
    table, kept in a bounded cache keyed by its rows), or None for constants."""
    rows = params.aerodynamics.table
    return None if rows is None else _table(rows)


def aerodynamic_model(params: Params) -> AerodynamicModel:
    """The study's :class:`AerodynamicModel`: the one place the wind and aerodynamics blocks
    of the parameters are read (the log profile's check included)."""
    wind.check_profile(params)
    w, c, a = params.wind, params.cable, params.aerodynamics
    along = None
    if a.table is None and a.along_cable is not None:
        rows = a.along_cable
        along = AlongCable(np.array([r.z_over_L for r in rows], float),
                           {k: np.array([getattr(r, k) for r in rows], float) for k in _COEFFICIENTS},
                           None if rows[0].width is None else np.array([r.width for r in rows], float))
    return AerodynamicModel(
        air_density=w.air_density, kinematic_viscosity=w.kinematic_viscosity, length=c.length, width=c.width,
        geometry=geometry(params),
        profile=Profile(w.profile, w.reference_height, w.roughness_length, w.exponent, c.anchorage_height,
                        c.inclination),
        section_angle=a.section_angle, constants={k: getattr(a, k) for k in _COEFFICIENTS}, along=along,
        table=coefficient_table(params), reynolds_dependence=bool(a.reynolds_dependence))


def flow_along(params: Params, z, wind_speed: float | None = None) -> dict[str, np.ndarray]:
    """:meth:`AerodynamicModel.flow` of the study."""
    return aerodynamic_model(params).flow(z, wind_speed)


def coefficients_along(params: Params, z) -> dict[str, np.ndarray]:
    """:meth:`AerodynamicModel.coefficients` of the study."""
    return aerodynamic_model(params).coefficients(z)


def damping_density(params: Params, z, wind_speed: float | None = None) -> np.ndarray:
    """:meth:`AerodynamicModel.damping_density` of the study."""
    return aerodynamic_model(params).damping_density(z, wind_speed)


def reynolds_range(params: Params, z, speeds) -> tuple[float, float]:
    """:meth:`AerodynamicModel.reynolds_range` of the study."""
    return aerodynamic_model(params).reynolds_range(z, speeds)


def reynolds_search_start(params: Params, z: np.ndarray) -> float:
    """:meth:`AerodynamicModel.search_start` of the study over ``analysis.wind_speed``."""
    ws = params.analysis.wind_speed
    return aerodynamic_model(params).search_start(z, ws.start, ws.stop)


def is_linear(params: Params) -> bool:
    """:attr:`AerodynamicModel.is_linear` of the study (read from the table's columns alone)."""
    rows = params.aerodynamics.table
    return rows is None or rows[0].reynolds is None


def check_flow_angles(params: Params, yaws, inclinations=None, key: str = "yaw") -> None:
    """Refuse, before any computation, yaws [deg] whose flow angles fall outside the
    angle-of-attack range of ``aerodynamics.table`` (nothing is extrapolated, as for the
    Reynolds range, :meth:`AerodynamicModel.search_start`): α = section_angle + χ(θ, β) over the
    cable inclinations θ [deg] (default the study's) and the yaws β (docs/theory.md (W3)).
    `key` names the yaws in the message."""
    t = coefficient_table(params)
    if t is None or not t.has_alpha:
        return
    thetas = [params.cable.inclination] if inclinations is None else list(inclinations)
    a = [params.aerodynamics.section_angle + wind_geometry(float(th), float(b)).flow_angle
         for th in thetas for b in np.atleast_1d(yaws)]
    lo, hi = t.alpha_range
    if min(a) < lo - 1e-9 or max(a) > hi + 1e-9:
        raise ParameterError(
            f"aerodynamics.table covers angle_of_attack {lo:g} to {hi:g} deg, but at {key} the angles of attack run "
            f"from {min(a):.4g} to {max(a):.4g} deg (section_angle + the flow angle chi on the inclined cable); "
            f"nothing is extrapolated: narrow {key} or extend the table")

