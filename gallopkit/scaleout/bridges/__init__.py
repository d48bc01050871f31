"""Whole bridges: every stay, every wind direction, the damper each stay needs (the Bridges page of the docs).

- :mod:`gallopkit.bridges.spec`: the bridge study file (cable table or generator, design);
- :mod:`gallopkit.bridges.geometry`: the fan generator (G1)-(G4);
- :mod:`gallopkit.bridges.stay`: one stay (critical speeds over yaw, Scruton numbers, sizing);
- :mod:`gallopkit.bridges.run`: the run on dask.distributed, streamed and resumable.
"""
from .run import bridge_dataset, run_bridge, summary_rows, summary_text
from .spec import Bridge, Stay, load_bridge, read_cable_table
from .stay import solve_stay

__all__ = ["Bridge", "Stay", "load_bridge", "read_cable_table", "run_bridge", "bridge_dataset", "solve_stay",
           "summary_rows", "summary_text"]
