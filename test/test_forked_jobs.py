"""Jobs in forked processes: where they run, failures and interrupts raised here, no orphans."""

import os
import subprocess
import sys
import textwrap
import time

import pytest

# Each case runs in a fresh interpreter: this test process may hold other threads (rclpy's),
# and a fork of it would take the other path of run_jobs.
PRELUDE = """
import os, sys, threading, time
from functools import partial
from pathlib import Path
from tire_force_node.common.forked_jobs import run_jobs
folder = Path(sys.argv[1])

def mark(name):
    (folder / name).write_text(str(os.getpid()))
"""


def run_case(folder, body, timeout=60):
    """Run ``body`` after ``PRELUDE`` with ``folder``; return (exit code, stdout, stderr)."""
    script = PRELUDE + textwrap.dedent(body)
    done = subprocess.run([sys.executable, '-c', script, str(folder)], capture_output=True,
                          text=True, timeout=timeout)
    return done.returncode, done.stdout, done.stderr


def pids(folder):
    """Return {job name: pid of the process that ran it}."""
    return {path.name: int(path.read_text()) for path in folder.iterdir()}


def test_jobs_run_in_lanes_here_and_in_forked_processes(tmp_path):
    code, out, err = run_case(tmp_path, """
        run_jobs([partial(mark, f'job{n}') for n in range(5)], 3)
        print(os.getpid())
    """)
    assert code == 0, err
    ran = pids(tmp_path)
    here = int(out)
    assert sorted(ran) == [f'job{n}' for n in range(5)]
    # Lane 0 (this process) takes jobs 0 and 3; lanes 1 and 2 are two forked processes.
    assert ran['job0'] == ran['job3'] == here
    assert ran['job1'] == ran['job4'] != here
    assert ran['job2'] not in (here, ran['job1'])


@pytest.mark.parametrize('workers', [1, 3])
def test_one_worker_or_another_thread_runs_every_job_here(tmp_path, workers):
    code, out, err = run_case(tmp_path, f"""
        stop = threading.Event()
        if {workers} > 1:
            threading.Thread(target=stop.wait, daemon=True).start()
        run_jobs([partial(mark, f'job{{n}}') for n in range(3)], {workers})
        print(os.getpid())
    """)
    assert code == 0, err
    assert set(pids(tmp_path).values()) == {int(out)}


@pytest.mark.parametrize('error, shown', [('OSError(5, "Input/output error")',
                                           'OSError 5 Input/output error'),
                                          ('KeyboardInterrupt()', 'KeyboardInterrupt  ')])
def test_a_forked_jobs_exception_is_raised_here(tmp_path, error, shown):
    code, out, err = run_case(tmp_path, f"""
        def broken():
            raise {error}
        try:
            run_jobs([partial(mark, 'job0'), broken], 2)
        except BaseException as caught:
            print(type(caught).__name__, getattr(caught, 'errno', ''),
                  getattr(caught, 'strerror', ''))
    """)
    assert code == 0, err
    assert out.strip() == shown.strip()
    assert err == ''  # the forked process printed no traceback
    assert list(pids(tmp_path)) == ['job0']


def test_a_failure_here_stops_the_forked_processes(tmp_path):
    began = time.monotonic()
    code, out, err = run_case(tmp_path, """
        def slow():
            mark('slow')
            time.sleep(60)
            mark('slow_done')

        def interrupted():
            while not (folder / 'slow').exists():
                time.sleep(0.01)
            raise KeyboardInterrupt
        try:
            run_jobs([interrupted, slow], 2)
        except KeyboardInterrupt:
            print('interrupted')
    """)
    assert code == 0, err
    assert out == 'interrupted\n'
    assert time.monotonic() - began < 30
    child = pids(tmp_path)['slow']
    with pytest.raises(ProcessLookupError):
        os.kill(child, 0)  # stopped and reaped: no orphan left
    assert 'slow_done' not in pids(tmp_path)


def test_a_forked_process_that_dies_is_an_error(tmp_path):
    code, out, err = run_case(tmp_path, """
        try:
            run_jobs([partial(mark, 'job0'), partial(os._exit, 3)], 2)
        except RuntimeError as caught:
            print(caught)
    """)
    assert code == 0, err
    assert out == 'a forked job process ended without an answer (exit code 3)\n'
