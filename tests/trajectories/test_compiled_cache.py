"""The compiled planner's cache: old builds are removed, only ours, only unused ones, never one another
process holds; the build's warnings (numba's pycc deprecation) reach its log instead of being silenced."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mobman.trajectories.jerk import compiled, planner

ROOT = Path(__file__).resolve().parents[2]
HANG_GUARD = 900  # [s] a build takes 15 s on an idle 2-core machine, 45 s on a loaded one
OLD = "mobman_planner_0123456789abcdef"  # another digest: other sources
SUFFIX = ".cpython-311-x86_64-linux-gnu"
HOLD = (  # another process holding a file with flock (a library in use: shared; a running build: exclusive)
    "import fcntl, os, sys\nfd = os.open(sys.argv[1], os.O_RDONLY)\n"
    "fcntl.flock(fd, fcntl.LOCK_SH if sys.argv[2] == 'shared' else fcntl.LOCK_EX)\nprint('held', flush=True)\n"
    "sys.stdin.read()\n"
)


def _aged(path: Path, days: float) -> Path:
    past = time.time() - days * 86400
    os.utime(path, (past, past))
    return path


def _build_files(folder: Path, name: str, days: float) -> list[Path]:
    """A build's files as the build leaves them: library, lock file, log and a killed build's staging folder."""
    (folder / f"{name}.staging-x1y2").mkdir()
    (folder / f"{name}.staging-x1y2" / f"{name}{SUFFIX}.so").write_bytes(b"half")
    files = [folder / f"{name}{SUFFIX}.so", folder / f"{name}{SUFFIX}.lock", folder / f"{name}.log"]
    for f in files:
        f.write_bytes(b"x")
    return [_aged(f, days) for f in [*files, folder / f"{name}.staging-x1y2"]]


class _Holder:
    """Another process holding a lock on ``path`` until it is released."""

    def __init__(self, path: Path, kind: str) -> None:
        self.process = subprocess.Popen([sys.executable, "-c", HOLD, str(path), kind], stdin=subprocess.PIPE,
                                        stdout=subprocess.PIPE, text=True)  # fmt: skip
        assert self.process.stdout.readline() == "held\n"

    def release(self) -> None:
        self.process.stdin.close()
        self.process.wait(timeout=60)
        self.process.stdout.close()


@pytest.fixture(scope="module")
def built() -> Path:
    """The compiled planner's library in the usual cache (built there if it is not yet)."""
    assert planner.load(), "numba is a dependency: the planner must compile"
    return compiled.library_path()


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache directory of this test's own."""
    monkeypatch.setenv("MOBMAN_CACHE_DIR", str(tmp_path))
    return tmp_path


def test_old_unused_builds_are_removed_and_nothing_else(cache):
    current = _build_files(cache, compiled.library_name(), days=30)  # the present sources': kept, however old
    shutil.rmtree(current.pop())  # (its staging folder is another test's)
    old = _build_files(cache, OLD, days=8)
    recent = _build_files(cache, "mobman_planner_fedcba9876543210", days=1)  # used a day ago: kept
    foreign = [cache / name for name in ("notes.txt", "mobman_planner_x.so", "mobman_planner_.log")]
    for f in foreign:
        f.write_text("not ours")
        _aged(f, 30)
    (cache / "tmpforeign1").mkdir()
    (cache / "tmpforeign1" / "theirs.txt").write_text("not ours")
    (cache / "tmpab12cd34").mkdir()  # an earlier mobman build's staging folder, left by a killed build
    (cache / "tmpab12cd34" / f"{OLD}{SUFFIX}.so").write_bytes(b"half")
    legacy = [_aged(cache / "tmpab12cd34", 8), _aged(cache / "tmpforeign1", 30)]
    removed = compiled.clean_cache()
    assert sorted(removed) == sorted([*old, legacy[0]])
    assert all(not p.exists() for p in removed)
    assert all(p.exists() for p in [*current, *recent, legacy[1], cache / "tmpforeign1" / "theirs.txt"])
    assert all(p.exists() for p in foreign)
    assert compiled.clean_cache() == []


def test_a_build_in_use_or_being_built_by_another_process_is_kept(cache):
    in_use = _build_files(cache, OLD, days=8)
    building = _build_files(cache, "mobman_planner_fedcba9876543210", days=8)
    holders = [_Holder(in_use[0], "shared"), _Holder(building[1], "exclusive")]  # its library; its lock file
    try:
        assert compiled.clean_cache() == []
        assert all(p.exists() for p in [*in_use, *building])
    finally:
        for h in holders:
            h.release()
    assert sorted(compiled.clean_cache()) == sorted([*in_use, *building])


def test_a_process_that_imported_the_library_keeps_it_from_the_cleaner(built, cache, monkeypatch):
    """A process planning with the compiled library holds it: a cleaner (here, one that takes it for an old
    build: its sources changed) leaves it until that process ends."""
    copy = cache / built.name
    shutil.copy(built, copy)
    user = subprocess.Popen(
        [sys.executable, "-c", "import sys\nfrom mobman.trajectories.jerk import planner\nassert planner.load()\n"
         "print(planner.active().name, flush=True)\nsys.stdin.read()\n"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT), "MOBMAN_CACHE_DIR": str(cache)},
    )  # fmt: skip
    try:
        assert user.stdout.readline() == "compiled\n"
        _aged(copy, 8)  # (the import marked it used: aged again, as after a week of that process)
        monkeypatch.setattr(compiled, "library_name", lambda: "mobman_planner_fedcba9876543210")
        assert compiled.clean_cache() == [] and copy.exists()
    finally:
        user.stdin.close()
        user.wait(timeout=HANG_GUARD)
        user.stdout.close()
    assert compiled.clean_cache() == [copy] and not copy.exists()


def test_importing_a_library_marks_it_used(built, cache):
    copy = cache / built.name
    shutil.copy(built, copy)
    _aged(copy, 8)
    assert compiled.import_library(copy) is not None
    assert time.time() - copy.stat().st_mtime < 3600


def test_a_killed_builds_staging_folder_of_the_present_sources_goes_unless_a_build_runs(cache):
    name = compiled.library_name()
    staging = cache / f"{name}.staging-k1l2"
    staging.mkdir()
    lock = compiled.library_path().with_suffix(".lock")
    lock.write_bytes(b"")
    holder = _Holder(lock, "exclusive")  # a build of them runs: its staging folder is in use
    try:
        assert compiled.clean_cache() == [] and staging.exists()
    finally:
        holder.release()
    assert compiled.clean_cache() == [staging] and not staging.exists() and lock.exists()


def test_the_builds_warnings_reach_its_log(cache, tmp_path_factory):
    """Python hides a PendingDeprecationWarning (numba.pycc's) by default: the build writes it to its log, before
    the reason it failed, and the Python planner stays."""
    fake = tmp_path_factory.mktemp("site")
    (fake / "numba").mkdir()
    (fake / "numba" / "__init__.py").write_text(
        "import warnings\nwarnings.warn('pycc is going', PendingDeprecationWarning)\nraise ImportError('no numba')\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", "import warnings\nfrom mobman.trajectories.jerk import planner\n"
         "with warnings.catch_warnings(record=True) as caught:\n    warnings.simplefilter('always')\n"
         "    print(planner.load(), caught[0].message)\n"],
        capture_output=True, text=True, timeout=HANG_GUARD,
        env={**os.environ, "PYTHONPATH": f"{fake}{os.pathsep}{ROOT}", "MOBMAN_CACHE_DIR": str(cache)},
    )  # fmt: skip
    assert run.stdout == "False the planner was not compiled, it stays in Python: ImportError: no numba\n", run.stderr
    assert compiled.build_warnings() == ["PendingDeprecationWarning: pycc is going"]
