"""Beyond the paper: convergence of the critical speed in the number of modes a plane, with
the FE reference and inherent damping.

The data come from :func:`gallopkit.fe.convergence.convergence_study`; :func:`convergence_table` and
:func:`convergence_findings` read them.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from gallopkit.cable.modes import cable_modes
from gallopkit.parameters.schema import Params
from gallopkit.parameters.overrides import with_overrides

__all__ = ["convergence_table", "convergence_findings"]


def convergence_table(ds: xr.Dataset):
    """A :func:`gallopkit.fe.convergence.convergence_study` dataset as one row per (inherent damping ratio,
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
    """Sentences on a :func:`gallopkit.fe.convergence.convergence_study` dataset: the modal critical speed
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

