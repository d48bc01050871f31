r"""Free vibration of a taut cable with a viscous damper: the exact roots and the modes of
one plane (docs/theory.md (3)-(16)).

Conventions (docs/theory.md (1)-(2)): time dependence :math:`e^{\lambda t}`, a mode's
eigenvalue is :math:`\lambda = \omega(-\zeta + i\sqrt{1-\zeta^2})` (Eq. 11), so
:math:`\omega = |\lambda|` [rad/s], :math:`\zeta = -\mathrm{Re}\,\lambda/|\lambda|` and the
damped frequency is :math:`\mathrm{Im}\,\lambda / 2\pi` [Hz]. The complex wave number
:math:`\beta` gives :math:`\lambda = i \beta c_s` with :math:`c_s = \sqrt{T/m}`. Internally
the non-dimensional :math:`\theta = \beta L` is used, with :math:`a = d/L` and
:math:`\eta = c/\sqrt{T m}`.

The roots of the frequency equation (:mod:`gallopkit.cable.dashpot`, Eq. T1) are found by
continuation in the damper coefficient on the kernel of :mod:`gallopkit.cable.roots`
(:func:`exact_wavenumbers`, :func:`band_wavenumbers`), for many dampers at once in one
vectorised continuation (:func:`exact_roots_many`, :func:`band_wavenumbers_many`: the
pointwise finders are the batch of one), optionally carried between neighbouring calls
(:func:`carry_roots`); :func:`damper_modes` and :func:`cable_modes` turn them into the
:class:`~gallopkit.cable.planemodes.Modes` of one plane, :func:`damper_modes_many` for many
dampers and several numbers of modes from one root solve (docs/theory.md, many dampers at
once). The names of the
modules below (the equation, the shapes, the ``Modes`` object) are importable from here.
"""
from __future__ import annotations

import contextlib
import contextvars
import math
from dataclasses import replace

import numpy as np

from gallopkit.cable.dashpot import (STEPPING, FrequencyEquations, _check_distinct, _double_root,
                                     _frequency_order_index, _localised_root, _pinned_start, _polish, _refine_pair,
                                     _Unpaired, non_oscillatory_wavenumber, optimal_coefficient)
from gallopkit.cable.planemodes import PAIR_GAP, PAIR_RATIO, Modes, _check_conditioning, _close_pairs, self_orthogonality
from gallopkit.cable.roots import CARRY_MEMORY, CARRY_MOVE, BranchArcs, Carry, RootFindingError, continuation, newton  # noqa: F401

# the names of the modules below, importable from here as before the split (each is documented
# where it is defined)
from gallopkit.cable.dashpot import (_frequency_order, asymptotic_device_wavenumbers,  # noqa: F401
                                     asymptotic_wavenumbers, frequency_equation)
from gallopkit.cable.planemodes import SELF_ORTHOGONALITY_MIN  # noqa: F401
from gallopkit.cable.shapes import mode_shapes, quadrature, with_inherent_damping  # noqa: F401

__all__ = ["exact_wavenumbers", "band_wavenumbers", "exact_roots_many", "band_wavenumbers_many", "carry_roots",
           "damper_modes_many", "prepared_modes", "damper_modes", "string_modes", "cable_modes"]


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
    return _one(exact_roots_many([a], [eta], n_modes)[0])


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
    carry = _CARRY.get()
    if carry is not None:  # inside carry_roots(): taken from the largest band prepared at this d/L
        top = max(carry.bands.get(float(a), n_modes + CARRY_BAND_BUFFER), n_modes)
        carry.bands[float(a)] = top
        band = band_wavenumbers_many([a], [eta], top)[0] if top > n_modes else None
        if band is not None and not isinstance(band, RootFindingError):  # else N's own answer
            return _band(band[0], band[1], n_modes, np.inf)
    return _one(band_wavenumbers_many([a], [eta], n_modes)[0])


#: Inside :func:`carry_roots`, the band of N modes is taken from the band of the largest N'
#: asked at the same d/L so far, at least N + CARRY_BAND_BUFFER: the buffered search asks each
#: point for N and then N + 2 modes a plane (docs/theory.md (T11)), and one root solve answers
#: both (each root is followed on its own path, so the N smallest in modulus of the larger band
#: are the band of N, as :func:`damper_modes_many` takes them). Where the larger band is refused,
#: the band of N is solved on its own.
CARRY_BAND_BUFFER = 2


def _one(result):
    if isinstance(result, Exception):
        raise result
    return result


def exact_roots_many(a, eta, n_modes: int, warm: bool = False) -> list:
    r""":func:`exact_wavenumbers` of many dampers at once: for each point (a[i], eta[i]) its
    (theta, gamma_L), or the :class:`RootFindingError` it raises (returned, not raised, so
    one point that cannot be resolved leaves the others their answer).

    Every branch of every point is continued in one vectorised continuation and Newton
    (each branch on its own: a point's roots are those it has alone), with each point's
    audits after it (distinct roots, Im >= 0, the pairs at branch points); a point whose top
    branch met an unfollowed one is solved again with more branches, as alone. With `warm`
    the points of one d/L are warm-started along their coefficients in chains of
    :data:`GRID_CHAIN` (:func:`_roots_grid`: Newton from the neighbour's roots, vectorised
    over the chains, with the checks of :func:`carry_roots`; the roots agree with the
    continued ones to rounding). It is off by default: the batch's continuation costs what
    its slowest branch costs, whatever the number of points, so leaving 7 points in 8 to
    Newton saves little (measured on a design map's 5 x 20 points, 12 modes: 0.8-0.9 ms a
    point continued, 1.3-1.6 warm; on 100 x 100, 0.27 and 0.21). Inside :func:`carry_roots`
    each point is carried from the one before, as one at a time.
    Bad input (a position outside (0, 1), a negative or non-finite eta) raises ValueError.
    """
    a, eta = _check_many(a, eta, n_modes)
    out: list = [None] * a.size
    m = np.full(a.size, n_modes + 4 + n_modes // 5)
    tries = np.zeros(a.size, int)
    todo = list(range(a.size))
    while todo:
        mm = int(m[todo[0]])
        group = [k for k in todo if m[k] == mm]
        for k, r in zip(group, _roots_of(a[group], eta[group], mm, np.inf, warm)):
            if isinstance(r, _Unpaired):  # the top branch met one that was not followed: follow more
                tries[k] += 1
                m[k] += 4
                if tries[k] >= 4:
                    out[k] = RootFindingError(f"the roots could not be paired at a branch point "
                                              f"(d/L = {a[k]}, eta = {eta[k]})")
                continue
            out[k] = r if isinstance(r, Exception) else (r[0][:n_modes], r[1])
        todo = [k for k in todo if out[k] is None]
    return out


def band_wavenumbers_many(a, eta, n_modes: int, warm: bool = False) -> list:
    """:func:`band_wavenumbers` of many dampers at once: for each point (a[i], eta[i]) its
    (theta, gamma_L, edge), or the :class:`RootFindingError` it raises (returned); the roots
    as :func:`exact_roots_many` finds them (`warm` as there), each point's band completed as
    alone."""
    a, eta = _check_many(a, eta, n_modes)
    out: list = [None] * a.size
    m = np.full(a.size, n_modes + 4 + n_modes // 5)
    todo = list(range(a.size))
    while todo:
        mm = int(m[todo[0]])
        group = [k for k in todo if m[k] == mm]
        # a branch beyond this modulus is outside the band of any of the first m roots
        for k, r in zip(group, _roots_of(a[group], eta[group], mm, (mm + 2) * np.pi, warm)):
            if isinstance(r, _Unpaired):
                m[k] += 4
            elif isinstance(r, Exception):
                out[k] = r
            else:
                band = _band(*r, n_modes, mm)
                if band is not None:
                    out[k] = band
                elif mm > 4 * n_modes + 40:  # pragma: no cover - twice the branches always suffice
                    out[k] = RootFindingError(f"the band of {n_modes} modes could not be completed "
                                              f"(d/L = {a[k]}, eta = {eta[k]})")
                else:
                    m[k] *= 2
        todo = [k for k in todo if out[k] is None]
    return out


def _band(theta, gamma, n_modes, m):
    """The band of `n_modes` from the roots of m branches (:func:`band_wavenumbers`), or None
    when the band edge is not below where the untracked branches start."""
    by_mod = theta[np.argsort(np.abs(theta), kind="stable")]
    # complete when the band edge lies below where the untracked branches start (m pi);
    # near eta = 2 up to half the branches leave (all of the odd ones at d/L = 0.5)
    if by_mod.size <= n_modes:
        return None
    edge = 0.5 * (abs(by_mod[n_modes - 1]) + abs(by_mod[n_modes]))
    if not edge < (m - 1) * np.pi:
        return None
    count = n_modes
    if abs(by_mod[count] - by_mod[count - 1]) < PAIR_GAP:  # a close pair is kept whole
        count += 1
        edge = 0.5 * (abs(by_mod[count - 1]) + abs(by_mod[count]))
    band = _frequency_order(by_mod[:count])
    if gamma is not None and gamma >= edge:
        gamma = None
    return band, gamma, float(edge)


def _roots_of(a, eta, m, escape, warm=False) -> list:
    """(theta, gamma) or the RootFindingError of each point: inside :func:`carry_roots` one
    point after the other, carried; else all at once, warm-started along the grid
    (:func:`_roots_grid`) or each point continued (:func:`_roots_many`)."""
    if _CARRY.get() is None:
        return (_roots_grid if warm and a.size > 1 else _roots_many)(a, eta, m, escape)
    out = []
    for ak, ek in zip(a, eta):
        try:
            out.append(_carried_roots(float(ak), float(ek), m, escape))
        except RootFindingError as exc:
            out.append(exc)
    return out


def _check_many(a, eta, n_modes):
    a, eta = np.atleast_1d(np.asarray(a, float)), np.atleast_1d(np.asarray(eta, float))
    if a.shape != eta.shape or a.ndim != 1:
        raise ValueError(f"positions and coefficients must be two lists of one length, not of shapes "
                         f"{a.shape} and {eta.shape}")
    for ak, ek in zip(a, eta):
        _check_root_args(float(ak), float(ek), n_modes)
    return a, eta


def _check_root_args(a, eta, n_modes):
    if not (0.0 < a < 1.0):
        raise ValueError(f"damper position a = d/L = {a} must lie strictly between 0 and 1")
    if not (eta >= 0.0 and math.isfinite(eta)):
        raise ValueError(f"eta = c/sqrt(Tm) = {eta} must be a finite number >= 0")
    if n_modes < 1:
        raise ValueError(f"n_modes = {n_modes} must be >= 1")

# ---------------------------------------------------------------------------------------
# Carrying roots between neighbouring calls
class RootCarry(Carry):
    """The state of one :func:`carry_roots` context: the last roots per (a, branches, escape,
    side of eta = 2), the results of identical inputs, and counts of warm and cold solves."""

    def __init__(self):
        super().__init__()
        self.memo: dict = {}  # other pure results keyed by their inputs (damper_modes)
        self.at: dict = {}  # the coefficient eta of each entry of ``last``
        self.followed = 0  # solves continued from the last roots (the warm Newton refused)
        self.bands: dict = {}  # the largest band (N) prepared at each d/L (band_wavenumbers)

    def roots(self, a, eta, m, escape):
        exact = (a, eta, m, escape)
        if exact in self.same:
            self.reused += 1
            theta, gamma = self.same[exact]
            return theta.copy(), gamma
        side = (a, m, escape, eta > 2.0)
        theta = got = None
        if side in self.last:
            theta = _warm_roots(self.last[side], a, eta, escape)
            if theta is None:
                got = _followed_roots(self.last[side], self.at[side], a, eta, m, escape)
        if got is not None:
            theta, gamma = got
            self.followed += 1
        elif theta is None:
            theta, gamma = _roots(a, eta, m, escape)
            self.cold += 1
        else:
            gamma = non_oscillatory_wavenumber(a, eta) if eta > 2.0 else None
            self.warm += 1
        self.last[side] = theta.copy()
        self.at[side] = eta
        self.remember(self.same, exact, (theta.copy(), gamma))
        return theta, gamma


_CARRY: contextvars.ContextVar = contextvars.ContextVar("gallopkit_carry_roots", default=None)


@contextlib.contextmanager
def carry_roots():
    """Within the block, :func:`band_wavenumbers` and :func:`exact_wavenumbers` start from the
    roots of the previous call with the same d/L, number of modes and side of eta = 2, by
    Newton polish, and identical inputs return the stored result (bit-identical); the
    modes of one plane (:func:`damper_modes`, with a damper or without) are reused for identical
    inputs too.

    A warm start is kept only if every root converged, none moved by more than
    :data:`CARRY_MOVE` of its distance to the nearest other root, the roots are distinct,
    none left the band's escape radius and no two form a close pair; otherwise the roots are
    continued from those of the previous call to this eta (:func:`_followed_roots`: the
    continuation's own acceptance rules, the same audits after it), and only where that
    is refused the full continuation from eta = 0 answers. The state lives in a :mod:`contextvars` variable, so it is per
    task (thread, asyncio task) and the results depend only on the sequence of calls made
    inside the block. Nested blocks start afresh. Yields the :class:`RootCarry` (its
    ``warm``, ``followed``, ``cold`` and ``reused`` counts).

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
    of 2, frequency order), with the checks of :func:`carry_roots`; None if any fails. The
    batch of one point (:func:`_warm_many`)."""
    return _warm_many([prev], np.array([a], float), np.array([eta], float), escape)[0]


def _warm_many(prevs, a, eta, escape) -> list:
    """:func:`_warm_roots` of many points at once: one vectorised Newton from each point's
    `prevs` entry (its neighbour's roots, or None), then each point's checks."""
    out: list = [None] * len(prevs)
    go = [k for k, prev in enumerate(prevs)
          if prev is not None and prev.size >= 2 and not (np.abs(np.diff(prev)) < PAIR_GAP).any()]
    if not go:  # (a close pair is refined as one by the continuation: leave it to it)
        return out
    start = np.concatenate([prevs[k] for k in go])
    sizes = [prevs[k].size for k in go]
    rows = np.column_stack([np.repeat(eta[go], sizes), np.repeat(a[go], sizes)]).astype(complex)
    with np.errstate(all="ignore"):  # a wild guess may overflow: not finite, not converged
        theta, conv, _ = newton(FrequencyEquations(), start, rows, max_iter=12, tol=1e-14)
    at = np.cumsum([0] + sizes)
    for j, k in enumerate(go):
        ak, ek, prev = float(a[k]), float(eta[k]), prevs[k]
        th, cv = theta[at[j]:at[j + 1]], conv[at[j]:at[j + 1]]
        if not cv.all() or not np.isfinite(th).all():
            continue
        gap = np.abs(prev[:, None] - prev[None, :])
        np.fill_diagonal(gap, np.inf)
        if (np.abs(th - prev) > CARRY_MOVE * gap.min(axis=1)).any() or (np.abs(th) > escape).any():
            continue
        try:
            th = _polish(th, ak, ek)
            th = th[_frequency_order_index(th)]
            if (np.abs(np.diff(th)) < PAIR_GAP).any():
                continue
            _check_distinct(th, ak, ek)
        except RootFindingError:
            continue
        out[k] = th
    return out


#: The continuation of one point's carried roots (:func:`_followed_roots`): :data:`STEPPING`,
#: with a step's reach scaled to the branch's own distance to its nearest neighbour. STEPPING's
#: bound of 0.5 on a step is for the taut string's spacing pi; ``spacing = jump / pi`` keeps that
#: ratio where the roots lie further apart, and is never below 0.5.
FOLLOW_STEPPING = replace(STEPPING, spacing=STEPPING.jump / np.pi)


def _followed_roots(prev, eta0, a, eta, m, escape):
    """The roots at `eta` continued from `prev`, every branch's root at `eta0` on the same side
    of eta = 2 (docs/theory.md, "Carrying roots along a grid"; :func:`_follow_many` from p(eta0) to p(eta) on the arc of the coefficient, or
    of s = 1/eta above 2, with the continuation's acceptance rules, so a branch cannot jump
    onto a neighbour), then :func:`_finish` as after the continuation from eta = 0 (polish,
    frequency order, close pairs, distinctness); (theta, gamma L), or None where the
    continuation from eta = 0 must answer: fewer than the m branches carried (one left the
    escape radius), a close pair among them, a carried root that is not a root at `eta0` (a
    Newton step above 1e-9 relative), or a branch that left, stalled or failed an audit."""
    if prev.size != m or (eta0 > 2.0) != (eta > 2.0) or eta0 == 0.0 or (np.abs(np.diff(prev)) < PAIR_GAP).any():
        return None
    form = "s" if eta > 2.0 else "eta"
    p0, p1 = (1.0 / eta0, 1.0 / eta) if eta > 2.0 else (eta0, eta)
    fn = FrequencyEquations(form)
    with np.errstate(all="ignore"):
        f, df = fn.evaluate(prev, np.column_stack([np.full(m, p0), np.full(m, a)]).astype(complex))
        if not (np.abs(f / df) <= 1e-9 * np.maximum(1.0, np.abs(prev))).all():
            return None
    got = _follow_many(prev, np.array([p0]), np.array([p1]), np.array([a]), form, np.array([eta]), escape, m,
                       FOLLOW_STEPPING)[0]
    if isinstance(got, Exception) or got[0].size != m:
        return None
    try:
        return _finish(got[0], got[1], a, eta)
    except RootFindingError:
        return None


#: Points a chain of the warm start along a grid (:func:`_roots_grid`): its first is solved
#: by the continuation, each next one by Newton from the one before.
GRID_CHAIN = 8


def _roots_grid(a, eta, m, escape) -> list:
    """:func:`_roots_many` warm-started along the grid: the points of one d/L and one side of
    eta = 2, in order of eta, are cut into chains of :data:`GRID_CHAIN`; the first point of
    every chain is continued (all at once), then every chain advances one point a round, all
    chains' next points by one vectorised Newton from the roots before (:func:`_warm_many`,
    with the checks of :func:`carry_roots`); a point failing them is continued (the failures
    of a round at once)."""
    a, eta = np.asarray(a, float), np.asarray(eta, float)
    out: list = [None] * a.size
    groups: dict = {}
    for k in range(a.size):
        groups.setdefault((a[k], eta[k] > 2.0, eta[k] == 0.0), []).append(k)
    chains = []
    for (_, _, zero), idx in groups.items():
        idx = sorted(idx, key=lambda k: eta[k])
        step = 1 if zero else GRID_CHAIN  # eta = 0: n pi as it is, no chain
        chains += [idx[i:i + step] for i in range(0, len(idx), step)]
    first = [c[0] for c in chains]
    for k, r in zip(first, _roots_many(a[first], eta[first], m, escape)):
        out[k] = r
    last = {i: (out[c[0]] if not isinstance(out[c[0]], Exception) else None) for i, c in enumerate(chains)}
    for r in range(1, max(len(c) for c in chains)):
        live = [i for i, c in enumerate(chains) if len(c) > r]
        pts = [chains[i][r] for i in live]
        got = _warm_many([None if last[i] is None else last[i][0] for i in live], a[pts], eta[pts], escape)
        cold = [k for k, th in zip(pts, got) if th is None]
        for k, th in zip(pts, got):
            if th is not None:
                out[k] = (th, non_oscillatory_wavenumber(float(a[k]), float(eta[k])) if eta[k] > 2.0 else None)
        if cold:
            for k, res in zip(cold, _roots_many(a[cold], eta[cold], m, escape)):
                out[k] = res
        for i, k in zip(live, pts):
            if not isinstance(out[k], Exception):
                last[i] = out[k]
    return out




def _roots(a, eta, m, escape):
    """The roots followed from the m lowest starting roots, in frequency order, and gamma L.

    Branches that leave through `escape` (in modulus) are dropped; see :func:`_follow_many`.
    The batch of one point (:func:`_roots_many`).
    """
    out = _roots_many(np.array([a], float), np.array([eta], float), m, escape)[0]
    if isinstance(out, Exception):
        raise out
    return out


def _roots_many(a, eta, m, escape) -> list:
    """:func:`_roots` of every point (a[i], eta[i]) at once: one vectorised continuation
    (and Newton) of every branch of every point (:class:`~gallopkit.cable.roots.BranchArcs`),
    each branch followed on its own, so a point's roots are those it has alone; then each
    point's audits. Returns, for each point, (theta, gamma) or the RootFindingError it raised."""
    a, eta = np.asarray(a, float), np.asarray(eta, float)
    out: list = [None] * a.size
    for k in np.flatnonzero(eta == 0.0):  # the taut-string roots n pi are exact as they are
        out[k] = (np.pi * np.arange(1, m + 1).astype(complex), np.zeros(m, dtype=bool))
    low = np.flatnonzero((eta > 0.0) & (eta <= 2.0))
    if low.size:
        theta0 = np.tile(np.pi * np.arange(1, m + 1).astype(complex), low.size)
        for k, r in zip(low, _follow_many(theta0, np.zeros(low.size), eta[low], a[low], "eta", eta[low], escape, m)):
            out[k] = r
    high = np.flatnonzero(eta > 2.0)
    if high.size:
        s_t = 1.0 / eta[high]
        s0 = np.minimum(s_t, 1e-9)
        theta0 = np.concatenate([_pinned_start(float(a[k]), m, float(s)) for k, s in zip(high, s0)])
        rows = np.column_stack([np.repeat(s0, m), np.repeat(a[high], m)]).astype(complex)
        theta0, conv, _ = newton(FrequencyEquations("s"), theta0, rows, max_iter=12, tol=1e-14)
        there = s0 == s_t
        for i in np.flatnonzero(there):
            out[high[i]] = (theta0[i * m:(i + 1) * m], np.zeros(m, dtype=bool))
        go = np.flatnonzero(~there)
        if go.size:
            th0 = np.concatenate([theta0[i * m:(i + 1) * m] for i in go])
            k = high[go]
            for j, r in zip(k, _follow_many(th0, s0[go], s_t[go], a[k], "s", eta[k], escape, m)):
                out[j] = r
    for k in range(a.size):
        if not isinstance(out[k], Exception):
            try:
                out[k] = _finish(*out[k], float(a[k]), float(eta[k]))
            except RootFindingError as exc:
                out[k] = exc
    return out


def _finish(theta, merged, a, eta):
    """The last of :func:`_roots` for one point: polish, frequency order, close pairs solved
    together, the distinctness audit and gamma L."""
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


def _follow_many(theta0, p0, p1, a, form, eta, escape, m, stepping=STEPPING) -> list:
    """Continue the roots of many points at once (m branches each, flat in `theta0`) from
    p0 to p1 on the complex arc of each point's coefficient (form 'eta': F(theta; eta = p);
    form 's': G(theta; s = p), s = 1/eta; the kernel's
    :func:`~gallopkit.cable.roots.continuation` with :data:`~gallopkit.cable.dashpot.STEPPING`),
    finish each point's stalled branches and drop its escaped ones; returns for each point
    the roots and the mask of those solved as merged pairs, or the RootFindingError it raised.

    The arc p(t) = p0 + (p1 - p0)(t + 0.3 i t(1-t)) avoids the branch points (double roots)
    that symmetric damper positions place exactly on the real axis (e.g. a = 1/3 at
    eta = sqrt(3)). A branch whose modulus passes `escape` has left the band of the wanted
    roots (near eta = 2 a family of roots runs off to Im theta -> infinity).
    """
    path = BranchArcs(np.repeat(p0, m), np.repeat(p1, m), np.repeat(a, m)[:, None])
    theta, reached, escaped, stalled = continuation(FrequencyEquations(form), theta0, path, stepping, escape)
    out = []
    for k in range(a.size):
        sl = slice(k * m, (k + 1) * m)
        if not (reached[sl] | escaped[sl] | stalled[sl]).all():  # pragma: no cover - the steps always suffice
            out.append(RootFindingError("continuation did not finish"))
            continue
        try:
            th, esc, mer = _settle_stalled(theta[sl], escaped[sl], stalled[sl], float(a[k]), float(eta[k]), escape)
        except RootFindingError as exc:
            out.append(exc)
            continue
        out.append((th[~esc], mer[~esc]))
    return out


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
    if carry is None:
        return _damper_modes(length, tension, mass_per_length, position, coefficient, n_modes, method, plane,
                             structural_damping_ratio)
    # inside carry_roots(): identical structure (a yaw loop, the undamped plane of every point of
    # a map) gives the same, immutable, modes
    key = _modes_key(length, tension, mass_per_length, position, coefficient, n_modes, method, plane,
                     structural_damping_ratio)
    if key not in carry.memo:
        carry.remember(carry.memo, key, _damper_modes(length, tension, mass_per_length, position, coefficient,
                                                      n_modes, method, plane, structural_damping_ratio))
    got = carry.memo[key]
    if isinstance(got, Exception):  # prepared (prepared_modes): the modes' own refusal
        raise got
    return got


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
        return _exact_modes(length, tension, mass_per_length, position, coefficient, theta, gamma, plane,
                            structural_damping_ratio)
    return Modes(plane, length, tension, mass_per_length, position, float(coefficient), method, n,
                 theta, node, structural_damping_ratio)


def _modes_key(length, tension, mass_per_length, position, coefficient, n_modes, method, plane, zs):
    return ("damper_modes", float(length), float(tension), float(mass_per_length),
            None if position is None else float(position),
            float(coefficient), int(n_modes), method, plane, float(zs))


def _exact_modes(length, tension, mass_per_length, position, coefficient, theta, gamma, plane,
                 structural_damping_ratio) -> Modes:
    """The exact modes of one plane from its band (theta, gamma L): the non-oscillatory mode
    last, the nodes at the damper, the pairs at branch points and the conditioning audit."""
    n = np.arange(1, theta.size + 1)
    node = (theta.imag == 0.0) & (np.abs(np.sin(theta.real * position)) < 1e-8) & \
           (np.abs(np.sin(theta.real)) < 1e-8)
    if gamma is not None:
        theta = np.append(theta, 1j * gamma)
        n = np.append(n, 0)
        node = np.append(node, False)
    modes = Modes(plane, length, tension, mass_per_length, position, float(coefficient), "exact", n,
                  theta, node, structural_damping_ratio)
    ratio = self_orthogonality(modes)
    # two close roots that are nearly self-orthogonal are a pair near a branch point
    pairs = tuple(p for p in _close_pairs(theta, node) if ratio[list(p)].min() < PAIR_RATIO)
    if pairs:
        modes = replace(modes, pairs=pairs, _cache={})
        ratio = self_orthogonality(modes)
    _check_conditioning(modes, ratio)
    return modes


def damper_modes_many(length: float, tension: float, mass_per_length: float, positions, coefficients,
                      n_modes, plane: str = "y", structural_damping_ratio: float = 0.0) -> list:
    """The exact modes of one plane (:func:`damper_modes`, method 'exact') for many dampers
    at once and several numbers of modes: for each damper (positions[i], coefficients[i]) a
    dict {N: :class:`Modes`, or the RootFindingError its modes raise} over the N of
    `n_modes` (a list).

    The roots of the largest N are found once for every damper (:func:`band_wavenumbers_many`)
    and each smaller band is taken from them: the band of N is the N roots of smallest
    modulus of any complete larger band (with a close pair at its edge kept whole and the
    non-oscillatory root when it lies below its edge), and each root is followed on its own
    path, so these are the roots :func:`band_wavenumbers` finds for N. Each set of modes has
    its own audits (self-orthogonality, pairs, conditioning)."""
    sizes = sorted({int(n) for n in n_modes})
    top = sizes[-1]
    eta = np.asarray(coefficients, float) / math.sqrt(tension * mass_per_length)
    out = []
    for a, c, band in zip(np.asarray(positions, float), np.asarray(coefficients, float),
                          band_wavenumbers_many(positions, eta, top)):
        got: dict = {}
        for n in sizes:
            if isinstance(band, Exception):
                got[n] = band
                continue
            theta, gamma, _ = band if n == top else _band(band[0], band[1], n, np.inf)
            try:
                got[n] = _exact_modes(length, tension, mass_per_length, float(a), float(c), theta, gamma, plane,
                                      structural_damping_ratio)
            except RootFindingError as exc:
                got[n] = exc
        out.append(got)
    return out


@contextlib.contextmanager
def prepared_modes(length: float, tension: float, mass_per_length: float, dampers,
                   structural_damping_ratio: float = 0.0):
    """Within the block (a :func:`carry_roots` block), :func:`damper_modes` with method
    'exact' answers the prepared modes for their inputs and solves any other as usual.
    `dampers`: (plane, position, coefficient, {N: :class:`Modes` or the RootFindingError
    they raise}) for each, as :func:`damper_modes_many` gives them."""
    with carry_roots() as carry:
        for plane, a, c, modes in dampers:
            for n, m in modes.items():
                carry.memo[_modes_key(length, tension, mass_per_length, a, c, n, "exact", plane,
                                      structural_damping_ratio)] = m
        yield carry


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
