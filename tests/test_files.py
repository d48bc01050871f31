"""The files gallopkit writes: checksums verified on open, foreign and damaged files refused,
byte-reproducible output, stale temporary files of killed processes removed, interrupts
deferred over a replace."""
from __future__ import annotations

import os
import signal
import subprocess
import sys

import h5py
import numpy as np
import pytest
import xarray as xr

import gallopkit
from gallopkit import dataset
from gallopkit.dataset import FileIntegrityError, ForeignFileError, open_dataset, save, verify

from conftest import PAPER


@pytest.fixture(scope="module")
def ds():
    """An eigenvalue dataset, with a scalar and a string of our own."""
    d = gallopkit.eigenvalues(gallopkit.load_params(PAPER), cases=["1.i", "1.ii"])
    d["scalar"] = ((), 3.5)
    d["note"] = ((), "zebra-crossing-text")
    return d


def _flip(path, offset: int) -> None:
    with open(path, "r+b") as fh:
        fh.seek(offset)
        b = fh.read(1)
        fh.seek(offset)
        fh.write(bytes([b[0] ^ 0xFF]))


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_every_variable_has_a_checksum_and_the_bytes_are_reproducible(ds, tmp_path):
    a, b = save(ds, tmp_path / "a.nc"), save(ds, tmp_path / "b.nc")
    assert a.read_bytes() == b.read_bytes(), "the same dataset gives the same bytes"
    with h5py.File(a) as f:
        assert f.attrs[dataset.CHECKSUMS_ATTR] == "fletcher32"
        crcs = f.attrs[dataset.CRC_ATTR]
        for name in ds.variables:
            d = f[name]
            if d.shape and d.dtype.kind != "O":
                assert d.fletcher32 and d.chunks, name
            else:  # scalars and variable-length strings: HDF5 filters neither
                assert f'"{name}"' in crcs, name
    assert verify(a) == "checksums"
    back = open_dataset(a)
    xr.testing.assert_identical(ds, back)  # the marker attributes are not part of the dataset


def test_a_flipped_byte_in_a_data_chunk_is_refused(ds, tmp_path):
    path = save(ds, tmp_path / "e.nc")
    with h5py.File(path) as f:
        offset = f["growth_rate"].id.get_chunk_info(0).byte_offset
    _flip(path, offset + 100)
    with pytest.raises(FileIntegrityError, match=r"e\.nc: data corrupted \(checksum mismatch in variable 'growth_rate'\)"):
        gallopkit.open(path)


def test_a_flipped_byte_in_a_string_or_a_scalar_is_refused(ds, tmp_path):
    path = save(ds, tmp_path / "s.nc")
    raw = path.read_bytes()
    _flip(path, raw.index(b"zebra-crossing-text") + 3)  # text on HDF5's global heap
    with pytest.raises(FileIntegrityError, match=r"checksum mismatch in variable 'note'"):
        open_dataset(path)
    path = save(ds, tmp_path / "x.nc")
    with h5py.File(path) as f:
        offset = f["scalar"].id.get_offset()
    _flip(path, offset + 7)  # the float's sign and exponent
    with pytest.raises(FileIntegrityError, match=r"checksum mismatch in variable 'scalar'"):
        open_dataset(path)


def test_a_truncated_file_is_refused(ds, tmp_path):
    path = save(ds, tmp_path / "t.nc")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(FileIntegrityError, match=r"t\.nc: damaged or truncated file"):
        open_dataset(path)


def test_foreign_files_are_refused_unless_asked_for(tmp_path):
    text = tmp_path / "notes.nc"
    text.write_text("not a netCDF file\n")
    with pytest.raises(ForeignFileError, match=r"notes\.nc: not a netCDF-4 file written by gallopkit"):
        open_dataset(text)
    empty = tmp_path / "empty.nc"
    empty.write_bytes(b"")
    with pytest.raises(ForeignFileError, match="empty"):
        open_dataset(empty)
    plain = tmp_path / "plain.nc"
    xr.Dataset({"v": ("x", np.arange(3.0))}, attrs={"title": "someone else's"}).to_netcdf(plain, engine="h5netcdf")
    with pytest.raises(ForeignFileError, match=r"plain\.nc: not written by gallopkit .*foreign=True"):
        open_dataset(plain)
    assert verify(plain, foreign=True) == "foreign"
    assert open_dataset(plain, foreign=True).v.values.tolist() == [0.0, 1.0, 2.0]
    with pytest.raises(FileNotFoundError):
        open_dataset(tmp_path / "missing.nc")


@pytest.mark.filterwarnings("ignore:You are writing invalid netcdf features")
def test_a_file_gallopkit_wrote_before_checksums_is_read(ds, tmp_path):
    old = tmp_path / "old.nc"
    ds.to_netcdf(old, engine="h5netcdf", invalid_netcdf=True)  # as save() did before
    assert verify(old) == "unchecked"
    xr.testing.assert_identical(open_dataset(old), ds)
    # but the attribute that says checksums are there cannot be added without them
    with h5py.File(old, "r+") as f:
        f.attrs[dataset.CHECKSUMS_ATTR] = "fletcher32"
    with pytest.raises(FileIntegrityError, match="has no checksum"):
        open_dataset(old)


def test_save_removes_temporary_files_of_dead_processes_only(ds, tmp_path):
    prefix = dataset.temporary_prefix("e.nc")  # this process's
    host_part = prefix[len(".e.nc.gallopkit-"):].split("-")[0]
    dead = tmp_path / f".e.nc.gallopkit-{host_part}-{_dead_pid()}-abc123.tmp"
    live = tmp_path / f"{prefix}live12.tmp"
    other_host = tmp_path / f".e.nc.gallopkit-otherhost-{_dead_pid()}-abc123.tmp"
    unrelated = tmp_path / ".e.nc.abc123.tmp"
    for p in (dead, live, other_host, unrelated):
        p.write_text("partial")
    save(ds, tmp_path / "e.nc")
    assert not dead.exists()
    assert live.exists() and other_host.exists() and unrelated.exists()


def test_an_interrupt_waits_for_the_end_of_a_replace():
    hit = []
    with pytest.raises(KeyboardInterrupt):
        with dataset.interruptible():
            with dataset.uninterrupted():
                os.kill(os.getpid(), signal.SIGINT)
                for _ in range(1000):  # the handler runs between bytecodes: give it the chance
                    pass
                hit.append("replaced")
            hit.append("not reached")
    assert hit == ["replaced"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler, "handler restored"


def test_sigterm_becomes_system_exit_143():
    with pytest.raises(SystemExit) as exc:
        with dataset.interruptible():
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(1000):
                pass
    assert exc.value.code == 143
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL

