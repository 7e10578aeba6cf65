"""tire_force_compare gives each wheel its variant's own set: wheel beats axle beats shared."""

import json
import math

from bag_test_utils import T0, wheel_messages, write_messages
import numpy as np
import pytest
from tire_force_node.common.param_file import (overrides_from_params_file, ParamsFileError,
                                               write_params_file)
from tire_force_node.common.wheel_parameters import axles_of, parse_override, wheel_values
from tire_force_node.comparison import compare
from tire_force_node.models import make_model

WHEELS = ('front_left', 'front_right', 'rear_left', 'rear_right')
DT = 10_000_000
#: Per sample (kappa, alpha rad, Fz N, u m/s): linear and past the peak, cornering.
SAMPLES = [(-0.01, 0.02, 4000.0, 20.0), (-0.2, 0.05, 5000.0, 20.0), (0.05, -0.1, 3000.0, 20.0),
           (0.0, 0.15, 4500.0, 20.0)]
#: The variant: dugoff, the rear axle on a lower friction, the rear left lower still, the
#: front left stiffer; the front right has the shared set.
SHARED = {'mu0': 0.9}
OVERRIDES = {'rear_axle': {'mu0': 0.6}, 'rear_left': {'mu0': 0.5},
             'front_left': {'cornering_stiffness': 90000.0}}
BY_HAND = {'front_left': {'mu0': 0.9, 'cornering_stiffness': 90000.0},
           'front_right': {'mu0': 0.9}, 'rear_left': {'mu0': 0.5}, 'rear_right': {'mu0': 0.6}}


def four_wheel_bag(path):
    messages = []
    for w, wheel in enumerate(WHEELS):
        # Each wheel its own slips, so a wheel given another's set would show.
        rows = [(T0 + k * DT, kappa * (1 + 0.1 * w), alpha, fz + 100.0 * w, u)
                for k, (kappa, alpha, fz, u) in enumerate(SAMPLES)]
        messages += wheel_messages(wheel, rows)
    return write_messages(path, 'sqlite3', messages)


def wheel_inputs(w):
    return np.array([(kappa * (1 + 0.1 * w), alpha, fz + 100.0 * w, u)
                     for kappa, alpha, fz, u in SAMPLES]).T


def rmse(a, b):
    return math.sqrt(float(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


def test_resolution_wheel_beats_axle_beats_shared():
    values = {'dugoff.mu0': 0.9, 'dugoff.cornering_stiffness': 1e5,
              'rear_axle.dugoff.mu0': 0.6, 'rear_left.dugoff.mu0': 0.5}
    axles = axles_of(WHEELS)
    assert axles == {'front_left': 'front_axle', 'front_right': 'front_axle',
                     'rear_left': 'rear_axle', 'rear_right': 'rear_axle'}
    got = {w: wheel_values(values, 'dugoff', w, axles[w])['mu0'] for w in WHEELS}
    assert got == {'front_left': 0.9, 'front_right': 0.9, 'rear_left': 0.5, 'rear_right': 0.6}
    assert axles_of(WHEELS[:2]) == {}  # no axles but of four wheels
    assert parse_override('rear_axle.dugoff.mu0', WHEELS[:2]) is None
    assert parse_override('rear_left.dugoff.nope', WHEELS) is None
    assert parse_override('rear_left.dugoff.mu0', WHEELS).shared == 'dugoff.mu0'


def test_variant_wheels_each_get_their_set(tmp_path, capsys):
    params = tmp_path / 'axles.yaml'
    write_params_file(params, 'dugoff', SHARED, overrides=OVERRIDES)
    assert overrides_from_params_file(params) == {
        f'{scope}.dugoff.{k}': v for scope, values in OVERRIDES.items()
        for k, v in values.items()}
    bag = four_wheel_bag(tmp_path / 'bag')
    out = tmp_path / 'report'
    code = compare.main([str(bag), '--models', 'magic_formula', '--variant', f'axles={params}',
                         '--reference', 'magic_formula', '--workers', '2', '--out', str(out)])
    assert code == 0, capsys.readouterr().err
    metrics = json.loads((out / 'metrics.json').read_text())
    reference = make_model('magic_formula')
    for w, wheel in enumerate(WHEELS):
        inputs = wheel_inputs(w)
        own = make_model('dugoff', **BY_HAND[wheel]).forces(*inputs)
        ref = reference.forces(*inputs)
        row = next(r for r in metrics['rows'] if (r['scope'], r['model'], r['component'])
                   == (wheel, 'axles', 'fy'))
        assert row['rmse'] == pytest.approx(rmse(own.fy, ref.fy), rel=1e-9)
        # The shared set alone would give another number on every overridden wheel.
        shared = make_model('dugoff', **SHARED).forces(*inputs)
        if wheel != 'front_right':
            assert abs(row['rmse'] - rmse(shared.fy, ref.fy)) > 1.0


def test_a_bad_override_in_a_variant_is_one_line(tmp_path, capsys):
    params = tmp_path / 'bad.yaml'
    params.write_text('tire_force_node:\n  ros__parameters:\n    model: dugoff\n'
                      '    rear_axle:\n      dugoff:\n        mu0: -1.0\n')
    with pytest.raises(ParamsFileError, match='rear_axle.dugoff.mu0'):
        overrides_from_params_file(params)
    bag = four_wheel_bag(tmp_path / 'bag')
    code = compare.main([str(bag), '--variant', f'bad={params}', '--out', str(tmp_path / 'r')])
    err = capsys.readouterr().err
    assert code == 1 and 'rear_axle.dugoff.mu0' in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / 'r').exists()
