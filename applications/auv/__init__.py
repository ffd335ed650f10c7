"""Chapter 5 of the thesis: waypoint path following of the HippoCampus micro AUV with nonlinear RHSC.

* :mod:`.model` -- the 13-state model (5.1)-(5.6), (5.20), inner loops (5.9)-(5.11), the Euler
  prediction model (5.13) with analytic Jacobians, the RK4 plant of section 5.4;
* :mod:`.path` -- the waypoint path (5.7)-(5.8): tangents, closest segment, cross-track error;
* :mod:`.experiment` -- the controller (5.14)-(5.19) and the closed loops of section 5.4,
  table 5.2 (default solver: rhsc_nonlinear's SQP with DAQP subproblems, ``SETTINGS``; scipy's
  SLSQP as ``SLSQP_SETTINGS``);
* :mod:`.cache` -- the cached runs of ``results/`` read by the thesis harness and the figures;
* :mod:`.cli` -- ``python -m applications auv``.

Built on the public API of ``rhsc_nonlinear`` and ``rhsc_core`` only.
"""
