r"""The galloping eigenproblem (the paper's equations 24-31) and its critical wind speed.

With the retained modal coordinates P (docs/theory.md (23)-(26), paper Eqs. 24-30), Eq. (24) becomes
:math:`\dot P = S P` with

.. math:: S(U_e) = \Lambda - G^{-1}\Phi_a\Lambda, \qquad
          \Phi_a[(\alpha,k),(\beta,j)] = \tfrac12\rho\int_0^L U b\, C_{\alpha\beta}\,
          \varphi_{\alpha k}\varphi_{\beta j}\,dz \quad\text{(Eq. 30)} .

Derivation (checked): the modal force of coordinate k is :math:`f_k = \int\varphi_k f\,dz`
(Eq. A.14) and the aerodynamic force is :math:`f = -\tfrac12\rho U b\,C_{a0}\dot q` with
:math:`\dot q = \sum_j \lambda_j\varphi_j p_j` (Eq. A.15), so
:math:`g_k(\dot p_k - \lambda_k p_k) = -\sum_j \Phi_{a,kj}\lambda_j p_j`. A conjugate
coordinate carries :math:`\bar\varphi, \bar\lambda, \bar g` and enters :math:`\Phi_a` with
the plain (unconjugated) product of shapes. With :math:`U(z) = U_e\chi(z)` (Eq. 31),
:math:`\Phi_a = U_e\hat\Phi` is assembled once per case and
:math:`S = \Lambda + U_e A`, :math:`A = -G^{-1}\hat\Phi\Lambda`.
"""
from __future__ import annotations

import copy
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from gallopkit._blas import single_blas_thread
from gallopkit._memo import recall, remember
from gallopkit.aerodynamics.model import Aerodynamics, aerodynamic_model
from gallopkit.cable.basis import ModalBasis
from gallopkit.parameters.schema import Params

__all__ = ["GallopingSystem", "assemble", "assemble_system", "StudySystems", "study_systems", "CASE_NAMES"]

#: The paper's names of the cases (docs/theory.md, the cases table).
CASE_NAMES = {
    "1.i": "xy coupled (with damper)",
    "1.ii": "y uncoupled (with damper)",
    "1.i.r": "xy coupled (phi_y real)",
    "1.ii.r": "y uncoupled (phi_y real)",
    "2.i": "modal and plane coupling (w/o damper)",
    "2.ii": "xy coupled (w/o damper), no modal coupling",
    "2.iii": "y uncoupled (w/o damper)",
    "full": "every coordinate kept (beyond the paper)",
}


@dataclass
class GallopingSystem:
    r"""The assembled system of one case: :math:`S(U_e) = \Lambda + U_e A` (module docstring).

    Attributes
    ----------
    case : str
    coords : ModalBasis
        The retained coordinates (labels plane, n, conjugate; eigenvalues).
    Lambda : complex ndarray, shape (n,)
        Diagonal of :math:`\Lambda` [1/s].
    A : complex ndarray, shape (n, n)
        :math:`-G^{-1}\hat\Phi\Lambda` [1/m] (per unit reference wind speed) in the velocity
        form of Eq. (26); zero in the derivative form.
    Phi_hat : complex ndarray, shape (n, n)
        :math:`\hat\Phi = \Phi_a/U_e` [kg/m].
    B : complex ndarray, shape (n, n), or None
        :math:`G^{-1}\hat\Phi` [1/m] in the derivative form (case ``full`` with exact modes),
        where the modal velocity is the time derivative of the truncated displacement
        expansion and :math:`S = (I + U_e B)^{-1}\Lambda` (docs: theory, truncation of the
        modal velocity); None in the velocity form.
    J : complex ndarray, shape (n, n), or None
        The modal state matrix when a basis carries a near-defective pair (2x2 blocks, see
        :meth:`gallopkit.cable.planemodes.Modes.state_matrix`), standing for diag(Lambda); G is then
        the Gram matrix with the same blocks. None otherwise.
    """

    case: str
    coords: ModalBasis
    Lambda: np.ndarray
    A: np.ndarray
    Phi_hat: np.ndarray
    shape_norms: np.ndarray = field(default=None, repr=False)  # int |phi_k|^2 dz per coordinate [m]
    B: np.ndarray | None = field(default=None, repr=False)  # G^-1 Phi_hat [1/(m/s)] (derivative form)
    J: np.ndarray | None = field(default=None, repr=False)  # state matrix with pair blocks (else diag Lambda)
    phi_at: object = field(default=None, repr=False)  # U -> Phi_a(U), a damping not linear in U (else None)
    gram: np.ndarray | None = field(default=None, repr=False)  # G (for phi_at)
    derivative_form: bool = field(default=False, repr=False)  # (for phi_at)
    search_from: float = 0.0  # lowest speed the aerodynamic model covers [m/s] (0: linear)

    @property
    def size(self) -> int:
        return self.Lambda.size

    @property
    def form(self) -> str:
        """'velocity' (Eq. 26: S = Lambda + U A) or 'derivative' (S = (I + U B)^-1 Lambda)."""
        if self.phi_at is not None:
            return "derivative" if self.derivative_form else "velocity"
        return "velocity" if self.B is None else "derivative"

    @property
    def linear(self) -> bool:
        """S(U) is linear in U (Phi_a = U Phi_hat); else it is rebuilt at each speed from
        the cached shapes (a Reynolds-dependent table, docs/theory.md (W6))."""
        return self.phi_at is None

    def _nonlinear(self, U: float) -> np.ndarray:
        J0 = np.diag(self.Lambda).astype(complex) if self.J is None else self.J
        Phi = self.phi_at(float(U))
        GinvPhi = Phi / np.diag(self.gram)[:, None] if self.J is None else np.linalg.solve(self.gram, Phi)
        if self.derivative_form:
            return np.linalg.solve(np.eye(self.size) + GinvPhi, J0)
        return J0 - GinvPhi @ J0

    @property
    def first_order(self) -> np.ndarray:
        """dS/dU at U = 0 [1/m]: A - B J (both forms give -G^-1 Phi_hat J there); for a
        damping not linear in U, the one-sided difference at the lowest covered speed."""
        if self.phi_at is not None:
            u0 = self.search_from
            h = 1e-6 * max(u0, 1.0)
            return (self._nonlinear(u0 + h) - self._nonlinear(u0)) / h
        if self.B is None:
            return self.A
        return self.A - (self.B @ self.J if self.J is not None else self.B * self.Lambda[None, :])

    def matrix(self, wind_speed) -> np.ndarray:
        r"""S at reference wind speed(s) U_e [m/s]: shape (n, n), or (len(U), n, n) for an array.

        :math:`S = (I + U_e B)^{-1}(J + U_e A)`, J = diag(Lambda) but for the blocks of
        near-defective pairs; B is absent in the velocity form.
        """
        U = np.asarray(wind_speed, dtype=float)
        if self.phi_at is not None:
            if U.ndim == 0:
                return self._nonlinear(float(U))
            return np.stack([self._nonlinear(u) for u in U.ravel()]).reshape(U.shape + (self.size, self.size))
        S = U[..., None, None] * self.A
        idx = np.arange(self.size)
        if self.J is None:
            S[..., idx, idx] += self.Lambda
        else:
            S = S + self.J
        if self.B is None or not U.any():
            return S
        Mx = U[..., None, None] * self.B
        Mx[..., idx, idx] += 1.0
        return np.linalg.solve(Mx, S)

    def slopes(self, wind_speed: float, lam: np.ndarray, V: np.ndarray) -> np.ndarray:
        """First-order sensitivities d(lambda_i)/dU of the eigenpairs (lam, V) of S(U) [1/m]."""
        if self.phi_at is not None:  # central differences of S (rebuilt at each speed)
            U = float(wind_speed)
            h = 1e-6 * max(U, 1.0)
            lo = max(U - h, self.search_from)
            dS = (self._nonlinear(U + h) - self._nonlinear(lo)) / (U + h - lo)
            return np.einsum("ij,ji->i", np.linalg.solve(V, dS), V)
        memo = getattr(self, "_real_at", None)  # (U, V, diagonal) of the real-form solve (H6a)
        if memo is not None and memo[1] is V and memo[0] == float(wind_speed) and memo[2] is not None:
            # V = T W: the diagonal of W^-1 X W in the real coordinates, X = T^H (I + U B)^-1 B T
            # (derivative form) or T^H A T (velocity form), computed with the eigenvalue solve
            return memo[2].copy() if self.B is None else -lam * memo[2]
        if self.B is None:  # d(lambda_i)/dU = (V^-1 A V)_ii
            return np.einsum("ij,ji->i", np.linalg.solve(V, self.A), V)
        # derivative form (A = 0): S v = mu v <=> J v = mu (I + U B) v, so with the left
        # eigenvectors V^-1, d(mu_i)/dU = -mu_i (V^-1 (I + U B)^-1 B V)_ii
        Mx = float(wind_speed) * self.B
        Mx[np.diag_indices(self.size)] += 1.0
        X = np.linalg.solve(Mx, self.B @ V)
        return -lam * np.diagonal(np.linalg.solve(V, X))

    def derivative(self, wind_speed: float) -> tuple[np.ndarray, np.ndarray]:
        r"""S(U) and dS/dU [1/s, 1/m] at one speed (docs/theory.md (H2)).

        Velocity form: dS/dU = A. Derivative form, :math:`S = (I + UB)^{-1}J`:
        :math:`dS/dU = -(I + UB)^{-1} B S`. A damping not linear in U: central differences
        of S, as :meth:`slopes`.
        """
        U = float(wind_speed)
        if self.phi_at is not None:
            h = 1e-6 * max(U, 1.0)
            lo = max(U - h, self.search_from)
            return self._nonlinear(U), (self._nonlinear(U + h) - self._nonlinear(lo)) / (U + h - lo)
        if self.B is None:
            return self.matrix(U), self.A
        n = self.size
        Mx = U * self.B
        Mx[np.diag_indices(n)] += 1.0
        J0 = self.J if self.J is not None else np.diag(self.Lambda).astype(complex)
        X = np.linalg.solve(Mx, np.hstack([J0 + U * self.A, self.B]))  # one factorisation: S, (I + UB)^-1 B
        S = X[:, :n]
        return S, -X[:, n:] @ S

    def eigvals(self, wind_speed) -> np.ndarray:
        """System eigenvalues [1/s] at U_e (batched over an array of speeds)."""
        return np.linalg.eigvals(self.matrix(wind_speed))

    def max_growth_rate(self, wind_speed: float) -> float:
        """max Re(eig S(U_e)) [1/s]."""
        return float(self.eigvals(float(wind_speed)).real.max())

    def participation(self, vectors) -> np.ndarray:
        r"""Modal participation of each coordinate in eigenvectors (columns), rows summing to 1.

        Weight :math:`|v_k|^2 \int|\varphi_k|^2 dz` (the coordinate's share of the
        displacement norm, cross terms neglected). Shape (..., n_coordinates, n_eig).
        """
        w = self._shape_norms()
        p = np.abs(vectors) ** 2 * w[:, None]
        return p / p.sum(axis=-2, keepdims=True)

    def _shape_norms(self):
        return self.shape_norms


def _aero_weights(aero: Aerodynamics, z: np.ndarray, wq: np.ndarray, wind_speed: float | None = None
                  ) -> np.ndarray:
    r"""Quadrature weights of Eq. (30) per unit U_e: :math:`\tfrac12\rho\chi(z) b(z) C_{a0}(z) w`, shape (nz, 2, 2)
    (:meth:`gallopkit.aerodynamics.model.AerodynamicModel.damping_density`, with the wind's geometry)."""
    f = aero.flow(z, wind_speed)
    return 0.5 * aero.air_density * (f["profile"] * f["width"] * wq)[:, None, None] * f["C"]


def assemble(params: Params, case: str, n_modes: int | None = None, method: str | None = None,
             basis: ModalBasis | None = None, split: int = 1) -> GallopingSystem:
    """Assemble the system matrices of `case` (Eqs. 24-30) for a study: the adapter that turns
    the parameters into the modal basis and the aerodynamic model (:func:`study_systems`),
    then :func:`assemble_system`.

    Parameters
    ----------
    params : Params
    case : str
        One of :data:`gallopkit.parameters.schema.CASES`.
    n_modes, method : optional
        Override ``params.analysis.n_modes`` and ``modal_method``.
    basis : ModalBasis, optional
        The retained coordinates; by default :func:`gallopkit.structure.bases.case_basis`. The
        system reads nothing else of the structure (no damper position, plane or law).
    split : int
        FE modes (``modal_method: fe``): every element of their mesh split into this many
        (2: the finer mesh of the error estimate of :func:`critical_wind_speed`).
    """
    n_modes = params.analysis.n_modes if n_modes is None else n_modes
    if basis is not None:  # the coordinates handed in, as they are (`split` is for a basis built here)
        ws = params.analysis.wind_speed
        return assemble_system(case, basis, aerodynamic_model(params), (ws.start, ws.stop))
    return study_systems(params, case, method).system(n_modes, split)


@dataclass(frozen=True)
class StudySystems:
    """The records a study becomes for the systems of one case, built once
    (:func:`study_systems`): the galloping system of any number of modes a plane is then
    :meth:`system`, with no parameter read again (the buffer modes of
    :func:`gallopkit.galloping.critical.critical_wind_speed` ask for several)."""

    case: str
    method: str
    aero: Aerodynamics
    search_range: tuple[float, float]
    cable: object = None  #: gallopkit.structure.model.CableModel (None when `basis_of` gives every basis)
    devices: tuple = ()
    across: str = "y"
    basis_of: Callable[[int], ModalBasis] | None = None

    def system(self, n_modes: int, split: int = 1) -> GallopingSystem:
        """The galloping system of `n_modes` modes a plane (FE modes: elements split in `split`)."""
        if self.basis_of is not None and (split == 1 or self.cable is None):
            basis = self.basis_of(n_modes)  # (no cable record: the bases handed in are all there is)
        else:
            from gallopkit.structure.bases import basis_for

            basis = basis_for(self.case, self.cable, self.devices, self.across, n_modes, self.method, split)
        return assemble_system(self.case, basis, self.aero, self.search_range)


def study_systems(params: Params, case: str, method: str | None = None,
                  basis_of: Callable[[int], ModalBasis] | None = None) -> StudySystems:
    """The adapter from a study to :class:`StudySystems`: the aerodynamic model first (it
    checks the wind profile on the cable), then the case's cable, devices and across-wind
    plane (:func:`gallopkit.structure.bases.case_inputs`), unless `basis_of` (modes a plane ->
    :class:`~gallopkit.cable.basis.ModalBasis`) hands the bases in."""
    from gallopkit.structure.bases import case_inputs

    method = params.analysis.modal_method if method is None else method
    aero = aerodynamic_model(params)
    ws = params.analysis.wind_speed
    if basis_of is not None and method != "fe":  # (FE modes: the split mesh of the estimate needs them)
        return StudySystems(case, method, aero, (ws.start, ws.stop), basis_of=basis_of)
    cable, devs, across = case_inputs(params, case, method)
    return StudySystems(case, method, aero, (ws.start, ws.stop), cable, devs, across, basis_of)


#: The cases whose projection drops entries (plane or modal coupling neglected, :func:`assemble_system`).
_DROPPED_PLANES = ("1.ii", "1.ii.r", "2.iii")
_DROPPED_MODES = ("2.ii", "2.iii")


class _Projection:
    """What no wind changes of one basis on one quadrature (its nodes split at the aerodynamic
    stations): the shapes, the Gram matrix, the shape norms and, where the basis is closed
    under conjugation, its real coordinates (docs/theory.md (H6b)): T, the real shapes
    R = psi T, the real T^T G T (inverted) and T^H J T. Built once for all the yaws of a basis."""

    __slots__ = ("z", "wq", "shapes", "gram", "norms", "flat", "T", "R", "Ginv_r", "J_r", "_cols", "_moments",
                 "__weakref__")

    def __init__(self, co: ModalBasis, stations):
        self.z, self.wq = co.quadrature(stations)
        self.shapes, self.gram = co.evaluate(self.z, self.wq)
        self.norms = np.einsum("z,zak->k", self.wq, np.abs(self.shapes) ** 2)
        self.norms.flags.writeable = False  # shared by the systems of the basis
        self.flat = self.shapes.reshape(-1, co.size)  # (nz * 2, n): the planes' components of each point
        self.T = self.R = self.Ginv_r = self.J_r = None
        self._moments: dict = {}
        self._real(co)

    def moments(self, density: np.ndarray) -> np.ndarray:
        r""":math:`M_{ab} = R_a^T \operatorname{diag}(d) R_b` of the real shapes' planes a, b for the
        quadrature weights d (docs/theory.md (H6d)), shape (2, 2, n, n); kept for the last two d
        (a bridge stay's yaws share one). Always this way for constant coefficients, so that a
        system's numbers do not depend on which systems were assembled before it."""
        return recall(self._moments, density.tobytes(), lambda: self._moments_of(density), 2)

    def _moments_of(self, density: np.ndarray) -> np.ndarray:
        R3 = self.R.reshape(-1, 2, self.R.shape[1])
        DR = R3 * density[:, None, None]
        m00, m01, m11 = R3[:, 0].T @ DR[:, 0], R3[:, 0].T @ DR[:, 1], R3[:, 1].T @ DR[:, 1]
        M = np.stack([np.stack([m00, m01]), np.stack([m01.T, m11])])  # M_10 = M_01^T
        M.flags.writeable = False
        return M

    def _real(self, co: ModalBasis):
        from gallopkit.galloping.batch import CONJUGATE_RTOL, conjugate_permutation, pairing_columns, pairing_transform

        if co.size == 0:
            return
        p = conjugate_permutation(co, co.eigenvalue)
        if p is None:
            return
        # a coordinate that is its own conjugate: its shape is real times the phase of its largest sample
        phase = np.ones(p.size, complex)
        for k in np.flatnonzero(p == np.arange(p.size)):
            col = self.flat[:, k]
            big = col[int(np.argmax(np.abs(col)))]
            phase[k] = big / abs(big) if big != 0 else 1.0
        T = pairing_transform(p, phase)
        R = self.flat @ T
        scale = np.abs(self.flat).max(axis=0)
        G = T.T @ self.gram @ T
        J = co.state()
        Jr = T.conj().T @ (np.diag(co.eigenvalue) if J is None else J) @ T
        if ((np.abs(R.imag) > CONJUGATE_RTOL * scale[None, :]).any()
                or np.abs(G.imag).max() > CONJUGATE_RTOL * np.abs(G).max()
                or np.abs(Jr.imag).max() > CONJUGATE_RTOL * np.abs(Jr).max()):
            return  # not closed under conjugation to rounding: the complex assembly
        self.T, self.R = T, np.ascontiguousarray(R.real)
        self.Ginv_r, self.J_r = np.linalg.inv(G.real), np.ascontiguousarray(Jr.real)
        # T's columns by kind (pairs k < j with columns c, c + 1; the coordinates that are their
        # own conjugates with their column) and those coordinates' phases
        cols = pairing_columns(p)
        self._cols = (*cols, phase[cols[3]])

    def complex(self, X: np.ndarray) -> np.ndarray:
        """T X T^H of a real X, by T's columns (two nonzeros at most) rather than two products."""
        ks, js, cs, ko, co, do = self._cols
        r = np.sqrt(0.5)
        Y = np.empty(X.shape, complex)  # T X
        a, b = X[cs], 1j * X[cs + 1]
        Y[ks], Y[js], Y[ko] = r * (a + b), r * (a - b), np.conj(do)[:, None] * X[co]
        Z = np.empty(X.shape, complex)  # (T X) T^H
        a, b = Y[:, cs], 1j * Y[:, cs + 1]
        Z[:, ks], Z[:, js], Z[:, ko] = r * (a - b), r * (a + b), Y[:, co] * do[None, :]
        return Z


#: The projections of the bases lately assembled, by (id of the basis, stations): entries hold
#: a weak reference to their basis, so that a new basis at a reused id is not taken for it.
_PROJECTIONS: dict = {}
_PROJECTIONS_KEPT = 16


def _projection(co: ModalBasis, stations) -> _Projection:
    key = (id(co), np.asarray(stations, float).tobytes())
    hit = _PROJECTIONS.get(key)
    if hit is not None and hit[0]() is co:
        return hit[1]
    proj = _Projection(co, stations)
    remember(_PROJECTIONS, key, (weakref.ref(co), proj), _PROJECTIONS_KEPT)
    return proj


@single_blas_thread
def assemble_system(case: str, basis: ModalBasis, aero: Aerodynamics,
                    search_range: tuple[float, float]) -> GallopingSystem:
    """Assemble the system matrices of `case` (Eqs. 24-30) once; S(U) is then linear in U
    (for a Reynolds-dependent table, S(U) is rebuilt at each speed).

    Parameters
    ----------
    case : str
    basis : ModalBasis
        The retained coordinates (left as they are; what no wind changes of them is kept for
        the next system of the same basis, e.g. a bridge stay's other yaws).
    aero : gallopkit.aerodynamics.model.Aerodynamics
        The wind and the coefficients along the cable (an :class:`~gallopkit.aerodynamics.model.AerodynamicModel`).
    search_range : (float, float)
        ``analysis.wind_speed`` start and stop [m/s]: a Reynolds-dependent table must cover
        the Reynolds numbers over it (docs/theory.md (W6)).
    """
    # one quadrature fine enough for every frame, split at every kink and table station;
    # each frame's shapes are evaluated on it once and give G (Eq. A.8/D5), Phi_a (Eq. 30), norms
    pr = _projection(basis, aero.stations)
    z, wq, shapes, gram, norms, flat = pr.z, pr.wq, pr.shapes, pr.gram, pr.norms, pr.flat
    # the system's own copy of the basis carries the modal constants g of this quadrature; the
    # basis given is left as it was (a bridge reuses one basis across its yaws)
    co = copy.copy(basis)
    co.g = np.diag(gram).copy()
    pidx = np.where(co.plane == "x", 0, 1)

    def project(W):
        # Phi_kl = sum over z, a, b of psi_ak(z) W_ab(z) psi_bl(z): one product
        Phi = flat.T @ np.einsum("zab,zbk->zak", W, shapes).reshape(-1, co.size)
        if case in _DROPPED_PLANES:
            Phi[pidx[:, None] != pidx[None, :]] = 0.0  # plane coupling neglected (one plane anyway)
        if case in _DROPPED_MODES:
            Phi[co.pair[:, None] != co.pair[None, :]] = 0.0  # modal coupling neglected: pairs k separately
        return Phi

    Lam = co.eigenvalue
    J = co.state()
    if not aero.is_linear:  # a Reynolds-dependent table: Phi_a(U) rebuilt at each speed
        u_lo = aero.search_start(z, *search_range)

        def phi_at(U):
            if U == 0.0:
                return np.zeros((co.size, co.size), complex)
            return float(U) * project(_aero_weights(aero, z, wq, U))

        zero = np.zeros((co.size, co.size), complex)
        return GallopingSystem(case, co, Lam, zero, zero, norms, None, J, phi_at=phi_at, gram=gram,
                               derivative_form=bool(co.complete), search_from=u_lo)
    from gallopkit.galloping import batch

    real = batch.REAL_FORM and pr.T is not None and case not in _DROPPED_PLANES + _DROPPED_MODES
    separable = getattr(aero, "separable", None) if real else None
    parts = None if separable is None else separable(z)
    M = None if parts is None else pr.moments(0.5 * aero.air_density * parts[0] * wq)
    if M is not None:  # (H6d): R^T Q R from the basis's moments of the wind's profile
        _, factor, C = parts
        return _real_system(case, co, Lam, J, pr, pr.Ginv_r @ (factor * np.einsum("ab,abkl->kl", C, M)), norms)
    W = _aero_weights(aero, z, wq)
    if real and W.dtype.kind == "f":
        n = co.size
        WR = (W @ pr.R.reshape(-1, 2, n)).reshape(-1, n)
        return _real_system(case, co, Lam, J, pr, pr.Ginv_r @ (pr.R.T @ WR), norms)
    Phi = project(W)
    # G^-1 Phi_hat; with a near-defective pair G and J have 2x2 blocks (docs: theory)
    GinvPhi = Phi / co.g[:, None] if J is None else np.linalg.solve(gram, Phi)
    if co.complete:
        # every coordinate of a complete exact basis: the derivative form (docs: theory,
        # truncation of the modal velocity) keeps the quasi-static share of the modes left out
        return GallopingSystem(case, co, Lam, np.zeros_like(Phi), Phi, norms, GinvPhi, J)
    A = -(GinvPhi * Lam[None, :] if J is None else GinvPhi @ J)
    return GallopingSystem(case, co, Lam, A, Phi, norms, None, J)


def _real_system(case, co, Lam, J, pr: _Projection, B_r, norms) -> GallopingSystem:
    r"""The system of a basis closed under conjugation, assembled in its real coordinates
    (docs/theory.md (H6b)) from :math:`B_r = (T^T G T)^{-1} R^T Q R = T^H G^{-1}\hat\Phi T`, the
    real shapes R = psi T (:math:`R^T Q R` by (H6d) for constant coefficients); the complex
    :math:`G^{-1}\hat\Phi = T B_r T^H` follows (T unitary), :math:`\hat\Phi` from it by G, and the
    system carries its real form (H6a) from the start."""
    from gallopkit.galloping.batch import RealForm

    GinvPhi = pr.complex(B_r)  # B_r = (T^T G T)^-1 T^T Phi_hat T = T^H G^-1 Phi_hat T
    Phi = co.g[:, None] * GinvPhi if J is None else pr.gram @ GinvPhi
    T = pr.T
    if co.complete:  # the derivative form, as in assemble_system
        sysm = GallopingSystem(case, co, Lam, np.zeros_like(Phi), Phi, norms, GinvPhi, J)
        sysm._real_form = RealForm(T, pr.J_r, None, B_r)
        return sysm
    A = -(GinvPhi * Lam[None, :] if J is None else GinvPhi @ J)
    sysm = GallopingSystem(case, co, Lam, A, Phi, norms, None, J)
    sysm._real_form = RealForm(T, pr.J_r, -B_r @ pr.J_r, None)
    return sysm
