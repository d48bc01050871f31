"""gallopkit benchmarks: every figure is a ratio or a time measured within one run.

    python benchmarks/run.py [--quick | --smoke] [--json]

- critical speed against the bare eigenvalue solves it needs (target <= 3x; one basis, no buffer);
- truncation: the buffered search (buffer modes beyond the band until its answer converges,
  docs/theory.md (T11)-(T12)) against the old one on the band alone, on the same points (a
  design-map grid of damper positions and coefficients, exact and asymptotic modes, case 1.i);
- buffered: the buffered search warm-started from the smaller basis's onset (docs/theory.md
  (T13)) against the same search from U = 0 on every basis, on a design-map chunk (exact modes,
  N = 10, case 1.i): time and eigenvalue solves a point, a point in bare eigvals of its size
  (target <= 4), identical labels and speeds, the cost a point against the chunk's length;
- batch: the lock-step batch of onset searches (gallopkit.galloping.batch) against each point
  alone on a design-map chunk (exact, N = 10, case 1.i: a point in bare eigvals of its size,
  target <= 4, and by stage), ms a point and traced memory against the batch's length (10 to
  10^4 points: flat), one stay of the example bridge as today's search and as the batch with
  the real-form eigenvalue solves (docs/theory.md (H6)), and a real against a complex eig;
- search: the bordered Hopf Newton against the march and Brent's method on the same points,
  N = 10 and 40 (targets >= 2x and >= 2.5x, identical labels, speeds to 1e-9, eigenvalue
  solves a point), one critical speed against 3 bare eigvals of its size, and roots carried
  along a coefficient sweep (`carry_roots`) against cold ones (time, agreement);
- the paper's four Fig. 5 critical speeds together, after the parameters are loaded (< 50 ms);
- the modal solver against the finite-element one at matched accuracy (0.1 % on U_cr);
- sweep throughput with 1 and 2 workers (target >= 1.7x on 2 cores);
- fragility throughput (`gallopkit fragility`): samples per second on 1 and 2 workers, the paper's
  cable with uncertain inherent damping and lift slope, exact modes, case full;
- peak memory of the client for 1e4 and 1e5 sweep points (flat);
- a 100 x 100 sweep of exact-mode critical speeds, N = 10, case 1.i (< 60 s);
- exact modes with devices: the general solver (transfer matrices, homotopy, argument
  principle) against the dedicated dashpot solver on the paper's damper (target <= 4x), a
  spring-and-bracket device, an inclined pair (two planes coupled), and a `coefficient:
  maximise` search on the paper's cable with a spring (target < 0.5 s): the search on the
  slope of the damping against the previous scan search in the same run (time, solves,
  agreement);
- FE modes (modal_method: fe): one critical speed with FE modes against exact modes on the
  taut string (their agreement stated beside), and the FE mode solve against the number of
  elements (100, 1000, 10 000): sparse shift-invert, time per element flat;
- beyond the onset: the Parkinson-Smith section curve (harmonic balance with continuation, its
  speeds per second, and its largest difference from first-order averaging at n = 4.3e-4) and
  one limit cycle of the dry cable (params/dry_cable.yaml, case 1.i, harmonic balance from
  the onset, its Floquet multiplier) against the time integration started on it;
- the example bridge (params/bridges/example_fan.yaml: 80 stays x 19 yaws x 20 damper
  coefficients, exact modes, N = 10) end to end on 2 workers (target < 2 min on 2 cores), its
  throughput on 1 and 2 workers, and the client's peak memory as the bridge grows (flat).
- the explorer (notebooks/explorer.ipynb, headless, its figure drawn as a page would): the
  first state, a slider change to a state not seen before (cold) and back to one (cached),
  median of 7 each (target < 1 s a change on 2 cores), and the drawing in place against a
  new figure encoded as a PNG (benchmarks/explorer_bench.py).

Sizes: the default is the real one (`make bench`); --quick shrinks every grid (about a minute);
--smoke runs every section on tiny grids, the cluster sections on one local cluster that the
whole run shares (scaled from 1 to 2 workers for the throughput), so that the test suite runs
all of it in seconds (tests/test_benchmarks.py). No size asserts anything about time (these
machines are shared and noisy). Times are best-of-repeats.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import gallopkit  # noqa: E402
from gallopkit.parameters.overrides import with_overrides  # noqa: E402
from gallopkit.galloping.system import assemble  # noqa: E402
from gallopkit.galloping.critical import critical_wind_speed  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bridge_bench import bench_bridge  # noqa: E402
from explorer_bench import bench_explorer  # noqa: E402

PAPER = ROOT / "params" / "paper.yaml"


def pick(size, full, quick, smoke):
    """The value for `size`: "full" (``make bench``), "quick" (shrunk) or "smoke" (the test suite's)."""
    return {"full": full, "quick": quick, "smoke": smoke}[size]


def best(fn, repeat):
    out = None
    t = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        t = min(t, time.perf_counter() - t0)
    return t, out


def bench_critical_vs_solves(size):
    """Whole critical-speed solve (assembly included) over the bare eigvals solves it makes, on
    one basis (no buffer modes: the eigenvalue solves are all of one size)."""
    rep = pick(size, 15, 3, 1)
    out = {}
    for method in ("asymptotic", "exact"):
        p = gallopkit.load_params(PAPER, [f"analysis.modal_method={method}"])
        t_total, r = best(lambda: critical_wind_speed(p, "1.i", max_buffer=0), rep)
        sysm = assemble(p, "1.i")
        t_solve_only, r2 = best(lambda: critical_wind_speed(p, "1.i", system=sysm), rep)
        S = sysm.matrix(r.speed)
        t_eig, _ = best(lambda: np.linalg.eigvals(S), rep * 20)
        bare = r.evaluations * t_eig
        out[method] = {
            "critical_speed_s": t_total,
            "eigenvalue_solves": r.evaluations,
            "bare_solves_s": bare,
            "ratio_with_assembly": t_total / bare,
            "ratio_given_system": t_solve_only / bare,
        }
    return out


def bench_truncation(size):
    """The buffered critical speed (the default) over the old search of the band alone
    (``max_buffer=0``), everything included (modes, assembly, search), on the same points: a
    grid of damper positions and coefficients of the paper's cable, case 1.i."""
    from gallopkit.workbook.studies.common import with_damper

    rep = pick(size, 3, 1, 1)
    positions = np.linspace(0.02, 0.12, pick(size, 11, 4, 2))
    coefs = np.geomspace(2e4, 2e6, pick(size, 7, 3, 2))
    out = {}
    for method in ("asymptotic", "exact"):
        base = gallopkit.load_params(PAPER, [f"analysis.modal_method={method}"])
        pts = [with_damper(base, position=float(a), coefficient=float(c)) for a in positions for c in coefs]
        t_old, r_old = best(lambda: [critical_wind_speed(p, "1.i", max_buffer=0) for p in pts], rep)
        t_new, r_new = best(lambda: [critical_wind_speed(p, "1.i") for p in pts], rep)
        moved = [abs(a.speed - b.speed) / b.speed for a, b in zip(r_old, r_new)
                 if a.speed and b.speed and not b.refused]
        out[method] = {
            "points": len(pts), "old_s": t_old, "buffered_s": t_new, "buffered_over_old": t_new / t_old,
            "mean_buffer_modes": float(np.mean([r.buffer_modes for r in r_new])),
            "refused": sum(r.refused for r in r_new),
            "max_relative_change": max(moved, default=0.0),
            "max_relative_estimate": max((r.truncation_estimate / r.speed for r in r_new
                                          if r.speed and not r.refused), default=0.0),
        }
    return out


def design_map_chunk(size):
    """The points of a design-map chunk of the paper's cable (exact modes, N = 10, 0.1 % inherent
    damping: no mode with a node at the damper gallops from zero wind), 5 x 20 at full size."""
    from gallopkit.workbook.studies.common import with_damper

    base = gallopkit.load_params(PAPER, ["analysis.modal_method=exact", "analysis.n_modes=10",
                                         "cable.structural_damping_ratio=0.001"])
    positions = np.linspace(0.015, 0.06, pick(size, 5, 2, 1))
    coefs = np.geomspace(2e4, 2e6, pick(size, 20, 5, 3))
    return [with_damper(base, position=float(a), coefficient=float(c)) for a in positions for c in coefs]


def bench_buffered(size):
    """The buffered search warm-started from the smaller basis's onset (docs/theory.md (T13))
    against the same search from U = 0 on every basis (``warm=False``, as before), on the same
    points, everything included (modes with roots carried along the chunk, assembly, search;
    one BLAS limit for the chunk, as a sweep chunk): a design-map chunk of the paper's cable,
    exact modes, N = 10, case 1.i (0.1 % inherent damping); each point's cost also in bare ``eigvals`` of its band's
    system size (the issue's target: 4), and the cost per point against the chunk's length."""
    from gallopkit._blas import single_blas_thread
    from gallopkit.cable.modes import carry_roots

    rep = pick(size, 3, 1, 1)
    pts = design_map_chunk(size)

    @single_blas_thread
    def chunk(points, warm):
        with carry_roots():
            return [critical_wind_speed(p, "1.i", warm=warm) for p in points]

    chunk(pts[:2], True)  # imports and caches
    t_new, r_new = best(lambda: chunk(pts, True), rep)
    t_old, r_old = best(lambda: chunk(pts, False), rep)
    same = all((a.system_mode, a.structural_mode, a.plane, a.refused, a.buffer_modes)
               == (b.system_mode, b.structural_mode, b.plane, b.refused, b.buffer_modes) for a, b in zip(r_new, r_old))
    rel = max((abs(a.speed - b.speed) / b.speed for a, b in zip(r_new, r_old) if b.speed and np.isfinite(b.speed)),
              default=0.0)
    sysm = assemble(pts[0], "1.i")
    S = sysm.matrix(40.0)
    t_eig, _ = best(lambda: np.linalg.eigvals(S), pick(size, 200, 20, 5))
    n = len(pts)
    per_point = {}
    for length in pick(size, (10, 100), (5, 10), (2, 3)):
        reps = [pts[k % n] for k in range(length)]
        t, _ = best(lambda: chunk(reps, True), 1)
        per_point[str(length)] = 1e3 * t / length
    # the target (a point in at most 4 bare eigvals) is missed: where the time goes
    stages = stage_profile(lambda: chunk(pts, True))
    return {
        "stages_of_a_point": stages,
        "points": n, "system_size": sysm.size, "old_ms_per_point": 1e3 * t_old / n, "new_ms_per_point": 1e3 * t_new / n,
        "old_over_new": t_old / t_new, "labels_identical": bool(same), "max_relative_difference": rel,
        "eigen_solves_per_point_old": float(np.mean([r.evaluations for r in r_old])),
        "eigen_solves_per_point_new": float(np.mean([r.evaluations for r in r_new])),
        "eigvals_ms": 1e3 * t_eig, "point_in_eigvals_old": t_old / n / t_eig, "point_in_eigvals_new": t_new / n / t_eig,
        "ms_per_point_by_chunk_length": per_point,
    }


def bench_bases(size):
    """The modal bases of a design-map chunk built in one batch (``case_bases_many``: every
    dashpot's roots at once for N + 2 modes a plane, the band's N taken from them) against
    one point at a time with roots carried along the chunk (``carry_roots``, as a sweep chunk),
    then the same critical speeds on either (``basis_of``): the paper's cable, exact modes,
    N = 10, case 1.i (0.1 % inherent damping); ms a point, a point in bare ``eigvals`` of its
    30 x 30 system, identical labels and speeds, and where the batched point's time goes."""
    from gallopkit._blas import single_blas_thread
    from gallopkit.cable.modes import carry_roots
    from gallopkit.structure.bases import case_basis, case_bases_many

    rep = pick(size, 3, 1, 1)
    pts = design_map_chunk(size)

    @single_blas_thread
    def bases_pointwise():
        with carry_roots():
            return [(case_basis(p, "1.i", 10), case_basis(p, "1.i", 12)) for p in pts]

    @single_blas_thread
    def bases_batched():
        return case_bases_many(pts, "1.i")

    @single_blas_thread
    def pointwise():
        with carry_roots():
            return [critical_wind_speed(p, "1.i") for p in pts]

    @single_blas_thread
    def batched():
        return [critical_wind_speed(p, "1.i", basis_of=b) for p, b in zip(pts, case_bases_many(pts, "1.i"))]

    batched()  # imports and caches
    t_bp, _ = best(bases_pointwise, rep)
    t_bb, _ = best(bases_batched, rep)
    t_old, r_old = best(pointwise, rep)
    t_new, r_new = best(batched, rep)
    same = all((a.system_mode, a.structural_mode, a.plane, a.refused, a.buffer_modes)
               == (b.system_mode, b.structural_mode, b.plane, b.refused, b.buffer_modes) for a, b in zip(r_new, r_old))
    rel = max((abs(a.speed - b.speed) / b.speed for a, b in zip(r_new, r_old) if b.speed and np.isfinite(b.speed)),
              default=0.0)
    S = assemble(pts[0], "1.i").matrix(40.0)
    t_eig, _ = best(lambda: np.linalg.eigvals(S), pick(size, 200, 20, 5))
    n = len(pts)
    stages = stage_profile(batched, (
        ("modal bases, batched (roots, modes, frames)", "case_bases_many", "bases.py", True),
        ("assembly, basis handed in", "assemble_system", "system.py", True),
        ("onset search, eig included", "search_system", "search.py", True),
        ("eig (LAPACK geev)", "eig", "_linalg", False), ("Hopf Newton", "hopf_point", "hopf.py", True),
        ("eigenvector tracking", "track", "search.py", True), ("slopes", "slopes", "system.py", True)))
    return {
        "points": n, "system_size": S.shape[0],
        "bases_pointwise_ms_per_point": 1e3 * t_bp / n, "bases_batched_ms_per_point": 1e3 * t_bb / n,
        "bases_pointwise_over_batched": t_bp / t_bb,
        "pointwise_ms_per_point": 1e3 * t_old / n, "batched_ms_per_point": 1e3 * t_new / n,
        "pointwise_over_batched": t_old / t_new, "labels_identical": bool(same), "max_relative_difference": rel,
        "eigvals_ms": 1e3 * t_eig, "point_in_eigvals_pointwise": t_old / n / t_eig,
        "point_in_eigvals_batched": t_new / n / t_eig, "stages_of_a_batched_point": stages,
    }


#: Stages of a critical speed: (name, function name, part of its file's path, cumulative or own time).
_STAGES = (("modal basis (roots, frames)", "basis_for", "bases.py", True),
           ("modal basis handed in (a bridge's cache)", "case_basis", "bases.py", True),
           ("assembly, its basis included", "assemble_system", "system.py", True),
           ("eig (LAPACK geev)", "eig", "_linalg", False),
           ("S(U) in its real form, stacked (H6a)", "_real_matrices", "batch.py", True),
           ("the eigenvectors' slopes, stacked (H6a)", "_slope_diagonals", "batch.py", True),
           ("slopes of a complex system", "slopes", "system.py", True),
           ("eigenvector tracking", "_assign", "search.py", True),
           ("Hopf Newton (own time, the stacked solve below)", "hopf_steps", "hopf.py", False),
           ("bordered solves (stacked)", "_solves", "batch.py", True),
           ("Hermite hump", "hermite_hump", "onset.py", True),
           ("labels", "_describe", "search.py", True),
           ("the searches' own steps (a generator's time: the stacked answers to its requests not in it)", "search_system_steps", "search.py",
            True),
           ("parameters", "with_overrides", "overrides.py", True))


def stage_profile(fn, table=None) -> dict:
    """Where the time of `fn()` goes, by stage (`table`, default :data:`_STAGES`), as fractions of the whole
    under cProfile (which weighs the Python-heavy stages more than they cost)."""
    import cProfile
    import pstats

    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.runcall(fn)
    whole = time.perf_counter() - t0
    stats = pstats.Stats(prof).stats
    out = {"whole_s": whole}
    for name, func, where, cumulative in (_STAGES if table is None else table):
        out[name] = sum(v[3] if cumulative else v[2] for k, v in stats.items() if k[2] == func and where in k[0]) / whole
    return out


def bench_batch(size):
    """The lock-step batch (gallopkit.galloping.batch, issue 24) in one run, as ratios:

    - a design-map chunk of the paper's cable (exact modes, N = 10, case 1.i, 0.1 % inherent
      damping, roots carried along the chunk): :func:`gallopkit.critical_wind_speeds` against
      the same points one at a time (the batch of one), labels and speeds compared; a point's
      cost in bare ``eigvals`` of its system size (the issue's target: 4), and by stage;
    - ms a point against the batch's length (10, 100, 1000, and 10^4 at the real size: flat?)
      and the peak of traced memory (tracemalloc) against it;
    - one stay of the example bridge (exact, N = 10, case full: 40 x 40 and 48 x 48 systems)
      solved as today's search did it (each point alone, complex eigenvalue solves) and with
      the batch and the real form (H6), every array compared; and the two eigenvalue solves
      alone, real against complex, at those sizes.
    """
    import math
    import tracemalloc

    import gallopkit.galloping.batch as gb
    import gallopkit.scaleout.bridges.stay as stay_mod
    from gallopkit._blas import single_blas_thread
    from gallopkit.cable.modes import carry_roots
    from bridge_bench import EXAMPLE

    pts = design_map_chunk(size)
    n = len(pts)

    @single_blas_thread
    def batched(points):
        with carry_roots():
            return gallopkit.critical_wind_speeds(points, "1.i")

    @single_blas_thread
    def alone(points):
        with carry_roots():
            return [critical_wind_speed(p, "1.i") for p in points]

    batched(pts[:2])  # imports and caches
    rep = pick(size, 3, 1, 1)
    t_alone, r_alone = best(lambda: alone(pts), rep)
    t_batch, r_batch = best(lambda: batched(pts), rep)

    def labels(r):
        return r.system_mode, r.structural_mode, r.plane, r.refused, r.buffer_modes, r.truncation_doubtful

    same = all(labels(a) == labels(b) for a, b in zip(r_batch, r_alone))
    rel = max((abs(a.speed - b.speed) / b.speed for a, b in zip(r_batch, r_alone)
               if b.speed and math.isfinite(b.speed)), default=0.0)
    S = assemble(pts[0], "1.i").matrix(40.0)
    t_eig, _ = best(lambda: np.linalg.eigvals(S), pick(size, 200, 20, 5))
    chunk = {"points": n, "system_size": int(S.shape[0]), "alone_ms_per_point": 1e3 * t_alone / n,
             "batch_ms_per_point": 1e3 * t_batch / n, "alone_over_batch": t_alone / t_batch,
             "labels_identical": bool(same), "max_relative_difference": rel, "eigvals_ms": 1e3 * t_eig,
             "eigen_solves_per_point": float(np.mean([r.evaluations for r in r_batch])),
             "point_in_eigvals": t_batch / n / t_eig,
             "stages_of_a_point": stage_profile(lambda: batched(pts))}
    # the cost a point and the traced memory against the batch's length
    per_point, memory = {}, {}
    for length in pick(size, (10, 100, 1000, 10**4), (10, 100), (2, 3)):
        reps = [pts[k % n] for k in range(length)]
        t, _ = best(lambda: batched(reps), 1)
        per_point[str(length)] = 1e3 * t / length
    for length in pick(size, (10, 100, 300), (4, 16), (2, 3)):
        reps = [pts[k % n] for k in range(length)]
        tracemalloc.start()
        batched(reps)
        memory[str(length)] = tracemalloc.get_traced_memory()[1] / 1e6
        tracemalloc.stop()
    # one stay of the example bridge: today's search (each point alone, complex solves) against the batch
    from gallopkit.scaleout.bridges.spec import load_bridge

    small = [] if size == "full" else ["design.yaw.count=2", "design.coefficients.count=2",
                                       "design.coefficients.rtol=0.3", *(["analysis.n_modes=2", "design.scruton_modes=2"] if size == "smoke" else [])]
    bridge = load_bridge(EXAMPLE, small)
    i = pick(size, 5, 5, 0)
    batch_of = stay_mod._criticals

    def each_alone(points):
        return [x for q in points for x in batch_of([q])]

    def old_stay():
        gb.REAL_FORM, stay_mod._criticals = False, each_alone
        try:
            return stay_mod.solve_stay(bridge, i)
        finally:
            gb.REAL_FORM, stay_mod._criticals = True, batch_of

    t_old, a_old = best(old_stay, 1)
    t_new, a_new = best(lambda: stay_mod.solve_stay(bridge, i), 1)
    worst, labels_same = 0.0, True
    for k, x in a_old.items():
        x, y = np.asarray(x), np.asarray(a_new[k])
        if x.dtype.kind == "f":
            both = np.isfinite(x) & np.isfinite(y)
            labels_same &= bool(np.array_equal(np.isnan(x), np.isnan(y)))
            if both.any():
                worst = max(worst, float(np.max(np.abs(x[both] - y[both]) / np.maximum(np.abs(x[both]), 1e-300))))
        else:
            labels_same &= bool(np.array_equal(x, y))
    stay = {"stay": i, "today_s": t_old, "batch_real_form_s": t_new, "today_over_batch": t_old / t_new,
            "labels_identical": labels_same, "max_relative_difference": worst,
            "stages": stage_profile(lambda: stay_mod.solve_stay(bridge, i))}
    solves = {}
    rng = np.random.default_rng(0)
    for m in (40, 48):
        A = rng.standard_normal((m, m))
        Z = A + 1j * rng.standard_normal((m, m))
        t_r, _ = best(lambda: np.linalg.eig(A), pick(size, 200, 20, 3))
        t_c, _ = best(lambda: np.linalg.eig(Z), pick(size, 200, 20, 3))
        solves[str(m)] = {"real_ms": 1e3 * t_r, "complex_ms": 1e3 * t_c, "complex_over_real": t_c / t_r}
    return {"design_map_chunk": chunk, "ms_per_point_by_batch_length": per_point,
            "traced_peak_mb_by_batch_length": memory, "stay": stay, "eig_real_vs_complex": solves}


def bench_fig5(size):
    p = gallopkit.load_params(PAPER)
    critical_wind_speed(p, "1.i")  # imports and caches warm
    cases = ("1.i", "1.ii", "1.i.r", "1.ii.r")
    t, res = best(lambda: [critical_wind_speed(p, c).speed for c in cases], pick(size, 20, 3, 1))
    return {"four_critical_speeds_s": t, "speeds": dict(zip(cases, res))}


def bench_modal_vs_fe(size):
    """Time of the exact modal `full` solve and of the coarsest FE mesh within 0.1 % of it."""
    from gallopkit.fe.critical import critical_wind_speed_fe

    p = gallopkit.load_params(PAPER, ["analysis.modal_method=exact"])
    t_modal, r = best(lambda: critical_wind_speed(p, "full"), 3)
    meshes = (8, 12, 16, 24, 32, 48, 64, 96, 128)  # coarse to fine: the first within 0.1 % is matched
    rows = []
    for E in meshes:
        t0 = time.perf_counter()
        fe = critical_wind_speed_fe(p, "full", elements=E)
        t_fe = time.perf_counter() - t0
        rel = abs(fe.speed - r.speed) / r.speed
        rows.append({"elements": E, "speed": fe.speed, "relative_difference": rel, "time_s": t_fe})
        if rel <= 1e-3:
            break
    matched = next((x for x in rows if x["relative_difference"] <= 1e-3), None)
    return {
        "modal_speed": r.speed, "modal_s": t_modal, "meshes": rows,
        "fe_matched_elements": matched and matched["elements"],
        "fe_over_modal": (matched["time_s"] / t_modal) if matched else None,
    }


def _search_points(n_modes, size):
    """(params, case) of the comparison: the paper's cases over yaws and coefficients, exact
    modes; with 0.5 % inherent damping from N = 20 (without it a mode with a node near the
    damper gallops from zero wind, README)."""
    cases = pick(size, ("1.i", "1.ii", "1.i.r", "1.ii.r", "full"), ("1.i", "full"), ("1.i", "full"))
    spread = pick(size, [(y, c) for y in (90, 60, 120, 30) for c in ("optimal", "2e5", "6e5")],
                  [(90, "optimal"), (60, "2e5")], [(60, "2e5")])
    zs = 0.005 if n_modes >= 20 else 0.0
    out = []
    for yaw, c in spread:
        p = gallopkit.load_params(PAPER, ["analysis.modal_method=exact", f"analysis.n_modes={n_modes}",
                                          f"cable.structural_damping_ratio={zs}", f"wind.yaw={yaw}",
                                          f"dampers.0.coefficient={c}"])
        out += [(p, case) for case in cases]
    return out


def _sweep_points(N, size):
    """A damper-coefficient sweep of the paper's cable with exact modes (case full, 0.5 %
    inherent damping at N = 40, as _search_points), the points in sweep order."""
    extra = ["cable.structural_damping_ratio=0.005"] if N == 40 else []
    base = gallopkit.load_params(PAPER, ["analysis.modal_method=exact", f"analysis.n_modes={N}", *extra])
    coefs = np.geomspace(3e4, 1.5e6, pick(size, 40, 6, 3))
    return [(with_overrides(base, {"dampers.0.coefficient": float(c)}), "full") for c in coefs]


def bench_search(size):
    """The bordered Hopf Newton (docs/theory.md (H1)-(H5)) against the march and Brent's
    method on the same points (systems assembled once), the critical speed against three bare
    eigenvalue solves, and roots carried along a coefficient sweep (gallopkit.cable.modes.carry_roots)."""
    from gallopkit.cable.modes import band_wavenumbers, carry_roots

    rep = pick(size, 3, 1, 1)
    out = {}
    for N in (10, 40):
        pts = [(p, case, assemble(p, case)) for p, case in _search_points(N, size)]
        t = {}
        res = {}
        for kind in ("hopf", "march"):
            t[kind], res[kind] = best(lambda: [critical_wind_speed(p, c, system=s, search=kind) for p, c, s in pts],
                                      rep)
        labels = all((a.system_mode, a.structural_mode, a.plane) == (b.system_mode, b.structural_mode, b.plane)
                     for a, b in zip(res["hopf"], res["march"]))
        rel = max((abs(a.speed - b.speed) / b.speed for a, b in zip(res["hopf"], res["march"]) if b.speed), default=0.0)
        same = all((a.speed is None) == (b.speed is None) for a, b in zip(res["hopf"], res["march"]))
        out[f"N{N}"] = {
            "points": len(pts), "size": pts[0][2].size,
            "hopf_ms_per_point": 1e3 * t["hopf"] / len(pts), "march_ms_per_point": 1e3 * t["march"] / len(pts),
            "march_over_hopf": t["march"] / t["hopf"],
            "eigen_solves_per_point_hopf": float(np.mean([r.evaluations for r in res["hopf"]])),
            "eigen_solves_per_point_march": float(np.mean([r.evaluations for r in res["march"]])),
            "newton_solves_per_point": float(np.mean([r.newton_solves for r in res["hopf"]])),
            "labels_identical": bool(labels), "speeds_agree": bool(same and rel <= 1e-9),
            "max_relative_difference": rel,
        }
    # per point along a sweep, everything included (assembly, modes, roots): the new path
    # (Hopf Newton, roots carried from the neighbouring point) against the march with the
    # roots computed afresh, as every point cost before, on the same points
    for N in (10, 40):
        sweep_pts = _sweep_points(N, size)

        def new():
            with carry_roots():
                return [critical_wind_speed(p, c) for p, c in sweep_pts]

        t_new, r_new = best(new, rep)
        t_old, r_old = best(lambda: [critical_wind_speed(p, c, search="march") for p, c in sweep_pts], rep)
        rel = max((abs(a.speed - b.speed) / b.speed for a, b in zip(r_new, r_old) if b.speed), default=0.0)
        out[f"sweep_N{N}"] = {
            "points": len(sweep_pts), "new_ms_per_point": 1e3 * t_new / len(sweep_pts),
            "old_ms_per_point": 1e3 * t_old / len(sweep_pts), "old_over_new": t_old / t_new,
            "labels_identical": all((a.system_mode, a.structural_mode, a.plane) == (b.system_mode, b.structural_mode,
                                                                                    b.plane)
                                    for a, b in zip(r_new, r_old)),
            "speeds_agree": all((a.speed is None) == (b.speed is None) for a, b in zip(r_new, r_old)) and rel <= 1e-9,
            "max_relative_difference": rel,
        }
    # one critical speed (case full, N = 10, given its system) against 3 bare eigvals of its size
    p = gallopkit.load_params(PAPER, ["analysis.modal_method=exact"])
    sysm = assemble(p, "full")
    t_cr, r = best(lambda: critical_wind_speed(p, "full", system=sysm), pick(size, 30, 5, 2))
    S = sysm.matrix(r.speed)
    t_eig, _ = best(lambda: np.linalg.eigvals(S), pick(size, 200, 20, 5))
    out["critical_vs_3_eigvals"] = {"critical_s": t_cr, "eigen_solves": r.evaluations,
                                    "three_eigvals_s": 3 * t_eig, "ratio": t_cr / (3 * t_eig)}
    # roots along a coefficient sweep through eta = 2, cold and carried
    etas = np.linspace(0.2, 6.0, pick(size, 200, 20, 8))
    t_cold, cold = best(lambda: [band_wavenumbers(0.08, e, 10) for e in etas], rep)

    def warm():
        with carry_roots() as carry:
            return [band_wavenumbers(0.08, e, 10) for e in etas], carry

    t_warm, (hot, carry) = best(warm, rep)
    agree = max(float(np.abs(a[0] - b[0]).max() / np.abs(a[0]).max()) if a[0].shape == b[0].shape else np.inf
                for a, b in zip(cold, hot))
    out["roots_warm_vs_cold"] = {"points": etas.size, "cold_s": t_cold, "warm_s": t_warm,
                                 "cold_over_warm": t_cold / t_warm, "warm_starts": carry.warm,
                                 "cold_starts": carry.cold, "max_relative_difference": agree}
    return out


class PeakRSS:
    """Peak resident memory of this process while the block runs (sampled every 20 ms)."""

    def __enter__(self):
        import psutil

        self.proc = psutil.Process()
        self.base = self.proc.memory_info().rss
        self.peak = self.base
        self._stop = threading.Event()
        self._t = threading.Thread(target=self._run, daemon=True)
        self._t.start()
        return self

    def _run(self):
        while not self._stop.is_set():
            self.peak = max(self.peak, self.proc.memory_info().rss)
            time.sleep(0.02)

    def __exit__(self, *exc):
        self._stop.set()
        self._t.join()

    @property
    def growth_mb(self):
        return (self.peak - self.base) / 2**20


class Clusters:
    """The local clusters of a run: a new one for every request at the real sizes, or one
    cluster shared by the whole run (smoke), scaled to the workers asked for."""

    def __init__(self, shared: bool):
        self.shared = shared
        self._one = None

    def __call__(self, n):
        """A started (cluster, client) with `n` workers; close with :meth:`release`."""
        from distributed import Client

        from gallopkit.scaleout.sweep import local_cluster

        if not self.shared:
            cluster = local_cluster(n)  # the cluster a sweep makes for itself
            return cluster, Client(cluster)
        if self._one is None:
            cluster = local_cluster(n)
            self._one = (cluster, Client(cluster))
        cluster, client = self._one
        if len(cluster.workers) != n:
            cluster.scale(n)
            client.wait_for_workers(n)
            while len(client.scheduler_info()["workers"]) != n:  # scaled down: until the others left
                time.sleep(0.05)
        return self._one

    def release(self, cluster, client):
        if not self.shared:
            client.close()
            cluster.close()

    def close(self):
        if self._one is not None:
            cluster, client = self._one
            self._one = None
            client.close()
            try:
                cluster.close()
            except KeyError:  # distributed's status watcher on a scaled-down LocalCluster; the workers are gone
                pass


def bench_fragility(size, clusters):
    """Samples per second of a fragility run on 1 and 2 workers (cluster start-up excluded)."""
    from gallopkit.scaleout.fragility import fragility

    block = {"cable.structural_damping_ratio": {"distribution": "uniform", "low": 0.001, "high": 0.004},
             "aerodynamics.lift_slope": {"distribution": "normal", "mean": -2.43, "std": 0.2}}
    p = gallopkit.load_params(PAPER, {"analysis.modal_method": "exact", "uncertainty": block})
    n = pick(size, 128, 32, 4)
    times, failed = {}, 0
    for w in (1, 2):
        cluster, client = clusters(w)
        try:
            fragility(p, 2, "full", scheduler=cluster.scheduler_address, progress=False, seed=1)  # imports, caches
            t0 = time.perf_counter()
            ds = fragility(p, n, "full", scheduler=cluster.scheduler_address, progress=False)
            times[w] = time.perf_counter() - t0
            failed = int(ds["failed"])
        finally:
            clusters.release(cluster, client)
    return {"samples": n, "failed": failed, "samples_per_s_1_worker": n / times[1],
            "samples_per_s_2_workers": n / times[2], "speedup_2_over_1": times[1] / times[2]}


def bench_sweeps(size, clusters):
    from gallopkit.scaleout.sweep import sweep

    out = {}
    # throughput with 1 and 2 workers on the same grid (cluster start-up excluded)
    p = gallopkit.load_params(PAPER, ["analysis.modal_method=exact"])
    n = pick(size, 24, 8, 3)
    vary = {"dampers.0.position": np.linspace(0.02, 0.12, n), "dampers.0.coefficient": np.linspace(1e5, 1e6, n)}
    times = {}
    for w in (1, 2):
        cluster, client = clusters(w)
        try:
            sweep(p, {"dampers.0.position": [0.05, 0.06]}, scheduler=cluster.scheduler_address, progress=False)
            t0 = time.perf_counter()
            sweep(p, vary, scheduler=cluster.scheduler_address, progress=False)
            times[w] = time.perf_counter() - t0
        finally:
            clusters.release(cluster, client)
    out["throughput"] = {
        "points": n * n,
        "points_per_s_1_worker": n * n / times[1],
        "points_per_s_2_workers": n * n / times[2],
        "speedup_2_over_1": times[1] / times[2],
    }
    # peak client memory as the sweep grows, streamed to disk (cheap points: 1 mode, 1.ii)
    cheap = gallopkit.load_params(PAPER, ["analysis.n_modes=1"])
    sizes = pick(size, (10**4, 10**5), (10**3, 10**4), (50, 200))
    mem = {}
    cluster, client = clusters(2)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            # a first small sweep pays the one-time imports and caches of the client
            sweep(cheap, {"dampers.0.position": np.linspace(0.02, 0.12, pick(size, 50, 50, 10))}, case="1.ii",
                  scheduler=cluster.scheduler_address, progress=False, output=Path(tmp) / "warm.nc").close()
            for npts in sizes:
                k = int(round(npts**0.5))
                v = {"dampers.0.position": np.linspace(0.02, 0.12, k), "dampers.0.coefficient": np.linspace(1e5, 1e6, npts // k)}
                with PeakRSS() as m:
                    t0 = time.perf_counter()
                    ds = sweep(cheap, v, case="1.ii", scheduler=cluster.scheduler_address, progress=False,
                               output=Path(tmp) / f"m{npts}.nc")
                    ds.close()
                mem[str(npts)] = {"client_peak_growth_mb": m.growth_mb, "time_s": time.perf_counter() - t0,
                                  "points": k * (npts // k)}
    finally:
        clusters.release(cluster, client)
    out["memory"] = mem
    # the design-map target: 100 x 100 exact-mode critical speeds, N = 10, case 1.i (a cluster of its
    # own, its start included; on the shared cluster when smoke)
    k = pick(size, 100, 10, 4)
    v = {"dampers.0.position": np.linspace(0.01, 0.2, k), "dampers.0.coefficient": np.linspace(5e4, 2e6, k)}
    where = {"scheduler": clusters(2)[0].scheduler_address} if clusters.shared else {"workers": 2}
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        ds = sweep(p, v, case="1.i", progress=False, output=Path(tmp) / "map.nc", **where)
        n_stable = int(ds.critical_wind_speed.isnull().sum())
        ds.close()
    out["design_map"] = {"grid": [k, k], "time_s": time.perf_counter() - t0,
                         "cluster_start_included": not clusters.shared, "stable_points": n_stable}
    return out


def bench_devices(size):
    """Exact modes with real devices, N = 10 a plane: times and ratios within this run."""
    import numpy as np

    from gallopkit.cable.dampers import Device
    from gallopkit.cable.devicemodes import device_modes
    from gallopkit.cable.modes import damper_modes

    rep = pick(size, 5, 2, 1)
    T, m, L = 3.69e6, 98.6, 215.11
    c = 75894.8
    Y = np.array([[0.0, 1.0]])
    t_ded, _ = best(lambda: damper_modes(L, T, m, 0.08, c, 10, "exact", "y"), rep)
    t_gen, _ = best(lambda: device_modes(L, T, m, [Device(0.08, 0.0, c)], 10, Y), rep)
    t_law, _ = best(lambda: device_modes(L, T, m, [Device(0.08, 0.0, c, stiffness=1e5, support_stiffness=1e6)],
                                         10, Y), rep)
    t_two, _ = best(lambda: device_modes(L, T, m, [Device(0.08, 0.0, c), Device(0.95, 45.0, 3e5)], 10, np.eye(2)),
                    rep)
    p = gallopkit.load_params(PAPER, ["analysis.modal_method=exact", "dampers.0.stiffness=1e5"])
    from gallopkit.structure.tuning import maximise

    # the search on the slope of the damping (docs/theory.md (D8)) against the previous
    # search (21-point scan and bounded Brent on the damping), both with this solver
    t_max, r = best(lambda: maximise(p, 0, 1), rep)
    t_scan, r_scan = best(lambda: maximise(p, 0, 1, _search="scan"), rep)
    return {"dedicated_dashpot_s": t_ded, "general_dashpot_s": t_gen, "general_over_dedicated": t_gen / t_ded,
            "spring_and_bracket_s": t_law, "two_planes_coupled_s": t_two, "maximise_s": t_max,
            "maximise_evaluations": r.evaluations, "maximise_scan_s": t_scan,
            "maximise_scan_evaluations": r_scan.evaluations, "scan_over_slope": t_scan / t_max,
            "maximise_coefficient_relative_difference": abs(r.coefficient / r_scan.coefficient - 1.0),
            "maximise_damping_relative_difference": abs(r.damping_ratio / r_scan.damping_ratio - 1.0)}


def bench_fe_modes(size):
    """FE modes against exact modes for one critical speed, and the FE mode solve's scaling."""
    from gallopkit.structure.bases import fe_frames

    rep = pick(size, 7, 1, 1)
    out = {}
    exact = gallopkit.load_params(PAPER, ["analysis.modal_method=exact"])
    fe = gallopkit.load_params(PAPER, ["analysis.modal_method=fe"])
    for case in pick(size, ("1.i", "full"), ("1.i",), ("1.i",)):
        t_ex, r_ex = best(lambda: critical_wind_speed(exact, case), rep)
        t_fe, r_fe = best(lambda: critical_wind_speed(fe, case, estimate=False), rep)
        t_est, r_est = best(lambda: critical_wind_speed(fe, case), rep)
        out[case] = {"exact_s": t_ex, "fe_s": t_fe, "fe_with_error_estimate_s": t_est,
                     "fe_over_exact": t_fe / t_ex, "fe_elements": r_est.elements,
                     "relative_difference": abs(r_fe.speed - r_ex.speed) / r_ex.speed,
                     "fe_error_estimate_relative": r_est.error_estimate / r_est.speed}
    scaling = {}
    counts = pick(size, (100, 1000, 10_000), (100, 1000), (100, 1000))
    for kind, over in (("string", []), ("beam", ["cable.bending_stiffness=2e6", "cable.axial_stiffness=2.2e9"])):
        p = gallopkit.load_params(PAPER, ["analysis.modal_method=fe", *over])
        rows = []
        for n in counts:
            t, frames = best(lambda: fe_frames(p, 10, n), 1 if n >= 10_000 else rep)
            rows.append({"elements": n, "actual_elements": frames[0].elements, "seconds": t,
                         "us_per_element": 1e6 * t / frames[0].elements})
        scaling[kind] = {"rows": rows, "time_ratio_last_over_first_per_element":
                         rows[-1]["us_per_element"] / rows[0]["us_per_element"]}
    out["scaling"] = scaling
    return out


def bench_postcritical(size):
    from gallopkit.postcritical import PARKINSON_SMITH_SQUARE, section_averaging, section_limit_cycles
    from gallopkit.postcritical.cable import model_system, simulate
    from gallopkit.postcritical.cycles import limit_cycles

    n, beta = 4.3e-4, 0.00196
    U0 = 2 * beta / (n * PARKINSON_SMITH_SQUARE[0])
    U = U0 * np.linspace(1.01, 2.5, pick(size, 150, 40, 10))
    section_limit_cycles(PARKINSON_SMITH_SQUARE, n, beta, U[:2])  # imports warm
    t, hb = best(lambda: section_limit_cycles(PARKINSON_SMITH_SQUARE, n, beta, U), pick(size, 3, 2, 1))
    av = section_averaging(PARKINSON_SMITH_SQUARE, n, beta, U)
    diff = np.nanmax(np.abs(hb.amplitude.values - av.amplitude.values) / av.amplitude.values)
    out = {"section": {"speeds": int(U.size), "seconds": t, "speeds_per_second": U.size / t,
                       "folds_over_U0": sorted(float(f) for f in hb.fold_wind_speed.values / U0),
                       "max_relative_difference_from_averaging": float(diff)}}
    p = gallopkit.load_params(ROOT / "params" / "dry_cable.yaml")
    N, speed = pick(size, 2, 1, 1), 26.0
    t0 = time.perf_counter()
    ds = limit_cycles(p, [speed], n_modes=N)
    t_hb = time.perf_counter() - t0
    A, f = float(ds.amplitude[0, 0]), float(ds.frequency[0, 0])
    t0 = time.perf_counter()
    sim = simulate(p, speed, 5 / f, system=model_system(p, "1.i", N), initial_state=ds.cycle_state.values[0, 0],
                   samples_per_period=200)
    t_sim = time.perf_counter() - t0
    last = sim.time.values >= 4 / f
    qx = sim.displacement_x.values[last] - sim.displacement_x.values[last].mean(0)
    qy = sim.displacement_y.values[last] - sim.displacement_y.values[last].mean(0)
    out["cable"] = {"modes_a_plane": N, "wind_speed": speed, "critical_wind_speed": ds.attrs["critical_wind_speed"],
                    "amplitude_m": A, "frequency_hz": f, "floquet_multiplier": float(ds.floquet_multiplier[0, 0]),
                    "harmonic_balance_s": t_hb, "five_periods_integration_s": t_sim,
                    "amplitude_relative_difference": float(np.hypot(qx, qy).max() / A - 1)}
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_true", help="shrunk grids (about a minute)")
    g.add_argument("--smoke", action="store_true", help="tiny grids on one shared cluster, for the test suite")
    ap.add_argument("--json", action="store_true", help="print one JSON object only")
    args = ap.parse_args(argv)
    size = "smoke" if args.smoke else "quick" if args.quick else "full"
    res = {"gallopkit_version": gallopkit.__version__, "size": size}
    clusters = Clusters(shared=size == "smoke")
    steps = [("critical_vs_solves", bench_critical_vs_solves), ("truncation", bench_truncation),
             ("buffered", bench_buffered),
             ("bases", bench_bases), ("batch", bench_batch),
             ("search", bench_search), ("fig5", bench_fig5),
             ("modal_vs_fe", bench_modal_vs_fe), ("devices", bench_devices), ("fe_modes", bench_fe_modes),
             ("postcritical", bench_postcritical),
             ("sweeps", lambda z: bench_sweeps(z, clusters)),
             ("fragility", lambda z: bench_fragility(z, clusters)),
             ("bridge", lambda z: bench_bridge(z, clusters, PeakRSS)), ("explorer", bench_explorer)]
    res["section_seconds"] = {}  # what each section took (wall), to keep the smoke run cheap
    try:
        for name, fn in steps:
            if not args.json:
                print(f"... {name}", file=sys.stderr, flush=True)
            t0 = time.perf_counter()
            res[name] = fn(size)
            res["section_seconds"][name] = round(time.perf_counter() - t0, 2)
    finally:
        clusters.close()
    if args.json:
        print(json.dumps(res))
    else:
        print(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
