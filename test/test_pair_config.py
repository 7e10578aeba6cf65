"""The pair's launch file and params YAML: generated, read alike by both nodes and offline."""

import ast
from pathlib import Path
import xml.etree.ElementTree as ElementTree

from install_layout import console_scripts
from launch_stub import of_kind, opaque_entities, run_launch_file
import pytest
from tire_force_node.common.param_file import model_from_params_file, read_node_parameters
from tire_force_node.estimation import build_config
from tire_force_node.estimation.parameters import specs_for
from tire_force_node.estimation.params_file import config_from_params_file
from tire_force_node.node import pair_config
from tire_force_node.node.parameters import ParameterTable
import yaml

ROOT = Path(__file__).resolve().parents[1]
PAIR = ROOT / 'config' / 'vehicle_pair.yaml'
LAUNCH = ROOT / 'launch' / 'vehicle_pair.launch.py'


def test_the_generated_files_are_up_to_date():
    assert PAIR.read_text() == pair_config.render(), \
        f'stale: run {pair_config.REGENERATE}'
    assert (ROOT / 'docs' / 'estimator_parameters.md').read_text() == \
        pair_config.render_markdown(), f'stale: run {pair_config.REGENERATE}'


def test_both_sections_hold_every_parameter_at_the_demo_car():
    document = yaml.safe_load(PAIR.read_text())
    assert set(document) == {'/**', 'tire_slip_estimator', 'tire_force_node'}
    estimator = read_node_parameters(PAIR, 'tire_slip_estimator')
    assert set(estimator) - {'use_sim_time'} == set(specs_for())
    config, ignored = config_from_params_file(PAIR)
    demo = {name: value for name, value, _ in pair_config.estimator_entries()}
    assert ignored == [] and dict(config.values) == dict(build_config(demo).values)
    # The demo car's observed-force values; their defaults say 'unknown'.
    assert config['vehicle.yaw_inertia'] == 2700.0 and build_config({})['vehicle.yaw_inertia'] == 0
    assert [config[f'{w}.inertia'] for w in config.wheels] == [1.0] * 4
    assert config['imu.x'] == 0.8 and config['vehicle.front_cornering_stiffness'] == 88700.0
    assert build_config({})['imu.x'] == 0.0
    # The contract's demo car.
    assert (config['vehicle.mass'], config['vehicle.wheelbase'],
            config['vehicle.cg_to_front_axle'], config['vehicle.cg_height'],
            config['vehicle.track_front'], config['vehicle.track_rear'],
            config['min_speed'], config['vehicle.reference_to_cg']) == \
        (1600.0, 2.7, 1.2, 0.55, 1.6, 1.6, 1.0, 0.0)
    assert config['vehicle.front_roll_share'] == 1.2 / 2.7
    assert config.radius.tolist() == [0.3] * 4 and config.joint_sign.tolist() == [1] * 4
    force = read_node_parameters(PAIR, 'tire_force_node')
    assert set(force) - {'use_sim_time'} == set(ParameterTable(config.wheels).defaults())
    assert tuple(force['wheels']) == config.wheels
    assert model_from_params_file(PAIR, 'tire_force_node')[0] == force['model']


def test_launch_file_starts_both_nodes_with_the_pair_file(tmp_path):
    (tmp_path / 'config').mkdir()
    (tmp_path / 'config' / 'vehicle_pair.yaml').write_text(PAIR.read_text())
    entities = run_launch_file(LAUNCH, tmp_path)
    scripts = console_scripts()
    sections = set(yaml.safe_load(PAIR.read_text()))
    nodes = opaque_entities(entities)
    assert [n.kwargs['name'] for n in nodes] == ['tire_slip_estimator', 'tire_force_node']
    for node in nodes:
        assert node.kwargs['package'] == 'tire_force_node'
        assert node.kwargs['executable'] in scripts and node.kwargs['name'] in sections
        params_file, sim_time = node.kwargs['parameters']
        # The file's sections, keyed for any namespace (namespace:=car1 must apply them).
        rewritten = yaml.safe_load(open(params_file))
        assert rewritten[f'/**/{node.kwargs["name"]}'] == \
            yaml.safe_load(PAIR.read_text())[node.kwargs['name']]
        assert sim_time['use_sim_time'].args == ('use_sim_time',)
        assert node.kwargs['namespace'].args == ('namespace',)
        # One node ending (a bad value in the file) ends the launch.
        assert node.kwargs['on_exit'].kind == 'Shutdown'
    remapped = {name: to.args for name, to in nodes[0].kwargs['remappings']}
    assert remapped == {name: (name,) for name in ('joint_states', 'imu', 'odom')}
    assert 'remappings' not in nodes[1].kwargs
    declared = {a.args[0]: a.kwargs['default_value']
                for a in of_kind(entities, 'DeclareLaunchArgument')}
    assert declared == {'params_file': str(tmp_path / 'config' / 'vehicle_pair.yaml'),
                        'namespace': '', 'use_sim_time': 'false', 'pipeline': 'false',
                        'joint_states': 'joint_states', 'imu': 'imu', 'odom': 'odom'}
    (pipeline,) = opaque_entities(entities, pipeline='true')
    assert pipeline.kwargs['executable'] == 'tire_force_pipeline' in scripts
    assert 'name' not in pipeline.kwargs  # __node:= would rename both of its nodes
    assert pipeline.kwargs['on_exit'].kind == 'Shutdown'
    tree = ast.parse(LAUNCH.read_text(), filename=str(LAUNCH))
    imported = {(n.module if isinstance(n, ast.ImportFrom) else n.names[0].name).split('.')[0]
                for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))}
    depends = {e.text for e in ElementTree.parse(ROOT / 'package.xml').getroot()
               if e.tag in ('exec_depend', 'depend')}
    assert imported - {'os', 'tire_force_node'} <= depends
    for message_package in ('sensor_msgs', 'nav_msgs', 'visualization_msgs'):
        assert message_package in depends


def test_launching_again_leaves_no_new_copy_of_the_params_file(tmp_path, monkeypatch):
    from tire_force_node.common import launch_arguments
    written = tmp_path / 'rewritten'
    monkeypatch.setattr(launch_arguments, 'REWRITTEN_DIR', str(written))
    (tmp_path / 'config').mkdir()
    (tmp_path / 'config' / 'vehicle_pair.yaml').write_text(PAIR.read_text())
    mine = tmp_path / 'my_car.yaml'
    mine.write_text(PAIR.read_text().replace('vehicle.mass: 1600.0', 'vehicle.mass: 1234.0'))

    def launch(**values):
        entities = run_launch_file(LAUNCH, tmp_path)
        return {n.kwargs['parameters'][0] for n in opaque_entities(entities, **values)}

    (first,) = launch()
    assert launch() == {first} == launch(pipeline='true')  # the same copy, reused
    assert sorted(p.name for p in written.iterdir()) == [Path(first).name]
    (other,) = launch(params_file=str(mine))
    assert other != first and yaml.safe_load(open(other))['/**/tire_slip_estimator'][
        'ros__parameters']['vehicle.mass'] == 1234.0
    for _ in range(3):
        assert launch(params_file=str(mine)) == {other}
    assert len(list(written.iterdir())) == 2  # one per content, however often launched
    # A copy of that name with other content (cut short, edited) is written anew.
    Path(first).write_text('/**/tire_slip_estimator: {}\n')
    assert launch() == {first}
    assert yaml.safe_load(open(first))['/**/tire_force_node'] == \
        yaml.safe_load(PAIR.read_text())['tire_force_node']
    assert len(list(written.iterdir())) == 2


@pytest.mark.ros
def test_nodes_in_a_namespace_take_their_sections_of_the_rewritten_file(tmp_path):
    import rclpy
    from tire_force_node.common.launch_arguments import any_namespace_params
    from tire_force_node.node.force_node import TireForceNode
    from tire_force_node.node.slip_estimator import SlipEstimator
    source = tmp_path / 'my_car.yaml'
    source.write_text('tire_slip_estimator:\n  ros__parameters:\n    vehicle:\n'
                      '      mass: 1234.0\n    front_left: {radius: 0.31}\n'
                      'tire_force_node:\n  ros__parameters:\n    model: dugoff\n')
    path = any_namespace_params(str(source), str(tmp_path / 'launch'))
    context = rclpy.Context()
    rclpy.init(context=context, args=['--ros-args', '--params-file', path])
    try:
        estimator = SlipEstimator(context=context, namespace='car1')
        force = TireForceNode(context=context, namespace='car1')
        assert (estimator.config['vehicle.mass'], estimator.config['front_left.radius'],
                force.state.active) == (1234.0, 0.31, 'dugoff')
        estimator.destroy_node()
        force.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


@pytest.mark.ros
def test_the_flat_keys_of_the_generated_file_reach_the_nodes_live_and_offline(tmp_path):
    import rclpy
    from tire_force_node.common.launch_arguments import any_namespace_params
    from tire_force_node.node.force_node import TireForceNode
    from tire_force_node.node.slip_estimator import SlipEstimator
    text = PAIR.read_text()
    for old, new in (('    front_left.radius: 0.3\n', '    front_left.radius: 0.31\n'),
                     ('    vehicle.mass: 1600.0\n', '    vehicle.mass: 1234.0\n'),
                     ('    dugoff.mu0: 0.83\n', '    dugoff.mu0: 0.9\n'),
                     ('    model: magic_formula\n', '    model: dugoff\n')):
        assert old in text, old  # written flat: no merge of two sections can drop a group
        text = text.replace(old, new)
    source = tmp_path / 'my_car.yaml'
    source.write_text(text)
    config, ignored = config_from_params_file(source)
    assert (config['front_left.radius'], config['vehicle.mass'], ignored) == (0.31, 1234.0, [])
    path = any_namespace_params(str(source), str(tmp_path / 'launch'))
    context = rclpy.Context()
    rclpy.init(context=context, args=['--ros-args', '--params-file', path])
    try:
        estimator = SlipEstimator(context=context, namespace='car1')
        force = TireForceNode(context=context, namespace='car1')
        assert (estimator.config['front_left.radius'], estimator.config['vehicle.mass'],
                force.state.active, force.get_parameter('dugoff.mu0').value) == (
                    0.31, 1234.0, 'dugoff', 0.9)
        estimator.destroy_node()
        force.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
