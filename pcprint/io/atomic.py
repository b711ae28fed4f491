"""All-or-nothing file output.

:func:`write_all` writes a set of files so that either every target gets its new bytes or
none changes:

1. every target is checked first: a new path or a regular file is written through a temp
   file in its folder; a FIFO or character device (``/dev/null``, ``/dev/stdout``, or a
   symlink to one) is written directly, as Unix users expect; anything else (a directory,
   a socket, a block device) is refused (exit 2) and nothing is written;
2. every temp file is written, flushed and fsynced; on Linux it is *unnamed*
   (``O_TMPFILE``), so a process killed at any moment leaves no stray file;
3. only then is each linked under a short hidden name (``.pcp-PID-XXXXXX``, so a legal
   255-byte target name still fits) and renamed over its target, one after the other (a
   name left by a process killed in that microsecond window is removed by the next write
   into the folder: its pid is gone);
4. a failure before step 3 leaves every target as it was.

New files get the mode ``0666`` less the umask; a replaced file keeps its mode (a private
``0600`` design stays private)."""

from __future__ import annotations

import os
import secrets
import stat
from pathlib import Path
from typing import Sequence

from pcprint.errors import OutputError, SpecError

_TEMP_PREFIX = ".pcp-"
STDOUT = "-"  # a target named "-" is standard output


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "directory"), (stat.S_ISSOCK, "socket"), (stat.S_ISBLK, "block device"),
                       (stat.S_ISFIFO, "FIFO"), (stat.S_ISCHR, "character device")):
        if test(mode):
            return name
    return "special file"


def _is_stream(target: Path) -> bool:
    """True for a FIFO or character device (followed through symlinks), False for a new path
    or a regular file; refuses anything else (SpecError, exit 2)."""
    try:
        st = os.stat(target)
    except (FileNotFoundError, NotADirectoryError):
        return False  # a new path (or a dangling symlink, which the rename replaces)
    except OSError as exc:
        raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from exc
    if stat.S_ISREG(st.st_mode):
        return False
    if stat.S_ISFIFO(st.st_mode) or stat.S_ISCHR(st.st_mode):
        return True
    raise SpecError(f"is a {_kind(st.st_mode)}, not a regular file", file=str(target),
                    expected="a file name, a FIFO or a character device such as /dev/stdout")


def prepare_target(path: str | os.PathLike) -> Path:
    """Check one target and make its folder (see :func:`write_all`, step 1)."""
    target = Path(path)
    if str(path) == "":
        raise SpecError("an empty output file name", file="''", expected="a file name")
    if str(path) == STDOUT:
        return target
    if _is_stream(target):
        return target
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create folder {target.parent}: {exc.strerror or exc}") from exc
    return target


def _new_mode(target: Path) -> int:
    try:
        return stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def _write_fd(fd: int, raw: bytes) -> None:
    view = memoryview(raw)
    while view:
        n = os.write(fd, view)
        view = view[n:]


def _open_temp(folder: Path) -> tuple[int, str | None]:
    """(fd, path): an unnamed temp file in ``folder`` where the system has O_TMPFILE
    (path None), else a named one with a short random name."""
    if hasattr(os, "O_TMPFILE"):
        try:
            return os.open(folder, os.O_TMPFILE | os.O_WRONLY, 0o600), None
        except OSError:
            pass  # a file system without O_TMPFILE: fall back to a named temp
    name = _temp_name(folder)
    return os.open(name, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600), name


def _temp_name(folder: Path) -> str:
    # the writer's pid in the name tells a stale temp (its process is gone) from one in use
    return str(folder / f"{_TEMP_PREFIX}{os.getpid():x}-{secrets.token_hex(3)}")


def _remove_stale_temps(folder: Path) -> None:
    """Remove temp names left by a pcprint process that was killed between linking a temp
    and renaming it (a window of microseconds; SIGKILL cannot be caught)."""
    try:
        names = [n for n in os.listdir(folder) if n.startswith(_TEMP_PREFIX)]
    except OSError:
        return
    for name in names:
        try:
            pid = int(name[len(_TEMP_PREFIX):].split("-", 1)[0], 16)
            os.kill(pid, 0)
        except ProcessLookupError:
            try:
                os.unlink(folder / name)
            except OSError:
                pass
        except (ValueError, OSError):
            continue  # not one of ours, or a live process we may not signal


def _named_temp(folder: Path, raw: bytes, mode: int) -> str:
    """A complete temp file under a short hidden name (where an unnamed one cannot be linked)."""
    fd, name = -1, None
    try:
        while name is None:
            candidate = _temp_name(folder)
            try:
                fd = os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
                name = candidate
            except FileExistsError:
                continue
        _write_fd(fd, raw)
        os.fchmod(fd, mode)
        os.fsync(fd)
        return name
    except BaseException:
        if name is not None:
            os.unlink(name)
        raise
    finally:
        if fd != -1:
            os.close(fd)


def _linkat_empty_path(fd: int, name: str) -> bool:
    """linkat(fd, "", AT_FDCWD, name, AT_EMPTY_PATH): name an O_TMPFILE file (Linux; the
    standard library has no call for it)."""
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.linkat(fd, b"", -100, os.fsencode(name), 0x1000) == 0  # AT_FDCWD, AT_EMPTY_PATH
    except (OSError, AttributeError):
        return False


def _link_temp(fd: int, folder: Path, raw: bytes, mode: int) -> str:
    """Give an unnamed temp file a short hidden name in its folder: by linkat with
    AT_EMPTY_PATH, else through /proc/self/fd, else (both refused, as some sandboxes do)
    by writing a named copy."""
    for _ in range(16):
        name = _temp_name(folder)
        if os.path.lexists(name):
            continue
        if _linkat_empty_path(fd, name):
            return name
        try:
            os.link(f"/proc/self/fd/{fd}", name, follow_symlinks=True)
            return name
        except FileExistsError:
            continue
        except OSError:
            break
    return _named_temp(folder, raw, mode)


def write_all(files: Sequence[tuple[str | os.PathLike, bytes | str]]) -> list[Path]:
    """Write every ``(path, data)`` or, on any failure, none (see the module docstring).

    Raises SpecError (exit 2) for a target that is neither a regular file, a new path nor
    a stream, OutputError (exit 3) when writing fails."""
    items = [(prepare_target(p), d.encode("utf-8") if isinstance(d, str) else bytes(d)) for p, d in files]
    for folder in {target.parent for target, _ in items if str(target) != STDOUT}:
        _remove_stale_temps(folder)
    temps: list[tuple[Path, int, str | None, bytes]] = []  # target, fd, named path, data
    streams = []
    try:
        for target, raw in items:
            if str(target) == STDOUT or _is_stream(target):
                streams.append((target, raw))
                continue
            fd, name = -1, None
            try:
                fd, name = _open_temp(target.parent)
                temps.append((target, fd, name, raw))
                _write_fd(fd, raw)
                os.fchmod(fd, _new_mode(target))
                os.fsync(fd)
            except OSError as exc:
                raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from exc
        # every temp is complete: name each and rename it over its target
        for i, (target, fd, name, raw) in enumerate(temps):
            try:
                if name is None:
                    name = _link_temp(fd, target.parent, raw, _new_mode(target))
                    temps[i] = (target, fd, name, raw)
                os.replace(name, target)
                temps[i] = (target, fd, None, raw)  # renamed: nothing left to remove
            except OSError as exc:
                raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from exc
        for target, raw in streams:
            try:
                if str(target) == STDOUT:
                    import sys

                    sys.stdout.flush()
                    sys.stdout.buffer.write(raw)
                    sys.stdout.buffer.flush()
                    continue
                with open(target, "wb") as fh:
                    fh.write(raw)
            except OSError as exc:
                raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from exc
    finally:
        for _, fd, name, _ in temps:
            if fd != -1:
                os.close(fd)
            if name is not None and os.path.lexists(name):
                os.unlink(name)
    return [target for target, _ in items]


def atomic_write(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write one file all-or-nothing (:func:`write_all`)."""
    return write_all([(path, data)])[0]
