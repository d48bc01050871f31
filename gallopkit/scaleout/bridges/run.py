"""A whole bridge on dask.distributed: one task per stay, results streamed to disk, resumable
(the Bridges page of the docs; ``gallopkit bridge``).

:func:`run_bridge` computes every stay (:func:`gallopkit.scaleout.bridges.stay.solve_stay`) on a
:class:`distributed.LocalCluster` of its own, on an existing scheduler (any
dask.distributed deployment: dask-jobqueue, Kubernetes), or in this process
(``workers=0``). A few stays are in flight at a time; each finished stay is written at
once to ``OUTPUT.partial/`` (one checksummed slab a stay, the store of
:mod:`gallopkit.scaleout.sweep`), so the client's memory does not grow with the bridge and an
interrupted run keeps the stays it finished: ``resume=True`` continues from them, and
the file is then the same, byte for byte, as that of an uninterrupted run. A stay whose
computation raises is recorded (``status`` 1, ``failure_reason``) and the others complete.

Stays whose inputs are identical (the mirrored stays of a symmetric bridge: the same cable row
and the same own damper, the other sections being shared) are computed once
(:func:`twin_groups`): a stay's arrays depend on nothing else, so its twins take a copy of them,
the same bytes as computing each. A stay that failed, or one of whose samples failed, is not
copied: each twin is then computed on its own (a failure's reason may name its stay).
"""
from __future__ import annotations

import dataclasses
import json
import os
from collections import deque
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from gallopkit._version import __version__
from gallopkit import references
from gallopkit.files.netcdf import CHECKSUMS_ATTR, CRC_ATTR, FileIntegrityError, cf_attributes, seal
from gallopkit.files.interrupts import interruptible, uninterrupted
from gallopkit.files.temporaries import temporary_beside
from gallopkit.parameters.messages import ParameterError
from gallopkit.scaleout.cluster import client_for, close_client
from gallopkit.files.slabs import slab_store
from gallopkit.scaleout.bridges.spec import Bridge, bridge_uncertain_params, cable_table_csv
import gallopkit.vocabulary as vocabulary
from gallopkit.scaleout.bridges.stay import STAY_VARIABLES, checked_mask, failed_stay, solve_stay, stay_shapes
from gallopkit.scaleout.bridges.fragility import (DAMPER_STATES, FRAGILITY_VARIABLES, bridge_samples, bridge_variables,
                                                  check_samples, failed_fragility, stay_fragility)

__all__ = ["run_bridge", "bridge_dataset", "twin_groups", "summary_rows", "summary_text", "summary_header", "summary_line",
           "stay_row", "id_width"]

#: Stays in flight per worker.
_PER_WORKER = 2

#: The attributes of the stays' variables (the one table, :mod:`gallopkit.vocabulary`), with
#: what each means in a bridge's dataset.
_COMMENTS = {
    "critical_wind_speed": "with the installed damper (NaN: stable up to the search limit, or failed)",
    "damping_ratio": "of each structural mode with the installed damper (inherent included)",
    "scruton_number": "with the installed damper",
    "status": "of the stay",
}
_FRAGILITY_COMMENT = ("of the stay at design.wind_speed over the samples of the uncertainty: block: "
                      "P(min over yaws and cases of U_cr < U_d), per damper_state (docs/theory.md (U6))")
_COMMENTS.update({"probability": _FRAGILITY_COMMENT, "ci_low": _FRAGILITY_COMMENT, "ci_high": _FRAGILITY_COMMENT,
                  "samples": "of the stay, per damper_state (0: not computed)", "failed": "of the stay, per damper_state"})
_ATTRS = {name: vocabulary.attrs(name, _COMMENTS.get(name)) for name in (*STAY_VARIABLES, *FRAGILITY_VARIABLES)}
_INPUTS = {"length": "m", "tension": "N", "mass_per_length": "kg m-1", "width": "m", "inclination": "deg",
           "anchorage_height": "m"}


def _safe(bridge: Bridge, i: int) -> dict:
    """solve_stay (and, with samples, its fragility), a failure recorded with its reason (never
    raised to the client)."""
    try:
        out = solve_stay(bridge, i)
        if bridge.samples:
            out.update(stay_fragility(bridge, i, out))
        return out
    except (KeyboardInterrupt, SystemExit):
        raise
    except Exception as exc:  # noqa: BLE001 - any error of one stay is that stay's result
        return _failed(bridge, f"{type(exc).__name__}: {exc}")


def _failed(bridge: Bridge, reason: str) -> dict:
    """The arrays of a stay that failed (:func:`failed_stay`; its fragility not computed)."""
    out = failed_stay(bridge, reason)
    if bridge.samples:
        out.update(failed_fragility(bridge, "not computed: the stay failed"))
    return out


def _identity(bridge: Bridge) -> dict:
    text = bridge.to_yaml() + "\n# stays\n" + cable_table_csv(bridge.stays, bridge.cables_source)
    grid = [] if not bridge.samples else [["samples", "int64", [int(bridge.samples)]],
                                          ["seed", "int64", [int(bridge.seed)]]]
    return {"gallopkit_version": __version__, "case": "bridge", "params": text, "grid": grid}


def run_bridge(bridge: Bridge, *, output=None, workers: int | None = None, scheduler: str | None = None,
               resume: bool = False, progress: bool = False, on_stay=None, samples: int | None = None,
               seed: int = 0) -> xr.Dataset:
    """Every stay of `bridge` (module docstring).

    Parameters
    ----------
    bridge : Bridge
        From :func:`gallopkit.scaleout.bridges.load_bridge`.
    output : path, optional
        netCDF file, written (checksummed, atomically) when every stay is done; meanwhile
        the finished stays are in ``OUTPUT.partial/``.
    workers : int, optional
        Workers of a local cluster (default one per core); 0 computes in this process.
    scheduler : str, optional
        Address of an existing dask.distributed scheduler (``tcp://host:8786``).
    resume : bool
        Continue the interrupted run of `output` from its finished stays (the inputs must
        be the same).
    progress : bool
        A progress bar on stderr.
    on_stay : callable, optional
        Called as ``on_stay(i, arrays)`` as each stay finishes (in the order they finish; not
        for the stays a resumed run found done), e.g. to print its row (:func:`stay_row`).
    samples : int, optional
        With an ``uncertainty:`` block in the bridge file (required then): the samples of the
        block a stay, for each stay's probability of galloping below ``design.wind_speed`` with
        the installed and the sized damper (:mod:`gallopkit.scaleout.bridges.fragility`).
    seed : int
        Seed of the samples' scrambled Sobol' points.

    Returns
    -------
    xarray.Dataset
        :func:`bridge_dataset`.
    """
    if resume and output is None:
        raise ParameterError("resume: give the output file of the interrupted bridge run")
    check_samples(bridge, samples, seed)
    if samples:
        bridge = dataclasses.replace(bridge, samples=int(samples), seed=int(seed))
    if workers is not None and scheduler is not None:
        raise ParameterError(f"workers = {workers}: applies to a local cluster only; with a scheduler its "
                             "workers are used")
    if scheduler is not None:  # before anything starts (a progress bar, the store)
        from gallopkit.scaleout.cluster import check_scheduler

        check_scheduler(str(scheduler))
    output = None if output is None else Path(output)
    with interruptible(), slab_store(output, _identity(bridge), kind="bridge", resume=resume) as store:
        results = _compute(bridge, store, workers, scheduler, progress, on_stay)
        if output is None:
            return bridge_dataset(bridge, results)
        _write(bridge, store, output)
        ds = xr.open_dataset(output, engine="h5netcdf")  # lazily; HDF5 checks each chunk it reads
        for key in (CHECKSUMS_ATTR, CRC_ATTR):
            ds.attrs.pop(key, None)
        return ds


def twin_groups(bridge: Bridge, todo) -> dict[int, list[int]]:
    """The stays of `todo` whose inputs are identical, grouped: {first stay: the others, in
    order}. A stay's arrays (:func:`solve_stay`, and its fragility) are a function of its cable
    row, its own damper and the bridge's shared sections alone; its id and table line enter
    only a failure's reason."""
    groups: dict[str, list[int]] = {}
    for i in todo:
        s = bridge.stays[i]
        key = json.dumps([s.cable, s.damper_position, s.damper_coefficient], sort_keys=True, default=repr)
        groups.setdefault(key, []).append(i)
    return {g[0]: g[1:] for g in groups.values()}


def _copyable(res: dict) -> bool:
    """A stay's arrays hold for its twins: it did not fail, nor did any of its samples (a
    failure's reason may name the stay; a state not computed for want of a damper does not)."""
    reasons = np.asarray(res.get("sample_failure_reason", np.array([], "<U1"))).ravel()
    return int(res["status"]) == 0 and all(r == "" or r.startswith("not computed") for r in reasons.tolist())


def _compute(bridge: Bridge, store, workers, scheduler, progress, on_stay=None) -> list[dict]:
    n = len(bridge.stays)
    done: dict[int, dict] = {}
    if store is not None:
        store.begin(slab_rows=1, n_rows=n)
        for k in list(store.done):
            slab = store.load(k)
            if slab is None or set(slab) != set(bridge_variables(bridge)):
                print(f"gallopkit: stay {k} in {store.dir} is damaged; computing it again", file=sys.stderr,
                      flush=True)
                store.done.pop(k)
            else:
                done[k] = None  # read again when the file is written, one stay at a time
    todo = [i for i in range(n) if i not in done]
    twins = twin_groups(bridge, todo)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n, initial=n - len(todo), unit="stay", desc="bridge", file=sys.stderr)

    def record(i, res):
        if store is not None:
            store.store(i, res)  # on disk at once: an interruption keeps it
            done[i] = None  # loaded again at the end: the client holds no more than the stays in flight
        else:
            done[i] = res
        if bar is not None:
            bar.update(1)
        if on_stay is not None:
            on_stay(i, res)

    def keep(i, res) -> list[int]:
        """Record stay `i` and its twins; the twins still to compute (those of a failed stay)."""
        res = {k: np.asarray(v) for k, v in res.items()}
        record(i, res)
        others = twins.pop(i, [])
        if not _copyable(res):
            return others  # each computed on its own
        for j in others:
            record(j, {k: v.copy() for k, v in res.items()})
        return []

    try:
        if workers == 0 and scheduler is None:
            queue = deque(twins)
            while queue:
                i = queue.popleft()
                queue.extend(keep(i, _safe(bridge, i)))
        elif twins:
            _distributed(bridge, list(twins), workers, scheduler, keep)
    finally:
        if bar is not None:
            bar.close()
    return None if store is not None else [done[i] for i in range(n)]


def _load(bridge: Bridge, store, k: int) -> dict:
    slab = store.load(k)
    if slab is None:
        raise FileIntegrityError(f"{store.dir}: the stored result of stay {bridge.stays[k].id} was damaged while "
                                 "the bridge ran; run it again with --resume")
    return slab


def _write(bridge: Bridge, store, path: Path) -> None:
    """The netCDF file of :func:`bridge_dataset` written from the stored stays, one stay at a
    time (the client holds one stay, whatever the size of the bridge), into a temporary file
    beside `path` that replaces it when complete; the partial store goes with it. The same
    stays give the same bytes, however many runs computed them."""
    import h5netcdf

    n = len(bridge.stays)
    one_case = len(bridge.cases) == 1
    variables = bridge_variables(bridge)
    widths = {name: 1 for name, (_, dt, _) in variables.items() if np.dtype(dt).kind == "U"}
    for k in range(n):  # every stored stay verified, and the widths of its texts
        slab = _load(bridge, store, k)
        for name in widths:
            widths[name] = max(widths[name], _utf8_width(slab[name]))
    coords, extra, attrs = _frame(bridge)
    tmp = temporary_beside(path)
    try:
        with h5netcdf.File(tmp, "w") as f:
            f.attrs.update(attrs)
            for name, (dim, values, at) in coords.items():
                f.dimensions[dim] = values.size
            for name, (dim, values, at) in coords.items():
                _variable(f, name, (dim,), values, at, (values.size,))
            for name, (dims, values, at) in extra.items():
                _variable(f, name, dims, values, at, values.shape)
            rows = min(n, 16)
            for name, (dims, dt, _) in variables.items():
                d = ("cable", *[x for x in dims if not (one_case and x == "case")])
                shape = tuple(f.dimensions[x].size for x in d)
                kind = f"S{widths[name]}" if name in widths else np.dtype(dt)
                var = f.create_variable(name, d, kind, chunks=(rows, *shape[1:]), fletcher32=True)
                var.attrs.update(_ATTRS[name])
                if name in widths:
                    var.attrs["_Encoding"] = "utf-8"
            for k in range(n):
                slab = _load(bridge, store, k)
                for name, (dims, dt, _) in variables.items():
                    val = np.asarray(slab[name]).astype(dt)
                    if one_case and "case" in dims:
                        val = val.take(0, axis=dims.index("case"))
                    f.variables[name][k] = np.char.encode(val, "utf-8") if name in widths else val
        seal(tmp)
        with uninterrupted():
            os.replace(tmp, path)
            store.remove()
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _utf8_width(values) -> int:
    return max([1] + [len(str(x).encode("utf-8")) for x in np.asarray(values).ravel()])


def _variable(f, name, dims, values, attrs, chunks) -> None:
    """A variable of the file, written whole (texts as fixed-width UTF-8, as the sweep's)."""
    values = np.asarray(values)
    if values.dtype.kind == "U":
        var = f.create_variable(name, dims, f"S{_utf8_width(values)}", chunks=chunks, fletcher32=True)
        var[...] = np.char.encode(values, "utf-8")
        var.attrs["_Encoding"] = "utf-8"
    else:
        var = f.create_variable(name, dims, values.dtype, chunks=chunks, fletcher32=True)
        var[...] = values
    var.attrs.update(attrs)


def _distributed(bridge, todo, workers, scheduler, keep) -> None:
    from distributed import as_completed

    client, cluster = client_for(workers, scheduler)
    try:
        n_workers = max(1, len(client.scheduler_info()["workers"]))
        # the longest stays first (they cost most): the last tasks are short, and no worker
        # idles long at the end; the results are stored by stay, so the order changes no byte
        queue = sorted(todo, key=lambda i: -float(bridge.stays[i].cable["length"]))
        flight = {}

        def submit():
            # each task carries its own stay (a few kB), not a scattered bridge: a worker that
            # dies then takes only its own stay with it
            i = queue.pop(0)
            fut = client.submit(_safe, dataclasses.replace(bridge, stays=(bridge.stays[i],)), 0, pure=False)
            flight[fut] = i

        for _ in range(min(len(queue), _PER_WORKER * n_workers + 1)):
            submit()
        pending = as_completed(list(flight), loop=client.loop)
        for fut in pending:
            i = flight.pop(fut)
            try:
                res = fut.result()
            except (KeyboardInterrupt, SystemExit):
                raise
            except Exception as exc:  # noqa: BLE001 - a worker died under this stay
                res = _failed(bridge, f"{type(exc).__name__} on the cluster: {exc}")
            fut.release()
            queue.extend(keep(i, res))  # (the twins of a failed stay, to compute on their own)
            while queue and len(flight) < _PER_WORKER * n_workers + 1:
                submit()
                pending.add(list(flight)[-1])
    finally:
        close_client(client, cluster)


def _frame(bridge: Bridge):
    """The coordinates, the stays' inputs and the attributes of a bridge's dataset."""
    sizes = stay_shapes(bridge)
    coords = {
        "cable": ("cable", np.array([s.id for s in bridge.stays]), {"long_name": "stay id"}),
        "yaw": ("yaw", bridge.yaws, vocabulary.attrs("yaw")),
        "plane": ("plane", np.array(["x", "y"]), vocabulary.attrs("plane")),
        "structural_mode": ("structural_mode", np.arange(1, sizes["structural_mode"] + 1),
                            vocabulary.attrs("structural_mode", "of each plane")),
        "coefficient": ("coefficient", bridge.design.coefficients.factors(),
                        {"units": "1", "long_name": "sizing coefficient over c_opt,1 (Krenk optimum of mode 1)"}),
    }
    if sizes["case"] > 1:
        coords["case"] = ("case", np.array(bridge.cases), vocabulary.attrs("case"))
    if bridge.samples:
        coords["damper_state"] = ("damper_state", np.array(DAMPER_STATES), vocabulary.attrs("damper_state"))
        coords["sample"] = ("sample", np.arange(int(bridge.samples)), {"units": "1", "long_name": "sample index"})
    extra = {"scruton_checked": (("plane", "structural_mode"), checked_mask(bridge).astype(np.int8),
                                 {"units": "1", "long_name": "1 where the Scruton limit applies (design.scruton_modes "
                                                             "of the planes the damper law acts in)"})}
    for col in _INPUTS:  # units and names of the vocabulary (the test holds them to _INPUTS' units)
        extra[col] = (("cable",), np.array([s.cable[col] for s in bridge.stays], float), vocabulary.attrs(col))
    if bridge.samples:  # the sampled inputs, as the fragility command writes them
        from gallopkit.scaleout.fragility import sampled_inputs

        block = bridge_uncertain_params(bridge, 0).uncertainty
        keys, x = bridge_samples(bridge)
        extra.update(sampled_inputs(block, x))
    an = bridge.study["analysis"]
    attrs = {
        "title": f"gallopkit bridge: {bridge.name}",
        **cf_attributes("every stay of a bridge: critical speeds over yaw, Scruton numbers, damper sizing "
                        "(gallopkit bridge)", f"bridge {bridge.name}, {len(bridge.stays)} stays"),
        "gallopkit_version": __version__,
        "bridge": bridge.to_yaml(),
        "cables_source": bridge.cables_source,
        "cases": " ".join(bridge.cases),
        "modal_method": an["modal_method"],
        "n_modes": int(an["n_modes"]),
        "search_limit_m_s": float(an["wind_speed"]["stop"]),
        "design_wind_speed_m_s": float(bridge.design.wind_speed),
        "scruton_min": float(bridge.design.scruton_min),
        "reference": "; ".join(references.full(k) for k in (references.PAPER_KEY, "krenk2000", "pti_dc45_2018")),
    }
    if bridge.samples:
        from gallopkit.scaleout.fragility import CONFIDENCE

        attrs.update({"uncertain": " ".join(keys), "samples_per_stay": int(bridge.samples), "seed": int(bridge.seed),
                      "sampling": "scrambled Sobol' points (scipy.stats.qmc)"
                                  + (", Iman-Conover rank correlation" if block.rank_correlation is not None else ""),
                      "interval": f"Wilson score interval at {CONFIDENCE:g} of a binomial proportion; with "
                                  "quasi-random points a guide of the sampling error (docs/theory.md (U2))"})
    return coords, extra, attrs


def bridge_dataset(bridge: Bridge, results: list[dict]) -> xr.Dataset:
    """The bridge's dataset from the stays' arrays, in stay order (the Bridges page of the docs, the dataset).

    dims ``cable`` (the stay ids), ``yaw`` [deg], ``structural_mode`` (1..N), ``plane`` (x, y),
    ``coefficient`` (the sizing grid, as multiples of c_opt,1) and ``case`` when
    ``analysis.cases`` has more than one. (A run with an output file writes the same
    variables to it stay by stay, :func:`_write`.)
    """
    one_case = len(bridge.cases) == 1
    coords, extra, attrs = _frame(bridge)
    data = dict(extra)
    for name, (dims, dt, _fill) in bridge_variables(bridge).items():
        arr = np.stack([np.asarray(r[name]).astype(dt) for r in results])
        d = ("cable", *dims)
        if one_case and "case" in dims:
            arr = arr.take(0, axis=1 + dims.index("case"))
            d = tuple(x for x in d if x != "case")
        data[name] = (d, arr, _ATTRS[name])
    return xr.Dataset(data, coords=coords, attrs=attrs)


def summary_rows(ds: xr.Dataset) -> list[dict]:
    """One dict per stay (the text table and ``--json``)."""
    def num(x):
        x = float(x)
        return None if np.isnan(x) else x

    rows = []
    for k, sid in enumerate(ds.cable.values):
        v = {n: ds[n].values[k] for n in ("length", "inclination", "lowest_critical_speed", "governing_yaw",
                                            "meets_design", "required_coefficient", "optimal_coefficient",
                                            "governing_criterion", "sizing_note", "status", "failure_reason")}
        sc = ds.scruton_number.values[k][ds.scruton_checked.values.astype(bool)]
        rows.append({
            "id": str(sid), "length": num(v["length"]), "inclination": num(v["inclination"]),
            "lowest_critical_speed": num(v["lowest_critical_speed"]), "governing_yaw": num(v["governing_yaw"]),
            "min_scruton": num(np.nanmin(sc)) if np.isfinite(sc).any() else None,  # of the checked modes
            "meets_design": None if int(v["meets_design"]) < 0 else bool(v["meets_design"]),
            "required_coefficient": num(v["required_coefficient"]),
            "required_over_optimal": (num(v["required_coefficient"] / v["optimal_coefficient"])
                                      if np.isfinite(v["required_coefficient"]) else None),
            "governing_criterion": str(v["governing_criterion"]), "sizing_note": str(v["sizing_note"]),
            "status": "ok" if int(v["status"]) == 0 else "failed", "failure_reason": str(v["failure_reason"]),
        })
        if "gallops_below_design" in ds:  # P(min U_cr < U_d) with each damper (scaleout.bridges.fragility)
            rows[-1]["fragility"] = [
                {"damper_state": str(state), "probability": num(ds.probability.values[k, j]),
                 "ci_low": num(ds.ci_low.values[k, j]), "ci_high": num(ds.ci_high.values[k, j]),
                 "samples": int(ds.samples.values[k, j]), "failed": int(ds.failed.values[k, j])}
                for j, state in enumerate(ds.damper_state.values)]
    return rows


#: The columns of the per-stay table: heading, width, number format (one formatter, every row).
_TABLE = (("L [m]", 7, ".1f"), ("incl", 5, ".1f"), ("U_cr,min", 8, ".2f"), ("at yaw", 6, ".0f"),
          ("Sc_min", 7, ".2f"), ("meets", 5, ""), ("c_req [kN s/m]", 14, ".1f"), ("c/c_opt1", 8, ".3f"))
#: With the fragility: P(min U_cr < U_d) and the upper end of its 95 % interval, installed and sized.
_FRAGILITY_TABLE = (("P_f,inst", 8, ".3f"), ("hi95", 6, ".3f"), ("P_f,sized", 9, ".3f"), ("hi95", 6, ".3f"))


def id_width(ids) -> int:
    """Width of the table's stay column: the longest id, at least that of the heading."""
    return max([10] + [len(str(i)) for i in ids])


def summary_header(width: int = 10, lead: str = "", fragility: bool = False) -> str:
    """The heading of the per-stay table (`lead`: a column before the stay's, e.g. progress;
    `fragility`: the columns of the stays' probabilities of galloping below the design speed)."""
    table = _TABLE + (_FRAGILITY_TABLE if fragility else ())
    return lead + f"{'stay':<{width}} " + " ".join(f"{h:>{w}}" for h, w, _ in table) + "  governs"


def summary_line(r: dict, width: int = 10) -> str:
    """One row of :func:`summary_rows` in the table: every cell through the same formatter,
    so a row without a number (no feasible damper, a failed stay) keeps the columns."""
    ok = r["status"] == "ok"
    creq = None if r["required_coefficient"] is None else r["required_coefficient"] / 1e3
    meets = None if r["meets_design"] is None else ("yes" if r["meets_design"] else "no")
    low = r["lowest_critical_speed"] if r["lowest_critical_speed"] is not None else ("stable" if ok else None)
    values = (r["length"], r["inclination"], low, r["governing_yaw"], r["min_scruton"], meets, creq,
              r["required_over_optimal"])
    table = _TABLE
    if "fragility" in r:
        table = _TABLE + _FRAGILITY_TABLE
        values += tuple(x for f in r["fragility"] for x in (f["probability"], f["ci_high"]))
    if not ok:  # the stay's inputs only; why in the last column
        values = values[:2] + (None,) * (len(values) - 2)
        gov = f"failed: {r['failure_reason']}"
    else:
        gov = r["governing_criterion"] + (f" ({r['sizing_note']})" if r["sizing_note"] else "")
    cells = []
    for (_, w, fmt), v in zip(table, values):
        text = "-" if v is None else (v if isinstance(v, str) else format(v, fmt))
        cells.append(f"{text:>{w}}")
    return f"{r['id']:<{width}} " + " ".join(cells) + f"  {gov}"


def summary_text(ds: xr.Dataset) -> str:
    """The per-stay summary as a text table, in stay order."""
    width = id_width(ds.cable.values)
    head = summary_header(width, fragility="gallops_below_design" in ds)
    return "\n".join([head, "-" * len(head)] + [summary_line(r, width) for r in summary_rows(ds)])


def stay_row(bridge: Bridge, i: int, result: dict) -> dict:
    """The :func:`summary_rows` row of stay `i` from its computed arrays (a run's ``on_stay``)."""
    one = dataclasses.replace(bridge, stays=(bridge.stays[i],))
    return summary_rows(bridge_dataset(one, [result]))[0]
