"""The lock-step batch of onset searches (gallopkit.galloping.batch) against the search of each
point alone, on the hidden-structure cases of tests/test_buffered.py (yaws 10/60/90/120, eta
either side of 2, devices, a Reynolds table, an answer buffered twice, a refused band), and the
real form of the eigenvalue solve (docs/theory.md (H6)) against the complex solve."""
import math

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

import gallopkit
import gallopkit.galloping.batch as gb
from gallopkit.galloping.system import assemble

from conftest import PAPER
from test_buffered import EXACT, _cases, _labels
from test_devices_vs_fe import LAYOUTS

#: The real form changes only rounding; the searches end on Newton to |dU| <= 1e-12 U (H3).
SAME_SPEED = 1e-9


def _points():
    points, top = _cases()
    return points + [(top, "full"), (top, "full", 2)]


def test_the_batch_gives_each_point_its_answer_alone_and_the_complex_solve_its_labels(monkeypatch):
    """One batch of every case (real form (H6) where it applies) against each point searched
    alone with the complex solve: the same labels, speeds within 1e-9; and a point's answer
    does not depend on the batch it is in (bitwise the batch of one)."""
    points = _points()
    studies = [p for p, *_ in points]
    cases = [c for _, c, *_ in points]
    plain = [(p, c) for p, c, *rest in points if not rest]
    batch = gallopkit.critical_wind_speeds([p for p, _ in plain], [c for _, c in plain])
    refused = gallopkit.critical_wind_speeds(studies[-1:], cases[-1], max_buffer=2)
    assert refused[0].refused
    assert batch[0] == gallopkit.critical_wind_speed(*plain[0])  # alone: the batch of one, bit for bit
    monkeypatch.setattr(gb, "REAL_FORM", False)
    alone = [gallopkit.critical_wind_speed(p, c) for p, c in plain]
    alone.append(gallopkit.critical_wind_speed(studies[-1], cases[-1], max_buffer=2))
    for b, a in zip(batch + refused, alone):
        assert _labels(b) == _labels(a) and b.evaluations == a.evaluations
        if a.speed is None or not math.isfinite(a.speed):
            assert (b.speed is None) == (a.speed is None)
        else:
            assert b.speed == pytest.approx(a.speed, rel=SAME_SPEED)


@pytest.mark.parametrize("overrides", [EXACT, [*EXACT, "analysis.n_modes=6", f"dampers={LAYOUTS['bracket and inerter']}"]])
def test_the_real_form_solve_is_the_complex_solve(overrides):
    """(H6) on case full: T^H S T is real, its eigenvalues are those of S and T w are eigenvectors
    of S (the complex solve's, up to phase); a case without the conjugates has no real form."""
    p = gallopkit.load_params(PAPER, overrides)
    sysm = assemble(p, "full")
    T = gb.real_form(sysm)
    assert T is not None and np.allclose(T.conj().T @ T, np.eye(sysm.size), atol=1e-15)
    U = 0.6 * p.analysis.wind_speed.stop
    S = sysm.matrix(U)
    scale = np.abs(S).max()
    assert np.abs((T.conj().T @ S @ T).imag).max() <= 1e-13 * scale
    lam, V = gb.eig_of(sysm, U)
    lam_c, V_c = np.linalg.eig(S)
    _, nearest = linear_sum_assignment(np.abs(lam[:, None] - lam_c[None, :]))
    assert np.abs(lam - lam_c[nearest]).max() <= 1e-12 * scale
    assert np.abs(S @ V - V * lam).max() <= 1e-12 * scale
    overlap = np.abs(np.einsum("ij,ij->j", V.conj(), V_c[:, nearest]))
    assert overlap.min() >= 1 - 1e-9
    # (H6a): the slopes of the real-form solve (kept with it) are the complex formula's on V
    assert sysm._real_at[1] is V and sysm._real_at[2] is not None  # kept by the real solve
    sl = sysm.slopes(U, lam, V)
    sl_c = sysm.slopes(U, lam, V.copy())  # another array: no kept diagonal, the complex solves
    assert np.abs(sl - sl_c).max() <= 1e-9 * np.abs(sl_c).max()
    # the kept diagonal answers its own speed only: at another, the complex formula on V
    assert np.array_equal(sysm.slopes(1.1 * U, lam, V), sysm.slopes(1.1 * U, lam, V.copy()))
    assert gb.real_form(assemble(p, "1.i")) is None  # the x conjugates are dropped


@pytest.mark.parametrize("method", ["exact", "asymptotic"])
def test_the_real_assembly_is_the_complex_assembly(monkeypatch, method):
    """(H6b): case full assembled in its real coordinates gives the complex assembly's matrices
    (derivative form with exact modes, velocity form with asymptotic ones) to rounding, with
    its real form from the start; the basis handed in is left as it was, for another yaw."""
    from gallopkit.galloping.system import _projection
    from gallopkit.parameters.overrides import with_yaw
    from gallopkit.structure.bases import case_basis

    p = gallopkit.load_params(PAPER, [f"analysis.modal_method={method}"])
    basis = case_basis(p, "full", p.analysis.n_modes)
    g_before, lam_before = basis.g, basis.eigenvalue.copy()
    real = assemble(p, "full", basis=basis)
    other_yaw = assemble(with_yaw(p, 60.0), "full", basis=basis)
    assert real._real_form is not None and other_yaw.coords is not real.coords
    assert len(_projection(basis, ())._moments) == 1  # (H6d): both yaws from the basis's one set of moments
    assert basis.g is g_before and np.array_equal(basis.eigenvalue, lam_before)
    monkeypatch.setattr(gb, "REAL_FORM", False)
    plain = assemble(p, "full", basis=basis)
    assert not hasattr(plain, "_real_form")
    plain_yaw = assemble(with_yaw(p, 60.0), "full", basis=basis)
    for name in ("A", "B", "Phi_hat"):
        for r, c in ((real, plain), (other_yaw, plain_yaw)):  # the product over the nodes; (H6d)
            x, y = getattr(r, name), getattr(c, name)
            assert (x is None) == (y is None)
            if y is not None:
                assert np.abs(x - y).max() <= 1e-13 * max(np.abs(y).max(), 1e-300), name
    # what no wind changes is kept per basis (and quadrature), never shared with another basis
    assert _projection(basis, ()) is _projection(basis, ())
    assert _projection(basis, ()) is not _projection(case_basis(p, "full", p.analysis.n_modes), ())


@pytest.mark.parametrize("method", ["exact", "asymptotic"])
def test_the_real_hopf_newton_is_the_complex_newton(monkeypatch, method):
    """(H6c): the Hopf Newton in the real coordinates, one complex bordered solve of size n + 1 a
    step (derivative form with exact modes, velocity form with asymptotic ones), converges where
    the 2n + 2 real step of the complex pencil (H2') does, in as many steps, to the same U,
    omega and v (to rounding)."""
    import gallopkit.galloping.hopf as gh

    p = gallopkit.load_params(PAPER, [f"analysis.modal_method={method}"])
    sysm = assemble(p, "full")
    U0 = 1.03 * gallopkit.critical_wind_speed(p, "full").speed
    lam, V = gb.eig_of(sysm, U0)
    j = int(np.argmin(np.where(lam.imag > 0, np.abs(lam.real), np.inf)))  # the branch nearest a crossing
    args = (sysm, U0, float(lam[j].imag), V[:, j], (0.8 * U0, 1.2 * U0))
    ask = gh.hopf_steps(*args).send(None)
    assert ask[1].shape == (sysm.size + 1, sysm.size + 1) and ask[2].shape == (sysm.size + 1, 2)  # (H6c) taken
    real, k_real = gh.hopf_point(*args)
    monkeypatch.setattr(gb, "REAL_FORM", False)
    plain, k_plain = gh.hopf_point(*args)
    assert real is not None and plain is not None and k_real == k_plain
    assert real.speed == pytest.approx(plain.speed, rel=1e-13)
    assert real.frequency == pytest.approx(plain.frequency, rel=1e-13)
    assert np.abs(real.vector - plain.vector).max() <= 1e-12 * np.abs(plain.vector).max()


def test_a_nested_single_blas_thread_takes_no_second_limit(monkeypatch):
    """An inner call made while the limit is held runs as it is: one limit for the outer call."""
    import gallopkit._blas as blas

    taken = []
    real_limit = blas._limit
    monkeypatch.setattr(blas, "_limit", lambda: taken.append(1) or real_limit())
    inner = blas.single_blas_thread(lambda: len(taken))
    outer = blas.single_blas_thread(lambda: (inner(), inner()))
    assert outer() == (1, 1) and len(taken) == 1
    assert inner() == 2  # outside: the limit is taken again


def test_a_basis_projection_is_kept_per_quadrature_and_its_moments_per_profile():
    """(H6d) what assemble_system keeps of a basis: another set of aerodynamic stations is
    another quadrature (another projection); the moments of each weight profile d are their
    own, each the definition M_ab = sum_z R_a(z) d(z) R_b(z)^T of docs/theory.md (H6d)."""
    from gallopkit.galloping.system import _projection
    from gallopkit.structure.bases import case_basis

    p = gallopkit.load_params(PAPER)
    basis = case_basis(p, "full", p.analysis.n_modes)
    pr, split = _projection(basis, ()), _projection(basis, (0.3,))
    assert split is not pr and split.z.size > pr.z.size  # the quadrature split at z/L = 0.3
    R3 = pr.R.reshape(-1, 2, basis.size)
    rng = np.random.default_rng(7)
    for d in (rng.random(pr.z.size), rng.random(pr.z.size)):
        want = np.einsum("zak,z,zbl->abkl", R3, d, R3)
        assert np.abs(pr.moments(d) - want).max() <= 1e-13 * np.abs(want).max()


def test_the_conjugate_pairing_is_kept_per_mode_numbers(monkeypatch):
    """conjugate_permutation pairs a coordinate with the conjugate of the same plane and mode
    number (its definition); two bases with the same eigenvalues and planes but other mode
    numbers are paired each their own way (the memo is keyed by all three)."""
    from types import SimpleNamespace

    monkeypatch.setattr(gb, "_PAIRS", {})
    lam, plane = np.array([1j, -1j, 1j, -1j]), np.array(["x"] * 4)
    first = gb.conjugate_permutation(SimpleNamespace(plane=plane, n=np.array([1, 1, 2, 2])), lam)
    other = gb.conjugate_permutation(SimpleNamespace(plane=plane, n=np.array([1, 2, 2, 1])), lam)
    assert list(first) == [1, 0, 3, 2] and list(other) == [3, 2, 1, 0]


class _EvictedElsewhere(dict):
    """A full memo whose oldest entry another thread has just evicted (an in-process cluster)."""

    def __iter__(self):
        return iter(["evicted by another thread"])


def test_the_basis_memos_evict_safely_when_another_thread_evicted_first(monkeypatch):
    """The pairing and projection memos (module-level, shared by an in-process cluster's
    threads) evict their oldest entry without a KeyError when another thread took it first."""
    from types import SimpleNamespace

    import gallopkit.galloping.system as gsys
    from gallopkit.structure.bases import case_basis

    monkeypatch.setattr(gb, "_PAIRS", _EvictedElsewhere({k: None for k in range(gb._PAIRS_KEPT)}))
    co = SimpleNamespace(plane=np.array(["x", "x"]), n=np.array([1, 1]))
    assert list(gb.conjugate_permutation(co, np.array([1j, -1j]))) == [1, 0]
    p = gallopkit.load_params(PAPER)
    basis = case_basis(p, "full", p.analysis.n_modes)
    monkeypatch.setattr(gsys, "_PROJECTIONS", _EvictedElsewhere({k: None for k in range(gsys._PROJECTIONS_KEPT)}))
    assert gsys._projection(basis, ()).T is not None
