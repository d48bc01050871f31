r"""The galloping eigenproblem (Eqs. 24-31) and its critical wind speed.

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

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from . import aero, wind
from ._blas import single_blas_thread
from .basis import ModalBasis
from .modes import quadrature
from .params import ParameterError, Params
from .windgeometry import geometry

__all__ = ["GallopingSystem", "assemble", "CriticalSpeed", "critical_wind_speed", "UnstableAtStart",
           "reynolds_search_start",
           "across_wind_plane", "CASE_NAMES"]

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


def across_wind_plane(angle_deg: float) -> str:
    """The principal plane nearer to across-wind: 'y' for wind along x, 'x' for wind along y."""
    b = math.radians(angle_deg)
    return "y" if abs(math.cos(b)) >= abs(math.sin(b)) - 1e-12 else "x"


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
        :meth:`gallopkit.modes.Modes.state_matrix`), standing for diag(Lambda); G is then
        the Gram matrix with the same blocks. None otherwise.
    """

    case: str
    coords: ModalBasis
    Lambda: np.ndarray
    A: np.ndarray
    Phi_hat: np.ndarray
    params: Params = field(repr=False)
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


def _table_stations(params: Params) -> list[float]:
    """z/L of an along-cable coefficient table: the interpolated coefficients kink there."""
    rows = params.aerodynamics.along_cable
    return [] if rows is None else [r.z_over_L for r in rows]


class UnstableAtStart(ParameterError):
    """The cable is already unstable at the lowest speed a Reynolds-dependent coefficient table
    lets the search start from (``analysis.wind_speed.start``): no critical speed is given.
    ``speed`` is that start [m/s]. Callers that sweep (a wind rose, a study) record it as a flag."""

    def __init__(self, speed: float, prefix: str = ""):
        self.speed = float(speed)
        super().__init__(
            f"{prefix}the cable is already unstable at U(z_e) = {speed:g} m/s, the lowest speed searched "
            "(analysis.wind_speed.start, where the coefficient table's Reynolds numbers begin); lower the start "
            "with a table that reaches lower Reynolds numbers")


def reynolds_search_start(params: Params, z: np.ndarray) -> float:
    """The lowest reference speed the search of a Reynolds-dependent table starts from:
    ``analysis.wind_speed.start`` (> 0), with the table covering every Reynolds number over
    the cable from it to ``stop`` (docs/theory.md (W6)); else a ParameterError naming both."""
    ws = params.analysis.wind_speed
    if not ws.start > 0.0:
        raise ParameterError(
            "analysis.wind_speed.start = 0: a Reynolds-dependent coefficient table needs a start > 0 (at rest the "
            "Reynolds number is 0, outside any table); the critical speed is searched from start to stop")
    lo, hi = aero.reynolds_range(params, z, [ws.start, ws.stop])
    t = aero.coefficient_table(params)
    if lo < t.re_range[0] * (1 - 1e-12) or hi > t.re_range[1] * (1 + 1e-12):
        raise ParameterError(
            f"aerodynamics.table covers reynolds {t.re_range[0]:.4g} to {t.re_range[1]:.4g}, but the wind speeds "
            f"{ws.start:g} to {ws.stop:g} m/s (analysis.wind_speed) give {lo:.4g} to {hi:.4g} over the cable; "
            "nothing is extrapolated: narrow analysis.wind_speed or extend the table")
    return float(ws.start)


def _aero_weights(params: Params, z: np.ndarray, wq: np.ndarray, wind_speed: float | None = None) -> np.ndarray:
    r"""Quadrature weights of Eq. (30) per unit U_e: :math:`\tfrac12\rho\chi(z) b(z) C_{a0}(z) w`, shape (nz, 2, 2)
    (:func:`gallopkit.aero.damping_density`, with the wind's geometry)."""
    f = aero.flow_along(params, z, wind_speed)
    return 0.5 * params.wind.air_density * (f["profile"] * f["width"] * wq)[:, None, None] * f["C"]


@single_blas_thread
def assemble(params: Params, case: str, n_modes: int | None = None, method: str | None = None,
             basis: ModalBasis | None = None, split: int = 1) -> GallopingSystem:
    """Assemble the system matrices of `case` (Eqs. 24-30) once; S(U) is then linear in U.

    Parameters
    ----------
    params : Params
    case : str
        One of :data:`gallopkit.params.CASES`.
    n_modes, method : optional
        Override ``params.analysis.n_modes`` and ``modal_method``.
    basis : ModalBasis, optional
        The retained coordinates; by default :func:`gallopkit.structure.case_basis`. The
        system reads nothing else of the structure (no damper position, plane or law).
    split : int
        FE modes (``modal_method: fe``): every element of their mesh split into this many
        (2: the finer mesh of the error estimate of :func:`critical_wind_speed`).
    """
    from .structure import case_basis

    n_modes = params.analysis.n_modes if n_modes is None else n_modes
    method = params.analysis.modal_method if method is None else method
    wind.check_profile(params)
    co = case_basis(params, case, n_modes, method, split) if basis is None else basis
    # one quadrature fine enough for every frame, split at every kink and table station;
    # each frame's shapes are evaluated on it once and give G (Eq. A.8/D5), Phi_a (Eq. 30), norms
    z, wq = co.quadrature(_table_stations(params))
    shapes, gram = co.evaluate(z, wq)
    co.g = np.diag(gram).copy()
    norms = np.einsum("z,zak->k", wq, np.abs(shapes) ** 2)
    pidx = np.where(co.plane == "x", 0, 1)

    flat = shapes.reshape(-1, co.size)  # (nz * 2, n): the planes' components of each point

    def project(W):
        # Phi_kl = sum over z, a, b of psi_ak(z) W_ab(z) psi_bl(z): one product
        Phi = flat.T @ np.einsum("zab,zbk->zak", W, shapes).reshape(-1, co.size)
        if case in ("1.ii", "1.ii.r", "2.iii"):
            Phi[pidx[:, None] != pidx[None, :]] = 0.0  # plane coupling neglected (one plane anyway)
        if case in ("2.ii", "2.iii"):
            Phi[co.pair[:, None] != co.pair[None, :]] = 0.0  # modal coupling neglected: pairs k separately
        return Phi

    Lam = co.eigenvalue
    J = co.state()
    if not aero.is_linear(params):  # a Reynolds-dependent table: Phi_a(U) rebuilt at each speed
        u_lo = reynolds_search_start(params, z)

        def phi_at(U):
            if U == 0.0:
                return np.zeros((co.size, co.size), complex)
            return float(U) * project(_aero_weights(params, z, wq, U))

        zero = np.zeros((co.size, co.size), complex)
        return GallopingSystem(case, co, Lam, zero, zero, params, norms, None, J, phi_at=phi_at, gram=gram,
                               derivative_form=bool(co.complete), search_from=u_lo)
    W = _aero_weights(params, z, wq)
    Phi = project(W)
    # G^-1 Phi_hat; with a near-defective pair G and J have 2x2 blocks (docs: theory)
    GinvPhi = Phi / co.g[:, None] if J is None else np.linalg.solve(gram, Phi)
    if co.complete:
        # every coordinate of a complete exact basis: the derivative form (docs: theory,
        # truncation of the modal velocity) keeps the quasi-static share of the modes left out
        return GallopingSystem(case, co, Lam, np.zeros_like(Phi), Phi, params, norms, GinvPhi, J)
    A = -(GinvPhi * Lam[None, :] if J is None else GinvPhi @ J)
    return GallopingSystem(case, co, Lam, A, Phi, params, norms, None, J)


# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CriticalSpeed:
    """Onset of galloping of one case.

    Attributes
    ----------
    case : str
    speed : float or None
        Critical U(z_e) [m/s]; None when nothing goes unstable up to `searched_up_to`;
        0 when a mode is undamped at zero wind and gallops at any wind.
    system_mode : int or None
        System mode number (frequency order at zero wind, as in the eigenvalue dataset).
    structural_mode : int or None
        n of the dominant structural mode of that system mode.
    plane : str or None
        Dominant plane ('x' or 'y').
    frequency : float or None
        Damped frequency at onset [Hz].
    reduced_velocity : float or None
        U(z_e)/(f b) at onset; quasi-steady theory is doubtful below the threshold.
    searched_up_to : float
        Upper end of the search [m/s].
    quasi_steady_doubtful : bool
        reduced_velocity below ``analysis.reduced_velocity_threshold``.
    evaluations : int
        Full eigenvalue solves (eig or eigvals of S) the search made.
    truncation_doubtful : bool
        The mode that gallops is one of the top two of its plane's band: it couples to
        modes the expansion leaves out, and its speed can be far from the full-order answer
        (README, limits); rerun with more modes or with the FE solver.
    elements : int or None
        FE modes: the elements of their mesh; None for the other modal methods.
    error_estimate : float or None
        FE modes: the mesh's error estimate :math:`|U_{h/2} - U_h|` [m/s] from the same
        search on the mesh with every element halved (docs/theory.md (F5); ``inf`` when the
        two meshes disagree on whether the cable gallops in the range); None otherwise.
    newton_solves : int
        Bordered linear solves of the Hopf Newton (docs/theory.md (H2)); 0 for the march.
    """

    case: str
    speed: float | None
    system_mode: int | None
    structural_mode: int | None
    plane: str | None
    frequency: float | None
    reduced_velocity: float | None
    searched_up_to: float
    quasi_steady_doubtful: bool = False
    evaluations: int = 0
    truncation_doubtful: bool = False
    elements: int | None = field(default=None, kw_only=True)
    error_estimate: float | None = field(default=None, kw_only=True)
    newton_solves: int = field(default=0, kw_only=True)

    def as_dict(self) -> dict:
        """The onset as a JSON-ready dict; with FE modes also ``elements`` and ``error_estimate``."""
        extra = {} if self.elements is None else {"elements": self.elements, "error_estimate": self.error_estimate}
        return {**self._fields(), **extra}

    def _fields(self) -> dict:
        return {
            "critical_wind_speed": self.speed,
            "mode": self.system_mode,
            "structural_mode": self.structural_mode,
            "plane": self.plane,
            "frequency": self.frequency,
            "reduced_velocity": self.reduced_velocity,
            "quasi_steady_doubtful": self.quasi_steady_doubtful,
            "truncation_doubtful": self.truncation_doubtful,
            "searched_up_to": self.searched_up_to,
        }


def zero_wind_order(eigenvalue: np.ndarray) -> np.ndarray:
    """System-mode numbering at zero wind: positive frequencies ascending, then negative ones
    by |frequency|, then non-oscillatory modes; ties by damping. Returns the permutation."""
    f = eigenvalue.imag
    group = np.where(f > 0, 0, np.where(f < 0, 1, 2))
    return np.lexsort((-eigenvalue.real, np.round(np.abs(f), 12), group))


def _eig_with_slopes(system: GallopingSystem, U: float):
    S = system.matrix(U)
    lam, V = np.linalg.eig(S)
    return lam, V, system.slopes(U, lam, V)


def zero_wind_match(system: GallopingSystem, lam: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Permutation p with lam[p][i] the zero-wind eigenvalue of coordinate i (system.Lambda).

    S(0) is diagonal but for the 2x2 blocks of near-defective pairs, whose two eigenvectors
    both lean on the pair's first coordinate: match by eigenvalue, ties (equal eigenvalues of
    the two planes) by eigenvector weight.
    """
    from scipy.optimize import linear_sum_assignment

    if system.J is None:
        return np.arange(system.size)
    scale = np.abs(system.Lambda).max()
    weight = np.abs(V) / np.linalg.norm(V, axis=0)
    cost = 1e6 * np.abs(system.Lambda[:, None] - lam[None, :]) / scale + (1.0 - weight)
    _, cols = linear_sum_assignment(cost)
    return cols


def _track(V_prev: np.ndarray, V_new: np.ndarray) -> np.ndarray:
    """Permutation p so that column p[i] of V_new continues column i of V_prev (eigenvector overlap)."""
    from scipy.optimize import linear_sum_assignment

    a = V_prev / np.linalg.norm(V_prev, axis=0)
    b = V_new / np.linalg.norm(V_new, axis=0)
    overlap = np.abs(a.conj().T @ b)
    _, cols = linear_sum_assignment(-overlap)
    return cols


@dataclass(frozen=True)
class HopfPoint:
    r"""A converged solution of the bordered Hopf system (docs/theory.md (H1)).

    Attributes
    ----------
    speed : float
        U_c [m/s], where the branch's eigenvalue is :math:`i\omega`.
    frequency : float
        :math:`\omega` [rad/s].
    vector : complex ndarray, shape (n,)
        The eigenvector v, :math:`c^H v = 1`.
    iterations : int
        Newton steps taken (one bordered linear solve each).
    """

    speed: float
    frequency: float
    vector: np.ndarray
    iterations: int


#: Newton on the bordered Hopf system stops when |dU| <= HOPF_TOL U (docs/theory.md (H3)).
HOPF_TOL = 1e-12
#: ... and gives up after this many steps (the start is within a bracket of the march).
HOPF_MAX_ITER = 8
#: (H4): at the Newton onset no eigenvalue may have Re above this fraction of max |lambda|.
HOPF_GROWTH_TOL = 1e-12


def hopf_point(system: GallopingSystem, speed: float, frequency: float, vector: np.ndarray,
               bounds: tuple[float, float], *, tol: float = HOPF_TOL,
               max_iter: int = HOPF_MAX_ITER) -> tuple[HopfPoint | None, int]:
    r"""Newton on the bordered Hopf system :math:`(S(U) - i\omega I)v = 0`, :math:`c^H v = 1`
    for the real U, :math:`\omega` and the complex v (docs/theory.md (H1)-(H3)); with a
    damping linear in U, on the same equations multiplied by :math:`I + UB` (the pencil
    form (H2'), which needs no solve for S).

    Parameters
    ----------
    system : GallopingSystem
    speed, frequency : float
        Start U [m/s] and :math:`\omega` [rad/s].
    vector : complex ndarray, shape (n,)
        Start eigenvector; it also fixes the border :math:`c = v_0/(v_0^H v_0)`.
    bounds : (float, float)
        Every iterate must stay in [lo, hi] (the march's bracket, (H3)).

    Returns
    -------
    (HopfPoint or None, int)
        The converged point (None when an iterate leaves `bounds`, a step is not finite or
        `max_iter` steps do not converge) and the number of bordered solves made.
    """
    lo, hi = bounds
    n = system.size
    v = np.asarray(vector, complex).copy()
    c = v / np.vdot(v, v)  # c^H v0 = 1
    U, om = float(speed), float(frequency)
    K = np.zeros((2 * n + 2, 2 * n + 2))
    eye = np.eye(n)
    pencil = system.linear  # (H2'): (J + U A - i w (I + U B)) v = 0, no solve for S
    if pencil:
        J0 = system.J if system.J is not None else np.diag(system.Lambda).astype(complex)
        A = system.A
        B = system.B if system.B is not None else np.zeros((n, n), complex)
    for it in range(1, max_iter + 1):
        if pencil:
            Mx = eye + U * B
            M = J0 + U * A - 1j * om * Mx
            g = (A - 1j * om * B) @ v  # dF/dU
            h = -1j * (Mx @ v)  # dF/dw
        else:
            S, dS = system.derivative(U)
            M = S - 1j * om * eye
            g = dS @ v
            h = -1j * v
        r = M @ v
        r2 = np.vdot(c, v) - 1.0
        # (H2): the real form of [[M, dF/dU, dF/dw], [c^H, 0, 0]]
        K[:n, :n], K[:n, n:2 * n] = M.real, -M.imag
        K[n:2 * n, :n], K[n:2 * n, n:2 * n] = M.imag, M.real
        K[:n, 2 * n], K[n:2 * n, 2 * n] = g.real, g.imag
        K[:n, 2 * n + 1], K[n:2 * n, 2 * n + 1] = h.real, h.imag
        ch = c.conj()
        K[2 * n, :n], K[2 * n, n:2 * n] = ch.real, -ch.imag
        K[2 * n + 1, :n], K[2 * n + 1, n:2 * n] = ch.imag, ch.real
        K[2 * n:, 2 * n:] = 0.0
        rhs = -np.concatenate([r.real, r.imag, [r2.real, r2.imag]])
        try:
            d = np.linalg.solve(K, rhs)
        except np.linalg.LinAlgError:
            return None, it
        if not np.isfinite(d).all():
            return None, it
        v = v + d[:n] + 1j * d[n:2 * n]
        U += d[2 * n]
        om += d[2 * n + 1]
        if not lo <= U <= hi:  # (H3): the iterate left the bracket
            return None, it
        if abs(d[2 * n]) <= tol * U:
            return HopfPoint(U, om, v, it), it
    return None, max_iter


@single_blas_thread
def critical_wind_speed(params: Params, case: str, *, n_modes: int | None = None, method: str | None = None,
                        system: GallopingSystem | None = None, rtol: float = 1e-9,
                        estimate: bool | None = None, search: str = "hopf") -> CriticalSpeed:
    """Critical reference wind speed U_cr(z_e) of `case` (:func:`_critical`), and with FE
    modes the mesh's error estimate.

    `search` 'hopf' (default) refines the march's first bracket by Newton on the bordered
    Hopf system (docs/theory.md (H1)-(H5)), with Brent's method as its fallback; 'march'
    is the march and Brent's method alone (the reference the first is tested against).

    With ``modal_method: fe`` (or `method` 'fe') the answer is that of the FE modes' mesh
    (``analysis.elements``), and `estimate` (default: True unless a `system` is given)
    repeats the search on the mesh with every element halved:
    ``error_estimate`` = :math:`|U_{h/2} - U_h|` (docs/theory.md (F5)).
    """
    if search not in ("hopf", "march"):
        raise ValueError(f"search = {search!r}: allowed are 'hopf' and 'march'")
    sysm = system if system is not None else assemble(params, case, n_modes, method)
    res = _critical(params, case, sysm, rtol, search)
    fe_frames = [f for f in sysm.coords.frames if hasattr(f, "element_quadrature")]  # FE modes
    if not fe_frames:
        return res
    elements = max(f.elements for f in fe_frames)
    if estimate is None:
        estimate = system is None
    if not estimate:
        return dataclasses.replace(res, elements=elements)
    fine = _critical(params, case, assemble(params, case, n_modes, method, split=2), rtol, search)
    if res.speed is None and fine.speed is None:
        err = None
    elif res.speed is None or fine.speed is None:
        err = math.inf
    else:
        err = abs(fine.speed - res.speed)
    return dataclasses.replace(res, elements=elements, error_estimate=err)


def _critical(params: Params, case: str, sysm: GallopingSystem, rtol: float, search_kind: str = "hopf"
              ) -> CriticalSpeed:
    """Critical reference wind speed U_cr(z_e) of `case` (the smallest U > 0 with max Re(eig S) = 0).

    The search of :func:`gallopkit.onset.search`, with this solver's slopes: from U = 0 it
    steps to the nearest predicted zero crossing of any branch (first-order eigenvalue
    sensitivities, branches followed by eigenvector overlap), never by more than a quarter
    of the search range, halving a step while the cubic Hermite interpolant of a branch
    peaks above zero within it, until max Re changes sign; then Brent's method refines to
    `rtol`. It searches up to ``analysis.wind_speed.stop``. An undamped mode at zero wind
    whose growth rate rises with wind gives 0.

    With `search_kind` 'hopf' the bracket is refined instead by Newton on the bordered Hopf
    system (:func:`hopf_point`, docs/theory.md (H1)-(H3)) and the eigenvalue solve at the
    onset, made for the labels anyway, confirms it (H4); a point that fails is handed to
    Brent's method. With a damping linear in U and no near-defective pair, the solve at
    U = 0 is skipped: S(0) = Lambda, eigenvectors the identity, slopes the diagonal of
    dS/dU (H4). ``evaluations`` counts full eigenvalue solves, ``newton_solves`` the
    bordered linear solves.
    """
    from .onset import Sample, hermite_crossing, hermite_hump, search

    stop = float(params.analysis.wind_speed.stop)
    thresh = params.analysis.reduced_velocity_threshold
    b = params.cable.width
    order0 = zero_wind_order(sysm.Lambda)
    number_of = np.empty(sysm.size, int)
    number_of[order0] = np.arange(1, sysm.size + 1)  # coordinate index -> system mode number at U=0
    evals = 0
    newton = 0
    hopf = search_kind == "hopf"

    def describe(U, lam, V, i, label):
        part = sysm.participation(V[:, [i]])[:, 0]
        k = int(np.argmax(part))
        share_x = float(part[sysm.coords.plane == "x"].sum())
        plane = "x" if share_x >= 0.5 else "y"
        f = float(abs(lam[i].imag) / (2 * math.pi))
        rv = float(U / (f * b)) if (U is not None and f > 0) else None
        doubtful = rv is not None and rv < thresh
        n_k = int(sysm.coords.n[k])
        top = int(sysm.coords.n[sysm.coords.plane == sysm.coords.plane[k]].max())
        # a top-of-band mode couples to the modes left out (no coupling between pairs in 2.ii, 2.iii)
        truncated = case not in ("2.ii", "2.iii") and n_k > top - 2 and top > 2
        return CriticalSpeed(case, U, int(label), n_k, plane, f, rv, stop,
                             bool(doubtful or (U == 0.0)), evals, bool(truncated), newton_solves=newton)

    # U = 0: S = Lambda is diagonal. Undamped coordinates (Re lambda = 0) gallop at once if
    # the wind drives them; their slopes are the eigenvalues of A on the degenerate group.
    lam0 = sysm.Lambda
    undamped = np.abs(lam0.real) <= 1e-12 * np.abs(lam0)
    u0 = sysm.search_from
    if not sysm.linear:  # a Reynolds-dependent table: the search starts where the table starts
        g0 = float(np.linalg.eigvals(sysm.matrix(u0)).real.max())
        evals += 1
        if g0 > 0.0:
            raise UnstableAtStart(u0, f"case {case}: ")
        undamped = np.zeros_like(undamped)
    if undamped.any():
        idx = np.flatnonzero(undamped)
        A0 = sysm.first_order
        best = None
        for i in idx:
            grp = idx[np.abs(lam0[idx] - lam0[i]) <= 1e-9 * np.abs(lam0[i])]
            if grp[0] != i:
                continue
            if grp.size == 1:  # an isolated undamped coordinate: its slope is the diagonal of dS/dU
                mu, W = A0[grp, grp], np.ones((1, 1))
            else:
                mu, W = np.linalg.eig(A0[np.ix_(grp, grp)])
            j = int(np.argmax(mu.real))
            if mu[j].real > 1e-14 * np.abs(mu).max() and (best is None or mu[j].real > best[0]):
                best = (mu[j].real, grp[int(np.argmax(np.abs(W[:, j])))])
        if best is not None:
            i = best[1]
            V = np.eye(sysm.size)
            return describe(0.0, lam0, V, i, number_of[i])

    def evaluate(U):
        nonlocal evals
        if hopf and U == 0.0 and sysm.linear and sysm.J is None:
            # (H4): S(0) = Lambda, no solve; slopes are the diagonal of dS/dU at 0
            n = sysm.size
            return Sample(U, lam0.real.copy(), np.diagonal(sysm.first_order).real.copy(), ~undamped,
                          (lam0.copy(), np.eye(n, dtype=complex)))
        evals += 1
        lam, V, sl = _eig_with_slopes(sysm, U)
        mask = None
        if U == 0.0:  # coordinate order; undamped-at-zero branches fall at first: predict only from damped ones
            p0 = zero_wind_match(sysm, lam, V)
            lam, V, sl = lam[p0], V[:, p0], sl[p0]
            mask = ~undamped
        return Sample(U, lam.real, sl.real, mask, (lam, V))

    def match(a, b):
        return np.arange(a.growth.size), _track(a.state[1], b.state[1])

    def fmax(u):
        nonlocal evals
        evals += 1
        return float(np.linalg.eigvals(sysm.matrix(u)).real.max())

    confirmed = {}

    max_step = stop / 4.0

    def refine(lower, upper):
        """(H1)-(H5): Newton from the branch that crosses first, confirmed by the eigenvalue
        solve at the onset. With `upper` the bracket of the march, from that branch at its
        upper end; with `upper` None, ahead of the stable sample `lower` (H5), from the
        branch whose tangent predicts the nearest crossing within one march step. None
        hands the bracket to Brent's method, or the step to the march."""
        nonlocal evals, newton
        lo = lower.speed
        if upper is None:
            slope, growth = lower.slope, lower.growth
            cand = np.flatnonzero((slope > 0) & (True if lower.predictable is None else lower.predictable))
            if cand.size == 0:
                return None
            ahead = -growth[cand] / slope[cand]
            hi = min(lo + max_step, stop)
            fits = ahead <= hi - lo
            if not fits.any():
                return None
            cand, ahead = cand[fits], ahead[fits]
            lam_f, V_f = lower.state
            key = np.lexsort((lam_f.imag[cand] < 0, np.round(ahead / hi, 12)))
            j, U0, source = cand[key[0]], lo + float(ahead[key[0]]), lower
        else:
            hi = upper.speed
            lam_f, V_f = upper.state
            j_l = _track(V_f, lower.state[1])  # entry j of `upper` continues entry j_l[j] of `lower`
            rising = np.flatnonzero(upper.growth > 0.0)
            # the branch whose Hermite interpolant crosses first (H3); of a conjugate pair, Im >= 0
            cross = hermite_crossing(lo, lower.growth[j_l[rising]], lower.slope[j_l[rising]], hi,
                                     upper.growth[rising], upper.slope[rising])
            ok = np.isfinite(cross)
            if not ok.any():
                return None
            rising, cross = rising[ok], cross[ok]
            key = np.lexsort((lam_f.imag[rising] < 0, np.round(cross / hi, 12)))
            j, U0, source = rising[key[0]], float(cross[key[0]]), upper
        point, k = hopf_point(sysm, U0, float(lam_f[j].imag), V_f[:, j], (lo, hi))
        newton += k
        if point is None:
            return None
        Uc = point.speed
        lam_c, V_c = np.linalg.eig(sysm.matrix(Uc))
        evals += 1
        confirmed["eig"] = (Uc, lam_c, V_c, source)  # the labels' solve, whatever the verdict
        scale = float(np.abs(lam_c).max())
        tol = HOPF_GROWTH_TOL * scale
        i_c = int(np.argmin(np.abs(lam_c - 1j * point.frequency)))
        if abs(lam_c[i_c] - 1j * point.frequency) > 1e-8 * scale or lam_c.real.max() > tol:
            return None
        if _track(V_f, V_c)[j] != i_c:  # Newton followed another branch than the one that crossed
            return None
        # (H4) no branch rises above zero between lo and Uc (Hermite, as the march), and the
        # one at zero crosses upward there
        sl_c = sysm.slopes(Uc, lam_c, V_c).real
        if not sl_c[i_c] > 0.0:
            return None
        p_l = _track(lower.state[1], V_c)
        end = np.minimum(lam_c.real[p_l], 0.0)
        if hermite_hump(lo, lower.growth, lower.slope, Uc, end, sl_c[p_l]):
            return None
        return Uc

    res = search(evaluate, match, stop, rtol=rtol, min_step=1e-6 * stop, max_step=max_step,
                 hump_floor=1e-3 * stop, growth=fmax, starts=(u0,), own_refine=refine if hopf else None)
    if res.speed is None:
        return CriticalSpeed(case, None, None, None, None, None, None, stop, False, evals, newton_solves=newton)
    Uc = res.speed
    if confirmed.get("eig", (None,))[0] == Uc:
        _, lam_c, V_c, _ = confirmed["eig"]
    else:
        lam_c, V_c = np.linalg.eig(sysm.matrix(Uc))
        evals += 1
    perm = _track(res.upper.state[1], V_c)  # lam_c[perm[j]] continues entry j of the bracket's upper end
    branch = np.empty(sysm.size, int)
    branch[perm] = res.upper.branch
    i = _least_stable(lam_c)
    return describe(float(Uc), lam_c, V_c, i, number_of[branch[i]])


def _least_stable(lam: np.ndarray) -> int:
    """Index of the eigenvalue of largest real part; in a tie (a conjugate pair), the one of
    positive frequency."""
    re = lam.real
    top = re.max()
    tied = np.flatnonzero(re >= top - 1e-9 * max(abs(top), np.abs(lam).max() * 1e-6))
    pos = tied[lam[tied].imag > 0]
    cand = pos if pos.size else tied
    return int(cand[np.argmax(re[cand])])


def closed_form_case2(params: Params, n_modes: int | None = None) -> dict[str, np.ndarray]:
    r"""Closed-form galloping criteria of Case 2 (no damper), Eqs. (32)-(39), per mode k.

    With the taut-string shapes :math:`\varphi_k = \sin(k\pi z/L)` in both planes,
    Eq. (34) gives :math:`\mathbf C_k = \int \chi b\,\mathbf C_{a0}\varphi_k^2 dz / \int b\varphi_k^2 dz`
    and

    - Eq. (33): :math:`C_{a,xy,k,eq} = \mathrm{Re}[\mathrm{tr}\,\mathbf C_k - \sqrt{(\mathrm{tr}\,\mathbf C_k)^2 - 4\det\mathbf C_k}]`;
    - Eq. (39): :math:`C_{a,y,k,eq} = \int\chi b\,C_{yy}\varphi_k^2 dz / \int b\varphi_k^2 dz`
      (:math:`C_{yy} = C_d + C_l'` for wind along x).

    Growth rate slopes :math:`d\,\mathrm{Re}\lambda/dU_e` of the undamped cable follow from
    the 2x2 (2.ii) and 1x1 (2.iii) blocks of Eq. (24) with :math:`g_k = 2m\lambda_k\int\varphi_k^2`:
    :math:`-\rho\,\bar b_k C_{a,xy,k,eq}/(8m)` and :math:`-\rho\,\bar b_k C_{a,y,k,eq}/(4m)`,
    :math:`\bar b_k = \int b\varphi_k^2/\int\varphi_k^2`. Constant coefficients and uniform
    wind reduce them to Eqs. (36)-(37) and (40).

    Returns
    -------
    dict of ndarray, shape (n_modes,)
        ``C_xy_eq``, ``C_y_eq``, ``slope_2ii``, ``slope_2iii`` [s-1 per m s-1].
    """
    N = params.analysis.n_modes if n_modes is None else n_modes
    L = params.cable.length
    zeta, wq = quadrature(_table_stations(params), np.pi * N)
    z, wq = zeta * L, wq * L
    co = aero.coefficients_along(params, z)
    g = geometry(params)
    C = aero.damping_coefficient_matrix(co["drag"], co["lift"], co["drag_slope"], co["lift_slope"], g.flow_angle)
    chi = wind.profile_shape(params, z) * g.normal_fraction
    k = np.arange(1, N + 1)
    phi2 = np.sin(np.outer(zeta, k * np.pi)) ** 2  # (nz, N)
    bw = co["width"] * wq
    norm_b = bw @ phi2
    Ck = np.einsum("z,zab,zk->kab", chi * bw, C, phi2) / norm_b[:, None, None]
    across = 1 if across_wind_plane(g.flow_angle) == "y" else 0
    c_xy = aero.coupled_2dof(Ck)
    c_y = Ck[:, across, across]
    bbar = norm_b / (wq @ phi2)
    rho, m = params.wind.air_density, params.cable.mass_per_length
    return {"C_xy_eq": c_xy, "C_y_eq": c_y,
            "slope_2ii": -rho * bbar * c_xy / (8.0 * m), "slope_2iii": -rho * bbar * c_y / (4.0 * m)}
