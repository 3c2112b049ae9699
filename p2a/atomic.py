"""Atomic file writes: a temporary file in the target's folder, renamed over it when complete,
so a crash or an error never leaves a half-written file (and an old file survives)."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path


@contextlib.contextmanager
def atomic_open(path):
    """Open a binary handle whose contents replace ``path`` only if the block succeeds.

    >>> import os, tempfile
    >>> f = os.path.join(tempfile.mkdtemp(), "x.bin")
    >>> with atomic_open(f) as fh:
    ...     _ = fh.write(b"done")
    >>> open(f, "rb").read()
    b'done'
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            # mkstemp makes the file private (0600); a written file gets the mode any new file
            # would, read-write for the owner and readable as the umask allows (0644 usually)
            os.fchmod(fh.fileno(), 0o666 & ~_umask())
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _umask() -> int:
    """The process's umask (read by setting it, then putting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
