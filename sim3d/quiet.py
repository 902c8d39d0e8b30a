"""Silence C++ libraries that print past Python's sys.stdout and sys.stderr (JSBSim's banner on
stdout, PyBullet's build time on stderr): they write to file descriptors 1 and 2 directly."""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator

_LIBC = ctypes.CDLL(None)


@contextlib.contextmanager
def quiet_native(fds: tuple[int, ...] = (1,)) -> Iterator[None]:
    """Send what native code writes to `fds` (1 stdout, 2 stderr) to /dev/null meanwhile."""
    sys.stdout.flush()
    sys.stderr.flush()
    null = os.open(os.devnull, os.O_WRONLY)
    saved = {fd: os.dup(fd) for fd in fds}
    for fd in fds:
        os.dup2(null, fd)
    try:
        yield
    finally:
        _LIBC.fflush(None)  # C stdio buffers what it printed when output is not a terminal
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
        os.close(null)
