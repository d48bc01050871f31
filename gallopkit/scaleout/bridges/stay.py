r"""One stay of a bridge: its critical speeds over yaw, its modal damping and Scruton
numbers, and the smallest damper that meets the design (docs/theory.md (S1)-(S3)).

:func:`solve_stay` is the unit of work of a bridge run (one task on a worker). It returns
plain arrays of fixed shapes, so that a stay that fails is recorded with its reason and
the others complete.

The sizing. At the allowed position a (d/L), the study's damper law is given the
coefficients :math:`c_j = f_j c_{opt,1}` of ``design.coefficients``, with
:math:`c_{opt,1} = \sqrt{Tm}/(\pi a)` the Krenk optimum of mode 1 (docs/theory.md (S3), the paper's Eq. 42). A
coefficient meets the design when

- galloping, docs/theory.md (S1): at every yaw and case the critical speed is at least
  ``design.wind_speed`` (a stay stable up to the search limit meets it), and
- Scruton, docs/theory.md (S2): every checked mode (1..``design.scruton_modes`` of each plane a device of
  the damper law acts in) has :math:`S_c = m\zeta/(\rho D^2) \ge` ``design.scruton_min``
  (PTI DC45.1-18; :func:`gallopkit.galloping.criteria.scruton_number`).

The smallest grid coefficient that meets both brackets the answer with its lower
neighbour; the first trial is where the smaller relative margin of the two criteria,
interpolated in :math:`\log c` between them, crosses zero (raised by rtol/2), the second
1 + rtol below the feasible end, then bisection in :math:`\log c` refines it to
``design.coefficients.rtol``
(neither criterion need be monotone in c: beyond the optimum more damping coefficient
damps less; the grid is what finds the first feasible interval). The criterion that fails
just below the answer governs the stay (``both`` when both do). When no grid coefficient
meets the design, the stay says why: the best Scruton number and the best lowest
critical speed over the grid, against their limits.
"""
from __future__ import annotations

import math

import numpy as np

from gallopkit._blas import single_blas_thread
from gallopkit.cable.modes import carry_roots
from gallopkit.galloping.criteria import scruton_number
from gallopkit.cable.modes import optimal_coefficient
from gallopkit.parameters.overrides import with_yaw
from gallopkit.parameters.schema import Params
from gallopkit.scaleout.bridges.spec import Bridge, moved_dampers

__all__ = ["solve_stay", "STAY_VARIABLES", "stay_shapes", "failed_stay", "damped_planes", "checked_mask"]

#: Longest reason kept for a stay [characters].
REASON_LENGTH = 240


def stay_shapes(bridge: Bridge) -> dict:
    """The sizes of a stay's arrays: cases, yaws, coefficients, modes (per plane)."""
    return {"case": len(bridge.cases), "yaw": bridge.yaws.size, "coefficient": bridge.design.coefficients.count,
            "structural_mode": int(bridge.study["analysis"]["n_modes"]), "plane": 2}


#: name -> (dims, dtype, fill) of a stay's arrays (a failed stay is all fill).
STAY_VARIABLES = {
    "critical_wind_speed": (("case", "yaw"), np.float64, math.nan),
    "critical_mode": (("case", "yaw"), np.int32, -1),
    "critical_structural_mode": (("case", "yaw"), np.int32, -1),
    "critical_plane": (("case", "yaw"), "<U1", ""),
    "critical_frequency": (("case", "yaw"), np.float64, math.nan),
    "unstable_at_start": (("case", "yaw"), np.int8, 0),
    "critical_reduced_velocity": (("case", "yaw"), np.float64, math.nan),
    "quasi_steady_doubtful": (("case", "yaw"), np.int8, 0),
    "truncation_doubtful": (("case", "yaw"), np.int8, 0),
    "damping_ratio": (("plane", "structural_mode"), np.float64, math.nan),
    "scruton_number": (("plane", "structural_mode"), np.float64, math.nan),
    "lowest_critical_speed": ((), np.float64, math.nan),
    "governing_yaw": ((), np.float64, math.nan),
    "governing_case": ((), "<U8", ""),
    "meets_design": ((), np.int8, -1),
    "meets_galloping": ((), np.int8, -1),
    "meets_scruton": ((), np.int8, -1),
    "allowed_position": ((), np.float64, math.nan),
    "optimal_coefficient": ((), np.float64, math.nan),
    "sizing_coefficient": (("coefficient",), np.float64, math.nan),
    "sizing_critical_speed": (("coefficient", "yaw"), np.float64, math.nan),
    "sizing_min_scruton": (("coefficient",), np.float64, math.nan),
    "required_coefficient": ((), np.float64, math.nan),
    "sizing_lower_coefficient": ((), np.float64, math.nan),
    "governing_criterion": ((), "<U10", ""),
    "sizing_note": ((), f"<U{REASON_LENGTH}", ""),
    "bisection_steps": ((), np.int32, 0),
    "status": ((), np.int8, 1),
    "failure_reason": ((), f"<U{REASON_LENGTH}", ""),
}


def _clip(text: str) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= REASON_LENGTH else text[: REASON_LENGTH - 3] + "..."


def failed_stay(bridge: Bridge, reason: str) -> dict:
    """The arrays of a stay whose computation failed: every value its fill, `reason` kept."""
    sizes = stay_shapes(bridge)
    out = {n: np.full(tuple(sizes[d] for d in dims), fill, dtype=dt) for n, (dims, dt, fill) in STAY_VARIABLES.items()}
    out["status"] = np.array(1, np.int8)
    out["failure_reason"] = np.array(_clip(reason or "failed"), f"<U{REASON_LENGTH}")
    return out


def _at_yaw(p: Params, yaw: float) -> Params:
    """The stay's study at wind yaw `yaw` [deg] (validated, as every derived study: its wind
    record, :func:`~gallopkit.parameters.overrides.with_yaw`)."""
    return with_yaw(p, float(yaw))


#: Cases whose coordinates do not depend on the wind's direction (1.ii, 1.ii.r and 2.iii keep
#: the plane nearer to across-wind, which turns with the yaw).
_YAW_FREE_CASES = ("full", "1.i", "1.i.r", "2.i", "2.ii")


def _critical(p: Params, case: str, basis=None):
    """The CriticalSpeed of `case` (None: unstable at the start of a Reynolds table); with
    `basis`, the modal basis of the stay's structure built once for every yaw (the same
    numbers as building it again: :func:`gallopkit.galloping.system.assemble` reads nothing else)."""
    return _criticals([(p, case, basis)])[0]


def _criticals(points) -> list:
    """:func:`_critical` of each (study, case, basis) in `points`, their searches in lock step
    (:func:`gallopkit.galloping.critical.critical_wind_speeds`); the first other failure, in
    order, is raised (the stay fails with it)."""
    from gallopkit.galloping.results import UnstableAtStart
    from gallopkit.galloping.critical import critical_wind_speeds

    found = critical_wind_speeds([p for p, _, _ in points], [c for _, c, _ in points],
                                 basis_of=[b for _, _, b in points], errors=True)
    for r in found:
        if isinstance(r, Exception) and not isinstance(r, UnstableAtStart):
            raise r
    return [None if isinstance(r, UnstableAtStart) else r for r in found]


def _grid(st: "_Stay", p: Params) -> list:
    """Every (yaw index, case index, CriticalSpeed or None) of the stay `p`: one batch sharing
    the yaw-free cases' bases (:func:`_bases`)."""
    bases = _bases(p, st.cases)
    keys, points = [], []
    for j, b in enumerate(st.yaws):
        pj = _at_yaw(p, b)
        for c, case in enumerate(st.cases):
            keys.append((j, c))
            points.append((pj, case, bases.get(case)))
    return [(j, c, r) for (j, c), r in zip(keys, _criticals(points))]


def _bases(p: Params, cases) -> dict:
    """The modal basis of each yaw-free case of the stay `p` (exact and asymptotic modes; FE
    modes keep their own path, with the mesh's error estimate)."""

    if p.analysis.modal_method == "fe":
        return {}
    return {c: _BasisCache(p, c) for c in cases if c in _YAW_FREE_CASES}


class _BasisCache:
    """The basis of one case of the stay `p` for each number of modes a plane asked for
    (the band and its buffers), each built once."""

    def __init__(self, p: Params, case: str):
        self.p, self.case, self.bases = p, case, {}

    def __call__(self, n_modes: int):
        from gallopkit.structure.bases import case_basis

        if n_modes not in self.bases:
            self.bases[n_modes] = case_basis(self.p, self.case, n_modes)
        return self.bases[n_modes]


def _damping(p: Params, n_modes: int) -> np.ndarray:
    """zeta[plane, n - 1] of the oscillatory modes n = 1..N of each plane (dominant plane)."""
    from gallopkit.structure.bases import cable_frames

    z = np.full((2, n_modes), np.nan)
    for f in cable_frames(p):
        lam = f.eigenvalue
        for k in range(lam.size):
            n = int(f.n[k])
            if f.oscillatory[k] and 1 <= n <= n_modes:
                z["xy".index(str(f.planes[k])), n - 1] = -lam[k].real / abs(lam[k])
    return z


def damped_planes(dampers: list[dict]) -> list[int]:
    """Planes (0 x, 1 y) a damper law acts in: its principal planes, both for an inclined device."""
    planes = set()
    for d in dampers:
        if d.get("plane") is not None:
            planes.add("xy".index(d["plane"]))
        else:
            a = float(d["direction"])
            planes |= {0} if abs(a) == 90.0 else ({1} if a == 0.0 else {0, 1})
    return sorted(planes) or [1]


def checked_mask(bridge: Bridge) -> np.ndarray:
    """(plane, mode) True where the Scruton limit applies: modes 1..``design.scruton_modes``
    (default every mode) of every plane the damper law acts in (docs/theory.md (S2))."""
    n_modes = int(bridge.study["analysis"]["n_modes"])
    mask = np.zeros((2, n_modes), bool)
    mask[damped_planes(bridge.study.get("dampers") or [{"plane": "y"}]), : bridge.design.scruton_modes or n_modes] = True
    return mask


class _Stay:
    """The evaluations of one stay (module docstring)."""

    def __init__(self, bridge: Bridge, i: int):
        self.b, self.i = bridge, i
        self.yaws = bridge.yaws
        self.cases = bridge.cases
        self.design = bridge.design
        self.template = bridge.study.get("dampers") or []
        self.mask = checked_mask(bridge)
        self.n_modes = int(bridge.study["analysis"]["n_modes"])
        self.rho = float(bridge.study["wind"]["air_density"])

    def scruton(self, p: Params):
        zeta = _damping(p, self.n_modes)
        sc = scruton_number(p.cable.mass_per_length, np.nan_to_num(zeta, nan=0.0), self.rho, p.cable.width)
        sc = np.where(np.isnan(zeta), np.nan, sc)
        return zeta, sc

    def min_scruton(self, sc) -> float:
        """The least Scruton number of the checked modes (:func:`checked_mask`); NaN if none is known."""
        vals = sc[self.mask]
        return float(np.nanmin(vals)) if np.isfinite(vals).any() else math.nan

    def speeds(self, p: Params, order=None, stop_below: float | None = None):
        """Critical speeds [case, yaw] (NaN stable; -inf unstable at the table's start); with
        `stop_below`, return as soon as one lies below it (the rest NaN)."""
        out = np.full((len(self.cases), self.yaws.size), np.nan)
        if stop_below is None:  # every yaw and case: one batch
            for j, c, r in _grid(self, p):
                out[c, j] = -math.inf if r is None else (math.nan if r.speed is None else r.speed)
            return out
        idx = range(self.yaws.size) if order is None else order
        bases = _bases(p, self.cases)
        for j in idx:
            pj = _at_yaw(p, self.yaws[j])
            for c, case in enumerate(self.cases):
                r = _critical(pj, case, bases.get(case))
                out[c, j] = -math.inf if r is None else (math.nan if r.speed is None else r.speed)
                if stop_below is not None and out[c, j] < stop_below:
                    return out
        return out

    def margin(self, lowest_speeds, min_scruton) -> float:
        """The smaller relative margin of (S1) and (S2) at one coefficient (< 0: fails),
        from the lowest critical speed at each yaw (NaN: stable up to the search limit)."""
        stop = float(self.b.study["analysis"]["wind_speed"]["stop"])
        low = float(np.min(np.where(np.isnan(lowest_speeds), stop, lowest_speeds)))
        m = low / self.design.wind_speed - 1.0
        if self.design.scruton_min > 0.0:
            m = min(m, float(min_scruton) / self.design.scruton_min - 1.0)
        return m

    def galloping_ok(self, speeds) -> bool:
        return not bool((speeds < self.design.wind_speed).any())

    def sized(self, a: float, c: float) -> Params:
        return self.b.stay_params(self.i, dampers=moved_dampers(self.template, a, c))


@single_blas_thread  # one limit for the whole stay (its critical speeds nest in it)
def solve_stay(bridge: Bridge, i: int) -> dict:
    """Every array of stay `i` (:data:`STAY_VARIABLES`; module docstring). A stay that
    cannot be computed raises; the bridge run records the reason (:func:`failed_stay`)."""
    with carry_roots():  # the exact roots carried between the points of one stay
        return _solve(bridge, i)


def _solve(bridge: Bridge, i: int) -> dict:
    st = _Stay(bridge, i)
    out = failed_stay(bridge, "")  # every array at its fill, then filled in
    out["failure_reason"] = np.array("", out["failure_reason"].dtype)
    design = bridge.design
    p = bridge.stay_params(i)
    # --- the stay as installed: every case and yaw ---------------------------------------
    for j, c, r in _grid(st, p):
        if r is None:
            out["unstable_at_start"][c, j] = 1
        elif r.speed is not None:
            out["critical_wind_speed"][c, j] = r.speed
            out["critical_mode"][c, j], out["critical_structural_mode"][c, j] = r.system_mode, r.structural_mode
            out["critical_plane"][c, j], out["critical_frequency"][c, j] = r.plane, r.frequency
            out["critical_reduced_velocity"][c, j] = (math.nan if r.reduced_velocity is None
                                                      else r.reduced_velocity)
            out["quasi_steady_doubtful"][c, j] = r.quasi_steady_doubtful
            out["truncation_doubtful"][c, j] = r.truncation_doubtful
    crit = out["critical_wind_speed"]
    eff = np.where(out["unstable_at_start"] == 1, -math.inf, crit)
    if np.isfinite(eff).any() or np.isinf(eff).any():
        c, j = np.unravel_index(int(np.nanargmin(eff)), eff.shape)
        out["lowest_critical_speed"] = np.array(crit[c, j])
        out["governing_yaw"], out["governing_case"] = np.array(st.yaws[j]), np.array(st.cases[c], "<U8")
    zeta, sc = st.scruton(p)
    out["damping_ratio"], out["scruton_number"] = zeta, sc
    gal_ok = st.galloping_ok(eff)
    sc_ok = st.min_scruton(sc) >= design.scruton_min
    out["meets_galloping"], out["meets_scruton"] = np.int8(gal_ok), np.int8(sc_ok)
    out["meets_design"] = np.int8(gal_ok and sc_ok)
    # --- the sizing ------------------------------------------------------------------------
    a = bridge.allowed_position(i)
    out["allowed_position"] = np.array(a)
    if not 0.0 < a < 0.5:
        out["sizing_note"] = np.array(_clip(f"the allowed damper position d/L = {a:.4g} lies outside (0, 0.5) "
                                            "on this stay"), out["sizing_note"].dtype)
        out["governing_criterion"] = np.array("none", "<U10")
        out["status"] = np.int8(0)
        return out
    c1 = optimal_coefficient(p.cable.tension, p.cable.mass_per_length, p.cable.length, a, 1)
    out["optimal_coefficient"] = np.array(c1)
    coefs = design.coefficients.factors() * c1
    out["sizing_coefficient"] = coefs
    grid = []
    for k, cval in enumerate(coefs):
        pk = st.sized(a, cval)
        sp = st.speeds(pk)
        lowest = np.min(np.where(np.isnan(sp), math.inf, sp), axis=0)  # over the cases
        out["sizing_critical_speed"][k] = np.where(np.isposinf(lowest), math.nan, lowest)  # -inf kept
        smin = st.min_scruton(st.scruton(pk)[1])
        out["sizing_min_scruton"][k] = smin
        grid.append((st.galloping_ok(sp), smin >= design.scruton_min, sp))
    feasible = [g and s for g, s, _ in grid]
    if not any(feasible):
        gal_any, sc_any = any(g for g, _, _ in grid), any(s for _, s, _ in grid)
        # the criterion no coefficient meets; 'both' also when each is met, but never together
        out["governing_criterion"] = np.array("galloping" if sc_any and not gal_any else
                                              "scruton" if gal_any and not sc_any else "both", "<U10")
        best_sc = float(np.nanmax(out["sizing_min_scruton"]))
        lows = np.where(np.isnan(out["sizing_critical_speed"]), math.inf, out["sizing_critical_speed"]).min(axis=1)
        kbest = int(np.argmax(lows))
        why = []
        if not sc_any:
            why.append(f"the best Scruton number is {best_sc:.3g} < {design.scruton_min:g}")
        if not gal_any:
            why.append(f"the best lowest critical speed is {lows[kbest]:.4g} m/s < {design.wind_speed:g} m/s "
                       f"(at {design.coefficients.factors()[kbest]:.3g} c_opt,1)")
        if not why:
            why.append("no coefficient meets both at once")
        out["sizing_note"] = np.array(_clip(f"no damper at d/L = {a:.4g} meets the design: " + "; ".join(why)),
                                      out["sizing_note"].dtype)
        out["status"] = np.int8(0)
        return out
    k = feasible.index(True)
    if k == 0:
        out["required_coefficient"] = np.array(coefs[0])
        out["governing_criterion"] = np.array("none", "<U10")
        out["sizing_note"] = np.array(_clip(
            f"met at the grid's smallest coefficient ({design.coefficients.start:g} c_opt,1): a smaller one may "
            "do"), out["sizing_note"].dtype)
        out["status"] = np.int8(0)
        return out
    lo, hi = coefs[k - 1], coefs[k]
    g_lo, s_lo, sp_lo = grid[k - 1]
    order = np.argsort(np.where(np.isnan(sp_lo), math.inf, sp_lo).min(axis=0), kind="stable")
    rtol = design.coefficients.rtol
    # the first trials: where the margin to the design, interpolated in ln c between the grid's
    # two coefficients, crosses zero, and 1 + rtol below it; then bisection in ln c
    m_lo = st.margin(out["sizing_critical_speed"][k - 1], out["sizing_min_scruton"][k - 1])
    m_hi = st.margin(out["sizing_critical_speed"][k], out["sizing_min_scruton"][k])
    guess = lo * (hi / lo) ** (m_lo / (m_lo - m_hi)) * (1.0 + 0.5 * rtol) if m_lo < 0.0 <= m_hi else math.nan
    steps = 0
    while hi / lo > 1.0 + rtol:
        mid = guess if steps == 0 else hi / (1.0 + rtol) if steps == 1 else math.sqrt(lo * hi)
        if not lo < mid < hi:
            mid = math.sqrt(lo * hi)
        pm = st.sized(a, mid)
        s_ok = st.min_scruton(st.scruton(pm)[1]) >= design.scruton_min
        g_ok = st.galloping_ok(st.speeds(pm, order=order, stop_below=design.wind_speed))
        steps += 1
        if g_ok and s_ok:
            hi = mid
        else:
            lo, g_lo, s_lo = mid, g_ok, s_ok
    out["required_coefficient"] = np.array(hi)
    out["sizing_lower_coefficient"] = np.array(lo)
    out["bisection_steps"] = np.array(steps, np.int32)
    out["governing_criterion"] = np.array("both" if not (g_lo or s_lo) else "galloping" if not g_lo else "scruton",
                                          "<U10")
    out["status"] = np.int8(0)
    return out
