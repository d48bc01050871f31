"""The wind and the quasi-steady aerodynamics: the wind profile along the cable, the geometry
of the wind relative to the cable (yaw, flow angle) and the aerodynamic damping."""
