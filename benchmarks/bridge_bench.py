"""The bridge benchmark of benchmarks/run.py (section ``bridge``): the example fan bridge end to
end on 2 workers, the throughput on 1 and 2 workers, and the client's peak memory as the bridge
grows (streamed to disk)."""
from __future__ import annotations

import dataclasses
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "params" / "bridges" / "example_fan.yaml"


def _subset(b, n):
    """n stays spread over the bridge's stays (every k-th)."""
    k = max(1, len(b.stays) // n)
    return dataclasses.replace(b, stays=b.stays[::k][:n])


def bench_bridge(size, clusters, peak_rss):
    """`size` "full": the example (module docstring) end to end on a cluster of its own;
    "quick" and "smoke": a 2-stay, 2-yaw, 2-coefficient bridge on the benchmark's clusters (no
    time is asserted; it checks the code runs), smoke with fewer and cheaper stays."""
    from gallopkit.scaleout.bridges.spec import load_bridge
    from gallopkit.scaleout.bridges.run import run_bridge

    small_run = size != "full"
    out = {}
    small = ["design.yaw.count=2", "design.coefficients.count=2", "design.coefficients.rtol=0.3",
             "analysis.n_modes=2", "design.scruton_modes=2"] if small_run else []
    b = load_bridge(EXAMPLE, small)
    if small_run:
        b = _subset(b, 2)
    sub = _subset(b, {"full": 16, "quick": 2, "smoke": 2}[size])
    cheap = ["design.yaw.count=2", "design.coefficients.count=2", "analysis.n_modes=2", "design.scruton_modes=2",
             "analysis.modal_method=asymptotic"]
    times, mem = {}, {}
    for w in (1, 2):
        cluster, client = clusters(w)
        try:
            # throughput on the same stays, cluster start-up and the workers' imports excluded
            run_bridge(_subset(b, 1), scheduler=cluster.scheduler_address)
            t0 = time.perf_counter()
            run_bridge(sub, scheduler=cluster.scheduler_address)
            times[w] = time.perf_counter() - t0
            if w == 1:
                continue
            if small_run:  # the example on this cluster (the full run makes its own, below)
                with tempfile.TemporaryDirectory() as tmp:
                    t0 = time.perf_counter()
                    ds = run_bridge(b, scheduler=cluster.scheduler_address, output=Path(tmp) / "bridge.nc")
                    t_end = time.perf_counter() - t0
            # client memory against the number of stays (cheap stays), streamed to disk; a
            # first small run with a file pays the client's one-time imports (h5py, h5netcdf)
            with tempfile.TemporaryDirectory() as tmp:
                run_bridge(_subset(load_bridge(EXAMPLE, cheap), 4), scheduler=cluster.scheduler_address,
                           output=Path(tmp) / "warm.nc")
                for per_side in {"full": (25, 100), "quick": (3, 6), "smoke": (1, 2)}[size]:
                    big = load_bridge(EXAMPLE, [*cheap, f"bridge.geometry.stays_per_side={per_side}",
                                                "bridge.geometry.main_spacing=2.4", "bridge.geometry.side_spacing=2.0"])
                    with peak_rss() as m:
                        t0 = time.perf_counter()
                        run_bridge(big, scheduler=cluster.scheduler_address, output=Path(tmp) / f"b{per_side}.nc")
                    mem[str(len(big.stays))] = {"client_peak_growth_mb": m.growth_mb,
                                                "time_s": time.perf_counter() - t0}
        finally:
            clusters.release(cluster, client)
    if not small_run:  # end to end on 2 workers: cluster start-up included, the file written
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            ds = run_bridge(b, workers=2, output=Path(tmp) / "bridge.nc")
            t_end = time.perf_counter() - t0
    n_points = len(b.stays) * b.yaws.size * (b.design.coefficients.count + 1)
    out["example"] = {
        "stays": len(b.stays), "yaws": int(b.yaws.size), "coefficients": b.design.coefficients.count,
        "n_modes": int(b.study["analysis"]["n_modes"]), "modal_method": b.study["analysis"]["modal_method"],
        "grid_critical_speeds": n_points, "bisection_steps": int(ds.bisection_steps.sum()),
        "time_s_2_workers": t_end, "cluster_start_included": not small_run,
        "failed_stays": int((ds.status != 0).sum()), "meet_design_as_installed": int((ds.meets_design == 1).sum()),
        "sized": int(ds.required_coefficient.notnull().sum()),
    }
    out["throughput"] = {"stays": len(sub.stays), "stays_per_s_1_worker": len(sub.stays) / times[1],
                         "stays_per_s_2_workers": len(sub.stays) / times[2], "speedup_2_over_1": times[1] / times[2]}
    out["memory"] = mem
    return out
