"""What the studies share: the wind speeds and search limit of a run, the damper moved, and
the pieces of the sentences that compare critical speeds.
"""
from __future__ import annotations

import math

import numpy as np

from gallopkit.parameters.messages import ParameterError
from gallopkit.parameters.schema import Params
from gallopkit.parameters.overrides import with_overrides

__all__ = [
    "QUICK_WIND_STEP",
    "wind_speeds",
    "with_search_limit",
    "damper_plane",
    "with_damper",
    "speed_value",
    "pct",
    "compare_speeds",
    "reference_of",
]

#: The wind-speed step of quick runs (tests) [m/s].
QUICK_WIND_STEP = 2.5


def wind_speeds(params: Params, quick: bool = False) -> np.ndarray:
    """The reference wind speeds U(z_e) [m/s] of a study: ``analysis.wind_speed``, or in a
    quick run the same range with a step of at least ``QUICK_WIND_STEP``."""
    w = params.analysis.wind_speed
    if not quick or w.step >= QUICK_WIND_STEP:
        return w.values()
    n = int(math.ceil((w.stop - w.start) / QUICK_WIND_STEP))
    return np.linspace(w.start, w.stop, n + 1)


def with_search_limit(params: Params, limit: float | None) -> Params:
    """`params` with the wind-speed range (and so the critical-speed search) ending at `limit` [m/s]."""
    if limit is None:
        return params
    if not (isinstance(limit, (int, float)) and math.isfinite(limit) and limit > 0):
        raise ParameterError(f"search_limit = {limit!r}: must be a wind speed > 0 [m/s]")
    return with_overrides(params, {"analysis.wind_speed": {"start": 0.0, "stop": float(limit),
                                                           "step": float(limit) / 100.0}})


def damper_plane(params: Params) -> str:
    """The plane of the first damper, which the studies move and tune."""
    if not params.dampers:
        raise ParameterError("dampers is empty: this study needs a damper (e.g. the paper's, params/paper.yaml)")
    return params.dampers[0].plane


def with_damper(params: Params, position: float | None = None, coefficient=None) -> Params:
    """`params` with the first damper moved to d/L = `position` and/or given `coefficient`."""
    plane = damper_plane(params)
    idx = [d.plane for d in params.dampers].index(plane)
    over = {}
    if position is not None:
        over[f"dampers.{idx}.position"] = float(position)
    if coefficient is not None:
        over[f"dampers.{idx}.coefficient"] = coefficient if coefficient == "optimal" else float(coefficient)
    return with_overrides(params, over)


def speed_value(cs) -> float:
    """The critical speed of a :class:`gallopkit.CriticalSpeed` [m/s], NaN when stable in the range."""
    return math.nan if cs.speed is None else float(cs.speed)


def pct(a: float, b: float) -> float:
    """How far `a` lies from `b` [%]."""
    return 100.0 * (a - b) / b


def compare_speeds(a: float, b: float, limit: float, what: str, first: str, second: str) -> str:
    """'{what}: A against B (+x %): ... overestimates/underestimates' for two critical speeds,
    either possibly stable in the searched range."""
    if math.isfinite(a) and math.isfinite(b):
        if a == b:
            return f"{what}: {first} and {second} both give {a:.2f} m/s."
        return (f"{what}: {first} gives {a:.2f} m/s against {b:.2f} m/s for {second} ({pct(a, b):+.1f} %), so "
                f"{second} {'overestimates' if a < b else 'underestimates'} the critical speed.")
    if math.isfinite(a):
        return f"{what}: {first} gallops at {a:.2f} m/s while {second} is stable up to {limit:g} m/s."
    if math.isfinite(b):
        return f"{what}: {second} gallops at {b:.2f} m/s while {first} is stable up to {limit:g} m/s."
    return f"{what}: both {first} and {second} are stable up to {limit:g} m/s."



def reference_of(source):
    """The ``reference:`` block (:class:`gallopkit.parameters.schema.ReferenceParams`) of `source`: a
    :class:`~gallopkit.Params`, an :class:`xarray.Dataset` whose attrs record the parameters, the
    block itself, or None. None when the study gives no reference (another cable)."""
    from gallopkit.parameters.schema import ReferenceParams
    from gallopkit.parameters.yaml12 import load_yaml
    from gallopkit.parameters.validate import parse_params

    if source is None or isinstance(source, ReferenceParams):
        return source
    if isinstance(source, Params):
        return source.reference
    attrs = getattr(source, "attrs", None)
    if attrs is not None and "params" in attrs:
        return parse_params(load_yaml(attrs["params"])).reference
    raise TypeError(f"reference_of({type(source).__name__}): needs Params, a dataset recording them, or ReferenceParams")
