"""Issue 24's figures on an earlier tree and on this one, in ONE run, in turn (before, this,
before, this, ...), so that the ratio of each pair holds while the machine's speed drifts.

    python benchmarks/before_after.py [--before REV] [--rounds R] [--figures chunk,stay,bridge,map100]
                                      [--json FILE]

REV (default :data:`BEFORE`, the tree issue 24 was measured on) is checked out into a temporary
git worktree, removed at the end (also when interrupted). Both trees run the same inputs
(this tree's ``params/``) with the same interpreter; the in-process figures come from
:mod:`issue24_probe` (CPU time), the example bridge from the command line ``gallopkit bridge
params/bridges/example_fan.yaml --workers 2`` (wall time, cluster start included). Prints
one line a run, then the medians and the median of the pairs' ratios (before / this).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The commit issue 24's "today" figures describe (main when the issue was taken up).
BEFORE = "fa5b319"
FIGURES = ("chunk", "stay", "bridge", "map100")


def _run(tree: Path, figure: str, tmp: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    if figure == "bridge":
        out = tmp / "bridge.nc"
        t0 = time.perf_counter()
        # run from the tree measured: ``python -m`` puts the working folder first on the path
        done = subprocess.run([sys.executable, "-m", "gallopkit", "bridge", str(ROOT / "params" / "bridges" / "example_fan.yaml"),
                               "--workers", "2", "--no-progress", "-o", str(out)], cwd=tree, env=env,
                              capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if done.returncode != 0:
            raise RuntimeError(f"bridge on {tree} exited {done.returncode}: {done.stderr.strip()[-300:]}")
        check = subprocess.run([sys.executable, "-c", "import gallopkit; print(gallopkit.__file__)"], cwd=tree,
                               env=env, capture_output=True, text=True).stdout.strip()
        if Path(check).resolve().parents[1] != tree.resolve():
            raise RuntimeError(f"bridge: the command imported {check}, not the tree {tree}")
        out.unlink(missing_ok=True)
        return {"wall_s": wall}
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "issue24_probe.py"), figure], cwd=ROOT,
                          env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{figure} on {tree} exited {done.returncode}: {done.stderr.strip()[-300:]}")
    res = json.loads(done.stdout.strip().splitlines()[-1])
    if Path(res.pop("tree")).resolve() != tree.resolve():
        raise RuntimeError(f"{figure}: the probe imported another tree than {tree}")
    return res


#: The figure of each run that the pairs compare (smaller is faster).
KEY = {"chunk": "ms_per_point", "stay": "cpu_s", "bridge": "wall_s", "map100": "wall_s"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", default=BEFORE)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--figures", default=",".join(FIGURES))
    ap.add_argument("--json", type=Path)
    a = ap.parse_args(argv)
    figures = [f for f in a.figures.split(",") if f]
    bad = [f for f in figures if f not in FIGURES]
    if bad or a.rounds < 1:
        print(f"before_after: --figures {a.figures!r} / --rounds {a.rounds}: allowed are {', '.join(FIGURES)} "
              "and at least 1 round", file=sys.stderr)
        return 2
    report: dict = {"before": a.before, "after": "this tree", "rounds": a.rounds, "figures": {}}
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        old = tmp / "before"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(old), a.before], cwd=ROOT, check=True)
        try:
            for fig in figures:
                runs = {"before": [], "after": []}
                for r in range(a.rounds):
                    for side, tree in (("before", old), ("after", ROOT)):
                        res = _run(tree, fig, tmp)
                        runs[side].append(res)
                        print(f"{fig} round {r + 1} {side}: {KEY[fig]} = {res[KEY[fig]]:.4g}", flush=True)
                k = KEY[fig]
                ratios = [b[k] / n[k] for b, n in zip(runs["before"], runs["after"])]
                report["figures"][fig] = {
                    "key": k, "before_median": statistics.median(x[k] for x in runs["before"]),
                    "after_median": statistics.median(x[k] for x in runs["after"]),
                    "before_over_after_median": statistics.median(ratios), "runs": runs}
                f = report["figures"][fig]
                print(f"{fig}: {k} before {f['before_median']:.4g}, this tree {f['after_median']:.4g}, "
                      f"before / this {f['before_over_after_median']:.3g}", flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(old)], cwd=ROOT, check=False)
    if a.json is not None:
        a.json.write_text(json.dumps(report, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
