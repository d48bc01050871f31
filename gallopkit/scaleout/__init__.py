"""Many computations at once: parameter sweeps on dask, wind roses over yaw, whole bridges."""
