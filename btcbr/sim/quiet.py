"""Silence PyBullet's C-level chatter on fd 1 (and 2) without losing anyone else's output.

`contextlib.redirect_stdout` only swaps `sys.stdout`; PyBullet writes to the file descriptor.
Nested or concurrent use is guarded by a lock and a depth counter: only the outermost entry
swaps the descriptors and only the matching exit restores them (an unguarded pair from two
threads once left every later line in /dev/null).
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager

_lock = threading.Lock()
_depth = 0
_saved: list[tuple[int, int]] = []


@contextmanager
def quiet(streams: tuple[int, ...] = (1, 2)) -> Iterator[None]:
    """Run the body with the given fds pointed at /dev/null."""
    global _depth
    with _lock:
        if _depth == 0:
            for s in (sys.stdout, sys.stderr):
                try:
                    s.flush()
                except (AttributeError, ValueError, OSError):
                    pass
            devnull = os.open(os.devnull, os.O_WRONLY)
            try:
                for fd in streams:
                    try:
                        _saved.append((fd, os.dup(fd)))
                        os.dup2(devnull, fd)
                    except OSError:
                        continue
            finally:
                os.close(devnull)
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                while _saved:
                    fd, copy = _saved.pop()
                    os.dup2(copy, fd)
                    os.close(copy)
