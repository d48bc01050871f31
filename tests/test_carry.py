"""The carried exact roots (gallopkit.cable.modes.carry_roots) where the warm Newton is refused:
continued from the roots before, the same branches as the continuation from eta = 0."""
import math

import numpy as np
import pytest

import gallopkit.cable.modes as gm
from gallopkit.cable.modes import band_wavenumbers, carry_roots, exact_wavenumbers

#: Roots polished to rounding either way (measured at most 3e-15 relative).
SAME_ROOTS = 1e-12


@pytest.mark.parametrize("a", [0.01, 1 / 3, 0.97])
def test_roots_continued_from_the_last_point_are_the_cold_roots(monkeypatch, a):
    """Every warm Newton refused (CARRY_MOVE 0), so each point after the first on its side of
    eta = 2 is continued from the one before: near either end, at the d/L = 1/3 of the branch
    point at eta = sqrt 3 (either side of it), next to eta = 2 from both sides, and far above it.
    Same roots in the same (frequency) order, the same non-oscillatory root."""
    monkeypatch.setattr(gm, "CARRY_MOVE", 0.0)
    etas = [0.3, 1.2, math.sqrt(3) - 1e-3, math.sqrt(3) + 1e-3, 1.99, 2.01, 2.5, 8.0, 40.0]
    for fn in (band_wavenumbers, exact_wavenumbers):
        cold = [fn(a, e, 10) for e in etas]
        with carry_roots() as carry:
            got = [fn(a, e, 10) for e in etas]
        assert carry.warm == 0 and carry.followed >= 4, "the continuation from the last roots answered"
        for c, w in zip(cold, got):
            assert c[0].shape == w[0].shape
            assert np.abs(c[0] - w[0]).max() <= SAME_ROOTS * np.abs(c[0]).max()
            assert (c[1] is None and w[1] is None) or c[1] == pytest.approx(w[1], rel=SAME_ROOTS)


def test_the_band_inside_a_carry_is_taken_from_the_larger_band_and_solved_once():
    """N = 10 then 12 (the buffered search's order) at each coefficient: one root solve a point,
    the band of 10 that of the cold band_wavenumbers; the hint follows the largest N asked."""
    etas = [0.5, 0.6, 3.0]
    cold = [band_wavenumbers(0.05, e, 10) for e in etas]
    with carry_roots() as carry:
        got = []
        for e in etas:
            got.append(band_wavenumbers(0.05, e, 10))
            band_wavenumbers(0.05, e, 12)
        assert carry.bands == {0.05: 12}
        assert carry.warm + carry.followed + carry.cold == len(etas) and carry.reused == len(etas)
    for c, w in zip(cold, got):
        assert c[0].shape == w[0].shape and np.abs(c[0] - w[0]).max() <= SAME_ROOTS * np.abs(c[0]).max()
        assert c[2] == pytest.approx(w[2], rel=SAME_ROOTS)
        assert (c[1] is None and w[1] is None) or c[1] == pytest.approx(w[1], rel=SAME_ROOTS)


def test_critical_speeds_with_every_carried_root_continued_are_the_cold_ones(monkeypatch):
    """A small design map (two positions near the end, coefficients over two decades, across
    eta = 2) with the warm Newton refused everywhere: the critical speeds through the carried
    continuation and the shared N + 2 band are the cold ones (1e-9), labels identical."""
    import gallopkit
    from gallopkit.workbook.studies.common import with_damper
    from conftest import PAPER

    base = gallopkit.load_params(PAPER, ["analysis.modal_method=exact", "analysis.n_modes=4",
                                         "cable.structural_damping_ratio=0.001"])
    pts = [with_damper(base, position=a, coefficient=c) for a in (0.015, 0.06) for c in (2e4, 3e4, 1e5, 1e6)]
    cold = gallopkit.critical_wind_speeds(pts, "1.i")
    monkeypatch.setattr(gm, "CARRY_MOVE", 0.0)
    with carry_roots() as carry:
        got = gallopkit.critical_wind_speeds(pts, "1.i")
    assert carry.warm == 0 and carry.followed >= 2 and carry.reused >= len(pts)
    for c, w in zip(cold, got):
        assert (c.system_mode, c.structural_mode, c.plane) == (w.system_mode, w.structural_mode, w.plane)
        assert w.speed == pytest.approx(c.speed, rel=1e-9)


def test_string_modes_are_shared_inside_a_carry():
    """The undamped plane of every point of a map: one set of taut-string modes inside a carry
    (the same object), with the eigenvalues of the modes built outside it."""
    args = (100.0, 1e6, 60.0, 10, "x", 0.001)
    alone = gm.string_modes(*args)
    with carry_roots():
        first, again = gm.string_modes(*args), gm.string_modes(*args)
        other = gm.string_modes(100.0, 1e6, 60.0, 12, "x", 0.001)
        across = gm.string_modes(100.0, 1e6, 60.0, 10, "y", 0.001)  # the other plane: its own modes
    assert again is first and other is not first and other.n_modes == 12
    assert across.plane == "y" and first.plane == "x"
    assert np.array_equal(first.eigenvalue, alone.eigenvalue)
