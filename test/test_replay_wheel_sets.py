"""tire_force_replay with a file of axle and wheel overrides, and compare on its output."""

import json

from bag_test_utils import make_drive_bag, run_tool
import numpy as np
import pytest
from test_bag_replay import outputs_and_records
from tire_force_node.bag import topics
from tire_force_node.common.param_file import write_params_file
from tire_force_node.models import make_model
from tire_force_node.simulation import scenarios

pytestmark = pytest.mark.ros

SETS = {'front_left': {'mu0': 0.9}, 'front_right': {'mu0': 0.9, 'cornering_stiffness': 60000.0},
        'rear_left': {'mu0': 0.5}, 'rear_right': {'mu0': 0.5}}


def test_replayed_wheels_follow_their_sets_and_compare_checks_them(tmp_path):
    params = tmp_path / 'axles.yaml'
    write_params_file(params, 'dugoff', {'mu0': 0.9}, overrides={
        'rear_axle': {'mu0': 0.5}, 'front_right': {'cornering_stiffness': 60000.0}})
    bag = make_drive_bag(tmp_path / 'drive', 'sqlite3', rate=50.0, duration=1.0,
                         measured='mf61')
    out = tmp_path / 'replayed'
    done = run_tool('tire_force_replay', bag, out, '--params-file', params)
    assert done.returncode == 0, done.stderr
    outputs, records = outputs_and_records(out)
    (record,) = records
    assert record['overrides'] == {'rear_axle.dugoff.mu0': 0.5,
                                   'front_right.dugoff.cornering_stiffness': 60000.0}
    for series in scenarios.drive(topics.DEFAULT_WHEELS, 50.0, 1.0, seed=3):
        got = outputs[series.wheel]
        model = make_model('dugoff', **SETS[series.wheel])
        fx, fy, _ = model.forces(series.slip_ratio, series.slip_angle, series.normal_load,
                                 series.speed)
        assert np.allclose(got.values['fy'], fy, rtol=1e-12, atol=1e-9)
        assert np.allclose(got.values['fx'], fx, rtol=1e-12, atol=1e-9)
    # Compare reads the record's overrides: the node's outputs are exact for every wheel;
    # the same file as a variant against the recorded outputs has no error either.
    report = tmp_path / 'report'
    done = run_tool('tire_force_compare', out, '--reference', 'recorded', '--models',
                    'dugoff', '--variant', f'axles={params}', '--out', report)
    assert done.returncode == 0, done.stderr
    metrics = json.loads((report / 'metrics.json').read_text())
    assert len(metrics['recorded_checks']) == 4
    assert all(c['max_difference'] < 1e-9 for c in metrics['recorded_checks'])
    for wheel in topics.DEFAULT_WHEELS:
        row = next(r for r in metrics['rows'] if (r['scope'], r['model'], r['component'])
                   == (wheel, 'axles', 'fy'))
        assert row['rmse'] < 1e-9
        plain = next(r for r in metrics['rows'] if (r['scope'], r['model'], r['component'])
                     == (wheel, 'dugoff', 'fy'))
        assert plain['rmse'] > 1.0  # the library's defaults are not the node's sets
