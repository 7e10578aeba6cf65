"""
tire_force_fit --reference observed --per-axle: front and rear tyres fitted apart.

The simulated car runs another rear tyre than front one (another cornering stiffness
scale LKY); the per-axle fit to the forces observed from its motion must find both, and
its YAML must give the live node's front and rear wheels those sets.
"""

from pathlib import Path

from node_test_utils import node_state_from_params_file
import numpy as np
import pytest
from tire_force_node.car_logs import estimate
from tire_force_node.common.param_file import (model_from_params_file,
                                               overrides_from_params_file)
from tire_force_node.fitting import cli
from tire_force_node.fitting.axle_models import axle_names, AxleModels
from tire_force_node.models import make_model
from tire_force_node.models.tir_model import resolve_tir_path
from tire_force_node.simulation import make_bag, vehicle_sim

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / 'config' / 'vehicle_pair.yaml'
#: The true tyres: the shipped file scaled, the rear stiffer in y than the front.
FRONT = {'LKY': 0.8}
REAR = {'LKY': 1.15}


def _tir(folder, name, scaling):
    text = vehicle_sim.scaled_tir_text(
        resolve_tir_path(vehicle_sim.BASE_TIR_FILE).read_text(), scaling)
    path = folder / name
    path.write_text(text)
    return path


@pytest.fixture(scope='module')
def estimated(tmp_path_factory):
    """Return the demo drive of a car with other rear tyres, estimated with the car file."""
    folder = tmp_path_factory.mktemp('per_axle')
    front, rear = _tir(folder, 'front.tir', FRONT), _tir(folder, 'rear.tir', REAR)
    assert make_bag.main([str(folder / 'vehicle'), '--scenario', 'vehicle',
                          '--duration', '15', '--tir-file', str(front),
                          '--rear-tir-file', str(rear)]) == 0
    assert estimate.main([str(folder / 'vehicle'), str(folder / 'estimated'),
                          '--params-file', str(PARAMS)]) == 0
    return folder / 'estimated'


def test_axle_models_split_their_parameters():
    pair = AxleModels(make_model('dugoff'), make_model('dugoff'))
    moved = pair.with_parameters(**{'rear_axle.mu0': 0.5})
    assert moved.front.parameters['mu0'] == 0.83 and moved.rear.parameters['mu0'] == 0.5
    assert moved.parameters['rear_axle.mu0'] == 0.5
    assert [m.parameters['mu0'] for m in moved.wheel_models(4)] == [0.83, 0.83, 0.5, 0.5]
    assert axle_names(['LKY', 'rear_axle.LMUY']) == ['front_axle.LKY', 'rear_axle.LKY',
                                                     'rear_axle.LMUY']
    with pytest.raises(ValueError, match='rear_axle.mu0'):
        pair.with_parameters(**{'rear_axle.mu0': -1.0})


def test_per_axle_fit_recovers_front_and_rear_and_the_node_takes_it(estimated, tmp_path):
    out, report = tmp_path / 'axles.yaml', tmp_path / 'axles.md'
    assert cli.main(['--model', 'mf61', '--bag', str(estimated), '--reference', 'observed',
                     '--params-file', str(PARAMS), '--per-axle', '--free', 'LKY', '-o',
                     str(out), '--report', str(report)]) == 0
    overrides = overrides_from_params_file(out)
    front, rear = overrides['front_axle.mf61.LKY'], overrides['rear_axle.mf61.LKY']
    print(f'fitted LKY front {front:.4f} (true {FRONT["LKY"]}), rear {rear:.4f} '
          f'(true {REAR["LKY"]})')
    # Measured: front 0.775, rear 1.029. The estimated rear slip angles bound the rear: a
    # fit of the rear wheels to their TRUE forces at the same estimated inputs finds 0.905.
    assert front == pytest.approx(FRONT['LKY'], rel=0.05)
    assert rear == pytest.approx(REAR['LKY'], rel=0.12)
    assert rear - front > 0.6 * (REAR['LKY'] - FRONT['LKY'])
    # The shared set is the start: a wheel without the axles' values gets the defaults.
    _, shared = model_from_params_file(out)
    assert shared.parameters['LKY'] == make_model('mf61').parameters['LKY']
    text = report.read_text()
    assert 'front_axle.LKY' in text and 'rear_axle.LKY' in text
    # The live node reads the file unchanged: its front and rear wheels get the two sets.
    state = node_state_from_params_file(out)
    assert state.active == 'mf61'
    for wheel, value in (('front_left', front), ('front_right', front),
                         ('rear_left', rear), ('rear_right', rear)):
        assert state.model_of(wheel).parameters['LKY'] == value
    probe = np.array([[0.0], [0.05], [4000.0], [20.0], [0.0]])
    fy = {w: float(state.model_of(w).forces(*probe).fy[0]) for w in ('front_left', 'rear_left')}
    assert fy['rear_left'] < fy['front_left'] - 100.0  # stiffer rear: more |Fy|


def test_per_axle_needs_observed_forces(tmp_path, capsys):
    out = tmp_path / 'fit.yaml'
    assert cli.main(['--model', 'dugoff', '--reference', 'magic_formula', '--per-axle',
                     '-o', str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and '--per-axle' in err[0] and not out.exists()
