"""
Independent jobs run at once in processes forked from this one (e.g. a report's figures).

A job is a callable that writes its own output (atomically). A forked process inherits what
its jobs need, so nothing is sent to it; only an exception comes back, and it is raised
here as if the job had run here. Forking is used only where the system has it and this
process runs a single thread (a fork of a process with other threads can deadlock in the
child); otherwise, and with one worker, the jobs run here one after the other.
"""

from __future__ import annotations

import multiprocessing
import signal
import threading
from typing import Any, Callable, List, Optional, Sequence, Tuple

Job = Callable[[], None]


def run_jobs(jobs: Sequence[Job], workers: int) -> None:
    """Run ``jobs`` in up to ``workers`` processes (this one among them); re-raise a failure."""
    lanes = min(max(workers, 1), len(jobs))
    if lanes < 2 or threading.active_count() > 1 or \
            'fork' not in multiprocessing.get_all_start_methods():
        for job in jobs:
            job()
        return
    context = multiprocessing.get_context('fork')
    children: List[Tuple[Any, Any]] = []
    try:
        for lane in range(1, lanes):
            receiver, sender = context.Pipe(duplex=False)
            child = context.Process(target=_lane, args=(jobs[lane::lanes], sender),
                                    daemon=True)
            child.start()
            sender.close()
            children.append((child, receiver))
        for job in jobs[0::lanes]:
            job()
        for child, receiver in children:
            try:
                error: Optional[BaseException] = receiver.recv()
            except EOFError:
                child.join()
                error = RuntimeError(f'a forked job process ended without an answer (exit '
                                     f'code {child.exitcode})')
            if error is not None:
                raise error
    finally:
        for child, receiver in children:
            if child.is_alive():
                child.terminate()  # this process failed or was interrupted
            child.join()
            receiver.close()


def _lane(jobs: Sequence[Job], sender: Any) -> None:
    """Run ``jobs`` in a forked process; send None, or the exception that stopped them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the parent, which stops us
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    error: Optional[BaseException] = None
    try:
        for job in jobs:
            job()
    except BaseException as caught:  # noqa: B902 (raised again in the parent)
        error = caught
    try:
        sender.send(error)
    except Exception:  # noqa: B902 (an exception that does not pickle: say what it was)
        sender.send(RuntimeError(f'{type(error).__name__}: {error}'))
    sender.close()
