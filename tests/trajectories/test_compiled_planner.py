"""The compiled planner against the Python one it is compiled from, and when a process builds and uses it.

numba compiles the very source of the kernel (``@kernel`` functions); these tests hold the compiled library
to the Python planner (exactly), check that planning never waits for a build (with an empty cache the Python
planner answers, with the same profiles to the bit, until the library is there), that nothing started
outlives the process, and when the library is built again.
"""

from __future__ import annotations

import inspect
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from benchmarks.planner_problems import edge_cases, problems
from mobman import soft_motion
from mobman.trajectories.jerk import compiled, cruise, one_axis, planner, polynomials
from mobman.trajectories.jerk.kernel import KERNELS, kernel

ROOT = Path(__file__).resolve().parents[2]
HANG_GUARD = 900  # [s] a build takes 15 s on an idle 2-core machine, 45 s on a loaded one (nice 19)


@pytest.fixture(scope="module")
def fast():
    """The compiled planner (built into the cache if it is not there yet)."""
    assert planner.load(), "numba is a dependency: the planner must compile"
    fast = planner.active()
    assert fast.name == "compiled"
    return fast


@pytest.fixture
def python_planner(monkeypatch):
    """The Python planner in use for one test (and nothing built or loaded meanwhile)."""
    monkeypatch.setattr(planner, "_active", [planner.PYTHON])
    monkeypatch.setattr(planner, "_state", {"spent": 0.0, "next": float("inf"), "build": None})


def test_compiled_planner_is_the_python_planner_exactly(rng, fast):
    args = problems(rng, 5000)
    cases = list(zip(*(x.tolist() for x in args))) + edge_cases()
    # beyond the limits too: problems without a profile, or with inconsistent states, agree as well
    wild = rng.uniform(-3, 3, (300, 9))
    wild[:, 6:] = [1.0, 0.5, 0.4]  # jerk, acceleration and speed limits
    cases += [tuple(x) for x in wild.tolist()]
    missing = 0
    for problem in cases:
        theirs = one_axis.solve(*problem)
        assert fast.solve(*problem) == theirs, problem
        missing += not theirs[0]
    assert 0 < missing < len(cases) // 5  # both kinds were compared


def test_batch_mode_gives_the_same_profiles_bitwise_on_either_planner(rng, fast, python_planner):
    p0, v0, a0, pf, vf, af, j, a, v = problems(rng, 3000)
    d = pf - p0
    python = soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af, synchronize=False)
    rest = soft_motion(np.zeros_like(d), d, jmax=j, amax=a, vmax=v, synchronize=False)
    planner.use(fast)
    ours = soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af, synchronize=False)
    ours_rest = soft_motion(np.zeros_like(d), d, jmax=j, amax=a, vmax=v, synchronize=False)
    for x, y in ((ours, python), (ours_rest, rest)):
        np.testing.assert_array_equal(x.segment_durations, y.segment_durations)
        np.testing.assert_array_equal(x.segment_jerks, y.segment_jerks)
    for i in range(0, len(d), 97):  # each row is the single solve and the rest-to-rest closed form
        found, t, s, total = one_axis.solve(*(float(x[i]) for x in (p0, v0, a0, pf, vf, af, j, a, v)))
        assert found and t == tuple(ours.segment_durations[i])
        assert one_axis.rest_to_rest(abs(float(d[i])), float(j[i]), float(a[i]), float(v[i])) == tuple(
            ours_rest.segment_durations[i]
        )


def test_a_batch_begun_in_python_is_finished_by_the_compiled_planner_when_it_comes_in(rng, fast, python_planner,
                                                                                     monkeypatch):  # fmt: skip
    """The compiled planner coming in during a Python batch (here: after its second chunk) plans the rest of
    that batch, with the profiles of the Python planner alone, to the bit; nothing waits."""
    p0, v0, a0, pf, vf, af, j, a, v = problems(rng, 6 * planner.BATCH_CHUNK)
    assert len(p0) > 2 * planner.BATCH_CHUNK + 1
    alone = soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af, synchronize=False)
    chunks, given = [], []

    def spent(seconds: float) -> None:
        chunks.append(seconds)
        if len(chunks) == 2:
            planner.use(planner.Planner("compiled", fast.solve, counted, fast.cruise_profile, fast.rest_to_rest_many))

    def counted(*arrays) -> None:
        given.append(len(arrays[0]))
        fast.solve_many(*arrays)

    monkeypatch.setattr(planner, "_spent", spent)
    mixed = soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af, synchronize=False)
    assert len(chunks) == 2 and given == [len(p0) - 2 * planner.BATCH_CHUNK]
    np.testing.assert_array_equal(mixed.segment_durations, alone.segment_durations)
    np.testing.assert_array_equal(mixed.segment_jerks, alone.segment_jerks)
    assert np.all(np.isfinite(mixed.durations))


def test_compiled_cruise_search_is_the_python_one_exactly(rng, fast):
    """Synchronisation's search for a cruise velocity, compiled and in Python, on random slower durations."""
    args = problems(rng, 3000)
    found = 0
    for problem in zip(*(x.tolist() for x in args)):
        ok, _, _, duration = one_axis.solve(*problem)
        slower = (*problem, duration * (1 + 10 ** rng.uniform(-7, 0.7)))
        theirs = cruise.cruise_profile(*slower)
        assert fast.cruise_profile(*slower) == theirs, slower
        found += theirs[0]
    assert found > 1000


def test_a_library_that_disagrees_with_the_python_planner_is_not_used(monkeypatch, fast, python_planner):
    """A library that imports but gives other profiles (here: the Python planner's target tolerance changed
    under it) is refused with a warning, and the Python planner stays."""
    monkeypatch.setattr(one_axis, "TARGET_RTOL", 0.5)  # the Python planner now accepts candidates that miss
    assert not compiled.agrees(_raw_library(), compiled.CHECKS, cruise_checks=0)
    monkeypatch.setattr(planner, "_state", {"spent": 1.0, "next": 0.0, "build": None})
    with pytest.warns(UserWarning, match="disagrees with the Python one; the planner stays in Python"):
        planner._spent(0.0)
    assert planner.active() is planner.PYTHON and planner._state["next"] == float("inf")


def _raw_library():
    """The built library, imported without its check."""
    import importlib.machinery
    import importlib.util

    path = compiled.library_path()
    name = path.name.split(".")[0]
    loader = importlib.machinery.ExtensionFileLoader(name, str(path))
    module = importlib.util.module_from_spec(importlib.util.spec_from_file_location(name, path, loader=loader))
    loader.exec_module(module)
    return module


def _fresh(code: str, cwd: Path | None = None, args: tuple[str, ...] | list[str] = (), **env: str) -> str:
    run = subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=HANG_GUARD,
        env={**os.environ, "PYTHONPATH": str(ROOT), **env}, cwd=cwd,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    return run.stdout


def test_with_an_empty_cache_planning_never_waits_and_gives_the_compiled_profiles(tmp_path, fast):
    """An empty cache: the Python planner answers while the library is built in a subprocess; its profiles
    are the compiled planner's to the bit; the library, once built, is used without a call that waits."""
    out = _fresh(
        "import json, sys, time\n"
        "import numpy as np\n"
        "from mobman import soft_motion\n"
        "from mobman.trajectories.jerk import planner\n"
        "from benchmarks.planner_problems import problems\n"
        "cases = list(zip(*(x.tolist() for x in problems(np.random.default_rng(3), 4000))))\n"
        "answers, names, longest = [], [], 0.0\n"
        "while planner.active().name == 'python':\n"
        "    for p in cases[:300]:\n"
        "        start = time.perf_counter()\n"
        "        t = soft_motion(p[0], p[3], jmax=p[6], amax=p[7], vmax=p[8], v0=p[1], a0=p[2], vf=p[4], af=p[5])\n"
        "        longest = max(longest, time.perf_counter() - start)\n"
        "        names.append(planner.active().name)\n"
        "        answers.append(t.segment_durations[0].tolist() + t.segment_jerks[0].tolist())\n"
        "    time.sleep(0.2)  # between rounds: the build's CPU (the test's length, not its claim)\n"
        "build = planner._state['build']\n"
        "print(json.dumps({'answers': answers, 'names': names, 'longest': longest, 'numba': 'numba' in sys.modules,\n"
        "                  'built': build is not None and build.wait(60) == 0}))\n",
        MOBMAN_CACHE_DIR=str(tmp_path),
    )
    import json

    run = json.loads(out)
    names = run["names"]
    assert names.count("python") >= 300 and names[-1] == "compiled", names.count("python")  # both answered
    assert run["built"] and not run["numba"]  # built by the subprocess; the planning process never imported numba
    assert run["longest"] < 1.0  # no call waited for the build (which took far longer): a hang guard, not a timing
    cases = list(zip(*(x.tolist() for x in problems(np.random.default_rng(3), 4000))))[:300]
    for k, answer in enumerate(run["answers"]):
        p = cases[k % 300]
        found, t, sign, _ = fast.solve(*p)
        assert found and answer == list(t) + [sign * p[6] * x for x in one_axis.PATTERN], (k, names[k])
    assert len(list(tmp_path.glob("mobman_planner_*.so"))) == 1


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as stat:  # a zombie (exited, not yet reaped by init) is not running
        return stat.read().split(") ")[1][0] != "Z"


def test_a_build_does_not_outlive_the_process_that_started_it(tmp_path):
    out = _fresh(
        "from mobman.trajectories.jerk import compiled\n"
        "build = compiled.start_build()\n"
        "print(build.process.pid, build.running())\n",
        MOBMAN_CACHE_DIR=str(tmp_path),
    )
    pid, running = out.split()
    assert running == "True" and not _alive(int(pid))  # killed at exit


def test_a_build_ends_when_its_parent_is_killed(tmp_path):
    """SIGKILL leaves no exit handler: the build sees its stdin close and quits."""
    parent = subprocess.Popen(
        [sys.executable, "-c", "import time\nfrom mobman.trajectories.jerk import compiled\n"
         "build = compiled.start_build()\nprint(build.process.pid, flush=True)\ntime.sleep(600)\n"],
        stdout=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT), "MOBMAN_CACHE_DIR": str(tmp_path)},
    )  # fmt: skip
    try:
        pid = int(parent.stdout.readline())
        assert _alive(pid)
    finally:
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        parent.stdout.close()
    end = time.monotonic() + 60  # hang guard (it quits within the interpreter's thread switch, milliseconds)
    while _alive(pid) and time.monotonic() < end:
        time.sleep(0.05)
    assert not _alive(pid)
    assert not list(tmp_path.glob("mobman_planner_*.so"))  # nothing half-written left in place


def test_a_process_uses_a_built_library_after_a_little_python_planning(fast):
    out = _fresh(
        "import sys\n"
        "from mobman import soft_motion\n"
        "from mobman.trajectories.jerk import planner\n"
        "calls = 0\n"
        "while planner.active().name == 'python' and calls < 100000:\n"
        "    soft_motion(0.0, 1.0, jmax=2.0, amax=1.0, vmax=1.0, v0=0.3, a0=0.1, vf=-0.2)\n"
        "    calls += 1\n"
        "print(planner.active().name, planner._state['build'] is None, 'numba' in sys.modules, 10 < calls < 20000)\n"
    )
    assert out.split() == ["compiled", "True", "False", "True"]


def test_rest_to_rest_calls_alone_never_build_or_load_anything(tmp_path):
    out = _fresh(
        "import sys, time\n"
        "from mobman import soft_motion\n"
        "from mobman.trajectories.jerk import planner\n"
        "end = time.perf_counter() + 1.0\n"
        "while time.perf_counter() < end:\n"
        "    soft_motion(0.0, 1.0, jmax=2.0, amax=1.0, vmax=1.0)\n"
        "print('numba' in sys.modules, planner._state['build'], planner.active().name)\n",
        MOBMAN_CACHE_DIR=str(tmp_path),
    )
    assert out.split() == ["False", "None", "python"]


def test_mobman_planner_python_keeps_the_python_planner(tmp_path):
    out = _fresh(
        "from mobman import soft_motion\n"
        "from mobman.trajectories.jerk import planner\n"
        "for _ in range(5000):\n"
        "    soft_motion(0.0, 1.0, jmax=2.0, amax=1.0, vmax=1.0, v0=0.3, a0=0.1, vf=-0.2)\n"
        "print(planner._state['build'], planner.active().name, planner._state['spent'] > planner.BUILD_AFTER,\n"
        "      planner.load())\n",
        MOBMAN_CACHE_DIR=str(tmp_path), MOBMAN_PLANNER="python",
    )  # fmt: skip
    assert out.split() == ["None", "python", "True", "False"]


def test_without_numba_the_build_fails_and_the_python_planner_stays(tmp_path):
    fake = tmp_path / "site"
    (fake / "numba").mkdir(parents=True)
    (fake / "numba" / "__init__.py").write_text("raise ImportError('no numba here')\n")
    out = _fresh(
        "import warnings\n"
        "from mobman import soft_motion\n"
        "from mobman.trajectories.jerk import planner\n"
        "with warnings.catch_warnings(record=True) as caught:\n"
        "    warnings.simplefilter('always')\n"
        "    print(planner.load(), planner.active().name)\n"
        "print(caught[0].message)\n"
        "print(round(soft_motion(0.0, 1.0, jmax=2.0, amax=1.0, vmax=1.0, v0=0.3, a0=0.1, vf=-0.2).duration, 9))\n",
        MOBMAN_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=f"{fake}{os.pathsep}{ROOT}",
    )  # fmt: skip
    lines = out.splitlines()
    assert lines[0] == "False python"
    assert lines[1] == "the planner was not compiled, it stays in Python: ImportError: no numba here"
    found, _, _, total = one_axis.solve(0.0, 0.3, 0.1, 1.0, -0.2, 0.0, 2.0, 1.0, 1.0)
    assert lines[2] == str(round(total, 9))


def test_the_library_is_named_by_a_digest_of_every_source_it_is_made_of(tmp_path, fast):
    """A changed constant in any kernel module (or in the build) names another library: it is built afresh."""
    import shutil

    stamp = compiled.fingerprint()
    assert compiled.library_path().name.startswith(f"mobman_planner_{stamp}.")
    copy = tmp_path / "mobman"
    shutil.copytree(ROOT / "mobman", copy, ignore=shutil.ignore_patterns("__pycache__"))
    code = (
        "from mobman.trajectories.jerk import compiled\n"
        f"print(compiled.__file__.startswith({str(tmp_path)!r}), compiled.fingerprint())"
    )
    assert _fresh(code, cwd=tmp_path, PYTHONPATH=str(tmp_path)).split() == ["True", stamp]
    for module in ("one_axis", "polynomials", "kernel"):
        source = copy / "trajectories" / "jerk" / f"{module}.py"
        text = source.read_text()
        source.write_text(text + "\n# changed\n")
        changed = _fresh(code, cwd=tmp_path, PYTHONPATH=str(tmp_path)).split()
        assert changed[0] == "True" and changed[1] != stamp, module
        source.write_text(text)


def test_every_function_of_the_kernel_modules_is_registered():
    """The compiled planner is made of the registered functions: none of the kernel's may be left out."""
    for module in (one_axis, cruise, polynomials):
        for name, fn in vars(module).items():
            if inspect.isfunction(fn) and fn.__module__ == module.__name__:
                assert KERNELS.get(name) is fn, f"{module.__name__}.{name} is not registered with @kernel"


def test_two_kernel_functions_may_not_share_a_name():
    def solve():  # noqa: ANN202 - a stand-in of another module
        return 0.0

    solve.__module__ = "elsewhere"
    with pytest.raises(ValueError, match="two kernel functions are named solve: mobman.trajectories.jerk.one_axis and"):
        kernel(solve)
    assert KERNELS["solve"] is one_axis.solve


def test_mobman_compile_finds_the_library(fast, capsys):
    from mobman.cli import main

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["compile"]) == 0
    assert capsys.readouterr().out == f"compiled planner found: {compiled.library_path()}\n"


def test_a_forked_child_waits_for_its_parents_build_and_uses_its_library(tmp_path, fast):
    """multiprocessing's fork start: the child inherits the parent's build (not its own child): it must keep
    looking for the library, not take the build for a failed one."""
    out = _fresh(
        "import os, shutil, sys, time\n"
        "from mobman.trajectories.jerk import compiled, planner\n"
        "planner._state['build'] = compiled.start_build()\n"
        "planner._state['spent'] = planner._state['next'] = 1.0\n"
        "pid = os.fork()\n"
        "if pid == 0:\n"
        "    planner._spent(0.0)\n"
        "    ok = planner._state['next'] < float('inf') and planner.active().name == 'python'\n"
        "    os.makedirs(compiled.cache_dir(), exist_ok=True)\n"
        "    shutil.copy(sys.argv[1], compiled.library_path())  # as if the parent's build had finished\n"
        "    planner._spent(1.0)\n"
        "    os._exit(0 if ok and planner.active().name == 'compiled' else 1)\n"
        "_, status = os.waitpid(pid, 0)\n"
        "print(status)\n",
        MOBMAN_CACHE_DIR=str(tmp_path),
        args=[str(compiled.library_path())],
    )
    assert out.split() == ["0"]


def test_the_compiled_planner_answers_a_division_by_zero_as_the_python_planner(fast, capsys):
    """Limits of 1e-300 divide by zero inside the compiled kernel (Python's error model: ZeroDivisionError, a
    traceback of ``mobman plan`` once the library was loaded); the Python planner's non-finite profile is
    refused in one line instead."""
    from mobman.cli import main

    d, tiny = np.array([1e308]), np.array([1e-300])
    python_seg = np.empty((1, 7))
    planner.PYTHON.rest_to_rest_many(d, tiny, tiny, tiny, python_seg)
    compiled_seg = np.empty((1, 7))
    fast.rest_to_rest_many(d, tiny, tiny, tiny, compiled_seg)
    np.testing.assert_array_equal(compiled_seg, python_seg)
    planner.use(fast)
    args = ["--start", "0", "--goal", "1e308", "--jmax", "1e-300", "--amax", "1e-300", "--vmax", "1e-300"]
    assert main(["plan", *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "profile of axis 0 is not finite" in err, err
