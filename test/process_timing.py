"""
How long a process takes to stop on one signal, of its own time (not the scheduler's).

On a loaded machine (other suites on the same 2 cores, the tests themselves at nice 10) a
node's shutdown needs about 0.15-0.25 s of CPU, and its main thread can wait several
seconds in the run queue for it: measured at load 7, a wall time of 7.1 s held 6.6 s of
run-queue wait and 0.45 s of the node's own. The kernel counts that wait per thread
(``/proc/PID/schedstat``: CPU ns, run-queue wait ns, slices), and a zombie keeps its main
thread's counts until it is reaped, so the wall time from the signal to the exit, less the
main thread's run-queue wait in between, is the time the node itself took: running, or
blocked on something (a spin timeout, a join). That is what a stop bound asserts.
"""

import os
from pathlib import Path
import subprocess
import threading
import time
from typing import Optional, Tuple

from node_test_utils import clean_shm


def _run_queue_wait_s(task: str) -> Optional[float]:
    """Return a thread's run-queue wait so far, s (None where the kernel counts none)."""
    try:
        return int(Path(f'/proc/{task}/schedstat').read_text().split()[1]) / 1e9
    except (OSError, IndexError, ValueError):
        return None


def stop_once(process: subprocess.Popen, sig: int,
              timeout_s: float = 10.0) -> Tuple[Optional[int], float, float]:
    """
    Send ``sig`` once and wait for the exit; return (exit code, own s, wall s).

    The exit code is None when the process was still running after ``timeout_s`` (then it
    is killed). ``own`` is the wall time from the signal to the exit less the run-queue
    wait in between of the process's main thread and of this one (which may wait to see
    the exit); the wall time itself where ``/proc`` counts none.
    """
    killed = []

    def kill() -> None:
        killed.append(True)
        process.kill()
    killer = threading.Timer(timeout_s, kill)
    before = [_run_queue_wait_s(task) for task in (str(process.pid), 'thread-self')]
    started = time.monotonic()
    process.send_signal(sig)
    killer.start()
    try:  # blocks until the exit and leaves a zombie, whose counts can still be read
        os.waitid(os.P_PID, process.pid, os.WEXITED | os.WNOWAIT)
        wall = time.monotonic() - started
        after = [_run_queue_wait_s(task) for task in (str(process.pid), 'thread-self')]
    finally:
        killer.cancel()
    returncode = process.wait()
    if killed:
        clean_shm()  # a killed node leaves its shared-memory files
        return None, wall, wall
    if None in before + after:
        return returncode, wall, wall
    return returncode, wall - sum(b - a for a, b in zip(before, after)), wall


class OwnClock:
    """
    The wall time since it was made, less this thread's run-queue wait since then.

    What the code of this thread took itself (running, or blocked on a timer or a message),
    as :func:`stop_once` takes it of a process: an in-process node spun by this thread,
    its messages delivered in this thread, is timed so whatever else runs on the machine.
    """

    def __init__(self) -> None:
        """Start now."""
        self._wall = time.monotonic()
        self._waited = _run_queue_wait_s('thread-self')

    def seconds(self) -> float:
        """Return the own time since the start, s (the wall time where /proc counts none)."""
        wall = time.monotonic() - self._wall
        waited = _run_queue_wait_s('thread-self')
        if waited is None or self._waited is None:
            return wall
        return wall - (waited - self._waited)
