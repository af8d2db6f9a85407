"""The planner compiled ahead of time into a library of its own, built in a subprocess.

numba compiles every function registered with ``@kernel``
(:mod:`mobman.trajectories.jerk.kernel`) from its own source, with the compiled
callees in place of the Python ones, and ``numba.pycc`` writes the entry
points (:data:`ENTRY_POINTS`) into an extension module,
``mobman_planner_<digest>`` in :func:`cache_dir`. The digest covers every
source the kernel is made of, this file and the Python version
(:func:`fingerprint`), so a changed constant anywhere builds afresh.

The library is built by :func:`start_build` in a subprocess at the lowest
priority (Linux's ``SCHED_IDLE``: only on a core nothing else wants), which checks it against the Python planner on
thousands of problems before moving it into place; the planning process
itself never imports numba. Importing the finished library takes about a
millisecond and is checked again on :data:`CHECKS`. The subprocess ends when
the process that started it ends (killed at exit, and it quits by itself
when its parent is gone: its stdin closes), and one build runs at a time per
cache directory (a lock file). :mod:`mobman.trajectories.jerk.planner` decides
when to look for the library, when to build it and when to use it.

Old builds (of other sources, another Python) are removed by :func:`clean_cache`
after each build and by ``mobman compile``: only files named like ours, only
those unused for :data:`KEEP_UNUSED`, and never one a process holds: each
process that imports a library keeps a shared lock on its file, and a build
an exclusive lock on its lock file, for as long as it runs.

``numba.pycc`` is pending deprecation (numba 0.57 on; still in 0.68, with no
replacement named yet). Its warning is written to the build's log and shown
by ``mobman compile``, not silenced. Should pycc go, the build fails with its
reason in the log and the Python planner stays (the same results, slower);
numba's supported path, ``@njit(cache=True)``, would need numba imported in
the planning process (about 0.5 s, against 16 ms for this library), so it
would be loaded under the same rent-or-buy rule, its cache filled by the
same background subprocess.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import hashlib
import importlib.machinery
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time
import warnings
from pathlib import Path as FilePath
from types import ModuleType
from typing import Any

import numpy as np

from mobman.trajectories.jerk import cruise, one_axis
from mobman.trajectories.jerk.kernel import KERNELS, kernel

ENTRY_POINTS = ("solve", "solve_many", "cruise_profile", "rest_to_rest_many")
"""The library's functions: ``solve`` and ``cruise_profile`` return their results as flat float tuples
(found as 1.0 or 0.0 first); the ``_many`` ones write into arrays."""
CHECKS = (
    (0.0, 0.1, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0),  # VEL
    (0.0, 0.9, 0.5, 0.1, 0.0, 0.0, 2.0, 1.0, 1.0),  # overshoot and come back
    (0.0, 0.8, 0.0, -0.5, -0.3, 0.2, 2.0, 1.0, 1.0),
    (0.0, -0.5, -0.9, 3.0, 0.9, 0.0, 2.0, 1.0, 1.0),
    (1.0, 0.5, 0.0, 1.0, -0.5, 0.0, 2.0, 1.0, 1.0),
    (0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 2.0, 1.0, 1.0),
    (0.0, 0.2, 0.3, 0.05, 0.1, -0.2, 30.0, 5.0, 0.7),
    (-2.0, 3.0, -4.0, 4.0, -2.5, 1.5, 3.0, 6.0, 20.0),
    (0.0, 2.498828432802669, 0.0, -3.398247034771159, 0.0, 0.0, 0.3880129891322052, 1.1905552126828864, 7.22873563),
)
"""Problems on which a library must give exactly the Python planner's profiles when it is imported."""
BUILD_CHECKS = 3000
"""Random problems on which a new library must give exactly the Python planner's results before it is used."""
BUSY = 4  # the build's exit status when another process is building the same library
KEEP_UNUSED = 7 * 86400.0
"""Seconds an old build (other sources, another Python) is kept after it was last used [s]."""
MARK_EVERY = 3600.0
"""A library's modification time is set to now when it is imported and older than this [s] (its last use)."""
_OURS = re.compile(r"(mobman_planner_[0-9a-f]{16})[.]")
_LEGACY_STAGING = re.compile(r"tmp[a-z0-9_]{8}")  # tempfile's folders of the builds before staging was named
_builds: list[Any] = []  # builds this process started (killed at exit)
_held: list[int] = []  # the libraries this process imported, each with a shared lock (in use: not cleaned)


@functools.cache
def fingerprint() -> str:
    """A digest of every source the kernel is made of, this file, the Python version and platform."""
    modules = {sys.modules[fn.__module__] for fn in KERNELS.values()} | {sys.modules[kernel.__module__]}
    modules.add(sys.modules[__name__])
    digest = hashlib.sha256(f"{sys.version} {sysconfig.get_config_var('EXT_SUFFIX')}".encode())
    for module in sorted(modules, key=lambda m: m.__name__):
        digest.update(FilePath(module.__file__ or "").read_bytes())
    return digest.hexdigest()[:16]


def cache_dir() -> FilePath:
    """Where the library is built: ``$MOBMAN_CACHE_DIR``, else ``$NUMBA_CACHE_DIR/mobman``, else
    ``$XDG_CACHE_HOME/mobman`` (``~/.cache/mobman``)."""
    if os.environ.get("MOBMAN_CACHE_DIR"):
        return FilePath(os.environ["MOBMAN_CACHE_DIR"])
    if os.environ.get("NUMBA_CACHE_DIR"):
        return FilePath(os.environ["NUMBA_CACHE_DIR"]) / "mobman"
    return FilePath(os.environ.get("XDG_CACHE_HOME") or FilePath.home() / ".cache") / "mobman"


def library_name() -> str:
    return f"mobman_planner_{fingerprint()}"


def library_path() -> FilePath:
    """The library's file for the present sources (it may not exist yet)."""
    return cache_dir() / f"{library_name()}{sysconfig.get_config_var('EXT_SUFFIX')}"


def import_library(path: FilePath | None = None) -> ModuleType | None:
    """The built library if it exists, imports and gives the Python planner's results on :data:`CHECKS`,
    else None (a library that imports but disagrees raises RuntimeError: it must not be used)."""
    path = library_path() if path is None else path
    fd = _hold(path) if path.is_file() else None
    if fd is None:
        return None
    try:
        library = _load(path)
    except BaseException:
        os.close(fd)
        raise
    if library is None:
        os.close(fd)
        return None
    _held.append(fd)  # kept open (and locked) for this process's life: the library is in use
    return library


def _load(path: FilePath) -> ModuleType | None:
    name = path.name.split(".")[0]
    loader = importlib.machinery.ExtensionFileLoader(name, str(path))
    spec = importlib.util.spec_from_file_location(name, path, loader=loader)
    if spec is None:
        return None
    try:
        library = importlib.util.module_from_spec(spec)
        loader.exec_module(library)
    except ImportError:
        return None
    if not all(hasattr(library, name) for name in ENTRY_POINTS):
        return None
    if not agrees(library, CHECKS, cruise_checks=0):
        raise RuntimeError(f"the compiled planner {path} disagrees with the Python one")
    return library


def _hold(path: FilePath) -> int | None:
    """A descriptor of the library holding a shared lock (:func:`clean_cache` leaves it alone), the library
    marked used; None when it was removed meanwhile."""
    import fcntl

    try:
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return None
    fcntl.flock(fd, fcntl.LOCK_SH)  # (a cleaner holds its exclusive lock only while it removes the file)
    try:
        held = os.fstat(fd)
        same = os.stat(path).st_ino == held.st_ino
    except OSError:
        same = False
    if not same:  # removed or replaced while we waited: look again later
        os.close(fd)
        return None
    if time.time() - held.st_mtime > MARK_EVERY:
        with contextlib.suppress(OSError):  # a read-only cache: the age is then the build's
            os.utime(fd)
    return fd


def clean_cache(directory: FilePath | None = None, now: float | None = None) -> list[FilePath]:
    """Remove old builds from the cache directory; the paths removed.

    Only files named ``mobman_planner_<digest>...`` of another digest than the present sources' (their
    libraries, logs, lock files and staging folders), and only when none of them was modified for
    :data:`KEEP_UNUSED` seconds (an import marks its library), no process holds the library (a shared lock,
    :func:`_hold`) and no build holds its lock file. Staging folders of killed builds of the present
    sources go when no build of them runs. Concurrent cleaners and builders are safe: each removal is made
    while holding the exclusive locks, and a process that finds its library gone builds it again.
    """
    directory = cache_dir() if directory is None else directory
    now = time.time() if now is None else now
    try:
        entries = list(directory.iterdir())
    except OSError:
        return []
    groups: dict[str, list[FilePath]] = {}
    for entry in entries:
        match = _OURS.match(entry.name)
        if match:
            groups.setdefault(match.group(1), []).append(entry)
    removed: list[FilePath] = []
    current = library_name()
    for name, members in groups.items():
        if name == current:
            removed += _remove_stale_staging(library_path(), members)
        else:
            removed += _remove_build(members, now)
    return removed + _remove_legacy_staging(entries, now)


def _remove_build(members: list[FilePath], now: float) -> list[FilePath]:
    """Remove one old build's files (see :func:`clean_cache`), or nothing when it may be in use."""
    import fcntl

    try:
        if max(m.lstat().st_mtime for m in members) > now - KEEP_UNUSED:
            return []
    except OSError:
        return []
    locks = [m for m in members if m.is_file() and m.suffix != ".log"]  # its libraries and lock files
    held = []
    try:
        for path in locks:  # the build's lock file (no build runs) and the library (no process uses it)
            try:
                fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
            except OSError:
                return []
            held.append(fd)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                return []
        removed = []
        for path in sorted(members, key=lambda m: m in locks):  # the lock files last, while still held
            try:
                if path.is_dir() and not path.is_symlink():
                    shutil.rmtree(path)
                else:
                    path.unlink()
            except OSError:
                continue
            removed.append(path)
        return removed
    finally:
        for fd in held:
            os.close(fd)


def _remove_stale_staging(library: FilePath, members: list[FilePath]) -> list[FilePath]:
    """The present build's staging folders left by killed builds, removed when no build of it runs."""
    import fcntl

    staging = [m for m in members if ".staging-" in m.name and m.is_dir()]
    if not staging:
        return []
    try:
        lock = open(library.with_suffix(".lock"), "ab")  # noqa: SIM115 - closed below
    except OSError:
        return []
    with lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return []
        for folder in staging:
            shutil.rmtree(folder, ignore_errors=True)
    return staging


def _remove_legacy_staging(entries: list[FilePath], now: float) -> list[FilePath]:
    """Staging folders of earlier mobman builds (``tmpXXXXXXXX``): removed when unmodified for
    :data:`KEEP_UNUSED` and holding nothing but files named like ours."""
    removed = []
    for entry in entries:
        if not _LEGACY_STAGING.fullmatch(entry.name) or not entry.is_dir() or entry.is_symlink():
            continue
        try:
            inside = list(entry.iterdir())
            if entry.stat().st_mtime > now - KEEP_UNUSED or not all(_OURS.match(f.name) for f in inside):
                continue
            shutil.rmtree(entry)
        except OSError:
            continue
        removed.append(entry)
    return removed


def agrees(library: Any, problems: Any, cruise_checks: int) -> bool:
    """Does the library give exactly the Python planner's results on these problems (and its cruise search
    on the first ``cruise_checks`` of them, synchronised to 1.5 times their durations)?"""
    for k, problem in enumerate(problems):
        found, t, sign, total = one_axis.solve(*problem)
        if library.solve(*problem) != (1.0 if found else 0.0, *t, sign, total):
            return False
        if found and k < cruise_checks:
            slower = (*problem, 1.5 * total)  # synchronised to a longer duration: the cruise search
            ok, tc, jc = cruise.cruise_profile(*slower)
            if library.cruise_profile(*slower) != (1.0 if ok else 0.0, *tc, *jc):
                return False
    return True


class Build:
    """A build of the library running in a subprocess (:func:`start_build`)."""

    def __init__(self, process: subprocess.Popen[bytes], log: FilePath) -> None:
        self.process, self.log, self.owner = process, log, os.getpid()

    def running(self) -> bool:
        """Is this process's build running? (In a forked child the build is its parent's: not its own.)"""
        return os.getpid() == self.owner and self.process.poll() is None

    def busy_elsewhere(self) -> bool:
        """Is another process building the library (this one found it building, or is its forked child)?"""
        return os.getpid() != self.owner or self.process.poll() == BUSY

    def failure(self) -> str | None:
        """Why the build failed (the last line of its log), or None while it runs or when it succeeded."""
        code = self.process.poll()
        if code in (None, 0, BUSY):
            return None
        try:
            lines = self.log.read_text(errors="replace").strip().splitlines()
        except OSError:
            lines = []
        return lines[-1] if lines else f"the build ended with status {code}"

    def wait(self, timeout: float | None = None) -> int:
        code = self.process.wait(timeout)
        self._close()
        return code

    def stop(self) -> None:
        """Kill the build if it runs (only from the process that started it: a forked child must not)."""
        if os.getpid() != self.owner:
            return
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        self._close()

    def _close(self) -> None:
        """Close the pipe to an ended build (closing it earlier would end the build: it watches its stdin)."""
        if self.process.stdin is not None and self.process.poll() is not None:
            self.process.stdin.close()


def start_build() -> Build | None:
    """Start building the library in a subprocess; None if the cache directory cannot be written."""
    directory = cache_dir()
    try:
        directory.mkdir(parents=True, exist_ok=True)
        log = directory / f"{library_name()}.log"
        err = open(log, "wb")  # noqa: SIM115 - the subprocess writes it
    except OSError:
        return None
    root = str(FilePath(__file__).resolve().parents[3])  # the folder mobman is imported from
    code = (  # the lowest priority first (Linux's SCHED_IDLE: only on a core nothing else wants; else nice 19)
        "import os, sys\ntry:\n    os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))\n"
        "except (AttributeError, OSError):\n    os.nice(19)\n"
        f"sys.path.insert(0, {root!r})\nfrom mobman.trajectories.jerk.compiled import _main\n_main()\n"
    )
    with err:
        process = subprocess.Popen(
            [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=err,
            start_new_session=True,  # a Ctrl-C at the terminal is the parent's to handle
        )  # fmt: skip
    build = Build(process, log)
    if not _builds:
        atexit.register(_stop_builds)
    _builds.append(build)
    return build


def build_warnings() -> list[str]:
    """The warnings the last build of the present library wrote to its log (numba's pycc deprecation, say)."""
    try:
        lines = (cache_dir() / f"{library_name()}.log").read_text(errors="replace").splitlines()
    except OSError:
        return []
    return [line.removeprefix("warning: ") for line in lines if line.startswith("warning: ")]


def wait_for_other_build() -> None:
    """Wait until no process holds the build lock of the present library."""
    import fcntl

    with open(library_path().with_suffix(".lock"), "ab") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)


def _stop_builds() -> None:
    for build in _builds:
        build.stop()


def _main() -> None:
    """The build subprocess (at the lowest priority): gone with its parent, one build per library at a time."""
    import fcntl
    import threading

    def orphaned() -> None:
        sys.stdin.buffer.read()  # returns when the parent closes the pipe or is gone
        os._exit(3)

    threading.Thread(target=orphaned, daemon=True).start()
    path = library_path()
    code = 0
    try:
        with open(path.with_suffix(".lock"), "wb") as lock:
            try:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                code = BUSY
            else:
                if import_library(path) is None:
                    with warnings.catch_warnings(record=True) as caught:
                        warnings.simplefilter("always")  # numba's (pycc's deprecation among them): to the log
                        try:
                            build(path)
                        finally:
                            for line in sorted({f"warning: {w.category.__name__}: {w.message}" for w in caught}):
                                print(" ".join(line.split()), file=sys.stderr)
        if code == 0:  # (the lock released: a stale staging folder of this build is removed only if none runs)
            for old in clean_cache():
                print(f"removed {old}", file=sys.stderr)
    except Exception as exc:  # noqa: BLE001 - the parent reads the reason from the log's last line
        print(f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}", file=sys.stderr)
        code = 1
    sys.stderr.flush()
    os._exit(code)  # (not sys.exit: the thread blocked on stdin would stall the interpreter's shutdown)


def build(path: FilePath) -> None:
    """Compile the kernel into the library ``path``, check it against the Python planner, move it into place.

    Raises RuntimeError when the library gives other results than the Python planner on
    :data:`BUILD_CHECKS` random problems (then nothing is written).
    """
    import numba
    from numba.pycc import CC

    compiled = _compile(numba)
    solve, solve_many, cruise_profile, rest_many = (compiled[n] for n in ENTRY_POINTS)
    name = path.name.split(".")[0]
    with tempfile.TemporaryDirectory(prefix=f"{name}.staging-", dir=path.parent) as staging:
        cc = CC(name)
        cc.output_dir = staging
        cc.verbose = False
        f8, arr, mat = numba.float64, numba.float64[::1], numba.float64[:, ::1]

        @cc.export("solve", numba.types.UniTuple(f8, 10)(f8, f8, f8, f8, f8, f8, f8, f8, f8))
        def solve_flat(p0, v0, a0, pf, vf, af, j, amax, vmax):  # type: ignore[no-untyped-def]
            found, t, s, d = solve(p0, v0, a0, pf, vf, af, j, amax, vmax)
            return (1.0 if found else 0.0, t[0], t[1], t[2], t[3], t[4], t[5], t[6], s, d)

        @cc.export("solve_many", numba.void(arr, arr, arr, arr, arr, arr, arr, arr, arr, mat, arr, arr))
        def solve_many_flat(p0, v0, a0, pf, vf, af, j, amax, vmax, seg, sign, total):  # type: ignore[no-untyped-def]
            solve_many(p0, v0, a0, pf, vf, af, j, amax, vmax, seg, sign, total)

        @cc.export("cruise_profile", numba.types.UniTuple(f8, 15)(f8, f8, f8, f8, f8, f8, f8, f8, f8, f8))
        def cruise_flat(p0, v0, a0, pf, vf, af, j, amax, vmax, duration):  # type: ignore[no-untyped-def]
            ok, t, jk = cruise_profile(p0, v0, a0, pf, vf, af, j, amax, vmax, duration)
            return (1.0 if ok else 0.0, t[0], t[1], t[2], t[3], t[4], t[5], t[6],
                    jk[0], jk[1], jk[2], jk[3], jk[4], jk[5], jk[6])  # fmt: skip

        @cc.export("rest_to_rest_many", numba.void(arr, arr, arr, arr, mat))
        def rest_flat(d, j, a, v, seg):  # type: ignore[no-untyped-def]
            rest_many(d, j, a, v, seg)

        cc.compile()
        built = next(FilePath(staging).glob(f"{name}*"))
        library = import_library(built)
        problems = _random_problems(np.random.default_rng(0), BUILD_CHECKS)
        if library is None or not agrees(library, problems, cruise_checks=BUILD_CHECKS // 10):
            raise RuntimeError("the compiled planner disagrees with the Python one: not used")
        d, j, a, v = (np.ascontiguousarray(x) for x in np.abs(np.array(problems)[:, [3, 6, 7, 8]].T))
        ours, theirs = np.empty((len(d), 7)), np.empty((len(d), 7))
        library.rest_to_rest_many(d, j, a, v, ours)
        one_axis.rest_to_rest_many(d, j, a, v, theirs)
        if not np.array_equal(ours, theirs):
            raise RuntimeError("the compiled rest-to-rest form disagrees with the Python one: not used")
        os.replace(built, path)


def _random_problems(rng: Any, n: int) -> list[tuple[float, ...]]:
    """Random limits (0.1 to 31.6) and boundary states inside them (from which the limits can be kept)."""
    j, a, v = (10 ** rng.uniform(-1, 1.5, n) for _ in range(3))
    v0, vf = rng.uniform(-1, 1, (2, n)) * v
    a0, af = rng.uniform(-1, 1, (2, n)) * a
    p0, pf = rng.uniform(-5, 5, (2, n))
    ok = (abs(v0 + a0 * abs(a0) / (2 * j)) <= v) & (abs(vf - af * abs(af) / (2 * j)) <= v)
    return list(CHECKS) + [tuple(x) for x in zip(*(y[ok].tolist() for y in (p0, v0, a0, pf, vf, af, j, a, v)))]


def _compile(numba: Any) -> dict[str, Any]:
    """Every kernel function compiled (when first called) from its own source, by name."""
    import types

    namespace: dict[str, Any] = {}
    for module in sorted({sys.modules[fn.__module__] for fn in KERNELS.values()}, key=lambda m: m.__name__):
        namespace.update(vars(module))
    namespace["cbrt"] = numba.njit(_cbrt)
    out = {}
    for name, fn in KERNELS.items():
        clone = types.FunctionType(fn.__code__, namespace, name, fn.__defaults__, fn.__closure__)  # type: ignore[attr-defined]
        clone.__qualname__, clone.__module__ = fn.__qualname__, fn.__module__
        out[name] = namespace[name] = numba.njit(clone)
    return out


def _cbrt(x: float) -> float:
    return np.cbrt(x)  # type: ignore[no-any-return]
