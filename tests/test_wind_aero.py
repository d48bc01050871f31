"""Wind profiles and the rotation of the aerodynamic damping matrix, against closed forms.

References: Eq. (41) of the paper (log profile), the power law chi = (h/z_e)^alpha, and the
rotation derived in docs/theory.md (18): with R = [w n] (columns the wind direction and the
across-wind normal), q_dot in the wind frame is R^T q_dot and the force is R f, so
C(beta) = R C_a0 R^T.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import gallopkit
from gallopkit.aerodynamics import aero, wind

PAPER = Path(__file__).resolve().parents[1] / "params" / "paper.yaml"


def test_power_profile_value():
    p = gallopkit.load_params(PAPER, ["wind.profile=power", "wind.exponent=0.16", "cable.inclination=30",
                                      "cable.anchorage_height=10"])
    # z = 20 m along a 30 deg cable is h = 10 + 10 = 20 m = 2 z_e: chi = 2^0.16
    assert wind.profile_shape(p, [20.0])[0] == pytest.approx(2.0 ** 0.16, rel=1e-14)
    assert wind.power_profile([5.0, 40.0], 0.25, 10.0) == pytest.approx([0.5 ** 0.25, 4.0 ** 0.25], rel=1e-14)


def test_log_profile_value():
    p = gallopkit.load_params(PAPER)
    z = 50.0
    h = 10.0 + z * math.sin(math.radians(20.0))
    assert wind.profile_shape(p, [z])[0] == pytest.approx(math.log(h / 0.3) / math.log(10.0 / 0.3), rel=1e-14)


def test_rotation_of_the_damping_matrix_elementwise():
    cd, cl, dcd, dcl = 0.95, 0.23, 1.77, -2.43
    C0 = aero.damping_coefficient_matrix(cd, cl, dcd, dcl, 0.0)
    assert np.allclose(C0, [[2 * cd, dcd - cl], [2 * cl, cd + dcl]])
    # wind along +y: w = (0, 1), n = (-1, 0); the across-wind plane is x
    C90 = aero.damping_coefficient_matrix(cd, cl, dcd, dcl, 90.0)
    assert np.allclose(C90, [[cd + dcl, -2 * cl], [-(dcd - cl), 2 * cd]], atol=1e-15)
    b = math.radians(30.0)
    w, n = np.array([math.cos(b), math.sin(b)]), np.array([-math.sin(b), math.cos(b)])
    C30 = aero.damping_coefficient_matrix(cd, cl, dcd, dcl, 30.0)
    # the along-wind/along-wind entry w.C.w is 2 C_d, the across-wind one n.C.n is C_d + C_l',
    # the force across the wind from an along-wind velocity n.C.w is 2 C_l
    assert w @ C30 @ w == pytest.approx(2 * cd) and n @ C30 @ n == pytest.approx(cd + dcl)
    assert n @ C30 @ w == pytest.approx(2 * cl) and w @ C30 @ n == pytest.approx(dcd - cl)
