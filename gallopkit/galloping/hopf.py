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


def _real_blocks(R):
    """The real 2n x 2n matrices of (H6c), formed once a real form (kept on it): [[J_r, 0], [0, J_r]],
    [[A_r, 0], [0, A_r]] and [[0, B_r], [-B_r, 0]] (None where A_r or B_r is absent)."""
    if R.hopf is None:
        n = R.J.shape[0]

        def block(X, skew=False):
            if X is None:
                return None
            K = np.zeros((2 * n, 2 * n))
            if skew:
                K[:n, n:], K[n:, :n] = X, -X
            else:
                K[:n, :n], K[n:, n:] = X, X
            return K

        R.hopf = (block(R.J), block(R.A), block(R.B, skew=True))
    return R.hopf


def _real_steps(R, U: float, om: float, v: np.ndarray, c: np.ndarray, bounds, tol: float, max_iter: int):
    r"""(H2') in the real coordinates of a system's real form R (docs/theory.md (H6c)): with
    w = x + iy = T^H v, z = [x, y] and the border b = T^H c, the pencil's real form is
    :math:`K_J + U K_A + \omega E + U\omega K_B` (:func:`_real_blocks`, E = [[0, I], [-I, 0]]),
    so every product is real; the converged vector is T w."""
    lo, hi = bounds
    n = R.J.shape[0]
    m = 2 * n
    KJ, KA, KB = _real_blocks(R)
    T = R.T
    w = (v.conj() @ T).conj()  # T^H v
    b = (c.conj() @ T).conj()  # b^H w = c^H v
    z = np.concatenate([w.real, w.imag])
    K = np.zeros((m + 2, m + 2))
    bh = b.conj()
    K[m, :n], K[m, n:m] = bh.real, -bh.imag
    K[m + 1, :n], K[m + 1, n:m] = bh.imag, bh.real
    Kb = K[:m, :m]
    diag = np.arange(n)
    for it in range(1, max_iter + 1):
        # dF/dv = K_J + U K_A + w (E + U K_B);  dF/dU = (K_A + w K_B) z;  dF/dw = (E + U K_B) z
        if KA is None:
            Kb[...] = KJ
        else:
            np.add(KJ, U * KA, out=Kb)
        if KB is not None:
            Kb += (U * om) * KB
        Kb[diag, diag + n] += om
        Kb[diag + n, diag] -= om
        Ez = np.concatenate([z[n:], -z[:n]])
        if KB is None:
            g, h = KA @ z, Ez
        else:
            bz = KB @ z
            g = om * bz if KA is None else KA @ z + om * bz
            h = Ez + U * bz
        K[:m, m], K[:m, m + 1] = g, h
        r = Kb @ z
        r2 = np.vdot(b, z[:n] + 1j * z[n:]) - 1.0
        rhs = np.empty(m + 2)
        rhs[:m], rhs[m], rhs[m + 1] = -r, -r2.real, -r2.imag
        d = yield ("solve", K, rhs)
        if d is None or not np.isfinite(d).all():
            return None, it
        z += d[:m]
        U += d[m]
        om += d[m + 1]
        if not lo <= U <= hi:  # (H3): the iterate left the bracket
            return None, it
        if abs(d[m]) <= tol * U:
            return HopfPoint(U, om, T @ (z[:n] + 1j * z[n:]), it), it
    return None, max_iter
