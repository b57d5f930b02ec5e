"""Writing the files of a run folder without writing through what is already there.

A run folder may come from elsewhere (``waa report`` of a colleague's results). A file that is
already there may be a link to a file outside; writing to it by name would change that file.
Every report is therefore written to a fresh temporary file in the folder and renamed over the
name: a link is replaced, never followed, and a reader never sees a half-written report.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from waa.eval.errors import EvalError


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8) to ``path`` through a fresh file renamed over it.

    Raises:
        EvalError: ``FILE: cannot write: reason`` (e.g. ``path`` is a folder); nothing is left behind.
    """
    path = Path(path)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as e:
        raise EvalError(f"{path}: cannot write: {e}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(raw)
        os.chmod(tmp, 0o644)  # mkstemp makes it 0600; reports are meant to be shared
        os.replace(tmp, path)
    except OSError as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise EvalError(f"{path}: cannot write: {e}") from None
    return path
