"""The results pipeline: ``gallopkit run`` regenerates the artefacts in results/.

Until the notebooks exist it runs the paper's analysis directly: the eigenvalue dataset
and the table of critical speeds against the paper's Fig. 5.
"""
from __future__ import annotations

import csv
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

from .params import load_params

__all__ = ["run"]

ROOT = Path(__file__).resolve().parents[1]
FIG5 = {"1.i": 70.0, "1.ii": 80.0, "1.i.r": 73.0, "1.ii.r": 85.0}


def run(params_file=None, output=None, only=None, quick=False) -> int:
    from .dataset import eigenvalues, save
    from .system import critical_wind_speed

    params_file = Path(params_file or ROOT / "params" / "paper.yaml")
    output = Path(output or ROOT / "results")
    params = load_params(params_file)
    final = output / "paper"
    output.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".paper.", dir=output))
    try:
        print(f"[1/1] paper: eigenvalues and critical speeds of {params_file}", flush=True)
        ds = eigenvalues(params)
        save(ds, tmp / "eigenvalues.nc")
        rows = []
        for case in params.analysis.cases:
            r = critical_wind_speed(params, case)
            rows.append({"case": case, **r.as_dict(), "paper": FIG5.get(case)})
        with open(tmp / "critical_speeds.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        (tmp / "critical_speeds.json").write_text(json.dumps(rows, indent=1) + "\n")
        if final.exists():
            shutil.rmtree(final)
        os.replace(tmp, final)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    print(f"wrote {final}", flush=True)
    return 0
