"""Parameter sweeps of critical wind speeds on dask.distributed (damper design maps).

A sweep varies dotted parameter keys over given values (one dimension per key) and solves
the critical speed of one case at every point of the grid. The points are computed with
:func:`xarray.apply_ufunc` on dask arrays, on a :class:`distributed.LocalCluster` by
default or on an existing cluster given its scheduler address, and streamed into a netCDF
file chunk by chunk, so memory stays flat as the sweep grows.
"""
from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from .params import ParameterError, Params, apply_overrides, parse_params, params_to_yaml

__all__ = ["sweep", "sweep_point", "parse_vary", "local_cluster"]

_SINGLE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def _point(data: dict, keys: tuple, values: tuple, case: str):
    """Critical speed of one grid point: (speed, system mode, structural mode, plane, frequency)."""
    from .system import critical_wind_speed

    p = parse_params(apply_overrides(data, dict(zip(keys, values))))
    r = critical_wind_speed(p, case)
    if r.speed is None:
        return math.nan, -1, -1, "", math.nan
    return r.speed, r.system_mode, r.structural_mode, r.plane, r.frequency


def sweep_point(params: Params, values: Mapping, case: str):
    """The critical speed at one point, exactly as a sweep computes it (for checks)."""
    return _point(params.model_dump(mode="json"), tuple(values), tuple(values.values()), case)


def _block(data, keys, case, *arrays):
    shape = arrays[0].shape
    out = (np.empty(shape), np.empty(shape, np.int32), np.empty(shape, np.int32),
           np.empty(shape, "<U1"), np.empty(shape))
    for idx in np.ndindex(shape):
        vals = tuple(a[idx].item() for a in arrays)
        res = _point(data, keys, vals, case)
        for o, r in zip(out, res):
            o[idx] = r
    return out


def parse_vary(items: Sequence[str]) -> dict[str, np.ndarray]:
    """``KEY=START:STOP:COUNT`` strings (the command line's --vary) into a vary mapping."""
    vary = {}
    for item in items:
        key, sep, spec = item.partition("=")
        parts = spec.split(":")
        if not sep or not key or len(parts) != 3:
            raise ParameterError(f"--vary {item!r}: expected KEY=START:STOP:COUNT, e.g. dampers.0.position=0.01:0.1:10")
        try:
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise ParameterError(f"--vary {item!r}: START and STOP must be numbers and COUNT a whole number") from None
        if count < 1 or not (math.isfinite(start) and math.isfinite(stop)):
            raise ParameterError(f"--vary {item!r}: COUNT = {count} must be >= 1 and START, STOP finite")
        if key in vary:
            raise ParameterError(f"--vary {key}: the key is varied twice")
        vary[key] = np.linspace(start, stop, count)
    return vary


def _check_vary(params: Params, vary: Mapping, case: str) -> dict:
    from .system import assemble

    if not vary:
        raise ParameterError("vary: give at least one KEY with its values")
    data = params.model_dump(mode="json")
    out = {}
    for key, vals in vary.items():
        arr = np.asarray(vals)
        if arr.ndim != 1 or arr.size == 0:
            raise ParameterError(f"vary[{key!r}]: give a non-empty 1-D list of values, got shape {arr.shape}")
        if arr.dtype.kind not in "iuf":
            raise ParameterError(f"vary[{key!r}]: values must be numbers, got {arr.dtype}")
        if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
            raise ParameterError(f"vary[{key!r}]: values must be finite")
        for v in arr:  # every value must be valid on its own (the grid combines them)
            try:
                parse_params(apply_overrides(data, {key: v.item()}))
            except ParameterError as exc:
                raise ParameterError(f"vary: {exc}") from None
        out[key] = arr
    first = parse_params(apply_overrides(data, {k: v[0].item() for k, v in out.items()}))
    assemble(first, case)  # a case that cannot be built fails here, not on a worker
    return out


def local_cluster(n_workers: int):
    """The LocalCluster of a sweep: single-threaded worker processes (a cluster of one
    eigen-solve per core) and short diagnostic logs.

    The scheduler of a LocalCluster runs in the calling process; its transition and event
    logs (1000 and 10000 entries by default) are the part of the client's memory that grows
    with a sweep's task count, and nobody reads them for a sweep's own cluster.
    """
    import dask
    from distributed import LocalCluster

    if n_workers < 1:
        raise ParameterError(f"workers = {n_workers}: must be >= 1")
    with dask.config.set({"distributed.admin.log-length": 100, "distributed.admin.low-level-log-length": 100}):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                            env=_SINGLE_THREAD)


def _client(workers, scheduler):
    from distributed import Client

    if scheduler is not None:
        return Client(scheduler), None
    cluster = local_cluster(workers if workers is not None else (os.cpu_count() or 1))
    return Client(cluster), cluster


def sweep(params: Params, vary: Mapping[str, Sequence], case: str = "1.i", *, output=None,
          workers: int | None = None, scheduler: str | None = None, points_per_chunk: int | None = None,
          progress: bool = True) -> xr.Dataset:
    """Critical wind speeds over a grid of parameter values.

    Parameters
    ----------
    params : Params
        The base study.
    vary : mapping of str to sequence of numbers
        Dotted parameter keys (as ``--set``) and their values, one dimension each, e.g.
        ``{"dampers.0.position": [...], "dampers.0.coefficient": [...]}``.
    case : str
        The analysis case.
    output : path, optional
        netCDF file the results are streamed into (atomically replaced when complete);
        the returned dataset is then opened lazily from it.
    workers : int, optional
        Workers of the local cluster (default: one per core).
    scheduler : str, optional
        Address of an existing dask.distributed scheduler (``tcp://host:8786``); overrides
        `workers`.
    points_per_chunk : int, optional
        Grid points per task (default: about 8 tasks per worker, at most 500 points).
    progress : bool
        Show a progress bar.

    Returns
    -------
    xarray.Dataset
        dims: one per varied key; variables ``critical_wind_speed`` [m s-1] (NaN where
        nothing goes unstable up to ``analysis.wind_speed.stop``), ``mode``,
        ``structural_mode`` (-1 where stable), ``plane`` and ``frequency`` [Hz].
    """
    vary = _check_vary(params, vary, case)
    keys = tuple(vary)
    shape = tuple(v.size for v in vary.values())
    n_points = int(np.prod(shape))
    client, cluster = _client(workers, scheduler)
    try:
        n_workers = max(1, len(client.scheduler_info()["workers"]))
        ppc = points_per_chunk or max(1, min(500, n_points // (8 * n_workers)))
        # chunk the leading dimensions so that a chunk holds about ppc points
        chunks, left = [], ppc
        for n in reversed(shape):
            c = max(1, min(n, left))
            chunks.insert(0, c)
            left = max(1, left // n)
        data = params.model_dump(mode="json")
        attrs = _attrs(params, case, keys)
        if output is None:
            res = _lazy(vary, data, case, tuple(chunks), slice(None))
            fut = client.compute([r.data for r in res])
            if progress:
                _progress(fut)
            return _dataset(vary, [f.result() for f in fut], attrs)
        return _stream(client, vary, data, case, tuple(chunks), attrs, Path(output), progress,
                       slab_points=8 * n_workers * ppc)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


#: The output variables of a sweep: name -> (attrs); dtypes follow _block's outputs.
_VARIABLES = {
    "critical_wind_speed": {"units": "m s-1", "long_name": "critical mean wind speed U_cr(z_e)"},
    "mode": {"units": "1", "long_name": "system mode that goes unstable", "flag_values": -1,
             "flag_meanings": "stable_in_range"},
    "structural_mode": {"units": "1", "long_name": "dominant structural mode at onset", "flag_values": -1,
                        "flag_meanings": "stable_in_range"},
    "plane": {"long_name": "dominant plane at onset ('' where stable)"},
    "frequency": {"units": "Hz", "long_name": "damped frequency at onset"},
}
_DTYPES = tuple(np.dtype(t) for t in (np.float64, np.int32, np.int32, "<U1", np.float64))


def _coords(vary):
    return {k: (k, v, {"long_name": f"varied parameter {k}"}) for k, v in vary.items()}


def _dataset(vary, arrays, attrs) -> xr.Dataset:
    keys = tuple(vary)
    return xr.Dataset({n: (keys, a, at) for (n, at), a in zip(_VARIABLES.items(), arrays)},
                      coords=_coords(vary), attrs=attrs)


def _lazy(vary, data, case, chunks, rows: slice):
    """The five outputs over the grid rows `rows` of the first key, as lazy dask arrays.

    Only these rows' grid exists in the client, so a streamed sweep never holds the whole grid.
    """
    import dask.array as da

    keys = tuple(vary)
    values = list(vary.values())
    values[0] = values[0][rows]
    grids = np.meshgrid(*values, indexing="ij")
    inputs = [xr.DataArray(da.from_array(g, chunks=chunks), dims=keys) for g in grids]
    return _apply(inputs, data, keys, case)


def _apply(inputs, data, keys, case):
    """apply_ufunc over the dask-chunked grid: one task a chunk, five outputs."""
    from functools import partial

    return xr.apply_ufunc(partial(_block, data, keys, case), *inputs, dask="parallelized",
                          output_core_dims=[[]] * 5, output_dtypes=list(_DTYPES))


def _attrs(params, case, keys):
    from . import __version__

    return {
        "title": f"gallopkit sweep: {params.name}, case {case}",
        "case": case,
        "varied": " ".join(keys),
        "params": params_to_yaml(params),
        "gallopkit_version": __version__,
        "modal_method": params.analysis.modal_method,
        "n_modes": params.analysis.n_modes,
        "search_limit_m_s": float(params.analysis.wind_speed.stop),
    }


def _progress(fut):
    from distributed import progress

    progress(fut)


def _stream(client, vary, data, case, chunks, attrs, path: Path, progress: bool, slab_points: int) -> xr.Dataset:
    """Compute the sweep slab by slab along its first dimension and write each slab into a
    netCDF file as it completes; two slabs are in flight at a time and each slab's graph is
    built only when it is submitted, so the client holds no more than two slabs whatever the
    size of the sweep. The file is written beside `path` and replaces it only when complete."""
    import h5netcdf

    from .dataset import temporary_beside

    keys = list(vary)
    shape = [v.size for v in vary.values()]
    row = int(np.prod(shape[1:])) if len(shape) > 1 else 1
    rows = max(1, slab_points // row)
    slabs = [slice(i, min(i + rows, shape[0])) for i in range(0, shape[0], rows)]
    tmp = temporary_beside(path)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=int(np.prod(shape)), unit="point", desc="sweep")
    try:
        with h5netcdf.File(tmp, "w") as f:
            f.attrs.update(attrs)
            for k, v in vary.items():
                f.dimensions[k] = v.size
                var = f.create_variable(k, (k,), v.dtype)
                var[:] = v
                var.attrs["long_name"] = f"varied parameter {k}"
            for (n, at), dt in zip(_VARIABLES.items(), _DTYPES):
                # the one-letter plane as fixed-width UTF-8 (xarray decodes it to str): a
                # variable-length string would put every element on HDF5's global heap,
                # whose memory grows with the sweep
                var = f.create_variable(n, tuple(keys), "S1" if dt.kind == "U" else dt)
                var.attrs.update(at)
                if dt.kind == "U":
                    var.attrs["_Encoding"] = "utf-8"

            def submit(sl):
                return client.compute([r.data for r in _lazy(vary, data, case, chunks, sl)])

            pending = [(slabs[0], submit(slabs[0]))]
            for k in range(len(slabs)):
                if k + 1 < len(slabs):
                    pending.append((slabs[k + 1], submit(slabs[k + 1])))
                sl, futs = pending.pop(0)
                for n, fut in zip(_VARIABLES, futs):
                    val = fut.result()
                    f.variables[n][sl] = val.astype("S1") if val.dtype.kind == "U" else val
                if bar is not None:
                    bar.update((sl.stop - sl.start) * row)
        os.replace(tmp, path)
    finally:
        if bar is not None:
            bar.close()
        if os.path.exists(tmp):
            os.unlink(tmp)
    return xr.open_dataset(path, engine="h5netcdf")
