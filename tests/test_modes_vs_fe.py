"""Exact modes against the independent finite-element model where the modal basis is hardest:
the damper's coefficient near η = c/√(Tm) = 2 (the matched impedance, where a family of
damper-localised roots runs off to Im θ → ∞) and near a branch point (two modes merging).

Reference: gallopkit.fe.critical_wind_speed_fe (quadratic elements, Richardson-extrapolated
over three meshes; it uses no modal shapes). The property: away from η = 2 the exact modal
critical speed of case `full` agrees with it within 0.1 %, or the modal method refuses with
a clear error because its basis is ill-conditioned (a branch point); near η = 2 the paper's
layout is checked point by point.
"""
import math
from pathlib import Path

import pytest
from hypothesis import assume, example, given, settings, strategies as st

import gallopkit
from gallopkit.fe import critical_wind_speed_fe
from gallopkit.modes import RootFindingError

PAPER = Path(__file__).resolve().parents[1] / "params" / "paper.yaml"
TOL = 1e-3  # the agreement asked of every layout (0.1 %)


def _params(a, eta, n_modes=4):
    p = gallopkit.load_params(PAPER, {"analysis.modal_method": "exact", "analysis.n_modes": n_modes,
                                      "dampers.0.position": a, "analysis.wind_speed.stop": 300.0})
    return gallopkit.params.with_overrides(p, {"dampers.0.coefficient": eta * p.cable.impedance})


def _compare(a, eta, n_modes=10, *, drawn=True):
    p = _params(a, eta, n_modes)
    ref = critical_wind_speed_fe(p)
    converged = ref.speed is not None and ref.error_estimate < 1e-5 * ref.speed
    if drawn:
        assume(converged)  # a drawn case whose reference is not converged says nothing
    else:
        assert converged
    try:
        r = gallopkit.critical_wind_speed(p, "full")
    except RootFindingError as exc:
        assert "ill-conditioned" in str(exc) or "branch point" in str(exc)
        return None
    assert r.speed is not None
    assert abs(r.speed - ref.speed) <= TOL * ref.speed, (r.speed, ref.speed)
    return r.speed


@settings(max_examples=8, deadline=None, derandomize=True)
@given(a=st.floats(0.03, 0.45), eta=st.one_of(st.floats(0.3, 1.95), st.floats(2.05, 30.0)))
@example(a=1 / 3, eta=math.sqrt(3))
@example(a=1 / 3, eta=math.sqrt(3) * (1 + 1e-6))
@example(a=1 / 3, eta=math.sqrt(3) * (1 - 1e-2))
@example(a=0.27, eta=1.9999)
def test_exact_modes_agree_with_fe_or_refuse(a, eta):
    _compare(a, eta)


@pytest.mark.parametrize("eta", [1.99, 1.9999, 2.0, 2.0001, 2.005, 2.01])
def test_paper_position_near_eta_two(eta):
    """d/L = 0.08, N = 10 (the paper's layout) across the matched impedance: within 5e-4 of
    FE (measured at most 3.2e-4 where it answers; where the non-oscillatory root enters the
    band, about 2.005-2.02, it is nearly self-orthogonal and the method refuses).
    Larger d/L with few modes is not covered here: there the damper-localised family's
    share of the response, lost with the modes out of the band, reaches 0.6 % (d/L = 0.15,
    N = 4, η = 2), a limit the README states."""
    p = _params(0.08, eta, 10)
    ref = critical_wind_speed_fe(p)
    try:
        r = gallopkit.critical_wind_speed(p, "full")
    except RootFindingError as exc:
        # refused only where the root in the band is nearly self-orthogonal (from about 2.005)
        assert "ill-conditioned" in str(exc) and eta > 2.0
        return
    assert abs(r.speed - ref.speed) <= 5e-4 * ref.speed


def test_paper_cable_is_continuous_through_eta_two():
    """The paper's cable (N = 10), η from 1.999 to 2.001: the issue's report was a drop to
    17.7 m/s near 2 (the localised root counted as a low mode by its real part). Measured
    against FE: within 3.3e-4 across the range, and continuous (no step above 1e-5
    between 2 - 1e-6, 2 and 2 + 1e-6)."""
    speeds = {eta: _compare(0.08, eta, 10, drawn=False) for eta in (1.999, 2.0 - 1e-6, 2.0, 2.0 + 1e-6, 2.001)}
    assert None not in speeds.values()
    mid = speeds[2.0]
    assert abs(speeds[2.0 - 1e-6] - mid) < 1e-5 * mid and abs(speeds[2.0 + 1e-6] - mid) < 1e-5 * mid
