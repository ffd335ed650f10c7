"""Chapter 7 of the thesis: the ISO 3888-2 severe double lane change with nonlinear RHSC steering,
a PI speed loop and UKF-SLAM perception (figures 7.5-7.8).

* :mod:`.model` -- the dynamic bicycle model with Pacejka tyres (7.1)-(7.11), table 7.2, the
  Euler model with analytic Jacobians and the 10 ms RK4 plant;
* :mod:`.track` -- ISO 3888-2 and user-given cone layouts, LIDAR emulation, gate detection, the
  piecewise-affine path and the reference sequence (7.24), the cone-hit check;
* :mod:`.controller` -- the speed loop (7.51) and the steering RHSC (7.25)/(7.26);
* :mod:`.estimation` -- the UKF and the UKF-SLAM of algorithm 5;
* :mod:`.experiment` -- the closed loop of section 7.5.2;
* :mod:`.cli` -- ``python -m applications lane_change``.

Built on the public API of ``rhsc_nonlinear``, ``rhsc_core`` and ``invsets`` only.
"""
