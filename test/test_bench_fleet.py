"""bench/bench_fleet.py runs end to end on small bags (the figures themselves: see docs)."""

from pathlib import Path
import re
import subprocess
import sys

BENCH = Path(__file__).resolve().parents[1] / 'bench' / 'bench_fleet.py'


def test_the_fleet_benchmark_smoke_runs(tmp_path):
    done = subprocess.run([sys.executable, str(BENCH), '--rate', '40', '--duration', '4',
                           '--bags', '2', '--no-dask', '--keep', str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    for pattern in (r'compare / rosbags loop = \d+\.\d\dx', r'PSS sum \d+\.\d\d',
                    r'2 bags: --workers 1 .* speed-up \d+\.\d\dx', r'load average after'):
        assert re.search(pattern, done.stdout), (pattern, done.stdout)
    assert sorted(p.name for p in tmp_path.iterdir()) == ['drive_40hz_4s_seed1',
                                                          'drive_40hz_4s_seed2']
