"""The onset search of one assembled galloping system: the march of
:func:`gallopkit.galloping.onset.search` over the wind speed, refined to a Hopf point
(:mod:`gallopkit.galloping.hopf`), with the band's bookkeeping (which eigenvalues count, how
the system's modes are numbered and labelled) and the result (docs/theory.md, the onset
search, (H1)-(H5)). :func:`search_system` is the one wiring; the critical speed of a study
(:func:`gallopkit.galloping.critical.critical_wind_speed`) and its buffer modes
(:mod:`gallopkit.galloping.buffered`) call it."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gallopkit._memo import recall
from gallopkit.galloping.batch import run_steps
from gallopkit.galloping.onset import Onset
from gallopkit.galloping.results import CriticalSpeed, UnstableAtStart
from gallopkit.galloping.hopf import HOPF_GROWTH_TOL, HOPF_MAX_ITER, HOPF_TOL, HopfPoint, hopf_point, hopf_steps  # noqa: F401
from gallopkit.galloping.system import GallopingSystem
from gallopkit.parameters.schema import Params

__all__ = ["search_system", "search_system_steps", "SearchLimits", "evaluate", "refine", "band_coordinates", "zero_wind_order", "zero_wind_match", "track",
           "speed_change", "BUFFER_GROUP", "OnsetPoint", "coordinate_map", "warm_start"]


def zero_wind_order(eigenvalue: np.ndarray) -> np.ndarray:
    """System-mode numbering at zero wind: positive frequencies ascending, then negative ones
    by |frequency|, then non-oscillatory modes; ties by damping. Returns the permutation."""
    f = eigenvalue.imag
    group = np.where(f > 0, 0, np.where(f < 0, 1, 2))
    return np.lexsort((-eigenvalue.real, np.round(np.abs(f), 12), group))


def _eig_with_slopes(system: GallopingSystem, U: float):
    lam, V = yield ("eig", system, U)
    return lam, V, system.slopes(U, lam, V)


def zero_wind_match(system: GallopingSystem, lam: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Permutation p with lam[p][i] the zero-wind eigenvalue of coordinate i (system.Lambda).

    S(0) is diagonal but for the 2x2 blocks of near-defective pairs, whose two eigenvectors
    both lean on the pair's first coordinate: match by eigenvalue, ties (equal eigenvalues of
    the two planes) by eigenvector weight.
    """
    from scipy.optimize import linear_sum_assignment

    if system.J is None:
        return np.arange(system.size)
    scale = np.abs(system.Lambda).max()
    weight = np.abs(V) / np.linalg.norm(V, axis=0)
    cost = 1e6 * np.abs(system.Lambda[:, None] - lam[None, :]) / scale + (1.0 - weight)
    _, cols = linear_sum_assignment(cost)
    return cols


def track(V_prev: np.ndarray, V_new: np.ndarray) -> np.ndarray:
    """Permutation p so that column p[i] of V_new continues column i of V_prev (eigenvector overlap)."""
    return _assign(_unit(V_prev), _unit(V_new))


def _unit(V: np.ndarray) -> np.ndarray:
    """The columns of V scaled to unit norm (what :func:`track` compares)."""
    return V / np.linalg.norm(V, axis=0)


def _assign(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:func:`track` of the unit columns a, b."""
    from scipy.optimize import linear_sum_assignment

    overlap = np.abs(a.conj().T @ b)
    _, cols = linear_sum_assignment(-overlap)
    return cols


class _Tracker:
    """:func:`track` for one search, remembering its answers: the search asks for the same pair
    of eigenvector sets more than once (a march step's hump test and its branch numbers; the
    Newton's branch check, its Hermite test and the labels at one onset), and scales each
    set to unit columns once. The same arithmetic as :func:`track`, so the same permutations."""

    def __init__(self):
        self._units: dict = {}  # id(V) -> (V, unit columns); V kept so that its id is not reused
        self._pairs: dict = {}  # (id(V_prev), id(V_new)) -> (V_prev, V_new, permutation)

    def unit(self, V: np.ndarray) -> np.ndarray:
        hit = self._units.get(id(V))
        if hit is not None and hit[0] is V:
            return hit[1]
        u = _unit(V)
        self._units[id(V)] = (V, u)
        return u

    def __call__(self, V_prev: np.ndarray, V_new: np.ndarray) -> np.ndarray:
        key = (id(V_prev), id(V_new))
        hit = self._pairs.get(key)
        if hit is not None and hit[0] is V_prev and hit[1] is V_new:
            return hit[2]
        cols = _assign(self.unit(V_prev), self.unit(V_new))
        cols.flags.writeable = False  # handed out more than once
        self._pairs[key] = (V_prev, V_new, cols)
        return cols


#: Modes a plane added beyond the band per step of the buffer (docs/theory.md (T11)).
BUFFER_GROUP = 2

def speed_change(a: float | None, b: float | None) -> float:
    """|a - b| [m/s] of two critical speeds; 0 when both are stable, inf when one is."""
    if a is None and b is None:
        return 0.0
    if a is None or b is None:
        return math.inf
    return abs(a - b)


@dataclass(frozen=True)
class SearchLimits:
    """What the search reads of a study: the top of the searched range ``analysis.wind_speed.stop``
    [m/s], the reduced velocity below which quasi-steady theory is doubtful and the width [m]."""

    stop: float
    reduced_velocity_threshold: float
    width: float

    @classmethod
    def of(cls, params: Params) -> "SearchLimits":
        return cls(float(params.analysis.wind_speed.stop), params.analysis.reduced_velocity_threshold,
                   params.cable.width)


@dataclass
class _Search:
    """The state of one critical-speed search of `sysm` (:func:`search_system`): what it reads and
    what it counts (full eigenvalue solves, bordered Newton solves), and the eigenvalue solve
    at the last onset Newton found, kept for the labels."""

    limits: SearchLimits
    case: str
    sysm: GallopingSystem
    hopf: bool
    band: int | None = None  # count only eigenvalues dominated by a coordinate of this band (T11); None: all
    in_band: np.ndarray = field(init=False)
    lam0: np.ndarray = field(init=False)
    undamped: np.ndarray = field(init=False)
    number_of: np.ndarray = field(init=False)
    max_step: float = field(init=False)
    evals: int = 0
    newton: int = 0
    confirmed: dict = field(default_factory=dict)
    track: _Tracker = field(default_factory=_Tracker)

    def __post_init__(self):
        sysm = self.sysm
        self.lam0 = sysm.Lambda
        key = (_key(sysm.Lambda), _key(sysm.coords.plane), self.band)
        self.in_band, self.number_of, self.undamped = _memo(_NUMBERING, key, lambda: _numbering(sysm, self.band))
        self.max_step = self.limits.stop / 4.0


#: What the search derives from a basis's zero-wind eigenvalues and planes alone, kept for the
#: next system of the same basis (a stay's yaws and coefficients share their bases): a few
#: entries, keyed by the numbers themselves.
_NUMBERING: dict = {}
_COORDINATE_MAPS: dict = {}
_MEMO_SIZE = 64


def _key(x: np.ndarray) -> tuple:
    """An array's numbers as a dictionary key (its kind, shape and bytes)."""
    return x.dtype.str, x.shape, x.tobytes()


def _memo(cache: dict, key, compute):
    """cache[key], computed by `compute()` the first time; the oldest entry goes beyond _MEMO_SIZE."""
    return recall(cache, key, compute, _MEMO_SIZE)


def _numbering(sysm: GallopingSystem, band: int | None):
    """The band's coordinates (T11), the system mode number of each coordinate at U = 0 (the band
    first, each part in :func:`zero_wind_order`) and the band's undamped coordinates (Re lambda = 0
    at U = 0); read-only (shared by the searches of one basis)."""
    in_band = np.ones(sysm.size, bool) if band is None else band_coordinates(sysm, band)
    order0 = zero_wind_order(sysm.Lambda)
    order0 = np.concatenate([order0[in_band[order0]], order0[~in_band[order0]]])  # the band first
    number_of = np.empty(sysm.size, int)
    number_of[order0] = np.arange(1, sysm.size + 1)  # coordinate index -> system mode number at U=0
    lam0 = sysm.Lambda
    undamped = (np.abs(lam0.real) <= 1e-12 * np.abs(lam0)) & in_band
    for a in (in_band, number_of, undamped):
        a.flags.writeable = False
    return in_band, number_of, undamped


def _describe(st: _Search, U, lam, V, i, label) -> CriticalSpeed:
    """The result at onset speed U (None: stable in range) from eigenpair i of (lam, V)."""
    sysm, stop = st.sysm, st.limits.stop
    part = sysm.participation(V[:, [i]])[:, 0]
    k = int(np.argmax(part))
    share_x = float(part[sysm.coords.plane == "x"].sum())
    plane = "x" if share_x >= 0.5 else "y"
    f = float(abs(lam[i].imag) / (2 * math.pi))
    rv = float(U / (f * st.limits.width)) if (U is not None and f > 0) else None
    doubtful = rv is not None and rv < st.limits.reduced_velocity_threshold
    n_k = int(sysm.coords.n[k])
    return CriticalSpeed(st.case, U, int(label), n_k, plane, f, rv, stop,
                         bool(doubtful or (U == 0.0)), st.evals, newton_solves=st.newton)


def band_coordinates(sysm: GallopingSystem, n_modes: int) -> np.ndarray:
    """The coordinates of the band of `n_modes` modes a plane (docs/theory.md (T11)), as the FE
    model draws it: in each plane the edge lies midway between the N-th and (N+1)-th zero-wind
    ``|lambda|`` of its modes of positive frequency, and a coordinate (conjugates and real modes
    alike) is in the band when its ``|lambda|`` lies below its plane's edge. Boolean, per coordinate."""
    lam, plane = sysm.Lambda, sysm.coords.plane
    mag = np.abs(lam)
    inside = np.ones(lam.size, bool)
    for p in np.unique(plane):
        on = plane == p
        pos = np.sort(mag[on & (lam.imag > 0)])
        if pos.size > n_modes:
            inside[on] = mag[on] < 0.5 * (pos[n_modes - 1] + pos[n_modes])
    return inside


def _band_growth(st: _Search, lam: np.ndarray, V: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Growth rates the search counts (T11): Re lambda of the eigenvalues dominated by a
    coordinate of the band, ``-|lambda|`` (far below zero, finite for the interpolants) for the
    others; and the mask of the band's eigenvalues (None: no buffer, every one counts)."""
    if st.band is None:
        return lam.real, None
    k = np.argmax(st.sysm.participation(V), axis=0)
    mask = st.in_band[k]
    return np.where(mask, lam.real, -np.abs(lam)), mask


def _galloping_at_rest(st: _Search) -> CriticalSpeed | None:
    """Undamped coordinates at U = 0 gallop at once if the wind drives them: their slopes are
    the eigenvalues of A on the degenerate group. The result at U = 0, or None."""
    sysm, lam0, undamped = st.sysm, st.lam0, st.undamped
    idx = np.flatnonzero(undamped)
    A0 = sysm.first_order
    best = None
    for i in idx:
        grp = idx[np.abs(lam0[idx] - lam0[i]) <= 1e-9 * np.abs(lam0[i])]
        if grp[0] != i:
            continue
        if grp.size == 1:  # an isolated undamped coordinate: its slope is the diagonal of dS/dU
            mu, W = A0[grp, grp], np.ones((1, 1))
        else:
            mu, W = np.linalg.eig(A0[np.ix_(grp, grp)])
        j = int(np.argmax(mu.real))
        if mu[j].real > 1e-14 * np.abs(mu).max() and (best is None or mu[j].real > best[0]):
            best = (mu[j].real, grp[int(np.argmax(np.abs(W[:, j])))])
    if best is None:
        return None
    i = best[1]
    return _describe(st, 0.0, lam0, np.eye(sysm.size), i, st.number_of[i])


def evaluate(st: _Search, U):
    """The search's sample at U: growth rates, their slopes, which branches predict, (lam, V)."""
    return run_steps([evaluate_steps(st, U)])[0]


def evaluate_steps(st: _Search, U):
    """:func:`evaluate` as a generator (its eigenvalue solve a request, :mod:`gallopkit.galloping.batch`)."""
    from gallopkit.galloping.onset import Sample

    sysm, lam0, undamped = st.sysm, st.lam0, st.undamped
    if st.hopf and U == 0.0 and sysm.linear and sysm.J is None:
        # (H4): S(0) = Lambda, no solve; slopes are the diagonal of dS/dU at 0
        n = sysm.size
        band = st.in_band
        return Sample(U, np.where(band, lam0.real, -np.abs(lam0)), np.where(band, np.diagonal(sysm.first_order).real, 0.0),
                      ~undamped & band, (lam0.copy(), np.eye(n, dtype=complex)))
    st.evals += 1
    lam, V, sl = yield from _eig_with_slopes(sysm, U)
    mask = None
    if U == 0.0:  # coordinate order; undamped-at-zero branches fall at first: predict only from damped ones
        p0 = zero_wind_match(sysm, lam, V)
        lam, V, sl = lam[p0], V[:, p0], sl[p0]
        mask = ~undamped
    growth, inside = _band_growth(st, lam, V)
    slope = sl.real
    if inside is not None:
        slope = np.where(inside, slope, 0.0)
        mask = inside if mask is None else mask & inside
    return Sample(U, growth, slope, mask, (lam, V))


def _match(a, b, tracker=track):
    """Branches of sample `a` matched to those of `b` by eigenvector overlap."""
    return np.arange(a.growth.size), tracker(a.state[1], b.state[1])


def _largest_growth(st: _Search, u) -> float:
    st.evals += 1
    if st.band is None:
        return float(np.linalg.eigvals(st.sysm.matrix(u)).real.max())
    lam, V = np.linalg.eig(st.sysm.matrix(u))
    return float(_band_growth(st, lam, V)[0].max())


def refine(st: _Search, lower, upper, start=None):
    """:func:`refine_steps` run at once."""
    return run_steps([refine_steps(st, lower, upper, start)])[0]


def refine_steps(st: _Search, lower, upper, start=None):
    """(H1)-(H5): Newton from the branch that crosses first, confirmed by the eigenvalue
    solve at the onset. With `upper` the bracket of the march, from that branch at its
    upper end; with `upper` None, ahead of the stable sample `lower` (H5), from the
    branch whose tangent predicts the nearest crossing within one march step; with
    `start` = (U, omega, v, j), from that point (the warm start of a buffered search,
    docs/theory.md (T13)), anywhere up to the search's stop, on the branch of v. None
    hands the bracket to Brent's method, or the step to the march."""
    from gallopkit.galloping.onset import hermite_crossing, hermite_hump

    sysm, stop = st.sysm, st.limits.stop
    lo = lower.speed
    if start is not None:
        U0, om0, v0, j = start
        hi, lam_f, V_f, source = stop, None, lower.state[1], lower
    elif upper is None:
        slope, growth = lower.slope, lower.growth
        cand = np.flatnonzero((slope > 0) & (True if lower.predictable is None else lower.predictable))
        if cand.size == 0:
            return None
        ahead = -growth[cand] / slope[cand]
        hi = min(lo + st.max_step, stop)
        fits = ahead <= hi - lo
        if not fits.any():
            return None
        cand, ahead = cand[fits], ahead[fits]
        lam_f, V_f = lower.state
        key = np.lexsort((lam_f.imag[cand] < 0, np.round(ahead / hi, 12)))
        j, U0, source = cand[key[0]], lo + float(ahead[key[0]]), lower
    else:
        hi = upper.speed
        lam_f, V_f = upper.state
        j_l = st.track(V_f, lower.state[1])  # entry j of `upper` continues entry j_l[j] of `lower`
        rising = np.flatnonzero(upper.growth > 0.0)
        # the branch whose Hermite interpolant crosses first (H3); of a conjugate pair, Im >= 0
        cross = hermite_crossing(lo, lower.growth[j_l[rising]], lower.slope[j_l[rising]], hi,
                                 upper.growth[rising], upper.slope[rising])
        ok = np.isfinite(cross)
        if not ok.any():
            return None
        rising, cross = rising[ok], cross[ok]
        key = np.lexsort((lam_f.imag[rising] < 0, np.round(cross / hi, 12)))
        j, U0, source = rising[key[0]], float(cross[key[0]]), upper
    if start is None:
        om0, v0 = float(lam_f[j].imag), V_f[:, j]
    point, k = yield from hopf_steps(sysm, U0, om0, v0, (lo, hi))
    st.newton += k
    if point is None:
        return None
    Uc = point.speed
    lam_c, V_c = yield ("eig", sysm, Uc)
    st.evals += 1
    st.confirmed["eig"] = (Uc, lam_c, V_c, source)  # the labels' solve, whatever the verdict
    scale = float(np.abs(lam_c).max())
    tol = HOPF_GROWTH_TOL * scale
    i_c = int(np.argmin(np.abs(lam_c - 1j * point.frequency)))
    grow_c, inside = _band_growth(st, lam_c, V_c)
    if abs(lam_c[i_c] - 1j * point.frequency) > 1e-8 * scale or grow_c.max() > tol:
        return None
    if inside is not None and not inside[i_c]:  # the crossing is not the band's
        return None
    if start is not None:  # the warm start's branch is the smaller basis's: the same eigenvector
        if st.track(v0[:, None], V_c)[0] != i_c:
            return None
    elif st.track(V_f, V_c)[j] != i_c:  # Newton followed another branch than the one that crossed
        return None
    # (H4) no branch rises above zero between lo and Uc (Hermite, as the march), and the
    # one at zero crosses upward there
    sl_c = sysm.slopes(Uc, lam_c, V_c).real
    if not sl_c[i_c] > 0.0:
        return None
    if inside is not None:
        sl_c = np.where(inside, sl_c, 0.0)
    p_l = st.track(lower.state[1], V_c)
    end = np.minimum(grow_c[p_l], 0.0)
    if hermite_hump(lo, lower.growth, lower.slope, Uc, end, sl_c[p_l]):
        return None
    return Uc


def search_system(limits: SearchLimits, case: str, sysm: GallopingSystem, rtol: float, search_kind: str = "hopf",
                  band: int | None = None, warm=None, keep: dict | None = None) -> CriticalSpeed:
    """:func:`search_system_steps` of one system, run at once (the batch of one point)."""
    return run_steps([search_system_steps(limits, case, sysm, rtol, search_kind, band, warm, keep)])[0]


def search_system_steps(limits: SearchLimits, case: str, sysm: GallopingSystem, rtol: float,
                        search_kind: str = "hopf", band: int | None = None, warm=None, keep: dict | None = None):
    """Critical reference wind speed U_cr(z_e) of `case` (the smallest U > 0 with max Re(eig S) = 0).

    The search of :func:`gallopkit.galloping.onset.search`, with this solver's slopes: from U = 0 it
    steps to the nearest predicted zero crossing of any branch (first-order eigenvalue
    sensitivities, branches followed by eigenvector overlap), never by more than a quarter
    of the search range, halving a step while the cubic Hermite interpolant of a branch
    peaks above zero within it, until max Re changes sign; then Brent's method refines to
    `rtol`. It searches up to ``analysis.wind_speed.stop``. An undamped mode at zero wind
    whose growth rate rises with wind gives 0.

    With `search_kind` 'hopf' the bracket is refined instead by Newton on the bordered Hopf
    system (:func:`hopf_point`, docs/theory.md (H1)-(H3)) and the eigenvalue solve at the
    onset, made for the labels anyway, confirms it (H4); a point that fails is handed to
    Brent's method. With a damping linear in U and no near-defective pair, the solve at
    U = 0 is skipped: S(0) = Lambda, eigenvectors the identity, slopes the diagonal of
    dS/dU (H4). ``evaluations`` counts full eigenvalue solves, ``newton_solves`` the
    bordered linear solves.

    With `band` N, the basis holds buffer modes beyond the band and only the eigenvalues
    dominated by a coordinate of the band (:func:`band_coordinates`) count, at every sample
    (docs/theory.md (T11)).

    `warm` (an :class:`Onset point <gallopkit.galloping.search.OnsetPoint>` of a smaller
    basis of the same structure) first tries Newton from that onset, accepted on the checks
    of (H4) from U = 0 (docs/theory.md (T13)); `keep` (a dict) receives this search's onset
    point under ``"onset"``.
    """
    from gallopkit.galloping.onset import search_steps

    st = _Search(limits, case, sysm, search_kind == "hopf", band)
    stop = limits.stop
    u0 = sysm.search_from
    if not sysm.linear:  # a Reynolds-dependent table: the search starts where the table starts
        g0 = _largest_growth(st, u0)
        if g0 > 0.0:
            raise UnstableAtStart(u0, f"case {case}: ")
        st.undamped = np.zeros_like(st.undamped)
    if st.undamped.any():
        at_rest = _galloping_at_rest(st)
        if at_rest is not None:
            return at_rest

    res, warm_branch = None, None
    if warm is not None and st.hopf and sysm.linear:
        res, warm_branch = yield from warm_start(st, warm)
        if keep is not None:
            keep["warm"] = res is not None
    if res is None:
        res = yield from search_steps(
            lambda U: evaluate_steps(st, U), lambda a, b: _match(a, b, st.track), stop, rtol=rtol, min_step=1e-6 * stop, max_step=st.max_step,
            hump_floor=1e-3 * stop, growth=lambda u: _largest_growth(st, u), starts=(u0,),
            own_refine=(lambda lower, upper: refine_steps(st, lower, upper)) if st.hopf else None)
    if res.speed is None:
        return CriticalSpeed(case, None, None, None, None, None, None, stop, False, st.evals, newton_solves=st.newton)
    Uc = res.speed
    if st.confirmed.get("eig", (None,))[0] == Uc:
        _, lam_c, V_c, _ = st.confirmed["eig"]
    else:
        lam_c, V_c = yield ("eig", sysm, Uc)
        st.evals += 1
    perm = st.track(res.upper.state[1], V_c)  # lam_c[perm[j]] continues entry j of the bracket's upper end
    branch = np.empty(sysm.size, int)
    branch[perm] = res.upper.branch
    i = _least_stable(lam_c, _band_growth(st, lam_c, V_c)[1])
    if warm_branch is not None:  # (T13): the branch the smaller basis carried from U = 0 to its onset
        branch[i] = warm_branch
    if keep is not None:
        keep["onset"] = OnsetPoint(float(Uc), float(lam_c[i].imag), V_c[:, i].copy(), int(branch[i]), sysm)
    return _describe(st, float(Uc), lam_c, V_c, i, st.number_of[branch[i]])


def _least_stable(lam: np.ndarray, mask: np.ndarray | None = None) -> int:
    """Index of the eigenvalue of largest real part (of those in `mask`); in a tie (a conjugate
    pair), the one of positive frequency."""
    re = lam.real if mask is None else np.where(mask, lam.real, -np.inf)
    top = re.max()
    tied = np.flatnonzero(re >= top - 1e-9 * max(abs(top), np.abs(lam).max() * 1e-6))
    pos = tied[lam[tied].imag > 0]
    cand = pos if pos.size else tied
    return int(cand[np.argmax(re[cand])])


@dataclass(frozen=True)
class OnsetPoint:
    """Where a search found the onset: speed U_c [m/s], frequency omega [rad/s], the
    critical eigenvector (coordinates of `system`) and the coordinate whose zero-wind branch
    it continues."""

    speed: float
    frequency: float
    vector: np.ndarray
    coordinate: int
    system: GallopingSystem


def coordinate_map(small: GallopingSystem, big: GallopingSystem) -> np.ndarray | None:
    """Index in `big` of each coordinate of `small` (same plane, conjugate flag and zero-wind
    eigenvalue to 1e-8 of the largest); None when a coordinate has no single counterpart."""
    a, b = small.coords, big.coords
    scale = float(np.abs(big.Lambda).max()) or 1.0
    d = np.abs(small.Lambda[:, None] - big.Lambda[None, :]) / scale
    d[(a.plane[:, None] != b.plane[None, :]) | (a.conjugate[:, None] != b.conjugate[None, :])] = np.inf
    idx = np.argmin(d, axis=1)
    if not (d[np.arange(idx.size), idx] <= 1e-8).all() or np.unique(idx).size != idx.size:
        return None
    return idx


def warm_start(st: _Search, warm: OnsetPoint) -> tuple[Onset | None, int | None]:
    """(T13): Newton on the bordered Hopf system of the larger basis `st.sysm` from the onset
    `warm` of the smaller one (its eigenvector, zero on the buffer coordinates), accepted on
    the checks of (H4) from the sample at U = 0 (no eigenvalue of the band above zero at the
    onset, the same branch, crossing upward, no Hermite hump below it), as the search's own
    first Newton. Returns (the onset, its coordinate in the larger basis), or (None, None):
    the search marches as without it."""
    sysm = st.sysm
    a, b = warm.system, sysm
    key = tuple(_key(x) for x in (a.Lambda, a.coords.plane, a.coords.conjugate, b.Lambda, b.coords.plane,
                                   b.coords.conjugate))
    idx = _memo(_COORDINATE_MAPS, key, lambda: coordinate_map(a, b))
    if idx is None:
        return None, None
    v = np.zeros(sysm.size, complex)
    v[idx] = warm.vector
    lower = yield from evaluate_steps(st, 0.0)  # S(0) = Lambda: no solve, unless the basis has a near-defective pair
    lower.branch = np.arange(sysm.size)
    j = int(idx[warm.coordinate])
    u = yield from refine_steps(st, lower, None, start=(warm.speed, warm.frequency, v, j))
    return (None, None) if u is None else (Onset(float(u), lower, lower), j)
