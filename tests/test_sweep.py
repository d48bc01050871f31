"""Sweeps on dask.distributed: a small sweep equals the pointwise results exactly."""
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

import gallopkit
from gallopkit.parameters.messages import ParameterError
from gallopkit.scaleout.sweep import parse_vary, sweep
from gallopkit.galloping.critical import critical_wind_speed
from helpers_vocabulary import assert_vocabulary

from conftest import PAPER


#: The tests of the process cluster (a module fixture: started once) in an xdist group of
#: their own; the other tests of the module (the cheap in-process `inproc` cluster) in
#: conftest's module-fixtures group, beside them on the other worker.
CLUSTER = pytest.mark.xdist_group("sweep-cluster")


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as c:
        yield c


VARY = {"dampers.0.position": np.array([0.03, 0.08]), "dampers.0.coefficient": np.array([1.5e5, 4e5, 9e5])}


@CLUSTER
def test_small_sweep_equals_pointwise_exactly(cluster, tmp_path):
    p = gallopkit.load_params(PAPER)
    ds = sweep(p, VARY, case="1.i", scheduler=cluster.scheduler_address, output=tmp_path / "s.nc",
               points_per_chunk=2, progress=False)
    assert ds.critical_wind_speed.dims == ("dampers_0_position", "dampers_0_coefficient")
    # the coordinates: their units and meaning from the models, the dotted keys kept
    assert {k: (ds[k].attrs["units"], ds[k].attrs["parameter_key"]) for k in ds.coords} == {
        "dampers_0_position": ("1", "dampers.0.position"), "dampers_0_coefficient": ("N s m-1", "dampers.0.coefficient")}
    assert ds.attrs["case"] == "1.i" and "tension: 3690000.0" in ds.attrs["params"]
    for i, pos in enumerate(VARY["dampers.0.position"]):
        for j, c in enumerate(VARY["dampers.0.coefficient"]):
            q = gallopkit.load_params(PAPER, {"dampers.0.position": float(pos), "dampers.0.coefficient": float(c)})
            r = critical_wind_speed(q, "1.i")
            assert float(ds.critical_wind_speed[i, j]) == r.speed  # bit for bit
            assert int(ds.critical_mode[i, j]) == r.system_mode
            assert str(ds.critical_plane.values[i, j]) == r.plane
    assert_vocabulary(ds, expect=("critical_wind_speed", "critical_mode", "critical_structural_mode",
                                  "critical_plane", "critical_frequency", "status", "failure_reason"), complete=True)
    ds.close()


def test_sweep_in_memory_local_cluster_and_stable_points():
    """A sweep on its own local cluster, kept in memory; a point stable up to the search
    limit is NaN with mode -1."""
    p = gallopkit.load_params(PAPER, ["analysis.wind_speed.stop=40"])
    ds = sweep(p, {"dampers.0.position": [0.02, 0.08]}, case="1.i", workers=1, progress=False)
    low = critical_wind_speed(gallopkit.load_params(PAPER, ["analysis.wind_speed.stop=40",
                                                            "dampers.0.position=0.02"]), "1.i")
    assert low.speed is not None and float(ds.critical_wind_speed[0]) == low.speed
    assert np.isnan(ds.critical_wind_speed[1]) and int(ds.critical_mode[1]) == -1 and str(ds.critical_plane.values[1]) == ""


def test_sweep_in_this_process_with_workers_0_as_a_bridge(tmp_path):
    """workers=0 (one rule for sweep and bridge): no cluster, the same number bit for bit as
    the point computed alone, in memory and into a file."""
    p = gallopkit.load_params(PAPER)
    alone = critical_wind_speed(gallopkit.load_params(PAPER, ["dampers.0.position=0.05"]), "1.i")
    in_memory = sweep(p, {"dampers.0.position": [0.05]}, case="1.i", workers=0, progress=False)
    to_file = sweep(p, {"dampers.0.position": [0.05]}, case="1.i", workers=0, progress=False,
                    output=tmp_path / "s.nc")
    assert float(in_memory.critical_wind_speed[0]) == float(to_file.critical_wind_speed[0]) == alone.speed
    to_file.close()


def test_bad_vary_is_rejected_before_computing():
    p = gallopkit.load_params(PAPER)
    with pytest.raises(ParameterError, match=r"dampers\.0\.position = 1\.2"):
        sweep(p, {"dampers.0.position": [0.05, 1.2]}, workers=1)
    with pytest.raises(ParameterError, match="non-empty"):
        sweep(p, {"dampers.0.position": []}, workers=1)
    with pytest.raises(ParameterError, match="at least one KEY"):
        sweep(p, {}, workers=1)
    with pytest.raises(ParameterError, match="COUNT"):
        parse_vary(["dampers.0.position=0.1:0.2"])
    np.testing.assert_allclose(parse_vary(["cable.tension=3e6:4e6:3"])["cable.tension"], [3e6, 3.5e6, 4e6])


@CLUSTER
def test_cli_sweep(tmp_path, cluster, capfd):
    """One real ``python -m gallopkit sweep`` (the module entry point on a cluster); the
    refused and the failed-point runs through the CLI's main, in this process."""
    from gallopkit.cli import main

    out = tmp_path / "cli.nc"
    r = subprocess.run([sys.executable, "-m", "gallopkit", "sweep", str(PAPER), "--vary", "dampers.0.position=0.04:0.08:2",
                        "--case", "1.ii", "--scheduler", cluster.scheduler_address, "--no-progress", "-o", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        q = gallopkit.load_params(PAPER, {"dampers.0.position": 0.08})
        assert float(ds.critical_wind_speed[1]) == critical_wind_speed(q, "1.ii").speed
    capfd.readouterr()
    assert main(["sweep", str(PAPER), "--vary", "dampers.0.position=0:0.1:3", "-o", str(tmp_path / "bad.nc")]) == 2
    err = capfd.readouterr().err
    assert "Traceback" not in err and "dampers.0.position = 0.0" in err
    assert not (tmp_path / "bad.nc").exists()
    assert main(["sweep", str(PAPER), "--vary", "wind.reference_height=5:10:2", "--vary", "wind.roughness_length=0.3:8:2",
                 "--case", "1.ii", "--scheduler", cluster.scheduler_address, "--no-progress", "-o",
                 str(tmp_path / "clash.nc")]) == 0
    clash = capfd.readouterr()
    assert "1 of 4 point(s) failed" in clash.err and "Traceback" not in clash.err
    # the summary counts the failed point as failed, not as stable
    assert ", 1 point(s) failed" in clash.out and " 0 point(s) stable" in clash.out


def test_a_second_sweep_into_the_same_file_is_refused(tmp_path):
    import fcntl
    import os

    partial = tmp_path / "busy.nc.partial"
    partial.mkdir()
    fd = os.open(partial / "lock", os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)  # as a running sweep holds it
    try:
        with pytest.raises(ParameterError, match="another gallopkit sweep is writing it now"):
            sweep(gallopkit.load_params(PAPER), {"dampers.0.position": [0.05]}, output=tmp_path / "busy.nc",
                  workers=1, progress=False)
    finally:
        os.close(fd)


# ---------------------------------------------------------------------------------------
# Failed points, checksummed files, resume
@pytest.fixture(scope="module")
def inproc():
    """A cluster of one in-process worker (threads): cheap, and monkeypatches reach it."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as c:
        yield c


#: (5, 8) is refused by the parameters (a log profile needs z_e > z0); each value alone is valid.
CLASH = {"wind.reference_height": np.array([5.0, 10.0]), "wind.roughness_length": np.array([0.3, 8.0])}


def test_a_failing_point_is_recorded_and_the_rest_kept(inproc, tmp_path, capfd):
    p = gallopkit.load_params(PAPER)
    ds = sweep(p, CLASH, case="1.ii", scheduler=inproc.scheduler_address, output=tmp_path / "f.nc",
               points_per_chunk=1, progress=False)
    assert ds.status.values.tolist() == [[0, 1], [0, 0]]
    assert ds.status.attrs["flag_meanings"] == "ok failed"
    reason = str(ds.failure_reason.values[0, 1])
    assert reason.startswith("ParameterError: ") and "reference_height" in reason
    assert np.isnan(ds.critical_wind_speed[0, 1]) and int(ds.critical_mode[0, 1]) == -1
    assert [str(r) for r in ds.failure_reason.values.ravel()].count("") == 3
    for i, j in ((0, 0), (1, 0), (1, 1)):
        q = gallopkit.load_params(PAPER, {k: float(v[ij]) for (k, v), ij in zip(CLASH.items(), (i, j))})
        assert float(ds.critical_wind_speed[i, j]) == critical_wind_speed(q, "1.ii").speed
    ds.close()
    assert "1 of 4 point(s) failed" in capfd.readouterr().err
    assert gallopkit.files.verify(tmp_path / "f.nc") == "checksums"
    back = gallopkit.open(tmp_path / "f.nc")
    assert back.status.dtype == np.int8 and str(back.failure_reason.values[0, 1]) == reason


def test_a_refused_first_point_is_recorded_too(inproc, capfd):
    """The first point is built in the client to check the case; when the exact modes refuse
    that point (d/L = 0.19, eta = 1.9995: a damper-localised root in the band), it is one more
    failed point, not an abort of the sweep."""
    p = gallopkit.load_params(PAPER, {"analysis.modal_method": "exact"})
    c = 1.9995 * p.cable.impedance
    ds = sweep(p, {"dampers.0.position": [0.19, 0.08], "dampers.0.coefficient": [c]}, case="1.i",
               scheduler=inproc.scheduler_address, progress=False)
    assert ds.status.values.tolist() == [[1], [0]]
    assert "ill-conditioned" in str(ds.failure_reason.values[0, 0])
    assert np.isfinite(ds.critical_wind_speed[1, 0])
    assert "1 of 2 point(s) failed" in capfd.readouterr().err


def test_a_root_finder_failure_in_memory(inproc, monkeypatch, capfd):
    """Any exception of one point's computation (here the root finder's, monkeypatched into
    the in-process worker) fails that point only."""
    from gallopkit.galloping import critical as system
    from gallopkit.cable.modes import RootFindingError

    real = system.critical_steps

    def flaky(params, case, **kw):
        if params.dampers[0].position == 0.05:
            raise RootFindingError("Newton did not converge (for the test)")
        return (yield from real(params, case, **kw))

    monkeypatch.setattr(system, "critical_steps", flaky)
    ds = sweep(gallopkit.load_params(PAPER), {"dampers.0.position": [0.03, 0.05, 0.08]}, case="1.ii",
               scheduler=inproc.scheduler_address, points_per_chunk=1, progress=False)
    assert ds.status.values.tolist() == [0, 1, 0]
    assert str(ds.failure_reason.values[1]) == "RootFindingError: Newton did not converge (for the test)"
    assert np.isnan(ds.critical_wind_speed[1]) and not np.isnan(ds.critical_wind_speed[[0, 2]]).any()
    assert "1 of 3 point(s) failed" in capfd.readouterr().err


GRID = {"dampers.0.position": np.linspace(0.03, 0.09, 6)}


def _interrupted_sweep(p, out, monkeypatch, scheduler, case="1.ii"):
    """A sweep that stops (KeyboardInterrupt) after computing its slabs, before the file."""
    from gallopkit.scaleout import sweep as sweep_module

    def stop(*args, **kw):
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(sweep_module, "_assemble", stop)
        with pytest.raises(KeyboardInterrupt):
            sweep(p, GRID, case=case, scheduler=scheduler, output=out, points_per_chunk=1, progress=False)


def test_resume_checks_what_the_partial_sweep_was(inproc, tmp_path, monkeypatch, capfd):
    p = gallopkit.load_params(PAPER)
    out = tmp_path / "r.nc"
    _interrupted_sweep(p, out, monkeypatch, inproc.scheduler_address)
    partial = tmp_path / "r.nc.partial"
    assert (partial / "manifest.json").exists() and len(list(partial.glob("slab-*.npz"))) >= 1
    assert not out.exists() and not list(tmp_path.glob(".r.nc.*"))
    addr = inproc.scheduler_address
    q = gallopkit.load_params(PAPER, {"cable.tension": 3.7e6})
    with pytest.raises(ParameterError, match=r"different parameters \('tension: 3690000.0' there, 'tension: 3700000.0' here\)"):
        sweep(q, GRID, case="1.ii", scheduler=addr, output=out, progress=False, resume=True)
    with pytest.raises(ParameterError, match=r"different case \(1.ii there, 1.i here\)"):
        sweep(p, GRID, case="1.i", scheduler=addr, output=out, progress=False, resume=True)
    with pytest.raises(ParameterError, match=r"different grid of dampers.0.position \(6 values there, 5 here\)"):
        sweep(p, {"dampers.0.position": GRID["dampers.0.position"][:5]}, case="1.ii", scheduler=addr, output=out,
              progress=False, resume=True)
    with pytest.raises(ParameterError, match=r"different varied keys"):
        sweep(p, {"dampers.0.coefficient": [1e5, 2e5]}, case="1.ii", scheduler=addr, output=out, progress=False,
              resume=True)
    assert partial.exists(), "a refused resume keeps the partial sweep"
    capfd.readouterr()
    sweep(p, GRID, case="1.ii", scheduler=addr, output=out, points_per_chunk=1, progress=False, resume=True).close()
    assert "resuming the sweep from" in capfd.readouterr().err
    assert not partial.exists() and sorted(x.name for x in tmp_path.iterdir()) == ["r.nc"]
    ref = tmp_path / "ref" / "r.nc"
    sweep(p, GRID, case="1.ii", scheduler=addr, output=ref, points_per_chunk=1, progress=False).close()
    assert out.read_bytes() == ref.read_bytes(), "a resumed sweep writes the bytes of an uninterrupted one"


def test_without_resume_a_stale_partial_sweep_is_replaced(inproc, tmp_path, monkeypatch, capfd):
    p = gallopkit.load_params(PAPER)
    out = tmp_path / "s.nc"
    _interrupted_sweep(p, out, monkeypatch, inproc.scheduler_address, case="1.i")
    capfd.readouterr()
    ds = sweep(p, GRID, case="1.ii", scheduler=inproc.scheduler_address, output=out, points_per_chunk=1,
               progress=False)
    err = capfd.readouterr().err
    assert err.count("\n") == 1 and "replacing the partial sweep" in err and "--resume" in err
    assert ds.attrs["case"] == "1.ii" and not (tmp_path / "s.nc.partial").exists()
    ds.close()


def test_a_damaged_slab_is_computed_again(inproc, tmp_path, monkeypatch, capfd):
    p = gallopkit.load_params(PAPER)
    out = tmp_path / "d.nc"
    _interrupted_sweep(p, out, monkeypatch, inproc.scheduler_address)
    slab = sorted((tmp_path / "d.nc.partial").glob("slab-*.npz"))[0]
    data = bytearray(slab.read_bytes())
    data[len(data) // 2] ^= 0xFF
    slab.write_bytes(bytes(data))
    capfd.readouterr()
    sweep(p, GRID, case="1.ii", scheduler=inproc.scheduler_address, output=out, points_per_chunk=1,
          progress=False, resume=True).close()
    assert "is damaged; computing it again" in capfd.readouterr().err
    ref = tmp_path / "ref.nc"
    sweep(p, GRID, case="1.ii", scheduler=inproc.scheduler_address, output=ref, points_per_chunk=1,
          progress=False).close()
    assert out.read_bytes() == ref.read_bytes()


def test_a_sweep_that_fails_before_its_first_slab_leaves_no_folder(tmp_path):
    """A bad scheduler address fails before any slab is computed: nothing to resume, so the
    FILE.partial/ folder (lock and manifest) goes too."""
    p = gallopkit.load_params(PAPER)
    with pytest.raises(ValueError, match="notaurl"):
        sweep(p, {"dampers.0.position": [0.05, 0.06]}, scheduler="notaurl", output=tmp_path / "o.nc", progress=False)
    assert sorted(x.name for x in tmp_path.iterdir()) == []


@CLUSTER
def test_the_file_does_not_depend_on_the_number_of_workers(cluster, inproc, tmp_path):
    """Exact modes carry their roots point to point within a chunk (modes.carry_roots): the
    default chunk and slab layout is a function of the grid alone, so one worker and two
    write the same bytes."""
    p = gallopkit.load_params(PAPER, ["analysis.modal_method=exact", "analysis.n_modes=4"])
    grid = {"dampers.0.coefficient": np.linspace(3e4, 4e5, 16)}
    files = []
    for name, c in (("one", inproc), ("two", cluster)):
        files.append(tmp_path / f"{name}.nc")
        sweep(p, grid, case="1.ii", scheduler=c.scheduler_address, output=files[-1], progress=False).close()
    assert files[0].read_bytes() == files[1].read_bytes()


def test_workers_drop_only_the_shutdown_heartbeat_record():
    """The workers of our own cluster drop distributed's "Failed to communicate with scheduler
    during heartbeat" (a traceback printed after an interrupted or finished sweep when the
    scheduler closes first); every other record of the worker's logger passes."""
    import logging

    from gallopkit.scaleout.cluster import _shutdown_heartbeat

    def record(msg):
        return logging.LogRecord("distributed.worker", logging.ERROR, __file__, 1, msg, None, None)

    assert not _shutdown_heartbeat(record("Failed to communicate with scheduler during heartbeat."))
    assert _shutdown_heartbeat(record("Compute Failed"))
    assert _shutdown_heartbeat(record("Worker stream died during communication"))


def test_our_workers_keep_glibcs_malloc_thresholds(monkeypatch):
    """The workers of a LocalCluster of our own are spawned without dask's MALLOC_TRIM_THRESHOLD_
    (the other variables kept), and the caller's dask configuration is left as it was."""
    import dask
    import distributed

    from gallopkit.scaleout import cluster

    seen = {}

    def fake(**kwargs):
        seen.update(dask.config.get("distributed.nanny.pre-spawn-environ"))
        return "cluster"

    monkeypatch.setattr(distributed, "LocalCluster", fake)
    before = dict(dask.config.get("distributed.nanny.pre-spawn-environ"))
    assert cluster.local_cluster(2) == "cluster"
    assert "MALLOC_TRIM_THRESHOLD_" not in seen
    assert seen == {k: v for k, v in before.items() if k != "MALLOC_TRIM_THRESHOLD_"}
    assert dask.config.get("distributed.nanny.pre-spawn-environ") == before
