"""
The ROS packaging: a ROS user's colcon build and colcon test of this package.

A ROS user has no pip install of the package; the workspace's colcon install is the only
one. The fixture makes that set-up from the running venv (``make test``'s): a copy of it
with the package pip-uninstalled, the repository as a workspace's ``src/tire_force_node``,
``colcon build``. The whole suite then runs under ``colcon test`` there, as long again as
the suite itself (marker ``colcon``: ``pytest -m 'not colcon'`` leaves it out). Inside that
run the package is colcon's only, so these tests skip: no second workspace, no recursion.
"""

from importlib import metadata
import os
from pathlib import Path
import shlex
import shutil
import subprocess
import sys
import sysconfig
import xml.etree.ElementTree as ElementTree

from install_layout import console_scripts, pip_scripts
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = 'tire_force_node'
#: The inner run's limit (s): the suite took 8 min on a quiet machine, 20 min on a busy one.
SUITE_TIMEOUT_S = 3600

pytestmark = pytest.mark.colcon


def pip_distribution():
    """Return the pip install of the package in the running venv."""
    return next(metadata.distributions(name=PACKAGE, path=[sysconfig.get_path('purelib')]))


def venv_without_the_package(venv, into):
    """
    Return a copy of ``venv`` at ``into`` in which ``pip uninstall`` removed the package.

    The copy is symlinks into ``venv`` but for the files the uninstall removes (its RECORD:
    the console scripts, the editable finder, the dist-info) and the folders holding them,
    so it removes copies and leaves ``venv`` whole; the scripts naming ``venv``'s Python
    are rewritten to name the copy's.
    """
    dist = pip_distribution()
    owned = {Path(os.path.normpath(dist.locate_file(f))) for f in dist.files}
    folders = {parent for path in owned for parent in path.parents}
    old, new = str(venv).encode(), str(into).encode()

    def copy(source, target):
        target.mkdir()
        for entry in source.iterdir():
            made = target / entry.name
            if entry.is_symlink():
                made.symlink_to(os.readlink(entry))  # python -> python3.11, lib64 -> lib
            elif entry in folders:
                copy(entry, made)
            elif entry in owned:
                shutil.copy2(entry, made)
            elif source.name == 'bin' and _names(entry, old):
                made.write_bytes(entry.read_bytes().replace(old, new))
                shutil.copymode(entry, made)
            else:
                made.symlink_to(entry)

    copy(venv, into)
    run([str(into / 'bin' / 'python'), '-m', 'pip', 'uninstall', '--yes', PACKAGE],
        cwd=into, env=user_environment(into))
    assert all(path.exists() for path in owned)  # the running venv kept its install
    return into


def _names(script, venv_path):
    """Return whether ``script`` is a script (or activate file) that names ``venv_path``."""
    if not script.is_file():
        return False
    data = script.read_bytes()
    return (data.startswith(b'#!') or script.name.startswith('activate')) and venv_path in data


def user_environment(venv, **extra):
    """Return this process's environment as the ROS user's shell has it: ``venv`` active."""
    mine = str(sys.prefix)

    def without_mine(value):
        return os.pathsep.join(p for p in value.split(os.pathsep) if p and mine not in p)

    # Not the running test's own (pytest-xdist's worker, the current test): a user's shell
    # has none, and the inner pytest must not take itself for a worker.
    env = {k: v for k, v in os.environ.items()
           if k not in ('PYTHONPATH', '_ROS_WHEELS_BOOTSTRAP_COMPLETE', 'PYTEST_CURRENT_TEST')
           and not k.startswith('PYTEST_XDIST_')}
    for name in ('LD_LIBRARY_PATH', 'AMENT_PREFIX_PATH'):  # the running venv's, if any
        if without_mine(env.pop(name, '')):
            env[name] = without_mine(os.environ[name])
    env.update(PATH=os.pathsep.join([str(venv / 'bin'), without_mine(os.environ['PATH'])]),
               VIRTUAL_ENV=str(venv), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', **extra)
    return env


def run(args, cwd, env, timeout=600):
    result = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True,
                            timeout=timeout)
    assert result.returncode == 0, f'{args} failed:\n{result.stdout}\n{result.stderr}'
    return result


@pytest.fixture(scope='module')
def workspace(tmp_path_factory):
    """Return a ROS user's workspace, ``colcon build`` run, and their venv (no pip install)."""
    if pip_scripts() is None or sys.prefix == sys.base_prefix:
        pytest.skip('makes the colcon-only set-up of a ROS user from a venv holding the pip '
                    f'install (that of make test); {sys.prefix} holds none, so this run '
                    'already is a colcon install (or no venv)')
    tmp = tmp_path_factory.mktemp('colcon')
    venv = venv_without_the_package(Path(sys.prefix), tmp / 'venv')
    ws = tmp / 'ws'
    (ws / 'src').mkdir(parents=True)
    (ws / 'src' / PACKAGE).symlink_to(ROOT)  # the repository under the workspace's src/
    run(['colcon', 'build'], cwd=ws, env=user_environment(venv))
    return ws, venv


def test_the_venv_holds_no_pip_install(workspace):
    ws, venv = workspace
    probe = ('from importlib import metadata\n'
             'try:\n'
             f'    print(metadata.distribution("{PACKAGE}"))\n'
             'except metadata.PackageNotFoundError:\n'
             '    print("none")\n')
    env = user_environment(venv)
    assert run(['python', '-c', probe], cwd=ws, env=env).stdout.split() == ['none']
    assert not [p.name for p in (venv / 'bin').glob('tire_*')]
    assert run(['colcon', '--help'], cwd=ws, env=env)  # the copy's own tools run


def test_install_tree_has_share_files_and_executables(workspace):
    prefix = workspace[0] / 'install' / PACKAGE
    share = prefix / 'share' / PACKAGE
    assert (prefix / 'share/ament_index/resource_index/packages' / PACKAGE).is_file()
    assert (share / 'package.xml').read_text() == (ROOT / 'package.xml').read_text()
    for folder, pattern in (('config', '*.yaml'), ('launch', '*.launch.py')):
        shipped = sorted(p.name for p in (ROOT / folder).glob(pattern))
        assert sorted(p.name for p in (share / folder).glob(pattern)) == shipped
    # `ros2 run tire_force_node X` looks for executables in lib/<package>; nothing in bin/,
    # so a sourced workspace puts none on PATH (docs/conventions.md).
    scripts = console_scripts()
    assert 'tire_force_paper' in scripts
    for name in scripts:
        assert os.access(prefix / 'lib' / PACKAGE / name, os.X_OK), name
    assert not (prefix / 'bin').exists()


def test_sourced_workspace_runs_the_package_from_its_install_tree(workspace, tmp_path):
    ws, venv = workspace
    prefix = ws / 'install' / PACKAGE
    probe = ('import tire_force_node, ament_index_python as a; '
             'print(tire_force_node.__file__); '
             f'print(a.get_package_share_directory("{PACKAGE}"))')
    lib = prefix / 'lib' / PACKAGE
    out = run(['bash', '-c', f'. {ws}/install/setup.bash && python -c {shlex.quote(probe)} && '
               f'{lib}/tire_force_paper --out paper'],
              cwd=tmp_path, env=user_environment(venv)).stdout.split()
    site = next(prefix.glob('lib/python3*/site-packages'))
    assert out[0].startswith(str(site)) and out[1] == str(prefix / 'share' / PACKAGE)
    assert (tmp_path / 'paper' / 'paper_table.csv').is_file()


@pytest.mark.timeout(SUITE_TIMEOUT_S + 120)
def test_colcon_test_of_the_whole_suite_passes(workspace):
    ws, venv = workspace
    prefix = ws / 'install' / PACKAGE
    tested = subprocess.run(
        ['colcon', 'test', '--packages-select', PACKAGE, '--return-code-on-test-failure'],
        cwd=ws, env=user_environment(venv, TIRE_FORCE_EXPECT_PREFIX=str(prefix)),
        capture_output=True, text=True, timeout=SUITE_TIMEOUT_S)
    cases = ElementTree.parse(ws / 'build' / PACKAGE / 'pytest.xml').getroot().iter('testcase')
    outcome = {}  # test name: 'passed', or the failure/error/skip element
    for case in cases:
        name = f"{case.get('classname').rsplit('.', 1)[-1]}::{case.get('name')}"
        outcome[name] = next((c for c in case if c.tag in ('failure', 'error', 'skipped')),
                             'passed')
    failed = {n: o.get('message', '')[:400] for n, o in outcome.items()
              if o != 'passed' and o.tag != 'skipped'}
    assert tested.returncode == 0 and not failed, (failed, tested.stdout[-3000:])
    # The whole suite ran: every test module, and under the colcon layout only.
    modules = {name.split('::')[0] for name in outcome}
    assert modules == {p.stem for p in (ROOT / 'test').glob('test_*.py')}
    layout = 'test_node_units::test_{}_install_puts_the_executables_{}'
    assert outcome[layout.format('colcon', 'where_ros2_run_looks')] == 'passed'
    assert outcome[layout.format('pip', 'beside_python')].tag == 'skipped'
    docs = [n for n in outcome if n.startswith('test_docs::test_shell_commands')]
    assert docs and all(outcome[n] == 'passed' for n in docs)
