"""Planner files written whole or not at all, by any number of writers at once.

A policy or model is written to a temporary file of its own in the target's folder and then
renamed over the target, so a reader sees the old file or the new one, never a part. Each
writer has its own temporary name: several requests that solve the same study at once (each
writing the same bytes) then never rename each other's file away. The price: a writer killed
between the two steps leaves its temporary file behind (``.NAME.*.tmp``, never read).

A writer that would rather wait than write the same bytes (a solve of several seconds) holds the
file's lock first (:func:`file_lock`, ``NAME.lock`` beside it, ``flock``), so that the second one
finds the file written instead of solving it again.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path


def write_atomically(path: Path, data: bytes, folder_mode: int = 0o700) -> None:
    """Replace ``path`` by a file holding ``data`` (its folder made with ``folder_mode``)."""
    path.parent.mkdir(parents=True, exist_ok=True, mode=folder_mode)
    handle, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    temporary = Path(name)
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(data)
        temporary.replace(path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


@contextlib.contextmanager
def file_lock(path: Path, folder_mode: int = 0o700) -> Iterator[None]:
    """Hold the lock of the file ``path`` (``NAME.lock`` beside it), waiting for whoever holds
    it, in this process or another; it is released when the block ends or the holder dies."""
    lock = path.with_name(path.name + ".lock")
    lock.parent.mkdir(parents=True, exist_ok=True, mode=folder_mode)
    descriptor = os.open(lock, os.O_RDWR | os.O_CREAT, 0o600)
    try:
        fcntl.flock(descriptor, fcntl.LOCK_EX)
        yield
    finally:
        os.close(descriptor)  # the lock goes with the descriptor
