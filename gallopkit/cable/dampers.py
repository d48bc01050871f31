r"""Damper laws: a device is a position, a direction in the cross-section and an impedance.

A device at :math:`z = d` acting along the unit vector :math:`\mathbf e` of the
cross-section applies the force :math:`-K(\lambda)\,(\mathbf e\cdot\mathbf q(d))\,\mathbf e`
for the time dependence :math:`e^{\lambda t}` (docs/theory.md, "Dampers as point
impedances", Eqs. D1-D4). The laws combine: a dashpot :math:`c\lambda`, a parallel spring
:math:`k` (negative allowed), an inerter or damper mass :math:`b\lambda^2`, or a
high-damping rubber spring :math:`k(1 + i\varphi)` (for :math:`\mathrm{Im}\,\lambda > 0`,
its conjugate for the conjugate root), the whole in series with a bracket spring
:math:`k_s`:

.. math:: K_0(\lambda) = c\lambda + b\lambda^2 + k(1 + i\varphi\,\mathrm{sgn}\,\mathrm{Im}\lambda),
          \qquad K(\lambda) = \frac{k_s K_0}{k_s + K_0} .

The paper's damper is the dashpot alone, :math:`K = c\lambda` (its Eq. 3).

These are pure functions of arrays and numbers; :func:`devices` is the one adapter that
turns validated :class:`~gallopkit.parameters.schema.Params` into :class:`Device` objects.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Device", "impedance", "impedance_slope", "impedance_difference", "static_stiffness"]


def _core(lam, c, k, b, phi, half=None):
    """K0 = c lam + b lam^2 + k (1 + i phi sgn): sgn is that of Im lam, or `half` (+1: the
    rubber spring continued analytically from the upper half-plane, as the root finder needs)."""
    lam = np.asarray(lam, dtype=complex)
    sgn = np.sign(lam.imag) if half is None else half
    kk = k if phi is None else k * (1.0 + 1j * phi * sgn)
    return c * lam + b * lam * lam + kk


def impedance(lam, c=0.0, k=0.0, b=0.0, ks=None, phi=None):
    r"""Device impedance :math:`K(\lambda)` [N/m] (Eqs. D1-D2).

    Parameters
    ----------
    lam : complex array_like
        Eigenvalue(s) :math:`\lambda` [1/s].
    c, k, b : float
        Dashpot [N s/m], parallel spring [N/m] and inertance [kg].
    ks : float or None
        Bracket stiffness [N/m] in series with the device; None for a rigid bracket.
    phi : float or None
        Loss factor of a rubber spring :math:`k(1 + i\varphi)`.
    """
    K0 = _core(lam, c, k, b, phi)
    if ks is None:
        return K0
    return ks * K0 / (ks + K0)


def impedance_slope(lam, c=0.0, k=0.0, b=0.0, ks=None, phi=None):
    r""":math:`dK/d\lambda` [N s/m] (the rubber spring's :math:`k(1 + i\varphi)` is held
    constant on each half-plane)."""
    lam = np.asarray(lam, dtype=complex)
    d0 = c + 2.0 * b * lam
    if ks is None:
        return d0 + 0j
    K0 = _core(lam, c, k, b, phi)
    return ks * ks * d0 / (ks + K0) ** 2


def impedance_difference(l1, l2, c=0.0, k=0.0, b=0.0, ks=None, phi=None):
    r"""Divided difference :math:`[K(\lambda_1) - K(\lambda_2)]/(\lambda_1 - \lambda_2)`
    [N s/m], :math:`dK/d\lambda` where the two coincide (the device term of the
    bi-orthogonality, Eq. D5)."""
    l1, l2 = np.broadcast_arrays(np.asarray(l1, complex), np.asarray(l2, complex))
    same = np.abs(l1 - l2) <= 1e-12 * np.maximum(np.abs(l1), 1e-300)
    with np.errstate(divide="ignore", invalid="ignore"):
        dd = (impedance(l1, c, k, b, ks, phi) - impedance(l2, c, k, b, ks, phi)) / (l1 - l2)
    return np.where(same, impedance_slope(l1, c, k, b, ks, phi), dd)


def static_stiffness(k=0.0, ks=None) -> float:
    """K(0) [N/m]: the spring, in series with the bracket."""
    return float(k if ks is None else ks * k / (ks + k))


@dataclass(frozen=True)
class Device:
    r"""One damping device (module docstring).

    Attributes
    ----------
    position : float
        :math:`d/L` in (0, 1).
    angle : float
        Direction of action [deg from the y axis toward x]: 0 acts in plane y, 90 in plane x.
    coefficient, stiffness, inertance : float
        c [N s/m], k [N/m], b [kg].
    support_stiffness, loss_factor : float or None
        :math:`k_s` [N/m] (None: rigid bracket), :math:`\varphi` (None: no rubber).
    """

    position: float
    angle: float
    coefficient: float
    stiffness: float = 0.0
    inertance: float = 0.0
    support_stiffness: float | None = None
    loss_factor: float | None = None

    @property
    def unit(self) -> np.ndarray:
        """The direction :math:`\\mathbf e = (\\sin\\alpha, \\cos\\alpha)` in (x, y)."""
        a = math.radians(self.angle)
        e = np.array([math.sin(a), math.cos(a)])
        e[np.abs(e) < 1e-15] = 0.0  # 0 and 90 deg act in one plane exactly
        return e

    @property
    def principal_plane(self) -> str | None:
        """'x' or 'y' for a device in a principal plane, None for an inclined one."""
        e = self.unit
        return "y" if e[0] == 0.0 else ("x" if e[1] == 0.0 else None)

    @property
    def law(self) -> dict:
        return dict(c=self.coefficient, k=self.stiffness, b=self.inertance, ks=self.support_stiffness,
                    phi=self.loss_factor)

    @property
    def is_viscous(self) -> bool:
        """The paper's device: a dashpot alone."""
        return (self.stiffness == 0.0 and self.inertance == 0.0 and self.support_stiffness is None
                and self.loss_factor is None)

    @property
    def internal_order(self) -> int:
        """Number of eigenvalues the bracket's internal coordinate adds (0 on a rigid
        bracket; 1 for a massless node with a dashpot, 2 with an inerter)."""
        if self.support_stiffness is None:
            return 0
        return 2 if self.inertance > 0.0 else (1 if self.coefficient > 0.0 else 0)

    def impedance(self, lam):
        return impedance(lam, **self.law)

    def slope(self, lam):
        return impedance_slope(lam, **self.law)

    def difference(self, l1, l2):
        return impedance_difference(l1, l2, **self.law)

    def with_coefficient(self, c: float) -> "Device":
        from dataclasses import replace

        return replace(self, coefficient=float(c))

    def fe_matrices(self):
        r"""What the device adds to a finite-element model (docs/theory.md, Eq. D6).

        Returns ``(M, C, K)``, square arrays over the node's two translations (x, y) and,
        with a bracket, one more internal coordinate u along :math:`\mathbf e` (the massless
        bracket node): the device acts between :math:`\mathbf e\cdot\mathbf q` and u with
        ``g = (e, -1)``, and the bracket spring between u and the ground. K is complex for a
        rubber spring (the :math:`\mathrm{Im}\,\lambda > 0` half of the spectrum is the
        physical one).
        """
        e = self.unit
        k = self.stiffness * (1.0 + 1j * self.loss_factor) if self.loss_factor is not None else self.stiffness
        if self.support_stiffness is None:
            P = np.outer(e, e)
            return self.inertance * P, self.coefficient * P, k * P + 0j
        g = np.append(e, -1.0)
        P = np.outer(g, g)
        K = k * P + 0j
        K[2, 2] += self.support_stiffness
        return self.inertance * P, self.coefficient * P, K
