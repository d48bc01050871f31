r"""The geometry of a horizontal wind on an inclined cable (docs/theory.md (W1)-(W3)).

Axes: X the horizontal projection of the cable axis, Y the horizontal normal to the cable's
vertical plane, Z up; the axis is :math:`\mathbf a = (\cos\theta, 0, \sin\theta)`, θ the
inclination. A horizontal wind at yaw β from the cable's vertical plane,
:math:`\mathbf W = U(\cos\beta, \sin\beta, 0)`, meets the axis at the cable-wind angle Φ,
its component normal to the axis is :math:`U_N = U\sin\Phi`, and in the cross-section
(x = Y, out of the plane; y = the in-plane normal :math:`(-\sin\theta, 0, \cos\theta)`) that
component points at the angle χ from x:

.. math:: \cos\Phi = \cos\theta\cos\beta, \qquad
          (U_{N,x}, U_{N,y}) = U(\sin\beta, -\sin\theta\cos\beta), \qquad
          \chi = \operatorname{atan2}(-\sin\theta\cos\beta, \sin\beta).

β = 90° is the paper's wind: Φ = 90°, U_N = U, χ = 0 (along x). Without a yaw
(``wind.yaw: null``) the flow is normal to the axis along ``wind.angle`` in the section, as
before. Cosines and sines of whole multiples of 90° are exact here, so that β = 90° gives
every earlier result to the last digit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from gallopkit.parameters.schema import Params

__all__ = ["WindGeometry", "geometry", "wind_geometry", "cosd", "sind", "across_wind_plane"]


def cosd(deg: float) -> float:
    """cos of an angle in degrees, exact (0, ±1) at whole multiples of 90°."""
    q, r = divmod(float(deg), 90.0)
    if r == 0.0:
        return (1.0, 0.0, -1.0, 0.0)[int(q) % 4]
    return math.cos(math.radians(deg))


def sind(deg: float) -> float:
    """sin of an angle in degrees, exact (0, ±1) at whole multiples of 90°."""
    q, r = divmod(float(deg), 90.0)
    if r == 0.0:
        return (0.0, 1.0, 0.0, -1.0)[int(q) % 4]
    return math.sin(math.radians(deg))


@dataclass(frozen=True)
class WindGeometry:
    """The wind's geometry on the cable (module docstring).

    Attributes
    ----------
    yaw : float or None
        β [deg] (None: the flow given by ``wind.angle`` in the section).
    cable_wind_angle : float
        Φ [deg], 0 to 180.
    normal_fraction : float
        U_N/U = sin Φ [-].
    flow_angle : float
        χ [deg]: the direction of the normal component in the cross-section, from x toward y.
    """

    yaw: float | None
    cable_wind_angle: float
    normal_fraction: float
    flow_angle: float


def wind_geometry(inclination_deg: float, yaw_deg: float) -> WindGeometry:
    """Φ, U_N/U and χ of a horizontal wind at yaw β on a cable inclined at θ (module docstring)."""
    ct, st = cosd(inclination_deg), sind(inclination_deg)
    cb, sb = cosd(yaw_deg), sind(yaw_deg)
    ux, uy = sb, -st * cb
    un = math.hypot(ux, uy)
    c_phi = ct * cb
    phi = 90.0 if c_phi == 0.0 else math.degrees(math.atan2(un, c_phi))
    chi = 0.0 if uy == 0.0 and ux > 0.0 else math.degrees(math.atan2(uy, ux))
    return WindGeometry(float(yaw_deg), phi, un, chi)


def geometry(params: Params) -> WindGeometry:
    """The geometry of the study's wind: from ``wind.yaw`` and the inclination, or (yaw null)
    the flow normal to the axis along ``wind.angle``."""
    w = params.wind
    if w.yaw is None:
        return WindGeometry(None, 90.0, 1.0, float(w.angle))
    return wind_geometry(params.cable.inclination, w.yaw)


def across_wind_plane(angle_deg: float) -> str:
    """The principal plane nearer to across-wind: 'y' for wind along x, 'x' for wind along y."""
    b = math.radians(angle_deg)
    return "y" if abs(math.cos(b)) >= abs(math.sin(b)) - 1e-12 else "x"
