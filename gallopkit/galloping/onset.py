r"""One critical-speed search for every eigenvalue solver (the modal system and the FE model).

The onset of galloping is the smallest wind speed :math:`U > 0` at which the largest growth
rate :math:`\max_k \mathrm{Re}\,\lambda_k(U)` of the eigenvalues crosses zero (docs/theory.md
(26)). The search knows nothing of the model: a solver hands it a function
``evaluate(U) -> Sample`` (the growth rates of the branches it follows, their slopes
:math:`d\,\mathrm{Re}\lambda_k/dU` if it has them, and whatever it wants back) and a function
``match(a, b)`` pairing the branches of two samples. :func:`search` then

1. starts from ``starts`` (U = 0, and for a solver without slopes a second tiny speed that
   gives the first secant); a start at U > 0 that already grows is galloping at any wind
   (speed 0);
2. steps to 1.05 times the nearest zero crossing predicted by the rising branches, from their
   slopes (:func:`predict_crossing`, tangents) or, without slopes, from the secants through
   the previous and current samples, the step held between ``min_step`` and ``max_step``;
3. halves a step, down to ``hump_floor``, while an interpolant of a branch's growth rate
   peaks above zero inside it though the end point is still stable (a branch that would rise
   above zero and fall back between two samples): the cubic Hermite through values and
   slopes at both ends, or, without slopes, the quadratic through the last three samples
   (:func:`hermite_hump`, :func:`quadratic_hump`);
4. refines the bracket of the first sign change by Brent's method to ``rtol``, unless the
   solver's ``own_refine(lower, upper)`` answers for it (the bordered Hopf Newton of the
   modal system, docs/theory.md (H1)-(H5)), which is also asked ahead of each stable
   sample; Brent's method and the march are its fallbacks.

With ``near`` = (lo, hi), Brent's method starts from that bracket directly when the growth
rate changes sign across it (a mesh study's finer mesh, after the coarser one showed the
cable stable below it).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np
from scipy.optimize import brentq

__all__ = ["Sample", "Onset", "search", "search_steps", "plain", "predict_crossing", "hermite_hump", "hermite_crossing", "quadratic_hump"]

_GRID = np.linspace(0.0, 1.0, 17)  # points at which an interpolant is tested for a hump


def _hermite_basis(t: np.ndarray) -> tuple[np.ndarray, ...]:
    """The cubic Hermite basis at the points t (column): of r0, h s0, r1 and h s1."""
    return (2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2)


_HUMP_BASIS = _hermite_basis(_GRID[:, None])  # fixed: computed once, not at every test
_CROSSING_POINTS = 65
_CROSSING_T = np.linspace(0.0, 1.0, _CROSSING_POINTS)[:, None]
_CROSSING_BASIS = _hermite_basis(_CROSSING_T)


@dataclass
class Sample:
    """The eigen-solution of a solver at one wind speed, as the search sees it.

    Attributes
    ----------
    speed : float
        U [m/s].
    growth : ndarray of float
        Growth rates Re λ of the branches the solver follows [1/s].
    slope : ndarray of float or None
        d Re λ / dU of each branch [1/m] (first-order sensitivities); None if the solver has none.
    predictable : ndarray of bool or None
        Branches a crossing may be predicted from (None: all), e.g. not those undamped at U = 0.
    state : object
        The solver's own payload (eigenvalues, eigenvectors), returned untouched.
    branch : ndarray of int
        Set by the search: the branch number of each entry, carried from the first start
        sample along the accepted samples by ``match``.
    """

    speed: float
    growth: np.ndarray
    slope: np.ndarray | None = None
    predictable: np.ndarray | None = None
    state: Any = None
    branch: np.ndarray | None = field(default=None, repr=False)

    @property
    def max_growth(self) -> float:
        return float(np.max(self.growth))


@dataclass(frozen=True)
class Onset:
    """Result of :func:`search`.

    Attributes
    ----------
    speed : float or None
        Critical speed [m/s]; 0 for galloping at any wind; None when stable up to `stop`.
    lower, upper : Sample or None
        The samples bracketing the sign change (before refinement); upper is the start
        sample for speed 0, both None when stable.
    """

    speed: float | None
    lower: Sample | None = None
    upper: Sample | None = None


def predict_crossing(growth: np.ndarray, slope: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Smallest predicted distance to a zero crossing, -Re/slope over the rising branches
    (inf if none rises)."""
    rising = slope > 0
    if mask is not None:
        rising &= mask
    if not rising.any():
        return np.inf
    return float(np.min(-growth[rising] / slope[rising]))


def hermite_hump(u0: float, r0, s0, u1: float, r1, s1) -> bool:
    """True if the cubic Hermite interpolant (values r, slopes s at u0 and u1) of any branch
    exceeds 0 on [u0, u1]."""
    b0, b1, b2, b3 = _HUMP_BASIS
    h = u1 - u0
    p = b0 * r0 + b1 * h * s0 + b2 * r1 + b3 * h * s1
    return bool(p.max() > 0.0)


def hermite_crossing(u0: float, r0, s0, u1: float, r1, s1, points: int = 65) -> np.ndarray:
    """Where the cubic Hermite interpolant (values r, slopes s at u0 and u1) of each branch
    first rises through zero on (u0, u1] [m/s], linear between `points` samples; NaN for a
    branch that does not."""
    if points == _CROSSING_POINTS:
        t, (b0, b1, b2, b3) = _CROSSING_T, _CROSSING_BASIS
    else:
        t = np.linspace(0.0, 1.0, points)[:, None]
        b0, b1, b2, b3 = _hermite_basis(t)
    h = u1 - u0
    r0, s0, r1, s1 = (np.atleast_1d(np.asarray(x, float)) for x in (r0, s0, r1, s1))
    p = b0 * r0 + b1 * h * s0 + b2 * r1 + b3 * h * s1
    up = (p[:-1] <= 0.0) & (p[1:] > 0.0)
    out = np.full(r0.size, np.nan)
    for k in np.flatnonzero(up.any(axis=0)):
        i = int(np.argmax(up[:, k]))
        f = p[i, k] / (p[i, k] - p[i + 1, k])
        out[k] = u0 + h * float(t[i, 0] + f * (t[i + 1, 0] - t[i, 0]))
    return out


def quadratic_hump(U0: float, r0, U1: float, r1, U2: float, r2) -> bool:
    """True if the quadratic through the growth rates (U0, r0), (U1, r1), (U2, r2) of any
    branch exceeds 0 between U1 and U2."""
    u = np.linspace(U1, U2, _GRID.size)[:, None]
    quad = (r0 * (u - U1) * (u - U2) / ((U0 - U1) * (U0 - U2)) + r1 * (u - U0) * (u - U2) / ((U1 - U0) * (U1 - U2))
            + r2 * (u - U0) * (u - U1) / ((U2 - U0) * (U2 - U1)))
    return bool((quad > 0.0).any())


def _step(prev: Sample | None, cur: Sample, match, max_step: float) -> float:
    """Predicted distance to the nearest crossing: tangents if `cur` has slopes, else secants."""
    if cur.slope is not None:
        d = predict_crossing(cur.growth, cur.slope, cur.predictable)
    elif prev is not None:
        i1, i0 = match(cur, prev)
        slope = (cur.growth[i1] - prev.growth[i0]) / (cur.speed - prev.speed)
        mask = None if cur.predictable is None else cur.predictable[i1]
        d = predict_crossing(cur.growth[i1], slope, mask)
    else:
        d = np.inf
    return 1.05 * d if np.isfinite(d) else max_step


def _hump(prev: Sample | None, cur: Sample, new: Sample, match) -> bool:
    ic, jn = match(cur, new)
    if cur.slope is not None and new.slope is not None:
        return hermite_hump(cur.speed, cur.growth[ic], cur.slope[ic], new.speed, new.growth[jn], new.slope[jn])
    if prev is None:
        return False
    a1, a0 = match(cur, prev)
    common, ia, ib = np.intersect1d(a1, ic, return_indices=True)
    return quadratic_hump(prev.speed, prev.growth[a0[ia]], cur.speed, cur.growth[common],
                          new.speed, new.growth[jn[ib]])


def _carry(cur: Sample, new: Sample, match) -> None:
    """Give `new` the branch numbers of the branches of `cur` it continues."""
    ic, jn = match(cur, new)
    branch = np.full(np.size(new.growth), -1, dtype=int)
    branch[jn] = cur.branch[ic]
    new.branch = branch


def search(evaluate: Callable[[float], Sample], match: Callable[[Sample, Sample], tuple], stop: float, *,
           rtol: float, min_step: float, max_step: float, hump_floor: float,
           starts: Sequence[float] = (0.0,), near: tuple[float, float] | None = None,
           growth: Callable[[float], float] | None = None,
           own_refine: Callable[[Sample, Sample], float | None] | None = None) -> Onset:
    """Critical speed of the solver `evaluate` (module docstring): :func:`search_steps` with
    plain functions, run at once.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(U) -> Sample``. The search may call it more than once at one speed
        (memoise it if that is dear).
    match : callable
        ``match(a, b) -> (ia, ib)``: index arrays pairing the branches of two samples
        (``a.growth[ia[k]]`` continues as ``b.growth[ib[k]]``).
    stop : float
        Upper end of the search [m/s].
    rtol : float
        Relative tolerance of Brent's method (absolute ``1e-12 * stop``).
    min_step, max_step : float
        Bounds of a predicted step [m/s] (max_step also when no branch rises).
    hump_floor : float
        A step is not halved below this length [m/s].
    starts : sequence of float
        Increasing start speeds, the first usually 0.
    near : (float, float), optional
        A bracket (lo, hi) to try before stepping.
    growth : callable, optional
        ``growth(U) -> float``, the largest growth rate, for Brent's method (default
        ``evaluate(U).max_growth``); a solver may pass a cheaper one.
    own_refine : callable, optional
        ``own_refine(lower, upper) -> float or None``: the solver's own refinement of the first
        bracket (the samples either side of the sign change), None handing it to Brent's
        method; it is also asked, with ``upper`` None, for an onset within the next step
        ahead of each stable sample ``lower`` (None: the march steps on). Its answer's
        Onset has ``lower`` and ``upper`` both that sample.

    Returns
    -------
    Onset
    """
    steps = search_steps(plain(evaluate), match, stop, rtol=rtol, min_step=min_step, max_step=max_step,
                         hump_floor=hump_floor, starts=starts, near=near,
                         growth=growth if growth is not None else (lambda u: evaluate(u).max_growth),
                         own_refine=None if own_refine is None else plain(own_refine))
    try:
        steps.send(None)
    except StopIteration as done:
        return done.value
    raise RuntimeError("a plain search made a request")  # pragma: no cover


def plain(f: Callable) -> Callable:
    """The generator function of a plain function `f` (it asks nothing, returns f's value)."""
    def steps(*args):
        return f(*args)
        yield  # pragma: no cover - makes this a generator

    return steps


def search_steps(evaluate, match, stop: float, *, rtol: float, min_step: float, max_step: float, hump_floor: float,
                 starts: Sequence[float] = (0.0,), near: tuple[float, float] | None = None,
                 growth: Callable[[float], float] | None = None, own_refine=None):
    """:func:`search` as a generator: `evaluate` and `own_refine` are generator functions whose
    requests (the linear algebra of a sample) pass through to whoever drives it (the lock-step
    batch of :mod:`gallopkit.galloping.batch`); returns the Onset. `growth`, for Brent's
    method, stays a plain function."""
    if growth is None:
        raise ValueError("search_steps needs `growth` (a plain function) for Brent's method")
    fmax = growth

    def refine(lo: float, hi: float) -> float:
        return float(brentq(fmax, lo, hi, xtol=1e-12 * stop, rtol=rtol, maxiter=200))

    if near is not None:
        lo, hi = near
        if fmax(lo) < 0.0 < fmax(hi):
            lo_s = yield from evaluate(lo)
            hi_s = yield from evaluate(hi)
            return Onset(refine(lo, hi), lo_s, hi_s)
    prev: Sample | None = None
    cur = yield from evaluate(float(starts[0]))
    cur.branch = np.arange(np.size(cur.growth))
    for U in starts[1:]:
        new = yield from evaluate(float(U))
        _carry(cur, new, match)
        prev, cur = cur, new
        if cur.max_growth > 0.0:
            return Onset(0.0, prev, cur)
    while True:
        if own_refine is not None:
            u = yield from own_refine(cur, None)
            if u is not None:
                return Onset(float(u), cur, cur)
        step = min(max(_step(prev, cur, match, max_step), min_step), max_step)
        U_new = min(cur.speed + step, stop)
        new = yield from evaluate(U_new)
        while (new.max_growth <= 0.0 and U_new - cur.speed > hump_floor and _hump(prev, cur, new, match)):
            U_new = 0.5 * (cur.speed + U_new)
            new = yield from evaluate(U_new)
        _carry(cur, new, match)
        if new.max_growth > 0.0:
            if own_refine is not None:
                u = yield from own_refine(cur, new)
                if u is not None:
                    return Onset(float(u), cur, new)
            lo = cur.speed
            if lo == 0.0:
                # a branch undamped at U = 0 is exactly 0 there: start Brent just above it
                lo = min(1e-9 * stop, 0.5 * U_new)
                if fmax(lo) > 0.0:
                    lo = 0.0
            return Onset(refine(lo, U_new), cur, new)
        if U_new >= stop:
            return Onset(None)
        prev, cur = cur, new
