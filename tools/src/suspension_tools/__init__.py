"""The Python tools of the VehiclePassenger / HinfController repository (distribution
``suspension-tools``, installed into .venv by scripts/setup-venv.sh).

* :mod:`suspension_tools.reproduce`: the paper's section 4 reproduced with the FMUs
  (``suspension-reproduce``, ``python -m suspension_tools.reproduce``; reproduce/README.md).
* :mod:`suspension_tools.study`: design studies on dask (``suspension-study``,
  ``python -m suspension_tools.study``; study/README.md).
* :mod:`suspension_tools.cosim`: the closed loop of both FMUs stepped through fmpy
  (``run_loop``), which both run.
* :mod:`suspension_tools.ridecomfort`: ISO 2631-1 frequency weightings and ISO 8608 road
  profiles (ridecomfort/README.md).
* :mod:`suspension_tools.checkout`: where the checkout's build outputs are (dist/, target/).
"""
