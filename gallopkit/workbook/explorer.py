"""The interactive explorer: sliders for the damper's position, coefficient and hardware (a
parallel spring, a flexible bracket, a damper mass, an inclined device) and a choice of
aerodynamic coefficient set, redrawing the eigenvalue plot
(:func:`gallopkit.workbook.plotting.explorer_figure`) and the critical speeds.

:func:`explore` computes one state; :class:`Explorer` holds the widgets. It runs headless
too (papermill, tests): the widgets are built, the first state is drawn, and setting a
widget's value redraws synchronously, so the latest state is always in
:attr:`Explorer.dataset` and :attr:`Explorer.figure`. Served as a web page (``make app``,
Voila) the page carries stable CSS classes for a browser (tests/test_app.py):
``gallopkit-speeds`` (the critical speeds; each ``span.gallopkit-speed`` has ``data-case``
and ``data-speed``, the full float, ``nan`` when stable in the range), ``gallopkit-state``
(``data-redraws``), ``gallopkit-error`` (one line when a state cannot be computed: a
statically unstable cable, a refused device; empty otherwise), ``gallopkit-figure``, and one
class per control: ``gallopkit-position``, ``gallopkit-coefficient``,
``gallopkit-coefficient-set``, ``gallopkit-stiffness``, ``gallopkit-flexible-bracket``,
``gallopkit-support-stiffness``, ``gallopkit-inertance``, ``gallopkit-direction``.
"""
from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence

import xarray as xr

from gallopkit.galloping.spectrum import eigenvalues
from gallopkit.cable.modes import RootFindingError, optimal_coefficient
from gallopkit.parameters.messages import ParameterError
from gallopkit.parameters.schema import Params
from gallopkit.parameters.overrides import with_overrides
from gallopkit.workbook.plotting import explorer_figure, png_bytes

__all__ = ["HARDWARE", "Explorer", "explore"]

#: The hardware of the first damper the explorer varies (DamperParams fields; README "Real dampers").
HARDWARE = ("stiffness", "support_stiffness", "inertance", "direction")
#: Errors a slider state may raise; shown as one line in the page instead of a traceback.
STATE_ERRORS = (ParameterError, RootFindingError, ValueError)
#: Cases that keep the planes apart (refuse an inclined device).
_PLANE_CASES_PREFIX = ("1.", "2.")


def _device(params: Params, position: float, coefficient: float, hardware: Mapping | None) -> dict:
    """The first damper of `params` at `position` with `coefficient` [N s/m] and `hardware`
    (keys of :data:`HARDWARE`; direction in degrees from y toward x: 0 and 90 are planes y and x)."""
    d0 = params.dampers[0]
    dev = d0.model_dump(mode="json")
    dev.update(position=float(position), coefficient=float(coefficient))
    for key, value in (hardware or {}).items():
        if key not in HARDWARE:
            raise ValueError(f"hardware key {key!r}: allowed are {', '.join(HARDWARE)}")
        if key == "direction":
            angle = float(value)
            dev["plane"], dev["direction"] = ({"plane": "y", "direction": None} if angle == 0.0 else
                                              {"plane": "x", "direction": None} if abs(angle) == 90.0 else
                                              {"plane": None, "direction": angle}).values()
        else:
            dev[key] = None if value is None else float(value)
    return dev


def explore(params: Params, position: float, coefficient_ratio: float, aerodynamics: Params | None = None,
            cases: Sequence[str] = ("1.i", "1.ii"), wind_speed=None, hardware: Mapping | None = None,
            modal_method: str | None = None) -> xr.Dataset:
    """One state of the explorer: the eigenvalue dataset of `cases` with the first damper at
    d/L = `position`, c = `coefficient_ratio` times the optimum there (Eq. 42), its `hardware`
    (a mapping of :data:`HARDWARE` keys to DamperParams values: ``stiffness`` [N/m],
    ``support_stiffness`` [N/m] or None for a rigid bracket, ``inertance`` [kg], ``direction``
    [deg from y toward x]; default the parameters'), the aerodynamic coefficients of
    `aerodynamics` (a Params whose ``aerodynamics`` is used) and `modal_method` (default the
    parameters'). Cases that keep the planes apart are left out for an inclined device.

    Returns the dataset of :func:`gallopkit.eigenvalues`, with attrs ``damper_position``,
    ``damper_coefficient`` [N s/m], ``coefficient_ratio``, ``coefficient_source``,
    ``damper_stiffness``, ``damper_support_stiffness`` (NaN: rigid), ``damper_inertance``,
    ``damper_direction``, ``modal_method`` and ``skipped_cases`` (comma-separated).

    Raises
    ------
    ParameterError, ValueError, RootFindingError
        A state that cannot be computed (e.g. a negative stiffness that makes the cable
        statically unstable).
    """
    if not (isinstance(coefficient_ratio, (int, float)) and coefficient_ratio > 0):
        raise ValueError(f"coefficient_ratio = {coefficient_ratio!r}: allowed is c/c_opt > 0")
    if not params.dampers:
        raise ParameterError("dampers is empty: the explorer moves a damper (e.g. the paper's, params/paper.yaml)")
    over = {}
    if aerodynamics is not None:
        over["aerodynamics"] = aerodynamics.aerodynamics.model_dump(mode="json")
    if modal_method is not None:
        over["analysis.modal_method"] = modal_method
    cab = params.cable
    d0 = params.dampers[0]
    c = coefficient_ratio * optimal_coefficient(cab.tension, cab.mass_per_length, cab.length, position, d0.tuned_mode)
    dev = _device(params, position, c, hardware)
    over["dampers"] = [dev, *[d.model_dump(mode="json") for d in params.dampers[1:]]]
    p = with_overrides(params, over)
    inclined = p.dampers[0].plane is None
    run = [k for k in cases if not (inclined and k.startswith(_PLANE_CASES_PREFIX))]
    if not run:
        raise ParameterError(f"an inclined damper couples the planes: cases {', '.join(cases)} keep them apart; "
                             "add case 'full'")
    ds = eigenvalues(p, cases=tuple(run), wind_speed=wind_speed)
    d = p.dampers[0]
    ds.attrs.update({"damper_position": float(position), "damper_coefficient": float(c),
                     "coefficient_ratio": float(coefficient_ratio), "coefficient_source": p.aerodynamics.source,
                     "damper_stiffness": float(d.stiffness),
                     "damper_support_stiffness": math.nan if d.support_stiffness is None else float(d.support_stiffness),
                     "damper_inertance": float(d.inertance), "damper_direction": float(d.angle),
                     "modal_method": p.analysis.modal_method,
                     "skipped_cases": ",".join(k for k in cases if k not in run)})
    return ds


def _speed_text(u: float) -> str:
    return f"{u:.3f} m/s" if math.isfinite(u) else "stable in the range"


class Explorer:
    """Widgets and their redraw.

    Parameters
    ----------
    params : Params
        The study (cable, first damper and its tuned mode, wind).
    coefficient_sets : mapping of label to Params
        Aerodynamic coefficient sets (e.g. :func:`gallopkit.workbook.coefficient_set_params`).
    position : float, optional
        Initial d/L (default the parameters' first damper).
    coefficient_ratio : float
        Initial c/c_opt (c_opt of Eq. 42 at the current position).
    coefficient_set : str, optional
        Initial set label (default the first).
    cases : sequence of str
        Cases drawn (the first one's system eigenvalues, and the largest real part of each);
        for an inclined damper only those that couple the planes (``full``).
    wind_speed : array_like, optional
        U(z_e) grid of the plot [m/s] (default the parameters'); the critical speeds are
        found by root finding, not on this grid.
    position_range : (float, float)
        Slider range of d/L.
    modal_method : str
        ``exact`` (default: the exact modes with the device, any hardware) or ``asymptotic``.

    Attributes
    ----------
    position, coefficient, coefficient_set : ipywidgets widgets
        The controls (FloatSlider, FloatLogSlider of c/c_opt, Dropdown).
    stiffness, flexible_bracket, support_stiffness, inertance, direction : ipywidgets widgets
        The hardware of the first damper: k [kN/m] (FloatSlider), a flexible bracket
        (Checkbox) of k_s [kN/m] (FloatLogSlider), b [kg] (FloatSlider), the direction
        [deg from y toward x] (FloatSlider).
    speeds, state, error : ipywidgets.HTML
        The critical speeds, the state (d/L, c, hardware, redraws) and the error line.
    image : ipywidgets.Image
        The plot (PNG).
    dataset : xarray.Dataset or None
        The latest state (:func:`explore`); None when the latest state failed.
    figure : matplotlib.figure.Figure or None
        The latest drawing.
    error_message : str
        The one-line error of the latest state ('' when it succeeded).
    redraws : int
        How many states have been computed (including failed ones).
    """

    def __init__(self, params: Params, coefficient_sets: Mapping[str, Params], position: float | None = None,
                 coefficient_ratio: float = 1.0, coefficient_set: str | None = None,
                 cases: Sequence[str] = ("full", "1.i", "1.ii"), wind_speed=None,
                 position_range: tuple[float, float] = (0.01, 0.2), modal_method: str = "exact"):
        import ipywidgets as w

        if not coefficient_sets:
            raise ValueError("coefficient_sets is empty: give at least one set")
        if not params.dampers:
            raise ValueError("params has no damper: the explorer moves a damper")
        self.params = params
        self.sets = dict(coefficient_sets)
        self.cases = tuple(cases)
        self.wind_speed = wind_speed
        self.modal_method = modal_method
        d0 = params.dampers[0]
        position = d0.position if position is None else float(position)
        lo, hi = position_range
        if not (lo <= position <= hi):
            raise ValueError(f"position = {position}: allowed is d/L in the slider range [{lo}, {hi}]")
        if coefficient_set is None:
            coefficient_set = next(iter(self.sets))
        if coefficient_set not in self.sets:
            raise ValueError(f"coefficient_set = {coefficient_set!r}: allowed are {', '.join(self.sets)}")
        if not (coefficient_ratio > 0 and 0.1 <= coefficient_ratio <= 10.0):
            raise ValueError(f"coefficient_ratio = {coefficient_ratio!r}: allowed is c/c_opt from 0.1 to 10")
        style = {"description_width": "11em"}
        layout = w.Layout(width="36em")
        common = {"continuous_update": False, "style": style, "layout": layout}
        self.position = w.FloatSlider(value=position, min=lo, max=hi, step=0.0025, readout_format=".4f",
                                      description="damper d/L", **common)
        self.coefficient = w.FloatLogSlider(value=coefficient_ratio, base=10, min=-1, max=1, step=0.02,
                                            readout_format=".3f", description="c / c_opt", **common)
        self.coefficient_set = w.Dropdown(options=list(self.sets), value=coefficient_set,
                                          description="coefficients", style=style, layout=layout)
        k_kn = d0.stiffness / 1e3
        self.stiffness = w.FloatSlider(value=k_kn, min=min(-1500.0, k_kn), max=max(1500.0, k_kn), step=5.0,
                                       readout_format=".0f", description="spring k [kN/m]", **common)
        self.flexible_bracket = w.Checkbox(value=d0.support_stiffness is not None, description="flexible bracket",
                                           indent=False, layout=w.Layout(width="12em"))
        ks_kn = 1e3 if d0.support_stiffness is None else d0.support_stiffness / 1e3
        self.support_stiffness = w.FloatLogSlider(value=ks_kn, base=10, min=min(1.0, math.log10(ks_kn)),
                                                  max=max(5.0, math.log10(ks_kn)), step=0.05, readout_format=".4g",
                                                  description="bracket k_s [kN/m]",
                                                  disabled=d0.support_stiffness is None, **common)
        self.inertance = w.FloatSlider(value=d0.inertance, min=0.0, max=max(2000.0, d0.inertance), step=10.0,
                                       readout_format=".0f", description="damper mass b [kg]", **common)
        self.direction = w.FloatSlider(value=d0.angle, min=-90.0, max=90.0, step=5.0, readout_format=".0f",
                                       description="direction [deg from y]", **common)
        self.speeds = w.HTML().add_class("gallopkit-speeds")
        self.state = w.HTML().add_class("gallopkit-state")
        self.error = w.HTML().add_class("gallopkit-error")
        self.image = w.Image(format="png", layout=w.Layout(width="42em")).add_class("gallopkit-figure")
        for name in ("position", "coefficient", "coefficient_set", "stiffness", "flexible_bracket",
                     "support_stiffness", "inertance", "direction"):
            getattr(self, name).add_class(f"gallopkit-{name.replace('_', '-')}")
        self.controls = (self.position, self.coefficient, self.coefficient_set, self.stiffness,
                         self.flexible_bracket, self.support_stiffness, self.inertance, self.direction)
        self.widget = w.VBox([
            self.position, self.coefficient, self.coefficient_set,
            w.HTML("<b>damper hardware</b> (exact modes; README, Real dampers)"),
            self.stiffness, w.HBox([self.flexible_bracket, self.support_stiffness]), self.inertance, self.direction,
            self.speeds, self.error, self.state, self.image,
        ]).add_class("gallopkit-explorer")
        self.redraws = 0
        self.dataset = None
        self.figure = None
        self.error_message = ""
        for control in self.controls:
            control.observe(self.redraw, names="value")
        self.redraw()

    def hardware(self) -> dict:
        """The hardware of the sliders, in DamperParams units (N/m, kg, deg)."""
        return {"stiffness": self.stiffness.value * 1e3,
                "support_stiffness": self.support_stiffness.value * 1e3 if self.flexible_bracket.value else None,
                "inertance": float(self.inertance.value), "direction": float(self.direction.value)}

    def critical_speeds(self) -> dict[str, float]:
        """Critical U(z_e) [m/s] of each computed case in the latest state (NaN: stable in the range)."""
        if self.dataset is None:
            return {}
        return {str(c): float(self.dataset.critical_wind_speed.sel(case=c)) for c in self.dataset.case.values}

    def describe(self) -> str:
        """One line: the state and its critical speeds."""
        ds = self.dataset
        if ds is None:
            return f"no result: {self.error_message}"
        a = ds.attrs
        d = a["damper_position"] * self.params.cable.length
        T = self.params.cable.tension
        ks = a["damper_support_stiffness"]
        hw = (f"k = {a['damper_stiffness'] / 1e3:.4g} kN/m (nu = {a['damper_stiffness'] * d / T:.3g}), "
              + ("rigid bracket" if math.isnan(ks) else f"k_s = {ks / 1e3:.4g} kN/m (nu_s = {ks * d / T:.3g})")
              + f", b = {a['damper_inertance']:.4g} kg, direction {a['damper_direction']:g} deg")
        parts = [f"{c}: {_speed_text(u)}" for c, u in self.critical_speeds().items()]
        skipped = f" ({a['skipped_cases']}: not for an inclined damper)" if a["skipped_cases"] else ""
        return (f"d/L = {a['damper_position']:.4f}, c = {a['damper_coefficient']:.4g} N s/m "
                f"({a['coefficient_ratio']:.3f} c_opt), {hw}; {self.coefficient_set.value}, {a['modal_method']} modes; "
                "critical U(z_e): " + ", ".join(parts) + skipped)

    def redraw(self, change=None) -> None:
        """Recompute the state from the widgets and redraw; a state that cannot be computed
        shows its one-line error (and no speeds) until the next good state clears it."""
        self.support_stiffness.disabled = not self.flexible_bracket.value
        self.redraws += 1
        try:
            ds = explore(self.params, self.position.value, self.coefficient.value,
                         self.sets[self.coefficient_set.value], self.cases, self.wind_speed,
                         hardware=self.hardware(), modal_method=self.modal_method)
            fig = explorer_figure(ds)
        except STATE_ERRORS as exc:
            lines = str(exc).strip().splitlines()
            self.error_message = f"{type(exc).__name__}: {lines[0] if lines else ''}"
            self.dataset = self.figure = None
            self.error.value = f'<span style="color:#b00020">{html.escape(self.error_message)}</span>'
            self.speeds.value = ""
        else:
            self.dataset, self.figure, self.error_message = ds, fig, ""
            self.error.value = ""
            spans = [f'<span class="gallopkit-speed" data-case="{html.escape(c)}" data-speed="{u!r}">'
                     f"{html.escape(c)}: {_speed_text(u)}</span>" for c, u in self.critical_speeds().items()]
            self.speeds.value = "<b>critical U(z_e)</b>: " + " &nbsp; ".join(spans)
            self.image.value = png_bytes(fig)
        self.state.value = (f'<small data-redraws="{self.redraws}">{html.escape(self.describe())} '
                            f"[state {self.redraws}]</small>")

    def _ipython_display_(self):
        from IPython.display import display

        display(self.widget)
