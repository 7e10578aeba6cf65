"""
Per-wheel and per-axle model parameters in a live node, driven over localhost DDS.

The node starts with axle and wheel overrides (front and rear different tyres); each
wheel's output must equal the library's model built with that wheel's set. Overrides set,
refused and removed at runtime go through the standard parameter services.
"""

import itertools

from node_test_utils import (assert_output, expected_forces, node_and_probe, NS,
                             ros_context, WHEELS)
import pytest
from rcl_interfaces.msg import Parameter as ParameterMsg, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from tire_force_node.models import make_model

pytestmark = pytest.mark.ros

_STAMPS = itertools.count(2000 * NS, NS)
#: The rear axle on another .tir file, the rear left's friction lower still (wheel beats
#: axle beats shared), the front left stiffer: three sets besides the shared one.
START = {'model': 'mf61', 'rear_axle.mf61.tir_file': 'van_185_80R14.tir',
         'rear_left.mf61.friction_scale': 0.7, 'front_left.mf61.LKY': 1.3,
         'rear_axle.dugoff.mu0': 0.6}
SAMPLE = (-0.05, 0.04, 3500.0)


def wheel_set(wheel):
    """Return the mf61 parameters START gives ``wheel``, resolved by hand."""
    own = {}
    if wheel.startswith('rear'):
        own['tir_file'] = 'van_185_80R14.tir'
    if wheel == 'rear_left':
        own['friction_scale'] = 0.7
    if wheel == 'front_left':
        own['LKY'] = 1.3
    return own


@pytest.fixture(scope='module')
def started():
    with node_and_probe(parameter_overrides=[Parameter(name, value=value)
                                             for name, value in START.items()]) as pair:
        yield pair


def answer(probe, wheel, kappa=SAMPLE[0], alpha=SAMPLE[1], fz=SAMPLE[2]):
    topic = f'{wheel}/force'
    count = len(probe.forces[topic])
    stamp = next(_STAMPS)
    probe.send(wheel, stamp, kappa, alpha, fz)
    outputs = probe.wait_outputs(topic, count + 1)
    assert len(outputs) == count + 1, f'no output on {topic}'
    return stamp, outputs[-1]


def check_wheels(probe, sets):
    """Assert every wheel's output is the library's model of its set {wheel: (name, kw)}."""
    for wheel in WHEELS:
        name, params = sets[wheel]
        stamp, msg = answer(probe, wheel)
        assert_output(msg, expected_forces(make_model(name, **params), *SAMPLE), SAMPLE[2],
                      stamp, wheel)


def delete(probe, name):
    """Remove a parameter as ``ros2 param delete`` does (a value of type NOT_SET)."""
    request = SetParameters.Request(parameters=[ParameterMsg(name=name,
                                                             value=ParameterValue())])
    return probe.call(probe.set_client, request).results[0]


def test_front_and_rear_wheels_answer_with_their_own_sets(started):
    node, probe = started
    check_wheels(probe, {w: ('mf61', wheel_set(w)) for w in WHEELS})
    # The four sets really differ: the front and rear tyres are not the same.
    forces = {w: expected_forces(make_model('mf61', **wheel_set(w)), *SAMPLE) for w in WHEELS}
    assert len({round(f[1], 3) for f in forces.values()}) == 4
    assert node.state.model_of('rear_right') is not node.state.model
    assert node.state.model_of('front_right') is node.state.model  # no override: shared
    assert probe.get('rear_axle.mf61.tir_file') == ['van_185_80R14.tir']
    # The other model's axle override applies once that model is active.
    assert probe.set_parameters(model='dugoff')[0].successful
    check_wheels(probe, {w: ('dugoff', {'mu0': 0.6} if w.startswith('rear') else {})
                         for w in WHEELS})
    assert probe.set_parameters(model='mf61')[0].successful


def test_an_override_set_refused_and_removed_at_runtime(started):
    node, probe = started
    # A new override (not given at start): declared by the set, validated as the shared one.
    (result,) = probe.set_parameters(front_right__mf61__friction_scale=0.8)
    assert result.successful, result.reason
    sets = {w: ('mf61', wheel_set(w)) for w in WHEELS}
    sets['front_right'] = ('mf61', {'friction_scale': 0.8})
    check_wheels(probe, sets)
    # A bad value of it, and a bad new one: one line each, nothing changes.
    (result,) = probe.set_parameters(front_right__mf61__friction_scale=-1.0)
    assert not result.successful and 'front_right.mf61.friction_scale' in result.reason
    assert '\n' not in result.reason
    (result,) = probe.set_parameters(rear_right__mf61__tir_file='no_such_tyre.tir')
    assert not result.successful and 'no_such_tyre.tir' in result.reason
    assert not node.has_parameter('rear_right.mf61.tir_file')
    # Atomic: a new override and a bad shared value together: neither is set.
    result = probe.set_atomically(front_right__mf61__LKX=1.2, mf61__friction_scale=-2.0)
    assert not result.successful and 'mf61.friction_scale' in result.reason
    assert not node.has_parameter('front_right.mf61.LKX')
    # A bad new override beside a good shared value: the good one is not set either.
    before = probe.get('mf61.LMUY')
    result = probe.set_atomically(front_right__mf61__tir_file='no_such_tyre.tir',
                                  mf61__LMUY=0.95)
    assert not result.successful and 'no_such_tyre.tir' in result.reason
    assert probe.get('mf61.LMUY') == before and before != [0.95]
    check_wheels(probe, sets)
    # Atomic and good: the new override and a shared change come in one state.
    result = probe.set_atomically(front_right__mf61__LKX=1.2, mf61__LMUY=0.9)
    assert result.successful, result.reason
    sets = {w: ('mf61', {'LMUY': 0.9, **params}) for w, (_, params) in sets.items()}
    sets['front_right'][1]['LKX'] = 1.2
    check_wheels(probe, sets)
    # Removed: the wheel takes the shared (and its axle's) values again.
    assert delete(probe, 'rear_left.mf61.friction_scale').successful
    assert not node.has_parameter('rear_left.mf61.friction_scale')
    sets['rear_left'] = ('mf61', {'LMUY': 0.9, 'tir_file': 'van_185_80R14.tir'})
    check_wheels(probe, sets)
    # An unknown scope or parameter is no override: rclpy's "not declared".
    (result,) = probe.set_parameters(middle_axle__mf61__LKX=1.0)
    assert not result.successful
    (result,) = probe.set_parameters(rear_left__mf61__LKXX=1.0)
    assert not result.successful


def test_a_bad_start_override_refuses_to_start():
    from tire_force_node.node import TireForceNode
    with ros_context() as context:
        with pytest.raises(Exception, match='rear_axle.dugoff.mu0'):
            TireForceNode(context=context, parameter_overrides=[
                Parameter('rear_axle.dugoff.mu0', value=0.0)])


def test_the_estimator_ignores_the_force_nodes_overrides_in_a_pair_file():
    # ros2 param load of the pair's file into the estimator sends it the force node's
    # overrides too: they are the partner's names, answered "ignored", never "not declared".
    from tire_force_node.node.pair_parameter_service import _ForceNodeNames
    from tire_force_node.node.parameters import ParameterTable
    names = _ForceNodeNames(ParameterTable(WHEELS))
    assert 'rear_axle.mf61.LKY' in names and 'front_left.dugoff.mu0' in names
    assert 'dugoff.mu0' in names and 'rear_axle.mf61.LKXX' not in names
    assert 'vehicle.mass' not in names and 'rear_axle.mf61.LKY' not in list(names)
