"""Keeping pybullet's C++ chatter off the user's terminal.

pybullet's core prints straight to file descriptor 1 from C++ — the EGL plugin's OpenGL
vendor lines when it loads, "Destroy EGL OpenGL window." when it unloads — where Python's
``sys.stdout`` redirection cannot reach. :func:`native_stdout_silenced` points fd 1 at
``/dev/null`` for the duration of such a call, flushing both Python's and C's buffers
first so nothing of ours is lost or reordered.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager


def _flush_c_stdio() -> None:
    # Without a libc to reach there is nothing buffered to lose.
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None).fflush(None)


@contextmanager
def native_stdout_silenced() -> Iterator[None]:
    """Discard what native code writes to fd 1 inside the block (Python's output is flushed first)."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # stdout is not a real file (a test capture): nothing to silence
        yield
        return
    sys.stdout.flush()
    _flush_c_stdio()
    saved = os.dup(fd)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
        yield
    finally:
        _flush_c_stdio()
        os.dup2(saved, fd)
        os.close(saved)
        os.close(devnull)
