"""The one writer of mobman's outputs: a whole set of files or one file, never a mix.

:func:`write_directory` stages every file of a set in a hidden directory
beside ``--out``, then swaps it into place: with ``renameat2(RENAME_EXCHANGE)``
where Linux offers it, so that a reader sees the old set or the new one and
never a mix (elsewhere: two renames, so at worst briefly no set). A reused
output directory is replaced whole, so no stale figure survives beside a new
result; only a directory that mobman wrote (it holds the marker file
:data:`MARKER`) or an empty one is replaced, and whatever else was put into
it goes with the old set. :func:`write_file` writes one
file through a temporary file and a rename. Signals are blocked during the
swap; on any failure or interruption the staging is removed and the old
output is intact. A staging directory left by a killed run (SIGKILL cannot
be caught) is removed by the next run writing to the same place.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from pathlib import Path

from mobman.errors import OutputError, shown

MARKER = ".mobman-output"
"""A file in every output directory mobman writes: only such directories are replaced."""
_STAGING = ".mobman-staging-"
_BLOCKED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)

written: list[Path] = []
"""Outputs completed by this process (the CLI's interruption message says whether anything was written)."""


def _fail(path: Path, exc: BaseException) -> OutputError:
    reason = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
    return OutputError(f"cannot write {path}: {reason}")


PATH_MAX = 4096
"""The longest path Linux accepts [bytes, with its terminating NUL]."""
DIRECTORY_SUFFIX = 1 + len(_STAGING) + 10 + len("-old-") + 8
"""Bytes the staging directory's name adds to an output directory's name ('.', the marker, pid, '-old-', 8 random)."""
FILE_SUFFIX = 2 + 8
"""Bytes the temporary file's name adds to an output file's name ('.', '.', 8 random characters)."""


def _name_max(folder: Path) -> int:
    """The longest file name [bytes] the file system holding ``folder`` (or its nearest existing parent) allows."""
    for candidate in (folder, *folder.parents):
        try:
            return int(os.pathconf(candidate, "PC_NAME_MAX"))
        except (OSError, ValueError):
            continue
    return 255


def check_length(path: Path, what: str, suffix: int = 0) -> None:
    """Refuse a path longer than the file system allows, naming it (cut) and the limit.

    ``suffix``: bytes that mobman adds to the last name for its temporary file or directory beside it.
    """
    whole = len(os.fsencode(str(path)))
    if whole + suffix >= PATH_MAX:
        raise OutputError(f"{what} {shown(str(path))} has {whole} bytes; the system allows {PATH_MAX - 1 - suffix}")
    limit = _name_max(Path(os.path.abspath(path)).parent)
    parts = Path(path).parts
    for i, part in enumerate(parts):
        allowed = limit - (suffix if i == len(parts) - 1 else 0)
        size = len(os.fsencode(part))
        if size > allowed:
            room = f" ({limit} less {suffix} for mobman's temporary name)" if suffix else ""
            raise OutputError(f"{what} {shown(str(path))} has a name of {size} bytes; the file system allows "
                              f"{allowed}{room}")  # fmt: skip


def _check_target(path: Path, what: str, suffix: int = 0) -> Path:
    text = str(path)
    if not text or text.strip() != text or "\0" in text:
        raise OutputError(f"{what} {text!r} is not a usable path")
    check_length(Path(path), what, suffix)
    return Path(os.path.abspath(path))


def _make_parent(parent: Path) -> None:
    """Create the folder an output goes into; a file standing where a folder must be is named."""
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError) as exc:
        blocker = next((p for p in (parent, *parent.parents) if p.exists() and not p.is_dir()), parent)
        raise OutputError(f"cannot write into {parent}: {blocker} is a file, not a directory") from exc
    except OSError as exc:
        raise _fail(parent, exc) from exc


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _write_bytes(path: Path, content: str | bytes, mode: int) -> None:
    data = content.encode("utf-8") if isinstance(content, str) else content
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, mode)
    with os.fdopen(fd, "wb") as fh:
        fh.write(data)


@contextlib.contextmanager
def _signals_blocked() -> Iterator[None]:
    """Hold SIGINT, SIGTERM and SIGHUP until the block ends, then deliver them.

    The mask covers only this thread: a signal that the kernel hands to another
    thread (numpy's BLAS threads keep them unblocked) would still run Python's
    handler here at once. So, in the main thread, the handlers are replaced by
    one that notes the signal for the duration, and the noted signals are raised
    again afterwards, to their own handlers.
    """
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _BLOCKED)
    noted: list[int] = []
    saved = {}
    if threading.current_thread() is threading.main_thread():
        for signum in _BLOCKED:
            handler = signal.getsignal(signum)
            if handler is not None:  # None: a handler not set from Python, which could not be put back
                saved[signum] = signal.signal(signum, lambda number, frame: noted.append(number))
    try:
        yield
    finally:
        for signum, handler in saved.items():
            signal.signal(signum, handler)
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
        for number in dict.fromkeys(noted):
            signal.raise_signal(number)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2); False where the system cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (22, 38, 95):  # EINVAL, ENOSYS, EOPNOTSUPP: the file system cannot exchange
        return False
    raise OSError(err, os.strerror(err))


def pid_alive(pid: int) -> bool:
    """Whether a process ``pid`` exists (one that is not ours to signal counts as alive)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove_stale(parent: Path, name: str) -> None:
    """Staging left beside ``name`` by runs that no longer exist (killed with SIGKILL)."""
    prefix = f".{name}{_STAGING}"
    try:
        entries = list(parent.iterdir())
    except OSError:
        return
    for entry in entries:
        if not entry.name.startswith(prefix):
            continue
        pid_text = entry.name[len(prefix) :].split("-", 1)[0]
        if pid_text.isdigit() and not pid_alive(int(pid_text)):
            shutil.rmtree(entry, ignore_errors=True)
            with contextlib.suppress(OSError):
                entry.unlink()


def _replaceable(out: Path) -> None:
    """Refuse to replace a directory mobman did not write (one without :data:`MARKER` that is not empty)."""
    if not out.exists() and not out.is_symlink():
        return
    if out.is_symlink():
        raise OutputError(
            f"cannot write the output directory {out}: it is a symbolic link; give the directory it names"
        )
    if not out.is_dir():
        raise OutputError(f"cannot write the output directory {out}: a file of that name exists")
    entries = list(out.iterdir())
    if not entries:
        return
    if not (out / MARKER).is_file():
        raise OutputError(
            f"cannot write to {out}: it holds files that mobman did not write; choose a new or empty directory"
        )


def check_directory(out: Path, inputs: Sequence[Path | str] = ()) -> None:
    """Refuse, before any work, an output directory that cannot be replaced or that holds an input.

    (A run whose output would replace its own input file, ``simulate r/result.csv --out r`` say,
    would delete it; one whose output cannot be written should not compute first.)
    """
    out = _check_target(Path(out), "output directory", DIRECTORY_SUFFIX)
    _replaceable(out)
    for given in inputs:
        path = Path(os.path.abspath(given))
        if path == out or out in path.parents:
            raise OutputError(
                f"the output directory {out} holds the input {path}: writing there would replace it; "
                "choose another --out"
            )


def write_directory(out: Path, files: Mapping[str, str | bytes]) -> None:
    """Write ``files`` ({name: content}) as the whole content of directory ``out``, or nothing.

    Raises :class:`OutputError` naming the path and the reason; the old
    content of ``out`` is then intact.
    """
    out = _check_target(Path(out), "output directory", DIRECTORY_SUFFIX)
    for name in files:
        parts = name.split("/")
        if not name or "\0" in name or name.startswith("/") or any(p in ("", ".", "..") for p in parts):
            raise OutputError(f"output file name {name!r} is not a relative path inside the output directory")
    parent = out.parent
    _make_parent(parent)
    _remove_stale(parent, out.name)
    _replaceable(out)
    mode = 0o666 & ~_umask()

    def make() -> Path:
        return Path(tempfile.mkdtemp(prefix=f".{out.name}{_STAGING}{os.getpid()}-", dir=parent))

    def fill(staging: Path) -> None:
        os.chmod(staging, 0o777 & ~_umask())
        for name, content in {MARKER: "written by mobman; replaced whole by its next run here\n", **files}.items():
            try:
                (staging / name).parent.mkdir(parents=True, exist_ok=True)
                _write_bytes(staging / name, content, mode)
            except OSError as exc:
                raise _fail(out / name, exc) from exc

    def publish(staging: Path) -> None:
        if not out.exists():
            os.rename(staging, out)
        elif _exchange(staging, out):
            shutil.rmtree(staging, ignore_errors=True)  # now the old set
        else:
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}{_STAGING}{os.getpid()}-old-", dir=parent))
            os.rename(out, old / "set")
            os.rename(staging, out)
            shutil.rmtree(old, ignore_errors=True)

    _staged(out, make, fill, publish, lambda staging: shutil.rmtree(staging, ignore_errors=True))


def _staged(
    target: Path,
    make: Callable[[], Path],
    fill: Callable[[Path], None],
    publish: Callable[[Path], None],
    remove: Callable[[Path], None],
) -> None:
    """Write ``target`` whole or not at all: ``make`` a temporary beside it, ``fill`` it, then ``publish``
    it onto ``target`` with signals blocked. On any failure or interruption ``remove`` takes the temporary
    away; an OSError becomes an :class:`OutputError` naming ``target``."""
    tmp: Path | None = None
    try:
        tmp = make()
        fill(tmp)
        with _signals_blocked():
            publish(tmp)
            tmp = None
            written.append(target)
    except OSError as exc:
        raise _fail(target, exc) from exc
    finally:
        if tmp is not None:
            remove(tmp)


def _write_pieces(path: Path, pieces: Iterable[str]) -> None:
    with open(path, "w", encoding="utf-8", newline="") as fh:
        for piece in pieces:
            fh.write(piece)


def write_file(path: Path, content: str | bytes | Iterable[str]) -> None:
    """Write one file whole or not at all (a temporary file beside it, then a rename).

    ``content``: text, bytes, or pieces of text written one after the other (a long CSV is never held whole).
    """
    path = _check_target(Path(path), "output file", FILE_SUFFIX)
    if path.is_dir():
        raise OutputError(f"cannot write {path}: it is a directory; give a file name")
    mode = 0o666 & ~_umask()
    _make_parent(path.parent)

    def make() -> Path:
        fd, name = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
        os.close(fd)
        return Path(name)

    def fill(tmp: Path) -> None:
        os.chmod(tmp, mode)  # as open() would create it, not mkstemp's 0600
        if isinstance(content, (str, bytes)):
            tmp.write_bytes(content.encode("utf-8") if isinstance(content, str) else content)
        else:
            _write_pieces(tmp, content)

    def remove(tmp: Path) -> None:
        with contextlib.suppress(OSError):
            tmp.unlink()

    _staged(path, make, fill, lambda tmp: os.replace(tmp, path), remove)
