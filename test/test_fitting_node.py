"""The params YAML tire_force_fit writes, loaded unchanged by a real tire_force_node process."""

from node_test_utils import (NS, Probe, ros_context, start_node, stop_process, WHEELS,
                             wrench_tuple)
import pytest
from rclpy.executors import SingleThreadedExecutor
from tire_force_node.common.param_file import model_from_params_file
from tire_force_node.fitting import cli

pytestmark = pytest.mark.ros

FIT_ARGS = ['--model', 'modified_dugoff', '--reference', 'magic_formula', '--sweep', 'paper',
            '--points', '101', '--fix', 'mu0,friction_reduction,gx_quadratic_mu,gx_linear_mu']


@pytest.fixture()
def context():
    with ros_context() as ctx:
        yield ctx


def test_fitted_yaml_is_the_node_parameters_and_outputs(context, tmp_path):
    params = tmp_path / 'fitted.yaml'
    assert cli.main(FIT_ARGS + ['-o', str(params)]) == 0
    _, fitted = model_from_params_file(params)
    assert fitted.parameters['longitudinal_stiffness'] != 80000.0   # really fitted

    process = start_node(tmp_path / 'node.log', '--params-file', str(params))
    executor = SingleThreadedExecutor(context=context)
    probe = Probe(executor, context=context)
    try:
        probe.wait_connected()
        names = ['model'] + [f'modified_dugoff.{name}' for name in fitted.parameters]
        values = probe.get(*names)
        # Exactly the fitted values: the YAML holds them as repr floats, typed double.
        assert values[0] == 'modified_dugoff'
        assert dict(zip(fitted.parameters, values[1:])) == dict(fitted.parameters)
        # And the node's output is the fitted model's force.
        topic = f'{WHEELS[0]}/force'
        probe.send(WHEELS[0], 5 * NS, -0.1, 0.035, 6000.0)
        outputs = probe.wait_outputs(topic, 1)
        assert outputs, f'no output on {topic}; see {tmp_path / "node.log"}'
        fx, fy, _ = fitted.forces(-0.1, 0.035, 6000.0, speed=15.0)
        got = wrench_tuple(outputs[-1])
        assert got[0] == pytest.approx(float(fx), rel=1e-9)
        assert got[1] == pytest.approx(float(fy), rel=1e-9)
    finally:
        probe.destroy()
        executor.shutdown()
        stop_process(process)
