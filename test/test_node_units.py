"""The node's pure parts: parameter table, stale rule, diagnostics, YAML, launch, share dir."""

import ast
import io
import math
import os
from pathlib import Path
import re
import sys
import xml.etree.ElementTree as ElementTree

from diagnostic_msgs.msg import DiagnosticStatus
from install_layout import colcon_scripts, console_scripts, pip_scripts
from launch_stub import of_kind, run_launch_file
import pytest
from tire_force_node.common import share
from tire_force_node.messages.pairing import WheelInputs
from tire_force_node.models import make_model, MODEL_CLASSES, MODEL_NAMES
from tire_force_node.node import arguments as node_arguments, config_file
from tire_force_node.node.diagnostics import Throttle, wheel_level, wheel_status, WheelCounters
from tire_force_node.node.parameters import (check_wheels, DEFAULT_WHEELS, frame_id_name,
                                             model_parameter_descriptor, model_range_text,
                                             MODEL_VALUE_LIMIT, NODE_SETTINGS, ParameterTable,
                                             setting_descriptor)
import yaml

ROOT = Path(__file__).resolve().parents[1]
NS = 1_000_000_000


@pytest.fixture
def table():
    return ParameterTable(DEFAULT_WHEELS)


@pytest.fixture
def state(table):
    return table.build(table.defaults())


# Parameter table ------------------------------------------------------------------------

def test_every_model_parameter_has_a_ros_name_and_descriptor(table):
    declared = {name: descriptor for name, _, descriptor in table.declarations()}
    for model, cls in MODEL_CLASSES.items():
        for spec in cls.PARAMETERS:
            descriptor = declared[f'{model}.{spec.name}']
            assert spec.description in descriptor.description
            assert model_range_text(spec) in descriptor.description
            if spec.unit:
                assert f'unit: {spec.unit}' in descriptor.description
            if spec.kind == 'string':
                assert all(choice in descriptor.description for choice in spec.choices)
                assert not descriptor.floating_point_range
            else:
                # Every number has a finite range, the spec's where it is finite, widened
                # to hold a sentinel outside it (the .tir scaling factors' -1).
                (fp_range,) = descriptor.floating_point_range
                sentinel = [spec.sentinel] if spec.sentinel is not None else []
                assert fp_range.from_value == min([spec.minimum if math.isfinite(spec.minimum)
                                                   else -MODEL_VALUE_LIMIT] + sentinel)
                assert fp_range.to_value == max([spec.maximum if math.isfinite(spec.maximum)
                                                 else MODEL_VALUE_LIMIT] + sentinel)
                assert fp_range.from_value < fp_range.to_value
                assert 'inf' not in model_range_text(spec)


def test_node_settings_descriptors_state_their_range_and_choices():
    for setting in NODE_SETTINGS:
        descriptor = setting_descriptor(setting)
        assert descriptor.read_only == setting.read_only
        for choice in setting.choices:
            assert choice in descriptor.description
    by_name = {s.name: setting_descriptor(s) for s in NODE_SETTINGS}
    assert by_name['wheels'].read_only and not by_name['model'].read_only
    assert all(name in by_name['model'].description for name in MODEL_NAMES)
    assert by_name['load_timeout'].floating_point_range[0].from_value == 0.0
    assert by_name['output_depth'].integer_range[0].from_value == 1


def test_unsupported_parameter_kind_is_refused():
    from tire_force_node.models.base import Parameter
    with pytest.raises(ValueError, match='kind'):
        model_parameter_descriptor('m', Parameter('n', 1, '', 'd', kind='int'))


def test_defaults_build_the_library_defaults(table, state):
    assert state.active == 'magic_formula'
    assert list(state.models) == list(MODEL_NAMES)
    for name in MODEL_NAMES:
        assert state.models[name].parameters == make_model(name).parameters
    assert state.frame_id('rear_left') == 'rear_left'
    assert state.load_timeout_ns == 100_000_000  # 0.1 s
    assert state.speed == 15.0 and state.publish_all_models is False


def test_update_builds_only_the_changed_model(table, state):
    new = table.update(state, {'dugoff.mu0': 0.9, 'dugoff.cornering_stiffness': 30000.0,
                               'model': 'dugoff'})
    assert new.model.parameters['mu0'] == 0.9
    assert new.model.parameters['cornering_stiffness'] == 30000.0
    assert new.models['magic_formula'] is state.models['magic_formula']
    assert new.models['dugoff'] is not state.models['dugoff']
    assert state.active == 'magic_formula' and state.models['dugoff'].parameters['mu0'] == 0.83


def test_a_bad_value_rejects_the_whole_change_and_names_it(table, state):
    before = dict(state.values)
    with pytest.raises(ValueError, match=r'dugoff\.cornering_stiffness'):
        table.update(state, {'dugoff.mu0': 0.9, 'dugoff.cornering_stiffness': -1.0,
                             'model': 'dugoff'})
    assert dict(state.values) == before


@pytest.mark.parametrize('changes, match', [
    ({'model': 'pacejka96'}, 'valid models: ' + ', '.join(MODEL_NAMES)),
    ({'speed': -1.0}, r'speed: .*\[0, 150\]'),
    ({'load_timeout': math.nan}, 'load_timeout'),
    ({'front_left.frame_id': ''}, 'front_left.frame_id'),
    ({'magic_formula.coefficients': 'tabular'}, 'magic_formula.coefficients'),
    ({'magic_formula.friction_scale': 0.0}, r'magic_formula\.friction_scale.*\(0, 3\]'),
    ({'nonsense': 1.0}, 'unknown parameter'),
])
def test_rejections_say_what_is_wrong(table, state, changes, match):
    with pytest.raises(ValueError, match=match):
        table.update(state, changes)


def test_string_parameters_are_generic(monkeypatch):
    """A model with a free string parameter and a check across parameters works unchanged."""
    from tire_force_node.models.base import Parameter, TireModel

    class FileModel(TireModel):
        NAME = 'file_model'
        PARAMETERS = (Parameter('source', 'a.txt', '', 'data file name', kind='string'),
                      Parameter('scale', 1.0, '', 'scale', minimum=0.0))

        def _check_consistency(self):
            if not self._params['source'].endswith('.txt'):
                raise ValueError(f'source {self._params["source"]!r} is not a .txt file')

        def _evaluate(self, inputs):
            return (0.0 * inputs.slip_ratio,) * 3

    monkeypatch.setitem(MODEL_CLASSES, 'file_model', FileModel)
    table = ParameterTable(DEFAULT_WHEELS)
    declared = {name: descriptor for name, _, descriptor in table.declarations()}
    assert 'a string' in declared['file_model.source'].description
    state = table.build(table.defaults())
    assert state.models['file_model'].parameters == {'source': 'a.txt', 'scale': 1.0}
    new = table.update(state, {'file_model.source': 'b.txt', 'model': 'file_model'})
    assert new.model.parameters['source'] == 'b.txt'
    with pytest.raises(ValueError, match='file_model: source .b.csv. is not a .txt file'):
        table.update(state, {'file_model.source': 'b.csv'})


@pytest.mark.parametrize('wheels, match', [
    ([], 'at least one'), (['fl', 'fl'], 'duplicate'), (['front left'], 'not a valid'),
    (['model'], 'reserved'), (['dugoff'], 'reserved')])
def test_bad_wheel_lists(wheels, match):
    with pytest.raises(ValueError, match=match):
        check_wheels(wheels)


def test_frame_id_parameter_per_wheel():
    table = ParameterTable(['left', 'right'])
    assert table.defaults()[frame_id_name('left')] == 'left'
    assert table.manages('right.frame_id') and not table.manages('front_left.frame_id')


# Stale rule -----------------------------------------------------------------------------

def test_fresh_load_by_header_stamps():
    inputs = WheelInputs()
    timeout = NS // 10  # 0.1 s
    assert inputs.fresh_load(10 * NS, 0, timeout) is None  # no load yet
    inputs.set_load(10 * NS - 50_000_000, 123, 4000.0)  # 9.95 s, 0.05 s before the slip
    assert inputs.fresh_load(10 * NS, 999 * NS, timeout) == 4000.0  # arrival ignored
    fresh = WheelInputs()
    fresh.set_load(10 * NS - timeout, 0, 3000.0)  # exactly the timeout apart: fresh
    assert fresh.fresh_load(10 * NS, 0, timeout) == 3000.0
    fresh = WheelInputs()
    fresh.set_load(10 * NS - timeout - 1, 0, 3000.0)  # 1 ns more: stale
    assert fresh.fresh_load(10 * NS, 0, timeout) is None
    fresh.set_load(10 * NS + 50_000_000, 0, 2000.0)  # stamped after the slip: not used
    assert fresh.fresh_load(10 * NS, 0, timeout) is None


def test_fresh_load_by_arrival_when_a_stamp_is_zero():
    inputs = WheelInputs()
    inputs.set_load(0, 5 * NS, 4000.0)  # unstamped load, arrived at 5 s
    assert inputs.fresh_load(7 * NS, 5 * NS + 80_000_000, NS // 10) == 4000.0
    assert inputs.fresh_load(7 * NS, 5 * NS + 200_000_000, NS // 10) is None
    inputs.set_load(3 * NS, 5 * NS, 4000.0)  # stamped load, unstamped slip
    assert inputs.fresh_load(0, 5 * NS + 80_000_000, NS // 10) == 4000.0


def test_speed_is_none_until_received_and_kept_as_received():
    inputs = WheelInputs()
    assert inputs.fresh_speed(1, 1, NS // 2) is None  # the node uses its speed parameter
    inputs.set_speed(1, 1, -20.0)
    assert inputs.fresh_speed(1, 1, NS // 2) == -20.0  # a negative speed is not changed here


def test_fresh_speed_by_stamps_and_by_arrival():
    inputs = WheelInputs()
    timeout = NS // 2  # 0.5 s
    assert inputs.fresh_speed(10 * NS, 0, timeout) is None  # no speed yet
    inputs.set_speed(10 * NS - timeout, 999 * NS, 0.0)  # exactly 0.5 s before: fresh
    assert inputs.fresh_speed(10 * NS, 0, timeout) == 0.0  # a speed of 0 is a speed
    assert inputs.fresh_speed(10 * NS + 1, 0, timeout) is None  # 1 ns more: stale
    assert inputs.fresh_speed(10 * NS - 2 * timeout, 0, timeout) is None  # slip before it
    inputs.set_speed(0, 5 * NS, 12.0)  # unstamped, arrived at 5 s
    assert inputs.fresh_speed(10 * NS, 5 * NS + 400_000_000, timeout) == 12.0
    assert inputs.fresh_speed(10 * NS, 5 * NS + 600_000_000, timeout) is None


def test_batch_size_parameter(table, state):
    assert state.batch_size == 2
    assert table.update(state, {'batch_size': 1}).batch_size == 1
    for bad in (0, -3, 1001):
        with pytest.raises(ValueError, match='batch_size'):
            table.update(state, {'batch_size': bad})


def test_velocity_timeout_parameter(table, state):
    assert state.velocity_timeout_ns == 500_000_000  # 0.5 s
    assert table.update(state, {'velocity_timeout': 2.5}).velocity_timeout_ns == 2_500_000_000
    with pytest.raises(ValueError, match='velocity_timeout'):
        table.update(state, {'velocity_timeout': -0.1})


# Diagnostics ----------------------------------------------------------------------------

def test_levels():
    start = WheelCounters()
    assert wheel_level(start, start) == (DiagnosticStatus.ERROR,
                                         'no slip and no load input since start')
    running = WheelCounters(slip=100, load=100, outputs=100)
    assert wheel_level(running, start)[0] == DiagnosticStatus.OK
    only_slip = WheelCounters(slip=200, load=100)
    level, text = wheel_level(only_slip, running)
    assert level == DiagnosticStatus.ERROR and text == 'no load input in the period'
    bad = WheelCounters(slip=200, load=200, stale=3, rejected_slip=1, last_problem='x')
    level, text = wheel_level(bad, running)
    assert level == DiagnosticStatus.WARN
    assert text == '3 stale, 1 rejected slip; last: x'
    old_speed = WheelCounters(slip=200, load=200, stale_velocity=2, last_problem='y')
    assert wheel_level(old_speed, running) == (DiagnosticStatus.WARN, '2 stale velocity; last: y')
    # Old problems do not keep a wheel in WARN.
    assert wheel_level(WheelCounters(slip=300, load=300, stale=3, rejected_slip=1),
                       bad)[0] == DiagnosticStatus.OK


def test_status_values():
    before = WheelCounters(slip=10, load=10)
    now = WheelCounters(slip=210, load=110, velocity=0, outputs=205, stale=5,
                        stale_velocity=6, rejected_load=2, model_errors=1, airborne=4)
    status = wheel_status('tire_force_node: fl', 'fl', 'fl_frame', 'dugoff', 'parameter speed',
                          now, before, 2.0)
    values = {kv.key: kv.value for kv in status.values}
    assert status.name == 'tire_force_node: fl' and status.hardware_id == 'fl'
    assert values['slip_rate_hz'] == '100.0'  # 200 messages in 2 s
    assert values['load_rate_hz'] == '50.0'  # 100 messages in 2 s
    assert values['rejected'] == '3'  # 2 loads + 1 model failure
    assert (values['model'], values['frame_id'], values['outputs']) == ('dugoff', 'fl_frame',
                                                                        '205')
    assert values['airborne'] == '4' and values['stale'] == '5'
    assert values['stale_velocity'] == '6' and values['speed_source'] == 'parameter speed'


def test_mismatched_peers_make_a_running_wheel_warn_and_are_named():
    running, before = WheelCounters(slip=100, load=100), WheelCounters()
    lines = ('/fl/load: publisher /a has type std_msgs/msg/Float64, not x: no messages pass',
             '/fl/force: subscription /b has incompatible QoS (y): no messages pass')
    assert wheel_level(running, before, lines) == (
        DiagnosticStatus.WARN, f'publishing forces; 2 mismatched peer(s): {lines[0]}')
    level, text = wheel_level(before, before, lines[:1])
    assert level == DiagnosticStatus.ERROR
    assert text == f'no slip and no load input since start; 1 mismatched peer(s): {lines[0]}'
    values = {kv.key: kv.value for kv in wheel_status('n: fl', 'fl', 'fl', 'dugoff', 's',
                                                      running, before, 1.0, lines).values}
    assert values['mismatched_peers'] == '2' and values['mismatches'] == ' | '.join(lines)


def peer(topic_type='geometry_msgs/msg/WrenchStamped', **qos):
    from rclpy.qos import QoSProfile
    from rclpy.topic_endpoint_info import TopicEndpointInfo
    return TopicEndpointInfo(node_name='other', node_namespace='/car', topic_type=topic_type,
                             qos_profile=QoSProfile(depth=1, **qos))


def test_endpoint_check_finds_wrong_types_and_incompatible_qos():
    from rclpy.qos import DurabilityPolicy as D, QoSProfile, ReliabilityPolicy as R
    from tire_force_node.node.endpoint_check import mismatches, OwnEndpoint
    best_effort_in = OwnEndpoint('/fl/load', 'geometry_msgs/msg/WrenchStamped',
                                 QoSProfile(depth=5, reliability=R.BEST_EFFORT), False)
    # A best-effort subscription matches reliable and best-effort publishers of its type.
    assert mismatches(best_effort_in, [peer(reliability=R.RELIABLE),
                                       peer(reliability=R.BEST_EFFORT)]) == []
    assert mismatches(best_effort_in, [peer('std_msgs/msg/Float64')]) == [
        '/fl/load: publisher /car/other has type std_msgs/msg/Float64, not '
        'geometry_msgs/msg/WrenchStamped: no messages pass']
    reliable_in = OwnEndpoint('/fl/load', 'geometry_msgs/msg/WrenchStamped',
                              QoSProfile(depth=5, reliability=R.RELIABLE), False)
    assert mismatches(reliable_in, [peer(reliability=R.BEST_EFFORT)]) == [
        '/fl/load: publisher /car/other has incompatible QoS (Best effort publisher and '
        'reliable subscription): no messages pass']
    # The node's output: the peers are subscriptions, the node is the publisher.
    volatile_out = OwnEndpoint('/fl/force', 'geometry_msgs/msg/WrenchStamped',
                               QoSProfile(depth=10, reliability=R.BEST_EFFORT,
                                          durability=D.VOLATILE), True)
    assert mismatches(volatile_out, [peer(reliability=R.RELIABLE,
                                          durability=D.TRANSIENT_LOCAL)]) == [
        '/fl/force: subscription /car/other has incompatible QoS (Best effort publisher and '
        'reliable subscription; Volatile publisher and transient local subscription): '
        'no messages pass']
    assert mismatches(volatile_out, [peer(reliability=R.BEST_EFFORT)]) == []


def test_throttle():
    throttle = Throttle(5.0)
    assert throttle.ready('a', 0.0) == (True, 0)
    assert throttle.ready('a', 1.0) == (False, 0)
    assert throttle.ready('b', 1.0) == (True, 0)  # keys are independent
    assert throttle.ready('a', 4.9) == (False, 0)
    assert throttle.ready('a', 5.0) == (True, 2)  # two suppressed since the last one


# Shipped files --------------------------------------------------------------------------

def _flatten(tree, prefix=''):
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from _flatten(value, f'{prefix}{key}.')
        else:
            yield f'{prefix}{key}', value


def test_config_file_has_every_parameter_at_its_default(table):
    text = (ROOT / 'config' / 'tire_force_node.yaml').read_text()
    params = yaml.safe_load(text)['/**']['ros__parameters']
    values = dict(_flatten(params))
    expected = dict(table.defaults(), use_sim_time=False)
    assert set(values) == set(expected), (
        f'regenerate: {config_file.REGENERATE}')
    for name, default in expected.items():
        assert values[name] == default and type(values[name]) is type(default), name
    lines = text.splitlines()
    for number, line in enumerate(lines):
        stripped = line.strip()
        if ':' in stripped and not stripped.startswith('#') and not stripped.endswith(':'):
            assert lines[number - 1].strip().startswith('#'), f'no comment for: {line}'


def test_config_file_is_what_the_generator_writes():
    assert (ROOT / 'config' / 'tire_force_node.yaml').read_text() == config_file.render(), (
        f'regenerate: {config_file.REGENERATE}')


def test_parameter_reference_page_is_what_the_generator_writes():
    assert (ROOT / 'docs' / 'node_parameters.md').read_text() == \
        config_file.render_markdown(), f'regenerate: {config_file.REGENERATE}'


def test_parameter_reference_page_has_every_parameter_with_its_descriptor(table):
    text = (ROOT / 'docs' / 'node_parameters.md').read_text()
    rows = {line.split('|')[1].strip().strip('`'): re.split(r'(?<!\\)\|', line)
            for line in text.splitlines() if line.startswith('| `')}
    declared = {name: (default, descriptor)
                for name, default, descriptor in table.declarations()}
    assert set(rows) == set(declared) | {'use_sim_time'}
    for name, (default, descriptor) in declared.items():
        cells = [cell.strip() for cell in rows[name][2:-1]]
        assert cells[1] == f'`{config_file.scalar(default)}`', name
        assert cells[2] == ('read-only' if descriptor.read_only else 'yes'), name
        assert cells[3] == descriptor.description.replace('|', '\\|'), name


def test_write_reference_writes_both_files(tmp_path):
    from tire_force_node.node import write_reference
    yaml_path, page = tmp_path / 'p.yaml', tmp_path / 'p.md'
    assert write_reference.main([str(yaml_path), '--markdown', str(page)]) == 0
    assert yaml_path.read_text() == config_file.render()
    assert page.read_text() == config_file.render_markdown()


def test_yaml_scalars_keep_their_type():
    assert config_file.scalar(1e-05) == '1.0e-05'
    assert yaml.safe_load(config_file.scalar(1e-05)) == 1e-05
    assert config_file.scalar(80000.0) == '80000.0'
    assert config_file.scalar('true') == "'true'"  # a string, not a bool
    assert config_file.scalar(['a', 'b']) == '[a, b]'
    assert config_file.scalar(5) == '5' and config_file.scalar(False) == 'false'


def test_launch_file_starts_the_console_script_with_the_config(tmp_path):
    entities = run_launch_file(ROOT / 'launch' / 'tire_force_node.launch.py', tmp_path)
    (node,) = of_kind(entities, 'Node')
    scripts = console_scripts()
    assert node.kwargs['package'] == 'tire_force_node'
    assert node.kwargs['executable'] in scripts and node.kwargs['name'] == 'tire_force_node'
    params_file, sim_time = node.kwargs['parameters']
    assert params_file.kind == 'LaunchConfiguration' and params_file.args == ('params_file',)
    assert sim_time['use_sim_time'].args == ('use_sim_time',)
    assert node.kwargs['namespace'].args == ('namespace',)
    declared = {a.args[0]: a.kwargs['default_value']
                for a in of_kind(entities, 'DeclareLaunchArgument')}
    assert declared == {'params_file': str(tmp_path / 'config' / 'tire_force_node.yaml'),
                        'namespace': '', 'use_sim_time': 'false'}
    assert (ROOT / 'config' / 'tire_force_node.yaml').is_file()


def test_share_directory_of_this_source_tree(monkeypatch):
    monkeypatch.delenv('AMENT_PREFIX_PATH', raising=False)
    assert share.share_directory() == ROOT
    assert share.config_file() == ROOT / 'config' / 'tire_force_node.yaml'


def test_share_directory_from_the_ament_index(monkeypatch, tmp_path):
    (tmp_path / 'share/ament_index/resource_index/packages').mkdir(parents=True)
    (tmp_path / 'share/ament_index/resource_index/packages/tire_force_node').touch()
    (tmp_path / 'share/tire_force_node/config').mkdir(parents=True)
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    assert share.share_directory() == tmp_path / 'share' / 'tire_force_node'


def _script(path):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text('#!/bin/sh\n')
    path.chmod(0o755)
    return path


def test_executable_from_the_ament_index_first(monkeypatch, tmp_path):
    # A colcon install puts console scripts in <prefix>/lib/<package>/, where ros2 run looks;
    # one beside the running Python (a pip install) comes next. Both made up here, so the
    # order is checked under any install layout.
    (tmp_path / 'share/ament_index/resource_index/packages').mkdir(parents=True)
    (tmp_path / 'share/ament_index/resource_index/packages/tire_force_node').touch()
    script = _script(tmp_path / 'lib' / 'tire_force_node' / 'some_tool')
    beside = _script(tmp_path / 'venv' / 'bin' / 'some_tool')
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    monkeypatch.setattr(sys, 'executable', str(beside.with_name('python')))
    assert share.executable('some_tool') == script
    script.chmod(0o644)  # not executable: passed over
    assert share.executable('some_tool') == beside


def test_executable_beside_python_then_path(monkeypatch, tmp_path):
    monkeypatch.delenv('AMENT_PREFIX_PATH', raising=False)
    beside = _script(tmp_path / 'venv' / 'bin' / 'some_tool')
    on_path = _script(tmp_path / 'path' / 'some_tool')
    _script(tmp_path / 'path' / 'other_tool')
    monkeypatch.setattr(sys, 'executable', str(beside.with_name('python')))
    monkeypatch.setenv('PATH', str(on_path.parent))
    assert share.executable('some_tool') == beside
    assert share.executable('other_tool') == on_path.with_name('other_tool')
    with pytest.raises(FileNotFoundError, match='cannot find the no_such_tool executable'):
        share.executable('no_such_tool')


def test_colcon_install_puts_the_executables_where_ros2_run_looks():
    lib = colcon_scripts()
    if lib is None:
        pytest.skip('only under a colcon install: tire_force_node is not in the ament index')
    # The packaging test's colcon test names the install it made (test_colcon_package.py).
    expected = os.environ.get('TIRE_FORCE_EXPECT_PREFIX')
    if expected is not None:
        assert lib == Path(expected) / 'lib' / 'tire_force_node'
    for name in console_scripts():
        assert share.executable(name) == lib / name, name  # before any pip copy beside Python
    if pip_scripts() is None:  # colcon alone: no copy beside the running Python
        assert not any(Path(sys.executable).with_name(n).exists() for n in console_scripts())


def test_pip_install_puts_the_executables_beside_python(monkeypatch):
    scripts = pip_scripts()
    if scripts is None:
        pytest.skip('only under a pip install: tire_force_node is not pip-installed in '
                    f'{sys.prefix} (a colcon install puts no console scripts there)')
    monkeypatch.delenv('AMENT_PREFIX_PATH', raising=False)
    assert scripts == Path(sys.executable).parent
    for name in console_scripts():
        assert share.executable(name) == scripts / name, name


def test_readme_documents_every_node_parameter():
    text = (ROOT / 'README.md').read_text()
    section = text[text.index('## The node'):]
    section = section[:section.index('\n## ', 1)]
    for setting in NODE_SETTINGS:
        assert f'`{setting.name}`' in section, setting.name
    for name in ('W/slip', 'W/load', 'W/velocity', 'W/force', '/diagnostics', 'use_sim_time',
                 'W.frame_id', '<model>.<param>'):
        assert f'`{name}`' in section, name


def test_package_xml_names_every_package_the_launch_file_imports():
    # A colcon/rosdep install pulls in only what package.xml names.
    path = ROOT / 'launch' / 'tire_force_node.launch.py'
    tree = ast.parse(path.read_text(), filename=str(path))
    imported = {(n.module if isinstance(n, ast.ImportFrom) else n.names[0].name).split('.')[0]
                for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))}
    imported -= {'os', 'tire_force_node'}  # the standard library, the package itself
    depends = {e.text for e in ElementTree.parse(ROOT / 'package.xml').getroot()
               if e.tag in ('exec_depend', 'depend')}
    assert imported == {'ament_index_python', 'launch', 'launch_ros'}
    assert imported <= depends, sorted(imported - depends)


NODE_MODULES = (*sorted(p.relative_to(ROOT / 'tire_force_node').with_suffix('').as_posix()
                        for p in (ROOT / 'tire_force_node' / 'node').glob('[!_]*.py')),
                'common/share', 'messages/cdr')


def test_node_modules_define_nothing_unused():
    # Every function, method and class of the node's modules is used somewhere else in the
    # package, the tests or the benchmarks (rclpy calls only the ones it is given, and the
    # methods of its own classes that a subclass overrides).
    from rclpy.parameter_service import ParameterService
    overridden = set(dir(ParameterService))
    defined = {}
    for module in NODE_MODULES:
        tree = ast.parse((ROOT / 'tire_force_node' / f'{module}.py').read_text())
        for item in ast.walk(tree):
            if isinstance(item, (ast.FunctionDef, ast.ClassDef)) and not (
                    item.name.startswith('__') or item.name == 'main'):
                defined[item.name] = module
    used = set()
    for path in [*ROOT.glob('tire_force_node/**/*.py'), *ROOT.glob('test/*.py'),
                 *ROOT.glob('bench/*.py'), *ROOT.glob('launch/*.py')]:
        for item in ast.walk(ast.parse(path.read_text())):
            if isinstance(item, ast.Name):
                used.add(item.id)
            elif isinstance(item, ast.Attribute):
                used.add(item.attr)
            elif isinstance(item, ast.alias):
                used.add(item.name)
    unused = sorted(f'{module}.{name}' for name, module in defined.items()
                    if name not in used and name not in overridden)
    assert not unused


# Command line ---------------------------------------------------------------------------

def _check(*argv):
    out, err = io.StringIO(), io.StringIO()
    return node_arguments.check(['tire_force_node', *argv], out, err), out.getvalue(), \
        err.getvalue()


def test_help_summarizes_the_interface():
    for argv in (['--help'], ['-h'], ['--ros-args', '-p', 'model:=dugoff', '--', '-h']):
        status, out, err = _check(*argv)
        assert status == 0 and err == '' and out.startswith('usage: tire_force_node')
    for name in ('W/slip', 'W/load', 'W/velocity', 'W/force', '/diagnostics', 'W.frame_id',
                 '<model>.<param>', 'docs/node.md', 'speed = 15.0 (m/s)',
                 'input_depth = 5 (messages, read-only)', 'publish_all_models = false'):
        assert name in out, name
    assert all(f'  {setting.name} = ' in out for setting in NODE_SETTINGS)


@pytest.mark.parametrize('argv, status, needle', [
    (['--bogus'], 2, 'unrecognized argument(s): --bogus'),
    (['run', '--ros-args', '-p', 'speed:=2.0'], 2, 'unrecognized argument(s): run'),
    (['--he'], 2, '--he'),  # no abbreviations
    (['--ros-args', '--bogus'], 2, "unknown ROS argument(s) ['--bogus']"),
    (['--ros-args', '-p', 'speed'], 1, "'-p speed'"),
    (['--ros-args', '--params-file', '/nonexistent/x.yaml'], 1,
     "Couldn't parse params file: '--params-file /nonexistent/x.yaml'"),
])
def test_bad_command_lines_are_one_line(argv, status, needle):
    code, out, err = _check(*argv)
    assert code == status and out == ''
    assert err.startswith('tire_force_node: error: ') and err.count('\n') == 1
    assert needle in err and '.c:' not in err


def test_good_command_lines_run_the_node():
    assert _check() == (None, '', '')
    assert _check('--ros-args', '-p', 'speed:=2.0', '-r', '__ns:=/car')[0] is None
