"""The paper the workbook recreates: its citation, the numbers it publishes and its words.

Every value here names the place in the paper it comes from. The studies and tables compare
against the same numbers and words as data, the ``reference:`` block of ``params/paper.yaml``
(:class:`gallopkit.parameters.schema.ReferenceParams`; a test keeps the two equal), so that a file of
another cable, without the block, is compared against nothing. The inputs the paper does not state
(:data:`INFERRED_INPUTS`) are gallopkit's, with the reasoning in docs/theory.md.

The coefficient sets of other papers (Gjelstrup et al. 2012, Richardson 1988) are data in
their parameter files (``aerodynamics.source`` names each), not here.
"""
from __future__ import annotations

from gallopkit.references import PAPER_KEY, REFERENCES, full

__all__ = [
    "PAPER_TITLE",
    "PAPER_CITATION",
    "FIG4_CASES",
    "FIG5_CASES",
    "PAPER_FIG3",
    "PAPER_FIG4",
    "PAPER_FIG5",
    "PAPER_PLANE_COUPLING",
    "INFERRED_INPUTS",
]

#: The paper's title (from :mod:`gallopkit.references`).
PAPER_TITLE = REFERENCES[PAPER_KEY].title
#: The paper's full citation, from :mod:`gallopkit.references` (which says what of it is not
#: established); recorded in every figure.
PAPER_CITATION = full(PAPER_KEY)

#: The cases of the paper's Fig. 4 and Fig. 5, in the order of its legends.
FIG4_CASES = ("1.i", "1.ii", "2.ii", "2.iii")
FIG5_CASES = ("1.i", "1.ii", "1.i.r", "1.ii.r")

#: Fig. 3, case 1.i: where the predominantly across-wind system modes go unstable
#: (Application section, on Fig. 3).
PAPER_FIG3 = "unstable for U(z_e) >= 70 m/s"
#: Fig. 4, the cases with the damper: what the paper reads from the figure (Application
#: section, on Fig. 4).
PAPER_FIG4 = {"1.i": "unstable from 70 m/s", "1.ii": "stable up to 80 m/s"}
#: Fig. 5: the critical U(z_e) [m/s] the paper reads from the figure, to 1 m/s (Application
#: section, on Fig. 5).
PAPER_FIG5 = {"1.i": 70.0, "1.ii": 80.0, "1.i.r": 73.0, "1.ii.r": 85.0}
#: The paper's words on plane coupling for each coefficient set it names, keyed by
#: (C_d, C_l, C_d', C_l'): its own set (Application section, on Fig. 4) and the two sets of
#: its closing paragraph on plane coupling (Application section), where it calls coupling
#: beneficial for both, the second by the same argument as the first.
PAPER_PLANE_COUPLING = {
    (0.95, 0.23, 1.77, -2.43): "detrimental (Fig. 4: 1.i gallops from 70 m/s, 1.ii is stable up to 80 m/s)",
    (0.99, 0.13, -0.96, -1.26): "beneficial",
    (1.07, 0.6, 1.06, -1.39): "beneficial (which reads as a slip, docs/theory.md, the paper's application)",
}

#: Inputs the paper does not state, inferred so that its four critical speeds are reproduced
#: (docs/theory.md, the paper's application): parameter key -> (unit, what it is).
INFERRED_INPUTS = {
    "cable.anchorage_height": ("m", "height of the lower anchorage (z = 0) above ground"),
    "wind.air_density": ("kg/m3", "air density"),
}
