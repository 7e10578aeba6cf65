"""The ROS packaging: colcon build and colcon test of this package, and the install tree."""

from importlib import metadata
import os
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
COLCON = Path(sys.executable).with_name('colcon')
PACKAGE = 'tire_force_node'


def console_scripts():
    dist = metadata.distribution(PACKAGE)
    return sorted(ep.name for ep in dist.entry_points if ep.group == 'console_scripts')


def run(args, cwd, env=None):
    result = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True,
                            timeout=600)
    assert result.returncode == 0, f'{args} failed:\n{result.stdout}\n{result.stderr}'
    return result


@pytest.fixture(scope='module')
def colcon_ws(tmp_path_factory):
    ws = tmp_path_factory.mktemp('colcon_ws')
    run([str(COLCON), 'build', '--base-paths', str(ROOT), '--build-base', str(ws / 'build'),
         '--install-base', str(ws / 'install')], cwd=ws)
    return ws


def test_install_tree_has_share_files_and_executables(colcon_ws):
    prefix = colcon_ws / 'install' / PACKAGE
    share = prefix / 'share' / PACKAGE
    assert (prefix / 'share/ament_index/resource_index/packages' / PACKAGE).is_file()
    assert (share / 'package.xml').read_text() == (ROOT / 'package.xml').read_text()
    for folder, pattern in (('config', '*.yaml'), ('launch', '*.launch.py')):
        shipped = sorted(p.name for p in (ROOT / folder).glob(pattern))
        assert sorted(p.name for p in (share / folder).glob(pattern)) == shipped
    # `ros2 run tire_force_node X` looks for executables in lib/<package>.
    scripts = console_scripts()
    assert 'tire_force_paper' in scripts
    for name in scripts:
        assert os.access(prefix / 'lib' / PACKAGE / name, os.X_OK), name


def test_installed_package_runs_from_install_tree(colcon_ws, tmp_path):
    prefix = colcon_ws / 'install' / PACKAGE
    site = next(prefix.glob('lib/python3*/site-packages'))
    env = dict(os.environ, PYTHONPATH=str(site), AMENT_PREFIX_PATH=str(prefix))
    probe = ('import tire_force_node, ament_index_python as a; '
             'print(tire_force_node.__file__); '
             f'print(a.get_package_share_directory("{PACKAGE}"))')
    out = run([sys.executable, '-c', probe], cwd=tmp_path, env=env).stdout.split()
    assert out[0].startswith(str(site)) and out[1] == str(prefix / 'share' / PACKAGE)
    run([sys.executable, str(prefix / 'lib' / PACKAGE / 'tire_force_paper'), '--out',
         str(tmp_path / 'paper')], cwd=tmp_path, env=env)
    assert (tmp_path / 'paper' / 'paper_table.csv').is_file()


#: Run again by colcon test in the workspace: the lint tests, and every test that starts the
#: package's executables (found in install/<pkg>/lib/<pkg>/, where ros2 run looks).
COLCON_TESTS = ('flake8', 'pep257', 'test_node_process', 'test_bag_replay', 'test_bag_tools',
                'test_fitting_node', 'test_colcon_probe')


def test_colcon_test_runs_the_suite_against_the_install_tree(colcon_ws):
    tested = subprocess.run(
        [str(COLCON), 'test', '--base-paths', str(ROOT), '--build-base',
         str(colcon_ws / 'build'), '--install-base', str(colcon_ws / 'install'),
         '--return-code-on-test-failure', '--pytest-args', '-k', ' or '.join(COLCON_TESTS)],
        cwd=colcon_ws, capture_output=True, text=True, timeout=900,
        env=dict(os.environ, TIRE_FORCE_EXPECT_PREFIX=str(colcon_ws / 'install' / PACKAGE)))
    # test-result fails (and the assertion shows which tests failed) when any did.
    result = subprocess.run([str(COLCON), 'test-result', '--verbose', '--test-result-base',
                             str(colcon_ws / 'build')], cwd=colcon_ws, capture_output=True,
                            text=True, timeout=60)
    summary = result.stdout.strip().splitlines()[-1]
    assert tested.returncode == 0 and ' 0 errors, 0 failures' in summary, result.stdout
    assert int(summary.split()[1]) >= 40, summary  # the selected tests ran, not 0 of them


def test_colcon_probe():
    # Under colcon test (TIRE_FORCE_EXPECT_PREFIX set by the test above) the executables the
    # tests start are the install tree's (colcon test runs pytest in the source tree, so the
    # tests import the package from there, as for any ament_python package).
    prefix = os.environ.get('TIRE_FORCE_EXPECT_PREFIX')
    if prefix is None:
        pytest.skip('only meaningful inside colcon test (run by the test above)')
    from tire_force_node.common.share import executable
    for name in console_scripts():
        assert executable(name) == Path(prefix) / 'lib' / PACKAGE / name
