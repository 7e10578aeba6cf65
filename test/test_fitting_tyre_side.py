"""
The fit's YAML mounts each wheel's tyre as the fit did: the right ones as right tyres.

``tire_force_fit --reference observed`` evaluates a .tir model's right wheels mirrored
(``tyre_side: right``: the file is a left-hand tyre's) and its left ones as left. The
YAML it writes must make the node, the compare and the replay (the node again) evaluate
every wheel the same way: the same forces, to the bit, as the fit's own for each wheel
at the drive's instants. A file that said nothing of sides would leave the node's right
wheels on the file's side: at 0.05 rad and 4 kN about 130 N more or less Fy.
"""

from pathlib import Path

from node_test_utils import node_state_from_params_file
import numpy as np
import pytest
from tire_force_node.car_logs import estimate
from tire_force_node.common.param_file import (model_from_params_file,
                                               overrides_from_params_file)
from tire_force_node.common.wheel_parameters import wheel_models_from_values
from tire_force_node.comparison import compare
from tire_force_node.estimation.params_file import config_from_params_file
from tire_force_node.fitting import cli
from tire_force_node.fitting.axle_models import AxleModels
from tire_force_node.fitting.observed_bag import read_observed_bags
from tire_force_node.simulation import make_bag

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / 'config' / 'vehicle_pair.yaml'
WHEELS = ('front_left', 'front_right', 'rear_left', 'rear_right')


@pytest.fixture(scope='module')
def drive(tmp_path_factory):
    """Return the estimate of 12 s of the demo's drive and the instants the fit reads."""
    folder = tmp_path_factory.mktemp('tyre_side')
    assert make_bag.main([str(folder / 'vehicle'), '--scenario', 'vehicle',
                          '--duration', '12']) == 0
    assert estimate.main([str(folder / 'vehicle'), str(folder / 'estimated'),
                          '--params-file', str(PARAMS)]) == 0
    config, _ = config_from_params_file(str(PARAMS))
    return folder / 'estimated', read_observed_bags([str(folder / 'estimated')], config)


def _fit(drive, out, *extra):
    estimated, _ = drive
    assert cli.main(['--model', 'mf61', '--bag', str(estimated), '--reference', 'observed',
                     '--params-file', str(PARAMS), '--free', 'LKY', *extra,
                     '-o', str(out)]) == 0


def _forces(models, data):
    """Return each wheel's (Fx, Fy, Mz) (N, 4) of {wheel: model} at the fit's instants."""
    out = [np.empty(data.slip_ratio.shape) for _ in range(3)]
    for w, wheel in enumerate(WHEELS):
        result = models[wheel].forces(data.slip_ratio[:, w], data.slip_angle[:, w],
                                      data.wheel_load[:, w], speed=data.wheel_speed[:, w],
                                      camber=data.camber[:, w])
        for whole, part in zip(out, result):
            whole[:, w] = part
    return out


def _assert_as_fitted(models, data, fitted):
    expected = data.wheel_forces(fitted)
    got = _forces(models, data)
    for name, e, g in zip(('Fx', 'Fy', 'Mz'), expected, got):
        for w, wheel in enumerate(WHEELS):
            assert np.array_equal(g[:, w], e[:, w]), (wheel, name,
                                                      float(np.max(np.abs(g - e)[:, w])))


def _compare_models(out):
    """Return {wheel: model} of the file as ``tire_force_compare --variant`` resolves it."""
    variants, overrides = compare._variants([f'fit={out}'])
    shared = variants['fit']
    values = {**{f'{shared.NAME}.{k}': v for k, v in shared.parameters.items()},
              **dict(overrides.get('fit', ()))}
    own = wheel_models_from_values(values, shared.NAME, WHEELS, shared)
    return {wheel: own.get(wheel, shared) for wheel in WHEELS}


def test_the_fits_yaml_gives_node_and_compare_each_wheel_the_fits_forces(drive, tmp_path):
    _, data = drive
    out = tmp_path / 'fit.yaml'
    _fit(drive, out)
    _, fitted = model_from_params_file(out)
    assert fitted.parameters['LKY'] != 1.0  # a fitted value, not the start
    # The right wheels are the ones a missing side breaks: mirrored and not differ.
    mirrored = data.wheel_forces(fitted)[1][:, 1]
    on_file_side = fitted.forces(data.slip_ratio[:, 1], data.slip_angle[:, 1],
                                 data.wheel_load[:, 1], speed=data.wheel_speed[:, 1],
                                 camber=data.camber[:, 1]).fy
    assert np.max(np.abs(mirrored - on_file_side)) > 50.0
    _assert_as_fitted(_compare_models(out), data, fitted)
    state = node_state_from_params_file(out)
    assert state.active == 'mf61'
    _assert_as_fitted({w: state.model_of(w) for w in WHEELS}, data, fitted)


def test_a_per_axle_fit_keeps_each_axles_set_and_each_wheels_side(drive, tmp_path):
    _, data = drive
    out = tmp_path / 'axles.yaml'
    _fit(drive, out, '--per-axle')
    models = _compare_models(out)
    fitted = AxleModels(models['front_left'].with_parameters(tyre_side='file'),
                        models['rear_left'].with_parameters(tyre_side='file'))
    assert fitted.front.parameters['LKY'] != fitted.rear.parameters['LKY']
    _assert_as_fitted(models, data, fitted)
    assert [models[w].parameters['tyre_side'] for w in WHEELS] == ['left', 'right'] * 2


def test_a_model_without_sides_gets_no_side_overrides(drive, tmp_path):
    estimated, _ = drive
    out = tmp_path / 'dugoff.yaml'
    assert cli.main(['--model', 'dugoff', '--bag', str(estimated), '--reference',
                     'observed', '--params-file', str(PARAMS), '--free', 'cornering_stiffness',
                     '-o', str(out)]) == 0
    assert overrides_from_params_file(out) == {}  # no W.dugoff.tyre_side: it has none
