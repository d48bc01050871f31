"""The adapter from study parameters to modal bases (the structural side of the seam).

:func:`cable_frames` turns validated :class:`~gallopkit.params.Params` into the frames of
:mod:`gallopkit.basis` (the taut string with its devices, by the chosen modal method);
:func:`case_basis` selects the retained coordinates of a galloping case from them. The
galloping system only sees the resulting :class:`~gallopkit.basis.ModalBasis`.

Which model answers (docs/theory.md, dampers as point impedances):

- no device in a frame: the taut-string sines;
- ``modal_method: asymptotic``: Eq. (13) for a dashpot, Eq. (D7) for any other law, one
  device per frame; several devices in one direction, or devices in several non-principal
  directions, are refused (the asymptotic rule is for one device);
- ``modal_method: exact``: one dashpot in a frame keeps the dedicated solver of
  :mod:`gallopkit.modes` (the paper's device); anything else is solved by
  :mod:`gallopkit.devicemodes` (transfer matrices, homotopy, argument-principle audit).

Devices all acting in one direction (an inclined damper, or two in one plane) decouple the
cable into that direction and its normal (an undamped string); devices in principal planes
into x and y; otherwise the planes couple and one frame carries both.
"""
from __future__ import annotations

import numpy as np

from .basis import ModalBasis, PlaneFrame, VectorFrame
from .dampers import devices as _devices
from .devicemodes import device_modes, frames_of
from .modes import (Modes, asymptotic_device_wavenumbers, damper_modes, string_modes)
from .femodes import fe_frames
from .params import CASES, ParameterError, Params, check_modal_method
from .windgeometry import geometry

__all__ = ["cable_frames", "case_basis", "principal_layout", "RealShapeFrame"]


def principal_layout(devs) -> bool:
    """Every device acts in a principal plane (x or y)."""
    return all(d.principal_plane is not None for d in devs)


def _plane_of(unit) -> str:
    return "x" if abs(unit[0]) > abs(unit[1]) else "y"


def _frame(params: Params, unit: np.ndarray, devs, n_modes: int, method: str):
    c = params.cable
    zs = c.structural_damping_ratio
    plane = _plane_of(unit)
    if not devs:
        return PlaneFrame(string_modes(c.length, c.tension, c.mass_per_length, n_modes, plane, zs), unit)
    if method == "asymptotic":
        if len(devs) > 1:
            raise ParameterError(
                f"modal_method = 'asymptotic' takes one device per direction (Eq. 13 / D7), but {len(devs)} act "
                f"along {np.round(unit, 4).tolist()} (dampers at d/L = {', '.join(f'{d.position:g}' for d in devs)}); "
                "use modal_method: exact")
        d = devs[0]
        if d.is_viscous:
            m = damper_modes(c.length, c.tension, c.mass_per_length, d.position, d.coefficient, n_modes,
                             "asymptotic", plane, zs)
        else:
            theta = asymptotic_device_wavenumbers(d, c.tension, c.mass_per_length, c.length, n_modes)
            n = np.arange(1, n_modes + 1)
            m = Modes(plane, c.length, c.tension, c.mass_per_length, d.position, d.coefficient, "asymptotic", n,
                      theta, np.zeros(n_modes, bool), zs, law=d)
        return PlaneFrame(m, unit)
    if len(devs) == 1 and devs[0].is_viscous:
        d = devs[0]
        return PlaneFrame(damper_modes(c.length, c.tension, c.mass_per_length, d.position, d.coefficient, n_modes,
                                       "exact", plane, zs), unit)
    return VectorFrame(device_modes(c.length, c.tension, c.mass_per_length, devs, n_modes, unit[None, :], zs))


def cable_frames(params: Params, n_modes: int | None = None, method: str | None = None, devs=None,
                 split: int = 1) -> list:
    """The frames of the cable with its devices: a list of frames covering both planes.

    `devs` (tuple of :class:`~gallopkit.dampers.Device`) overrides the devices of `params`
    (the tuning search varies one coefficient). `split` > 1 splits every element of the
    FE modes' mesh (``modal_method: fe``) into that many (the finer mesh of an error estimate).
    """
    n_modes = params.analysis.n_modes if n_modes is None else n_modes
    method = params.analysis.modal_method if method is None else method
    if method not in ("exact", "asymptotic", "fe"):
        raise ValueError(f"modal_method = {method!r}: allowed are 'exact', 'asymptotic' and 'fe'")
    check_modal_method(params, method)
    devs = _devices(params, method) if devs is None else tuple(devs)
    if method == "fe":
        return fe_frames(params, n_modes, devs=devs, split=split)
    layout = frames_of(devs)
    # x-dominant frames first (the column order of the paper's cases)
    layout.sort(key=lambda fr: 0 if fr[0].shape[0] == 2 or abs(fr[0][0, 0]) > abs(fr[0][0, 1]) else 1)
    out = []
    for frame, fdevs in layout:
        if frame.shape[0] == 2:
            if method == "asymptotic":
                raise ParameterError(
                    "modal_method = 'asymptotic' cannot couple the planes: the devices act in "
                    f"{len({round(d.angle % 180, 9) for d in devs})} directions "
                    f"({', '.join(f'{d.angle:g} deg' for d in devs)}); use modal_method: exact")
            c = params.cable
            out.append(VectorFrame(device_modes(c.length, c.tension, c.mass_per_length, fdevs, n_modes, frame,
                                                c.structural_damping_ratio)))
        else:
            out.append(_frame(params, frame[0], fdevs, n_modes, method))
    return out


class RealShapeFrame(PlaneFrame):
    """The '.r' simplification of a principal-plane frame: its damped eigenvalues with the
    taut-string shapes sin(n pi z/L) and the classical g = 2 m_n(lambda_n + zeta_n omega_n),
    m_n = m L/2 (docs/theory.md (16); the paper's cases 1.i.r, 1.ii.r)."""

    def __init__(self, frame):
        osc = frame.oscillatory
        self.unit = frame.unit if hasattr(frame, "unit") else np.array([0.0, 1.0])
        self.method = frame.method + "-real-shapes"
        self.eigenvalue = frame.eigenvalue[osc]
        self.n = frame.n[osc]
        self.oscillatory = np.ones(self.n.size, bool)
        self.pairs = ()
        self.kinks = []
        self.kmax = float(np.pi * self.n.max())
        self.length = frame.length
        self.mass_per_length = getattr(frame, "mass_per_length", None) or frame.modes.mass_per_length

    def vector_shape(self, z):
        z = np.atleast_1d(np.asarray(z, float))
        phi = np.sin(np.outer(z / self.length, self.n * np.pi)) + 0j
        return self.unit[None, :, None] * phi[:, None, :]

    def gram(self, w, psi):
        lam = self.eigenvalue
        m_n = self.mass_per_length * self.length / 2.0  # m * int sin^2 = m L / 2
        return np.diag(2.0 * m_n * (lam - lam.real))

    def state_matrix(self):
        return np.diag(self.eigenvalue)


def case_basis(params: Params, case: str, n_modes: int | None = None, method: str | None = None,
               split: int = 1) -> ModalBasis:
    """The retained coordinates of `case` (docs/theory.md, the cases table; the paper's cases, Sect. 5).

    ``full`` keeps every mode of every frame and the conjugate of each oscillatory one. The
    paper's cases 1.* need devices in principal planes (they keep the planes apart); 2.*
    are the cable without devices.
    """
    from .system import across_wind_plane

    if case not in CASES:
        raise ParameterError(f"case = {case!r}: allowed are {', '.join(CASES)}")
    n_modes = params.analysis.n_modes if n_modes is None else n_modes
    method = params.analysis.modal_method if method is None else method
    across = across_wind_plane(geometry(params).flow_angle)
    if case.startswith("2."):
        frames = cable_frames(params.model_copy(update={"dampers": ()}), n_modes, method, split=split)
        planes = ("x", "y") if case in ("2.i", "2.ii") else (across,)
        blocks = [(f, f.oscillatory, False) for f in frames if f.planes[0] in planes]
        if method == "fe" and case == "2.ii":
            return ModalBasis(blocks, pair=pair_by_shape(blocks), pairing="shape")
        return ModalBasis(blocks)
    if case == "full":
        frames = cable_frames(params, n_modes, method, split=split)
        blocks = []
        for f in frames:
            blocks += [(f, np.ones(f.n.size, bool), False), (f, f.oscillatory, True)]
        complete = all(f.method in ("exact", "string") for f in frames)
        return ModalBasis(blocks, complete)
    if not params.dampers:
        raise ParameterError(
            f"case = {case!r} needs a damper (cases 1.* are 'with damper'), but dampers is empty; "
            "use the cases 2.* for the cable without a damper")
    devs = _devices(params, method)
    if not principal_layout(devs):
        bad = next(i for i, d in enumerate(devs) if d.principal_plane is None)
        raise ParameterError(
            f"case = {case!r} keeps the planes apart, but dampers.{bad} is inclined (direction "
            f"{devs[bad].angle:g} deg): use case full")
    frames = cable_frames(params, n_modes, method, devs, split=split)
    damped = {d.principal_plane for d in devs}
    planes = ("x", "y") if case in ("1.i", "1.i.r") else (across,)
    blocks = []
    for f in frames:
        p = f.planes[0]
        if p not in planes:
            continue
        if p not in damped:
            blocks.append((f, f.oscillatory, False))  # undamped plane: conjugates dropped (paper)
            continue
        if case.endswith(".r"):
            f = RealShapeFrame(f)
        blocks += [(f, f.oscillatory, False), (f, f.oscillatory, True)]
    return ModalBasis(blocks)


def pair_by_shape(blocks) -> np.ndarray:
    r"""The pair label of every coordinate of an x and a y frame (case 2.ii without modal
    coupling, FE modes): each y-plane mode gets the structural index n of the x-plane mode
    it resembles most, by the modal assurance criterion
    :math:`|\intarphi_xarphi_y dz|^2 / (\int|arphi_x|^2 dz\int|arphi_y|^2 dz)` maximised
    over one-to-one assignments (docs/theory.md (F6)); unmatched ones get labels of their own.
    With sag the planes do not share frequencies, and the first symmetric in-plane mode may lie
    above the second mode (Irvine's cross-over), so the paper's pairing by index would pair
    unlike shapes."""
    from scipy.optimize import linear_sum_assignment

    (fx, mx, _), (fy, my, _) = sorted(blocks, key=lambda b: b[0].planes[0])
    z, w = fx.element_quadrature()
    px = fx.vector_shape(z)[:, 0][:, mx]
    py = fy.vector_shape(z)[:, 1][:, my]
    cross = np.abs((w[:, None] * px).T @ py) ** 2
    norm = np.outer(w @ np.abs(px) ** 2, w @ np.abs(py) ** 2)
    rows, cols = linear_sum_assignment(-cross / norm)
    nx, ny = fx.n[mx], fy.n[my]
    label_y = np.arange(ny.size) + 10_000  # unmatched: own labels
    label_y[cols] = nx[rows]
    order = {id(fx): nx, id(fy): label_y}
    return np.concatenate([order[id(f)] for f, _, _ in blocks])


def mode_table(params: Params, n_modes: int | None = None, method: str | None = None) -> list[dict]:
    """Every mode of the cable with its devices, both planes, as rows (for ``gallopkit modes``).

    Each row: ``n`` (structural index, 0 for a non-oscillatory mode), ``plane`` (dominant),
    ``kind``, ``participation_x`` and ``participation_y`` (shares of
    :math:`\\int|\\psi|^2 dz` in each plane, summing to 1), the eigenvalue, the damped
    frequency [Hz] and the damping ratio. Ordered by dominant plane (x first), oscillatory
    modes by frequency, then the non-oscillatory ones.
    """
    from .modes import quadrature

    rows = []
    for f in cable_frames(params, n_modes, method):
        L = f.length
        if hasattr(f, "element_quadrature"):
            z, w = f.element_quadrature()
        else:
            zeta, w = quadrature(f.kinks, f.kmax)
            z, w = zeta * L, w * L
        psi = f.vector_shape(z)
        e = np.einsum("z,zak->ak", w, np.abs(psi) ** 2)
        share = e / e.sum(axis=0, keepdims=True)
        lam = f.eigenvalue
        for k in range(lam.size):
            rows.append({
                "n": int(f.n[k]),
                "plane": str(f.planes[k]),
                "kind": "oscillatory" if f.oscillatory[k] else "non-oscillatory",
                "participation_x": float(share[0, k]),
                "participation_y": float(share[1, k]),
                "eigenvalue_real": float(lam[k].real),
                "eigenvalue_imag": float(lam[k].imag),
                "frequency": float(lam[k].imag / (2 * np.pi)),
                "damping_ratio": float(-lam[k].real / abs(lam[k])) + 0.0,
            })
    rows.sort(key=lambda r: (r["plane"], r["kind"] != "oscillatory", r["frequency"], -r["eigenvalue_real"]))
    return rows
