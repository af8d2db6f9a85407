"""Issue 15, items 1, 2 and 6: a run interrupted at any moment leaves the old output or the new one, whole.

Each test starts ``mobman torques`` in a subprocess over an earlier complete
output set, interrupts it with SIGTERM, SIGHUP, SIGINT or SIGKILL at a
chosen moment (just after mobman's handlers are in place, while it
computes, while it writes its staging directory, during the swap), then
checks: the exit status is 128 + the signal, stderr is one line, the output
directory is the earlier set byte for byte (or, interrupted during the swap,
the new set, whole), no staging directory is left (after SIGKILL the next
run removes it), no process of the run outlives it and none of them
listened on a socket beyond loopback. The moments are found by watching the
process (its caught-signal mask in /proc, the staging directory, a flag
file); the writes and the dynamics are slowed in the child, never the parent's code. Every
wait is bounded.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
import uuid
from collections.abc import Callable
from pathlib import Path

import pytest

from mobman.cli import main
from mobman.files import output
from mobman.files.results import read_csv
from tests.support.scenarios import UNICYCLE_ARC as SCENARIO

pytestmark = pytest.mark.slow  # real processes signalled at chosen moments: minutes on a loaded machine

ROOT = Path(__file__).resolve().parents[2]
WAIT = 300.0
"""A hang guard [s], not a speed check: the longest wait for any moment or for the run to end, about ten times
the slowest run on a loaded 2-core machine; the test fails instead of hanging."""
POLL = 0.005
"""Polling interval [s]."""

CHANGED = SCENARIO.replace("goal = 0.5", "goal = 0.3")
# The child: mobman's CLI, with each staged file's write (SLOW_WRITE seconds) or the swap (SWAP_FLAG) slowed.
HARNESS = """
import os, sys, time
import mobman.files.output as o
slow = float(os.environ.get("SLOW_WRITE", "0"))
if slow:
    write = o._write_bytes
    def slowed(path, content, mode):
        write(path, content, mode)
        time.sleep(slow)
    o._write_bytes = slowed
flag = os.environ.get("SWAP_FLAG")
if flag:
    exchange = o._exchange
    def held(a, b):
        open(flag, "w").close()
        time.sleep(0.5)
        return False if os.environ.get("SWAP_FALLBACK") else exchange(a, b)
    o._exchange = held
computing = os.environ.get("COMPUTE_FLAG")
if computing:
    import mobman.dynamics.inverse as inverse
    dynamics = inverse.torques
    def holding(*args, **kwargs):
        open(computing, "w").close()
        time.sleep(30.0)  # the signal ends this wait, raised here as anywhere in the computation
        return dynamics(*args, **kwargs)
    inverse.torques = holding
from mobman.cli import main
from mobman.files.results import read_csv
sys.exit(main(sys.argv[1:]))
"""


def _snapshot(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _staging(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if output._STAGING in p.name)


def _wait_for(what: str, ready: Callable[[], bool], proc: subprocess.Popen) -> None:
    end = time.monotonic() + WAIT
    while not ready():
        if proc.poll() is not None:
            raise AssertionError(f"the run ended (status {proc.returncode}) before {what}")
        if time.monotonic() > end:
            proc.kill()
            raise AssertionError(f"{what} did not happen within {WAIT} s")
        time.sleep(POLL)


def _caught(pid: int, signum: int) -> bool:
    """Has process ``pid`` installed a handler for ``signum`` (its SigCgt mask in /proc)?"""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    mask = next(int(line.split()[1], 16) for line in status.splitlines() if line.startswith("SigCgt:"))
    return bool(mask >> (signum - 1) & 1)


def _processes_with(token: str) -> list[int]:
    """Processes whose environment carries ``token`` (the run and anything it started, orphans included)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if token.encode() in (entry / "environ").read_bytes():
                    found.append(int(entry.name))
            except OSError:
                continue
    return found


def _listening() -> dict[int, str]:
    """Listening TCP sockets: {inode: local address as in /proc/net/tcp, tcp6}."""
    out = {}
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            if fields[3] == "0A":  # LISTEN
                out[int(fields[9])] = fields[1]
    return out


def _loopback(address: str) -> bool:
    host = address.split(":")[0]
    return host.endswith("7F") and len(host) == 8 or host == "00000000000000000000000001000000"


def _sockets_of(pids: list[int]) -> set[int]:
    inodes = set()
    for pid in pids:
        try:
            for fd in Path(f"/proc/{pid}/fd").iterdir():
                target = os.readlink(fd)
                if target.startswith("socket:["):
                    inodes.add(int(target[8:-1]))
        except OSError:
            continue
    return inodes


class Run:
    """One mobman run in a subprocess, tagged so that its processes and sockets can be found."""

    def __init__(self, argv: list[str], env: dict[str, str] | None = None, harness: bool = False) -> None:
        self.token = f"MOBMAN_SIGNAL_TEST={uuid.uuid4().hex}"
        key, value = self.token.split("=")
        environ = {**os.environ, "PYTHONPATH": str(ROOT), key: value, **(env or {})}
        command = [sys.executable, "-c", HARNESS] if harness else [sys.executable, "-m", "mobman"]
        self.proc = subprocess.Popen(
            [*command, *argv], env=environ, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        self.exposed: set[str] = set()

    def look(self) -> None:
        """Record any socket of the run listening beyond loopback."""
        listening = _listening()
        for inode in _sockets_of(_processes_with(self.token)):
            if inode in listening and not _loopback(listening[inode]):
                self.exposed.add(listening[inode])

    def wait_for(self, what: str, ready: Callable[[], bool]) -> None:
        def check() -> bool:
            self.look()
            return ready()

        _wait_for(what, check, self.proc)

    def finish(self) -> tuple[int, str]:
        try:
            _, err = self.proc.communicate(timeout=WAIT)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.communicate()
            raise AssertionError(f"the run did not end within {WAIT} s") from None
        end = time.monotonic() + 5.0
        while _processes_with(self.token) and time.monotonic() < end:
            time.sleep(0.05)
        assert not _processes_with(self.token), "a process of the run outlived it"
        assert not self.exposed, f"the run listened beyond loopback on {self.exposed}"
        return self.proc.returncode, err


@pytest.fixture(scope="module")
def earlier(tmp_path_factory) -> tuple[Path, dict[str, bytes]]:
    """An earlier complete output set and its files, made by a whole run (which leaves no process or listener)."""
    d = tmp_path_factory.mktemp("earlier")
    (d / "s.toml").write_text(SCENARIO)
    run = Run(["torques", str(d / "s.toml"), "--out", str(d / "out")])
    run.wait_for("the end of the run", lambda: run.proc.poll() is not None)
    code, err = run.finish()
    assert code == 0 and not err, err
    assert {output.MARKER, "result.csv", "animation.html", "index.html", "torques.png"} <= set(os.listdir(d / "out"))
    return d / "out", _snapshot(d / "out")


@pytest.fixture
def place(tmp_path, earlier) -> Path:
    """A folder holding the earlier set as out/ and the changed scenario as s.toml."""
    src, files = earlier
    for name, data in files.items():
        (tmp_path / "out" / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / "out" / name).write_bytes(data)
    (tmp_path / "s.toml").write_text(CHANGED)
    return tmp_path


def _argv(place: Path) -> list[str]:
    return ["torques", str(place / "s.toml"), "--out", str(place / "out")]


def _check_interrupted(code: int, err: str, signum: int, place: Path, earlier_files: dict[str, bytes]) -> None:
    name = signal.Signals(signum).name
    # SIGINT: after mobman's clean-up and its exit(130), CPython itself may end the process by SIGINT when the
    # interrupt landed inside an import (a shell reports both as status 130); SIGTERM and SIGHUP always exit 128 + n.
    assert code == 128 + signum or (signum == signal.SIGINT and code == -signum), err
    assert err.splitlines() == [f"mobman: interrupted ({name}); nothing written"], err
    assert _snapshot(place / "out") == earlier_files
    assert not _staging(place)
    assert sorted(p.name for p in place.iterdir()) == ["out", "s.toml"]


SIGNALS = [signal.SIGTERM, signal.SIGHUP, signal.SIGINT]


@pytest.mark.parametrize("signum", SIGNALS, ids=lambda s: s.name)
def test_signal_as_soon_as_the_handlers_are_in_place(place, earlier, signum) -> None:
    run = Run(_argv(place))
    run.wait_for("mobman's SIGTERM handler", lambda: _caught(run.proc.pid, signal.SIGTERM))
    run.proc.send_signal(signum)
    _check_interrupted(*run.finish(), signum, place, earlier[1])


@pytest.mark.parametrize("signum", SIGNALS, ids=lambda s: s.name)
def test_a_signal_an_extension_turned_into_another_exception_is_still_the_interruption(place, earlier, signum,
                                                                                      monkeypatch, capsys):  # fmt: skip
    """A signal landing inside an extension module's import comes out as that import's error (NumPy's C
    initialisation turned a SIGHUP into 'ImportError: PyCapsule_Import could not import module "datetime"', and
    the run ended with a traceback): the run still ends as interrupted, nothing written, 128 + signal."""
    import mobman.cli as cli

    def mangled(args):  # noqa: ANN001, ANN202 - a command's signature
        try:
            os.kill(os.getpid(), signum)
            time.sleep(5.0)  # (the handler raises here)
        except BaseException:  # noqa: BLE001 - dropped, as PyCapsule_Import drops it
            pass
        raise ImportError('PyCapsule_Import could not import module "datetime"')

    monkeypatch.setattr(cli, "_cmd_torques", mangled)
    code = main(_argv(place))
    assert code == 128 + signum
    name = signal.Signals(signum).name
    assert capsys.readouterr().err.splitlines() == [f"mobman: interrupted ({name}); nothing written"]
    assert _snapshot(place / "out") == earlier[1]


@pytest.mark.parametrize("signum", SIGNALS, ids=lambda s: s.name)
def test_signal_while_computing(place, earlier, tmp_path_factory, signum) -> None:
    """The signal lands in the dynamics, held there by the child (a run signalled a chosen second after its
    handlers were in place had, on a loaded machine, already ended: status 0)."""
    flag = tmp_path_factory.mktemp("flag") / "computing"
    run = Run(_argv(place), {"COMPUTE_FLAG": str(flag)}, harness=True)
    run.wait_for("the dynamics", flag.exists)
    assert _caught(run.proc.pid, signal.SIGTERM) and not _staging(place), "the run was not computing"
    run.proc.send_signal(signum)
    _check_interrupted(*run.finish(), signum, place, earlier[1])


@pytest.mark.parametrize("signum", SIGNALS, ids=lambda s: s.name)
def test_signal_while_staging_the_files(place, earlier, signum) -> None:
    run = Run(_argv(place), {"SLOW_WRITE": "0.1"}, harness=True)

    def two_files_staged() -> bool:
        return any(len(list((place / name).iterdir())) >= 2 for name in _staging(place))

    run.wait_for("two staged files", two_files_staged)
    run.proc.send_signal(signum)
    _check_interrupted(*run.finish(), signum, place, earlier[1])


@pytest.mark.parametrize("fallback", [False, True], ids=["exchange", "two_renames"])
def test_signal_during_the_swap_waits_for_the_new_set(place, earlier, tmp_path_factory, fallback) -> None:
    """Signals are held during the swap (the atomic exchange, or two renames where the file system cannot
    exchange): the new set arrives whole, then the run ends with the signal."""
    flag = tmp_path_factory.mktemp("flag") / "swapping"
    env = {"SWAP_FLAG": str(flag), **({"SWAP_FALLBACK": "1"} if fallback else {})}
    run = Run(_argv(place), env, harness=True)
    run.wait_for("the swap", flag.exists)
    run.proc.send_signal(signal.SIGHUP)
    code, err = run.finish()
    assert code == 128 + signal.SIGHUP, err
    assert err.splitlines() == [f"mobman: interrupted (SIGHUP); wrote only {place / 'out'}"], err
    new = _snapshot(place / "out")
    assert new != earlier[1] and sorted(new) == sorted(earlier[1])  # the same files, new contents: whole
    assert not _staging(place)


def test_sigkill_leaves_the_old_set_and_its_staging_goes_with_the_next_run(place, earlier, capsys) -> None:
    run = Run(_argv(place), {"SLOW_WRITE": "0.1"}, harness=True)
    run.wait_for("a staged file", lambda: any(any((place / n).iterdir()) for n in _staging(place)))
    run.proc.kill()
    code, _ = run.finish()
    assert code == -signal.SIGKILL
    assert _snapshot(place / "out") == earlier[1]
    assert len(_staging(place)) == 1  # SIGKILL cannot be caught: the staging stays, beside (not in) the output
    assert main(_argv(place)) == 0
    assert not _staging(place)
    assert sorted(_snapshot(place / "out")) == sorted(earlier[1])


@pytest.mark.parametrize("existing", [True, False], ids=["over_a_set", "into_nothing"])
def test_concurrent_runs_into_one_directory_leave_one_whole_set(place, existing) -> None:
    """Five runs at once into the same --out: each ends with 0 (or one line and 2), and out/ is one run's set."""
    if not existing:
        shutil.rmtree(place / "out")
    hold = (
        '[time]\nduration = 1.0\ndt = 0.05\n[joints.joint_1]\ntype = "hold"\nvalue = {}\n[outputs]\nfigures = false\n'
    )
    runs = []
    for k in range(5):
        (place / f"s{k}.toml").write_text(hold.format(0.1 * (k + 1)))
        runs.append(Run(["torques", str(place / f"s{k}.toml"), "--out", str(place / "out")]))
    for run in runs:
        code, err = run.finish()
        assert code == 0 or (code == 2 and len(err.splitlines()) == 1), err
    summary = (place / "out" / "summary.txt").read_text()
    k = next(k for k in range(5) if f"s{k}.toml" in summary.splitlines()[0])
    columns = read_csv(place / "out" / "result.csv")
    assert set(columns["theta_1"]) == {0.1 * (k + 1)}  # the result of the run whose summary is there
    assert sorted(os.listdir(place / "out")) == sorted([output.MARKER, "result.csv", "result.json", "summary.txt",
                                                         "animation.html", "index.html"])  # fmt: skip
    assert not _staging(place)
