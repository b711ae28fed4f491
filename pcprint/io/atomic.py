"""Atomic file writes: a temp file in the target folder, renamed into place.

A failed or interrupted write never leaves a truncated file behind."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable

from pcprint.errors import OutputError


def prepare_target(path: str | os.PathLike) -> Path:
    """Make the target's folder and refuse a directory as the target (OutputError, exit 3).

    Callers writing several files run this on every target first, so a bad last path
    cannot leave the first files written."""
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create folder {target.parent}: {exc.strerror or exc}") from exc
    if target.is_dir():
        raise OutputError(f"{target} is a directory (expected a file name)")
    return target


def atomic_write(path: str | os.PathLike, data: bytes | str | Callable[[str], None]) -> Path:
    """Write ``data`` (bytes, text, or a function that writes to a given temp path)."""
    target = prepare_target(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from exc
    try:
        if callable(data):
            os.close(fd)
            fd = -1
            data(tmp)
        else:
            raw = data.encode("utf-8") if isinstance(data, str) else data
            with os.fdopen(fd, "wb") as fh:
                fd = -1
                fh.write(raw)
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except OSError as exc:
        raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from exc
    finally:
        if fd != -1:
            os.close(fd)
        if os.path.exists(tmp):
            os.unlink(tmp)
    return target
