"""Chapter 6: engine cold-start control, RHSC (6.19)/(6.23) against delta-input MPC (6.25).

* :mod:`applications.engine.model` -- the mean-value model (6.1)-(6.17), analytic Jacobians;
* :mod:`applications.engine.scenario` -- references, initial state, both controllers, the run;
* :mod:`applications.engine.scoring` -- tables 6.1 and 6.2 and the thesis' values;
* :mod:`applications.engine.tuning` -- one tuning procedure for both controllers;
* :mod:`applications.engine.cli` -- ``python -m applications engine [--json PATH] [--retune]``.

Every substitute for a gap of the thesis is marked [S] next to the thesis' own numbers
(``NOTES.md`` lists them).
"""
