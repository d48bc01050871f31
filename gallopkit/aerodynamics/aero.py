r"""Quasi-steady aerodynamic damping (the paper's equations 14-23) and the closed-form criteria (32-40).

Linearised quasi-steady self-excited force per unit length, wind along x (docs/theory.md
(17)-(18); derived from the relative wind :math:`(U - \dot q_x, -\dot q_y)`, with the angle
of attack increasing with the relative-wind angle):

.. math:: \begin{bmatrix} f_x \\ f_y \end{bmatrix}
          = -\tfrac12 \rho U b\, \mathbf C_{a0}
          \begin{bmatrix} \dot q_x \\ \dot q_y \end{bmatrix},\qquad
          \mathbf C_{a0} = \begin{bmatrix} 2C_d & C_d' - C_l \\ 2C_l & C_d + C_l' \end{bmatrix}

so the across-wind term is :math:`C_d + C_l'` and Glauert-Den Hartog reads
:math:`C_d + C_l' < 0`, Eq. (40). For wind at angle :math:`\beta_w` from x,
:math:`\mathbf C_{a0}(\beta_w) = \mathbf R \mathbf C_{a0} \mathbf R^T`, Eq. (23) (docs/theory.md (18)).
"""
from __future__ import annotations

import math

import numpy as np

from gallopkit.parameters.messages import ParameterError

__all__ = [
    "damping_coefficient_matrix",
    "damping_matrix_with_reynolds",
    "quasi_steady_force",
    "CoefficientTable",
    "den_hartog",
    "coupled_2dof",
]


def damping_coefficient_matrix(drag, lift, drag_slope, lift_slope, angle_deg: float = 0.0) -> np.ndarray:
    r"""Aerodynamic damping coefficient matrix :math:`\mathbf C_{a0}` (Eq. 23), rotated to the wind angle.

    Parameters
    ----------
    drag, lift, drag_slope, lift_slope : float or array_like, shape (n,)
        :math:`C_d, C_l, C_d', C_l'` (slopes per radian).
    angle_deg : float
        Wind direction :math:`\beta_w` from the x axis [deg].

    Returns
    -------
    ndarray, shape (..., 2, 2)
    """
    cd, cl, dcd, dcl = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (drag, lift, drag_slope, lift_slope)))
    c00, c01, c10, c11 = 2.0 * cd, dcd - cl, 2.0 * cl, cd + dcl
    b = math.radians(angle_deg)
    c, s = math.cos(b), math.sin(b)
    # R C R^T entry by entry, R = [[c, -s], [s, c]] (no stacked 2x2 products)
    p00, p01, p10, p11 = c * c00 - s * c10, c * c01 - s * c11, s * c00 + c * c10, s * c01 + c * c11
    C = np.empty(cd.shape + (2, 2))
    C[..., 0, 0] = p00 * c - p01 * s
    C[..., 0, 1] = p00 * s + p01 * c
    C[..., 1, 0] = p10 * c - p11 * s
    C[..., 1, 1] = p10 * s + p11 * c
    return C


def damping_matrix_with_reynolds(drag, lift, drag_slope, lift_slope, drag_re_slope, lift_re_slope,
                                 angle_deg: float = 0.0) -> np.ndarray:
    r""":math:`\mathbf C_{a0}` with the Reynolds-number terms (docs/theory.md (W5)): in flow axes
    the first column gains :math:`\mathrm{Re}\,\partial C/\partial\mathrm{Re}`,

    .. math:: \begin{bmatrix} 2C_d + \mathrm{Re}\,C_{d,\mathrm{Re}} & C_d' - C_l \\
              2C_l + \mathrm{Re}\,C_{l,\mathrm{Re}} & C_d + C_l' \end{bmatrix},

    rotated to the flow angle as Eq. (23). `drag_re_slope`, `lift_re_slope` are
    :math:`\mathrm{Re}\,\partial C/\partial\mathrm{Re} = \partial C/\partial\ln\mathrm{Re}`."""
    C = damping_coefficient_matrix(drag, lift, drag_slope, lift_slope, 0.0)
    dre, dlr = np.broadcast_arrays(np.asarray(drag_re_slope, float), np.asarray(lift_re_slope, float))
    C = C + 0.0
    C[..., 0, 0] += dre
    C[..., 1, 0] += dlr
    b = math.radians(angle_deg)
    R = np.array([[math.cos(b), -math.sin(b)], [math.sin(b), math.cos(b)]])
    return R @ C @ R.T


def quasi_steady_force(velocity, normal_speed: float, flow_angle_deg: float, coefficients, width: float,
                       air_density: float, kinematic_viscosity: float, section_angle_deg: float = 0.0,
                       axial_speed: float | None = None) -> np.ndarray:
    r"""The nonlinear quasi-steady force per length [N/m] on a section moving at `velocity`
    (:math:`\dot q_x, \dot q_y`) [m/s] in the normal flow of speed `normal_speed` at
    `flow_angle_deg` from x (docs/theory.md (W4)).

    The relative wind is :math:`\mathbf w = U_N\mathbf e_\chi - \dot{\mathbf q}`, its
    angle ψ from x; the angle of attack is α = section angle + ψ; drag acts along
    :math:`\mathbf w`, lift along :math:`\mathbf w` turned by +90°;
    :math:`\mathbf f = \tfrac12\rho b|\mathbf w|^2(C_D\mathbf e_w + C_L\mathbf e_l)` with
    ``coefficients(alpha_rad, reynolds) -> (C_D, C_L)`` at
    :math:`\mathrm{Re} = |\mathbf w| b/\nu`. Its linearisation about
    :math:`\dot{\mathbf q} = 0` is :math:`-\tfrac12\rho b U_N \mathbf C_{a0}\dot{\mathbf q}`
    with :math:`\mathbf C_{a0}` of :func:`damping_matrix_with_reynolds` (a test checks it by
    finite differences).

    With `axial_speed` :math:`U_A = U\cos\Phi` [m/s] (the wind's component along the axis,
    which the section's motion does not change) the coefficients are
    ``coefficients(alpha_rad, reynolds, phi_rad)`` at the relative cable-wind angle
    :math:`\Phi_w = \operatorname{atan2}(|\mathbf w|, U_A)` (docs/theory.md (W7)).
    """
    v = np.asarray(velocity, float)
    chi = math.radians(flow_angle_deg)
    w = normal_speed * np.array([math.cos(chi), math.sin(chi)]) - v
    speed = float(np.hypot(*w))
    psi = math.atan2(w[1], w[0])
    if axial_speed is None:
        cd, cl = coefficients(math.radians(section_angle_deg) + psi, speed * width / kinematic_viscosity)
    else:
        cd, cl = coefficients(math.radians(section_angle_deg) + psi, speed * width / kinematic_viscosity,
                              math.atan2(speed, float(axial_speed)))
    ew = w / speed
    el = np.array([-ew[1], ew[0]])
    return 0.5 * air_density * width * speed ** 2 * (cd * ew + cl * el)


class CoefficientTable:
    r"""Measured coefficients over the angle of attack and/or the Reynolds number, optionally
    over the cable-wind angle Φ too, with their slopes (docs/theory.md (W6), (W7)).

    One dimension: a cubic smoothing spline of each coefficient (over α in radians, or over
    ln Re), its smoothing chosen by generalised cross-validation
    (:func:`scipy.interpolate.make_smoothing_spline`); a straight line is kept exactly. Both:
    the interpolating bicubic spline of the grid (:class:`scipy.interpolate.RectBivariateSpline`).
    With a ``cable_wind_angle`` column each Φ of the grid gets those splines of its own, and
    their values and slopes are joined across Φ by the interpolating cubic spline over Φ in
    radians (:func:`scipy.interpolate.make_interp_spline`, not-a-knot): a table whose rows do
    not change with Φ gives the table without Φ to rounding, and ∂C/∂Φ = 0 to rounding.
    Slopes are the splines' derivatives: :math:`\partial C/\partial\alpha` per radian,
    :math:`\mathrm{Re}\,\partial C/\partial\mathrm{Re} = \partial C/\partial\ln\mathrm{Re}` and
    :math:`\partial C/\partial\Phi` per radian. Outside the table's range nothing is
    extrapolated: :meth:`evaluate` refuses, naming the range.
    """

    def __init__(self, rows):
        self.has_alpha = rows[0].angle_of_attack is not None
        self.has_re = rows[0].reynolds is not None
        self.has_phi = getattr(rows[0], "cable_wind_angle", None) is not None
        a = sorted({r.angle_of_attack for r in rows}) if self.has_alpha else [0.0]
        r = sorted({r.reynolds for r in rows}) if self.has_re else [1.0]
        ph = sorted({r.cable_wind_angle for r in rows}) if self.has_phi else [90.0]
        self.alpha_range = (a[0], a[-1])
        self.re_range = (r[0], r[-1])
        self.phi_range = (ph[0], ph[-1])
        self._phi = np.radians(ph)
        self._slices = []
        for p in ph:
            grid = {(row.angle_of_attack if self.has_alpha else 0.0, row.reynolds if self.has_re else 1.0): row
                    for row in rows if not self.has_phi or row.cable_wind_angle == p}
            self._slices.append(self._splines_of(grid, a, r))
        self.width = rows[0].width

    def _splines_of(self, grid, a, r) -> dict:
        from scipy.interpolate import RectBivariateSpline, make_smoothing_spline

        x = np.radians(a)
        y = np.log(r)
        splines = {}
        for name in ("drag", "lift"):
            G = np.array([[getattr(grid[(ai, ri)], name) for ri in r] for ai in a])
            if self.has_alpha and self.has_re:
                splines[name] = ("2d", RectBivariateSpline(x, y, G, kx=3, ky=3, s=0.0), None)
            else:
                sp = make_smoothing_spline(x, G[:, 0]) if self.has_alpha else make_smoothing_spline(y, G[0, :])
                # the derivative spline is built once here, not on every evaluate call
                splines[name] = ("alpha" if self.has_alpha else "re", sp, sp.derivative())
        return splines

    @staticmethod
    def _slice(splines, x, lre) -> dict[str, np.ndarray]:
        out = {}
        for name, (kind, sp, dsp) in splines.items():
            if kind == "2d":
                xb, yb = np.broadcast_arrays(x, lre)
                v = sp.ev(xb, yb)
                da = sp.ev(xb, yb, dx=1)
                dr = sp.ev(xb, yb, dy=1)
            elif kind == "alpha":
                v, da = sp(x), dsp(x)
                dr = np.zeros_like(v)
            else:
                v, dr = sp(lre), dsp(lre)
                v, dr = np.broadcast_arrays(v + 0.0 * x, dr + 0.0 * x)
                da = np.zeros_like(v)
            out[name] = np.asarray(v, float)
            out[f"{name}_slope"] = np.asarray(da, float)
            out[f"{name}_re_slope"] = np.asarray(dr, float)
        return out

    def evaluate(self, alpha_deg, reynolds=None, cable_wind_angle=None) -> dict[str, np.ndarray]:
        """``drag, lift, drag_slope, lift_slope`` (per rad), ``drag_re_slope, lift_re_slope``
        (Re dC/dRe; zero without a Reynolds column) and ``drag_phi_slope, lift_phi_slope``
        (dC/dΦ per rad; zero without a cable_wind_angle column) at α [deg], Re and Φ [deg]
        (α and Re broadcast; Φ one number, the same all along the straight cable)."""
        alpha = np.asarray(alpha_deg, float)
        if self.has_alpha:
            lo, hi = self.alpha_range
            if np.any(alpha < lo - 1e-9) or np.any(alpha > hi + 1e-9):
                raise ParameterError(
                    f"aerodynamics.table covers angle_of_attack {lo:g} to {hi:g} deg, but the run needs "
                    f"{float(np.min(alpha)):.4g} to {float(np.max(alpha)):.4g} deg (section_angle + the flow angle "
                    "chi); nothing is extrapolated")
        lre = None
        if self.has_re:
            if reynolds is None:
                raise ValueError("reynolds: this table depends on the Reynolds number; give it")
            re = np.asarray(reynolds, float)
            lo, hi = self.re_range
            if np.any(re < lo * (1 - 1e-12)) or np.any(re > hi * (1 + 1e-12)):
                raise ParameterError(
                    f"aerodynamics.table covers reynolds {lo:.4g} to {hi:.4g}, but the run needs "
                    f"{float(np.min(re)):.4g} to {float(np.max(re)):.4g} (U_N b / nu over the cable and the wind "
                    "speeds searched); nothing is extrapolated: extend the table or narrow analysis.wind_speed")
            lre = np.log(re)
        x = np.radians(alpha)
        if not self.has_phi:
            out = self._slice(self._slices[0], x, lre)
            zero = np.zeros_like(out["drag"])
            out.update(drag_phi_slope=zero, lift_phi_slope=zero.copy())
            return out
        if cable_wind_angle is None:
            raise ValueError("cable_wind_angle: this table depends on the cable-wind angle; give it [deg]")
        phi = float(cable_wind_angle)
        lo, hi = self.phi_range
        if not lo - 1e-9 <= phi <= hi + 1e-9:
            raise ParameterError(
                f"aerodynamics.table covers cable_wind_angle {lo:g} to {hi:g} deg, but the run needs {phi:.4g} deg "
                "(the wind's yaw on the inclined cable, docs/theory.md (W1)); nothing is extrapolated")
        from scipy.interpolate import make_interp_spline

        parts = [self._slice(sl, x, lre) for sl in self._slices]
        out = {}
        for key in parts[0]:
            stack = np.stack([np.asarray(pt[key], float) for pt in parts])
            sp = make_interp_spline(self._phi, stack, k=3, axis=0)
            out[key] = np.asarray(sp(math.radians(phi)), float)
            if key in ("drag", "lift"):
                out[f"{key}_phi_slope"] = np.asarray(sp.derivative()(math.radians(phi)), float)
        return out


def den_hartog(drag, lift_slope):
    """Glauert-Den Hartog criterion value :math:`C_d + C_l'` (Eq. 40); negative gallops. Its
    negative is the EN-style galloping factor :math:`a_G`, > 0 unstable
    (:func:`gallopkit.galloping.criteria.galloping_factor`, which checks its inputs)."""
    return np.asarray(drag) + np.asarray(lift_slope)


def coupled_2dof(C) -> np.ndarray:
    r"""Coupled 2DOF coefficient :math:`\mathrm{Re}[\mathrm{tr}\,C - \sqrt{(\mathrm{tr}\,C)^2 - 4\det C}]`
    (Eqs. 33 and 37); negative gallops.

    Parameters
    ----------
    C : array_like, shape (..., 2, 2)
        :math:`\mathbf C_{a0}` (Eq. 37) or the modal-weighted :math:`\mathbf C_k` (Eq. 34).
    """
    C = np.asarray(C, dtype=float)
    tr = C[..., 0, 0] + C[..., 1, 1]
    det = C[..., 0, 0] * C[..., 1, 1] - C[..., 0, 1] * C[..., 1, 0]
    return np.real(tr - np.sqrt((tr * tr - 4.0 * det).astype(complex)))
