"""Silence what native code prints on the process's stdout.

pybullet's C++ core writes "argv[0]=" to file descriptor 1 whenever a client connects, which
clutters printed tables and piped output. Python-level redirection cannot catch it; this swaps
the descriptor itself for the duration of a block. (Its import banner goes to stderr and is
left alone.)
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator

__all__ = ["native_stdout_silenced"]


@contextlib.contextmanager
def native_stdout_silenced() -> Iterator[None]:
    """Point file descriptor 1 at the null device inside the block (a no-op when stdout has no
    descriptor, e.g. under some capture tools)."""
    try:
        fd = sys.__stdout__.fileno() if sys.__stdout__ is not None else None
    except (AttributeError, OSError, ValueError):
        fd = None
    if fd is None:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
            yield
            with contextlib.suppress(Exception):  # flush C stdio before the descriptor returns
                ctypes.CDLL(None).fflush(None)
    finally:
        os.dup2(saved, fd)
        os.close(saved)
