"""Eigenvalue datasets, and the files gallopkit writes (checksummed netCDF, safe replaces).

The :class:`xarray.Dataset` of :func:`eigenvalues` has dimensions ``wind_speed`` (U(z_e) [m s-1]),
``case`` and ``mode`` (system modes numbered by frequency at zero wind, see
:func:`gallopkit.system.zero_wind_order`, followed as continuous branches across wind
speed by eigenvector overlap, padded where a case has fewer modes).

:func:`save` writes a dataset with checksums on every variable and :func:`open_dataset`
verifies them (see the section "Files" below for the format, the temporary names, the
folder lock and the interrupt handling that the pipeline and the sweeps share).
"""
from __future__ import annotations

import math
import os
import re
import shutil
import signal
import socket
import sys
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import xarray as xr

from . import references
from ._blas import single_blas_thread
from .params import CASES, MAX_WIND_SPEEDS, ParameterError, Params, params_to_yaml
from .system import assemble, critical_wind_speed, zero_wind_match, zero_wind_order, _track

__all__ = ["eigenvalues", "save", "open_dataset", "verify", "FileIntegrityError", "ForeignFileError",
           "PAPER_REFERENCE"]

#: The works every dataset cites (its ``reference`` attribute), from :mod:`gallopkit.references`
#: (equations in docs/theory.md).
PAPER_REFERENCE = "; ".join(references.full(key) for key in (references.PAPER_KEY, "krenk2000"))


def _version() -> str:
    from . import __version__

    return __version__


@single_blas_thread
def _track_grid(system, U: np.ndarray):
    """Eigenvalues and dominant coordinates along U, columns ordered as system modes 1..n."""
    grid = np.asarray(U, dtype=float)
    start_at_zero = grid.size > 0 and grid[0] == 0.0
    full = grid if start_at_zero else np.concatenate([[0.0], grid])
    lam, V = np.linalg.eig(system.matrix(full))  # batched over speeds
    n = system.size
    # at U = 0, S is diagonal: the eigenvector of coordinate i is e_i (but for the 2x2 block
    # of a near-defective pair, matched by eigenvalue)
    if system.J is None:
        i0 = np.argmax(np.abs(V[0]), axis=0)
        order = np.empty(n, int)
        order[i0] = np.arange(n)
    else:
        order = zero_wind_match(system, lam[0], V[0])
    lam[0], V[0] = lam[0][order], V[0][:, order]
    for k in range(1, full.size):
        p = _track(V[k - 1], V[k])
        lam[k], V[k] = lam[k][p], V[k][:, p]
    numbering = zero_wind_order(system.Lambda)  # coordinate indices in system-mode order
    lam, V = lam[:, numbering], V[:, :, numbering]
    part = system.participation(V)  # (nU, n_coord, n_modes)
    share_x = (part * (system.coords.plane == "x")[None, :, None]).sum(axis=1)
    plane = np.where(share_x >= 0.5, "x", "y")
    dominant = system.coords.n[np.argmax(part, axis=1)]
    if not start_at_zero:
        lam, plane, dominant = lam[1:], plane[1:], dominant[1:]
    return lam, plane, dominant


def eigenvalues(params: Params, cases=None, wind_speed=None) -> xr.Dataset:
    """System eigenvalues of each case over the reference wind speed, and critical speeds.

    Parameters
    ----------
    params : Params
    cases : sequence of str, optional
        Default ``params.analysis.cases``.
    wind_speed : array_like, optional
        U(z_e) [m/s], default the grid of ``params.analysis.wind_speed``; non-negative and
        increasing.

    Returns
    -------
    xarray.Dataset
        dims (wind_speed, case, mode); variables ``eigenvalue`` [s-1] (complex),
        ``growth_rate`` [s-1], ``frequency`` [Hz], ``damping_ratio``, ``dominant_plane``,
        ``structural_mode``; per case ``critical_wind_speed`` [m s-1], ``critical_mode``,
        ``critical_plane``, ``critical_frequency`` [Hz], ``critical_reduced_velocity``.
        attrs record the parameters (YAML), gallopkit version, modal method, n_modes and
        the paper reference.
    """
    cases = tuple(params.analysis.cases if cases is None else ([cases] if isinstance(cases, str) else cases))
    for c in cases:
        if c not in CASES:
            raise ParameterError(f"case = {c!r}: allowed are {', '.join(CASES)}")
    U = params.analysis.wind_speed.values() if wind_speed is None else np.asarray(wind_speed, dtype=float)
    if U.ndim != 1 or not 0 < U.size <= MAX_WIND_SPEEDS:
        raise ParameterError(f"wind_speed must be a 1-D array of 1 to {MAX_WIND_SPEEDS} speeds, got shape {U.shape}")
    if not np.all(np.isfinite(U)) or (U < 0).any() or (np.diff(U) <= 0).any():
        raise ParameterError("wind_speed must be finite, >= 0 and strictly increasing [m/s]")
    systems = {c: assemble(params, c) for c in cases}
    n_mode = max(s.size for s in systems.values())
    nU, nC = U.size, len(cases)
    lam = np.full((nU, nC, n_mode), np.nan + 1j * np.nan)
    plane = np.full((nU, nC, n_mode), "", dtype=object)
    smode = np.full((nU, nC, n_mode), -1, dtype=np.int32)
    crit = {k: [] for k in ("speed", "mode", "plane", "frequency", "rv", "smode", "error")}
    fe_modes = params.analysis.modal_method == "fe"
    for j, c in enumerate(cases):
        s = systems[c]
        l_, p_, d_ = _track_grid(s, U)
        lam[:, j, : s.size] = l_
        plane[:, j, : s.size] = p_
        smode[:, j, : s.size] = d_
        cs = critical_wind_speed(params, c, system=s, estimate=fe_modes)
        crit["error"].append(np.nan if cs.error_estimate is None else cs.error_estimate)
        crit["speed"].append(np.nan if cs.speed is None else cs.speed)
        crit["mode"].append(-1 if cs.system_mode is None else cs.system_mode)
        crit["plane"].append(cs.plane or "")
        crit["frequency"].append(np.nan if cs.frequency is None else cs.frequency)
        crit["rv"].append(np.nan if cs.reduced_velocity is None else cs.reduced_velocity)
        crit["smode"].append(-1 if cs.structural_mode is None else cs.structural_mode)
    dims = ("wind_speed", "case", "mode")
    absl = np.abs(lam)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -lam.real / absl
    ds = xr.Dataset(
        {
            "eigenvalue": (dims, lam, {"units": "s-1", "long_name": "system eigenvalue lambda (e^{lambda t})"}),
            "growth_rate": (dims, lam.real, {"units": "s-1", "long_name": "real part of the system eigenvalue"}),
            "frequency": (dims, np.abs(lam.imag) / (2 * math.pi),
                          {"units": "Hz", "long_name": "damped frequency |Im lambda| / 2 pi"}),
            "damping_ratio": (dims, zeta, {"units": "1", "long_name": "damping ratio -Re lambda / |lambda|"}),
            "dominant_plane": (dims, plane.astype(str),
                               {"long_name": "plane with the larger modal participation ('' where padded)"}),
            "structural_mode": (dims, smode, {"units": "1", "long_name": "n of the dominant structural mode",
                                              "flag_values": -1, "flag_meanings": "padding"}),
            "critical_wind_speed": ("case", np.array(crit["speed"], float),
                                    {"units": "m s-1", "long_name": "critical mean wind speed U_cr(z_e), Eq. (31)"}),
            "critical_mode": ("case", np.array(crit["mode"], np.int32),
                              {"units": "1", "long_name": "system mode that goes unstable", "flag_values": -1,
                               "flag_meanings": "stable_in_range"}),
            "critical_structural_mode": ("case", np.array(crit["smode"], np.int32),
                                         {"units": "1", "long_name": "dominant structural mode at onset",
                                          "flag_values": -1, "flag_meanings": "stable_in_range"}),
            "critical_plane": ("case", np.array(crit["plane"], dtype=str),
                               {"long_name": "dominant plane at onset"}),
            "critical_frequency": ("case", np.array(crit["frequency"], float),
                                   {"units": "Hz", "long_name": "damped frequency at onset"}),
            "critical_reduced_velocity": ("case", np.array(crit["rv"], float),
                                          {"units": "1", "long_name": "reduced velocity U_cr(z_e) / (f b) at onset"}),
            **({"critical_wind_speed_error": ("case", np.array(crit["error"], float), {
                "units": "m s-1", "long_name": "FE modes: |U_cr(h/2) - U_cr(h)|, the mesh's error estimate "
                                              "(docs/theory.md (F5))"})} if fe_modes else {}),
        },
        coords={
            "wind_speed": ("wind_speed", U, {"units": "m s-1", "long_name": "mean wind speed at the reference height U(z_e)"}),
            "case": ("case", np.array(cases, dtype=str), {"long_name": "analysis case (docs/theory.md, the cases table)"}),
            "mode": ("mode", np.arange(1, n_mode + 1, dtype=np.int32),
                     {"long_name": "system mode, numbered by frequency at zero wind"}),
        },
        attrs={
            "title": f"gallopkit eigenvalues: {params.name}",
            "params": params_to_yaml(params),
            "gallopkit_version": _version(),
            "modal_method": params.analysis.modal_method,
            "n_modes": params.analysis.n_modes,
            "search_limit_m_s": float(params.analysis.wind_speed.stop),
            "reference": PAPER_REFERENCE,
            "Conventions": "CF-1.10",
            **({"fe_elements": int(max(f.elements for s in systems.values() for f in s.coords.frames
                                       if hasattr(f, "elements"))),
                "pairing_2ii": "x and y modes paired by shape (modal assurance criterion, docs/theory.md (F6))"}
               if fe_modes else {}),
        },
    )
    return ds


# ---------------------------------------------------------------------------------------
# Files: checksummed netCDF, temporary names, stale temporaries, folder locks, interrupts
#
# Every netCDF file gallopkit writes (save(), hence the workbook's datasets, and a sweep's
# file) stores every array variable chunked with HDF5's Fletcher-32 checksum, and marks the
# file with the attribute ``gallopkit_checksums = "fletcher32"``. What HDF5 cannot filter
# (scalars, which have no chunks, and variable-length strings) has a CRC-32 of its contents
# in the file attribute ``gallopkit_crc32`` instead. open_dataset() reads every byte of
# data once and refuses a file whose checksums do not match. The files stay
# byte-reproducible: no timestamps, deterministic chunk shapes.

class FileIntegrityError(ValueError):
    """A file whose bytes are damaged: a checksum mismatch, a truncated or unreadable file."""


class ForeignFileError(ValueError):
    """A file gallopkit did not write: not netCDF-4 (HDF5), or without gallopkit's attributes."""


#: File attribute of a file written with checksums on every variable.
CHECKSUMS_ATTR = "gallopkit_checksums"
#: Its value: Fletcher-32 on the data, CRC-32s of what it does not cover and of all attributes
#: ("fletcher32" alone: a file written before the attributes had a CRC).
CHECKSUMS = "fletcher32 crc32-attributes"
#: Key of the attributes' CRC-32 in the JSON of CRC_ATTR.
ATTRS_KEY = "@attributes"
#: File attribute: JSON {variable: CRC-32 of its contents} where Fletcher-32 cannot cover it.
CRC_ATTR = "gallopkit_crc32"
#: File attributes that say gallopkit wrote a file (the second one also before checksums).
_OUR_ATTRS = (CHECKSUMS_ATTR, "gallopkit_version")
#: netCDF-4's placeholder datasets of dimensions without a coordinate: no data.
_DIMENSION_ONLY = b"This is a netCDF dimension but not a netCDF variable"


def _is_dimension_only(d) -> bool:
    name = d.attrs.get("NAME", b"")
    return isinstance(name, bytes) and name.startswith(_DIMENSION_ONLY)


def _needs_crc(d) -> bool:
    import h5py

    return not d.fletcher32 or h5py.check_vlen_dtype(d.dtype) is not None or d.dtype.kind == "O"


def _content_crc(d) -> int:
    """CRC-32 of a dataset's stored contents (for scalars and variable-length strings)."""
    import zlib

    data = np.asarray(d[()])
    if data.dtype.kind != "O":
        return zlib.crc32(np.ascontiguousarray(data).tobytes())
    crc = 0
    for x in data.ravel():
        b = x if isinstance(x, bytes) else str(x).encode("utf-8")
        crc = zlib.crc32(len(b).to_bytes(8, "little") + b, crc)
    return crc


def checksummed(ds: xr.Dataset) -> xr.Dataset:
    """A shallow copy of `ds` whose array variables are encoded with Fletcher-32 checksums
    (which needs chunked storage: h5py picks chunk shapes from the shape and dtype alone).

    HDF5 filters neither scalars nor variable-length strings (text and objects): those get
    a CRC-32 from :func:`seal` instead."""
    ds = ds.copy(deep=False)
    for v in ds.variables.values():
        enc = {k: val for k, val in v.encoding.items() if k != "contiguous"}
        if v.dtype.kind == "U" or (v.dtype.kind == "O" and _all_str(v.values)):
            # fixed-width UTF-8 (xarray decodes it back to str), as a sweep stores its
            # strings: no variable-length strings on HDF5's global heap, whose damage can
            # make HDF5 loop forever on read
            enc["dtype"] = "S1"  # characters along a dimension string<N>, UTF-8 encoded
            enc["fletcher32"] = True
        elif v.ndim and v.dtype.kind != "O" and enc.get("dtype") is not str:
            enc["fletcher32"] = True
        else:
            enc.pop("fletcher32", None)
        v.encoding = enc
    return ds


def _all_str(values) -> bool:
    return all(isinstance(x, str) for x in np.asarray(values).ravel())


def _utf8_width(values) -> int:
    """Bytes of the longest UTF-8 encoded string in `values` (at least 1)."""
    return max([1] + [len(str(x).encode("utf-8")) for x in np.asarray(values).ravel()])


def seal(path) -> None:
    """Mark a just-written netCDF file as gallopkit's, with CRC-32s of what Fletcher-32
    does not cover; every file gallopkit writes goes through here before it is published."""
    import json

    import h5py

    def fixed_width(obj):
        # text attributes as fixed-width UTF-8: a variable-length string lives on HDF5's
        # global heap, where one damaged byte can make the library loop forever on reading
        for key, value in list(obj.attrs.items()):
            if isinstance(value, str):
                obj.attrs[key] = np.bytes_(value.encode("utf-8"))

    with h5py.File(path, "r+") as f:
        crcs = {}

        def visit(name, obj):
            fixed_width(obj)
            if isinstance(obj, h5py.Dataset) and not _is_dimension_only(obj) and _needs_crc(obj):
                crcs[name] = _content_crc(obj)

        fixed_width(f)
        f.visititems(visit)
        f.attrs[CHECKSUMS_ATTR] = np.bytes_(CHECKSUMS.encode("utf-8"))
        crcs[ATTRS_KEY] = _attributes_crc(f)
        f.attrs[CRC_ATTR] = np.bytes_(json.dumps(crcs, sort_keys=True).encode("utf-8"))


def _canonical(value, f) -> bytes:
    """Bytes of an attribute value that do not depend on memory addresses (object
    references become the names of what they point to)."""
    import h5py

    a = np.asarray(value)
    if a.dtype.names:
        return b"{" + b"|".join(_canonical(a[n], f) for n in a.dtype.names) + b"}"
    if a.dtype.kind != "O":
        return f"{a.dtype.str}{a.shape}".encode() + np.ascontiguousarray(a).tobytes()
    parts = []
    for x in a.ravel():
        if isinstance(x, h5py.Reference):
            parts.append(b"ref:" + (f[x].name.encode("utf-8") if x else b""))
        elif isinstance(x, bytes):
            parts.append(b"b:" + x)
        elif isinstance(x, str):
            parts.append(b"s:" + x.encode("utf-8"))
        else:
            parts.append(b"r:" + _canonical(x, f))
    return f"O{a.shape}".encode() + b"".join(len(p).to_bytes(8, "little") + p for p in parts)


def _attributes_crc(f) -> int:
    """CRC-32 of every attribute of the file and of its objects (names and values, in the
    order of object and attribute names), but the CRC attribute itself."""
    import zlib

    import h5py

    objects = [("/", f)]
    f.visititems(lambda name, obj: objects.append((name, obj)) if isinstance(obj, (h5py.Dataset, h5py.Group)) else None)
    crc = 0
    for name, obj in sorted(objects, key=lambda t: t[0]):
        for key in sorted(obj.attrs.keys()):
            if obj is f and key == CRC_ATTR:
                continue
            item = name.encode("utf-8") + b"\0" + key.encode("utf-8") + b"\0" + _canonical(obj.attrs[key], f)
            crc = zlib.crc32(len(item).to_bytes(8, "little") + item, crc)
    return crc


def _hdf5_end(path: Path) -> int | None:
    """The end-of-file address the HDF5 superblock records (base address plus EOF address),
    or None if the superblock is not one this reads."""
    with open(path, "rb") as fh:
        head = fh.read(2048 + 64)
    for at in (0, 512, 1024, 2048):
        if head[at:at + 8] != b"\x89HDF\r\n\x1a\n":
            continue
        sb = head[at:]
        version = sb[8]
        if version in (0, 1):
            size = sb[13]
            start = 24 if version == 0 else 28
            fields = [start + i * size for i in range(3)]  # base, free-space, EOF
            base_at, eof_at = fields[0], fields[2]
        elif version in (2, 3):
            size = sb[9]
            base_at, eof_at = 12, 12 + 2 * size  # base, superblock extension, EOF
        else:
            return None
        if size not in (2, 4, 8) or len(sb) < eof_at + size:
            return None
        base = int.from_bytes(sb[base_at:base_at + size], "little")
        eof = int.from_bytes(sb[eof_at:eof_at + size], "little")
        return (base or at) + eof
    return None


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def verify(path, *, foreign: bool = False) -> str:
    """Check a netCDF file by reading all its data once; return what could be checked.

    Returns ``"checksums"`` for a file gallopkit wrote with checksums (every variable
    verified), ``"unchecked"`` for one gallopkit wrote before it stored checksums (its
    structure and readability checked, not its bytes: regenerate it) and ``"foreign"``
    for another netCDF-4 file read with ``foreign=True`` (any checksums it has verified).

    Raises
    ------
    FileIntegrityError
        Damaged bytes: a checksum mismatch, a truncated or unreadable file.
    ForeignFileError
        Not netCDF-4/HDF5, or (without `foreign`) a netCDF-4 file without gallopkit's
        attributes.
    """

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(2, "No such file", str(path))
    try:
        return _verify(path, foreign)
    except (FileIntegrityError, ForeignFileError):
        raise
    except _LIBRARY_ERRORS as exc:  # what h5py raises on damaged metadata
        raise FileIntegrityError(f"{path}: damaged file ({_first_line(exc)})") from None


#: Exceptions h5py and h5netcdf raise on damaged bytes (HDF5's errors, mapped by h5py).
_LIBRARY_ERRORS = (OSError, KeyError, RuntimeError, ValueError, TypeError, IndexError, OverflowError,
                   UnicodeDecodeError, AttributeError)


def _verify(path: Path, foreign: bool) -> str:
    import json

    import h5py

    if not h5py.is_hdf5(path):
        size = path.stat().st_size
        raise ForeignFileError(f"{path}: not a netCDF-4 file written by gallopkit (no HDF5 signature"
                               + ("; the file is empty)" if size == 0 else ")"))
    try:
        f = h5py.File(path, "r")
    except _LIBRARY_ERRORS as exc:
        raise FileIntegrityError(f"{path}: damaged or truncated file, it cannot be opened ({_first_line(exc)})") from None
    with f:
        try:
            # text attributes are stored fixed-width (bytes in h5py): read them as text
            attrs = {k: (v.decode("utf-8", "replace") if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
        except _LIBRARY_ERRORS as exc:
            raise FileIntegrityError(f"{path}: damaged file, its attributes cannot be read ({_first_line(exc)})") from None
        ours = CHECKSUMS_ATTR in attrs
        if not ours and not any(a in attrs for a in _OUR_ATTRS) and not foreign:
            raise ForeignFileError(f"{path}: not written by gallopkit (no {' or '.join(_OUR_ATTRS)} attribute); "
                                   "open_dataset(path, foreign=True) reads it anyway")
        size = os.path.getsize(path)
        if ours:
            if attrs[CHECKSUMS_ATTR] not in ("fletcher32", CHECKSUMS):
                raise FileIntegrityError(f"{path}: damaged file (attribute {CHECKSUMS_ATTR} altered)")
            end = _hdf5_end(path)
            if end is not None and size > end:
                raise FileIntegrityError(f"{path}: {size - end} trailing bytes after the HDF5 data "
                                         f"(which ends at byte {end})")
        try:
            crcs = json.loads(attrs.get(CRC_ATTR, "{}"))
            if not isinstance(crcs, dict):
                raise ValueError
        except (TypeError, ValueError):
            raise FileIntegrityError(f"{path}: damaged file (attribute {CRC_ATTR} unreadable)") from None
        if ours and (attrs[CHECKSUMS_ATTR] == CHECKSUMS or ATTRS_KEY in crcs):
            if crcs.get(ATTRS_KEY) != _attributes_crc(f):
                raise FileIntegrityError(f"{path}: damaged file (checksum mismatch in the attributes)")
        datasets = []
        try:
            f.visititems(lambda name, obj: datasets.append((name, obj)) if isinstance(obj, h5py.Dataset) else None)
        except _LIBRARY_ERRORS as exc:
            raise FileIntegrityError(f"{path}: damaged file structure ({_first_line(exc)})") from None
        for name, d in datasets:
            try:
                dict(d.attrs)
                if _is_dimension_only(d) or d.size == 0:
                    continue
                # a chunk (or contiguous data) HDF5 does not find reads as the fill value,
                # unchecked: every chunk must be there, inside the file
                if d.chunks is not None:
                    expected = math.prod(-(-n // c) for n, c in zip(d.shape, d.chunks))
                    found = d.id.get_num_chunks()
                    if found != expected:
                        raise FileIntegrityError(f"{path}: data corrupted ({found} of {expected} chunks found "
                                                 f"in variable {name!r})")
                    grid = {tuple(i * c for i, c in zip(ix, d.chunks))
                            for ix in np.ndindex(*(-(-n // c) for n, c in zip(d.shape, d.chunks)))}
                    for i in range(found):
                        info = d.id.get_chunk_info(i)
                        if (info.byte_offset is None or info.byte_offset + info.size > size
                                or tuple(info.chunk_offset) not in grid or info.filter_mask):
                            raise FileIntegrityError(f"{path}: data corrupted (chunk {i} of variable {name!r} "
                                                     "misplaced in its index)")
                        grid.discard(tuple(info.chunk_offset))
                    for sl in d.iter_chunks():
                        d[sl]
                else:
                    if d.id.get_storage_size() == 0:
                        raise FileIntegrityError(f"{path}: data corrupted (no data stored for variable {name!r})")
                    d[()]
            except FileIntegrityError:
                raise
            except _LIBRARY_ERRORS as exc:
                what = ("checksum mismatch" if d.fletcher32 and "filter" in str(exc).lower()
                        else f"cannot read it: {_first_line(exc)}")
                raise FileIntegrityError(f"{path}: data corrupted ({what} in variable {name!r})") from None
            if ours and _needs_crc(d):
                if name not in crcs:
                    raise FileIntegrityError(f"{path}: variable {name!r} has no checksum (the file was altered "
                                             "after gallopkit wrote it)")
                if _content_crc(d) != crcs[name]:
                    raise FileIntegrityError(f"{path}: data corrupted (checksum mismatch in variable {name!r})")
    if ours:
        return "checksums"
    return "unchecked" if any(a in attrs for a in _OUR_ATTRS) else "foreign"


def save(ds: xr.Dataset, path) -> Path:
    """Write `ds` to netCDF-4 (h5netcdf, complex values kept) with Fletcher-32 checksums on
    every variable, atomically: a failed or interrupted write leaves an existing file as it
    was (and a temporary file of a killed process is removed by the next save beside it)."""
    path = Path(path)
    refuse_special(path)
    remove_stale(path.parent, path.name)
    tmp = temporary_beside(path)
    try:
        checksummed(ds).to_netcdf(tmp, engine="h5netcdf", invalid_netcdf=True)
        seal(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def refuse_special(path, what: str | None = None) -> None:
    """Raise ParameterError if `path` exists and is not a regular file (a directory, a
    device, a FIFO, a socket, or a symbolic link): saving replaces the target by a new
    file, which must not happen to any of those."""
    import stat

    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    except OSError as exc:
        raise ParameterError(f"{what or path}: cannot be written ({_first_line(exc)})") from None
    mode = st.st_mode
    if stat.S_ISREG(mode):
        return
    kind = ("a symbolic link (give the file it points to, or another name)" if stat.S_ISLNK(mode)
            else "a directory; give a file name in it" if stat.S_ISDIR(mode)
            else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
            else "a FIFO (named pipe)" if stat.S_ISFIFO(mode)
            else "a socket" if stat.S_ISSOCK(mode) else "not a regular file")
    raise ParameterError(f"{what or path} is {kind}: gallopkit writes a regular file and would replace it")


def open_dataset(path, *, foreign: bool = False) -> xr.Dataset:
    """Read a dataset written by :func:`save` or a sweep (complex values and all), fully
    loaded, after verifying every checksum.

    Parameters
    ----------
    path : str or Path
    foreign : bool
        Also read a netCDF-4 file that gallopkit did not write (without its attributes);
        its own checksums, if any, are verified, but it may have none.

    A file gallopkit wrote before it stored checksums (``gallopkit_version`` but no
    ``gallopkit_checksums`` attribute) is read, its structure checked; its bytes cannot be,
    so regenerate it (``make results``).

    Raises
    ------
    FileIntegrityError
        ``FILE: data corrupted (checksum mismatch in variable 'x')``, or a truncated or
        damaged file.
    ForeignFileError
        Not a netCDF-4 file, or (without `foreign`) one without gallopkit's attributes.
    """
    verify(path, foreign=foreign)
    try:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            ds = ds.load()
    except (FileIntegrityError, ForeignFileError):
        raise
    except _LIBRARY_ERRORS as exc:
        raise FileIntegrityError(f"{path}: damaged file ({_first_line(exc)})") from None
    for key in (CHECKSUMS_ATTR, CRC_ATTR):
        ds.attrs.pop(key, None)
    return ds


# --- temporary files ---------------------------------------------------------------------
#: ``.<target>.gallopkit-<host>-<pid>-<random>.tmp`` (or ``.old``): recognisable, so that a
#: later run removes those of processes that are no longer alive, and only those.
_TEMPORARY = re.compile(r"^\.(?P<name>.+)\.gallopkit-(?P<host>[A-Za-z0-9]*)-(?P<pid>\d+)-[A-Za-z0-9_]*\.(?:tmp|old)$")


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9]", "", socket.gethostname())[:40]


def temporary_prefix(name: str) -> str:
    """Name prefix of this process's temporary files for the target `name`."""
    return f".{name}.gallopkit-{_host()}-{os.getpid()}-"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def remove_stale(folder, name: str | None = None) -> list[Path]:
    """Remove what killed gallopkit processes of this host left in `folder`: their
    temporary files and folders (all, or those of the target `name`). Those of live
    processes (a concurrent run) stay, and so does anything gallopkit did not name."""
    host, removed = _host(), []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for e in entries:
        m = _TEMPORARY.match(e.name)
        if not m or m["host"] != host or (name is not None and m["name"] != name) or _alive(int(m["pid"])):
            continue
        try:
            if e.is_dir(follow_symlinks=False):
                shutil.rmtree(e.path)
            else:
                os.unlink(e.path)
            removed.append(Path(e.path))
        except OSError:
            pass
    return removed


def _publishable_mode(path, directory: bool = False) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, (0o777 if directory else 0o666) & ~umask)


def temporary_beside(path: Path) -> str:
    """A new empty file beside `path` for an atomic write (named by :func:`temporary_prefix`),
    with the ordinary permissions of the umask (mkstemp alone would leave 0600 after the
    final rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=temporary_prefix(path.name), suffix=".tmp", dir=path.parent)
    os.close(fd)
    _publishable_mode(tmp)
    return tmp


def temporary_folder(folder: Path, name: str, suffix: str = ".tmp") -> Path:
    """A new empty folder in `folder` for the target `name` (named by :func:`temporary_prefix`)."""
    return Path(tempfile.mkdtemp(prefix=temporary_prefix(name), suffix=suffix, dir=folder))


# --- folder locks ------------------------------------------------------------------------
LOCK_NAME = ".gallopkit.lock"


@contextmanager
def folder_lock(folder):
    """Hold the lock of `folder`: an exclusive ``flock`` on ``folder/.gallopkit.lock`` (the
    file stays), so that gallopkit processes replacing results in one folder take turns; a
    second one waits. A folder where the lock file cannot be created (read-only) is not
    locked: nothing can be replaced in it either."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    try:
        fd = os.open(Path(folder) / LOCK_NAME, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
    except OSError:
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


# --- interrupts --------------------------------------------------------------------------
class _Interrupts:
    installed = False
    critical = 0
    pending: int | None = None
    interrupted = False


_INTERRUPTS = _Interrupts()


def _raise_for(signum: int):
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    print(f"gallopkit: terminated ({signal.Signals(signum).name})", file=sys.stderr, flush=True)
    raise SystemExit(128 + signum)


def _on_signal(signum, frame):
    _INTERRUPTS.interrupted = True
    if _INTERRUPTS.critical:
        _INTERRUPTS.pending = _INTERRUPTS.pending or signum
        return
    _raise_for(signum)


def interrupted() -> bool:
    """Whether SIGINT or SIGTERM arrived inside :func:`interruptible`."""
    return _INTERRUPTS.interrupted


@contextmanager
def interruptible():
    """Within it SIGINT raises KeyboardInterrupt and SIGTERM ``SystemExit(143)`` (instead of
    ending the process at once), so that ``finally`` blocks remove temporary files, and both
    wait for the end of an :func:`uninterrupted` section. Only in the main thread, and only
    for signals that still have their default handlers."""
    if threading.current_thread() is not threading.main_thread() or _INTERRUPTS.installed:
        yield
        return
    previous = {}
    for sig, default in ((signal.SIGINT, signal.default_int_handler), (signal.SIGTERM, signal.SIG_DFL)):
        if signal.getsignal(sig) is default:
            previous[sig] = signal.signal(sig, _on_signal)
    _INTERRUPTS.installed, _INTERRUPTS.interrupted, _INTERRUPTS.pending = True, False, None
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        _INTERRUPTS.installed = False


@contextmanager
def uninterrupted():
    """A section (a pair of renames) that SIGINT and SIGTERM do not cut in two: inside
    :func:`interruptible` they take effect when it ends."""
    _INTERRUPTS.critical += 1
    try:
        yield
    finally:
        _INTERRUPTS.critical -= 1
        if not _INTERRUPTS.critical and _INTERRUPTS.pending is not None:
            signum, _INTERRUPTS.pending = _INTERRUPTS.pending, None
            _raise_for(signum)
