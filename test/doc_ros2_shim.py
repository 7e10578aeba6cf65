"""
A stand-in for ROS 2's ``ros2`` command, for the docs' commands in test/test_docs.py.

PyPI has no ros2cli, so the doc test puts this first on PATH. It does what the real verbs
do for this package, through the same interfaces: ``run`` starts the executable from
``lib/<package>`` (as ros2 run finds it), ``param set``/``param get`` call the node's
standard SetParameters/GetParameters services (what ros2cli calls; values parsed as YAML,
as ros2cli parses them), and ``launch`` starts what ``launch/tire_force_node.launch.py``
starts (the node with the share directory's params file, its namespace and use_sim_time).
"""

import os
import sys

from rcl_interfaces.srv import GetParameters, SetParameters
import rclpy
from rclpy.parameter import Parameter, parameter_value_to_python
from tire_force_node.common.share import config_file, executable
import yaml

WAIT_S = 30.0


def _service_call(node, service_type, name, request):
    client = node.create_client(service_type, name)
    if not client.wait_for_service(timeout_sec=WAIT_S):
        sys.exit(f'ros2: service {name} not available')
    future = client.call_async(request)
    rclpy.spin_until_future_complete(node, future, timeout_sec=WAIT_S)
    if not future.done():
        sys.exit(f'ros2: no answer from {name}')
    return future.result()


def param(verb, node_name, name, value=None):
    rclpy.init()
    node = rclpy.create_node('ros2_doc_shim')
    try:
        if verb == 'set':
            request = SetParameters.Request()
            request.parameters = [Parameter(name, value=yaml.safe_load(value)).to_parameter_msg()]
            result = _service_call(node, SetParameters, f'{node_name}/set_parameters',
                                   request).results[0]
            if not result.successful:
                print(f'Setting parameter failed: {result.reason}')
                return 1
            print('Set parameter successful')
            return 0
        request = GetParameters.Request(names=[name])
        values = _service_call(node, GetParameters, f'{node_name}/get_parameters',
                               request).values
        value = parameter_value_to_python(values[0])
        kind = {str: 'String', float: 'Double', int: 'Integer', bool: 'Boolean'}.get(
            type(value), 'Value')
        print(f'{kind} value is: {value}')
        return 0
    finally:
        node.destroy_node()
        rclpy.shutdown()


def launch(package, launch_file, *arguments):
    if (package, launch_file) != ('tire_force_node', 'tire_force_node.launch.py'):
        sys.exit('ros2 launch: the doc shim knows only tire_force_node.launch.py')
    args = dict(a.split(':=', 1) for a in arguments)
    command = [str(executable('tire_force_node')), '--ros-args', '-r',
               '__node:=tire_force_node', '--params-file', args.get('params_file',
                                                                    str(config_file()))]
    if args.get('namespace'):
        command += ['-r', f"__ns:=/{args['namespace'].lstrip('/')}"]
    command += ['-p', f"use_sim_time:={args.get('use_sim_time', 'false')}"]
    os.execv(command[0], command)


def main(argv):
    if argv[:1] == ['run']:
        os.execv(str(executable(argv[2])), [str(executable(argv[2])), *argv[3:]])
    if argv[:1] == ['param'] and argv[1:2] in (['set'], ['get']):
        return param(*argv[1:])
    if argv[:1] == ['launch']:
        return launch(*argv[1:])
    sys.exit(f'ros2: the doc shim does not emulate {" ".join(argv)}')


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
