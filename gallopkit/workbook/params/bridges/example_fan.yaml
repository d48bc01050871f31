name: example-fan-bridge
description: >-
  An illustrative three-span fan-type cable-stayed bridge (two pylons, one central plane of
  stays, 80 stays), generated from the inputs below; not a particular bridge.
bridge:
  geometry:
    type: fan
    pylons: 2
    main_span: 520.0             # m (illustrative)
    side_span: 225.0             # m (illustrative)
    stays_per_side: 20
    first_anchor: 15.0           # m from the pylon to the shortest stay's deck anchor (illustrative)
    main_spacing: 12.0           # m, deck anchor spacing, main span (illustrative)
    side_spacing: 10.5           # m, side span (illustrative)
    pylon_anchor_bottom: 72.0    # m above the deck, the shortest stay's pylon anchorage (illustrative)
    pylon_anchor_top: 110.0      # m above the deck, the longest stay's (illustrative)
    deck_height: 45.0            # m above the ground or water (illustrative)
    deck_load: 200.0e3           # N/m, dead load of the deck (illustrative)
    cable_planes: 1
    strand_area: 150.0e-6        # m2   prEN 10138-3 Y1860S7, 15.7 mm (VSL strand properties sheet)
    strand_breaking_load: 279.0e3   # N  same source
    strand_mass: 1.172           # kg/m same source
    utilisation: 0.45            # dead-load tension / breaking load (illustrative; PTI DC45.1 allows 0.45 under service loads)
    mass_factor: 1.15            # sheath, wax and pipe over the strands' mass (illustrative)
    diameter_per_sqrt_strand: 0.026   # m: pipe diameter 0.026 sqrt(strands) (illustrative)
    source: illustrative inputs of the gallopkit example (docs/bridges.md); strand data prEN 10138-3 Y1860S7 15.7 mm
cable:
  structural_damping_ratio: 0.0005   # inherent damping of every mode (illustrative)
design:
  wind_speed: 45.0               # m/s at the reference height (illustrative design speed)
  scruton_min: 10.0              # PTI DC45.1-18 / FHWA-HRT-05-083
  scruton_modes: 4               # the limit applied to modes 1-4 of each damped plane (illustrative)
  yaw: {start: 0.0, stop: 180.0, count: 19}
  damper_position: {height: 4.0} # m above the deck anchorage (illustrative)
  coefficients: {start: 0.01, stop: 2.0, count: 20, rtol: 0.02}   # x c_opt,1 of mode 1, past its optimum; c to 2 %
dampers:                         # installed: a pair of dashpots (in-plane y and out-of-plane x)
  - {plane: y, position: 0.02, coefficient: optimal}
  - {plane: x, position: 0.02, coefficient: optimal}
wind:
  profile: log
  roughness_length: 0.05         # m, open water (illustrative)
  reference_height: 10.0
  air_density: 1.25
aerodynamics:                    # the paper's ice-accreted cable
  source: Gjelstrup et al. (2012), ice-accreted cable
  drag: 0.95
  lift: 0.23
  drag_slope: 1.77
  lift_slope: -2.43
analysis:
  n_modes: 10
  modal_method: exact
  cases: [full]
  wind_speed: {start: 0.0, stop: 100.0, step: 0.5}
