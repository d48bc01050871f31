r"""Free vibration of a taut cable with a viscous damper: complex modes (docs/theory.md (3)-(16)).

Conventions (docs/theory.md (1)-(2)): time dependence :math:`e^{\lambda t}`, a mode's
eigenvalue is :math:`\lambda = \omega(-\zeta + i\sqrt{1-\zeta^2})` (Eq. 11), so
:math:`\omega = |\lambda|` [rad/s], :math:`\zeta = -\mathrm{Re}\,\lambda/|\lambda|` and the
damped frequency is :math:`\mathrm{Im}\,\lambda / 2\pi` [Hz]. The complex wave number
:math:`\beta` gives :math:`\lambda = i \beta c_s` with :math:`c_s = \sqrt{T/m}`. Internally
the non-dimensional :math:`\theta = \beta L` is used, with :math:`a = d/L` and
:math:`\eta = c/\sqrt{T m}`.

Frequency equation (from the jump condition, Eq. 3). Writing
:math:`E_1 = e^{2 i a \theta}`, :math:`E_2 = e^{2 i (1-a) \theta}`, :math:`E = E_1 E_2`,

.. math:: \sin\theta + i\eta \sin(a\theta)\sin((1-a)\theta)
          = -\frac{e^{-i\theta}}{4i}\,\bigl[2(1-E) - \eta (1-E_1)(1-E_2)\bigr] = 0 .

The bracket :math:`F(\theta)` is entire and bounded for :math:`\mathrm{Im}\,\theta \ge 0`,
where every root lies (the cable-damper system is dissipative), so it is the form solved
here: no overflow for heavily damped roots. (Derivation: substitute
:math:`\sin w = e^{-iw}(e^{2iw}-1)/(2i)` into each sine.)

Exact roots are found by continuation in the damper coefficient (see
:func:`exact_wavenumbers`); the asymptotic roots are Eq. (13) (Krenk 2000).

References
----------
.. [1] Krenk, S. (2000). Vibrations of a taut cable with an external damper.
   J. Appl. Mech. 67(4), 772-776.
.. [2] The paper (galloping of a stay cable with an attached viscous damper considering
   complex modes), Eqs. (1)-(13) and Appendix Eqs. (A.1)-(A.15); restated in docs/theory.md
   (1)-(16), and the overflow-free form as Eq. (T1).
"""
from __future__ import annotations

import contextlib
import contextvars
import math
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np
from numpy.polynomial.legendre import leggauss as _leggauss

__all__ = [
    "Modes",
    "frequency_equation",
    "exact_wavenumbers",
    "band_wavenumbers",
    "asymptotic_wavenumbers",
    "asymptotic_device_wavenumbers",
    "non_oscillatory_wavenumber",
    "optimal_coefficient",
    "damper_modes",
    "cable_modes",
    "string_modes",
    "mode_shapes",
    "quadrature",
    "carry_roots",
    "RootFindingError",
]


class RootFindingError(ValueError):
    """The exact modes cannot answer for these inputs: a root that cannot be resolved (a
    branch point) or a basis too ill-conditioned for a truncated expansion. A ValueError, so
    the command line reports it in one line (exit status 2) naming the damper's d/L and eta."""


# ---------------------------------------------------------------------------------------
# Frequency equation
def _exps(theta, a):
    e1 = np.exp(2j * a * theta)
    e2 = np.exp(2j * (1.0 - a) * theta)
    return e1, e2


def frequency_equation(theta, a, eta):
    r"""Pole-free, overflow-free frequency equation :math:`F(\theta)` (module docstring).

    Parameters
    ----------
    theta : complex array_like
        Non-dimensional wave number :math:`\beta L`.
    a : float
        Damper position d/L, 0 < a < 1.
    eta : float
        Non-dimensional damper coefficient :math:`c/\sqrt{Tm}`.

    Returns
    -------
    complex ndarray
        :math:`F = 2(1-E) - \eta(1-E_1)(1-E_2)`; zero at every root of
        :math:`\cot(\beta d) + \cot(\beta(L-d)) = -i\eta` and at the undamped modes with a
        node at the damper.
    """
    theta = np.asarray(theta, dtype=complex)
    e1, e2 = _exps(theta, a)
    return 2.0 * (1.0 - e1 * e2) - eta * (1.0 - e1) * (1.0 - e2)


def _F_and_derivs(theta, a, eta, s=None):
    """F, dF/dtheta and dF/d(parameter) in the eta form, or the s = 1/eta form if s is given."""
    e1, e2 = _exps(theta, a)
    e = e1 * e2
    one_e = 1.0 - e
    prod = (1.0 - e1) * (1.0 - e2)
    dprod = -(2j * a * e1 * (1.0 - e2) + 2j * (1.0 - a) * e2 * (1.0 - e1))
    if s is None:
        f = 2.0 * one_e - eta * prod
        df = -4j * e - eta * dprod
        dpar = -prod
    else:
        # s F / eta ... written as G(theta, s) = 2 s (1 - E) - (1-E1)(1-E2)
        f = 2.0 * s * one_e - prod
        df = -4j * s * e - dprod
        dpar = 2.0 * one_e
    return f, df, dpar


def _newton(theta, a, par, form, max_iter=12, tol=1e-14):
    """Vectorised Newton on F(theta; par) = 0 (form 'eta' or 's'). Returns (theta, converged, iterations)."""
    theta = theta.copy()
    conv = np.zeros(theta.shape, dtype=bool)
    iters = np.zeros(theta.shape, dtype=int)
    for _ in range(max_iter):
        todo = ~conv
        if not todo.any():
            break
        th = theta[todo]
        if form == "eta":
            f, df, _ = _F_and_derivs(th, a, par[todo])
        else:
            f, df, _ = _F_and_derivs(th, a, None, s=par[todo])
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            step = f / df  # a wild predictor far up the imaginary axis: not finite, not converged
        th_new = th - step
        theta[todo] = th_new
        iters[todo] += 1
        # converged: a negligible step, or a residual at the rounding level of F's terms
        # (near eta = 2 the roots are ill-conditioned and steps stall above 1e-14)
        scale = 2.0 + 2.0 * np.abs(par[todo])  # size of F's terms in either form
        conv[todo] = (np.abs(step) <= tol * np.maximum(1.0, np.abs(th_new))) | (
            (np.abs(f) <= 8 * np.finfo(float).eps * scale) & (np.abs(step) <= 1e-9 * np.maximum(1.0, np.abs(th_new))))
    return theta, conv, iters


def _continue(theta0, p0, p1, a, form, detour=0.3, escape=np.inf):
    """Adaptive predictor-corrector continuation of roots from parameter p0 to p1.

    form = 'eta': F(theta; eta = p); form = 's': G(theta; s = p), s = 1/eta.
    The parameter runs along the complex arc p(t) = p0 + (p1 - p0)(t + i*detour*t(1-t)),
    0 <= t <= 1, which avoids the branch points (double roots) that symmetric damper
    positions place exactly on the real axis (e.g. a = 1/3 at eta = sqrt(3)); the roots
    at the real end point are the same whatever the path. Each branch carries its own t
    and step. A step is accepted when Newton converges within a few iterations and the
    corrector lands close to the tangent predictor (so a branch cannot jump onto a
    neighbour); otherwise the step is quartered.

    A branch whose modulus passes `escape` is left there (it has left the band of the
    wanted roots: near eta = 2 a family of roots runs off to Im theta -> infinity), and a
    branch whose step shrinks below 1e-13 stalls. Returns the roots, a mask of escaped
    branches and a mask of stalled ones (their theta is where they stopped).
    """
    theta = np.asarray(theta0, dtype=complex).copy()
    nb = theta.size
    dp = complex(p1 - p0)

    def par(t):
        return p0 + dp * (t + 1j * detour * t * (1.0 - t))

    t = np.zeros(nb)
    h = np.full(nb, 1.0 / 8.0)
    done = np.zeros(nb, dtype=bool)
    escaped = np.zeros(nb, dtype=bool)
    stalled = np.zeros(nb, dtype=bool)
    for _ in range(20000):
        act = ~done
        if not act.any():
            break
        th = theta[act]
        tt = t[act]
        tn = np.minimum(tt + h[act], 1.0)
        pt = par(tt)
        if form == "eta":
            f, df, dpar = _F_and_derivs(th, a, pt)
        else:
            f, df, dpar = _F_and_derivs(th, a, None, s=pt)
        dpdt = dp * (1.0 + 1j * detour * (1.0 - 2.0 * tt))
        pred = th - dpar / df * dpdt * (tn - tt)
        corr, conv, iters = _newton(pred, a, par(tn), form, max_iter=6, tol=1e-10)  # polished at the end
        move = np.abs(pred - th)
        err = np.abs(corr - pred)
        ok = conv & (iters <= 5) & (err <= 0.2 * move + 1e-12 * np.maximum(1.0, np.abs(th)))
        # also refuse large moves in one step (the local root spacing is ~ pi)
        ok &= np.abs(corr - th) <= 0.5
        idx = np.flatnonzero(act)
        acc = idx[ok]
        rej = idx[~ok]
        theta[acc] = corr[ok]
        t[acc] = tn[ok]
        h[acc] = np.minimum(h[acc] * 1.6, 0.5)
        h[rej] *= 0.25
        escaped |= np.abs(theta) > escape
        stalled |= h < 1e-13
        done = (t >= 1.0) | escaped | stalled
    else:  # pragma: no cover - the loop always ends well before
        raise RootFindingError("continuation did not finish")
    return theta, escaped, stalled & ~escaped


def _poles(a, count):
    """The first `count` pinned-cable wave numbers k pi/a and k pi/(1-a), sorted, with kind."""
    k1 = np.arange(1, int(count * a) + count + 2)
    k2 = np.arange(1, int(count * (1 - a)) + count + 2)
    p = np.concatenate([k1 * np.pi / a, k2 * np.pi / (1.0 - a)])
    kind = np.concatenate([np.zeros(k1.size, int), np.ones(k2.size, int)])
    order = np.argsort(p, kind="stable")
    return p[order][:count], kind[order][:count]


def _pinned_start(a, count, s0):
    """Starting roots of G(theta; s0) = 0 near the poles, for small s0 = 1/eta.

    Near an isolated pole p of the short (long) segment, theta ~ p + i s/a (p + i s/(1-a)).
    Two poles closer than the interaction range (a near-node at the damper) are solved
    together from the local quadratic a(1-a)u^2 - (a(1-a)delta + i s)u + i s (1-a) delta = 0,
    u = theta - p1, delta = p2 - p1 (derived by expanding the exponentials to first order).
    """
    p, kind = _poles(a, count + 1)
    r = np.where(kind == 0, 1.0 / a, 1.0 / (1.0 - a))
    theta = p + 1j * s0 * r
    reach = 1e3 * s0 * (1.0 / a + 1.0 / (1.0 - a))
    i = 0
    while i < count:
        if i + 1 < p.size and (p[i + 1] - p[i]) < reach and kind[i] != kind[i + 1]:
            # orient so that p1 is the short-segment pole
            if kind[i] == 0:
                p1, p2 = p[i], p[i + 1]
            else:
                p1, p2 = p[i + 1], p[i]
            delta = p2 - p1
            A = a * (1 - a)
            B = A * delta + 1j * s0
            C = 1j * s0 * (1 - a) * delta
            disc = np.sqrt(B * B - 4 * A * C)
            u = np.array([(B - disc) / (2 * A), (B + disc) / (2 * A)])
            roots = np.sort_complex(p1 + u)
            theta[i], theta[i + 1] = roots[0], roots[1]
            i += 2
        else:
            i += 1
    return theta[:count]


def exact_wavenumbers(a: float, eta: float, n_modes: int):
    r"""Every root of the exact frequency equation, in frequency order.

    Parameters
    ----------
    a : float
        Damper position d/L, 0 < a < 1.
    eta : float
        Non-dimensional damper coefficient :math:`\eta = c/\sqrt{Tm} \ge 0`.
    n_modes : int
        Number of oscillatory roots wanted.

    Returns
    -------
    theta : complex ndarray, shape (n_modes,)
        :math:`\beta_n L` with Re increasing (frequency order), Im >= 0.
    gamma_L : float or None
        :math:`\gamma L` of the non-oscillatory root :math:`\beta = i\gamma` when
        :math:`\eta > 2`, else None (see :func:`non_oscillatory_wavenumber`).

    Notes
    -----
    Continuation: for :math:`\eta \le 2` each root is followed from the taut-string root
    :math:`n\pi` at :math:`\eta = 0`; for :math:`\eta > 2` from the pinned-cable roots
    :math:`k\pi/a`, :math:`k\pi/(1-a)` at :math:`\eta = \infty` in :math:`s = 1/\eta`.
    :math:`\eta = 2` separates the two because a family of roots has
    :math:`\mathrm{Im}\,\theta \to \infty` there (:math:`E_1 \to 1 - 2/\eta`, from the
    large-Im expansion of F), so no path through it exists. Undamped modes with a node at
    the damper (:math:`n a` an integer) are roots for every :math:`\eta`.
    After continuation the roots are checked distinct; extra branches beyond `n_modes`
    are followed so that the lowest `n_modes` in frequency are complete.
    """
    _check_root_args(a, eta, n_modes)
    m = n_modes + 4 + n_modes // 5
    for _ in range(4):
        try:
            theta, gamma = _carried_roots(a, eta, m, np.inf)
            return theta[:n_modes], gamma
        except _Unpaired:  # the top branch met one that was not followed: follow more
            m += 4
    raise RootFindingError(f"the roots could not be paired at a branch point (d/L = {a}, eta = {eta})")


def band_wavenumbers(a: float, eta: float, n_modes: int):
    r"""The roots of the modal band: the `n_modes` oscillatory roots of smallest modulus.

    The band of a basis of N modes is the N oscillatory roots of smallest
    :math:`|\theta|` (smallest :math:`\omega = |\lambda|`, Eq. 11; the finite-element
    model counts its modes the same way), with the non-oscillatory root when its
    :math:`\gamma L` lies below the band edge, the midpoint between the N-th and the
    (N+1)-th oscillatory modulus. Near :math:`\eta = 2` a family of roots localised at the
    damper has :math:`\mathrm{Im}\,\theta \to \infty` (docs: theory, the damper modes
    near the matched impedance); in frequency (Re) order they would be counted among the
    lowest modes, by modulus they leave the band, continuously in :math:`\eta`.

    Returns
    -------
    theta : complex ndarray, shape (n_modes,) or (n_modes + 1,)
        The band's oscillatory roots in frequency order (Re increasing); one more when the
        N-th and the (N+1)-th are a close pair (:data:`PAIR_GAP`), which is kept whole.
    gamma_L : float or None
        The non-oscillatory root's :math:`\gamma L` when it lies in the band.
    edge : float
        The band edge in :math:`|\theta|`.
    """
    _check_root_args(a, eta, n_modes)
    m = n_modes + 4 + n_modes // 5
    while True:
        # a branch beyond this modulus is outside the band of any of the first m roots
        try:
            theta, gamma = _carried_roots(a, eta, m, (m + 2) * np.pi)
        except _Unpaired:
            m += 4
            continue
        by_mod = theta[np.argsort(np.abs(theta), kind="stable")]
        # complete when the band edge lies below where the untracked branches start (m pi);
        # near eta = 2 up to half the branches leave (all of the odd ones at d/L = 0.5)
        if by_mod.size > n_modes:
            edge = 0.5 * (abs(by_mod[n_modes - 1]) + abs(by_mod[n_modes]))
            if edge < (m - 1) * np.pi:
                break
        if m > 4 * n_modes + 40:  # pragma: no cover - twice the branches always suffice
            raise RootFindingError(f"the band of {n_modes} modes could not be completed (d/L = {a}, eta = {eta})")
        m *= 2
    count = n_modes
    if abs(by_mod[count] - by_mod[count - 1]) < PAIR_GAP:  # a close pair is kept whole
        count += 1
        edge = 0.5 * (abs(by_mod[count - 1]) + abs(by_mod[count]))
    band = _frequency_order(by_mod[:count])
    if gamma is not None and gamma >= edge:
        gamma = None
    return band, gamma, float(edge)


def _check_root_args(a, eta, n_modes):
    if not (0.0 < a < 1.0):
        raise ValueError(f"damper position a = d/L = {a} must lie strictly between 0 and 1")
    if not (eta >= 0.0 and math.isfinite(eta)):
        raise ValueError(f"eta = c/sqrt(Tm) = {eta} must be a finite number >= 0")
    if n_modes < 1:
        raise ValueError(f"n_modes = {n_modes} must be >= 1")


# ---------------------------------------------------------------------------------------
# Carrying roots between neighbouring calls
#: A warm root may move by at most this fraction of its distance to the nearest other root.
CARRY_MOVE = 0.25
#: Identical inputs remembered per context (oldest dropped first).
CARRY_MEMORY = 256


class RootCarry:
    """The state of one :func:`carry_roots` context: the last roots per (a, branches, escape,
    side of eta = 2), the results of identical inputs, and counts of warm and cold solves."""

    def __init__(self):
        self.last: dict = {}
        self.same: dict = {}
        self.warm = 0
        self.cold = 0
        self.reused = 0
        self.memo: dict = {}  # other pure results keyed by their inputs (damper_modes)

    def roots(self, a, eta, m, escape):
        exact = (a, eta, m, escape)
        if exact in self.same:
            self.reused += 1
            theta, gamma = self.same[exact]
            return theta.copy(), gamma
        side = (a, m, escape, eta > 2.0)
        theta = None
        if side in self.last:
            theta = _warm_roots(self.last[side], a, eta, escape)
        if theta is None:
            theta, gamma = _roots(a, eta, m, escape)
            self.cold += 1
        else:
            gamma = non_oscillatory_wavenumber(a, eta) if eta > 2.0 else None
            self.warm += 1
        self.last[side] = theta.copy()
        if len(self.same) >= CARRY_MEMORY:
            self.same.pop(next(iter(self.same)))
        self.same[exact] = (theta.copy(), gamma)
        return theta, gamma


_CARRY: contextvars.ContextVar = contextvars.ContextVar("gallopkit_carry_roots", default=None)


@contextlib.contextmanager
def carry_roots():
    """Within the block, :func:`band_wavenumbers` and :func:`exact_wavenumbers` start from the
    roots of the previous call with the same d/L, number of modes and side of eta = 2, by
    Newton polish, and identical inputs return the stored result (bit-identical); the
    exact modes of one plane (:func:`damper_modes`) are reused for identical inputs too.

    A warm start is kept only if every root converged, none moved by more than
    :data:`CARRY_MOVE` of its distance to the nearest other root, the roots are distinct,
    none left the band's escape radius and no two form a close pair; otherwise the full
    continuation answers. The state lives in a :mod:`contextvars` variable, so it is per
    task (thread, asyncio task) and the results depend only on the sequence of calls made
    inside the block. Nested blocks start afresh. Yields the :class:`RootCarry` (its
    ``warm``, ``cold`` and ``reused`` counts).

    Examples
    --------
    >>> with carry_roots():                       # doctest: +SKIP
    ...     for c in coefficients:
    ...         critical_wind_speed(params_with(c), "full")
    """
    token = _CARRY.set(RootCarry())
    try:
        yield _CARRY.get()
    finally:
        _CARRY.reset(token)


def _carried_roots(a, eta, m, escape):
    carry = _CARRY.get()
    if carry is None or eta == 0.0:  # eta = 0: the roots n pi are exact as they are
        return _roots(a, eta, m, escape)
    return carry.roots(a, eta, m, escape)


def _warm_roots(prev, a, eta, escape):
    """The roots at `eta` by Newton from `prev` (those of a neighbouring eta on the same side
    of 2, frequency order), with the checks of :func:`carry_roots`; None if any fails."""
    m = prev.size
    if m < 2 or (np.abs(np.diff(prev)) < PAIR_GAP).any():
        return None  # a close pair is refined as one by the continuation: leave it to it
    with np.errstate(all="ignore"):  # a wild guess may overflow: not finite, not converged
        theta, conv, _ = _newton(prev, a, np.full(m, float(eta)), "eta", max_iter=12)
    if not conv.all() or not np.isfinite(theta).all():
        return None
    gap = np.abs(prev[:, None] - prev[None, :])
    np.fill_diagonal(gap, np.inf)
    if (np.abs(theta - prev) > CARRY_MOVE * gap.min(axis=1)).any() or (np.abs(theta) > escape).any():
        return None
    try:
        theta = _polish(theta, a, eta)
        theta = theta[_frequency_order_index(theta)]
        if (np.abs(np.diff(theta)) < PAIR_GAP).any():
            return None
        _check_distinct(theta, a, eta)
    except RootFindingError:
        return None
    return theta


def _roots(a, eta, m, escape):
    """The roots followed from the m lowest starting roots, in frequency order, and gamma L.

    Branches that leave through `escape` (in modulus) are dropped; see :func:`_continue`.
    """
    merged = np.zeros(m, dtype=bool)
    if eta == 0.0:
        theta = np.pi * np.arange(1, m + 1).astype(complex)
    elif eta <= 2.0:
        theta0 = np.pi * np.arange(1, m + 1).astype(complex)
        theta, merged = _follow(theta0, 0.0, eta, a, "eta", eta, escape)
    else:
        s_t = 1.0 / eta
        s0 = min(s_t, 1e-9)
        theta0 = _pinned_start(a, m, s0)
        theta0, conv, _ = _newton(theta0, a, np.full(m, s0), "s")
        if s0 == s_t:
            theta = theta0
        else:
            theta, merged = _follow(theta0, s0, s_t, a, "s", eta, escape)
    if eta > 0.0:  # eta = 0: the taut-string roots n pi are exact as they are
        theta[~merged] = _polish(theta[~merged], a, eta)  # a merged pair is solved as one
    order = _frequency_order_index(theta)
    theta, merged = theta[order], merged[order]
    if eta > 0.0:
        for i in range(theta.size - 1):  # close pairs: solved together, well conditioned
            if abs(theta[i + 1] - theta[i]) < PAIR_GAP and theta[i].imag > 0 and theta[i + 1].imag > 0:
                theta[i], theta[i + 1] = _refine_pair(theta[i], theta[i + 1], a, eta)
                merged[[i, i + 1]] = True
    _check_distinct(theta[~merged], a, eta)
    gamma = non_oscillatory_wavenumber(a, eta) if eta > 2.0 else None
    return theta, gamma


def _follow(theta0, p0, p1, a, form, eta, escape):
    """Continue the roots from p0 to p1 (:func:`_continue`), finish the stalled branches and
    drop the escaped ones; returns the roots and the mask of those solved as merged pairs."""
    theta, escaped, stalled = _continue(theta0, p0, p1, a, form, escape=escape)
    theta, escaped, merged = _settle_stalled(theta, escaped, stalled, a, eta, escape)
    return theta[~escaped], merged[~escaped]


def _settle_stalled(theta, escaped, stalled, a, eta, escape):
    r"""Finish the branches that stalled before the end of their path.

    A branch of the damper-localised family (short-segment factor
    :math:`|e^{2i\min(a,1-a)\theta}| < 10^{-3}`) stalls when :math:`\eta` is so close to 2 that
    its root lies very far up the imaginary axis: at :math:`\eta = 2` exactly it is at
    infinity (dropped); otherwise it is solved directly at the target from the large-Im
    asymptote :math:`E_s = 1 - 2/\eta` with Newton on :math:`F/E_s`, which stays well
    conditioned there. Any other stalled branch is two roots meeting (a branch point).
    """
    merged = np.zeros(theta.size, dtype=bool)
    if not stalled.any():
        return theta, escaped, merged
    theta, escaped = theta.copy(), escaped.copy()
    short = min(a, 1.0 - a)
    meeting = []
    for j in np.flatnonzero(stalled):
        th = theta[j]
        localised = abs(eta - 2.0) < 1e-2 and np.exp(-2.0 * short * th.imag) < 1e-3
        if not localised:
            meeting.append(j)
            continue
        if eta == 2.0:
            escaped[j] = True  # the family lies at infinity at the matched impedance
            continue
        root = _localised_root(th, a, eta)
        if root is None:
            raise RootFindingError(f"the damper-localised root near theta = {th:.6g} did not converge "
                                   f"(d/L = {a}, eta = {eta})")
        theta[j] = root
        escaped[j] = abs(root) > escape
    # the others are two roots meeting at a branch point: solve the pair as one
    while meeting:
        j = meeting.pop(0)
        k = min(meeting, key=lambda i: abs(theta[i] - theta[j]), default=None)
        if (k is None or abs(theta[k] - theta[j]) > 1e-3 * max(1.0, abs(theta[j]))) and \
                abs(theta[j]) > escape - 3.0 * np.pi:
            escaped[j] = True  # its partner is an untracked branch: both lie beyond the band
            continue
        if k is None or abs(theta[k] - theta[j]) > 1e-3 * max(1.0, abs(theta[j])):
            raise _Unpaired(
                f"a root stalled near theta = {theta[j]:.6g} (d/L = {a}, eta = {eta}) without a partner "
                "to merge with; the exact modes cannot be resolved here: use the finite-element solver")
        meeting.remove(k)
        centre = _double_root(0.5 * (theta[j] + theta[k]), a, eta)
        theta[j], theta[k] = _refine_pair(centre[0], centre[1], a, eta)
        merged[[j, k]] = True
    return theta, escaped, merged


def _exponentials(a, eta):
    """F(theta) = sum_k A_k exp(i w_k theta): amplitudes and wave numbers (module docstring)."""
    return (np.array([2.0 - eta, eta, eta, -(2.0 + eta)]),
            np.array([0.0, 2.0 * a, 2.0 * (1.0 - a), 2.0]))


def _cos_sqrt(x):
    """cos(sqrt x) and its derivative in x, entire in x (no branch), for complex x."""
    r = np.sqrt(x)
    small = np.abs(x) < 1e-6
    c = np.where(small, 1.0 - x / 2.0 + x * x / 24.0, np.cos(r))
    with np.errstate(all="ignore"):
        s = np.where(small, 1.0 - x / 6.0 + x * x / 120.0, np.sin(r) / r)
    return c, -s / 2.0, s


def _refine_pair(theta_i, theta_j, a, eta, max_iter=30):
    r"""Two close roots solved together through their mean c and half-difference squared q.

    With :math:`\theta = c \pm u`, :math:`q = u^2`, the mean and the divided difference of F
    over the pair, :math:`G_1 = \sum_k A_k e^{iw_kc}\cos(w_k u)` and
    :math:`G_2 = \sum_k A_k e^{iw_kc}\,i\sin(w_k u)/u`, are entire in (c, q) and their
    Jacobian stays regular as the pair merges; Newton on them gives both roots to rounding,
    where Newton on F alone loses accuracy as 1/|theta_i - theta_j| (docs: theory, branch points).
    """
    A, w = _exponentials(a, eta)
    c = 0.5 * (theta_i + theta_j)
    q = (0.5 * (theta_i - theta_j)) ** 2
    for _ in range(max_iter):
        ex = A * np.exp(1j * w * c)
        cs, dcs, sn = _cos_sqrt(w * w * q)
        # derivative of sin(sqrt x)/sqrt x in x: (cos - sinc)/(2x), series for small x
        x = w * w * q
        with np.errstate(all="ignore"):
            dsn = np.where(np.abs(x) < 1e-6, -1.0 / 6.0 + x / 60.0, (cs - sn) / (2.0 * x))
        G = np.array([np.sum(ex * cs), np.sum(ex * 1j * w * sn)])
        Jm = np.array([[np.sum(1j * w * ex * cs), np.sum(ex * w * w * dcs)],
                       [np.sum(-w * w * ex * sn), np.sum(ex * 1j * w * w * w * dsn)]])
        step = np.linalg.solve(Jm, G)
        c, q = c - step[0], q - step[1]
        if abs(step[0]) <= 1e-15 * max(1.0, abs(c)) and abs(step[1]) <= 1e-15 * max(1.0, abs(c)) ** 2:
            break
    u = np.sqrt(q)
    lo, hi = sorted([c - u, c + u], key=lambda t: (round(t.real, 12), t.imag))
    return complex(lo), complex(hi)


class _Unpaired(RootFindingError):
    """A branch stalled at a branch point whose partner branch is not among those followed."""


def _double_root(guess, a, eta, max_iter=50):
    r"""The two roots next to a branch point, from its centre (F' = 0) and F there.

    Near the centre :math:`\bar\theta` (where dF/dtheta = 0), F is about
    :math:`F(\bar\theta) + F_2 u^2/2` with :math:`F_2` the second derivative there, so the
    roots are :math:`\bar\theta \pm \sqrt{-2F/F_2}`: well conditioned, unlike Newton on
    F at a double root.
    """
    A, w = _exponentials(a, eta)
    th = complex(guess)
    for _ in range(max_iter):
        ex = A * np.exp(1j * w * th)
        step = np.sum(1j * w * ex) / np.sum(-w * w * ex)  # F' / F''
        th -= step
        if abs(step) <= 1e-15 * max(1.0, abs(th)):
            break
    else:
        raise RootFindingError(f"the branch point near theta = {guess:.6g} could not be located (d/L = {a}, eta = {eta})")
    ex = A * np.exp(1j * w * th)
    half = np.sqrt(-2.0 * np.sum(ex) / np.sum(-w * w * ex))
    lo, hi = sorted([th - half, th + half], key=lambda t: (round(t.real, 12), t.imag))
    return lo, hi


def _localised_root(theta_guess, a, eta, max_iter=60):
    """Newton on F/E_s (E_s the short segment's exponential) from the large-Im asymptote."""
    b = a if a <= 0.5 else 1.0 - a  # the short segment; F is symmetric in a <-> 1 - a
    r = 1.0 - 2.0 / eta
    # asymptote E_s = exp(2 i b theta) = r, on the branch of the stalled root's real part
    k = np.round((2.0 * b * theta_guess.real - np.angle(r)) / (2.0 * np.pi))
    th = (np.angle(r) + 2.0 * np.pi * k - 1j * math.log(abs(r))) / (2.0 * b)
    for _ in range(max_iter):
        e1 = np.exp(2j * b * th)
        e2 = np.exp(2j * (1.0 - b) * th)
        ratio = np.exp(2j * (1.0 - 2.0 * b) * th)  # E2/E1, bounded for Im th >= 0
        f = (2.0 - eta) / e1 + eta + eta * ratio - (2.0 + eta) * e2
        df = (-2j * b * (2.0 - eta) / e1 + eta * 2j * (1.0 - 2.0 * b) * ratio
              - (2.0 + eta) * 2j * (1.0 - b) * e2)
        step = f / df
        th = th - step
        if abs(step) <= 1e-14 * max(1.0, abs(th)):
            return complex(th)
    return None


def _frequency_order(theta):
    """Sort by frequency (Re theta); equal frequencies (to 1e-10) by damping (Im theta)."""
    return theta[_frequency_order_index(theta)]


def _frequency_order_index(theta):
    key = np.round(theta.real / np.pi, 10)
    return np.lexsort((theta.imag, key))


def _polish(theta, a, eta):
    """Final Newton on the eta form at the target, and Im >= 0 clean-up of roundoff."""
    theta, conv, _ = _newton(theta, a, np.full(theta.size, float(eta)), "eta", max_iter=8)
    if not conv.all():
        bad = theta[~conv]
        raise RootFindingError(f"Newton did not converge at theta = {bad[:3]} (a = {a}, eta = {eta})")
    # undamped roots (nodes at the damper, or eta = 0) are real: remove roundoff noise
    theta = np.where(np.abs(theta.imag) < 1e-12 * np.abs(theta), theta.real + 0j, theta)
    if (theta.imag < 0).any():
        raise RootFindingError(f"root with Im(theta) < 0 found (a = {a}, eta = {eta}): {theta[theta.imag < 0][:3]}")
    return theta


def _check_distinct(theta, a, eta):
    d = np.abs(theta[:, None] - theta[None, :])
    np.fill_diagonal(d, np.inf)
    if (d < 1e-7 * np.maximum(1.0, np.abs(theta))[:, None]).any():
        raise RootFindingError(f"duplicate roots after continuation (a = {a}, eta = {eta})")


def non_oscillatory_wavenumber(a: float, eta: float) -> float | None:
    r"""The real, non-oscillatory root :math:`\beta = i\gamma` for :math:`\eta > 2`.

    Solves :math:`\sinh(\gamma L) = \eta \sinh(\gamma d)\sinh(\gamma(L-d))` (docs/theory.md
    (8)) for :math:`\Gamma = \gamma L > 0`, written overflow-free as
    :math:`\eta\,[\coth\Gamma - \cosh((1-2a)\Gamma)/\sinh\Gamma]/2 = 1`
    (product-to-sum identity). The left side rises from 0 to :math:`\eta/2`, so the root
    exists and is unique exactly when :math:`\eta > 2`. Returns None otherwise.
    """
    if eta <= 2.0:
        return None
    b = 1.0 - 2.0 * a

    def h(G):
        # coth G - cosh(bG)/sinh G = expm1((b-1)G) expm1(-(1+b)G) / (-expm1(-2G)), free of
        # cancellation for small G (a very large eta puts the root there)
        return 0.5 * eta * (math.expm1((b - 1.0) * G) * math.expm1(-(1.0 + b) * G)
                            / -math.expm1(-2.0 * G)) - 1.0

    lo, hi = 1e-3, 1.0
    while h(lo) >= 0.0:  # h -> -1 as G -> 0
        lo, hi = lo * 1e-3, lo
    while h(hi) < 0.0:
        lo, hi = hi, hi * 2.0
        if hi > 1e8:  # pragma: no cover - eta > 2 guarantees a sign change
            raise RootFindingError(f"no non-oscillatory root found (a = {a}, eta = {eta})")
    from scipy.optimize import brentq

    return float(brentq(h, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200))


def asymptotic_wavenumbers(a: float, eta: float, n_modes: int) -> np.ndarray:
    r"""Eq. (13), Krenk's asymptotic roots for :math:`d \ll L`:
    :math:`\beta_n L \approx n\pi[1 + a\, i\kappa_n/(1 + i\kappa_n)]`,
    :math:`\kappa_n = \eta n \pi a`.
    """
    a = min(a, 1.0 - a)  # the frequency equation is symmetric in a <-> 1 - a
    n = np.arange(1, n_modes + 1)
    kappa = eta * n * np.pi * a
    return n * np.pi * (1.0 + a * 1j * kappa / (1.0 + 1j * kappa))


def asymptotic_device_wavenumbers(device, tension: float, mass_per_length: float, length: float,
                                  n_modes: int) -> np.ndarray:
    r"""Eq. (D7), the asymptotic roots for one device of any law with :math:`d \ll L`:
    :math:`\theta_n \approx n\pi[1 + a\,\tilde\eta/(1 + \tilde\eta)]`,
    :math:`\tilde\eta = K(\lambda_{n0})\,d/T` at the undamped :math:`\lambda_{n0} = in\pi c_s/L`,
    d the distance to the nearer anchorage. For the dashpot :math:`\tilde\eta = i\kappa_n`:
    Eq. (13).
    """
    a = min(device.position, 1.0 - device.position)
    n = np.arange(1, n_modes + 1)
    lam0 = 1j * n * np.pi * math.sqrt(tension / mass_per_length) / length
    et = device.impedance(lam0) * a * length / tension
    return n * np.pi * (1.0 + a * et / (1.0 + et))


def optimal_coefficient(tension: float, mass_per_length: float, length: float,
                        position: float, tuned_mode: int = 1) -> float:
    r"""Krenk's optimum for mode n: :math:`\kappa_n = 1`, :math:`c = \sqrt{Tm}\,L/(n\pi d)` [N s/m].

    `position` is d/L from the lower anchorage; d is the distance to the nearer anchorage
    (a damper at 0.92 is tuned as one at 0.08).

    With it Eq. (42) gives :math:`\zeta_{opt} \approx d/(2L)` (asymptotically).
    """
    # the frequency equation is symmetric in d <-> L - d: what counts is the nearer anchorage
    return math.sqrt(tension * mass_per_length) / (tuned_mode * math.pi * min(position, 1.0 - position))


# ---------------------------------------------------------------------------------------
# Mode shapes and quadrature
def _sin_ratio(w1, w2):
    """sin(w1)/sin(w2) for Im w >= 0, overflow-free: e^{-i(w1-w2)} (1-e^{2iw1})/(1-e^{2iw2})."""
    return np.exp(-1j * (w1 - w2)) * (1.0 - np.exp(2j * w1)) / (1.0 - np.exp(2j * w2))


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
        return np.sin(theta * zeta)
    left = zeta <= a
    with np.errstate(all="ignore"):
        phi_l = _sin_ratio(theta * zeta, theta * a)
        phi_r = _sin_ratio(theta * (1.0 - zeta), theta * (1.0 - a))
    phi = np.where(left, phi_l, phi_r)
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
    pts = sorted({0.0, 1.0, *[float(b) for b in breaks if b is not None]})
    x, w = _gauss(points_per_panel)
    nodes, weights = [], []
    for lo, hi in zip(pts[:-1], pts[1:]):
        n_pan = max(1, int(math.ceil(2.0 * kmax * (hi - lo) / math.pi)))
        edges = np.linspace(lo, hi, n_pan + 1)
        half = 0.5 * np.diff(edges)
        mid = 0.5 * (edges[1:] + edges[:-1])
        nodes.append((mid[:, None] + half[:, None] * x[None, :]).ravel())
        weights.append((half[:, None] * w[None, :]).ravel())
    return np.concatenate(nodes), np.concatenate(weights)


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


# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Modes:
    r"""The modal basis of one cable plane (docs/theory.md (3)-(16)).

    Attributes
    ----------
    plane : str
        'x' or 'y'.
    length, tension, mass_per_length : float
        L [m], T [N], m [kg/m].
    position : float or None
        Damper position a = d/L, None without a damper.
    coefficient : float
        Damper coefficient c [N s/m] (0 without a damper).
    method : str
        'exact', 'asymptotic' or 'string' (no damper).
    n : int ndarray, shape (n_modes,)
        Mode number, 1..N for the oscillatory modes in frequency order, 0 for the
        non-oscillatory mode (last, exact method with eta > 2 only).
    theta : complex ndarray, shape (n_modes,)
        :math:`\beta L`; :math:`i\gamma L` for the non-oscillatory mode.
    node_at_damper : bool ndarray, shape (n_modes,)
        Undamped modes with a node at the damper (shapes are sines there).
    structural_damping_ratio : float
        Inherent damping added classically to every oscillatory mode.
    """

    plane: str
    length: float
    tension: float
    mass_per_length: float
    position: float | None
    coefficient: float
    method: str
    n: np.ndarray
    theta: np.ndarray
    node_at_damper: np.ndarray
    structural_damping_ratio: float = 0.0
    pairs: tuple = ()
    law: object = None  # a gallopkit.cable.dampers.Device other than a dashpot (asymptotic modes only)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    # --- scalars --------------------------------------------------------------------
    @property
    def wave_speed(self) -> float:
        return math.sqrt(self.tension / self.mass_per_length)

    @property
    def eta(self) -> float:
        """Non-dimensional damper coefficient c/sqrt(Tm)."""
        return self.coefficient / math.sqrt(self.tension * self.mass_per_length)

    @property
    def n_modes(self) -> int:
        return int(self.n.size)

    @property
    def oscillatory(self) -> np.ndarray:
        """True for the oscillatory modes (complex-conjugate pairs)."""
        return self.n > 0

    @property
    def kind(self) -> np.ndarray:
        return np.where(self.oscillatory, "oscillatory", "non-oscillatory")

    # --- eigenvalues ----------------------------------------------------------------
    @property
    def damper_eigenvalue(self) -> np.ndarray:
        r"""Eigenvalues without inherent damping, :math:`\lambda = i\theta c_s/L` [1/s]."""
        return 1j * self.theta * self.wave_speed / self.length

    @property
    def eigenvalue(self) -> np.ndarray:
        r"""Eigenvalues with the inherent damping ratio added to each oscillatory mode.

        :math:`\omega = |\lambda|` is kept and :math:`\zeta \to \zeta + \zeta_s`
        (classical modal damping, Eq. 11); the non-oscillatory mode is left as it is.
        """
        lam = self.damper_eigenvalue
        zs = self.structural_damping_ratio
        if zs == 0.0:
            return lam
        new = with_inherent_damping(lam, zs, self.oscillatory)
        for i, j in self.pairs:
            # a near-defective pair moves as one: both by the shift of their mean (docs: theory)
            mean = 0.5 * (lam[i] + lam[j])
            wm = abs(mean)
            zm = -mean.real / wm + zs
            shift = wm * (-zm + 1j * math.sqrt(max(1.0 - zm * zm, 0.0))) - mean
            new[i], new[j] = lam[i] + shift, lam[j] + shift
        return new

    @property
    def angular_frequency(self) -> np.ndarray:
        """omega = ``|lambda|`` [rad/s]."""
        return np.abs(self.eigenvalue)

    @property
    def frequency(self) -> np.ndarray:
        """Damped frequency Im(lambda)/2pi [Hz]."""
        return self.eigenvalue.imag / (2.0 * math.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """zeta = ``-Re(lambda)/|lambda|`` [-]."""
        lam = self.eigenvalue
        return -lam.real / np.abs(lam)

    # --- shapes and modal constants ------------------------------------------------
    def shape(self, z) -> np.ndarray:
        """Mode shapes at positions z [m], shape (len(z), n_modes); unity at the damper.

        The columns (i, j) of a near-defective pair in :attr:`pairs` hold the mean of the two
        shapes and their divided difference over theta (docs: theory, branch points), a
        basis of the same two-dimensional subspace that stays independent as the pair merges.
        """
        z = np.atleast_1d(np.asarray(z, dtype=float))
        zeta = z / self.length
        phi = mode_shapes(zeta, self.theta, self.position, self.node_at_damper)
        for i, j in self.pairs:
            phi[:, i], phi[:, j] = _pair_shapes(zeta, self.theta[i], self.theta[j], self.position)
        return phi

    def state_matrix(self) -> np.ndarray:
        r"""The modal state matrix J [1/s], shape (n_modes, n_modes): diag(:attr:`eigenvalue`)
        with a block :math:`[[\bar\lambda, \kappa], [\kappa\Delta^2/4, \bar\lambda]]`,
        :math:`\kappa = i c_s/L`, :math:`\Delta = \theta_i - \theta_j`, for each pair."""
        lam = self.eigenvalue
        J = np.diag(lam.astype(complex))
        kappa = 1j * self.wave_speed / self.length
        for i, j in self.pairs:
            delta = self.theta[i] - self.theta[j]
            mean = 0.5 * (lam[i] + lam[j])
            J[i, i] = J[j, j] = mean
            J[i, j] = kappa
            J[j, i] = kappa * delta * delta / 4.0
        return J

    def gram_matrix(self, w: np.ndarray, phi: np.ndarray) -> np.ndarray:
        r"""Modal constants as a matrix, :math:`M_{kl} = \int\psi_k^T\Gamma\psi_l dz` [kg/s]
        (Eq. A.8, generalised), from quadrature weights `w` [m] and :meth:`shape` values `phi`.

        Diagonal (:attr:`g`) but for a 2x2 block per pair, where the velocity shapes are
        :math:`\varphi J`: :math:`M = J^T\Phi^T m \Phi + \Phi^T m\Phi J + c\,\varphi(d)\varphi(d)^T`.
        """
        I2 = w @ (phi * phi)
        M = np.diag(self.modal_constant(I2))
        if not self.pairs:
            return M
        J = self.state_matrix()
        m, c, zs = self.mass_per_length, self.coefficient, self.structural_damping_ratio
        pd = self.damper_value()
        for i, j in self.pairs:
            k = [i, j]
            P = (w[:, None] * phi[:, k]).T @ phi[:, k]  # int phi_k phi_l dz
            Jb = J[np.ix_(k, k)]
            mean = abs(0.5 * (self.eigenvalue[i] + self.eigenvalue[j]))
            M[np.ix_(k, k)] = m * (Jb.T @ P + P @ Jb) + c * np.outer(pd[k], pd[k]) + 2.0 * zs * mean * m * P
        return M

    def quadrature(self, extra_breaks=()):
        """Quadrature nodes z [m] and weights [m] fine enough for these modes' products."""
        kmax = float(np.max(np.abs(self.theta))) if self.theta.size else 1.0
        zeta, w = quadrature([self.position, *extra_breaks], kmax)
        return zeta * self.length, w * self.length

    def shape_integral(self) -> np.ndarray:
        r""":math:`\int_0^L \varphi_n^2\,dz` [m] (plain square, not :math:`|\varphi|^2`)."""
        if "I2" not in self._cache:
            z, w = self.quadrature()
            phi = self.shape(z)
            self._cache["I2"] = (w[:, None] * phi * phi).sum(axis=0)
        return self._cache["I2"]

    def damper_value(self) -> np.ndarray:
        r""":math:`\varphi_n(d)`: 1, or 0 for a node at the damper (and without a damper);
        for a pair, 1 for the mean shape and 0 for the divided difference."""
        if self.position is None:
            return np.zeros(self.n_modes)
        v = np.where(self.node_at_damper, 0.0, 1.0)
        for _, j in self.pairs:
            v[j] = 0.0
        return v

    @property
    def g(self) -> np.ndarray:
        r"""Modal constants of Eq. (A.8), :math:`g_k = 2 m \lambda_k \int\varphi_k^2 dz + c\,\varphi_k(d)^2`
        [kg/s], with the inherent damping's classical term
        :math:`2\zeta_s\omega_k m\int\varphi_k^2 dz` (so an undamped mode gives
        :math:`2 m_n(\lambda_n + \zeta_s\omega_n)`, docs/theory.md (13)).
        """
        return self.modal_constant(self.shape_integral())

    def modal_constant(self, I2: np.ndarray) -> np.ndarray:
        r""":math:`g_k` of Eq. (A.8) from given :math:`\int\varphi_k^2 dz` [m] (see :attr:`g`)."""
        lam = self.eigenvalue
        m = self.mass_per_length
        inherent = np.where(self.oscillatory, 2.0 * self.structural_damping_ratio * np.abs(lam) * m * I2, 0.0)
        # the device term K'(lambda) phi(d)^2 of Eq. (D5); c for the dashpot (Eq. A.8)
        slope = self.coefficient if self.law is None else self.law.slope(self.damper_eigenvalue)
        return 2.0 * m * lam * I2 + slope * self.damper_value() ** 2 + inherent


def damper_modes(length: float, tension: float, mass_per_length: float, position: float | None,
                 coefficient: float, n_modes: int, method: str = "exact", plane: str = "y",
                 structural_damping_ratio: float = 0.0) -> Modes:
    """The modes of one plane: a taut cable with (or without) a viscous damper.

    Parameters
    ----------
    length, tension, mass_per_length : float
        L [m], T [N], m [kg/m].
    position : float or None
        Damper position d/L (None: no damper, sine shapes).
    coefficient : float
        c [N s/m].
    n_modes : int
        Oscillatory modes N, in frequency order.
    method : {'exact', 'asymptotic'}
        'exact': roots of the frequency equation, plus the non-oscillatory mode for
        eta > 2; 'asymptotic': Eq. (13), as the paper.
    """
    if method not in ("exact", "asymptotic"):
        raise ValueError(f"modal_method = {method!r}: allowed are 'exact' and 'asymptotic'")
    carry = _CARRY.get()
    if carry is None or position is None:
        return _damper_modes(length, tension, mass_per_length, position, coefficient, n_modes, method, plane,
                             structural_damping_ratio)
    # inside carry_roots(): identical structure (a yaw loop) gives the same, immutable, modes
    key = ("damper_modes", float(length), float(tension), float(mass_per_length), float(position),
           float(coefficient), int(n_modes), method, plane, float(structural_damping_ratio))
    if key not in carry.memo:
        if len(carry.memo) >= CARRY_MEMORY:
            carry.memo.pop(next(iter(carry.memo)))
        carry.memo[key] = _damper_modes(length, tension, mass_per_length, position, coefficient, n_modes, method,
                                        plane, structural_damping_ratio)
    return carry.memo[key]


def _damper_modes(length, tension, mass_per_length, position, coefficient, n_modes, method, plane,
                  structural_damping_ratio) -> Modes:
    if position is None:
        n = np.arange(1, n_modes + 1)
        return Modes(plane, length, tension, mass_per_length, None, 0.0, "string", n,
                     np.pi * n.astype(complex), np.zeros(n_modes, bool), structural_damping_ratio)
    eta = coefficient / math.sqrt(tension * mass_per_length)
    if method == "asymptotic":
        theta = asymptotic_wavenumbers(position, eta, n_modes)
        n = np.arange(1, n_modes + 1)
        node = np.zeros(n_modes, bool)
    else:
        theta, gamma, _ = band_wavenumbers(position, eta, n_modes)
        n = np.arange(1, theta.size + 1)
        node = (theta.imag == 0.0) & (np.abs(np.sin(theta.real * position)) < 1e-8) & \
               (np.abs(np.sin(theta.real)) < 1e-8)
        if gamma is not None:
            theta = np.append(theta, 1j * gamma)
            n = np.append(n, 0)
            node = np.append(node, False)
    modes = Modes(plane, length, tension, mass_per_length, position, float(coefficient), method, n,
                  theta, node, structural_damping_ratio)
    if method == "exact":
        ratio = self_orthogonality(modes)
        # two close roots that are nearly self-orthogonal are a pair near a branch point
        pairs = tuple(p for p in _close_pairs(theta, node) if ratio[list(p)].min() < PAIR_RATIO)
        if pairs:
            modes = replace(modes, pairs=pairs, _cache={})
            ratio = self_orthogonality(modes)
        _check_conditioning(modes, ratio)
    return modes


#: Two roots closer than this (in theta = beta L), one of them less self-orthogonal than
#: PAIR_RATIO, are carried as a pair (docs: theory, branch points).
PAIR_GAP = 0.5
PAIR_RATIO = 0.2


def _close_pairs(theta, node) -> tuple:
    """Index pairs (i, i + 1) of neighbouring roots (frequency order) closer than PAIR_GAP.

    A mode with a node at the damper is never one of them: it is undamped and decoupled
    from the damper exactly, whatever root lies next to it."""
    pairs, i = [], 0
    while i + 1 < theta.size:
        if abs(theta[i + 1] - theta[i]) < PAIR_GAP and not (node[i] or node[i + 1]):
            pairs.append((i, i + 1))
            i += 2
        else:
            i += 1
    return tuple(pairs)


#: Smallest self-orthogonality ratio of an exact mode that the truncated expansion accepts.
SELF_ORTHOGONALITY_MIN = 0.02


def self_orthogonality(modes: "Modes") -> np.ndarray:
    r"""How far each mode is from self-orthogonal [-].

    :math:`|g_k| / (|\lambda_k| m\int|\varphi_k|^2 dz + c|\varphi_k(d)|^2)`: the modal
    constant of Eq. (A.8) against the size of its two terms, about 2 for a lightly damped
    mode and tending to 0 when the mode becomes self-orthogonal, i.e. at a branch point (two
    modes merging into a defective pair) and for the damper-localised modes as
    :math:`\eta \to 2`. There :math:`G^{-1}` in Eq. (26) amplifies the aerodynamic coupling
    without bound and a truncated modal expansion loses its accuracy.
    """
    z, w = modes.quadrature()
    phi = modes.shape(z)
    scale = (np.abs(modes.eigenvalue) * modes.mass_per_length * (w @ np.abs(phi) ** 2)
             + modes.coefficient * modes.damper_value() ** 2)
    M = modes.gram_matrix(w, phi)
    ratio = np.abs(np.diag(M)) / scale
    for i, j in modes.pairs:
        # a pair: the smallest singular value of its 2x2 block against the block's size
        k = [i, j]
        D = np.sqrt(scale[k])
        ratio[k] = np.linalg.svd(M[np.ix_(k, k)] / np.outer(D, D), compute_uv=False).min()
    return ratio


def _check_conditioning(modes: "Modes", ratio: np.ndarray) -> None:
    k = int(np.argmin(ratio))
    if ratio[k] < SELF_ORTHOGONALITY_MIN:
        raise RootFindingError(
            f"exact modes ill-conditioned at d/L = {modes.position:.6g}, eta = c/sqrt(Tm) = {modes.eta:.6g}: "
            f"use --solver fe or move the coefficient (mode {int(modes.n[k])}, theta = {complex(modes.theta[k]):.4g}, "
            f"is nearly self-orthogonal: ratio {ratio[k]:.1e} < {SELF_ORTHOGONALITY_MIN:g}, near eta = 2 or a "
            "branch point)")


def string_modes(length, tension, mass_per_length, n_modes, plane="x", structural_damping_ratio=0.0):
    """Taut-string modes sin(n pi z/L) without a damper."""
    return damper_modes(length, tension, mass_per_length, None, 0.0, n_modes, plane=plane,
                        structural_damping_ratio=structural_damping_ratio)


def damper_coefficient(params, damper) -> float:
    """The damper's coefficient [N s/m], resolving 'optimal' (Krenk optimum, Eq. 42)."""
    if damper.coefficient == "optimal":
        c = params.cable
        return optimal_coefficient(c.tension, c.mass_per_length, c.length, damper.position, damper.tuned_mode)
    return float(damper.coefficient)


def cable_modes(params, plane: str, n_modes: int | None = None, method: str | None = None) -> Modes:
    """The modal basis of `plane` for a study's parameters (its damper, if any).

    `n_modes` and `method` default to ``params.analysis``.
    """
    if plane not in ("x", "y"):
        raise ValueError(f"plane = {plane!r}: allowed are 'x' and 'y'")
    c = params.cable
    n_modes = params.analysis.n_modes if n_modes is None else n_modes
    method = params.analysis.modal_method if method is None else method
    d = params.damper(plane)
    if d is None:
        return string_modes(c.length, c.tension, c.mass_per_length, n_modes, plane, c.structural_damping_ratio)
    return damper_modes(c.length, c.tension, c.mass_per_length, d.position, damper_coefficient(params, d),
                        n_modes, method, plane, c.structural_damping_ratio)
