"""The thesis figures: one module per figure, run from the repository root.

Every module follows one convention (see :mod:`figures._style`): ``make(outdir)`` draws its
figure(s) into ``outdir`` and returns the path(s) written; the closed-loop figures also have
``run()``, the simulation they draw, and accept its result (``make(outdir, loops)``), so that
the thesis harness (``python -m thesis``) simulates once.  Importing a module does no work.

    .venv/bin/python -m figures.fig_4_1 [OUTDIR]     # default OUTDIR: this folder

The figures use the public API of ``invsets``, ``rhsc_linear`` and ``rhsc_nonlinear`` only.
"""
