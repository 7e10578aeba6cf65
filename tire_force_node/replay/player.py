"""
The replay's side of the ROS graph: the node it starts, and the player that talks to it.

:class:`NodeProcess` runs ``tire_force_node`` as a child process; :class:`Player` publishes
the inputs, receives ``W/force``, calls the parameter services and watches the graph for
namesakes (another node of the target's name would answer too). The only rclpy of the
offline tools.
"""

from __future__ import annotations

from pathlib import Path
import signal
import subprocess
import tempfile
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

from geometry_msgs.msg import TwistStamped, Vector3Stamped, WrenchStamped
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from tire_force_node.bag.errors import interrupts_held, ToolError
from tire_force_node.common import share
from tire_force_node.common.wheel_parameters import parse_override

NODE_EXECUTABLE = 'tire_force_node'
MESSAGE_CLASSES = {'slip': Vector3Stamped, 'load': WrenchStamped, 'velocity': TwistStamped}
SPIN_S = 0.005
#: How long the replay looks for a running node of its node's name before starting one, s.
NAMESAKE_WAIT_S = 1.0
#: How long after its start the replay keeps counting the nodes of its node's name (one
#: more is a namesake), s: Fast DDS on localhost can take one announcement period (3 s)
#: to discover a participant.
NAMESAKE_SETTLE_S = 5.0
#: Least time between the player's start and the check of the W/force publishers, s.
GRAPH_SETTLE_S = 1.0
#: What the ROS graph shows for a node it has not discovered yet.
UNKNOWN_NODE = '_NODE_NAME_UNKNOWN_'


class NodeProcess:
    """A tire_force_node started for the replay; stopped with SIGINT on exit."""

    def __init__(self, params_file: Optional[Path], name: str, namespace: str) -> None:
        """Start the node executable with ``params_file`` under ``namespace``/``name``."""
        try:
            command = [str(share.executable(NODE_EXECUTABLE))]
        except FileNotFoundError as error:
            raise ToolError(str(error)) from None
        command += ['--ros-args', '-r', f'__node:={name}']
        if namespace:
            command += ['-r', f'__ns:={namespace}']
        if params_file is not None:
            command += ['--params-file', str(params_file)]
        self.log = tempfile.TemporaryFile(mode='w+')
        self.process = subprocess.Popen(command, stdout=self.log, stderr=subprocess.STDOUT)

    def check_alive(self) -> None:
        """Raise ``ToolError`` with the node's last log lines if it has exited."""
        if self.process.poll() is not None:
            raise ToolError(f'{NODE_EXECUTABLE} exited with code {self.process.returncode}: '
                            f'{self.tail()}')

    def tail(self) -> str:
        """Return the last lines the node printed, on one line."""
        self.log.seek(0)
        return ' | '.join(self.log.read().strip().splitlines()[-3:])

    def stop(self) -> None:
        """Stop the node: SIGINT, then SIGKILL after 10 s or at a second Ctrl-C."""
        try:
            if self.process.poll() is None:
                self.process.send_signal(signal.SIGINT)
                try:
                    self.process.wait(timeout=10.0)
                except subprocess.TimeoutExpired:
                    self.process.kill()
                    self.process.wait()
        except KeyboardInterrupt:
            self.process.kill()
            self.process.wait()
            raise
        finally:
            self.log.close()


class Player:
    """The replay's rclpy node: parameter clients, input publishers, output recorder."""

    def __init__(self, context: Any, node_name: str, namespace: str) -> None:
        """Create the node and the parameter clients of the node ``namespace/node_name``."""
        self.node = Node('tire_force_replay', namespace=namespace or '/', context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.target = f'{namespace}/{node_name}'
        self.created = time.monotonic()
        self.node_name, self.namespace = node_name, namespace or '/'
        self.set_client = self.node.create_client(SetParameters,
                                                  f'{self.target}/set_parameters')
        self.get_client = self.node.create_client(GetParameters,
                                                  f'{self.target}/get_parameters')
        self.list_client = self.node.create_client(ListParameters,
                                                   f'{self.target}/list_parameters')
        self.publishers: Dict[Tuple[str, str], Any] = {}
        self.subscriptions: List[Any] = []
        self.received: List[Tuple[str, bytes]] = []

    def open_topics(self, wheels: Sequence[str], kinds: Sequence[str]) -> None:
        """Create the input publishers of ``kinds`` and the ``W/force`` recorders."""
        reliable = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                              reliability=ReliabilityPolicy.RELIABLE)
        self.publishers = {(wheel, kind): self.node.create_publisher(
            MESSAGE_CLASSES[kind], f'{wheel}/{kind}', reliable)
            for wheel in wheels for kind in kinds}
        self.subscriptions = [self.node.create_subscription(
            WrenchStamped, f'{wheel}/force', lambda raw, w=wheel: self.received.append((w, raw)),
            reliable, raw=True) for wheel in wheels]

    def namesakes(self) -> int:
        """Return how many nodes of the target's name and namespace the graph shows."""
        return sum(1 for entry in self.node.get_node_names_and_namespaces()
                   if entry == (self.node_name, self.namespace))

    def force_publishers(self, wheels: Sequence[str]) -> Dict[str, List[str]]:
        """Return the nodes (``ns/name``) the graph shows publishing each ``W/force``."""
        return {topic: [f'{i.node_namespace.rstrip("/")}/{i.node_name}'
                        for i in self.node.get_publishers_info_by_topic(topic)]
                for topic in (f'{self.namespace.rstrip("/")}/{w}/force' for w in wheels)}

    def publishers_known(self, wheels: Sequence[str]) -> bool:
        """Say whether the graph knows the node of every ``W/force`` publisher yet."""
        return all(UNKNOWN_NODE not in name for names in self.force_publishers(wheels).values()
                   for name in names)

    def check_force_publishers(self, wheels: Sequence[str]) -> None:
        """Raise ``ToolError`` unless the target alone publishes each ``W/force``."""
        for topic, found in self.force_publishers(wheels).items():
            if found != [self.target]:
                names = ['a node the graph does not name yet' if UNKNOWN_NODE in name
                         else name for name in found]
                raise ToolError(f'{topic} is published by {", ".join(names) or "no node"}, '
                                f'not by {self.target} alone: its outputs could not be told '
                                'apart')

    def services_ready(self) -> bool:
        """Say whether the node's parameter services answer."""
        return all(c.service_is_ready() for c in (self.set_client, self.get_client,
                                                  self.list_client))

    def topics_matched(self) -> bool:
        """Say whether every input has a subscriber and every output a publisher."""
        return (all(p.get_subscription_count() > 0 for p in self.publishers.values())
                and all(s.get_publisher_count() > 0 for s in self.subscriptions))

    def spin(self, seconds: float = SPIN_S) -> None:
        """Process callbacks for up to ``seconds``; a Ctrl-C or SIGTERM waits until after."""
        with interrupts_held():
            self.executor.spin_once(timeout_sec=seconds)

    def wait_for(self, predicate: Any, timeout_s: float, what: str,
                 node: Optional[NodeProcess] = None) -> None:
        """Spin until ``predicate()``; raise ``ToolError`` naming ``what`` on timeout."""
        deadline = time.monotonic() + timeout_s
        while not predicate():
            if node is not None:
                node.check_alive()
            if time.monotonic() > deadline:
                raise ToolError(f'{self.target}: no {what} within {timeout_s:g} s')
            self.spin(0.02)

    def call(self, client: Any, request: Any, timeout_s: float) -> Any:
        """Call a service and return its response; raise ``ToolError`` on timeout."""
        future = client.call_async(request)
        self.wait_for(future.done, timeout_s, f'answer from {client.srv_name}')
        return future.result()

    def get(self, names: Sequence[str], timeout_s: float) -> Dict[str, Any]:
        """Return the node's parameters ``names`` as Python values."""
        response = self.call(self.get_client, GetParameters.Request(names=list(names)),
                             timeout_s)
        return {n: parameter_value_to_python(v) for n, v in zip(names, response.values)}

    def model_parameters(self, model: str, timeout_s: float) -> Dict[str, Any]:
        """Return the node's values of every parameter of ``model``, by parameter name."""
        request = ListParameters.Request(prefixes=[model], depth=0)
        names = [n for n in self.call(self.list_client, request, timeout_s).result.names
                 if n.startswith(model + '.')]
        values = self.get(names, timeout_s) if names else {}
        return {name[len(model) + 1:]: value for name, value in values.items()}

    def model_overrides(self, model: str, wheels: Sequence[str], timeout_s: float
                        ) -> Dict[str, Any]:
        """Return the node's wheel and axle overrides of ``model``'s parameters, by name."""
        request = ListParameters.Request(prefixes=[], depth=0)
        names = [n for n in self.call(self.list_client, request, timeout_s).result.names
                 if parse_override(n, wheels) is not None and n.split('.')[1] == model]
        return self.get(names, timeout_s) if names else {}

    def set_model(self, model: str, timeout_s: float) -> None:
        """Set the node's ``model`` parameter; raise ``ToolError`` with its reason if refused."""
        parameter = Parameter('model', Parameter.Type.STRING, model).to_parameter_msg()
        response = self.call(self.set_client, SetParameters.Request(parameters=[parameter]),
                             timeout_s)
        result = response.results[0]
        if not result.successful:
            raise ToolError(f'{self.target}: model {model!r} refused: {result.reason}')

    def destroy(self) -> None:
        """Destroy the node and its executor."""
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.executor.shutdown()


def _namesake_text(player: Player) -> str:
    return (f'a node named {player.target} is already running; use --attach or '
            '--node-name')


def refuse_namesake(player: Player, wait_s: float) -> None:
    """
    Raise ``ToolError`` if a node of the player's target name runs (looked for ``wait_s``).

    Before the replay starts its own node: afterwards the two could not be told apart, and
    the old one would answer the slips and the parameter calls too.
    """
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        if player.namesakes() or player.services_ready():
            raise ToolError(_namesake_text(player))
        player.spin(0.02)


def watch_namesakes(player: Player, settle_s: float, node: NodeProcess) -> None:
    """
    Raise ``ToolError`` if the graph shows two nodes of the target's name (ours and another).

    Watched until ``settle_s`` after the player started: whichever is discovered first,
    the count reaches two once both are.
    """
    while True:
        if player.namesakes() > 1:
            raise ToolError(_namesake_text(player))
        if time.monotonic() > player.created + settle_s:
            return
        node.check_alive()
        player.spin(0.02)
