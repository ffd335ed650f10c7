"""The thesis reproduction: every set and closed loop of the thesis' examples against its numbers.

Run from the repository root (this package is not installed, like ``figures/``)::

    .venv/bin/python -m thesis [--figdir DIR]      # what ./run.sh does

It prints the table *quantity · thesis · computed · ✓/✗* and writes the thesis figures
(default ``figures/``); the exit status is 1 if a row disagrees, 2 if ``--figdir`` cannot be
written.  It sits on top of every layer (geometry <- invariance <- sliding sets <- controllers
<- applications <- this harness and the figures); nothing in the libraries imports it.

* :mod:`thesis.report` -- :class:`~thesis.report.Row` and :func:`~thesis.report.format_table`;
* :mod:`thesis.sets` -- the sets of sections 3.5, 4.4.1, 4.4.2, figures 3.5, 4.1, 4.2, 4.5;
* :mod:`thesis.linear` -- the closed loops of section 4.4, figures 4.3, 4.4, 4.6, 4.7;
* :mod:`thesis.nonlinear` -- the oscillator's closed loop of section 3.5, figure 3.6.

Each part has ``thesis_rows(figdir) -> list[Row]``; importing this package does no work.
"""
