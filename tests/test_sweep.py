"""Sweeps on dask.distributed: a small sweep equals the pointwise results exactly."""
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

import gallopkit
from gallopkit.params import ParameterError
from gallopkit.sweep import parse_vary, sweep
from gallopkit.system import critical_wind_speed

from conftest import PAPER


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as c:
        yield c


VARY = {"dampers.0.position": np.array([0.03, 0.08]), "dampers.0.coefficient": np.array([1.5e5, 4e5, 9e5])}


def test_small_sweep_equals_pointwise_exactly(cluster, tmp_path):
    p = gallopkit.load_params(PAPER)
    ds = sweep(p, VARY, case="1.i", scheduler=cluster.scheduler_address, output=tmp_path / "s.nc",
               points_per_chunk=2, progress=False)
    assert ds.critical_wind_speed.dims == ("dampers.0.position", "dampers.0.coefficient")
    assert ds.attrs["case"] == "1.i" and "tension: 3690000.0" in ds.attrs["params"]
    for i, pos in enumerate(VARY["dampers.0.position"]):
        for j, c in enumerate(VARY["dampers.0.coefficient"]):
            q = gallopkit.load_params(PAPER, {"dampers.0.position": float(pos), "dampers.0.coefficient": float(c)})
            r = critical_wind_speed(q, "1.i")
            assert float(ds.critical_wind_speed[i, j]) == r.speed  # bit for bit
            assert int(ds["mode"][i, j]) == r.system_mode
            assert str(ds.plane.values[i, j]) == r.plane
    ds.close()


def test_sweep_in_memory_local_cluster_and_stable_points():
    """A sweep on its own local cluster, kept in memory; a point stable up to the search
    limit is NaN with mode -1."""
    p = gallopkit.load_params(PAPER, ["analysis.wind_speed.stop=40"])
    ds = sweep(p, {"dampers.0.position": [0.02, 0.08]}, case="1.i", workers=1, progress=False)
    low = critical_wind_speed(gallopkit.load_params(PAPER, ["analysis.wind_speed.stop=40",
                                                            "dampers.0.position=0.02"]), "1.i")
    assert low.speed is not None and float(ds.critical_wind_speed[0]) == low.speed
    assert np.isnan(ds.critical_wind_speed[1]) and int(ds["mode"][1]) == -1 and str(ds.plane.values[1]) == ""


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


def test_cli_sweep(tmp_path, cluster):
    out = tmp_path / "cli.nc"
    r = subprocess.run([sys.executable, "-m", "gallopkit", "sweep", str(PAPER), "--vary", "dampers.0.position=0.04:0.08:2",
                        "--case", "1.ii", "--scheduler", cluster.scheduler_address, "--no-progress", "-o", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        q = gallopkit.load_params(PAPER, {"dampers.0.position": 0.08})
        assert float(ds.critical_wind_speed[1]) == critical_wind_speed(q, "1.ii").speed
    bad = subprocess.run([sys.executable, "-m", "gallopkit", "sweep", str(PAPER), "--vary", "dampers.0.position=0:0.1:3",
                          "-o", str(tmp_path / "bad.nc")], capture_output=True, text=True)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and "dampers.0.position = 0.0" in bad.stderr
    assert not (tmp_path / "bad.nc").exists()
