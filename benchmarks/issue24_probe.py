"""One figure of issue 24, measured in this process on whichever gallopkit tree is first on the
path (``PYTHONPATH``), printed as one JSON line. The driver :mod:`before_after` runs it on two
trees in turn; it uses only what both an old and a new tree have (the batch entry
``critical_wind_speeds`` where it exists, else the pointwise loop it replaced).

    python benchmarks/issue24_probe.py chunk|stay|map100 [--stay I] [--size N]

- ``chunk``: a design-map chunk of the paper's cable (exact modes, N = 10, case 1.i, 0.1 %
  inherent damping; 5 positions x 20 coefficients), roots carried along it, one BLAS thread:
  CPU ms a point, and a point in bare ``eigvals`` of its 30 x 30 system measured here;
- ``stay``: one stay of the example bridge (``solve_stay``), CPU seconds;
- ``map100``: the 100 x 100 exact-mode sweep (N = 10, case 1.i) on 2 workers of its own
  cluster, wall seconds with the cluster's start.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "params" / "paper.yaml"
EXAMPLE = ROOT / "params" / "bridges" / "example_fan.yaml"


def chunk_points():
    import gallopkit
    from gallopkit.workbook.studies.common import with_damper

    base = gallopkit.load_params(PAPER, ["analysis.modal_method=exact", "analysis.n_modes=10",
                                         "cable.structural_damping_ratio=0.001"])
    return [with_damper(base, position=float(a), coefficient=float(c))
            for a in np.linspace(0.015, 0.06, 5) for c in np.geomspace(2e4, 2e6, 20)]


def chunk(rounds: int) -> dict:
    import gallopkit
    from gallopkit._blas import single_blas_thread
    from gallopkit.cable.modes import carry_roots
    from gallopkit.galloping.system import assemble

    pts = chunk_points()
    batch = getattr(gallopkit, "critical_wind_speeds", None)

    @single_blas_thread
    def run(points):
        with carry_roots():
            if batch is not None:
                return batch(points, "1.i")
            return [gallopkit.critical_wind_speed(p, "1.i") for p in points]

    run(pts[:2])  # imports and caches
    best = np.inf
    for _ in range(rounds):
        t0 = time.process_time()
        found = run(pts)
        best = min(best, time.process_time() - t0)

    @single_blas_thread
    def eigvals_s():
        S = assemble(pts[0], "1.i").matrix(40.0)
        n = 200
        t0 = time.process_time()
        for _ in range(n):
            np.linalg.eigvals(S)
        return (time.process_time() - t0) / n, S.shape[0]

    t_eig, size = min(eigvals_s() for _ in range(3))
    return {"points": len(pts), "ms_per_point": 1e3 * best / len(pts), "eigvals_ms": 1e3 * t_eig,
            "system_size": size, "point_in_eigvals": best / len(pts) / t_eig, "batch_entry": batch is not None,
            "speeds": [None if r.speed is None else float(r.speed) for r in found]}


def stay(i: int) -> dict:
    from gallopkit.scaleout.bridges.spec import load_bridge
    from gallopkit.scaleout.bridges.stay import solve_stay

    bridge = load_bridge(EXAMPLE, [])
    t0 = time.process_time()
    out = solve_stay(bridge, i)
    t = time.process_time() - t0
    return {"stay": i, "cpu_s": t, "required_coefficient": float(out["required_coefficient"]),
            "lowest_critical_speed": float(out["lowest_critical_speed"])}


def map100(size: int) -> dict:
    import gallopkit
    from gallopkit.scaleout.sweep import sweep

    p = gallopkit.load_params(PAPER, ["analysis.modal_method=exact"])
    v = {"dampers.0.position": np.linspace(0.01, 0.2, size), "dampers.0.coefficient": np.linspace(5e4, 2e6, size)}
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        ds = sweep(p, v, case="1.i", progress=False, output=Path(tmp) / "map.nc", workers=2)
        t = time.perf_counter() - t0
        stable = int(ds.critical_wind_speed.isnull().sum())
        ds.close()
    return {"grid": [size, size], "wall_s": t, "stable_points": stable}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("figure", choices=("chunk", "stay", "map100"))
    ap.add_argument("--stay", type=int, default=5)
    ap.add_argument("--size", type=int, default=100, help="map100: points along each axis")
    ap.add_argument("--rounds", type=int, default=3, help="chunk: the best of this many")
    a = ap.parse_args(argv)
    out = chunk(a.rounds) if a.figure == "chunk" else stay(a.stay) if a.figure == "stay" else map100(a.size)
    import gallopkit

    out["tree"] = str(Path(gallopkit.__file__).resolve().parents[1])
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
