"""Interrupted runs and sweeps: SIGINT (Ctrl-C, sent to the whole process group as a terminal
does), SIGTERM and SIGKILL to real ``gallopkit run`` and ``gallopkit sweep`` processes.

Earlier results stay byte for byte, no temporary file outlives the run (for SIGKILL: the
next run removes it), Ctrl-C prints one line and no traceback, no kernel or worker process
is left behind, and a resumed sweep writes the file of an uninterrupted one.

Every wait is for an event (a file appearing, a process ending), with generous deadlines as
failure bounds only: these tests need not run one after another (no xdist group)."""
from __future__ import annotations

import signal
import sys
from pathlib import Path

import pytest

from helpers_process import (GOOD, PAPER, dead_pid, descendants, digests, popen, temporaries, until, wait_gone,
                             write_notebook)

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")

#: ``gallopkit run`` (the CLI's main) on a workbook of test notebooks: ROOT/notebooks.
RUNNER = """
import sys
from pathlib import Path
from gallopkit.workbook import pipeline
from gallopkit.cli import main
pipeline.NOTEBOOKS_DIR = Path(sys.argv[1]) / "notebooks"
sys.exit(main(sys.argv[2:]))
"""
#: A notebook that says where its kernel runs, then works for a long time.
SLOW = """
import os, pathlib, time
pathlib.Path("started.tmp").write_text(str(os.getpid()))
pathlib.Path("started.tmp").rename("started")  # whole, or not there
time.sleep(120)
"""


# ---------------------------------------------------------------------------------------
# gallopkit run
@pytest.fixture
def workbook(tmp_path):
    root = tmp_path / "root"
    (root / "notebooks").mkdir(parents=True)
    write_notebook(root / "notebooks" / "slow.ipynb", SLOW)
    write_notebook(root / "notebooks" / "fast.ipynb", GOOD)
    out = tmp_path / "results"
    (out / "slow").mkdir(parents=True)
    (out / "slow" / "slow.ipynb").write_text("{}")
    (out / "slow" / "result.txt").write_text("earlier results")
    return root, out


def _start_run(root: Path, out: Path, *names):
    return popen([sys.executable, "-c", RUNNER, root, "run", "--params", PAPER, "--output", out, "--only", *names])


def _kernel_started(out: Path):
    found = list(out.glob(".slow.gallopkit-*.tmp/started"))
    return int(found[0].read_text()) if found else None


@pytest.mark.parametrize("sig, status, line", [(signal.SIGINT, 130, "gallopkit: interrupted"),
                                               (signal.SIGTERM, 143, "gallopkit: terminated (SIGTERM)")],
                         ids=["SIGINT", "SIGTERM"])
def test_interrupted_run_cleans_up_and_keeps_earlier_results(workbook, sig, status, line):
    import os

    root, out = workbook
    before = digests(out)
    proc = _start_run(root, out, "slow")
    kernel = until(lambda: _kernel_started(out), proc, what="the notebook's cell to run")
    os.killpg(proc.pid, sig)  # as a terminal's Ctrl-C: to the whole process group
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == status, err
    assert "Traceback" not in err and err.strip().splitlines() == [line]
    assert digests(out) == before, "earlier results byte for byte"
    assert temporaries(out) == [], "no temporary folder left"
    assert wait_gone([kernel]) == [], "the kernel is stopped"


def test_killed_run_leaves_a_temporary_folder_that_the_next_run_removes(workbook, monkeypatch, capsys):
    import os

    from gallopkit.cli import main
    from gallopkit.workbook import pipeline

    root, out = workbook
    before = digests(out)
    proc = _start_run(root, out, "slow")
    kernel = until(lambda: _kernel_started(out), proc, what="the notebook's cell to run")
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=120)
    assert wait_gone([kernel], timeout=60) == [], "the orphaned kernel notices and ends"
    assert len(list(out.glob(".slow.gallopkit-*.tmp"))) == 1
    # the next run: in this process (what RUNNER does), its status is the CLI's exit status
    monkeypatch.setattr(pipeline, "NOTEBOOKS_DIR", root / "notebooks")
    assert main(["run", "--params", str(PAPER), "--output", str(out), "--only", "fast"]) == 0, capsys.readouterr().err
    assert temporaries(out) == [], "the next run removed the killed run's folder"
    after = digests(out)
    assert {k: v for k, v in after.items() if k.startswith("slow/")} == before
    assert (out / "fast" / "result.txt").read_text() == "quick=False"


# ---------------------------------------------------------------------------------------
# gallopkit sweep
SWEEP_SET = {"analysis.modal_method": "exact", "analysis.n_modes": 20}  # ~35 ms a point
SWEEP_VARY = "dampers.0.position=0.02:0.12:32"  # 4 slabs of 8 points (the layout depends on the grid only)


def _sweep_args(out: Path, *extra) -> list[str]:
    args = ["sweep", str(PAPER), "--vary", SWEEP_VARY, "--case", "1.i", "--no-progress", "-o", str(out), *extra]
    for k, v in SWEEP_SET.items():
        args += ["--set", f"{k}={v}"]
    return args


def _slabs(out: Path) -> int:
    return len(list(Path(f"{out}.partial").glob("slab-*.npz")))


def _interrupt_after_a_slab(out: Path, sig, *extra):
    """A real ``gallopkit sweep`` on a local cluster of its own, signalled (to its process
    group) once it has written one more slab than there were: mid-sweep by construction."""
    import os

    n0 = _slabs(out)
    proc = popen([sys.executable, "-m", "gallopkit", *_sweep_args(out, "--workers", "1", *extra)])
    until(lambda: _slabs(out) > n0, proc, what="a slab to complete")
    workers = descendants(proc.pid)
    os.killpg(proc.pid, sig)
    _, err = proc.communicate(timeout=120)
    assert _slabs(out) < 4, "interrupted mid-sweep"  # what the next stage needs
    assert wait_gone(workers) == [], "no dask worker outlives the sweep"
    return proc.returncode, err


def test_interrupted_sweeps_resume_to_the_bytes_of_an_uninterrupted_one(tmp_path, capfd):
    import numpy as np
    from distributed import LocalCluster

    import gallopkit
    from gallopkit import files as dataset
    from gallopkit.cli import main
    from gallopkit.scaleout.sweep import parse_vary, sweep

    folder = tmp_path / "maps"
    folder.mkdir()
    out = folder / "map.nc"
    out.write_bytes(b"earlier results")

    status, err = _interrupt_after_a_slab(out, signal.SIGINT)
    assert status == 130 and "Traceback" not in err and err.strip().splitlines() == ["gallopkit: interrupted"], err
    assert out.read_bytes() == b"earlier results" and temporaries(folder) == []

    status, err = _interrupt_after_a_slab(out, signal.SIGTERM, "--resume")
    assert status == 143 and "Traceback" not in err, err
    assert err.strip().splitlines()[-1] == "gallopkit: terminated (SIGTERM)"
    assert "resuming the sweep from" in err
    assert out.read_bytes() == b"earlier results" and temporaries(folder) == []

    status, err = _interrupt_after_a_slab(out, signal.SIGKILL, "--resume")
    assert status == -signal.SIGKILL
    assert out.read_bytes() == b"earlier results"
    # what a kill in the middle of writing the file leaves (the kill above may not have)
    host = dataset.temporary_prefix("x").split("-")[1]
    (folder / f".map.nc.gallopkit-{host}-{dead_pid()}-abcdefgh.tmp").write_bytes(b"half a file")
    assert 1 <= _slabs(out) < 4

    # the last resume and the uninterrupted reference: in this process, on one in-process
    # worker (the file does not depend on the cluster: test_sweep's worker-count test)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as c:
        capfd.readouterr()
        assert main(_sweep_args(out, "--resume", "--scheduler", c.scheduler_address)) == 0, capfd.readouterr().err
        assert sorted(p.name for p in folder.iterdir()) == ["map.nc"], "no partial sweep, no temporary file"
        ref = tmp_path / "ref.nc"
        sweep(gallopkit.load_params(PAPER, SWEEP_SET), parse_vary([SWEEP_VARY]), case="1.i",
              scheduler=c.scheduler_address, output=ref, progress=False).close()
    assert out.read_bytes() == ref.read_bytes(), "resumed three times, the same bytes"
    ds = gallopkit.open(out)
    assert (ds.status == 0).all() and np.isfinite(ds.critical_wind_speed).all()
