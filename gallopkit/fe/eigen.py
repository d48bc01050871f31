"""Eigenvalues of the full-order FE model at one wind speed, in the comparison band of the
modal analysis (the band edges found from the FE model's own zero-wind solve)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gallopkit._blas import single_blas_thread
from gallopkit.parameters.schema import Params
from gallopkit.structure.femodel import (FEModel, assemble_model, band, check_n_modes, check_params, is_real, labels,
                                        shift_invert_eigs)
from gallopkit.structure.tuning import devices

__all__ = ["assemble_fe", "band_edges", "fe_eigenvalues"]


def assemble_fe(params: Params, elements: int, *, split: int = 1, devs=None, inherent_ok: bool = False) -> FEModel:
    """The FE model of a study (:func:`gallopkit.structure.femodel.assemble_model`): `devs`
    (tuple of :class:`~gallopkit.cable.dampers.Device`) overrides the study's devices, by
    default each coefficient resolved (:func:`gallopkit.structure.tuning.devices`).
    ``cable.structural_damping_ratio`` must be 0 unless `inherent_ok` (the FE modal basis
    adds inherent damping per mode)."""
    return assemble_model(params, elements, devices(params) if devs is None else devs, split=split,
                          inherent_ok=inherent_ok)


def band_edges(params: Params, n_modes: int, model: FEModel | int) -> dict[str, float]:
    r"""Upper edge of the comparison band of each plane [rad/s] (module docstring).

    The midpoint between :math:`|\lambda_N|` and :math:`|\lambda_{N+1}|` of the oscillatory
    cable eigenvalues (:math:`\operatorname{Im}\lambda > 0`) of the plane's FE model at zero
    wind (with the plane's devices, if any), where the planes are uncoupled, so each is
    solved alone. With an inclined device, which couples the planes, both are solved
    together and share one edge, between the 2N-th and (2N+1)-th. Internal modes of the
    bracket coordinates are not counted. No modal solution enters: the edges belong to the
    mesh.

    Parameters
    ----------
    params : Params
        The parameters (those `model` was assembled from, if a model is given).
    n_modes : int
        Modes a plane N of the modal analysis compared with, >= 1.
    model : FEModel or int
        The FE model whose band is sought, or an element count to assemble it from `params`
        (:func:`assemble_fe`). The result is cached on the model.
    """
    check_n_modes(n_modes)
    if not isinstance(model, FEModel):
        model = assemble_fe(params, model)
    return dict(band(model, n_modes)[0])


@dataclass(frozen=True)
class Eigen:
    """In-band eigenvalues (positive frequency or real) and their labels (dominant plane 'x'
    or 'y', or 'u' for an internal mode of a bracket coordinate)."""

    eigenvalue: np.ndarray
    plane: np.ndarray


def eigen_in_band(model: FEModel, wind_speed: float, edges: dict[str, float], expected: int,
           n_eig: int | None = None) -> Eigen:
    r"""In-band eigenvalues of the FE model at U(z_e) [m/s], with the labels of their eigenvectors.

    `edges` are the band edges of the planes [rad/s] (:func:`band_edges`), `expected` the
    eigenvalues in the band at zero wind (conjugates counted, :func:`band`), `n_eig` as in
    :func:`fe_eigenvalues`. An eigenvector's label is its dominant plane, by the
    mass-weighted displacement norms :math:`\mathbf q_\alpha^H\mathbf M\mathbf q_\alpha`, or
    'u' for an internal mode (:func:`labels`), whose band is the wider plane's. Kept are
    the eigenvalues with :math:`\operatorname{Im}\lambda > 0` and the real ones: for a
    rubber device's complex stiffness the :math:`\operatorname{Im}\lambda < 0` half is
    spurious (module docstring), for a real model it holds the conjugates.
    """
    n_state = 2 * model.size
    w_max = max(edges.values())
    if n_eig is not None and (not isinstance(n_eig, (int, np.integer)) or not 1 <= n_eig < n_state - 1):
        raise ValueError(f"n_eig = {n_eig!r}: allowed is an integer from 1 to {n_state - 2} for this mesh")
    k = min(n_state - 2, expected + 8) if n_eig is None else int(n_eig)
    op = model.inverse_state_operator(wind_speed)
    v0 = np.random.default_rng(0).standard_normal(n_state)  # reproducible start vector
    while True:
        mu, X = shift_invert_eigs(op, k, v0)
        lam = 1.0 / mu
        reach = np.abs(lam).max()
        if reach > w_max:
            break
        if n_eig is not None:
            raise ValueError(
                f"n_eig = {k}: these eigenvalues reach |lambda| = {reach:.4g} rad/s only, short of the band "
                f"edge {w_max:.4g} rad/s; allowed is a count that reaches beyond the band (or None)")
        if k == n_state - 2:
            raise ValueError(
                f"elements = {model.elements}: the mesh's eigenvalues reach |lambda| = {reach:.4g} rad/s only, "
                f"short of the band edge {w_max:.4g} rad/s; refine the mesh or narrow the band (n_modes)")
        k = min(n_state - 2, int(1.5 * k) + 2)
    plane = labels(model, np.arange(model.size), X[:model.size], lam)
    edge = np.where(plane == "x", edges["x"], np.where(plane == "y", edges["y"], w_max))
    real = is_real(lam)
    keep = (np.abs(lam) <= edge) & ((lam.imag > 0) | real)
    lam = np.where(real, lam.real + 0j, lam)
    order = np.lexsort((lam.real[keep], lam.imag[keep]))
    idx = np.flatnonzero(keep)[order]
    return Eigen(lam[idx], plane[idx])


@single_blas_thread
def fe_eigenvalues(params: Params, wind_speed: float, elements: int, n_eig: int | None = None,
                   case: str = "full", *, n_modes: int | None = None, with_planes: bool = False):
    r"""FE system eigenvalues [1/s] in the comparison band at the reference wind speed U(z_e).

    Parameters
    ----------
    params : Params
        ``cable.structural_damping_ratio`` must be 0 (module docstring).
    wind_speed : float
        U(z_e) [m/s], >= 0.
    elements : int
        Quadratic elements along the cable, :func:`segment_counts`.
    n_eig : int, optional
        Eigenvalues of smallest modulus that ARPACK computes (conjugates counted); they must
        reach beyond the band. Default: the band's count at zero wind (:func:`band_edges`) + 8,
        grown until the band is covered.
    case : str
        Only ``'full'``.
    n_modes : int, optional
        The band: modes a plane of the modal analysis compared with (:func:`band_edges`);
        default ``params.analysis.n_modes``.
    with_planes : bool
        Also return the label of each eigenvalue: its dominant plane 'x' or 'y', or 'u' for
        an internal mode of a bracket coordinate.

    Returns
    -------
    complex ndarray, or (complex ndarray, str ndarray) with `with_planes`
        One eigenvalue per conjugate pair (positive frequency) and the real ones, sorted by
        frequency (real modes first, then by growth rate). With a rubber device (complex
        stiffness) the physical spectrum is these :math:`\operatorname{Im}\lambda > 0`
        eigenvalues and their conjugates; the model's own :math:`\operatorname{Im}\lambda < 0`
        half is spurious (it grows) and never reported.
    """
    check_case(case)
    check_params(params)
    U = check_speed(wind_speed)
    n_modes = params.analysis.n_modes if n_modes is None else n_modes
    check_n_modes(n_modes)
    model = assemble_fe(params, elements)
    edges, expected = band(model, n_modes)
    e = eigen_in_band(model, U, edges, expected, n_eig)
    return (e.eigenvalue, e.plane) if with_planes else e.eigenvalue


def check_speed(wind_speed) -> float:
    U = float(wind_speed)
    if not (math.isfinite(U) and U >= 0.0):
        raise ValueError(f"wind_speed = {wind_speed!r}: allowed is a finite speed >= 0 [m/s]")
    return U


def check_case(case: str) -> None:
    if case != "full":
        raise ValueError(
            f"case = {case!r}: the FE model supports only 'full' (both planes, the dampers of the "
            "file, every mode); a cable without dampers is 'full' on params with dampers = ()")
