"""A study's structure: its devices with resolved coefficients (tuning), the cable's
finite-element discretisation and FE modes, the frames of each modal method and the modal
basis of each galloping case (the adapter from parameters to the cable theory below)."""
