"""
Work in child processes: each child sends one answer back; jobs run at once this way.

``Child`` starts a callable in a child process (forked where the caller's context forks:
it inherits what the work needs, nothing is sent to it) that sends the callable's return
value back through a pipe. A child ignores Ctrl-C and dies on SIGTERM: its parent, which
gets the Ctrl-C, stops it (``Child.stop``). ``run_jobs`` runs independent jobs (callables
that write their own output, atomically) in such children at once; an exception comes
back and is raised here as if the job had run here. It forks only where the system can
and this process runs a single thread (a fork of a process with other threads can
deadlock in the child); otherwise, and with one worker, the jobs run here one after the
other.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
import multiprocessing
import pickle
import signal
import threading
from typing import Any, Callable, List, Optional, Sequence

Job = Callable[[], None]


@dataclass
class Child:
    """A child process that sends one answer through ``receiver`` (a pipe's end)."""

    process: Any
    receiver: Any

    @classmethod
    def start(cls, context: Any, work: Callable[[], Any]) -> 'Child':
        """Start ``work`` in a child process of the multiprocessing ``context``."""
        receiver, sender = context.Pipe(duplex=False)
        process = context.Process(target=_answer, args=(work, sender), daemon=True)
        process.start()
        sender.close()
        return cls(process, receiver)

    def answer(self) -> Any:
        """Return what the child sent, once it has ended; EOFError if it ended without."""
        try:
            return self.receiver.recv()
        finally:
            self.process.join()
            self.receiver.close()

    def stop(self) -> None:
        """End the child (terminated if still running) and close its pipe."""
        if self.process.is_alive():
            self.process.terminate()
        self.process.join()
        self.receiver.close()


def _answer(work: Callable[[], Any], sender: Any) -> None:
    """Send ``work()`` from the child process."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the parent, which stops us
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    sender.send(work())
    sender.close()


def run_jobs(jobs: Sequence[Job], workers: int) -> None:
    """Run ``jobs`` in up to ``workers`` processes (this one among them); re-raise a failure."""
    lanes = min(max(workers, 1), len(jobs))
    if lanes < 2 or threading.active_count() > 1 or \
            'fork' not in multiprocessing.get_all_start_methods():
        for job in jobs:
            job()
        return
    context = multiprocessing.get_context('fork')
    children: List[Child] = []
    try:
        for lane in range(1, lanes):
            children.append(Child.start(context, partial(_lane, jobs[lane::lanes])))
        for job in jobs[0::lanes]:
            job()
        for child in children:
            try:
                error: Optional[BaseException] = child.answer()
            except EOFError:
                error = RuntimeError(f'a forked job process ended without an answer (exit '
                                     f'code {child.process.exitcode})')
            if error is not None:
                raise error
    finally:
        for child in children:  # this process failed or was interrupted: stop the others
            child.stop()


def _lane(jobs: Sequence[Job]) -> Optional[BaseException]:
    """Run ``jobs``; return None, or the exception that stopped them (one that pickles)."""
    try:
        for job in jobs:
            job()
    except BaseException as caught:  # noqa: B902 (raised again in the parent)
        try:
            pickle.dumps(caught)
        except Exception:  # noqa: B902 (an exception that does not pickle: say what it was)
            return RuntimeError(f'{type(caught).__name__}: {caught}')
        return caught
    return None
