r"""The design criteria engineers check for stay cables in wind: pure functions of numbers.

Each function takes floats or numpy arrays (broadcast together) and returns a float for
scalar input, an array otherwise. Invalid input raises :class:`ValueError` with one line
naming the function, the parameter, its value and what is allowed. Sources (the entries of
:mod:`gallopkit.references`; what is recalled rather than checked is said so there and here):

* **Scruton number**, the mass-damping parameter. The form of the stay-cable recommendations,
  PTI DC45.1-18 Eq. (C5.2.3-1) and FHWA-HRT-05-083 (chapter 4, "Minimum Scruton Number"),
  :math:`S_c = m\zeta/(\rho D^2)` (:func:`scruton_number`), and the form of EN 1991-1-4,
  :math:`S_{c,EC} = 2\delta_s m/(\rho b^2)` with the logarithmic decrement
  :math:`\delta_s = 2\pi\zeta`, so :math:`S_{c,EC} = 4\pi S_c` (:func:`eurocode_scruton_number`).
* **Limits on it**: :data:`PTI_SCRUTON_LIMIT` = 10 for smooth cables (rain-wind),
  :data:`PTI_SCRUTON_LIMIT_TREATED` = 5 for pipes with an effective surface treatment
  (helical beads, dimples) proven by tests.
* **Den Hartog's criterion** for single-mode across-wind galloping, quasi-steady:
  :math:`a_G = -(C_D + \mathrm dC_L/\mathrm d\alpha) > 0` is unstable (docs/theory.md (32),
  the paper's Eq. 40) and the onset is where the aerodynamic damping cancels the structural one,
  :math:`\zeta\omega = \rho U b\,a_G/(4m)` (the slope of docs/theory.md (30)):
  :math:`U = 4m\omega\zeta/(\rho b\,a_G)` (:func:`den_hartog_onset`).
* **EN 1991-1-4 Annex E (E.2)**: :math:`v_{CG} = 2 S_{c,EC}\,n\,b/a_G`
  (:func:`eurocode_galloping_onset`), the same number: :math:`2\cdot 4\pi\zeta m/(\rho b^2)
  \cdot n b/a_G = 4\zeta m (2\pi n)/(\rho b\,a_G)`.
* **Dry inclined-cable galloping**, the empirical line of FHWA-HRT-05-083 attributed to Irwin,
  :math:`U/(fD) = c\sqrt{S_c}` with :math:`c = 40` (:func:`irwin_dry_galloping_onset`):
  **unverified** -- the constant and the form are recalled, not found in the report's text.
* **The drag crisis**: with the drag coefficient a function of the Reynolds number, the
  along-wind aerodynamic damping of the quasi-steady model is proportional to
  :math:`2C_D + Re\,\mathrm dC_D/\mathrm dRe` (in place of the :math:`2C_d` of docs/theory.md
  (17)); negative, the along-wind motion is unstable (Macdonald & Larose 2006)
  (:func:`drag_crisis_parameter`).

Examples
--------
>>> round(scruton_number(62.0, 0.002, 1.25, 0.16), 4)
3.875
>>> den_hartog_onset(62.0, 0.002, 0.79, 1.25, 0.16, drag=1.1, lift_slope=0.0)
inf
"""
from __future__ import annotations

import math

import numpy as np

__all__ = [
    "PTI_SCRUTON_LIMIT",
    "PTI_SCRUTON_LIMIT_TREATED",
    "IRWIN_CONSTANT",
    "scruton_number",
    "eurocode_scruton_number",
    "reynolds_number",
    "galloping_factor",
    "den_hartog_onset",
    "eurocode_galloping_onset",
    "irwin_dry_galloping_onset",
    "drag_crisis_parameter",
]

#: Smallest Scruton number m zeta/(rho D^2) recommended for smooth stay cables against
#: rain-wind vibration: PTI DC45.1-18 Eq. (C5.2.3-1) (checked against the PTI's errata sheet
#: of 2019-12-02, which reprints the clause) and FHWA-HRT-05-083, chapter 4 (its web text).
PTI_SCRUTON_LIMIT = 10.0
#: The same for stay pipes with an effective surface treatment (helix, dimples) proven by
#: wind-tunnel tests: PTI DC45.1-18 (commentary C5.2.3.2) and FHWA-HRT-05-083, chapter 4.
PTI_SCRUTON_LIMIT_TREATED = 5.0
#: c of U/(f D) = c sqrt(Sc) for dry inclined-cable galloping, as recalled from FHWA-HRT-05-083
#: (Irwin's proposal): unverified, not found in the report's text.
IRWIN_CONSTANT = 40.0


# ----------------------------------------------------------------------------------------
# Input checks: one line naming the function, the parameter, its value and what is allowed.
def _show(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(func: str, name: str, value, *, lo: float | None = 0.0, strict: bool = True,
            unit: str = "") -> np.ndarray:
    """`value` as a float array, every entry finite and above `lo` (or any finite number when
    `lo` is None); else ValueError."""
    allowed = ("a finite number" if lo is None else
               f"a finite number {'>' if strict else '>='} {lo:g}") + (f" [{unit}]" if unit else "")
    if value is None or isinstance(value, (bool, np.bool_, str, bytes)):
        raise ValueError(f"{func}: {name} = {_show(value)}: allowed is {allowed}")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{func}: {name} = {_show(value)}: allowed is {allowed}") from None
    if a.dtype.kind != "f" or a.size == 0:
        raise ValueError(f"{func}: {name} = {_show(value)}: allowed is {allowed}")
    bad = ~np.isfinite(a)
    if lo is not None:
        bad |= ~(a > lo) if strict else ~(a >= lo)
    if bad.any():
        if a.ndim == 0:
            raise ValueError(f"{func}: {name} = {_show(float(a))}: allowed is {allowed}")
        i = tuple(int(k) for k in np.argwhere(bad)[0])
        raise ValueError(f"{func}: {name}[{', '.join(map(str, i))}] = {_show(float(a[i]))}: allowed is {allowed}")
    return a


def _out(x: np.ndarray, *inputs):
    """A float for all-scalar input, else the array."""
    if all(np.ndim(v) == 0 for v in inputs):
        return float(x)
    return x


# ----------------------------------------------------------------------------------------
def scruton_number(mass_per_length, damping_ratio, air_density, diameter):
    r"""The Scruton number of the stay-cable recommendations, :math:`S_c = m\zeta/(\rho D^2)`.

    PTI DC45.1-18 Eq. (C5.2.3-1) and FHWA-HRT-05-083 (chapter 4); compare with
    :data:`PTI_SCRUTON_LIMIT`. The EN 1991-1-4 form is :func:`eurocode_scruton_number`
    (:math:`4\pi` times this).

    Parameters
    ----------
    mass_per_length : float or array_like
        m [kg/m], > 0.
    damping_ratio : float or array_like
        ζ [-], the ratio to critical damping, >= 0.
    air_density : float or array_like
        ρ [kg/m3], > 0.
    diameter : float or array_like
        D [m], > 0.
    """
    f = "scruton_number"
    m = _number(f, "mass_per_length", mass_per_length, unit="kg/m")
    z = _number(f, "damping_ratio", damping_ratio, strict=False, unit="-")
    rho = _number(f, "air_density", air_density, unit="kg/m3")
    d = _number(f, "diameter", diameter, unit="m")
    return _out(m * z / (rho * d ** 2), mass_per_length, damping_ratio, air_density, diameter)


def eurocode_scruton_number(mass_per_length, damping_ratio, air_density, width):
    r"""The Scruton number of EN 1991-1-4, :math:`S_{c,EC} = 2\delta_s m/(\rho b^2)`, with the
    logarithmic decrement of the structural damping :math:`\delta_s = 2\pi\zeta`:
    :math:`S_{c,EC} = 4\pi m\zeta/(\rho b^2) = 4\pi S_c`.

    Parameters as :func:`scruton_number` (``width`` b [m] in place of D); m is the equivalent
    mass per length of the mode (for a uniform cable, its mass per length).
    """
    f = "eurocode_scruton_number"
    m = _number(f, "mass_per_length", mass_per_length, unit="kg/m")
    z = _number(f, "damping_ratio", damping_ratio, strict=False, unit="-")
    rho = _number(f, "air_density", air_density, unit="kg/m3")
    b = _number(f, "width", width, unit="m")
    delta_s = 2.0 * math.pi * z
    return _out(2.0 * delta_s * m / (rho * b ** 2), mass_per_length, damping_ratio, air_density, width)


def reynolds_number(speed, diameter, kinematic_viscosity):
    r""":math:`Re = U D/\nu` [-] of a wind speed U [m/s] (>= 0) across a diameter D [m] (> 0),
    kinematic viscosity ν [m2/s] (> 0; air about 1.5e-5)."""
    f = "reynolds_number"
    u = _number(f, "speed", speed, strict=False, unit="m/s")
    d = _number(f, "diameter", diameter, unit="m")
    nu = _number(f, "kinematic_viscosity", kinematic_viscosity, unit="m2/s")
    return _out(u * d / nu, speed, diameter, kinematic_viscosity)


def galloping_factor(drag, lift_slope):
    r"""Den Hartog's factor :math:`a_G = -(C_D + \mathrm dC_L/\mathrm d\alpha)` [-] (slope per
    radian): > 0 is unstable across the wind (docs/theory.md (32), :math:`C_d + C_l' < 0`).
    The EN-style sign: the negative of the criterion value C_d + C_l' of
    :func:`gallopkit.aerodynamics.aero.den_hartog`."""
    f = "galloping_factor"
    cd = _number(f, "drag", drag, lo=None)
    cl = _number(f, "lift_slope", lift_slope, lo=None, unit="1/rad")
    return _out(-(cd + cl), drag, lift_slope)


def _onset(numerator: np.ndarray, a_g: np.ndarray) -> np.ndarray:
    """numerator / a_G where a_G > 0; inf (no onset: stable at every speed) where a_G <= 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a_g > 0.0, numerator / np.where(a_g > 0.0, a_g, 1.0), np.inf)


def den_hartog_onset(mass_per_length, damping_ratio, frequency, air_density, width, drag, lift_slope):
    r"""Onset wind speed of single-mode across-wind galloping, quasi-steady (Den Hartog):
    :math:`U = 4m\omega\zeta/(\rho b\,a_G)`, :math:`\omega = 2\pi f`,
    :math:`a_G = -(C_D + \mathrm dC_L/\mathrm d\alpha)`.

    From the growth rate :math:`\mathrm{Re}\,\lambda = -\zeta\omega - \rho U b (C_d + C_l')/(4m)`
    of one across-wind mode (docs/theory.md (30), constant coefficients; (32) the sign
    criterion). Where :math:`a_G \le 0` the mode is stable at every wind speed and the result
    is ``inf`` -- never a finite number; with ζ = 0 and :math:`a_G > 0` it is 0.

    Parameters
    ----------
    mass_per_length : m [kg/m], > 0.
    damping_ratio : ζ [-], >= 0 (structural, of this mode).
    frequency : f [Hz], > 0.
    air_density : ρ [kg/m3], > 0.
    width : b [m], > 0 (the reference width of the coefficients).
    drag : C_D [-], any finite number.
    lift_slope : dC_L/dα [1/rad], any finite number.

    Returns
    -------
    float or ndarray
        U [m/s], ``inf`` where :math:`a_G \le 0`.
    """
    f = "den_hartog_onset"
    m = _number(f, "mass_per_length", mass_per_length, unit="kg/m")
    z = _number(f, "damping_ratio", damping_ratio, strict=False, unit="-")
    n = _number(f, "frequency", frequency, unit="Hz")
    rho = _number(f, "air_density", air_density, unit="kg/m3")
    b = _number(f, "width", width, unit="m")
    cd = _number(f, "drag", drag, lo=None)
    cl = _number(f, "lift_slope", lift_slope, lo=None, unit="1/rad")
    a_g = -(cd + cl)
    u = _onset(4.0 * m * (2.0 * math.pi * n) * z / (rho * b), a_g)
    return _out(u, mass_per_length, damping_ratio, frequency, air_density, width, drag, lift_slope)


def eurocode_galloping_onset(mass_per_length, damping_ratio, frequency, air_density, width, galloping_factor):
    r"""Onset wind velocity of galloping of EN 1991-1-4, Annex E (E.2):
    :math:`v_{CG} = 2 S_{c,EC}\,n\,b/a_G`, :math:`S_{c,EC} = 4\pi m\zeta/(\rho b^2)`
    (:func:`eurocode_scruton_number`).

    With :math:`a_G = -(C_D + \mathrm dC_L/\mathrm d\alpha)` this is :func:`den_hartog_onset`
    exactly: :math:`2\cdot 4\pi\zeta m/(\rho b^2)\cdot n b/a_G = 4\zeta m\omega/(\rho b\,a_G)`.
    The standard tabulates :math:`a_G` for sections (its Table E.7); the annex's form and
    numbering are recalled, not checked against the standard. ``inf`` where :math:`a_G \le 0`.

    Parameters
    ----------
    mass_per_length, damping_ratio, frequency, air_density, width : as :func:`den_hartog_onset`
        (n = frequency [Hz] of the across-wind mode, m its equivalent mass per length).
    galloping_factor : a_G [-], any finite number.
    """
    f = "eurocode_galloping_onset"
    m = _number(f, "mass_per_length", mass_per_length, unit="kg/m")
    z = _number(f, "damping_ratio", damping_ratio, strict=False, unit="-")
    n = _number(f, "frequency", frequency, unit="Hz")
    rho = _number(f, "air_density", air_density, unit="kg/m3")
    b = _number(f, "width", width, unit="m")
    a_g = _number(f, "galloping_factor", galloping_factor, lo=None)
    sc = eurocode_scruton_number(m, z, rho, b)  # inputs checked above
    v = _onset(2.0 * sc * n * b, a_g)
    return _out(v, mass_per_length, damping_ratio, frequency, air_density, width, galloping_factor)


def irwin_dry_galloping_onset(frequency, diameter, scruton, c=IRWIN_CONSTANT):
    r"""Onset of dry inclined-cable galloping by the empirical line :math:`U/(fD) = c\sqrt{S_c}`,
    :math:`S_c = m\zeta/(\rho D^2)` (:func:`scruton_number`, the form FHWA-HRT-05-083 plots its
    instability data against).

    **Unverified**: the line and ``c = 40`` are recalled as Irwin's proposal that
    FHWA-HRT-05-083 adopts; neither the constant nor which Scruton number it uses was found
    in the report's text. Treat the result as indicative until checked.

    Parameters
    ----------
    frequency : f [Hz], > 0.
    diameter : D [m], > 0.
    scruton : S_c = m ζ/(ρ D²) [-], >= 0.
    c : float, > 0 (default :data:`IRWIN_CONSTANT`).

    Returns
    -------
    float or ndarray
        U [m/s].
    """
    f = "irwin_dry_galloping_onset"
    n = _number(f, "frequency", frequency, unit="Hz")
    d = _number(f, "diameter", diameter, unit="m")
    sc = _number(f, "scruton", scruton, strict=False, unit="-")
    k = _number(f, "c", c)
    return _out(k * n * d * np.sqrt(sc), frequency, diameter, scruton, c)


def drag_crisis_parameter(reynolds, drag, drag_reynolds_slope):
    r""":math:`2C_D + Re\,\mathrm dC_D/\mathrm dRe` [-], the along-wind aerodynamic damping
    factor of the quasi-steady model with a Reynolds-number-dependent drag.

    A small along-wind velocity :math:`\dot q_x` changes the relative speed and so both the
    dynamic pressure and, through :math:`Re = UD/\nu`, the drag coefficient:
    :math:`\partial(C_D(Re)\,U^2)/\partial U = U\,(2C_D + Re\,\mathrm dC_D/\mathrm dRe)`. Negative
    (the drag falling faster than :math:`Re^{-2}`, in the drag crisis) the along-wind
    aerodynamic damping is negative: the dry-galloping instability of Macdonald & Larose
    (2006, 2008).

    Parameters
    ----------
    reynolds : Re [-], > 0.
    drag : C_D [-], any finite number.
    drag_reynolds_slope : dC_D/dRe [-], any finite number.
    """
    f = "drag_crisis_parameter"
    re = _number(f, "reynolds", reynolds)
    cd = _number(f, "drag", drag, lo=None)
    s = _number(f, "drag_reynolds_slope", drag_reynolds_slope, lo=None)
    return _out(2.0 * cd + re * s, reynolds, drag, drag_reynolds_slope)
