"""The thesis' applications, chapters 5-7, on the public API of the libraries only.

* :mod:`applications.auv` -- chapter 5: waypoint path following of the HippoCampus micro AUV;
* :mod:`applications.engine` -- chapter 6: engine cold-start control, RHSC against delta-input MPC;
* :mod:`applications.lane_change` -- chapter 7: the ISO 3888-2 double lane change with UKF-SLAM.

Run from the repository root: ``.venv/bin/python -m applications <chapter> [options]``.  Like
``thesis/`` and ``figures/``, this package is not installed; it sits above the libraries
(``invsets``, ``rhsc_core``, ``rhsc_linear``, ``rhsc_nonlinear``), which never import it, and
below the thesis harness, which does.
"""
