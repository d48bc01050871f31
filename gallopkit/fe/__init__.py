"""The independent check: the full-order finite-element model of the cable in both planes,
with no mode shapes (docs/theory.md, "The FE verification model"). Its eigenvalues at one
wind speed (:mod:`.eigen`), its critical wind speed with Richardson extrapolation over
nested meshes (:mod:`.critical`) and the modal analysis's convergence against it
(:mod:`.convergence`); the discretisation itself is :mod:`gallopkit.structure.cablefe` and
:mod:`gallopkit.structure.femodel`, shared with the FE modal basis."""
from gallopkit.fe.convergence import convergence_study
from gallopkit.fe.critical import CONVERGENCE_ORDER, FECriticalSpeed, critical_wind_speed_fe, default_elements
from gallopkit.fe.eigen import assemble_fe, band_edges, fe_eigenvalues

__all__ = ["assemble_fe", "band_edges", "fe_eigenvalues", "FECriticalSpeed", "critical_wind_speed_fe",
           "default_elements", "convergence_study", "CONVERGENCE_ORDER"]
