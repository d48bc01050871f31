"""Whole bridges (gallopkit.scaleout.bridges, docs/bridges.md): a small bridge equals the pointwise
results, the distributed run equals the in-process one, a failed stay is recorded and the
rest completes, an interrupted run resumes to the bytes of an uninterrupted one, and the
cable table and the generator are checked."""
from __future__ import annotations

import io
import json
import math
import os
import signal
import sys
from pathlib import Path

import numpy as np
import pytest

import gallopkit
from gallopkit.scaleout.bridges import load_bridge, run_bridge
from gallopkit.scaleout.bridges.geometry import fan_stays
from gallopkit.scaleout.bridges.geometry import FanGeometry
from gallopkit.cli import main
from gallopkit.galloping.criteria import scruton_number
from gallopkit.parameters.messages import ParameterError
from gallopkit.parameters.validate import parse_params
from gallopkit.structure.bases import mode_table
from gallopkit.galloping.critical import critical_wind_speed
from helpers_vocabulary import assert_vocabulary

GALLOPKIT = Path(sys.executable).parent / "gallopkit"

CABLES = """\
# source: test stays of gallopkit's test suite (illustrative)
id,length [m],tension [N],mass_per_length [kg/m],width [m],inclination [deg],anchorage_height [m],damper_position,damper_coefficient
A,215.11,3.69e6,98.6,0.2,20.0,10.0,,
B,120.0,2.5e6,60.0,0.18,35.0,12.0,0.03,60000
C,70.0,1.8e6,45.0,0.16,60.0,10.0,,
"""
STUDY = {
    "dampers": [{"plane": "y", "position": 0.04, "coefficient": "optimal"},
                {"plane": "x", "position": 0.04, "coefficient": "optimal"}],
    "wind": {"profile": "log", "roughness_length": 0.3, "reference_height": 10.0, "air_density": 1.25},
    "aerodynamics": {"source": "Gjelstrup et al. (2012), ice-accreted cable", "drag": 0.95, "lift": 0.23,
                     "drag_slope": 1.77, "lift_slope": -2.43},
    "analysis": {"n_modes": 4, "modal_method": "exact", "cases": ["full"],
                 "wind_speed": {"start": 0.0, "stop": 100.0, "step": 0.5}},
}
DESIGN = {"wind_speed": 30.0, "scruton_min": 10.0, "scruton_modes": 2,
          "yaw": {"start": 30.0, "stop": 150.0, "count": 3}, "damper_position": 0.03,
          "coefficients": {"start": 0.05, "stop": 1.0, "count": 4, "rtol": 0.05}}
DEFAULTS = {"structural_damping_ratio": 0.0005}


def write_bridge(folder: Path, design=None, cables=CABLES, study=None) -> Path:
    import yaml

    (folder / "cables.csv").write_text(cables)
    data = {"name": "test-bridge", "bridge": {"cables": "cables.csv"}, "cable": DEFAULTS,
            "design": design or DESIGN, **(study or STUDY)}
    path = folder / "bridge.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bridge")
    path = write_bridge(folder)
    b = load_bridge(path)
    return path, b, run_bridge(b, workers=0)


def stay_study(row: dict, dampers, yaw=None) -> gallopkit.Params:
    """The study of one stay written out by hand (what the bridge must reproduce)."""
    cable = {k: row[k] for k in ("length", "tension", "mass_per_length", "width", "inclination",
                                 "anchorage_height")}
    wind = {**STUDY["wind"], **({} if yaw is None else {"yaw": float(yaw)})}
    return parse_params({"name": "pointwise", "cable": {**cable, **DEFAULTS}, "dampers": dampers, "wind": wind,
                         "aerodynamics": STUDY["aerodynamics"], "analysis": STUDY["analysis"]})


ROWS = [dict(id="A", length=215.11, tension=3.69e6, mass_per_length=98.6, width=0.2, inclination=20.0,
             anchorage_height=10.0),
        dict(id="B", length=120.0, tension=2.5e6, mass_per_length=60.0, width=0.18, inclination=35.0,
             anchorage_height=12.0, damper=(0.03, 60000.0)),
        dict(id="C", length=70.0, tension=1.8e6, mass_per_length=45.0, width=0.16, inclination=60.0,
             anchorage_height=10.0)]


def installed(row):
    if "damper" not in row:
        return STUDY["dampers"]
    a, c = row["damper"]
    return [{"plane": "y", "position": a, "coefficient": c}, {"plane": "x", "position": a, "coefficient": c}]


def sized(c):
    return [{"plane": "y", "position": DESIGN["damper_position"], "coefficient": c},
            {"plane": "x", "position": DESIGN["damper_position"], "coefficient": c}]


def test_small_bridge_equals_pointwise_results(small):
    from gallopkit.scaleout.bridges import run

    _, b, ds = small
    assert_vocabulary(ds, expect=("critical_mode", "critical_structural_mode", "critical_frequency",
                                  "critical_reduced_velocity", "structural_mode", "yaw", *run._INPUTS), complete=True)
    assert {c: ds[c].attrs["units"] for c in run._INPUTS} == run._INPUTS  # the cable table's units
    assert list(ds.cable.values) == ["A", "B", "C"] and (ds.status == 0).all() and (ds.failure_reason == "").all()
    assert list(ds.yaw.values) == [30.0, 90.0, 150.0]
    for k, row in enumerate(ROWS):
        for j, yaw in enumerate(ds.yaw.values):
            r = critical_wind_speed(stay_study(row, installed(row), yaw), "full")
            got = ds.isel(cable=k, yaw=j)
            if r.speed is None:
                assert np.isnan(got.critical_wind_speed) and int(got.critical_mode) == -1
            else:  # the same numbers, exactly
                assert float(got.critical_wind_speed) == r.speed
                assert int(got.critical_mode) == r.system_mode
                assert int(got.critical_structural_mode) == r.structural_mode
                assert str(got.critical_plane.values) == r.plane and float(got.critical_frequency) == r.frequency
                assert float(got.critical_reduced_velocity) == r.reduced_velocity
                assert int(got.truncation_doubtful) == r.truncation_doubtful
                assert int(got.quasi_steady_doubtful) == r.quasi_steady_doubtful
        # modal damping and Scruton numbers of the installed damper, from the mode table
        p = stay_study(row, installed(row))
        for m in mode_table(p):
            if m["kind"] == "oscillatory" and m["n"] <= 4:
                zeta = float(ds.damping_ratio.sel(cable=row["id"], plane=m["plane"], structural_mode=m["n"]))
                assert zeta == pytest.approx(m["damping_ratio"], rel=1e-12)
                sc = scruton_number(row["mass_per_length"], m["damping_ratio"], 1.25, row["width"])
                assert float(ds.scruton_number.sel(cable=row["id"], plane=m["plane"], structural_mode=m["n"])) == \
                    pytest.approx(sc, rel=1e-12)
        lowest = np.nanmin(ds.critical_wind_speed.values[k])
        assert float(ds.lowest_critical_speed[k]) == lowest
        assert float(ds.governing_yaw[k]) == float(ds.yaw[np.nanargmin(ds.critical_wind_speed.values[k])])


def _meets(row, c, yaws):
    """Pointwise: the design's two criteria at damper coefficient c on stay `row`."""
    speeds = [critical_wind_speed(stay_study(row, sized(c), y), "full").speed for y in yaws]
    gal = all(s is None or s >= DESIGN["wind_speed"] for s in speeds)
    p = stay_study(row, sized(c))
    sc = [scruton_number(row["mass_per_length"], m["damping_ratio"], 1.25, row["width"])
          for m in mode_table(p) if m["kind"] == "oscillatory" and m["n"] <= DESIGN["scruton_modes"]]
    return gal, min(sc) >= DESIGN["scruton_min"]


def test_the_sized_damper_meets_the_design_and_the_one_below_it_does_not(small):
    _, b, ds = small
    sized_any = False
    for k, row in enumerate(ROWS):
        c1 = float(ds.optimal_coefficient[k])
        a = DESIGN["damper_position"]
        assert c1 == pytest.approx(math.sqrt(row["tension"] * row["mass_per_length"]) / (math.pi * a), rel=1e-12)
        assert np.allclose(ds.sizing_coefficient.values[k], ds.coefficient.values * c1, rtol=1e-14)
        req, low = float(ds.required_coefficient[k]), float(ds.sizing_lower_coefficient[k])
        gov = str(ds.governing_criterion.values[k])
        if math.isnan(req):
            assert "meets the design" in str(ds.sizing_note.values[k])
            continue
        sized_any = True
        assert req / low <= 1.0 + DESIGN["coefficients"]["rtol"] + 1e-12
        assert _meets(row, req, ds.yaw.values) == (True, True)
        gal, scr = _meets(row, low, ds.yaw.values)
        assert gov == {(False, True): "galloping", (True, False): "scruton", (False, False): "both"}[(gal, scr)]
    assert sized_any, "the test bridge sizes at least one stay"


def test_the_scruton_numbers_of_the_sizing_grid_are_those_of_the_checked_modes(small):
    _, b, ds = small
    row, k = ROWS[0], 0
    for j, c in enumerate(ds.sizing_coefficient.values[k]):
        sc = [scruton_number(row["mass_per_length"], m["damping_ratio"], 1.25, row["width"])
              for m in mode_table(stay_study(row, sized(c)))
              if m["kind"] == "oscillatory" and m["n"] <= DESIGN["scruton_modes"]]
        assert float(ds.sizing_min_scruton[k, j]) == pytest.approx(min(sc), rel=1e-12)
    # installed: the flag is the limit on the same modes
    for k, row in enumerate(ROWS):
        sc = [scruton_number(row["mass_per_length"], m["damping_ratio"], 1.25, row["width"])
              for m in mode_table(stay_study(row, installed(row)))
              if m["kind"] == "oscillatory" and m["n"] <= DESIGN["scruton_modes"]]
        assert int(ds.meets_scruton[k]) == int(min(sc) >= DESIGN["scruton_min"])


def test_distributed_run_writes_the_file_of_the_in_process_run(small, tmp_path):
    path, b, ds = small
    a, c = tmp_path / "a.nc", tmp_path / "c.nc"
    run_bridge(b, output=a, workers=0)
    run_bridge(b, output=c, workers=1)
    assert a.read_bytes() == c.read_bytes()
    back = gallopkit.open(a)
    assert back.critical_wind_speed.equals(ds.critical_wind_speed)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.nc", "c.nc"], "no partial folder, no temporary file"


def test_a_failed_stay_is_recorded_and_the_others_complete(small, monkeypatch, tmp_path, capsys):
    """... and the command line says so: its summary line counts the failed stays, and its
    exit status is 3 (a script can tell a partial result from a complete one)."""
    path, b, ds = small
    from gallopkit.scaleout.bridges import run

    real = run.solve_stay

    def fails_on_b(bridge, i):
        if bridge.stays[i].id == "B":
            raise ValueError("the modes of this stay cannot be resolved (test)")
        return real(bridge, i)

    monkeypatch.setattr(run, "solve_stay", fails_on_b)
    assert main(["bridge", str(path), "--workers", "0", "--no-progress", "-o", str(tmp_path / "f.nc")]) == 3
    last = capsys.readouterr().out.splitlines()[-1]
    assert "1 stay(s) failed (status 1, failure_reason); exit status 3" in last, last
    out = gallopkit.open(tmp_path / "f.nc")
    assert list(out.status.values) == [0, 1, 0] and out.failure_reason.values[0] == ""
    assert "ValueError: the modes of this stay cannot be resolved" in str(out.failure_reason.values[1])
    assert np.isnan(out.critical_wind_speed.values[1]).all() and int(out.meets_design[1]) == -1
    for k in (0, 2):
        assert out.isel(cable=k).critical_wind_speed.equals(ds.isel(cable=k).critical_wind_speed)


def test_cli_summary_and_json(small, tmp_path, capsys):
    path, b, ds = small
    out = tmp_path / "b.nc"
    assert main(["bridge", str(path), "--workers", "0", "--no-progress", "--json", "-o", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    rows = doc["stays"]
    assert [r["id"] for r in rows] == ["A", "B", "C"] and doc["units"]["required_coefficient"] == "N s m-1"
    for r, k in zip(rows, range(3)):
        assert r["lowest_critical_speed"] == pytest.approx(float(ds.lowest_critical_speed[k]))
        assert (r["required_coefficient"] is None) == bool(np.isnan(ds.required_coefficient[k]))
    assert main(["bridge", str(path), "--workers", "0", "--no-progress", "-o", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:2] == ["done", "stay"] and "wrote" in lines[-1]
    # a row streamed as each stay finishes, after how many are done; one formatter keeps the
    # columns, also for a row without a feasible damper and for a failed stay
    assert [ln.split()[:2] for ln in lines[2:5]] == [["1/3", "A"], ["2/3", "B"], ["3/3", "C"]]
    from gallopkit.scaleout.bridges.run import summary_header, summary_line

    at = summary_header().index("governs")
    none = dict(rows[0], required_coefficient=None, required_over_optimal=None, meets_design=None,
                lowest_critical_speed=None)
    failed = dict(none, status="failed", failure_reason="ValueError: test")
    for r in (rows[0], none, failed):
        line = summary_line(r)
        assert line[at - 2:at] == "  " and line[at - 3] != " ", line
    assert summary_line(failed)[at:] == "failed: ValueError: test"
    assert main(["bridge", str(path), "--cables"]) == 0
    table = capsys.readouterr().out
    assert table.startswith("# source: test stays") and table.count("\n") == 5
    import pandas as pd  # the input format's one comment line: read with comment="#" (README)

    assert list(pd.read_csv(io.StringIO(table), comment="#").id) == ["A", "B", "C"]


def test_resume_after_an_interrupt_gives_the_same_file(small, tmp_path, capsys):
    """A real ``gallopkit bridge`` interrupted (SIGINT to its process group) once a stay is
    done; the resume through the CLI's main in this process."""
    from helpers_process import popen, until

    path, b, _ = small
    out = tmp_path / "run.nc"
    args = ["bridge", str(path), "--workers", "0", "--no-progress", "-o", str(out)]
    proc = popen([GALLOPKIT, *args])
    partial = Path(f"{out}.partial")
    until(lambda: list(partial.glob("slab-*.npz")), proc, what="a stay to finish")
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and err.strip().splitlines() == ["gallopkit: interrupted"], err
    done = len(list(partial.glob("slab-*.npz")))
    assert 1 <= done < 3 and not out.exists()
    capsys.readouterr()
    assert main([*args, "--resume"]) == 0
    assert f"resuming the bridge from {partial}: {done} of 3" in capsys.readouterr().err
    ref = tmp_path / "ref.nc"
    run_bridge(b, output=ref, workers=0)
    assert out.read_bytes() == ref.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ref.nc", "run.nc"]


@pytest.mark.parametrize("cables, expect", [
    (CABLES.replace("215.11,3.69e6", "-215.11,3.69e6"), r"line 3 \(stay A\), column length = -215.11: allowed"),
    (CABLES.replace("120.0,2.5e6", "120.0,abc"), r"line 4, column tension: must be a number \[N\]"),
    (CABLES.replace("mass_per_length [kg/m]", "mass_per_length [lb/ft]"), r"column mass_per_length: its unit is \[kg/m\]"),
    (CABLES.replace("C,70.0", "A,70.0"), r"line 5, column id: the id is used on line 3 too"),
    (CABLES.replace(",0.03,60000", ",0.03,"), r"line 4: damper_position and damper_coefficient"),
    (CABLES.replace("# source: test stays of gallopkit's test suite (illustrative)\n", ""), r"no '# source: \.\.\.'"),
    (CABLES.replace(",width [m]", ",widht [m]"), r"column \d+ of the header: not one of"),
    (CABLES.replace("70.0,1.8e6,45.0", "70.0,1.8e6"), r"line 5: 8 values for the 9 columns"),
])
def test_a_bad_cable_table_names_the_line_and_the_column(tmp_path, capsys, cables, expect):
    import re

    path = write_bridge(tmp_path, cables=cables)
    with pytest.raises(ParameterError, match=expect):
        load_bridge(path)
    assert main(["bridge", str(path), "-o", str(tmp_path / "x.nc")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and re.search(expect, err)


@pytest.mark.parametrize("change, expect", [
    ({"damper_position": 0.7}, r"design.damper_position = 0.7: allowed is 0 < d/L < 0.5"),
    ({"wind_speed": 0.0}, r"design.wind_speed = 0(\.0)?: allowed is 0 < wind_speed"),
    ({"wind_speed": 120.0}, r"analysis.wind_speed.stop = 100 m/s lies below design.wind_speed = 120"),
    ({"scruton_modes": 9}, r"design.scruton_modes = 9: at most analysis.n_modes = 4"),
    ({"yaw": {"start": 0, "stop": 0, "count": 0}}, r"design.yaw.count = 0: allowed is 1 <= count"),
    ({"coefficients": {"start": 1.0, "stop": 0.5, "count": 4, "rtol": 0.01}}, r"design.coefficients: stop = 0.5"),
    ({"windspeed": 3}, r"design.windspeed: unknown key 'windspeed', did you mean 'wind_speed'"),
])
def test_a_bad_design_block_is_one_line(tmp_path, change, expect):
    path = write_bridge(tmp_path, design={**DESIGN, **change})
    with pytest.raises(ParameterError, match=expect):
        load_bridge(path)


def test_the_fan_generator_follows_its_equations():
    g = FanGeometry(pylons=2, main_span=400.0, side_span=160.0, stays_per_side=5, first_anchor=10.0,
                    main_spacing=15.0, side_spacing=12.0, pylon_anchor_bottom=60.0, pylon_anchor_top=80.0,
                    deck_height=30.0, deck_load=150e3, cable_planes=2, strand_area=150e-6,
                    strand_breaking_load=279e3, strand_mass=1.172, utilisation=0.45, mass_factor=1.1,
                    diameter_per_sqrt_strand=0.026, source="test")
    stays, source = fan_stays(g)
    assert len(stays) == 2 * 2 * 5 and len({s.id for s in stays}) == 20 and "test" in source
    s = next(s for s in stays if s.id == "P2-S04")
    x, h = 10.0 + 3 * 12.0, 60.0 + 3 * 5.0  # (G1): the 4th stay of a side span
    assert s.cable["length"] == pytest.approx(math.hypot(x, h), abs=1e-3)
    theta = math.atan2(h, x)
    assert s.cable["inclination"] == pytest.approx(math.degrees(theta), abs=1e-4)
    T = 150e3 * 12.0 / 2 / math.sin(theta)  # (G2)
    assert s.cable["tension"] == pytest.approx(T, abs=50.0)
    n = math.ceil(T / (0.45 * 279e3))  # (G3)
    assert s.cable["mass_per_length"] == pytest.approx(1.1 * n * 1.172, abs=1e-3)  # (G4)
    assert s.cable["width"] == pytest.approx(0.026 * math.sqrt(n), abs=1e-4)
    assert s.cable["anchorage_height"] == 30.0
    with pytest.raises(ValueError, match="reach 430 m, beyond the main span's 200 m"):
        FanGeometry(**{**g.model_dump(), "stays_per_side": 29})


def test_the_example_bridge_loads_with_80_stays():
    from conftest import ROOT

    b = load_bridge(ROOT / "params" / "bridges" / "example_fan.yaml")
    assert len(b.stays) >= 80 and b.yaws.size == 19 and b.design.coefficients.count == 20
    L = np.array([s.cable["length"] for s in b.stays])
    assert L.min() > 50 and L.max() < 300
    a = np.array([b.allowed_position(i) for i in range(len(b.stays))])
    assert ((a > 0) & (a < 0.5)).all()


def test_the_scruton_limit_applies_to_the_planes_the_damper_law_acts_in(tmp_path):
    from gallopkit.scaleout.bridges.stay import damped_planes

    assert damped_planes([{"plane": "y"}]) == [1] and damped_planes([{"plane": "x"}]) == [0]
    assert damped_planes([{"plane": "x"}, {"plane": "y"}]) == [0, 1]
    assert damped_planes([{"direction": 30.0}]) == [0, 1] and damped_planes([{"direction": -90.0}]) == [0]
    assert damped_planes([]) == [1]
    # a y-plane damper alone: the x plane (inherent damping only) is not what the limit checks
    study = {**STUDY, "dampers": [STUDY["dampers"][0]]}
    path = write_bridge(tmp_path, study=study, cables=CABLES.replace(",0.03,60000", ",,"),
                        design={**DESIGN, "coefficients": {**DESIGN["coefficients"], "count": 2}})
    b = load_bridge(path)
    from dataclasses import replace

    ds = run_bridge(replace(b, stays=b.stays[:1]), workers=0)
    sx, sy = ds.scruton_number.sel(plane="x", structural_mode=1).item(), ds.scruton_number.sel(plane="y", structural_mode=1).item()
    assert sx < 1.0 < sy  # 0.05 % inherent damping in x
    row = ROWS[0]
    c = float(ds.sizing_coefficient[0, -1])
    dampers = [{"plane": "y", "position": DESIGN["damper_position"], "coefficient": c}]
    sc = [scruton_number(row["mass_per_length"], m["damping_ratio"], 1.25, row["width"])
          for m in mode_table(stay_study(row, dampers))
          if m["kind"] == "oscillatory" and m["plane"] == "y" and m["n"] <= DESIGN["scruton_modes"]]
    assert float(ds.sizing_min_scruton[0, -1]) == pytest.approx(min(sc), rel=1e-12)


#: The one random input to which U_cr is monotone: the inherent damping (illustrative range).
DAMPING = {"cable.structural_damping_ratio": {"distribution": "uniform", "low": 0.0, "high": 0.006}}


def fragile_bridge(folder: Path, ids=("A",), u_d: float = 5.0):
    """Stays `ids` of CABLES without a damper, one yaw, a coarse sizing, the inherent damping random."""
    rows = CABLES.splitlines()
    cables = "\n".join(rows[:2] + [r for r in rows[2:] if r.split(",")[0] in ids]) + "\n"
    design = {**DESIGN, "wind_speed": u_d, "yaw": {"start": 90.0, "stop": 90.0, "count": 1},
              "coefficients": {"start": 0.05, "stop": 1.0, "count": 2, "rtol": 0.5}}
    return load_bridge(write_bridge(folder, design=design, cables=cables,
                                    study={**STUDY, "dampers": [], "uncertainty": DAMPING}))


def test_a_stays_fragility_is_the_distribution_function_where_u_cr_crosses_the_design_speed(tmp_path):
    """One stay without a damper, one yaw, inherent damping uniform: its U_cr grows with the
    damping, so P(U_cr < U_d) = F(zeta*) with U_cr(zeta*) = U_d (brentq); a scrambled Sobol' set
    of N = 2^m points in one dimension has one point in each [i/N, (i+1)/N), so the estimate is
    within 1/N of F, and the Wilson band holds F. The run on an in-process cluster writes the
    bytes of the run in this process."""
    from distributed import LocalCluster
    from scipy.optimize import brentq

    from gallopkit.parameters.overrides import with_overrides

    n, u_d = 8, 5.0
    b = fragile_bridge(tmp_path, u_d=u_d)
    here, there = tmp_path / "here.nc", tmp_path / "there.nc"
    ds = run_bridge(b, output=here, workers=0, samples=n)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0") as c:
        run_bridge(b, output=there, scheduler=c.scheduler_address, samples=n).close()
    assert here.read_bytes() == there.read_bytes()

    p = with_overrides(b.stay_params(0), {"wind.yaw": 90.0})

    def gap(z):
        return critical_wind_speed(with_overrides(p, {"cable.structural_damping_ratio": z}), "full").speed - u_d

    z_star = brentq(gap, 1e-5, 0.006, xtol=1e-6)
    exact = z_star / 0.006  # the uniform's distribution function
    inst = ds.sel(cable="A", damper_state="installed")
    assert int(inst.samples) == n and int(inst.failed) == 0
    assert abs(float(inst.probability) - exact) <= 1.0 / n
    assert float(inst.ci_low) <= exact <= float(inst.ci_high)
    assert ds.cable_structural_damping_ratio.attrs["parameter_key"] == "cable.structural_damping_ratio"
    ds.close()


@pytest.mark.parametrize("block, samples, expect", [
    ({"cable.tension": {"distribution": "uniform", "low": 3e6, "high": 4e6}}, 8,
     r"uncertainty.cable.tension: not for a bridge's block \(a column of the cable table"),
    ({"dampers.0.coefficient": {"distribution": "lognormal", "median": 1e5, "cov": 0.2}}, 8,
     r"uncertainty.dampers.0.coefficient: not for a bridge's block \(the bridge sizes the damper"),
    ({"cable.structural_damping_ratio": {"distribution": "normal", "mean": 0.002, "std": 0.001}}, 8,
     r"stay A: uncertainty.cable.structural_damping_ratio = normal\(mean=0.002, std=0.001\): puts probability"),
    (DAMPING, None, r"samples: the bridge file has an uncertainty: block; give the samples"),
    (DAMPING, 0, r"samples = 0: allowed is 1 <= samples <= 65536"),
    (None, 8, r"samples = 8: the bridge file has no uncertainty: block"),
])
def test_a_bad_uncertainty_block_or_sample_count_is_one_line(tmp_path, capsys, block, samples, expect):
    import re

    path = write_bridge(tmp_path, study={**STUDY, **({} if block is None else {"uncertainty": block})})
    args = ["bridge", str(path), "-o", str(tmp_path / "x.nc")] + ([] if samples is None else ["--samples", str(samples)])
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and re.search(expect, err), err
    assert not (tmp_path / "x.nc").exists()


def test_a_bridge_fragility_run_resumes_to_the_same_bytes(tmp_path):
    """Interrupted once its first stay (with its samples) is stored; a resume with other samples is
    refused, one with the same ones writes the bytes of an uninterrupted run."""
    b = fragile_bridge(tmp_path, ids=("A", "C"))
    ref, out = tmp_path / "ref.nc", tmp_path / "out.nc"
    run_bridge(b, output=ref, workers=0, samples=4).close()

    def interrupt(i, res):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_bridge(b, output=out, workers=0, samples=4, on_stay=interrupt)
    assert len(list(Path(f"{out}.partial").glob("slab-*.npz"))) == 1 and not out.exists()
    with pytest.raises(ParameterError, match=r"cannot resume it, it was started with a different grid of samples "
                                             r"\(value 0 is 4 there, 8 here\)"):
        run_bridge(b, output=out, workers=0, samples=8, resume=True)
    run_bridge(b, output=out, workers=0, samples=4, resume=True).close()
    assert out.read_bytes() == ref.read_bytes()


def test_a_failed_sample_of_a_stay_is_recorded_with_its_reason(tmp_path, monkeypatch):
    from gallopkit.scaleout.bridges import fragility as bf

    real = bf._variant

    def refuse(p, keys, values):
        if values[0] > 0.004:
            raise ValueError("refused here (test)")
        return real(p, keys, values)

    monkeypatch.setattr(bf, "_variant", refuse)
    ds = run_bridge(fragile_bridge(tmp_path), workers=0, samples=4)
    bad = ds.cable_structural_damping_ratio.values > 0.004
    inst = ds.isel(cable=0).sel(damper_state="installed")
    assert bad.any() and list(inst.gallops_below_design.values == -1) == list(bad)
    assert int(inst.failed) == bad.sum() and int(inst.samples) == 4 - bad.sum()
    assert all(r == "ValueError: refused here (test)" for r in inst.sample_failure_reason.values[bad])
    assert not any(inst.sample_failure_reason.values[~bad])
    assert float(inst.probability) == (inst.gallops_below_design.values == 1).sum() / (4 - bad.sum())


TWIN_CABLES = """\
# source: test stays of gallopkit's test suite (illustrative): C and its mirror C2, D its own damper
id,length [m],tension [N],mass_per_length [kg/m],width [m],inclination [deg],anchorage_height [m],damper_position,damper_coefficient
C,70.0,1.8e6,45.0,0.16,60.0,10.0,,
C2,70.0,1.8e6,45.0,0.16,60.0,10.0,,
D,70.0,1.8e6,45.0,0.16,60.0,10.0,0.03,60000
"""


def test_identical_stays_are_computed_once_with_the_bytes_of_each(tmp_path, monkeypatch):
    """Twins (the same cable row and own damper) take a copy of one computation, equal to the
    twin's own; a twin of a failed stay is computed on its own (its reason names it)."""
    from gallopkit.scaleout.bridges import run

    b = load_bridge(write_bridge(tmp_path, cables=TWIN_CABLES))
    assert run.twin_groups(b, range(3)) == {0: [1], 2: []}  # D's own damper makes it another stay
    real, calls = run.solve_stay, []

    def counted(bridge, i):
        calls.append(bridge.stays[i].id)
        return real(bridge, i)

    monkeypatch.setattr(run, "solve_stay", counted)
    ds = run_bridge(b, workers=0)
    assert calls == ["C", "D"]
    alone = real(b, 1)  # the twin computed on its own: the same arrays, bit for bit
    for name, value in alone.items():  # (one case: the dataset drops its axis)
        got = ds[name].isel(cable=1).values
        np.testing.assert_array_equal(got, np.reshape(value, got.shape), err_msg=name)
    calls.clear()

    def fails_on_c(bridge, i):
        calls.append(bridge.stays[i].id)
        if bridge.stays[i].id == "C":
            raise ValueError("stay C cannot be resolved (test)")
        return real(bridge, i)

    monkeypatch.setattr(run, "solve_stay", fails_on_c)
    ds = run_bridge(b, workers=0)
    assert calls == ["C", "D", "C2"] and list(ds.status.values) == [1, 0, 0]
    np.testing.assert_array_equal(ds.critical_wind_speed.isel(cable=1).values, alone["critical_wind_speed"][0])


def test_stays_differing_only_in_their_own_damper_are_not_twins(tmp_path):
    """twin_groups: a stay's own damper is its position and its coefficient; rows that differ
    in only one of them are each computed (the rule of gallopkit.scaleout.bridges.run's module
    docstring), the same numbers written otherwise (60000 and 6e4) are twins."""
    from gallopkit.scaleout.bridges import run

    cables = (TWIN_CABLES + "E,70.0,1.8e6,45.0,0.16,60.0,10.0,0.03,50000\n"
              "F,70.0,1.8e6,45.0,0.16,60.0,10.0,0.04,60000\nG,70.0,1.8e6,45.0,0.16,60.0,10.0,0.03,6e4\n")
    b = load_bridge(write_bridge(tmp_path, cables=cables))
    assert run.twin_groups(b, range(6)) == {0: [1], 2: [5], 3: [], 4: []}


def test_a_stay_with_a_failed_sample_is_not_copied_to_its_twins():
    """_copyable: a stay's arrays go to its twins only when neither it nor any of its samples
    failed (a failure's reason may name the stay); a state not computed for want of a damper
    is no failure (the rule of gallopkit.scaleout.bridges.run's module docstring)."""
    from gallopkit.scaleout.bridges import run

    skipped = "not computed: no damper at the allowed position meets the design"  # (fragility.stay_fragility)
    assert run._copyable({"status": 0, "sample_failure_reason": np.array(["", skipped])})
    assert not run._copyable({"status": 0, "sample_failure_reason": np.array(["", "ValueError: stay C (test)"])})
    assert not run._copyable({"status": 1})
