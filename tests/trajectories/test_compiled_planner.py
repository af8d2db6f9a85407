"""The compiled single-problem planner against the Python one it is compiled from, and the batch planner.

numba compiles the very source of ``mobman.trajectories.jerk.one_axis``; these tests hold the compiled
functions to the Python ones (exactly), to the NumPy batch planner (to rounding), and check when a
process loads them: after BREAK_EVEN seconds of Python planning, on request, never without numba.
"""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from mobman import soft_motion
from mobman.trajectories.jerk import compiled, cruise, jerk_limited, one_axis
from tests.support.planner_problems import SAME_ATOL, SAME_RTOL, edge_cases, problems


@pytest.fixture(scope="module")
def solvers():
    assert compiled.load(), "numba is a dependency: the planner must compile"
    import numba

    kernel = compiled._compile(numba, cache=True)
    assert compiled._agrees(kernel)  # compiled (loaded from numba's cache) now, before any other compilation
    return one_axis._solve, compiled.many(), kernel


def test_compiled_planner_is_the_python_planner_exactly(rng, solvers):
    solve = solvers[0]
    assert solve is not one_axis.solve
    args = problems(rng, 5000)
    cases = list(zip(*(x.tolist() for x in args))) + edge_cases()
    # beyond the limits too: problems without a profile, or with inconsistent states, agree as well
    wild = rng.uniform(-3, 3, (300, 9))
    wild[:, 6:] = [1.0, 0.5, 0.4]  # jerk, acceleration and speed limits
    cases += [tuple(x) for x in wild.tolist()]
    missing = 0
    for problem in cases:
        theirs = one_axis.solve(*problem)
        assert solve(*problem) == theirs, problem
        missing += not theirs[0]
    assert 0 < missing < len(cases) // 5  # both kinds were compared


def test_compiled_batch_equals_the_numpy_batch_planner(rng, solvers):
    solve, many = solvers[:2]
    args = problems(rng, 20000)
    args = [np.concatenate([x, [x[0] * 0 + (3.0 if k == 1 else 1.0)]]) for k, x in enumerate(args)]  # + one unreachable
    n = len(args[0])
    seg, sign, total = np.empty((n, 7)), np.empty(n), np.empty(n)
    many(*args, seg, sign, total)
    ref_seg, ref_jerks, ref_total = jerk_limited.time_optimal(*args)
    finite = np.isfinite(ref_total)
    assert not finite[-1] and finite[:-1].all()
    np.testing.assert_array_equal(np.isfinite(total), finite)
    np.testing.assert_allclose(total[finite], ref_total[finite], rtol=SAME_RTOL, atol=0)
    gap = np.abs(seg[finite] - ref_seg[finite]) / (1 + ref_total[finite, None])
    assert gap.max() <= SAME_ATOL, gap.max()
    np.testing.assert_array_equal((sign * args[6])[:, None] * jerk_limited.PATTERN, ref_jerks)
    for i in range(0, n, 997):  # and each row is the single solve
        found, t, s, d = solve(*(float(x[i]) for x in args))
        assert (found, s, d) == (bool(finite[i]), sign[i], total[i]) and (not found or t == tuple(seg[i]))


def test_soft_motion_batch_uses_the_compiled_planner_and_agrees(rng, solvers):
    p0, v0, a0, pf, vf, af, j, a, v = problems(rng, 3000)
    ours = soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af, synchronize=False)
    seg, jerks, total = jerk_limited.time_optimal(p0, v0, a0, pf, vf, af, j, a, v)
    np.testing.assert_allclose(ours.durations, total, rtol=SAME_RTOL, atol=0)
    assert np.max(np.abs(ours.segment_durations - seg) / (1 + total[:, None])) <= SAME_ATOL
    np.testing.assert_array_equal(ours.segment_jerks, jerks)


def test_compiled_cruise_search_is_the_python_one_exactly(rng, solvers):
    """Synchronisation's search for a cruise velocity, compiled and in Python, on random slower durations."""
    assert cruise._cruise is not cruise.cruise_profile
    args = problems(rng, 3000)
    found = 0
    for problem in zip(*(x.tolist() for x in args)):
        ok, _, _, duration = one_axis.solve(*problem)
        slower = (*problem, duration * (1 + 10 ** rng.uniform(-7, 0.7)))
        theirs = cruise.cruise_profile(*slower)
        assert cruise._cruise(*slower) == theirs, slower
        found += theirs[0]
    assert found > 1000


def test_a_planner_compiled_from_other_constants_is_caught(monkeypatch, solvers):
    """numba's cache checks only the source's stamp: a kernel compiled with other constants must not be used."""
    import numba

    monkeypatch.setattr(one_axis, "TARGET_RTOL", 0.5)  # a shorter candidate that misses the target may pass
    stale = compiled._compile(numba, cache=False)
    monkeypatch.undo()
    assert not compiled._agrees(stale)
    assert compiled._agrees(solvers[2])
    # load() keeps the Python planner, with a warning, when what it compiled (or found cached) disagrees
    monkeypatch.setattr(compiled, "_compile", lambda numba, cache: stale)
    monkeypatch.setattr(compiled, "_state", {"spent": 0.0, "tried": False, "many": None})
    monkeypatch.setattr(one_axis, "_solve", one_axis.solve)
    with pytest.warns(UserWarning, match="the compiled planner disagrees with the Python one"):
        assert compiled.load() is False
    assert one_axis._solve is one_axis.solve and compiled.many() is None


def _fresh(code: str, cwd: Path | None = None, **env: str) -> str:
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env={**os.environ, **env}, cwd=cwd
    )
    assert run.returncode == 0, run.stderr
    return run.stdout


def test_a_process_loads_the_compiled_planner_after_break_even_seconds_of_python_planning():
    out = _fresh(
        "import sys\n"
        "from mobman import soft_motion\n"
        "from mobman.trajectories import compiled, one_axis\n"
        "compiled.BREAK_EVEN = 0.05\n"
        "calls = 0\n"
        "while not compiled.loaded() and calls < 100000:\n"
        "    soft_motion(0.0, 1.0, jmax=2.0, amax=1.0, vmax=1.0, v0=0.3, a0=0.1, vf=-0.2)\n"
        "    calls += 1\n"
        "    if calls == 1: print('numba' in sys.modules, compiled.loaded())\n"
        "print(compiled.loaded(), one_axis._solve is not one_axis.solve, 10 < calls < 5000)\n"
    )
    assert out.split() == ["False", "False", "True", "True", "True"]


def test_rest_to_rest_calls_alone_never_load_numba():
    out = _fresh(
        "import sys, time\n"
        "from mobman import soft_motion\n"
        "end = time.perf_counter() + 1.0\n"
        "while time.perf_counter() < end:\n"
        "    soft_motion(0.0, 1.0, jmax=2.0, amax=1.0, vmax=1.0)\n"
        "print('numba' in sys.modules)\n"
    )
    assert out.split() == ["False"]


def test_without_numba_the_python_planner_stays():
    out = _fresh(
        "import sys\n"
        "sys.modules['numba'] = None  # as if it were not installed\n"
        "from mobman import soft_motion\n"
        "from mobman.trajectories import compiled, one_axis\n"
        "print(compiled.load(), compiled.loaded(), one_axis._solve is one_axis.solve, compiled.many())\n"
        "t = soft_motion(0.0, 1.0, jmax=2.0, amax=1.0, vmax=1.0, v0=0.3, a0=0.1, vf=-0.2)\n"
        "print(round(t.duration, 9))\n"
    )
    found, _, _, total = one_axis.solve(0.0, 0.3, 0.1, 1.0, -0.2, 0.0, 2.0, 1.0, 1.0)
    assert out.split() == ["False", "False", "True", "None", str(round(total, 9))]


def test_with_numba_jit_disabled_the_python_planner_stays():
    """NUMBA_DISABLE_JIT=1 makes njit return the Python functions: the batch would loop in Python."""
    out = _fresh(
        "from mobman.trajectories import compiled, one_axis\n"
        "print(compiled.load(), one_axis._solve is one_axis.solve, compiled.many())\n",
        NUMBA_DISABLE_JIT="1",
    )
    assert out.split() == ["False", "True", "None"]


def test_a_failing_compilation_warns_once_and_keeps_the_python_planner(monkeypatch):
    def fail(numba, cache):
        raise RuntimeError("LLVM says no\nsecond line")

    monkeypatch.setattr(compiled, "_compile", fail)
    monkeypatch.setattr(compiled, "_state", {"spent": 0.0, "tried": False, "many": None})
    monkeypatch.setattr(one_axis, "_solve", one_axis.solve)
    with pytest.warns(UserWarning, match=r"^the planner was not compiled, it stays in Python: LLVM says no$"):
        assert compiled.load() is False
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert compiled.load() is False  # tried once
    assert one_axis._solve is one_axis.solve and compiled.many() is None


def test_the_cache_is_named_by_a_digest_of_every_source_it_is_made_of(tmp_path, solvers):
    """numba checks only a function's own file; a changed constant elsewhere must change the cache's names."""
    import shutil

    import numba

    stamp = compiled._fingerprint(numba)
    cached = Path(one_axis.__file__).parent / "__pycache__"
    assert list(cached.glob(f"one_axis.solve_{stamp}-*.nbi")), "the loaded planner is cached under its digest"
    copy = tmp_path / "mobman"
    shutil.copytree(Path(one_axis.__file__).parents[1], copy, ignore=shutil.ignore_patterns("__pycache__"))
    code = (
        "import numba\nfrom mobman.trajectories import compiled\n"
        f"print(compiled.__file__.startswith({str(tmp_path)!r}), compiled._fingerprint(numba))"
    )
    assert _fresh(code, cwd=tmp_path).split() == ["True", stamp]  # the same sources elsewhere: the same digest
    limited = copy / "trajectories" / "jerk_limited.py"
    limited.write_text(limited.read_text().replace("LIMIT_RTOL = 1e-9", "LIMIT_RTOL = 1e-3"))
    changed = _fresh(code, cwd=tmp_path).split()
    assert changed[0] == "True" and changed[1] != stamp
