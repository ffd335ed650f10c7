"""Silencing C-level output: run a call with a file descriptor pointed at ``/dev/null``.

cddlib reports a stalled criss-cross run ("max number ... of pivots performed") with a line on
the C standard error (file descriptor 2) before it returns an undecided status, and the first
HiGHS instance of a process prints a banner on the C standard output (descriptor 1).  The
callers settle both cases themselves, so the lines are noise.  Caveat: another thread writing
to the same descriptor at that moment loses its output."""

from __future__ import annotations

import os
import sys

_devnull_fd: list = []  # one descriptor on os.devnull, opened on first use


def silenced(fd: int, fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` with file descriptor ``fd`` (1 or 2) sent to ``/dev/null`` for the call.

    Where the descriptor cannot be redirected (closed, or no ``/dev/null``) the call runs
    unchanged.  Costs under a microsecond of system calls."""
    try:
        if not _devnull_fd:
            _devnull_fd.append(os.open(os.devnull, os.O_WRONLY))
        saved = os.dup(fd)
    except OSError:
        return fn(*args, **kwargs)
    try:
        stream = sys.stderr if fd == 2 else sys.stdout
        if stream is not None:
            stream.flush()
        os.dup2(_devnull_fd[0], fd)
        return fn(*args, **kwargs)
    finally:
        os.dup2(saved, fd)
        os.close(saved)
