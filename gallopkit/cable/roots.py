r"""The continuation kernel of the taut string's exact roots: Newton, continuation, counting.

Both exact solvers of the cable layer find the complex wavenumbers :math:`\theta = \beta L`
of a characteristic function :math:`F(\theta; p)` that depends on one parameter p: the
dashpot's frequency equation (docs/theory.md (T1), p the coefficient :math:`\eta` or its
inverse, :mod:`gallopkit.cable.dashpot`) and the transfer-matrix determinant of any devices
(docs/theory.md (D3)-(D4), p the devices' strength or their direction,
:mod:`gallopkit.cable.devicemodes`). This module is what they share, pure functions over a
:class:`Characteristic`:

- :func:`newton`: vectorised Newton with its audits (a non-finite step is a failure, never
  a root; a step at the tolerance, or a residual at the rounding level of the function's
  terms when the function states that level, is convergence);
- :func:`continuation`: every root followed from p(0) to p(1) along a :class:`Path`, each
  branch with its own step, by a tangent or a secant predictor and a Newton corrector
  whose result is accepted only near the prediction (so a branch cannot jump onto a
  neighbour), with the step settings of a :class:`Stepping`;
- :func:`count` and :func:`fill`: the argument principle (the winding of F along a
  rectangle counts its roots) and the roots a count finds missing, isolated by
  subdividing the rectangle and polished by Newton.

Nothing here knows a cable: the physics is in the characteristic functions.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from gallopkit._memo import remember

__all__ = ["RootFindingError", "Carry", "CARRY_MOVE", "CARRY_MEMORY", "Characteristic", "Path", "Arc", "BranchArcs", "UNIT_PATH", "Stepping", "newton",
           "continuation", "winding", "count", "inside", "fill", "distinct"]


#: A warm root of a carrying context may move by at most this fraction of its distance to the
#: nearest other root.
CARRY_MOVE = 0.25
#: Identical inputs a carrying context remembers (oldest dropped first).
CARRY_MEMORY = 256


class Carry:
    """The state of one root-carrying context (:func:`gallopkit.cable.modes.carry_roots`,
    :func:`gallopkit.cable.devicesolve.carry_device_roots`): the last roots per key, the results
    of identical inputs, and the counts of warm, cold and reused solves."""

    def __init__(self):
        self.last: dict = {}
        self.same: dict = {}
        self.warm = 0
        self.cold = 0
        self.reused = 0

    @staticmethod
    def remember(store: dict, key, value) -> None:
        """Keep `value` under `key` in `store`, the oldest entry dropped beyond :data:`CARRY_MEMORY`."""
        remember(store, key, value, CARRY_MEMORY)


_EPS8 = 8 * np.finfo(float).eps


class RootFindingError(ValueError):
    """The exact modes cannot answer for these inputs: a root that cannot be resolved (a
    branch point) or a basis too ill-conditioned for a truncated expansion. A ValueError, so
    the command line reports it in one line (exit status 2) naming the damper's d/L and eta."""


class Characteristic(Protocol):
    """A characteristic function F(theta; p), entire in theta, whose roots are wanted."""

    def evaluate(self, theta: np.ndarray, par) -> tuple[np.ndarray, np.ndarray]:
        """F and dF/dtheta at the roots' estimates `theta` (1-D), `par` the parameter of each."""

    def rounding(self, par) -> np.ndarray | None:
        """The size of F's terms at `par` (a residual below 8 eps of it is converged), or None:
        only the Newton step decides."""

    def value(self, theta) -> np.ndarray:
        """F at theta (any shape), at the parameter the roots are wanted for (counting)."""


class Path(Protocol):
    """The parameter p(t), 0 <= t <= 1, of a continuation."""

    def at(self, t: np.ndarray): ...

    def rate(self, t: np.ndarray): ...


@dataclass(frozen=True)
class Arc:
    r"""The complex arc :math:`p(t) = p_0 + (p_1 - p_0)(t + i\,d\,t(1 - t))`: off the real
    axis in between (d the detour), where the branch points of real parameters lie."""

    start: float
    end: float
    detour: float = 0.3

    def at(self, t):
        return self.start + complex(self.end - self.start) * (t + 1j * self.detour * t * (1.0 - t))

    def rate(self, t):
        return complex(self.end - self.start) * (1.0 + 1j * self.detour * (1.0 - 2.0 * t))


@dataclass(frozen=True)
class BranchArcs:
    r"""One :class:`Arc` per branch, with the branch's own end points: the continuation of
    the roots of many problems at once (each branch a root of one problem). ``at`` returns
    per-branch parameter rows ``(p, *extra)`` (`extra`: what else of its problem a branch's
    characteristic function reads, e.g. the damper position), ``rate`` dp/dt."""

    start: np.ndarray
    end: np.ndarray
    extra: np.ndarray  # shape (branches, k): constant columns appended to p
    detour: float = 0.3

    branchwise = True

    def at(self, t, index):
        s, e = self.start[index], self.end[index]
        p = s + (e - s).astype(complex) * (t + 1j * self.detour * t * (1.0 - t))
        return np.column_stack([p, self.extra[index]])

    def rate(self, t, index):
        s, e = self.start[index], self.end[index]
        return (e - s).astype(complex) * (1.0 + 1j * self.detour * (1.0 - 2.0 * t))


class _UnitPath:
    """p(t) = t."""

    def at(self, t):
        return t

    def rate(self, t):
        return np.ones_like(t)


UNIT_PATH = _UnitPath()


@dataclass(frozen=True)
class Stepping:
    """The step control of :func:`continuation`.

    A step from t to t + h is accepted when Newton (at most `newton_iterations`, tolerance
    `newton_tol`) converges within `accepted_iterations`, the corrector lies within
    ``follow * max(move, move_floor) + atol + rtol * max(1, |theta|)`` of the predictor
    (move: the predictor's own step) and within `jump` of the root it started from (or, with
    `spacing` > 0, within the larger of `jump` and `spacing` times the distance from that root
    to the nearest other branch: a step far smaller than the gap cannot land on a neighbour); then h
    grows by `grow` up to `largest`, else it is cut by `cut`. A branch whose h falls below
    `smallest` has stalled. `predictor` is 'tangent' (the implicit-function slope
    -F_p/F_theta p'(t), from the function's ``sensitivity``) or 'secant' (through the last
    two accepted points; none on the first step).
    """

    first: float
    grow: float
    largest: float
    cut: float
    smallest: float
    newton_iterations: int
    newton_tol: float
    accepted_iterations: int
    follow: float
    move_floor: float
    atol: float
    rtol: float
    jump: float
    predictor: str
    max_steps: int
    spacing: float = 0.0


def newton(fn: Characteristic, theta, par, max_iter: int = 30, tol: float = 1e-13):
    """Vectorised Newton on F(theta; par) = 0 (`par` broadcast to theta, or one row of
    parameters per root: shape ``theta.shape + (k,)``, as :class:`BranchArcs` gives).

    A root converges when its step is at most ``tol * max(1, |theta|)``, or (for a function
    that states its :meth:`~Characteristic.rounding` level) when its residual is below 8 eps
    of it and its step below 1e-9 relative (ill-conditioned roots stall above the
    tolerance). A non-finite step (a wild estimate far up the imaginary axis) is never
    convergence: that root stays where it was and counts as not converged.

    Returns
    -------
    theta, converged, iterations : ndarrays of theta's shape
    """
    th = np.array(theta, complex, copy=True)
    rows = np.ndim(par) == th.ndim + 1 and np.shape(par)[:th.ndim] == th.shape
    par = par if rows or np.shape(par) == th.shape else np.broadcast_to(par, th.shape)
    conv = np.zeros(th.shape, bool)
    iters = np.zeros(th.shape, int)
    for _ in range(max_iter):
        todo = np.flatnonzero(~conv)
        if not todo.size:
            break
        x, p = th[todo], par[todo]
        f, df = fn.evaluate(x, p)
        with np.errstate(all="ignore"):
            step = f / df
        finite = np.isfinite(step)
        every = finite.all()
        if not every:
            step[~finite] = 0.0
        new = x - step
        th[todo] = new
        iters[todo] += 1
        move = np.abs(step)
        size = np.maximum(1.0, np.abs(new))
        small = move <= tol * size
        scale = fn.rounding(p)
        if scale is not None:
            small |= (np.abs(f) <= _EPS8 * scale) & (move <= 1e-9 * size)
        if not every:
            small &= finite
        conv[todo[small]] = True
        if not every and not finite.any():
            break
    return th, conv, iters


def continuation(fn: Characteristic, theta0, path: Path, stepping: Stepping, escape: float = np.inf):
    """Follow the roots `theta0` of F(theta; p(0)) to p(1) (module docstring; :class:`Stepping`).

    A branch whose modulus passes `escape` is left there (it has left the band of the wanted
    roots); a branch whose step falls below ``stepping.smallest`` stalls where it is. Every
    branch is followed on its own (its step, its Newton; with ``stepping.spacing`` 0 nothing
    of another branch enters), so the roots of many problems continued at once on a
    :class:`BranchArcs` path are those of each continued alone.

    Returns
    -------
    theta : complex ndarray
        Where each branch ended.
    reached, escaped, stalled : bool ndarrays
        The branch reached t = 1; it escaped; it stalled (and did not escape).
    """
    st = stepping
    th = np.array(theta0, complex, copy=True)
    nb = th.size
    t = np.zeros(nb)
    h = np.full(nb, st.first)
    escaped = np.zeros(nb, bool)
    stalled = np.zeros(nb, bool)
    secant = st.predictor == "secant"
    if secant:
        prev_t = np.full(nb, np.nan)
        prev = th.copy()
    branchwise = getattr(path, "branchwise", False)
    for _ in range(st.max_steps):
        act = np.flatnonzero(~(escaped | stalled) & (t < 1.0))
        if not act.size:
            break
        x, tt = th[act], t[act]
        tn = np.minimum(tt + h[act], 1.0)
        if branchwise:
            at, rate = (lambda u: path.at(u, act)), (lambda u: path.rate(u, act))
        else:
            at, rate = path.at, path.rate
        if secant:
            have = np.isfinite(prev_t[act])
            slope = np.where(have, (x - prev[act]) / np.where(have, tt - prev_t[act], 1.0), 0.0)
            pred = x + slope * (tn - tt)
        else:
            df, dpar = fn.sensitivity(x, at(tt))
            pred = x - dpar / df * rate(tt) * (tn - tt)
        corr, conv, iters = newton(fn, pred, at(tn), max_iter=st.newton_iterations, tol=st.newton_tol)
        near = st.follow * np.maximum(np.abs(pred - x), st.move_floor) + st.atol
        if st.rtol:
            near = near + st.rtol * np.maximum(1.0, np.abs(x))
        ok = conv & (iters <= st.accepted_iterations) & (np.abs(corr - pred) <= near)
        reach = st.jump
        if st.spacing and nb > 1:
            gap = np.abs(x[:, None] - th[None, :])
            gap[np.arange(act.size), act] = np.inf
            reach = np.maximum(st.jump, st.spacing * gap.min(axis=1))
        ok &= np.abs(corr - x) <= reach
        acc, rej = act[ok], act[~ok]
        if secant:
            prev[acc], prev_t[acc] = th[acc], t[acc]
        th[acc], t[acc] = corr[ok], tn[ok]
        h[acc] = np.minimum(h[acc] * st.grow, st.largest)
        h[rej] *= st.cut
        escaped |= ~(np.abs(th) <= escape)
        stalled |= h < st.smallest
    return th, t >= 1.0, escaped, stalled & ~escaped


# ---------------------------------------------------------------------------------------
# Counting by the argument principle
def winding(fn, corners, max_points: int = 400_000, moment: bool = False):
    r"""Winding number of ``fn.value`` around a closed polygon (counter-clockwise).

    With `moment`, also the first moment of the argument principle, the sum of the roots
    inside, :math:`\frac{1}{2\pi i}\oint z\,F'/F\,dz`, from the same samples (the
    midpoint rule on the increments of log F): a (winding, sum) pair."""
    pts = np.asarray(corners, complex)
    edges = [np.linspace(pts[i], pts[(i + 1) % len(pts)], 65) for i in range(len(pts))]
    path = np.concatenate([e[:-1] for e in edges] + [pts[:1]])
    f = fn.value(path)
    for _ in range(40):
        if not np.all(np.isfinite(f)) or np.any(f == 0):
            raise RootFindingError("characteristic function not finite on the counting contour")
        ratio = f[1:] / f[:-1]
        dphi = np.angle(ratio)
        big = np.abs(dphi) > 0.5
        if not big.any():
            w = float(dphi.sum() / (2 * np.pi))
            if not moment:
                return w
            dlog = np.log(np.abs(ratio)) + 1j * dphi
            return w, complex(np.sum(0.5 * (path[1:] + path[:-1]) * dlog) / (2j * np.pi))
        if path.size > max_points:
            break
        idx = np.flatnonzero(big)
        mids = 0.5 * (path[idx] + path[idx + 1])
        # refine around each large phase step (three new points per interval)
        q1 = 0.5 * (path[idx] + mids)
        q3 = 0.5 * (mids + path[idx + 1])
        new = np.stack([q1, mids, q3], axis=1).ravel()
        at = np.repeat(idx + 1, 3)
        path = np.insert(path, at, new)
        f = np.insert(f, at, fn.value(new))  # only the new points are evaluated
    raise RootFindingError("argument principle did not resolve the phase along the counting contour")


def count(fn, lo: complex, hi: complex, moment: bool = False):
    """Number of roots of ``fn.value`` in the rectangle [lo.real, hi.real] x [lo.imag, hi.imag]
    (with `moment`, also their sum: see :func:`winding`)."""
    out = winding(fn, [lo, complex(hi.real, lo.imag), hi, complex(lo.real, hi.imag)], moment=moment)
    w = out[0] if moment else out
    n = round(w)
    if abs(w - n) > 0.05:
        raise RootFindingError(f"argument principle gave a non-integer count {w:.3f}")
    return (int(n), out[1]) if moment else int(n)


def inside(roots, lo: complex, hi: complex) -> np.ndarray:
    """The roots strictly inside the rectangle (lo, hi)."""
    r = np.asarray(roots, complex)
    return r[(r.real > lo.real) & (r.real < hi.real) & (r.imag > lo.imag) & (r.imag < hi.imag)]


def fill(fn: Characteristic, lo: complex, hi: complex, known, depth: int = 0, par=1.0) -> list:
    """The roots in the rectangle that are not in `known`, found by counting and subdividing it.

    A cell whose count exceeds the roots known in it by one is first tried by Newton (at
    `par`) from where the count's first moment puts the missing root (the sum of the roots
    inside less those known); otherwise, or if that Newton does not end on a new root inside
    the cell, the cell is split along its longer side (off centre, so that a cut rarely
    meets a root) until it is small; there Newton from its centre and four inner points
    finds the missing roots. A count below the known roots (a duplicate) or a root that
    cannot be isolated raises :class:`RootFindingError`.
    """
    have = inside(known, lo, hi)
    n, total = count(fn, lo, hi, moment=True)
    if n == have.size:
        return []
    if n < have.size:
        raise RootFindingError(f"{have.size} roots found where the argument principle counts {n} (a duplicate)")

    def new_root(seed, found):
        r, conv, _ = newton(fn, np.array([seed]), par)
        r = complex(r[0])
        if conv[0] and lo.real - 1e-9 <= r.real <= hi.real + 1e-9 and lo.imag - 1e-9 <= r.imag <= hi.imag + 1e-9:
            if all(abs(r - k) > 1e-7 * max(1, abs(r)) for k in list(have) + found):
                return r
        return None

    if n - have.size == 1 and np.isfinite(total):
        r = new_root(total - complex(np.sum(have)), [])
        if r is not None:
            return [r]
    size = max(hi.real - lo.real, hi.imag - lo.imag)
    if n - have.size >= 1 and (size < 0.4 or depth > 14):
        # isolated enough: Newton from the centre and from a few points of the cell
        found = []
        seeds = [0.5 * (lo + hi)] + [lo + (hi - lo) * complex(u, v) for u in (0.25, 0.75) for v in (0.25, 0.75)]
        for sd in seeds:
            r = new_root(sd, found)
            if r is not None:
                found.append(r)
            if len(found) == n - have.size:
                return found
        if depth > 14:
            raise RootFindingError("a counted root could not be isolated (a multiple root?)")
    # split the longer side, with a small irrational offset so a cut rarely meets a root
    out = []
    if hi.real - lo.real >= hi.imag - lo.imag:
        m = lo.real + (hi.real - lo.real) * 0.5017
        parts = [(lo, complex(m, hi.imag)), (complex(m, lo.imag), hi)]
    else:
        m = lo.imag + (hi.imag - lo.imag) * 0.4983
        parts = [(lo, complex(hi.real, m)), (complex(lo.real, m), hi)]
    for a, b in parts:
        out += fill(fn, a, b, list(known) + out, depth + 1, par)
    return out


def distinct(roots, tol: float = 1e-7) -> np.ndarray:
    """The roots without repeats (two within `tol` relative are one), in their first order."""
    out = []
    for r in roots:
        if all(abs(r - q) > tol * max(1.0, abs(r)) for q in out):
            out.append(r)
    return np.array(out, complex)
