"""The benchmark runs every section at its smoke size (tiny grids, one shared cluster); it asserts
nothing about time."""
import json
import math
import subprocess
import sys

from conftest import ROOT


def test_benchmark_quick_json():
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run.py"), "--smoke", "--json"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)  # a single JSON object and nothing else
    assert res["size"] == "smoke"
    for method in ("asymptotic", "exact"):
        c = res["critical_vs_solves"][method]
        assert c["eigenvalue_solves"] > 0 and math.isfinite(c["ratio_with_assembly"])
    for method in ("asymptotic", "exact"):
        tr = res["truncation"][method]
        assert tr["points"] == 4 and math.isfinite(tr["buffered_over_old"]) and tr["mean_buffer_modes"] >= 2
    bu = res["buffered"]
    assert bu["labels_identical"] and bu["max_relative_difference"] <= 1e-9 and math.isfinite(bu["old_over_new"])
    assert bu["eigen_solves_per_point_new"] <= bu["eigen_solves_per_point_old"]
    ba = res["batch"]
    for part in ("design_map_chunk", "stay"):
        assert ba[part]["labels_identical"] and ba[part]["max_relative_difference"] <= 1e-9
    assert len(ba["ms_per_point_by_batch_length"]) == len(ba["traced_peak_mb_by_batch_length"]) == 2
    se = res["search"]
    for n in ("N10", "N40"):
        assert se[n]["labels_identical"] and se[n]["speeds_agree"] and se[n]["points"] > 0
        assert se[n]["eigen_solves_per_point_hopf"] <= 4 < se[n]["eigen_solves_per_point_march"]
        assert math.isfinite(se[n]["march_over_hopf"])
        sw = se[f"sweep_{n}"]
        assert sw["labels_identical"] and sw["speeds_agree"] and math.isfinite(sw["old_over_new"])
    assert se["critical_vs_3_eigvals"]["eigen_solves"] <= 4 and math.isfinite(se["critical_vs_3_eigvals"]["ratio"])
    rw = se["roots_warm_vs_cold"]
    assert rw["max_relative_difference"] <= 1e-12 and rw["warm_starts"] > 0
    assert set(res["fig5"]["speeds"]) == {"1.i", "1.ii", "1.i.r", "1.ii.r"}
    dv = res["devices"]
    assert dv["maximise_evaluations"] < dv["maximise_scan_evaluations"] and math.isfinite(dv["general_over_dedicated"])
    assert dv["maximise_coefficient_relative_difference"] < 1e-5
    assert res["modal_vs_fe"]["fe_matched_elements"] is not None
    fm = res["fe_modes"]
    assert fm["1.i"]["relative_difference"] < 1e-6 and fm["1.i"]["fe_elements"] > 0
    assert [r["elements"] for r in fm["scaling"]["beam"]["rows"]] == [100, 1000]
    pc = res["postcritical"]
    assert pc["section"]["max_relative_difference_from_averaging"] < 1e-3 and len(pc["section"]["folds_over_U0"]) == 2
    assert abs(pc["cable"]["amplitude_relative_difference"]) < 2e-2 and pc["cable"]["floquet_multiplier"] < 1
    sw = res["sweeps"]
    assert sw["throughput"]["points"] > 0 and math.isfinite(sw["throughput"]["speedup_2_over_1"])
    assert len(sw["memory"]) == 2 and sw["design_map"]["grid"] == [4, 4]
    fr = res["fragility"]
    assert fr["samples"] == 4 and fr["failed"] == 0 and math.isfinite(fr["speedup_2_over_1"])
    br = res["bridge"]
    assert br["example"]["stays"] == 2 and br["example"]["failed_stays"] == 0
    assert math.isfinite(br["throughput"]["speedup_2_over_1"]) and len(br["memory"]) == 2
    ex = res["explorer"]
    assert ex["cold"]["changes"] == 2 and ex["cached"]["changes"] == 3  # back to the first state and both
    assert ex["cache"] == {"states": 3, "hits": 3, "misses": 3} and math.isfinite(ex["png_over_in_place"])
    ba = res["bases"]  # the batched bases of a design-map chunk against one point at a time
    assert ba["labels_identical"] and ba["max_relative_difference"] <= 1e-9 and ba["points"] == 3
    assert math.isfinite(ba["bases_pointwise_over_batched"]) and math.isfinite(ba["point_in_eigvals_batched"])


def test_before_after_refuses_unknown_figure(capsys):
    """The issue-24 comparison driver names the bad option and what is allowed, exit 2, before any checkout."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import before_after
    finally:
        sys.path.pop(0)
    assert before_after.main(["--figures", "chunk,nope"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "'chunk,nope'" in err and "allowed are chunk, stay, bridge, map100" in err
