"""mobman.workers.Workers: a worker gets its next task before the caller handles the result that freed it, and a
worker with nothing left to do ends while the others still work (orderings of events, never timings)."""

from __future__ import annotations

import os
import time
from pathlib import Path

from mobman.workers import workers
from tests.support.hang import hang_guard

HANG_SECONDS = 60  # [s]: each test runs in well under a second; this long is a hang
WAIT = 30.0  # [s]: the longest a task waits for the test's go-ahead (a hang guard, as above)


def _stamped(task: tuple[str, str | None]) -> tuple[int, float]:  # pragma: no cover - runs in a worker
    """Write when this task started into the file ``task[0]``; wait for the file ``task[1]`` when given."""
    started = time.monotonic()
    Path(task[0]).write_text(repr(started))
    if task[1] is not None:
        deadline = started + WAIT
        while not Path(task[1]).exists() and time.monotonic() < deadline:
            time.sleep(0.01)
    return os.getpid(), started


def test_the_next_task_is_sent_before_the_caller_handles_a_result(tmp_path):
    """One worker, three tasks: while the caller is still handling the first result, the second task has begun
    (it was sent before the result was handed on); the old order started it only after the caller returned."""
    tasks = [(str(tmp_path / f"started-{i}"), None) for i in range(3)]
    with hang_guard(HANG_SECONDS), workers(1, _stamped) as pool:
        results = pool.run(tasks)
        index, _ = next(results)
        assert index == 0
        deadline = time.monotonic() + WAIT
        while not (tmp_path / "started-1").exists() and time.monotonic() < deadline:
            time.sleep(0.01)  # the caller is "busy" with result 0, and has not asked for the next one
        assert (tmp_path / "started-1").exists(), "task 1 did not start while result 0 was being handled"
        assert [i for i, _ in results] == [1, 2]


def test_a_worker_with_no_task_left_ends_while_another_works(tmp_path):
    """Two workers, two tasks: the quick one's worker is told to end as soon as its result is in (nothing is
    queued), and has ended while the slow task still runs; every worker is joined when the block is left."""
    go = tmp_path / "go"
    tasks = [(str(tmp_path / "started-quick"), None), (str(tmp_path / "started-slow"), str(go))]
    with hang_guard(HANG_SECONDS), workers(2, _stamped) as pool:
        results = pool.run(tasks)
        index, (quick_pid, _) = next(results)
        assert index == 0
        quick = next(p for p, _ in pool._running if p.pid == quick_pid)
        quick.join(WAIT)
        assert quick.exitcode == 0, "the idle worker was not told to end"
        slow = [p for p, _ in pool._running if p.pid != quick_pid]
        assert len(slow) == 1 and slow[0].is_alive()
        go.write_text("")
        assert [i for i, _ in results] == [1]
    assert all(p.exitcode == 0 for p in [quick, *slow])
