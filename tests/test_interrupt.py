"""Interrupted runs and sweeps: SIGINT (Ctrl-C, sent to the whole process group as a terminal
does), SIGTERM and SIGKILL to real ``gallopkit run`` and ``gallopkit sweep`` processes.

Earlier results stay byte for byte, no temporary file outlives the run (for SIGKILL: the
next run removes it), Ctrl-C prints one line and no traceback, no kernel or worker process
is left behind, and a resumed sweep writes the file of an uninterrupted one."""
from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import gallopkit
from gallopkit import files as dataset

from test_pipeline import GOOD, PAPER, _notebook

pytestmark = [pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc"),
              pytest.mark.xdist_group("timing")]  # subprocesses, signals and waits: one after another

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
pathlib.Path("started").write_text(str(os.getpid()))
time.sleep(120)
"""


def _gone(pid: int) -> bool:
    """No such process, or a zombie (PID 1 of a container need not reap orphans)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return True
    return state in ("Z", "X")


def _wait_gone(pids, timeout=15.0) -> list[int]:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        left = [p for p in pids if not _gone(p)]
        if not left:
            return []
        time.sleep(0.1)
    return left


def _children(pid: int) -> list[int]:
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def _digests(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _temporaries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if ".gallopkit-" in p.name)


def _until(condition, proc, timeout=60.0, what="condition"):
    deadline = time.monotonic() + timeout
    while not condition():
        if proc.poll() is not None:
            out, err = proc.communicate()
            pytest.fail(f"the process ended (status {proc.returncode}) before {what}: {err[-2000:]}")
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail(f"timed out waiting for {what}")
        time.sleep(0.02)


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


# ---------------------------------------------------------------------------------------
# gallopkit run
@pytest.fixture
def workbook(tmp_path):
    root = tmp_path / "root"
    (root / "notebooks").mkdir(parents=True)
    _notebook(root / "notebooks" / "slow.ipynb", SLOW)
    _notebook(root / "notebooks" / "fast.ipynb", GOOD)
    out = tmp_path / "results"
    (out / "slow").mkdir(parents=True)
    (out / "slow" / "slow.ipynb").write_text("{}")
    (out / "slow" / "result.txt").write_text("earlier results")
    return root, out


def _start_run(root: Path, out: Path, *names) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", RUNNER, str(root), "run", "--params", str(PAPER), "--output",
                             str(out), "--only", *names], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)


def _kernel_started(out: Path):
    found = list(out.glob(".slow.gallopkit-*.tmp/started"))
    return int(found[0].read_text()) if found and found[0].read_text() else None


@pytest.mark.parametrize("sig, status, line", [(signal.SIGINT, 130, "gallopkit: interrupted"),
                                               (signal.SIGTERM, 143, "gallopkit: terminated (SIGTERM)")],
                         ids=["SIGINT", "SIGTERM"])
def test_interrupted_run_cleans_up_and_keeps_earlier_results(workbook, sig, status, line):
    root, out = workbook
    before = _digests(out)
    proc = _start_run(root, out, "slow")
    _until(lambda: _kernel_started(out), proc, what="the notebook's cell to run")
    kernel = _kernel_started(out)
    os.killpg(proc.pid, sig)  # as a terminal's Ctrl-C: to the whole process group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status, err
    assert "Traceback" not in err and err.strip().splitlines() == [line]
    assert _digests(out) == before, "earlier results byte for byte"
    assert _temporaries(out) == [], "no temporary folder left"
    assert _wait_gone([kernel]) == [], "the kernel is stopped"


def test_killed_run_leaves_a_temporary_folder_that_the_next_run_removes(workbook):
    root, out = workbook
    before = _digests(out)
    proc = _start_run(root, out, "slow")
    _until(lambda: _kernel_started(out), proc, what="the notebook's cell to run")
    kernel = _kernel_started(out)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=60)
    assert _wait_gone([kernel]) == [], "the orphaned kernel notices and ends"
    assert len(list(out.glob(".slow.gallopkit-*.tmp"))) == 1
    nxt = _start_run(root, out, "fast")
    _, err = nxt.communicate(timeout=120)
    assert nxt.returncode == 0, err
    assert _temporaries(out) == [], "the next run removed the killed run's folder"
    after = _digests(out)
    assert {k: v for k, v in after.items() if k.startswith("slow/")} == before
    assert (out / "fast" / "result.txt").read_text() == "quick=False"


# ---------------------------------------------------------------------------------------
# gallopkit sweep
SWEEP_SET = {"analysis.modal_method": "exact", "analysis.n_modes": 20}  # ~35 ms a point
SWEEP_VARY = "dampers.0.position=0.02:0.12:32"  # one worker: 4 slabs of 8 points


def _start_sweep(out: Path, *extra) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "gallopkit", "sweep", str(PAPER), "--vary", SWEEP_VARY, "--case", "1.i",
           "--workers", "1", "--no-progress", "-o", str(out), *extra]
    for k, v in SWEEP_SET.items():
        cmd += ["--set", f"{k}={v}"]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)


def _slabs(out: Path) -> int:
    return len(list(Path(f"{out}.partial").glob("slab-*.npz")))


def _interrupt_after_a_slab(out: Path, sig, *extra):
    n0 = _slabs(out)
    proc = _start_sweep(out, *extra)
    _until(lambda: _slabs(out) > n0, proc, what="a slab to complete")
    workers = [k for c in _children(proc.pid) for k in [c, *_children(c)]]
    os.killpg(proc.pid, sig)
    _, err = proc.communicate(timeout=60)
    assert _wait_gone(workers) == [], "no dask worker outlives the sweep"
    return proc.returncode, err


def test_interrupted_sweeps_resume_to_the_bytes_of_an_uninterrupted_one(tmp_path):
    folder = tmp_path / "maps"
    folder.mkdir()
    out = folder / "map.nc"
    out.write_bytes(b"earlier results")

    status, err = _interrupt_after_a_slab(out, signal.SIGINT)
    assert status == 130 and "Traceback" not in err and err.strip().splitlines() == ["gallopkit: interrupted"], err
    assert out.read_bytes() == b"earlier results" and _temporaries(folder) == []

    status, err = _interrupt_after_a_slab(out, signal.SIGTERM, "--resume")
    assert status == 143 and "Traceback" not in err, err
    assert err.strip().splitlines()[-1] == "gallopkit: terminated (SIGTERM)"
    assert "resuming the sweep from" in err
    assert out.read_bytes() == b"earlier results" and _temporaries(folder) == []

    status, err = _interrupt_after_a_slab(out, signal.SIGKILL, "--resume")
    assert status == -signal.SIGKILL
    assert out.read_bytes() == b"earlier results"
    # what a kill in the middle of writing the file leaves (the kill above may not have)
    host = dataset.temporary_prefix("x").split("-")[1]
    (folder / f".map.nc.gallopkit-{host}-{_dead_pid()}-abcdefgh.tmp").write_bytes(b"half a file")
    assert 1 <= _slabs(out) < 4

    proc = _start_sweep(out, "--resume")
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert sorted(p.name for p in folder.iterdir()) == ["map.nc"], "no partial sweep, no temporary file"

    from distributed import LocalCluster

    from gallopkit.scaleout.sweep import parse_vary, sweep

    ref = tmp_path / "ref.nc"
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as c:
        sweep(gallopkit.load_params(PAPER, SWEEP_SET), parse_vary([SWEEP_VARY]), case="1.i",
              scheduler=c.scheduler_address, output=ref, progress=False).close()
    assert out.read_bytes() == ref.read_bytes(), "resumed three times, the same bytes"
    ds = gallopkit.open(out)
    assert (ds.status == 0).all() and np.isfinite(ds.critical_wind_speed).all()
