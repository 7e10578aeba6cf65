"""
Promises of the pair's parameter services that a plausible slip would break (issue 25).

tire_force_node/node/pair_parameter_service.py: a force node of four wheels answers an
estimator parameter with ``successful`` and ``ignored: a parameter of /ns/tire_slip_estimator,
not of this node`` (nothing set); a force node of other than four wheels has no estimator
partner and answers it as rclpy does ("not declared"); an atomic set reports how many it
left out, after the reason of the rest (set, or refused as a whole).
"""

from node_test_utils import Probe, ros_context
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from tire_force_node.node.force_node import TireForceNode

pytestmark = pytest.mark.ros
NAMESPACE = '/pairsvc'


@pytest.fixture(scope='module')
def nodes():
    """Yield {wheels: (node, probe)} of a four-wheel and a two-wheel force node."""
    with ros_context() as context:
        executor = SingleThreadedExecutor(context=context)
        made = {}
        for name, wheels in (('four', ['front_left', 'front_right', 'rear_left',
                                       'rear_right']), ('two', ['left', 'right'])):
            node = TireForceNode(context=context, namespace=f'{NAMESPACE}/{name}',
                                 parameter_overrides=[Parameter('wheels', value=wheels)])
            executor.add_node(node)
            probe = Probe(executor, context=context, namespace=f'{NAMESPACE}/{name}',
                          target=f'{NAMESPACE}/{name}/tire_force_node', wheels=wheels)
            probe.wait_connected(wheels)
            made[name] = node, probe
        try:
            yield made
        finally:
            for node, probe in made.values():
                probe.destroy()
                executor.remove_node(node)
                node.destroy_node()
            executor.shutdown()


def test_an_estimator_parameter_is_ignored_by_four_wheels_and_not_declared_by_two(nodes):
    _, four = nodes['four']
    (result,) = four.set_parameters(vehicle__mass=1700.0)
    assert result.successful
    assert result.reason == (f'ignored: a parameter of {NAMESPACE}/four/tire_slip_estimator, '
                             'not of this node')
    _, two = nodes['two']
    (result,) = two.set_parameters(vehicle__mass=1700.0)
    assert not result.successful and 'declared' in result.reason, result.reason


def test_an_atomic_set_names_what_it_left_out_after_the_reason_of_the_rest(nodes):
    node, probe = nodes['four']
    note = "1 not set: the partner's or read-only and unchanged"
    result = probe.set_atomically(vehicle__mass=1700.0)
    assert (result.successful, result.reason) == (True, note)
    try:
        result = probe.set_atomically(model='dugoff', vehicle__mass=1700.0)
        assert (result.successful, result.reason) == (True, note)
        assert node.state.active == 'dugoff'
        # Refused as a whole: the refusal's reason first, the note after it, nothing set.
        result = probe.set_atomically(model='magic_formula', dugoff__mu0=7.0,
                                      vehicle__mass=1700.0)
        assert not result.successful
        assert 'dugoff.mu0' in result.reason and result.reason.endswith(f'; {note}'), \
            result.reason
        assert node.state.active == 'dugoff'
    finally:
        assert probe.set_atomically(model='magic_formula').successful
