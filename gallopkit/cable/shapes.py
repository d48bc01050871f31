r"""Shapes and quadrature of the taut string's complex modes (docs/theory.md (4)-(5), (11)).

The shapes of a damped plane, unity at the damper, and of a near-defective pair (their mean
and divided difference); the composite Gauss rule fine enough for products of modes; the
inherent damping added classically to a set of eigenvalues. Pure functions of arrays.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.polynomial.legendre import leggauss as _leggauss

__all__ = ["mode_shapes", "quadrature", "with_inherent_damping"]


#: Beyond this Im w, e^{iw} (about 1e-130) is near underflow: :func:`_sin_ratio` keeps two exponentials.
_SIN_RATIO_FAR = 300.0


def _sin_ratio(w1, w2):
    """sin(w1)/sin(w2) for Im w >= 0, overflow-free (docs/theory.md (6a)): e^{-i(w1-w2)} (1-e^{2iw1})/(1-e^{2iw2}).

    With :math:`E = e^{iw}` (:math:`|E| \\le 1`) this is :math:`(E_2/E_1)(1-E_1^2)/(1-E_2^2)`:
    one complex exponential an entry instead of two, while every Im w lies in
    [0, _SIN_RATIO_FAR] (then neither E underflows); the two-exponential form otherwise."""
    w1, w2 = np.asarray(w1), np.asarray(w2)
    lo = min(w1.imag.min(initial=0.0), w2.imag.min(initial=0.0))
    hi = max(w1.imag.max(initial=0.0), w2.imag.max(initial=0.0))
    if lo < 0.0 or hi > _SIN_RATIO_FAR:
        return np.exp(-1j * (w1 - w2)) * (1.0 - np.exp(2j * w1)) / (1.0 - np.exp(2j * w2))
    e1, e2 = np.exp(1j * w1), np.exp(1j * w2)
    return (e2 / e1) * (1.0 - e1 * e1) / (1.0 - e2 * e2)


def mode_shapes(zeta, theta, a, node=None):
    r"""Mode shapes of Eqs. (4)-(5), unity at the damper, at stations :math:`\zeta = z/L`.

    .. math:: \varphi(z) = \frac{\sin\beta z}{\sin\beta d}\ (z \le d), \qquad
              \varphi(z) = \frac{\sin\beta (L-z)}{\sin\beta (L-d)}\ (z \ge d)

    With no damper (`a` None) the shapes are :math:`\sin(\theta z/L)`. A mode with a node at
    the damper (`node` True) cannot be unity there; it is the taut-string sine.

    Parameters
    ----------
    zeta : array_like, shape (n_points,)
    theta : complex array_like, shape (n_modes,)
    a : float or None
    node : bool array_like, shape (n_modes,), optional

    Returns
    -------
    complex ndarray, shape (n_points, n_modes)
    """
    zeta = np.asarray(zeta, dtype=float)[:, None]
    theta = np.asarray(theta, dtype=complex)[None, :]
    if a is None:
        if not np.any(theta.imag):  # the taut string's real wavenumbers: the real sine
            return np.sin(theta.real * zeta).astype(complex)
        return np.sin(theta * zeta)
    left = zeta[:, 0] <= a
    k = int(np.count_nonzero(left))
    if left[:k].all():  # the stations in order along the cable (a quadrature's): two slices
        left, right = slice(0, k), slice(k, None)
    else:
        right = ~left
    phi = np.empty((zeta.shape[0], theta.shape[1]), complex)
    with np.errstate(all="ignore"):  # each side of the damper evaluated where it applies
        phi[left] = _sin_ratio(theta * zeta[left], theta * a)
        phi[right] = _sin_ratio(theta * (1.0 - zeta[right]), theta * (1.0 - a))
    if node is not None and np.any(node):
        node = np.asarray(node, bool)
        phi[:, node] = np.sin(theta[:, node].real * zeta)
    return phi


def _pair_shapes(zeta, theta_i, theta_j, a):
    r"""Mean and divided difference of the shapes of two close roots (docs: theory, branch points).

    :math:`\varphi_s = (\varphi(\theta_i) + \varphi(\theta_j))/2`,
    :math:`\varphi_d = (\varphi(\theta_i) - \varphi(\theta_j))/(\theta_i - \theta_j)`; as the
    roots merge, :math:`\varphi_d \to \partial\varphi/\partial\theta` at the double root,
    taken there by a Richardson-extrapolated central difference (error ~1e-12).
    """
    delta = theta_i - theta_j
    pts = np.array([theta_i, theta_j])
    if abs(delta) > 1e-5:
        phi = mode_shapes(zeta, pts, a)
        return 0.5 * (phi[:, 0] + phi[:, 1]), (phi[:, 0] - phi[:, 1]) / delta
    mid = 0.5 * (theta_i + theta_j)
    h = 1e-3
    p = mode_shapes(zeta, mid + np.array([h, -h, h / 2, -h / 2, 0.0]), a)
    d1 = (p[:, 0] - p[:, 1]) / (2 * h)
    d2 = (p[:, 2] - p[:, 3]) / h
    # the mean of the two shapes differs from the shape at the mean by O(delta^2) < 1e-10
    return p[:, 4], (4.0 * d2 - d1) / 3.0


@lru_cache(maxsize=8)
def _gauss(n: int):
    x, w = _leggauss(n)
    x.flags.writeable = False
    w.flags.writeable = False
    return x, w


def quadrature(breaks, kmax: float, points_per_panel: int = 10):
    """Composite Gauss-Legendre rule on [0, 1] in zeta = z/L, split at `breaks`.

    Each segment gets panels no longer than one half-wave of the fastest variation
    ``|theta| <= kmax`` (shapes and their products), so integrals of products of modes and
    smooth profiles are accurate to near machine precision.

    Returns
    -------
    nodes, weights : ndarray, shape (n_points,)
    """
    pts = tuple(sorted({0.0, 1.0, *[float(b) for b in breaks if b is not None]}))
    nodes, weights = _composite(pts, float(kmax), int(points_per_panel))
    return nodes.copy(), weights.copy()


@lru_cache(maxsize=512)
def _composite(pts, kmax, points_per_panel):
    """:func:`quadrature` on the segments between `pts` (read-only; one rule asked for twice,
    by a plane's audit and by its galloping system, is built once; 512 rules, a few kB each,
    cover the bases of a batch of 100 points built before their systems)."""
    x, w = _gauss(points_per_panel)
    nodes, weights = [], []
    for lo, hi in zip(pts[:-1], pts[1:]):
        n_pan = max(1, int(math.ceil(2.0 * kmax * (hi - lo) / math.pi)))
        edges = np.linspace(lo, hi, n_pan + 1)
        half = 0.5 * np.diff(edges)
        mid = 0.5 * (edges[1:] + edges[:-1])
        nodes.append((mid[:, None] + half[:, None] * x[None, :]).ravel())
        weights.append((half[:, None] * w[None, :]).ravel())
    nodes, weights = np.concatenate(nodes), np.concatenate(weights)
    nodes.flags.writeable = False
    weights.flags.writeable = False
    return nodes, weights


def with_inherent_damping(lam: np.ndarray, zs: float, oscillatory: np.ndarray) -> np.ndarray:
    r"""Eigenvalues with an inherent damping ratio added classically to each oscillatory mode.

    :math:`\omega = |\lambda|` is kept and :math:`\zeta \to \zeta + \zeta_s` (Eq. 11); real
    (non-oscillatory) eigenvalues are left as they are.
    """
    lam = np.asarray(lam, complex)
    if zs == 0.0:
        return lam
    w = np.abs(lam)
    zeta = -lam.real / w + zs
    if np.any(zeta[oscillatory] >= 1.0):
        raise ValueError(
            f"cable.structural_damping_ratio = {zs} makes a mode overdamped "
            f"(damper damping ratio {np.max(-lam.real / w):.3f} + {zs} >= 1)")
    new = w * (-zeta + 1j * np.sqrt(np.clip(1.0 - zeta**2, 0.0, None)))
    return np.where(oscillatory, new, lam)
