r"""Write params/dry_cable_cd.csv: the drag of a smooth circular cylinder through the drag crisis.

The table is the published curve fit of P. Sharpe's repository CylinderDragFits (its README.md,
"TL;DR: The Model": formula and constants, transcribed here unchanged), evaluated at
:data:`N_POINTS` log-spaced Reynolds numbers from 1e4 to 1e6. With ``x = log10(Re)``

.. math:: \log_{10} C_D = A(x)\,(1 - s(x)) + B(x)\,s(x),\qquad
          s = \frac{1}{1 + e^{-c_{sigh}(x - c_{sigc})}},

    A = \log_{10}\bigl(10^{c_{sub0} x + c_{sub1}} + c_{sub2} + c_{sub3} x\bigr),\qquad
    B = c_{sup0} + \frac{c_{supscl}}{c_{suph}} \ln\bigl(e^{c_{suph}(c_{supc} - x)} + 1\bigr).

A is the subcritical fit, B the supercritical one, s the logistic blend between them. The
fit's own derivative (:func:`log10_drag_slope`, differentiated here by hand and checked
against finite differences in tests/test_criteria.py) gives ``Re dC_D/dRe = C_D dlog10C_D/dx``
and the drag-crisis parameter ``2 C_D + Re dC_D/dRe`` (:func:`gallopkit.galloping.criteria.drag_crisis_parameter`).

Run ``python tools/make_dry_cable_table.py`` to rewrite the file; ``--check`` only compares.
tests/test_criteria.py checks that the file equals :func:`table_text` byte for byte.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The table, in the packaged parameter folder (params/ is a link to it).
TABLE = ROOT / "gallopkit" / "workbook" / "params" / "dry_cable_cd.csv"

#: Where the fit is published.
REPOSITORY = "https://github.com/peterdsharpe/CylinderDragFits"
COMMIT = "c4bbeec4094d64cc786fccb1a0dad1614c38ff61"

#: The fit's constants, as its README.md gives them (commit :data:`COMMIT`; unchanged since
#: the README first gave them, commit 69093324cbe0bdc045dd4e34ee900302988e3bed).
CONSTANT_TEXT = {
    "csigc": "5.5766722118597247",
    "csigh": "23.7460859935990563",
    "csub0": "-0.6989492360435040",
    "csub1": "1.0465189382830078",
    "csub2": "0.7044228755898569",
    "csub3": "0.0846501115443938",
    "csup0": "-0.0823564417206403",
    "csupc": "6.8020230357616764",
    "csuph": "9.9999999999999787",
    "csupscl": "-0.4570690347113859",
}
#: The constants as floats.
CONSTANTS = {k: float(v) for k, v in CONSTANT_TEXT.items()}

#: Rows of the table, 60 per decade: Re_i = 10**(RE_MIN_LOG10 + i (RE_MAX_LOG10 - RE_MIN_LOG10)/(N_POINTS - 1)),
#: about nine inside the drag crisis.
N_POINTS = 121
RE_MIN_LOG10 = 4.0
RE_MAX_LOG10 = 6.0
#: Significant digits written (well above the fit's accuracy; few enough that the last digit
#: does not depend on the platform's libm).
DIGITS = 8


def _parts(x: float) -> tuple[float, float, float]:
    c = CONSTANTS
    s = 1.0 / (1.0 + math.exp(-c["csigh"] * (x - c["csigc"])))
    a = math.log10(10.0 ** (c["csub0"] * x + c["csub1"]) + c["csub2"] + c["csub3"] * x)
    b = c["csup0"] + c["csupscl"] / c["csuph"] * math.log(math.exp(c["csuph"] * (c["csupc"] - x)) + 1.0)
    return s, a, b


def log10_drag(x: float) -> float:
    """log10 C_D at x = log10 Re: the published formula."""
    s, a, b = _parts(x)
    return a * (1.0 - s) + b * s


def log10_drag_slope(x: float) -> float:
    """d log10 C_D / d log10 Re of the published formula (its exact derivative)."""
    c = CONSTANTS
    s, a, b = _parts(x)
    p = 10.0 ** (c["csub0"] * x + c["csub1"])
    g = p + c["csub2"] + c["csub3"] * x
    da = (math.log(10.0) * c["csub0"] * p + c["csub3"]) / (g * math.log(10.0))
    e = math.exp(c["csuph"] * (c["csupc"] - x))
    db = -c["csupscl"] * e / (e + 1.0)
    ds = c["csigh"] * s * (1.0 - s)
    return da * (1.0 - s) + db * s + (b - a) * ds


def drag(reynolds: float) -> float:
    """C_D(Re) of the fit."""
    return 10.0 ** log10_drag(math.log10(reynolds))


def drag_reynolds_slope(reynolds: float) -> float:
    """dC_D/dRe of the fit [-]: C_D (d log10 C_D / d log10 Re) / Re."""
    x = math.log10(reynolds)
    return drag(reynolds) * log10_drag_slope(x) / reynolds


def crisis_parameter(reynolds: float) -> float:
    """2 C_D + Re dC_D/dRe = C_D (2 + d log10 C_D / d log10 Re) of the fit."""
    return drag(reynolds) * (2.0 + log10_drag_slope(math.log10(reynolds)))


def crisis_range(lo: float = 1e4, hi: float = 1e6, n: int = 20001) -> tuple[float, float]:
    """(Re_start, Re_end) between which 2 C_D + Re dC_D/dRe < 0: the two sign changes of
    2 + d log10 C_D/d log10 Re on [lo, hi], each refined by bisection to 1e-12 in log10 Re."""
    f = lambda x: 2.0 + log10_drag_slope(x)  # noqa: E731
    xs = [math.log10(lo) + (math.log10(hi) - math.log10(lo)) * i / (n - 1) for i in range(n)]
    roots = []
    for x0, x1 in zip(xs, xs[1:]):
        if (f(x0) < 0.0) != (f(x1) < 0.0):
            a, b = x0, x1
            while b - a > 1e-12:
                m = 0.5 * (a + b)
                a, b = (m, b) if (f(m) < 0.0) == (f(a) < 0.0) else (a, m)
            roots.append(0.5 * (a + b))
    if len(roots) != 2:
        raise RuntimeError(f"expected one negative interval of 2 C_D + Re dC_D/dRe, found sign changes at {roots}")
    return 10.0 ** roots[0], 10.0 ** roots[1]


def reynolds_numbers() -> list[float]:
    """The table's Reynolds numbers."""
    step = (RE_MAX_LOG10 - RE_MIN_LOG10) / (N_POINTS - 1)
    return [10.0 ** (RE_MIN_LOG10 + i * step) for i in range(N_POINTS)]


def _g(v: float) -> str:
    return f"{v:.{DIGITS}g}"


def table_text() -> str:
    """The whole CSV file: commented provenance, then ``reynolds,drag,lift`` rows."""
    r0, r1 = crisis_range()
    head = [
        "Drag of a smooth circular cylinder in cross-flow against the Reynolds number Re = U D / nu,",
        "through the drag crisis; the aerodynamics.table of params/dry_cable.yaml.",
        f"Source: P. Sharpe, CylinderDragFits, {REPOSITORY}, README.md (section 'TL;DR: The Model')",
        f"at commit {COMMIT}; licence: MIT (the repository's LICENSE file).",
        "Fitted (by its author, MATLAB nonlinear least squares, createFits.m) to the points of the repository's",
        "Fig_from_incompressible_flow_wiley.csv: 247 (log10 Re, log10 C_D) pairs digitised from the C_D(Re)",
        "figure of R. L. Panton, Incompressible Flow, 4th edition (Wiley), log10 Re from -0.93 to 6.93.",
        "Formula, x = log10(Re), transcribed unchanged:",
        "  log10(C_D) = A (1 - s) + B s,  s = 1/(1 + exp(-csigh (x - csigc))),",
        "  A = log10(10^(csub0 x + csub1) + csub2 + csub3 x),",
        "  B = csup0 + csupscl/csuph ln(exp(csuph (csupc - x)) + 1)",
        "Constants (as the README gives them): " + ", ".join(f"{k} = {v}" for k, v in list(CONSTANT_TEXT.items())[:4]) + ",",
        "  " + ", ".join(f"{k} = {v}" for k, v in list(CONSTANT_TEXT.items())[4:]),
        f"Rows: {N_POINTS} Reynolds numbers log-spaced from 1e4 to 1e6 (60 per decade), {DIGITS} significant digits,",
        "written by tools/make_dry_cable_table.py (which regenerates this file byte for byte).",
        "lift = 0 on every row: the section is axisymmetric, the mean flow about it symmetric about the wind",
        "direction, so no mean force acts across the wind at any angle of attack (dC_L/dalpha = 0 too);",
        "an asymmetric steady lift near the critical Re, as wind-tunnel tests of cylinders have reported,",
        "is not in the fit and not in this table.",
        f"Drag crisis: 2 C_D + Re dC_D/dRe < 0 (the fit's own derivative) for {_g(r0)} < Re < {_g(r1)}.",
        "A smooth laboratory cylinder in smooth flow: the surface and turbulence of a real stay shift the",
        "crisis; the table is not a measurement of a stay pipe.",
    ]
    lines = ["# " + h for h in head] + ["reynolds,drag,lift"]
    lines += [f"{_g(re)},{_g(drag(re))},0" for re in reynolds_numbers()]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare the file with the fit, write nothing")
    args = ap.parse_args(argv)
    text = table_text()
    if args.check:
        same = TABLE.is_file() and TABLE.read_text(encoding="utf-8") == text
        print(f"{TABLE}: {'up to date' if same else 'differs from the fit'}")
        return 0 if same else 1
    TABLE.write_text(text, encoding="utf-8", newline="\n")
    r0, r1 = crisis_range()
    print(f"wrote {TABLE} ({N_POINTS} rows); 2 C_D + Re dC_D/dRe < 0 for {r0:.6g} < Re < {r1:.6g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
