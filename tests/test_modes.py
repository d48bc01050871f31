"""The cable-damper modal engine (docs/theory.md (3)-(16)) against closed forms and
independent references (tests/reference.py)."""
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from gallopkit.cable.modes import (SELF_ORTHOGONALITY_MIN, Modes, RootFindingError, asymptotic_wavenumbers,
    band_wavenumbers, cable_modes, damper_modes, exact_wavenumbers, frequency_equation, non_oscillatory_wavenumber,
    optimal_coefficient, self_orthogonality)

import reference

L, T, M = 215.11, 3.69e6, 98.6  # the paper's cable (its application section)
CS = math.sqrt(T / M)
SQTM = math.sqrt(T * M)


def modes(a, eta, n, method="exact"):
    return damper_modes(L, T, M, a, eta * SQTM, n, method)


def biorthogonality(md):
    """max |∫ψ_j^T Γ ψ_k dz - M_jk| / sqrt|M_jj M_kk| over the basis and its conjugates
    (Eq. A.8: m∫(v_j φ_k + φ_j v_k) dz + c φ_j(d)φ_k(d), v the velocity shapes): M is diagonal
    (g_k), but for the 2x2 block of a near-defective pair (md.pairs), where v = φ J."""
    z, w = md.quadrature()
    phi = md.shape(z)
    J = md.state_matrix()
    Mb = md.gram_matrix(w, phi)
    osc = md.oscillatory
    # the full basis: every mode and the conjugate of each oscillatory one
    P = np.concatenate([phi, np.conj(phi[:, osc])], axis=1)
    n, k = phi.shape[1], int(osc.sum())
    J_all = np.zeros((n + k, n + k), complex)
    J_all[:n, :n], J_all[n:, n:] = J, np.conj(J[np.ix_(osc, osc)])
    M_all = np.zeros_like(J_all)
    M_all[:n, :n], M_all[n:, n:] = Mb, np.conj(Mb[np.ix_(osc, osc)])
    V = P @ J_all
    pd = md.damper_value()
    pd_all = np.concatenate([pd, pd[osc]])
    G = M * (V.T @ (w[:, None] * P) + P.T @ (w[:, None] * V)) + md.coefficient * np.outer(pd_all, pd_all)
    # the size of each coordinate's terms (a pair's mean shape is nearly self-orthogonal, so
    # its own M_kk is no scale)
    size = np.abs(np.diag(J_all)) * M * (w @ np.abs(P) ** 2) + md.coefficient * pd_all**2
    scale = np.sqrt(np.outer(size, size))
    return np.max(np.abs(G - M_all) / scale), G


def test_zero_coefficient_is_the_taut_string():
    md = modes(0.08, 0.0, 20)
    n = np.arange(1, 21)
    np.testing.assert_array_equal(md.theta, n * np.pi)
    np.testing.assert_allclose(md.eigenvalue, 1j * n * np.pi * CS / L, rtol=1e-15)
    assert np.all(md.damping_ratio == 0.0)
    z = np.linspace(0, L, 41)
    shapes = md.shape(z)
    sines = np.sin(np.outer(z / L, n * np.pi))
    # unity at the damper: the sine divided by its value there
    np.testing.assert_allclose(shapes, sines / np.sin(n * np.pi * 0.08), atol=1e-12)
    plain = damper_modes(L, T, M, None, 0.0, 20)  # without a damper: the sines themselves
    np.testing.assert_allclose(plain.shape(z), sines, atol=1e-15)
    np.testing.assert_array_equal(plain.eigenvalue, md.eigenvalue)


def test_paper_first_mode_damping(paper):
    """docs/theory.md (7), (9): exact ζ1 = 0.0440 and asymptotic ζ1 = 0.0384 for the paper's
    cable, d/L = 0.08, Krenk-optimal c (κ1 = 1)."""
    ex = cable_modes(paper, "y", 5, "exact")
    asy = cable_modes(paper, "y", 5, "asymptotic")
    assert ex.eta == pytest.approx(1 / (math.pi * 0.08))
    assert ex.damping_ratio[0] == pytest.approx(0.0440, abs=5e-5)
    assert asy.damping_ratio[0] == pytest.approx(0.0384, abs=5e-5)
    # Eq. (42): ζ_opt ≈ d/(2L) to first order, with ω slightly raised
    assert asy.damping_ratio[0] == pytest.approx(0.04 / math.hypot(1.04, 0.04), rel=1e-12)


def test_optimal_coefficient_is_krenk():
    c = optimal_coefficient(T, M, L, 0.08, 2)
    assert c == pytest.approx(SQTM / (2 * math.pi * 0.08))


@pytest.mark.parametrize("a, eta", [(0.08, 1 / (math.pi * 0.08)), (0.02, 0.5), (0.3, 7.0), (0.5, 2.5), (0.13, 1.99)])
def test_residual_and_order(a, eta):
    theta, gamma = exact_wavenumbers(a, eta, 60)
    assert np.max(np.abs(frequency_equation(theta, a, eta))) < 1e-12 * (2 + eta)
    assert np.all(np.diff(theta.real) >= -1e-12)
    assert np.all(theta.imag >= 0)
    if eta > 2:
        G = gamma
        assert math.sinh(G) == pytest.approx(eta * math.sinh(a * G) * math.sinh((1 - a) * G), rel=1e-12)
    else:
        assert gamma is None


def _rationals(count, seed):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        q = int(rng.integers(2, 80))
        f = Fraction(int(rng.integers(1, q)), q)
        if 0.005 <= f <= 0.5:
            eta = float(10 ** rng.uniform(-3, 3))
            out.append((f.numerator, f.denominator, eta))
    return out


SPECIAL = [(2, 25, 1 / (math.pi * 0.08)), (1, 3, math.sqrt(3) * (1 + 1e-5)), (1, 3, math.sqrt(3) * 0.999), (1, 7, 1.999), (1, 2, 2.0001), (1, 200, 1000.0),
           (1, 10, 0.0), (1, 10, 2.5), (13, 35, 1.999), (1, 200, 0.001), (1, 2, 1.0)]


@pytest.mark.parametrize("p, q, eta", SPECIAL + _rationals(60, 7))
def test_every_root_against_the_polynomial_form(p, q, eta):
    """Reference: all roots of the degree-q polynomial (tests/reference.py), N = 100.

    Covers d/L from 0.005 to 0.5, η from 0 to 1000, short-segment modes, modes with a node
    at the damper (n p/q integer) and the branch point of a = 1/3 at η = √3."""
    theta, _ = exact_wavenumbers(p / q, eta, 100)
    ref = reference.polynomial_roots(p, q, eta, 100)
    np.testing.assert_allclose(theta, ref, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("a, eta", [(0.0813, 3.9), (0.00731, 140.0), (0.2718, 0.77), (0.4142, 2.2), (0.0123, 1.3)])
def test_no_gaps_argument_principle(a, eta):
    """Reference: the argument principle counts the roots below the midpoint between root N
    and root N+1 (irrational-looking d/L, where the polynomial form does not apply)."""
    N = 40
    theta, _ = exact_wavenumbers(a, eta, N + 1)
    x1 = 0.5 * (theta[N - 1].real + theta[N].real)
    x0 = 0.5 * theta[0].real
    y1 = max(theta.imag.max(), abs(math.log(abs(1 - 2 / eta))) / (2 * a)) + 3 / a
    if abs(theta[N - 1].real - theta[N].real) < 1e-6:
        pytest.skip("tie at the cut")  # pragma: no cover
    assert reference.count_roots(a, eta, x0, x1, y1) == N


@pytest.mark.parametrize("a, eta", [(0.08, 1 / (math.pi * 0.08)), (0.1, 1.0), (0.25, 5.0), (0.05, 30.0), (0.4, 0.2)])
def test_against_discretised_string(a, eta):
    """Reference: a discretised string of 600 elements (tests/reference.py), first 30 modes
    and the non-oscillatory one; fourth-order mass makes its error ~1e-5 at mode 30."""
    md = modes(a, eta, 30)
    lam_fe = reference.string_eigenvalues(L, T, M, a, eta * SQTM, 600, count=75)
    osc = np.sort_complex(lam_fe[lam_fe.imag > 1e-9])
    osc = osc[np.argsort(osc.imag)][:30]
    assert np.abs(lam_fe).max() > 1.05 * np.abs(osc).max(), "the 30 modes lie well inside the circle solved"
    np.testing.assert_allclose(md.eigenvalue[md.oscillatory], osc, rtol=2e-4)
    real_fe = lam_fe[np.abs(lam_fe.imag) <= 1e-9].real
    if eta > 2:
        lam_r = md.eigenvalue[~md.oscillatory][0].real
        assert np.min(np.abs(real_fe - lam_r)) / abs(lam_r) < 1e-3
        assert real_fe.size >= 1
    else:
        assert md.n_modes == 30


@pytest.mark.parametrize("a, eta, n", [(0.08, 1 / (math.pi * 0.08), 30), (0.1, 1.0, 25), (0.3, 6.0, 15), (0.02, 100.0, 10)])
def test_biorthogonality_exact_modes(a, eta, n):
    """Eqs. (A.8)-(A.10): ∫ψ_j^T Γ ψ_k dz = g_k δ_jk, the conjugates and the real mode included."""
    md = modes(a, eta, n)
    err, _ = biorthogonality(md)
    assert err < 1e-10
    if eta > 2:
        assert (~md.oscillatory).sum() == 1


def test_asymptotic_modes_are_not_biorthogonal():
    """Eq. (13) is an approximation: its modes violate Eq. (A.8) at O(d/L)."""
    err, _ = biorthogonality(modes(0.08, 1 / (math.pi * 0.08), 10, "asymptotic"))
    assert err > 1e-3


def test_krenk_universal_curve():
    """ζ_n/(d/L) → κ_n/(1+κ_n²) (Krenk 2000) as d/L → 0, for the exact roots."""
    kappa = np.array([0.3, 1.0, 3.0])
    errs = []
    for a in (0.02, 0.005, 0.001):
        err = 0.0
        for k in kappa:
            eta = k / (math.pi * a)  # κ_1 = η π a
            z1 = modes(a, eta, 1).damping_ratio[0]
            err = max(err, abs(z1 / a - k / (1 + k * k)) / (k / (1 + k * k)))
        errs.append(err)
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 5e-3


def test_node_at_damper_is_undamped():
    """n d/L an integer: the mode has a node at the damper and no damping (docs/theory.md (7))."""
    md = modes(0.1, 3.0, 12)
    k = np.flatnonzero(md.node_at_damper)
    assert k.size == 1 and md.theta[k[0]] == pytest.approx(10 * math.pi, rel=1e-14)
    assert md.damping_ratio[k[0]] == 0.0
    assert abs(md.shape([0.1 * L])[0, k[0]]) < 1e-12


def test_short_segment_mode_is_present():
    """For d/L = 0.08 and η ≈ 3.98 a root near the pinned short-segment root π/a = 12.5π."""
    theta, _ = exact_wavenumbers(0.08, 1 / (math.pi * 0.08), 14)
    assert np.any(np.abs(theta.real - 12.5 * np.pi) < 1e-9)


def test_non_oscillatory_mode_only_above_two():
    assert non_oscillatory_wavenumber(0.08, 1.99) is None
    G = non_oscillatory_wavenumber(0.08, 3.98)
    assert G > 0
    md = modes(0.08, 3.98, 3)
    assert md.kind.tolist() == ["oscillatory"] * 3 + ["non-oscillatory"]
    assert md.eigenvalue[-1] == pytest.approx(-G * CS / L)
    assert md.damping_ratio[-1] == 1.0
    z = np.linspace(0, L, 50)
    assert np.allclose(md.shape(z)[:, -1].imag, 0.0)


def test_damper_in_x_plane(paper_path):
    import gallopkit

    p = gallopkit.load_params(paper_path, ["dampers.0.plane=x"])
    mx, my = cable_modes(p, "x", 5, "exact"), cable_modes(p, "y", 5, "exact")
    ref = cable_modes(gallopkit.load_params(paper_path), "y", 5, "exact")
    np.testing.assert_array_equal(mx.eigenvalue, ref.eigenvalue)
    assert my.method == "string" and np.all(my.damping_ratio == 0)


def test_inherent_damping_is_classical(paper_path):
    import gallopkit

    p = gallopkit.load_params(paper_path, ["cable.structural_damping_ratio=0.005"])
    p0 = gallopkit.load_params(paper_path)
    for plane in ("x", "y"):
        a, b = cable_modes(p, plane, 6, "exact"), cable_modes(p0, plane, 6, "exact")
        osc = b.oscillatory
        np.testing.assert_allclose(a.damping_ratio[osc], b.damping_ratio[osc] + 0.005, rtol=1e-12)
        np.testing.assert_allclose(np.abs(a.eigenvalue), np.abs(b.eigenvalue), rtol=1e-12)
    x = cable_modes(p, "x", 3)
    np.testing.assert_allclose(x.g, 2 * M * (L / 2) * (x.eigenvalue + 0.005 * np.abs(x.eigenvalue)), rtol=1e-12)


@settings(max_examples=40, deadline=None)
@given(
    a=st.floats(0.005, 0.5),
    log_eta=st.floats(-3, 3),
    n=st.integers(1, 30),
)
def test_properties_random_cables(a, log_eta, n):
    """Random valid dampers: damping non-negative, roots sorted and distinct, bi-orthogonal."""
    eta = 10.0**log_eta
    try:
        md = modes(a, eta, n)
    except RootFindingError as exc:  # refused: it must be because the basis is ill-conditioned
        assert "ill-conditioned" in str(exc)
        assert _unguarded_ratio(a, eta, n) < SELF_ORTHOGONALITY_MIN
        return
    assert np.all(md.damping_ratio >= 0)
    th = md.theta[md.oscillatory]
    assert np.all(np.diff(th.real) >= -1e-12)
    d = np.abs(th[:, None] - th[None, :]) + np.eye(th.size)
    assert d.min() > 1e-9
    if self_orthogonality(md).min() >= SELF_ORTHOGONALITY_MIN:
        err, _ = biorthogonality(modes(a, eta, min(n, 8)))
        assert err < 1e-8


def test_asymptotic_formula_eq13():
    a, eta = 0.08, 2.0
    th = asymptotic_wavenumbers(a, eta, 3)
    k = eta * np.arange(1, 4) * np.pi * a
    np.testing.assert_allclose(th, np.arange(1, 4) * np.pi * (1 + a * 1j * k / (1 + 1j * k)))


def test_branch_point_double_root():
    """a = 1/3, η = √3: two roots coincide at θ = 1.5π + 0.629πi (a defective pair). The
    pair is found from its centre (F' = 0) as a double root, and every root is a root."""
    theta, _ = exact_wavenumbers(1 / 3, math.sqrt(3), 5)
    assert abs(theta[0] - theta[1]) < 1e-6
    assert theta[0] == pytest.approx(1.5 * math.pi + 0.6288 * math.pi * 1j, abs=2e-4)
    assert np.max(np.abs(frequency_equation(theta, 1 / 3, math.sqrt(3)))) < 1e-12


@pytest.mark.parametrize("rel", [1e-2, 1e-4, 1e-7, 0.0, -1e-7, -1e-4])
def test_pair_basis_through_the_branch_point(rel):
    """Near and at the branch point the pair is carried by the mean and divided difference of
    its shapes (J, M with a 2x2 block): bi-orthogonal to 1e-10, well conditioned, and J has
    the pair's two eigenvalues."""
    eta = math.sqrt(3) * (1 + rel)
    md = modes(1 / 3, eta, 8)
    assert (md.pairs != ()) == (abs(rel) < 1e-3)
    err, _ = biorthogonality(md)
    assert err < 1e-10
    assert self_orthogonality(md).min() > 2 * SELF_ORTHOGONALITY_MIN
    ev = np.linalg.eigvals(md.state_matrix())
    lam = md.eigenvalue
    assert max(np.min(np.abs(ev - x)) for x in lam) < 1e-8 * np.abs(lam).max()


def _unguarded_ratio(a, eta, n):
    """Self-orthogonality of the band's modes, built without the guard of damper_modes."""
    theta, gamma, _ = band_wavenumbers(a, eta, n)
    if gamma is not None:
        theta = np.append(theta, 1j * gamma)
    k = np.append(np.arange(1, n + 1), [0] * (gamma is not None))
    md = Modes("y", L, T, M, a, eta * SQTM, "exact", k, theta, np.zeros(theta.size, bool))
    return self_orthogonality(md).min()


def test_optimal_coefficient_uses_the_nearer_anchorage():
    """The frequency equation is symmetric in d <-> L - d (docs/theory.md (7)): a damper at
    0.92 L is tuned, and damps, exactly as one at 0.08 L."""
    assert optimal_coefficient(T, M, L, 0.92, 1) == pytest.approx(optimal_coefficient(T, M, L, 0.08, 1), rel=1e-12)
    c = optimal_coefficient(T, M, L, 0.92, 1)
    zeta1 = {}
    for method in ("exact", "asymptotic"):
        near, far = damper_modes(L, T, M, 0.08, c, 8, method), damper_modes(L, T, M, 0.92, c, 8, method)
        np.testing.assert_allclose(far.eigenvalue, near.eigenvalue, rtol=1e-10)
        zeta1[method] = far.damping_ratio[0]
    # docs/theory.md (7), (9): exact 0.0440, asymptotic 0.0384 (not a quarter of them)
    assert zeta1["exact"] == pytest.approx(0.0440, abs=5e-5)
    assert zeta1["asymptotic"] == pytest.approx(0.0384, abs=5e-5)


@pytest.mark.parametrize("a", [0.05, 0.08, 0.3, 0.45, 0.5, 0.7])
def test_eta_two_exactly(a):
    """At η = 2 the damper-localised family lies at infinity: the band is still found, every
    root satisfies the frequency equation, and it is the limit of the bands on either side."""
    N = 8
    theta, gamma, _ = band_wavenumbers(a, 2.0, N)
    assert gamma is None and theta.size == N
    assert np.max(np.abs(frequency_equation(theta, a, 2.0))) < 1e-12
    for delta in (1e-9, -1e-9):
        near, _, _ = band_wavenumbers(a, 2.0 + delta, N)
        # the localised roots near 2 lie far out of the band: only the normal ones remain
        if a in (0.05, 0.08):
            np.testing.assert_allclose(near, theta, atol=1e-6)


def test_localised_root_far_up_the_axis():
    """η within 1e-12 of 2 at d/L = 0.5: the localised root is at Im θ ≈ -ln|1 - 2/η| (F has
    the factor (1 - E1)[2(1 + E1) - η(1 - E1)] there, so E1 = (η - 2)/(η + 2) exactly)."""
    eta = 2.0 - 1e-12
    theta, _ = exact_wavenumbers(0.5, eta, 3)
    e1 = (eta - 2.0) / (eta + 2.0)
    expected = (math.pi - 1j * math.log(abs(e1))) / 1.0  # 2 i a theta = ln E1, a = 1/2
    assert theta[0] == pytest.approx(expected, rel=1e-9)


def test_sin_ratio_one_exponential_matches_the_sines():
    """The shapes' sin(w1)/sin(w2) (one exponential an entry) against numpy's complex sines
    where they do not overflow (Im w < 30), and finite beyond _SIN_RATIO_FAR (two exponentials)."""
    from gallopkit.cable.shapes import _SIN_RATIO_FAR, _sin_ratio

    rng = np.random.default_rng(7)
    w2 = rng.uniform(0.1, 60.0, 40) + 1j * rng.uniform(0.0, 25.0, 40)
    w1 = w2 * rng.uniform(0.0, 1.0, (50, 1))  # a station between the end (0) and the damper (w2)
    exact = np.sin(w1) / np.sin(w2)
    assert np.abs(_sin_ratio(w1, w2) - exact).max() < 1e-12 * np.abs(exact).max()
    # beyond _SIN_RATIO_FAR, and beyond Im w = 745 where e^{iw} underflows to zero
    far = np.array([2.0 + 1j * (_SIN_RATIO_FAR + 50.0), 2.0 + 1000.0j])
    got = _sin_ratio(0.5 * far, far)  # sin(w/2)/sin(w) ~ e^{-i w/2}: |.| = e^{-Im w/2}
    assert np.isfinite(got).all() and np.allclose(abs(got), np.exp(-0.5 * far.imag), rtol=1e-12, atol=0.0)


def test_a_frames_gram_is_of_the_shapes_it_is_given():
    """PlaneFrame.gram of shapes evaluated before the frame's last ones is of those shapes (the
    kept scalar shapes answer only the very array they belong to): the Gram matrix each gives
    when it is the last, whatever the frame evaluated in between."""
    from gallopkit.cable.basis import PlaneFrame
    from gallopkit.cable.modes import string_modes
    from gallopkit.cable.shapes import quadrature

    def frame():
        return PlaneFrame(string_modes(100.0, 1e6, 60.0, 4, "x"))

    (z1, w1), (z2, _) = (quadrature([], k) for k in (6, 9))
    f = frame()
    first = f.vector_shape(100.0 * z1)
    f.vector_shape(100.0 * z2)
    fresh = frame()
    np.testing.assert_array_equal(f.gram(100.0 * w1, first), fresh.gram(100.0 * w1, fresh.vector_shape(100.0 * z1)))
