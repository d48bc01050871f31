"""Galloping: the system of modal equations with the aerodynamic damping, its eigenvalues over
the wind speeds, the onset search, the critical wind speed, the closed forms and the codes'
criteria."""
