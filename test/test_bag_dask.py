"""tire_force_compare --scheduler on a real Dask cluster: a scheduler and two workers here."""

import json
from pathlib import Path
import subprocess
import sys
import time

from bag_test_utils import make_drive_bag
import pytest
from tire_force_node.bag import compare

distributed = pytest.importorskip('distributed', reason='dask distributed is not installed '
                                  "(pip install '.[fleet]')")
DASK = Path(sys.executable).parent / 'dask'
START_S = 60.0


def _stop(processes):
    """Stop every process: terminate, then kill what is still running after 10 s."""
    for process in reversed(processes):
        process.terminate()
    for process in reversed(processes):
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=10)


@pytest.fixture
def cluster(tmp_path):
    """Start ``dask scheduler`` and two ``dask worker`` on 127.0.0.1; yield the address."""
    file = tmp_path / 'scheduler.json'
    log = (tmp_path / 'dask.log').open('w')
    processes = []
    try:
        processes.append(subprocess.Popen(
            [str(DASK), 'scheduler', '--host', '127.0.0.1', '--port', '0', '--no-dashboard',
             '--scheduler-file', str(file)], stdout=log, stderr=subprocess.STDOUT))
        deadline = time.monotonic() + START_S
        while not file.exists() and time.monotonic() < deadline:
            assert processes[0].poll() is None, (tmp_path / 'dask.log').read_text()
            time.sleep(0.2)
        address = json.loads(file.read_text())['address']
        for number in range(2):
            processes.append(subprocess.Popen(
                [str(DASK), 'worker', address, '--host', '127.0.0.1', '--nthreads', '1',
                 '--no-nanny', '--no-dashboard', '--name', f'worker{number}',
                 '--local-directory', str(tmp_path / f'worker{number}')],
                stdout=log, stderr=subprocess.STDOUT))
        with distributed.Client(address, timeout=START_S) as client:
            client.wait_for_workers(2, timeout=START_S)
        yield address
    finally:
        _stop(processes)
        log.close()


@pytest.mark.timeout(300)
def test_compare_on_the_cluster_equals_the_single_process_run(cluster, tmp_path, capsys):
    bags = [make_drive_bag(tmp_path / name, storage, rate=rate, duration=2.0,
                           measured='mf61', noise=50.0)
            for name, storage, rate in (('a', 'sqlite3', 40.0), ('b', 'mcap', 30.0),
                                        ('c', 'sqlite3', 25.0))]
    results = {}
    for label, options in (('local', ['--workers', '1']), ('dask', ['--scheduler', cluster])):
        out = tmp_path / label
        code = compare.main([*map(str, bags), '--reference', 'measured', '--models',
                             'dugoff,mf61', '--out', str(out), *options])
        err = capsys.readouterr().err
        assert code == 0, err
        assert err.count('done in') == 3  # progress per bag
        results[label] = (json.loads((out / 'metrics.json').read_text()),
                          (out / 'metrics.csv').read_text(), (out / 'fleet.csv').read_text())
    assert results['dask'] == results['local']
    # The work ran on the cluster's two workers.
    with distributed.Client(cluster, timeout=START_S) as client:
        assert len(client.scheduler_info()['workers']) == 2
