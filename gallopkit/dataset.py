"""Eigenvalue datasets: system eigenvalues over wind speed, case and mode, with critical speeds.

The returned :class:`xarray.Dataset` has dimensions ``wind_speed`` (U(z_e) [m s-1]),
``case`` and ``mode`` (system modes numbered by frequency at zero wind, see
:func:`gallopkit.system.zero_wind_order`, followed as continuous branches across wind
speed by eigenvector overlap, padded where a case has fewer modes).
"""
from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

from ._blas import single_blas_thread
from .params import CASES, ParameterError, Params, params_to_yaml
from .system import assemble, critical_wind_speed, zero_wind_order, _track

__all__ = ["eigenvalues", "save", "open_dataset", "PAPER_REFERENCE"]

PAPER_REFERENCE = (
    "Galloping analysis of a stay cable with an attached viscous damper considering complex "
    "modes (the paper in shared/paper); Krenk (2000), J. Appl. Mech. 67, 772-776"
)


def _version() -> str:
    from . import __version__

    return __version__


@single_blas_thread
def _track_grid(system, U: np.ndarray):
    """Eigenvalues and dominant coordinates along U, columns ordered as system modes 1..n."""
    grid = np.asarray(U, dtype=float)
    start_at_zero = grid.size > 0 and grid[0] == 0.0
    full = grid if start_at_zero else np.concatenate([[0.0], grid])
    lam, V = np.linalg.eig(system.matrix(full))  # batched over speeds
    n = system.size
    # at U = 0, S is diagonal: the eigenvector of coordinate i is e_i
    i0 = np.argmax(np.abs(V[0]), axis=0)
    order = np.empty(n, int)
    order[i0] = np.arange(n)
    lam[0], V[0] = lam[0][order], V[0][:, order]
    for k in range(1, full.size):
        p = _track(V[k - 1], V[k])
        lam[k], V[k] = lam[k][p], V[k][:, p]
    numbering = zero_wind_order(system.Lambda)  # coordinate indices in system-mode order
    lam, V = lam[:, numbering], V[:, :, numbering]
    part = system.participation(V)  # (nU, n_coord, n_modes)
    share_x = (part * (system.coords.plane == "x")[None, :, None]).sum(axis=1)
    plane = np.where(share_x >= 0.5, "x", "y")
    dominant = system.coords.n[np.argmax(part, axis=1)]
    if not start_at_zero:
        lam, plane, dominant = lam[1:], plane[1:], dominant[1:]
    return lam, plane, dominant


def eigenvalues(params: Params, cases=None, wind_speed=None) -> xr.Dataset:
    """System eigenvalues of each case over the reference wind speed, and critical speeds.

    Parameters
    ----------
    params : Params
    cases : sequence of str, optional
        Default ``params.analysis.cases``.
    wind_speed : array_like, optional
        U(z_e) [m/s], default the grid of ``params.analysis.wind_speed``; non-negative and
        increasing.

    Returns
    -------
    xarray.Dataset
        dims (wind_speed, case, mode); variables ``eigenvalue`` [s-1] (complex),
        ``growth_rate`` [s-1], ``frequency`` [Hz], ``damping_ratio``, ``dominant_plane``,
        ``structural_mode``; per case ``critical_wind_speed`` [m s-1], ``critical_mode``,
        ``critical_plane``, ``critical_frequency`` [Hz], ``critical_reduced_velocity``.
        attrs record the parameters (YAML), gallopkit version, modal method, n_modes and
        the paper reference.
    """
    cases = tuple(params.analysis.cases if cases is None else ([cases] if isinstance(cases, str) else cases))
    for c in cases:
        if c not in CASES:
            raise ParameterError(f"case = {c!r}: allowed are {', '.join(CASES)}")
    U = params.analysis.wind_speed.values() if wind_speed is None else np.asarray(wind_speed, dtype=float)
    if U.ndim != 1 or U.size == 0:
        raise ParameterError(f"wind_speed must be a non-empty 1-D array of speeds, got shape {U.shape}")
    if not np.all(np.isfinite(U)) or (U < 0).any() or (np.diff(U) <= 0).any():
        raise ParameterError("wind_speed must be finite, >= 0 and strictly increasing [m/s]")
    systems = {c: assemble(params, c) for c in cases}
    n_mode = max(s.size for s in systems.values())
    nU, nC = U.size, len(cases)
    lam = np.full((nU, nC, n_mode), np.nan + 1j * np.nan)
    plane = np.full((nU, nC, n_mode), "", dtype=object)
    smode = np.full((nU, nC, n_mode), -1, dtype=np.int32)
    crit = {k: [] for k in ("speed", "mode", "plane", "frequency", "rv", "smode")}
    for j, c in enumerate(cases):
        s = systems[c]
        l_, p_, d_ = _track_grid(s, U)
        lam[:, j, : s.size] = l_
        plane[:, j, : s.size] = p_
        smode[:, j, : s.size] = d_
        cs = critical_wind_speed(params, c, system=s)
        crit["speed"].append(np.nan if cs.speed is None else cs.speed)
        crit["mode"].append(-1 if cs.system_mode is None else cs.system_mode)
        crit["plane"].append(cs.plane or "")
        crit["frequency"].append(np.nan if cs.frequency is None else cs.frequency)
        crit["rv"].append(np.nan if cs.reduced_velocity is None else cs.reduced_velocity)
        crit["smode"].append(-1 if cs.structural_mode is None else cs.structural_mode)
    dims = ("wind_speed", "case", "mode")
    absl = np.abs(lam)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -lam.real / absl
    ds = xr.Dataset(
        {
            "eigenvalue": (dims, lam, {"units": "s-1", "long_name": "system eigenvalue lambda (e^{lambda t})"}),
            "growth_rate": (dims, lam.real, {"units": "s-1", "long_name": "real part of the system eigenvalue"}),
            "frequency": (dims, np.abs(lam.imag) / (2 * math.pi),
                          {"units": "Hz", "long_name": "damped frequency |Im lambda| / 2 pi"}),
            "damping_ratio": (dims, zeta, {"units": "1", "long_name": "damping ratio -Re lambda / |lambda|"}),
            "dominant_plane": (dims, plane.astype(str),
                               {"long_name": "plane with the larger modal participation ('' where padded)"}),
            "structural_mode": (dims, smode, {"units": "1", "long_name": "n of the dominant structural mode",
                                              "flag_values": -1, "flag_meanings": "padding"}),
            "critical_wind_speed": ("case", np.array(crit["speed"], float),
                                    {"units": "m s-1", "long_name": "critical mean wind speed U_cr(z_e), Eq. (31)"}),
            "critical_mode": ("case", np.array(crit["mode"], np.int32),
                              {"units": "1", "long_name": "system mode that goes unstable", "flag_values": -1,
                               "flag_meanings": "stable_in_range"}),
            "critical_structural_mode": ("case", np.array(crit["smode"], np.int32),
                                         {"units": "1", "long_name": "dominant structural mode at onset",
                                          "flag_values": -1, "flag_meanings": "stable_in_range"}),
            "critical_plane": ("case", np.array(crit["plane"], dtype=str),
                               {"long_name": "dominant plane at onset"}),
            "critical_frequency": ("case", np.array(crit["frequency"], float),
                                   {"units": "Hz", "long_name": "damped frequency at onset"}),
            "critical_reduced_velocity": ("case", np.array(crit["rv"], float),
                                          {"units": "1", "long_name": "reduced velocity U_cr(z_e) / (f b) at onset"}),
        },
        coords={
            "wind_speed": ("wind_speed", U, {"units": "m s-1", "long_name": "mean wind speed at the reference height U(z_e)"}),
            "case": ("case", np.array(cases, dtype=str), {"long_name": "analysis case (theory.md section 5)"}),
            "mode": ("mode", np.arange(1, n_mode + 1, dtype=np.int32),
                     {"long_name": "system mode, numbered by frequency at zero wind"}),
        },
        attrs={
            "title": f"gallopkit eigenvalues: {params.name}",
            "params": params_to_yaml(params),
            "gallopkit_version": _version(),
            "modal_method": params.analysis.modal_method,
            "n_modes": params.analysis.n_modes,
            "search_limit_m_s": float(params.analysis.wind_speed.stop),
            "reference": PAPER_REFERENCE,
            "Conventions": "CF-1.10",
        },
    )
    return ds


def temporary_beside(path: Path) -> str:
    """A new empty file beside `path` for an atomic write, with the ordinary permissions of
    the umask (mkstemp alone would leave 0600 after the final rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    return tmp


def save(ds: xr.Dataset, path) -> Path:
    """Write `ds` to netCDF-4 (h5netcdf, complex values kept), atomically: a failed write
    leaves an existing file as it was."""
    path = Path(path)
    tmp = temporary_beside(path)
    try:
        ds.to_netcdf(tmp, engine="h5netcdf", invalid_netcdf=True)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def open_dataset(path) -> xr.Dataset:
    """Read a dataset written by :func:`save` (complex values and all), fully loaded."""
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()
