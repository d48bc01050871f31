r"""Mean wind along the inclined cable: profiles of Eqs. (31) and (41).

The wind is normal to the cable axis (theory.md section 4). The height above ground of the
point z along the cable is :math:`h(z) = h_0 + z\sin\theta_c` (:math:`h_0` the height of the
lower anchorage, :math:`\theta_c` the inclination). The wind speed is
:math:`U(z) = U(z_e)\,\chi(z)`, Eq. (31), with the profile shape :math:`\chi`:

- ``log``: :math:`\chi = \ln(h/z_0)/\ln(z_e/z_0)`, Eq. (41);
- ``power``: :math:`\chi = (h/z_e)^\alpha`;
- ``uniform``: :math:`\chi = 1`.
"""
from __future__ import annotations

import math

import numpy as np

from .params import ParameterError, Params

__all__ = ["height", "profile_shape", "check_profile"]


def height(params: Params, z) -> np.ndarray:
    """Height above ground h(z) [m] of the point z [m] along the cable."""
    c = params.cable
    return c.anchorage_height + np.asarray(z, dtype=float) * math.sin(math.radians(c.inclination))


def check_profile(params: Params) -> None:
    """Reject a profile that is undefined on the cable (a log profile at or below z0)."""
    w = params.wind
    c = params.cable
    if w.profile == "log":
        h_min = min(c.anchorage_height, float(height(params, c.length)))
        if h_min <= w.roughness_length:
            raise ParameterError(
                f"cable.anchorage_height = {c.anchorage_height}: the cable reaches a height of {h_min} m, "
                f"at or below wind.roughness_length = {w.roughness_length} m, where the log profile "
                "(Eq. 41) is undefined; raise the anchorage or lower the roughness length")


def profile_shape(params: Params, z) -> np.ndarray:
    r"""Non-dimensional profile :math:`\chi(z) = U(z)/U(z_e)` at points z [m] (Eqs. 31, 41)."""
    check_profile(params)
    w = params.wind
    h = height(params, z)
    if w.profile == "log":
        return np.log(h / w.roughness_length) / math.log(w.reference_height / w.roughness_length)
    if w.profile == "power":
        return (h / w.reference_height) ** w.exponent
    return np.ones_like(h)
