"""The node's parameter YAML files: written, read back, and bad files named."""

from pathlib import Path

import pytest
from tire_force_node.common.param_file import (model_from_params_file, model_parameters_from_file,
                                               ParamsFileError, read_node_parameters,
                                               write_params_file)
from tire_force_node.models import make_model, MODEL_NAMES
import yaml


@pytest.mark.parametrize('name', MODEL_NAMES)
def test_round_trip_every_model(tmp_path, name):
    path = tmp_path / f'{name}.yaml'
    write_params_file(path, name, {})
    read_name, model = model_from_params_file(path)
    assert read_name == name
    assert model.parameters == make_model(name).parameters


def test_written_layout_is_the_ros_one(tmp_path):
    path = tmp_path / 'p.yaml'
    write_params_file(path, 'dugoff', {'mu0': 0.9, 'longitudinal_stiffness': 90000},
                      comment='fitted by a test\nsecond line')
    text = path.read_text()
    assert text.startswith('# fitted by a test\n# second line\n')
    doc = yaml.safe_load(text)
    params = doc['tire_force_node']['ros__parameters']
    assert params['model'] == 'dugoff'
    assert params['dugoff'] == {'longitudinal_stiffness': 90000.0,
                                'cornering_stiffness': 26000.0, 'mu0': 0.9,
                                'friction_reduction': 0.0115}
    # Written as floats (ROS types a parameter by its YAML value; the node wants doubles).
    assert 'longitudinal_stiffness: 90000.0' in text
    assert all(isinstance(v, float) for v in params['dugoff'].values())


def test_magic_formula_string_parameter_kept(tmp_path):
    path = tmp_path / 'mf.yaml'
    write_params_file(path, 'magic_formula', {'coefficients': 'fixed', 'dx': 4000.0})
    _, model = model_from_params_file(path)
    assert model.parameters['coefficients'] == 'fixed'
    assert model.parameters['dx'] == 4000.0


def test_other_node_name_and_partial_values(tmp_path):
    path = tmp_path / 'p.yaml'
    write_params_file(path, 'modified_dugoff', {'gx_constant': 2.0}, node_name='front_left')
    name, model = model_from_params_file(path)
    assert (name, model.parameters['gx_constant']) == ('modified_dugoff', 2.0)
    assert model_from_params_file(path, node_name='front_left')[1].parameters == \
        model.parameters
    with pytest.raises(ParamsFileError, match="no parameters for node 'tire_force_node'"):
        model_from_params_file(path, node_name='tire_force_node')


def test_wildcard_dotted_keys_and_override(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text(
        '/**:\n'
        '  ros__parameters:\n'
        '    model: dugoff\n'
        '    dugoff.mu0: 0.7\n'
        '    dugoff.cornering_stiffness: 1e5\n'   # no dot: ROS reads a double
        '    rate: 50.0\n'                        # a node parameter, not the model's
        '    magic_formula: {friction_scale: 9.0}\n'   # another model: ignored
        '/vehicle/tire_force_node:\n'
        '  ros__parameters:\n'
        '    dugoff: {mu0: 0.8}\n')
    name, values = model_parameters_from_file(path)
    assert name == 'dugoff'
    # The node's own entry overrides the wildcard one.
    assert values == {'mu0': 0.8, 'cornering_stiffness': 100000.0}
    assert read_node_parameters(path)['rate'] == 50.0
    _, model = model_from_params_file(path, node_name='/vehicle/tire_force_node')
    assert model.parameters['mu0'] == 0.8
    assert model.parameters['longitudinal_stiffness'] == 80000.0   # default
    _, wild = model_from_params_file(path, node_name='other')
    assert wild.parameters['mu0'] == 0.7


def test_namespaced_nesting(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text('vehicle:\n  tire_force_node:\n    ros__parameters:\n'
                    '      model: dugoff\n      dugoff: {mu0: 0.5}\n')
    assert model_from_params_file(path)[1].parameters['mu0'] == 0.5


def test_write_validates_before_writing(tmp_path):
    path = tmp_path / 'p.yaml'
    write_params_file(path, 'dugoff', {'mu0': 0.9})
    before = path.read_text()
    with pytest.raises(ValueError, match='mu0 must be in'):
        write_params_file(path, 'dugoff', {'mu0': 7.0})
    with pytest.raises(ValueError, match='unknown parameter'):
        write_params_file(path, 'dugoff', {'gx_constant': 1.0})
    with pytest.raises(ValueError, match='unknown tire model'):
        write_params_file(path, 'brush', {})
    assert path.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ['p.yaml']   # no temporary left


@pytest.mark.parametrize('text, message', [
    ('tire_force_node:\n  ros__parameters:\n    dugoff: {mu0: 0.5}\n',
     r'ros__parameters\.model is missing'),
    ('tire_force_node:\n  ros__parameters:\n    model: brush\n',
     r"ros__parameters\.model: unknown tire model 'brush'"),
    ('tire_force_node:\n  ros__parameters:\n    model: dugoff\n    dugoff: {mu: 0.5}\n',
     r'ros__parameters\.dugoff\.mu: unknown parameter'),
    ('tire_force_node:\n  ros__parameters:\n    model: dugoff\n    dugoff: {mu0: 5.0}\n',
     r'ros__parameters\.dugoff\.mu0: mu0 must be in \(0, 3\]'),
    ('tire_force_node:\n  ros__parameters:\n    model: dugoff\n    dugoff: {mu0: high}\n',
     r'ros__parameters\.dugoff\.mu0: mu0 must be a number'),
    ('tire_force_node:\n  ros__parameters:\n    model: dugoff\n    dugoff: {mu0: .nan}\n',
     r'ros__parameters\.dugoff\.mu0: must be finite'),
    ('tire_force_node: [1, 2]\n', r"key 'tire_force_node' is neither a node"),
    ('- a\n- b\n', 'expected a mapping of node names at the top level'),
    ('tire_force_node:\n  ros__parameters:\n    model: [dugoff\n', 'not valid YAML'),
    ('', 'expected a mapping of node names'),
    ('a:\n  ros__parameters: {model: dugoff}\nb:\n  ros__parameters: {model: dugoff}\n',
     r'several nodes \(a, b\)'),
])
def test_bad_files_name_file_and_key(tmp_path, text, message):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ParamsFileError, match=message) as info:
        model_from_params_file(path)
    assert str(path) in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(ParamsFileError, match='cannot read parameter file'):
        model_from_params_file(tmp_path / 'none.yaml')


def test_reads_the_nodes_shipped_config():
    # The node's own config (a '/**' entry with every model's section) selects its model.
    config = Path(__file__).resolve().parents[1] / 'config' / 'tire_force_node.yaml'
    selected = yaml.safe_load(config.read_text())['/**']['ros__parameters']['model']
    name, model = model_from_params_file(config)
    assert name == selected
    assert model.parameters == make_model(selected).parameters
