"""The package's rooms import only downward, and the pure rooms import no ROS."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / 'tire_force_node'
#: Rooms each room may import (itself included); the arrows of tire_force_node/__init__.py.
ALLOWED = {
    'models': {'models'},
    'estimation': {'estimation', 'common', 'models'},
    'messages': {'messages'},
    'common': {'common', 'models'},
    'paper': {'paper', 'common', 'models'},
    'node': {'node', 'common', 'estimation', 'messages', 'models'},
    'bag': {'bag', 'common', 'messages'},
    'simulation': {'simulation', 'bag', 'messages', 'models', 'paper'},
    'comparison': {'comparison', 'bag', 'common', 'estimation', 'messages', 'models', 'paper'},
    'replay': {'replay', 'bag', 'common', 'messages', 'models'},
    'calibration': {'calibration', 'estimation', 'common', 'models'},
    'car_logs': {'car_logs', 'bag', 'calibration', 'common', 'estimation', 'messages',
                 'models', 'simulation'},
    'fitting': {'fitting', 'bag', 'common', 'comparison', 'estimation', 'messages', 'models',
                'paper'},
}
#: Top-level modules that need a ROS install (rclpy or generated messages).
ROS = ('rclpy', 'rcl_interfaces', 'rosidl', 'builtin_interfaces', 'launch')
#: Modules of the offline rooms that talk to live nodes and so may import rclpy.
ROS_ALLOWED = {'replay/player.py', 'replay/replay.py', 'replay/__init__.py'}


def imports(path):
    """Yield the module names of the absolute imports of the file at ``path``."""
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            yield node.module
            if node.module == 'tire_force_node':  # from tire_force_node import paper
                yield from (f'tire_force_node.{alias.name}' for alias in node.names)


def modules():
    return sorted(p for p in PACKAGE.rglob('*.py') if p.parent != PACKAGE)


@pytest.mark.parametrize('path', modules(), ids=lambda p: p.relative_to(PACKAGE).as_posix())
def test_room_imports_only_downward_and_pure_rooms_no_ros(path):
    relative = path.relative_to(PACKAGE).as_posix()
    room = relative.split('/')[0]
    assert room in ALLOWED, f'{relative}: a room not listed in ALLOWED (and the docs)'
    for name in imports(path):
        parts = name.split('.')
        if parts[0] == 'tire_force_node' and len(parts) > 1:
            assert parts[1] in ALLOWED[room], f'{relative} imports {name}'
        elif parts[0].startswith(ROS) or parts[0].endswith('_msgs'):
            assert room == 'node' or relative in ROS_ALLOWED, f'{relative} imports {name}'


def test_every_room_says_what_it_is():
    for room in ALLOWED:
        init = PACKAGE / room / '__init__.py'
        if init.exists():  # estimation lands with its issue
            assert ast.get_docstring(ast.parse(init.read_text())), room


def test_the_check_sees_a_wrong_arrow(tmp_path):
    # The test itself: an import of the node from the models would be found.
    bad = tmp_path / 'bad.py'
    bad.write_text('from tire_force_node.node import force_node\nimport rclpy\n')
    assert list(imports(bad)) == ['tire_force_node.node', 'rclpy']


#: Most lines a module may have ("about 500": a module past it has two jobs to split).
MODULE_LINES = 550


def _lines(path):
    return len(path.read_text().splitlines())


def test_no_room_holds_more_than_a_quarter_and_no_module_is_overlong():
    total = sum(_lines(p) for p in PACKAGE.rglob('*.py'))
    for room in ALLOWED:
        size = sum(_lines(p) for p in (PACKAGE / room).rglob('*.py'))
        assert size <= total / 4, f'{room}: {size} of {total} lines, more than a quarter'
    long = {p.relative_to(PACKAGE).as_posix(): _lines(p) for p in PACKAGE.rglob('*.py')
            if _lines(p) > MODULE_LINES}
    assert not long, f'modules over {MODULE_LINES} lines: {long}'


def test_every_room_exports_its_door():
    for room in ALLOWED:
        tree = ast.parse((PACKAGE / room / '__init__.py').read_text())
        exported = [n for n in tree.body if isinstance(n, ast.Assign)
                    and getattr(n.targets[0], 'id', None) == '__all__']
        assert exported, f'{room}/__init__.py has no __all__'
