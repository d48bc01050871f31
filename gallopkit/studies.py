r"""The computations behind the workbook's notebooks: one function per study.

Each returns an :class:`xarray.Dataset` (dims and units in its docstring) or a
:class:`pandas.DataFrame` table, and the ``*_findings`` functions turn the numbers into
sentences, so that a notebook only loads its parameters, calls these and
:mod:`gallopkit.plotting`, and writes the artefacts (:mod:`gallopkit.artefacts`).

Studies (theory.md sections 5-7; the paper's Figs. 2-5 and what lies beyond them):

- :func:`mode_shapes`: the y-plane complex modes of Fig. 2, asymptotic and exact;
- :func:`critical_speed_table`, :func:`system_modes_table`, :func:`growth_rate_slopes`:
  tables of the eigenvalue datasets of Figs. 3-5;
- :func:`coefficient_sets`: the four cases and the closed-form criteria for several sets of
  aerodynamic coefficients, and :func:`plane_coupling_verdicts`;
- :func:`exact_vs_asymptotic`: damping and critical speed against damper position and
  coefficient by both modal methods;
- :func:`design_map`: critical speed over damper position and coefficient;
- :func:`explore`: one state of the interactive explorer.

The convergence study itself is :func:`gallopkit.fe.convergence_study` (the FE reference);
:func:`convergence_findings` reads it.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from . import aero
from .artefacts import PAPER_CITATION
from .dataset import eigenvalues
from .modes import cable_modes, damper_coefficient, optimal_coefficient
from .params import ParameterError, Params, load_params, params_to_yaml, with_overrides
from .system import CASE_NAMES, closed_form_case2, critical_wind_speed

__all__ = [
    "PAPER_CITATION",
    "PAPER_FIG5",
    "FIG4_CASES",
    "FIG5_CASES",
    "INFERRED_INPUTS",
    "wind_speeds",
    "with_overrides",
    "with_search_limit",
    "mode_shapes",
    "mode_shapes_table",
    "max_growth_rate",
    "critical_speed_table",
    "system_modes_table",
    "growth_rate_slopes",
    "coefficient_set_params",
    "coefficient_sets",
    "coefficient_sets_table",
    "plane_coupling_verdicts",
    "plane_coupling_effects",
    "PARAMS_DIR",
    "convergence_table",
    "design_map_table",
    "exact_vs_asymptotic",
    "design_map",
    "explore",
    "convergence_findings",
    "mode_shapes_findings",
    "eigenvalue_findings",
    "damper_and_coupling_findings",
    "complex_modes_findings",
    "exact_vs_asymptotic_findings",
    "design_map_findings",
]

#: Critical U(z_e) [m/s] the paper reads from its Fig. 5 (Application section).
PAPER_FIG5 = {"1.i": 70.0, "1.ii": 80.0, "1.i.r": 73.0, "1.ii.r": 85.0}
#: The cases of the paper's Fig. 4 and Fig. 5, in the paper's order.
FIG4_CASES = ("1.i", "1.ii", "2.ii", "2.iii")
FIG5_CASES = ("1.i", "1.ii", "1.i.r", "1.ii.r")
#: Inputs the paper does not state, inferred so that its four critical speeds are reproduced
#: (theory.md section 6): parameter key -> (unit, what it is).
INFERRED_INPUTS = {
    "cable.anchorage_height": ("m", "height of the lower anchorage (z = 0) above ground"),
    "wind.air_density": ("kg/m3", "air density"),
}
#: The project's folder of parameter files (params/ beside the package).
PARAMS_DIR = Path(__file__).resolve().parents[1] / "params"
#: The wind-speed step of quick runs (tests) [m/s].
QUICK_WIND_STEP = 2.5

# The paper's words on plane coupling for each coefficient set it names (Application section),
# keyed by (C_d, C_l, C_d', C_l').
_PAPER_COUPLING = {
    (0.95, 0.23, 1.77, -2.43): "detrimental (Fig. 4: 1.i gallops from 70 m/s, 1.ii is stable up to 80 m/s)",
    (0.99, 0.13, -0.96, -1.26): "beneficial",
    (1.07, 0.6, 1.06, -1.39): "beneficial (which reads as a slip, theory.md section 6)",
}


# ---------------------------------------------------------------------------------------
# Parameters
def wind_speeds(params: Params, quick: bool = False) -> np.ndarray:
    """The reference wind speeds U(z_e) [m/s] of a study: ``analysis.wind_speed``, or in a
    quick run the same range with a step of at least ``QUICK_WIND_STEP``."""
    w = params.analysis.wind_speed
    if not quick or w.step >= QUICK_WIND_STEP:
        return w.values()
    n = int(math.ceil((w.stop - w.start) / QUICK_WIND_STEP))
    return np.linspace(w.start, w.stop, n + 1)


def with_search_limit(params: Params, limit: float | None) -> Params:
    """`params` with the wind-speed range (and so the critical-speed search) ending at `limit` [m/s]."""
    if limit is None:
        return params
    if not (isinstance(limit, (int, float)) and math.isfinite(limit) and limit > 0):
        raise ParameterError(f"search_limit = {limit!r}: must be a wind speed > 0 [m/s]")
    return with_overrides(params, {"analysis.wind_speed": {"start": 0.0, "stop": float(limit),
                                                           "step": float(limit) / 100.0}})


def _damper_plane(params: Params) -> str:
    if not params.dampers:
        raise ParameterError("dampers is empty: this study needs a damper (e.g. the paper's, params/paper.yaml)")
    return params.dampers[0].plane


def _with_damper(params: Params, position: float | None = None, coefficient=None) -> Params:
    """`params` with the first damper moved to d/L = `position` and/or given `coefficient`."""
    plane = _damper_plane(params)
    idx = [d.plane for d in params.dampers].index(plane)
    over = {}
    if position is not None:
        over[f"dampers.{idx}.position"] = float(position)
    if coefficient is not None:
        over[f"dampers.{idx}.coefficient"] = coefficient if coefficient == "optimal" else float(coefficient)
    return with_overrides(params, over)


def _speed(cs) -> float:
    return math.nan if cs.speed is None else float(cs.speed)


# ---------------------------------------------------------------------------------------
# Fig. 2: complex mode shapes
def mode_shapes(params: Params, modes: Sequence[int] = (1, 2), methods: Sequence[str] = ("asymptotic", "exact"),
                n_points: int = 401) -> xr.Dataset:
    r"""The complex mode shapes of the damper's plane, unity at the damper (Eqs. 4-5, Fig. 2).

    Parameters
    ----------
    params : Params
        Needs a damper (its plane and position, 'optimal' resolved by Eq. 42).
    modes : sequence of int
        Oscillatory mode numbers n >= 1.
    methods : sequence of str
        'asymptotic' (Eq. 13, as the paper) and/or 'exact' (the frequency equation).
    n_points : int
        Stations along the cable (the damper's station is added).

    Returns
    -------
    xarray.Dataset
        dims (modal_method, mode, z): ``shape`` (complex) [-]; dims (modal_method, mode):
        ``wavenumber`` :math:`\beta L` (complex), ``eigenvalue`` [s-1] (complex),
        ``frequency`` [Hz], ``damping_ratio`` [-] and ``jump_residual``, the relative
        residual of the jump condition Eq. (3),
        :math:`|\cot\beta d + \cot\beta(L-d) + i\eta|/\eta` (0 for the exact modes).
        coords ``z`` [m] and ``z_over_L``.
    """
    modes = tuple(int(n) for n in modes)
    if not modes or min(modes) < 1:
        raise ValueError(f"modes = {modes!r}: allowed are mode numbers >= 1")
    if n_points < 3:
        raise ValueError(f"n_points = {n_points}: allowed is >= 3")
    plane = _damper_plane(params)
    damper = params.damper(plane)
    L = params.cable.length
    z = np.union1d(np.linspace(0.0, L, n_points), [damper.position * L])
    nm, nn = len(methods), len(modes)
    shape = np.empty((nm, nn, z.size), complex)
    theta = np.empty((nm, nn), complex)
    lam = np.empty((nm, nn), complex)
    freq = np.empty((nm, nn))
    zeta = np.empty((nm, nn))
    resid = np.empty((nm, nn))
    eta = None
    for i, meth in enumerate(methods):
        b = cable_modes(params, plane, n_modes=max(modes), method=meth)
        eta = b.eta
        sel = [int(np.flatnonzero(b.n == n)[0]) for n in modes]
        shape[i] = b.shape(z)[:, sel].T
        theta[i] = b.theta[sel]
        lam[i] = b.eigenvalue[sel]
        freq[i] = b.frequency[sel]
        zeta[i] = b.damping_ratio[sel]
        a = damper.position
        th = theta[i]
        resid[i] = np.abs(1.0 / np.tan(th * a) + 1.0 / np.tan(th * (1.0 - a)) + 1j * eta) / eta
    c = damper_coefficient(params, damper)
    return xr.Dataset(
        {
            "shape": (("modal_method", "mode", "z"), shape, {"units": "1", "long_name": "mode shape, unity at the damper"}),
            "wavenumber": (("modal_method", "mode"), theta, {"units": "1", "long_name": "beta L"}),
            "eigenvalue": (("modal_method", "mode"), lam, {"units": "s-1", "long_name": "modal eigenvalue lambda"}),
            "frequency": (("modal_method", "mode"), freq, {"units": "Hz", "long_name": "damped frequency"}),
            "damping_ratio": (("modal_method", "mode"), zeta, {"units": "1", "long_name": "modal damping ratio"}),
            "jump_residual": (("modal_method", "mode"), resid,
                              {"units": "1", "long_name": "relative residual of the jump condition, Eq. (3)"}),
        },
        coords={
            "modal_method": ("modal_method", np.array(methods, dtype=str)),
            "mode": ("mode", np.array(modes, dtype=np.int32), {"long_name": "mode number n"}),
            "z": ("z", z, {"units": "m", "long_name": "position along the cable"}),
            "z_over_L": ("z", z / L, {"units": "1"}),
        },
        attrs={"plane": plane, "damper_position": damper.position, "damper_coefficient": c, "eta": eta,
               "tuned_mode": damper.tuned_mode, "params": params_to_yaml(params)},
    )


def mode_shapes_table(ds: xr.Dataset):
    """One row per (method, mode) of :func:`mode_shapes`: wave number, frequency, damping,
    largest real and imaginary parts and the jump-condition residual."""
    import pandas as pd

    rows = []
    for meth in ds.modal_method.values:
        for n in ds.mode.values:
            s = ds.shape.sel({"modal_method": meth, "mode": n}).values
            k_re, k_im = int(np.argmax(np.abs(s.real))), int(np.argmax(np.abs(s.imag)))
            th = complex(ds.wavenumber.sel({"modal_method": meth, "mode": n}))
            rows.append({
                "modal_method": str(meth), "mode": int(n),
                "beta_L_real": th.real, "beta_L_imag": th.imag,
                "frequency_hz": float(ds.frequency.sel({"modal_method": meth, "mode": n})),
                "damping_ratio": float(ds.damping_ratio.sel({"modal_method": meth, "mode": n})),
                "max_abs_real_part": float(abs(s.real[k_re])), "z_over_L_of_max_real": float(ds.z_over_L[k_re]),
                "max_abs_imag_part": float(abs(s.imag[k_im])), "z_over_L_of_max_imag": float(ds.z_over_L[k_im]),
                "jump_condition_residual": float(ds.jump_residual.sel({"modal_method": meth, "mode": n})),
            })
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------------------
# Figs. 3-5: tables of the eigenvalue datasets
def max_growth_rate(ds: xr.Dataset) -> xr.DataArray:
    """Largest real part of the system eigenvalues [s-1], dims (wind_speed, case)."""
    out = ds.growth_rate.max("mode")
    out.attrs = {"units": "s-1", "long_name": "max real part of the system eigenvalues"}
    return out


def critical_speed_table(ds: xr.Dataset, reference: Mapping[str, float] | None = None):
    """Critical speeds of an eigenvalue dataset against the paper's (default its Fig. 5).

    Columns: case, name, critical_wind_speed [m/s] (NaN: stable in the searched range),
    paper [m/s], difference_percent, system_mode, structural_mode, plane, frequency_hz,
    reduced_velocity, quasi_steady_doubtful, searched_up_to [m/s].
    """
    import pandas as pd

    reference = PAPER_FIG5 if reference is None else reference
    thresh = _recorded_params(ds)["analysis"]["reduced_velocity_threshold"]
    rows = []
    for c in ds.case.values:
        c = str(c)
        u = float(ds.critical_wind_speed.sel(case=c))
        ref = reference.get(c)
        rv = float(ds.critical_reduced_velocity.sel(case=c))
        rows.append({
            "case": c, "name": CASE_NAMES.get(c, c), "critical_wind_speed": u,
            "paper": np.nan if ref is None else float(ref),
            "difference_percent": np.nan if (ref is None or not math.isfinite(u)) else 100.0 * (u - ref) / ref,
            "system_mode": int(ds.critical_mode.sel(case=c)),
            "structural_mode": int(ds.critical_structural_mode.sel(case=c)),
            "plane": str(ds.critical_plane.sel(case=c).values),
            "frequency_hz": float(ds.critical_frequency.sel(case=c)),
            "reduced_velocity": rv,
            "quasi_steady_doubtful": bool(u == 0.0 or (math.isfinite(rv) and rv < thresh)),
            "searched_up_to": float(ds.attrs["search_limit_m_s"]),
        })
    return pd.DataFrame(rows)


def _recorded_params(ds: xr.Dataset) -> dict:
    """The parameters recorded in a dataset's attrs (as written by params_to_yaml)."""
    from .params import _yaml_load

    return _yaml_load(ds.attrs["params"])  # YAML 1.2, as it was written


def system_modes_table(ds: xr.Dataset, case: str, n_system_modes: int = 20):
    """The first `n_system_modes` system modes of `case` (Fig. 3): plane and structural mode at
    zero wind, frequency and damping at zero wind, largest growth rate over the wind speeds
    U(z_e) > 0 and where it occurs, and whether the mode is unstable anywhere in the range
    (a mode undamped at zero wind has growth rate 0 there, which is not instability)."""
    import pandas as pd

    g = ds.sel(case=case)
    U = g.wind_speed.values
    n_avail = int(np.isfinite(g.growth_rate.isel(wind_speed=0)).sum())
    windy = U > 0
    if not windy.any():
        raise ValueError("the dataset has no wind speed > 0")
    rows = []
    for m in g.mode.values[: min(n_system_modes, n_avail)]:
        gm = g.sel(mode=m)
        gr = np.where(windy, gm.growth_rate.values, -np.inf)
        k = int(np.argmax(gr))
        rows.append({
            "system_mode": int(m), "plane_at_zero_wind": str(gm.dominant_plane.values[0]),
            "structural_mode_at_zero_wind": int(gm.structural_mode.values[0]),
            "frequency_hz_at_zero_wind": float(gm.frequency.values[0]),
            "damping_ratio_at_zero_wind": float(gm.damping_ratio.values[0]),
            "max_growth_rate": float(gr[k]), "wind_speed_of_max": float(U[k]),
            "growth_rate_at_top_of_range": float(gr[-1]),
            "unstable_in_range": bool(gr[k] > 0.0),
        })
    return pd.DataFrame(rows)


def growth_rate_slopes(params: Params, ds: xr.Dataset, cases: Sequence[str] = ("2.ii", "2.iii")):
    """Slopes d(max Re lambda)/dU(z_e) of the cases without a damper [s-1 per m s-1]: the
    least-squares line through the origin of the eigenvalue analysis, its largest relative
    deviation from that line, and the closed forms of Eqs. (32)-(39)
    (:func:`gallopkit.system.closed_form_case2`, largest over the modes)."""
    import pandas as pd

    mg = max_growth_rate(ds)
    cf = closed_form_case2(params)
    rows = []
    for c in cases:
        g = mg.sel(case=c).values
        U = ds.wind_speed.values
        slope = float((U * g).sum() / (U * U).sum())
        dev = float(np.max(np.abs(g - slope * U)) / max(np.max(np.abs(slope * U)), 1e-300))
        closed = float(np.max(cf["slope_2ii" if c == "2.ii" else "slope_2iii"]))
        rows.append({"case": c, "name": CASE_NAMES.get(c, c), "slope_eigenvalues": slope,
                     "max_relative_deviation_from_line": dev, "slope_closed_form": closed,
                     "relative_difference": (slope - closed) / closed})
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------------------
# Aerodynamic coefficient sets
def coefficient_set_params(params: Params, files, base_dir=None) -> dict[str, Params]:
    """`params` with the aerodynamics of each file (the cable and the rest kept), keyed by label.

    Parameters
    ----------
    params : Params
    files : mapping of label to path, or sequence of paths
        Parameter files whose ``aerodynamics`` are taken. Without labels, a file's label is
        its ``aerodynamics.source`` up to the first comma (the file name added if two agree).
    base_dir : str or Path or sequence of them, optional
        Folder(s) of relative paths, tried in order (e.g. the folder of the study's parameter
        file, then :data:`PARAMS_DIR`).
    """
    items = list(files.items()) if isinstance(files, Mapping) else [(None, f) for f in files]
    if base_dir is None:
        bases = []
    elif isinstance(base_dir, (str, Path)):
        bases = [Path(base_dir)]
    else:
        bases = [Path(b) for b in base_dir]
    out: dict[str, Params] = {}
    for label, f in items:
        path = Path(f)
        if not path.is_absolute():
            for b in bases:
                if (b / path).exists():
                    path = b / path
                    break
        aero_params = load_params(path).aerodynamics
        if label is None:
            label = aero_params.source.split(",")[0].strip() or path.stem
            if label in out:
                label = f"{label} ({path.stem})"
        out[str(label)] = params.model_copy(update={"aerodynamics": aero_params})
    if not out:
        raise ParameterError("coefficient_files is empty: give at least one parameter file")
    return out


def coefficient_sets(sets: Mapping[str, Params], cases: Sequence[str] = FIG5_CASES,
                     search_limit: float | None = None) -> xr.Dataset:
    r"""The critical speeds of `cases` and the closed-form criteria for each coefficient set.

    Parameters
    ----------
    sets : mapping of label to Params
        E.g. from :func:`coefficient_set_params`.
    cases : sequence of str
        Cases with a damper (critical speeds).
    search_limit : float, optional
        Search the critical speeds up to this U(z_e) [m/s] (default ``analysis.wind_speed.stop``).

    Returns
    -------
    xarray.Dataset
        dims (coefficient_set, case): ``critical_wind_speed`` [m s-1] (NaN: stable up to
        the limit), ``critical_structural_mode``, ``critical_plane``; dims
        (coefficient_set,): the coefficients, ``source``, ``den_hartog`` :math:`C_d + C_l'`
        (Eq. 40), ``coupled_2dof`` :math:`C_{a,xy}` (Eq. 37) and its 1DOF equivalent
        ``coupled_2dof_half`` = :math:`C_{a,xy}/2` (a diagonal :math:`C_{a0}` gives
        :math:`C_{a,xy} = 2C_{yy}`), and the growth-rate slopes without a damper
        ``slope_2ii``, ``slope_2iii`` [s-1 per m s-1] (Eqs. 32-39, mode 1), and the words
        ``coupling_without_damper``, ``coupling_with_damper`` and sentence ``verdict`` of
        :func:`plane_coupling_effects`.
    """
    labels = list(sets)
    cases = tuple(cases)
    nS, nC = len(labels), len(cases)
    speed = np.full((nS, nC), np.nan)
    smode = np.full((nS, nC), -1, np.int32)
    plane = np.full((nS, nC), "", object)
    coef = {k: np.empty(nS) for k in ("drag", "lift", "drag_slope", "lift_slope", "den_hartog", "coupled_2dof",
                                     "slope_2ii", "slope_2iii")}
    sources, limits = [], []
    for i, lab in enumerate(labels):
        p = with_search_limit(sets[lab], search_limit)
        limits.append(float(p.analysis.wind_speed.stop))
        a = p.aerodynamics
        for k in ("drag", "lift", "drag_slope", "lift_slope"):
            coef[k][i] = getattr(a, k)
        C = aero.damping_coefficient_matrix(a.drag, a.lift, a.drag_slope, a.lift_slope, p.wind.angle)
        coef["den_hartog"][i] = float(aero.den_hartog(a.drag, a.lift_slope))
        coef["coupled_2dof"][i] = float(aero.coupled_2dof(C))
        cf = closed_form_case2(p, 1)
        coef["slope_2ii"][i] = float(cf["slope_2ii"][0])
        coef["slope_2iii"][i] = float(cf["slope_2iii"][0])
        sources.append(a.source)
        for j, c in enumerate(cases):
            cs = critical_wind_speed(p, c)
            speed[i, j] = _speed(cs)
            if cs.speed is not None:
                smode[i, j], plane[i, j] = cs.structural_mode, cs.plane
    ds = xr.Dataset(
        {
            "critical_wind_speed": (("coefficient_set", "case"), speed,
                                    {"units": "m s-1", "long_name": "critical U_cr(z_e)"}),
            "critical_structural_mode": (("coefficient_set", "case"), smode,
                                         {"units": "1", "flag_values": -1, "flag_meanings": "stable_in_range"}),
            "critical_plane": (("coefficient_set", "case"), plane.astype(str)),
            "source": ("coefficient_set", np.array(sources, dtype=str)),
            "drag": ("coefficient_set", coef["drag"], {"long_name": "C_d"}),
            "lift": ("coefficient_set", coef["lift"], {"long_name": "C_l"}),
            "drag_slope": ("coefficient_set", coef["drag_slope"], {"units": "rad-1", "long_name": "C_d'"}),
            "lift_slope": ("coefficient_set", coef["lift_slope"], {"units": "rad-1", "long_name": "C_l'"}),
            "den_hartog": ("coefficient_set", coef["den_hartog"],
                           {"long_name": "Den Hartog C_d + C_l', Eq. (40); < 0 gallops"}),
            "coupled_2dof": ("coefficient_set", coef["coupled_2dof"],
                             {"long_name": "2DOF C_a,xy, Eq. (37); < 0 gallops"}),
            "coupled_2dof_half": ("coefficient_set", coef["coupled_2dof"] / 2.0,
                                  {"long_name": "C_a,xy / 2, comparable with C_d + C_l'"}),
            "slope_2ii": ("coefficient_set", coef["slope_2ii"],
                          {"units": "s-1 (m s-1)-1", "long_name": "growth-rate slope, case 2.ii, mode 1"}),
            "slope_2iii": ("coefficient_set", coef["slope_2iii"],
                           {"units": "s-1 (m s-1)-1", "long_name": "growth-rate slope, case 2.iii, mode 1"}),
            "search_limit": ("coefficient_set", np.array(limits), {"units": "m s-1"}),
        },
        coords={"coefficient_set": ("coefficient_set", np.array(labels, dtype=str)),
                "case": ("case", np.array(cases, dtype=str))},
    )
    effects = plane_coupling_effects(ds)
    ds["coupling_without_damper"] = ("coefficient_set", np.array([e["without_damper"] for e in effects], dtype=str),
                                     {"long_name": "plane coupling without a damper (2.ii against 2.iii)"})
    ds["coupling_with_damper"] = ("coefficient_set", np.array([e["with_damper"] for e in effects], dtype=str),
                                  {"long_name": "plane coupling with the damper (1.i against 1.ii)"})
    ds["verdict"] = ("coefficient_set", np.array([e["sentence"] for e in effects], dtype=str))
    return ds


def coefficient_sets_table(ds: xr.Dataset):
    """One row per coefficient set of :func:`coefficient_sets`: the coefficients, the criteria,
    the slopes without a damper, the critical speed of each case and the verdict."""
    import pandas as pd

    rows = []
    for lab in ds.coefficient_set.values:
        s = ds.sel(coefficient_set=lab)
        row = {"coefficient_set": str(lab), "source": str(s.source.values)}
        for k in ("drag", "lift", "drag_slope", "lift_slope", "den_hartog", "coupled_2dof", "coupled_2dof_half",
                  "slope_2ii", "slope_2iii", "search_limit"):
            row[k] = float(s[k])
        for c in ds.case.values:
            row[f"critical_wind_speed_{c}"] = float(s.critical_wind_speed.sel(case=c))
        row["coupling_without_damper"] = str(s.coupling_without_damper.values)
        row["coupling_with_damper"] = str(s.coupling_with_damper.values)
        row["verdict"] = str(s.verdict.values)
        rows.append(row)
    return pd.DataFrame(rows)


def _effect(ratio: float) -> str:
    """Words for a stability ratio coupled/uncoupled (> 1: coupling raises the critical speed)."""
    change = ratio - 1.0
    word = "helps" if change > 0 else "hurts"
    if abs(change) < 0.05:
        word = f"{word} slightly"
    return word


def plane_coupling_effects(ds: xr.Dataset) -> list[dict]:
    """Does plane coupling help or hurt, for each coefficient set, decided by the numbers.

    Two comparisons, both read as the ratio of the coupled to the uncoupled critical speed
    (> 1: coupling helps): without a damper, the inverse ratio of the growth-rate slopes of
    cases 2.ii and 2.iii (the critical speed for a given inherent damping is inversely
    proportional to the slope; equivalently :math:`(C_d + C_l')/(C_{a,xy}/2)`); with the
    damper, U_cr(1.i)/U_cr(1.ii) when both are found.

    Returns
    -------
    list of dict, one per set
        ``without_damper`` and ``with_damper``: 'helps', 'helps slightly', 'hurts',
        'hurts slightly', or '' when undecided; ``sentence``: the reasoning with the numbers.
    """
    out = []
    for lab in ds.coefficient_set.values:
        s = ds.sel(coefficient_set=lab)
        dh, half = float(s.den_hartog), float(s.coupled_2dof_half)
        s2, s3 = float(s.slope_2ii), float(s.slope_2iii)
        without, with_ = "", ""
        if s3 > 0 and s2 > 0:
            r0 = s3 / s2
            without = _effect(r0)
            first = (f"without a damper the growth-rate slope of the coupled 2DOF system (2.ii) is {s2 / s3:.2f} "
                     f"times that of the 1DOF one (2.iii), with C_a,xy/2 = {half:.3f} against C_d + C_l' = {dh:.3f}, "
                     f"so plane coupling {without} ({100 * (r0 - 1):+.0f} % in critical speed for a given inherent "
                     "damping)")
        elif s3 <= 0 < s2:
            without = "hurts"
            first = (f"without a damper only the coupled 2DOF system gallops (C_a,xy = {2 * half:.3f} < 0, "
                     f"C_d + C_l' = {dh:.3f} >= 0): plane coupling hurts")
        elif s2 <= 0 < s3:
            without = "helps"
            first = (f"without a damper only the 1DOF system gallops (C_d + C_l' = {dh:.3f} < 0, "
                     f"C_a,xy = {2 * half:.3f} >= 0): plane coupling helps")
        else:
            first = "without a damper neither the 1DOF nor the 2DOF system gallops"
        parts = [first]
        cases = list(ds.case.values)
        if "1.i" in cases and "1.ii" in cases:
            u1, u2 = float(s.critical_wind_speed.sel(case="1.i")), float(s.critical_wind_speed.sel(case="1.ii"))
            lim = float(s.search_limit)
            if math.isfinite(u1) and math.isfinite(u2):
                r1 = u1 / u2
                with_ = _effect(r1)
                parts.append(f"with the damper U_cr = {u1:.1f} m/s coupled (1.i) against {u2:.1f} m/s uncoupled "
                             f"(1.ii), so plane coupling {with_} ({100 * (r1 - 1):+.1f} %)")
            elif math.isfinite(u1):
                with_ = "hurts"
                parts.append(f"with the damper the coupled system gallops at {u1:.1f} m/s (1.i) while the "
                             f"uncoupled one is stable up to {lim:.0f} m/s (1.ii): plane coupling hurts")
            elif math.isfinite(u2):
                with_ = "helps"
                parts.append(f"with the damper the uncoupled system gallops at {u2:.1f} m/s (1.ii) while the "
                             f"coupled one is stable up to {lim:.0f} m/s (1.i): plane coupling helps")
            else:
                parts.append(f"with the damper neither 1.i nor 1.ii gallops up to {lim:.0f} m/s")
        key = tuple(round(float(getattr(s, k)), 6) for k in ("drag", "lift", "drag_slope", "lift_slope"))
        paper = _PAPER_COUPLING.get(key)
        sentence = f"{lab}: " + "; ".join(parts) + "."
        if paper is not None:
            sentence += f" The paper calls plane coupling {paper} for this set."
        out.append({"without_damper": without, "with_damper": with_, "sentence": sentence})
    return out


def plane_coupling_verdicts(ds: xr.Dataset) -> list[str]:
    """The sentences of :func:`plane_coupling_effects`, one per coefficient set."""
    return [e["sentence"] for e in plane_coupling_effects(ds)]


# ---------------------------------------------------------------------------------------
# Beyond the paper: exact against asymptotic modes
def exact_vs_asymptotic(params: Params, positions: Sequence[float], coefficient_ratios: Sequence[float],
                        cases: Sequence[str] = ("1.i", "1.ii"), modes: Sequence[int] = (1, 2),
                        methods: Sequence[str] = ("asymptotic", "exact"), n_modes: int | None = None,
                        search_limit: float | None = None) -> xr.Dataset:
    r"""Damping ratios and critical speeds by both modal methods, against the damper position
    (damper optimal for its tuned mode at each position, Eq. 42) and against the damper
    coefficient (at the parameters' position, as a multiple of the optimum).

    Parameters
    ----------
    params : Params
        Needs a damper.
    positions : sequence of float
        Damper positions d/L in (0, 1); the parameters' own position is added.
    coefficient_ratios : sequence of float
        :math:`c/c_{opt}` > 0, :math:`c_{opt}` the optimum of Eq. (42) at the parameters' position.
    cases : sequence of str
        Cases of the critical speeds.
    modes : sequence of int
        Modes of the damping ratios.
    n_modes : int, optional
        Modes a plane of the galloping analysis (default ``analysis.n_modes``).
    search_limit : float, optional
        Upper end of the critical-speed search [m/s].

    Returns
    -------
    xarray.Dataset
        dims (modal_method, position, mode): ``damping_ratio_vs_position``; (modal_method,
        coefficient_ratio, mode): ``damping_ratio_vs_coefficient``; (modal_method, position, case):
        ``critical_wind_speed_vs_position`` [m s-1] and ``critical_mode_vs_position``
        (dominant structural mode at onset); (modal_method, coefficient_ratio, case):
        ``critical_wind_speed_vs_coefficient``, ``critical_mode_vs_coefficient``.
        NaN / -1: stable up to the search limit.
    """
    params = with_search_limit(params, search_limit)
    plane = _damper_plane(params)
    d0 = params.damper(plane)
    c = params.cable
    positions = np.asarray(positions, float)
    ratios = np.asarray(coefficient_ratios, float)
    if positions.size == 0 or ((positions <= 0) | (positions >= 1)).any():
        raise ValueError(f"positions = {positions}: allowed are d/L strictly between 0 and 1")
    if ratios.size == 0 or (ratios <= 0).any():
        raise ValueError(f"coefficient_ratios = {ratios}: allowed are c/c_opt > 0")
    positions = np.union1d(positions, [d0.position])
    ratios = np.union1d(ratios, [1.0])
    methods, cases, modes = tuple(methods), tuple(cases), tuple(int(n) for n in modes)
    c_opt = optimal_coefficient(c.tension, c.mass_per_length, c.length, d0.position, d0.tuned_mode)
    nM = len(methods)
    zp = np.empty((nM, positions.size, len(modes)))
    zc = np.empty((nM, ratios.size, len(modes)))
    up = np.full((nM, positions.size, len(cases)), np.nan)
    uc = np.full((nM, ratios.size, len(cases)), np.nan)
    mp = np.full(up.shape, -1, np.int32)
    mc = np.full(uc.shape, -1, np.int32)

    def fill(p, i, k, z_out, u_out, m_out):
        meth = methods[i]
        b = cable_modes(p, plane, n_modes=max(modes), method=meth)
        for j, n in enumerate(modes):
            z_out[i, k, j] = b.damping_ratio[int(np.flatnonzero(b.n == n)[0])]
        for j, case in enumerate(cases):
            cs = critical_wind_speed(p, case, n_modes=n_modes, method=meth)
            u_out[i, k, j] = _speed(cs)
            if cs.speed is not None:
                m_out[i, k, j] = cs.structural_mode

    for k, a in enumerate(positions):
        p = _with_damper(params, position=a, coefficient="optimal")
        for i in range(nM):
            fill(p, i, k, zp, up, mp)
    for k, r in enumerate(ratios):
        p = _with_damper(params, coefficient=r * c_opt)
        for i in range(nM):
            fill(p, i, k, zc, uc, mc)
    flag = {"flag_values": -1, "flag_meanings": "stable_in_range"}
    return xr.Dataset(
        {
            "damping_ratio_vs_position": (("modal_method", "position", "mode"), zp,
                                          {"units": "1", "long_name": "modal damping ratio, damper optimal at each d/L"}),
            "damping_ratio_vs_coefficient": (("modal_method", "coefficient_ratio", "mode"), zc,
                                             {"units": "1", "long_name": "modal damping ratio"}),
            "critical_wind_speed_vs_position": (("modal_method", "position", "case"), up,
                                                {"units": "m s-1", "long_name": "critical U_cr(z_e)"}),
            "critical_mode_vs_position": (("modal_method", "position", "case"), mp,
                                          {"units": "1", "long_name": "dominant structural mode at onset", **flag}),
            "critical_wind_speed_vs_coefficient": (("modal_method", "coefficient_ratio", "case"), uc,
                                                   {"units": "m s-1", "long_name": "critical U_cr(z_e)"}),
            "critical_mode_vs_coefficient": (("modal_method", "coefficient_ratio", "case"), mc,
                                             {"units": "1", "long_name": "dominant structural mode at onset", **flag}),
        },
        coords={
            "modal_method": ("modal_method", np.array(methods, dtype=str)),
            "position": ("position", positions, {"units": "1", "long_name": "damper position d/L"}),
            "coefficient_ratio": ("coefficient_ratio", ratios,
                                  {"units": "1", "long_name": "damper coefficient c / c_opt (Eq. 42)"}),
            "mode": ("mode", np.array(modes, np.int32)),
            "case": ("case", np.array(cases, dtype=str)),
        },
        attrs={"reference_position": d0.position, "optimal_coefficient": c_opt, "tuned_mode": d0.tuned_mode,
               "n_modes": params.analysis.n_modes if n_modes is None else n_modes,
               "search_limit_m_s": float(params.analysis.wind_speed.stop)},
    )


# ---------------------------------------------------------------------------------------
# Beyond the paper: damper design map
def design_map(params: Params, positions: Sequence[float], coefficients: Sequence[float], case: str = "1.i",
               methods: Sequence[str] | None = None, search_limit: float | None = None) -> xr.Dataset:
    """Critical speed of `case` over damper position d/L and coefficient c.

    Parameters
    ----------
    params : Params
        Needs a damper (its plane and tuned mode are kept).
    positions : sequence of float
        d/L in (0, 1); the parameters' own position is added.
    coefficients : sequence of float
        c [N s/m] > 0; the parameters' own coefficient is added.
    methods : sequence of str, optional
        Modal methods (default the parameters' ``analysis.modal_method``).
    search_limit : float, optional
        Upper end of the critical-speed search [m/s].

    Returns
    -------
    xarray.Dataset
        dims (modal_method, position, coefficient): ``critical_wind_speed`` [m s-1] (NaN: stable
        up to the limit), ``critical_structural_mode`` (-1: stable); dims (position,):
        ``optimal_coefficient`` [N s/m] (Eq. 42 for the tuned mode); dims (modal_method,
        position): ``best_coefficient`` on the grid and ``best_critical_wind_speed``.
    """
    params = with_search_limit(params, search_limit)
    methods = (params.analysis.modal_method,) if methods is None else tuple(methods)
    positions = np.asarray(positions, float)
    coefficients = np.asarray(coefficients, float)
    if positions.size == 0 or ((positions <= 0) | (positions >= 1)).any():
        raise ValueError(f"positions = {positions}: allowed are d/L strictly between 0 and 1")
    if coefficients.size == 0 or (coefficients <= 0).any():
        raise ValueError(f"coefficients = {coefficients}: allowed are c > 0 [N s/m]")
    d0 = params.damper(_damper_plane(params))
    positions = np.union1d(positions, [d0.position])
    coefficients = np.union1d(coefficients, [damper_coefficient(params, d0)])
    cab = params.cable
    lim = float(params.analysis.wind_speed.stop)
    U = np.full((len(methods), positions.size, coefficients.size), np.nan)
    M = np.full(U.shape, -1, np.int32)
    T = np.zeros(U.shape, bool)
    for k, a in enumerate(positions):
        for j, cc in enumerate(coefficients):
            p = _with_damper(params, position=a, coefficient=cc)
            for i, meth in enumerate(methods):
                cs = critical_wind_speed(p, case, method=meth)
                U[i, k, j] = _speed(cs)
                T[i, k, j] = cs.truncation_doubtful
                if cs.speed is not None:
                    M[i, k, j] = cs.structural_mode
    c_opt = np.array([optimal_coefficient(cab.tension, cab.mass_per_length, cab.length, a, d0.tuned_mode)
                      for a in positions])
    score = np.where(np.isnan(U), np.inf, U)  # stable in range beats any critical speed
    best = np.argmax(score, axis=2)
    best_c = coefficients[best]
    best_u = np.take_along_axis(U, best[..., None], axis=2)[..., 0]
    return xr.Dataset(
        {
            "critical_wind_speed": (("modal_method", "position", "coefficient"), U,
                                    {"units": "m s-1", "long_name": f"critical U_cr(z_e), case {case}"}),
            "critical_structural_mode": (("modal_method", "position", "coefficient"), M,
                                         {"units": "1", "flag_values": -1, "flag_meanings": "stable_in_range"}),
            "truncation_doubtful": (("modal_method", "position", "coefficient"), T.astype(np.int8),
                                    {"units": "1", "flag_values": [0, 1], "flag_meanings": "ok top_of_the_band",
                                     "long_name": "governed by one of the top two modes of the band"}),
            "optimal_coefficient": ("position", c_opt,
                                    {"units": "N s m-1", "long_name": f"c_opt for mode {d0.tuned_mode}, Eq. (42)"}),
            "best_coefficient": (("modal_method", "position"), best_c, {"units": "N s m-1",
                                                                  "long_name": "grid coefficient of the highest U_cr"}),
            "best_critical_wind_speed": (("modal_method", "position"), best_u, {"units": "m s-1"}),
        },
        coords={
            "modal_method": ("modal_method", np.array(methods, dtype=str)),
            "position": ("position", positions, {"units": "1", "long_name": "damper position d/L"}),
            "coefficient": ("coefficient", coefficients, {"units": "N s m-1", "long_name": "damper coefficient c"}),
        },
        attrs={"case": case, "search_limit_m_s": lim, "design_position": d0.position,
               "design_coefficient": damper_coefficient(params, d0), "n_modes": params.analysis.n_modes},
    )


def design_map_table(ds: xr.Dataset):
    """:func:`design_map` as a long table: modal_method, position, coefficient, critical speed
    (NaN: stable up to the limit), structural mode at onset, c/c_opt, truncation_doubtful."""
    import pandas as pd

    rows = []
    for m in ds.modal_method.values:
        for k, a in enumerate(ds.position.values):
            copt = float(ds.optimal_coefficient.values[k])
            for j, c in enumerate(ds.coefficient.values):
                rows.append({"modal_method": str(m), "position": float(a), "coefficient": float(c),
                             "coefficient_over_optimal": float(c) / copt,
                             "critical_wind_speed": float(ds.critical_wind_speed.sel({"modal_method": m}).values[k, j]),
                             "structural_mode": int(ds.critical_structural_mode.sel({"modal_method": m}).values[k, j]),
                             "truncation_doubtful": bool(ds.truncation_doubtful.sel({"modal_method": m}).values[k, j])})
    return pd.DataFrame(rows)


# ---------------------------------------------------------------------------------------
# The explorer
def explore(params: Params, position: float, coefficient_ratio: float, aerodynamics: Params | None = None,
            cases: Sequence[str] = ("1.i", "1.ii"), wind_speed=None) -> xr.Dataset:
    """One state of the explorer: the eigenvalue dataset of `cases` with the damper at
    d/L = `position` and c = `coefficient_ratio` times the optimum there (Eq. 42), and the
    aerodynamic coefficients of `aerodynamics` (a Params whose ``aerodynamics`` is used).

    Returns the dataset of :func:`gallopkit.eigenvalues`, with attrs ``damper_position``,
    ``damper_coefficient`` [N s/m], ``coefficient_ratio`` and ``coefficient_source``.
    """
    if not (isinstance(coefficient_ratio, (int, float)) and coefficient_ratio > 0):
        raise ValueError(f"coefficient_ratio = {coefficient_ratio!r}: allowed is c/c_opt > 0")
    if aerodynamics is not None:
        params = params.model_copy(update={"aerodynamics": aerodynamics.aerodynamics})
    d0 = params.damper(_damper_plane(params))
    cab = params.cable
    c = coefficient_ratio * optimal_coefficient(cab.tension, cab.mass_per_length, cab.length, position, d0.tuned_mode)
    p = _with_damper(params, position=position, coefficient=c)
    ds = eigenvalues(p, cases=tuple(cases), wind_speed=wind_speed)
    ds.attrs.update({"damper_position": float(position), "damper_coefficient": float(c),
                     "coefficient_ratio": float(coefficient_ratio), "coefficient_source": p.aerodynamics.source})
    return ds


# ---------------------------------------------------------------------------------------
# Beyond the paper: mode convergence (the data come from gallopkit.fe.convergence_study)
def convergence_table(ds: xr.Dataset):
    """A :func:`gallopkit.fe.convergence_study` dataset as one row per (inherent damping ratio,
    modal method, N), with the FE reference of the same N beside it."""
    modal = ds[["critical_wind_speed", "critical_mode", "critical_structural_mode", "critical_plane",
                "relative_error"]].to_dataframe().reset_index()
    fe_vars = [v for v in ("fe_critical_wind_speed", "fe_error_estimate", "fe_structural_mode", "fe_plane",
                           "fe_elements") if v in ds]
    if fe_vars:
        fe = ds[fe_vars].to_dataframe().reset_index()
        modal = modal.merge(fe, on=["structural_damping_ratio", "n_modes"], how="left")
    return modal


def _mode_note(params: Params, method: str, ratio: float, plane: str, mode: int, n_max: int) -> str:
    """'mode k (beta L/pi = .., n d/L = .., zeta = .. %)' for a structural mode of the damped plane."""
    if plane not in ("x", "y") or mode < 1:
        return ""
    p = with_overrides(params, {"cable.structural_damping_ratio": float(ratio)})
    b = cable_modes(p, plane, n_modes=max(n_max, mode), method=method)
    k = int(np.flatnonzero(b.n == mode)[0])
    if b.position is None:
        return f"{plane}-plane mode {mode} (no damper in that plane)"
    th = complex(b.theta[k]) / math.pi
    node = ", a node at the damper, which adds no damping" if bool(b.node_at_damper[k]) else ""
    zeta = abs(float(b.damping_ratio[k])) if abs(float(b.damping_ratio[k])) > 1e-12 else 0.0
    return (f"{plane}-plane mode {mode} (beta L/pi = {th.real:.3f}, so n d/L = {th.real * b.position:.3f}; "
            f"damping ratio {100 * zeta:.3g} %{node})")


def convergence_findings(ds: xr.Dataset, params: Params) -> list[str]:
    """Sentences on a :func:`gallopkit.fe.convergence_study` dataset: the modal critical speed
    against N for each method and inherent damping ratio (runs of N with the same result
    grouped, with the structural mode that goes unstable), the agreement with the FE
    reference, and what the inherent damping changes."""
    out = []
    N = [int(n) for n in ds.n_modes.values]
    n_max = max(N)
    ratios = [float(r) for r in ds.structural_damping_ratio.values]
    for r in ratios:
        sr = ds.sel(structural_damping_ratio=r)
        label = f"inherent damping ratio {100 * r:.2g} %" if r > 0 else "no inherent damping"
        for meth in sr.modal_method.values:
            sm = sr.sel({"modal_method": meth})
            runs: list[tuple[tuple, list[int]]] = []
            for n in N:
                u = float(sm.critical_wind_speed.sel(n_modes=n))
                key = (round(u, 1) if math.isfinite(u) else None, int(sm.critical_structural_mode.sel(n_modes=n)),
                       str(sm.critical_plane.sel(n_modes=n).values))
                if runs and runs[-1][0] == key:
                    runs[-1][1].append(n)
                else:
                    runs.append((key, [n]))
            pieces = []
            for (u, mode, plane), ns in runs:
                where = f"N = {ns[0]}" if len(ns) == 1 else f"N = {ns[0]} to {ns[-1]}"
                if u is None:
                    pieces.append(f"stable up to {ds.attrs.get('search_limit_m_s', float('nan')):g} m/s for {where}")
                else:
                    pieces.append(f"{u:.1f} m/s for {where}, "
                                  f"{_mode_note(params, str(meth), r, plane, mode, n_max)}")
            out.append(f"{meth} modes, {label}: " + "; ".join(pieces) + ".")
    if "fe_critical_wind_speed" in ds and 0.0 in ratios:
        fe = ds.fe_critical_wind_speed.sel(structural_damping_ratio=0.0).values
        for meth in ds.modal_method.values:
            mod = ds.critical_wind_speed.sel({"structural_damping_ratio": 0.0, "modal_method": meth}).values
            pos = np.isfinite(fe) & np.isfinite(mod) & (fe > 0)
            zero = np.isfinite(fe) & (fe == 0)
            pieces = []
            if pos.any():
                rel = 100 * (mod[pos] - fe[pos]) / fe[pos]
                spread = (f"by {rel.min():+.3g} %" if np.ptp(rel) < 1e-3 * max(1.0, np.abs(rel).max())
                          else f"from {rel.min():+.3g} % to {rel.max():+.3g} %")
                pieces.append(f"differs from the FE critical speed {spread} where FE gives one > 0 "
                              f"(N = {', '.join(str(n) for n, k in zip(N, pos) if k)})")
            if zero.any():
                agree = [n for n, k, u in zip(N, zero, mod) if k and u == 0.0]
                miss = [(n, u) for n, k, u in zip(N, zero, mod) if k and u != 0.0]
                if agree:
                    pieces.append(f"gives 0 m/s as FE does at N = {', '.join(str(n) for n in agree)}")
                if miss:
                    pieces.append("misses the undamped FE mode (0 m/s) at " + ", ".join(
                        f"N = {n} ({u:.1f} m/s)" for n, u in miss))
            if pieces:
                out.append(f"The {meth} modal analysis (no inherent damping) " + " and ".join(pieces) + ".")
    exact = "exact" in [str(m) for m in ds.modal_method.values]
    if exact and len(ratios) > 1:
        pieces = []
        for r in ratios:
            sel = {"structural_damping_ratio": r, "modal_method": "exact", "n_modes": n_max}
            u = float(ds.critical_wind_speed.sel(sel))
            mode = int(ds.critical_structural_mode.sel(sel))
            plane = str(ds.critical_plane.sel(sel).values)
            lab = f"{100 * r:.2g} %" if r > 0 else "none"
            pieces.append(f"{lab}: " + (f"{u:.1f} m/s in {plane}-plane mode {mode}" if math.isfinite(u)
                                        else "stable in the range"))
        first = [int(ds.critical_structural_mode.sel({"structural_damping_ratio": r, "modal_method": "exact",
                                                      "n_modes": n_max})) == 1 for r in ratios]
        if first[-1] and not first[0]:
            tail = (f" The first mode governs again only from an inherent damping ratio of "
                    f"{100 * ratios[first.index(True)]:.2g} % among those computed.")
        elif all(first):
            tail = " The first mode governs at every inherent damping ratio computed."
        else:
            tail = " A higher mode governs at every inherent damping ratio computed."
        out.append(f"Inherent damping, exact modes at N = {n_max}: " + "; ".join(pieces) + "." + tail)
    return out


# ---------------------------------------------------------------------------------------
# Findings: sentences built from the numbers of each study
def _pct(a: float, b: float) -> float:
    return 100.0 * (a - b) / b


def mode_shapes_findings(ds: xr.Dataset) -> list[str]:
    """Sentences on :func:`mode_shapes`: damping by both methods, the jump condition, the
    imaginary parts."""
    out = []
    methods = [str(m) for m in ds.modal_method.values]
    z = ds.damping_ratio
    for n in ds.mode.values:
        vals = {m: float(z.sel({"modal_method": m, "mode": n})) for m in methods}
        txt = ", ".join(f"{100 * v:.2f} % ({m})" for m, v in vals.items())
        if "asymptotic" in vals and "exact" in vals:
            txt += f": Eq. (13) is {abs(_pct(vals['asymptotic'], vals['exact'])):.1f} % " + (
                "below" if vals["asymptotic"] < vals["exact"] else "above") + " the exact value"
        out.append(f"Mode {n} damping ratio {txt}.")
    res = {m: float(ds.jump_residual.sel({"modal_method": m}).max()) for m in methods}
    out.append("Relative residual of the jump condition Eq. (3) at the damper: "
               + ", ".join(f"{v:.1e} ({m})" for m, v in res.items())
               + "; the asymptotic shapes carry the kink only approximately.")
    for m in methods:
        s = ds.shape.sel({"modal_method": m})
        ratio = (np.abs(s.imag).max("z") / np.abs(s.real).max("z")).values
        out.append(f"{m.capitalize()} shapes: largest |Im| / largest |Re| = "
                   + ", ".join(f"{r:.2f} (mode {n})" for r, n in zip(ratio, ds.mode.values))
                   + ": strongly complex, not the real sines of the x-plane.")
    out.append(f"Damper at d/L = {ds.attrs['damper_position']:g}, c = {ds.attrs['damper_coefficient']:.4g} N s/m "
               f"(eta = {ds.attrs['eta']:.3f}, optimal for mode {ds.attrs['tuned_mode']} by Eq. 42).")
    return out


def eigenvalue_findings(table, ds: xr.Dataset, case: str = "1.i") -> list[str]:
    """Sentences on :func:`system_modes_table` (Fig. 3): which system modes gallop, along-wind
    against across-wind, and whether lower modes are the more unstable."""
    out = []
    U = ds.wind_speed.values
    rng = f"{U[0]:g} to {U[-1]:g} m/s"
    for plane, word in (("x", "along-wind (x)"), ("y", "across-wind (y)")):
        t = table[table.plane_at_zero_wind == plane]
        if t.empty:
            continue
        bad = t[t.unstable_in_range]
        if bad.empty:
            out.append(f"The {len(t)} {word} system modes (numbers {', '.join(map(str, t.system_mode))}) stay "
                       f"stable from {rng}: their largest real part with wind is {t.max_growth_rate.max():.3g} 1/s.")
        else:
            out.append(f"Of the {len(t)} {word} system modes, {len(bad)} gallop within {rng}: system mode(s) "
                       + ", ".join(f"{r.system_mode} (structural mode {r.structural_mode_at_zero_wind})"
                                   for r in bad.itertuples()) + ".")
        top = t.growth_rate_at_top_of_range.values
        if len(top) > 1:
            mono = bool(np.all(np.diff(top) < 0))
            out.append(f"{word.capitalize()} modes at {U[-1]:g} m/s: growth rate "
                       + ("falls with every higher mode (lower modes are the more unstable)" if mono else
                          "does not fall monotonically with the mode number")
                       + f", from {top[0]:.3g} to {top[-1]:.3g} 1/s.")
    u = float(ds.critical_wind_speed.sel(case=case))
    if math.isfinite(u):
        out.append(f"Critical U(z_e) of case {case}: {u:.2f} m/s, system mode "
                   f"{int(ds.critical_mode.sel(case=case))} ({str(ds.critical_plane.sel(case=case).values)}-plane "
                   f"mode {int(ds.critical_structural_mode.sel(case=case))}); the paper: unstable for U(z_e) >= 70 m/s.")
    return out


def _speed_text(u: float, limit: float) -> str:
    return f"{u:.2f} m/s" if math.isfinite(u) else f"stable up to {limit:g} m/s"


def _compare_speeds(a: float, b: float, limit: float, what: str, first: str, second: str) -> str:
    """'{what}: A against B (+x %): ... overestimates/underestimates' for two critical speeds,
    either possibly stable in the searched range."""
    if math.isfinite(a) and math.isfinite(b):
        if a == b:
            return f"{what}: {first} and {second} both give {a:.2f} m/s."
        return (f"{what}: {first} gives {a:.2f} m/s against {b:.2f} m/s for {second} ({_pct(a, b):+.1f} %), so "
                f"{second} {'overestimates' if a < b else 'underestimates'} the critical speed.")
    if math.isfinite(a):
        return f"{what}: {first} gallops at {a:.2f} m/s while {second} is stable up to {limit:g} m/s."
    if math.isfinite(b):
        return f"{what}: {second} gallops at {b:.2f} m/s while {first} is stable up to {limit:g} m/s."
    return f"{what}: both {first} and {second} are stable up to {limit:g} m/s."


def damper_and_coupling_findings(table, slopes) -> list[str]:
    """Sentences on Fig. 4: the critical speeds with the damper and the slopes without it."""
    out = []
    crit = {r.case: r for r in table.itertuples()}
    limit = float(table.searched_up_to.max())
    for c in ("1.i", "1.ii"):
        if c in crit:
            r = crit[c]
            u = r.critical_wind_speed
            now = f"critical U(z_e) = {u:.2f} m/s" if math.isfinite(u) else f"stable up to {limit:g} m/s"
            out.append(f"Case {c}, {r.name}: {now} "
                       f"(paper: {'unstable from 70' if c == '1.i' else 'stable up to 80'} m/s).")
    if "1.i" in crit and "1.ii" in crit:
        out.append(_compare_speeds(crit["1.i"].critical_wind_speed, crit["1.ii"].critical_wind_speed, limit,
                                   "With the damper", "the coupled analysis (1.i)",
                                   "the analysis neglecting plane coupling (1.ii)"))
    s = {r.case: r for r in slopes.itertuples()}
    for c in ("2.ii", "2.iii"):
        if c in s:
            r = s[c]
            out.append(f"Case {c}, {r.name}: a straight line through the origin (largest relative deviation "
                       f"{r.max_relative_deviation_from_line:.1e}), slope {r.slope_eigenvalues:.4e} 1/s per m/s; the "
                       f"closed form (Eqs. 32-39) agrees to {abs(r.relative_difference):.1e}.")
    if "2.ii" in s and "2.iii" in s:
        a, b = s["2.ii"].slope_eigenvalues, s["2.iii"].slope_eigenvalues
        out.append(f"Without a damper 2.ii lies {'above' if a > b else 'below'} 2.iii (slope ratio {a / b:.3f}): "
                   f"plane coupling makes the undamped cable {'more' if a > b else 'less'} unstable"
                   + (", as the paper says for its coefficients." if a > b else
                      ", unlike the paper's Fig. 4 for its coefficients."))
    return out


def complex_modes_findings(table) -> list[str]:
    """Sentences on Fig. 5: the critical speeds against the paper, and the effect of complex modes."""
    out = []
    rows = {r.case: r for r in table.itertuples()}
    limit = float(table.searched_up_to.max())
    have = [r for r in table.itertuples() if math.isfinite(r.paper)]
    if have:
        parts = [f"{r.case} {r.critical_wind_speed:.2f} m/s (paper {r.paper:.0f}, {r.difference_percent:+.2f} %)"
                 if math.isfinite(r.critical_wind_speed) else
                 f"{r.case} stable up to {limit:g} m/s (paper {r.paper:.0f})" for r in have]
        diffs = [abs(r.difference_percent) for r in have if math.isfinite(r.difference_percent)]
        out.append("Critical U(z_e): " + ", ".join(parts)
                   + (f"; largest difference {max(diffs):.2f} %." if diffs else "."))
    for cplx, real, what in (("1.i", "1.i.r", "With plane coupling"), ("1.ii", "1.ii.r", "Without plane coupling")):
        if cplx in rows and real in rows:
            out.append(_compare_speeds(rows[cplx].critical_wind_speed, rows[real].critical_wind_speed, limit, what,
                                       "the complex y-plane shapes", "real shapes"))
    doubtful = [r.case for r in table.itertuples() if r.quasi_steady_doubtful]
    rv = [r.reduced_velocity for r in table.itertuples() if math.isfinite(r.reduced_velocity)]
    if rv:
        out.append(f"Reduced velocity U/(f b) at onset {min(rv):.0f} to {max(rv):.0f}: "
                   + ("quasi-steady theory applies." if not doubtful else
                      f"quasi-steady theory doubtful for {', '.join(doubtful)}."))
    return out


def exact_vs_asymptotic_findings(ds: xr.Dataset) -> list[str]:
    """Sentences on :func:`exact_vs_asymptotic`."""
    out = []
    a0 = float(ds.attrs["reference_position"])
    pos = ds.position.values
    methods = [str(m) for m in ds.modal_method.values]
    if not {"asymptotic", "exact"} <= set(methods):
        return out
    za = ds.damping_ratio_vs_position.sel({"modal_method": "asymptotic"}).isel(mode=0).values
    ze = ds.damping_ratio_vs_position.sel({"modal_method": "exact"}).isel(mode=0).values
    n1 = int(ds.mode.values[0])
    err = np.abs(za - ze) / ze
    off = np.flatnonzero(err > 0.05)
    k = int(np.argmin(np.abs(pos - a0)))
    if off.size == 0:
        agree = "within 5 % over the whole grid."
    elif off[0] == 0:
        agree = "nowhere within 5 % on this grid."
    else:
        agree = f"within 5 % only up to d/L = {pos[off[0] - 1]:.3g} (the grid's last point before they part)."
    out.append(f"Mode {n1} damping ratio with the damper optimal at each position: at d/L = {pos[k]:g} "
               f"{100 * za[k]:.2f} % (asymptotic, Eq. 13) against {100 * ze[k]:.2f} % (exact); the two agree "
               + agree)
    rat = ds.coefficient_ratio.values
    for m in methods:
        zc = ds.damping_ratio_vs_coefficient.sel({"modal_method": m}).isel(mode=0).values
        j = int(np.argmax(zc))
        out.append(f"{m.capitalize()}: mode {n1} damping at d/L = {a0:g} peaks at c/c_opt = {rat[j]:.2f} on the "
                   f"grid ({100 * zc[j]:.2f} %).")
    for c in ds.case.values:
        ua = ds.critical_wind_speed_vs_position.sel({"modal_method": "asymptotic", "case": c}).values
        ue = ds.critical_wind_speed_vs_position.sel({"modal_method": "exact", "case": c}).values
        me = ds.critical_mode_vs_position.sel({"modal_method": "exact", "case": c}).values
        if math.isfinite(ua[k]) and math.isfinite(ue[k]):
            out.append(f"Case {c} at d/L = {pos[k]:g}: critical U(z_e) {ua[k]:.1f} m/s (asymptotic) against "
                       f"{ue[k]:.1f} m/s (exact), {_pct(ue[k], ua[k]):+.1f} %.")
        higher = pos[(me > 1)]
        if higher.size:
            out.append(f"Case {c} with exact modes and N = {ds.attrs['n_modes']}: from d/L = {higher.min():.3g} a "
                       f"higher mode (n = {', '.join(str(v) for v in sorted(set(me[me > 1].tolist())))}) with a node "
                       "near the damper goes unstable first and the critical speed collapses (as low as "
                       f"{np.nanmin(ue[me > 1]):.1f} m/s); the asymptotic Eq. (13) cannot show this, its damping "
                       "never vanishes at a node.")
    return out


def design_map_findings(ds: xr.Dataset) -> list[str]:
    """Sentences on :func:`design_map`: the best grid point per method, the optimum of Eq. (42)
    against the grid's best coefficient at the design position, and where higher modes govern."""
    out = []
    pos = ds.position.values
    coef = ds.coefficient.values
    a0 = float(ds.attrs["design_position"])
    k0 = int(np.argmin(np.abs(pos - a0)))
    lim = float(ds.attrs["search_limit_m_s"])
    for m in ds.modal_method.values:
        U = ds.critical_wind_speed.sel({"modal_method": m}).values
        M = ds.critical_structural_mode.sel({"modal_method": m}).values
        score = np.where(np.isnan(U), np.inf, U)
        i, j = np.unravel_index(int(np.argmax(score)), U.shape)
        best = f"stable up to {lim:g} m/s" if np.isinf(score[i, j]) else f"{U[i, j]:.1f} m/s"
        bc = float(ds.best_coefficient.sel({"modal_method": m}).values[k0])
        bu = float(ds.best_critical_wind_speed.sel({"modal_method": m}).values[k0])
        copt = float(ds.optimal_coefficient.values[k0])
        out.append(f"{str(m).capitalize()} modes: the highest critical speed on the grid is {best} at d/L = "
                   f"{pos[i]:g}, c = {coef[j]:.3g} N s/m. At d/L = {pos[k0]:g} the best grid coefficient is "
                   f"{bc:.3g} N s/m ({bc / copt:.2f} c_opt of Eq. 42), giving {_speed_text(bu, lim)}.")
        higher = sorted({float(p) for p, row in zip(pos, M) if np.all(row[row > 0] > 1) and (row > 0).any()})
        if higher:
            out.append(f"{str(m).capitalize()} modes: at d/L = {', '.join(f'{p:g}' for p in higher)} a higher mode "
                       "goes unstable first at every coefficient of the grid (a node near the damper).")
        if "truncation_doubtful" in ds:
            flagged = ds.truncation_doubtful.sel({"modal_method": m}).values.astype(bool)
            if flagged.any():
                where = sorted({float(p) for p, row in zip(pos, flagged) if row.any()})
                out.append(f"{str(m).capitalize()} modes: {int(flagged.sum())} of {flagged.size} grid points are governed "
                           f"by one of the top two modes of the N = {ds.attrs['n_modes']} band (at d/L = "
                           f"{', '.join(f'{p:g}' for p in where[:6])}{', ...' if len(where) > 6 else ''}); their speeds "
                           "depend on the modes left out and are not to be used without more modes or FE.")
    return out
