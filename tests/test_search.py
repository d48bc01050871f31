"""The critical-speed search by Newton on the bordered Hopf system (docs/theory.md (H1)-(H5))
against the march and Brent's method, and roots carried between neighbouring points
(gallopkit.cable.modes.carry_roots)."""
import numpy as np
import pytest

import gallopkit
import gallopkit.cable.modes as gm
import gallopkit.galloping.search as gs
from gallopkit.cable.modes import band_wavenumbers, carry_roots, exact_wavenumbers
from gallopkit.galloping.system import assemble
from gallopkit.galloping.critical import critical_wind_speed

from conftest import PAPER, ROOT

#: Brent's method stops within rtol = 1e-9 of the root; the Newton point is within 1e-12.
SAME_SPEED = 1e-9
#: Warm roots are polished to rounding like the cold ones (measured 2e-16 relative).
SAME_ROOTS = 1e-12

EXACT = ["analysis.modal_method=exact"]
CASES = ("1.i", "1.ii", "1.i.r", "1.ii.r", "full")
SPREAD = [(yaw, c) for yaw in (90, 60, 120, 10) for c in ("optimal", "2e5")]


def _both(params, case):
    sysm = assemble(params, case)
    return (critical_wind_speed(params, case, system=sysm),
            critical_wind_speed(params, case, system=sysm, search="march"))


def _labels(r):
    return r.system_mode, r.structural_mode, r.plane


def _agree(new, old):
    assert _labels(new) == _labels(old)
    if old.speed is None or old.speed == 0.0:
        assert new.speed == old.speed
    else:
        assert new.speed == pytest.approx(old.speed, rel=SAME_SPEED)


def test_hopf_equals_the_march_with_at_most_four_solves_on_average():
    """Exact modes, N = 10: the paper's five cases over yaws and coefficients (a stable
    point, a branch undamped at U = 0 that dips and rises, yaw 10 in case full)."""
    solves, march, stable = [], [], 0
    for yaw, c in SPREAD:
        p = gallopkit.load_params(PAPER, [*EXACT, f"wind.yaw={yaw}", f"dampers.0.coefficient={c}"])
        for case in CASES:
            new, old = _both(p, case)
            _agree(new, old)
            solves.append(new.evaluations)
            march.append(old.evaluations)
            stable += new.speed is None
    assert np.mean(solves) <= 4.0 and np.mean(march) > 2 * np.mean(solves)
    assert 0 < stable < len(solves)


@pytest.mark.parametrize("overrides, case", [
    (["wind.yaw=60"], "1.i"), ([], "1.ii"), (["dampers.0.coefficient=4e5"], "1.i.r"),
    (["wind.yaw=120"], "full"), ([*EXACT, "cable.structural_damping_ratio=0.005"], "full"),
    ([*EXACT, "dampers.0.position=0.03"], "full")])
def test_hopf_equals_the_march_asymptotic_and_derivative_form(overrides, case):
    p = gallopkit.load_params(PAPER, overrides)
    new, old = _both(p, case)
    assert new.speed > 0 and new.newton_solves > 0
    _agree(new, old)


def test_hopf_equals_the_march_with_a_reynolds_table():
    """A damping not linear in U (C_D(Re), docs/theory.md (W6)): central differences for S'."""
    p = gallopkit.load_params(ROOT / "params" / "dry_cable.yaml", ["wind.yaw=60"])
    new, old = _both(p, "full")
    assert new.speed > 0 and new.newton_solves > 0 and new.evaluations < old.evaluations
    _agree(new, old)


def test_speed_zero_and_stable_in_range_as_the_march(paper):
    for p, case in ((paper, "2.iii"), (gallopkit.load_params(PAPER, [*EXACT, "wind.yaw=30"]), "full")):
        new, old = _both(p, case)
        _agree(new, old)
    assert new.speed is None and new.evaluations == 4  # four steps of stop/4, none at U = 0


def test_the_accepted_point_passed_the_hump_test_on_its_interval(monkeypatch):
    """(H4): the Hermite test runs on [lo, U_c] of the accepted onset (a spy on it)."""
    import gallopkit.galloping.onset as go

    calls = []
    true = go.hermite_hump

    def spy(u0, r0, s0, u1, r1, s1):
        calls.append((u0, u1))
        return true(u0, r0, s0, u1, r1, s1)

    monkeypatch.setattr(go, "hermite_hump", spy)
    r = critical_wind_speed(gallopkit.load_params(PAPER, EXACT), "full")
    assert r.newton_solves > 0 and any(u1 == r.speed and u0 < u1 for u0, u1 in calls)


def test_newton_failing_falls_back_to_brent(monkeypatch):
    p = gallopkit.load_params(PAPER, EXACT)
    ref = critical_wind_speed(p, "full", search="march")
    def never(*a, **k):
        return None, 1
        yield  # a generator, as hopf_steps

    monkeypatch.setattr(gs, "hopf_steps", never)
    r = critical_wind_speed(p, "full")
    assert r.speed == ref.speed and _labels(r) == _labels(ref) and r.evaluations > 4


def test_a_converged_but_wrong_point_is_refused_by_the_confirmation(monkeypatch):
    """(H4): a Newton point past the onset (another eigenvalue already grows there) is
    handed to Brent's method."""
    p = gallopkit.load_params(PAPER, EXACT)
    ref = critical_wind_speed(p, "1.i", search="march")
    true = gs.hopf_steps

    def late(system, speed, frequency, vector, bounds, **kw):
        point, k = yield from true(system, speed, frequency, vector, bounds, **kw)
        U = min(point.speed * 1.001, bounds[1])
        return gs.HopfPoint(U, point.frequency, point.vector, point.iterations), k

    monkeypatch.setattr(gs, "hopf_steps", late)
    r = critical_wind_speed(p, "1.i")
    assert r.speed == pytest.approx(ref.speed, rel=SAME_SPEED) and _labels(r) == _labels(ref)


@pytest.mark.parametrize("overrides, case", [(EXACT, "1.i"), (EXACT, "full"), ([], "1.ii"),
                                             ([*EXACT, "dampers.0.coefficient=4e6"], "full")])
def test_hopf_jacobian_column_is_the_derivative_of_S(overrides, case):
    """(H2): S'(U) of both forms against central differences of S(U)."""
    sysm = assemble(gallopkit.load_params(PAPER, overrides), case)
    U, h = 40.0, 1e-4
    S, dS = sysm.derivative(U)
    fd = (sysm.matrix(U + h) - sysm.matrix(U - h)) / (2 * h)
    assert np.allclose(S, sysm.matrix(U), rtol=0, atol=1e-14 * np.abs(S).max())
    assert np.abs(dS - fd).max() <= 1e-7 * np.abs(fd).max()


def test_hopf_point_converges_quadratically_to_a_pure_imaginary_eigenvalue():
    p = gallopkit.load_params(PAPER, EXACT)
    sysm = assemble(p, "full")
    ref = critical_wind_speed(p, "full", system=sysm, search="march")
    lam, V = np.linalg.eig(sysm.matrix(0.97 * ref.speed))
    j = int(np.argmax(lam.real - 1e-9 * (lam.imag < 0)))
    point, k = gs.hopf_point(sysm, 0.99 * ref.speed, lam[j].imag, V[:, j], (0.5 * ref.speed, ref.speed * 1.5))
    assert point is not None and k <= 6
    assert point.speed == pytest.approx(ref.speed, rel=SAME_SPEED)
    residual = sysm.matrix(point.speed) @ point.vector - 1j * point.frequency * point.vector
    assert np.abs(residual).max() <= 1e-12 * np.abs(sysm.Lambda).max() * np.abs(point.vector).max()
    assert gs.hopf_point(sysm, 0.99 * ref.speed, lam[j].imag, V[:, j], (0.5 * ref.speed, 0.9 * ref.speed))[0] is None


def test_bad_search_is_refused(paper):
    with pytest.raises(ValueError, match="search = 'brent': allowed are 'hopf' and 'march'"):
        critical_wind_speed(paper, "1.i", search="brent")


# ---------------------------------------------------------------------------------------
# carry_roots
@pytest.mark.parametrize("a", [0.08, 0.2001, 1 / 3])
def test_warm_roots_equal_cold_roots_across_eta_2(a):
    """A coefficient sweep through eta = 2 (both sides of it), at d/L = 0.08, next to a node
    of mode 5 (0.2001) and at the branch points' d/L = 1/3."""
    etas = np.concatenate([np.linspace(0.2, 1.9, 12), [2.0], np.linspace(2.1, 6.0, 12)])
    for fn in (band_wavenumbers, exact_wavenumbers):
        cold = [fn(a, e, 10) for e in etas]
        with carry_roots() as carry:
            warm = [fn(a, e, 10) for e in etas]
        assert carry.warm >= 10, "the carry was used"
        for c, w in zip(cold, warm):
            assert c[0].shape == w[0].shape
            assert np.abs(c[0] - w[0]).max() <= SAME_ROOTS * np.abs(c[0]).max()
            assert (c[1] is None and w[1] is None) or c[1] == pytest.approx(w[1], rel=SAME_ROOTS)
            assert c[2:] == pytest.approx(w[2:], rel=SAME_ROOTS)


def test_a_far_guess_falls_back_to_the_continuation():
    """Newton from eta = 0.05 to 1.9 is refused; the roots are continued from 0.05 instead."""
    with carry_roots() as carry:
        band_wavenumbers(0.08, 0.05, 10)
        far = band_wavenumbers(0.08, 1.9, 10)
    assert (carry.cold, carry.warm, carry.followed) == (1, 0, 1)
    cold = band_wavenumbers(0.08, 1.9, 10)[0]
    assert np.abs(far[0] - cold).max() <= SAME_ROOTS * np.abs(cold).max()


def test_a_guess_that_collapses_onto_one_root_falls_back(monkeypatch):
    """Two guesses that Newton takes to one root: refused even with the move bound lifted."""
    monkeypatch.setattr(gm, "CARRY_MOVE", 10.0)
    cold = band_wavenumbers(0.08, 0.5, 10)
    with carry_roots() as carry:
        band_wavenumbers(0.08, 0.45, 10)
        for key, prev in carry.last.items():
            prev[3] = prev[2] + 0.6  # in the basin of root 2, yet not a close pair
        warm = band_wavenumbers(0.08, 0.5, 10)
    assert carry.warm == 0 and carry.cold == 2
    assert np.array_equal(cold[0], warm[0])


def test_a_guess_past_the_midpoints_falls_back():
    """Guesses 60 % of the way to the next root (a carried state gone wrong): refused, the
    continuation answers."""
    cold = band_wavenumbers(0.08, 0.5, 10)
    with carry_roots() as carry:
        band_wavenumbers(0.08, 0.5 + 1e-3, 10)
        for key, prev in carry.last.items():
            step = np.append(np.diff(prev), np.pi)
            prev += 0.6 * step
        warm = band_wavenumbers(0.08, 0.5, 10)
    assert carry.warm == 0 and np.array_equal(cold[0], warm[0])


def test_identical_inputs_return_the_stored_result_bit_for_bit():
    with carry_roots() as carry:
        first = band_wavenumbers(0.08, 0.7, 10)
        first[0][0] = 0.0  # the caller's copy: the stored result is not touched
        again = band_wavenumbers(0.08, 0.7, 10)
        r = [critical_wind_speed(gallopkit.load_params(PAPER, [*EXACT, f"wind.yaw={y}"]), "full")
             for y in (90, 90, 80)]
    assert carry.reused >= 1 and again[0][0] != 0.0
    assert np.array_equal(again[0], band_wavenumbers(0.08, 0.7, 10)[0])
    assert r[0] == r[1]
    assert r[2] == critical_wind_speed(gallopkit.load_params(PAPER, [*EXACT, "wind.yaw=80"]), "full")


def test_carried_critical_speeds_equal_cold_ones_over_a_coefficient_sweep():
    coefficients = np.linspace(6e4, 3e5, 8)
    ps = [gallopkit.load_params(PAPER, [*EXACT, f"dampers.0.coefficient={c}"]) for c in coefficients]
    cold = [critical_wind_speed(p, "full") for p in ps]
    with carry_roots() as carry:
        warm = [critical_wind_speed(p, "full") for p in ps]
    assert carry.warm >= 4
    for c, w in zip(cold, warm):
        assert _labels(c) == _labels(w) and w.speed == pytest.approx(c.speed, rel=1e-11)


def test_the_search_tracker_answers_as_track_and_never_with_a_stale_pair():
    """gallopkit.galloping.search._Tracker, the per-search memo of track: its permutations are
    track's for every pair asked (the memo only answers a pair of the very same arrays)."""
    rng = np.random.default_rng(3)
    n = 12
    a = rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n))
    perm = rng.permutation(n)
    b = a[:, perm] + 1e-3 * rng.standard_normal((n, n))
    t = gs._Tracker()
    first = t(a, b)
    np.testing.assert_array_equal(first, gs.track(a, b))
    np.testing.assert_array_equal(a[:, perm][:, first], a)  # column first[i] of b continues column i of a
    assert t(a, b) is first  # asked again: the memo
    c = b[:, ::-1].copy()  # another array: its own answer
    np.testing.assert_array_equal(t(a, c), gs.track(a, c))
    assert not np.array_equal(t(a, c), first)


def test_the_hermite_tests_reproduce_a_cubic():
    """hermite_hump and hermite_crossing (gallopkit.galloping.onset) against closed forms: the
    cubic Hermite interpolant of a cubic is the cubic itself."""
    from gallopkit.galloping.onset import hermite_crossing, hermite_hump

    # r(u) = 0.01 - (u - 1.5)^2 on [1, 2]: a hump of 0.01 at u = 1.5 between negative ends
    assert hermite_hump(1.0, -0.24, 1.0, 2.0, -0.24, -1.0)
    assert not hermite_hump(1.0, -0.26, 1.0, 2.0, -0.26, -1.0)  # r - 0.02: peaks at -0.01
    # r(u) = u^3 - 1/2 on [0, 1] rises through zero at 2^(-1/3); linear between the points
    for points in (65, 1001):
        cross = hermite_crossing(0.0, [-0.5, -1.0], [0.0, 0.0], 1.0, [0.5, -1.0], [3.0, 0.0], points=points)
        assert cross[0] == pytest.approx(2 ** (-1 / 3), abs=2.0 / points**2)
        assert np.isnan(cross[1])  # a branch that stays at -1


def test_the_zero_wind_numbering_is_kept_per_basis_and_equals_a_fresh_one(monkeypatch):
    """gallopkit.galloping.search._numbering, kept for the next system of the same basis (two
    yaws share the zero-wind eigenvalues): the next search reads the kept arrays, which equal
    those computed afresh; another band is another entry; the memo stays bounded."""
    monkeypatch.setattr(gs, "_NUMBERING", {})
    paper = gallopkit.load_params(PAPER, EXACT)
    limits = gs.SearchLimits.of(paper)
    s90 = assemble(paper, "full")
    s60 = assemble(gallopkit.load_params(PAPER, [*EXACT, "wind.yaw=60"]), "full")
    first = gs._Search(limits, "full", s90, True, 8)
    again = gs._Search(limits, "full", s60, True, 8)
    assert again.number_of is first.number_of and len(gs._NUMBERING) == 1
    for kept, fresh in zip((again.in_band, again.number_of, again.undamped), gs._numbering(s60, 8)):
        np.testing.assert_array_equal(kept, fresh)
    assert gs._Search(limits, "full", s60, True, None).in_band is not first.in_band and len(gs._NUMBERING) == 2
    for k in range(gs._MEMO_SIZE + 5):
        gs._memo(gs._NUMBERING, k, lambda: None)
    assert len(gs._NUMBERING) == gs._MEMO_SIZE
