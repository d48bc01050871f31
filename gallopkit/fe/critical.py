r"""Finite-element verification model of the cable with dampers and quasi-steady wind (issue 4).

An independent check on the modal analysis of :mod:`gallopkit.system`: the cable of both
planes x and y is discretised directly, with no mode shapes, so that a modal critical speed
can be compared with a mesh-converged one. The FE model shares with the modal code only the
parameter objects (:mod:`gallopkit.params`, with :func:`gallopkit.dampers.devices`
resolving a device's ``'optimal'`` coefficient into a number) and the functions of the wind
profile and the aerodynamic coefficients (:mod:`gallopkit.wind`, :mod:`gallopkit.aero`) and
the damper seam (:func:`gallopkit.dampers.devices`, :meth:`gallopkit.dampers.Device.fe_matrices`);
its comparison band, too, comes from the FE model itself (below).

Model (docs/theory.md (33)-(36))
--------------------------------
Eq. (1) in each plane, with the damper's point force of the jump condition Eq. (3) and the
fixed ends of Eq. (2), and the linearised quasi-steady force of Eq. (23) coupling the planes:

.. math:: \mathbf M\ddot{\mathbf q} + \bigl(\mathbf C_d + U_e\hat{\mathbf C}\bigr)\dot{\mathbf q}
          + \mathbf K\mathbf q = \mathbf 0 .

- Elements: 3-node quadratic Lagrange taut-string elements (nodes at the ends and the
  midpoint), stiffness :math:`\int T N_i' N_j' dz` and consistent mass
  :math:`\int m N_i N_j dz` (both exact in closed form). Eigenvalue errors fall as
  :math:`h^4`.
- Mesh: one mesh for both planes, with a node exactly at every damper position
  ``d/L`` (``params.dampers``) and at every station of an ``aerodynamics.along_cable``
  table; the segments between these breakpoints get element counts proportional to their
  lengths, so the elements are as equal as possible (:func:`segment_counts`).
- Devices (docs/theory.md, "Dampers as point impedances", Eqs. D1-D6): any number, at any
  positions, each built by :func:`gallopkit.dampers.devices` (``'optimal'`` resolved there,
  parameter handling only: the Krenk optimum :math:`c = \sqrt{Tm}/(n\pi\,d/L)` of the
  tuned mode, no modal solution) and added to the global matrices through
  :meth:`~gallopkit.dampers.Device.fe_matrices`, so no damper law is written twice. On a
  rigid bracket a device adds :math:`b\,\mathbf e\mathbf e^T`, :math:`c\,\mathbf e\mathbf e^T`
  and :math:`k\,\mathbf e\mathbf e^T` to the 2x2 block of its node's (x, y) translations
  (the weak form of the point force :math:`-K(\lambda)(\mathbf e\cdot\mathbf q)\mathbf e`;
  a y-plane dashpot is the :math:`c\,\delta(z-d)\dot q` of Eq. 1; an inclined device
  couples x and y). On a flexible bracket it adds one internal coordinate u: the device
  acts between :math:`\mathbf e\cdot\mathbf q` and u, the bracket spring :math:`k_s`
  between u and the ground. Without an inerter u is massless (below). A rubber spring
  :math:`k(1+i\varphi)` makes :math:`\mathbf K` complex (below). Two devices at one node
  (different directions) simply add.
- Aerodynamic damping per unit reference speed, from the force per length
  :math:`\mathbf f = -\tfrac12\rho U(z) b(z) \mathbf C_{a0}(z)\dot{\mathbf q}` (Eq. 23) with
  :math:`U(z) = U_e\chi(z)` (Eq. 31):

  .. math:: \hat C_{(\alpha,i),(\beta,j)} = \tfrac12\rho\int_0^L \chi(z)\,b(z)\,
            C_{a0,\alpha\beta}(z)\,N_i(z)N_j(z)\,dz ,

  the FE counterpart of the modal matrix of Eq. (30), integrated by 5-point Gauss-Legendre
  quadrature per element with the same functions as the modal code
  (:func:`gallopkit.wind.profile_shape`, :func:`gallopkit.aero.coefficients_along`,
  :func:`gallopkit.aero.damping_coefficient_matrix`).
- Inherent damping: none. The modal code adds ``cable.structural_damping_ratio`` to each
  complex damped mode (classical damping per mode of the damped basis); no damping matrix of
  the FE model (Rayleigh, or classical in the undamped FE modes) reproduces that exactly, so
  the FE model refuses a non-zero ratio rather than verify a different model.

Eigenproblem
------------
With the state :math:`\mathbf x = [\mathbf q; \mathbf v]`, :math:`\mathbf v = \dot{\mathbf q}`,
the first-order form is the descriptor pencil

.. math:: \mathbf B\dot{\mathbf x} = \mathbf A\mathbf x, \qquad
          \mathbf A = \begin{bmatrix}\mathbf 0 & \mathbf I\\ -\mathbf K & -\mathbf C\end{bmatrix},\quad
          \mathbf B = \begin{bmatrix}\mathbf I & \mathbf 0\\ \mathbf 0 & \mathbf M\end{bmatrix},

:math:`\det(\lambda^2\mathbf M + \lambda\mathbf C + \mathbf K) = 0` (a companion
linearisation, equivalent to the state form with :math:`\Gamma, H` of docs/theory.md (11);
for a regular :math:`\mathbf M` it is :math:`\dot{\mathbf x} = \mathbf S\mathbf x`,
:math:`\mathbf S = \mathbf B^{-1}\mathbf A`). Its eigenvalues of smallest modulus are found
by shift-invert about :math:`\sigma = 0` without forming :math:`\mathbf S`: ARPACK
(:func:`scipy.sparse.linalg.eigs`, ``which='LM'``) iterates with

.. math:: \mathbf S^{-1}\begin{bmatrix}\mathbf y_1\\ \mathbf y_2\end{bmatrix}
          = \mathbf A^{-1}\mathbf B\begin{bmatrix}\mathbf y_1\\ \mathbf y_2\end{bmatrix}
          = \begin{bmatrix} -\mathbf K^{-1}(\mathbf M\mathbf y_2 + \mathbf C\mathbf y_1)\\
          \mathbf y_1\end{bmatrix},

which needs only the sparse factorisation of :math:`\mathbf K` (independent of the wind
speed, factorised once per mesh), never :math:`\mathbf M^{-1}`.

*A massless degree of freedom* (the bracket coordinate u of a device without inerter) makes
:math:`\mathbf M` singular; the pencil stays right. Its row of the second block reads
:math:`0 = -\mathbf K_u\mathbf q - \mathbf C_u\mathbf v` with :math:`\mathbf v_u = \dot u`
from the first block: :math:`c(\dot u - \mathbf e\cdot\dot{\mathbf q}) + k(u - \mathbf e\cdot\mathbf q)
+ k_s u = 0`, a first-order equation for u (one finite eigenvalue, a real relaxation root
near :math:`-(k + k_s)/c`, instead of two); with no dashpot either it is an algebraic
constraint (the static condensation of the series springs, no eigenvalue). The eigenvalues
the singular :math:`\mathbf B` removes are infinite, :math:`\mu = 1/\lambda = 0` for the
operator above, so ``which='LM'`` never returns them; :math:`\mathbf K` stays regular (the
bracket spring grounds u; the static-stability check of the parameters keeps a negative
spring above its limit).

*A rubber spring* makes :math:`\mathbf K` complex, :math:`k(1 + i\varphi)`, the law of
:math:`\operatorname{Im}\lambda > 0` (Eq. D2), and the operator complex. The eigenvalues of
that model with :math:`\operatorname{Im}\lambda > 0` are the physical ones; the model's
:math:`\operatorname{Im}\lambda < 0` half obeys the wrong law there (it would need
:math:`k(1 - i\varphi)`), is spurious and grows. The physical spectrum is the
:math:`\operatorname{Im}\lambda > 0` half and its conjugates, which is what is reported
(one eigenvalue per conjugate pair, as for a real model).

Comparison band
---------------
A modal analysis with N modes a plane sees only the modes of its basis. An FE system mode
counts only when its angular frequency :math:`|\lambda|` lies in the band of its dominant
plane, which is found from the FE model itself, on the mesh at hand (:func:`band_edges`): at
zero wind the planes are uncoupled (:math:`\hat{\mathbf C}` is the only coupling) unless an
inclined device couples them, so the eigenproblem of each plane alone (its blocks of
:math:`\mathbf M, \mathbf K, \mathbf C_d` with the bracket coordinates of its devices) is
solved at U = 0 by the shift-invert iteration above (with an inclined device: both planes
together, one edge between the 2N-th and (2N+1)-th cable mode); its oscillatory eigenvalues
(:math:`\operatorname{Im}\lambda > 0`), sorted by :math:`|\lambda|`, place the band edge at
the midpoint between the N-th and (N+1)-th. The band then holds N oscillatory modes of each
plane and the real eigenvalues below the edge of their plane: the non-oscillatory mode of a
damper with :math:`\eta > 2` (:math:`\lambda = -\gamma c_s`, docs/theory.md (8)), as in the
exact modal basis; the second real FE eigenvalue, the discrete remnant of the dashpot on a
node (:math:`|\lambda| \sim c/(m h)`), lies far above the edge and stays out. A bracket
coordinate adds eigenvalues of its own: a real relaxation root (massless node with a
dashpot), counted as a real mode when below the edge, or the internal oscillation of an
inerter on a bracket, labelled 'u' (:func:`_labels`) and not counted as a cable mode. Modes
may move in both planes: each is labelled by its dominant plane. The count (conjugates
counted) sizes the ARPACK solves with wind. Only the representative of positive frequency
of a conjugate pair is reported.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import xarray as xr
from numpy.polynomial.legendre import leggauss
from scipy.optimize import linear_sum_assignment
from scipy.sparse.linalg import ArpackNoConvergence, LinearOperator, eigs, splu

from . import aero, cablefe, onset, wind
from .cablefe import segment_counts
from ._blas import single_blas_thread
from .params import Params, params_to_yaml, with_overrides
from .system import CriticalSpeed, UnstableAtStart, critical_wind_speed, reynolds_search_start

__all__ = [
    "FEModel",
    "FECriticalSpeed",
    "segment_counts",
    "assemble_fe",
    "band_edges",
    "fe_eigenvalues",
    "default_elements",
    "critical_wind_speed_fe",
    "convergence_study",
    "CONVERGENCE_ORDER",
]

#: Order of the eigenvalue (and critical speed) error of quadratic elements, h^4.
CONVERGENCE_ORDER = 4

_PLANES = ("x", "y")
_GAUSS = leggauss(5)


def _companion_inverse(M, C, solve, n: int, dtype=float) -> LinearOperator:
    r""":math:`(\mathbf A - 0\,\mathbf B)^{-1}\mathbf B` of the descriptor pencil of
    :math:`\mathbf M\ddot{\mathbf q} + \mathbf C\dot{\mathbf q} + \mathbf K\mathbf q = 0`
    with `n` degrees of freedom, `solve` applying :math:`\mathbf K^{-1}` (module docstring,
    "Eigenproblem"; valid for a singular :math:`\mathbf M`). `dtype` complex for a rubber
    device's complex :math:`\mathbf K`."""

    def matvec(y):
        y = np.asarray(y).ravel()
        return np.concatenate([-solve(M @ y[n:] + C @ y[:n]), y[:n]])

    return LinearOperator((2 * n, 2 * n), matvec=matvec, dtype=dtype)


def shift_invert_eigs(op: LinearOperator, k: int, v0: np.ndarray):
    r"""The `k` eigenvalues :math:`\mu` of largest modulus of the shift-invert operator `op`
    and their eigenvectors (ARPACK, ``which='LM'``, tolerance 1e-13). ARPACK may stop at its
    iteration limit with every wanted pair converged to a hair above the tolerance: then it
    restarts once with a larger Krylov space; a second failure is an error saying so."""
    n = op.shape[0]
    ncv = min(n, max(2 * k + 1, k + 40))
    try:
        return eigs(op, k=k, which="LM", ncv=ncv, tol=1e-13, v0=v0)
    except ArpackNoConvergence:
        try:
            return eigs(op, k=k, which="LM", ncv=min(n, 2 * ncv), tol=1e-13, v0=v0, maxiter=20 * n)
        except ArpackNoConvergence as err:
            raise ValueError(f"the shift-invert eigensolver (ARPACK) did not converge for the {k} eigenvalues of "
                             f"smallest modulus ({err}); refine or coarsen the mesh (elements)") from None


def _is_real(lam: np.ndarray) -> np.ndarray:
    """Eigenvalues of S that are real (ARPACK returns a real one with a zero or rounding-level imaginary part)."""
    return np.abs(lam.imag) <= 1e-12 * np.abs(lam)


def _check_case(case: str) -> None:
    if case != "full":
        raise ValueError(
            f"case = {case!r}: the FE model supports only 'full' (both planes, the dampers of the "
            "file, every mode); a cable without dampers is 'full' on params with dampers = ()")


def _check_params(params: Params) -> None:
    zs = params.cable.structural_damping_ratio
    if zs != 0.0:
        raise ValueError(
            f"cable.structural_damping_ratio = {zs}: the FE model has no inherent damping, allowed is 0 "
            "(the modal code's per-mode classical damping of the damped modes has no FE damping matrix "
            "that reproduces it; see the gallopkit.fe module docstring)")
    wind.check_profile(params)


# ---------------------------------------------------------------------------------------
# Mesh and matrices
@dataclass(frozen=True)
class FEModel:
    r"""The assembled FE model: :math:`\mathbf M\ddot{\mathbf q} + (\mathbf C_d + U_e\hat{\mathbf C})
    \dot{\mathbf q} + \mathbf K\mathbf q = 0` (module docstring).

    Degrees of freedom: the free nodes (ends fixed, Eq. 2) of plane x, then of plane y, then
    one internal bracket coordinate u per device on a flexible support (in the order of
    ``params.dampers``).

    Attributes
    ----------
    z : ndarray, shape (n_free,)
        Position of each degree of freedom of a plane [m] (the free nodes of a string mesh;
        a beam node's deflection and slope share its position).
    elements : int
        Elements along the cable (per plane).
    mass : sparse matrix, shape (size, size)
        Consistent mass :math:`\mathbf M` [kg], with the devices' inertances (singular in a
        massless bracket coordinate).
    stiffness : sparse matrix
        :math:`\mathbf K` [N/m], from the tension and the devices' springs (complex for a
        rubber device).
    damper_damping : sparse matrix
        :math:`\mathbf C_d` [N s/m], the devices' dashpots (Eqs. 1, 3; docs/theory.md,
        "Dampers as point impedances").
    aero_damping : sparse matrix
        :math:`\hat{\mathbf C}` [N s^2/m^2], aerodynamic damping per unit U(z_e) (Eq. 23).
    plane : ndarray of str, shape (size,)
        Plane of each degree of freedom, 'u' for a bracket coordinate.
    bracket : ndarray, shape (n_internal,)
        Bracket stiffness :math:`k_s` [N/m] of each bracket coordinate.
    internal_plane : ndarray of str, shape (n_internal,)
        The principal plane of each bracket coordinate's device ('' for an inclined one).
    internal_oscillator : ndarray of bool, shape (n_internal,)
        The bracket coordinate carries an inerter (an internal oscillation, one more
        oscillatory eigenvalue pair); else it is massless (a first-order coordinate).
    coupled : bool
        An inclined device couples the planes at zero wind.
    """

    z: np.ndarray
    elements: int
    mass: sp.csr_matrix
    stiffness: sp.csr_matrix
    damper_damping: sp.csr_matrix
    aero_damping: sp.csr_matrix
    plane: np.ndarray
    _stiffness_lu: object = field(repr=False, compare=False)  # splu of K, for S^-1
    bracket: np.ndarray = field(default_factory=lambda: np.zeros(0))
    internal_plane: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype="<U1"))
    internal_oscillator: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    coupled: bool = False
    mesh: object = field(default=None, repr=False, compare=False)  # gallopkit.cablefe.Mesh
    aero_at: object = field(default=None, repr=False, compare=False)  # U -> C_hat(U), a damping not linear in U
    search_from: float = 0.0  # lowest reference speed the aerodynamic model covers [m/s]
    _bands: dict = field(default_factory=dict, repr=False, compare=False)  # n_modes -> (edges, count), _band

    @property
    def size(self) -> int:
        """Degrees of freedom of both planes and the bracket coordinates."""
        return int(self.plane.size)

    @property
    def dtype(self):
        """complex for a rubber device's complex stiffness, else float."""
        return complex if np.iscomplexobj(self.stiffness.data) else float

    def damping(self, wind_speed: float) -> sp.csr_matrix:
        r""":math:`\mathbf C_d + U_e\hat{\mathbf C}` [N s/m] at the reference wind speed U(z_e) [m/s]
        (:math:`\hat{\mathbf C}(U_e)` assembled at that speed for a Reynolds-dependent table)."""
        U = float(wind_speed)
        if self.aero_at is not None:
            return self.damper_damping.tocsr() if U == 0.0 else (self.damper_damping + U * self.aero_at(U)).tocsr()
        return (self.damper_damping + U * self.aero_damping).tocsr()

    def inverse_state_operator(self, wind_speed: float) -> LinearOperator:
        r""":math:`\mathbf S^{-1}` as a linear operator on states :math:`[\mathbf q; \mathbf v]` (module docstring)."""
        return _companion_inverse(self.mass, self.damping(wind_speed), self._stiffness_lu.solve, self.size,
                                  self.dtype)


def assemble_fe(params: Params, elements: int, *, split: int = 1, devs=None, inherent_ok: bool = False) -> FEModel:
    """Assemble the FE matrices of both planes, the devices and the sag (module docstring;
    the discretisation of :mod:`gallopkit.cablefe`).

    Parameters
    ----------
    params : Params
        ``cable.structural_damping_ratio`` must be 0 (module docstring).
    elements : int
        Target number of elements along the cable, see :func:`gallopkit.cablefe.discretise`.
    split : int
        Every element split into this many equal parts (nested meshes: 2 halves every element).
    devs : tuple of gallopkit.dampers.Device, optional
        Devices overriding those of `params` (the tuning search varies one coefficient).
    inherent_ok : bool
        Skip the refusal of inherent damping (for the FE modal basis, which adds it per
        mode as the other modal bases do, :mod:`gallopkit.femodes`).

    Returns
    -------
    FEModel
    """
    if inherent_ok:
        wind.check_profile(params)
    else:
        _check_params(params)
    mesh = cablefe.discretise(params, elements, split)
    st = cablefe.assemble_structure(params, mesh, devs)
    # aerodynamic damping per unit U(z_e), Gauss quadrature per element
    zg, wq = mesh.gauss()
    N = mesh.functions(np.arange(mesh.elements)[:, None], _GAUSS[0][None, :])  # (n_el, n_gauss, n_local)
    n_int = st.size - 2 * mesh.n_dof
    pad = [sp.csr_matrix((n_int, n_int))] if n_int else []

    def aero_matrix(wind_speed=None):
        f = aero.flow_along(params, zg, wind_speed)  # the wind's geometry; C: (n_el, n_gauss, 2, 2)
        weight = 0.5 * params.wind.air_density * f["profile"] * f["width"] * wq
        blocks = [[mesh.assemble(np.einsum("eg,eg,egi,egj->eij", weight, f["C"][..., al, be], N, N))
                   for be in (0, 1)] for al in (0, 1)]
        return sp.block_diag([sp.bmat(blocks, format="csr")] + pad, format="csr")

    K = st.stiffness
    extra = {}
    if aero.is_linear(params):
        Chat = aero_matrix()
    else:  # a Reynolds-dependent table (docs/theory.md (W6)): C_hat rebuilt at each speed
        u0 = reynolds_search_start(params, zg.ravel())
        Chat = sp.csr_matrix((st.size, st.size))
        extra = {"aero_at": aero_matrix, "search_from": u0}
    return FEModel(mesh.z, mesh.elements, st.mass, K, st.damping, Chat, st.plane, splu(K.tocsc()), st.bracket,
                   st.internal_plane, st.internal_oscillator, st.coupled, mesh, **extra)


# ---------------------------------------------------------------------------------------
# Band and eigenvalues
def _check_n_modes(n_modes) -> None:
    if not isinstance(n_modes, (int, np.integer)) or isinstance(n_modes, bool) or n_modes < 1:
        raise ValueError(f"n_modes = {n_modes!r}: allowed is an integer >= 1 (modes a plane)")


def _restrict(model: FEModel, idx: np.ndarray):
    """M, C_d and K of the degrees of freedom `idx` (zero wind)."""
    return tuple(A[idx][:, idx] for A in (model.mass, model.damper_damping, model.stiffness))


def _labels(model: FEModel, idx: np.ndarray, Q: np.ndarray, lam: np.ndarray) -> np.ndarray:
    r"""Label of each eigenpair (`lam`, columns of `Q`: displacements over the degrees of
    freedom `idx`): its dominant plane 'x' or 'y', the one of larger mass-weighted
    displacement norm :math:`\mathbf q_\alpha^H\mathbf M\mathbf q_\alpha`; or 'u' for the
    internal oscillation of an inerter on a bracket (a device with ``inertance`` and
    ``support_stiffness``). Each such device adds one oscillatory eigenvalue pair; it is the
    oscillatory mode whose bracket springs hold the largest share of the potential energy,
    :math:`s = \sum k_s|u|^2 / (\sum k_s|u|^2 + \mathbf q^H\mathbf K\mathbf q)`, provided
    that share stands out (above four times the median share of the oscillatory modes
    computed; otherwise the internal oscillation lies beyond them). Where it hybridises with
    a cable mode of nearly the same frequency, one of the two is labelled 'u': the count of
    cable modes below a band edge stays right. The real relaxation roots of a massless
    bracket node get a plane label (they are counted as real modes)."""
    M, _, K = _restrict(model, idx)
    pl = model.plane[idx]
    norms = np.real(np.conj(Q) * (M @ Q))
    nx = norms[pl == "x"].sum(axis=0)
    ny = norms[pl == "y"].sum(axis=0)
    label = np.where(nx >= ny, "x", "y")
    internal = pl == "u"
    j = idx[internal] - (model.size - model.bracket.size)  # bracket coordinate numbers
    n_osc = int(np.sum(model.internal_oscillator[j]))
    osc = np.flatnonzero((lam.imag > 0) & ~_is_real(lam))
    if n_osc and osc.size:
        cab = ~internal
        e_cable = np.real(np.conj(Q[cab]) * (K[cab][:, cab].real @ Q[cab])).sum(axis=0)
        e_bracket = (model.bracket[j][:, None] * np.abs(Q[internal]) ** 2).sum(axis=0)
        share = e_bracket[osc] / (e_bracket[osc] + np.abs(e_cable[osc]))
        top = np.argsort(-share, kind="stable")[:n_osc]
        top = top[share[top] > 4.0 * np.median(share)]
        label[osc[top]] = "u"
    return label


def _zero_wind(model: FEModel, idx: np.ndarray, n_osc: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues of the degrees of freedom `idx` alone at zero wind (their blocks of M,
    K, C_d), every one of modulus up to beyond the (n_osc + 1)-th oscillatory cable mode
    (internal modes not counted), sorted by modulus, their labels (:func:`_labels`) and
    their eigenvectors (displacements over `idx`, columns)."""
    n = idx.size
    M, C, K = _restrict(model, idx)
    op = _companion_inverse(M, C, splu(K.tocsc()).solve, n, model.dtype)
    n_state = 2 * n
    v0 = np.random.default_rng(0).standard_normal(n_state)  # reproducible start vector
    k = min(n_state - 2, 2 * (n_osc + 1) + 4 + 2 * int(np.sum(model.plane[idx] == "u")))
    while True:
        mu, X = shift_invert_eigs(op, k, v0)
        lam = 1.0 / mu
        # the eigenvalues at the largest modulus may be half a conjugate pair: trust those below it
        reach = np.abs(lam).max()
        below = np.abs(lam) < reach * (1.0 - 1e-9)
        lam, Q = lam[below], X[:n, below]
        label = _labels(model, idx, Q, lam)
        if np.sum((lam.imag > 0) & ~_is_real(lam) & (label != "u")) > n_osc:
            order = np.argsort(np.abs(lam), kind="stable")
            return lam[order], label[order], Q[:, order]
        if k == n_state - 2:
            raise ValueError(
                f"elements = {model.elements}: the mesh has fewer than {n_osc + 1} oscillatory modes "
                f"of plane(s) {'/'.join(sorted(set(model.plane[idx]) - {'u'}))} below |lambda| = {reach:.4g} rad/s; "
                "refine the mesh or narrow the band (n_modes)")
        k = min(n_state - 2, int(1.5 * k) + 2)


def band_groups(model: FEModel, n_modes: int) -> list[tuple[tuple[str, ...], np.ndarray, int]]:
    """The uncoupled groups of degrees of freedom at zero wind: (planes, dofs, oscillatory
    cable modes of the band). Each plane with the internal coordinates of its devices (and
    its sag), N modes; with an inclined device, which couples the planes, one group of both
    planes and 2N modes."""
    if model.coupled:
        return [(_PLANES, np.arange(model.size), 2 * n_modes)]
    internal = np.flatnonzero(model.plane == "u")
    return [((p,), np.concatenate([np.flatnonzero(model.plane == p), internal[model.internal_plane == p]]), n_modes)
            for p in _PLANES]


def _band(model: FEModel, n_modes: int) -> tuple[dict[str, float], int]:
    """Band edges of the planes [rad/s] (:func:`band_edges`) and the eigenvalues of S in the
    band at zero wind (conjugates counted), from the FE model's own zero-wind solve; cached
    on the model per `n_modes`."""
    _check_n_modes(n_modes)
    n_modes = int(n_modes)
    if n_modes not in model._bands:
        edges, count = {}, 0
        for planes, idx, n_osc in band_groups(model, n_modes):
            lam, label, _ = _zero_wind(model, idx, n_osc)
            w = np.abs(lam[(lam.imag > 0) & ~_is_real(lam) & (label != "u")])  # sorted
            edge = float(0.5 * (w[n_osc - 1] + w[n_osc]))
            edges.update({p: edge for p in planes})
            count += int(np.sum(np.abs(lam) < edge))
        model._bands[n_modes] = (edges, count)
    return model._bands[n_modes]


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
    _check_n_modes(n_modes)
    if not isinstance(model, FEModel):
        model = assemble_fe(params, model)
    return dict(_band(model, n_modes)[0])


@dataclass(frozen=True)
class _Eigen:
    """In-band eigenvalues (positive frequency or real) and their labels (dominant plane 'x'
    or 'y', or 'u' for an internal mode of a bracket coordinate)."""

    eigenvalue: np.ndarray
    plane: np.ndarray


def _eigen(model: FEModel, wind_speed: float, edges: dict[str, float], expected: int,
           n_eig: int | None = None) -> _Eigen:
    r"""In-band eigenvalues of the FE model at U(z_e) [m/s], with the labels of their eigenvectors.

    `edges` are the band edges of the planes [rad/s] (:func:`band_edges`), `expected` the
    eigenvalues in the band at zero wind (conjugates counted, :func:`_band`), `n_eig` as in
    :func:`fe_eigenvalues`. An eigenvector's label is its dominant plane, by the
    mass-weighted displacement norms :math:`\mathbf q_\alpha^H\mathbf M\mathbf q_\alpha`, or
    'u' for an internal mode (:func:`_labels`), whose band is the wider plane's. Kept are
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
    plane = _labels(model, np.arange(model.size), X[:model.size], lam)
    edge = np.where(plane == "x", edges["x"], np.where(plane == "y", edges["y"], w_max))
    real = _is_real(lam)
    keep = (np.abs(lam) <= edge) & ((lam.imag > 0) | real)
    lam = np.where(real, lam.real + 0j, lam)
    order = np.lexsort((lam.real[keep], lam.imag[keep]))
    idx = np.flatnonzero(keep)[order]
    return _Eigen(lam[idx], plane[idx])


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
    _check_case(case)
    _check_params(params)
    U = _check_speed(wind_speed)
    n_modes = params.analysis.n_modes if n_modes is None else n_modes
    _check_n_modes(n_modes)
    model = assemble_fe(params, elements)
    edges, expected = _band(model, n_modes)
    e = _eigen(model, U, edges, expected, n_eig)
    return (e.eigenvalue, e.plane) if with_planes else e.eigenvalue


def _check_speed(wind_speed) -> float:
    U = float(wind_speed)
    if not (math.isfinite(U) and U >= 0.0):
        raise ValueError(f"wind_speed = {wind_speed!r}: allowed is a finite speed >= 0 [m/s]")
    return U


# ---------------------------------------------------------------------------------------
# Critical wind speed
@dataclass(frozen=True)
class FECriticalSpeed(CriticalSpeed):
    """Onset of galloping in the FE model (fields as :class:`gallopkit.system.CriticalSpeed`).

    Attributes
    ----------
    case : str
        ``'full'``.
    speed : float or None
        Critical U(z_e) [m/s] (Richardson-extrapolated for a mesh study); None when stable
        up to `searched_up_to`; 0 when the cable gallops at any wind (an in-band mode
        undamped at zero wind that the wind destabilises).
    system_mode : int or None
        Frequency rank at onset among the in-band eigenvalues of positive frequency (the
        modal code's numbering at zero wind); None for a real eigenvalue.
    structural_mode : int or None
        Frequency rank at onset within the dominant plane (the structural mode n of the
        modal basis), 0 for a real (non-oscillatory) eigenvalue.
    plane : str or None
        Dominant plane 'x' or 'y', by the mass-weighted displacement norms of the eigenvector.
    frequency : float or None
        Damped frequency at onset [Hz].
    reduced_velocity : float or None
        U(z_e)/(f b) at onset [-].
    searched_up_to : float
        Upper end of the search, ``analysis.wind_speed.stop`` [m/s].
    quasi_steady_doubtful : bool
        reduced_velocity below ``analysis.reduced_velocity_threshold``, or speed 0.
    elements : int
        Quadratic elements along the cable (per plane) of the finest mesh.
    error_estimate : float or None
        For a mesh study, ``|extrapolated - finest|`` [m/s], the discretisation error
        (``inf`` when the meshes disagree on whether the cable gallops in the range); None
        for a single mesh.
    """

    # the fields of gallopkit.system.CriticalSpeed, and the mesh's
    elements: int = field(default=0, kw_only=True)
    error_estimate: float | None = field(default=None, kw_only=True)

    def as_dict(self) -> dict:
        """The keys of :meth:`gallopkit.system.CriticalSpeed.as_dict`, plus ``elements`` and
        ``error_estimate``."""
        return {**super().as_dict(), "elements": self.elements, "error_estimate": self.error_estimate}


def _growth(e: _Eigen) -> float:
    return float(e.eigenvalue.real.max())


def _match(a: _Eigen, b: _Eigen) -> tuple[np.ndarray, np.ndarray]:
    """Branches of two nearby speeds matched by nearest eigenvalue: index arrays (ia, ib)."""
    return linear_sum_assignment(np.abs(a.eigenvalue[:, None] - b.eigenvalue[None, :]))


def _sample(U: float, e: _Eigen) -> onset.Sample:
    """The search's view of an FE solution: growth rates, no slopes (secants instead)."""
    return onset.Sample(U, e.eigenvalue.real, state=e)


def _match_samples(a: onset.Sample, b: onset.Sample):
    return _match(a.state, b.state)


def _hump(prev: tuple[float, _Eigen], cur: tuple[float, _Eigen], new: tuple[float, _Eigen]) -> bool:
    """True if the quadratic through the growth rates of a branch at the three speeds
    exceeds 0 between the last two (a branch that rises above zero and falls back between
    two steps; :func:`gallopkit.onset.quadratic_hump` on the branches matched by eigenvalue)."""
    return onset._hump(_sample(*prev), _sample(*cur), _sample(*new), _match_samples)


def _onset(model: FEModel, params: Params, edges: dict[str, float], expected: int, rtol: float,
           near: tuple[float, float] | None = None):
    """Critical speed on one mesh: (speed or None, in-band eigen-solution at onset or None).

    :func:`gallopkit.onset.search` without slopes: it starts from U = 0 and U = stop * 1e-6
    (below which a positive growth rate is reported as galloping at any wind), steps to
    1.05 times the nearest zero crossing predicted by the secants of the branches (matched
    by nearest eigenvalue), from stop/1000 to stop/10, halving a step while the quadratic
    through a branch's last three growth rates peaks above zero within it, until the largest
    growth rate of the band changes sign, then Brent's method to `rtol`. With `near` =
    (speed, relative half-width) from a coarser mesh, Brent's method starts from that
    bracket when the growth rate changes sign across it (the coarser mesh's search having
    shown the cable stable below it); otherwise the search steps from U = 0.
    """
    stop = float(params.analysis.wind_speed.stop)
    memo: dict[float, _Eigen] = {}

    def solve(U):
        if U not in memo:
            memo[U] = _eigen(model, U, edges, expected)
        return memo[U]

    u0 = model.search_from  # 0, or where a Reynolds-dependent table begins
    if u0 > 0.0 and _growth(solve(u0)) > 0.0:
        raise UnstableAtStart(u0)
    bracket = None
    if near is not None:
        bracket = (max(near[0] * (1.0 - near[1]), u0), min(near[0] * (1.0 + near[1]), stop))
    # a damping not linear in U (a drag crisis) can open a narrow window of instability: shorter steps
    max_step = stop / (10.0 if model.aero_at is None else 200.0)
    res = onset.search(lambda U: _sample(U, solve(U)), _match_samples, stop, rtol=rtol, min_step=stop / 1000.0,
                       max_step=max_step, hump_floor=stop / 1000.0, starts=(u0, u0 + 1e-6 * stop), near=bracket,
                       growth=lambda U: _growth(solve(U)))
    if res.speed is None:
        return None, None
    if res.speed == 0.0:
        return 0.0, res.upper.state
    return res.speed, solve(res.speed)


def _describe(params: Params, speed, e: _Eigen | None, elements: int, error) -> FECriticalSpeed:
    stop = float(params.analysis.wind_speed.stop)
    if speed is None:
        return FECriticalSpeed("full", None, None, None, None, None, None, stop, False,
                               elements=elements, error_estimate=error)
    lam = e.eigenvalue
    i = int(np.argmax(lam.real))
    osc = (lam.imag > 0) & (e.plane != "u")  # cable modes (not an internal mode of a bracket)
    plane = str(e.plane[i])
    if osc[i]:
        system_mode = int(np.sum(osc & (lam.imag <= lam.imag[i])))
        structural_mode = int(np.sum(osc & (e.plane == plane) & (lam.imag <= lam.imag[i])))
    else:
        system_mode, structural_mode = None, 0
    f = float(lam[i].imag / (2.0 * math.pi))
    rv = float(speed / (f * params.cable.width)) if f > 0 else None
    doubtful = speed == 0.0 or (rv is not None and rv < params.analysis.reduced_velocity_threshold)
    return FECriticalSpeed("full", speed, system_mode, structural_mode, plane, f, rv, stop, bool(doubtful),
                           elements=elements, error_estimate=error)


def default_elements(n_modes: int) -> int:
    """Elements of the coarsest mesh of a mesh study for a band of `n_modes` modes a plane:
    4 (N + 1), four quadratic elements per half-wave of mode N + 1, the first above the band."""
    return 4 * (n_modes + 1)


@single_blas_thread
def critical_wind_speed_fe(params: Params, case: str = "full", elements: int | None = None,
                           n_modes: int | None = None, *, levels: int = 3, rtol: float = 1e-7) -> FECriticalSpeed:
    r"""Critical reference wind speed U_cr(z_e) of the FE model: the smallest U(z_e) > 0 where
    the largest growth rate of the in-band eigenvalues crosses zero (docs/theory.md (26)).

    Parameters
    ----------
    params : Params
        ``cable.structural_damping_ratio`` must be 0 (module docstring).
    case : str
        Only ``'full'``.
    elements : int, optional
        One mesh of this many quadratic elements: its plain value, ``error_estimate`` None.
        Default: a mesh study of `levels` nested meshes from :func:`default_elements`, each
        halving every element, and Richardson extrapolation of the two finest,
        :math:`U_\infty = U_h + (U_h - U_{2h})/(2^4 - 1)` (errors :math:`\propto h^4`),
        ``error_estimate`` :math:`|U_\infty - U_h|` (the discretisation error; the root
        finding adds at most `rtol` :math:`U`).
    n_modes : int, optional
        The band: modes a plane of the modal analysis compared with (:func:`band_edges`);
        default ``params.analysis.n_modes``.
    levels : int
        Meshes of the study, >= 2.
    rtol : float
        Relative tolerance of the root finding (Brent), from 1e-12 to 1e-3.

    Returns
    -------
    FECriticalSpeed
        Mode, plane and frequency at onset are those of the finest mesh.

    Notes
    -----
    The search of one mesh (:func:`gallopkit.onset.search`, without slopes) steps from U = 0
    to the first sign change of the largest growth rate, each step 1.05 times the nearest zero crossing predicted by the secants of the
    rising branches (between stop/1000 and stop/10) and halved while the quadratic through
    a branch's last three growth rates peaks above zero within it, then refines by Brent's
    method. In a
    mesh study each finer mesh first tries a bracket about the previous mesh's speed (1 %,
    then 16 times the last change) and steps from U = 0 when the growth rate does not
    change sign across it.
    """
    _check_case(case)
    _check_params(params)
    n_modes = params.analysis.n_modes if n_modes is None else n_modes
    _check_n_modes(n_modes)
    if not isinstance(levels, int) or isinstance(levels, bool) or levels < 2:
        raise ValueError(f"levels = {levels!r}: allowed is an integer >= 2 (meshes of the study)")
    if not (isinstance(rtol, float) and 1e-12 <= rtol <= 1e-3):
        raise ValueError(f"rtol = {rtol!r}: allowed is a float from 1e-12 to 1e-3")
    if elements is not None:
        model = assemble_fe(params, elements)
        speed, e = _onset(model, params, *_band(model, n_modes), rtol)
        return _describe(params, speed, e, model.elements, None)
    base = max(default_elements(n_modes), cablefe.breakpoints(params).size - 1)  # one element between breakpoints
    speeds: list[float | None] = []
    for level in range(levels):
        model = assemble_fe(params, base, split=2**level)
        near = None
        if level > 0 and speeds[-1]:
            # 16 times the last change (errors ~ h^4), 1% after the coarsest mesh
            width = 1e-2 if level == 1 else max(1e-5, 16.0 * abs(speeds[-1] - speeds[-2]) / speeds[-1])
            near = (speeds[-1], width)
        speed, e = _onset(model, params, *_band(model, n_modes), rtol, near)
        speeds.append(speed)
    if all(s is None for s in speeds):
        return _describe(params, None, None, model.elements, None)
    if any(s is None for s in speeds):
        return _describe(params, speed, e, model.elements, math.inf)
    extrapolated = speeds[-1] + (speeds[-1] - speeds[-2]) / (2**CONVERGENCE_ORDER - 1)
    return _describe(params, extrapolated, e, model.elements, abs(extrapolated - speeds[-1]))


# ---------------------------------------------------------------------------------------
# Convergence of the modal analysis against the FE reference
def _variant(params: Params, structural_damping_ratio: float) -> Params:
    """`params` with ``cable.structural_damping_ratio`` replaced, validated."""
    return with_overrides(params, {"cable.structural_damping_ratio": float(structural_damping_ratio)})


@single_blas_thread
def convergence_study(params: Params, n_modes_list=(2, 4, 6, 8, 10, 15, 20), methods=("asymptotic", "exact"),
                      structural_damping_ratios=(0.0,), case: str = "full") -> xr.Dataset:
    r"""Modal critical wind speed against the number of modes, with the FE reference.

    For each inherent damping ratio, modal method and mode count N the modal critical speed
    is :func:`gallopkit.system.critical_wind_speed` (`case`, N modes a plane); the FE
    reference of N is :func:`critical_wind_speed_fe` (always the ``'full'`` model, mesh
    study and Richardson extrapolation) with the band of N modes a plane, so both see the
    same modes. For a case other than ``'full'`` the relative error therefore also holds
    the case's simplifications. The FE model has no inherent damping (module docstring):
    for a ratio > 0 the FE variables are NaN (or -1, '').

    Parameters
    ----------
    params : Params
    n_modes_list : sequence of int
        Modes a plane N, each >= 1.
    methods : sequence of str
        Modal methods, 'asymptotic' (Eq. 13) and/or 'exact'.
    structural_damping_ratios : sequence of float
        ``cable.structural_damping_ratio`` values [-], each in [0, 1).
    case : str
        Modal case, one of :data:`gallopkit.params.CASES`.

    Returns
    -------
    xarray.Dataset
        dims (structural_damping_ratio, modal_method, n_modes): ``critical_wind_speed``
        [m s-1] (NaN: stable up to ``analysis.wind_speed.stop``), ``critical_mode``,
        ``critical_structural_mode`` (-1: stable), ``critical_plane`` ('' : stable) and
        ``relative_error`` = (modal - FE)/FE [-] (NaN where either is stable or FE is 0 or
        unavailable); dims (structural_damping_ratio, n_modes): ``fe_critical_wind_speed``,
        ``fe_error_estimate`` [m s-1], ``fe_structural_mode``, ``fe_plane``,
        ``fe_elements`` (finest mesh). attrs record the parameters (YAML) and the case.
    """
    n_list = tuple(n_modes_list)
    if not n_list or any(not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 1 for n in n_list):
        raise ValueError(f"n_modes_list = {n_list!r}: allowed is a non-empty sequence of integers >= 1")
    methods = tuple(methods)
    if not methods or any(m not in ("asymptotic", "exact") for m in methods):
        raise ValueError(f"methods = {methods!r}: allowed is a non-empty sequence of 'asymptotic' and 'exact'")
    ratios = tuple(float(r) for r in structural_damping_ratios)
    if not ratios:
        raise ValueError("structural_damping_ratios = (): allowed is a non-empty sequence of ratios in [0, 1)")
    variants = [_variant(params, r) for r in ratios]  # validates each ratio
    shape = (len(ratios), len(methods), len(n_list))
    speed = np.full(shape, np.nan)
    mode = np.full(shape, -1, dtype=np.int32)
    smode = np.full(shape, -1, dtype=np.int32)
    plane = np.full(shape, "", dtype=object)
    fshape = (len(ratios), len(n_list))
    fe_speed = np.full(fshape, np.nan)
    fe_err = np.full(fshape, np.nan)
    fe_smode = np.full(fshape, -1, dtype=np.int32)
    fe_plane = np.full(fshape, "", dtype=object)
    fe_elements = np.full(fshape, -1, dtype=np.int32)
    for a, pv in enumerate(variants):
        for k, n in enumerate(n_list):
            if ratios[a] == 0.0:
                r = critical_wind_speed_fe(pv, "full", n_modes=int(n))
                fe_elements[a, k] = r.elements
                if r.speed is not None:
                    fe_speed[a, k], fe_err[a, k] = r.speed, r.error_estimate
                    fe_smode[a, k], fe_plane[a, k] = r.structural_mode, r.plane
            for j, meth in enumerate(methods):
                cs = critical_wind_speed(pv, case, n_modes=int(n), method=meth)
                if cs.speed is not None:
                    speed[a, j, k], plane[a, j, k] = cs.speed, cs.plane
                    mode[a, j, k], smode[a, j, k] = cs.system_mode, cs.structural_mode
    with np.errstate(invalid="ignore", divide="ignore"):
        ref = np.where(fe_speed > 0.0, fe_speed, np.nan)[:, None, :]
        rel = (speed - ref) / ref
    dims = ("structural_damping_ratio", "modal_method", "n_modes")
    fdims = ("structural_damping_ratio", "n_modes")
    stable = {"flag_values": -1, "flag_meanings": "stable_in_range_or_not_computed"}
    return xr.Dataset(
        {
            "critical_wind_speed": (dims, speed, {"units": "m s-1",
                                                  "long_name": f"modal critical U_cr(z_e), case {case}"}),
            "critical_mode": (dims, mode, {"units": "1", "long_name": "system mode at onset", **stable}),
            "critical_structural_mode": (dims, smode, {"units": "1", "long_name": "dominant structural mode at onset",
                                                       **stable}),
            "critical_plane": (dims, plane.astype(str), {"long_name": "dominant plane at onset"}),
            "relative_error": (dims, rel, {"units": "1", "long_name": "(modal - FE) / FE critical speed"}),
            "fe_critical_wind_speed": (fdims, fe_speed, {
                "units": "m s-1", "long_name": "FE critical U_cr(z_e), Richardson-extrapolated, band of n_modes"}),
            "fe_error_estimate": (fdims, fe_err, {"units": "m s-1",
                                                 "long_name": "|extrapolated - finest mesh| FE critical speed"}),
            "fe_structural_mode": (fdims, fe_smode, {"units": "1", "long_name": "FE structural mode at onset",
                                                     **stable}),
            "fe_plane": (fdims, fe_plane.astype(str), {"long_name": "FE dominant plane at onset"}),
            "fe_elements": (fdims, fe_elements, {"units": "1", "long_name": "quadratic elements of the finest mesh",
                                                 **stable}),
        },
        coords={
            "structural_damping_ratio": ("structural_damping_ratio", np.array(ratios),
                                         {"units": "1", "long_name": "inherent damping ratio, every mode"}),
            "modal_method": ("modal_method", np.array(methods, dtype=str),
                             {"long_name": "modal method (not 'method', which xarray's sel reserves)"}),
            "n_modes": ("n_modes", np.array(n_list, dtype=np.int32), {"long_name": "modes a plane N"}),
        },
        attrs={
            "title": f"gallopkit modal convergence against the FE model: {params.name}",
            "case": case,
            "fe_case": "full",
            "params": params_to_yaml(params),
            "search_limit_m_s": float(params.analysis.wind_speed.stop),
        },
    )
