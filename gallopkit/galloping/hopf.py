"""The onset as a Hopf point: Newton on the bordered Hopf system of a galloping system
(docs/theory.md (H1)-(H3)), the refinement the critical-speed search of
:mod:`gallopkit.galloping.critical` makes of its bracket."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gallopkit.galloping.batch import _transform, run_steps
from gallopkit.galloping.system import GallopingSystem

__all__ = ["HopfPoint", "hopf_point", "hopf_steps", "HOPF_TOL", "HOPF_MAX_ITER", "HOPF_GROWTH_TOL"]


@dataclass(frozen=True)
class HopfPoint:
    r"""A converged solution of the bordered Hopf system (docs/theory.md (H1)).

    Attributes
    ----------
    speed : float
        U_c [m/s], where the branch's eigenvalue is :math:`i\omega`.
    frequency : float
        :math:`\omega` [rad/s].
    vector : complex ndarray, shape (n,)
        The eigenvector v, :math:`c^H v = 1`.
    iterations : int
        Newton steps taken (one bordered linear solve each).
    """

    speed: float
    frequency: float
    vector: np.ndarray
    iterations: int


#: Newton on the bordered Hopf system stops when ``|dU| <= HOPF_TOL U`` (docs/theory.md (H3)).
HOPF_TOL = 1e-12
#: ... and gives up after this many steps (the start is within a bracket of the march).
HOPF_MAX_ITER = 8
#: (H4): at the Newton onset no eigenvalue may have Re above this fraction of ``max |lambda|``.
HOPF_GROWTH_TOL = 1e-12


def hopf_point(system: GallopingSystem, speed: float, frequency: float, vector: np.ndarray,
               bounds: tuple[float, float], *, tol: float = HOPF_TOL,
               max_iter: int = HOPF_MAX_ITER) -> tuple[HopfPoint | None, int]:
    r"""Newton on the bordered Hopf system :math:`(S(U) - i\omega I)v = 0`, :math:`c^H v = 1`
    for the real U, :math:`\omega` and the complex v (docs/theory.md (H1)-(H3)); with a
    damping linear in U, on the same equations multiplied by :math:`I + UB` (the pencil
    form (H2'), which needs no solve for S).

    Parameters
    ----------
    system : GallopingSystem
    speed, frequency : float
        Start U [m/s] and :math:`\omega` [rad/s].
    vector : complex ndarray, shape (n,)
        Start eigenvector; it also fixes the border :math:`c = v_0/(v_0^H v_0)`.
    bounds : (float, float)
        Every iterate must stay in [lo, hi] (the march's bracket, (H3)).

    Returns
    -------
    (HopfPoint or None, int)
        The converged point (None when an iterate leaves `bounds`, a step is not finite or
        `max_iter` steps do not converge) and the number of bordered solves made.
    """
    return run_steps([hopf_steps(system, speed, frequency, vector, bounds, tol=tol, max_iter=max_iter)])[0]


def hopf_steps(system: GallopingSystem, speed: float, frequency: float, vector: np.ndarray,
               bounds: tuple[float, float], *, tol: float = HOPF_TOL, max_iter: int = HOPF_MAX_ITER):
    """:func:`hopf_point` as a generator: each bordered solve is a request ``("solve", K, rhs)``
    answered with the step (None: K singular or the step not finite), so that a batch solves
    those of every point still converging as one stack (:mod:`gallopkit.galloping.batch`)."""
    lo, hi = bounds
    n = system.size
    v = np.asarray(vector, complex).copy()
    c = v / np.vdot(v, v)  # c^H v0 = 1
    R = _transform(system) if system.linear else None
    if R is not None:  # the pencil in the system's real coordinates (docs/theory.md (H6c))
        return (yield from _real_steps(R, float(speed), float(frequency), v, c, bounds, tol, max_iter))
    U, om = float(speed), float(frequency)
    K = np.zeros((2 * n + 2, 2 * n + 2))
    # the border rows [c^H, 0, 0] (real form) are the same at every step
    ch = c.conj()
    K[2 * n, :n], K[2 * n, n:2 * n] = ch.real, -ch.imag
    K[2 * n + 1, :n], K[2 * n + 1, n:2 * n] = ch.imag, ch.real
    eye = np.eye(n)
    pencil = system.linear  # (H2'): (J + U A - i w (I + U B)) v = 0, no solve for S
    if pencil:
        J0 = system.J if system.J is not None else np.diag(system.Lambda).astype(complex)
        A = system.A if system.A.any() else None  # the derivative form (T5): A = 0
        B = system.B if system.B is not None and system.B.any() else None  # the velocity form (25): B = 0
    for it in range(1, max_iter + 1):
        if pencil:  # the terms of a zero A or B left out: the same numbers as with them
            M = J0 if A is None else J0 + U * A
            if B is None:
                M = M - 1j * om * eye
                g = A @ v if A is not None else np.zeros(n, complex)  # dF/dU
                h = -1j * v  # dF/dw
            else:
                Mx = eye + U * B
                M = M - 1j * om * Mx
                g = (-1j * om * B if A is None else A - 1j * om * B) @ v
                h = -1j * (Mx @ v)
        else:
            S, dS = system.derivative(U)
            M = S - 1j * om * eye
            g = dS @ v
            h = -1j * v
        r = M @ v
        r2 = np.vdot(c, v) - 1.0
        # (H2): the real form of [[M, dF/dU, dF/dw], [c^H, 0, 0]]
        K[:n, :n], K[:n, n:2 * n] = M.real, -M.imag
        K[n:2 * n, :n], K[n:2 * n, n:2 * n] = M.imag, M.real
        K[:n, 2 * n], K[n:2 * n, 2 * n] = g.real, g.imag
        K[:n, 2 * n + 1], K[n:2 * n, 2 * n + 1] = h.real, h.imag
        rhs = -np.concatenate([r.real, r.imag, [r2.real, r2.imag]])
        d = yield ("solve", K, rhs)
        if d is None or not np.isfinite(d).all():
            return None, it
        v = v + d[:n] + 1j * d[n:2 * n]
        U += d[2 * n]
        om += d[2 * n + 1]
        if not lo <= U <= hi:  # (H3): the iterate left the bracket
            return None, it
        if abs(d[2 * n]) <= tol * U:
            return HopfPoint(U, om, v, it), it
    return None, max_iter


def _real_steps(R, U: float, om: float, v: np.ndarray, c: np.ndarray, bounds, tol: float, max_iter: int):
    r"""(H2') in the real coordinates of a system's real form R (docs/theory.md (H6c)): with
    w = x + iy = T^H v and the border b = T^H c, the pencil is :math:`M_r - i\omega N_r` with the
    real :math:`M_r = J_r + U A_r`, :math:`N_r = I + U B_r`, and the real step of (H2') is one
    complex bordered solve of size n + 1 with two right-hand sides, U and omega kept real by
    (H6c); the converged vector is T w."""
    lo, hi = bounds
    n = R.J.shape[0]
    T = R.T
    w = (v.conj() @ T).conj()  # T^H v
    b = (c.conj() @ T).conj()  # b^H w = c^H v
    xy = np.empty((n, 2))  # [x, y]
    xy[:, 0], xy[:, 1] = w.real, w.imag
    C = np.zeros((n + 1, n + 1), complex)
    C[n, :n] = b.conj()
    Cr, Ci = C.real[:n, :n], C.imag[:n, :n]  # views: the pencil's real and imaginary parts
    diag = np.arange(n)
    rhs = np.zeros((n + 1, 2), complex)
    for it in range(1, max_iter + 1):
        Mr = R.J if R.A is None else R.J + U * R.A
        Cr[...] = Mr
        if R.B is None:
            Ci[diag, diag] = -om  # -w N_r = -w I (the rest stays 0)
            Nxy = xy
        else:
            bxy = R.B @ xy
            np.multiply(R.B, -om * U, out=Ci)
            Ci[diag, diag] -= om
            Nxy = xy + U * bxy
        # dF/dU = (A_r - i w B_r) w
        gxy = np.zeros((n, 2)) if R.A is None else R.A @ xy
        if R.B is not None:
            gxy[:, 0] += om * bxy[:, 1]
            gxy[:, 1] -= om * bxy[:, 0]
        C[:n, n].real, C[:n, n].imag = gxy[:, 0], gxy[:, 1]
        Mxy = Mr @ xy
        r2 = np.vdot(b, xy[:, 0] + 1j * xy[:, 1]) - 1.0
        # right-hand sides: -[F; b^H w - 1] and [dF/dw; 0], dF/dw = -i N_r w = N_r y - i N_r x
        rhs[:n, 0].real, rhs[:n, 0].imag = -(Mxy[:, 0] + om * Nxy[:, 1]), -(Mxy[:, 1] - om * Nxy[:, 0])
        rhs[n, 0] = -r2
        rhs[:n, 1].real, rhs[:n, 1].imag = Nxy[:, 1], -Nxy[:, 0]
        sol = yield ("solve", C, rhs)
        if sol is None or not np.isfinite(sol).all() or sol[n, 1].imag == 0.0:
            return None, it
        # (H6c): C [p, a] = rhs_1 and C [q, e] = rhs_2; the real dw keeps dU = a - dw e real
        dom = sol[n, 0].imag / sol[n, 1].imag
        dU = sol[n, 0].real - dom * sol[n, 1].real
        dw = sol[:n, 0] - dom * sol[:n, 1]
        if not (np.isfinite(dom) and np.isfinite(dU)):
            return None, it
        xy[:, 0] += dw.real
        xy[:, 1] += dw.imag
        U += dU
        om += dom
        if not lo <= U <= hi:  # (H3): the iterate left the bracket
            return None, it
        if abs(dU) <= tol * U:
            return HopfPoint(U, om, T @ (xy[:, 0] + 1j * xy[:, 1]), it), it
    return None, max_iter
